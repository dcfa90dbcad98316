"""Finger kinematics: a posture where the coupled Jacobian loses rank is a typed error."""
import json

import pytest

import tgq
import tgq.paper as paper


def test_singular_jacobian_is_a_typed_error_naming_the_posture():
    d = paper.grasp_dict("N+1", 2)
    d["fingers"][0]["posture"] = [0.0, 0.0, 0.0, 0.0]  # straight finger: rank 2
    g = tgq.parse_grasp(json.dumps(d), "json")
    with pytest.raises(tgq.DegenerateInputError, match=r"fingers\[0\]\.posture.*rank"):
        tgq.quality(g)
