"""Throw-away sensitivity run (session 9): the A2024 draft scene with the artificial stress's ε
changed (the product fixes ε = 0.3, Gray 2001); writes the result and prints F_c and the ledger.

    python run_eps.py SCENE.json EPSILON OUT.json
"""

import json
import sys

import solver
from solver import step as st
from solver.driver import CuttingRun
from solver.outputs import build_result

scene_path, eps, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
scene = solver.load_scene(json.load(open(scene_path)), tier="draft")
run = CuttingRun(scene)
run.opts[st.O_ART_STRESS] = eps
run.warm_up()
run.advance_to_end(None)
r = build_result(scene, run.state_dict(), run.geometry(), run.record()).to_dict()
json.dump(r, open(out, "w"), default=str)
e = r["energy"]
share = 100 * e["unaccounted_internal_j_per_mm"] / e["tool_work_j_per_mm"]
print(
    scene_path, eps, r["forces"]["fc_n"], r["chip"]["thickness_mm"], f"unaccounted {share:+.1f} %"
)
