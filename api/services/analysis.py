"""`GET /studies/{id}/analysis`: `doe.analyze` over the study's observations."""

from __future__ import annotations

from typing import Any

import doe
from api.errors import ApiError
from api.services import designs
from api.services.serialize import run_values
from db.models import Study


def parse_pool(pool: str | None, factor_names: list[str]) -> str | list[str]:
    """``none`` | ``auto`` | a comma list of terms (factor names or ``A×B``/``AxB``)."""
    text = (pool or "none").strip()
    if text.lower() in ("", "none"):
        return "none"
    if text.lower() == "auto":
        return "auto"
    terms = []
    for part in text.split(","):
        term = part.strip()
        if not term:
            continue
        if term not in factor_names and ("x" in term or "*" in term) and "×" not in term:
            a, _, b = term.replace("*", "x").partition("x")
            if a in factor_names and b in factor_names:
                term = f"{a}×{b}"
        terms.append(term)
    return terms


def study_design(study: Study) -> doe.Design:
    """The study's design, rebuilt from its array, factors and interactions.

    The stored columns are tried first, then the automatic placement in the same array; the
    one whose run table matches the study's runs is the study's design.
    """
    expected = [r.levels for r in study.runs if r.kind == "normal"]
    interactions = study.interactions or []
    tries = [
        [{"name": f.name, "levels": list(f.levels), "column": f.column} for f in study.factors],
        [{"name": f.name, "levels": list(f.levels)} for f in study.factors],
    ]
    for factors in tries:
        try:
            design = designs.make_design(factors, interactions, study.array)
        except doe.DoeError:
            continue
        if [row["levels"] for row in design.run_table()] == expected:
            return design
    raise ApiError(
        409, f"design: study {study.id}'s design cannot be rebuilt from its array and factors"
    )


def observations_by_run(study: Study) -> list[list[float]]:
    runs = [r for r in study.runs if r.kind == "normal"]
    missing = [r.number for r in runs if not run_values(r)]
    if missing:
        listed = ", ".join(str(n) for n in missing)
        raise ApiError(
            409,
            f"observations: run{'s' if len(missing) > 1 else ''} {listed} of study {study.id} "
            f"{'have' if len(missing) > 1 else 'has'} no observations yet "
            f"(PUT /studies/{study.id}/runs/{{number}}/observations, or launch the simulations)",
        )
    return [run_values(r) for r in runs]


def analyze(study: Study, on: str, pool: str | None, alpha: float) -> dict[str, Any]:
    names = [f.name for f in study.factors]
    observations = observations_by_run(study)
    if on == "raw" and len({len(v) for v in observations}) > 1:
        counts = ", ".join(f"run {i}: {len(v)}" for i, v in enumerate(observations, start=1))
        raise ApiError(
            409, f"observations: on=raw needs the same number of replicates in every run ({counts})"
        )
    result = doe.analyze(
        study_design(study),
        observations,
        characteristic=study.response_characteristic,
        on=on,
        pool=parse_pool(pool, names),
        alpha=alpha,
    )
    body = result.to_dict()
    body.setdefault("study_id", study.id)
    return body
