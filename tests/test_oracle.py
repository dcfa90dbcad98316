"""Analytic checks of the differential-test oracle itself (tests/oracle.py): before the oracle
judges tgq, it has to get cases right whose answers can be written down by hand."""

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

import oracle
from strategies import apply_rigid_motion, degenerate_grasp_dicts, grasp_dicts, rigid_motions

L = 0.02
ARM = 0.01

# Hypothesis runs here are few and slow (each oracle call takes up to ~2 s).
SLOW = settings(
    max_examples=4,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


def diagonal_finger(tensions, min_tensions=None, base=None):
    """A 3-joint finger with J = -L·I in its DH frame {0}, one antagonistic tendon pair per joint.

    Worked by hand: DH [L, 90°, 0, 0], [L, -90°, L, 0], [L, 0, 0, 0] at q = 90° each gives
    z0 = e_z, o0 = 0; z1 = e_x, o1 = (0, L, 0); z2 = -e_y, o2 = (L, L, L); tip p = (0, L, L);
    so the columns z_i x (p - o_i) are -L e_x, -L e_y, -L e_z.
    """
    finger = {
        "name": "f",
        "base": (np.eye(4) if base is None else base).tolist(),
        "dh": [[L, math.pi / 2, 0.0, 0.0], [L, -math.pi / 2, L, 0.0], [L, 0.0, 0.0, 0.0]],
        "posture": [math.pi / 2] * 3,
        "moment_arms": [
            [ARM, -ARM, 0, 0, 0, 0],
            [0, 0, ARM, -ARM, 0, 0],
            [0, 0, 0, 0, ARM, -ARM],
        ],
        "max_tensions": list(tensions),
    }
    if min_tensions is not None:
        finger["min_tensions"] = list(min_tensions)
    return finger


def as_set(points, decimals=9):
    return {tuple(np.round(p, decimals) + 0.0) for p in points}


def test_diagonal_finger_kinematics():
    finger = diagonal_finger([1.0] * 6)
    np.testing.assert_allclose(oracle.fingertip_position(finger), [0, L, L], atol=1e-15)
    np.testing.assert_allclose(oracle.jacobian(finger), -L * np.eye(3), atol=1e-15)


@pytest.mark.parametrize("with_min", [False, True])
def test_diagonal_finger_gives_the_box(with_min):
    t_max = np.array([100.0, 60.0, 80.0, 120.0, 50.0, 90.0])
    t_min = np.array([10.0, 0.0, 5.0, 20.0, 0.0, 30.0]) if with_min else np.zeros(6)
    finger = diagonal_finger(t_max, t_min if with_min else None)
    # tau_i = ARM (T_{2i-1} - T_{2i}) and f = -tau / L, so f_i runs over
    # [-(ARM/L)(Tmax_{2i-1} - Tmin_{2i}), (ARM/L)(Tmax_{2i} - Tmin_{2i-1})].
    lo = -(ARM / L) * (t_max[0::2] - t_min[1::2])
    hi = (ARM / L) * (t_max[1::2] - t_min[0::2])
    expected = [np.where(c, hi, lo) for c in itertools.product([0, 1], repeat=3)]
    got = oracle.fingertip_force_vertices(finger)
    assert as_set(got) == as_set(expected)


def test_coupling_maps_both_jacobian_and_torques():
    # q = C q_ind with C = 2 I: J C = -2L I and C^T R = 2R, so the box must not change; using
    # only one of the two would scale it by 2 or 1/2.
    t_max = [100.0, 60.0, 80.0, 120.0, 50.0, 90.0]
    plain = oracle.fingertip_force_vertices(diagonal_finger(t_max))
    coupled = diagonal_finger(t_max) | {"coupling": (2 * np.eye(3)).tolist()}
    assert as_set(oracle.fingertip_force_vertices(coupled)) == as_set(plain)


def test_box_cut_by_axis_aligned_pyramid():
    # A box [-a, a]^2 x [-b, c] cut by a 4-edge pyramid around +z with edges along +-x, +-y:
    # the cut reaches the top face z = c (mu c < a), so it is the pyramid capped there.
    mu, a, b, c = 0.5, 30.0, 20.0, 40.0
    box = np.array(list(itertools.product([-a, a], [-a, a], [-b, c])))
    got = oracle.object_force_vertices(box, [0, 0, 1], mu, 4, reference=[1, 0, 0])
    expected = [(0, 0, 0), (mu * c, 0, c), (-mu * c, 0, c), (0, mu * c, c), (0, -mu * c, c)]
    assert as_set(got) == as_set(expected)


def test_cut_of_a_set_touching_the_cone_only_at_its_apex():
    # The cube [-1, 0]^3 shares only the origin with any pyramid around +z.
    cube = np.array(list(itertools.product([-1.0, 0.0], repeat=3)))
    got = oracle.object_force_vertices(cube, [0, 0, 1], 0.5, 8)
    assert as_set(got) == {(0.0, 0.0, 0.0)}


def test_cone_edges_follow_the_spec_formula():
    # n = z, t = x: edge j = z + mu (cos(2 pi j/k) x + sin(2 pi j/k) y)
    edges = oracle.cone_edges([0, 0, 2.0], 0.5, 4, reference=[1, 0, 0])
    np.testing.assert_allclose(
        edges, [[0.5, 0, 1], [0, 0.5, 1], [-0.5, 0, 1], [0, -0.5, 1]], atol=1e-15
    )
    # The default reference is x, or y when the normal is along x.
    np.testing.assert_allclose(oracle.cone_edges([3.0, 0, 0], 1.0, 4)[0], [1, 1, 0], atol=1e-15)


def test_largest_ball_of_an_offset_cube():
    # The cube [-1, 2]^6 has its closest facets at distance 1 from the origin.
    cube = np.array(list(itertools.product([-1.0, 2.0], repeat=6)))
    radius, _ = oracle.largest_ball_radius(cube)
    assert radius == pytest.approx(1.0, rel=1e-12)
    # Shifted so the origin is outside: no ball, quality 0.
    radius, _ = oracle.largest_ball_radius(cube + 3.0)
    assert radius == 0.0


def test_hull_vertices_of_flat_sets():
    square = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.5, 0.5, 0]], float)
    assert as_set(oracle.hull_vertices(square)) == as_set(square[:4])
    segment = np.array([[0, 0, 0], [1, 1, 1], [0.3, 0.3, 0.3]], float)
    assert as_set(oracle.hull_vertices(segment)) == as_set(segment[:2])


