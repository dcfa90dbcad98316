"""Independent reference implementation of tgq's pipeline: the differential-test oracle.

oracle: scipy Qhull over the explicit Minkowski sum.

It takes a ``tgq-grasp/1`` dict (see ``shared/spec/grasp-format.md``) and recomputes everything
from the mathematics with numpy and scipy only, sharing no code with tgq:

1. DH forward kinematics; the 3 x n translational Jacobian of the fingertip in the object frame,
   reduced by the coupling matrix C when present (J C; torques C^T R T).
2. The strong-sense fingertip force set {f : J^T f = R T, T in [Tmin, Tmax]}. A force f exists
   for T exactly when R T lies in range(J^T) = null(N^T), N a null-space basis of J, so the set
   of usable tensions is the polytope P = {T in box : N^T R T = 0}. Its vertices are basic
   solutions (all but rank(N^T R) tensions at a bound), which are enumerated exhaustively and
   mapped by f = (J J^T)^-1 J R T; Qhull then keeps the vertices of their hull.
3. The inscribed friction pyramid of the spec, the object force set = fingertip set cut by it
   (Qhull halfspace intersection, or brute-force plane triples when the cut is flat or tiny).
4. Contact wrenches [f; lam d x f] (and +/- lam gamma (f.n) n for soft contacts), the explicit
   Minkowski sum over contacts (partial sums pruned to hull vertices), and the largest-ball
   radius from the facets of the final hull.

Everything degenerate (a lower-dimensional set, an empty cut) is handled by working in the
affine hull of the points, so the oracle never depends on Qhull's joggle.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

# Relative tolerance for "this set is flat in a direction" and for feasibility of candidate
# vertices; the baselines have forces of order 10-100 N, so 1e-9 relative is far below any
# geometric feature and far above double rounding after a few solves.
_REL_TOL = 1e-9


# ----------------------------------------------------------------------------- kinematics


def _dh_transform(a, alpha, d, theta):
    """T = Rz(theta) Tz(d) Tx(a) Rx(alpha), standard distal DH."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def forward_kinematics(finger):
    """Frames {0}..{n} of a finger dict in the object frame: a list of n+1 4x4 arrays."""
    frames = [np.asarray(finger["base"], dtype=float)]
    for (a, alpha, d, offset), q in zip(finger["dh"], finger["posture"]):
        frames.append(frames[-1] @ _dh_transform(a, alpha, d, q + offset))
    return frames


def fingertip_position(finger):
    """Origin of the last DH frame, in the object frame."""
    return forward_kinematics(finger)[-1][:3, 3]


def jacobian(finger):
    """3 x k translational Jacobian of the fingertip in the object frame (k = n, or the
    number of coupling columns): column i is z_{i-1} x (p_tip - o_{i-1})."""
    frames = forward_kinematics(finger)
    tip = frames[-1][:3, 3]
    cols = [np.cross(T[:3, 2], tip - T[:3, 3]) for T in frames[:-1]]
    J = np.column_stack(cols)
    if finger.get("coupling") is not None:
        J = J @ np.asarray(finger["coupling"], dtype=float)
    return J


def effective_moment_arms(finger):
    """The matrix that maps tensions to the torques J^T f must balance: R, or C^T R."""
    R = np.asarray(finger["moment_arms"], dtype=float)
    if finger.get("coupling") is not None:
        R = np.asarray(finger["coupling"], dtype=float).T @ R
    return R


# ----------------------------------------------------------------------------- polytopes


def _affine_frame(points, tol=_REL_TOL):
    """Centroid, orthonormal basis (rows) of the affine hull of points, and its dimension."""
    points = np.atleast_2d(points)
    centre = points.mean(axis=0)
    shifted = points - centre
    scale = max(np.abs(points).max(), 1e-300)
    _, s, vt = np.linalg.svd(shifted, full_matrices=False)
    rank = int(np.sum(s > tol * scale * max(1.0, np.sqrt(len(points)))))
    return centre, vt[:rank], rank


def hull_vertices(points, qhull_options=None):
    """Vertices of conv(points), whatever the dimension of their affine hull.

    Qhull needs a full-dimensional input, so points are first expressed in coordinates of
    their affine hull; a 1-D set is handled by min/max and a single point by itself.
    """
    points = np.atleast_2d(np.asarray(points, dtype=float))
    if len(points) == 0:
        return points
    centre, basis, rank = _affine_frame(points)
    if rank == 0:
        return points[:1].copy()
    local = (points - centre) @ basis.T
    if rank == 1:
        return points[[int(np.argmin(local[:, 0])), int(np.argmax(local[:, 0]))]]
    if len(points) <= rank:
        return points
    hull = ConvexHull(local, qhull_options=qhull_options)
    return points[np.sort(hull.vertices)]


def _dedupe(points, tol):
    """Rows of points with near-duplicates (max-norm < tol) removed."""
    kept = []
    for p in points:
        if not any(np.max(np.abs(p - k)) < tol for k in kept):
            kept.append(p)
    return np.array(kept).reshape(-1, points.shape[1] if points.ndim == 2 else 0)


