"""Response tables: level means, Delta and Rank (Taguchi 1987; Minitab's "Response Table").

For each factor and each level, the mean of the per-run characteristic (S/N, mean or s) over the
runs at that level; Delta = max - min of the level means; Rank 1 is the largest Delta.

Tie rule: Deltas equal to 10 significant digits share no rank - the factor listed first in the
design gets the better (smaller) rank. Best level: the level with the largest mean (S/N) or, for
the mean of smaller-is-better, the smallest; equal means pick the lower level.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pandas only when a frame is asked for
    import pandas as pd


@dataclass
class FactorResponse:
    factor: str
    levels: list
    means: list[float]
    counts: list[int]
    delta: float
    rank: int

    def to_dict(self) -> dict:
        return {"means": list(self.means), "delta": self.delta, "rank": self.rank,
                "levels": list(self.levels), "counts": list(self.counts)}  # fmt: skip


@dataclass
class ResponseTable:
    """The response table of one characteristic ("sn", "mean" or "s")."""

    characteristic: str
    factors: dict[str, FactorResponse]

    def best_level(self, factor: str, maximise: bool = True) -> int:
        means = np.asarray(self.factors[factor].means)
        return int(np.argmax(means) if maximise else np.argmin(means))

    def to_dict(self) -> dict:
        return {name: fr.to_dict() for name, fr in self.factors.items()}

    def to_frame(self) -> pd.DataFrame:
        import pandas as pd

        width = max(len(fr.means) for fr in self.factors.values())
        data = {}
        for name, fr in self.factors.items():
            data[name] = list(fr.means) + [None] * (width - len(fr.means)) + [fr.delta, fr.rank]
        index = [f"level {k + 1}" for k in range(width)] + ["delta", "rank"]
        return pd.DataFrame(data, index=index)


def response_table(
    characteristic: str, values: np.ndarray, codes: dict[str, np.ndarray], levels: dict[str, list]
) -> ResponseTable:
    """Level means of ``values`` (one per run) for each factor's 0-based level codes."""
    values = np.asarray(values, dtype=float)
    out: dict[str, FactorResponse] = {}
    for name, code in codes.items():
        k = len(levels[name])
        counts = np.bincount(code, minlength=k)
        sums = np.bincount(code, weights=values, minlength=k)
        means = [float(s / c) for s, c in zip(sums, counts, strict=True)]
        out[name] = FactorResponse(name, list(levels[name]), means, [int(c) for c in counts],
                                   float(max(means) - min(means)), 0)  # fmt: skip
    order = sorted(
        range(len(out)), key=lambda i: (-float(f"{list(out.values())[i].delta:.10g}"), i)
    )
    names = list(out)
    for rank, i in enumerate(order, 1):
        out[names[i]].rank = rank
    return ResponseTable(characteristic, out)
