"""A second exact tool: pycddlib's GMP double description, used as an oracle for tgq's exact path.

oracle: cddlib (pycddlib ``cdd.gmp``), exact rational arithmetic, sharing no geometry code with tgq.

From the once-rounded inputs the grasp-format spec names (the joint Jacobian as tgq's
``finger_kinematics`` rounds it, the moment arms, coupling and tension limits as binary values, the
friction pyramid's edges as ``tgq.friction_cone`` rounds them), this module rebuilds the 3-D stages
with cdd, and from tgq's exact contact wrenches it computes the exact q^2 of the grasp wrench set:

``fingertip_vertices(finger)``
    The strong-sense fingertip force set {f : J^T f = R t, t_min <= t <= t_max} as a polyhedron in
    (f, t) space (k balance equations, 2l bounds), whose vertices cdd enumerates; projected to f,
    the vertices of their hull are the points where the tight facets of cdd's H-representation
    have full rank (cdd's LP redundancy removal, as in tgq.verify.cdd_hull, took 18 s instead of
    0.9 s on a 198-point projection).
``object_vertices(grasp, contact)``
    The same polyhedron with the friction pyramid's facets on f added (cdd turns the pyramid's
    edge rays into those facets), projected and reduced the same way.
``quality_squared(wrench_sets)``
    The exact q^2 of conv(W_1 + ... + W_m) without forming the sum: cdd's exact H-representation of
    a subset of sum points (chosen in floating point), made exact for the whole sum by the exact
    support function h(u) = sum_c max_{w in W_c} u.w (see :func:`quality_squared`).
"""
from __future__ import annotations

import math
import time
from fractions import Fraction
from math import lcm

import numpy as np

import cdd
import cdd.gmp as gmp
import flint

F0 = Fraction(0)


# ----------------------------------------------------------------------------- cdd plumbing


def _h_to_v(eq_rows, ineq_rows):
    """Vertices (Fraction tuples) of {x : b + a.x = 0 (eq_rows), b + a.x >= 0 (ineq_rows)}.
    Raises ValueError if the polyhedron has rays or lines (it must be a polytope)."""
    rows = list(eq_rows) + list(ineq_rows)
    mat = gmp.matrix_from_array(rows, lin_set=range(len(eq_rows)), rep_type=cdd.RepType.INEQUALITY)
    gens = gmp.copy_generators(gmp.polyhedron_from_matrix(mat))
    if gens.lin_set:
        raise ValueError("the polyhedron contains a line")
    out = []
    for r in gens.array:
        if r[0] == 0:
            raise ValueError("the polyhedron is unbounded")
        out.append(tuple(Fraction(x) / Fraction(r[0]) for x in r[1:]))
    return out


def _rank(rows):
    """Rank of a small matrix of integers (fraction-free elimination)."""
    rows = [list(r) for r in rows if any(r)]
    rank, col, width = 0, 0, len(rows[0]) if rows else 0
    while rows and col < width:
        pivot = next((r for r in rows if r[col]), None)
        if pivot is None:
            col += 1
            continue
        rows.remove(pivot)
        rows = [[pivot[col] * x - r[col] * y for x, y in zip(r, pivot)] for r in rows]
        rows = [r for r in rows if any(r)]
        rank += 1
        col += 1
    return rank


def _vertex_set(points):
    """The vertices of conv(points) (exact), sorted, without duplicates: the points at which
    the tight facets of cdd's H-representation, with the equations of the affine hull, have
    full rank (a zero-dimensional face). Cheaper than cdd's LP-based redundancy removal."""
    points = sorted(set(points))
    if len(points) <= 1:
        return points
    facets, equations = _facets(points)
    facets = [_integer_row(f) for f in facets]
    fixed = [_integer_row(e)[1:] for e in equations]
    dim = len(points[0])
    out = []
    for p in points:
        h = _integer_row([Fraction(1)] + list(p))
        tight = [f[1:] for f in facets if sum(x * y for x, y in zip(f, h)) == 0]
        if _rank(tight + fixed) == dim:
            out.append(p)
    return out


