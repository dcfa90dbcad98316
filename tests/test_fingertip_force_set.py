"""Fingertip force sets against hand-derived answers."""
import itertools
import json
from pathlib import Path

import numpy as np
import pytest

import tgq
import tgq.paper as paper


def one_finger_grasp(finger, normal):
    """A grasp document of one finger (its base at the origin) touching with friction 0.5."""
    return {
        "format": "tgq-grasp/1",
        "grasp": {"torque_scale": 1.0},
        "fingers": [dict({"name": "f", "base": np.eye(4).tolist()}, **finger)],
        "contacts": [{"finger": "f", "normal": list(normal), "friction": 0.5}],
    }


def box_finger_grasp(tmax=(10.0, 20.0, 30.0), tmin=(0.0, 0.0, 0.0)):
    """A 3-joint arm (base yaw, shoulder and elbow pitch) at a bent posture,
    one antagonistic tendon pair per joint with arm r. J is square and
    invertible, so the set is the parallelepiped J^-T r [+-tmax_i]."""
    L, r = 0.05, 0.01
    d = one_finger_grasp({
        "dh": [[0, np.pi / 2, 0, 0], [L, 0, 0, 0], [L, 0, 0, 0]],
        "posture": [0.3, 0.7, -1.2],
        "moment_arms": [[r, -r, 0, 0, 0, 0], [0, 0, r, -r, 0, 0], [0, 0, 0, 0, r, -r]],
        "max_tensions": [t for t in tmax for _ in (0, 1)],
        "min_tensions": [t for t in tmin for _ in (0, 1)],
    }, normal=(1, 0, 0))
    return tgq.parse_grasp(json.dumps(d), "json"), L, r


def test_fingertip_set_is_the_predicted_parallelepiped():
    g, L, r = box_finger_grasp()
    kin = tgq.finger_kinematics(g.fingers[0])
    J = kin.jacobian
    tmax = np.array([10.0, 20.0, 30.0])
    # Analytic: f = J^-T R T over the tension box; its vertices are the images
    # of the box corners T_i+ - T_i- = +-tmax_i.
    corners = np.array(list(itertools.product(*[(-t, t) for t in tmax])))
    expected = (np.linalg.inv(J.T) @ (r * corners.T)).T
    for exact in (False, True):
        s = tgq.fingertip_force_set(g, 0, exact=exact)
        assert s.dimension == 3 and len(s.vertices) == 8 and len(s.faces) == 6
        for v in expected:
            assert np.min(np.linalg.norm(s.vertices - v, axis=1)) < 1e-9
        assert all(len(f) == 4 for f in s.faces)


def test_min_tensions_shrink_the_parallelepiped():
    g, L, r = box_finger_grasp(tmin=(5.0, 5.0, 5.0))
    J = tgq.finger_kinematics(g.fingers[0]).jacobian
    # Each pair's net tension T+ - T- now ranges over +-(tmax - tmin).
    half = np.array([10.0, 20.0, 30.0]) - 5.0
    corners = np.array(list(itertools.product(*[(-t, t) for t in half])))
    expected = (np.linalg.inv(J.T) @ (r * corners.T)).T
    s = tgq.fingertip_force_set(g, 0)
    assert len(s.vertices) == 8
    for v in expected:
        assert np.min(np.linalg.norm(s.vertices - v, axis=1)) < 1e-9


def test_faces_are_counter_clockwise_from_outside():
    s = tgq.fingertip_force_set(paper.baseline("2N", 2), 0)
    for face, n in zip(s.faces, s.normals):
        p = s.vertices[face]
        area = sum(np.cross(p[i] - p[0], p[i + 1] - p[0]) for i in range(1, len(p) - 1))
        assert np.dot(area, n) > 0


