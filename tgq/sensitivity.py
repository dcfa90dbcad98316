"""One-sided derivatives of the grasp quality with respect to every design input.

The quality is q = min over unit directions u of h(u), where h(u) = sum over contacts of
h_c(u) and each h_c(u) is a linear program: the largest u . w over the contact's feasible
wrenches. In the lifted variables x = (beta, t, tau) of a contact (force f = E beta in the
friction pyramid spanned by its edges E, tendon tensions t in their box, torsion tau),

    h_c(u) = max  u . W x   s.t.  J^T E beta = R t,  t_min <= t <= t_max,  beta >= 0,
                                  |tau| <= gamma n . E beta,

with W x = [f; lambda (d x f) + lambda tau n]. Every design input enters J (kinematics), R,
the bounds, E (friction), gamma, lambda or d (the fingertip), so the derivative of q is the
derivative of these programs' data at the binding facet, not of any vertex list.

At a binding facet (unit normal a, distance q), a perturbation delta of the inputs moves the
facet to first order by (Danskin's theorem for the outer minimum, Lagrangian sensitivity for
each inner program, and LP duality to join them)

    q'(delta) = max  sum_c [ a . W_c' x_c + a . W_c dx_c ]
                s.t. x_c on contact c's face in direction a,  sum_c W_c x_c parallel to a,
                     A_I dx_c + A_I' x_c <= b_I',  Eq dx_c + Eq' x_c = 0,

where I are the rows active on the whole face (the dual optimal set lives on them), and '
marks derivatives along delta: one small LP per binding facet and direction (HiGHS,
re-solved from the last basis). When the grasp has several binding facets (symmetric grasps
do), q'(delta) is the smallest of them. The right derivative is q'(+e_i) and the left one
-q'(-e_i); they differ exactly where the quality has a kink (a tie between facets, a
degenerate vertex), and both are reported.

No finite differences are taken: the program's data derivatives are analytic (forward-mode
differentiation of the DH chain), and the tests compare them with finite differences.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from . import _core

__all__ = ["InputSensitivity", "SensitivityResult", "sensitivity", "input_paths"]


# ----------------------------------------------------------------------------- inputs

@dataclass(frozen=True)
class _Input:
    """One numeric design input: where it lives in the file, and which data it moves."""

    path: str
    kind: str           # "dh", "posture", "base", "arm", "max", "min", "friction", "gamma", "lambda"
    owner: int          # finger index (finger kinds) or contact index (contact kinds); -1 for grasp
    local: Tuple[int, ...]  # position inside the owner's array


def _finger_inputs(i: int, finger) -> List[_Input]:
    n, l = finger.joints, finger.tendons
    out = []
    for j in range(n):
        for k in range(4):
            out.append(_Input(f"fingers[{i}].dh[{j}][{k}]", "dh", i, (j, k)))
    for j in range(n):
        out.append(_Input(f"fingers[{i}].posture[{j}]", "posture", i, (j,)))
    for r in range(3):
        out.append(_Input(f"fingers[{i}].base[{r}][3]", "base", i, (r,)))
    for j in range(n):
        for k in range(l):
            out.append(_Input(f"fingers[{i}].moment_arms[{j}][{k}]", "arm", i, (j, k)))
    for k in range(l):
        out.append(_Input(f"fingers[{i}].max_tensions[{k}]", "max", i, (k,)))
    for k in range(l):
        out.append(_Input(f"fingers[{i}].min_tensions[{k}]", "min", i, (k,)))
    return out


def _inputs(grasp) -> List[_Input]:
    out: List[_Input] = []
    for i, f in enumerate(grasp.fingers):
        out += _finger_inputs(i, f)
    for c, contact in enumerate(grasp.contacts):
        out.append(_Input(f"contacts[{c}].friction", "friction", c, ()))
        # A hard contact has no torsion variable, so its gamma = 0 sits on the boundary of
        # the valid inputs; only soft contacts get a torsional-friction input.
        if contact.torsional_friction > 0:
            out.append(_Input(f"contacts[{c}].torsional_friction", "gamma", c, ()))
    out.append(_Input("grasp.torque_scale", "lambda", -1, ()))
    return out


def input_paths(grasp) -> List[str]:
    """The paths of every numeric design input of a grasp, as ``sensitivity`` keys them."""
    return [x.path for x in _inputs(grasp)]


def _array(x) -> np.ndarray:
    """A Finger's optional array field (None when absent) as a float array, empty if absent."""
    return np.zeros(0) if x is None else np.asarray(x, dtype=float)


