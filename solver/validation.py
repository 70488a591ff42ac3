"""Small field checks shared by the scene and the card validators.

Each check takes the value, the dot path of the field (for the message) and the error class to
raise (`SceneError` or `CardError`), and returns the value normalised to a plain Python type.
"""

from __future__ import annotations

import difflib
import math
import numbers
from collections.abc import Iterable
from typing import Any


def close_match(word: str, candidates: Iterable[str]) -> str | None:
    """The closest candidate to a misspelt field name, or None (difflib ratio ≥ 0.6)."""
    matches = difflib.get_close_matches(str(word), list(candidates), n=1, cutoff=0.6)
    return matches[0] if matches else None


def unknown_field_reason(key: str, known: Iterable[str], extra: Iterable[str] = ()) -> str:
    known = sorted(known)
    guess = close_match(key, known) or close_match(key, extra)
    hint = f"; did you mean '{guess}'?" if guess else f"; known fields: {', '.join(known)}"
    return f"unknown field '{key}'{hint}"


def join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def as_number(value: Any, field: str, error: type[Exception]) -> float:
    """A finite real number (int or float, not bool) as a Python float."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(field, f"must be a number, got {type(value).__name__} {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise error(field, f"must be a finite number, got {value!r}")
    return number


def as_integer(value: Any, field: str, error: type[Exception]) -> int:
    """A whole number; 10.0 is accepted as 10 (factor levels often arrive as floats)."""
    number = as_number(value, field, error)
    if number != int(number):
        raise error(field, f"must be a whole number, got {value!r}")
    return int(number)


def as_bool(value: Any, field: str, error: type[Exception]) -> bool:
    if not isinstance(value, bool):
        raise error(field, f"must be true or false, got {value!r}")
    return value


def as_choice(value: Any, field: str, error: type[Exception], choices: Iterable[str]) -> str:
    choices = list(choices)
    if not isinstance(value, str) or value not in choices:
        guess = close_match(str(value), choices)
        hint = f" (did you mean '{guess}'?)" if guess else ""
        raise error(field, f"must be one of {', '.join(choices)}, got {value!r}{hint}")
    return value


def in_range(
    number: float,
    field: str,
    error: type[Exception],
    low: float | None,
    high: float | None,
    why: str = "",
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Refuse a number outside [low, high] (ends excluded when `low_open` / `high_open`)."""
    too_low = low is not None and (number <= low if low_open else number < low)
    too_high = high is not None and (number >= high if high_open else number > high)
    if too_low or too_high:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        left = "(" if low_open else "["
        right = ")" if high_open else "]"
        reason = f"{number:g} is outside {left}{lo}, {hi}{right}"
        raise error(field, f"{reason}: {why}" if why else reason)
    return number