# ----------------------------------------------------------------------------- fingertip set


def feasible_tension_vertices(A, t_min, t_max):
    """Vertices of {T : A T = 0, t_min <= T <= t_max} by exhaustive basic solutions.

    A vertex has all but rank(A) coordinates at a bound, and the remaining ("basic") ones
    solve a nonsingular square system. Enumerating every basis and every bound pattern
    of the other coordinates, and keeping the feasible solutions, finds all vertices.
    """
    t_min = np.asarray(t_min, dtype=float)
    t_max = np.asarray(t_max, dtype=float)
    ell = len(t_max)
    A = np.atleast_2d(np.asarray(A, dtype=float)).reshape(-1, ell)
    # Reduce A to an orthonormal full-row-rank matrix with the same null space, so the
    # number of basic variables is the true rank.
    if A.size:
        _, s, vt = np.linalg.svd(A, full_matrices=False)
        r = int(np.sum(s > _REL_TOL * max(s.max(), 1e-300)))
        A = vt[:r]
    else:
        r = 0
    span = max(np.max(t_max - t_min), 1e-300)
    tol = 1e-9 * span
    found = []
    for basic in itertools.combinations(range(ell), r):
        basic = list(basic)
        nonbasic = [j for j in range(ell) if j not in basic]
        A_B = A[:, basic]
        if r and np.linalg.matrix_rank(A_B, tol=1e-12) < r:
            continue
        A_N = A[:, nonbasic]
        for pattern in itertools.product((0, 1), repeat=len(nonbasic)):
            pattern = np.array(pattern, dtype=bool)
            T = np.empty(ell)
            T[nonbasic] = np.where(pattern, t_max[nonbasic], t_min[nonbasic])
            if r:
                T[basic] = np.linalg.solve(A_B, -A_N @ T[nonbasic])
            if np.all(T >= t_min - tol) and np.all(T <= t_max + tol):
                found.append(np.clip(T, t_min, t_max))
    if not found:
        return np.zeros((0, ell))
    return np.array(found)


def fingertip_force_vertices(finger):
    """Vertices (m x 3, object frame) of the strong-sense fingertip force set of a finger."""
    J = jacobian(finger)
    R = effective_moment_arms(finger)
    ell = R.shape[1]
    t_max = np.asarray(finger["max_tensions"], dtype=float)
    t_min = np.asarray(finger.get("min_tensions", np.zeros(ell)), dtype=float)
    # N spans null(J); R T must be orthogonal to it to be of the form J^T f.
    _, s, vt = np.linalg.svd(J)
    rank = int(np.sum(s > 1e-12 * s.max()))
    N = vt[rank:].T
    tensions = feasible_tension_vertices(N.T @ R, t_min, t_max)
    if len(tensions) == 0:
        return np.zeros((0, 3))
    torques = tensions @ R.T
    # Least-squares solve of J^T f = tau; exact on range(J^T), i.e. (J J^T)^-1 J tau.
    forces = np.linalg.lstsq(J.T, torques.T, rcond=None)[0].T
    return hull_vertices(forces)


# ----------------------------------------------------------------------------- contacts


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def cone_edges(normal, mu, k, reference=None):
    """The k edges n + mu (cos t_j t + sin t_j n x t), t_j = 2 pi j / k, of the spec's pyramid."""
    n = unit(normal)
    if reference is None:
        reference = np.array([1.0, 0.0, 0.0])
        if np.linalg.norm(np.cross(reference, n)) < 1e-12:
            reference = np.array([0.0, 1.0, 0.0])
    ref = np.asarray(reference, dtype=float)
    t = unit(ref - (ref @ n) * n)
    b = np.cross(n, t)
    angles = 2.0 * np.pi * np.arange(k) / k
    return n + mu * (np.cos(angles)[:, None] * t + np.sin(angles)[:, None] * b)


def cone_halfspaces(edges, normal):
    """Rows [a, 0] with a.x <= 0 exactly on the pyramid spanned by the (cyclic) edges."""
    n = unit(normal)
    rows = []
    for e0, e1 in zip(edges, np.roll(edges, -1, axis=0)):
        a = np.cross(e0, e1)
        if a @ n > 0:  # outward normal must point away from the axis
            a = -a
        rows.append(np.append(a / np.linalg.norm(a), 0.0))
    return np.array(rows)


def _local_halfspaces(points, centre, basis):
    """Rows [a, b] (a.y + b <= 0 inside) of conv(points) in the coordinates y of its affine
    hull x = centre + basis^T y."""
    local = (points - centre) @ basis.T
    if basis.shape[0] == 1:
        lo, hi = local[:, 0].min(), local[:, 0].max()
        return np.array([[-1.0, lo], [1.0, -hi]])
    return ConvexHull(local).equations


