"""Kerf doe: the Taguchi engine - orthogonal arrays, S/N ratios, response tables, ANOVA with
pooling, prediction at the optimum. Imports numpy, pandas, scipy (statsmodels only in tests).

>>> import doe
>>> design = doe.make_design([doe.Factor("A", [1, 2, 3]), doe.Factor("B", [10, 20, 30])])
>>> analysis = doe.analyze(design, observations, characteristic="larger_is_better")
"""

from .analysis import Analysis, analyze
from .anova import AUTO_RULES, AnovaResult, AnovaRow
from .catalogue import OrthogonalArray, full_factorial, get_array, list_arrays
from .design import Design, Factor, make_design
from .errors import (
    AnalysisOptionError,
    ColumnError,
    DesignFitError,
    DoeError,
    FactorError,
    InteractionClashError,
    InteractionError,
    LevelMismatchError,
    ObservationError,
    SignalToNoiseError,
    UnknownArrayError,
)
from .interactions import interaction_columns, interaction_table
from .prediction import Optimum
from .response import ResponseTable
from .sn import CHARACTERISTICS, back_transform, sn_ratio

__all__ = [
    "AUTO_RULES", "CHARACTERISTICS", "Analysis", "AnalysisOptionError", "AnovaResult",
    "AnovaRow", "ColumnError", "Design", "DesignFitError", "DoeError", "Factor", "FactorError",
    "InteractionClashError", "InteractionError", "LevelMismatchError", "ObservationError",
    "Optimum", "OrthogonalArray", "ResponseTable", "SignalToNoiseError", "UnknownArrayError",
    "analyze", "back_transform", "full_factorial", "get_array", "interaction_columns",
    "interaction_table", "list_arrays", "make_design", "sn_ratio",
]  # fmt: skip
