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


# ----------------------------------------------------------------------------- whole hands (/2)
# Random tgq-grasp/2 dicts: contacts on any link (palm contacts on link 0 of a root finger),
# several per finger, tendons shared across fingers, a two-joint wrist carrying the fingers,
# joint coupling, minimal tensions, hard and soft contacts. Sizes stay small enough for the
# support-LP oracle (tests/oracle.py, ``hand_quality``) to answer in about a second.


def _hand_directions(fingers):
    """Unit vectors spread over the sphere for 1-5 fingertips."""
    if fingers == 1:
        return np.array([[0.0, 0.0, 1.0]])
    if fingers == 5:
        angles = 2 * np.pi * np.arange(3) / 3
        ring = np.column_stack([np.cos(angles), np.sin(angles), np.zeros(3)])
        return np.vstack([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], ring])
    return _spread_directions(fingers)


def _link_frames(dh, posture):
    frames = [np.eye(4)]
    for (a, alpha, d, offset), q in zip(dh, posture):
        frames.append(frames[-1] @ _dh(a, alpha, d, q + offset))
    return frames


def _inward_normal(draw, point, centre):
    """The unit vector from point towards centre, tilted by up to about 15 degrees."""
    v = np.asarray(centre) - np.asarray(point)
    v = v / np.linalg.norm(v) + 0.25 * draw(unit_vectors) * draw(st.floats(0.0, 1.0))
    return (v / np.linalg.norm(v)).tolist()


def _contact(draw, finger, link, point, world_point, centre, soft, max_edges):
    c = {
        "finger": finger,
        "link": link,
        "normal": _inward_normal(draw, world_point, centre),
        "friction": draw(st.floats(0.3, 1.0)),
        "cone_edges": draw(st.integers(3, max_edges)),
    }
    if point is not None:
        c["point"] = [float(x) for x in point]
    if soft:
        c["torsional_friction"] = draw(st.floats(0.0005, 0.005))
    return c


