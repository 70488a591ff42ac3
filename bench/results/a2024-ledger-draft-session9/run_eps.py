"""Throw-away sensitivity run: the A2024 draft scene with the artificial-stress ε changed
(the product fixes ε = 0.3, Gray 2001); prints F_c and the ledger."""
import json, sys
sys.path.insert(0, '/work/main')
import solver
from solver import step as st
from solver.driver import CuttingRun
from solver.outputs import build_result
scene_path, eps, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
scene = solver.load_scene(json.load(open(scene_path)), tier='draft')
run = CuttingRun(scene)
run.opts[st.O_ART_STRESS] = eps
run.warm_up(); run.advance_to_end(None)
r = build_result(scene, run.state_dict(), run.geometry(), run.record()).to_dict()
json.dump(r, open(out, 'w'), default=str)
e = r['energy']; tw = e['tool_work_j_per_mm']
print(scene_path, eps, r['forces']['fc_n'], r['chip']['thickness_mm'], 'unacc %', 100*e['unaccounted_internal_j_per_mm']/tw, 'plastic', e['plastic_work_j_per_mm'], 'tool', tw, flush=True)
