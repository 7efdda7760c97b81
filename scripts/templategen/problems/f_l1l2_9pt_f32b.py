"""f_l1l2_9pt in the chart F32 = 1 with another eliminated block (issue 13,
item 1, experiment): the nine leading columns of the epipolar system are F11,
F12, F21, F22, F13·λ1, F13, F23·λ1, F23 and F33·λ1λ2 (X's column λ1λ2 of the
chart F33 = 1), so that the trailing seven are of degree <= 2 in
x = (F31, F33, λ1, λ2):

  [F31·λ2, λ2, F31, 1, F33·λ1, F33·λ2, F33],

and the four equations are of degrees 3, 3, 3, 5 (f_l1l2_9pt_f32: 3, 4, 4, 7):

  F33·λ1·λ2 + g9 = 0,  λ1·(−g6) + g5 = 0,  λ1·(−g8) + g7 = 0,
  det [[−g1, −g2, −g6], [−g3, −g4, −g8], [F31, 1, F33]] = 0.
"""

from __future__ import annotations

import numpy as np

from ..poly import Poly, det3, monomials_upto
from ..template import Variant
from .f_l1l2_9pt import random_g

NAME = "f_l1l2_9pt_f32b"
VARIABLES = ("F31", "F33", "lambda1", "lambda2")
NVARS = 4
F31, F33, L1, L2 = range(NVARS)
# X's columns: the block F11..F23, F33·λ1λ2, then the trailing seven
COLUMNS = [0, 1, 2, 3, 4, 5, 6, 7, 10, 8, 9, 11, 12, 13, 14, 15]
G_MONOMIALS = [(1, 0, 0, 1), (0, 0, 0, 1), (1, 0, 0, 0), (0, 0, 0, 0), (0, 1, 1, 0), (0, 1, 0, 1), (0, 1, 0, 0)]


def equations(rng: np.random.Generator, p: int) -> list[Poly]:
    """A random instance over Z_p."""
    g = random_g(rng, p, G_MONOMIALS, COLUMNS)
    x = [Poly.var(i, NVARS, p) for i in range(NVARS)]
    f13, f23 = -g[5], -g[7]
    return [x[F33] * x[L1] * x[L2] + g[8], x[L1] * f13 + g[4], x[L1] * f23 + g[6],
            det3([[-g[0], -g[1], f13], [-g[2], -g[3], f23], [x[F31], Poly.const(1, NVARS, p), x[F33]]])]


def chart_variant(name: str, degree: int, action: int, basis_degree: int, reduce: bool, doc: str,
                  caps=None) -> Variant:
    multipliers = [monomials_upto(NVARS, degree - d, caps) for d in (3, 3, 3, 5)]
    return Variant(name, multipliers, action, 24, "selection", monomials_upto(NVARS, basis_degree),
                   reduce=reduce, sparse_order=True, doc=doc)


def variants() -> list[Variant]:
    """The default first: unreduced, it keeps the rows basis selection needs to
    be stable; the reduced one is faster and fails 1-1.5 % (chart alone)."""
    return [
        chart_variant("f_l1l2_9pt_f32b_cap", 10, F31, 3, False,
                      "chart F32 = 1 with F33 l1 l2 in the block: degree-10 expansion, multiplier exponents "
                      "<= (3, 2, 4, 2) (the smallest of this shape that satisfies the rank condition), "
                      "unreduced, basis selected from P", (3, 2, 4, 2)),
        chart_variant(NAME, 10, F31, 3, True, "chart F32 = 1 with F33 l1 l2 in the block: degree-10 expansion "
                                              "reduced by greedy row removal, basis selected from P"),
    ]