@st.composite
def whole_hand_dicts(draw, min_fingers=1, max_fingers=5, max_contacts=3, wrist=None, palm=None, shared=None,
                     min_tensions=None, soft=None, bounded=False, max_edges=None):
    """Random valid tgq-grasp/2 dicts of 1-5 fingers around an object of radius 2-8 cm.

    Each finger (2-4 joints, private controllable routing, sometimes a 3 x 2 coupling) has its
    fingertip on the object and makes 1-``max_contacts`` contacts: the first at its fingertip,
    the others on random links (any of 0..n for a root finger, 1..n below a wrist) at random
    points of those links, normals towards the object's centre. ``wrist`` (drawn when None):
    a two-joint root finger that carries every finger, with its own tendons. ``palm``: a
    contact on link 0 of a root finger (its force is limited by friction alone, so W is
    unbounded). ``shared``: 1-2 top-level tendons crossing joints of two or more fingers (and
    the wrist). ``min_tensions``: some tendons with minimal tensions up to 30 % of the maximal.
    ``soft``: torsional friction at some contacts.

    ``bounded=True`` keeps the grasps cdd can take whole: two fingers, no palm, every contact on
    a link with at least three loaded joints, at most three contacts and four cone edges, and the
    polyhedron of (edge weights, torsions, tensions) bounded (checked by an LP).
    """
    if bounded:
        min_fingers, max_fingers = 2, 2
        palm = False
    fingers = draw(st.integers(min_fingers, max_fingers))
    wrist = draw(st.booleans()) if wrist is None else wrist
    palm = draw(st.booleans()) if palm is None else palm
    shared = draw(st.booleans()) if shared is None else shared
    min_tensions = draw(st.booleans()) if min_tensions is None else min_tensions
    soft = draw(st.booleans()) if soft is None else soft
    total_budget = 3 if bounded else max(3, min(8, 10 - fingers))  # contacts in all
    if max_edges is None:
        max_edges = 4 if bounded else (6 if fingers <= 2 else 4)
    radius = draw(st.floats(0.02, 0.08))
    centre = np.array(draw(st.tuples(*[st.floats(-0.1, 0.1)] * 3)))
    arrangement = _hand_directions(fingers) @ draw(rotations()).T
    finger_list, contacts = [], []
    wrist_last = np.eye(4)
    if wrist:
        dh, posture, _, _ = draw(finger_kinematics(2))
        R = draw(tendon_routings(2, 3))
        base = np.eye(4)
        base[:3, :3] = draw(rotations())
        base[:3, 3] = centre + 0.12 * draw(unit_vectors)
        finger_list.append({"name": "wrist", "base": base.tolist(), "dh": dh, "posture": posture,
                            "moment_arms": R.tolist(), "max_tensions": [draw(st.floats(50.0, 300.0)) for _ in range(R.shape[1])]})
        wrist_last = base @ _link_frames(dh, posture)[-1]
    budget = total_budget
    for i in range(fingers):
        joints = draw(st.integers(3 if bounded else 2, 3 if bounded or fingers > 3 else 4))
        dh, posture, tip, _ = draw(finger_kinematics(joints))
        R = draw(tendon_routings(joints, joints + 2))
        outward = arrangement[i] + 0.5 * draw(unit_vectors) * draw(st.floats(0.0, 1.0))
        outward = outward / np.linalg.norm(outward)
        world_base = place_base(draw(rotations()), tip, centre + radius * outward)
        name = f"d{i}"
        finger = {"name": name, "dh": dh, "posture": posture, "moment_arms": R.tolist(),
                  "max_tensions": [draw(st.floats(10.0, 200.0)) for _ in range(R.shape[1])]}
        if wrist:
            finger["parent"] = "wrist"
            finger["base"] = (np.linalg.inv(wrist_last) @ world_base).tolist()
        else:
            finger["base"] = world_base.tolist()
        if joints == 3 and draw(st.integers(0, 3)) == 0:
            finger["coupling"] = [[1.0, 0.0], [0.0, 1.0], [0.0, draw(st.floats(0.3, 1.0))]]
            if bounded:  # the coupled tip Jacobian has rank 2: the set would be unbounded
                del finger["coupling"]
        finger_list.append(finger)
        frames = [world_base @ T for T in _link_frames(dh, posture)]
        own = draw(st.integers(1, max(1, min(max_contacts, budget - (fingers - 1 - i)))))
        budget -= own
        for k in range(own):
            if k == 0:
                link, point = joints, None
            else:
                lowest = 3 if bounded else 0
                link = draw(st.integers(lowest, joints))
                point = np.array(draw(st.tuples(*[st.floats(-0.01, 0.01)] * 3)))
            p = frames[link][:3, 3] if point is None else frames[link][:3, :3] @ point + frames[link][:3, 3]
            contacts.append(_contact(draw, name, link, point, p, centre, soft and draw(st.booleans()), max_edges))
    if palm:
        root = finger_list[0]
        base = np.asarray(root["base"])
        point = np.array(draw(st.tuples(*[st.floats(-0.02, 0.02)] * 3)))
        contacts.append(_contact(draw, root["name"], 0, point, base[:3, :3] @ point + base[:3, 3], centre,
                                 soft and draw(st.booleans()), max_edges))
    tendons = []
    if shared:
        for j in range(draw(st.integers(1, 2))):
            crossing = draw(st.lists(st.sampled_from(range(len(finger_list))), min_size=min(2, len(finger_list)),
                                     max_size=len(finger_list), unique=True))
            tname = f"s{j}"
            for fi in crossing:
                f = finger_list[fi]
                arms = [draw(st.sampled_from([0.0, 1.0, -1.0])) * draw(st.floats(0.002, 0.01)) for _ in f["dh"]]
                f.setdefault("shared_moment_arms", {})[tname] = arms
            tendons.append({"name": tname, "max_tension": draw(st.floats(20.0, 200.0))})
            if min_tensions and draw(st.booleans()):
                tendons[-1]["min_tension"] = draw(st.floats(0.0, 0.3)) * tendons[-1]["max_tension"]
    if min_tensions:
        for f in finger_list:
            if draw(st.integers(0, 2)) == 0:
                f["min_tensions"] = [draw(st.floats(0.0, 0.3)) * t for t in f["max_tensions"]]
    grasp = {
        "format": "tgq-grasp/2",
        "grasp": {"torque_origin": centre.tolist(), "torque_scale": 1.0 / radius},
        "fingers": finger_list,
        "contacts": contacts,
    }
    if tendons:
        grasp["tendons"] = tendons
    if bounded:
        assume(variables_bounded(grasp))
    return grasp


