"""Request bodies of the public HTTP contract (architecture.md), separate from the ORM models.

Every body forbids unknown fields, so a misspelt key is a 422 naming it rather than a value
silently ignored. Responses are plain dicts built by the services: their shape is the contract.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

Characteristic = Literal[
    "smaller_is_better",
    "larger_is_better",
    "nominal_is_best",
    "nominal_is_best_adjusted",
    "nominal_is_best_variance",
]
FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]
Level = int | FiniteFloat | str


class Body(BaseModel):
    model_config = ConfigDict(extra="forbid")


class FactorIn(Body):
    name: str = Field(min_length=1, max_length=40)
    levels: list[Level] = Field(min_length=2, max_length=64)
    unit: str | None = Field(default=None, max_length=32)
    parameter: str | None = Field(
        default=None,
        max_length=100,
        description="scene field the factor sets; required for simulated studies",
    )
    column: int | None = Field(default=None, ge=1, description="1-based array column")

    @field_validator("levels")
    @classmethod
    def _distinct(cls, levels: list[Level]) -> list[Level]:
        if len({repr(v) for v in levels}) != len(levels):
            raise ValueError("levels must be distinct")
        return levels


class ResponseIn(Body):
    output: str = Field(
        default="surface.ra_um",
        min_length=1,
        max_length=100,
        description='dot path into the run result, e.g. "surface.ra_um"',
    )
    characteristic: Characteristic = "smaller_is_better"


class DesignIn(Body):
    """The part of a study that fixes the design: factors, interactions, array."""

    array: str | None = Field(
        default=None, max_length=16, description="chosen automatically when absent"
    )
    factors: list[FactorIn] = Field(min_length=1, max_length=63)
    interactions: list[tuple[str, str]] = Field(default_factory=list, max_length=100)


class StudyIn(DesignIn):
    name: str = Field(min_length=1, max_length=200)
    response: ResponseIn = Field(default_factory=ResponseIn)
    mode: Literal["simulated", "measured"] = "simulated"
    replicates: int = Field(default=1, ge=1, le=50)
    scene: dict[str, Any] = Field(default_factory=dict, description="base scene")
    tier: Literal["draft", "standard", "fine"] | None = None


class PreviewIn(StudyIn):
    """`POST /designs/preview` takes a study body; only the design fields matter."""

    name: str = Field(default="preview", max_length=200)


# A measured value beyond these magnitudes is a typo, and its square over- or underflows in the
# S/N ratios (found by hypothesis: 1e200 raised OverflowError inside doe.sn_ratio, a 500).
MAX_OBSERVATION_MAGNITUDE = 1e12
MIN_OBSERVATION_MAGNITUDE = 1e-12


class ObservationsIn(Body):
    values: list[FiniteFloat] = Field(min_length=1, max_length=1000)
    by: str | None = Field(default=None, max_length=200, description="who measured")

    @field_validator("values")
    @classmethod
    def _magnitude(cls, values: list[float]) -> list[float]:
        for i, v in enumerate(values):
            if v != 0 and not MIN_OBSERVATION_MAGNITUDE <= abs(v) <= MAX_OBSERVATION_MAGNITUDE:
                raise ValueError(
                    f"values[{i}] = {v!r}: a measured value must be 0 or of magnitude "
                    f"{MIN_OBSERVATION_MAGNITUDE:g}..{MAX_OBSERVATION_MAGNITUDE:g}"
                )
        return values


class ScheduleIn(Body):
    name: str | None = Field(default=None, max_length=200)
    cron: str = Field(
        min_length=1, max_length=100, description='five-field cron expression, e.g. "0 2 * * *"'
    )
    template: StudyIn
    enabled: bool = True
    launch: bool = True


class SchedulePatch(Body):
    enabled: bool | None = None
    cron: str | None = Field(default=None, min_length=1, max_length=100)
    name: str | None = Field(default=None, max_length=200)


class ConfirmIn(Body):
    replicates: int | None = Field(
        default=None, ge=1, le=50, description="how many confirmation runs to add (default 1)"
    )
    pool: str = "auto"
    on: Literal["sn", "raw"] = "sn"
    alpha: float = Field(default=0.05, gt=0, lt=1)
