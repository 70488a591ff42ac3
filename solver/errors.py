"""Errors raised by the solver: bad input (scene, card) and runs that went unstable.

Every error is a `SolverError`. Input errors carry `.field` (a dot path into the scene or the
card) and `.reason`, and read ``"<field>: <reason>"`` so the API can hand the text straight to
the user as a 422 `detail`. An unstable run carries `.diagnosis`, a JSON-safe dict.
"""

from __future__ import annotations

from solver.json_safe import json_safe


class SolverError(Exception):
    """Base class of every error the solver raises on purpose."""


class _FieldError(SolverError):
    def __init__(self, field: str, reason: str) -> None:
        self.field = str(field)
        self.reason = str(reason)
        super().__init__(f"{self.field}: {self.reason}")

    def __str__(self) -> str:
        return f"{self.field}: {self.reason}"

    def __reduce__(self):  # picklable across processes (Celery, multiprocessing)
        return (type(self), (self.field, self.reason))


class SceneError(_FieldError):
    """A scene field is missing, unknown, of the wrong type or out of range."""


class CardError(_FieldError):
    """A material card field is missing, unknown, of the wrong type or out of range."""


class InstabilityError(SolverError):
    """The run went unstable and was stopped; `.diagnosis` says which check, when and where.

    ``diagnosis = {"check": "nan" | "dt_collapse" | "penetration" | ..., "message": str,
    "time_s": float | None, "step": int | None,
    "where": {"particle": int | None, "x_mm": float | None, "y_mm": float | None}}``
    Non-finite numbers are replaced by None so the diagnosis is always JSON-safe.
    """

    def __init__(self, diagnosis: dict) -> None:
        diagnosis = dict(diagnosis or {})
        where = dict(diagnosis.get("where") or {})
        for key in ("particle", "x_mm", "y_mm"):
            where.setdefault(key, None)
        extra = {
            k: v
            for k, v in diagnosis.items()
            if k not in ("check", "message", "time_s", "step", "where")
        }
        self.diagnosis = json_safe(
            {
                "check": str(diagnosis.get("check", "unknown")),
                "message": str(diagnosis.get("message", "")),
                "time_s": diagnosis.get("time_s"),
                "step": diagnosis.get("step"),
                "where": where,
                **extra,
            }
        )
        super().__init__(self.__str__())

    def __str__(self) -> str:
        d = self.diagnosis
        text = f"unstable run ({d['check']}): {d['message']}"
        if d["step"] is not None or d["time_s"] is not None:
            text += f" at step {d['step']}, t = {d['time_s']} s"
        w = d["where"]
        if w.get("particle") is not None or w.get("x_mm") is not None:
            text += (
                f", particle {w.get('particle')} at x = {w.get('x_mm')} mm, y = {w.get('y_mm')} mm"
            )
        return text

    def __reduce__(self):
        return (type(self), (self.diagnosis,))
