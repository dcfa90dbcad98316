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
marks derivatives along delta: one small LP per binding facet and direction. When the grasp
has several binding facets (symmetric grasps do), q'(delta) is the smallest of them.

The program is held reduced wherever it can be. For fixed x_c, contact c's dx part is the LP
max g_c . dx_c (g_c = W_c^T a) s.t. A_I dx_c <= b_I' - A_I' x_c, Eq dx_c = -Eq' x_c, whose
dual is min y . (b_I' - A_I' x_c) - z . Eq' x_c over D_c = {y >= 0, A_I^T y + Eq^T z = g_c}:
the contact program's dual optimal set, which depends on neither delta nor x. When the rows
[A_I; Eq] are linearly independent, D_c is one point (y_c, z_c) and has no recession
direction, so the dx part is feasible for every right-hand side and its optimum is exactly
y_c . b_I' - (A_I'^T y_c + Eq'^T z_c) . x_c, for every x_c. With every contact so,

    q'(delta) = sum_c y_c . b_I'  +  max  sum_c (W_c'^T a - A_I'^T y_c - Eq'^T z_c) . x_c
                                     s.t. the x part above,

the same optimum as the joint program (LP duality, nothing dropped), over a polytope that does
not depend on delta: only the costs do, linearly. An optimal basis of one direction has a
feasible vertex for every direction, and is optimal for another exactly when its multipliers
(one product with its stored inverse) keep their signs; then the value is a dot product with
its vertex, else HiGHS re-solves that direction and its basis is stored too (tgq._lp.FloatLP,
``reuse``; signs decided to 1e-12 of the program's multiplier scale). Measured on the 2N
three-finger optimisation points: 80 % of the values from a stored basis (every tension and
most moment-arm directions), and the HiGHS re-solves that remain take 9 pivots on average. Why not the x part fixed and the dx part's bases reused: at these programs the x
part is not one point. The tensions are redundant (more tendons than joints), so each
contact's face in x has dimension 5-10 at the 2N three-finger optimisation points measured,
while the duals are unique. What falls back to the joint program, for every direction of
that facet: a contact whose rows [A_I; Eq] are dependent (e.g. a face {0}, with more active
rows than variables) or, in float, nearly so (singular values of the row-scaled rows more
than 1e6 apart), or whose solution y is not >= 0. Ties between facets need nothing: each
facet's program is separate. Kinks need nothing: +delta and -delta are two cost vectors, and
the basis check decides each. In rationals the dual is solved exactly (independence decided
exactly) and the reduced program is tgq._lp.ExactLP's, checked exactly, so it is the joint
program's exact optimum: the same Fraction. In float the two agree to rounding (measured:
3e-13 of each derivative's scale, max(|d|, q / |input|), at the derivative points of the six
optimisations of ``tgq paper``). The right derivative is q'(+e_i) and the left one
-q'(-e_i); they differ exactly where the quality has a kink (a tie between facets, a
degenerate vertex), and both are reported.

No finite differences are taken: the program's data derivatives are analytic (forward-mode
differentiation of the DH chain), and the tests compare them with finite differences.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from . import _core, _lp
from .result_json import finite_or_none, fraction_text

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


# ----------------------------------------------------------------------------- number types

class _Float:
    """The float arithmetic of the programs: numpy float arrays, HiGHS."""

    exact = False
    dtype = float

    @staticmethod
    def num(x):
        return float(x)

    @staticmethod
    def array(x) -> np.ndarray:
        return np.asarray(x, dtype=float)


class _Rational:
    """The exact arithmetic: object arrays of Fractions (each double taken as the rational it
    is), HiGHS's optimal basis solved and checked in rationals (tgq._lp.ExactLP)."""

    exact = True
    dtype = object

    @staticmethod
    def num(x):
        return x if isinstance(x, Fraction) else Fraction(x)

    @staticmethod
    def array(x) -> np.ndarray:
        a = np.asarray(x, dtype=object)
        return np.vectorize(_Rational.num, otypes=[object])(a) if a.size else a.astype(object)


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
    lam: object
    gamma: object
    mu: object
    tmin: np.ndarray
    tmax: np.ndarray
    jac: np.ndarray       # 3 x k coupled Jacobian
    W: np.ndarray         # 6 x dim, wrench of x
    A: np.ndarray         # inequality rows A x <= b
    b: np.ndarray
    Eq: np.ndarray        # equality rows Eq x = 0
    tol: float = 0.0      # width of the face's slab {g.x >= h - tol} (float; set per facet)

    @property
    def dim(self) -> int:
        return self.kE + self.l + (1 if self.soft else 0)


def _skew(v):
    z = v[0] * 0
    return np.array([[z, -v[2], v[1]], [v[2], z, -v[0]], [-v[1], v[0], z]], dtype=np.asarray(v).dtype)


def _contact_lp(grasp, c: int, kin, normal, T) -> _ContactLP:
    """The program of contact c, from the data the C++ stages use (the coupled Jacobian and
    moment arms, the fingertip and the unit normal as C++ computes them in doubles), so that
    in rationals its optimum is exactly the support function of tgq's exact wrench set."""
    contact = grasp.contacts[c]
    fi = grasp.finger_index(contact.finger)
    finger = grasp.fingers[fi]
    E = T.array(np.asarray(_core.friction_cone(grasp, c), dtype=float).T)
    normal = T.array(normal)
    l = finger.tendons
    kE = E.shape[1]
    soft = contact.torsional_friction > 0
    d = T.array(kin.fingertip) - T.array(grasp.torque_origin)
    lam = T.num(grasp.torque_scale)
    gamma = T.num(contact.torsional_friction)
    tmax = T.array(finger.max_tensions)
    mins = _array(finger.min_tensions)
    tmin = T.array(mins) if mins.size else T.array(np.zeros(l))
    jac, arms = T.array(kin.jacobian), T.array(kin.moment_arms)
    dim = kE + l + (1 if soft else 0)
    W = T.array(np.zeros((6, dim)))
    W[:3, :kE] = E
    W[3:, :kE] = lam * _skew(d) @ E
    if soft:
        W[3:, -1] = lam * normal
    k = jac.shape[1]
    Eq = T.array(np.zeros((k, dim)))
    Eq[:, :kE] = jac.T @ E
    Eq[:, kE:kE + l] = -arms
    rows, rhs = [], []
    zero = T.array(np.zeros(dim))
    for j in range(l):           # -t <= -tmin
        r = zero.copy(); r[kE + j] = -1; rows.append(r); rhs.append(-tmin[j])
    for j in range(l):           # t <= tmax
        r = zero.copy(); r[kE + j] = 1; rows.append(r); rhs.append(tmax[j])
    for j in range(kE):          # -beta <= 0
        r = zero.copy(); r[j] = -1; rows.append(r); rhs.append(T.num(0))
    if soft:                     # +-tau - gamma n.E beta <= 0
        nE = normal @ E
        for s in (1, -1):
            r = zero.copy(); r[:kE] = -gamma * nE; r[-1] = s; rows.append(r); rhs.append(T.num(0))
    return _ContactLP(fi, kE, l, soft, E, normal, d, lam, gamma, T.num(contact.friction), tmin, tmax, jac,
                      W, np.array(rows, dtype=T.dtype), np.array(rhs, dtype=T.dtype), Eq)