def _brute_force_intersection(halfspaces, scale):
    """Vertices of {y : A y + b <= 0} by solving every nonsingular square subsystem."""
    A, b = halfspaces[:, :-1], halfspaces[:, -1]
    dim = A.shape[1]
    tol = 1e-9 * scale
    points = []
    for rows in itertools.combinations(range(len(halfspaces)), dim):
        M = A[list(rows)]
        if abs(np.linalg.det(M)) < 1e-12:
            continue
        y = np.linalg.solve(M, -b[list(rows)])
        if np.all(A @ y + b <= tol):
            points.append(y)
    if not points:
        return np.zeros((0, dim))
    return _dedupe(np.array(points), tol)


def object_force_vertices(fingertip_vertices, normal, mu, k, reference=None):
    """Vertices of (fingertip force set) ∩ (friction pyramid)."""
    if len(fingertip_vertices) == 0:
        return np.zeros((0, 3))
    cone = cone_halfspaces(cone_edges(normal, mu, k, reference), normal)
    scale = max(np.abs(fingertip_vertices).max(), 1e-300)
    centre, basis, rank = _affine_frame(fingertip_vertices)
    if rank == 0:
        p = fingertip_vertices[0]
        inside = np.all(cone[:, :3] @ p <= 1e-9 * scale)
        return fingertip_vertices[:1].copy() if inside else np.zeros((0, 3))
    if rank < 3:
        # A flat fingertip set (a coupled finger with fewer than three columns): cut it inside
        # its own plane or line, where the pyramid's faces become lines or points.
        cone_local = np.column_stack([cone[:, :3] @ basis.T, cone[:, :3] @ centre])
        halfspaces = np.vstack(
            [_local_halfspaces(fingertip_vertices, centre, basis), cone_local]
        )
        local = _brute_force_intersection(halfspaces, scale)
        if len(local) == 0:
            return np.zeros((0, 3))
        return hull_vertices(centre + local @ basis)
    halfspaces = np.vstack([ConvexHull(fingertip_vertices).equations, cone])
    # Chebyshev centre: the deepest interior point, needed by Qhull's halfspace intersection.
    norms = np.linalg.norm(halfspaces[:, :3], axis=1)
    res = linprog(
        c=[0, 0, 0, -1],
        A_ub=np.column_stack([halfspaces[:, :3], norms]),
        b_ub=-halfspaces[:, 3],
        bounds=[(None, None)] * 3 + [(0, None)],
        method="highs",
    )
    if res.status != 0:
        return np.zeros((0, 3))
    if res.x[3] > 1e-6 * scale:
        return hull_vertices(HalfspaceIntersection(halfspaces, res.x[:3]).intersections)
    # The cut is flat (or just the apex): Qhull cannot start, the plane triples can.
    points = _brute_force_intersection(halfspaces, scale)
    return hull_vertices(points) if len(points) else np.zeros((0, 3))


def contact_wrenches(forces, point, normal, torque_origin, lam, gamma=0.0):
    """6-D wrenches of the vertices of an object force set; two per vertex for a soft contact."""
    forces = np.atleast_2d(forces)
    d = np.asarray(point, dtype=float) - np.asarray(torque_origin, dtype=float)
    torques = lam * np.cross(d, forces)
    if not gamma:
        return np.hstack([forces, torques])
    n = unit(normal)
    twist = lam * gamma * (forces @ n)[:, None] * n
    return np.vstack([np.hstack([forces, torques + twist]), np.hstack([forces, torques - twist])])


def minkowski_sum(point_sets, prune=True, qhull_options="Qx Q12"):
    """All sums of one point from each set; partial sums pruned to their hull vertices."""
    total = np.zeros((1, point_sets[0].shape[1]))
    for i, pts in enumerate(point_sets):
        total = (total[:, None, :] + pts[None, :, :]).reshape(-1, pts.shape[1])
        if prune and i < len(point_sets) - 1:
            total = hull_vertices(total, qhull_options)
    return total


def largest_ball_radius(points, qhull_options="Qx Q12"):
    """Radius of the largest origin-centred ball in conv(points); 0 if the origin is not inside
    or the hull is not full-dimensional. Also returns the hull (or None)."""
    _, _, rank = _affine_frame(points)
    if rank < points.shape[1]:
        return 0.0, None
    hull = ConvexHull(points, qhull_options=qhull_options)
    # scipy: normal . x + offset <= 0 inside, unit normals, so -offset is the facet's distance
    # from the origin (negative when the origin is outside that facet).
    return max(0.0, float(np.min(-hull.equations[:, -1]))), hull


# ----------------------------------------------------------------------------- whole grasp


def grasp_lambda(grasp):
    g = grasp["grasp"]
    if "torque_scale" in g:
        return float(g["torque_scale"])
    return 1.0 / float(g["characteristic_length"])


