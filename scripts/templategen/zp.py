"""Linear algebra over the prime field Z_p with numpy int64 arrays.

Every function takes and returns int64 arrays with entries in [0, p). p must
be a prime below 2**31 / 2**15-ish so that products of two residues fit in
int64 comfortably (we use p = 30011; anything < 3e9 is exact).

Functions:
  inv(a, p)                     modular inverse of a scalar
  echelon(A, p)                 row echelon form by Gaussian elimination in
                                column order; returns (U, pivot_columns)
  rank(A, p)                    number of pivots
  pivot_columns(A, p)           the lexicographically first set of linearly
                                independent columns (as a sorted int array)
  rref(A, p)                    reduced row echelon form, returns (R, pivots)
  random_elements(rng, shape, p) uniform residues (nonzero with high probability)
"""

from __future__ import annotations

import numpy as np

DEFAULT_PRIME = 30011


def inv(a: int, p: int) -> int:
    """Inverse of a in Z_p (a must be nonzero mod p)."""
    a = int(a) % p
    if a == 0:
        raise ZeroDivisionError("0 has no inverse mod p")
    return pow(a, p - 2, p)


def _eliminate(A: np.ndarray, p: int, reduced: bool):
    """Gaussian elimination in column order; returns (matrix, pivot columns)."""
    M = np.array(A, dtype=np.int64) % p
    rows, cols = M.shape
    pivots = []
    r = 0
    for c in range(cols):
        if r == rows:
            break
        nz = np.flatnonzero(M[r:, c])
        if nz.size == 0:
            continue
        k = r + nz[0]
        if k != r:
            M[[r, k]] = M[[k, r]]
        M[r] = (M[r] * inv(M[r, c], p)) % p
        targets = np.arange(rows) if reduced else np.arange(r + 1, rows)
        targets = targets[(targets != r) & (M[targets, c] != 0)]
        if targets.size:
            f = M[targets, c][:, None]
            M[targets, c:] = (M[targets, c:] - f * M[r, c:][None, :]) % p
        pivots.append(c)
        r += 1
    return M, np.array(pivots, dtype=np.int64)


def echelon(A, p: int = DEFAULT_PRIME):
    """Row echelon form (pivots normalised to 1) and the pivot columns."""
    return _eliminate(A, p, reduced=False)


def rref(A, p: int = DEFAULT_PRIME):
    """Reduced row echelon form and the pivot columns."""
    return _eliminate(A, p, reduced=True)


def pivot_columns(A, p: int = DEFAULT_PRIME) -> np.ndarray:
    """Columns of the first linearly independent set when scanning left to right.

    With columns ordered [E | R | P], the pivots falling in R count the R
    monomials reducible modulo the E-columns (the rank condition of seed eq 5).
    """
    return _eliminate(A, p, reduced=False)[1]


def rank(A, p: int = DEFAULT_PRIME) -> int:
    return int(pivot_columns(A, p).size)


def random_elements(rng: np.random.Generator, shape, p: int = DEFAULT_PRIME) -> np.ndarray:
    """Uniform residues in [1, p): a generic instance of a problem over Z_p."""
    return rng.integers(1, p, size=shape, dtype=np.int64)
