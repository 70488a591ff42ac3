"""Independent cross-check: statsmodels OLS + anova_lm against doe's ANOVA and intervals.

Pitfalls handled: factors are renamed f_A, f_B, ... because a factor called ``C`` collides with
patsy's ``C()``; a saturated model has no residual dof (typ=1 then gives F = NaN), so the
comparison is made on unsaturated models only and the saturated case is checked for that.
"""

import warnings

import numpy as np
import pandas as pd
import pytest
import statsmodels.formula.api as smf
from scipy import stats
from statsmodels.stats.anova import anova_lm

import doe
from doe.datasets import YANG_EL_HAIK_PULL_OFF

OBS = [list(run) for run in YANG_EL_HAIK_PULL_OFF]  # taguchi.md §6


def frame(design, y, reps=1):
    codes = design.level_codes()
    data = {f"f_{k}": np.repeat(v + 1, reps) for k, v in codes.items()}
    data["y"] = np.asarray(y, dtype=float)
    return pd.DataFrame(data)


def formula(terms):
    parts = []
    for t in terms:
        if "×" in t:
            a, b = t.split("×")
            parts.append(f"C(f_{a}):C(f_{b})")
        else:
            parts.append(f"C(f_{t})")
    return "y ~ " + " + ".join(parts)


def sm_table(df, terms):
    fit = smf.ols(formula(terms), df).fit()
    return fit, anova_lm(fit, typ=1)


def compare(analysis, df, kept):
    fit, table = sm_table(df, kept)
    for t in kept:
        key = formula([t])[4:]
        row = analysis.anova.row(t)
        assert row.ss == pytest.approx(table.loc[key, "sum_sq"], rel=1e-9, abs=1e-9)
        assert row.dof == table.loc[key, "df"]
        assert row.f == pytest.approx(table.loc[key, "F"], rel=1e-9)
        assert row.p == pytest.approx(table.loc[key, "PR(>F)"], rel=1e-7)
    assert analysis.anova.error["ss"] == pytest.approx(table.loc["Residual", "sum_sq"], abs=1e-9)
    assert analysis.anova.error["dof"] == table.loc["Residual", "df"]
    return fit


def intervals(fit, analysis, alpha=0.05):
    at = pd.DataFrame([{f"f_{k}": v for k, v in analysis.optimum.level_numbers.items()}])
    sf = fit.get_prediction(at).summary_frame(alpha=alpha)
    mean = float(sf["mean"].iloc[0])
    return mean, float(sf["mean_ci_upper"].iloc[0]) - mean, float(sf["obs_ci_upper"].iloc[0]) - mean


def test_worked_example_pooled_D():
    design = doe.make_design([doe.Factor(n, [1, 2, 3]) for n in "ABCD"], array="L9")
    a = doe.analyze(design, OBS, characteristic="larger_is_better", pool=["D"])
    fit = compare(a, frame(design, a.sn_per_run), ["A", "B", "C"])
    mean, ci, obs = intervals(fit, a)
    assert a.optimum.predicted == pytest.approx(mean)
    assert a.optimum.ci_half_width == pytest.approx(ci)
    assert a.optimum.confirmation_ci_half_width == pytest.approx(obs)


def test_saturated_model_has_no_residual_in_statsmodels_either():
    design = doe.make_design([doe.Factor(n, [1, 2, 3]) for n in "ABCD"], array="L9")
    a = doe.analyze(design, OBS, characteristic="larger_is_better")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit, table = sm_table(frame(design, a.sn_per_run), list("ABCD"))
    assert fit.df_resid == 0
    assert np.isnan(table.loc["C(f_A)", "F"]) or table.loc["C(f_A)", "F"] == 0
    assert a.anova.row("A").f is None and a.anova.row("A").ss == pytest.approx(
        table.loc["C(f_A)", "sum_sq"]
    )


def test_L8_with_interaction_column():
    rng = np.random.default_rng(1)
    design = doe.make_design(
        [doe.Factor("A", ["a1", "a2"]), doe.Factor("B", ["b1", "b2"]), doe.Factor("C", [0, 1]),
         doe.Factor("D", [5, 6])], interactions=[("A", "B")], array="L8",
    )  # fmt: skip
    assert design.interaction_columns == {"A×B": [3]}
    codes = design.level_codes()
    sign = {k: np.where(v == 0, -1.0, 1.0) for k, v in codes.items()}
    y = 30 + 2 * sign["A"] + 1.5 * sign["B"] + 1.2 * sign["A"] * sign["B"] + 0.3 * sign["C"]
    y = y + rng.normal(0, 0.4, 8)
    obs = [[v] for v in y]
    a = doe.analyze(design, obs, characteristic="larger_is_better", on="raw")
    # interaction SS is the SS of column 3
    col3 = doe.get_array("L8").rows[:, 2]
    ss3 = sum(np.sum(col3 == k) * (y[col3 == k].mean() - y.mean()) ** 2 for k in (1, 2))
    assert a.anova.row("A×B").ss == pytest.approx(ss3)
    assert design.empty_columns == [6, 7] and a.anova.error["dof"] == 2
    fit = compare(a, frame(design, y), ["A", "B", "C", "D", "A×B"])
    # joint optimum over the A x B cells, prediction = OLS fitted mean there
    mean, ci, obs_ci = intervals(fit, a)
    assert a.optimum.predicted == pytest.approx(mean)
    assert a.optimum.ci_half_width == pytest.approx(ci)
    assert a.optimum.confirmation_ci_half_width == pytest.approx(obs_ci)


