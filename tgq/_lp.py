"""Linear programs for the sensitivities: HiGHS in floating point, and exact rational optima
obtained from HiGHS's optimal basis.

An exact LP solver from scratch (cdd's GMP simplex) was measured at 111 s on a 90-column
first-order program whose data are doubles (2^52 denominators); the same program's optimal
basis, found by HiGHS in floating point and then solved and checked in rationals with FLINT,
takes about 0.1 s. The check is complete: the basic solution is primal feasible, its duals
have the right signs and every nonbasic column has zero reduced cost, all decided exactly, so
an accepted answer is the exact optimum of the exact program, whatever HiGHS's tolerances did.
A basis that fails the check (HiGHS's answer is optimal only within its tolerances) is handed
to cdd, which is slow but exact.
"""
from __future__ import annotations

from fractions import Fraction
from typing import List, Optional, Sequence, Tuple

import numpy as np

from . import _core


def highs(num_col: int, cost, col_lower, col_upper, A, row_lower, row_upper, maximize: bool,
          keep_small: bool = False):
    """A HiGHS instance holding one LP (dense float A), quiet and with tight tolerances.
    ``keep_small``: keep matrix entries below 1e-9 (HiGHS drops them by default), so that
    the basis it finds is one of the exact program, tiny coefficients included."""
    import highspy

    A = np.asarray(A, dtype=float)
    cols, rows = np.nonzero(A.T)
    start = np.searchsorted(cols, np.arange(num_col + 1))
    model = highspy.HighsLp()
    model.num_col_, model.num_row_ = num_col, A.shape[0]
    model.col_cost_ = np.asarray(cost, dtype=float)
    model.col_lower_ = np.asarray(col_lower, dtype=float)
    model.col_upper_ = np.asarray(col_upper, dtype=float)
    model.row_lower_ = np.asarray(row_lower, dtype=float)
    model.row_upper_ = np.asarray(row_upper, dtype=float)
    model.sense_ = highspy.ObjSense.kMaximize if maximize else highspy.ObjSense.kMinimize
    model.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    model.a_matrix_.start_ = start.astype(np.int32)
    model.a_matrix_.index_ = rows.astype(np.int32)
    model.a_matrix_.value_ = A[rows, cols].astype(float)
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("primal_feasibility_tolerance", 1e-10)
    h.setOptionValue("dual_feasibility_tolerance", 1e-10)
    if keep_small:
        # For a basis that is exactly optimal: tiny entries kept, no presolve (its reductions
        # use tolerances), and no cost or bound perturbation (HiGHS ends at a basis optimal
        # for the perturbed program). Measured on the N+1 two-finger baseline's 40 exact
        # first-order programs: 4 bases neither primal nor dual feasible in rationals with
        # HiGHS's defaults, none with these.
        h.setOptionValue("small_matrix_value", 1e-300)
        h.setOptionValue("presolve", "off")
        h.setOptionValue("dual_simplex_cost_perturbation_multiplier", 0.0)
        h.setOptionValue("primal_simplex_bound_perturbation_multiplier", 0.0)
    h.passModel(model)
    return h


def solve(h, what: str) -> float:
    """Run HiGHS to optimality (retrying cold where a warm start stalls) and return the optimum."""
    import highspy

    h.run()
    if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
        # A warm start from the previous solve's basis can stall on these programs; a
        # cold start decides them.
        h.clearSolver()
        h.run()
    status = h.getModelStatus()
    if status != highspy.HighsModelStatus.kOptimal:
        raise _core.NumericalError(f"sensitivity: {what} ended with status {h.modelStatusToString(status)}; "
                                   "the grasp wrench set is probably degenerate there")
    return float(h.getInfo().objective_function_value)


