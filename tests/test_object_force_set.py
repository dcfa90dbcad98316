"""Object force sets: the fingertip set cut by the friction pyramid (friction_cone)."""
import numpy as np

import tgq
import tgq.paper as paper


def test_object_set_lies_in_the_cone_and_the_fingertip_set():
    g = paper.baseline("N+1", 2)
    tip = tgq.fingertip_force_set(g, 0)
    obj = tgq.object_force_set(g, 0)
    edges = tgq.friction_cone(g, 0)
    normals = np.cross(edges, np.roll(edges, -1, axis=0))
    scale = np.abs(tip.vertices).max()
    assert (obj.vertices @ normals.T >= -1e-9 * scale).all()
    assert (obj.vertices @ tip.normals.T - tip.offsets <= 1e-9 * scale).all()
    assert len(obj.vertices) == 11


def test_cut_through_a_merged_fingertip_face_matches_cdd():
    # Found by a hunt (random grasps from tests/strategies.py, inputs nudged by 1e-10..1e-4):
    # a 23 N fingertip set with a face merged from points coplanar only to 1e-10 of its size,
    # cut down to 0.07 N by a three-edge pyramid. The cone edges meet that merged face's plane,
    # and a cut through the face's own plane comes out 2.2e-8 of its own size inside the exact
    # one (so does tests/oracle.py's Qhull cut). So the hit on such a face comes from the
    # supporting planes through its points, 1.6e-13 from the exact cut. Oracle:
    # tests/cdd_exact.py (pycddlib's exact double description), which tgq's exact cut matches
    # vertex for vertex.
    import json
    from fractions import Fraction
    from pathlib import Path

    import pytest

    pytest.importorskip("cdd.gmp")
    import cdd_exact

    text = (Path(__file__).parent / "data" / "grasps" / "regression" / "cone_cut_merged_face.json").read_text()
    g = tgq.parse_grasp(text, "json")
    expected = cdd_exact.object_vertices(g, 0)
    exact = tgq.object_force_set(g, 0, exact=True)
    assert sorted(tuple(Fraction(x) for x in v) for v in exact.exact_vertices) == sorted(expected)
    want = np.array([[float(x) for x in v] for v in expected])
    got = np.asarray(tgq.object_force_set(g, 0).vertices)
    size = np.abs(want).max()
    assert len(got) == len(want) == 4
    assert max(np.abs(got - v).max(axis=1).min() for v in want) <= 1e-12 * size
    assert max(np.abs(want - v).max(axis=1).min() for v in got) <= 1e-12 * size
