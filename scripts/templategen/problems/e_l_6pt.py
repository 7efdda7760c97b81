"""E + λ from 6 points (seed §4.2), in the project convention u2ᵀ E u1 = 0 with
u_i = (x_i, y_i, 1 + λ r_i²) on calibrated coordinates and E33 = 1.

Expanding u2ᵀ E u1 gives 15 monomials (E13, E23 pair with r1² of image 1,
E31, E32 with r2² of image 2, λ² with r1² r2²). The seed's §4.2.1 vector,
transposed to our convention, with E23 moved next to E23·λ (the order the
C++ solvers share with f_l_8pt; the g_i do not depend on it):

  X = [E11, E12, E21, E22, E13·λ, E13, E23·λ, E23, E31·λ, E32·λ, λ², E31, E32, λ, 1]

Gauss–Jordan elimination of the 6×15 system leaves rows LT_i + g_i = 0 (eq 18)
with g_i linear in the last 9 monomials (degree ≤ 2 in x = (E23, E31, E32, λ)).
Then (eq 19) E11 = −g1, E12 = −g2, E21 = −g3, E22 = −g4, E13 = −g6 and, with
E of eq 23, the eleven equations in x:

  λ·(−g6) + g5 = 0                       (eq 20, degree 3)
  det E = 0                              (eq 21, degree 5)
  2 E Eᵀ E − trace(E Eᵀ) E = 0           (eq 22, nine entries: rows 1–2 of
                                          degree 6, row 3 of degree 5)

52 solutions (seed §4.2.1). The permissible basis set is every monomial of
degree ≤ 4 (seed §4.2.2); box_variant instead lives inside the system's own
95 monomials (e_l_6pt solves on it first, README "Session 13"). The seed's action variable is E31; measured over
Z_p-reduced templates on real data, λ as the action variable is both more
accurate (median log10 λ error about one digit lower) and reduces to a
smaller template (152 × 204 against 236 × 288), so the default uses λ and
the seed's own templates keep E31.
"""

from __future__ import annotations

import numpy as np

from .. import zp
from ..poly import Poly, det3, monomials_upto
from ..template import Variant, support_box_variant

NAME = "e_l_6pt"
VARIABLES = ("E23", "E31", "E32", "lambda")
NVARS = 4
E23, E31, E32, LAM = range(NVARS)
# exponents of the 9 trailing monomials of X, the support of every g_i
G_MONOMIALS = [(1, 0, 0, 1), (1, 0, 0, 0), (0, 1, 0, 1), (0, 0, 1, 1), (0, 0, 0, 2),
               (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1), (0, 0, 0, 0)]


