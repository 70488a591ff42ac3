"""Material cards: the shipped cards, validation errors, the flat parameter array."""

import copy
import json

import numpy as np
import pytest

import solver
from solver import material_params as mp
from solver.materials import CARD_DIR, card_names, card_to_params, get_card, validate_card

SHIPPED = [
    "A2024T351-JC",
    "AISI1045-JC-Jaspers",
    "AISI4340-JC",
    "OFHC-Cu-JC",
    "Ti6Al4V-JC-Johnson",
    "Ti6Al4V-TANH-Niu2019",
    "Ti6Al4V-TANH-Niu2019-NMswapped",
]


def test_all_cards_of_physics_md_are_shipped_and_valid():
    assert card_names() == SHIPPED
    cards = solver.list_cards()
    assert [c["name"] for c in cards] == SHIPPED
    for path in CARD_DIR.glob("*.json"):
        raw = json.loads(path.read_text())
        assert raw["name"] == path.stem
        validate_card(raw)


def test_table_values_land_in_the_cards():
    ti = get_card("Ti6Al4V-TANH-Niu2019")
    fs = ti["flow_stress"]
    assert (fs["model"], fs["A_mpa"], fs["B_mpa"], fs["C"]) == ("tanh", 968.0, 380.0, 0.02)
    assert (fs["n"], fs["m"], fs["a"], fs["b"], fs["c"], fs["d"], fs["r"]) == (
        0.577,
        0.421,
        0.05,
        2.0,
        1.0,
        1.0,
        5.0,
    )
    assert (fs["melt_temperature_k"], fs["room_temperature_k"]) == (1878.0, 298.0)
    swapped = get_card("Ti6Al4V-TANH-Niu2019-NMswapped")["flow_stress"]
    assert (swapped["n"], swapped["m"]) == (0.421, 0.577)
    al = get_card("A2024T351-JC")
    assert al["flow_stress"]["melt_temperature_k"] == 793.0
    assert [al["damage"][k] for k in ("D1", "D2", "D3", "D4", "D5")] == [
        0.13,
        0.13,
        -1.5,
        0.011,
        0.0,
    ]
    assert get_card("AISI1045-JC-Jaspers")["conductivity_w_mk"] is None
    assert get_card("AISI1045-JC-Jaspers")["flow_stress"]["room_temperature_k"] == 300.0
    assert get_card("OFHC-Cu-JC")["conductivity_w_mk"] == 386.0


def test_card_to_params_si_and_elastic_constants():
    p = card_to_params(get_card("Ti6Al4V-TANH-Niu2019"))
    assert p.shape == (mp.SIZE,) and p.dtype == np.float64
    e, nu = 113.8e9, 0.342
    assert p[mp.YOUNGS] == e
    assert p[mp.SHEAR] == pytest.approx(e / (2 * (1 + nu)))  # ≈ 42.4 GPa, physics.md §5
    assert p[mp.SHEAR] == pytest.approx(42.4e9, rel=1e-3)
    assert p[mp.BULK] == pytest.approx(e / (3 * (1 - 2 * nu)))
    assert p[mp.A] == 968e6 and p[mp.B] == 380e6
    assert p[mp.FLOW_MODEL] == mp.TANH and p[mp.TANH_r] == 5.0
    assert p[mp.EPS_DOT_0] == 1.0 and p[mp.HAS_DAMAGE_DATA] == 0.0
    assert p[mp.EOS_MODEL] == mp.EOS_LINEAR and p[mp.MG_C0] == 5130.0
    q = card_to_params(get_card("A2024T351-JC"), eos_model="mie_gruneisen")
    assert q[mp.FLOW_MODEL] == mp.JOHNSON_COOK and q[mp.HAS_DAMAGE_DATA] == 1.0
    assert q[mp.D3] == -1.5 and q[mp.EOS_MODEL] == mp.EOS_MIE_GRUNEISEN
    assert card_to_params(get_card("AISI1045-JC-Jaspers"))[mp.CONDUCTIVITY] == 0.0
    assert np.all(np.isfinite(q))


def test_get_card_by_name_is_forgiving_about_case_and_suggests():
    assert get_card("ofhc-cu-jc")["name"] == "OFHC-Cu-JC"
    with pytest.raises(solver.CardError) as err:
        get_card("AISI-4340")
    assert err.value.field == "material"
    assert "AISI4340-JC" in err.value.reason


def test_get_card_returns_copies():
    card = get_card("OFHC-Cu-JC")
    card["density_kg_m3"] = 1.0
    assert get_card("OFHC-Cu-JC")["density_kg_m3"] == 8960.0


def _inline(**changes):
    card = copy.deepcopy(get_card("AISI4340-JC"))
    card["name"] = "custom"
    for path, value in changes.items():
        target = card
        parts = path.split("__")
        for part in parts[:-1]:
            target = target[part]
        if value is KeyError:
            del target[parts[-1]]
        else:
            target[parts[-1]] = value
    return card


@pytest.mark.parametrize(
    "changes, field",
    [
        ({"poisson_ratio": 0.5}, "poisson_ratio"),
        ({"poisson_ratio": 0.0}, "poisson_ratio"),
        ({"youngs_modulus_gpa": -1.0}, "youngs_modulus_gpa"),
        ({"density_kg_m3": float("nan")}, "density_kg_m3"),
        ({"density_kg_m3": "7800"}, "density_kg_m3"),
        ({"flow_stress__melt_temperature_k": 250.0}, "flow_stress.melt_temperature_k"),
        ({"flow_stress__A_mpa": KeyError}, "flow_stress.A_mpa"),
        ({"flow_stress__model": "zerilli"}, "flow_stress.model"),
        ({"flow_stress__yield": 1.0}, "flow_stress.yield"),
        ({"flow_stress__m": float("inf")}, "flow_stress.m"),
        ({"name": ""}, "name"),
        ({"colour": "grey"}, "colour"),
        ({"conductivity_w_mk": 0.0}, "conductivity_w_mk"),
        ({"eos": {"model": "mie_gruneisen", "c0_m_s": 4500.0}}, "eos.s1"),
        ({"damage": {"D1": 0.1}}, "damage.D2"),
    ],
)
def test_bad_cards_name_the_field(changes, field):
    with pytest.raises(solver.CardError) as err:
        validate_card(_inline(**changes))
    assert err.value.field == field
    assert str(err.value) == f"{field}: {err.value.reason}"


def test_tanh_card_needs_its_constants():
    card = copy.deepcopy(get_card("Ti6Al4V-TANH-Niu2019"))
    del card["flow_stress"]["r"]
    with pytest.raises(solver.CardError, match=r"flow_stress\.r"):
        validate_card(card)


def test_defaults_filled_and_prefix_used_for_inline_cards():
    card = _inline(
        flow_stress__room_temperature_k=KeyError, flow_stress__reference_strain_rate=KeyError
    )
    del card["eos"]
    out = validate_card(card)
    assert out["flow_stress"]["room_temperature_k"] == 298.0
    assert out["flow_stress"]["reference_strain_rate"] == 1.0
    assert out["eos"] == {"model": "linear"}
    with pytest.raises(solver.CardError) as err:
        get_card(_inline(poisson_ratio=0.7))
    assert err.value.field == "material.poisson_ratio"
