"""e_l_6pt in the second chart E32 = 1 (issue 13, item 1), for the instances
near E33 = 0: a pure translation gives E = [t]×, whose diagonal is zero, and
no frame of the division model (rotation about the distortion centre) moves
E33. Its row, E3· = (−t2, t1, 0), vanishes only where λ is unobservable
anyway (a translation along the optical axis, see f_l_8pt_f32.py).

The epipolar system and its Gauss–Jordan elimination are e_l_6pt's, so the
g_i are the same numbers; only the trailing nine monomials read differently,
E32 = 1 in place of E33 = 1:

  [E23·λ, E23, E31·λ, λ, E33·λ², E31, 1, E33·λ, E33]    in x = (E23, E31, E33, λ),

E = [[−g1, −g2, −g6], [−g3, −g4, E23], [E31, 1, E33]] and the same eleven
equations (eqs 20–22), now of degrees 4, 7, 9 (rows 1–2 of the trace
constraint) and 7 (row 3).

52 solutions, the standard monomials of degree ≤ 4 (as in E33 = 1).
Expanding every equation to total degree twelve satisfies the rank condition
(eleven does not), 1209 × 1033. Measured near pure translation (README), the
action variable and the row removal decide the stability: greedy row removal
(294 × 346) fails 1–3 % with E31 or E23 as the action variable, about 1 %
with E33, 6.5–11.5 % with λ (205 × 257); unreduced with capped multiplier
exponents and E33 as the action variable, 843 × 741, 0–0.5 %. E33 = 1:
152 × 204.
"""

from __future__ import annotations

import numpy as np

from .. import zp
from ..poly import Poly, monomials_upto
from ..template import Variant
from .e_l_6pt import box_variant, essential_system, random_g

NAME = "e_l_6pt_e32"
VARIABLES = ("E23", "E31", "E33", "lambda")
NVARS = 4
E23, E31, E33, LAM = range(NVARS)
# exponents of the 9 trailing monomials of e_l_6pt's X with E32 = 1
G_MONOMIALS = [(1, 0, 0, 1), (1, 0, 0, 0), (0, 1, 0, 1), (0, 0, 0, 1), (0, 0, 1, 2),
               (0, 1, 0, 0), (0, 0, 0, 0), (0, 0, 1, 1), (0, 0, 1, 0)]
# per-variable caps on the multipliers' exponents of the unreduced degree-12
# expansion (E33 as the action variable): (2, 2, 3, 4), 723 × 650, satisfies
# the rank condition too but fails 4.5 % of the rotation sweep at 0.3 rad
CAPS = (2, 3, 3, 6)


def reduced_system(g: list[Poly], x: list[Poly]) -> list[Poly]:
    """Eqs 20–22 from the six g_i (index 0..5)."""
    one = Poly.const(1, NVARS, g[0].p)
    E = [[-g[0], -g[1], -g[5]], [-g[2], -g[3], x[E23]], [x[E31], one, x[E33]]]
    return essential_system(E, x[LAM], g[4])


def equations(rng: np.random.Generator, p: int) -> list[Poly]:
    """A random instance over Z_p: e_l_6pt's g_i, read in this chart."""
    return reduced_system(random_g(rng, p, G_MONOMIALS), [Poly.var(i, NVARS, p) for i in range(NVARS)])


def variants() -> list[Variant]:
    """The default first: unreduced, it keeps the rows basis selection needs to
    be stable; the reduced one is smaller and fails about 1-2 % near pure
    translation (measured in the README). The template inside the support
    (39 x 95, e_l_6pt.box_variant) serves e_l_6pt beside E33 = 1 (but on
    short baselines, where the reduced one stays: README, "Session 12"),
    e_l_6pt alone first (the 843 x 741 where it drops a root or misses the
    chart rule's Newton motion: "Session 13") and e_l_6pt_box; alone and
    unchecked, it misses 1.2 % of test_translation_charts' 1000 forward
    motions (the 843 x 741: 0.5 %)."""
    degrees = [4, 7] + [9] * 6 + [7] * 3
    return [
        Variant(NAME, [monomials_upto(NVARS, 12 - d, CAPS) for d in degrees], E33, 52, "selection",
                monomials_upto(NVARS, 4), sparse_order=True,
                doc="chart E32 = 1: degree-12 expansion, multiplier exponents <= (2, 3, 3, 6), "
                    "unreduced, basis selected from P, action E33"),
        Variant("e_l_6pt_e32_small", [monomials_upto(NVARS, 12 - d) for d in degrees], E33, 52, "selection",
                monomials_upto(NVARS, 4), reduce=True, sparse_order=True,
                doc="chart E32 = 1: degree-12 expansion reduced by greedy row removal, "
                    "basis selected from P, action E33"),
        box_variant("e_l_6pt_e32_box", equations(np.random.default_rng(0), zp.DEFAULT_PRIME),
                    "chart E32 = 1: the equations inside their own support, action 1/λ, "
                    "56 eigenpairs for 52 solutions (e_l_6pt beside E33 = 1 and alone first, and e_l_6pt_box)"),
    ]
