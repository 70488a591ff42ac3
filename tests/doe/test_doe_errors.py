"""Bad input: each raises a specific DoeError subclass that names the factor, column or value."""

import math

import pytest

import doe

F = doe.Factor


def three(*names):
    return [F(n, [1, 2, 3]) for n in names]


def test_error_text_reads_field_colon_reason():
    e = doe.DoeError("factors.A", "too many levels")
    assert str(e) == "factors.A: too many levels" and e.field == "factors.A"
    assert issubclass(doe.InteractionClashError, doe.DoeError)
    assert issubclass(doe.LevelMismatchError, doe.DesignFitError)


def test_unknown_array():
    with pytest.raises(doe.UnknownArrayError, match=r"^array: unknown array 'L10'"):
        doe.make_design(three("A"), array="L10")


def test_more_factors_than_columns():
    with pytest.raises(doe.DesignFitError, match=r"^factors: 5 factors but L9 has 4 columns"):
        doe.make_design(three(*"ABCDE"), array="L9")


def test_more_levels_than_the_array_holds():
    with pytest.raises(doe.LevelMismatchError) as info:
        doe.make_design([F("Speed", [1, 2, 3, 4])] + three("B"), array="L9")
    assert info.value.field == "factors.Speed" and "4 levels" in info.value.reason


def test_levels_that_do_not_match_the_column():
    with pytest.raises(doe.LevelMismatchError) as info:
        doe.make_design([F("A", [1, 2, 3], column=1)], array="L18")
    assert info.value.field == "factors.A.column"
    assert "column 1 of L18 has 2" in info.value.reason


def test_column_out_of_range_and_taken_twice():
    with pytest.raises(doe.ColumnError, match=r"factors.A.column: column 9 does not exist in L8"):
        doe.make_design([F("A", [1, 2], column=9)], array="L8")
    with pytest.raises(doe.ColumnError, match="column 2 is already taken by factor A"):
        doe.make_design([F("A", [1, 2], column=2), F("B", [1, 2], column=2)], array="L8")


def test_interaction_on_a_column_already_taken():
    factors = [F("A", [1, 2], column=1), F("B", [1, 2], column=2), F("C", [1, 2], column=3)]
    with pytest.raises(doe.InteractionClashError) as info:
        doe.make_design(factors, interactions=[("A", "B")], array="L8")
    assert info.value.field == "interactions"
    assert "A×B needs column(s) [3]" in info.value.reason and "factor C" in info.value.reason


def test_two_interactions_on_the_same_column():
    factors = [F("A", [1, 2], column=1), F("B", [1, 2], column=2), F("C", [1, 2], column=4),
               F("D", [1, 2], column=7)]  # fmt: skip
    # A x B -> 3 and C x D -> 4 ^ 7 = 3: the two interactions collide on column 3
    with pytest.raises(
        doe.InteractionClashError, match=r"column 3 is already taken by interaction A×B"
    ):
        doe.make_design(factors, interactions=[("A", "B"), ("C", "D")], array="L8")


def test_bad_interactions():
    with pytest.raises(doe.InteractionError, match="unknown factor 'Z'"):
        doe.make_design(three("A", "B"), interactions=[("A", "Z")], array="L9")
    with pytest.raises(doe.InteractionError, match="itself"):
        doe.make_design(three("A", "B"), interactions=[("A", "A")], array="L9")
    with pytest.raises(doe.InteractionError, match="L18 has no interaction table"):
        doe.make_design(three("A", "B"), interactions=[("A", "B")], array="L18")
    with pytest.raises(doe.DesignFitError, match="10 dof needed but L9 has only 8"):
        doe.make_design(three("A", "B", "C"), interactions=[("A", "B")], array="L9")


def test_bad_factors():
    with pytest.raises(doe.FactorError, match="at least 2 levels"):
        F("A", [1])
    with pytest.raises(doe.FactorError, match="repeated level"):
        F("A", [1, 1])
    with pytest.raises(doe.FactorError, match="used twice"):
        doe.make_design([F("A", [1, 2]), F("A", [1, 2])])
    with pytest.raises(doe.DesignFitError, match="no array of the catalogue fits"):
        doe.make_design([F(f"X{i}", list(range(7))) for i in range(13)])


