"""The five S/N ratios against hand-computed values, and their back-transforms."""

import math

import numpy as np
import pytest

import doe

Y = [2.0, 3.0, 4.0]
MEAN, S2 = 3.0, 1.0  # sample variance with n - 1


def test_the_five_formulas():
    assert doe.sn_ratio(Y, "smaller_is_better") == pytest.approx(-10 * math.log10((4 + 9 + 16) / 3))
    inv = (1 / 4 + 1 / 9 + 1 / 16) / 3
    assert doe.sn_ratio(Y, "larger_is_better") == pytest.approx(-10 * math.log10(inv))
    assert doe.sn_ratio(Y, "nominal_is_best") == pytest.approx(10 * math.log10(MEAN**2 / S2))
    adj = MEAN**2 / S2 - 1 / 3
    assert doe.sn_ratio(Y, "nominal_is_best_adjusted") == pytest.approx(10 * math.log10(adj))
    assert doe.sn_ratio(Y, "nominal_is_best_variance") == pytest.approx(-10 * math.log10(S2))
    assert set(doe.CHARACTERISTICS) == {
        "smaller_is_better", "larger_is_better", "nominal_is_best", "nominal_is_best_adjusted",
        "nominal_is_best_variance",
    }  # fmt: skip


def test_single_value_ratios():
    assert doe.sn_ratio([0.5], "smaller_is_better") == pytest.approx(-20 * math.log10(0.5))
    assert doe.sn_ratio([10.0], "larger_is_better") == pytest.approx(20.0)


@pytest.mark.parametrize("characteristic", doe.CHARACTERISTICS)
def test_back_transform_inverts_the_ratio(characteristic):
    rng = np.random.default_rng(0)
    y = 5 + rng.normal(0, 0.5, 4)
    eta = doe.sn_ratio(y, characteristic)
    back = doe.back_transform(eta, characteristic, replicates=4)
    expected = {
        "smaller_is_better": math.sqrt(np.mean(y**2)),
        "larger_is_better": 1 / math.sqrt(np.mean(1 / y**2)),
        "nominal_is_best": np.std(y, ddof=1) / np.mean(y),
        "nominal_is_best_adjusted": np.std(y, ddof=1) / np.mean(y),
        "nominal_is_best_variance": np.std(y, ddof=1),
    }[characteristic]
    assert back["value"] == pytest.approx(expected)
    assert back["convention"]


def test_back_transform_overflow_is_none():
    assert doe.back_transform(-1e5, "smaller_is_better")["value"] is None
