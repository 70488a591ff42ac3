"""Card dict → the flat float64 array of `solver/material_params.py` (SI units).

Elastic constants from E and ν (isotropic linear elasticity):
G = E / (2(1 + ν)), K = E / (3(1 − 2ν)).
"""

from __future__ import annotations

import numpy as np

from solver import material_params as mp


def card_to_params(card: dict, eos_model: str | None = None) -> np.ndarray:
    """Fill the material array from a *validated* card (`validate_card`).

    `eos_model` ("linear" | "mie_gruneisen") overrides the card's own EOS choice; a scene
    passes its `physics.eos` here. A card without conductivity stores 0 W/mK.
    """
    p = np.zeros(mp.SIZE, dtype=np.float64)
    e_pa = card["youngs_modulus_gpa"] * 1e9
    nu = card["poisson_ratio"]
    p[mp.RHO0] = card["density_kg_m3"]
    p[mp.YOUNGS] = e_pa
    p[mp.POISSON] = nu
    p[mp.SHEAR] = e_pa / (2.0 * (1.0 + nu))
    p[mp.BULK] = e_pa / (3.0 * (1.0 - 2.0 * nu))
    p[mp.CP] = card["specific_heat_j_kgk"]
    p[mp.CONDUCTIVITY] = card.get("conductivity_w_mk") or 0.0

    fs = card["flow_stress"]
    p[mp.FLOW_MODEL] = mp.TANH if fs["model"] == "tanh" else mp.JOHNSON_COOK
    p[mp.A] = fs["A_mpa"] * 1e6
    p[mp.B] = fs["B_mpa"] * 1e6
    p[mp.N] = fs["n"]
    p[mp.C] = fs["C"]
    p[mp.M] = fs["m"]
    p[mp.T_MELT] = fs["melt_temperature_k"]
    p[mp.T_ROOM] = fs.get("room_temperature_k", 298.0)
    p[mp.EPS_DOT_0] = fs.get("reference_strain_rate", 1.0)
    if fs["model"] == "tanh":
        p[mp.TANH_a] = fs["a"]
        p[mp.TANH_b] = fs["b"]
        p[mp.TANH_c] = fs["c"]
        p[mp.TANH_d] = fs["d"]
        p[mp.TANH_r] = fs["r"]

    damage = card.get("damage")
    if damage:
        p[mp.HAS_DAMAGE_DATA] = 1.0
        p[mp.D1] = damage["D1"]
        p[mp.D2] = damage["D2"]
        p[mp.D3] = damage["D3"]
        p[mp.D4] = damage["D4"]
        p[mp.D5] = damage["D5"]
        p[mp.FAILURE_STRAIN_MIN] = damage.get("min_failure_strain", 0.0)

    eos = card.get("eos") or {}
    model = eos_model or eos.get("model", "linear")
    p[mp.EOS_MODEL] = mp.EOS_MIE_GRUNEISEN if model == "mie_gruneisen" else mp.EOS_LINEAR
    p[mp.MG_C0] = eos.get("c0_m_s") or 0.0
    p[mp.MG_S1] = eos.get("s1") or 0.0
    p[mp.MG_GAMMA0] = eos.get("gamma0") or 0.0
    return p
