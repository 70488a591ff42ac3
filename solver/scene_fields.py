"""The scene's fields (physics.md §1): type, default, allowed range and the reason for it.

One table, `FIELDS`, drives validation (`solver.scene.load_scene`), defaults, the dot paths
that `apply_parameters` accepts and the factor picker (`SCENE_PARAMETERS`). Units are those
the user writes: degrees, µm, mm, m/min.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Field:
    kind: str  # "number" | "int" | "bool" | "choice" | "material" | "snapshots" | "number_or_null"
    default: object
    low: float | None = None
    high: float | None = None
    why: str = ""
    choices: tuple = ()
    low_open: bool = False


TIERS = {"draft": 6, "standard": 10, "fine": 20}
MIN_PARTICLES_PER_CHIP = 4
SNAPSHOT_FIELDS = ("plastic_strain", "temperature", "von_mises", "pressure", "damage")

FIELDS: dict[str, Field] = {
    "material": Field("material", "Ti6Al4V-TANH-Niu2019"),
    "tool.rake_deg": Field(
        "number",
        0.0,
        -30.0,
        45.0,
        "rake angles beyond −30..45° are outside the validated tool model",
    ),
    "tool.clearance_deg": Field(
        "number",
        11.0,
        1.0,
        30.0,
        "a clearance below 1° rubs the flank along the whole cut; above 30° the wedge is too weak to be a cutting tool",
    ),
    "tool.edge_radius_um": Field(
        "number", 20.0, 0.0, 200.0, "edge radii above 200 µm are not cutting tools in this model"
    ),
    "cut.speed_m_min": Field(
        "number",
        120.0,
        1.0,
        3000.0,
        "below 1 m/min the explicit run needs far too many steps; above 3000 m/min is beyond the material models' rate range",
    ),
    "cut.uncut_chip_thickness_mm": Field("number", 0.1, 0.005, 2.0, "h_uc between 5 µm and 2 mm"),
    "cut.length_mm": Field("number", 0.5, 0.05, 20.0, "the cut must be 0.05–20 mm long"),
    "cut.width_mm": Field(
        "number",
        1.0,
        0.0,
        1000.0,
        "the width only scales N/mm to N and must be positive",
        low_open=True,
    ),
    "friction": Field("number", 0.3, 0.0, 2.0, "the Coulomb coefficient must lie in 0..2"),
    "resolution.particles_per_chip": Field(
        "int",
        10,
        MIN_PARTICLES_PER_CHIP,
        100,
        "below 4 particles across h_uc the chip is not resolved (physics.md §1); above 100 use a shorter cut",
    ),
    "resolution.smoothing_ratio": Field(
        "number",
        1.5,
        1.2,
        2.0,
        "h/dx must lie in 1.2–2.0 for a filled, stable cubic-spline support",
    ),
    # 0: the lattice as built. k > 0: every free particle displaced by up to
    # workpiece.LATTICE_JITTER_DX · dx in x and y (uniform, seeded with k), far below the
    # resolution; a cut is weakly chaotic, so seeds give the run-to-run scatter of a result
    # (docs/accuracy.md "Run-to-run scatter"). A study's simulated replicate r runs with the
    # scene's seed + r − 1 (worker/runs.py), so replicates measure that scatter.
    "resolution.lattice_seed": Field(
        "int",
        0,
        0,
        2**31 - 1,
        "the lattice seed must lie in 0..2147483647 (0 = the lattice as built)",
    ),
    "physics.thermal": Field("choice", "adiabatic", choices=("adiabatic", "conduction", "off")),
    # off by default: with physics.md §3's rule (D ≥ 1: no deviatoric stress, no tension) an
    # A2024 cut runs to the end, its chip breaking up, but its F_c is ~0.4–0.6 of the cut
    # without damage and of the measurement (docs/stability.md and docs/validation.md, session 12)
    "physics.damage": Field("bool", False),
    "physics.artificial_stress": Field("bool", True),
    # R from the kernel-smoothed stress (artificial_stress.py), on by default since session 10:
    # with R from each particle's own stress the term does spurious work (Ti6Al4V fine tier:
    # −24…−27 % of the tool's work, A2024 200 m/min standard −26 %), smoothed 1–4 % at every
    # tier, the tensile instability still held (docs/validation.md, "the artificial stress
    # does work, and R from the kernel-smoothed stress"); false gives Gray 2001's own-stress R
    "physics.artificial_stress_smoothing": Field("bool", True),
    # friction's v_t from the slip this step would end with (contact.py), on by default since
    # session 10: with the start-of-step v_t friction was not monotone in μ (Ti6Al4V ppc 4,
    # 120 m/min: F_t 25 / 49 / 36 N/mm at μ 0 / 0.3 / 1) and grew with cutting speed as
    # ρ dx v_t/Δt (docs/validation.md, "Friction at low sliding speed"); false: as printed
    "physics.friction_predicted_slip": Field("bool", True),
    "physics.xsph": Field("bool", True),
    # 0 (off) by default: every periodic re-initialisation measured made the A2024 cutting
    # force fall with cutting speed through the step count (−24 / −30 / −53 % at 800 / 400 /
    # 200 m/min with MLS every 25 steps), while without it F_c is flat in speed as measured
    # (−16 / −13 / −15 %, draft); docs/validation.md, "Density re-initialisation".
    "physics.density_reinit_interval": Field(
        "int", 0, 0, 1000, "steps between MLS density re-initialisations (0 = never)"
    ),
    "physics.kernel_correction": Field("bool", True),
    # on by default (2026-12-13): the stress part of the pair force takes each side's
    # kernel-correction matrix, Σ_j m_j (σ_i/ρ_i² L_i + σ_j/ρ_j² L_j)·∇_i W_ij (Bonet & Lok 1999),
    # still antisymmetric pair by pair, so the symmetric, momentum-conserving form physics.md §2
    # asks for; its energy equation is the stress power of the corrected velocity gradient. The
    # uncorrected force did less work than the corrected strain rate dissipated (plastic work
    # 1.41× the tool's work, Ti6Al4V draft; 1.02× with it) and left the plate first-order soft.
    # A2024 (physics.md §8), F_c against 987–996 N: draft +2.2 / +2.1 / −6.8 % at 800 / 400 /
    # 200 m/min, standard 800 +0.9 % (off: −15.7 / −13.4 / −14.5 %, standard −12.1 %).
    # docs/validation.md, "Oscillating plate and the momentum correction" and "A2024".
    "physics.momentum_correction": Field("bool", True),
    "physics.artificial_viscosity_alpha": Field(
        "number", 1.0, 0.0, 5.0, "Monaghan α must lie in 0..5"
    ),
    "physics.artificial_viscosity_beta": Field(
        "number", 1.0, 0.0, 5.0, "Monaghan β must lie in 0..5"
    ),
    "physics.contact_stiffness": Field(
        "number", 1.0, 0.1, 1.0, "the penalty factor α_c must lie in 0.1–1 (physics.md §4)"
    ),
    "physics.cfl": Field(
        "number", 0.3, 0.05, 0.5, "the CFL number must lie in 0.05–0.5 for a stable explicit step"
    ),
    "physics.eos": Field("choice", "linear", choices=("linear", "mie_gruneisen")),
    # off by default (issue #6): since session 24 it freezes only particles exactly at rest
    # and thaws them in the step a disturbance reaches them (solver/freezing.py), so a run
    # with it on is the run without it (the default Ti6Al4V draft cut to the last bit on four
    # seeds, the A2024 one to a rounding on three); but an undamped workpiece never comes back
    # to rest, so it skips only the far field while the tool approaches: ~0.4 % of the
    # particle-steps, no time saved that a timing can see (docs/performance.md, "Freezing
    # exactly at rest"). Opt in with "physics": {"freeze": true}.
    "physics.freeze": Field("bool", False),
    "output.snapshots": Field("snapshots", ("plastic_strain",), choices=SNAPSHOT_FIELDS),
    "output.vtk": Field("bool", False),
    "output.outlier_rule_um": Field(
        "number",
        0.5,
        0.0,
        1000.0,
        "the nominal-line outlier threshold must be positive",
        low_open=True,
    ),
    "output.nose_radius_mm": Field(
        "number_or_null",
        None,
        0.0,
        50.0,
        "a tool nose radius must be positive (≤ 50 mm)",
        low_open=True,
    ),
}

SECTIONS = sorted({path.split(".")[0] for path in FIELDS if "." in path})
TOP_LEVEL = sorted({path.split(".")[0] for path in FIELDS})


def _picker(parameter, label, unit, low, high, kind="number"):
    spec = FIELDS[parameter]
    return {
        "parameter": parameter,
        "label": label,
        "unit": unit,
        "default": spec.default,
        "min": low,
        "max": high,
        "kind": kind,
        "limit_min": spec.low,
        "limit_max": spec.high,
    }


def scene_parameters(card_names: list[str]) -> list[dict]:
    """The scene fields a Taguchi factor may set, with ranges sensible for Ti-6Al-4V cuts.

    `min`/`max` are the picker's suggested range; `limit_min`/`limit_max` what the scene
    validator accepts.
    """
    return [
        _picker("tool.rake_deg", "Rake angle", "deg", -10.0, 20.0),
        _picker("tool.clearance_deg", "Clearance angle", "deg", 3.0, 15.0),
        _picker("tool.edge_radius_um", "Edge radius", "µm", 0.0, 60.0),
        _picker("cut.speed_m_min", "Cutting speed", "m/min", 20.0, 300.0),
        _picker("cut.uncut_chip_thickness_mm", "Uncut chip thickness (feed)", "mm", 0.02, 0.3),
        _picker("friction", "Friction coefficient", "", 0.0, 1.0),
        {
            "parameter": "material",
            "label": "Material card",
            "unit": "",
            "default": FIELDS["material"].default,
            "min": None,
            "max": None,
            "kind": "card",
            "choices": list(card_names),
        },
        _picker("resolution.particles_per_chip", "Particles per chip thickness", "", 4, 20, "int"),
    ]
