"""Arithmetic in the Galois fields GF(q), q in {2, 3, 4, 5}, used to generate the arrays.

Elements are the integers 0..q-1. For prime q this is arithmetic mod q. For q = 4 the elements
are polynomials over GF(2) written as 2-bit integers (2 = alpha, 3 = alpha^2 = alpha + 1, with
alpha^2 + alpha + 1 = 0): addition is XOR, not addition mod 4 — Z4 is not a field and an
"L16(4^5)" built mod 4 is not orthogonal (Hedayat, Sloane & Stufken 1999, Sect. 3.4).
"""

from __future__ import annotations

from functools import cache

import numpy as np

PRIME_POWERS = (2, 3, 4, 5)


@cache
def tables(q: int) -> tuple[np.ndarray, np.ndarray]:
    """(addition table, multiplication table) of GF(q), as q x q integer arrays."""
    if q not in PRIME_POWERS:
        raise ValueError(f"GF({q}) is not supported")
    idx = np.arange(q)
    if q == 4:
        add = idx[:, None] ^ idx[None, :]
        # alpha^k for k = 0, 1, 2 is 1, 2, 3; multiply by adding exponents mod 3
        log = {1: 0, 2: 1, 3: 2}
        exp = {0: 1, 1: 2, 2: 3}
        mul = np.zeros((4, 4), dtype=np.int64)
        for a in range(1, 4):
            for b in range(1, 4):
                mul[a, b] = exp[(log[a] + log[b]) % 3]
        return add, mul
    return (idx[:, None] + idx[None, :]) % q, (idx[:, None] * idx[None, :]) % q


def inverse(q: int, a: int) -> int:
    """Multiplicative inverse of a != 0 in GF(q)."""
    _, mul = tables(q)
    return int(np.nonzero(mul[a] == 1)[0][0])


def normalise(q: int, vector: tuple[int, ...]) -> tuple[int, ...]:
    """The scalar multiple of a non-zero vector whose first non-zero entry is 1.

    Two columns of a generated array carry the same effect (are the same projective point) exactly
    when their vectors normalise to the same tuple.
    """
    _, mul = tables(q)
    lead = next(v for v in vector if v)
    inv = inverse(q, lead)
    return tuple(int(mul[inv, v]) for v in vector)


def combine(q: int, u: tuple[int, ...], v: tuple[int, ...], lam: int) -> tuple[int, ...]:
    """u + lam * v over GF(q)."""
    add, mul = tables(q)
    return tuple(int(add[a, mul[lam, b]]) for a, b in zip(u, v, strict=True))
