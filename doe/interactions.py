"""Interaction tables of the generated arrays (Taguchi 1987; Phadke 1989, App. C).

Each column of a generated L(q^k) array is a projective point: its GF(q) coefficient vector up
to a non-zero multiple. The interaction of columns with vectors u and v lives in the q - 1
columns u + lambda v (lambda != 0): for q = 2 that is the single column i XOR j, for L27 the
two columns of u + v and u + 2v (columns 1 x 2 -> 3, 4), for L16(4^5) three columns.

A factor may occupy several columns (a 4-level factor merged from 2-level columns i, j, i^j).
Then the A x B interaction occupies every column of span(A u B) that is in neither span(A) nor
span(B) - (L_A - 1)(L_B - 1) degrees of freedom, as it must.
"""

from __future__ import annotations

import itertools
from functools import cache

from . import galois
from .catalogue import OrthogonalArray, get_array
from .errors import InteractionError


@cache
def _point_index(name: str) -> dict[tuple[int, ...], int]:
    array = get_array(name)
    return {galois.normalise(array.q, v): j + 1 for j, v in enumerate(array.vectors)}


def span_columns(array: OrthogonalArray, columns: list[int]) -> set[int]:
    """Every column whose effect lies in the span of the given columns (them included)."""
    q, vecs = array.q, array.vectors
    add, mul = galois.tables(q)
    basis = [vecs[c - 1] for c in columns]
    out = set()
    for coeffs in itertools.product(range(q), repeat=len(basis)):
        if not any(coeffs):
            continue
        acc = [0] * len(basis[0])
        for c, b in zip(coeffs, basis, strict=True):
            acc = [int(add[x, mul[c, y]]) for x, y in zip(acc, b, strict=True)]
        if any(acc):
            out.add(_point_index(array.name)[galois.normalise(q, tuple(acc))])
    return out


def interaction_columns(array: OrthogonalArray, cols_a: list[int], cols_b: list[int]) -> list[int]:
    """Columns carrying the interaction of the factors on ``cols_a`` and ``cols_b``."""
    if not array.has_interaction_table:
        raise InteractionError(
            "interactions",
            f"array {array.name} has no interaction table (its interactions are spread over "
            "many columns); use a generated array (L4, L8, L16, L32, L9, L27, L81, L16(4^5), "
            "L64(4^21), L25)",
        )
    span_a, span_b = span_columns(array, cols_a), span_columns(array, cols_b)
    if span_a & span_b:
        raise InteractionError(
            "interactions",
            f"columns {sorted(cols_a)} and {sorted(cols_b)} share effects {sorted(span_a & span_b)}",
        )
    return sorted(span_columns(array, list(cols_a) + list(cols_b)) - span_a - span_b)


def interaction_table(array: str | OrthogonalArray) -> dict[tuple[int, int], list[int]]:
    """{(i, j): columns of the i x j interaction} for every pair of columns i < j."""
    array = get_array(array)
    n = array.columns
    return {
        (i, j): interaction_columns(array, [i], [j])
        for i in range(1, n + 1)
        for j in range(i + 1, n + 1)
    }