# ----------------------------------------------------------------------------- 3-D stages


def _q(x) -> Fraction:
    return Fraction(float(x))


def finger_inputs(finger):
    """The once-rounded inputs of a finger's force set: J (3 x k) and R (k x l) as Fractions
    (J = J_joint C and R = C^T R_joint exactly when coupled), and the tension bounds."""
    import tgq

    kin = tgq.finger_kinematics(finger)
    Jn = [[_q(x) for x in row] for row in np.asarray(kin.joint_jacobian)]
    Rn = [[_q(x) for x in row] for row in np.asarray(finger.moment_arms)]
    n = len(Jn[0])
    C = finger.coupling
    if C is not None and np.asarray(C).size:
        C = [[_q(x) for x in row] for row in np.asarray(C)]
        k = len(C[0])
        J = [[sum((Jn[i][q] * C[q][j] for q in range(n)), F0) for j in range(k)] for i in range(3)]
        R = [[sum((C[q][i] * Rn[q][j] for q in range(n)), F0) for j in range(len(Rn[0]))] for i in range(k)]
    else:
        J, R = Jn, Rn
    ell = len(R[0])
    hi = [_q(x) for x in finger.max_tensions]
    lo = [_q(x) for x in finger.min_tensions] if finger.min_tensions is not None and len(finger.min_tensions) else [F0] * ell
    return J, R, lo, hi


def _tension_polyhedron(finger):
    """Equation and inequality rows of {(f, t) : J^T f - R t = 0, lo <= t <= hi}."""
    J, R, lo, hi = finger_inputs(finger)
    k, ell = len(R), len(R[0])
    eqs = [[F0] + [J[r][i] for r in range(3)] + [-R[i][j] for j in range(ell)] for i in range(k)]
    ineqs = []
    for j in range(ell):
        e = [F0] * ell
        e[j] = Fraction(1)
        ineqs.append([-lo[j], F0, F0, F0] + e)
        ineqs.append([hi[j], F0, F0, F0] + [-x for x in e])
    return eqs, ineqs


def fingertip_vertices(finger):
    """Exact vertices of the strong-sense fingertip force set (sorted Fraction triples)."""
    eqs, ineqs = _tension_polyhedron(finger)
    return _vertex_set([v[:3] for v in _h_to_v(eqs, ineqs)])


def pyramid_facets(edges):
    """Facet rows (0, a) with a.f >= 0 of the cone spanned by the (rounded) edge directions,
    from cdd's conversion of the cone's generators (the apex and one ray per edge)."""
    array = [[1, 0, 0, 0]] + [[0] + [_q(x) for x in e] for e in edges]
    mat = gmp.matrix_from_array(array, rep_type=cdd.RepType.GENERATOR)
    ineq = gmp.copy_inequalities(gmp.polyhedron_from_matrix(mat))
    assert not ineq.lin_set, "a friction pyramid is pointed and full-dimensional"
    return [tuple(Fraction(x) for x in r) for r in ineq.array if any(x != 0 for x in r[1:])]


def object_vertices(grasp, contact):
    """Exact vertices of a contact's object force set: the fingertip set cut by the pyramid,
    built in (f, t) space so that no intermediate hull is needed."""
    import tgq

    c = grasp.contacts[contact]
    finger = grasp.fingers[grasp.finger_index(c.finger)]
    eqs, ineqs = _tension_polyhedron(finger)
    ell = len(eqs[0]) - 4
    for row in pyramid_facets(tgq.friction_cone(grasp, contact)):
        ineqs.append(list(row) + [F0] * ell)
    return _vertex_set([v[:3] for v in _h_to_v(eqs, ineqs)])