def test_two_finger_box_grasp_matches_hand_computation():
    # Two diagonal fingers pressing on the poles +-z of a sphere of radius r about the
    # origin, hard contacts: the grasp can't resist torque about z, so quality 0; with soft
    # contacts it can, and the wrench set must then contain the origin.
    r = 0.05
    rot_down = np.diag([1.0, -1.0, -1.0])
    tip = np.array([0, L, L])
    grasp = {
        "format": "tgq-grasp/1",
        "grasp": {"torque_origin": [0, 0, 0], "torque_scale": 1 / r},
        "fingers": [],
        "contacts": [],
    }
    for name, rot, pole in (("top", np.eye(3), r), ("bottom", rot_down, -r)):
        base = np.eye(4)
        base[:3, :3] = rot
        base[:3, 3] = np.array([0, 0, pole]) - rot @ tip
        grasp["fingers"].append(diagonal_finger([100.0] * 6, base=base) | {"name": name})
        grasp["contacts"].append(
            {"finger": name, "normal": [0, 0, -np.sign(pole)], "friction": 0.5, "cone_edges": 4}
        )
    hard = oracle.evaluate(grasp)
    assert hard["quality"] == 0.0 and not hard["force_closure"]
    for c in grasp["contacts"]:
        c["torsional_friction"] = 0.005
    soft = oracle.evaluate(grasp)
    assert soft["force_closure"] and soft["quality"] > 0
    # Each fingertip set is the cube [-50, 50]^3 N; the pyramid (mu 0.5, 4 edges along the
    # axes) meets its face f.n = 50: 5 vertices per contact, 10 wrenches when soft.
    assert [c["object_vertices"] for c in soft["contacts"]] == [5, 5]
    assert soft["sum_points"] == 100


@SLOW
@given(grasp_dicts(max_fingers=3), rigid_motions())
def test_quality_invariant_under_rigid_motion(grasp, motion):
    q0 = oracle.quality(grasp)
    q1 = oracle.quality(apply_rigid_motion(grasp, *motion))
    assert q1 == pytest.approx(q0, rel=1e-6, abs=1e-9 * max(1.0, q0))