@pytest.mark.parametrize(
    ("values", "characteristic", "match"),
    [
        ([1.0, -2.0], "larger_is_better", r"y > 0 .*-2\.0"),
        ([0.0, 1.0], "larger_is_better", r"y = 0\.0"),
        ([0.0, 0.0], "smaller_is_better", "every y is 0"),
        ([3.0], "nominal_is_best", "at least 2 replicates"),
        ([3.0, 3.0], "nominal_is_best", "s = 0"),
        ([3.0], "nominal_is_best_variance", "at least 2 replicates"),
        ([3.0, 3.0], "nominal_is_best_adjusted", "s = 0"),
        ([0.0, 0.1, -0.1], "nominal_is_best_adjusted", "<= 0, log undefined"),
    ],
)
def test_undefined_sn_ratios(values, characteristic, match):
    with pytest.raises(doe.SignalToNoiseError, match=match):
        doe.sn_ratio(values, characteristic)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_nan_and_inf_observations(bad):
    design = doe.make_design(three("A", "B"), array="L9")
    obs = [[1.0, 2.0]] * 9
    obs[4] = [1.0, bad]
    with pytest.raises(doe.ObservationError) as info:
        doe.analyze(design, obs, characteristic="larger_is_better")
    assert (
        info.value.field == "observations[run 5][1]" and "not a finite number" in info.value.reason
    )


def test_missing_runs_and_counts():
    design = doe.make_design(three("A", "B"), array="L9")
    obs = [[1.0, 2.0]] * 9
    obs[2] = []
    with pytest.raises(
        doe.ObservationError, match=r"observations\[run 3\]: run 3 has no observations"
    ):
        doe.analyze(design, obs, characteristic="larger_is_better")
    with pytest.raises(doe.ObservationError, match="8 runs of observations for the 9 runs of L9"):
        doe.analyze(design, [[1.0]] * 8, characteristic="larger_is_better")
    uneven = [[1.0, 2.0]] * 8 + [[1.0, 2.0, 3.0]]
    with pytest.raises(doe.ObservationError, match="same number of replicates"):
        doe.analyze(design, uneven, characteristic="larger_is_better", on="raw")


def test_sn_errors_in_analyze_name_the_run():
    design = doe.make_design(three("A", "B"), array="L9")
    with pytest.raises(
        doe.SignalToNoiseError, match=r"^observations\[run 1\]: nominal_is_best needs"
    ):
        doe.analyze(design, [[5.0]] * 9, characteristic="nominal_is_best")
    obs = [[1.0, 2.0]] * 9
    obs[6] = [-1.0, 2.0]
    with pytest.raises(doe.SignalToNoiseError, match=r"^observations\[run 7\]"):
        doe.analyze(design, obs, characteristic="larger_is_better")


def test_bad_options():
    design = doe.make_design(three("A", "B"), array="L9")
    obs = [[1.0, 2.0]] * 9
    with pytest.raises(doe.AnalysisOptionError, match="^characteristic: unknown"):
        doe.analyze(design, obs, characteristic="type_I")
    with pytest.raises(doe.AnalysisOptionError, match="^on: "):
        doe.analyze(design, obs, characteristic="larger_is_better", on="means")
    with pytest.raises(doe.AnalysisOptionError, match="^alpha: "):
        doe.analyze(design, obs, characteristic="larger_is_better", alpha=1.5)
    with pytest.raises(doe.AnalysisOptionError, match="cannot pool 'Z'"):
        doe.analyze(design, obs, characteristic="larger_is_better", pool=["Z"])
    with pytest.raises(doe.AnalysisOptionError, match="^auto_rule: "):
        doe.analyze(design, obs, characteristic="larger_is_better", pool="auto", auto_rule="x")


def test_automatic_placement_failure_names_the_colliding_columns():
    # two disjoint pairs in L8: the C x D column is always one of A, B, A x B (Fano plane)
    with pytest.raises(doe.DesignFitError) as info:
        doe.make_design([F(n, [1, 2]) for n in "ABCD"], [("A", "B"), ("C", "D")], array="L8")
    assert "C×D needs column(s) [" in str(info.value) and "is taken by" in str(info.value)
    with pytest.raises(
        doe.DesignFitError, match="no free merged column triple is left for factor C"
    ):
        doe.make_design(
            [F("A", [1, 2, 3, 4]), F("B", [1, 2]), F("C", [1, 2, 3])], [("A", "B")], "L16"
        )