def evaluate(grasp, prune=True):
    """The oracle's answer for a grasp dict.

    Returns a dict with ``quality``, ``force_closure``, ``contacts`` (per contact: the numbers
    of vertices of the fingertip and object force sets, as the spec's output requires),
    ``fingertip_sets``, ``object_sets`` (vertex arrays), ``wrench_sets``, ``sum_points``
    (number of Minkowski-sum points before pruning, i.e. the product of wrench-set sizes)
    and ``hull``.
    """
    fingers = {f["name"]: f for f in grasp["fingers"]}
    lam = grasp_lambda(grasp)
    origin = grasp["grasp"].get("torque_origin", [0.0, 0.0, 0.0])
    tip_sets, obj_sets, wrench_sets, counts = [], [], [], []
    for c in grasp["contacts"]:
        finger = fingers[c["finger"]]
        tip = fingertip_force_vertices(finger)
        obj = object_force_vertices(
            tip, c["normal"], c["friction"], c.get("cone_edges", 8), c.get("cone_reference")
        )
        tip_sets.append(tip)
        obj_sets.append(obj)
        counts.append({"fingertip_vertices": len(tip), "object_vertices": len(obj)})
        if len(obj):
            wrench_sets.append(
                contact_wrenches(
                    obj,
                    fingertip_position(finger),
                    c["normal"],
                    origin,
                    lam,
                    c.get("torsional_friction", 0.0),
                )
            )
    result = {
        "contacts": counts,
        "fingertip_sets": tip_sets,
        "object_sets": obj_sets,
        "wrench_sets": wrench_sets,
        "sum_points": int(np.prod([len(w) for w in wrench_sets])) if wrench_sets else 0,
    }
    if len(wrench_sets) < len(grasp["contacts"]):
        # A contact that can exert no force at all leaves no feasible grasp wrench set.
        result.update(quality=0.0, force_closure=False, hull=None)
        return result
    points = minkowski_sum(wrench_sets, prune=prune)
    quality, hull = largest_ball_radius(points)
    scale = max(np.abs(points).max(), 1e-300)
    result.update(quality=quality, force_closure=quality > 1e-9 * scale, hull=hull)
    return result


def quality(grasp):
    """Largest-ball quality of a grasp dict (oracle: scipy Qhull over the explicit Minkowski sum)."""
    return evaluate(grasp)["quality"]


# ============================================================================= whole hands
# oracle: one scipy HiGHS linear program per support query, over all contacts and tendons, and
# an expanding inner hull (scipy Qhull) that brackets the largest-ball quality from both sides.
#
# A ``tgq-grasp/2`` dict (docs/grasp-format.md, "Whole hands") is read directly: fingers hang
# from their parents' last DH frames, contacts sit on any link at any point, tendons are private
# (a finger's ``moment_arms`` columns) or shared (top-level ``tendons``, a finger's
# ``shared_moment_arms``). With f_c = E_c alpha_c (alpha >= 0 on the pyramid's edges), torsion
# sigma_c = lam s_c with |sigma_c| <= lam gamma_c (n_c . f_c) and tensions t in their bounds,
#
#     W = { G (alpha, sigma, t) : sum_c J_c^T f_c = R t },   G: [f_c; lam d_c x f_c + sigma_c n_c],
#
# so h_W(u) = max u . G x is one LP. A ``tgq-grasp/1`` dict is the special case of one fingertip
# contact per finger and private tendons.


def _scalar_dh_step(a, alpha, d, theta):
    """T_i = Rz(theta) Tz(d) Tx(a) Rx(alpha) as nested lists, entry by entry."""
    ct, st_, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return [[ct, -st_ * ca, st_ * sa, a * ct], [st_, ct * ca, -ct * sa, a * st_], [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0]]


def _scalar_product(A, B):
    """A B of 4x4 nested lists, each entry summed left to right over k (no fused operations)."""
    return [[((A[i][0] * B[0][j] + A[i][1] * B[1][j]) + A[i][2] * B[2][j]) + A[i][3] * B[3][j]
             for j in range(4)] for i in range(4)]


def _scalar_cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _finger_order(grasp):
    """Finger indices with every parent before its children; ValueError on a cycle or an
    unknown parent (the oracle reads only valid files, but must not loop on a bad one)."""
    fingers = grasp["fingers"]
    index = {f["name"]: i for i, f in enumerate(fingers)}
    order, state = [], {}

    def visit(i, path):
        if state.get(i) == "done":
            return
        if i in path:
            raise ValueError(f"fingers: a cycle of parents through {fingers[i]['name']!r}")
        parent = fingers[i].get("parent")
        if parent is not None:
            if parent not in index:
                raise ValueError(f"fingers[{i}].parent: no finger named {parent!r}")
            visit(index[parent], path | {i})
        state[i] = "done"
        order.append(i)

    for i in range(len(fingers)):
        visit(i, frozenset())
    return order


