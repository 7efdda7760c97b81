"""f_l1l2_9pt in the second chart F32 = 1 (issue 13, item 1), for the
instances near F33 = 0: a pure translation gives F = [t]×, whose diagonal is
zero, and no frame of the division model (rotation and scaling about the
distortion centre) moves F33 (see f_l_8pt_f32.py).

The epipolar system and its Gauss–Jordan elimination are f_l1l2_9pt's (the
same 16 columns, the same leading nine), so the g_i are the same numbers; only
the trailing seven monomials read differently, F32 = 1 in place of F33 = 1:

  [λ2, F33·λ1λ2, F31, 1, F33·λ1, F33·λ2, F33]    in x = (F31, F33, λ1, λ2).

The same four equations (eq 14), now of degrees 3, 4, 4, 7:

  F31·λ2 + g9 = 0,  λ1·(−g6) + g5 = 0,  λ1·(−g8) + g7 = 0,
  det [[−g1, −g2, −g6], [−g3, −g4, −g8], [F31, 1, F33]] = 0.

24 solutions, the standard monomials of degree ≤ 3 (the permissible set).
The action variable is F31; expanding every equation to total degree twelve
satisfies the rank condition (eleven does not), 1831 × 1408, and greedy row
removal leaves 295 × 319 (λ2 as the action variable: 330 × 354).
"""

from __future__ import annotations

import numpy as np

from ..poly import Poly, monomials_upto
from ..template import Variant
from .f_l1l2_9pt import chart_system, random_g

NAME = "f_l1l2_9pt_f32"
VARIABLES = ("F31", "F33", "lambda1", "lambda2")
NVARS = 4
F31, F33, L1, L2 = range(NVARS)
# exponents of the 7 trailing monomials of f_l1l2_9pt's X with F32 = 1
G_MONOMIALS = [(0, 0, 0, 1), (0, 1, 1, 1), (1, 0, 0, 0), (0, 0, 0, 0), (0, 1, 1, 0), (0, 1, 0, 1), (0, 1, 0, 0)]


def equations(rng: np.random.Generator, p: int) -> list[Poly]:
    """A random instance over Z_p: f_l1l2_9pt's g_i, read in this chart."""
    x = [Poly.var(i, NVARS, p) for i in range(NVARS)]
    return chart_system(random_g(rng, p, G_MONOMIALS), x, [x[F31], Poly.const(1, NVARS, p), x[F33]])


def variants() -> list[Variant]:
    multipliers = [monomials_upto(NVARS, 12 - d) for d in (3, 4, 4, 7)]
    return [Variant(NAME, multipliers, F31, 24, "selection", monomials_upto(NVARS, 3),
                    reduce=True, sparse_order=True,
                    doc="chart F32 = 1: degree-12 expansion reduced by greedy row removal, "
                        "basis selected from P (chart-wip's; benchmark-only: f_l1l2_9pt_a_chart32)")]