def nearly_planar_chain_grasp(delta):
    """A 5-joint finger whose first three axes are parallel to within ``delta`` rad (a planar
    flexion chain), the last two twisted out of its plane, 7 tendons: the Jacobian is well
    conditioned (condition about 5), its first three columns are not (about 1 / delta)."""
    d = one_finger_grasp({
        "dh": [[0.04, delta, 0, 0], [0.035, delta, 0, 0], [0.03, 1.2, 0, 0], [0.03, np.pi / 2, 0, 0],
               [0.02, 0.6, 0, 0]],
        "posture": [0.3, 0.5, 0.4, -0.6, 0.2],
        "moment_arms": [[0.010, -0.008, 0.006, 0.004, -0.005, 0.007, -0.003],
                        [0.008, 0.006, -0.007, 0.005, 0.004, -0.006, 0.002],
                        [0.006, -0.004, 0.005, -0.006, 0.003, 0.002, -0.005],
                        [-0.004, 0.005, 0.003, 0.002, -0.006, 0.004, 0.006],
                        [0.003, 0.002, -0.004, -0.003, 0.005, -0.002, 0.004]],
        "max_tensions": [40.0, 35.0, 30.0, 45.0, 25.0, 50.0, 20.0],
    }, normal=(0, 0, 1))
    return d, tgq.parse_grasp(json.dumps(d), "json")


def near_straight_grasp(eps):
    """An abduction joint and four parallel flexion joints, each flexion ``eps`` rad from
    straight, 7 tendons: the Jacobian's condition is about 8 / eps (the finger can barely
    move its tip along its own length)."""
    return one_finger_grasp({
        "dh": [[0, np.pi / 2, 0, 0], [0.045, 0, 0, 0], [0.03, 0, 0, 0], [0.025, 0, 0, 0], [0.02, 0, 0, 0]],
        "posture": [0.2, eps, eps, -eps, eps],
        "moment_arms": [[0.006, -0.006, 0.004, -0.004, 0.0, 0.0, 0.0],
                        [0.010, 0.010, -0.008, -0.008, 0.006, -0.006, 0.005],
                        [0.0, 0.0, 0.007, 0.007, -0.006, 0.006, 0.004],
                        [0.0, 0.0, 0.0, 0.0, 0.005, 0.005, -0.004],
                        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.004]],
        "max_tensions": [40.0, 35.0, 30.0, 45.0, 25.0, 50.0, 20.0],
    }, normal=(0, 0, 1))


def set_and_oracle(d):
    """A one-finger grasp document's float fingertip set, the oracle's vertices
    (tests/oracle.py) and their size."""
    import oracle

    s = tgq.fingertip_force_set(tgq.parse_grasp(json.dumps(d), "json"), 0)
    expected = oracle.fingertip_force_vertices(d["fingers"][0])
    return s, expected, np.abs(expected).max()


def miss(points, targets):
    """The largest distance (max norm) from a target to its nearest point."""
    return max(np.abs(points - v).max(axis=1).min() for v in targets)


def test_near_straight_posture_keeps_the_float_set_accurate():
    # Oracle: tests/oracle.py (numpy), which solves J^T f = tau by SVD least squares. A force
    # map through the normal equations, (J J^T)^-1 J R, squares J's condition: its vertices
    # are 3.6e-10 (eps = 1e-3) and 2e-8 (1e-4) of the set's size off, and at 1e-5 the support
    # program does not converge. tgq solves the pivot joints' rows of J^T f = R T instead,
    # which the 1e-12 bound below holds it to.
    for eps in (1e-3, 1e-4, 1e-5):
        d = near_straight_grasp(eps)
        J = tgq.finger_kinematics(tgq.parse_grasp(json.dumps(d), "json").fingers[0]).joint_jacobian
        assert np.linalg.cond(J) > 1 / eps
        s, expected, size = set_and_oracle(d)
        assert len(s.vertices) == len(expected)
        worst = miss(s.vertices, expected)
        assert worst <= 1e-12 * size, (eps, worst / size)


def regression_finger_set(name):
    """set_and_oracle of tests/data/grasps/regression/<name>.json (one finger)."""
    return set_and_oracle(json.loads((Path(__file__).parent / "data" / "grasps" / "regression" /
                                      f"{name}.json").read_text()))


