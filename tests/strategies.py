"""Hypothesis strategies for tgq's tests (the project keeps all of them in this file).

- ``grasp_dicts()``: random valid ``tgq-grasp/1`` dicts of 2-4 tendon-driven fingers on a sphere.
- ``rigid_motions()`` and ``apply_rigid_motion()``: move a whole grasp; quality must not change.
- ``degenerate_grasp_dicts()``: grasps whose answer is known to be zero.
- ``extreme_factors()`` and ``scale_numeric_input()``: one numeric input of a grasp taken to an
  extreme finite value (subnormal, near overflow).

Cases are kept small (few joints, tendons and cone edges when there are many fingers) so that
the oracle in ``tests/oracle.py`` evaluates each in well under two seconds.
"""

from __future__ import annotations

import json
import math

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

# ----------------------------------------------------------------------------- helpers


def _dh(a, alpha, d, theta):
    ct, st_, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st_ * ca, st_ * sa, a * ct],
            [st_, ct * ca, -ct * sa, a * st_],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _local_kinematics(dh, posture):
    """Fingertip position and 3 x n Jacobian in the finger's DH frame {0}."""
    frames = [np.eye(4)]
    for (a, alpha, d, offset), q in zip(dh, posture):
        frames.append(frames[-1] @ _dh(a, alpha, d, q + offset))
    tip = frames[-1][:3, 3]
    J = np.column_stack([np.cross(T[:3, 2], tip - T[:3, 3]) for T in frames[:-1]])
    return tip, J


def positively_spanning(R) -> bool:
    """True when nonnegative combinations of R's columns reach every vector of R^n, i.e. the
    tendons can produce joint torque in every direction: R has rank n and some strictly
    positive tension vector produces zero torque (found by an LP that maximises its
    smallest entry)."""
    R = np.asarray(R, dtype=float)
    n, ell = R.shape
    if np.linalg.matrix_rank(R) < n:
        return False
    # maximise s subject to R T = 0, s <= T_j <= 1
    c = np.zeros(ell + 1)
    c[-1] = -1.0
    A_ub = np.hstack([-np.eye(ell), np.ones((ell, 1))])
    res = linprog(
        c,
        A_ub=A_ub,
        b_ub=np.zeros(ell),
        A_eq=np.hstack([R, np.zeros((n, 1))]),
        b_eq=np.zeros(n),
        bounds=[(0, 1)] * ell + [(None, None)],
        method="highs",
    )
    return res.status == 0 and -res.fun > 1e-6


def _frame_with_z(z):
    """A rotation whose third column is the unit vector z."""
    z = np.asarray(z, dtype=float)
    z = z / np.linalg.norm(z)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def place_base(rotation, tip_local, contact):
    """4x4 base pose with the given rotation that puts the fingertip at the contact point."""
    base = np.eye(4)
    base[:3, :3] = rotation
    base[:3, 3] = np.asarray(contact) - rotation @ tip_local
    return base


# ----------------------------------------------------------------------------- strategies

unit_vectors = (
    st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False)] * 3)
    .map(np.array)
    .filter(lambda v: 0.2 < np.linalg.norm(v) <= 1.0)
    .map(lambda v: v / np.linalg.norm(v))
)


@st.composite
def rotations(draw):
    """Uniformly random 3x3 rotation matrices (from a drawn seed: Hypothesis shrinks the
    seed, and scipy's sampler is uniform on SO(3))."""
    seed = draw(st.integers(0, 2**32 - 1))
    return Rotation.random(random_state=seed).as_matrix()


@st.composite
def rigid_motions(draw, max_translation=0.5):
    """(R, t): a random rotation and a translation with entries in +-max_translation (m)."""
    R = draw(rotations())
    t = np.array(draw(st.tuples(*[st.floats(-max_translation, max_translation)] * 3)))
    return R, t


