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

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection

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
