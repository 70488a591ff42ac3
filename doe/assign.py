"""Column assignment: which columns of an array each factor and interaction occupies.

A depth-first search in the spirit of Taguchi's linear graphs (Phadke 1989, Ch. 7): factors in
interactions are placed first, and a placement is kept only if every requested interaction
between placed factors lands on columns that are still free. Odd factors are fitted by

- dummy levels: an L-level factor in a column of more levels repeats its levels cyclically in
  the extra column levels (Phadke 1989, Sect. 7.5) - the unused contrast goes to the error;
- column merging: a 4-level (or, with a dummy level, 3-level) factor in a 2-level generated
  array takes columns i, j and i XOR j (Phadke 1989, Sect. 7.6).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from .catalogue import OrthogonalArray
from .errors import (
    ColumnError,
    DesignFitError,
    InteractionClashError,
    InteractionError,
    LevelMismatchError,
)
from .interactions import interaction_columns, span_columns

MAX_NODES = 20000


@dataclass(frozen=True)
class Placement:
    """Where one factor sits: one column, or a merged triple (i, j, i^j) of 2-level columns."""

    columns: tuple[int, ...]
    column_levels: int  # levels the placement offers (4 for a merged triple)
    merged: bool = False


def interaction_name(a: str, b: str) -> str:
    return f"{a}×{b}"


def _candidates(array: OrthogonalArray, n_levels: int, column: int | None, name: str):
    if column is not None:
        if not 1 <= column <= array.columns:
            raise ColumnError(
                f"factors.{name}.column",
                f"column {column} does not exist in {array.name} (columns 1..{array.columns})",
            )
        have = array.levels[column - 1]
        if have < n_levels:
            raise LevelMismatchError(
                f"factors.{name}.column",
                f"factor {name} has {n_levels} levels but column {column} of {array.name} has {have}",
            )
        return [Placement((column,), have)]
    exact = [Placement((c,), n_levels) for c, v in enumerate(array.levels, 1) if v == n_levels]
    dummy = [Placement((c,), v) for c, v in enumerate(array.levels, 1) if v > n_levels]
    dummy.sort(key=lambda p: p.column_levels)
    merged = []
    if array.q == 2 and n_levels in (3, 4):
        n = array.columns
        for i, j in itertools.combinations(range(1, n + 1), 2):
            if i ^ j > j:
                merged.append(Placement((i, j, i ^ j), 4, merged=True))
        if n_levels == 4:
            return merged
        return dummy + merged  # a 3-level factor: dummy in a 4-level column first
    return exact + dummy


def assign(
    array: OrthogonalArray,
    factors: list,
    interactions: list[tuple[str, str]],
    prune: bool = True,
    max_nodes: int = MAX_NODES,
):
    """Placements {factor: Placement} and interaction columns {"A×B": [cols]} for ``array``.

    ``prune`` uses the symmetry of the generated arrays (see the comment in the search); the
    tests check that it finds a placement exactly when the exhaustive search does.

    Raises ``DesignFitError`` (or a subclass naming the factor/column) when the factors cannot
    be placed.
    """
    if array.construction == "full factorial":
        places = {f.name: Placement((k,), array.levels[k - 1]) for k, f in enumerate(factors, 1)}
        return places, {interaction_name(a, b): [] for a, b in interactions}
    if len(factors) > array.columns:
        raise DesignFitError(
            "factors", f"{len(factors)} factors but {array.name} has {array.columns} columns"
        )
    top = max(array.levels) if array.q != 2 else 4
    for f in factors:
        if len(f.levels) > top:
            raise LevelMismatchError(
                f"factors.{f.name}",
                f"factor {f.name} has {len(f.levels)} levels; columns of {array.name} hold at most "
                f"{max(array.levels)}",
            )
    need = sum(3 if _merge_need(array, f) and array.q == 2 else 1 for f in factors)
    if need > array.columns:
        raise DesignFitError(
            "factors", f"the factors need {need} columns (merged ones 3) but {array.name} has "
            f"{array.columns}",
        )  # fmt: skip
    by_name = {f.name: f for f in factors}
    partners: dict[str, list[str]] = {f.name: [] for f in factors}
    for a, b in interactions:
        partners[a].append(b)
        partners[b].append(a)
    _check_explicit(array, factors, interactions, by_name)
    order = sorted(
        factors,
        # merged factors first (they need structured triples); otherwise the user's order
        key=lambda f: (f.column is None, -len(partners[f.name]), -_merge_need(array, f)),
    )
    cands = {f.name: _candidates(array, len(f.levels), f.column, f.name) for f in order}
    for f in order:
        if not cands[f.name]:
            raise LevelMismatchError(
                f"factors.{f.name}",
                f"no column of {array.name} ({array.label}) holds {len(f.levels)} levels",
            )
    nodes = [0]
    placed: dict[str, Placement] = {}
    inter: dict[str, list[int]] = {}

    # the symmetry argument needs every projective point as a column: pure generated arrays
    symmetric = array.vectors is not None and prune
    deepest: list = [-1, ""]  # the furthest the search got, and the clash that stopped it

    def owner(col: int, extra: dict[str, list[int]]) -> str:
        for name, p in placed.items():
            if col in p.columns:
                return f"factor {name}"
        for name, cols in {**inter, **extra}.items():
            if col in cols:
                return f"interaction {name}"
        return "the factor being placed"

    def clash(k: int, text: str) -> None:
        if k > deepest[0]:
            deepest[0], deepest[1] = k, text

    def dfs(k: int, used: set[int]) -> bool:
        nodes[0] += 1
        if nodes[0] > max_nodes:
            return False
        if k == len(order):
            return True
        f = order[k]
        span_placed = span_columns(array, [c for q in placed.values() for c in q.columns]) if (
            symmetric and placed) else frozenset()  # fmt: skip
        tried_outside = False
        free = [p for p in cands[f.name] if not used.intersection(p.columns)]
        if not free:
            kind = "merged column triple" if cands[f.name][0].merged else "column"
            clash(k, f"no free {kind} is left for factor {f.name} ({len(f.levels)} levels); "
                     f"taken: {sorted(used)}")  # fmt: skip
        for p in free:
            if symmetric and not span_placed.intersection(span_columns(array, list(p.columns))):
                # Placements independent of everything placed so far are equivalent under the
                # collineations that fix that span pointwise: trying one of them is enough.
                if tried_outside:
                    continue
                tried_outside = True
            taken = used | set(p.columns)
            new: dict[str, list[int]] = {}
            ok = True
            for g in partners[f.name]:
                if g not in placed:
                    continue
                try:
                    cols = interaction_columns(array, list(placed[g].columns), list(p.columns))
                except InteractionError:
                    if not array.has_interaction_table:
                        raise
                    ok = False
                    break
                hit = sorted(taken.intersection(cols))
                if hit:
                    name = _pair_name(interactions, f.name, g)
                    clash(k, f"{name} needs column(s) {cols} but column {hit[0]} is taken by "
                             f"{owner(hit[0], new)} (with {f.name} on {list(p.columns)})")  # fmt: skip
                    ok = False
                    break
                taken |= set(cols)
                new[_pair_name(interactions, f.name, g)] = cols
            if not ok:
                continue
            placed[f.name] = p
            inter.update(new)
            if dfs(k + 1, taken):
                return True
            del placed[f.name]
            for key in new:
                del inter[key]
        return False

    if not dfs(0, set()):
        what = "the factors" + (" and interactions" if interactions else "")
        text = f"{what} cannot be placed in {array.name} ({array.label}) without a clash"
        if deepest[1]:
            text += f"; the closest try: {deepest[1]}"
        elif nodes[0] > max_nodes:
            text += f" (search stopped after {max_nodes} placements)"
        raise DesignFitError("array", text)
    ordered = {
        interaction_name(a, b): sorted(inter[interaction_name(a, b)]) for a, b in interactions
    }
    return {f.name: placed[f.name] for f in factors}, ordered


def _merge_need(array: OrthogonalArray, f) -> int:
    return len(f.levels) if array.q == 2 and len(f.levels) > 2 else 0


def tricks(placements: dict[str, Placement], factors) -> int:
    """How many factors need a dummy level or a merged column (fewer is better)."""
    n = {f.name: len(f.levels) for f in factors}
    return sum(p.merged or p.column_levels > n[name] for name, p in placements.items())


def _pair_name(interactions, x: str, y: str) -> str:
    for a, b in interactions:
        if {a, b} == {x, y}:
            return interaction_name(a, b)
    raise KeyError((x, y))


def _check_explicit(array, factors, interactions, by_name) -> None:
    """Clashes among user-given columns, reported with the colliding columns named."""
    owner: dict[int, str] = {}
    for f in factors:
        if f.column is None:
            continue
        if f.column in owner:
            raise ColumnError(
                f"factors.{f.name}.column",
                f"column {f.column} is already taken by {owner[f.column]}",
            )
        owner[f.column] = f"factor {f.name}"
    for a, b in interactions:
        fa, fb = by_name[a], by_name[b]
        if fa.column is None or fb.column is None:
            continue
        if not (1 <= fa.column <= array.columns and 1 <= fb.column <= array.columns):
            continue  # reported by _candidates with the factor's name
        cols = interaction_columns(array, [fa.column], [fb.column])
        for c in cols:
            if c in owner:
                raise InteractionClashError(
                    "interactions",
                    f"{interaction_name(a, b)} needs column(s) {cols} of {array.name} but column "
                    f"{c} is already taken by {owner[c]}",
                )
        for c in cols:
            owner[c] = f"interaction {interaction_name(a, b)}"