@dataclass
class _Delta:
    """Derivatives of one contact program's data along a direction of the inputs."""

    W: np.ndarray
    A: np.ndarray
    b: np.ndarray
    Eq: np.ndarray


def _negated(deltas: Sequence[_Delta]) -> List[_Delta]:
    """The data derivatives along -direction. They are linear in the direction, and negating
    every term of a sum of products negates it exactly (rounding is symmetric), so these
    are -direction's, bit for bit."""
    return [_Delta(-d.W, -d.A, -d.b, -d.Eq) for d in deltas]


def _contact_delta(lp: _ContactLP, jets: _FingerJets, coef_finger: Mapping[int, float],
                   d_mu, d_gamma, d_lam, d_arms: np.ndarray,
                   d_tmin: np.ndarray, d_tmax: np.ndarray, T) -> _Delta:
    """``coef_finger``: row of the finger's jets -> coefficient (kinematic inputs only).
    The kinematic jets are float; in rationals they are taken as the rationals they are
    (exact for the base's translation, whose jets are 0 and 1)."""
    kE, l, dim = lp.kE, lp.l, lp.dim
    d_tip = T.array(np.zeros(3))
    d_jac = T.array(np.zeros_like(jets.jac))
    for row, w in coef_finger.items():
        d_tip = d_tip + w * T.array(jets.d_tip[row])
        d_jac = d_jac + w * T.array(jets.d_jac[row])
    # Edges e_j = n + mu (cos t + sin b), so de_j/dmu = (e_j - n) / mu.
    d_E = (lp.E - lp.normal[:, None]) * (d_mu / lp.mu) if d_mu else T.array(np.zeros(lp.E.shape))
    dW = T.array(np.zeros((6, dim)))
    dW[:3, :kE] = d_E
    dW[3:, :kE] = d_lam * _skew(lp.d) @ lp.E + lp.lam * _skew(d_tip) @ lp.E + lp.lam * _skew(lp.d) @ d_E
    if lp.soft:
        dW[3:, -1] = d_lam * lp.normal
    dEq = T.array(np.zeros(lp.Eq.shape))
    dEq[:, :kE] = d_jac.T @ lp.E + lp.jac.T @ d_E
    dEq[:, kE:kE + l] = -d_arms
    dA = T.array(np.zeros(lp.A.shape))
    if lp.soft:
        nE, n_dE = lp.normal @ lp.E, lp.normal @ d_E
        dA[-2:, :kE] = -(d_gamma * nE + lp.gamma * n_dE)
    db = T.array(np.zeros(lp.b.shape))
    db[:l] = -d_tmin
    db[l:2 * l] = d_tmax
    return _Delta(dW, dA, db, dEq)


# ----------------------------------------------------------------------------- the first-order LP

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
    h = _lp.highs(dim, np.zeros(dim), np.full(dim, -inf), np.full(dim, inf), A, lower, upper, maximize=False)
    size = max(float(np.abs(lp.tmax).max()), float(np.abs(lp.W).max()) * float(np.abs(lp.tmax).max()), 1e-300)
    active = set()
    # The rows a dual optimum of the contact's own program rests on are active on the whole
    # face (complementary slackness). Taking them whatever their computed slack keeps g in
    # the cone of the chosen rows, so the first-order program stays bounded even where
    # conditioning makes a slack look larger than it is.
    h.changeColsCost(dim, np.arange(dim), -g)
    best = -_lp.solve(h, "a contact's support program")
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
            # Inactive at an optimal point: not active on the whole face. The rows of the
            # dual optimum are in already.
            candidates = [i for i in range(m) if i not in active and
                          lp.b[i] - lp.A[i] @ x_opt <= 1e-6 * size * max(float(np.abs(lp.A[i]).max()), 1.0)]
            limit = {i: 1e-7 * size * max(float(np.abs(lp.A[i]).max()), 1.0) for i in candidates}
            # A row is active on the whole face when its largest slack there is below its
            # limit. One program finds a point of the face with the largest total slack
            # of the candidates, S: a row whose slack there is above its limit is not
            # active (its largest slack is larger still); when S is below every limit,
            # all are (no slack on the face exceeds S). Otherwise the rows left get a
            # program each, their largest slack.
            while candidates:
                h.changeColsCost(dim, np.arange(dim), np.sum(lp.A[candidates], axis=0))
                least = _lp.solve(h, "the face of a contact's set")   # min sum A_i x over the face
                if float(np.sum(lp.b[candidates])) - least <= min(limit.values()):
                    found.update(candidates)
                    candidates = []
                    break
                point = np.asarray(h.getSolution().col_value, dtype=float)
                left = [i for i in candidates if lp.b[i] - lp.A[i] @ point <= limit[i]]
                if len(left) == len(candidates):
                    break
                candidates = left
                limit = {i: limit[i] for i in candidates}
            for i in candidates:
                h.changeColsCost(dim, np.arange(dim), lp.A[i])
                least = _lp.solve(h, "the face of a contact's set")       # min A_i x over the face
                if lp.b[i] - least <= limit[i]:
                    found.add(i)
            break
        except _core.NumericalError:
            if widen == 1e4:
                raise
    return np.array(sorted(active | found), dtype=int), best - tol


