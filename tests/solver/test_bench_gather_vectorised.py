"""`bench/gather_vectorised.py` (issue #7): its gather-only prototypes of the three pair passes
compute what the solver's full-list passes compute, so that the times it prints compare the
same work. (The timings themselves are the benchmark's, not a test's.)"""

from tests.solver.bench_scripts import load


def test_the_prototypes_agree_with_the_solvers_full_list_passes_on_a_stirred_cut():
    gv = load("gather_vectorised")
    run, full = gv.prepare(ppc=4, threads=1)
    checks = gv.check(run, full)
    # stirred: every compared row of the solver's results has a nonzero entry
    assert checks["smallest_row_scale"] > 0.0
    assert checks["gradient_lists_equal"]
    # the same sums in another order: round-off of the rows' largest values, no more
    for name in ("gradient", "smoothing", "force"):
        assert checks[name] < 1e-12, (name, checks[name])


def test_the_prototypes_helpers_are_the_solvers_own_compiled_with_the_numpy_error_model():
    """The same Python function as the solver's helper, under Numba's "numpy" error model (the
    solver's is the default "python"), and the same result where no divisor is zero."""
    import numpy as np

    from solver.xsph import xsph_weight

    gv = load("gather_vectorised")
    again = gv.xsph_weight
    assert again.py_func is xsph_weight.py_func
    assert again.targetoptions["error_model"] == "numpy"
    assert xsph_weight.targetoptions.get("error_model", "python") == "python"
    rho = np.linspace(4000.0, 4500.0, 7)
    got = [again(0.5, r, 0.3) for r in rho]
    want = [xsph_weight(0.5, r, 0.3) for r in rho]
    assert got == want
