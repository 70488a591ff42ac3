"""Validation of a material card (physics.md §5): the inline-card shape, checked on load.

A bad card is a `CardError` naming the field, never a NaN later in the run. Checks: required
fields present, every number finite, positive density, moduli and specific heat, Poisson ratio
in (0, 0.5), T_m > T_r > 0, flow-stress constants of the right sign, TANH constants present
for a TANH card. Optional fields get their defaults (room temperature 298 K, reference strain
rate 1 s⁻¹, no damage data, linear EOS).
"""

from __future__ import annotations

import copy
from typing import Any

from solver.errors import CardError
from solver.validation import (
    as_choice,
    as_number,
    in_range,
    join,
    unknown_field_reason,
)

FLOW_MODELS = ("johnson_cook", "tanh")
EOS_MODELS = ("linear", "mie_gruneisen")
MG_FIELDS = ("c0_m_s", "s1", "gamma0")
DAMAGE_FIELDS = ("D1", "D2", "D3", "D4", "D5")
TANH_FIELDS = ("a", "b", "c", "d", "r")

# field -> (required, low, high, open ends, why); None bounds are unbounded; open ends
# True excludes the low end, "both" excludes both ends
_TOP = {
    "density_kg_m3": (True, 0.0, None, True, "density must be positive"),
    "youngs_modulus_gpa": (True, 0.0, None, True, "Young's modulus must be positive"),
    "poisson_ratio": (True, 0.0, 0.5, "both", "ν must lie in (0, 0.5) for a positive bulk modulus"),
    "specific_heat_j_kgk": (True, 0.0, None, True, "specific heat must be positive"),
}
_FLOW = {
    "A_mpa": (True, 0.0, None, True, "initial yield stress must be positive"),
    "B_mpa": (True, 0.0, None, False, "hardening modulus cannot be negative"),
    "n": (True, 0.0, None, False, "hardening exponent cannot be negative"),
    "C": (True, 0.0, None, False, "strain-rate sensitivity cannot be negative"),
    "m": (True, 0.0, None, True, "thermal softening exponent must be positive"),
    "melt_temperature_k": (True, 0.0, None, True, "melting temperature must be positive kelvin"),
    "room_temperature_k": (False, 0.0, None, True, "room temperature must be positive kelvin"),
    "reference_strain_rate": (False, 0.0, None, True, "reference strain rate must be positive"),
}
_FLOW_DEFAULTS = {"room_temperature_k": 298.0, "reference_strain_rate": 1.0}
_TANH = {
    "a": (True, 0.0, None, False, "TANH a cannot be negative"),
    "b": (True, 0.0, None, False, "TANH b cannot be negative"),
    "c": (True, 0.0, None, False, "TANH c cannot be negative"),
    "d": (True, 0.0, None, False, "TANH d cannot be negative"),
    "r": (True, 0.0, None, True, "TANH r must be positive"),
}


def _require_dict(value: Any, field: str) -> dict:
    if not isinstance(value, dict):
        raise CardError(field, f"must be an object, got {type(value).__name__}")
    return value


def _check_keys(d: dict, allowed: set, prefix: str) -> None:
    for key in d:
        if key not in allowed:
            raise CardError(join(prefix, str(key)), unknown_field_reason(str(key), allowed))


def _numbers(d: dict, specs: dict, prefix: str, out: dict) -> None:
    for key, (required, low, high, low_open, why) in specs.items():
        field = join(prefix, key)
        if key not in d or d[key] is None:
            if required:
                raise CardError(field, "required field is missing")
            continue
        number = as_number(d[key], field, CardError)
        high_open = low_open == "both"
        out[key] = in_range(number, field, CardError, low, high, why, bool(low_open), high_open)


