"""f_l1l2_9pt in the chart F32 = 1 with another eliminated block (issue 13,
item 1): the nine leading columns of the epipolar system are F11,
F12, F21, F22, F13·λ1, F13, F23·λ1, F23 and F33·λ1λ2 (X's column λ1λ2 of the
chart F33 = 1), so that the trailing seven are of degree <= 2 in
x = (F31, F33, λ1, λ2):

  [F31·λ2, λ2, F31, 1, F33·λ1, F33·λ2, F33],

and the four equations are of degrees 3, 3, 3, 5 (with F31·λ2 in the block, as
for F33 = 1: 3, 4, 4, 7):

  F33·λ1·λ2 + g9 = 0,  λ1·(−g6) + g5 = 0,  λ1·(−g8) + g7 = 0,
  det [[−g1, −g2, −g6], [−g3, −g4, −g8], [F31, 1, F33]] = 0.
"""

from __future__ import annotations

import numpy as np

from .. import zp
from ..poly import Poly, det3, monomials_upto
from ..template import Variant, support_box_variant
from .f_l1l2_9pt import random_g

NAME = "f_l1l2_9pt_f32"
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


def chart_variant(name: str, degree: int, action: int, basis_degree: int, reduce: bool | str, doc: str,
                  caps=None, redundant_rows: int = 0) -> Variant:
    multipliers = [monomials_upto(NVARS, degree - d, caps) for d in (3, 3, 3, 5)]
    return Variant(name, multipliers, action, 24, "selection", monomials_upto(NVARS, basis_degree),
                   reduce=reduce, sparse_order=True, doc=doc, redundant_rows=redundant_rows)


def variants() -> list[Variant]:
    """The default first: the degree-10 expansion with multiplier exponents
    <= (3, 2, 4, 2) (531 x 461, the smallest of this shape that satisfies the
    rank condition) without 46 of its 94 linearly dependent rows, 485 x 461.
    The dependent rows that stay give basis selection an overdetermined P
    block: keeping 0, 24, 48 or all 94 of them fails 0.33, 0.11, 0.03 and
    0.03 % of 10 000 generic instances (λ in [-2, 0.5], README). Greedy row
    removal of the same expansion (280 x 304) fails 0.30 %, of the full
    degree-10 expansion (283 x 307) 0.99 %."""
    caps = (3, 2, 4, 2)
    return [
        chart_variant(NAME, 10, F31, 3, "dependent",
                      "chart F32 = 1 with F33 l1 l2 in the block: degree-10 expansion, multiplier exponents "
                      "<= (3, 2, 4, 2), 48 of its 94 dependent rows kept (the lowest-degree ones), basis "
                      "selected from P", caps, 48),
        chart_variant(NAME + "_small", 10, F31, 3, True, caps=caps,
                      doc="chart F32 = 1 with F33 l1 l2 in the block: the same expansion reduced by greedy row "
                          "removal, basis selected from P (benchmark-only: f_l1l2_9pt_small_chart32)"),
        box_variant(NAME + "_box"),
    ]


def box_variant(name: str) -> Variant:
    """The template inside the support box grown by F33·λ1, F31 and F33: 68 x 101
    with 1/λ2 as the action, 33 eigenpairs for the 24 solutions (a redundant
    solving set), the best of the growths by up to four monomials of degree
    <= 2 (none reduces with 30 or fewer; README, session 10). It loses roots on
    a few instances; the solver falls back to the 280 x 304 there, and then to
    the 485 x 461 (f32_solve_whole in solvers/f_l1l2_9pt.cpp)."""
    return support_box_variant(name, equations(np.random.default_rng(0), zp.DEFAULT_PRIME), L2, -1, 33,
                               "the equations inside their support box grown by F33 l1, F31 and F33, action "
                               "1/l2, 33 eigenpairs for 24 solutions",
                               grow=((0, 1, 1, 0), (1, 0, 0, 0), (0, 1, 0, 0)))