def hand_frames(grasp):
    """Frames {0}..{n} of every finger in the object frame (lists of 4x4 nested lists, by finger
    index). A child's frame {0} is its parent's last frame times its ``base``.

    Computed in double with scalar operations in a fixed order (cos, sin from the C library,
    products summed left to right): this is the once-rounded kinematics that tests/cdd_exact.py
    takes as exact input (see ``contact_kinematics``)."""
    fingers = grasp["fingers"]
    index = {f["name"]: i for i, f in enumerate(fingers)}
    frames = [None] * len(fingers)
    for i in _finger_order(grasp):
        f = fingers[i]
        base = [[float(x) for x in row] for row in f["base"]]
        parent = f.get("parent")
        t = base if parent is None else _scalar_product(frames[index[parent]][-1], base)
        chain = [t]
        for (a, alpha, d, offset), q in zip(f.get("dh", []), f.get("posture", [])):
            t = _scalar_product(t, _scalar_dh_step(float(a), float(alpha), float(d), float(q) + float(offset)))
            chain.append(t)
        frames[i] = chain
    return frames


def _chain(grasp, finger_index):
    """Indices of the finger and its ancestors, the finger first."""
    fingers = grasp["fingers"]
    index = {f["name"]: i for i, f in enumerate(fingers)}
    out, i = [], finger_index
    while i is not None:
        out.append(i)
        parent = fingers[i].get("parent")
        i = None if parent is None else index[parent]
    return out


def joint_layout(grasp):
    """(offsets, sizes): the hand's joint columns, finger by finger in file order; a finger with
    ``coupling`` contributes its k independent columns, otherwise its n joints."""
    offsets, sizes, total = [], [], 0
    for f in grasp["fingers"]:
        C = f.get("coupling")
        k = len(C[0]) if C is not None and len(C) else len(f.get("dh", []))
        offsets.append(total)
        sizes.append(k)
        total += k
    return offsets, sizes


def contact_kinematics(grasp, contact, frames=None):
    """(point, joint_jacobian, columns) of a contact: its point in the object frame (3 doubles),
    and per finger of its chain the 3 x n joint Jacobian (nested lists; column i is
    z_{i-1} x (p - o_{i-1}) for the joints the contact loads, zero for the others).

    This is the once-rounded input of the exact twin: point = R_k point_local + o_k (summed left
    to right), columns by ``_scalar_cross``; coupling is applied afterwards, exactly."""
    if frames is None:
        frames = hand_frames(grasp)
    fingers = grasp["fingers"]
    c = grasp["contacts"][contact]
    fi = next(i for i, f in enumerate(fingers) if f["name"] == c["finger"])
    n = len(fingers[fi].get("dh", []))
    link = int(c.get("link", n))
    T = frames[fi][link]
    p_loc = [float(x) for x in c.get("point", [0.0, 0.0, 0.0])]
    point = [((T[i][0] * p_loc[0] + T[i][1] * p_loc[1]) + T[i][2] * p_loc[2]) + T[i][3] for i in range(3)]
    columns = {}
    for h in _chain(grasp, fi):
        nh = len(fingers[h].get("dh", []))
        loaded = link if h == fi else nh
        cols = []
        for j in range(nh):
            if j < loaded:
                Tj = frames[h][j]
                z = [Tj[0][2], Tj[1][2], Tj[2][2]]
                r = [point[0] - Tj[0][3], point[1] - Tj[1][3], point[2] - Tj[2][3]]
                cols.append(_scalar_cross(z, r))
            else:
                cols.append([0.0, 0.0, 0.0])
        columns[h] = [[cols[j][i] for j in range(nh)] for i in range(3)]
    return point, columns


def scalar_unit(v):
    """v / sqrt(v.v) in double, the dot product summed left to right."""
    v = [float(x) for x in v]
    s = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return [x / s for x in v]


def scalar_cone_edges(contact):
    """The pyramid's k edges n + mu (cos th_j t + sin th_j n x t), th_j = 2 pi j / k, in double
    with scalar operations in a fixed order (the exact twin's once-rounded edges)."""
    n = scalar_unit(contact["normal"])
    has_ref = contact.get("cone_reference") is not None
    ref = [float(x) for x in contact["cone_reference"]] if has_ref else [1.0, 0.0, 0.0]

    def tangent(ref):
        dot = ref[0] * n[0] + ref[1] * n[1] + ref[2] * n[2]
        return [ref[i] - dot * n[i] for i in range(3)]

    t = tangent(ref)
    norm = lambda v: math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])  # noqa: E731
    if not has_ref and norm(t) <= 1e-12 * norm(ref):
        ref = [0.0, 1.0, 0.0]
        t = tangent(ref)
    t = scalar_unit(t)
    b = _scalar_cross(n, t)
    mu = float(contact["friction"])
    k = int(contact.get("cone_edges", 8))
    pi = math.acos(-1.0)
    edges = []
    for j in range(k):
        th = 2.0 * pi * j / k
        c, s = math.cos(th), math.sin(th)
        edges.append([n[i] + mu * (c * t[i] + s * b[i]) for i in range(3)])
    return edges


