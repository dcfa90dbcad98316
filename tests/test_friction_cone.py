"""The friction pyramid against its definition in docs/grasp-format.md (cone_reference row)."""
import json
import math

import numpy as np
import pytest

import tgq
import tgq.paper as paper


@pytest.mark.parametrize("k,reference", [(8, None), (5, [0.3, 1.0, -0.2])])
def test_edges_follow_the_formats_formula(k, reference):
    d = paper.grasp_dict("N+1", 3)
    c = d["contacts"][1]
    c["cone_edges"] = k
    if reference is not None:
        c["cone_reference"] = reference
    g = tgq.parse_grasp(json.dumps(d), "json")
    edges = tgq.friction_cone(g, 1)
    n = np.asarray(c["normal"], float)
    n /= np.linalg.norm(n)
    ref = np.asarray(reference if reference is not None else [1.0, 0.0, 0.0])
    if reference is None and abs(np.dot(ref, n)) > 1 - 1e-12:
        ref = np.array([0.0, 1.0, 0.0])
    t = ref - np.dot(ref, n) * n
    t /= np.linalg.norm(t)
    mu = c["friction"]
    expected = [n + mu * (math.cos(2 * math.pi * j / k) * t + math.sin(2 * math.pi * j / k) * np.cross(n, t))
                for j in range(k)]
    assert edges.shape == (k, 3)
    # Directions only: compare the unit vectors, in order.
    unit = edges / np.linalg.norm(edges, axis=1)[:, None]
    want = np.array(expected) / np.linalg.norm(expected, axis=1)[:, None]
    np.testing.assert_allclose(unit, want, atol=1e-12)
