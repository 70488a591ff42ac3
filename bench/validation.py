"""Validation against published cutting data (physics.md §8; docs/validation.md).

    python bench/validation.py run [CASE ...] [--tier draft|standard|fine] [--jobs N] [--seeds N]
                                   [--skip-done]
    python bench/validation.py table [--markdown docs/validation.md]
    python bench/validation.py list

`run` writes each case's scene to `<out>/<case>-<tier>.scene.json` and runs it as its own
process, ``nice -n 19 kerf simulate SCENE --tier TIER --json --out <out>/<case>-<tier>/``
(stdout → `stdout.json`, progress → `stderr.log`), `--jobs` at a time. Cases are given by
name or by group (`a2024`, `a2024-noreinit`, `ti-feed`, `ti-rake`, `all`); with no case, `a2024-800`.
`--seeds N` runs each case N times, seed k with `resolution.lattice_seed` k (the lattice
jittered by ≤ 1e-3 dx, solver/workpiece.py; seed 0 is the lattice as built) into
`<case>-<tier>-seed<k>/` (seed 0: `<case>-<tier>/`): a cut is weakly chaotic and one run is
one sample of its scatter. `--skip-done` leaves out the runs whose directory holds a result.
`table` reads every finished run under `<out>` and prints the table: F_c (N, N/mm) against
the measurement, F_t, chip thickness and compression ratio, Ra, wall time, whether the force
window is settled; for a case run with several seeds, the mean, standard deviation and range of
F_c and the mean's error against the measurement; and the Ti6Al4V trends (least-squares F_c = a + b·h_uc with R², and Ra
against rake). With `--markdown FILE` the tables replace the text between the
``<!-- validation:begin -->`` / ``<!-- validation:end -->`` markers in FILE.

Nothing here is calibrated: the scenes are physics.md §8 as printed with the cards as
shipped; only cut length (for a settled force window) and, for Ti6Al4V, the cutting speed
(for cost) are chosen, and they are stated in the table.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import os
import platform
import subprocess
import time
from pathlib import Path

from scipy.stats import t as student_t
from scipy.stats import ttest_ind as student_ttest

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUT = ROOT / "bench" / "results" / "validation"
KERF = ROOT / ".venv" / "bin" / "kerf"
BEGIN, END = "<!-- validation:begin -->", "<!-- validation:end -->"

# physics.md §8: A2024-T351 dry orthogonal cutting. Cut length 1.6 mm = 4 h_uc: the force
# window (solver/outputs/forces.py) starts after 3 h_uc of travel, so the last 0.4 mm
# (1 h_uc, 25 % of the cut) is the steady window; a 1 mm cut would not be settled.
A2024 = {
    "material": "A2024T351-JC",
    "tool": {"rake_deg": 17.5, "edge_radius_um": 20},
    "cut": {"uncut_chip_thickness_mm": 0.4, "width_mm": 4, "length_mm": 1.6},
    "friction": 0.17,
}
A2024_MEASURED_N = {200: 996.0, 400: 990.0, 800: 987.0}
A2024_LSDYNA_N = {200: 916.0, 400: 906.0, 800: 915.0}

# Ti6Al4V, default card (Ti6Al4V-TANH-Niu2019), default μ 0.3, edge radius 20 µm, width 1 mm.
# Trend cases, no measured value here. Speed 600 m/min (default 120) to make the draft runs
# affordable on a loaded 2-core machine; cut length 5 h_uc so the window (from 3 h_uc) holds
# the last 40 % of the cut. The roughness study reports Ra changing little with speed.
TI_SPEED = 600


def _ti(h_uc: float, rake: float) -> dict:
    return {
        "material": "Ti6Al4V-TANH-Niu2019",
        "tool": {"rake_deg": rake},
        "cut": {
            "speed_m_min": TI_SPEED,
            "uncut_chip_thickness_mm": h_uc,
            "length_mm": round(5 * h_uc, 4),
        },
    }


def _a2024(v: int) -> dict:
    scene = json.loads(json.dumps(A2024))
    scene["cut"]["speed_m_min"] = v
    return scene


CASES: dict[str, dict] = {
    **{
        f"a2024-{v}": {
            "scene": _a2024(v),
            "measured_n": A2024_MEASURED_N[v],
            "lsdyna_n": A2024_LSDYNA_N[v],
            "group": "a2024",
        }
        for v in (800, 400, 200)
    },
    # the same scenes without the periodic density re-initialisation (physics.density_reinit_
    # interval 0): the control that shows whether a force depends on the re-initialisation
    # count per unit of travel (docs/validation.md, "Density re-initialisation")
    **{
        f"a2024-{v}-noreinit": {
            "scene": {**_a2024(v), "physics": {"density_reinit_interval": 0}},
            "measured_n": A2024_MEASURED_N[v],
            "lsdyna_n": A2024_LSDYNA_N[v],
            "group": "a2024-noreinit",
        }
        for v in (800, 400, 200)
    },
    "ti-h0.05-r0": {"scene": _ti(0.05, 0), "group": "ti-feed"},
    "ti-h0.10-r0": {"scene": _ti(0.10, 0), "group": "ti-feed ti-rake"},
    "ti-h0.15-r0": {"scene": _ti(0.15, 0), "group": "ti-feed"},
    "ti-h0.10-r7": {"scene": _ti(0.10, 7), "group": "ti-rake"},
    "ti-h0.10-r15": {"scene": _ti(0.10, 15), "group": "ti-rake"},
}


def machine() -> str:
    model = platform.processor() or platform.machine()
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
            if line.startswith("Model name"):
                model = line.split(":", 1)[1].strip()
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores"


def expand(names: list[str]) -> list[str]:
    out: list[str] = []
    for name in names or ["a2024-800"]:
        if name in CASES:
            picked = [name]
        elif name == "all":
            picked = list(CASES)
        else:
            picked = [c for c, spec in CASES.items() if name in spec["group"].split()]
        if not picked:
            raise SystemExit(f"unknown case or group {name!r}; see `list`")
        out += [c for c in picked if c not in out]
    return out


def run_name(case: str, tier: str, seed: int = 0) -> str:
    return f"{case}-{tier}" if seed == 0 else f"{case}-{tier}-seed{seed}"


def case_scene(case: str, seed: int = 0, overrides: dict | None = None) -> dict:
    """The case's scene, seed k's lattice, and `overrides` ({"physics.x": value}, dotted
    scene paths, for a run that tries a switch: `run --set`)."""
    from solver import apply_parameters  # (an unknown path is the scene's SceneError)

    parameters = dict(overrides or {})
    if seed:
        parameters["resolution.lattice_seed"] = seed
    return apply_parameters(CASES[case]["scene"], parameters)


def parse_overrides(items: list[str]) -> dict:
    """`KEY=VALUE` pairs, VALUE as JSON (true, 0.3, "off"), else as a string."""
    out = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise SystemExit(f"--set {item!r}: expected KEY=VALUE, e.g. physics.xsph=false")
        try:
            out[key] = json.loads(text)
        except json.JSONDecodeError:
            out[key] = text
    return out


def command(name: str, tier: str, out: Path) -> list[str]:
    def rel(path: Path) -> str:
        path = path.resolve()
        return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)

    return [
        "nice",
        "-n",
        "19",
        rel(KERF),
        "simulate",
        rel(out / f"{name}.scene.json"),
        "--tier",
        tier,
        "--json",
        "--out",
        rel(out / name),
    ]


def finished(run_dir: Path) -> bool:
    """A run directory whose stdout.json already ends in a result."""
    path = run_dir / "stdout.json"
    text = path.read_text().strip() if path.exists() else ""
    return bool(text) and "forces" in json.loads(text.splitlines()[-1])


def run(
    cases: list[str], tier: str, out: Path, jobs: int, seeds: int = 1, skip_done: bool = False,
    overrides: dict | None = None,
) -> None:  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    pending = [(case, seed) for seed in range(seeds) for case in cases]
    if skip_done:
        pending = [(c, k) for c, k in pending if not finished(out / run_name(c, tier, k))]
    active: list[tuple[str, subprocess.Popen, float]] = []
    while pending or active:
        while pending and len(active) < jobs:
            case, seed = pending.pop(0)
            name = run_name(case, tier, seed)
            run_dir = out / name
            run_dir.mkdir(parents=True, exist_ok=True)
            (out / f"{name}.scene.json").write_text(
                json.dumps(case_scene(case, seed, overrides), indent=1) + "\n"
            )
            argv = command(name, tier, out)
            meta = {
                "case": case,
                "tier": tier,
                "seed": seed,
                "overrides": overrides or {},
                "command": " ".join(argv),
                "machine": machine(),
                "started_utc": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
            }
            (run_dir / "meta.json").write_text(json.dumps(meta, indent=1) + "\n")
            with open(run_dir / "stdout.json", "w") as so, open(run_dir / "stderr.log", "w") as se:
                proc = subprocess.Popen(argv, stdout=so, stderr=se, cwd=ROOT)
            print(f"started {name} ({tier}): {meta['command']}", flush=True)
            active.append((name, proc, time.perf_counter()))
        time.sleep(2.0)
        for item in list(active):
            case, proc, t0 = item
            if proc.poll() is not None:
                active.remove(item)
                print(f"{case}: exit {proc.returncode} after {time.perf_counter() - t0:.0f} s")


def load_runs(out: Path) -> list[dict]:
    """Every run directory under `out` with its result (None while running or failed)."""
    runs = []
    for run_dir in sorted(p for p in out.iterdir() if p.is_dir()):
        meta_path = run_dir / "meta.json"
        meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
        stem, seed = run_dir.name, 0
        head, _, tail = stem.rpartition("-seed")
        if head and tail.isdigit():
            stem, seed = head, int(tail)
        case, _, tier = stem.rpartition("-")
        case = case.replace("a2024-v", "a2024-")  # the first A2024 runs, started by hand
        if case not in CASES:
            continue
        result = None
        text = (
            (run_dir / "stdout.json").read_text().strip()
            if (run_dir / "stdout.json").exists()
            else ""
        )
        if text:
            result = json.loads(text.splitlines()[-1])
        progress = ""
        if (run_dir / "stderr.log").exists():
            lines = [ln for ln in (run_dir / "stderr.log").read_text().splitlines() if "%" in ln]
            progress = lines[-1].strip() if lines else ""
        # the scene as run (a `run --set` override, e.g. the speed, differs from the case's)
        scene_path = run_dir.parent / f"{run_dir.name}.scene.json"
        scene = json.loads(scene_path.read_text()) if scene_path.exists() else None
        runs.append(
            {
                "case": case,
                "tier": tier,
                "seed": seed,
                "scene": scene or CASES[case]["scene"],
                "meta": meta,
                "result": result,
                "progress": progress,
                "dir": run_dir,
            }
        )
    seen = {r["case"] for r in runs}
    for case in CASES:
        if case not in seen:
            runs.append(
                {
                    "case": case,
                    "tier": "—",
                    "seed": 0,
                    "scene": CASES[case]["scene"],
                    "meta": {},
                    "result": None,
                    "progress": "",
                }
            )
    order = list(CASES)
    return sorted(runs, key=lambda r: (order.index(r["case"]), r["tier"], r["seed"]))


def window_drift_pct(run_dir: Path, window: list) -> float | None:
    """(mean F_c over the window's second half − over its first half) / window mean, in %."""
    path = run_dir / "forces.csv"
    if not path.exists() or window[0] is None:
        return None
    rows = [ln.split(",") for ln in path.read_text().splitlines()[1:] if ln.strip()]
    t = [float(r[0]) for r in rows]
    fc = [float(r[1]) for r in rows]
    t0, t1 = window
    mid = 0.5 * (t0 + t1)
    first = [f for a, f in zip(t, fc, strict=True) if t0 <= a < mid and math.isfinite(f)]
    second = [f for a, f in zip(t, fc, strict=True) if mid <= a <= t1 and math.isfinite(f)]
    if not first or not second:
        return None
    mean = (sum(first) + sum(second)) / (len(first) + len(second))
    return 100.0 * (sum(second) / len(second) - sum(first) / len(first)) / mean


def ra_reevaluated(run_dir: Path, h_uc_mm: float) -> tuple[float | None, int]:
    """(ISO 4287 Ra in µm, points dropped) of `surface.csv` without points lying more than
    h_uc below the nominal line. Before commit 9407f86 the profile took the highest
    *free-surface-flagged* particle of each bin, and the flag also marks the workpiece's
    bottom row, so a bin whose top particle was not flagged reported the bottom row
    (y ≈ −(H − dx) relative to the cut line); this drops those points and refits the
    least-squares mean line. For runs after that commit nothing is dropped."""
    path = run_dir / "surface.csv"
    if not path.exists():
        return None, 0
    rows = [ln.split(",") for ln in path.read_text().splitlines()[1:] if ln.strip()]
    pts = [(float(r[0]), float(r[1])) for r in rows]
    kept = [(x, z) for x, z in pts if z >= -1000.0 * h_uc_mm]
    if len(kept) < 2:
        return None, len(pts) - len(kept)
    x = [a for a, _ in kept]
    z = [b for _, b in kept]
    fit = linear_fit(x, z)
    ra = sum(abs(b - (fit["intercept"] + fit["slope"] * a)) for a, b in kept) / len(kept)
    return ra, len(pts) - len(kept)


def _f(v, spec=".3g") -> str:
    return "—" if v is None else format(v, spec)


def _done(r: dict) -> bool:
    return r["result"] is not None and "forces" in r["result"]


def table_rows(runs: list[dict]) -> list[list[str]]:
    rows = []
    for r in runs:
        spec, res, scene = CASES[r["case"]], r["result"], r["scene"]
        cut = scene["cut"]
        label = [
            r["case"] + (f" (seed {r['seed']})" if r["seed"] else ""),
            r["tier"],
            f"{cut['speed_m_min']}",
            f"{cut['uncut_chip_thickness_mm']}",
            f"{scene['tool']['rake_deg']}",
            f"{cut['length_mm']}",
        ]
        if not _done(r):
            status = res.get("status") if res else "not finished"
            if not r["meta"] and not r["progress"]:
                status = "not run"
            rows.append(
                label
                + [f"**{status}**" + (f" ({r['progress']})" if r["progress"] else "")]
                + [""] * 10
            )
            continue
        f, c, s, h = res["forces"], res["chip"], res["surface"], res["health"]
        meas = spec.get("measured_n")
        err = "—"
        if meas is not None and f["fc_n"] is not None:
            err = f"**{100.0 * (f['fc_n'] - meas) / meas:+.1f} %** (meas. {meas:.0f} N)"
            ref = spec.get("lsdyna_n")
            if ref is not None:
                err += f"; vs LS-DYNA SPH {ref:.0f} N: {100.0 * (f['fc_n'] - ref) / ref:+.1f} %"
        rows.append(
            label
            + [
                f"{_f(f['fc_n'], '.1f')}",
                f"{_f(f['fc_n_per_mm'], '.1f')} ± {_f(f['fc_std_n_per_mm'], '.1f')}",
                err,
                f"{_f(f['ft_n_per_mm'], '.1f')}",
                ("yes" if f.get("settled") else "**no**")
                + f" ({f.get('samples_in_window')} samples, drift "
                + f"{_f(window_drift_pct(r['dir'], f['steady_window_s']), '+.1f')} %)",
                f"{_f(c['thickness_mm'], '.3f')}",
                f"{_f(c['compression_ratio'], '.2f')}",
                f"{_f(s['ra_um'], '.2f')}",
                "{} ({} dropped)".format(
                    _f(ra_reevaluated(r["dir"], cut["uncut_chip_thickness_mm"])[0], ".2f"),
                    ra_reevaluated(r["dir"], cut["uncut_chip_thickness_mm"])[1],
                ),
                f"{_f(res['energy']['balance_error_pct'], '.1f')}",
                f"{_f(h['wall_s'], '.0f')}",
            ]
        )
    return rows


HEADER = [
    "case",
    "tier",
    "v_c m/min",
    "h_uc mm",
    "rake °",
    "cut mm",
    "F_c N",
    "F_c N/mm (± std)",
    "error vs measured",
    "F_t N/mm",
    "settled (window drift)",
    "chip mm",
    "λ_h",
    "Ra µm (solver)",
    "Ra µm (re-evaluated)",
    "energy err %",
    "wall s",
]


def linear_fit(x: list[float], y: list[float]) -> dict:
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y, strict=True))
    slope = sxy / sxx
    intercept = my - slope * mx
    ss_res = sum((b - (intercept + slope * a)) ** 2 for a, b in zip(x, y, strict=True))
    ss_tot = sum((b - my) ** 2 for b in y)
    return {
        "slope": slope,
        "intercept": intercept,
        "r2": 1.0 - ss_res / ss_tot if ss_tot > 0 else math.nan,
    }