def hand_tendons(grasp):
    """(names, lo, hi, arms): every tendon of the hand, the private ones finger by finger in
    column order, then the shared ones in ``tendons`` order; arms[finger] is the finger's n x L
    joint moment-arm matrix over all of them (nested lists)."""
    fingers = grasp["fingers"]
    names, lo, hi = [], [], []
    for fi, f in enumerate(fingers):
        mx = list(f.get("max_tensions", []))
        mn = list(f.get("min_tensions", [0.0] * len(mx)) or [0.0] * len(mx))
        for j in range(len(mx)):
            names.append((fi, j))
            lo.append(float(mn[j]))
            hi.append(float(mx[j]))
    shared = {}
    for t in grasp.get("tendons", []):
        shared[t["name"]] = len(names)
        names.append(t["name"])
        lo.append(float(t.get("min_tension", 0.0)))
        hi.append(float(t["max_tension"]))
    L = len(names)
    arms, column = [], 0
    for fi, f in enumerate(fingers):
        n = len(f.get("dh", []))
        R = [[0.0] * L for _ in range(n)]
        ell = len(f.get("max_tensions", []))
        for i in range(n):
            for j in range(ell):
                R[i][column + j] = float(f["moment_arms"][i][j])
        column += ell
        for name, col in (f.get("shared_moment_arms") or {}).items():
            for i in range(n):
                R[i][shared[name]] = float(col[i])
        arms.append(R)
    return names, lo, hi, arms


class WholeHandLP:
    """The support LP of a grasp dict's wrench set, built once, queried per direction.

    Variables x = (alpha, sigma, t): pyramid edge weights, torsion (lam s, in force units) at
    soft contacts, tensions. ``G`` (6 x N) maps x to the wrench, ``A_eq x = 0`` are the joint
    balances (rows scaled to unit max norm), ``A_ub x <= 0`` the torsion limits."""

    def __init__(self, grasp):
        self.grasp = grasp
        fingers = grasp["fingers"]
        frames = hand_frames(grasp)
        offsets, sizes = joint_layout(grasp)
        names, lo, hi, arms = hand_tendons(grasp)
        K, L = (offsets[-1] + sizes[-1]) if fingers else 0, len(names)
        lam = grasp_lambda(grasp)
        origin = np.asarray(grasp["grasp"].get("torque_origin", [0.0, 0.0, 0.0]), dtype=float)
        couplings = [None if f.get("coupling") is None or not len(f["coupling"]) else np.asarray(f["coupling"], float)
                     for f in fingers]
        # Joint balance rows, one per independent joint column: C^T (sum_c J_c^T f_c - R t) = 0.
        ub_rows = []
        self.contact_columns = []
        n_alpha = sum(int(c.get("cone_edges", 8)) for c in grasp["contacts"])
        soft = [i for i, c in enumerate(grasp["contacts"]) if float(c.get("torsional_friction", 0.0) or 0.0) > 0]
        N = n_alpha + len(soft) + L
        A_eq = np.zeros((K, N))
        G = np.zeros((6, N))
        col = 0
        self.points = []
        for ci, c in enumerate(grasp["contacts"]):
            point, jac = contact_kinematics(grasp, ci, frames)
            E = np.asarray(scalar_cone_edges(c), dtype=float)  # k x 3
            k = len(E)
            d = np.asarray(point) - origin
            G[:3, col:col + k] = E.T
            G[3:, col:col + k] = lam * np.cross(d, E).T
            for h, Jh in jac.items():
                Jh = np.asarray(Jh, dtype=float).reshape(3, -1)
                if couplings[h] is not None:
                    Jh = Jh @ couplings[h]
                A_eq[offsets[h]:offsets[h] + sizes[h], col:col + k] += Jh.T @ E.T
            self.contact_columns.append((col, col + k))
            self.points.append(point)
            col += k
        for ci in soft:
            c = grasp["contacts"][ci]
            n = np.asarray(scalar_unit(c["normal"]))
            G[3:, col] = n
            a0, a1 = self.contact_columns[ci]
            E = np.asarray(scalar_cone_edges(c), dtype=float)
            limit = np.zeros(N)
            limit[a0:a1] = -lam * float(c["torsional_friction"]) * (E @ n)
            for sign in (1.0, -1.0):
                row = limit.copy()
                row[col] = sign
                ub_rows.append(row)
            col += 1
        t0 = col
        for fi, f in enumerate(fingers):
            R = np.asarray(arms[fi], dtype=float).reshape(len(f.get("dh", [])), L)
            if couplings[fi] is not None:
                R = couplings[fi].T @ R
            A_eq[offsets[fi]:offsets[fi] + sizes[fi], t0:] -= R
        norms = np.abs(A_eq).max(axis=1) if K else np.zeros(0)
        keep = norms > 0
        self.A_eq = A_eq[keep] / norms[keep, None]
        self.A_ub = np.array(ub_rows).reshape(-1, N)
        self.G = G
        self.n_alpha, self.t0, self.N = n_alpha, t0, N
        self.bounds = [(0.0, None)] * n_alpha + [(None, None)] * len(soft) + list(zip(lo, hi))
        self.queries = 0

    def _solve(self, cost, bounds, extra_ub=None):
        A_ub, b_ub = self.A_ub, np.zeros(len(self.A_ub))
        if extra_ub is not None:
            A_ub = np.vstack([A_ub, extra_ub[0]])
            b_ub = np.append(b_ub, extra_ub[1])
        return linprog(cost, A_ub=A_ub if len(A_ub) else None, b_ub=b_ub if len(A_ub) else None,
                       A_eq=self.A_eq if len(self.A_eq) else None,
                       b_eq=np.zeros(len(self.A_eq)) if len(self.A_eq) else None,
                       bounds=bounds, method="highs", options=_HIGHS_OPTIONS)

    def feasible(self):
        """False when no tensions within their bounds balance any feasible contact forces."""
        res = self._solve(np.zeros(self.N), self.bounds)
        if res.status not in (0, 2):
            raise RuntimeError(f"HiGHS: {res.message}")
        return res.status == 0

    def support(self, u):
        """("point", h(u), w) with w a support point of W in direction u, or ("ray", inf, r)
        with r a recession direction of W, u . r > 0, when the LP is unbounded."""
        self.queries += 1
        cost = -(self.G.T @ np.asarray(u, dtype=float))
        res = self._solve(cost, self.bounds)
        if res.status == 0:
            w = self.G @ res.x
            return "point", float(-res.fun), w
        if res.status in (2, 3, 4):
            return "ray", math.inf, self.ray(u)
        raise RuntimeError(f"HiGHS: {res.message}")

    def ray(self, u):
        """A recession direction r of W with u . r > 0: the LP over the recession cone of the
        variables' polyhedron (tensions fixed at 0) with sum(alpha) <= 1."""
        cost = -(self.G.T @ np.asarray(u, dtype=float))
        bounds = self.bounds[: self.t0] + [(0.0, 0.0)] * (self.N - self.t0)
        row = np.zeros(self.N)
        row[: self.n_alpha] = 1.0
        res = self._solve(cost, bounds, (row[None, :], [1.0]))
        if res.status != 0 or -res.fun <= 1e-12:
            raise RuntimeError(f"HiGHS called direction {u} unbounded, but the recession LP finds no ray ({res.message})")
        return self.G @ res.x


