"""Property-based tests (hypothesis) of the validation at the boundary: scene, card, design.

Whatever the input, the validator returns a result or raises its own clear error
(`SceneError` / `CardError` / `DoeError`, whose text names a field), never anything else, and
never takes long: every example has a deadline, and the whole file is bounded by
``max_examples``.
"""

from __future__ import annotations

import copy
import json
import string

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import doe
import solver
from solver.scene_fields import FIELDS

PROFILE = settings(
    max_examples=150,
    deadline=2000,  # ms per example: a hang or a pathological input shows as a failure
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)

json_leaf = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**30), max_value=10**30)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=20)
)
json_value = st.recursive(
    json_leaf,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=10), inner, max_size=4)
    ),
    max_leaves=12,
)
# values that look like what a user writes for a field, edges included
field_value = (
    st.floats(allow_nan=True, allow_infinity=True)
    | st.integers(min_value=-(10**20), max_value=10**20)
    | st.sampled_from(["", "abc", "1e9", "draft", "adiabatic", "linear", "plastic_strain"])
    | st.booleans()
    | st.none()
    | st.lists(st.sampled_from(["plastic_strain", "temperature", "bogus"]), max_size=3)
)


def _clear(exc: solver.SolverError) -> None:
    field = getattr(exc, "field", None)
    assert isinstance(field, str), exc  # empty only when the user's own key was empty
    assert str(exc).startswith(f"{field}: ") and len(str(exc)) > len(field) + 4, str(exc)


@st.composite
def scenes(draw) -> dict:
    """A scene dict built from the real field names (most inputs get past the shape checks)."""
    paths = draw(st.lists(st.sampled_from(sorted(FIELDS)), max_size=6, unique=True))
    scene: dict = {}
    for path in paths:
        parts = path.split(".")
        target = scene
        for part in parts[:-1]:
            target = target.setdefault(part, {})
        target[parts[-1]] = draw(field_value)
    return scene


@PROFILE
@given(scene=scenes() | st.dictionaries(st.text(max_size=12), json_value, max_size=5))
def test_load_scene_gives_a_scene_or_a_clear_error(scene: dict) -> None:
    before = copy.deepcopy(scene)
    try:
        result = solver.load_scene(scene, max_particles=400_000)
    except (solver.SceneError, solver.CardError) as exc:
        _clear(exc)
    else:
        data = result.to_dict()
        json.dumps(data, allow_nan=False)  # the normalised scene is strict JSON
        assert 0 < result.estimate_particles() <= 400_000
    assert scene == before or scene != scene  # validation never mutates its input (NaN != NaN)


@PROFILE
@given(scene=json_value)
def test_load_scene_refuses_any_non_object(scene) -> None:
    if isinstance(scene, dict):
        return
    with pytest.raises(solver.SceneError):
        solver.load_scene(scene)


BASE_CARD = solver.get_card("Ti6Al4V-JC-Johnson")


@st.composite
def cards(draw) -> dict:
    card = copy.deepcopy(BASE_CARD)
    card["name"] = draw(st.text(max_size=30))
    for _ in range(draw(st.integers(0, 4))):
        section = draw(st.sampled_from([None, "flow_stress", "eos"]))
        target = card if section is None else card.setdefault(section, {})
        if not isinstance(target, dict):
            break
        key = draw(st.sampled_from(sorted(target) + ["bogus"]))
        target[key] = draw(field_value | json_value)
    return card


@PROFILE
@given(card=cards() | st.dictionaries(st.text(max_size=12), json_value, max_size=6) | json_value)
def test_card_validation_gives_a_card_or_a_clear_error(card) -> None:
    try:
        result = solver.get_card(card)
    except solver.CardError as exc:
        _clear(exc)
    else:
        json.dumps(result, allow_nan=False)
    # the same card inline in a scene: a scene or a clear error, never anything else
    try:
        solver.load_scene({"material": card, "resolution": {"particles_per_chip": 4}})
    except (solver.SceneError, solver.CardError) as exc:
        _clear(exc)


names = st.text(alphabet=string.ascii_letters + "×_ ", min_size=0, max_size=4)
level = st.integers(-5, 5) | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=3)


@st.composite
def designs(draw) -> tuple[list[dict], list, object]:
    factors = [
        {
            "name": draw(names),
            "levels": draw(st.lists(level, min_size=0, max_size=6)),
            "column": draw(st.none() | st.integers(-2, 40) | st.booleans()),
        }
        for _ in range(draw(st.integers(0, 9)))
    ]
    pool = [f["name"] for f in factors] + ["Z"]
    interactions = draw(
        st.lists(st.tuples(st.sampled_from(pool), st.sampled_from(pool)), max_size=4)
    )
    array = draw(
        st.none()
        | st.sampled_from(["L4", "L8", "L9", "L12", "L16", "L18", "L27", "L81", "l9", "X", ""])
        | st.integers(0, 100)
    )
    return factors, interactions, array


@PROFILE
@given(design=designs())
def test_make_design_gives_a_design_or_a_clear_error(design) -> None:
    factor_dicts, interactions, array = design
    try:
        factors = [doe.Factor(**f) for f in factor_dicts]
        result = doe.make_design(factors, interactions=interactions, array=array)
    except doe.DoeError as exc:
        assert str(exc).split(": ", 1)[0], str(exc)
        assert ": " in str(exc), str(exc)
    else:
        table = result.run_table()
        assert len(table) >= 2
        json.dumps(result.to_dict(), default=str)


@settings(max_examples=60, deadline=5000, suppress_health_check=[HealthCheck.too_slow])
@given(
    values=st.lists(
        st.just(0.0)
        | st.floats(min_value=1e-12, max_value=1e12)
        | st.floats(min_value=-1e12, max_value=-1e-12),
        min_size=0,
        max_size=4,
    )
)
def test_analysis_of_observations_the_api_admits(values) -> None:
    """Any values api.schemas.ObservationsIn admits (finite, 0 or 1e-12..1e12 in magnitude)
    give an analysis or a DoeError. Unbounded magnitudes (1e200) raised OverflowError and
    'math domain error' inside doe.sn_ratio: the API caps them at the boundary."""
    design = doe.make_design([doe.Factor("A", [1, 2]), doe.Factor("B", [1, 2])], array="L4")
    observations = [list(values) for _ in range(4)]
    for characteristic in ("smaller_is_better", "larger_is_better", "nominal_is_best"):
        try:
            result = doe.analyze(design, observations, characteristic=characteristic)
        except doe.DoeError as exc:
            assert ": " in str(exc)
        else:
            json.dumps(result.to_dict(), allow_nan=False)
