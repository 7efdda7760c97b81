"""F + λ1 + λ2 from 9 points (seed §4.1), in the project convention u2ᵀ F u1 = 0
with u_i = (x_i, y_i, 1 + λ_i r_i²) and F33 = 1.

Expanding u2ᵀ F u1 gives 16 monomials; F13 and F23 pair with λ1, F31 and F32
with λ2 (the paper writes pᵀ(λ1) F p'(λ2), so its λ1 is our λ2). Ordered as
the seed's eq 12 ordering, transposed to our convention:

  X = [F11, F12, F21, F22, F13·λ1, F13, F23·λ1, F23, F31·λ2,
       F32·λ2, λ1λ2, F31, F32, λ1, λ2, 1]

Gauss–Jordan elimination of the 9×16 system leaves rows  LT_i + g_i = 0 with
g_i linear in the last 7 monomials (degree ≤ 2 in x = (F31, F32, λ1, λ2)).
Then (eq 13) F11 = −g1, F12 = −g2, F21 = −g3, F22 = −g4, F13 = −g6, F23 = −g8
and (eq 14) the four equations in x, of degrees 2, 3, 3, 5:

  F31·λ2 + g9 = 0,  λ1·(−g6) + g5 = 0,  λ1·(−g8) + g7 = 0,
  det [[−g1, −g2, −g6], [−g3, −g4, −g8], [F31, F32, 1]] = 0.

The action variable is F31; the permissible basis set is every monomial of
degree ≤ 4 except λ2⁴ (the seed's λ1⁴, §4.1.2). The solver's template is
box_variant's instead: the equations inside their own support grown by λ1 and
λ1², with λ2 as the action variable.
"""

from __future__ import annotations

import numpy as np

from .. import zp
from ..poly import Poly, det3, monomials_upto
from ..template import Variant, support_box_variant

NAME = "f_l1l2_9pt"
VARIABLES = ("F31", "F32", "lambda1", "lambda2")
NVARS = 4
F31, F32, L1, L2 = range(NVARS)
# exponents of the 7 trailing monomials of X, the support of every g_i
G_MONOMIALS = [(0, 1, 0, 1), (0, 0, 1, 1), (1, 0, 0, 0), (0, 1, 0, 0),
               (0, 0, 1, 0), (0, 0, 0, 1), (0, 0, 0, 0)]


def epipolar_rows(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """The 9×16 coefficient matrix of u2ᵀ F u1 = 0 in the monomial order X."""
    a, b = x1[:, 0], x1[:, 1]
    c, d = x2[:, 0], x2[:, 1]
    r1, r2 = a * a + b * b, c * c + d * d
    one = np.ones_like(a)
    return np.stack([c * a, c * b, d * a, d * b, c * r1, c, d * r1, d, r2 * a,
                     r2 * b, r1 * r2, a, b, r1, r2, one], axis=1)


def reduced_system(g: list[Poly], x: list[Poly]) -> list[Poly]:
    """Eq 14 from the nine g_i (index 0..8) and the variable polys x."""
    f13, f23 = -g[5], -g[7]
    return [
        x[F31] * x[L2] + g[8],
        x[L1] * f13 + g[4],
        x[L1] * f23 + g[6],
        det3([[-g[0], -g[1], f13], [-g[2], -g[3], f23], [x[F31], x[F32], Poly.const(1, NVARS, g[0].p)]]),
    ]


def random_g(rng: np.random.Generator, p: int, g_monomials: list[tuple], columns=None) -> list[Poly]:
    """The nine g_i of a random instance over Z_p (random point coordinates,
    G–J elimination mod p), the trailing monomials read as `g_monomials`;
    `columns`: the order of X's 16 columns in the system (default: X's)."""
    pts = zp.random_elements(rng, (9, 4), p)
    C = epipolar_rows(pts[:, :2], pts[:, 2:])
    R, piv = zp.rref((C if columns is None else C[:, columns]) % p, p)
    if list(piv) != list(range(9)):
        raise ArithmeticError("non-generic instance (G–J pivots)")
    return [Poly({m: R[i, 9 + k] for k, m in enumerate(g_monomials)}, NVARS, p) for i in range(9)]


def equations(rng: np.random.Generator, p: int) -> list[Poly]:
    """A random instance over Z_p."""
    return reduced_system(random_g(rng, p, G_MONOMIALS), [Poly.var(i, NVARS, p) for i in range(NVARS)])


def seed_multipliers() -> list[list[tuple]]:
    """The seed's §4.1.3 expansion (our λ2 is the paper's λ1): the quadric times
    monomials of degree ≤ 5, each variable ≤ 4 and λ2 ≤ 2; the cubics times degree
    ≤ 5, each variable ≤ 4; the quintic times degree ≤ 3, each variable ≤ 2."""
    return [
        monomials_upto(NVARS, 5, (4, 4, 4, 2)),
        monomials_upto(NVARS, 5, (4, 4, 4, 4)),
        monomials_upto(NVARS, 5, (4, 4, 4, 4)),
        monomials_upto(NVARS, 3, (2, 2, 2, 2)),
    ]


def permissible() -> list[tuple]:
    return [m for m in monomials_upto(NVARS, 4) if m != (0, 0, 0, 4)]


def box_variant(name: str) -> Variant:
    """The template inside the support box grown by λ1 and λ1² (template.support_box):
    77 x 104 with λ2 as the action variable, 27 eigenpairs for the 24 solutions
    (a redundant solving set). The box has 88 rows; 11 of them are linear
    combinations of the others (its 49 P-only rows have rank 38) and are
    dropped: as accurate, 5-10 % faster (README, "Session 21"). The union
    support alone (52 monomials), and it grown by any one variable or by any
    other product of two, reduce with no action (a scratch search over the
    eight actions x_v, 1/x_v)."""
    return support_box_variant(name, equations(np.random.default_rng(0), zp.DEFAULT_PRIME), L2, 1, 27,
                               "the equations inside their support box grown by λ1 and λ1², action λ2, "
                               "27 eigenpairs for 24 solutions, dependent rows dropped",
                               grow=((0, 0, 1, 0), (0, 0, 2, 0)), reduce="dependent")


def variants() -> list[Variant]:
    """The seed's template (benchmark-only since session 10: f_l1l2_9pt_seed)
    and its greedy reductions; the solver's F33 = 1 template is box_variant's
    (77 x 104; 88 x 104 before session 21): 2.6x its 24 x 24 eigenvalue reference against 7x for the seed's,
    0.00 % of 2000 generic instances off by > 1e-6 against 0.25 % (README)."""
    seed = seed_multipliers()
    return [
        Variant("f_l1l2_9pt", seed, F31, 24, "selection", permissible(), reduce=False,
                doc="the seed's expansion (§4.1.3), basis selected from P (§4.1.2)", sparse_order=True),
        Variant("f_l1l2_9pt_small", seed, F31, 24, "selection", permissible(), reduce=True,
                doc="seed expansion reduced by greedy row removal, basis selected from P",
                sparse_order=True),
        Variant("f_l1l2_9pt_std", seed, F31, 24, "standard", permissible(), reduce=True,
                doc="seed expansion reduced by greedy row removal, fixed basis", sparse_order=True),
        box_variant("f_l1l2_9pt_box"),
    ]