def apply_rigid_motion(grasp, R, t):
    """A copy of a grasp dict with everything moved by x -> R x + t: finger bases, contact
    normals and cone references, and the torque origin. The grasp is physically the same,
    so its quality must not change."""
    R = np.asarray(R, dtype=float)
    t = np.asarray(t, dtype=float)
    M = np.eye(4)
    M[:3, :3] = R
    M[:3, 3] = t
    out = {
        "format": grasp["format"],
        "grasp": dict(grasp["grasp"]),
        "fingers": [],
        "contacts": [],
    }
    origin = np.asarray(grasp["grasp"].get("torque_origin", [0.0, 0.0, 0.0]), dtype=float)
    out["grasp"]["torque_origin"] = (R @ origin + t).tolist()
    for finger in grasp["fingers"]:
        f = dict(finger)
        f["base"] = (M @ np.asarray(finger["base"], dtype=float)).tolist()
        out["fingers"].append(f)
    for contact in grasp["contacts"]:
        c = dict(contact)
        c["normal"] = (R @ np.asarray(contact["normal"], dtype=float)).tolist()
        # The default reference is the object x axis, which does not move with the grasp: make
        # it explicit first so the pyramid turns with everything else.
        c["cone_reference"] = (R @ np.asarray(_default_reference(contact), dtype=float)).tolist()
        out["contacts"].append(c)
    return out


def _default_reference(contact):
    if "cone_reference" in contact:
        return contact["cone_reference"]
    n = np.asarray(contact["normal"], dtype=float)
    n = n / np.linalg.norm(n)
    x = np.array([1.0, 0.0, 0.0])
    # The spec's fallback when x is parallel to the normal.
    return [0.0, 1.0, 0.0] if np.linalg.norm(np.cross(x, n)) < 1e-12 else [1.0, 0.0, 0.0]


@st.composite
def finger_kinematics(draw, joints):
    """(dh, posture, tip in {0}, J in {0}) of a random revolute finger away from singularity."""
    dh = []
    for _ in range(joints):
        a = draw(st.floats(0.01, 0.05))
        alpha = draw(st.sampled_from([0.0, math.pi / 2, -math.pi / 2]) | st.floats(-math.pi, math.pi))
        d = draw(st.sampled_from([0.0]) | st.floats(-0.02, 0.02))
        dh.append([a, alpha, d, 0.0])
    posture = [draw(st.floats(-math.pi / 2, math.pi / 2)) for _ in range(joints)]
    tip, J = _local_kinematics(dh, posture)
    s = np.linalg.svd(J, compute_uv=False)
    assume(s[-1] >= 1e-3 * s[0])
    return dh, posture, tip, J


