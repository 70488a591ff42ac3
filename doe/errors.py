"""Errors of the Taguchi engine.

Every error names the thing that is wrong (a factor, a column, a run, a value) in ``field`` and
says why in ``reason``; ``str(e)`` reads ``"<field>: <reason>"``, which the API passes on as the
``detail`` of a 422.
"""

from __future__ import annotations


class DoeError(ValueError):
    """Bad input to the design or analysis functions."""

    def __init__(self, field: str, reason: str) -> None:
        super().__init__(f"{field}: {reason}")
        self.field = field
        self.reason = reason

    def __str__(self) -> str:
        return f"{self.field}: {self.reason}"


class UnknownArrayError(DoeError):
    """An array name that is not in the catalogue."""


class DesignFitError(DoeError):
    """The factors (levels, count, interactions) do not fit the array, or no array fits."""


class LevelMismatchError(DesignFitError):
    """A factor's level count does not match the column it was given."""


class ColumnError(DesignFitError):
    """A column number that does not exist, or is already taken."""


class InteractionError(DesignFitError):
    """An interaction that cannot be placed: unknown factor, unsupported array, or a clash."""


class InteractionClashError(InteractionError):
    """An interaction whose columns are already taken by a factor or another interaction."""


class FactorError(DoeError):
    """A malformed factor: empty name, duplicate name, fewer than two or repeated levels."""


class ObservationError(DoeError):
    """Observations that cannot be analysed: missing runs, NaN/inf, wrong count."""


class SignalToNoiseError(DoeError):
    """A signal-to-noise ratio that is undefined for the data (log of y <= 0, s = 0, n = 1)."""


class AnalysisOptionError(DoeError):
    """An unknown characteristic, pooling choice, ``on`` value or alpha."""
