"""The stability suite at bench size (physics.md §7; docs/stability.md).

    python bench/stability.py [--ppc 4] [--length-mm 0.05] [--only a,b] [--out bench/results]

Runs every scene of `solver.stability_suite.SCENES` (refused ones first, `speed_10` last: it
needs 12x the steps), prints one line per scene and rewrites
`<out>/stability.json` after each scene, so a run stopped part way keeps what it measured.
Benchmarks print figures; they never pass or fail on time.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from solver.json_safe import json_safe  # noqa: E402
from solver.stability_suite import ENERGY_BOUND_PCT, SCENES, classify, scene_for  # noqa: E402

LAST = ("speed_10",)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ppc", type=int, default=4)
    ap.add_argument("--length-mm", type=float, default=0.05)
    ap.add_argument("--only", default="")
    ap.add_argument("--out", default="bench/results")
    a = ap.parse_args()
    size = {"resolution.particles_per_chip": a.ppc, "cut.length_mm": a.length_mm}
    if a.only:  # in the order given
        refused_first = [n for n in a.only.split(",") if n in SCENES]
    else:
        refused_first = sorted(
            SCENES,
            key=lambda n: (
                n in LAST,
                "ppc_3" != n
                and n not in ("rake_minus35", "speed_0_5", "ti_damage_on", "a2024_conduction"),
            ),
        )
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    body = {
        "command": " ".join(["python", *sys.argv]),
        "started_utc": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "load_average_at_start": os.getloadavg()[0],
        "energy_bound_pct": ENERGY_BOUND_PCT,
        "size": size,
        "scenes": [],
    }
    for name in refused_first:
        scene = scene_for(name, size=size)
        if name == "ppc_3":
            scene["resolution"]["particles_per_chip"] = 3
        t0 = time.perf_counter()
        o = classify(name, scene).to_dict()
        o["total_s"] = time.perf_counter() - t0
        o["probes"] = SCENES[name][1]
        body["scenes"].append(o)
        print(
            f"{name:<20} {o['outcome']:<10} E {o['energy_error_pct']}  dt "
            f"[{o['dt_min_s']}, {o['dt_max_s']}]  wall {o['wall_s']}  {o['reason'] or ''}",
            flush=True,
        )
        (out / "stability.json").write_text(json.dumps(json_safe(body), indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
