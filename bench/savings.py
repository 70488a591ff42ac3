"""What leaving work out saves (issue #6): particle freezing end to end, and the cost of each
physics switch per step.

    python bench/savings.py [--tier draft] [--scene default|a2024] [--seeds N]
                            [--first-seed 0] [--arms on,off[,nudged]] [--merge F.json ...]
                            [--switch-ppc 30] [--steps 200] [--rounds 1] [--advance 50]
                            [--same-state] [--json] [--only freeze|switches]

Freezing: the scene (`default`: the default Ti6Al4V scene; `a2024`: the physics.md §8 A2024
case at 800 m/min) at `--tier`, run whole with freezing on and off, each `--seeds` times: seed
0 is the lattice as built, seed k > 0 the scene's `resolution.lattice_seed` k (the lattice
jittered by ≤ 1e-3 dx, solver/workpiece.py). The
jitter, far below the resolution, gives the run-to-run scatter of F_c, F_t and Ra (a chip can
be a chaotic flow: the segmented Ti6Al4V chip is), against which the freezing difference is
judged: the difference of the means, with the scatter (sample std) of each ensemble. Printed:
F_c, F_t, Ra, wall time, frozen share of particle-steps, and the differences. A run that stops
with a diagnosis is reported as such and left out of the means.

A chip flow amplifies any change, however small (on the default Ti6Al4V draft cut a 1e-12 dx
nudge of the lattice moves F_c by 0.2 %, F_t 0.6 %, the chip thickness 2 %), and the seeds'
scatter (±8 % in F_c) hides a systematic difference of a few per cent: so each seed is also
compared in pairs. `--arms on,off,nudged` adds a third run per seed, freezing off with every
free particle displaced by ±NUDGE_DX · dx (1e-12 dx: a few dozen roundings of a coordinate,
what a reordered sum does to a run); per seed the paired difference on − off is set beside
nudged − off, and the mean absolute paired difference of each arm is printed. If freezing's
is no larger than the nudge's, freezing changes the result no more than rounding does.
`--first-seed S` runs seeds S … S + N − 1 (to share the seeds between processes);
`--merge A.json B.json …` reads the runs of earlier `--json` outputs and prints the summary of
them all (nothing is run).

Switches: the same scene at `--switch-ppc` timed for `--steps` steps (bench/cutting.py's
timer) with each switch in turn: the default (adiabatic, no damage, artificial stress, XSPH)
and with thermal off, artificial stress off, XSPH off; damage off and on with the A2024 card
(the only card with failure constants D1..D5). A switch that is off
allocates nothing and runs no kernel for it (physics.md), so the PU/s difference is its cost.
Each run is first advanced `--advance` steps (50: at contact; more: into the cut, where the
plastic and tensile branches are taken). `--rounds R` > 1: every run is built first, then
timed once per round, the order rotated every round, and each switch's PU/s relative to the
default's *in the same round* is kept — its median over the rounds is the switch's saving,
free of the ±15 % by which the host moves a timing from one minute to the next.

`--same-state`: the switches that are entries of the step's options array (thermal off,
artificial stress off, its smoothing off, XSPH off; `SAME_STATE`) timed from *one* state:
the default run, advanced, is copied (`snapshot`: its arrays and counters, neighbour lists
included), and every timing starts from that copy (`restore`) with the switch's option set;
the default is timed in the same rotation. Each separate run above is its own trajectory: after
`--advance` steps its chip differs from the default's (6.3 % into the default cut the run
with the artificial stress from each particle's own stress spends 2.6× the default's time in
the constitutive pass), so its PU/s holds what the switch does to the chip as well as the work
it leaves out; from one state only the work left out differs, and no switch runs long enough
to take the chip somewhere the default would not go. The run keeps the default's arrays (the
temperature array with thermal off): the timing, not the allocation, is what this measures.
"""

from __future__ import annotations

import argparse
import copy
import json
import platform
import sys
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

import solver
from solver import chunk as ch
from solver import fields as f
from solver import step as st
from solver.driver import CuttingRun

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cutting import advance_to_contact, timed_steps  # noqa: E402

SWITCHES = {
    "default": {},
    "thermal off": {"physics.thermal": "off"},
    "artificial stress off": {"physics.artificial_stress": False},
    # R from each particle's own stress (Gray 2001, the default until session 10): the saving
    # of the smoothing pass (one pass over the pairs) that the default now spends
    "artificial stress unsmoothed": {"physics.artificial_stress_smoothing": False},
    "xsph off": {"physics.xsph": False},
    # only the A2024 card has failure constants D1..D5: damage is timed on it
    "A2024 card": {"material": "A2024T351-JC"},
    "A2024 card, damage on": {"material": "A2024T351-JC", "physics.damage": True},
}