@SLOW
@given(grasp_dicts(max_fingers=3))
def test_quality_scales_linearly_with_all_tensions(grasp):
    q0 = oracle.quality(grasp)
    for finger in grasp["fingers"]:
        finger["max_tensions"] = [2.5 * t for t in finger["max_tensions"]]
    assert oracle.quality(grasp) == pytest.approx(2.5 * q0, rel=1e-6, abs=1e-9)


@settings(SLOW, max_examples=3)
@given(grasp_dicts(min_fingers=3, max_fingers=3))
def test_pruning_partial_sums_does_not_change_quality(grasp):
    # Three contacts, so that one partial sum really is pruned before the last is added.
    assert oracle.evaluate(grasp, prune=False)["quality"] == pytest.approx(
        oracle.evaluate(grasp, prune=True)["quality"], rel=1e-9, abs=1e-12
    )


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(degenerate_grasp_dicts())
def test_degenerate_grasps_have_zero_quality(case):
    kind, grasp = case
    result = oracle.evaluate(grasp)
    assert result["quality"] == 0.0
    assert not result["force_closure"]
    if kind == "missed":
        # Only f = 0 survives the pyramid.
        assert result["contacts"][0]["object_vertices"] == 1
        np.testing.assert_allclose(result["object_sets"][0], [[0, 0, 0]], atol=1e-9)


# ----------------------------------------------------------------------------- whole-hand oracle
# oracle.hand_quality (scipy HiGHS support LPs, scipy Qhull inner hull) validated where answers
# are known: by hand, against the Qhull oracle above, and against tgq on the /1 grasps tgq
# already answers (the /1 grasp is the LP's special case of one fingertip contact per finger and
# private tendons).