def trends(runs: list[dict]) -> list[str]:
    lines = []
    by = {(r["case"], r["tier"]): r for r in runs if _done(r) and r["seed"] == 0}
    for tier in sorted({r["tier"] for r in runs}):
        feed = [by.get((c, tier)) for c in ("ti-h0.05-r0", "ti-h0.10-r0", "ti-h0.15-r0")]
        feed = [r for r in feed if r is not None]
        if len(feed) >= 2:
            x = [r["scene"]["cut"]["uncut_chip_thickness_mm"] for r in feed]
            y = [r["result"]["forces"]["fc_n_per_mm"] for r in feed]
            pts = ", ".join(f"{a} mm → {b:.1f} N/mm" for a, b in zip(x, y, strict=True))
            if len(feed) >= 3:
                fit = linear_fit(x, y)
                lines.append(
                    f"- Ti6Al4V {tier}, F_c against h_uc (rake 0°): {pts}. Least squares "
                    f"F_c = {fit['intercept']:.1f} + {fit['slope']:.0f}·h_uc N/mm (h_uc in mm), "
                    f"R² = {fit['r2']:.4f}; intercept {fit['intercept']:.1f} N/mm = "
                    f"{100 * fit['intercept'] / y[-1]:.0f} % of F_c at {x[-1]} mm."
                )
            else:
                lines.append(f"- Ti6Al4V {tier}, F_c against h_uc: only {pts} (no fit).")
        rake = [by.get((c, tier)) for c in ("ti-h0.10-r0", "ti-h0.10-r7", "ti-h0.10-r15")]
        rake = [r for r in rake if r is not None]
        if len(rake) >= 2:
            pts = [
                (
                    r["scene"]["tool"]["rake_deg"],
                    ra_reevaluated(r["dir"], 0.1)[0],
                )
                for r in rake
            ]
            ra = [b for _, b in pts if b is not None]
            falling = len(ra) == len(pts) and all(b < a for a, b in zip(ra, ra[1:], strict=False))
            lines.append(
                f"- Ti6Al4V {tier}, Ra (re-evaluated) against rake (h_uc 0.1 mm): "
                + ", ".join(f"{a}° → {_f(b, '.2f')} µm" for a, b in pts)
                + f": {'falls monotonically' if falling else 'does **not** fall monotonically'} "
                "with rake."
            )
    return lines