def _input_value(grasp, x: _Input) -> float:
    if x.kind in ("friction", "gamma"):
        c = grasp.contacts[x.owner]
        return float(c.friction if x.kind == "friction" else c.torsional_friction)
    if x.kind == "lambda":
        return float(grasp.torque_scale)
    f = grasp.fingers[x.owner]
    if x.kind == "dh":
        return float(np.asarray(f.dh)[x.local])
    if x.kind == "posture":
        return float(np.asarray(f.posture)[x.local])
    if x.kind == "base":
        return float(np.asarray(f.base)[x.local[0], 3])
    if x.kind == "arm":
        return float(np.asarray(f.moment_arms)[x.local])
    if x.kind == "max":
        return float(np.asarray(f.max_tensions)[x.local])
    mins = _array(f.min_tensions)
    return float(mins[x.local]) if mins.size else 0.0


# ----------------------------------------------------------------------------- kinematics

def _dh_step(theta, a, alpha, d):
    """The DH step matrix (the spec's T_i) and its partials in theta, a, alpha and d."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    S = np.array([[ct, -st * ca, st * sa, a * ct],
                  [st, ct * ca, -ct * sa, a * st],
                  [0.0, sa, ca, d],
                  [0.0, 0.0, 0.0, 1.0]])
    d_theta = np.array([[-st, -ct * ca, ct * sa, -a * st],
                        [ct, -st * ca, st * sa, a * ct],
                        [0.0, 0.0, 0.0, 0.0],
                        [0.0, 0.0, 0.0, 0.0]])
    d_a = np.zeros((4, 4))
    d_a[0, 3], d_a[1, 3] = ct, st
    d_alpha = np.array([[0.0, st * sa, st * ca, 0.0],
                        [0.0, -ct * sa, -ct * ca, 0.0],
                        [0.0, ca, -sa, 0.0],
                        [0.0, 0.0, 0.0, 0.0]])
    d_d = np.zeros((4, 4))
    d_d[2, 3] = 1.0
    return S, d_theta, d_a, d_alpha, d_d


@dataclass
class _FingerJets:
    """A finger's fingertip, Jacobian (coupled) and moment arms (coupled), each with its
    derivatives with respect to the finger's inputs, in ``_finger_inputs`` order."""

    tip: np.ndarray      # 3
    jac: np.ndarray      # 3 x k
    arms: np.ndarray     # k x l
    d_tip: np.ndarray    # P x 3
    d_jac: np.ndarray    # P x 3 x k
    index: Dict[Tuple[str, Tuple[int, ...]], int]  # (kind, local) -> row of the jets


