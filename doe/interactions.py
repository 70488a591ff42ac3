"""Interaction tables of the generated arrays (Taguchi 1987; Phadke 1989, App. C).

Each column of a generated L(q^k) array is a projective point: its GF(q) coefficient vector up
to a non-zero multiple. The interaction of columns with vectors u and v lives in the q - 1
columns u + lambda v (lambda != 0): for q = 2 that is the single column i XOR j, for L27 the
two columns of u + v and u + 2v (columns 1 x 2 -> 3, 4), for L16(4^5) three columns.

Merged arrays (L8(4^1 2^4), the L16 mixed ones, L32(2^1 4^9)) take their interactions from the
2-level array they were merged from; an interaction that lands on part of a 4-level column has
no column of its own there and is refused.

A factor may occupy several columns (a 4-level factor merged from 2-level columns i, j, i^j).
Then the A x B interaction occupies every column of span(A u B) that is in neither span(A) nor
span(B) - (L_A - 1)(L_B - 1) degrees of freedom, as it must.
"""

from __future__ import annotations

from functools import cache

from . import galois
from .catalogue import OrthogonalArray, get_array
from .errors import InteractionError


@cache
def _point_index(name: str) -> dict[tuple[int, ...], int]:
    array = get_array(name)
    return {galois.normalise(array.q, v): j + 1 for j, v in enumerate(array.vectors)}


def span_columns(array: OrthogonalArray, columns: list[int]) -> frozenset[int]:
    """Every column whose effect lies in the span of the given columns (them included)."""
    return _span(array.name, tuple(sorted(set(columns))))


@cache
def _span(name: str, columns: tuple[int, ...]) -> frozenset[int]:
    array = get_array(name)
    q = array.q
    add, mul = galois.tables(q)
    zero = (0,) * len(array.vectors[0])
    space = {zero}  # every vector of the subspace, grown one generator at a time
    for c in columns:
        v = array.vectors[c - 1]
        if v in space:
            continue
        space |= {
            tuple(int(add[x, mul[lam, y]]) for x, y in zip(u, v, strict=True))
            for u in space
            for lam in range(1, q)
        }
    index = _point_index(name)
    return frozenset(index[galois.normalise(q, u)] for u in space if u != zero)


def interaction_columns(array: OrthogonalArray, cols_a: list[int], cols_b: list[int]) -> list[int]:
    """Columns carrying the interaction of the factors on ``cols_a`` and ``cols_b``."""
    if not array.has_interaction_table:
        raise InteractionError(
            "interactions",
            f"array {array.name} has no interaction table (its interactions are spread over "
            "many columns); use a generated array (L4, L8, L16, L32, L9, L27, L81, L16(4^5), "
            "L64(4^21), L25)",
        )
    if array.vectors is None:
        return _merged_interaction(array, cols_a, cols_b)
    return list(_interaction(array.name, tuple(sorted(cols_a)), tuple(sorted(cols_b))))


def _merged_interaction(array: OrthogonalArray, cols_a: list[int], cols_b: list[int]) -> list[int]:
    """A merged array's interaction, through the 2-level array its columns were merged from."""
    parent = get_array(array.parent)
    groups = array.parent_columns
    pa = [c for m in cols_a for c in groups[m - 1]]
    pb = [c for m in cols_b for c in groups[m - 1]]
    wanted = set(interaction_columns(parent, pa, pb))
    out = []
    for m, group in enumerate(groups, 1):
        hit = wanted & set(group)
        if hit and hit != set(group):
            raise InteractionError(
                "interactions",
                f"the interaction of columns {sorted(cols_a)} and {sorted(cols_b)} of {array.name} "
                f"falls on part of its 4-level column {m} ({parent.name} columns {list(group)}); "
                f"use {parent.name} with column merging instead",
            )
        if hit:
            out.append(m)
    if {c for m in out for c in groups[m - 1]} != wanted:
        raise InteractionError(
            "interactions",
            f"the interaction of columns {sorted(cols_a)} and {sorted(cols_b)} of {array.name} "
            f"falls on {parent.name} columns that {array.name} leaves out",
        )
    return out


@cache
def _interaction(name: str, cols_a: tuple[int, ...], cols_b: tuple[int, ...]) -> tuple[int, ...]:
    array = get_array(name)
    span_a, span_b = span_columns(array, cols_a), span_columns(array, cols_b)
    if span_a & span_b:
        raise InteractionError(
            "interactions",
            f"columns {sorted(cols_a)} and {sorted(cols_b)} share effects {sorted(span_a & span_b)}",
        )
    return tuple(sorted(span_columns(array, cols_a + cols_b) - span_a - span_b))


def interaction_table(array: str | OrthogonalArray) -> dict[tuple[int, int], list[int] | None]:
    """{(i, j): columns of the i x j interaction} for every pair of columns i < j.

    In a merged array a pair whose interaction falls on part of a 4-level column maps to None.
    """
    array = get_array(array)
    n = array.columns
    table: dict[tuple[int, int], list[int] | None] = {}
    for i in range(1, n + 1):
        for j in range(i + 1, n + 1):
            try:
                table[(i, j)] = interaction_columns(array, [i], [j])
            except InteractionError:
                table[(i, j)] = None
    return table