def epipolar_rows(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """The 6×15 coefficient matrix of u2ᵀ E u1 = 0 in the monomial order X."""
    a, b = x1[:, 0], x1[:, 1]
    c, d = x2[:, 0], x2[:, 1]
    r1, r2 = a * a + b * b, c * c + d * d
    one = np.ones_like(a)
    return np.stack([c * a, c * b, d * a, d * b, c * r1, c, d * r1, d, r2 * a, r2 * b,
                     r1 * r2, a, b, r1 + r2, one], axis=1)


def essential_matrix(g: list[Poly], x: list[Poly]) -> list[list[Poly]]:
    """E of eq 23 (in our convention) from the six g_i and the variable polys x."""
    one = Poly.const(1, NVARS, g[0].p)
    return [[-g[0], -g[1], -g[5]], [-g[2], -g[3], x[E23]], [x[E31], x[E32], one]]


def trace_constraint(E: list[list[Poly]]) -> list[Poly]:
    """The nine entries of 2 E Eᵀ E − trace(E Eᵀ) E (eq 22), row-major."""
    EEt = [[E[i][0] * E[j][0] + E[i][1] * E[j][1] + E[i][2] * E[j][2] for j in range(3)]
           for i in range(3)]
    tr = EEt[0][0] + EEt[1][1] + EEt[2][2]
    return [(EEt[i][0] * E[0][j] + EEt[i][1] * E[1][j] + EEt[i][2] * E[2][j]) * 2 - tr * E[i][j]
            for i in range(3) for j in range(3)]


def essential_system(E: list[list[Poly]], lam: Poly, g5: Poly) -> list[Poly]:
    """Eqs 20–22 for E (either chart's entries) and λ."""
    return [lam * E[0][2] + g5, det3(E), *trace_constraint(E)]


def reduced_system(g: list[Poly], x: list[Poly]) -> list[Poly]:
    """Eqs 20–22 from the six g_i (index 0..5)."""
    return essential_system(essential_matrix(g, x), x[LAM], g[4])


def random_g(rng: np.random.Generator, p: int, g_monomials: list[tuple]) -> list[Poly]:
    """The six g_i of a random instance over Z_p (random point coordinates,
    G–J elimination mod p), the trailing monomials read as `g_monomials`."""
    pts = zp.random_elements(rng, (6, 4), p)
    R, piv = zp.rref(epipolar_rows(pts[:, :2], pts[:, 2:]) % p, p)
    if list(piv) != list(range(6)):
        raise ArithmeticError("non-generic instance (G–J pivots)")
    return [Poly({m: R[i, 6 + k] for k, m in enumerate(g_monomials)}, NVARS, p) for i in range(6)]


def equations(rng: np.random.Generator, p: int) -> list[Poly]:
    """A random instance over Z_p."""
    return reduced_system(random_g(rng, p, G_MONOMIALS), [Poly.var(i, NVARS, p) for i in range(NVARS)])


def seed_multipliers() -> list[list[tuple]]:
    """The seed's §4.2.2 expansion: every equation times all monomials that keep
    it within total degree eight (356 rows, 378 monomials)."""
    degrees = [3, 5] + [6] * 6 + [5] * 3
    return [monomials_upto(NVARS, 8 - d) for d in degrees]


def tuned_multipliers() -> list[list[tuple]]:
    """The seed's "fine tuning" (§4.2.2), our version: as the uncalibrated case
    does (§4.1.3), every variable's exponent in a multiplier is capped one
    below the multiplier's total degree."""
    degrees = [3, 5] + [6] * 6 + [5] * 3
    return [monomials_upto(NVARS, 8 - d, [7 - d] * NVARS) for d in degrees]


def permissible() -> list[tuple]:
    return monomials_upto(NVARS, 4)


def box_variant(name: str, eqs: list[Poly], doc: str) -> Variant:
    """The template inside the system's own support (template.support_box_multipliers):
    95 monomials (every E entry is affine in the three unknown entries, with
    λ-degree <= 2 less that degree, eq 19; eqs 20-22 are products of <= 3
    entries), 39 rows, as Martyushev, Vrablikova and Pajdla's 39 x 95 (CVPR
    2022). The rows leave 56 of the 95 monomials free, 4 more than the 52
    solutions (a redundant solving set): the action of 1/λ on the 75 box
    monomials divisible by λ (P) reduces every P / λ; 4 of the 56 eigenpairs
    are spurious. The 1/λ action is the only one of the eight (x_v, 1/x_v)
    whose R block this box reduces. Measured (README): E33 = 1 alone on it
    costs 1.08x the 52 x 52 eigenvalue reference (the 152 x 204: about 1.8x)
    and fails 0.10 % of generic instances, but 1.6 % at λ_c in [-6, -4.5]
    (the 152 x 204: 0.45 %). So e_l_6pt solves on it first and on the
    152 x 204 where it drops a root or misses the chart rule's Newton motion
    (README, "Session 13"); e_l_6pt_box uses it alone."""
    return support_box_variant(name, eqs, LAM, -1, 56, doc)


def variants() -> list[Variant]:
    seed = seed_multipliers()
    return [
        Variant("e_l_6pt", seed, LAM, 52, "selection", permissible(),
                reduce=True, sparse_order=True,
                doc="seed expansion reduced by greedy row removal, basis selected from P, action λ"),
        box_variant("e_l_6pt_box", equations(np.random.default_rng(0), zp.DEFAULT_PRIME),
                    "the equations inside their own support, action 1/λ, 56 eigenpairs for 52 solutions "
                    "(e_l_6pt first, and e_l_6pt_box)"),
        Variant("e_l_6pt_std", seed, LAM, 52, "standard", permissible(),
                reduce=True, sparse_order=True,
                doc="seed expansion reduced by greedy row removal, fixed basis, action λ"),
        Variant("e_l_6pt_tuned", tuned_multipliers(), E31, 52, "selection", permissible(),
                sparse_order=True,
                doc="the seed's expansion with per-variable degree caps (§4.2.2 fine tuning)"),
        Variant("e_l_6pt_seed", seed, E31, 52, "selection", permissible(),
                sparse_order=True,
                doc="the seed's expansion to degree eight (§4.2.2), basis selected from P"),
    ]