def _finger_jets(finger) -> _FingerJets:
    n, l = finger.joints, finger.tendons
    dh = np.asarray(finger.dh, dtype=float).reshape(n, 4)
    q = np.asarray(finger.posture, dtype=float).reshape(n)
    inputs = _finger_inputs(0, finger)
    index = {(x.kind, x.local): r for r, x in enumerate(inputs)}
    P = len(inputs)
    T = np.asarray(finger.base, dtype=float).copy()
    dT = np.zeros((P, 4, 4))
    for r in range(3):
        dT[index[("base", (r,))], r, 3] = 1.0
    axes, origins, d_axes, d_origins = [], [], [], []
    for i in range(n):
        axes.append(T[:3, 2].copy())
        origins.append(T[:3, 3].copy())
        d_axes.append(dT[:, :3, 2].copy())
        d_origins.append(dT[:, :3, 3].copy())
        a, alpha, d, offset = dh[i]
        S, s_theta, s_a, s_alpha, s_d = _dh_step(q[i] + offset, a, alpha, d)
        dT = dT @ S
        for kind, local, dS in (("dh", (i, 0), s_a), ("dh", (i, 1), s_alpha), ("dh", (i, 2), s_d),
                                ("dh", (i, 3), s_theta), ("posture", (i,), s_theta)):
            dT[index[(kind, local)]] += T @ dS
        T = T @ S
    tip, d_tip = T[:3, 3].copy(), dT[:, :3, 3].copy()
    jac = np.zeros((3, n))
    d_jac = np.zeros((P, 3, n))
    for i in range(n):
        jac[:, i] = np.cross(axes[i], tip - origins[i])
        d_jac[:, :, i] = np.cross(d_axes[i], tip - origins[i]) + np.cross(axes[i], d_tip - d_origins[i])
    arms = np.asarray(finger.moment_arms, dtype=float).reshape(n, l)
    C = _array(finger.coupling)
    if C.size:
        jac, d_jac, arms = jac @ C, d_jac @ C, C.T @ arms
    return _FingerJets(tip, jac, arms, d_tip, d_jac, index)


# ----------------------------------------------------------------------------- contact programs

@dataclass
class _ContactLP:
    """Contact c's support program in the lifted variables x = (beta, t[, tau])."""

    finger: int
    kE: int
    l: int
    soft: bool
    E: np.ndarray         # 3 x kE pyramid edges
    normal: np.ndarray    # unit
    d: np.ndarray         # fingertip - torque origin
    lam: float
    gamma: float
    mu: float
    tmin: np.ndarray
    tmax: np.ndarray
    W: np.ndarray         # 6 x dim, wrench of x
    A: np.ndarray         # inequality rows A x <= b
    b: np.ndarray
    Eq: np.ndarray        # equality rows Eq x = 0
    tol: float = 0.0      # width of the face's slab {g.x >= h - tol} (set per facet)

    @property
    def dim(self) -> int:
        return self.kE + self.l + (1 if self.soft else 0)


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _contact_lp(grasp, c: int, jets: Sequence[_FingerJets]) -> _ContactLP:
    contact = grasp.contacts[c]
    fi = grasp.finger_index(contact.finger)
    finger = grasp.fingers[fi]
    J = jets[fi]
    E = np.asarray(_core.friction_cone(grasp, c), dtype=float).T
    normal = np.asarray(contact.normal, dtype=float)
    normal = normal / np.linalg.norm(normal)
    l = finger.tendons
    kE = E.shape[1]
    soft = contact.torsional_friction > 0
    d = J.tip - np.asarray(grasp.torque_origin, dtype=float)
    lam = float(grasp.torque_scale)
    gamma = float(contact.torsional_friction)
    tmax = np.asarray(finger.max_tensions, dtype=float)
    mins = _array(finger.min_tensions)
    tmin = mins if mins.size else np.zeros(l)
    dim = kE + l + (1 if soft else 0)
    W = np.zeros((6, dim))
    W[:3, :kE] = E
    W[3:, :kE] = lam * _skew(d) @ E
    if soft:
        W[3:, -1] = lam * normal
    k = J.jac.shape[1]
    Eq = np.zeros((k, dim))
    Eq[:, :kE] = J.jac.T @ E
    Eq[:, kE:kE + l] = -J.arms
    rows, rhs = [], []
    for j in range(l):           # -t <= -tmin
        r = np.zeros(dim); r[kE + j] = -1.0; rows.append(r); rhs.append(-tmin[j])
    for j in range(l):           # t <= tmax
        r = np.zeros(dim); r[kE + j] = 1.0; rows.append(r); rhs.append(tmax[j])
    for j in range(kE):          # -beta <= 0
        r = np.zeros(dim); r[j] = -1.0; rows.append(r); rhs.append(0.0)
    if soft:                     # +-tau - gamma n.E beta <= 0
        nE = normal @ E
        for s in (1.0, -1.0):
            r = np.zeros(dim); r[:kE] = -gamma * nE; r[-1] = s; rows.append(r); rhs.append(0.0)
    return _ContactLP(fi, kE, l, soft, E, normal, d, lam, gamma, float(contact.friction), tmin, tmax,
                      W, np.array(rows), np.array(rhs), Eq)