def contact_point(grasp, contact):
    import tgq

    c = grasp.contacts[contact]
    return [_q(x) for x in tgq.finger_kinematics(grasp.fingers[grasp.finger_index(c.finger)]).fingertip]


def unit_normal(contact):
    """The normal as tgq rounds it: v / sqrt(v.v) in double."""
    v = [float(x) for x in contact.normal]
    s = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return [_q(x / s) for x in v]


def wrenches_of(grasp, contact, forces):
    """The spec's contact wrenches [f; lam d x f (+/- lam gamma (f.n) n)] of exact forces."""
    c = grasp.contacts[contact]
    lam = _q(grasp.torque_scale)
    p = contact_point(grasp, contact)
    d = [p[i] - _q(grasp.torque_origin[i]) for i in range(3)]
    gamma = _q(c.torsional_friction or 0.0)
    n = unit_normal(c)
    out = []
    for f in forces:
        m = [lam * (d[1] * f[2] - d[2] * f[1]), lam * (d[2] * f[0] - d[0] * f[2]), lam * (d[0] * f[1] - d[1] * f[0])]
        if not gamma:
            out.append(tuple(f) + tuple(m))
            continue
        s = lam * gamma * sum(f[i] * n[i] for i in range(3))
        out.append(tuple(f) + tuple(m[i] + s * n[i] for i in range(3)))
        out.append(tuple(f) + tuple(m[i] - s * n[i] for i in range(3)))
    return out


# ----------------------------------------------------------------------------- 6-D quality


class _Sum:
    """The Minkowski sum W_1 + ... + W_m, implicitly: its exact support queries, on integer
    forms (each W_c = N_c / D_c), and its points as index tuples."""

    def __init__(self, sets):
        self.sets = [list(s) for s in sets]
        self.den = []
        self.num = []
        for s in self.sets:
            d = 1
            for w in s:
                for x in w:
                    d = lcm(d, x.denominator)
            self.den.append(d)
            self.num.append([[int(x * d) for x in w] for w in s])
        self.D = 1
        for d in self.den:
            self.D = lcm(self.D, d)
        self.fl = [np.array([[float(x) for x in w] for w in s]) for s in self.sets]

    def size(self):
        return math.prod(len(s) for s in self.sets)

    def point(self, idx):
        """A sum point as an exact tuple of Fractions."""
        return tuple(sum((self.sets[c][i][k] for c, i in enumerate(idx)), F0) for k in range(6))

    def minimum(self, a):
        """(min over the sum of a.x for an integer vector a, as a Fraction; an argmin index tuple)."""
        total, idx = F0, []
        for c in range(len(self.sets)):
            best, bi = None, 0
            for i, w in enumerate(self.num[c]):
                v = a[0] * w[0] + a[1] * w[1] + a[2] * w[2] + a[3] * w[3] + a[4] * w[4] + a[5] * w[5]
                if best is None or v < best:
                    best, bi = v, i
            total += Fraction(best, self.den[c])
            idx.append(bi)
        return total, tuple(idx)

    def float_point(self, idx):
        return sum(self.fl[c][i] for c, i in enumerate(idx))

    def float_support(self, u):
        return tuple(int(np.argmax(s @ u)) for s in self.fl)


