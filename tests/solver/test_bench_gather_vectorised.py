"""`bench/gather_vectorised.py` (issue #7): its vectorised full-list passes compute what the
solver's full-list passes compute, so that the times it prints compare the
same work. (The timings themselves are the benchmark's, not a test's.)"""

from tests.solver.bench_scripts import load


def test_the_vectorised_passes_agree_with_the_solvers_full_list_passes_on_a_stirred_cut():
    gv = load("gather_vectorised")
    run, full = gv.prepare(ppc=4, threads=1)
    checks = gv.check(run, full)
    # stirred: every compared row of the solver's results has a nonzero entry
    assert checks["smallest_row_scale"] > 0.0
    assert checks["gradient_lists_equal"]
    # the same sums in another order: round-off of the rows' largest values, no more
    for name in ("gradient", "smoothing", "force"):
        assert checks[name] < 1e-12, (name, checks[name])


def test_the_vectorised_force_pass_is_the_solvers_own_code_under_the_numpy_error_model():
    """The force variant is st.force_pass's own Python code, with the helpers it calls (and
    theirs) compiled again likewise; the solver's own stay on Numba's default model."""
    from solver import step as st
    from solver.artificial_viscosity import monaghan_pi

    gv = load("gather_vectorised")
    again = gv.force_gather
    assert again.py_func.__code__ is st.force_pass.py_func.__code__
    assert again.targetoptions["error_model"] == "numpy"
    helper = again.py_func.__globals__["monaghan_pi"]
    assert helper.py_func.__code__ is monaghan_pi.py_func.__code__
    assert helper.targetoptions["error_model"] == "numpy"
    assert st.force_pass.targetoptions.get("error_model", "python") == "python"
    assert st.force_pass.py_func.__globals__["monaghan_pi"] is monaghan_pi
    args = (-3.0, 2e-12, 1.5e-6, 5000.0, 4430.0, 1.0, 2.0)
    assert helper(*args) == monaghan_pi(*args)
