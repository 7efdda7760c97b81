"""Elimination templates (seed §3): expansion, partition, rank condition, reduction.

A template is a list of rows ``(equation index, multiplier monomial)``; row
``(i, m)`` holds the coefficients of ``m · f_i``. Its columns are the monomials
that occur, partitioned (seed eq 4) as

  E  excessive monomials, eliminated and discarded,
  R  = (x_a · P) \\ P, the monomials to reduce (x_a the action variable),
  P  the permissible monomials: the basis B of C[x]/I is chosen among them
     (basis selection, Byröd et al. 2007) or P = B (a fixed standard basis),

and ordered E | R | P, each block in decreasing grevlex order.

The template works for the action matrix of x_a iff (checked on a random
instance over Z_p) with columns in that order, Gaussian elimination finds
  * a pivot in every E column (C_E of full column rank, so the numerical LU
    never pivots on round-off),
  * a pivot in every R column (U_R2 of eq 5 of full rank: eq 8 expresses
    every R monomial in P),
  * exactly |P| − dim pivots in the P columns, so that the P-only rows leave
    a dim-dimensional quotient, from which the basis is selected.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from . import zp
from .poly import Poly, grevlex_key, monomials_upto

Row = tuple  # (equation index, multiplier exponent tuple)


@dataclass
class Variant:
    """One template to emit. ``multipliers[i]`` lists the monomials equation i is
    multiplied by; ``basis='selection'`` picks the basis from ``permissible`` at run
    time, ``basis='standard'`` fixes it to the grevlex standard monomials.
    ``reduce`` greedily drops rows the rank condition does not need (True), or
    only the rows that are linear combinations of the others ("dependent"),
    but for the lowest-degree ``redundant_rows`` of them;
    ``sparse_order`` eliminates the E columns sparsest first (less LU fill-in).
    ``action_power`` −1 makes the action 1/x_a (P then holds only monomials
    divisible by x_a): a template inside the system's own support can need it."""

    name: str
    multipliers: list
    action_variable: int
    dim: int
    basis: str = "selection"
    permissible: list | None = None
    reduce: bool | str = False
    doc: str = ""
    sparse_order: bool = False
    redundant_rows: int = 0
    action_power: int = 1


@dataclass
class Template:
    nvars: int
    action_variable: int
    dim: int
    equation_supports: list          # per equation, its monomials (decreasing grevlex)
    rows: list                       # (equation, multiplier)
    columns: list                    # monomials, ordered E | R | P
    num_e: int
    num_r: int
    num_p: int
    info: dict = field(default_factory=dict)
    action_power: int = 1

    @property
    def shape(self):
        return len(self.rows), len(self.columns)

    @property
    def p_columns(self) -> list:
        return self.columns[self.num_e + self.num_r:]

    def column_index(self) -> dict:
        return {m: j for j, m in enumerate(self.columns)}


def mul_exps(a, b) -> tuple:
    return tuple(x + y for x, y in zip(a, b))


def unit(i: int, n: int) -> tuple:
    return tuple(1 if k == i else 0 for k in range(n))


def act(m: tuple, action_variable: int, power: int) -> tuple:
    """x_a^power · m (power ±1); for −1, m must hold x_a."""
    out = list(m)
    out[action_variable] += power
    if out[action_variable] < 0:
        raise ValueError(f"{m} is not divisible by x{action_variable}")
    return tuple(out)


def union_support(eqs: list[Poly]) -> list:
    """The monomials of all the equations, decreasing grevlex."""
    return sort_desc(set().union(*(eq.terms for eq in eqs)))


def support_box(eqs: list[Poly], grow: tuple = ()) -> list:
    """The union support S of the system, and S times each monomial of `grow`."""
    S = set(union_support(eqs))
    return sort_desc(S.union(*({mul_exps(g, m) for m in S} for g in grow)))


def support_box_multipliers(eqs: list[Poly], grow: tuple = ()) -> list[list]:
    """Each equation times every monomial that keeps all its terms inside the
    support box (support_box): a template whose columns are the system's own
    monomials, or those times a few more (Martyushev, Vrablikova, Pajdla,
    CVPR 2022 find such small templates by search; here it is the whole box)."""
    box = support_box(eqs, grow)
    inside = set(box)
    return [[m for m in box if all(mul_exps(m, e) in inside for e in eq.terms)] for eq in eqs]