PAPER = Path(__file__).parent / "data" / "grasps" / "paper"
HAND = settings(max_examples=5, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def _tgq_grasp(d):
    import tgq

    return tgq.parse_grasp(json.dumps(d), "json")


def _in_bracket(value, r, rel=1e-9):
    """value within [lower, upper] of an oracle bracket, widened by rel of the upper end."""
    slack = rel * max(1.0, abs(r["upper"]) if math.isfinite(r["upper"]) else 1.0)
    return r["lower"] - slack <= value <= r["upper"] + slack


@pytest.mark.parametrize("name", ["N+1_2finger", "2N_2finger", "N+1_3finger", "2N_3finger"])
def test_whole_hand_oracle_brackets_tgq_on_paper_baselines(name):
    """Oracle: scipy HiGHS + Qhull (oracle.hand_quality). tgq's /1 answer for each paper
    baseline lies in the LP oracle's bracket, which is at most 1e-10 relative wide."""
    import tgq

    d = json.loads((PAPER / f"{name}.json").read_text())
    r = oracle.hand_quality(d)
    assert r["kind"] == "positive" and r["bounded"]
    assert r["upper"] - r["lower"] <= 1e-10 * r["upper"]
    assert _in_bracket(tgq.quality(_tgq_grasp(d)).quality, r)


@settings(HAND, max_examples=6)
@given(grasp_dicts(max_fingers=3, max_sum_points=None))
def test_whole_hand_oracle_brackets_tgq_on_random_grasps(grasp):
    """Oracle: scipy HiGHS + Qhull (oracle.hand_quality) against tgq's /1 pipeline."""
    import tgq

    r = oracle.hand_quality(grasp)
    q = tgq.quality(_tgq_grasp(grasp))
    assert _in_bracket(q.quality, r), (q.quality, r["lower"], r["upper"])
    assert r["bounded"]


@settings(HAND, max_examples=3)
@given(grasp_dicts(max_fingers=2, torsion=False, max_sum_points=200))
def test_whole_hand_oracle_equals_the_minkowski_oracle(grasp):
    """Two independent oracles of the /1 set: the support LP and Qhull over the explicit sum."""
    r = oracle.hand_quality(grasp)
    q = oracle.quality(grasp)
    assert r["lower"] - 1e-9 * max(1.0, q) <= q <= r["upper"] + 1e-9 * max(1.0, q)


@settings(HAND, max_examples=4)
@given(grasp_dicts(max_fingers=3, max_sum_points=None))
def test_scalar_kinematics_and_cones_are_tgq_roundings(grasp):
    """The once-rounded inputs of the exact twins (tests/cdd_exact.py) are tgq's /1 roundings,
    bit for bit: fingertip, joint Jacobian, friction-cone edges (regression guard of the
    convention; tgq's values are not an oracle here)."""
    import tgq

    g = _tgq_grasp(grasp)
    frames = oracle.hand_frames(grasp)
    for ci, c in enumerate(grasp["contacts"]):
        fi = next(i for i, f in enumerate(grasp["fingers"]) if f["name"] == c["finger"])
        point, jac = oracle.contact_kinematics(grasp, ci, frames)
        kin = tgq.finger_kinematics(g.fingers[fi])
        assert list(point) == list(np.asarray(kin.fingertip).ravel())
        assert np.array_equal(np.asarray(jac[fi]), np.asarray(kin.joint_jacobian))
        assert np.array_equal(np.asarray(oracle.scalar_cone_edges(c)), np.asarray(tgq.friction_cone(g, ci)))


def _palm(point, normal, friction=0.5, torsion=None):
    c = {"finger": "palm", "link": 0, "point": point, "normal": normal, "friction": friction, "cone_edges": 4}
    if torsion:
        c["torsional_friction"] = torsion
    return c


def _palm_grasp(contacts, fingers=()):
    return {"format": "tgq-grasp/2", "grasp": {"torque_origin": [0, 0, 0], "torque_scale": 20.0},
            "fingers": [{"name": "palm", "base": np.eye(4).tolist(), "dh": [], "posture": [],
                         "moment_arms": [], "max_tensions": []}] + list(fingers),
            "contacts": contacts}


def test_whole_hand_oracle_on_palm_contacts():
    """By hand: one palm contact is the friction pyramid's cone of wrenches, its apex at the
    origin (quality 0, unbounded); six soft palm contacts pressing on a cube's faces from every
    side resist every wrench without limit (W is all of wrench space: quality +inf)."""
    one = oracle.hand_quality(_palm_grasp([_palm([0, 0, -0.05], [0, 0, 1])]))
    assert one["kind"] in ("zero", "flat") and not one["bounded"] and one["upper"] == 0.0
    faces = [np.array(v) for v in ([1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1])]
    cube = _palm_grasp([_palm((-0.05 * n).tolist(), n.tolist(), torsion=0.01) for n in faces])
    r = oracle.hand_quality(cube)
    assert r["kind"] == "inf" and r["lower"] == r["upper"] == math.inf and not r["bounded"]
    # Two hard contacts on opposite poles cannot resist torque about the line through them:
    # W is an unbounded cone in the hyperplane m_z = 0.
    poles = oracle.hand_quality(_palm_grasp([_palm([0, 0, -0.05], [0, 0, 1]), _palm([0, 0, 0.05], [0, 0, -1])]))
    assert poles["kind"] in ("zero", "flat") and not poles["bounded"] and poles["upper"] == 0.0


def test_whole_hand_oracle_on_minimal_tensions_that_nothing_balances():
    """By hand: the diagonal finger (J = -L I, f_i = (ARM/L)(T_2i - T_2i-1)) with its flexors
    off and its extensors held at 50-60 N can only push with f in [25, 30]^3. A pyramid around
    (1, 1, 1) takes such forces; one around -(1, 1, 1) takes none, so no tension in its bounds
    is balanced: W is empty and the quality 0."""
    finger = diagonal_finger([0.0, 60.0, 0.0, 60.0, 0.0, 60.0], min_tensions=[0, 50.0, 0, 50.0, 0, 50.0])
    g = {"format": "tgq-grasp/2", "grasp": {"torque_origin": [0, 0, 0], "torque_scale": 20.0},
         "fingers": [finger], "contacts": [{"finger": "f", "normal": [1.0, 1.0, 1.0], "friction": 0.2}]}
    assert oracle.hand_quality(g)["kind"] == "zero"  # one contact: no closure, but a set
    g["contacts"][0]["normal"] = [-1.0, -1.0, -1.0]
    r = oracle.hand_quality(g)
    assert r["kind"] == "empty" and r["lower"] == r["upper"] == 0.0