def is_coupled(grasp) -> bool:
    """True unless the grasp is the paper's Minkowski shape (docs/grasp-format.md): one contact
    per finger at its fingertip's origin, no parent, no shared tendon. Coupled grasps take the
    LP route."""
    per_finger = {}
    for c in grasp["contacts"]:
        per_finger[c["finger"]] = per_finger.get(c["finger"], 0) + 1
    for f in grasp["fingers"]:
        if f.get("parent") is not None or per_finger.get(f["name"], 0) != 1:
            return True
    at_tips = all(c.get("link", None) in (None, len(next(f for f in grasp["fingers"] if f["name"] == c["finger"])["dh"]))
                  and "point" not in c for c in grasp["contacts"])
    return bool(grasp.get("tendons")) or not at_tips


def variables_bounded(grasp) -> bool:
    """True when the polyhedron of (edge weights, torsions, tensions) of a /2 grasp is bounded:
    no nonzero edge weights balance zero tensions (an LP over the recession cone)."""
    import oracle

    lp = oracle.WholeHandLP(grasp)
    bounds = lp.bounds[: lp.t0] + [(0.0, 0.0)] * (lp.N - lp.t0)
    row = np.zeros(lp.N)
    row[: lp.n_alpha] = 1.0
    res = lp._solve(-row, bounds, (row[None, :], [1.0]))
    return res.status == 0 and -res.fun <= 1e-9


# ----------------------------------------------------------------------------- whole-hand transformations
# Changes of a /2 grasp dict whose effect on the quality is known: none (rigid motions,
# relabellings), or never a decrease (a shared tendon split into private copies, one contact
# more, a wrist welded rigid). Each returns a new dict and leaves its argument alone.


def move_hand(grasp, R, t):
    """A copy with everything moved by x -> R x + t: the root fingers' bases (a child's base is
    in its parent's frame, and contact points in their links' frames, so they move with them),
    normals, cone references (made explicit first) and the torque origin."""
    import copy

    R = np.asarray(R, dtype=float)
    M = np.eye(4)
    M[:3, :3] = R
    M[:3, 3] = t
    out = copy.deepcopy(grasp)
    origin = np.asarray(grasp["grasp"].get("torque_origin", [0.0, 0.0, 0.0]), dtype=float)
    out["grasp"]["torque_origin"] = (R @ origin + np.asarray(t, dtype=float)).tolist()
    for f in out["fingers"]:
        if f.get("parent") is None:
            f["base"] = (M @ np.asarray(f["base"], dtype=float)).tolist()
    for c in out["contacts"]:
        c["cone_reference"] = (R @ np.asarray(_default_reference(c), dtype=float)).tolist()
        c["normal"] = (R @ np.asarray(c["normal"], dtype=float)).tolist()
    return out


@st.composite
def hand_relabellings(draw, grasp):
    """A copy of a /2 grasp with its fingers, contacts and shared tendons listed in random
    orders, fingers and shared tendons renamed (parents and contacts follow), and each
    finger's private tendons permuted; it is the same hand."""
    import copy

    g = copy.deepcopy(grasp)
    fnames = draw(st.lists(st.text("abcxyz0123", min_size=1, max_size=6), min_size=len(g["fingers"]),
                           max_size=len(g["fingers"]), unique=True))
    frename = {f["name"]: n for f, n in zip(g["fingers"], fnames)}
    tendons = g.get("tendons", [])
    tnames = draw(st.lists(st.text("klmn456", min_size=1, max_size=6), min_size=len(tendons), max_size=len(tendons),
                           unique=True))
    trename = {t["name"]: n for t, n in zip(tendons, tnames)}
    for t in tendons:
        t["name"] = trename[t["name"]]
    for f in g["fingers"]:
        f["name"] = frename[f["name"]]
        if f.get("parent") is not None:
            f["parent"] = frename[f["parent"]]
        if "shared_moment_arms" in f:
            f["shared_moment_arms"] = {trename[k]: v for k, v in f["shared_moment_arms"].items()}
        ell = len(f.get("max_tensions", []))
        order = draw(st.permutations(range(ell)))
        if ell:
            f["moment_arms"] = [[row[j] for j in order] for row in f["moment_arms"]]
            for key in ("max_tensions", "min_tensions"):
                if key in f:
                    f[key] = [f[key][j] for j in order]
    for c in g["contacts"]:
        c["finger"] = frename[c["finger"]]
    g["fingers"] = [g["fingers"][i] for i in draw(st.permutations(range(len(g["fingers"]))))]
    g["contacts"] = [g["contacts"][i] for i in draw(st.permutations(range(len(g["contacts"]))))]
    if tendons:
        g["tendons"] = [tendons[i] for i in draw(st.permutations(range(len(tendons))))]
    return g