@st.composite
def tendon_routings(draw, joints, max_tendons=None):
    """A random n x l moment-arm matrix (entries 0 or +-[0.002, 0.01] m) whose tendons can
    produce torque in every direction. Drawn by rejection from a seeded generator: a random
    sign pattern positively spans R^n with probability only about 2^-n for l = n + 1, too rare
    for Hypothesis' own filter."""
    upper = 2 * joints if max_tendons is None else min(2 * joints, max_tendons)
    ell = draw(st.integers(joints + 1, max(joints + 1, upper)))
    zero_fraction = draw(st.sampled_from([0.0, 0.2, 0.4]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    for _ in range(2000):
        R = rng.choice([-1.0, 1.0], size=(joints, ell)) * rng.uniform(0.002, 0.01, (joints, ell))
        R[rng.random((joints, ell)) < zero_fraction] = 0.0
        if positively_spanning(R):
            return R
    assume(False)


def _spread_directions(fingers):
    """Unit vectors spread over the sphere like fingers around a ball: antipodal for two,
    an equilateral triangle on a great circle for three, a tetrahedron for four."""
    if fingers == 2:
        return np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    if fingers == 3:
        angles = 2 * np.pi * np.arange(3) / 3
        return np.column_stack([np.cos(angles), np.sin(angles), np.zeros(3)])
    return np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3.0)


# Per finger count: (max joints, max tendons, max cone edges). Soft contacts double every
# wrench set, so they are only drawn for two fingers.
_BUDGET = {2: (5, 8, 12), 3: (4, 6, 6), 4: (3, 4, 4)}


@st.composite
def grasp_dicts(draw, min_fingers=2, max_fingers=4, torsion=None, max_sum_points=1500):
    """Random valid tgq-grasp/1 dicts: 2-4 revolute fingers (3-5 joints each, random DH and
    posture away from singularity, controllable routing with n+1..2n tendons, random
    tensions), fingertips on a sphere with inward normals, random friction and pyramid, and
    soft contacts (two fingers only) when ``torsion`` is True or drawn so.

    Contacts are random perturbations (up to about 30°) of a spread arrangement, so that many
    grasps have force closure but not all. Grasps with more fingers get fewer joints, tendons
    and cone edges, and ``max_sum_points`` (None: no limit) rejects grasps whose explicit
    Minkowski sum would be larger, which keeps the oracle under about two seconds per case.
    """
    fingers = draw(st.integers(min_fingers, max_fingers))
    soft = fingers == 2 and (draw(st.booleans()) if torsion is None else torsion)
    max_joints, max_tendons, max_edges = _BUDGET[fingers]
    if soft:
        max_joints, max_tendons, max_edges = 4, 6, 8
    radius = draw(st.floats(0.02, 0.1))
    centre = np.array(draw(st.tuples(*[st.floats(-0.1, 0.1)] * 3)))
    arrangement = _spread_directions(fingers) @ draw(rotations()).T
    finger_list, contacts = [], []
    for i in range(fingers):
        joints = draw(st.integers(3, max_joints))
        dh, posture, tip, _ = draw(finger_kinematics(joints))
        R = draw(tendon_routings(joints, max_tendons))
        tensions = [draw(st.floats(10.0, 200.0)) for _ in range(R.shape[1])]
        outward = arrangement[i] + 0.6 * draw(unit_vectors) * draw(st.floats(0.0, 1.0))
        outward = outward / np.linalg.norm(outward)
        contact = centre + radius * outward
        # Any orientation works: a controllable routing with zero minimal tensions makes the
        # fingertip force set a neighbourhood of 0, so every pyramid cuts a solid piece of it.
        rotation = draw(rotations())
        name = f"f{i}"
        finger_list.append(
            {
                "name": name,
                "base": place_base(rotation, tip, contact).tolist(),
                "dh": dh,
                "posture": posture,
                "moment_arms": R.tolist(),
                "max_tensions": tensions,
            }
        )
        c = {
            "finger": name,
            "normal": (-outward).tolist(),
            "friction": draw(st.floats(0.2, 1.0)),
            "cone_edges": draw(st.integers(3, max_edges)),
        }
        if draw(st.booleans()):
            c["cone_reference"] = draw(unit_vectors).tolist()
            # A reference (nearly) parallel to the normal has no tangent direction.
            assume(np.linalg.norm(np.cross(c["cone_reference"], outward)) > 0.1)
        if soft:
            c["torsional_friction"] = draw(st.floats(0.0005, 0.005))
        contacts.append(c)
    grasp = {
        "format": "tgq-grasp/1",
        "grasp": {"torque_origin": centre.tolist(), "torque_scale": 1.0 / radius},
        "fingers": finger_list,
        "contacts": contacts,
    }
    if max_sum_points is not None:
        assume(_sum_points(grasp) <= max_sum_points)
    return grasp


def _sum_points(grasp):
    """Size of the explicit Minkowski sum the oracle would form (its object force sets)."""
    import oracle  # tests/ is on sys.path under pytest; the import is lazy to keep it optional

    total = 1
    for finger, c in zip(grasp["fingers"], grasp["contacts"]):
        tip = oracle.fingertip_force_vertices(finger)
        obj = oracle.object_force_vertices(
            tip, c["normal"], c["friction"], c["cone_edges"], c.get("cone_reference")
        )
        total *= len(obj) * (2 if c.get("torsional_friction") else 1)
    return total


@st.composite
def degenerate_grasp_dicts(draw):
    """Grasps whose quality is known to be 0: ("antipodal", dict) with two hard contacts on
    opposite poles (no resistance to torque about the line through them), or ("missed", dict)
    with one finger whose fingertip force set lies outside its friction pyramid (a finger that
    can only pull), so its object force set is {0}."""
    kind = draw(st.sampled_from(["antipodal", "missed"]))
    base = draw(grasp_dicts(min_fingers=2, max_fingers=2, torsion=(kind == "missed")))
    if kind == "antipodal":
        # Hard contacts (drawn so); move the second fingertip to the antipode of the first.
        g = base
        centre = np.asarray(g["grasp"]["torque_origin"])
        n0 = np.asarray(g["contacts"][0]["normal"])
        radius = 1.0 / g["grasp"]["torque_scale"]
        f1 = g["fingers"][1]
        tip, _ = _local_kinematics(f1["dh"], f1["posture"])
        rot = np.asarray(f1["base"])[:3, :3]
        f1["base"] = place_base(rot, tip, centre - radius * n0).tolist()
        g["contacts"][1]["normal"] = (-n0).tolist()
        return kind, g
    # "missed": a finger whose tendons can only pull the tip away from the object: all the
    # force set lies in the half-space f.n <= 0, so only f = 0 survives the pyramid.
    g = base
    f = g["fingers"][0]
    tip, J = _local_kinematics(f["dh"], f["posture"])
    rot = np.asarray(f["base"])[:3, :3]
    n = np.asarray(g["contacts"][0]["normal"])
    # Tendons whose torques are exactly J^T(-s_k) for directions s_k with s_k.n >= |s_k|/2
    # produce only forces -s_k: the force set is their (pulling) cone section.
    tangents = _frame_with_z(n)[:, :2].T
    dirs = [n + s * 0.5 * v for v in tangents for s in (1.0, -1.0)]
    J_obj = rot @ J
    f["moment_arms"] = np.column_stack([J_obj.T @ (-d) for d in dirs]).tolist()
    f["max_tensions"] = [100.0] * len(dirs)
    return kind, g


# ----------------------------------------------------------------------------- search size


def examples(n: int) -> int:
    """``max_examples`` for a test that sets its own: n in CI, ten times n in the randomized
    ``explore`` profile (tests/conftest.py)."""
    import os

    return n * 10 if os.environ.get("TGQ_HYPOTHESIS_PROFILE", "ci") == "explore" else n


# ----------------------------------------------------------------------------- scale and symmetry
# Transformations of a grasp dict under which the quality is known exactly: it scales with the
# tensions, does not depend on the unit of length, on the order of fingers and contacts, on
# the fingers' names or on the order of a finger's tendons.


@st.composite
def scale_factors(draw, min_exp=-150, max_exp=150):
    """s = m * 10^e with a random mantissa m in [1, 10), e in [min_exp, max_exp]."""
    return draw(st.floats(1.0, 9.999)) * 10.0 ** draw(st.integers(min_exp, max_exp))


def scale_tensions(grasp, s):
    """A copy with every maximal and minimal tension times s: the quality is s times as large."""
    out = dict(grasp, fingers=[dict(f) for f in grasp["fingers"]])
    for f in out["fingers"]:
        for key in ("max_tensions", "min_tensions"):
            if key in f:
                f[key] = [t * s for t in f[key]]
    return out


def scale_lengths(grasp, s):
    """A copy with every length times s (the unit of length divided by s): DH a and d, base
    translations, moment arms, the torque origin and torsional friction; the torque scale
    (1/length) divided by s. Forces and hence the quality do not change."""
    g = dict(grasp["grasp"])
    if "torque_origin" in g:
        g["torque_origin"] = [x * s for x in g["torque_origin"]]
    if "torque_scale" in g:
        g["torque_scale"] = g["torque_scale"] / s
    if "characteristic_length" in g:
        g["characteristic_length"] = g["characteristic_length"] * s
    fingers = []
    for f in grasp["fingers"]:
        f = dict(f)
        f["base"] = [list(r[:3]) + [r[3] * s] if i < 3 else list(r) for i, r in enumerate(f["base"])]
        f["dh"] = [[a * s, alpha, d * s, theta] for a, alpha, d, theta in f["dh"]]
        f["moment_arms"] = [[x * s for x in row] for row in f["moment_arms"]]
        fingers.append(f)
    contacts = []
    for c in grasp["contacts"]:
        c = dict(c)
        if "torsional_friction" in c:
            c["torsional_friction"] = c["torsional_friction"] * s
        contacts.append(c)
    return dict(grasp, grasp=g, fingers=fingers, contacts=contacts)


# Every numeric input of the format, for tests that push one of them to an extreme finite
# value (subnormal, near overflow) and compare float with exact.
NUMERIC_INPUTS = ("friction", "torsional_friction", "normal", "cone_reference", "torque_scale",
                  "characteristic_length", "torque_origin", "base_rotation", "base_translation", "dh_lengths",
                  "dh_angles", "posture", "moment_arms", "max_tensions", "min_tensions", "coupling")
EXTREME_VALUES = (5e-324, 2.2250738585072014e-308, 1e-300, 1e-150, 1e-20, 1e20, 1e150, 1e300, 1.7e308)


def extreme_factors():
    """Factors that take an input of order 1 anywhere in the finite doubles: m * 10^e, a power
    of two (2^-1070 is subnormal), or one of EXTREME_VALUES itself."""
    return st.one_of(scale_factors(-320, 300), st.integers(-1070, 1020).map(lambda j: math.ldexp(1.0, j)),
                     st.sampled_from(EXTREME_VALUES))


def scale_numeric_input(grasp, field, s, which):
    """A copy of ``grasp`` with one of NUMERIC_INPUTS multiplied by s (every entry of a vector
    or matrix) in contact ``which`` or that contact's finger; an optional input that is absent
    is set to its default times s (the identity for ``coupling``, 0.1 of the maximal tensions
    for ``min_tensions``). Unlike scale_lengths, the quality may change: the float answer is
    compared with the exact one on the same grasp."""
    d = json.loads(json.dumps(grasp))
    c = d["contacts"][which % len(d["contacts"])]
    f = next(f for f in d["fingers"] if f["name"] == c["finger"])
    g = d["grasp"]
    if field in ("friction", "torsional_friction"):
        c[field] = c.get(field, 0.0025) * s
    elif field in ("normal", "cone_reference"):
        v = c.get(field) or _default_reference(c)
        c[field] = [x * s for x in v]
    elif field == "torque_scale":
        g["torque_scale"] = g.get("torque_scale", 1.0) * s
    elif field == "characteristic_length":
        g.pop("torque_scale", None)
        g["characteristic_length"] = g.get("characteristic_length", 0.05) * s
    elif field == "torque_origin":
        g["torque_origin"] = [x * s for x in g.get("torque_origin", [0.0, 0.0, 0.0])]
    elif field == "base_rotation":
        for row in f["base"][:3]:
            row[:3] = [x * s for x in row[:3]]
    elif field == "base_translation":
        for row in f["base"][:3]:
            row[3] *= s
    elif field == "dh_lengths":
        f["dh"] = [[a * s, alpha, dd * s, theta] for a, alpha, dd, theta in f["dh"]]
    elif field == "dh_angles":
        f["dh"] = [[a, alpha * s, dd, theta * s] for a, alpha, dd, theta in f["dh"]]
    elif field == "posture":
        f["posture"] = [q * s for q in f["posture"]]
    elif field == "moment_arms":
        f["moment_arms"] = [[x * s for x in row] for row in f["moment_arms"]]
    elif field == "max_tensions":
        f["max_tensions"] = [t * s for t in f["max_tensions"]]
    elif field == "min_tensions":
        f["min_tensions"] = [t * s for t in f.get("min_tensions") or [0.1 * t for t in f["max_tensions"]]]
    elif field == "coupling":
        n = len(f["posture"])
        f["coupling"] = [[x * s for x in row] for row in f.get("coupling") or np.eye(n).tolist()]
    else:
        raise ValueError(f"field: expected one of NUMERIC_INPUTS, got {field!r}")
    return d


def permute_grasp(grasp, finger_order, contact_order, names=None):
    """A copy with the fingers and the contacts listed in other orders (and, with ``names``,
    the fingers renamed old -> new); it is the same grasp."""
    names = names or {}
    fingers = [dict(grasp["fingers"][i]) for i in finger_order]
    for f in fingers:
        f["name"] = names.get(f["name"], f["name"])
    contacts = [dict(grasp["contacts"][i]) for i in contact_order]
    for c in contacts:
        c["finger"] = names.get(c["finger"], c["finger"])
    return dict(grasp, fingers=fingers, contacts=contacts)


def relabel_tendons(grasp, orders):
    """A copy with each finger's tendons renumbered (orders[i] permutes finger i's moment-arm
    columns and tension limits alike); it is the same hand."""
    fingers = []
    for f, order in zip(grasp["fingers"], orders):
        f = dict(f)
        f["moment_arms"] = [[row[j] for j in order] for row in f["moment_arms"]]
        for key in ("max_tensions", "min_tensions"):
            if key in f:
                f[key] = [f[key][j] for j in order]
        fingers.append(f)
    return dict(grasp, fingers=fingers)


@st.composite
def grasp_relabellings(draw, grasp):
    """Random finger order, contact order, finger names and tendon orders for ``grasp``."""
    nf, nc = len(grasp["fingers"]), len(grasp["contacts"])
    finger_order = draw(st.permutations(range(nf)))
    contact_order = draw(st.permutations(range(nc)))
    new = draw(st.lists(st.text("abcxyz0123", min_size=1, max_size=6), min_size=nf, max_size=nf, unique=True))
    names = {f["name"]: n for f, n in zip(grasp["fingers"], new)}
    orders = [draw(st.permutations(range(len(f["max_tensions"])))) for f in grasp["fingers"]]
    return finger_order, contact_order, names, orders
