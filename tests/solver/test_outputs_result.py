"""build_result end to end on a synthetic final state; JSON safety; PNG and VTK files."""

import json
import struct
import zlib

import numpy as np
import pytest

import solver
from solver.outputs import build_result, write_outputs
from solver.outputs.energy import energy_ledger, stored_elastic_energy
from solver.outputs.png import encode_png, render_particles
from solver.outputs.vtk import polydata_legacy, polydata_xml

INTERFACE_KEYS = {
    "forces": {
        "fc_n_per_mm",
        "ft_n_per_mm",
        "fc_std_n_per_mm",
        "ft_std_n_per_mm",
        "fc_n",
        "ft_n",
        "steady_window_s",
    },
    "chip": {
        "thickness_mm",
        "compression_ratio",
        "shear_angle_deg",
        "segmented",
        "h1_mm",
        "h2_mm",
        "pitch_mm",
    },
    "surface": {"ra_um", "rq_um", "rz_um", "ra_nominal_um", "outliers_removed", "note"},
    "temperatures": {"max_chip_k", "max_tool_contact_k"},
    "plastic_strain": {"min", "max"},
    "energy": {
        "tool_work_j_per_mm",
        "internal_j_per_mm",
        "kinetic_j_per_mm",
        "dissipated_j_per_mm",
        "balance_error_pct",
    },
    "health": {
        "steps",
        "particles",
        "dt_min_s",
        "dt_max_s",
        "wall_s",
        "pu_per_s",
        "nan_count",
        "max_penetration_um",
        "particles_lost",
    },
}