@dataclass
class _Delta:
    """Derivatives of one contact program's data along a direction of the inputs."""

    W: np.ndarray
    A: np.ndarray
    b: np.ndarray
    Eq: np.ndarray


def _contact_delta(lp: _ContactLP, jets: _FingerJets, coef_finger: Mapping[int, float],
                   d_mu: float, d_gamma: float, d_lam: float, d_arms: np.ndarray,
                   d_tmin: np.ndarray, d_tmax: np.ndarray) -> _Delta:
    """``coef_finger``: row of the finger's jets -> coefficient (kinematic inputs only)."""
    kE, l, dim = lp.kE, lp.l, lp.dim
    d_tip = np.zeros(3)
    d_jac = np.zeros_like(jets.jac)
    for row, w in coef_finger.items():
        d_tip += w * jets.d_tip[row]
        d_jac += w * jets.d_jac[row]
    # Edges e_j = n + mu (cos t + sin b), so de_j/dmu = (e_j - n) / mu.
    d_E = (lp.E - lp.normal[:, None]) * (d_mu / lp.mu) if d_mu else np.zeros_like(lp.E)
    dW = np.zeros((6, dim))
    dW[:3, :kE] = d_E
    dW[3:, :kE] = d_lam * _skew(lp.d) @ lp.E + lp.lam * _skew(d_tip) @ lp.E + lp.lam * _skew(lp.d) @ d_E
    if lp.soft:
        dW[3:, -1] = d_lam * lp.normal
    dEq = np.zeros_like(lp.Eq)
    dEq[:, :kE] = d_jac.T @ lp.E + jets.jac.T @ d_E
    dEq[:, kE:kE + l] = -d_arms
    dA = np.zeros_like(lp.A)
    if lp.soft:
        nE, n_dE = lp.normal @ lp.E, lp.normal @ d_E
        dA[-2:, :kE] = -(d_gamma * nE + lp.gamma * n_dE)
    db = np.zeros_like(lp.b)
    db[:l] = -d_tmin
    db[l:2 * l] = d_tmax
    return _Delta(dW, dA, db, dEq)


# ----------------------------------------------------------------------------- the first-order LP

def _highs(num_col: int, cost, col_lower, col_upper, A, row_lower, row_upper, maximize: bool):
    """A HiGHS instance holding one LP (dense A), quiet and with tight tolerances."""
    import highspy

    # Column-wise sparse form of the dense matrix.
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
    h.passModel(model)
    return h


def _solve(h, what: str) -> float:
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


