"""JSON-safe values: what every dict the solver hands out passes through.

NumPy scalars and arrays become Python numbers and lists; NaN and ±inf become None, so the
result always survives `json.dumps(..., allow_nan=False)`; bytes are dropped (None).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def json_safe(value: Any) -> Any:
    """Recursively convert `value` to plain JSON types (non-finite numbers → None)."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return [json_safe(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, bytes):
        return None
    return str(value)
