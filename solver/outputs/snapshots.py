"""Snapshot fields of the final state: PNG frames and the VTK file.

A field the driver recorded (`record["snapshots"][name] = (x_m, y_m, values)`) is used as
recorded; otherwise it is derived from the final state: plastic_strain = ε_p,
temperature = T (K), pressure = p (Pa), damage = D, and von_mises = √(3/2 S:S) for the plane
strain deviator (S_xx, S_yy, S_zz, S_xy): √(3/2 (S_xx² + S_yy² + S_zz² + 2 S_xy²)).
"""

from __future__ import annotations

import numpy as np

from solver.outputs.png import render_particles
from solver.outputs.vtk import polydata_xml

_STATE_KEY = {
    "plastic_strain": "eps_p",
    "temperature": "temperature_k",
    "pressure": "p_pa",
    "damage": "damage",
}


def von_mises_pa(state: dict) -> np.ndarray:
    sxx, syy, szz, sxy = (
        np.asarray(state[k], dtype=np.float64) for k in ("sxx_pa", "syy_pa", "szz_pa", "sxy_pa")
    )
    return np.sqrt(1.5 * (sxx**2 + syy**2 + szz**2 + 2.0 * sxy**2))


def field_values(state: dict, name: str) -> np.ndarray | None:
    """The final-state values of a snapshot field, or None when the run has no such field."""
    if name == "von_mises":
        try:
            return von_mises_pa(state)
        except KeyError:
            return None
    key = _STATE_KEY.get(name)
    if key is None or state.get(key) is None:
        return None
    return np.asarray(state[key], dtype=np.float64)


def snapshot_pngs(state: dict, record: dict, names: list[str], dx_m: float) -> dict[str, bytes]:
    recorded = record.get("snapshots") or {}
    out: dict[str, bytes] = {}
    for name in names:
        if name in recorded:
            x, y, values = recorded[name]
        else:
            values = field_values(state, name)
            if values is None:
                continue
            x, y = state["x_m"], state["y_m"]
        out[name] = render_particles(x, y, values, dx_m)
    return out


def state_vtk(state: dict) -> str:
    """VTK XML PolyData of the final particles with every field the state carries."""
    fields = {"velocity_x_m_s": state["vx_m_s"], "velocity_y_m_s": state["vy_m_s"]}
    for name in ("plastic_strain", "pressure", "temperature", "damage"):
        values = field_values(state, name)
        if values is not None:
            fields[name] = values
    von_mises = field_values(state, "von_mises")
    if von_mises is not None:
        fields["von_mises_pa"] = von_mises
    fields["density_kg_m3"] = state["rho_kg_m3"]
    fields["fixed"] = np.asarray(state.get("fixed", np.zeros(len(state["x_m"]))), dtype=np.float64)
    return polydata_xml(state["x_m"], state["y_m"], fields)