# the switches that are options of the step (solver/driver.py `options`): the scene's switch
# sets these entries and nothing else of the options array (tests/solver/test_bench_savings.py)
SAME_STATE = {
    "thermal off": {st.O_THERMAL: st.THERMAL_OFF},
    "artificial stress off": {st.O_ART_STRESS: 0.0},
    "artificial stress unsmoothed": {st.O_AS_SMOOTH: 0.0},
    "xsph off": {st.O_XSPH: 0.0},
}


def base_scene(name: str) -> dict:
    if name == "a2024":
        from validation import CASES

        return json.loads(json.dumps(CASES["a2024-800"]["scene"]))
    return dict(solver.DEFAULT_SCENE)


NUDGE_DX = 1e-12  # the `nudged` arm's displacement of each free particle, in units of dx
ARMS = ("on", "off", "nudged")


def nudge_lattice(state: np.ndarray, dx_m: float, seed: int) -> None:
    """Displace every free particle's (x, y) by uniform amounts in ±NUDGE_DX · dx, in place
    (drawn apart from the lattice seed's own jitter, solver/workpiece.py)."""
    rng = np.random.default_rng(1_000_003 + seed)
    free = state[f.FIXED] == 0.0
    for row in (f.X, f.Y):
        state[row, free] += NUDGE_DX * dx_m * rng.uniform(-1.0, 1.0, int(free.sum()))


def whole_run(
    tier: str, freeze: bool, seed: int, scene_name: str = "default", nudge: bool = False
) -> dict:
    scene = solver.apply_parameters(
        base_scene(scene_name), {"physics.freeze": freeze, "resolution.lattice_seed": seed}
    )
    scene = solver.load_scene(scene, tier=tier)
    run = CuttingRun(scene)
    from solver.errors import InstabilityError
    from solver.outputs import build_result

    if nudge:
        nudge_lattice(run.state, run.dx, seed)
    run.warm_up()
    arm = "nudged" if nudge else ("on" if freeze else "off")
    try:
        run.advance_to_end(None)
    except InstabilityError as e:
        return {"arm": arm, "freeze": freeze, "seed": seed, "diagnosis": e.diagnosis}
    r = build_result(scene, run.state_dict(), run.geometry(), run.record()).to_dict()
    return {
        "arm": arm,
        "freeze": freeze,
        "seed": seed,
        "fc_n_per_mm": r["forces"]["fc_n_per_mm"],
        "ft_n_per_mm": r["forces"]["ft_n_per_mm"],
        "ra_um": r["surface"]["ra_um"],
        "chip_mm": r["chip"]["thickness_mm"],
        "energy_error_pct": r["energy"]["balance_error_pct"],
        "wall_s": run.wall_s,  # the driver's own, compilation excluded
        "frozen_pct": r["health"]["frozen_pct"],
        "thaws": run.thaws,  # chunks a guard of the frozen particles ended (solver/freezing.py)
        "particles": r["health"]["particles"],
        "steps": r["health"]["steps"],
    }


def pct(a: float, b: float) -> float:
    return 100.0 * (a / b - 1.0)


KEYS = ("fc_n_per_mm", "ft_n_per_mm", "ra_um", "chip_mm")


def ensemble(runs: list[dict]) -> dict:
    ok = [r for r in runs if "diagnosis" not in r]
    out = {"runs": len(runs), "finished": len(ok)}
    for k in KEYS:
        v = np.array([r[k] for r in ok], dtype=float)
        out[k] = {"mean": float(v.mean()) if v.size else None,
                  "std": float(v.std(ddof=1)) if v.size > 1 else None}  # fmt: skip
    out["wall_s"] = float(np.mean([r["wall_s"] for r in ok])) if ok else None
    return out


def paired(runs: dict[str, list[dict]], arm: str) -> dict:
    """Per seed, `arm` − off in % of off (both finished), and their mean absolute value."""
    off = {r["seed"]: r for r in runs["off"] if "diagnosis" not in r}
    pairs = [
        (r, off[r["seed"]]) for r in runs.get(arm, []) if "diagnosis" not in r and r["seed"] in off
    ]
    out = {"seeds": [a["seed"] for a, _ in pairs]}
    for k in KEYS:
        d = [pct(a[k], b[k]) for a, b in pairs if a[k] is not None and b[k]]
        out[k] = {"per_seed_pct": d, "mean_abs_pct": float(np.mean(np.abs(d))) if d else None}
    return out


