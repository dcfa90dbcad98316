"""Analytic checks of the differential-test oracle itself (tests/oracle.py): before the oracle
judges tgq, it has to get cases right whose answers can be written down by hand."""

import itertools
import math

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
