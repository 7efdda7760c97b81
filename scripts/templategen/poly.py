"""Sparse multivariate polynomials over Z_p.

A :class:`Poly` is a dict ``{exponent tuple: coefficient in [1, p)}`` over a
fixed number of variables; zero coefficients are never stored. Arithmetic:
``+ - *`` between polys, ``*`` with an int (scalar mod p), ``-p``, ``p ** k``.

Helpers:
  Poly.const(c, nvars, p), Poly.var(i, nvars, p), Poly.monomial(exps, p)
  poly.degree, poly.support (sorted monomials), poly.coeff(exps)
  poly.subs({var index: Poly})  substitution of polynomials for variables
  poly.times_monomial(exps)     multiplication by a monomial (template rows)
  det3(M)                       determinant of a 3x3 list-of-lists of Polys
  monomials_upto(nvars, degree) all exponent tuples of total degree <= degree
  grevlex_key(exps)             sort key, larger = greater in graded reverse lex
"""

from __future__ import annotations

import itertools
from typing import Iterable

from .zp import DEFAULT_PRIME

Exps = tuple


class Poly:
    __slots__ = ("terms", "nvars", "p")

    def __init__(self, terms: dict | None, nvars: int, p: int = DEFAULT_PRIME):
        self.nvars = nvars
        self.p = p
        self.terms = {}
        for e, c in (terms or {}).items():
            c = int(c) % p
            if c:
                self.terms[tuple(e)] = c

    # construction -------------------------------------------------------
    @classmethod
    def const(cls, c: int, nvars: int, p: int = DEFAULT_PRIME) -> "Poly":
        return cls({(0,) * nvars: c}, nvars, p)

    @classmethod
    def var(cls, i: int, nvars: int, p: int = DEFAULT_PRIME) -> "Poly":
        e = [0] * nvars
        e[i] = 1
        return cls({tuple(e): 1}, nvars, p)

    @classmethod
    def monomial(cls, exps: Exps, p: int = DEFAULT_PRIME, coeff: int = 1) -> "Poly":
        return cls({tuple(exps): coeff}, len(exps), p)

    # queries ------------------------------------------------------------
    @property
    def degree(self) -> int:
        return max((sum(e) for e in self.terms), default=-1)

    @property
    def support(self) -> list:
        """Monomials with nonzero coefficient, in decreasing grevlex order."""
        return sorted(self.terms, key=grevlex_key, reverse=True)

    def coeff(self, exps: Exps) -> int:
        return self.terms.get(tuple(exps), 0)

    def is_zero(self) -> bool:
        return not self.terms

    # arithmetic -----------------------------------------------------------
    def _coerce(self, other) -> "Poly":
        if isinstance(other, Poly):
            if other.nvars != self.nvars or other.p != self.p:
                raise ValueError("polynomials over different rings")
            return other
        return Poly.const(int(other), self.nvars, self.p)

    def __add__(self, other):
        other = self._coerce(other)
        t = dict(self.terms)
        for e, c in other.terms.items():
            t[e] = (t.get(e, 0) + c) % self.p
        return Poly(t, self.nvars, self.p)

    __radd__ = __add__

    def __neg__(self):
        return Poly({e: self.p - c for e, c in self.terms.items()}, self.nvars, self.p)

    def __sub__(self, other):
        return self + (-self._coerce(other))

    def __rsub__(self, other):
        return self._coerce(other) - self

    def __mul__(self, other):
        if not isinstance(other, Poly):
            s = int(other) % self.p
            return Poly({e: c * s for e, c in self.terms.items()}, self.nvars, self.p)
        other = self._coerce(other)
        t: dict = {}
        for e1, c1 in self.terms.items():
            for e2, c2 in other.terms.items():
                e = tuple(a + b for a, b in zip(e1, e2))
                t[e] = (t.get(e, 0) + c1 * c2) % self.p
        return Poly(t, self.nvars, self.p)

    __rmul__ = __mul__

    def __pow__(self, k: int):
        out = Poly.const(1, self.nvars, self.p)
        for _ in range(k):
            out = out * self
        return out

    def times_monomial(self, exps: Exps) -> "Poly":
        return Poly({tuple(a + b for a, b in zip(e, exps)): c for e, c in self.terms.items()},
                    self.nvars, self.p)

    def subs(self, values: dict) -> "Poly":
        """Substitute polynomials for variables: ``values = {var index: Poly}``
        (the result lives in the ring of those polynomials)."""
        target = next(iter(values.values()))
        out = Poly(None, target.nvars, self.p)
        for e, c in self.terms.items():
            term = Poly.const(c, target.nvars, self.p)
            for i, k in enumerate(e):
                if k:
                    term = term * (values[i] ** k)
            out = out + term
        return out

    def __repr__(self):
        return f"Poly({len(self.terms)} terms, degree {self.degree}, nvars {self.nvars})"


def det3(M) -> Poly:
    """Determinant of a 3x3 matrix of Polys (Sarrus)."""
    return (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1])
            - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0])
            + M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]))


def grevlex_key(exps: Exps):
    """Sort key of the graded reverse lexicographic order (larger key = larger monomial)."""
    return (sum(exps), tuple(-a for a in reversed(exps)))


def monomials_upto(nvars: int, degree: int, max_each: Iterable[int] | None = None) -> list:
    """All exponent tuples of total degree <= `degree` (and exponent of variable i
    <= max_each[i] if given), in decreasing grevlex order."""
    caps = list(max_each) if max_each is not None else [degree] * nvars
    out = [e for e in itertools.product(*(range(c + 1) for c in caps)) if sum(e) <= degree]
    return sorted(out, key=grevlex_key, reverse=True)