def _face_rows_exact(lp: _ContactLP, g: np.ndarray, h_exact: Fraction) -> Tuple[np.ndarray, Fraction]:
    """``_face_rows`` in rationals: the face is exactly {g.x = h}, h the support function of
    tgq's exact wrench set in this direction, and a row is active on the whole face exactly
    when its least slack there is 0 (an exact program), or when an exact dual optimum of the
    contact's program rests on it."""
    m, k = lp.A.shape[0], lp.Eq.shape[0]
    A = list(lp.A) + list(lp.Eq) + [g]
    lower = [None] * m + [Fraction(0)] * k + [None]
    upper = list(lp.b) + [Fraction(0)] * k + [None]
    program = _lp.ExactLP(A, g, lower, upper, maximize=True)
    best, x_opt, duals = program.solve("a contact's support program")
    if best != h_exact:
        # The program and the C++ vertex sets are the same set from the same doubles; a
        # difference is a bug, not rounding.
        raise _core.NumericalError(f"sensitivity: a contact's support program gives {best}, its exact wrench set "
                                   f"{h_exact}; the two models of the contact disagree")
    active = set() if duals is None else {i for i in range(m) if duals[i] != 0}
    slack = max(1e-12 * abs(float(h_exact)), 1e-300)
    program.set_row_bounds(m + k, h_exact, None, slack)
    for i in range(m):
        if i in active or lp.b[i] != lp.A[i] @ np.array(x_opt, dtype=object):
            continue  # already known, or inactive at an optimal point
        program.set_objective(lp.A[i], maximize=False)
        least, _, _ = program.solve("the face of a contact's set")
        if least == lp.b[i]:
            active.add(i)
    return np.array(sorted(active), dtype=int), h_exact


def _orthogonal_basis(a: np.ndarray, T) -> np.ndarray:
    """Five rows spanning the orthogonal complement of a (orthonormal in float; in rationals
    e_i - (a_i / a_p) e_p, p the largest entry, which is rational)."""
    if not T.exact:
        return np.linalg.svd(np.asarray(a, dtype=float).reshape(1, 6))[2][1:]
    p = max(range(6), key=lambda i: abs(a[i]))
    rows = []
    for i in range(6):
        if i == p:
            continue
        r = T.array(np.zeros(6))
        r[i] = Fraction(1)
        r[p] = -a[i] / a[p]
        rows.append(r)
    return np.array(rows, dtype=object)


def _face_dual(lp: _ContactLP, active: np.ndarray, g: np.ndarray, T):
    """The dual of contact ``lp``'s program at its face in direction g, (y on the face rows
    ``active``, z on the balance rows Eq), when it is unique: when those rows are linearly
    independent, A_I^T y + Eq^T z = g has at most one solution, and it is the dual optimum
    (y >= 0). None when the rows are dependent (or, in float, nearly so: their row-scaled
    matrix's singular values are more than 1e6 apart), or the solution is not a dual
    optimum, which leaves the facet to the joint program (module docstring)."""
    M = T.array(np.vstack([lp.A[active], lp.Eq]) if len(active) else lp.Eq)
    r, n = M.shape
    if r > n:
        return None
    if T.exact:
        Mf = _lp.fmpq_mat([list(row) for row in M], r, n)
        gram = Mf * Mf.transpose()
        try:
            w = gram.solve(Mf * _lp.fmpq_mat([[v] for v in g], n, 1))
        except ZeroDivisionError:
            return None   # dependent rows
        w = np.array([_lp.to_fraction(w[i, 0]) for i in range(r)], dtype=object)
        if any(v != 0 for v in M.T @ w - g):
            return None
        y, z = w[:len(active)], w[len(active):]
        if any(v < 0 for v in y):
            return None
        return y, z
    norms = np.linalg.norm(M, axis=1)
    if np.any(norms == 0):
        return None
    scaled = M / norms[:, None]
    sv = np.linalg.svd(scaled, compute_uv=False)
    if sv[-1] <= 1e-6 * sv[0]:
        return None
    w = np.linalg.lstsq(scaled.T, g, rcond=None)[0] / norms
    gsize = max(float(np.abs(g).max()), 1e-300)
    if float(np.abs(M.T @ w - g).max()) > 1e-9 * gsize:
        return None
    y, z = w[:len(active)], w[len(active):]
    if len(y) and float(y.min()) < -1e-9 * float(np.abs(w).max()):
        return None
    return y, z


