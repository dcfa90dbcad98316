"""Contact wrenches against their definition (docs/grasp-format.md, contact_wrenches.hpp):
w = [f; lambda (d x f)] per object-set vertex f, and for a soft contact the two wrenches
[f; lambda (d x f) +- lambda gamma (f . n) n], recomputed here in numpy."""
import numpy as np
import pytest

import tgq
import tgq.paper as paper


@pytest.mark.parametrize("design,fingers", [("N+1", 2), ("2N", 3)])
def test_wrenches_are_the_object_set_mapped(design, fingers):
    g = paper.baseline(design, fingers)
    lam = g.torque_scale
    for c, contact in enumerate(g.contacts):
        f = tgq.object_force_set(g, c).vertices
        d = tgq.finger_kinematics(g.fingers[g.finger_index(contact.finger)]).fingertip - g.torque_origin
        n = contact.normal / np.linalg.norm(contact.normal)
        torque = lam * np.cross(d, f)
        if contact.torsional_friction > 0:
            twist = lam * contact.torsional_friction * (f @ n)[:, None] * n
            expected = np.vstack([np.hstack([f, torque + twist]), np.hstack([f, torque - twist])])
        else:
            expected = np.hstack([f, torque])
        got = tgq.contact_wrenches(g, c)
        scale = np.abs(expected).max()
        assert got.shape == expected.shape
        # The same rows (with multiplicity: a vertex with f . n = 0 gives one wrench twice)
        # in some order.
        def ordered(w):
            w = w / scale
            return w[np.lexsort(np.round(w, 8).T[::-1])]

        np.testing.assert_allclose(ordered(got), ordered(expected), atol=1e-12, err_msg=f"{design} {fingers} {c}")