def privatize_tendon(grasp, name):
    """A copy in which the shared tendon ``name`` is replaced by one private tendon per finger
    it crosses (same moment arms and tension limits): tensions that had to be equal no longer
    need to be, so the wrench set can only grow."""
    import copy

    g = copy.deepcopy(grasp)
    tendon = next(t for t in g["tendons"] if t["name"] == name)
    g["tendons"] = [t for t in g["tendons"] if t["name"] != name]
    if not g["tendons"]:
        del g["tendons"]
    for f in g["fingers"]:
        arms = (f.get("shared_moment_arms") or {}).pop(name, None)
        if arms is None:
            continue
        if not f["shared_moment_arms"]:
            del f["shared_moment_arms"]
        ell = len(f.get("max_tensions", []))
        f["moment_arms"] = [list(f["moment_arms"][i]) + [arms[i]] for i in range(len(f["dh"]))] if ell else \
            [[a] for a in arms]
        if "min_tensions" not in f and tendon.get("min_tension", 0.0):
            f["min_tensions"] = [0.0] * ell
        f["max_tensions"] = list(f.get("max_tensions", [])) + [tendon["max_tension"]]
        if "min_tensions" in f:
            f["min_tensions"] = list(f["min_tensions"]) + [tendon.get("min_tension", 0.0)]
    return g


def drop_contact(grasp, index):
    """A copy without contact ``index``: one contact fewer can only shrink the wrench set
    (the dropped contact could always exert zero force)."""
    import copy

    g = copy.deepcopy(grasp)
    del g["contacts"][index]
    return g


def weld_wrist(grasp, name="wrist"):
    """A copy in which finger ``name`` is welded rigid at its posture: no joints (so no
    balance rows), its frame {0} at its old last frame, its contacts moved to link 0 at the
    same points, its private tendons dropped and its shared moment arms removed (a shared
    tendon no other finger names is dropped). Its children do not move. Fewer equations on
    the same variables: the wrench set can only grow."""
    import copy

    g = copy.deepcopy(grasp)
    fi = next(i for i, f in enumerate(g["fingers"]) if f["name"] == name)
    f = g["fingers"][fi]
    assert f.get("parent") is None, "weld_wrist welds a root finger"
    frames = [np.asarray(f["base"], dtype=float) @ T for T in _link_frames(f["dh"], f["posture"])]
    last = frames[-1]
    for c in g["contacts"]:
        if c["finger"] != name:
            continue
        link = c.get("link", len(f["dh"]))
        p = np.append(np.asarray(c.get("point", [0.0, 0.0, 0.0]), dtype=float), 1.0)
        c["point"] = (np.linalg.solve(last, frames[link] @ p)[:3]).tolist()
        c["link"] = 0
    f.update(base=last.tolist(), dh=[], posture=[], moment_arms=[], max_tensions=[])
    for key in ("min_tensions", "coupling", "shared_moment_arms"):
        f.pop(key, None)
    named = {k for h in g["fingers"] for k in (h.get("shared_moment_arms") or {})}
    if "tendons" in g:
        g["tendons"] = [t for t in g["tendons"] if t["name"] in named]
        if not g["tendons"]:
            del g["tendons"]
    return g


