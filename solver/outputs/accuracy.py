"""The expected error of a run's tier (docs/accuracy.md), carried on every run result.

The figures are measured, not assumed: each is the |F_c| difference of that tier's
particles-per-chip against the finest run of the convergence benchmark named in `basis`
(bench/convergence.py; the tables are in docs/accuracy.md). Where no run of the tier was made
or no finer run exists to compare it with, the figure is None and `basis` says so. These were
measured on short cuts (0.05–0.2 mm, entry transients) where no Richardson extrapolate exists
(the differences oscillate): the figure is the observed spread against the finest run, a
lower bound on the discretisation error rather than a bound above it.
"""

from __future__ import annotations

# tier -> (expected |F_c error| %, where the figure comes from)
TIER_EXPECTED_ERROR: dict[str, tuple[float | None, str]] = {
    "draft": (
        6.9,
        "docs/accuracy.md: A2024-T351 (physics.md §8 case, 0.2 mm cut), ppc 6 vs ppc 10 "
        "(−6.88 %); the default Ti6Al4V scene (0.05 mm cut) ppc 6 vs ppc 8: −4.45 %; both "
        "oscillatory (no Richardson); the larger is kept",
    ),
    "standard": (
        None,
        "not measured: ppc 10 was the finest run made (docs/accuracy.md), nothing to compare with",
    ),
    "fine": (None, "not measured: no ppc 20 convergence run was made (docs/accuracy.md)"),
}


def tier_accuracy(tier: str) -> dict:
    """`{"tier", "expected_fc_error_pct", "basis"}` for a run result."""
    value, basis = TIER_EXPECTED_ERROR.get(
        tier, (None, "custom resolution: no tier figure (run kerf convergence on the scene)")
    )
    return {"tier": tier, "expected_fc_error_pct": value, "basis": basis}
