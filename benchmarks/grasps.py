"""Reproducible grasps for benchmarks/quality.py: the paper's four baselines and larger
4-5 contact grasps whose object force sets have 20-60 vertices.

Every random draw comes from ``numpy.random.default_rng`` with a fixed seed, so the same tgq
and numpy build the same grasps. Two families of larger grasps:

- ``paper hand``: copies of the paper's finger (2N or N+1 routing, baseline posture and
  tensions) placed around the 60 mm sphere, one per contact, each turned so that its palmar
  direction points at the centre. More friction-pyramid edges give more object vertices
  (2N: edges + 9, N+1: edges + 3 at this posture);
- ``random hand``: random 4-joint fingers with 6-8 tendons (random DH, posture, moment arms
  and tensions, as tests/data/golden/make_golden.py builds them) and 16-32 pyramid edges,
  redrawn until each contact's object force set has 20-60 vertices.

``memory demo`` is the paper-hand grasp with five contacts of 60 object vertices each
(60^5 = 7.8e8 points in the explicit Minkowski sum).
"""
from __future__ import annotations

import copy
import math

import numpy as np
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

import tgq
import tgq.paper as paper

# Object vertices per contact that the larger grasps must have: the sizes of force sets
# that hands with many tendons give.
MIN_VERTICES, MAX_VERTICES = 20, 60


def baseline_grasps():
    """[(name, grasp dict)] of the paper's four unsimplified baselines."""
    return [(f"{d} {f}-finger", paper.grasp_dict(d, f)) for d in paper.DESIGNS for f in paper.FINGER_COUNTS]


# ----------------------------------------------------------------------------- placement


def _spread(contacts):
    """Outward unit directions: a regular tetrahedron for 4, a triangular bipyramid for 5."""
    if contacts == 4:
        return np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / math.sqrt(3.0)
    if contacts == 5:
        a = 2 * np.pi * np.arange(3) / 3
        return np.vstack([[0, 0, 1], [0, 0, -1], np.column_stack([np.cos(a), np.sin(a), np.zeros(3)])])
    raise ValueError(f"contacts: expected 4 or 5, got {contacts}")


def _directions(rng, contacts, jitter=0.25):
    """The spread arrangement, turned at random and each direction perturbed a little."""
    base = _spread(contacts) @ Rotation.random(random_state=int(rng.integers(2**32))).as_matrix().T
    out = []
    for d in base:
        v = d + jitter * rng.uniform(0, 1) * _unit(rng.normal(size=3))
        out.append(_unit(v))
    return np.array(out)


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _rotation_taking_y_to(u, spin):
    """A rotation M with M @ e_y = u, turned by `spin` about u."""
    u = _unit(u)
    helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = _unit(np.cross(u, helper))
    z = np.cross(x, u)
    M0 = np.column_stack([x, u, z])
    return Rotation.from_rotvec(spin * u).as_matrix() @ M0


def _moved(finger, contact, M, name):
    """Finger and contact entries of a grasp dict turned by the rotation M about the centre."""
    T = np.eye(4)
    T[:3, :3] = M
    f = copy.deepcopy(finger)
    f["name"] = name
    f["base"] = (T @ np.asarray(finger["base"], dtype=float)).tolist()
    c = copy.deepcopy(contact)
    c["finger"] = name
    c["normal"] = (M @ np.asarray(contact["normal"], dtype=float)).tolist()
    c["cone_reference"] = (M @ np.array([1.0, 0.0, 0.0])).tolist()  # the pyramid turns along
    c.pop("torsional_friction", None)  # hard point contacts
    return f, c


def paper_hand_grasp(design, contacts, cone_edges, seed):
    """`contacts` copies of the paper's finger (`design`) around the sphere; cone_edges is one
    number or one per contact."""
    rng = np.random.default_rng(seed)
    edges = [cone_edges] * contacts if np.isscalar(cone_edges) else list(cone_edges)
    top = paper.grasp_dict(design, 2)
    finger, contact = top["fingers"][0], top["contacts"][0]  # the top finger: its frame is the object's
    out = {"format": "tgq-grasp/1", "grasp": dict(top["grasp"]), "fingers": [], "contacts": []}
    for i, u in enumerate(_directions(rng, contacts)):
        M = _rotation_taking_y_to(u, float(rng.uniform(0, 2 * np.pi)))
        f, c = _moved(finger, contact, M, f"f{i}")
        c["cone_edges"] = int(edges[i])
        out["fingers"].append(f)
        out["contacts"].append(c)
    return out


# ----------------------------------------------------------------------------- random hands