def _mean_sd(values: list[float]) -> tuple[float, float]:
    n = len(values)
    mean = sum(values) / n
    return mean, math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1)) if n > 1 else math.nan


def by_case_tier(runs: list[dict]) -> dict[tuple[str, str], list[dict]]:
    """The finished runs grouped by (case, tier), seeds in order."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in runs:
        if _done(r):
            groups.setdefault((r["case"], r["tier"]), []).append(r)
    return groups


def seed_trends(runs: list[dict]) -> list[str]:
    """The Ti6Al4V trends on the means over the seeds, where a case has two or more: F_c
    against h_uc (least squares on the means) and Ra against rake (means ± sd, and Welch's
    t-test of the lowest against the highest rake: is the difference beyond the scatter?)."""
    lines = []
    groups = by_case_tier(runs)
    for tier in sorted({t for _, t in groups}):
        feed = [groups.get((c, tier), []) for c in ("ti-h0.05-r0", "ti-h0.10-r0", "ti-h0.15-r0")]
        if len(feed) == 3 and all(len(g) >= 2 for g in feed):
            x = [g[0]["scene"]["cut"]["uncut_chip_thickness_mm"] for g in feed]
            stats = [_mean_sd([r["result"]["forces"]["fc_n_per_mm"] for r in g]) for g in feed]
            fit = linear_fit(x, [m for m, _ in stats])
            pts = ", ".join(
                f"{a} mm → {m:.1f} ± {sd:.1f} N/mm ({len(g)} seeds)"
                for a, (m, sd), g in zip(x, stats, feed, strict=True)
            )
            lines.append(
                f"- Ti6Al4V {tier}, mean F_c over the seeds against h_uc (rake 0°): {pts}. Least "
                f"squares F_c = {fit['intercept']:.1f} + {fit['slope']:.0f}·h_uc N/mm, "
                f"R² = {fit['r2']:.4f}."
            )
        rake = [groups.get((c, tier), []) for c in ("ti-h0.10-r0", "ti-h0.10-r7", "ti-h0.10-r15")]
        if len(rake) == 3 and all(len(g) >= 2 for g in rake):
            ra = [[ra_reevaluated(r["dir"], 0.1)[0] for r in g] for g in rake]
            if any(v is None for g in ra for v in g):
                continue
            stats = [_mean_sd(g) for g in ra]
            means = [m for m, _ in stats]
            falling = all(b < a for a, b in zip(means, means[1:], strict=False))
            p_value = float(student_ttest(ra[0], ra[-1], equal_var=False).pvalue)
            pts = ", ".join(
                f"{g[0]['scene']['tool']['rake_deg']}° → {m:.2f} ± {sd:.2f} µm ({len(g)} seeds)"
                for (m, sd), g in zip(stats, rake, strict=True)
            )
            lines.append(
                f"- Ti6Al4V {tier}, mean Ra (re-evaluated) over the seeds against rake (h_uc "
                f"0.1 mm): {pts}: the means {'fall' if falling else 'do **not** fall'} "
                f"monotonically; lowest vs highest rake, Welch's t-test p = {p_value:.3f}."
            )
    return lines


def scatter(runs: list[dict]) -> list[dict]:
    """Per (case, tier) finished with two or more seeds: F_c in N over the seeds — mean,
    sample standard deviation, range, the 95 % Student-t interval of the mean — and the
    mean's error against the measurement."""
    out = []
    for (case, tier), runs_of_case in by_case_tier(runs).items():
        group = [r for r in runs_of_case if r["result"]["forces"]["fc_n"] is not None]
        if len(group) < 2:
            continue
        fc = [r["result"]["forces"]["fc_n"] for r in group]
        ra = [r["result"]["surface"]["ra_um"] for r in group]
        n = len(fc)
        mean, sd = _mean_sd(fc)
        half = float(student_t.ppf(0.975, n - 1)) * sd / math.sqrt(n)  # 95 % interval of the mean
        meas = CASES[case].get("measured_n")
        out.append(
            {
                "case": case,
                "tier": tier,
                "seeds": sorted(r["seed"] for r in group),
                "fc_n": fc,
                "mean_n": mean,
                "sd_n": sd,
                "min_n": min(fc),
                "max_n": max(fc),
                "measured_n": meas,
                "mean_ci95_n": [mean - half, mean + half],
                "ra_um": ra,
                "ra_mean_sd_um": list(_mean_sd(ra)) if None not in ra else None,
                "mean_error_pct": None if meas is None else 100.0 * (mean - meas) / meas,
                "mean_ci95_error_pct": None
                if meas is None
                else [100.0 * (mean - half - meas) / meas, 100.0 * (mean + half - meas) / meas],
                "error_range_pct": None
                if meas is None
                else [100.0 * (min(fc) - meas) / meas, 100.0 * (max(fc) - meas) / meas],
            }
        )
    return out


