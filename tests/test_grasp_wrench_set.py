"""The float full enumeration of the grasp wrench set against Qhull.

Oracle: scipy's Qhull over the explicit Minkowski sum (tests/oracle.py). The
float enumeration may give up on near-degenerate sums with NumericalError
(a typed, loud failure); what it must never do is return a wrong volume.

Qhull's own volume is not always right on these sums: where it merges
nearly coplanar facets widely, the merged facets are not flat, and its
volume can be off by 6e-4 (tests/data/grasps/regression/qhull_wide_merge.json,
where tgq's exact enumeration agrees with tgq's float one to 1e-13). Such a
draw shows itself by Qhull's volume disagreeing with the cone sum over its
own triangulated facets; the oracle then is Qhull on the joggled input
(QJ), whose volume is off by the joggle only (to 1e-4, which still catches
the 7e-4 of the fold bug this test found).
"""
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from scipy.spatial import ConvexHull, QhullError

import oracle
import strategies
import tgq

DATA = Path(__file__).parent / "data" / "grasps" / "regression"


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(strategies.grasp_dicts(max_fingers=3))
def test_float_volume_is_qhulls_or_an_error(d):
    grasp = tgq.parse_grasp(json.dumps(d), "json")
    try:
        ref = oracle.evaluate(d)
    except QhullError:
        return  # no oracle for this draw (Qhull's own QH6271 on some sums)
    try:
        ws = tgq.grasp_wrench_set(grasp)
    except tgq.NumericalError:
        return
    if ref["hull"] is None:
        assert ws.volume == 0.0
        return
    volume, rel = qhull_volume(ref)
    assert ws.volume == pytest.approx(volume, rel=rel)
    assert len(ws.offsets) > 0


def qhull_volume(ref):
    """Qhull's volume of the sum and the relative accuracy to expect of it."""
    hull = ref["hull"]
    centre = hull.points[hull.vertices].mean(axis=0)
    cones = np.abs(np.linalg.det(hull.points[hull.simplices] - centre)).sum() / math.factorial(6)
    # Measured: where Qhull's volume is right the two agree to 2e-8; on the
    # wide-merge fixture they differ by 2e-2.
    if cones == pytest.approx(hull.volume, rel=1e-6):
        return hull.volume, 1e-8
    # Qhull raises the joggle until the hull is simplicial; measured 3e-8
    # and 6e-6 off the exact volume.
    joggled = ConvexHull(oracle.minkowski_sum(ref["wrench_sets"]), qhull_options="QJ")
    return joggled.volume, 1e-4


def test_wide_merge_fixture_oracle_and_tgq_give_the_exact_volume():
    # The fixture's numbers, measured in session 4: Qhull "Qx Q12"
    # 62081878.787 (6e-4 off), its triangulated cone sum 63434490.6, QJ
    # 62119804.16, tgq exact 62119802.4498. Whether Qhull's merges go wrong
    # here depends on the build: with scipy 1.17.1 and numpy 2.4.6 (session 5)
    # Qx Q12 gave 62119802.449803. So what is asserted is that the oracle's
    # accepted volume, whichever route it takes, is the exact one to its
    # stated accuracy, and tgq's float volume is too.
    with open(DATA / "qhull_wide_merge.json") as f:
        d = json.load(f)
    ref = oracle.evaluate(d)
    volume, rel = qhull_volume(ref)
    assert volume == pytest.approx(62119802.44980236, rel=rel)
    assert tgq.grasp_wrench_set(tgq.parse_grasp(json.dumps(d), "json")).volume == pytest.approx(62119802.44980236, rel=1e-12)