class _FacetProgram:
    """The first-order LP at one binding facet (outward normal ``a``; module docstring),
    built once per facet, in either number type. Where every contact's dual at the facet is
    unique (``_face_dual``), the program is held reduced: the x part alone, its costs
    changed per direction and re-solved from the stored optimal bases; otherwise whole, its
    parts that depend on the direction (the objective on x, the derivative blocks A' and
    Eq', the bounds b') updated per direction and re-solved from the previous basis. In
    float ``a`` is a unit vector and the optimum is the offset's derivative; in rationals
    ``a`` is the exact (not normalised) normal and the optimum is |a| times it."""

    def __init__(self, lps: Sequence[_ContactLP], a: np.ndarray, T, supports=None):
        self.lps, self.a, self.T = lps, a, T
        self.faces = []   # per contact: (g, rows active on the whole face, the face's floor, its float slack)
        for c, lp in enumerate(lps):
            g = lp.W.T @ a
            if T.exact:
                active, floor = _face_rows_exact(lp, g, supports[c])
                face_slack = max(1e-12 * abs(float(floor)), 1e-300)
            else:
                active, floor = _face_rows(lp, g)
                face_slack = 0.0
            self.faces.append((g, active, floor, face_slack))
        self.duals = [_face_dual(lp, active, g, T) for lp, (g, active, _, _) in zip(lps, self.faces)]
        self.reduced = self._build(False) if all(d is not None for d in self.duals) else None
        if self.reduced is not None:
            self.columns = np.concatenate([x for x, _, _, _ in self.reduced[1]])
        self.joint = None
        self._last: Dict[int, Tuple[np.ndarray, np.ndarray]] = {}   # contact -> last derivative blocks sent

    def _build(self, joint: bool):
        """The program and its column slots: the x part (each contact's set, its face, the
        foot point on a's line), and with ``joint`` the dx part too."""
        T, lps, a = self.T, self.lps, self.a
        sizes = [(2 if joint else 1) * lp.dim for lp in lps]
        col0 = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        N = int(col0[-1])
        rows, lower, upper, slack = [], [], [], []
        count = 0
        zero = T.num(0)

        def add(block, lo, hi, sl=None):
            nonlocal count
            rows.append(block)
            lower.extend(lo)
            upper.extend(hi)
            slack.extend(sl if sl is not None else [0.0] * block.shape[0])
            count += block.shape[0]
            return np.arange(count - block.shape[0], count)

        # The foot point sum_c W_c x_c lies on the line through a: its components in a's
        # orthogonal complement vanish.
        basis = _orthogonal_basis(a, T)
        coupling = T.array(np.zeros((5, N)))
        cost = T.array(np.zeros(N))
        slots = []   # per contact: (x columns, dx-A rows, dx-Eq rows, active row indices)
        for c, (lp, o, (g, active, floor, face_slack)) in enumerate(zip(lps, col0[:-1], self.faces)):
            dim, m, k = lp.dim, lp.A.shape[0], lp.Eq.shape[0]
            x = np.arange(o, o + dim)
            # x in the contact's set and on its face in direction a (within tolerance in float).
            block = T.array(np.zeros((m + 1, N)))
            block[:m, x] = lp.A
            block[m, x] = g
            add(block, [None] * m + [floor], list(lp.b) + [None], [0.0] * m + [face_slack])
            block = T.array(np.zeros((k, N)))
            block[:, x] = lp.Eq
            add(block, [zero] * k, [zero] * k)
            dx_a = dx_eq = None
            if joint:
                dx = np.arange(o + dim, o + 2 * dim)
                cost[dx] = g
                # First-order feasibility of dx for the rows active on the whole face:
                # A_I dx + A_I' x <= b_I', Eq dx + Eq' x = 0 (A', Eq', b' set per direction).
                block = T.array(np.zeros((len(active), N)))
                block[:, dx] = lp.A[active]
                dx_a = add(block, [None] * len(active), [zero] * len(active))
                block = T.array(np.zeros((k, N)))
                block[:, dx] = lp.Eq
                dx_eq = add(block, [zero] * k, [zero] * k)
            slots.append((x, dx_a, dx_eq, active))
            coupling[:, x] = basis @ lp.W
        add(coupling, [zero] * 5, [zero] * 5)
        A = np.vstack(rows)
        if T.exact:
            return _lp.ExactLP(A, cost, lower, upper, maximize=True, slack=slack), slots
        return _lp.FloatLP(A, cost, lower, upper, maximize=True), slots

    def value(self, deltas: Sequence[_Delta]):
        if self.reduced is not None:
            return self._reduced_value(deltas)
        return self._joint_value(deltas)

    def values(self, directions: Sequence[Sequence[_Delta]]) -> np.ndarray:
        """``value`` of each direction (float), the reduced program's costs solved together
        (FloatLP.solve_costs)."""
        if self.reduced is None or self.T.exact:
            return np.array([float(self.value(d)) for d in directions], dtype=float)
        lp, _ = self.reduced
        terms = [self._reduced_costs(d) for d in directions]
        costs = np.zeros((len(terms), lp.n))
        costs[:, self.columns] = [c for _, c in terms]
        return np.array([k for k, _ in terms], dtype=float) + lp.solve_costs(
            costs, "the first-order program at a binding facet")

    def _reduced_costs(self, deltas: Sequence[_Delta]):
        """The reduced program's constant sum_c y_c . b_I' and its costs on the x part,
        W_c'^T a - A_I'^T y_c - Eq'^T z_c per contact (module docstring): only the costs
        depend on the direction."""
        T = self.T
        _, slots = self.reduced
        constant = T.num(0)
        costs = []
        for dl, (x, _, _, active), (y, z) in zip(deltas, slots, self.duals):
            cost = dl.W.T @ self.a - dl.Eq.T @ z
            if len(active):
                cost = cost - dl.A[active].T @ y
                constant = constant + dl.b[active] @ y
            costs.append(cost)
        return constant, np.concatenate(costs)

    def _reduced_value(self, deltas: Sequence[_Delta]):
        lp, _ = self.reduced
        constant, costs = self._reduced_costs(deltas)
        lp.set_costs(self.columns, costs)
        return constant + lp.solve("the first-order program at a binding facet", reuse=True)[0]

    def _joint_value(self, deltas: Sequence[_Delta]):
        T = self.T
        if self.joint is None:
            self.joint = self._build(True)
        lp, slots = self.joint
        for c, (contact, dl, (x, dx_a, dx_eq, active)) in enumerate(zip(self.lps, deltas, slots)):
            lp.set_costs(x, dl.W.T @ self.a)
            if T.exact:
                for r, i in zip(dx_a, active):
                    lp.set_row_bounds(int(r), None, dl.b[i])
            elif len(active):
                lp.set_upper_bounds(dx_a, dl.b[active])
            # Of A only the torsion rows move (with gamma and the pyramid); of Eq, the
            # beta and t columns (with J, the pyramid and R). Only the coefficients that
            # differ from the last direction's are sent.
            block = T.array(np.zeros((len(active), contact.kE)))
            torsion = [k for k, r in enumerate(active) if contact.soft and r >= contact.A.shape[0] - 2]
            for k in torsion:
                block[k] = dl.A[active[k], :contact.kE]
            eq = dl.Eq[:, :contact.kE + contact.l]
            last_a, last_eq = self._last.get(c, (T.array(np.zeros(block.shape)), T.array(np.zeros(eq.shape))))
            for r, j in zip(*np.nonzero(block != last_a)):
                lp.set_coeff(int(dx_a[r]), int(x[j]), block[r, j])
            for r, j in zip(*np.nonzero(eq != last_eq)):
                lp.set_coeff(int(dx_eq[r]), int(x[j]), eq[r, j])
            self._last[c] = (block, eq.copy())
        return lp.solve("the first-order program at a binding facet")[0]


# ----------------------------------------------------------------------------- results

@dataclass(frozen=True)
class InputSensitivity:
    """The one-sided derivatives of the quality with respect to one input.

    ``d_plus`` is the right derivative (input increased), ``d_minus`` the left one; they
    differ where the quality has a kink. Elasticities are value / quality times them.

    With ``sensitivity(..., exact=True)``, ``exact`` is True for the inputs that enter tgq's
    exact computation rationally (tensions, moment arms of uncoupled fingers, the base's
    translation, torsional friction, the torque scale), and then ``exact_elasticity_*``
    (value / q * dq/dvalue) and ``exact_d_squared_*`` (d(q^2)/dvalue) are exact
    ``Fraction``s. Both are rational although q itself is a square root: the binding facet's
    offset b and its first-order program's optimum V share the normal's length, so
    dq/q = V/b. ``d_plus`` and ``d_minus`` are then q times V/b in float. The other inputs
    (angles, link lengths, friction) reach the exact computation through doubles rounded
    once (cosines, the pyramid's edges), so their derivatives there are float only.
    """

    path: str
    value: float
    d_plus: float
    d_minus: float
    elasticity_plus: float
    elasticity_minus: float
    exact: bool = False
    exact_elasticity_plus: Optional[Fraction] = None
    exact_elasticity_minus: Optional[Fraction] = None
    exact_d_squared_plus: Optional[Fraction] = None
    exact_d_squared_minus: Optional[Fraction] = None

    @property
    def smooth(self) -> bool:
        """True when the two one-sided derivatives agree to 1e-6 of their size (the
        first-order programs are solved to about 1e-9 of the data's scale); exactly, when
        the exact values are known."""
        if self.exact_d_squared_plus is not None:
            return self.exact_d_squared_plus == self.exact_d_squared_minus
        return abs(self.d_plus - self.d_minus) <= 1e-6 * max(abs(self.d_plus), abs(self.d_minus)) + 1e-12


