import json, sys
sys.path.insert(0, '/tmp/as-proto'); sys.path.insert(0, '/tmp/as-proto/bench')
import particle_diagnostics as pd
from solver import step as st
from solver.driver import CuttingRun
eps, smooth = float(sys.argv[1]), float(sys.argv[2])
def patched(scene):
    r = CuttingRun(scene)
    r.opts[st.O_ART_STRESS] = eps
    r.opts[st.O_AS_SMOOTH] = smooth
    return r
pd.CuttingRun = patched
for p in sys.argv[3:]:
    d = pd.measure(p, 'draft'); d['eps'] = eps; d['smooth'] = smooth
    print(json.dumps(d), flush=True)
