"""Material cards (physics.md §5): data files in this folder, validated on load.

`list_cards()` returns every card shipped as ``solver/materials/*.json``; `get_card` takes a
card name or an inline card dict and returns the validated card; `card_to_params` turns a
card into the float64 array the kernels read (`solver/material_params.py`).
"""

from __future__ import annotations

import copy
import json
from functools import lru_cache
from pathlib import Path
from typing import Any

from solver.errors import CardError
from solver.materials.card import has_mie_gruneisen, validate_card
from solver.materials.params import card_to_params
from solver.validation import close_match

CARD_DIR = Path(__file__).resolve().parent
DEFAULT_CARD = "Ti6Al4V-TANH-Niu2019"

__all__ = [
    "CARD_DIR",
    "DEFAULT_CARD",
    "card_names",
    "card_to_params",
    "get_card",
    "has_mie_gruneisen",
    "list_cards",
    "validate_card",
]


@lru_cache(maxsize=1)
def _cards() -> dict[str, dict]:
    cards: dict[str, dict] = {}
    for path in sorted(CARD_DIR.glob("*.json")):
        try:
            raw = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise CardError(path.name, f"not valid JSON: {exc}") from exc
        card = validate_card(raw)
        cards[card["name"]] = card
    return cards


def card_names() -> list[str]:
    """Names of the shipped cards, sorted."""
    return sorted(_cards())


def list_cards() -> list[dict]:
    """Every shipped card (validated, defaults filled), sorted by name; copies."""
    cards = _cards()
    return [copy.deepcopy(cards[name]) for name in sorted(cards)]


def get_card(name_or_inline: Any, prefix: str = "material") -> dict:
    """A validated card from a shipped card's name or from an inline card dict.

    Names match exactly, then case-insensitively. An unknown name is a `CardError` on
    `prefix` (``"material"``) that suggests the closest card.
    """
    if isinstance(name_or_inline, dict):
        return validate_card(name_or_inline, prefix=prefix)
    if not isinstance(name_or_inline, str):
        raise CardError(prefix, f"must be a card name or an inline card, got {name_or_inline!r}")
    cards = _cards()
    if name_or_inline in cards:
        return copy.deepcopy(cards[name_or_inline])
    folded = {name.lower(): name for name in cards}
    if name_or_inline.lower() in folded:
        return copy.deepcopy(cards[folded[name_or_inline.lower()]])
    guess = close_match(name_or_inline, cards)
    hint = f"did you mean '{guess}'? " if guess else ""
    raise CardError(
        prefix, f"unknown card '{name_or_inline}'; {hint}known: {', '.join(sorted(cards))}"
    )