def _elasticity(value, q, d):
    if q == 0:
        return math.nan
    return value / q * d


@dataclass
class SensitivityResult:
    """Quality, its binding facets and the one-sided derivatives of every input.

    ``exact`` and ``certified`` results also carry ``quality_squared_exact``, tgq's exact q^2;
    ``certified`` ones the ``certificate`` of the float quality (see ``sensitivity``)."""

    quality: float
    force_closure: bool
    binding_normals: np.ndarray                 # one row per distinct binding facet (unit)
    inputs: Dict[str, InputSensitivity] = field(default_factory=dict)
    exact: bool = False
    quality_squared_exact: Optional[Fraction] = None
    certificate: str = ""
    _model: Optional["_LocalModel"] = field(default=None, repr=False)

    def derivative(self, direction: Mapping[str, float]) -> Tuple[float, float]:
        """One-sided derivatives ``(d_plus, d_minus)`` of the quality along a direction of
        the inputs, given as path -> coefficient (e.g. the same input of every finger)."""
        if self._model is None:
            raise _core.InvalidInputError("direction: this result has no local model")
        return self._model.derivative(direction)

    def derivatives(self, directions: Sequence[Mapping[str, float]]) -> np.ndarray:
        """``derivative`` of each direction, as a k x 2 array of (d_plus, d_minus); in float
        the first-order programs of all of them are solved together (a derivative point of
        the paper's optimisations, every parameter's direction, in 1.4-1.8 times less time
        than one call per direction: benchmarks/optimize.py)."""
        if self._model is None:
            raise _core.InvalidInputError("directions: this result has no local model")
        directions = list(directions)
        for k, d in enumerate(directions):
            if not isinstance(d, Mapping):
                raise _core.InvalidInputError(f"directions[{k}]: expected a mapping of input path to coefficient, "
                                              f"got {type(d).__name__}")
        return self._model.derivatives(directions)

    def exact_relative_derivative(self, direction: Mapping[str, float]) -> Optional[Tuple[Fraction, Fraction]]:
        """Exact one-sided relative derivatives ``(dq/q along +direction, -(dq/q) along
        -direction)`` of an ``exact=True`` result; times an input's value they are its exact
        elasticities. None where they are not exact: a float result, no force closure
        (q = 0), or a direction that moves an input entering the exact computation through
        rounded doubles (``InputSensitivity.exact``)."""
        if self._model is None or not self.exact or not self.force_closure:
            return None
        if not all(w == 0 or (p in self._model.inputs and self._model.rational(p)) for p, w in direction.items()):
            return None
        return self._model.relative_derivative_exact(direction)

    def to_dict(self) -> dict:
        def entry(s: InputSensitivity) -> dict:
            # Elasticities have no value (NaN) where the quality is 0.
            d = {"value": s.value, "d_plus": s.d_plus, "d_minus": s.d_minus,
                 "elasticity_plus": finite_or_none(s.elasticity_plus),
                 "elasticity_minus": finite_or_none(s.elasticity_minus)}
            if s.exact:
                d.update({k: fraction_text(getattr(s, k))
                          for k in ("exact_elasticity_plus", "exact_elasticity_minus",
                                    "exact_d_squared_plus", "exact_d_squared_minus")})
            return d

        out = {"quality": self.quality, "force_closure": self.force_closure,
               "binding_facets": len(self.binding_normals),
               "inputs": {p: entry(s) for p, s in self.inputs.items()}}
        if self.quality_squared_exact is not None:
            out["quality_squared_exact"] = fraction_text(self.quality_squared_exact)
        if self.certificate:
            out["certificate"] = self.certificate
        return out


def _distinct(normals: Iterable[np.ndarray], tol: float = 1e-8) -> List[np.ndarray]:
    """Binding facets that are one hyperplane (the iteration triangulates a degenerate facet
    into simplices) counted once."""
    kept: List[np.ndarray] = []
    for n in normals:
        if all(np.linalg.norm(n - k) > tol for k in kept):
            kept.append(n)
    return kept


def _refined(a: np.ndarray, wrenches: Sequence[np.ndarray]) -> np.ndarray:
    """A binding facet's unit normal refitted to its whole face. The iteration's normal
    comes from six points of a triangulated facet, and on the paper's degenerate facets
    (8-12 vertices per contact face) it is 1e-11 off; the face's points (those within
    1e-12 of the set's size of the maximum, per contact) span the hyperplane with far
    better conditioning, and the least singular vector of their differences is the normal
    to about 1e-15. Kept only if it keeps the same face."""
    faces, rows = [], []
    for w in wrenches:
        s = w @ a
        face = np.nonzero(s >= s.max() - 1e-12 * max(float(np.abs(w).max()), 1e-300))[0]
        faces.append(face)
        rows.append(w[face[1:]] - w[face[0]])
    D = np.vstack(rows)
    if D.shape[0] < 5:
        return a
    _, sv, vt = np.linalg.svd(D)
    if sv.size < 5 or sv[4] <= 1e-9 * sv[0] or (sv.size > 5 and sv[5] > 1e-12 * sv[0]):
        return a   # not one hyperplane to rounding: keep the iteration's
    n = vt[-1] * np.sign(vt[-1] @ a)
    return n / np.linalg.norm(n)


# ----------------------------------------------------------------------------- exact binding facets

