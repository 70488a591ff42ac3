"""The error-against-run-time plot of a convergence study (log–log PNG, matplotlib Agg).

`error_time_png(study_dict) -> bytes` draws each run's estimated F_c error (%) against its
wall time, labelled with its particles per chip; `python -m api.convergence_plot JSON PNG`
draws it from a saved `ConvergenceStudy.to_dict()` (bench/convergence.py writes those).
"""

from __future__ import annotations

import io
import json
import sys
from pathlib import Path


def error_time_png(study: dict, title: str | None = None) -> bytes:
    """Log–log PNG of error_pct against wall_s; runs without either are left out (noted)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    runs = [r for r in study.get("runs", []) if r.get("error_pct") and r.get("wall_s")]
    fig = Figure(figsize=(5.5, 4.0), dpi=110)
    ax = fig.add_subplot(1, 1, 1)
    if runs:
        ax.loglog([r["wall_s"] for r in runs], [r["error_pct"] for r in runs], "o-")
        for r in runs:
            ax.annotate(
                f"ppc {r['ppc']}",
                (r["wall_s"], r["error_pct"]),
                textcoords="offset points",
                xytext=(5, 4),
                fontsize=8,
            )
    else:
        ax.text(
            0.5, 0.5, "no run with both an error and a time", ha="center", transform=ax.transAxes
        )
    p = study.get("observed_order")
    basis = "Richardson extrapolate" if p is not None else "finest run"
    ax.set_xlabel("wall time per run (s)")
    ax.set_ylabel(f"|F_c error| vs {basis} (%)")
    sub = f"observed order p = {p:.2f}" if p is not None else "no observed order"
    ax.set_title(title or f"Error against run time ({sub})", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print("usage: python -m api.convergence_plot STUDY.json OUT.png", file=sys.stderr)
        return 2
    study = json.loads(Path(argv[0]).read_text())
    Path(argv[1]).write_bytes(error_time_png(study))
    return 0


if __name__ == "__main__":
    sys.exit(main())
