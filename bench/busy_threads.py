"""A 2-thread cut while another process keeps a core busy (issue #7; solver/threads.py).

    python bench/busy_threads.py [--ppc 30] [--length-mm 0.05] [--chunks 8] [--json]

The default Ti6Al4V scene at `--ppc` over a short cut (12 960 particles by default), its first
`--chunks` chunks of the driver's loop (`CuttingRun`, each chunk ≈ 1 % of the cut, the gauge
read before each), four ways:
on two threads with the machine idle; on two threads beside a busy-loop process, with the load
gauge (Kerf's default) and with the gauge disabled (the threads fixed at two, every chunk); and
on one thread beside the busy loop. Printed: wall time and PU/s of each (compile and set-up
excluded), and the gauge's readings that gave one thread. A benchmark: it prints figures, it never fails on time.
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import solver  # noqa: E402
from solver import chunk as ch  # noqa: E402
from solver import threads  # noqa: E402
from solver.driver import CHUNKS, CuttingRun  # noqa: E402


def cut(ppc: int, length_mm: float, chunks: int, n_threads: int, gauge: bool) -> dict:
    scene = solver.apply_parameters(
        dict(solver.DEFAULT_SCENE), {"resolution.particles_per_chip": ppc, "physics.freeze": False}
    )
    scene["cut"]["length_mm"] = length_mm
    run = CuttingRun(solver.load_scene(scene, max_particles=2_000_000))
    run.use_threads(n_threads)
    if not gauge:
        run.gauge.threads_now = lambda: run.gauge.wanted
    run.warm_up()
    run._reorder()
    t0 = time.perf_counter()
    steps0 = run.clock[ch.C_STEP]
    for k in range(1, chunks + 1):
        t_stop = run.t_end * k / CHUNKS
        while run.clock[ch.C_T] < t_stop:
            n_done, why = run._chunk(t_stop)
            run._check(why)
        run._reorder()
    wall = time.perf_counter() - t0
    steps = int(run.clock[ch.C_STEP] - steps0)
    n = run.state.shape[1]
    return {
        "particles": n, "steps": steps, "wall_s": wall, "pu_per_s": n * steps / wall,
        "threads": run.gauge.wanted, "threads_reduced_readings": run.gauge.reduced_readings,
    }  # fmt: skip


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ppc", type=int, default=30)
    ap.add_argument("--length-mm", type=float, default=0.05)
    ap.add_argument("--chunks", type=int, default=8)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    out = sys.stderr if a.json else sys.stdout
    c = (a.ppc, a.length_mm, a.chunks)
    rows = {"idle, 2 threads, gauge": cut(*c, 2, True)}
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.5)
        rows["busy, 2 threads, gauge"] = cut(*c, 2, True)
        rows["busy, 2 threads, no gauge"] = cut(*c, 2, False)
        rows["busy, 1 thread"] = cut(*c, 1, True)
    finally:
        hog.kill()
        hog.wait()
    for name, r in rows.items():
        print(
            f"{name:28s} {r['particles']} particles {r['steps']} steps {r['wall_s']:7.2f} s "
            f"{r['pu_per_s']:.3e} PU/s  one-thread readings {r['threads_reduced_readings']}",
            file=out,
        )
    res = {
        "runs": rows,
        "machine": platform.node(),
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": " ".join(["python", "bench/busy_threads.py", *(argv or sys.argv[1:])]),
        "omp_wait_policy": threads.WAIT_POLICY,
    }
    if a.json:
        print(json.dumps(res))
    return res


if __name__ == "__main__":
    main()