def _face_rows(lp: _ContactLP, g: np.ndarray) -> Tuple[np.ndarray, float]:
    """The inequality rows active on the whole face of contact ``lp`` in the direction whose
    objective is ``g`` (the rows whose largest slack over the face is below rounding), and
    the face's floor h - tol, h being the program's own optimum. Only those rows bind the first-order motion (module
    docstring): the dual optimal set is {y >= 0 on these rows, 0 elsewhere}. The face is
    {g.x >= h - tol} with h from this program, not from the C++ vertex sets, so that it is
    never empty by a rounding difference between the two."""
    import highspy

    inf = highspy.kHighsInf
    m, k, dim = lp.A.shape[0], lp.Eq.shape[0], lp.dim
    A = np.vstack([lp.A, lp.Eq, g.reshape(1, -1)])
    lower = np.concatenate([np.full(m, -inf), np.zeros(k), [-inf]])
    upper = np.concatenate([lp.b, np.zeros(k), [inf]])
    h = _highs(dim, np.zeros(dim), np.full(dim, -inf), np.full(dim, inf), A, lower, upper, maximize=False)
    size = max(float(np.abs(lp.tmax).max()), float(np.abs(lp.W).max()) * float(np.abs(lp.tmax).max()), 1e-300)
    active = set()
    # The rows a dual optimum of the contact's own program rests on are active on the whole
    # face (complementary slackness). Taking them whatever their computed slack keeps g in
    # the cone of the chosen rows, so the first-order program stays bounded even where
    # conditioning makes a slack look larger than it is.
    h.changeColsCost(dim, np.arange(dim), -g)
    best = -_solve(h, "a contact's support program")
    solution = h.getSolution()
    x_opt = np.asarray(solution.col_value, dtype=float)
    duals = np.asarray(solution.row_dual[:m], dtype=float)
    scale = max(float(np.abs(duals).max()), 1e-300)
    active.update(int(i) for i in np.nonzero(np.abs(duals) > 1e-9 * scale)[0])
    # The slab is widened where HiGHS, within its own tolerances, finds a face of nearly
    # one point empty.
    for widen in (1.0, 1e2, 1e4):
        tol = lp.tol * widen
        h.changeRowBounds(m + k, best - tol, inf)
        try:
            found = set()
            for i in range(m):
                if lp.b[i] - lp.A[i] @ x_opt > 1e-6 * size * max(float(np.abs(lp.A[i]).max()), 1.0):
                    continue  # inactive at an optimal point: not active on the whole face
                h.changeColsCost(dim, np.arange(dim), lp.A[i])
                least = _solve(h, "the face of a contact's set")       # min A_i x over the face
                if lp.b[i] - least <= 1e-7 * size * max(float(np.abs(lp.A[i]).max()), 1.0):
                    found.add(i)
            break
        except _core.NumericalError:
            if widen == 1e4:
                raise
    return np.array(sorted(active | found), dtype=int), best - tol


class _FacetProgram:
    """The first-order LP at one binding facet (unit normal ``a``; module docstring), built
    once per facet. Its parts that depend on the direction (the objective on x, the
    derivative blocks A' and Eq', the bounds b') are updated per direction, and HiGHS
    re-solves from the previous basis."""

    def __init__(self, lps: Sequence[_ContactLP], a: np.ndarray):
        import highspy

        inf = highspy.kHighsInf
        self.lps, self.a = lps, a
        sizes = [2 * lp.dim for lp in lps]
        col0 = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        N = int(col0[-1])
        rows, lower, upper = [], [], []
        count = 0

        def add(block, lo, hi):
            nonlocal count
            rows.append(block)
            lower.extend(lo)
            upper.extend(hi)
            count += block.shape[0]
            return np.arange(count - block.shape[0], count)

        # The foot point sum_c W_c x_c lies on the line through a: its components in a's
        # orthogonal complement vanish.
        basis = np.linalg.svd(a.reshape(1, 6))[2][1:]          # 5 x 6, orthonormal rows _|_ a
        coupling = np.zeros((5, N))
        cost = np.zeros(N)
        self.slots = []   # per contact: (x columns, dx-A rows, dx-Eq rows, active row indices)
        for lp, o in zip(lps, col0[:-1]):
            dim, m, k = lp.dim, lp.A.shape[0], lp.Eq.shape[0]
            x, dx = np.arange(o, o + dim), np.arange(o + dim, o + 2 * dim)
            g = lp.W.T @ a
            cost[dx] = g
            active, floor = _face_rows(lp, g)
            # x in the contact's set and on its face in direction a (within tolerance).
            block = np.zeros((m + 1, N))
            block[:m, x] = lp.A
            block[m, x] = g
            add(block, [-inf] * m + [floor], list(lp.b) + [inf])
            block = np.zeros((k, N))
            block[:, x] = lp.Eq
            add(block, [0.0] * k, [0.0] * k)
            # First-order feasibility of dx for the rows active on the whole face:
            # A_I dx + A_I' x <= b_I', Eq dx + Eq' x = 0 (A', Eq', b' set per direction).
            block = np.zeros((len(active), N))
            block[:, dx] = lp.A[active]
            dx_a = add(block, [-inf] * len(active), [0.0] * len(active))
            block = np.zeros((k, N))
            block[:, dx] = lp.Eq
            dx_eq = add(block, [0.0] * k, [0.0] * k)
            self.slots.append((x, dx_a, dx_eq, active))
            coupling[:, x] = basis @ lp.W
        add(coupling, [0.0] * 5, [0.0] * 5)
        self.h = _highs(N, cost, np.full(N, -inf), np.full(N, inf), np.vstack(rows), lower, upper, maximize=True)
        self._last: Dict[int, Tuple[np.ndarray, np.ndarray]] = {}   # contact -> last derivative blocks sent

    def value(self, deltas: Sequence[_Delta]) -> float:
        import highspy

        h, inf = self.h, highspy.kHighsInf
        for c, (lp, dl, (x, dx_a, dx_eq, active)) in enumerate(zip(self.lps, deltas, self.slots)):
            h.changeColsCost(len(x), x, dl.W.T @ self.a)
            if len(active):
                h.changeRowsBounds(len(dx_a), dx_a, np.full(len(dx_a), -inf), dl.b[active])
            # Of A only the torsion rows move (with gamma and the pyramid); of Eq, the
            # beta and t columns (with J, the pyramid and R). Only the coefficients that
            # differ from the last direction's are sent.
            block = np.zeros((len(active), lp.kE))
            torsion = [k for k, r in enumerate(active) if lp.soft and r >= lp.A.shape[0] - 2]
            for k in torsion:
                block[k] = dl.A[active[k], :lp.kE]
            eq = dl.Eq[:, :lp.kE + lp.l]
            last_a, last_eq = self._last.get(c, (np.zeros_like(block), np.zeros_like(eq)))
            for r, j in zip(*np.nonzero(block != last_a)):
                h.changeCoeff(int(dx_a[r]), int(x[j]), float(block[r, j]))
            for r, j in zip(*np.nonzero(eq != last_eq)):
                h.changeCoeff(int(dx_eq[r]), int(x[j]), float(eq[r, j]))
            self._last[c] = (block, eq.copy())
        return _solve(h, "the first-order program at a binding facet")