# ----------------------------------------------------------------------------- whole hands with exact inputs
# Small bounded /2 grasps whose once-rounded inputs (docs/grasp-format.md, "Exact means") come
# out the same in any order of floating-point operations: every joint straight (alpha = 0 and
# q + theta_offset = 0, so cos = 1 and sin = 0 exactly), link lengths, offsets, translations and
# contact points multiples of 1/128 m, base rotations signed permutations, normals along the
# axes. Frames, contact points and Jacobian columns are then exact binary numbers, and the only
# roundings left are the cone edges' cos and sin (one recipe, which tests/test_oracle.py checks
# against tgq bit for bit). Two exact implementations must then agree on q^2 to the last bit.

_AXES = [np.eye(3)[i] * s for i in range(3) for s in (1.0, -1.0)]


def _signed_permutations():
    out = []
    for p in ((0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)):
        for signs in ((1, 1, 1), (1, 1, -1), (1, -1, 1), (1, -1, -1), (-1, 1, 1), (-1, 1, -1), (-1, -1, 1), (-1, -1, -1)):
            M = np.zeros((3, 3))
            for i in range(3):
                M[i, p[i]] = signs[i]
            if np.linalg.det(M) > 0:
                out.append(M)
    return out


_SIGNED_PERMUTATIONS = _signed_permutations()  # the 24 rotations of the cube


def _dyadic(draw, lo, hi):
    """A multiple of 1/128 m in [lo/128, hi/128]: exact in binary, and so are its sums."""
    return draw(st.integers(lo, hi)) / 128.0


def _straight_frames(base, dh):
    """The frames of a straight finger: frame i is frame 0 moved by the summed (a, d)."""
    frames, t = [], np.asarray(base, dtype=float).copy()
    frames.append(t.copy())
    for a, _, d, _ in dh:
        t[:3, 3] = t[:3, 3] + t[:3, :3] @ np.array([a, 0.0, d])
        frames.append(t.copy())
    return frames


