"""The expected error of a run's tier (docs/accuracy.md), carried on every run result.

The figures are measured, not assumed: each is the |F_c| difference of that tier's
particles-per-chip against the finest run of the convergence records named in `basis`
(bench/convergence.py, bench/validation.py; the tables are in docs/accuracy.md). Where no run
of the tier was made or no finer run exists to compare it with, the figure is None and `basis`
says so. Measured with the current physics defaults (R of the artificial stress from the
kernel-smoothed stress, friction on the predicted slip; 2026-12-20, session 11) on whole cuts:
the A2024 case of physics.md §8 at 800 m/min, ppc 6–28; the default Ti6Al4V scene, ppc 6 and
10; the Ti6Al4V rake series at 600 m/min at draft, standard (3 seeds each) and fine (one seed
per rake). The differences against resolution are not monotone over the whole range (A2024:
ppc 6 lies below ppc 10–20), so the figure is the observed difference against the finest run,
not a bound; the three finest A2024 runs do fall monotonically, and their Richardson
extrapolate (observed order 0.67) lies 9 % below the finest run — each basis says so. A
single run also scatters (a cut is weakly chaotic): over lattices jittered by 1e-3 dx
(`resolution.lattice_seed`) F_c's standard deviation was 2.6–5.9 % at draft and 0.3–4.1 %
at standard in the current record, and 0.3–0.7 % at fine before it (docs/accuracy.md,
"Run-to-run scatter"). A run with damage on gets no figure (DAMAGE_BASIS).
"""

from __future__ import annotations

# what every basis adds: the extrapolate the finest runs point to, which no tier figure adopts
EXTRAPOLATE_NOTE = (
    "; the A2024 runs at ppc 14 / 20 / 28 fall monotonically (observed order 0.67) and their "
    "Richardson extrapolate lies 9.0 % below ppc 28, but ppc 6 lies below ppc 10–20, so the "
    "asymptotic range is not shown and the extrapolate is not adopted"
)

# tier -> (expected |F_c error| %, where the figure comes from)
TIER_EXPECTED_ERROR: dict[str, tuple[float | None, str]] = {
    "draft": (
        16.6,
        "docs/accuracy.md (2026-12-20, current defaults), whole cuts: Ti6Al4V 600 m/min h_uc "
        "0.1 mm rake 0 / 7 / 15°, draft means (3 seeds) vs fine: +16.6 / +13.3 / −7.0 %; the "
        "default Ti6Al4V scene ppc 6 vs ppc 10: +2.3 %; A2024-T351 (physics.md §8, 800 m/min) "
        "ppc 6 vs ppc 28: −0.6 %; the largest kept; one run also scatters: F_c sd 2.6–5.9 % "
        "over jittered lattices (Ti6Al4V draft, 3 seeds per scene)",
    ),
    "standard": (
        12.8,
        "docs/accuracy.md (2026-12-20, current defaults): Ti6Al4V 600 m/min h_uc 0.1 mm rake "
        "0 / 7 / 15°, standard means (3 seeds) vs fine: +12.8 / +5.7 / +0.9 %; A2024-T351 "
        "(physics.md §8, 800 m/min, whole 1.6 mm cut) ppc 10 vs ppc 28: +4.1 %; the largest "
        "kept; one run also scatters: F_c sd 0.3–4.1 % over jittered lattices (A2024 "
        "800 / 400 / 200 m/min, Ti6Al4V rake series; 3–5 seeds)",
    ),
    "fine": (
        2.3,
        "docs/accuracy.md (2026-12-20, current defaults): A2024-T351 (physics.md §8, 800 m/min, "
        "whole 1.6 mm cut) ppc 20 vs ppc 28: +2.3 % (a difference against one finer run, not a "
        "bound; no finer Ti6Al4V run); one run also scatters: F_c sd 0.3–0.7 % (Ti6Al4V "
        "600 m/min rake 0 and 15°, 2 seeds each, before the current defaults)",
    ),
}


# Every figure above was measured without damage; with damage the resolution error is not
# measured, and the damage runs' F_c is no prediction (docs/validation.md, session 12).
DAMAGE_BASIS = (
    "damage on: the tier figures were measured without damage, so none applies; with "
    "damage the A2024-T351 case (physics.md §8) completes, its chip breaking up, but its F_c "
    "lies 40–61 % below the measurement and moves by up to 40 % between jittered lattices "
    "(docs/validation.md, session 12)"
)


def tier_accuracy(tier: str, damage: bool = False) -> dict:
    """`{"tier", "expected_fc_error_pct", "basis"}` for a run result."""
    if damage:
        return {"tier": tier, "expected_fc_error_pct": None, "basis": DAMAGE_BASIS}
    value, basis = TIER_EXPECTED_ERROR.get(
        tier, (None, "custom resolution: no tier figure (run kerf convergence on the scene)")
    )
    if value is not None:
        basis += EXTRAPOLATE_NOTE
    return {"tier": tier, "expected_fc_error_pct": value, "basis": basis}