def support_box_variant(name: str, eqs: list[Poly], action_variable: int, action_power: int, dim: int,
                        doc: str, grow: tuple = (), reduce: bool | str = False) -> Variant:
    """The variant of the support box (support_box_multipliers): P is every box
    monomial whose image under the action (x_a or 1/x_a) is in the box too;
    `dim` may exceed the number of solutions (a redundant solving set: the
    spurious eigenpairs fail the solver's own checks). `reduce`: as Variant's."""
    box = support_box(eqs, grow)
    inside = set(box)
    P = [m for m in box if m[action_variable] + action_power >= 0 and act(m, action_variable, action_power) in inside]
    return Variant(name, support_box_multipliers(eqs, grow), action_variable, dim, "selection", P,
                   reduce=reduce, sparse_order=True, doc=doc, action_power=action_power)


def expand(eqs: list[Poly], multipliers: list) -> list[Row]:
    return [(i, tuple(m)) for i, ms in enumerate(multipliers) for m in ms]


def row_monomials(eqs: list[Poly], rows: list[Row]) -> set:
    return {mul_exps(m, e) for i, m in rows for e in eqs[i].terms}


def coefficient_matrix(eqs: list[Poly], rows: list[Row], columns: list) -> np.ndarray:
    """Rows' coefficients on `columns` (monomials outside `columns` are dropped)."""
    index = {m: j for j, m in enumerate(columns)}
    C = np.zeros((len(rows), len(columns)), dtype=np.int64)
    for r, (i, m) in enumerate(rows):
        for e, c in eqs[i].terms.items():
            j = index.get(mul_exps(m, e))
            if j is not None:
                C[r, j] = c
    return C


def sort_desc(monomials) -> list:
    return sorted(monomials, key=grevlex_key, reverse=True)


def staircase(eqs: list[Poly], degree: int) -> list:
    """Monomials that lead no row of the grevlex echelon
    form of the full expansion of every equation to total degree `degree`:
    the standard monomials of a truncated grevlex Gröbner basis. Their number
    in degrees <= 4 is the quotient dimension once the expansion is large
    enough (the test uses degree 9 for f_l1l2_9pt)."""
    nvars = eqs[0].nvars
    rows = expand(eqs, [monomials_upto(nvars, degree - eq.degree) for eq in eqs])
    cols = sort_desc(row_monomials(eqs, rows))
    piv = set(zp.pivot_columns(coefficient_matrix(eqs, rows, cols), eqs[0].p).tolist())
    return [m for j, m in enumerate(cols) if j not in piv]


def partition(eqs: list[Poly], rows: list[Row], action_variable: int, basis_set: list,
              action_power: int = 1) -> Template:
    """Order the columns E | R | P for the given permissible (or basis) set."""
    nvars = eqs[0].nvars
    present = row_monomials(eqs, rows)
    P = sort_desc(basis_set)
    pset = set(P)
    R = sort_desc({act(m, action_variable, action_power) for m in P} - pset)
    rset = set(R)
    E = sort_desc(present - pset - rset)
    return Template(nvars=nvars, action_variable=action_variable, dim=0,
                    equation_supports=[eq.support for eq in eqs], rows=list(rows),
                    columns=E + R + P, num_e=len(E), num_r=len(R), num_p=len(P),
                    action_power=action_power)


def pivot_counts(eqs: list[Poly], rows: list[Row], E: list, R: list, P: list):
    """(E pivots, R pivots, P pivots, E columns present, R columns missing) of the
    E | R | P ordered template restricted to `rows` (absent E columns dropped)."""
    present = row_monomials(eqs, rows)
    E_here = [m for m in E if m in present]
    missing_r = sum(m not in present for m in R)
    cols = E_here + list(R) + list(P)
    piv = zp.pivot_columns(coefficient_matrix(eqs, rows, cols), eqs[0].p)
    ne, nr = len(E_here), len(R)
    return (int(np.sum(piv < ne)), int(np.sum((piv >= ne) & (piv < ne + nr))),
            int(np.sum(piv >= ne + nr)), ne, missing_r)


def condition_holds(eqs, rows, E, R, P, dim) -> bool:
    pe, pr, pp, ne, missing_r = pivot_counts(eqs, rows, E, R, P)
    return missing_r == 0 and pe == ne and pr == len(R) and pp == len(P) - dim


def _blocks(columns: list, num_e: int, num_r: int):
    return columns[:num_e], columns[num_e:num_e + num_r], columns[num_e + num_r:]


def sparsest_first(eqs, rows, E) -> list:
    """E columns by increasing number of rows holding them (ties: grevlex): the
    order of elimination within E is free, and eliminating the sparsest columns
    first keeps the fill-in of the LU low."""
    count: dict = {}
    for i, m in rows:
        for e in eqs[i].terms:
            mm = mul_exps(m, e)
            count[mm] = count.get(mm, 0) + 1
    rank = {m: k for k, m in enumerate(E)}
    return sorted(E, key=lambda m: (count.get(m, 0), rank[m]))