class FloatLP:
    """max (or min) c . x  s.t.  lower_i <= A_i x <= upper_i  (None: unbounded side), x free,
    in floating point: HiGHS, re-solved from its last basis after each change. The same
    interface as ExactLP, so one program builder serves both number types."""

    def __init__(self, A, c, lower, upper, maximize: bool, slack=None):
        import highspy

        inf = highspy.kHighsInf
        A = np.asarray(A, dtype=float)
        self.m, self.n = A.shape
        # A with the artificial rows x_j = 0 below (the rows a basis can hold tight); A is
        # a view of its top, kept current by set_coeff.
        self._rows = np.vstack([A, np.eye(self.n)])
        self.A, self.c = self._rows[:self.m], np.asarray(c, dtype=float).copy()
        # The bounds as HiGHS holds them (+-inf: none), kept current by the setters.
        self.lo = np.array([-inf if v is None else float(v) for v in lower], dtype=float)
        self.hi = np.array([inf if v is None else float(v) for v in upper], dtype=float)
        lo, hi = self.lo, self.hi
        self.maximize = maximize
        self.h = highs(self.n, np.asarray(c, dtype=float), np.full(self.n, -inf), np.full(self.n, inf),
                       A, lo, hi, maximize)
        # Optimal bases of earlier solves, for solve(reuse=True): (tight rows, the vertex),
        # and in _stacked the inverse transposes of their rows (_keep). Any change but the
        # costs clears them.
        self._bases: List[Tuple[np.ndarray, np.ndarray]] = []
        self._stacked = None
        self._next = 0
        self._scale = 0.0
        self._costs_sent = True

    def set_costs(self, cols, values) -> None:
        # HiGHS gets the costs when it next runs (solve): a solve from a stored basis needs
        # only self.c.
        self.c[np.asarray(cols, dtype=int)] = np.asarray(values, dtype=float)
        self._costs_sent = False

    def set_row_bounds(self, i: int, lower, upper, slack: float = 0.0) -> None:
        import highspy

        inf = highspy.kHighsInf
        self.lo[i] = -inf if lower is None else float(lower)
        self.hi[i] = inf if upper is None else float(upper)
        self._bases.clear()
        self._scale = 0.0
        self.h.changeRowBounds(i, self.lo[i], self.hi[i])

    def set_upper_bounds(self, rows, upper) -> None:
        """Rows ``rows`` become ``-inf <= A_i x <= upper_i`` (one call to HiGHS)."""
        import highspy

        rows = np.asarray(rows, dtype=np.int32)
        self.lo[rows] = -highspy.kHighsInf
        self.hi[rows] = np.asarray(upper, dtype=float)
        self._bases.clear()
        self._scale = 0.0
        self.h.changeRowsBounds(len(rows), rows, self.lo[rows], self.hi[rows])

    def set_coeff(self, i: int, j: int, value) -> None:
        self.A[i, j] = float(value)
        self._bases.clear()
        self._scale = 0.0
        self.h.changeCoeff(i, j, float(value))

    def solve(self, what: str, reuse: bool = False):
        """The optimum, recomputed from HiGHS's optimal basis by one dense solve: HiGHS's
        own value is within its 1e-10 tolerances, the basic solution within rounding of the
        basis's conditioning.

        ``reuse``: first try the optimal bases of the earlier solves since the last change of
        anything but the costs (``_reused``); HiGHS runs only when none of them is optimal
        for the current costs."""
        if reuse:
            got = self._reused()
            if got is not None:
                return got
        return self._solve_highs(what, keep=reuse)

    def solve_costs(self, costs, what: str) -> np.ndarray:
        """The optima for each row of ``costs`` (R x n) as the objective, in that order, as
        ``solve(reuse=True)`` gives them one by one, the stored bases checked for all rows at
        once: each row takes an optimal stored basis where one is (the latest stored before
        the call, or the first stored during it), and HiGHS runs only for a row that none
        fits, its basis then checked against the rows after it. The costs are left at the
        last row's."""
        costs = np.asarray(costs, dtype=float)
        if costs.ndim != 2 or costs.shape[1] != self.n:
            raise ValueError(f"costs: expected an R x {self.n} array, got shape {costs.shape}")
        values = np.full(costs.shape[0], np.nan)
        pending = np.ones(costs.shape[0], dtype=bool)
        for k in self._newest_first():
            self._fit(k, costs, values, pending)
        for i in range(costs.shape[0]):
            if not pending[i]:
                continue
            self.c[:] = costs[i]
            self._costs_sent = False
            kept = len(self._bases), self._next
            values[i] = self._solve_highs(what, keep=True)[0]
            pending[i] = False
            if (len(self._bases), self._next) != kept:   # a basis was stored: the newest
                self._fit(next(self._newest_first()), costs, values, pending)
        if costs.shape[0]:
            self.c[:] = costs[-1]
            self._costs_sent = False
        return values

    def _newest_first(self):
        K = len(self._bases)
        newest = (self._next - 1) % K if K == self.kept_bases else K - 1
        return ((newest - j) % K for j in range(K))

    def _optimal(self, w: np.ndarray, k: int) -> np.ndarray:
        """Per row of w (the multipliers of stored basis k, w = rows[tight]^-T c, for
        several costs c), whether basis k is optimal for that cost. A stored basis's vertex
        is feasible (the bounds and the matrix are those it was found with), so it is
        optimal exactly when its multipliers have the signs of an optimum: w >= 0 on a row
        at its upper bound and w <= 0 at its lower one (for a maximum; the reverse for a
        minimum), free on an equality, and 0 on an artificial row x_j = 0 (a free column,
        which could move either way). Signs are decided to 1e-12 of the largest multiplier,
        or of the largest one any stored basis had when HiGHS found it: a multiplier that
        far off its sign moves the value by at most 1e-12 of the program's own scale over
        the row's range, so costs that are rounding noise (a derivative that is 0 up to
        rounding), whose multipliers have any signs, take a stored basis as HiGHS would
        (its dual tolerance is 1e-10, absolute)."""
        _, sign, artificial = self._stacked
        tol = 1e-12 * np.maximum(np.abs(w).max(axis=1, keepdims=True), self._scale)
        return ~np.any((sign[k] * w < -tol) | (artificial[k] & (np.abs(w) > tol)), axis=1)

    def _fit(self, k: int, costs: np.ndarray, values: np.ndarray, pending: np.ndarray) -> None:
        rows = np.flatnonzero(pending)
        if not rows.size:
            return
        inverse = self._stacked[0]
        ok = rows[self._optimal(costs[rows] @ inverse[k].T, k)]
        xb = self._bases[k][1]
        values[ok] = costs[ok] @ xb
        pending[ok] = False

    def _solve_highs(self, what: str, keep: bool):
        if not self._costs_sent:
            self.h.changeColsCost(self.n, np.arange(self.n, dtype=np.int32), self.c)
            self._costs_sent = True
        value = solve(self.h, what)
        solution = self.h.getSolution()
        x = np.asarray(solution.col_value, dtype=float)
        has_lo, has_hi = np.isfinite(self.lo), np.isfinite(self.hi)
        start = _vertex_sides(self.h, has_lo, has_hi, has_lo & (self.lo == self.hi), self.m, self.n)
        if start is not None:
            tight, side = start
            rows = self._rows
            # A tight row sits at its upper bound (sides 0 and +1, where it has one), else
            # at its lower one; an artificial row at 0.
            real = tight < self.m
            t = np.where(real, tight, 0)
            rhs = np.where(real, np.where((side >= 0) & has_hi[t], self.hi[t], self.lo[t]), 0.0)
            try:
                xb = np.linalg.solve(rows[tight], rhs)
            except np.linalg.LinAlgError:
                xb = None
            if xb is not None and np.all(np.isfinite(xb)):
                refined = float(self.c @ xb)
                # Kept only when it is the same optimum, not a basis gone singular.
                if abs(refined - value) <= 1e-7 * max(abs(value), float(np.abs(self.c).max()) * float(np.abs(xb).max()), 1e-300):
                    value, x = refined, xb
                    if keep:
                        self._keep(tight, side, xb)
        return value, x, np.asarray(solution.row_dual, dtype=float)

    #: how many stored bases ``solve(reuse=True)`` keeps (the latest)
    kept_bases = 16

    def _keep(self, tight: np.ndarray, side: np.ndarray, xb: np.ndarray) -> None:
        try:
            inverse_t = np.linalg.inv(self._rows[tight]).T
        except np.linalg.LinAlgError:
            return
        if self._stacked is None:
            K = self.kept_bases
            self._stacked = (np.empty((K, self.n, self.n)), np.zeros((K, self.n)), np.zeros((K, self.n), dtype=bool))
        # A ring of the latest bases; in each, the sides as the signs an optimal multiplier
        # has (0 where it is free) and the artificial rows.
        slot = len(self._bases) if len(self._bases) < self.kept_bases else self._next
        self._next = (slot + 1) % self.kept_bases
        inverse, sign, artificial = self._stacked
        inverse[slot] = inverse_t
        self._scale = max(self._scale, float(np.abs(inverse_t @ self.c).max(initial=0.0)))
        sign[slot] = np.where((side == 1) | (side == -1), side, 0) * (1.0 if self.maximize else -1.0)
        artificial[slot] = side == 2
        if slot < len(self._bases):
            self._bases[slot] = (tight, xb)
        else:
            self._bases.append((tight, xb))

    def _reused(self):
        """(value, x, row multipliers) from a stored basis that is optimal for the current
        costs (the latest such, ``_optimal``), else None."""
        inverse = self._stacked[0] if self._bases else None
        for k in self._newest_first():
            w = inverse[k] @ self.c
            if self._optimal(w.reshape(1, -1), k)[0]:
                tight, xb = self._bases[k]
                y = np.zeros(self.m)
                real = tight < self.m
                y[tight[real]] = w[real]
                return float(self.c @ xb), xb, y
        return None


