"""Markdown tables for docs/accuracy.md and docs/stability.md from the bench JSON files.

python bench/docs_tables.py convergence bench/results/convergence-a2024.json
python bench/docs_tables.py stability bench/results/stability.json [more.json ...]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def _eroded(o: dict) -> str:
    n = o.get("particles_eroded")
    return f" ({n} eroded)" if n else ""


def _f(v, spec):
    return "—" if v is None else format(v, spec)


def convergence(path: str) -> str:
    d = json.loads(Path(path).read_text())
    rows = [
        "| ppc | dx µm | particles | steps | F_c N/mm | F_t N/mm | Ra µm | chip mm | wall s | PU/s "
        "| energy err % | F_c err vs extrapolate % | F_c err vs finest % |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in d["runs"]:
        rows.append(
            f"| {r['ppc']} | {r['dx_um']:.1f} | {r['particles']} | {r['steps']} "
            f"| {_f(r['fc_n_per_mm'], '.2f')} | {_f(r['ft_n_per_mm'], '.2f')} "
            f"| {_f(r['ra_um'], '.3f')} | {_f(r['chip_thickness_mm'], '.4f')} "
            f"| {_f(r['wall_s'], '.1f')} | {_f(r['pu_per_s'], '.3g')} "
            f"| {_f(r['energy_error_pct'], '.2f')} "
            f"| {_f(r['error_vs_extrapolate_pct'].get('fc_n_per_mm'), '+.2f')} "
            f"| {_f(r['error_vs_finest_pct'].get('fc_n_per_mm'), '+.2f')} |"
        )
    rows.append("")
    rows.append(
        f"Observed orders: {d['orders']}; extrapolated: {d['extrapolated']}; notes: {d['notes']}"
    )
    return "\n".join(rows)


def stability(paths: list[str]) -> str:
    rows = [
        "| scene | probes | outcome | energy err % | Δt min–max (ns) | steps | particles | wall s "
        "| F_c N/mm | reason / diagnosis |",
        "|---|---|---|---:|---|---:|---:|---:|---:|---|",
    ]
    for p in paths:
        for o in json.loads(Path(p).read_text())["scenes"]:
            dt = (
                f"{o['dt_min_s'] * 1e9:.3f}–{o['dt_max_s'] * 1e9:.3f}"
                if o.get("dt_min_s") is not None
                else "—"
            )
            probes = o.get("probes", "").replace("|", r"\|")
            rows.append(
                f"| {o['name']} | {probes} | **{o['outcome']}** "
                f"| {_f(o['energy_error_pct'], '+.2f')} | {dt} | {_f(o['steps'], 'd')} "
                f"| {_f(o['particles'], 'd')}{_eroded(o)} | {_f(o['wall_s'], '.1f')} "
                f"| {_f(o['fc_n_per_mm'], '.1f')} | {o.get('reason') or ''} |"
            )
    return "\n".join(rows)


if __name__ == "__main__":
    kind, *files = sys.argv[1:]
    print(convergence(files[0]) if kind == "convergence" else stability(files))