def test_support_hull_does_not_keep_a_tilted_merged_face():
    # Found by a hunt (random grasps from tests/strategies.py, inputs nudged by 1e-10..1e-4):
    # merged, the support hull's grown triangles can leave a face whose plane its own vertices
    # lie 8.2e-9 of the set's size beyond, against the 3-D tolerance eps = 1e-10; such a set
    # goes to the hull3 rounds, which the eps bound below checks. Oracle: tests/oracle.py's
    # vertices (numpy; 1.5e-15 from tgq's exact ones here).
    s, expected, size = regression_finger_set("support_hull_tilted_face")
    n = np.asarray(s.normals)
    unit = n / np.linalg.norm(n, axis=1)[:, None]
    b = np.asarray(s.offsets) / np.linalg.norm(n, axis=1)
    assert (s.vertices @ unit.T - b).max() <= 1e-10 * size
    assert (expected @ unit.T - b).max() <= 1e-10 * size
    # and every vertex is one of the oracle's
    assert miss(expected, s.vertices) <= 1e-12 * size


def test_support_program_does_not_drift_off_the_balance_rows():
    # Found by the same hunt: a 5-joint, 7-tendon finger whose third tendon has a minimum
    # tension of 3.7e-7 N (its maxima are 60-170 N). A support tableau updated pivot by pivot
    # over a few hundred pivots drifts until its points miss the balance rows by 2.6e-8 of the
    # tension scale, and gives 68 vertices for the exact 40, 2e-8 of its size off them. tgq
    # recomputes a point that drifts from a fresh factorization, so the set has the exact 40
    # vertices to the 1e-12 bound below. Oracle: tests/oracle.py.
    s, expected, size = regression_finger_set("support_lp_tiny_min_tension")
    assert len(s.vertices) == len(expected) == 40
    assert miss(s.vertices, expected) <= 1e-12 * size
    assert miss(expected, s.vertices) <= 1e-12 * size


def test_nearly_parallel_leading_axes_keep_the_float_set_accurate():
    # Oracle: tests/oracle.py (numpy), whose balance rows come from an orthonormal null space
    # of J (SVD). The float set took its null space from the first three independent columns
    # of J, in order: with three nearly parallel axes first, its balance rows inherited their
    # block's condition (1e8 here) and the vertices were off by 1e-8 of the set's size.
    for delta in (1e-6, 1e-8):
        d, g = nearly_planar_chain_grasp(delta)
        J = tgq.finger_kinematics(g.fingers[0]).joint_jacobian
        assert np.linalg.cond(J) < 20 and np.linalg.cond(J[:, :3]) > 0.1 / delta
        s, expected, size = set_and_oracle(d)
        assert len(s.vertices) == len(expected)
        worst = miss(s.vertices, expected)
        assert worst <= 1e-12 * size, (delta, worst / size)



def test_bases_through_nearly_parallel_tendons_fall_back_to_the_exact_set():
    # The first two were found by a hunt (random grasps from tests/strategies.py, inputs nudged by
    # 1e-10..1e-4).
    # In the first, tendons 0 and 1 are nearly parallel in the slice (their 2x2 minor of
    # A = N^T R is 2.5e-10 of the largest): bases through both carry an error of about 2^-52
    # over that, enough for a float set to miss an exact vertex by 1.6e-7 of its size (47 of 48
    # vertices); in the second by 4.8e-10 (23 of 31). A float set whose program (or
    # enumeration) pivots below 1e-6 of its row is therefore the exact set rounded (6.1e-12
    # off, where a cluster of two exact vertices merges, and 1.4e-16). Oracle:
    # tests/cdd_exact.py (pycddlib's exact double description).
    pytest.importorskip("cdd.gmp")
    import cdd_exact

    # The third is made for the enumeration branch (five tendons, 80 candidate bases): tendon
    # 1 is -0.7 times tendon 0 plus 1e-7 of another routing, which puts a float enumeration's
    # points 2.2e-9 of the set's size off; the exact set rounded is 2.1e-16 off.
    for name in ("slice_parallel_tendons", "slice_small_pivot", "enumeration_small_pivot"):
        text = (Path(__file__).parent / "data" / "grasps" / "regression" / f"{name}.json").read_text()
        g = tgq.parse_grasp(text, "json")
        want = np.array([[float(x) for x in v] for v in cdd_exact.fingertip_vertices(g.fingers[0])])
        got = np.asarray(tgq.fingertip_force_set(g, 0).vertices)
        size = np.abs(want).max()
        assert miss(got, want) <= 1e-11 * size, name
        assert miss(want, got) <= 1e-11 * size, name