# Tight tolerances: the bracket is compared with tgq to 1e-9 relative, far below HiGHS's
# default 1e-7 feasibility tolerance.
_HIGHS_OPTIONS = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}


def _hull_equations(points):
    """Qhull's facet equations of the points' hull. Near-degenerate point sets can stop Qhull
    with a topology error (a wide merge of duplicate ridges); Q12 lets it make that merge, and
    joggling (QJ: every facet simplicial, of inputs moved by about 1e-11 of their size) is the
    last resort. The bracket's slack is far wider than either perturbation."""
    for options in ("Qt Qx", "Qt Qx Q12", "QJ"):
        try:
            return ConvexHull(points, qhull_options=options).equations
        except QhullError:
            if options == "QJ":
                raise
    raise AssertionError("unreachable")


def _inner_facets(points, rays, scale):
    """Facets (A, b), unit rows a with a.x <= b, of K = conv(points) + cone(rays), or None when
    K is not full-dimensional. With rays, K is the section t = scale of the 7-D cone over
    (scale, p) and (0, r): the facets of conv({0} u generators) through 0 are that cone's."""
    P = np.asarray(points, dtype=float)
    if not rays:
        if np.linalg.matrix_rank(P[1:] - P[0], tol=1e-10 * scale) < 6:
            return None
        eq = _hull_equations(P)
        return eq[:, :6], -eq[:, 6]
    Rr = np.asarray(rays, dtype=float)
    Rr = scale * Rr / np.linalg.norm(Rr, axis=1)[:, None]
    if np.linalg.matrix_rank(np.vstack([P[1:] - P[0], Rr]), tol=1e-10 * scale) < 6:
        return None
    Y = np.vstack([np.zeros(7), np.column_stack([np.full(len(P), scale), P]), np.column_stack([np.zeros(len(Rr)), Rr])])
    eq = _hull_equations(Y)
    through = np.abs(eq[:, 7]) <= 1e-9 * scale
    n_t, n_x = eq[through, 0], eq[through, 1:7]
    norm = np.linalg.norm(n_x, axis=1)
    ok = norm > 1e-9
    return n_x[ok] / norm[ok, None], -n_t[ok] * scale / norm[ok]


