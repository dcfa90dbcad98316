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