def _flow_stress(fs: Any, prefix: str) -> dict:
    fs = _require_dict(fs, prefix)
    if "model" not in fs:
        raise CardError(
            join(prefix, "model"), f"required field is missing ({' or '.join(FLOW_MODELS)})"
        )
    model = as_choice(fs["model"], join(prefix, "model"), CardError, FLOW_MODELS)
    allowed = {"model", *_FLOW} | (set(_TANH) if model == "tanh" else set())
    _check_keys(fs, allowed, prefix)
    out: dict = {"model": model, **_FLOW_DEFAULTS}
    _numbers(fs, _FLOW, prefix, out)
    if model == "tanh":
        _numbers(fs, _TANH, prefix, out)
    if out["melt_temperature_k"] <= out["room_temperature_k"]:
        raise CardError(
            join(prefix, "melt_temperature_k"),
            f"T_m = {out['melt_temperature_k']:g} K must exceed the room temperature "
            f"T_r = {out['room_temperature_k']:g} K (T* = (T − T_r)/(T_m − T_r))",
        )
    return out


def _damage(dm: Any, prefix: str) -> dict:
    dm = _require_dict(dm, prefix)
    _check_keys(dm, {*DAMAGE_FIELDS, "min_failure_strain"}, prefix)
    out = {}
    for key in DAMAGE_FIELDS:
        if key not in dm or dm[key] is None:
            raise CardError(join(prefix, key), "required field is missing (damage needs D1..D5)")
        out[key] = as_number(dm[key], join(prefix, key), CardError)
    floor = dm.get("min_failure_strain", 0.0)
    field = join(prefix, "min_failure_strain")
    out["min_failure_strain"] = in_range(
        as_number(floor, field, CardError), field, CardError, 0.0, None, "cannot be negative"
    )
    return out


def _eos(eos: Any, prefix: str) -> dict:
    eos = _require_dict(eos, prefix)
    _check_keys(eos, {"model", *MG_FIELDS}, prefix)
    model = as_choice(eos.get("model", "linear"), join(prefix, "model"), CardError, EOS_MODELS)
    out: dict = {"model": model}
    for key in MG_FIELDS:
        if eos.get(key) is not None:
            field = join(prefix, key)
            low_open = key == "c0_m_s"
            why = "bulk sound speed must be positive" if low_open else "cannot be negative"
            out[key] = in_range(
                as_number(eos[key], field, CardError), field, CardError, 0.0, None, why, low_open
            )
    if model == "mie_gruneisen":
        for key in MG_FIELDS:
            if key not in out:
                raise CardError(join(prefix, key), "required for a Mie–Grüneisen EOS")
    return out


def has_mie_gruneisen(card: dict) -> bool:
    """True when the card carries c0, s1 and Γ0, so a scene may ask for `eos: mie_gruneisen`."""
    eos = card.get("eos") or {}
    return all(eos.get(k) is not None for k in MG_FIELDS)


def validate_card(card: Any, prefix: str = "") -> dict:
    """Check a card dict and return a normalised deep copy (defaults filled, floats).

    `prefix` is prepended to field names in errors (``"material"`` for an inline card in a
    scene), so a bad value reads e.g. ``"material.poisson_ratio: 0.6 is outside (0, 0.5]"``.
    """
    card = _require_dict(copy.deepcopy(card), prefix or "card")
    allowed = {"name", *_TOP, "conductivity_w_mk", "flow_stress", "damage", "eos", "notes"}
    _check_keys(card, allowed, prefix)
    name = card.get("name")
    if not isinstance(name, str) or not name.strip():
        raise CardError(join(prefix, "name"), "required: a non-empty string")
    out: dict = {"name": name.strip()}
    _numbers(card, _TOP, prefix, out)
    k = card.get("conductivity_w_mk")
    field = join(prefix, "conductivity_w_mk")
    out["conductivity_w_mk"] = (
        None
        if k is None
        else in_range(
            as_number(k, field, CardError),
            field,
            CardError,
            0.0,
            None,
            "must be positive or null",
            True,
        )
    )
    if "flow_stress" not in card:
        raise CardError(join(prefix, "flow_stress"), "required field is missing")
    out["flow_stress"] = _flow_stress(card["flow_stress"], join(prefix, "flow_stress"))
    if card.get("damage") is not None:
        out["damage"] = _damage(card["damage"], join(prefix, "damage"))
    out["eos"] = _eos(card.get("eos") or {"model": "linear"}, join(prefix, "eos"))
    if card.get("notes") is not None:
        if not isinstance(card["notes"], str):
            raise CardError(join(prefix, "notes"), "must be a string")
        out["notes"] = card["notes"]
    return out
