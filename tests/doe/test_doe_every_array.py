"""Every array end to end: one factor per column, random data, ANOVA against least squares.

For an array of strength 2 the column SS are orthogonal: their sum plus the least-squares
residual of the all-columns model is S_T, and the model has full rank sum(L - 1).
"""

import numpy as np
import pytest

import doe

NAMES = [a.name for a in doe.list_arrays()]


def dummy_matrix(rows: np.ndarray) -> np.ndarray:
    cols = [np.ones(rows.shape[0])]
    for j in range(rows.shape[1]):
        for level in range(2, rows[:, j].max() + 1):
            cols.append((rows[:, j] == level).astype(float))
    return np.column_stack(cols)


@pytest.mark.parametrize("name", NAMES)
def test_column_ss_are_orthogonal_and_complete(name):
    oa = doe.get_array(name)
    factors = [
        doe.Factor(f"X{j + 1}", list(range(v)), column=j + 1) for j, v in enumerate(oa.levels)
    ]
    design = doe.make_design(factors, array=name)
    assert design.columns == {f"X{j + 1}": j + 1 for j in range(oa.columns)}
    rng = np.random.default_rng(oa.runs)
    y = rng.normal(10, 1, oa.runs)
    a = doe.analyze(design, [[v] for v in y], characteristic="larger_is_better", on="raw")
    x = dummy_matrix(oa.rows)
    assert np.linalg.matrix_rank(x) == 1 + oa.dof
    beta, *_ = np.linalg.lstsq(x, y, rcond=None)
    resid = float(np.sum((y - x @ beta) ** 2))
    assert a.anova.error["dof"] == oa.runs - 1 - oa.dof
    assert a.anova.error["ss"] == pytest.approx(resid, abs=1e-9)
    assert sum(r.ss for r in a.anova.rows) + resid == pytest.approx(a.anova.total["ss"])