# HighsBasisStatus codes (kLower, kBasic, kUpper, kZero; kNonbasic is neither bound), and
# HighsStatus.kOk.
_AT_LOWER, _BASIC, _AT_UPPER, _ZERO = 0, 1, 2, 3
_OK = 0


def _vertex_sides(h, has_lo: np.ndarray, has_hi: np.ndarray, equal: np.ndarray, m: int, n: int):
    """HiGHS's optimal basis as a vertex, as arrays: the n rows held at a bound, in index
    order, and their sides (0 equality, -1 lower, +1 upper), a free column left nonbasic (at
    zero) held by an artificial row x_j = 0 (index m + j, side 2). None if the basis is not
    of that form. Per row: whether it has a lower and an upper bound, and whether they are
    equal."""
    status, basic = h.getBasicVariables()
    basic = np.asarray(basic, dtype=np.int64)
    if int(status) != _OK or basic.size != m:
        basis = h.getBasis()
        rows = np.fromiter(map(int, basis.row_status), dtype=np.int8, count=m)
        cols = np.fromiter(map(int, basis.col_status), dtype=np.int8, count=n)
    else:
        # The basic variables' indices (a column j, or a row i as -1 - i) in one call: reading
        # the status of every row and column one by one costs 3 us each. Only a row with two
        # unequal finite bounds needs its status to say which one it is at; any other
        # nonbasic row is at its only finite bound (or at both), as in HiGHS's status.
        rows = np.full(m, _BASIC, dtype=np.int8)
        cols = np.full(n, _BASIC, dtype=np.int8)
        nonbasic_rows = np.ones(m, dtype=bool)
        nonbasic_rows[-1 - basic[basic < 0]] = False
        nonbasic_cols = np.ones(n, dtype=bool)
        nonbasic_cols[basic[basic >= 0]] = False
        cols[nonbasic_cols] = _AT_LOWER
        rows[nonbasic_rows & has_lo] = _AT_LOWER
        rows[nonbasic_rows & has_hi & ~has_lo] = _AT_UPPER
        rows[nonbasic_rows & ~has_lo & ~has_hi] = _ZERO
        two = np.flatnonzero(nonbasic_rows & has_lo & has_hi & ~equal)
        if two.size:
            row_status = h.getBasis().row_status
            rows[two] = [int(row_status[i]) for i in two]
    tight = np.flatnonzero(rows != _BASIC)
    st = rows[tight]
    side = np.where(equal[tight], 0, np.where((st == _AT_LOWER) & has_lo[tight], -1,
                                              np.where((st == _AT_UPPER) & has_hi[tight], 1, 9)))
    if np.any(side == 9):
        return None
    # Not a constraint, so its dual must be 0 at the optimum and it is released as soon
    # as it is not (ExactLP._from_basis).
    free = m + np.flatnonzero(cols != _BASIC)
    tight = np.concatenate([tight, free])
    if tight.size != n:
        return None
    return tight, np.concatenate([side, np.full(free.size, 2)])