SCATTER_HEADER = [
    "case",
    "tier",
    "seeds",
    "F_c N per seed",
    "mean ± sd N",
    "mean vs measured (95 % interval of the mean)",
    "range vs measured",
    "Ra µm mean ± sd",
]


def scatter_rows(runs: list[dict]) -> list[list[str]]:
    rows = []
    for g in scatter(runs):
        err = (
            "—"
            if g["mean_error_pct"] is None
            else "**{:+.1f} %** ({:+.1f} … {:+.1f} %)".format(
                g["mean_error_pct"], *g["mean_ci95_error_pct"]
            )
        )
        rng = (
            "—"
            if g["error_range_pct"] is None
            else "{:+.1f} … {:+.1f} %".format(*g["error_range_pct"])
        )
        rows.append(
            [
                g["case"],
                g["tier"],
                f"{len(g['seeds'])} ({', '.join(map(str, g['seeds']))})",
                " / ".join(f"{v:.1f}" for v in g["fc_n"]),
                f"{g['mean_n']:.1f} ± {g['sd_n']:.1f}",
                err,
                rng,
                "—"
                if g["ra_mean_sd_um"] is None
                else "{:.2f} ± {:.2f}".format(*g["ra_mean_sd_um"]),
            ]
        )
    return rows


def _seed_label(r: dict) -> str:
    return f", seed {r['seed']}" if r["seed"] else ""


