"""Fingertip force sets against hand-derived answers."""
import itertools
import json

import numpy as np

import tgq
import tgq.paper as paper


def box_finger_grasp(tmax=(10.0, 20.0, 30.0), tmin=(0.0, 0.0, 0.0)):
    """A 3-joint arm (base yaw, shoulder and elbow pitch) at a bent posture,
    one antagonistic tendon pair per joint with arm r. J is square and
    invertible, so the set is the parallelepiped J^-T r [+-tmax_i]."""
    L, r = 0.05, 0.01
    d = {
        "format": "tgq-grasp/1",
        "grasp": {"torque_scale": 1.0},
        "fingers": [{
            "name": "f",
            "base": np.eye(4).tolist(),
            "dh": [[0, np.pi / 2, 0, 0], [L, 0, 0, 0], [L, 0, 0, 0]],
            "posture": [0.3, 0.7, -1.2],
            "moment_arms": [[r, -r, 0, 0, 0, 0], [0, 0, r, -r, 0, 0], [0, 0, 0, 0, r, -r]],
            "max_tensions": [t for t in tmax for _ in (0, 1)],
            "min_tensions": [t for t in tmin for _ in (0, 1)],
        }],
        "contacts": [{"finger": "f", "normal": [1, 0, 0], "friction": 0.5}],
    }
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