def _null_vector(rows: List[List[Fraction]]) -> Optional[np.ndarray]:
    """The exact normal of the hyperplane spanned by difference vectors (rows), when they
    have rank 5 in R^6; None otherwise."""
    import flint

    if len(rows) < 5:
        return None
    M = flint.fmpq_mat(len(rows), 6, [flint.fmpq(x.numerator, x.denominator) for r in rows for x in r])
    R, rank = M.rref()
    if rank != 5:
        return None
    pivots = []
    for i in range(rank):
        pivots.append(next(j for j in range(6) if R[i, j] != 0))
    free = next(j for j in range(6) if j not in pivots)
    n = np.array([Fraction(0)] * 6, dtype=object)
    n[free] = Fraction(1)
    for i, p in enumerate(pivots):
        e = R[i, free]
        n[p] = -Fraction(int(e.numer()), int(e.denom()))
    return n


def _support(n: np.ndarray, wrenches: Sequence[np.ndarray]) -> Tuple[Fraction, List[set]]:
    """The exact support value of the Minkowski sum in direction n and each contact's face."""
    total, faces = Fraction(0), []
    for w in wrenches:
        scores = [sum((a * b for a, b in zip(row, n) if a and b), Fraction(0)) for row in w]
        best = max(scores)
        total += best
        faces.append({i for i, s in enumerate(scores) if s == best})
    return total, faces


def _facet_from_faces(faces: Sequence[Sequence[int]], wrenches) -> Optional[np.ndarray]:
    """The normal of the affine hull of a sum of per-contact faces (given by row indices)."""
    rows = []
    for face, w in zip(faces, wrenches):
        face = sorted(face)
        rows += [list(w[i] - w[face[0]]) for i in face[1:]]
    return _null_vector(rows)


def _exact_facets(r_exact, r_float, wrenches, float_wrenches) -> List[Tuple[np.ndarray, Fraction]]:
    """Every binding facet of tgq's exact wrench set as (exact normal, exact offset): the exact
    quality's own binding facet first, then the float iteration's tied facets made exact."""
    found: List[Tuple[np.ndarray, Fraction]] = []

    def oriented(n, hint=None):
        """n or -n, whichever supports the set through the given face; with its offset."""
        for s in ((1, -1) if hint is None or float(np.dot(np.asarray(n, dtype=float), hint)) >= 0 else (-1, 1)):
            m = n * s
            b, faces = _support(m, wrenches)
            yield m, b, faces

    def key(n):
        p = max(range(6), key=lambda i: abs(n[i]))
        return tuple(n / abs(n[p]))

    def add(n, b):
        # Scaled by a power of two to entries near 1: exact still, and the float solves
        # that find each program's basis see coefficients of the data's size.
        e = math.frexp(float(max(abs(x) for x in n)))[1]
        n, b = n * Fraction(2) ** -e, b * Fraction(2) ** -e
        if all(key(n) != key(k) for k, _ in found):
            found.append((n, b))

    support = [list(s) for s in r_exact.binding.support]   # 6 points x contacts
    points = [sum((wrenches[c][i] for c, i in enumerate(p)), np.zeros(6, dtype=object)) for p in support]
    n0 = _null_vector([list(p - points[0]) for p in points[1:]])
    if n0 is None:
        raise _core.NumericalError("sensitivity: the exact binding facet's six points do not span a hyperplane")
    for n, b, _ in oriented(n0):
        if b == points[0] @ n:
            break
    else:
        raise _core.NumericalError("sensitivity: the exact binding facet does not support the exact wrench set")
    add(n, b)
    dist0 = float(b) / math.sqrt(float(n @ n))
    size = max(float(np.abs(w).max()) for w in float_wrenches)
    for t in r_float.ties:
        a = np.asarray(t.normal, dtype=float).ravel()
        for rel in (1e-12, 1e-9, 1e-6):
            faces = []
            for w in float_wrenches:
                s = w @ a
                faces.append(np.nonzero(s >= s.max() - rel * max(np.abs(s).max(), 1e-300))[0])
            n = _facet_from_faces(faces, wrenches)
            if n is None:
                continue
            n, b, exact_faces = next(oriented(n, a))
            if not all(set(f) <= e for f, e in zip(faces, exact_faces)):
                continue  # a candidate is off the exact face: not this facet's points
            # Tied as the float iteration counts ties (within 1e-10 of the set's size; here
            # 1e-9 for the float distances of exact facets). Mirror facets of a symmetric
            # design are often apart by a rounding of its cosines only: exactly, one of them
            # binds, but any step a user can take crosses to the other, so both count, and
            # each gets its exact first-order program.
            if abs(float(b) / math.sqrt(float(n @ n)) - dist0) <= 1e-9 * size:
                add(n, b)
            break
    return found


# ----------------------------------------------------------------------------- the local model

def _binding_quality(grasp, arithmetic: str, max_iterations: int):
    """tgq's quality with its binding facet (and, in float, every tied one)."""
    r = _core.quality(grasp, arithmetic, False, max_iterations, 0, False, False, arithmetic == "float")
    if not r.has_binding:
        raise _core.DegenerateInputError(
            "grasp: the grasp wrench set is flat or empty, so the quality has no binding facet to differentiate")
    return r


