"""The expected error of a run's tier (docs/accuracy.md), carried on every run result.

The figures are measured, not assumed: each is the |F_c| difference of that tier's
particles-per-chip against the finest run of the convergence benchmark named in `basis`
(bench/convergence.py; the tables are in docs/accuracy.md). Where no run of the tier was made
or no finer run exists to compare it with, the figure is None and `basis` says so. Measured
on whole cuts (the A2024 case of physics.md §8 at 800 m/min, ppc 4–28; the default Ti6Al4V
scene, ppc 4–10) with the default physics since 4647cf6: the differences oscillate (no Richardson
extrapolate), so the figure is the observed difference against the finest run, not a bound. A single
run also scatters (a cut is weakly chaotic): over lattices jittered by 1e-3 dx
(`resolution.lattice_seed`, 2026-12-18) F_c's standard deviation was 0.7–4.2 % at draft,
1.1–4.4 % at standard and 0.3–0.7 % at fine (docs/accuracy.md, "Run-to-run scatter"); the
basis says so. Since 2026-12-19 the draft and standard figures also compare a Ti6Al4V rake
series with its fine-tier runs, which differ more than the A2024 convergence runs did.
All of them were measured with the defaults before session 10 (R of the artificial stress from
each particle's own stress, friction on the start-of-step slip); with the current defaults
(smoothed R, predicted slip) they are not re-measured yet, and each basis says so
(docs/accuracy.md).
"""

from __future__ import annotations

# appended to every tier's basis until the tiers are re-measured with the current defaults
NOT_REMEASURED = (
    "; measured with the physics defaults before 2026-12-20 (own-stress artificial stress, "
    "start-of-step friction), not yet re-measured with the current ones"
)
# what the current defaults gave so far (docs/validation.md, session 10): one fine seed per rake
CURRENT_DEFAULTS_CHECK = {
    "draft": " (current defaults, Ti6Al4V rake 0 / 15°, draft means vs one fine seed: "
    "+16.6 / −7.0 %)",
    "standard": " (current defaults, Ti6Al4V rake 0 / 15°, standard means vs one fine seed: "
    "+12.8 / +0.9 %)",
}

# tier -> (expected |F_c error| %, where the figure comes from)
TIER_EXPECTED_ERROR: dict[str, tuple[float | None, str]] = {
    "draft": (
        15.6,
        "docs/accuracy.md, whole cuts: Ti6Al4V 600 m/min h_uc 0.1 mm rake 0/7/15°, draft vs "
        "fine means: +15.4 / +15.6 / +3.6 % (2026-12-19); the default Ti6Al4V scene ppc 6 vs "
        "ppc 10: −7.0 %; A2024-T351 (physics.md §8, 800 m/min) ppc 6 vs ppc 28: +6.7 %; "
        "oscillatory, no Richardson extrapolate; the largest kept; one run also scatters: F_c sd "
        "0.7–4.2 % over jittered lattices (Ti6Al4V, 3 seeds per scene)",
    ),
    "standard": (
        14.0,
        "docs/accuracy.md: Ti6Al4V 600 m/min h_uc 0.1 mm rake 0/7/15°, standard vs fine means: "
        "+13.5 / +14.0 / +5.3 % (2026-12-19); A2024-T351 (physics.md §8 case, 800 m/min, whole "
        "1.6 mm cut), ppc 10 vs ppc 28: +5.3 %; oscillatory, no Richardson extrapolate; the "
        "larger kept; one run also scatters: F_c sd 1.1–4.4 % over jittered lattices (A2024 "
        "800/400/200 m/min, Ti6Al4V; 3–4 seeds)",
    ),
    "fine": (
        2.7,
        "docs/accuracy.md: A2024-T351 (physics.md §8 case, 800 m/min, whole 1.6 mm cut), ppc "
        "20 vs ppc 28: +2.7 % (oscillatory: ppc 14 lies at +1.4 %, so a difference against "
        "one finer run, not a bound; no finer run of a Ti6Al4V scene); one run also scatters: "
        "F_c sd 0.3–0.7 % (Ti6Al4V 600 m/min rake 0 and 15°, 2 seeds each)",
    ),
}


def tier_accuracy(tier: str) -> dict:
    """`{"tier", "expected_fc_error_pct", "basis"}` for a run result."""
    value, basis = TIER_EXPECTED_ERROR.get(
        tier, (None, "custom resolution: no tier figure (run kerf convergence on the scene)")
    )
    if value is not None:
        basis += NOT_REMEASURED + CURRENT_DEFAULTS_CHECK.get(tier, "")
    return {"tier": tier, "expected_fc_error_pct": value, "basis": basis}