def prune_columns(eqs, rows, E, R, P) -> list:
    """The E columns that are pivots for these rows. The others are linear
    combinations of earlier E columns, so any elimination of the pivot
    columns zeroes them too: dropping them changes nothing numerically and
    gives C_E full column rank."""
    present = row_monomials(eqs, rows)
    E_here = [m for m in E if m in present]
    piv = zp.pivot_columns(coefficient_matrix(eqs, rows, E_here), eqs[0].p)
    return [E_here[j] for j in piv]


def condition(eqs, rows, E, R, P, dim) -> bool:
    """Rank condition (seed eqs 5-8): every R column pivots after the E
    columns, and the P columns leave exactly `dim` free monomials."""
    present = row_monomials(eqs, rows)
    if any(m not in present for m in R):
        return False
    E_here = [m for m in E if m in present]
    cols = E_here + list(R) + list(P)
    piv = zp.pivot_columns(coefficient_matrix(eqs, rows, cols), eqs[0].p)
    ne, nr = len(E_here), len(R)
    pr = int(np.sum((piv >= ne) & (piv < ne + nr)))
    pp = int(np.sum(piv >= ne + nr))
    return pr == nr and pp == len(P) - dim


def drop_lonely_rows(eqs, rows, E) -> list:
    """Repeatedly drop rows that alone contain some E monomial: no combination
    free of E monomials can use them."""
    eset = set(E)
    rows = list(rows)
    while True:
        count: dict = {}
        for i, m in rows:
            for e in eqs[i].terms:
                mm = mul_exps(m, e)
                if mm in eset:
                    count[mm] = count.get(mm, 0) + 1
        keep = [(i, m) for i, m in rows
                if all(count.get(mul_exps(m, e), 2) > 1 for e in eqs[i].terms)]
        if len(keep) == len(rows):
            return rows
        rows = keep


class _RowSubsets:
    """The full coefficient matrix once; rank-condition checks on row subsets by
    indexing (what the greedy reduction calls hundreds of times)."""

    def __init__(self, eqs, rows, E, R, P, dim):
        self.rows, self.dim, self.p = list(rows), dim, eqs[0].p
        self.ne, self.nr, self.np_ = len(E), len(R), len(P)
        self.C = coefficient_matrix(eqs, self.rows, list(E) + list(R) + list(P))

    def holds(self, keep: np.ndarray) -> bool:
        sub = self.C[keep]
        used = np.any(sub != 0, axis=0)
        ne, nr = self.ne, self.nr
        if not used[ne:ne + nr].all():
            return False
        cols = np.r_[np.flatnonzero(used[:ne]), np.arange(ne, ne + nr + self.np_)]
        piv = zp.pivot_columns(sub[:, cols], self.p)
        ne_here = int(used[:ne].sum())
        pr = int(np.sum((piv >= ne_here) & (piv < ne_here + nr)))
        return pr == nr and int(np.sum(piv >= ne_here + nr)) == self.np_ - self.dim


def by_degree(eqs, row: Row) -> tuple:
    """A row's sort key: its degree, then its equation and multiplier."""
    return sum(row[1]) + eqs[row[0]].degree, row[0], grevlex_key(row[1])


def reduce_rows(eqs, rows, E, R, P, dim) -> list:
    """Greedy row removal while the rank condition holds: rows of the highest
    degree first, tried in halving chunks (a chunk that can go, goes at once)."""
    rows = drop_lonely_rows(eqs, rows, E)
    check = _RowSubsets(eqs, rows, E, R, P, dim)
    order = sorted(range(len(rows)), reverse=True, key=lambda k: by_degree(eqs, rows[k]))
    keep = np.ones(len(rows), dtype=bool)
    pending = [order]
    while pending:
        chunk = pending.pop(0)
        trial = keep.copy()
        trial[chunk] = False
        if check.holds(trial):
            keep = trial
        elif len(chunk) > 1:
            half = len(chunk) // 2
            pending[:0] = [chunk[:half], chunk[half:]]
    return drop_lonely_rows(eqs, [r for r, k in zip(rows, keep) if k], E)