def _integer_row(row):
    """A row of Fractions scaled by a positive factor to coprime integers."""
    d = 1
    for x in row:
        d = lcm(d, x.denominator)
    ints = [int(x * d) for x in row]
    g = 0
    for x in ints:
        g = math.gcd(g, x)
    return [x // g for x in ints] if g else ints


def _float_seed(S, max_rounds=200):
    """Index tuples of sum points chosen in floating point, expanding-polytope fashion: the
    support points in the 12 coordinate directions, then repeatedly the support point in the
    normal of the Qhull facet of the chosen points nearest the origin, until that facet
    (nearly) supports the sum. Only a heuristic: the exact loop proves or extends it."""
    from scipy.spatial import ConvexHull, QhullError

    chosen = {S.float_support(u) for u in np.vstack([np.eye(6), -np.eye(6)])}
    for _ in range(max_rounds):
        idx = sorted(chosen)
        pts = np.array([S.float_point(t) for t in idx])
        centred = pts - pts.mean(axis=0)
        _, sv, vt = np.linalg.svd(centred)
        scale = max(1.0, float(np.abs(pts).max()))
        rank = int(np.sum(sv > 1e-9 * scale))
        if rank < 6:
            # Flat so far: the support points on both sides of each normal of the affine hull;
            # none new means the sum is flat (in float; the exact loop decides).
            new = set()
            for u in vt[rank:]:
                for v in (u, -u):
                    t = S.float_support(v)
                    if S.float_point(t) @ v - pts[0] @ v > 1e-9 * scale:
                        new.add(t)
            new -= chosen
            if not new:
                break
            chosen |= new
            continue
        try:
            h = ConvexHull(pts, qhull_options="Qt")
        except (QhullError, ValueError):
            break
        j = int(np.argmin(-h.equations[:, -1]))
        u = h.equations[j, :6]
        t = S.float_support(u)
        gain = S.float_point(t) @ u + h.equations[j, -1]
        if t in chosen or gain <= 1e-12 * max(1.0, float(np.abs(pts).max())):
            break
        chosen.add(t)
    return chosen


def quality_squared(wrench_sets, *, time_limit=None, max_add=6, seed=None):
    """Exact q^2 of conv(W_1 + ... + W_m) for exact wrench sets (lists of Fraction 6-tuples).

    A subset V of the sum's points is chosen in floating point; cdd gives conv(V)'s exact facets,
    rows (b, a) with b + a.x >= 0. Let (b, a) be the facet nearest the origin (distance^2
    b^2 / |a|^2, or the origin lies outside or on it: b <= 0). If the whole sum satisfies it,
    checked with the exact support function, then (i) the sum lies in that halfspace, so no ball
    wider than its distance fits in the set: q <= d; and (ii) conv(V) lies inside the set, so
    q >= q(conv(V)) = d. Hence q^2 = b^2/|a|^2 (or 0 when b <= 0). If it is violated, the sum's
    exact minimiser of a.x is added to V (for the nearest few violated facets at once) and cdd
    runs again. When conv(V) is flat, an equation b + a.x = 0 of its affine hull that the whole
    sum satisfies on both sides makes the sum flat (q = 0); otherwise its violators are added.

    Returns a dict: ``q2`` (Fraction), ``kind`` ("positive", "zero", "flat" or "empty"), ``subset``
    (points handed to cdd last), ``rounds``, ``sum_points`` and ``cdd_seconds``.
    """
    if any(len(s) == 0 for s in wrench_sets):
        # A contact that can exert no force: the sum is empty, no ball fits.
        return dict(q2=F0, kind="empty", rounds=0, subset=0, sum_points=0, cdd_seconds=0.0)
    S = _Sum(wrench_sets)
    if seed is None:
        seed = _float_seed(S)
    return _exact_quality_squared(S, seed, time_limit=time_limit, max_add=max_add)


def _exact_quality_squared(S, seed, *, time_limit=None, max_add=6):
    """The exact loop of :func:`quality_squared` on any set S with exact ``minimum(a)`` (least
    a.x and an argmin's index) and ``point(index)``, from the indices ``seed``."""
    chosen = set(seed)
    start = time.perf_counter()
    cdd_seconds = 0.0
    rounds = 0
    while True:
        rounds += 1
        if time_limit is not None and time.perf_counter() - start > time_limit:
            raise TimeoutError(f"cdd quality over {time_limit} s after {rounds - 1} rounds")
        pts = sorted({S.point(t) for t in chosen})
        t0 = time.perf_counter()
        facets, equations = _facets(pts)
        cdd_seconds += time.perf_counter() - t0
        info = dict(rounds=rounds, subset=len(pts), sum_points=S.size(),
                    cdd_seconds=cdd_seconds)
        if equations:
            # conv(V) is flat. Is the whole sum in the same hyperplanes?
            added = set()
            for row in equations:
                a = _integer_row(row)[1:]
                lo, i_lo = S.minimum(a)
                hi, i_hi = S.minimum([-x for x in a])
                if lo != -hi:
                    added |= {i_lo, i_hi} - chosen
            if not added:
                return dict(info, q2=F0, kind="flat")
            chosen |= added
            continue
        # Facets with the origin outside or on them first, then by distance. Distances are
        # sorted in float (integer division, correctly rounded), and those within 1e-6 of the
        # smallest are made exact, so the first facet is exactly the nearest one.
        rows = [_integer_row(f) for f in facets]
        approx = [r[0] * r[0] / sum(x * x for x in r[1:]) if r[0] > 0 else None for r in rows]
        positive = [x for x in approx if x is not None]
        cut = min(positive) * (1 + 1e-6) if positive else None
        scored = []
        for r, x in zip(rows, approx):
            if x is not None and x <= cut:
                x = Fraction(r[0] * r[0], sum(y * y for y in r[1:]))
            scored.append((x, r))
        scored.sort(key=lambda s: (s[0] is not None, s[0] if s[0] is not None else 0))
        added = set()
        for d2, ints in scored:
            m, idx = S.minimum(ints[1:])
            if ints[0] + m >= 0:
                if not added:
                    # The nearest facet supports the whole sum: its distance is q.
                    return dict(info, q2=F0 if d2 is None else d2, kind="zero" if d2 is None else "positive")
                break  # a supporting facet: the ones beyond it cannot lower the bound this round
            if idx not in chosen:
                added.add(idx)
            if len(added) >= max_add:
                break
        if not added:
            raise RuntimeError("no facet supports the sum and no violator is new: impossible")
        chosen |= added


def _facets(points):
    """(facets, equations) of conv(points) with cdd: rows (b, a), b + a.x >= 0 or = 0. Each
    point goes to cdd as an integer row (t, t x), t > 0: cdd's conversion is conic, so the
    positive factor does not change the cone, and the integers are far shorter than the
    common denominator of all the points."""
    array = [_integer_row([Fraction(1)] + list(p)) for p in points]
    mat = gmp.matrix_from_array(array, rep_type=cdd.RepType.GENERATOR)
    ineq = gmp.copy_inequalities(gmp.polyhedron_from_matrix(mat))
    lin = set(ineq.lin_set)
    rows = [tuple(Fraction(x) for x in r) for r in ineq.array]
    facets = [r for i, r in enumerate(rows) if i not in lin and any(x != 0 for x in r[1:])]
    equations = [r for i, r in enumerate(rows) if i in lin]
    return facets, equations


def ratio(x: Fraction) -> str:
    x = Fraction(x)
    return f"{x.numerator}/{x.denominator}"


# ----------------------------------------------------------------------------- exact volume


def _det(rows):
    """Exact determinant of a square matrix of Fractions (rows), in FLINT's rationals (a
    library of its own, sharing no code with tgq): the volume sums thousands of these, and
    Python Fractions made them 10 s of a 117-point volume."""
    d = flint.fmpq_mat([[flint.fmpq(x.numerator, x.denominator) for x in r] for r in rows]).det()
    return Fraction(int(d.p), int(d.q))


def volume(points, facets=None):
    """Exact 6-volume (a Fraction) of conv(points), points exact 6-tuples, full-dimensional;
    `facets` is _facets(sorted points) when the caller has it already (cdd's conversion is
    the other half of the cost).

    cdd gives the exact facets; the face lattice follows from the vertex-facet incidences alone
    (the facets of a face V are the inclusion-maximal sets V n G over facets G not containing V),
    and a pulling triangulation (each face coned from its smallest vertex over its facets that
    miss it) gives simplices whose determinants sum, exactly, to 720 times the volume. No
    geometry is shared with tgq's enumeration or its certificate."""
    pts = sorted(set(tuple(Fraction(x) for x in p) for p in points))
    facets, equations = _facets(pts) if facets is None else (facets, [])
    if equations:
        return F0
    inc = []
    for f in facets:
        on = frozenset(i for i, p in enumerate(pts) if f[0] + sum(a * x for a, x in zip(f[1:], p)) == 0)
        inc.append(on)
    verts = sorted(set().union(*inc))

    def subfaces(face):
        cands = {face & g for g in inc if not face <= g}
        cands.discard(frozenset())
        return [c for c in cands if not any(c < d for d in cands)]

    memo = {}

    def simplices(face, dim):
        """Pulling triangulation of a face of dimension dim, as tuples of point indices."""
        key = face
        if key in memo:
            return memo[key]
        if dim == 0:
            out = [(min(face),)]
        else:
            apex = min(face)
            out = [s + (apex,) for sub in subfaces(face) if apex not in sub for s in simplices(sub, dim - 1)]
        memo[key] = out
        return out

    total = F0
    whole = frozenset(verts)
    apex = min(whole)
    o = pts[apex]
    for sub in inc:
        if apex in sub:
            continue
        for s in simplices(sub, 5):
            total += abs(_det([[pts[i][k] - o[k] for k in range(6)] for i in s[:6]]))
    return total / math.factorial(6)


# ----------------------------------------------------------------------------- whole hands (/2)
# The exact q^2 of a tgq-grasp/2 grasp wrench set, read from the grasp dict without tgq.
#
# Rounded once to double (the contract's "Exact means"): each frame of the hand, each contact's
# point in the object frame and its joint Jacobian columns z_{i-1} x (p - o_{i-1}), each unit
# normal and each cone edge, all as tests/oracle.py computes them in scalar double operations
# (``hand_frames``, ``contact_kinematics``, ``scalar_unit``, ``scalar_cone_edges``: the
# recipe of tgq's /1 kinematics and friction cone, bit for bit, which tests/test_oracle.py
# checks). Every other number (DH-free data: moment arms, coupling, tensions, torque origin
# and scale, torsional friction) is the file's double. From there on everything is exact:
# the coupled Jacobian J C and torques C^T R, the polyhedron, its vertices, the wrenches.


def hand_polyhedron(grasp):
    """(eq_rows, ineq_rows, wrench_map) of P = {x = (alpha, s, t)}: rows (b, a) of
    b + a.x = 0 (one balance per independent joint column: C^T (sum_c J_c^T E_c alpha_c - R t))
    and b + a.x >= 0 (alpha >= 0, gamma n.f -+ s >= 0, lo <= t <= hi); wrench_map is the 6 x N
    matrix of Fractions taking x to [sum f_c; lam sum (d_c x f_c + s_c n_c)]."""
    import oracle

    fingers = grasp["fingers"]
    frames = oracle.hand_frames(grasp)
    offsets, sizes = oracle.joint_layout(grasp)
    _, lo, hi, arms = oracle.hand_tendons(grasp)
    K, L = (offsets[-1] + sizes[-1]) if fingers else 0, len(lo)
    g = grasp["grasp"]
    lam = _q(g["torque_scale"]) if "torque_scale" in g else _q(1.0 / float(g["characteristic_length"]))
    origin = [_q(x) for x in g.get("torque_origin", [0.0, 0.0, 0.0])]
    contacts = grasp["contacts"]
    soft = [i for i, c in enumerate(contacts) if float(c.get("torsional_friction", 0.0) or 0.0) > 0]
    edges = [[[_q(x) for x in e] for e in oracle.scalar_cone_edges(c)] for c in contacts]
    n_alpha = sum(len(e) for e in edges)
    N = n_alpha + len(soft) + L
    coupling = [None if f.get("coupling") is None or not len(f["coupling"]) else [[_q(x) for x in r] for r in f["coupling"]]
                for f in fingers]
    A = [[F0] * N for _ in range(K)]
    Gm = [[F0] * N for _ in range(6)]
    ineq = []
    col = 0
    alpha_cols = []
    for ci, c in enumerate(contacts):
        point, jac = oracle.contact_kinematics(grasp, ci, frames)
        d = [_q(point[i]) - origin[i] for i in range(3)]
        E = edges[ci]
        for j, e in enumerate(E):
            x = col + j
            m = [d[1] * e[2] - d[2] * e[1], d[2] * e[0] - d[0] * e[2], d[0] * e[1] - d[1] * e[0]]
            for i in range(3):
                Gm[i][x] = e[i]
                Gm[3 + i][x] = lam * m[i]
            for h, Jh in jac.items():
                Jq = [[_q(v) for v in row] for row in Jh]
                nh = len(Jq[0]) if Jq and Jq[0] else 0
                torque = [sum((Jq[r][q] * e[r] for r in range(3)), F0) for q in range(nh)]  # J^T e
                if coupling[h] is not None:
                    C = coupling[h]
                    torque = [sum((C[q][k] * torque[q] for q in range(nh)), F0) for k in range(len(C[0]))]
                for k, v in enumerate(torque):
                    A[offsets[h] + k][x] += v
            row = [F0] * (N + 1)
            row[1 + x] = Fraction(1)
            ineq.append(row)
        alpha_cols.append((col, col + len(E)))
        col += len(E)
    for ci in soft:
        c = contacts[ci]
        n = [_q(v) for v in oracle.scalar_unit(c["normal"])]
        gamma = _q(c["torsional_friction"])
        for i in range(3):
            Gm[3 + i][col] = lam * n[i]
        a0, a1 = alpha_cols[ci]
        for sign in (1, -1):
            row = [F0] * (N + 1)
            for j, e in enumerate(edges[ci]):
                row[1 + a0 + j] = gamma * sum((e[i] * n[i] for i in range(3)), F0)
            row[1 + col] = Fraction(-sign)
            ineq.append(row)
        col += 1
    t0 = col
    for fi, f in enumerate(fingers):
        n = len(f.get("dh", []))
        R = [[_q(v) for v in arms[fi][i]] for i in range(n)]
        if coupling[fi] is not None:
            C = coupling[fi]
            R = [[sum((C[q][k] * R[q][j] for q in range(n)), F0) for j in range(L)] for k in range(len(C[0]))]
        for k, row in enumerate(R):
            for j, v in enumerate(row):
                A[offsets[fi] + k][t0 + j] -= v
    for j in range(L):
        up = [F0] * (N + 1)
        up[0], up[1 + t0 + j] = _q(hi[j]), Fraction(-1)
        down = [F0] * (N + 1)
        down[0], down[1 + t0 + j] = -_q(lo[j]), Fraction(1)
        ineq += [up, down]
    eqs = [[F0] + row for row in A if any(row)]
    return eqs, ineq, Gm


class _Image:
    """W = G(P) for a polytope P = {x : b + a.x = 0 (eqs), b + a.x >= 0 (ineqs)}, implicitly:
    exact support queries are cdd's GMP linear programs over P, and a point's index is the
    LP's exact optimal x (so the point is G x)."""

    def __init__(self, eqs, ineqs, Gm):
        self.rows = [list(r) for r in eqs] + [list(r) for r in ineqs]
        self.lin = range(len(eqs))
        self.G = Gm
        self.N = len(Gm[0])
        self.lps = 0

    def size(self):
        return self.lps  # the support programs solved (the set has no explicit points)

    def point(self, x):
        return tuple(sum((g[j] * x[j] for j in range(self.N) if g[j] and x[j]), F0) for g in self.G)

    def _solve(self, c):
        mat = gmp.matrix_from_array(self.rows, lin_set=self.lin, rep_type=cdd.RepType.INEQUALITY,
                                    obj_type=cdd.LPObjType.MIN, obj_func=[F0] + list(c))
        lp = gmp.linprog_from_matrix(mat)
        gmp.linprog_solve(lp)
        self.lps += 1
        return lp

    def feasible(self):
        return self._solve([F0] * self.N).status == cdd.LPStatusType.OPTIMAL

    def minimum(self, a):
        """(min over W of a.w, exactly; the x of P attaining it)."""
        a = [Fraction(v) for v in a]
        c = [sum((a[i] * self.G[i][j] for i in range(6) if a[i] and self.G[i][j]), F0) for j in range(self.N)]
        lp = self._solve(c)
        if lp.status != cdd.LPStatusType.OPTIMAL:
            raise ValueError(f"cdd: the support program has status {lp.status!r} (P must be a nonempty polytope)")
        return Fraction(lp.obj_value), tuple(Fraction(v) for v in lp.primal_solution)


def _image_seed(S, max_rounds=60):
    """Indices of W's points chosen expanding-polytope fashion: the exact support points in
    the 12 coordinate directions, then repeatedly in the (exactly converted) normal of the
    float Qhull facet of the chosen points nearest the origin. Only a heuristic: the exact
    loop proves or extends it."""
    from scipy.spatial import ConvexHull, QhullError

    chosen = {S.minimum(-u)[1] for u in np.vstack([np.eye(6), -np.eye(6)])}
    for _ in range(max_rounds):
        idx = sorted(chosen)
        pts = np.array([[float(v) for v in S.point(t)] for t in idx])
        scale = max(1.0, float(np.abs(pts).max()))
        if np.linalg.matrix_rank(pts[1:] - pts[0], tol=1e-9 * scale) < 6:
            break  # flat so far: the exact loop decides
        try:
            h = ConvexHull(pts, qhull_options="Qt")
        except (QhullError, ValueError):
            break
        j = int(np.argmin(-h.equations[:, -1]))
        u = h.equations[j, :6]
        _, t = S.minimum([Fraction(-x) for x in u])
        gain = float(sum((w * Fraction(x) for w, x in zip(S.point(t), u)), F0)) + h.equations[j, -1]
        if t in chosen or gain <= 1e-12 * scale:
            break
        chosen.add(t)
    return chosen


def hand_quality_squared(grasp, **kw):
    """Exact q^2 of a bounded /2 grasp's wrench set (oracle: cddlib, GMP): W = G(P) is queried
    by cdd's exact linear programs over P, a subset of its points is hulled by cdd, and the
    least squared facet distance is proved for all of W by the exact support test of
    :func:`quality_squared`, or q = 0 by one exact support program in a direction where W
    does not pass the origin. Returns its dict, with ``kind`` "empty" when P has no point
    (``sum_points`` is the number of support programs solved)."""
    eqs, ineqs, Gm = hand_polyhedron(grasp)
    S = _Image(eqs, ineqs, Gm)
    if not S.feasible():
        return dict(q2=F0, kind="empty", rounds=0, subset=0, sum_points=0, cdd_seconds=0.0)
    # q = 0 is proved by one direction u with max over W of u.w <= 0, exactly: the origin is
    # then not inside W. The float oracle's least-support direction is only a hint.
    import oracle

    hint = oracle.hand_quality(grasp)
    if hint["upper"] <= 0.0 and hint["direction"] is not None:
        u = [Fraction(float(x)) for x in hint["direction"]]
        if -S.minimum([-x for x in u])[0] <= 0:
            return dict(q2=F0, kind="zero", rounds=0, subset=0, sum_points=S.size(), cdd_seconds=0.0)
    return _exact_quality_squared(S, _image_seed(S), **kw)