def synthetic_run(nan=False, thermal=True):
    scene = solver.load_scene(
        {
            "cut": {"uncut_chip_thickness_mm": 0.03, "length_mm": 0.4, "width_mm": 2.0},
            "output": {"vtk": True, "snapshots": ["plastic_strain", "von_mises"]},
        },
        tier="draft",
    )
    length, height, dx = solver.workpiece_extent(scene)
    nx, ny = round(length / dx), round(height / dx)
    X, Y = np.meshgrid((np.arange(nx) + 0.5) * dx, (np.arange(ny) + 0.5) * dx)
    x0, y0 = X.ravel(), Y.ravel()
    top, h_uc = height, 30e-6
    cut_line = top - h_uc
    tip = length - 0.4e-3
    x, y = x0.copy(), y0.copy()
    removed = (y0 > cut_line) & (x0 > tip)
    # the removed layer stands as a 2.5 h_uc thick chip on the 0° rake face, x < tip
    k = np.flatnonzero(removed)
    cols = 15  # 2.5 h_uc / dx
    x[k] = tip - (np.arange(k.size) % cols + 0.5) * dx
    y[k] = top + dx + (np.arange(k.size) // cols + 0.5) * dx
    n = x.size
    rng = np.random.default_rng(0)
    eps_p = np.where(removed, 1.5, 0.0) + rng.uniform(0, 0.1, n)
    state = {
        "x_m": x,
        "y_m": y,
        "x0_m": x0,
        "y0_m": y0,
        "vx_m_s": np.zeros(n),
        "vy_m_s": np.zeros(n),
        "rho_kg_m3": np.full(n, 4430.0),
        "p_pa": rng.normal(0, 1e8, n),
        "sxx_pa": rng.normal(0, 1e8, n),
        "syy_pa": np.zeros(n),
        "sxy_pa": np.zeros(n),
        "szz_pa": np.zeros(n),
        "eps_p": eps_p,
        "mass_kg_per_m": np.full(n, 4430.0 * dx * dx),
        "fixed": y0 < 3 * dx,
        "free_surface": np.isclose(y0, cut_line - 0.5 * dx) | removed,
    }
    if thermal:
        state["temperature_k"] = np.where(removed, 900.0, 300.0)
    if nan:
        state["eps_p"][5] = np.nan
    geometry = {
        "dx_m": dx,
        "h_m": 1.5 * dx,
        "top_y_m": top,
        "cut_line_y_m": cut_line,
        "workpiece_x_min_m": 0.0,
        "workpiece_x_max_m": length,
        "tool_tip_x_m": tip,
        "tool_start_x_m": length,
        "rake_deg": 0.0,
        "clearance_deg": 11.0,
        "edge_radius_m": 20e-6,
    }
    t = np.linspace(0, 0.4e-3 / 2.0, 201)
    record = {
        "time_s": t,
        "fc_n_per_m": np.full(t.size, 150e3),
        "ft_n_per_m": np.full(t.size, 60e3),
        "steps": 4000,
        "dt_min_s": 1e-9,
        "dt_max_s": float("inf") if nan else 2e-9,
        "wall_s": 2.0,
        "compile_s": 5.0,
        "particles": n,
        "nan_count": 0,
        "max_penetration_m": 1e-7,
        "particles_lost": 0,
        "max_tool_contact_temperature_k": float("nan") if nan else 850.0,
        "energy": {
            "tool_work_j_per_m": 30.0,
            "internal_j_per_m": 27.0,
            "kinetic_j_per_m": 1.0,
            "plastic_work_j_per_m": 25.0,
            "friction_work_j_per_m": 1.5,
            "viscous_j_per_m": 0.5,
            "contact_j_per_m": 0.2,
        },
        "snapshots": {},
    }
    return scene, state, geometry, record


def test_build_result_keys_and_values():
    scene, state, geometry, record = synthetic_run()
    result = build_result(scene, state, geometry, record)
    d = result.to_dict()
    assert d["tier"] == "draft" and d["scene"] == scene.to_dict()
    for group, keys in INTERFACE_KEYS.items():
        assert keys <= set(d[group]), group
    assert d["forces"]["fc_n_per_mm"] == pytest.approx(150.0)
    assert d["forces"]["fc_n"] == pytest.approx(300.0)
    assert d["chip"]["thickness_mm"] == pytest.approx(0.075, rel=0.03)
    assert d["chip"]["compression_ratio"] == pytest.approx(2.5, rel=0.03)
    assert d["surface"]["ra_um"] == pytest.approx(0.0, abs=1e-6)
    assert "below resolution" in d["surface"]["note"]
    assert d["temperatures"] == {"max_chip_k": 900.0, "max_tool_contact_k": 850.0}
    assert d["plastic_strain"]["max"] == pytest.approx(1.6, abs=0.01)
    assert d["health"]["pu_per_s"] == pytest.approx(state["x_m"].size * 4000 / 2.0)
    assert d["health"]["max_penetration_um"] == pytest.approx(0.1)
    assert d["energy"]["balance_error_pct"] == pytest.approx(100 * (30 - (27 + 1 + 1.7)) / 30)
    assert set(result.series) == {"time_s", "fc_n_per_mm", "ft_n_per_mm"}
    assert set(result.profile) == {"x_mm", "y_um", "mean_line_um"}
    assert set(result.snapshots) == {"plastic_strain", "von_mises"}
    assert result.snapshots["plastic_strain"].startswith(b"\x89PNG")
    assert "<VTKFile" in result.vtk["particles"]


def test_a_damage_run_carries_no_tier_error_figure():
    """The tier figures were measured without damage (solver/outputs/accuracy.py)."""
    scene, state, geometry, record = synthetic_run()
    plain = build_result(scene, state, geometry, record).to_dict()["accuracy"]
    assert plain["expected_fc_error_pct"] is not None
    damage = solver.load_scene(
        {**scene.to_dict(), "material": "A2024T351-JC", "physics": {"damage": True}},
        tier="draft",
    )
    a = build_result(damage, state, geometry, record).to_dict()["accuracy"]
    assert a["expected_fc_error_pct"] is None and a["basis"].startswith("damage on")


def test_to_dict_has_no_nan_or_inf():
    scene, state, geometry, record = synthetic_run(nan=True, thermal=False)
    record["energy"]["tool_work_j_per_m"] = 0.0
    d = build_result(scene, state, geometry, record).to_dict()
    text = json.dumps(d, allow_nan=False)
    assert "NaN" not in text and "Infinity" not in text
    assert d["health"]["dt_max_s"] is None and d["health"]["nan_count"] >= 1
    assert d["temperatures"] == {"max_chip_k": None, "max_tool_contact_k": None}
    assert d["energy"]["balance_error_pct"] is None


def test_write_outputs_files(tmp_path):
    result = build_result(*synthetic_run())
    written = {p.name for p in write_outputs(result, tmp_path / "run")}
    assert written == {
        "forces.csv",
        "surface.csv",
        "result.json",
        "plastic_strain.png",
        "von_mises.png",
        "particles.vtp",
    }
    lines = (tmp_path / "run" / "forces.csv").read_text().splitlines()
    assert lines[0] == "time_s,fc_n_per_mm,ft_n_per_mm" and len(lines) == 202
    assert float(lines[1].split(",")[1]) == pytest.approx(150.0)
    assert (tmp_path / "run" / "surface.csv").read_text().startswith("x_mm,y_um,mean_line_um\n")
    json.loads((tmp_path / "run" / "result.json").read_text())


def test_energy_ledger_definition():
    e = energy_ledger(
        {
            "tool_work_j_per_m": 10.0,
            "internal_j_per_m": 8.0,
            "kinetic_j_per_m": 0.5,
            "friction_work_j_per_m": 1.0,
        }
    )
    assert e["balance_error_pct"] == pytest.approx(5.0)
    assert e["dissipated_j_per_mm"] == pytest.approx(1e-3)
    assert e["tool_work_j_per_mm"] == pytest.approx(0.01)
    assert energy_ledger({})["balance_error_pct"] is None
    assert energy_ledger({})["unaccounted_internal_j_per_mm"] is None
    e = energy_ledger(
        {
            "internal_j_per_m": 8.0,
            "plastic_work_j_per_m": 6.0,
            "viscous_j_per_m": 1.0,
            "elastic_j_per_m": 0.5,
        }
    )
    assert e["elastic_stored_j_per_mm"] == pytest.approx(0.5e-3)
    assert e["unaccounted_internal_j_per_mm"] == pytest.approx(0.5e-3)


def test_energy_carried_off_by_eroded_fragments_closes_the_balance():
    """The 10 J/m of tool work: 6 internal in the particles left, 1 dissipated, 3 in fragments
    removed (1 kinetic, 2 internal of which 0.5 elastic); plastic 6 + viscous 1 + elastic
    0.5 + 0.5 = the 8 internal: balance 0, nothing unaccounted."""
    e = energy_ledger(
        {
            "tool_work_j_per_m": 10.0,
            "internal_j_per_m": 6.0,
            "kinetic_j_per_m": 0.0,
            "friction_work_j_per_m": 1.0,
            "eroded_kinetic_j_per_m": 1.0,
            "eroded_internal_j_per_m": 2.0,
            "eroded_elastic_j_per_m": 0.5,
            "plastic_work_j_per_m": 6.0,
            "viscous_j_per_m": 1.0,
            "elastic_j_per_m": 0.5,
        }
    )
    assert e["eroded_j_per_mm"] == pytest.approx(3e-3)
    assert e["balance_error_pct"] == pytest.approx(0.0, abs=1e-12)
    assert e["unaccounted_internal_j_per_mm"] == pytest.approx(0.0, abs=1e-15)


def test_stored_elastic_energy_by_hand():
    """Two particles of 1e-8 m³ per metre: one under p = 100 MPa only, one in pure shear
    S_xy = 50 MPa (S:S = 2 S_xy²); K = 70 GPa, G = 26 GPa."""
    rho = np.array([2700.0, 2700.0])
    mass = rho * 1e-8
    zero = np.zeros(2)
    e = stored_elastic_energy(
        mass, rho, np.array([100e6, 0.0]), zero, zero, np.array([0.0, 50e6]), zero, 70e9, 26e9
    )
    by_hand = 1e-8 * (100e6**2 / (2 * 70e9)) + 1e-8 * (2 * 50e6**2 / (4 * 26e9))
    assert e == pytest.approx(by_hand, rel=1e-12)


def decode_png(data):
    """A minimal PNG reader for the writer's own output (RGB, 8 bit, filter 0)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, chunks = 8, {}
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        tag, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + length]
        (crc,) = struct.unpack(">I", data[pos + 8 + length : pos + 12 + length])
        assert crc == zlib.crc32(tag + body) & 0xFFFFFFFF
        chunks[tag] = chunks.get(tag, b"") + body
        pos += 12 + length
    w, h, depth, colour = struct.unpack(">IIBB", chunks[b"IHDR"][:10])
    assert (depth, colour) == (8, 2) and b"IEND" in chunks
    raw = np.frombuffer(zlib.decompress(chunks[b"IDAT"]), np.uint8).reshape(h, 1 + 3 * w)
    assert np.all(raw[:, 0] == 0)
    return raw[:, 1:].reshape(h, w, 3)


def test_png_encoder_round_trip():
    img = np.random.default_rng(2).integers(0, 256, (7, 11, 3), dtype=np.uint8)
    np.testing.assert_array_equal(decode_png(encode_png(img)), img)


def test_render_particles_colours_low_and_high_values():
    x, y = np.meshgrid(np.arange(40) * 1e-5, np.arange(10) * 1e-5)
    values = np.where(x < 2e-4, 0.0, 1.0).ravel()
    img = decode_png(render_particles(x.ravel(), y.ravel(), values, 1e-5))
    mid_row = img[img.shape[0] // 3]
    colours = {tuple(c) for c in mid_row}
    assert (68, 1, 84) in colours and (253, 231, 37) in colours  # viridis ends
    assert (255, 255, 255) in colours  # background margin


def test_vtk_writers():
    x, y = np.array([0.0, 1e-5]), np.array([0.0, 2e-5])
    xml = polydata_xml(x, y, {"plastic_strain": np.array([0.1, np.nan])})
    assert (
        'NumberOfPoints="2"' in xml and 'Name="plastic_strain"' in xml and "nan" not in xml.lower()
    )
    legacy = polydata_legacy(x, y, {"p": np.array([1.0, 2.0])})
    assert legacy.splitlines()[4] == "POINTS 2 double" and "VERTICES 2 4" in legacy