def _vertex_basis(h, lower, upper, m: int, n: int):
    """``_vertex_sides`` from bounds given as lists (None: unbounded side), as a list of rows
    and a dict row -> side, for the exact pivots."""
    has_lo = np.array([v is not None for v in lower], dtype=bool)
    has_hi = np.array([v is not None for v in upper], dtype=bool)
    equal = np.array([lo is not None and lo == hi for lo, hi in zip(lower, upper)], dtype=bool)
    got = _vertex_sides(h, has_lo, has_hi, equal, m, n)
    if got is None:
        return None
    tight, side = got
    return tight.tolist(), dict(zip(tight.tolist(), side.tolist()))


# ----------------------------------------------------------------------------- exact

def fmpq_mat(rows: Sequence[Sequence[Fraction]], nrows: int, ncols: int):
    import flint

    return flint.fmpq_mat(nrows, ncols, [flint.fmpq(x.numerator, x.denominator) for r in rows for x in r])


def to_fraction(x) -> Fraction:
    p, q = x.numer(), x.denom()
    return Fraction(int(p), int(q))


class ExactLP:
    """max (or min) c . x  s.t.  lower_i <= A_i x <= upper_i  (None: unbounded side), x free.

    ``A``, ``c`` and the bounds are exact (Fraction or int). ``slack`` widens the bounds the
    float solve sees (never the exact ones): the programs here constrain x to a face,
    {g . x >= h}, whose exact h a float solve may find infeasible by a rounding.
    """

    #: how many programs the basis pivots could not start and cdd solved (diagnostics)
    fallbacks = 0

    def __init__(self, A, c, lower: Sequence[Optional[Fraction]], upper: Sequence[Optional[Fraction]],
                 maximize: bool, slack: Optional[Sequence[float]] = None):
        import highspy

        self.A = [[Fraction(x) for x in row] for row in A]
        self._flint = None
        self.m, self.n = len(self.A), len(c)
        self.c = [Fraction(x) for x in c]
        self.lower, self.upper, self.maximize = list(lower), list(upper), maximize
        inf = highspy.kHighsInf
        s = np.zeros(self.m) if slack is None else np.asarray(slack, dtype=float)
        lo = [-inf if v is None else float(v) - s[i] for i, v in enumerate(self.lower)]
        hi = [inf if v is None else float(v) + s[i] for i, v in enumerate(self.upper)]
        Af = np.array([[float(x) for x in row] for row in self.A]).reshape(self.m, self.n)
        self.h = highs(self.n, [float(x) for x in self.c], np.full(self.n, -inf), np.full(self.n, inf),
                       Af, lo, hi, maximize, keep_small=True)

    def set_costs(self, cols, values) -> None:
        """Change the objective's coefficients of some columns."""
        for j, v in zip(cols, values):
            self.c[int(j)] = Fraction(v)
        self.h.changeColsCost(len(cols), np.asarray(cols, dtype=np.int32), np.array([float(v) for v in values]))

    def set_objective(self, c, maximize: bool) -> None:
        import highspy

        self.maximize = maximize
        self.h.changeObjectiveSense(highspy.ObjSense.kMaximize if maximize else highspy.ObjSense.kMinimize)
        self.set_costs(np.arange(self.n), c)

    def set_row_bounds(self, i: int, lower: Optional[Fraction], upper: Optional[Fraction], slack: float = 0.0):
        import highspy

        inf = highspy.kHighsInf
        self.lower[i], self.upper[i] = lower, upper
        self.h.changeRowBounds(i, -inf if lower is None else float(lower) - slack,
                               inf if upper is None else float(upper) + slack)

    def set_coeff(self, i: int, j: int, value) -> None:
        self.A[i][j] = Fraction(value)
        if self._flint is not None:
            import flint

            self._flint[i, j] = flint.fmpq(self.A[i][j].numerator, self.A[i][j].denominator)
        self.h.changeCoeff(i, j, float(value))

    def solve(self, what: str, reuse: bool = False) -> Tuple[Fraction, List[Fraction], List[Fraction]]:
        """The exact optimum, an optimal x and row duals y (c = A^T y at the optimum).
        ``reuse`` is FloatLP's; here every solve already starts from HiGHS's last basis
        and is decided exactly from it."""
        solve(self.h, what)
        got = self._from_basis()
        # A start neither primal nor dual feasible in rationals: other float runs end at
        # other optimal bases, and one of them usually is a start.
        for strategy in (4, 1):   # HiGHS's primal simplex, then its dual one again
            if got is not None:
                break
            self.h.setOptionValue("simplex_strategy", strategy)
            self.h.clearSolver()
            solve(self.h, what)
            got = self._from_basis()
        self.h.setOptionValue("simplex_strategy", 1)
        if got is None:
            ExactLP.fallbacks += 1
            got = self._cdd(what)
        return got

    def _matrix(self):
        """The rows as a FLINT matrix, with n artificial rows x_j = 0 below (cached; set_coeff
        keeps it current)."""
        if self._flint is None:
            self._flint = fmpq_mat(self.A + [[Fraction(int(i == j)) for j in range(self.n)] for i in range(self.n)],
                                    self.m + self.n, self.n)
        return self._flint

    def _from_basis(self):
        """The exact optimum, by exact simplex pivots from HiGHS's optimal basis: usually none
        are needed; near-degenerate programs (a face that is a point only up to a rounding)
        take a few. Dual steps restore primal feasibility while the duals are feasible;
        where both are violated, a first phase runs the dual steps with the objective set
        to 0 (every basis is dual feasible for it), and primal steps then restore the
        duals. Bland's rule throughout, so the pivots terminate; None if they run out."""
        import flint

        start = _vertex_basis(self.h, self.lower, self.upper, self.m, self.n)
        if start is None:
            return None
        tight, side = start
        A = self._matrix()
        objective = fmpq_mat([[x] for x in self.c], self.n, 1)
        zero = flint.fmpq_mat(self.n, 1)
        s = 1 if self.maximize else -1
        phase_one = False

        def q(v):
            return None if v is None else flint.fmpq(v.numerator, v.denominator)

        # The bounds as FLINT rationals: the pivots compare in FLINT, without Fractions.
        lower, upper = [q(v) for v in self.lower], [q(v) for v in self.upper]
        nought = flint.fmpq(0)

        def bound(i):
            if i >= self.m:
                return nought
            return upper[i] if side[i] >= 0 and upper[i] is not None else lower[i]

        def equality(k):
            lo, hi = self.lower[k], self.upper[k]
            return lo is not None and hi is not None and lo == hi

        for _ in range(50 + 4 * self.m):
            M = flint.fmpq_mat(self.n, self.n, [A[i, j] for i in tight for j in range(self.n)])
            try:
                x = M.solve(flint.fmpq_mat(self.n, 1, [bound(i) for i in tight]))
                yt = M.transpose().solve(zero if phase_one else objective)
            except ZeroDivisionError:
                return None
            act = A * x
            y = {i: yt[r, 0] for r, i in enumerate(tight)}
            tight_set = set(tight)
            violated = None
            for i in range(self.m):
                if i in tight_set:
                    continue
                lo, hi = lower[i], upper[i]
                a = act[i, 0]
                if hi is not None and a > hi:
                    violated = (i, 1)
                    break
                if lo is not None and a < lo:
                    violated = (i, -1)
                    break
            wrong = [i for i in tight if (side[i] == 2 and y[i] != 0) or (side[i] in (1, -1) and s * side[i] * y[i] < 0)]
            if violated is None and phase_one:
                phase_one = False
                continue
            if violated is None and not wrong:
                value = sum((self.c[j] * to_fraction(x[j, 0]) for j in range(self.n)), Fraction(0))
                xs = [to_fraction(x[j, 0]) for j in range(self.n)]
                ys = [Fraction(0)] * self.m
                for i in tight:
                    if i < self.m:
                        ys[i] = to_fraction(y[i])
                return value, xs, ys
            # While a row is violated, the artificial rows count as equalities (the dual steps
            # solve the program with those columns held at 0, for which the start is dual
            # feasible); once it is primal feasible, primal steps release them.
            if violated is not None and any(side[i] != 2 for i in wrong):
                phase_one = True
                continue
            if violated is not None:
                # Dual step: the violated row enters; the tight row whose dual reaches zero
                # first as the entering row's multiplier grows leaves.
                k, tk = violated
                lam = M.transpose().solve(flint.fmpq_mat(self.n, 1, [A[k, j] for j in range(self.n)]))
                best = None
                for r, i in enumerate(tight):
                    if side[i] in (0, 2):
                        continue
                    rate = tk * side[i] * lam[r, 0]
                    if rate > 0:
                        ratio = s * side[i] * y[i] / rate
                        if best is None or ratio < best[0] or (ratio == best[0] and i < best[1]):
                            best = (ratio, i)
                if best is None:
                    return None   # infeasible with the artificial rows held: cdd decides
                out = best[1]
                tight[tight.index(out)] = k
                del side[out]
                side[k] = 0 if equality(k) else tk
                continue
            # Primal step: the tight row with a wrong-sign dual is released, moving into its
            # feasible side; the first row the move reaches enters.
            out = min(wrong)
            r = tight.index(out)
            rhs = [0] * self.n
            tau = side[out] if side[out] != 2 else (-1 if s * y[out] > 0 else 1)
            rhs[r] = -tau
            d = M.solve(flint.fmpq_mat(self.n, 1, rhs))
            Ad = A * d
            best = None
            for i in range(self.m):
                if i in tight_set:
                    continue
                rate = Ad[i, 0]
                if rate > 0 and upper[i] is not None:
                    step, ts = (upper[i] - act[i, 0]) / rate, 1
                elif rate < 0 and lower[i] is not None:
                    step, ts = (lower[i] - act[i, 0]) / rate, -1
                else:
                    continue
                if best is None or step < best[0] or (step == best[0] and i < best[1]):
                    best = (step, i, ts)
            if best is None:
                return None   # unbounded here: cdd decides
            _, k, ts = best
            tight[r] = k
            del side[out]
            side[k] = 0 if equality(k) else ts
        return None

    def _cdd(self, what: str):
        """cdd's exact simplex, for a basis the check refused (slow on large programs)."""
        import cdd.gmp as G

        rows, lin = [], set()
        for i in range(self.m):
            lo, hi = self.lower[i], self.upper[i]
            if lo is not None and hi is not None and lo == hi:
                lin.add(len(rows))
                rows.append([-lo] + self.A[i])
                continue
            if hi is not None:
                rows.append([hi] + [-a for a in self.A[i]])
            if lo is not None:
                rows.append([-lo] + self.A[i])
        mat = G.matrix_from_array(rows, lin_set=lin, rep_type=G.RepType.INEQUALITY,
                                  obj_type=G.LPObjType.MAX if self.maximize else G.LPObjType.MIN,
                                  obj_func=[Fraction(0)] + self.c)
        lp = G.linprog_from_matrix(mat)
        G.linprog_solve(lp)
        if lp.status != G.LPStatusType.OPTIMAL:
            raise _core.NumericalError(f"sensitivity: {what} has no exact optimum (cdd status {lp.status.name})")
        x = [Fraction(v) for v in lp.primal_solution]
        # cdd's duals are indexed by its own rows; only the value and x are needed exactly
        # where this fallback is taken, and y is recomputed by the caller if at all.
        return Fraction(lp.obj_value), x, None