def test_raw_anova_with_replicates_and_pure_error():
    rng = np.random.default_rng(7)
    design = doe.make_design([doe.Factor(n, [1, 2, 3]) for n in "ABC"], array="L9")
    codes = design.level_codes()
    base = 10 + np.array([0, 1.0, 2.5])[codes["A"]] + np.array([0, 0.2, -0.3])[codes["B"]]
    obs = [list(b + rng.normal(0, 0.5, 3)) for b in base]
    a = doe.analyze(design, obs, characteristic="larger_is_better", on="raw")
    y = np.concatenate(obs)
    assert a.anova.total["dof"] == 26
    pure = sum(np.sum((np.array(o) - np.mean(o)) ** 2) for o in obs)
    assert a.anova.error["pure_error_ss"] == pytest.approx(pure)
    assert a.anova.error["pure_error_dof"] == 18
    assert a.anova.error["dof"] == 20  # 18 pure + 2 of the empty column 4
    # column SS from all N values: N-scale SS = r x the SS of the run means
    means = np.array([np.mean(o) for o in obs])
    ss_means = sum(3 * (means[codes["A"] == k].mean() - means.mean()) ** 2 for k in range(3))
    assert a.anova.row("A").ss == pytest.approx(3 * ss_means)
    fit = compare(a, frame(design, y, reps=3), ["A", "B", "C"])
    mean, ci, obs_ci = intervals(fit, a)
    assert a.optimum.quantity == "mean" and a.optimum.predicted == pytest.approx(mean)
    assert a.optimum.ci_half_width == pytest.approx(ci)
    assert a.optimum.confirmation_ci_half_width == pytest.approx(obs_ci)
    assert a.optimum.n_eff == pytest.approx(27 / 7)


def test_L27_interaction_two_columns_against_ols():
    rng = np.random.default_rng(3)
    design = doe.make_design([doe.Factor(n, [1, 2, 3]) for n in "ABC"], [("A", "B")], array="L27")
    assert design.columns == {"A": 1, "B": 2, "C": 5}
    assert design.interaction_columns == {"A×B": [3, 4]}
    codes = design.level_codes()
    y = (
        5
        + codes["A"] * 0.8
        - codes["B"] * 0.5
        + 0.6 * (codes["A"] == codes["B"])
        + rng.normal(0, 0.2, 27)
    )
    a = doe.analyze(design, [[v] for v in y], characteristic="larger_is_better", on="raw")
    rows = doe.get_array("L27").rows
    col_ss = 0.0
    for c in (3, 4):
        col = rows[:, c - 1]
        col_ss += sum(9 * (y[col == k].mean() - y.mean()) ** 2 for k in (1, 2, 3))
    assert a.anova.row("A×B").ss == pytest.approx(col_ss) and a.anova.row("A×B").dof == 4
    compare(a, frame(design, y), ["A", "B", "C", "A×B"])


def test_dummy_level_factor_against_ols():
    rng = np.random.default_rng(5)
    factors = [doe.Factor("A", ["lo", "hi"])] + [doe.Factor(n, [1, 2, 3]) for n in "BC"]
    design = doe.make_design(factors, array="L9")
    assert design.dummy_levels["A"]["column_levels"] == ["lo", "hi", "lo"]
    y = rng.normal(20, 1, 9) + np.array([0, 2])[design.level_codes()["A"]]
    a = doe.analyze(design, [[v] for v in y], characteristic="larger_is_better", on="raw")
    assert a.anova.row("A").dof == 1 and a.anova.error["dof"] == 3  # 2 (column 4) + 1 (dummy)
    compare(a, frame(design, y), ["A", "B", "C"])
    assert a.response_tables["mean"].factors["A"].counts == [6, 3]


def test_merged_four_level_factor():
    rng = np.random.default_rng(11)
    factors = [doe.Factor("A", [1, 2, 3, 4]), doe.Factor("B", [1, 2]), doe.Factor("C", [1, 2])]
    design = doe.make_design(factors, array="L8")
    assert design.merged_columns == {"A": [1, 2, 3]}
    y = rng.normal(0, 1, 8) + np.array([0, 1, 3, 2])[design.level_codes()["A"]]
    a = doe.analyze(design, [[v] for v in y], characteristic="larger_is_better", on="raw")
    rows = doe.get_array("L8").rows
    col_ss = sum(
        sum(4 * (y[rows[:, c] == k].mean() - y.mean()) ** 2 for k in (1, 2)) for c in range(3)
    )
    assert a.anova.row("A").ss == pytest.approx(col_ss) and a.anova.row("A").dof == 3
    compare(a, frame(design, y), ["A", "B", "C"])


def test_p_values_are_F_tail_probabilities():
    design = doe.make_design([doe.Factor(n, [1, 2, 3]) for n in "ABCD"], array="L9")
    a = doe.analyze(design, OBS, characteristic="larger_is_better", pool=["D"])
    row = a.anova.row("C")
    assert row.p == pytest.approx(stats.f.sf(row.f, 2, 2))
