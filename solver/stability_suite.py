"""The stability suite (physics.md §7): scenes at the edges of what users will ask.

Each scene has exactly one acceptable outcome class:

- ``completed``: finite forces, no NaN/Inf, and |energy balance error| ≤ `ENERGY_BOUND_PCT`;
- ``refused``: `load_scene` raises `SceneError`/`CardError` up front, with the field and reason;
- ``diagnosed``: `simulate` raises `InstabilityError` with a diagnosis (Δt collapse, NaN,
  penetration, particle loss, neighbour overflow).

Anything else — a run that "completes" with non-finite numbers or an energy error above the
bound, or any other exception — is ``nonsense`` and is a defect. `classify(scene)` runs one
scene and returns a `StabilityOutcome`; `bench/stability.py` runs the suite at bench size and
writes docs/stability.md's table, `tests/solver/test_stability*.py` at test size.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

from solver.errors import CardError, InstabilityError, SceneError
from solver.scene import apply_parameters, load_scene

# The bound on |energy balance error| a completed run must meet. From the measured ledgers
# of docs/stability.md: every completed suite scene at ppc 4 / 0.05 mm lies within −0.6 to
# −1.7 %; 5 % leaves room for other resolutions while still catching a broken ledger.
ENERGY_BOUND_PCT = 5.0

# Test-size base: ppc 4 (the floor), the shortest cut the validator accepts.
SMALL = {"resolution.particles_per_chip": 4, "cut.length_mm": 0.05}

# name -> (parameters over the default Ti6Al4V scene, what the scene probes)
SCENES: dict[str, tuple[dict[str, Any], str]] = {
    "baseline_ppc4": ({}, "default scene at the 4-particle floor"),
    "speed_1000": ({"cut.speed_m_min": 1000.0}, "very high speed: |v| in the CFL limit"),
    "speed_10": ({"cut.speed_m_min": 10.0}, "very low speed: 12x the steps of 120 m/min"),
    "rake_minus20": ({"tool.rake_deg": -20.0}, "strongly negative rake"),
    "rake_plus30": ({"tool.rake_deg": 30.0}, "sharp positive rake, weak wedge"),
    "ploughing_r100": ({"tool.edge_radius_um": 100.0}, "edge radius ≥ h_uc (ploughing)"),
    "mu_0": ({"friction": 0.0}, "frictionless contact"),
    "mu_1": ({"friction": 1.0}, "sticking-like friction"),
    "aisi4340": ({"material": "AISI4340-JC"}, "stiff, strong steel"),
    "ofhc_copper": ({"material": "OFHC-Cu-JC"}, "soft, ductile copper"),
    "a2024_damage_off": (
        {"material": "A2024T351-JC", "physics.damage": False},
        "A2024 without damage",
    ),
    "a2024_damage_on": (
        {"material": "A2024T351-JC", "physics.damage": True},
        "A2024 with Johnson–Cook damage",
    ),
    "copper_conduction": (
        {"material": "OFHC-Cu-JC", "physics.thermal": "conduction"},
        "conduction, highest diffusivity card (the heat Δt limit)",
    ),
    # refused up front
    "ppc_3": ({"resolution.particles_per_chip": 3}, "below the 4-particle floor"),
    "rake_minus35": ({"tool.rake_deg": -35.0}, "rake outside the tool model"),
    "speed_0_5": ({"cut.speed_m_min": 0.5}, "too slow for an explicit run"),
    "ti_damage_on": ({"physics.damage": True}, "damage on a card without D1..D5"),
    "a2024_conduction": (
        {"material": "A2024T351-JC", "physics.thermal": "conduction"},
        "conduction on a card without conductivity",
    ),
}


@dataclass
class StabilityOutcome:
    name: str
    outcome: str  # completed | refused | diagnosed | nonsense
    reason: str | None = None  # refusal text, diagnosis check + message, or what was wrong
    energy_error_pct: float | None = None
    dt_min_s: float | None = None
    dt_max_s: float | None = None
    wall_s: float | None = None
    particles: int | None = None
    particles_eroded: int | None = None  # removed with detached fragments (damage on)
    steps: int | None = None
    fc_n_per_mm: float | None = None
    ft_n_per_mm: float | None = None
    diagnosis: dict | None = None
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {k: v for k, v in self.__dict__.items()}


def scene_for(name: str, base: dict | None = None, size: dict | None = None) -> dict:
    """The scene dict of suite entry `name` over `base` (default scene) at `size` (`SMALL`)."""
    params, _ = SCENES[name]
    merged = {**(SMALL if size is None else size), **params}
    return apply_parameters(base or {}, merged)


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and math.isfinite(v)


def judge(result: dict, bound_pct: float = ENERGY_BOUND_PCT) -> str | None:
    """Why a completed `RunResult.to_dict()` is nonsense, or None when it is acceptable."""
    health = result.get("health") or {}
    forces = result.get("forces") or {}
    if health.get("nan_count"):
        return f"{health['nan_count']} non-finite values in the final state"
    for key in ("fc_n_per_mm", "ft_n_per_mm"):
        if not _finite(forces.get(key)):
            return f"forces.{key} is not a finite number"
    e = (result.get("energy") or {}).get("balance_error_pct")
    if not _finite(e):
        return "no energy balance (the tool did no work)"
    if abs(e) > bound_pct:
        return f"energy balance error {e:.1f} % exceeds the bound {bound_pct:g} %"
    return None


def classify(
    name: str, scene: dict, bound_pct: float = ENERGY_BOUND_PCT, simulate=None
) -> StabilityOutcome:
    """Run one scene and name its outcome class (module docstring)."""
    if simulate is None:
        from solver import simulate
    try:
        sc = load_scene(scene)
    except (SceneError, CardError) as exc:
        return StabilityOutcome(name, "refused", reason=str(exc))
    t0 = time.perf_counter()
    try:
        d = simulate(sc).to_dict()
    except InstabilityError as exc:
        diag = exc.diagnosis
        return StabilityOutcome(
            name,
            "diagnosed",
            reason=f"{diag['check']}: {diag['message']}",
            wall_s=time.perf_counter() - t0,
            particles=sc.estimate_particles(),
            steps=diag.get("step"),
            diagnosis=diag,
        )
    except Exception as exc:  # noqa: BLE001 - anything else is the defect this suite looks for
        return StabilityOutcome(name, "nonsense", reason=f"{type(exc).__name__}: {exc}")
    health, energy, forces = d["health"], d["energy"], d["forces"]
    bad = judge(d, bound_pct)
    return StabilityOutcome(
        name,
        "nonsense" if bad else "completed",
        reason=bad,
        energy_error_pct=energy.get("balance_error_pct"),
        dt_min_s=health.get("dt_min_s"),
        dt_max_s=health.get("dt_max_s"),
        wall_s=health.get("wall_s"),
        particles=health.get("particles"),
        particles_eroded=health.get("particles_eroded"),
        steps=health.get("steps"),
        fc_n_per_mm=forces.get("fc_n_per_mm"),
        ft_n_per_mm=forces.get("ft_n_per_mm"),
    )