def freezing(
    tier: str, out, scene_name: str = "default", seeds: int = 2, first_seed: int = 0,
    arms: tuple[str, ...] = ("on", "off"),
) -> dict:  # fmt: skip
    runs: dict[str, list[dict]] = {arm: [] for arm in arms}
    for seed in range(first_seed, first_seed + seeds):
        for arm in arms:
            r = whole_run(tier, arm == "on", seed, scene_name, nudge=arm == "nudged")
            runs[arm].append(r)
            print(f"freeze {arm:6s} seed {seed}: {r}", file=out, flush=True)
    return freezing_summary(runs, out, scene_name, tier)


def freezing_summary(runs: dict[str, list[dict]], out, scene_name: str, tier: str) -> dict:
    """Means, scatter and paired differences of the runs of each arm (`freezing`, `--merge`)."""
    on, off = ensemble(runs["on"]), ensemble(runs["off"])
    diff, scatter = {}, {}
    for k in KEYS:
        a, b = on[k]["mean"], off[k]["mean"]
        diff[k] = pct(a, b) if a is not None and b else None
        sd = [e[k]["std"] for e in (on, off) if e[k]["std"] is not None]
        scatter[k] = 100.0 * max(sd) / abs(b) if sd and b else None
    saved = 100.0 * (1.0 - on["wall_s"] / off["wall_s"]) if on["wall_s"] and off["wall_s"] else None
    print(
        "freezing vs off (means), %: "
        + "  ".join(
            f"{k} {diff[k]:+.2f} (scatter ±{scatter[k]:.2f})" if diff[k] is not None and scatter[k]
            else f"{k} {diff[k]}" for k in KEYS
        )
        + (f"  time saved {saved:.1f} %" if saved is not None else ""),
        file=out,
    )  # fmt: skip
    pairs = {arm: paired(runs, arm) for arm in ("on", "nudged") if runs.get(arm)}
    for arm, p in pairs.items():
        print(
            f"paired {arm} − off, mean |Δ| %: "
            + "  ".join(
                f"{k} {p[k]['mean_abs_pct']:.3g}" if p[k]["mean_abs_pct"] is not None
                else f"{k} -" for k in KEYS
            )
            + f"  (seeds {p['seeds']})",
            file=out,
        )  # fmt: skip
    seeds = sorted({r["seed"] for arm_runs in runs.values() for r in arm_runs})
    return {"scene": scene_name, "tier": tier, "seeds": len(seeds), "seed_list": seeds,
            "runs": runs, "on": on, "off": off, "diff_pct": diff, "scatter_pct": scatter,
            "time_saved_pct": saved, "paired": pairs}  # fmt: skip


def switch_run(ppc: int, change: dict) -> CuttingRun:
    """The default scene at `ppc` with the parameters `change` (a switch), freezing off."""
    scene = solver.apply_parameters(
        dict(solver.DEFAULT_SCENE),
        {"physics.freeze": False, "resolution.particles_per_chip": ppc, **change},
    )
    return CuttingRun(solver.load_scene(scene, max_particles=2_000_000))


def switches(ppc: int, steps: int, out, rounds: int = 1, advance: int = 50) -> list[dict]:
    runs = {}
    for name, change in SWITCHES.items():
        runs[name] = switch_run(ppc, change)
        advance_to_contact(runs[name], advance)
    cut_share = {name: float(r.clock[ch.C_T] / r.t_end) for name, r in runs.items()}
    names = list(runs)
    timings = {name: [] for name in names}
    for k in range(max(1, rounds)):
        for name in names[k % len(names) :] + names[: k % len(names)]:
            timings[name].append(timed_steps(runs[name], steps))
    return switch_rows(runs, timings, cut_share, rounds, out)


def switches_same_state(ppc: int, steps: int, out, rounds: int = 1, advance: int = 50) -> list:
    """--same-state: the default run, advanced, timed with each switch of SAME_STATE in turn."""
    run = switch_run(ppc, {})
    advance_to_contact(run, advance)
    cut_share = float(run.clock[ch.C_T] / run.t_end)
    start = snapshot(run)
    names = ["default", *SAME_STATE]
    timings = {name: [] for name in names}
    for k in range(max(1, rounds)):
        for name in names[k % len(names) :] + names[: k % len(names)]:
            restore(run, start)
            set_switch(run, start[0]["opts"], name)
            timings[name].append(timed_steps(run, steps))
    restore(run, start)
    runs = dict.fromkeys(names, run)
    return switch_rows(runs, timings, dict.fromkeys(names, cut_share), rounds, out)


# not copied: the scene, the core gauge, and the neighbour search, copied apart — each chunk
# rebuilds the lists, but an erosion (resize) or an overflow (grow) during a timing changes
# their sizes, which must match the restored particle count again
NOT_COPIED = ("scene", "ns", "gauge")


