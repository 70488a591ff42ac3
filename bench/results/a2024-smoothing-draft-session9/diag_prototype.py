"""Session 9's clumping/noise diagnostic with the artificial stress's ε and smoothing set
(bench/particle_diagnostics.py on a patched CuttingRun). Run then against the serial
prototype of the smoothing (a /tmp worktree); the committed pass reproduces it to 1e-11.

    python diag_prototype.py EPSILON SMOOTH(0|1) SCENE.json [SCENE.json ...]
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # bench/
import particle_diagnostics as pd  # noqa: E402

from solver import step as st  # noqa: E402
from solver.driver import CuttingRun  # noqa: E402

eps, smooth = float(sys.argv[1]), float(sys.argv[2])


def patched(scene):
    run = CuttingRun(scene)
    run.opts[st.O_ART_STRESS] = eps
    run.opts[st.O_AS_SMOOTH] = smooth
    return run


pd.CuttingRun = patched
for path in sys.argv[3:]:
    d = pd.measure(path, "draft")
    d["eps"] = eps
    d["smooth"] = smooth
    print(json.dumps(d), flush=True)
