"""The energy ledger of one run (physics.md §6), per mm of width.

The driver records changes since t = 0, per metre of width (J/m):
W_tool (work the tool did on the workpiece, ∫ −F_tool·v_tool dt counted positive when the tool
pushes material), ΔKE, ΔIE (the particles' internal energy — it already contains the plastic
work and the viscous heating, which are also recorded separately as a breakdown),
W_friction (work of the friction forces at the tool–workpiece interface not given to the
particles) and E_contact (energy held by the penalty contact springs).

dissipated = W_friction + E_contact: the energy the tool put in that ends neither as kinetic
nor as internal energy of the particles.

eroded = KE + IE that detached fragments carried when erosion removed them (damage on,
solver/driver.py): they left the run, their energy did not vanish.

balance error (%) = 100 · (W_tool − (ΔKE + ΔIE + dissipated + eroded)) / W_tool,
None when W_tool is not positive (no cutting work to compare with). J/m ÷ 1000 → J/mm.

The internal energy is split further with the elastic energy stored at the end,
E_el = Σ_i (m_i/ρ_i) [p_i²/(2K) + S_i:S_i/(4G)] (linear isotropic elasticity, plane strain with
S_zz; small-strain form, exact for the linear EOS to O(ρ/ρ0 − 1)): what is left,
ΔIE − W_plastic − W_viscous − E_el (each with the eroded particles' share;
"unaccounted_internal"), is the work of the terms that change e but belong to no physical store — the artificial stress (Gray 2001's R_ij enters the
pair energy equation with the force it adds) — plus any gap between the constitutive update's
stress power and the pair energy equation. It is ~0 in a scene without artificial stress.
"""

from __future__ import annotations

import math

import numpy as np


def _finite(value) -> float | None:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def stored_elastic_energy(mass, rho, p, sxx, syy, sxy, szz, bulk_pa, shear_pa) -> float:
    """E_el = Σ (m/ρ) [p²/(2K) + (S_xx² + S_yy² + S_zz² + 2 S_xy²)/(4G)] (J per metre of width)."""
    s_dot_s = sxx * sxx + syy * syy + szz * szz + 2.0 * sxy * sxy
    return float(np.sum(mass / rho * (p * p / (2.0 * bulk_pa) + s_dot_s / (4.0 * shear_pa))))


def energy_ledger(energy_j_per_m: dict) -> dict:
    """The energy group of RunResult from the driver's `record["energy"]`."""
    e = {k: _finite(v) for k, v in (energy_j_per_m or {}).items()}
    tool = e.get("tool_work_j_per_m")
    internal = e.get("internal_j_per_m")
    kinetic = e.get("kinetic_j_per_m")
    dissipated = (e.get("friction_work_j_per_m") or 0.0) + (e.get("contact_j_per_m") or 0.0)
    eroded_internal = e.get("eroded_internal_j_per_m") or 0.0
    eroded = (e.get("eroded_kinetic_j_per_m") or 0.0) + eroded_internal
    balance = None
    if tool is not None and tool > 0 and internal is not None and kinetic is not None:
        balance = 100.0 * (tool - (kinetic + internal + dissipated + eroded)) / tool

    def per_mm(v: float | None) -> float | None:
        return None if v is None else v / 1000.0

    parts = [e.get(k) for k in ("plastic_work_j_per_m", "viscous_j_per_m", "elastic_j_per_m")]
    unaccounted = None
    if internal is not None and all(v is not None for v in parts):
        eroded_elastic = e.get("eroded_elastic_j_per_m") or 0.0
        unaccounted = internal + eroded_internal - sum(parts) - eroded_elastic

    return {
        "tool_work_j_per_mm": per_mm(tool),
        "internal_j_per_mm": per_mm(internal),
        "kinetic_j_per_mm": per_mm(kinetic),
        "dissipated_j_per_mm": per_mm(dissipated),
        "eroded_j_per_mm": per_mm(eroded),
        "balance_error_pct": balance,
        "plastic_work_j_per_mm": per_mm(e.get("plastic_work_j_per_m")),
        "viscous_j_per_mm": per_mm(e.get("viscous_j_per_m")),
        "friction_work_j_per_mm": per_mm(e.get("friction_work_j_per_m")),
        "contact_j_per_mm": per_mm(e.get("contact_j_per_m")),
        "elastic_stored_j_per_mm": per_mm(e.get("elastic_j_per_m")),
        "unaccounted_internal_j_per_mm": per_mm(unaccounted),
    }