def snapshot(run: CuttingRun) -> tuple[dict, dict]:
    """Copies of the run's arrays and counters and of its neighbour search's (restore)."""
    own = {k: copy.deepcopy(v) for k, v in vars(run).items() if k not in NOT_COPIED}
    return own, copy.deepcopy(vars(run.ns))


def restore(run: CuttingRun, saved: tuple[dict, dict]) -> None:
    """Put the run back to `saved` (snapshot), arrays copied into place where they still fit."""
    for obj, values in zip((run, run.ns), saved, strict=True):
        for k, v in values.items():
            now = getattr(obj, k)
            if isinstance(v, np.ndarray) and isinstance(now, np.ndarray) and now.shape == v.shape:
                np.copyto(now, v)
            else:
                setattr(obj, k, copy.deepcopy(v))


def set_switch(run: CuttingRun, default_opts: np.ndarray, name: str) -> None:
    """The run's options: the default's with the entries of switch `name` (SAME_STATE) set."""
    run.opts[:] = default_opts
    for key, value in SAME_STATE.get(name, {}).items():
        run.opts[key] = value


def switch_rows(runs: dict, timings: dict, cut_share: dict, rounds: int, out) -> list[dict]:
    """One row per switch: its median timing, and its PU/s over the default's per round."""
    names = list(runs)
    ref = [runs["default"].state.shape[1] * d / w for d, w, _ in timings["default"]]
    rows = []
    for name in names:
        run, t = runs[name], timings[name]
        n = run.state.shape[1]
        pu = [n * d / w for d, w, _ in t]
        done, wall, cpu = sorted(t, key=lambda x: x[1] / x[0])[len(t) // 2]  # the median timing
        rel = [a / b for a, b in zip(pu, ref, strict=True)]
        rows.append({"switch": name, "particles": n, "steps": done, "wall_s": wall,
                     "pu_per_s": n * done / wall, "pu_per_cpu_s": n * done / cpu,
                     "share_of_cut_at_timing": cut_share[name],
                     "timings_pu_per_s": pu, "relative_to_default": float(np.median(rel)),
                     "relative_min": min(rel), "relative_max": max(rel),
                     "temperature_array": run.temp.size, "damage_array": run.dmg.size})  # fmt: skip
        print(
            f"{name:28s} {n} particles {done} steps {wall:.2f} s {n * done / wall:.3e} PU/s "
            f"({n * done / cpu:.2e} per CPU s)  T array {run.temp.size}, D array {run.dmg.size}"
            + (
                f"  vs default {np.median(rel):.3f} ({min(rel):.3f}–{max(rel):.3f})"
                if rounds > 1 and name != "default"
                else ""
            ),
            file=out,
            flush=True,
        )
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tier", default="draft", choices=["draft", "standard", "fine"])
    ap.add_argument("--scene", default="default", choices=["default", "a2024"])
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--arms", default="on,off", help="freeze: on,off[,nudged]")
    ap.add_argument("--merge", nargs="+", type=Path, help="freeze: summarise these --json outputs")
    ap.add_argument("--switch-ppc", type=int, default=30)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=1, help="switches: timings per run, rotated")
    ap.add_argument("--advance", type=int, default=50, help="switches: steps before timing")
    ap.add_argument(
        "--same-state", action="store_true", help="switches: the options switches on one run"
    )
    ap.add_argument("--only", choices=["freeze", "switches"], default=None)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    out = sys.stderr if a.json else sys.stdout
    result = {}
    if a.only in (None, "switches") and not a.merge:
        timed = switches_same_state if a.same_state else switches
        result["switches"] = timed(a.switch_ppc, a.steps, out, a.rounds, a.advance)
        result["same_state"] = a.same_state
    arms = tuple(a.arms.split(","))
    if not {"on", "off"} <= set(arms) <= set(ARMS):
        ap.error(f"--arms: on and off, and optionally nudged (got {a.arms!r})")
    if a.merge:
        merged: dict[str, list[dict]] = {}
        for path in a.merge:
            fz = json.loads(path.read_text().strip().splitlines()[-1])["freezing"]
            for arm, arm_runs in fz["runs"].items():
                merged.setdefault(arm, []).extend(arm_runs)
        result["freezing"] = freezing_summary(merged, out, fz["scene"], fz["tier"])
        result["merged"] = [str(p) for p in a.merge]
    elif a.only in (None, "freeze"):
        result["freezing"] = freezing(a.tier, out, a.scene, a.seeds, a.first_seed, arms)
    result.update(
        machine=platform.node(),
        date=datetime.now(UTC).isoformat(timespec="seconds"),
        command=" ".join(["python", "bench/savings.py", *(argv or sys.argv[1:])]),
    )
    if a.json:
        print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