def drop_dependent_rows(eqs, rows, E, R, P, keep: int = 0) -> list:
    """The rows independent of the rows before them, lowest degree first, and
    the first `keep` of the others: those are combinations of the kept rows, so
    the row space, and with it the rank condition, stays the same (only exact
    redundancy goes)."""
    order = sorted(rows, key=lambda r: by_degree(eqs, r))
    C = coefficient_matrix(eqs, order, list(E) + list(R) + list(P))
    independent = set(zp.pivot_columns(C.T, eqs[0].p).tolist())
    dependent = [k for k in range(len(order)) if k not in independent][:keep]
    return [order[k] for k in sorted(independent.union(dependent))]


def fixed_basis(eqs, rows, E, R, P, dim) -> list:
    """A fixed basis inside P: the P monomials left free by the echelon form
    (P in decreasing grevlex order, so the basis is the lowest monomials the
    template cannot reduce)."""
    present = row_monomials(eqs, rows)
    E_here = [m for m in E if m in present]
    cols = E_here + list(R) + list(P)
    piv = set(zp.pivot_columns(coefficient_matrix(eqs, rows, cols), eqs[0].p).tolist())
    off = len(E_here) + len(R)
    basis = [m for j, m in enumerate(P) if off + j not in piv]
    if len(basis) != dim:
        raise ArithmeticError(f"expected a {dim}-dimensional quotient, found {len(basis)}")
    return basis


def build(variant: Variant, eqs: list[Poly]) -> Template:
    """The template of one variant for the instance `eqs` (over Z_p)."""
    rows = expand(eqs, variant.multipliers)
    t = partition(eqs, rows, variant.action_variable, variant.permissible, variant.action_power)
    E, R, P = _blocks(t.columns, t.num_e, t.num_r)
    if variant.basis == "selection" and not condition(eqs, rows, E, R, P, variant.dim):
        raise ArithmeticError(f"{variant.name}: the expansion does not satisfy the rank condition")
    if variant.basis == "standard":
        B = fixed_basis(eqs, rows, E, R, P, variant.dim)
        t = partition(eqs, rows, variant.action_variable, B, variant.action_power)
        E, R, P = _blocks(t.columns, t.num_e, t.num_r)
        if not condition(eqs, rows, E, R, P, variant.dim):
            raise ArithmeticError(f"{variant.name}: the fixed basis fails the rank condition")
    if variant.reduce == "dependent":
        rows = drop_dependent_rows(eqs, rows, E, R, P, variant.redundant_rows)
    elif variant.reduce:
        rows = reduce_rows(eqs, rows, E, R, P, variant.dim)
    E = prune_columns(eqs, rows, sparsest_first(eqs, rows, E) if variant.sparse_order else E, R, P)
    t = Template(nvars=t.nvars, action_variable=variant.action_variable, dim=variant.dim,
                 equation_supports=[eq.support for eq in eqs], rows=sort_rows(eqs, rows),
                 columns=E + R + P, num_e=len(E), num_r=len(R), num_p=len(P),
                 info={"expanded_rows": len(expand(eqs, variant.multipliers))},
                 action_power=variant.action_power)
    check(t, eqs)
    return t


def sort_rows(eqs, rows) -> list:
    """Rows by decreasing degree of their leading monomial (a fixed, readable order)."""
    return sorted(rows, key=lambda r: (-(sum(r[1]) + eqs[r[0]].degree), r[0],
                                       tuple(-x for x in grevlex_key(r[1])[1])))


def check(t: Template, eqs: list[Poly]) -> None:
    """Every invariant the C++ solver relies on, on the instance `eqs`."""
    E, R, P = _blocks(t.columns, t.num_e, t.num_r)
    C = coefficient_matrix(eqs, t.rows, t.columns)
    piv = zp.pivot_columns(C, eqs[0].p)
    k = t.num_e + t.num_r
    if int(np.sum(piv < k)) != k or list(piv[:k]) != list(range(k)):
        raise ArithmeticError("E | R columns are not of full column rank")
    if int(np.sum(piv >= k)) != t.num_p - t.dim:
        raise ArithmeticError("the P block does not leave a quotient of the stated dimension")
    if len(t.rows) < k + t.num_p - t.dim:
        raise ArithmeticError("too few rows")
    cols = set(t.columns[t.num_e:])
    if any(act(m, t.action_variable, t.action_power) not in cols for m in P):
        raise ArithmeticError("the action on P is not inside R ∪ P")
    u = tuple([0] * t.nvars) if t.action_power == 1 else unit(t.action_variable, t.nvars)
    for v in [u] + [mul_exps(u, unit(i, t.nvars)) for i in range(t.nvars)]:
        if v not in P:
            raise ArithmeticError(f"P lacks monomial {v} needed to read the solutions")