def hand_quality(grasp, rel_tol=1e-10, max_queries=600, per_round=4):
    """The largest-ball quality of a grasp dict's wrench set, bracketed (oracle: scipy HiGHS
    support LPs and a scipy Qhull inner hull).

    Support points (and recession rays, where the LP is unbounded) of W are collected,
    starting from the 12 coordinate directions; K = conv(points) + cone(rays) lies in W. Each
    round queries the normals of K's nearest facets. ``lower`` is the distance of K's nearest
    facet (K's ball fits in W), ``upper`` the least support value found (no ball wider than
    h(u) fits); they stop within rel_tol of each other, or at ``upper`` <= 0.

    Returns a dict: ``lower``, ``upper`` (both +inf when the rays span wrench space), ``kind``
    ("positive", "zero", "flat", "empty", "inf"), ``bounded`` (no ray found), ``rays``,
    ``points``, ``queries`` and ``direction`` (the u of the least support value, or None).
    Unbounded directions never bind: a facet of K with some ray
    r having a.r > 0 is not one of K's facets at all.
    """
    lp = WholeHandLP(grasp)
    out = dict(points=[], rays=[], queries=0)
    if not lp.feasible():
        return dict(out, lower=0.0, upper=0.0, kind="empty", bounded=True)
    points, rays = [], []
    upper, best = math.inf, None

    def query(u):
        nonlocal upper, best
        kind, h, w = lp.support(u)
        if kind == "ray":
            rays.append(w / np.linalg.norm(w))
        else:
            points.append(w)
            if h / np.linalg.norm(u) < upper:
                upper, best = h / np.linalg.norm(u), np.asarray(u, dtype=float)
        return kind, h, w

    for u in np.vstack([np.eye(6), -np.eye(6)]):
        query(u)
    result = None
    while lp.queries < max_queries:
        if not points:  # every direction so far unbounded: a point of W to anchor K
            points.append(lp.G @ _any_point(lp))
        scale = max(1.0, max(float(np.abs(p).max()) for p in points))
        if upper <= 0.0:
            result = dict(lower=0.0, upper=0.0, kind="zero")
            break
        facets = _inner_facets(points, rays, scale)
        if facets is None:
            if _grow_flat(query, points, rays, scale):
                continue
            result = dict(lower=0.0, upper=0.0, kind="flat")
            break
        A, b = facets
        if len(b) == 0:
            result = dict(lower=math.inf, upper=math.inf, kind="inf")
            break
        order = np.argsort(b)
        lower = float(b[order[0]])
        if lower > 0 and upper - lower <= rel_tol * scale:
            result = dict(lower=lower, upper=upper, kind="positive")
            break
        if lower <= 0 and upper <= rel_tol * scale:
            result = dict(lower=0.0, upper=max(upper, 0.0), kind="zero")
            break
        progress = False
        for j in order[:per_round]:
            kind, h, w = query(A[j])
            if kind == "ray" or h > b[j] + 0.1 * rel_tol * scale:
                progress = True
        if not progress:
            # The nearest facets support W to within the tolerance: K's ball is W's.
            result = dict(lower=max(lower, 0.0), upper=max(upper, 0.0), kind="positive" if lower > 0 else "zero")
            break
    if result is None:
        raise RuntimeError(f"hand_quality: no convergence in {max_queries} support queries")
    return dict(out, **result, bounded=not rays, rays=rays, points=points, queries=lp.queries, direction=best)


def _any_point(lp):
    res = lp._solve(np.zeros(lp.N), lp.bounds)
    return res.x


def _grow_flat(query, points, rays, scale):
    """K is flat: query both normals of its affine hull; True when a new point or ray left it."""
    P = np.asarray(points, dtype=float)
    M = np.vstack([P[1:] - P[0]] + ([np.asarray(rays)] if rays else []))
    _, s, vt = np.linalg.svd(M) if len(M) else (None, np.zeros(0), np.eye(6))
    rank = int(np.sum(s > 1e-10 * scale))
    grew = False
    for u in vt[rank:]:
        for v in (u, -u):
            kind, h, w = query(v)
            if kind == "ray" or h - P[0] @ v > 1e-10 * scale:
                grew = True
    return grew


def recession_residual(grasp, direction):
    """How far a wrench-space direction is from W's recession cone (oracle: scipy HiGHS): the
    least |G x - d|_1 over x in the recession cone of the variables' polyhedron (tensions 0),
    d the unit vector along ``direction``. 0 when d is a recession direction of W."""
    lp = WholeHandLP(grasp)
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    N = lp.N
    # Variables (x, s+, s-): G x + s+ - s- = d, the balances on x, the torsion limits on x.
    cost = np.concatenate([np.zeros(N), np.ones(12)])
    A_eq = np.vstack([np.hstack([lp.G, np.eye(6), -np.eye(6)])]
                     + ([np.hstack([lp.A_eq, np.zeros((len(lp.A_eq), 12))])] if len(lp.A_eq) else []))
    b_eq = np.concatenate([d, np.zeros(len(lp.A_eq))])
    A_ub = np.hstack([lp.A_ub, np.zeros((len(lp.A_ub), 12))]) if len(lp.A_ub) else None
    bounds = lp.bounds[: lp.t0] + [(0.0, 0.0)] * (N - lp.t0) + [(0.0, None)] * 12
    res = linprog(cost, A_ub=A_ub, b_ub=np.zeros(len(lp.A_ub)) if A_ub is not None else None, A_eq=A_eq,
                  b_eq=b_eq, bounds=bounds, method="highs", options=_HIGHS_OPTIONS)
    if res.status != 0:
        raise RuntimeError(f"HiGHS: {res.message}")
    return float(res.fun)