# ----------------------------------------------------------------------------- results

@dataclass(frozen=True)
class InputSensitivity:
    """The one-sided derivatives of the quality with respect to one input.

    ``d_plus`` is the right derivative (input increased), ``d_minus`` the left one; they
    differ where the quality has a kink. Elasticities are value / quality times them.
    """

    path: str
    value: float
    d_plus: float
    d_minus: float
    elasticity_plus: float
    elasticity_minus: float

    @property
    def smooth(self) -> bool:
        """True when the two one-sided derivatives agree to 1e-6 of their size (the
        first-order programs are solved to about 1e-9 of the data's scale)."""
        return abs(self.d_plus - self.d_minus) <= 1e-6 * max(abs(self.d_plus), abs(self.d_minus)) + 1e-12


def _elasticity(value, q, d):
    if q == 0:
        return math.nan
    return value / q * d


@dataclass
class SensitivityResult:
    """Quality, its binding facets and the one-sided derivatives of every input."""

    quality: float
    force_closure: bool
    binding_normals: np.ndarray                 # one row per distinct binding facet
    inputs: Dict[str, InputSensitivity] = field(default_factory=dict)
    _model: Optional["_LocalModel"] = field(default=None, repr=False)

    def derivative(self, direction: Mapping[str, float]) -> Tuple[float, float]:
        """One-sided derivatives ``(d_plus, d_minus)`` of the quality along a direction of
        the inputs, given as path -> coefficient (e.g. the same input of every finger)."""
        if self._model is None:
            raise _core.InvalidInputError("direction: this result has no local model")
        return self._model.derivative(direction)

    def to_dict(self) -> dict:
        return {
            "quality": self.quality,
            "force_closure": self.force_closure,
            "binding_facets": len(self.binding_normals),
            "inputs": {p: {"value": s.value, "d_plus": s.d_plus, "d_minus": s.d_minus,
                           "elasticity_plus": s.elasticity_plus, "elasticity_minus": s.elasticity_minus}
                       for p, s in self.inputs.items()},
        }