class _LocalModel:
    """Everything the first-order programs need at one grasp, in float or in rationals."""

    def __init__(self, grasp, max_iterations: int = 200000, exact: bool = False):
        self.grasp = grasp
        self.T = _Rational if exact else _Float
        r = _binding_quality(grasp, "float", max_iterations)
        self.quality = float(r.value)
        self.force_closure = bool(r.force_closure)
        self.offset = float(r.binding.offset)
        arith = "exact" if exact else "float"
        contact_data = [_core.contact_wrenches(grasp, c, arith) for c in range(len(grasp.contacts))]
        self.wrenches = [np.asarray(cw.wrenches, dtype=float) for cw in contact_data]
        kins = [_core.finger_kinematics(f) for f in grasp.fingers]
        self.jets = [_finger_jets(f) for f in grasp.fingers]
        self.lps = [_contact_lp(grasp, c, kins[grasp.finger_index(grasp.contacts[c].finger)], cw.normal, self.T)
                    for c, cw in enumerate(contact_data)]
        self.inputs = {x.path: x for x in _inputs(grasp)}
        self.quality_squared_exact: Optional[Fraction] = None
        if exact:
            re = _binding_quality(grasp, "exact", max_iterations)
            self.quality_squared_exact = Fraction(re.value_squared)
            self.quality = float(re.value)
            self.force_closure = bool(re.force_closure)
            exact_wrenches = [np.array([[Fraction(x) for x in row] for row in cw.exact_wrenches], dtype=object)
                              .reshape(-1, 6) for cw in contact_data]
            self.facets = _exact_facets(re, r, exact_wrenches, self.wrenches)
            self.offset = float(self.facets[0][1])   # only its sign is used
            self.normals = [np.asarray(n, dtype=float) / math.sqrt(float(n @ n)) for n, _ in self.facets]
            self._supports = [[_support(n, [w])[0] for w in exact_wrenches] for n, _ in self.facets]
        else:
            self.normals = _distinct(_refined(np.asarray(t.normal, dtype=float).ravel(), self.wrenches)
                                     for t in r.ties)
        self._facet_programs: Optional[List[_FacetProgram]] = None
        self._sizes: Dict[str, float] = {}
        self._peers: Optional[Dict[Tuple[str, int], float]] = None

    def _deltas(self, direction: Mapping[str, float]) -> List[_Delta]:
        T = self.T
        coef_f: List[Dict[int, object]] = [dict() for _ in self.grasp.fingers]
        d_arms = [T.array(np.zeros((f.joints if _array(f.coupling).size == 0 else _array(f.coupling).shape[1],
                                    f.tendons))) for f in self.grasp.fingers]
        d_tmin = [T.array(np.zeros(f.tendons)) for f in self.grasp.fingers]
        d_tmax = [T.array(np.zeros(f.tendons)) for f in self.grasp.fingers]
        d_mu = [T.num(0)] * len(self.grasp.contacts)
        d_gamma = [T.num(0)] * len(self.grasp.contacts)
        d_lam = T.num(0)
        for path, w in direction.items():
            x = self.inputs.get(path)
            if x is None:
                raise _core.InvalidInputError(f"direction: expected input paths of this grasp "
                                              f"(e.g. {next(iter(self.inputs))!r}), got {path!r}")
            w = T.num(w)
            if w == 0:
                continue
            if x.kind in ("dh", "posture", "base"):
                row = self.jets[x.owner].index[(x.kind, x.local)]
                coef_f[x.owner][row] = coef_f[x.owner].get(row, T.num(0)) + w
            elif x.kind == "arm":
                f = self.grasp.fingers[x.owner]
                unit = T.array(np.zeros((f.joints, f.tendons)))
                unit[x.local] = w
                C = _array(f.coupling)
                d_arms[x.owner] = d_arms[x.owner] + (T.array(C).T @ unit if C.size else unit)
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
                               d_arms[lp.finger], d_tmin[lp.finger], d_tmax[lp.finger], T)
                for c, lp in enumerate(self.lps)]

    def _programs(self) -> List[_FacetProgram]:
        if self._facet_programs is None:
            self._facet_programs = []
            if self.T.exact:
                for (n, _), supports in zip(self.facets, self._supports):
                    self._facet_programs.append(_FacetProgram(self.lps, n, self.T, supports))
            else:
                for a in self.normals:
                    for lp, w in zip(self.lps, self.wrenches):
                        lp.tol = 1e-15 * max(float(np.abs(w).max()), 1e-300)
                    self._facet_programs.append(_FacetProgram(self.lps, a, self.T))
        return self._facet_programs

    def _offset_derivative(self, deltas: Sequence[_Delta]):
        """In rationals, along the direction whose data derivatives are ``deltas``, the
        binding offset's derivative relative to the offset, V/b (the least over binding
        facets). (Float derivatives take ``derivatives``, all directions at once.)"""
        values = [p.value(deltas) for p in self._programs()]
        if self.offset > 0:
            return min(v / b for v, (_, b) in zip(values, self.facets))
        # At q = 0 the relative derivative is undefined; the float derivative of the
        # offset is V / |n|.
        return min(float(v) / math.sqrt(float(n @ n)) for v, (n, _) in zip(values, self.facets))

    def _size(self, path: str) -> float:
        """The magnitude an input's direction is scaled to: an angle's is at least 1 rad;
        any other input's is its value, but at least 1e-3 of the largest input of its kind
        in its owner (a zero or tiny input), and 1 when all of those are zero. Exact
        programs are scaled by the power of two nearest it, so the scaling is exact too."""
        if path in self._sizes:
            return self._sizes[path]
        x = self.inputs[path]
        v = abs(_input_value(self.grasp, x))
        if x.kind == "posture" or (x.kind == "dh" and x.local[1] in (1, 3)):
            size = max(v, 1.0)
        else:
            size = max(v, 1e-3 * self._largest(x)) or 1.0
        if self.T.exact:
            size = math.ldexp(1.0, math.frexp(size)[1])
        self._sizes[path] = size
        return size

    def _largest(self, x: _Input) -> float:
        """The largest magnitude of the inputs of x's kind in x's owner. Lengths (DH a and d,
        the base's translation) share one scale per finger: a zero or denormal offset d next
        to centimetre links is sized by the links."""
        def kind(y):
            return "length" if y.kind == "base" or (y.kind == "dh" and y.local[1] in (0, 2)) else y.kind

        if self._peers is None:
            self._peers = {}
            for y in self.inputs.values():
                key = (kind(y), y.owner)
                self._peers[key] = max(self._peers.get(key, 0.0), abs(_input_value(self.grasp, y)))
        return self._peers[(kind(x), x.owner)]

    def _scaled(self, direction: Mapping[str, float]):
        """(the data derivatives along the direction scaled, the scale), or None for a
        direction that moves no input. The programs are solved along the direction scaled
        so that its largest move of an input is that input's own size (the programs are
        positively homogeneous in the direction, and this keeps their coefficients near the
        data's), then scaled back."""
        scale = max((abs(float(w)) / self._size(p) for p, w in direction.items() if p in self.inputs), default=0.0)
        if scale == 0.0:
            unknown = [p for p in direction if p not in self.inputs]
            if unknown:
                self._deltas({unknown[0]: 1.0})  # raises the typed error naming it
            return None
        T = self.T
        if T.exact:
            scale = math.ldexp(1.0, math.frexp(scale)[1])
        unit = {p: T.num(w) / T.num(scale) for p, w in direction.items()}
        return self._deltas(unit), T.num(scale)

    def _one_sided(self, direction: Mapping[str, float]):
        """(up, down) from the programs in rationals: exact relative derivatives."""
        got = self._scaled(direction)
        if got is None:
            return None
        deltas, scale = got
        up = self._offset_derivative(deltas) * scale
        down = -self._offset_derivative(_negated(deltas)) * scale
        return up, down

    def derivatives(self, directions: Sequence[Mapping[str, float]]) -> np.ndarray:
        """``derivative`` of each direction, as a k x 2 array (d_plus, d_minus). In float
        the first-order programs of all the directions are solved together, each facet's
        reduced program once for all its costs (FloatLP.solve_costs); in rationals one by
        one."""
        out = np.zeros((len(directions), 2))
        if self.T.exact:
            for k, direction in enumerate(directions):
                out[k] = self.derivative(direction)
            return out
        scaled = [self._scaled(d) for d in directions]
        live = [k for k, got in enumerate(scaled) if got is not None]
        if not live:
            return out
        sets = [scaled[k][0] for k in live] + [_negated(scaled[k][0]) for k in live]
        values = np.min([p.values(sets) for p in self._programs()], axis=0)
        n = len(live)
        for j, k in enumerate(live):
            scale = scaled[k][1]
            out[k] = self._clamped(float(values[j] * scale), float(-values[n + j] * scale))
        return out

    def derivative(self, direction: Mapping[str, float]) -> Tuple[float, float]:
        """(d_plus, d_minus) along one direction. Float: ``derivatives`` of it alone (one
        route for one direction and for many); rationals: from the exact programs."""
        if not self.T.exact:
            up, down = self.derivatives([direction])[0]
            return float(up), float(down)
        got = self._one_sided(direction)
        if got is None:
            return 0.0, 0.0
        up, down = got
        if self.offset > 0:
            up, down = self.quality * float(up), self.quality * float(down)
        return self._clamped(float(up), float(down))

    def _clamped(self, up: float, down: float) -> Tuple[float, float]:
        """The quality's one-sided derivatives from the binding offset's."""
        if self.force_closure:
            return up, down
        # q = max(0, offset): flat at 0 below the boundary, and a one-sided kink on it.
        if self.offset < 0 and not math.isclose(self.offset, 0.0, abs_tol=1e-12):
            return 0.0, 0.0
        return max(0.0, up), min(0.0, down)

    def relative_derivative_exact(self, direction: Mapping[str, float]) -> Optional[Tuple[Fraction, Fraction]]:
        """Exact (dq/q along +direction, along -direction negated), for a grasp in force
        closure; None where q = 0 (its relative derivative is undefined)."""
        if not self.T.exact or not self.force_closure:
            return None
        got = self._one_sided(direction)
        return (Fraction(0), Fraction(0)) if got is None else got

    def rational(self, path: str) -> bool:
        """Whether an input enters the exact computation rationally (InputSensitivity.exact)."""
        x = self.inputs[path]
        if x.kind in ("max", "min", "base", "gamma", "lambda"):
            return True
        return x.kind == "arm" and _array(self.grasp.fingers[x.owner].coupling).size == 0