@st.composite
def exact_hand_dicts(draw, wrist=None, shared=None, min_tensions=None, soft=None):
    """Random small bounded tgq-grasp/2 dicts with exact once-rounded inputs (see above), for
    exact oracles (tests/cdd_exact.py): 1-2 straight fingers of 2-3 joints about their base z
    axis, n + 1 private tendons each, sometimes a two-joint wrist carrying them (``wrist``), a
    tendon shared by the fingers (``shared``), minimal tensions, soft contacts; 2-3 contacts
    in all, on links 1..n at points off the link's x axis (so no contact is at a fingertip's
    origin: every grasp takes the LP route), each at an axis point of a ball about the torque
    origin with its normal towards the centre, 3-4 cone edges. The polyhedron of (edge
    weights, torsions, tensions) is bounded (checked by an LP), so cdd can enumerate it."""
    wrist = draw(st.booleans()) if wrist is None else wrist
    shared = draw(st.booleans()) if shared is None else shared
    min_tensions = draw(st.booleans()) if min_tensions is None else min_tensions
    soft = draw(st.booleans()) if soft is None else soft
    n_fingers = draw(st.integers(1, 2))
    budget = draw(st.sampled_from([2, 3, 3, 3]))  # contacts in all; closure needs three, mostly
    radius = _dyadic(draw, 4, 8)
    places = draw(st.permutations(range(6)))
    finger_list, contacts = [], []
    wrist_last = np.eye(4)
    if wrist:
        dh = [[_dyadic(draw, 2, 6), 0.0, _dyadic(draw, -2, 2), 0.0] for _ in range(2)]
        base = np.eye(4)
        base[:3, :3] = draw(st.sampled_from(_SIGNED_PERMUTATIONS))
        base[:3, 3] = [_dyadic(draw, -24, 24) for _ in range(3)]
        R = draw(tendon_routings(2, 3))
        finger_list.append({"name": "wrist", "base": base.tolist(), "dh": dh, "posture": [0.0, 0.0],
                            "moment_arms": R.tolist(), "max_tensions": [float(draw(st.integers(50, 300))) for _ in range(3)]})
        wrist_last = _straight_frames(base, dh)[-1]
    for i in range(n_fingers):
        joints = draw(st.integers(2, 3))
        dh = [[_dyadic(draw, 2, 6), 0.0, _dyadic(draw, -2, 2), 0.0] for _ in range(joints)]
        R = draw(tendon_routings(joints, joints + 1))
        name = f"d{i}"
        own = budget if i == n_fingers - 1 else draw(st.integers(1, budget - (n_fingers - 1 - i)))
        budget -= own
        # The first contact fixes the finger: its point (off the link's x axis, in the link's
        # frame) must land on the ball's axis point, with the finger's joint axis not along
        # the normal (a force along a joint axis loads no joint: the set would be unbounded).
        place = _AXES[places[len(contacts)]]
        normal = -place
        rot = draw(st.sampled_from([M for M in _SIGNED_PERMUTATIONS if abs(M[:, 2] @ normal) < 0.5]))
        link = draw(st.integers(1, joints))
        point = np.array([_dyadic(draw, -2, 2), draw(st.sampled_from([-1, 1])) * _dyadic(draw, 1, 3),
                          _dyadic(draw, -2, 2)])
        local = _straight_frames(np.eye(4), dh)[link]
        world_base = np.eye(4)
        world_base[:3, :3] = rot
        world_base[:3, 3] = radius * place - rot @ (local[:3, :3] @ point + local[:3, 3])
        finger = {"name": name, "dh": dh, "posture": [0.0] * joints, "moment_arms": R.tolist(),
                  "max_tensions": [float(draw(st.integers(10, 200))) for _ in range(R.shape[1])]}
        if wrist:
            finger["parent"] = "wrist"
            inverse = np.eye(4)  # a signed permutation's inverse is its transpose: exact
            inverse[:3, :3] = wrist_last[:3, :3].T
            inverse[:3, 3] = -wrist_last[:3, :3].T @ wrist_last[:3, 3]
            finger["base"] = (inverse @ world_base).tolist()
        else:
            finger["base"] = world_base.tolist()
        finger_list.append(finger)
        frames = _straight_frames(world_base, dh)
        for k in range(own):
            if k:
                link = draw(st.integers(1, joints))
                point = np.array([_dyadic(draw, -2, 2), draw(st.sampled_from([-1, 1])) * _dyadic(draw, 1, 3),
                                  _dyadic(draw, -2, 2)])
                p = frames[link][:3, :3] @ point + frames[link][:3, 3]
                # Normal: the axis along which the point lies farthest from the centre, inward.
                axis = int(np.argmax(np.abs(p)))
                normal = -np.sign(p[axis]) * np.eye(3)[axis] if p[axis] else -place
            c = {"finger": name, "link": link, "point": point.tolist(), "normal": normal.tolist(),
                 "friction": draw(st.sampled_from([0.25, 0.5, 0.75, 1.0])), "cone_edges": draw(st.integers(3, 4))}
            if soft and draw(st.booleans()):
                c["torsional_friction"] = _dyadic(draw, 1, 2) / 4
            contacts.append(c)
    tendons = []
    if shared:
        fingers_below = [f for f in finger_list if f["name"] != "wrist"]
        for f in fingers_below + finger_list[:1] * (wrist and draw(st.booleans())):
            f.setdefault("shared_moment_arms", {})["s0"] = [draw(st.sampled_from([-1, 1])) * draw(st.integers(1, 4)) / 512
                                                            for _ in f["dh"]]
        tendons.append({"name": "s0", "max_tension": float(draw(st.integers(20, 200)))})
    if min_tensions:
        for f in finger_list:
            if draw(st.booleans()):
                f["min_tensions"] = [t * draw(st.sampled_from([0.0, 0.125, 0.25])) for t in f["max_tensions"]]
        if tendons and draw(st.booleans()):
            tendons[0]["min_tension"] = tendons[0]["max_tension"] / 8
    grasp = {
        "format": "tgq-grasp/2",
        "grasp": {"torque_origin": [0.0, 0.0, 0.0], "torque_scale": 1.0 / radius},
        "fingers": finger_list,
        "contacts": contacts,
    }
    if tendons:
        grasp["tendons"] = tendons
    assume(variables_bounded(grasp))
    return grasp