def markdown(runs: list[dict]) -> str:
    rows = table_rows(runs)
    out = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    out += ["| " + " | ".join(row) + " |" for row in rows]
    spread = scatter_rows(runs)
    if spread:
        out += ["", "Over the seeds (lattice jittered by ≤ 1e-3 dx, seed 0 as built):", ""]
        out += ["| " + " | ".join(SCATTER_HEADER) + " |", "|" + "---|" * len(SCATTER_HEADER)]
        out += ["| " + " | ".join(row) + " |" for row in spread]
    out += ["", *trends(runs), *seed_trends(runs), ""]
    cmds = [
        f"- `{r['case']}` ({r['tier']}{_seed_label(r)}): `{r['meta'].get('command', '?').replace(str(ROOT) + '/', '')}` — started "
        f"{r['meta'].get('started_utc', '?')} on {r['meta'].get('machine', '?')}"
        + (f"; {r['meta']['note']}" if r["meta"].get("note") else "")
        for r in runs
        if r["meta"]
    ]
    out += ["Commands (each run in its own process):", "", *cmds, ""]
    return "\n".join(out)


def write_markdown(path: Path, text: str) -> None:
    doc = path.read_text() if path.exists() else f"{BEGIN}\n{END}\n"
    if BEGIN not in doc or END not in doc:
        doc += f"\n{BEGIN}\n{END}\n"
    head, rest = doc.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    path.write_text(f"{head}{BEGIN}\n{text}\n{END}{tail}")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    pr = sub.add_parser("run", help="run cases")
    pr.add_argument("cases", nargs="*", help="case names or groups: a2024, ti-feed, ti-rake, all")
    pr.add_argument("--tier", default="draft", choices=["draft", "standard", "fine"])
    pr.add_argument("--jobs", type=int, default=1)
    pr.add_argument("--seeds", type=int, default=1, help="runs per case, lattice seeds 0..N−1")
    pr.add_argument("--skip-done", action="store_true", help="leave out runs already finished")
    pr.add_argument("--out", type=Path, default=DEFAULT_OUT)
    pr.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE",
        help="scene override for every run, e.g. physics.artificial_stress_smoothing=true",
    )  # fmt: skip
    pt = sub.add_parser("table", help="tabulate finished runs")
    pt.add_argument("--out", type=Path, default=DEFAULT_OUT)
    pt.add_argument("--markdown", type=Path, default=None)
    sub.add_parser("list", help="list cases")
    args = p.parse_args(argv)
    if args.cmd == "list":
        for name, spec in CASES.items():
            print(f"{name:14s} [{spec['group']}] {json.dumps(spec['scene'])}")
        return 0
    if args.cmd == "run":
        if args.seeds < 1:
            raise SystemExit("--seeds must be at least 1")
        sets = parse_overrides(args.set)
        run(expand(args.cases), args.tier, args.out, args.jobs, args.seeds, args.skip_done, sets)
        return 0
    runs = load_runs(args.out)
    text = markdown(runs)
    print(text)
    if args.markdown:
        write_markdown(args.markdown, text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