def sensitivity(grasp, *, paths: Optional[Sequence[str]] = None, exact: bool = False, certified: bool = False,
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

    ``exact=True`` solves the same programs in rationals, at tgq's exact binding facets (the
    exact quality's own and every float tie within 1e-9 of its distance), and gives exact
    elasticities and derivatives of q^2 for the inputs that enter the exact computation
    rationally (:class:`InputSensitivity`); the other inputs get the float programs' values.
    Measured on the N+1 two-finger baseline (4 binding facets): 40 s for its 69 rational inputs
    at load 6.5, about 0.6 s each (float: 2 s for all 111 inputs).

    ``certified=True`` (with float programs) also checks the float quality exactly, as
    ``tgq.quality(grasp, certified=True)`` does: ``certificate`` is then "verified" when the
    float binding facet is the exact one, "corrected" when it is not (the float derivatives
    are then at the wrong facet: ``exact=True`` gives them at the exact ones), and
    ``quality_squared_exact`` is the exact q^2. There is no ``simplify``: the derivatives are
    those of the quality of the grasp's own force sets, whose first-order programs these are;
    a simplified set's vertices do not move differentiably with the inputs.

    Raises ``DegenerateInputError`` for a flat wrench set, and ``NumericalError`` where a
    first-order program fails: e.g. a grasp without force closure whose origin lies on the
    boundary of a wrench set that is degenerate there (q = 0), where a program can be
    infeasible (tests/test_sensitivity.py has one, drawn by Hypothesis).
    """
    model = _LocalModel(grasp, max_iterations, exact=bool(exact))
    chosen = list(model.inputs) if paths is None else list(paths)
    # Inputs that reach the exact sets only through rounded doubles get float derivatives
    # either way, so in exact mode they come from the float programs: the same values, and
    # none of the exact pivots that their float-rounded data derivatives make hard.
    floats = None
    if exact and any(p in model.inputs and not model.rational(p) for p in chosen):
        floats = _LocalModel(grasp, max_iterations)
    result = SensitivityResult(model.quality, model.force_closure, np.array(model.normals), exact=bool(exact),
                               quality_squared_exact=model.quality_squared_exact, _model=model)
    if certified and not exact:
        checked = _core.quality(grasp, "float", True, max_iterations)
        result.certificate = checked.certificate
        result.quality_squared_exact = checked.value_squared
    for path in chosen:
        if path not in model.inputs:
            raise _core.InvalidInputError(f"paths: expected input paths of this grasp (see tgq.input_paths), got {path!r}")
    # The float derivatives, all at once (_LocalModel.derivatives).
    by_float = [p for p in chosen if not exact or not model.rational(p)]
    floating = model if not exact else floats
    float_d = dict(zip(by_float, floating.derivatives([{p: 1.0} for p in by_float]))) if by_float else {}
    for path in chosen:
        x = model.inputs[path]
        value = _input_value(grasp, x)
        if path in float_d:
            up, down = (float(v) for v in float_d[path])
            result.inputs[path] = InputSensitivity(path, value, up, down, _elasticity(value, floating.quality, up),
                                                   _elasticity(value, floating.quality, down))
            continue
        rel = model.relative_derivative_exact({path: 1.0})
        if rel is None:
            up, down = model.derivative({path: 1.0})
            result.inputs[path] = InputSensitivity(path, value, up, down, math.nan, math.nan, True,
                                                   None, None, Fraction(0), Fraction(0))
            continue
        q, q2 = model.quality, model.quality_squared_exact
        up, down = q * float(rel[0]), q * float(rel[1])
        e_up, e_down = Fraction(value) * rel[0], Fraction(value) * rel[1]
        result.inputs[path] = InputSensitivity(path, value, up, down, float(e_up), float(e_down), True,
                                               e_up, e_down, 2 * q2 * rel[0], 2 * q2 * rel[1])
    return result