def _distinct(normals: Iterable[np.ndarray], tol: float = 1e-8) -> List[np.ndarray]:
    """Binding facets that are one hyperplane (the iteration triangulates a degenerate facet
    into simplices) counted once."""
    kept: List[np.ndarray] = []
    for n in normals:
        if all(np.linalg.norm(n - k) > tol for k in kept):
            kept.append(n)
    return kept


class _LocalModel:
    """Everything the first-order programs need at one grasp."""

    def __init__(self, grasp, max_iterations: int = 200000):
        self.grasp = grasp
        r = _core.quality(grasp, "float", False, max_iterations, 0, False, False, True)
        self.quality = float(r.value)
        self.force_closure = bool(r.force_closure)
        self.offset = float(r.binding.offset) if r.has_binding else math.nan
        if not r.has_binding:
            raise _core.DegenerateInputError(
                "grasp: the grasp wrench set is flat or empty, so the quality has no binding facet to differentiate")
        self.normals = _distinct(np.asarray(t.normal, dtype=float).ravel() for t in r.ties)
        self.jets = [_finger_jets(f) for f in grasp.fingers]
        self.lps = [_contact_lp(grasp, c, self.jets) for c in range(len(grasp.contacts))]
        self.wrenches = [np.asarray(_core.contact_wrenches(grasp, c, "float").wrenches, dtype=float)
                         for c in range(len(grasp.contacts))]
        self.inputs = {x.path: x for x in _inputs(grasp)}
        self._facet_programs: Optional[List[_FacetProgram]] = None
        self._sizes: Dict[str, float] = {}

    def _deltas(self, direction: Mapping[str, float]) -> List[_Delta]:
        coef_f: List[Dict[int, float]] = [dict() for _ in self.grasp.fingers]
        d_arms = [np.zeros_like(j.arms) for j in self.jets]
        d_tmin = [np.zeros(f.tendons) for f in self.grasp.fingers]
        d_tmax = [np.zeros(f.tendons) for f in self.grasp.fingers]
        d_mu = np.zeros(len(self.grasp.contacts))
        d_gamma = np.zeros(len(self.grasp.contacts))
        d_lam = 0.0
        for path, w in direction.items():
            x = self.inputs.get(path)
            if x is None:
                raise _core.InvalidInputError(f"direction: expected input paths of this grasp "
                                              f"(e.g. {next(iter(self.inputs))!r}), got {path!r}")
            w = float(w)
            if w == 0.0:
                continue
            if x.kind in ("dh", "posture", "base"):
                row = self.jets[x.owner].index[(x.kind, x.local)]
                coef_f[x.owner][row] = coef_f[x.owner].get(row, 0.0) + w
            elif x.kind == "arm":
                f = self.grasp.fingers[x.owner]
                unit = np.zeros((f.joints, f.tendons))
                unit[x.local] = w
                C = _array(f.coupling)
                d_arms[x.owner] += C.T @ unit if C.size else unit
            elif x.kind == "max":
                d_tmax[x.owner][x.local] += w
            elif x.kind == "min":
                d_tmin[x.owner][x.local] += w
            elif x.kind == "friction":
                d_mu[x.owner] += w
            elif x.kind == "gamma":
                d_gamma[x.owner] += w
            else:
                d_lam += w
        return [_contact_delta(lp, self.jets[lp.finger], coef_f[lp.finger], d_mu[c], d_gamma[c], d_lam,
                               d_arms[lp.finger], d_tmin[lp.finger], d_tmax[lp.finger])
                for c, lp in enumerate(self.lps)]

    def _programs(self) -> List[_FacetProgram]:
        if self._facet_programs is None:
            self._facet_programs = []
            for a in self.normals:
                for lp, w in zip(self.lps, self.wrenches):
                    lp.tol = 1e-12 * max(float(np.abs(w).max()), 1e-300)
                self._facet_programs.append(_FacetProgram(self.lps, a))
        return self._facet_programs

    def _offset_derivative(self, direction: Mapping[str, float]) -> float:
        """The binding offset's derivative along +direction: the least over binding facets."""
        deltas = self._deltas(direction)
        return min(p.value(deltas) for p in self._programs())

    def _size(self, path: str) -> float:
        """The magnitude an input's direction is scaled to: an angle's is at least 1 rad;
        any other input's is its value, but at least 1e-3 of the largest input of its kind
        in its owner (a zero or tiny input), and 1 when all of those are zero."""
        if path in self._sizes:
            return self._sizes[path]
        x = self.inputs[path]
        v = abs(_input_value(self.grasp, x))
        if x.kind == "posture" or (x.kind == "dh" and x.local[1] in (1, 3)):
            size = max(v, 1.0)
        else:
            peers = [abs(_input_value(self.grasp, y)) for y in self.inputs.values()
                     if y.kind == x.kind and y.owner == x.owner and (y.kind != "dh" or y.local[1] == x.local[1])]
            size = max(v, 1e-3 * max(peers + [0.0])) or 1.0
        self._sizes[path] = size
        return size

    def derivative(self, direction: Mapping[str, float]) -> Tuple[float, float]:
        # The programs are solved along the direction scaled so that its largest move of an
        # input is that input's own size (the programs are positively homogeneous in the
        # direction, and this keeps their coefficients near the data's), then scaled back.
        scale = max((abs(float(w)) / self._size(p) for p, w in direction.items() if p in self.inputs), default=0.0)
        if scale == 0.0:
            unknown = [p for p in direction if p not in self.inputs]
            if unknown:
                self._deltas({unknown[0]: 1.0})  # raises the typed error naming it
            return 0.0, 0.0
        unit = {p: float(w) / scale for p, w in direction.items()}
        up = self._offset_derivative(unit) * scale
        down = -self._offset_derivative({p: -w for p, w in unit.items()}) * scale
        if self.force_closure:
            return up, down
        # q = max(0, offset): flat at 0 below the boundary, and a one-sided kink on it.
        if self.offset < 0 and not math.isclose(self.offset, 0.0, abs_tol=1e-12):
            return 0.0, 0.0
        return max(0.0, up), min(0.0, down)


