"""`kerf simulate SCENE.json [--tier draft|standard|fine] [--json] [--out DIR]`: one run.

Exit status: 0 done; 2 invalid scene or card (the message names the field) or bad arguments;
3 the run went unstable (the diagnosis on stderr, and on stdout with --json); 1 anything else
the solver could not do. A progress bar (simulated time, steps, ETA) goes to stderr; with
`--json` stdout carries exactly one JSON object (no NaN: None/null instead).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any, TextIO

from solver.errors import CardError, InstabilityError, SceneError, SolverError
from solver.json_safe import json_safe
from solver.outputs import write_outputs
from solver.scene import load_scene
from solver.scene_fields import TIERS

EXIT_OK, EXIT_FAILED, EXIT_INVALID, EXIT_UNSTABLE = 0, 1, 2, 3
BAR_WIDTH = 30


def _simulate(scene, progress):
    """The time loop, imported late so that the CLI's error paths work without it."""
    from solver.driver import simulate

    return simulate(scene, progress=progress)


class ProgressBar:
    """A one-line bar on a terminal (carriage return), a line per 10 % otherwise."""

    def __init__(self, stream: TextIO, enabled: bool = True) -> None:
        self.stream = stream
        self.enabled = enabled
        self.tty = hasattr(stream, "isatty") and stream.isatty()
        self.last_decile = -1
        self.started = time.perf_counter()

    def __call__(self, fraction: float, info: dict) -> None:
        if not self.enabled:
            return
        fraction = min(max(float(fraction), 0.0), 1.0)
        filled = int(round(fraction * BAR_WIDTH))
        eta = info.get("eta_s")
        eta_text = "--" if eta is None else f"{eta:.0f} s"
        time_us = (info.get("time_s") or 0.0) * 1e6
        line = (
            f"[{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {fraction * 100:5.1f} %  "
            f"t = {time_us:.2f} µs  steps {info.get('steps', 0)}  ETA {eta_text}"
        )
        if self.tty:
            self.stream.write("\r" + line)
            if fraction >= 1.0:
                self.stream.write("\n")
        elif int(fraction * 10) > self.last_decile:
            self.last_decile = int(fraction * 10)
            self.stream.write(line + "\n")
        self.stream.flush()


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="kerf simulate", description="Run one SPH orthogonal cut.")
    p.add_argument(
        "scene", metavar="SCENE.json", help="scene file (physics.md §1); '-' reads stdin"
    )
    p.add_argument("--tier", choices=sorted(TIERS), help="resolution tier: sets particles_per_chip")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--out", metavar="DIR", help="write forces.csv, surface.csv, result.json, PNGs")
    p.add_argument("--max-particles", type=int, default=None, help="refuse larger workpieces")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def _read_scene(path: str) -> Any:
    try:
        text = sys.stdin.read() if path == "-" else Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise SceneError("scene", f"cannot read {path}: {exc.strerror or exc}") from exc
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise SceneError("scene", f"{path} is not valid JSON: {exc}") from exc


def _emit(obj: dict, stdout: TextIO) -> None:
    stdout.write(json.dumps(json_safe(obj), allow_nan=False) + "\n")
    stdout.flush()


def _summary(d: dict) -> str:
    def fmt(v, spec=".4g"):
        return "—" if v is None else format(v, spec)

    f, c, s, h = d["forces"], d["chip"], d["surface"], d["health"]
    lines = [
        f"Fc {fmt(f['fc_n_per_mm'])} N/mm (± {fmt(f['fc_std_n_per_mm'])}), "
        f"Ft {fmt(f['ft_n_per_mm'])} N/mm (± {fmt(f['ft_std_n_per_mm'])}), "
        f"window {fmt(f['steady_window_s'][0])}–{fmt(f['steady_window_s'][1])} s",
        f"chip {fmt(c['thickness_mm'])} mm, compression {fmt(c['compression_ratio'])}, "
        f"shear angle {fmt(c['shear_angle_deg'])}°, segmented {c['segmented']}",
        f"Ra {fmt(s['ra_um'])} µm, Rq {fmt(s['rq_um'])} µm, Rz {fmt(s['rz_um'])} µm, "
        f"Ra nominal {fmt(s['ra_nominal_um'])} µm ({s['outliers_removed']} outliers removed)",
        f"energy balance error {fmt(d['energy']['balance_error_pct'])} %",
        f"{h['particles']} particles, {h['steps']} steps, {fmt(h['wall_s'])} s, "
        f"{fmt(h['pu_per_s'], '.3g')} particle-updates/s",
    ]
    if s.get("note"):
        lines.append(f"note: {s['note']}")
    return "\n".join(lines) + "\n"


def main(
    argv: list[str] | None = None, stdout: TextIO | None = None, stderr: TextIO | None = None
) -> int:
    """`kerf simulate ...`; returns the exit status. A leading "simulate" in argv is skipped."""
    stdout = stdout or sys.stdout
    stderr = stderr or sys.stderr
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["simulate"]:
        argv = argv[1:]
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:  # argparse has printed its message
        return EXIT_INVALID if exc.code else EXIT_OK

    try:
        scene = load_scene(
            _read_scene(args.scene), tier=args.tier, max_particles=args.max_particles
        )
    except (SceneError, CardError) as exc:
        stderr.write(
            f"kerf simulate: invalid {'card' if isinstance(exc, CardError) else 'scene'}: {exc}\n"
        )
        if args.json:
            _emit(
                {"status": "invalid", "field": exc.field, "reason": exc.reason, "detail": str(exc)},
                stdout,
            )
        return EXIT_INVALID

    bar = ProgressBar(stderr, enabled=not args.quiet)
    try:
        result = _simulate(scene, bar)
    except InstabilityError as exc:
        stderr.write(f"\nkerf simulate: {exc}\n")
        stderr.write(json.dumps(exc.diagnosis, indent=2, allow_nan=False) + "\n")
        body = {"status": "unstable", "tier": scene.tier, "diagnosis": exc.diagnosis}
        if args.out:
            Path(args.out).mkdir(parents=True, exist_ok=True)
            (Path(args.out) / "result.json").write_text(
                json.dumps(json_safe(body), indent=2, allow_nan=False) + "\n"
            )
        if args.json:
            _emit(body, stdout)
        return EXIT_UNSTABLE
    except (SceneError, CardError) as exc:  # refused by the loop's own up-front checks
        stderr.write(f"\nkerf simulate: invalid scene: {exc}\n")
        if args.json:
            _emit(
                {"status": "invalid", "field": exc.field, "reason": exc.reason, "detail": str(exc)},
                stdout,
            )
        return EXIT_INVALID
    except (SolverError, ImportError) as exc:
        stderr.write(f"\nkerf simulate: the solver could not run: {exc}\n")
        if args.json:
            _emit({"status": "failed", "detail": str(exc)}, stdout)
        return EXIT_FAILED

    d = result.to_dict()
    if args.out:
        for path in write_outputs(result, args.out):
            stderr.write(f"wrote {path}\n")
    if args.json:
        _emit(d, stdout)
    else:
        stdout.write(_summary(d))
    return EXIT_OK


if __name__ == "__main__":  # python -m solver.cli SCENE.json
    raise SystemExit(main())
