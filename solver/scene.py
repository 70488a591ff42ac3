"""The validated scene (physics.md §1): defaults filled, every field checked at the boundary.

`load_scene(dict)` → `Scene`; `apply_parameters` sets factor levels by dot path;
`workpiece_extent(scene)` is the single place that sizes the workpiece (margins included),
used both by `Scene.estimate_particles()` and by the time loop that builds the lattice.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np

from solver.errors import CardError, SceneError
from solver.materials import card_names, card_to_params, get_card, has_mie_gruneisen
from solver.scene_fields import FIELDS, TIERS, TOP_LEVEL, Field, scene_parameters
from solver.validation import (
    as_bool,
    as_choice,
    as_integer,
    as_number,
    in_range,
    unknown_field_reason,
)

# Workpiece margins (physics.md §1: "length = cut length + margins"). The tool starts with its
# edge at the workpiece's +x end and travels `cut.length_mm` in −x. Ahead of its final
# position the workpiece keeps room for the primary shear zone (which reaches about
# h_uc / tan φ ≲ 3 h_uc ahead of the edge), the edge fillet and the fixed end columns.
SHEAR_ZONE_MARGIN_H_UC = 4.0  # material ahead of the tool's final edge, in h_uc
HEIGHT_H_UC = 3.0  # workpiece height = max(3 h_uc, h_uc + 6 dx)
HEIGHT_MIN_EXTRA_DX = 6.0


def fixed_layers(smoothing_ratio: float) -> int:
    """Rows (and end columns) of fixed particles: at least the kernel support 2h = 2·ratio·dx."""
    return max(3, math.ceil(2.0 * smoothing_ratio - 1e-9))


def workpiece_extent(scene: Scene) -> tuple[float, float, float]:
    """(length_m, height_m, dx_m) of the workpiece rectangle; both sides whole multiples of dx.

    dx = h_uc / ppc; height = max(3 h_uc, h_uc + 6 dx); length = cut length + margin ahead of
    the final tool edge, margin = 4 h_uc + edge radius + fixed_layers·dx. The lattice is
    ``round(length/dx) × round(height/dx)`` particles at cell centres.
    """
    si = scene.si
    dx = si["uncut_chip_thickness_m"] / scene.data["resolution"]["particles_per_chip"]
    n_fixed = fixed_layers(scene.data["resolution"]["smoothing_ratio"])
    margin = (
        SHEAR_ZONE_MARGIN_H_UC * si["uncut_chip_thickness_m"] + si["edge_radius_m"] + n_fixed * dx
    )
    length = si["cut_length_m"] + margin
    height = max(
        HEIGHT_H_UC * si["uncut_chip_thickness_m"],
        si["uncut_chip_thickness_m"] + HEIGHT_MIN_EXTRA_DX * dx,
    )
    nx = math.ceil(length / dx - 1e-9)
    ny = math.ceil(height / dx - 1e-9)
    return nx * dx, ny * dx, dx


class Scene:
    """A validated scene. `.data` is the normalised dict (user units, every default filled)."""

    def __init__(self, data: dict, card: dict, tier: str) -> None:
        self.data = data
        self.card = card
        self.tier = tier
        self.material_params: np.ndarray = card_to_params(card, eos_model=data["physics"]["eos"])

    @property
    def si(self) -> dict[str, float]:
        """The geometric and cutting values in SI (m, m/s, rad) the driver needs most."""
        d = self.data
        return {
            "rake_rad": math.radians(d["tool"]["rake_deg"]),
            "clearance_rad": math.radians(d["tool"]["clearance_deg"]),
            "edge_radius_m": d["tool"]["edge_radius_um"] * 1e-6,
            "cutting_speed_m_s": d["cut"]["speed_m_min"] / 60.0,
            "uncut_chip_thickness_m": d["cut"]["uncut_chip_thickness_mm"] * 1e-3,
            "cut_length_m": d["cut"]["length_mm"] * 1e-3,
            "width_m": d["cut"]["width_mm"] * 1e-3,
        }

    def to_dict(self) -> dict:
        """The normalised scene (JSON-safe; `load_scene(scene.to_dict())` gives the same)."""
        return copy.deepcopy(self.data)

    def estimate_particles(self) -> int:
        """Workpiece particle count, from `workpiece_extent`, before anything is allocated."""
        length, height, dx = workpiece_extent(self)
        return round(length / dx) * round(height / dx)

    def estimate_particle_updates(self) -> float:
        """particles × steps of the whole cut, before anything is allocated: the steps at the
        initial Δt (timestep.stable_dt at |v| = v_c, physics.md §7) over the tool's travel —
        the cut length, plus the edge radius and START_CLEARANCE_DX · dx by which the tool
        starts clear of the workpiece (the contact threshold d0 = dx/2 and the last
        particle's half spacing cancel). A cost to order work by (the service queues a
        study's longest runs first), not a promise: Δt shrinks when the chip speeds up."""
        from solver.timestep import heat_dt_limit, stable_dt, wave_speed_m_s
        from solver.tool import START_CLEARANCE_DX

        d = self.data
        dx = workpiece_extent(self)[2]
        h = d["resolution"]["smoothing_ratio"] * dx
        speed = self.si["cutting_speed_m_s"]
        conducting = d["physics"]["thermal"] == "conduction"
        heat_dt = heat_dt_limit(dx, self.material_params) if conducting else math.inf
        dt = stable_dt(d["physics"]["cfl"], h, wave_speed_m_s(self.material_params), speed, heat_dt)
        travel = self.si["cut_length_m"] + self.si["edge_radius_m"] + START_CLEARANCE_DX * dx
        return self.estimate_particles() * travel / speed / dt

    def __repr__(self) -> str:
        return f"Scene(tier={self.tier!r}, material={self.card['name']!r}, particles≈{self.estimate_particles()})"


def _value(spec: Field, value: Any, path: str) -> Any:
    if spec.kind == "number" or (spec.kind == "number_or_null" and value is not None):
        number = as_number(value, path, SceneError)
        return in_range(number, path, SceneError, spec.low, spec.high, spec.why, spec.low_open)
    if spec.kind == "number_or_null":
        return None
    if spec.kind == "int":
        return int(
            in_range(
                as_integer(value, path, SceneError), path, SceneError, spec.low, spec.high, spec.why
            )
        )
    if spec.kind == "bool":
        return as_bool(value, path, SceneError)
    if spec.kind == "choice":
        return as_choice(value, path, SceneError, spec.choices)
    if spec.kind == "snapshots":
        if not isinstance(value, (list, tuple)):
            raise SceneError(path, f"must be a list of field names ({', '.join(spec.choices)})")
        names = [
            as_choice(v, f"{path}[{i}]", SceneError, spec.choices) for i, v in enumerate(value)
        ]
        return list(dict.fromkeys(names))
    if spec.kind == "material":
        if isinstance(value, str):
            return value
        if isinstance(value, dict):
            return copy.deepcopy(value)
        raise SceneError(path, "must be a card name or an inline card object")
    raise AssertionError(spec.kind)


def _normalise(raw: dict) -> dict:
    if not isinstance(raw, dict):
        raise SceneError("scene", f"must be a JSON object, got {type(raw).__name__}")
    leaves = list(FIELDS)
    for key, value in raw.items():
        if key not in TOP_LEVEL:
            raise SceneError(str(key), unknown_field_reason(str(key), TOP_LEVEL, leaves))
        section_fields = [p.split(".", 1)[1] for p in FIELDS if p.startswith(key + ".")]
        if section_fields:
            if not isinstance(value, dict):
                raise SceneError(key, f"must be an object with fields {', '.join(section_fields)}")
            for sub in value:
                if sub not in section_fields:
                    field = f"{key}.{sub}"
                    raise SceneError(field, unknown_field_reason(str(sub), section_fields, leaves))
    data: dict = {}
    for path, spec in FIELDS.items():
        parts = path.split(".")
        source: Any = raw
        for part in parts:
            source = source.get(part, KeyError) if isinstance(source, dict) else KeyError
        value = copy.deepcopy(spec.default) if source is KeyError else source
        if isinstance(value, tuple):
            value = list(value)
        target = data
        for part in parts[:-1]:
            target = target.setdefault(part, {})
        target[parts[-1]] = _value(spec, value, path)
    return data


def _tier_of(ppc: int) -> str:
    return next((name for name, n in TIERS.items() if n == ppc), "custom")


def _check_physics_against_card(data: dict, card: dict) -> None:
    physics = data["physics"]
    name = card["name"]
    if physics["damage"] and not card.get("damage"):
        raise SceneError(
            "physics.damage", f"card '{name}' has no Johnson–Cook failure constants D1..D5"
        )
    if physics["thermal"] == "conduction" and card.get("conductivity_w_mk") is None:
        raise SceneError(
            "physics.thermal", f"'conduction' needs a conductivity and card '{name}' gives none"
        )
    if physics["eos"] == "mie_gruneisen" and not has_mie_gruneisen(card):
        raise SceneError(
            "physics.eos", f"card '{name}' has no Mie–Grüneisen constants c0_m_s, s1, gamma0"
        )
    snaps = data["output"]["snapshots"]
    if "temperature" in snaps and physics["thermal"] == "off":
        raise SceneError(
            "output.snapshots", "a temperature snapshot needs physics.thermal other than 'off'"
        )
    if "damage" in snaps and not physics["damage"]:
        raise SceneError("output.snapshots", "a damage snapshot needs physics.damage true")


def load_scene(d: dict, tier: str | None = None, max_particles: int | None = None) -> Scene:
    """Validate a scene dict (physics.md §1) and return a `Scene` with every default filled.

    `tier` ("draft" | "standard" | "fine") sets `resolution.particles_per_chip` to 6 / 10 / 20;
    without it the scene's own value stands and `scene.tier` names the matching tier or
    "custom". `max_particles` refuses a scene whose workpiece would need more particles.
    Raises `SceneError` (or `CardError` for a bad inline card) naming the field.
    """
    data = _normalise(d)
    if tier is not None:
        tier = as_choice(tier, "tier", SceneError, TIERS)
        data["resolution"]["particles_per_chip"] = TIERS[tier]
    card = get_card(data["material"], prefix="material")
    if isinstance(data["material"], dict):
        data["material"] = copy.deepcopy(card)  # the inline card, normalised
    _check_physics_against_card(data, card)
    scene = Scene(data, card, tier or _tier_of(data["resolution"]["particles_per_chip"]))
    if max_particles is not None:
        needed = scene.estimate_particles()
        if needed > max_particles:
            raise SceneError(
                "resolution.particles_per_chip",
                f"the workpiece needs about {needed} particles, above the limit of {max_particles}; "
                "lower particles_per_chip or cut.length_mm",
            )
    return scene


def apply_parameters(base: dict, parameters: dict[str, Any]) -> dict:
    """A copy of the scene dict `base` with each dot path (``"tool.rake_deg"``) set.

    Paths are the scene's leaf fields (`FIELDS`); an unknown path is a `SceneError`. Values
    are not validated here — `load_scene` does that. NumPy scalars become Python numbers.
    """
    if not isinstance(base, dict):
        raise SceneError("scene", "the base scene must be a JSON object")
    out = copy.deepcopy(base)
    for path, value in parameters.items():
        if path not in FIELDS:
            raise SceneError(str(path), unknown_field_reason(str(path), FIELDS))
        if isinstance(value, np.generic):
            value = value.item()
        parts = path.split(".")
        target = out
        for part in parts[:-1]:
            if not isinstance(target.get(part, {}), dict):
                raise SceneError(part, "must be an object")
            target = target.setdefault(part, {})
        target[parts[-1]] = copy.deepcopy(value)
    return out


def _scene_parameters() -> list[dict]:
    try:
        return scene_parameters(card_names())
    except CardError:  # a broken card file must not break `import solver`
        return scene_parameters([])


SCENE_PARAMETERS: list[dict] = _scene_parameters()
DEFAULT_SCENE: dict = _normalise({})
