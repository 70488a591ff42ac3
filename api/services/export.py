"""`GET /studies/{id}/export.csv`: one line per observation, with the run's levels and figures."""

from __future__ import annotations

import csv
import io

from sqlalchemy.orm import object_session

from api.services.serialize import run_values, sn_of
from db.models import RunResult, Study

RESULT_COLUMNS = ("fc_n_per_mm", "ft_n_per_mm", "ra_um", "rz_um", "chip_thickness_mm", "wall_s")


def study_csv(study: Study) -> str:
    session = object_session(study)
    results: dict[tuple[int, int], RunResult] = {}
    if session is not None:
        run_ids = [r.id for r in study.runs]
        if run_ids:
            for res in session.query(RunResult).filter(RunResult.run_id.in_(run_ids)):
                results[(res.run_id, res.replicate)] = res
    names = [f.name for f in study.factors]
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(
        [
            "study_id",
            "run",
            "kind",
            *names,
            "status",
            "replicate",
            "source",
            "value",
            "sn",
            *RESULT_COLUMNS,
        ]
    )
    for run in study.runs:
        sn = sn_of(run_values(run), study.response_characteristic)
        levels = [run.levels.get(n) for n in names]
        lines = [(o.replicate, o.source, o.value) for o in run.observations] or [(None, None, None)]
        for replicate, source, value in lines:
            res = results.get((run.id, replicate or 1))
            figures = [getattr(res, c) if res is not None else None for c in RESULT_COLUMNS]
            writer.writerow(
                [
                    study.id,
                    run.number,
                    run.kind,
                    *levels,
                    run.status,
                    replicate,
                    source,
                    value,
                    sn,
                    *figures,
                ]
            )
    return out.getvalue()
