"""Ra of recorded machined-surface profiles with the short wavelengths filtered out.

    python bench/ra_wavelengths.py [--runs bench/results/validation-session10] [--case ti-h0.10-r]

Question (issue #3): the simulated Ra is 0.25–0.45 dx at every tier — mostly particle texture.
Is a rake effect hidden under it, at wavelengths longer than a few particle spacings? For each
finished run `<case><rake>-<tier>[-seed<k>]/surface.csv` under `--runs` (the profile the
solver wrote: one point per dx bin), Ra about the least-squares line (ISO 4287) of the profile
as written and after a Gaussian λs filter (ISO 16610-21, σ = λs·√(ln 2 / 2π²) ≈ 0.187 λs) of
λs = 2.5, 5 and 10 bin spacings; ISO 3274 pairs λs with a sampling spacing of λs/5, so 5 dx is
that ratio here. Prints the means per tier and rake. Reads files only; runs nothing.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np
from scipy.ndimage import gaussian_filter1d

LAMBDA_S_DX = (2.5, 5.0, 10.0)
TIERS = ("draft", "standard", "fine")


def ra_about_line(x: np.ndarray, z: np.ndarray) -> float:
    line = np.polyval(np.polyfit(x, z, 1), x)
    return float(np.mean(np.abs(z - line)))


def filtered_ra(x: np.ndarray, z: np.ndarray) -> list[float]:
    """[Ra as written, Ra after λs = each of LAMBDA_S_DX bin spacings]."""
    out = [ra_about_line(x, z)]
    for k in LAMBDA_S_DX:
        out.append(ra_about_line(x, gaussian_filter1d(z, 0.1874 * k, mode="nearest")))
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", default="bench/results/validation-session10")
    ap.add_argument("--case", default="ti-h0.10-r", help="run-name prefix before the rake")
    a = ap.parse_args()
    pattern = re.compile(re.escape(a.case) + r"(\d+)-(draft|standard|fine)(?:-seed(\d+))?$")
    groups: dict[tuple[str, int], list[list[float]]] = {}
    spacing: dict[str, float] = {}
    for d in sorted(Path(a.runs).iterdir()):
        m = pattern.match(d.name)
        if not (m and (d / "surface.csv").exists()):
            continue
        profile = np.loadtxt(d / "surface.csv", delimiter=",", skiprows=1, ndmin=2)
        if len(profile) < 5:
            continue
        x, z = profile[:, 0], profile[:, 1]
        spacing[m[2]] = float(np.median(np.diff(x)) * 1e3)
        groups.setdefault((m[2], int(m[1])), []).append(filtered_ra(x, z))
    if not groups:
        print(f"no finished {a.case}* runs with a surface.csv under {a.runs}", file=sys.stderr)
        return 1
    head = " | ".join(f"Ra λs {k:g} dx µm" for k in LAMBDA_S_DX)
    print(f"| tier | dx µm | rake ° | runs | Ra as written µm | {head} |")
    print("|---|---:|---:|---:|---:|" + "---:|" * len(LAMBDA_S_DX))
    for tier, rake in sorted(groups, key=lambda k: (TIERS.index(k[0]), k[1])):
        v = np.mean(groups[(tier, rake)], axis=0)
        cells = " | ".join(f"{x:.2f}" for x in v)
        print(f"| {tier} | {spacing[tier]:.2f} | {rake} | {len(groups[(tier, rake)])} | {cells} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