def _dh_matrix(a, alpha, d, theta):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1.0]])


def _tip_and_jacobian(dh, posture):
    frames = [np.eye(4)]
    for (a, alpha, d, off), q in zip(dh, posture):
        frames.append(frames[-1] @ _dh_matrix(a, alpha, d, q + off))
    tip = frames[-1][:3, 3]
    return tip, np.column_stack([np.cross(T[:3, 2], tip - T[:3, 3]) for T in frames[:-1]])


def _positively_spanning(R):
    """Tendons reach every joint-torque direction: rank n and a strictly positive null tension."""
    n, ell = R.shape
    if np.linalg.matrix_rank(R) < n:
        return False
    c = np.zeros(ell + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=np.hstack([-np.eye(ell), np.ones((ell, 1))]), b_ub=np.zeros(ell),
                  A_eq=np.hstack([R, np.zeros((n, 1))]), b_eq=np.zeros(n),
                  bounds=[(0, 1)] * ell + [(None, None)], method="highs")
    return res.status == 0 and -res.fun > 1e-6


def _random_finger(rng, name, joints, tendons):
    while True:
        dh = [[float(rng.uniform(0.015, 0.04)), float(rng.choice([0.0, math.pi / 2, -math.pi / 2])), 0.0, 0.0]
              for _ in range(joints)]
        posture = [float(x) for x in rng.uniform(-math.pi / 2, math.pi / 2, joints)]
        tip, J = _tip_and_jacobian(dh, posture)
        s = np.linalg.svd(J, compute_uv=False)
        if s[-1] >= 0.05 * s[0]:
            break
    while True:
        R = rng.choice([-1.0, 1.0], size=(joints, tendons)) * rng.uniform(0.003, 0.01, (joints, tendons))
        if _positively_spanning(R):
            break
    return {"name": name, "dh": dh, "posture": posture, "moment_arms": R.tolist(),
            "max_tensions": [float(x) for x in rng.uniform(50.0, 200.0, tendons)]}, tip


def _object_vertices(grasp):
    g = tgq.parse_grasp(__import__("json").dumps(grasp))
    return [len(np.asarray(tgq.object_force_set(g, i).vertices)) for i in range(len(grasp["contacts"]))]


def random_hand_grasp(contacts, seed, edges=(16, 32), tendons=(6, 8), radius=0.05):
    """`contacts` random 4-joint fingers on a sphere, each redrawn (same seeded stream) until
    its contact's object force set has MIN_VERTICES..MAX_VERTICES vertices."""
    rng = np.random.default_rng(seed)
    out = {"format": "tgq-grasp/1", "grasp": {"torque_origin": [0.0, 0.0, 0.0], "torque_scale": 1.0 / radius},
           "fingers": [], "contacts": []}
    for i, u in enumerate(_directions(rng, contacts)):
        for _ in range(200):
            finger, tip = _random_finger(rng, f"f{i}", 4, int(rng.integers(tendons[0], tendons[1] + 1)))
            rot = Rotation.random(random_state=int(rng.integers(2**32))).as_matrix()
            base = np.eye(4)
            base[:3, :3] = rot
            base[:3, 3] = radius * u - rot @ tip
            finger["base"] = base.tolist()
            contact = {"finger": f"f{i}", "normal": (-u).tolist(), "friction": float(rng.uniform(0.4, 0.8)),
                       "cone_edges": int(rng.integers(edges[0], edges[1] + 1))}
            trial = {**out, "fingers": out["fingers"] + [finger], "contacts": out["contacts"] + [contact]}
            if MIN_VERTICES <= _object_vertices(trial)[-1] <= MAX_VERTICES:
                out = trial
                break
        else:
            raise RuntimeError(f"random_hand_grasp(seed={seed}): no finger with {MIN_VERTICES}-{MAX_VERTICES} vertices")
    return out


MEMORY_DEMO = "memory demo 5x60"


def larger_grasps():
    """[(name, grasp dict)] of the 4-5 contact grasps, smallest explicit sum first."""
    return [
        ("N+1 hand 4c k17", paper_hand_grasp("N+1", 4, 17, seed=1)),
        ("random 4c", random_hand_grasp(4, seed=2, edges=(16, 20))),
        ("2N hand 4c k32", paper_hand_grasp("2N", 4, 32, seed=3)),
        ("random 5c", random_hand_grasp(5, seed=4)),
        ("2N hand 5c k16-32", paper_hand_grasp("2N", 5, [16, 20, 24, 28, 32], seed=5)),
        (MEMORY_DEMO, paper_hand_grasp("2N", 5, 51, seed=6)),
    ]