def sensitivity(grasp, *, paths: Optional[Sequence[str]] = None, exact: bool = False,
                max_iterations: int = 200000) -> SensitivityResult:
    """One-sided derivatives of ``tgq.quality(grasp)`` with respect to the grasp's inputs.

    Returns a :class:`SensitivityResult` whose ``inputs`` maps each input's path in the
    file (``fingers[0].max_tensions[0]``, ``fingers[1].dh[2][0]`` for a link length,
    ``contacts[0].friction``, ``grasp.torque_scale``, ...; see ``input_paths``) to an
    :class:`InputSensitivity` with the right and left derivatives (N per unit of the input)
    and the elasticities value / q * dq/dvalue. ``paths`` restricts the inputs computed;
    ``result.derivative(direction)`` gives the one-sided derivatives along any combination
    of inputs. The derivatives come from the binding facets' first-order programs (module
    docstring), not from finite differences.

    ``exact=True`` is not available yet: exact rational derivatives need an exact LP
    solver for the first-order programs, and asking for them raises ``InvalidInputError``
    rather than returning float values under an exact name.
    """
    if exact:
        raise _core.InvalidInputError("exact: expected False (exact sensitivities are not implemented yet), got True")
    model = _LocalModel(grasp, max_iterations)
    chosen = list(model.inputs) if paths is None else list(paths)
    result = SensitivityResult(model.quality, model.force_closure, np.array(model.normals), _model=model)
    for path in chosen:
        if path not in model.inputs:
            raise _core.InvalidInputError(f"paths: expected input paths of this grasp (see tgq.input_paths), got {path!r}")
        x = model.inputs[path]
        value = _input_value(grasp, x)
        up, down = model.derivative({path: 1.0})
        result.inputs[path] = InputSensitivity(path, value, up, down, _elasticity(value, model.quality, up),
                                               _elasticity(value, model.quality, down))
    return result
