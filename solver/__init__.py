"""Kerf solver: 2D plane-strain SPH orthogonal cutting (physics.md).

Imports numpy and numba only. `import solver` never compiles anything: `simulate` loads the
time loop (`solver.driver`) on first call.
"""

from __future__ import annotations

from typing import Any

# first: the kernels below take their cache folder when they are decorated
from solver import numba_cache  # noqa: F401  (isort: keep first)
from solver.errors import CardError, InstabilityError, SceneError, SolverError
from solver.materials import get_card, list_cards
from solver.outputs.result import RunResult
from solver.scene import (
    DEFAULT_SCENE,
    SCENE_PARAMETERS,
    Scene,
    apply_parameters,
    load_scene,
    workpiece_extent,
)

__all__ = [
    "DEFAULT_SCENE",
    "SCENE_PARAMETERS",
    "CardError",
    "InstabilityError",
    "RunResult",
    "Scene",
    "SceneError",
    "SolverError",
    "apply_parameters",
    "get_card",
    "list_cards",
    "load_scene",
    "simulate",
    "workpiece_extent",
]


def simulate(scene: Scene | dict, progress: Any = None, out_dir: Any = None) -> RunResult:
    """Run one cut (`solver.driver.simulate`); a dict is validated with `load_scene` first."""
    from solver.driver import simulate as _simulate

    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    return _simulate(scene, progress=progress, out_dir=out_dir)
