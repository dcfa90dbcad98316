"""The float full enumeration of the grasp wrench set against Qhull.

Oracle: scipy's Qhull over the explicit Minkowski sum (tests/oracle.py). The
float enumeration may give up on near-degenerate sums with NumericalError
(a typed, loud failure); what it must never do is return a wrong volume.

Qhull's own volume is not always right on these sums: where it merges
nearly coplanar facets widely, the merged facets are not flat, and its
volume can be off by 6e-4 (tests/data/grasps/regression/qhull_wide_merge.json,
where tgq's exact enumeration agrees with tgq's float one to 1e-13). Such a
draw shows itself by Qhull's volume disagreeing with the cone sum over its
own triangulated facets. Qhull on the joggled input (QJ) is then a second
reading, but not a better one: on qhull_joggle_off.json Qhull's volume is
the exact one to 3e-13 while QJ's is 1.2e-3 off. So when Qhull is unsure of
itself, tgq must agree with one of the two readings: Qhull's to 1e-8 or
QJ's to 1e-4 (which still catches the 7e-4 of the fold bug this test
found). Both fixtures pin tgq's float volume to the exact one.
"""
import json
import math
from fractions import Fraction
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
    readings = qhull_volumes(ref)
    assert any(ws.volume == pytest.approx(v, rel=rel) for v, rel in readings), (ws.volume, readings)
    assert len(ws.offsets) > 0


def qhull_volumes(ref):
    """Qhull's readings of the sum's volume, each with the relative accuracy to expect of it:
    its volume alone when that agrees with the cone sum over its own triangulated facets, else
    its volume and the joggled (QJ) one."""
    hull = ref["hull"]
    centre = hull.points[hull.vertices].mean(axis=0)
    cones = np.abs(np.linalg.det(hull.points[hull.simplices] - centre)).sum() / math.factorial(6)
    # Measured: where Qhull's volume is right the two agree to 2e-8; on the
    # wide-merge fixture they differed by 2e-2.
    if cones == pytest.approx(hull.volume, rel=1e-6):
        return [(hull.volume, 1e-8)]
    # Qhull raises the joggle until the hull is simplicial; measured 3e-8
    # and 6e-6 off the exact volume, but 1.2e-3 on qhull_joggle_off.json.
    joggled = ConvexHull(oracle.minkowski_sum(ref["wrench_sets"]), qhull_options="QJ")
    return [(hull.volume, 1e-8), (joggled.volume, 1e-4)]


@pytest.mark.parametrize("name,exact,float_rel", [
    # the volume of tgq's exact enumeration (minutes, so not run here); tgq
    # float within 1e-13 of it
    ("qhull_wide_merge.json", 62119802.44980236, 1e-12),
    # tgq exact: 184 s, 434 facets (float: 442, within 1.9e-12); Qhull Qx Q12
    # 9628712.505857961, QJ 9640115.97
    ("qhull_joggle_off.json", 9628712.5058603548, 1e-11),
])
def test_pinned_sums_oracle_and_tgq_give_the_exact_volume(name, exact, float_rel):
    # On qhull_wide_merge.json one scipy build's Qhull "Qx Q12" gives 62081878.787
    # (6e-4 off), its triangulated cone sum 63434490.6 and QJ 62119804.16;
    # with scipy 1.17.1 and numpy 2.4.6 Qx Q12 gives 62119802.449803.
    # Which reading is off depends on the build, so what is asserted is that
    # one of the oracle's readings is the exact volume to its stated
    # accuracy, and tgq's float volume is too.
    with open(DATA / name) as f:
        d = json.load(f)
    readings = qhull_volumes(oracle.evaluate(d))
    assert any(v == pytest.approx(exact, rel=rel) for v, rel in readings), readings
    assert tgq.grasp_wrench_set(tgq.parse_grasp(json.dumps(d), "json")).volume == pytest.approx(exact, rel=float_rel)


# Certified mode: the float enumeration proved on the exact contact sets, then
# facets, quality and volume computed exactly from the proof (enumeration_certificate.hpp).
PAPER = Path(__file__).parent / "data" / "grasps" / "paper"


def test_certified_enumeration_of_the_n1_baseline_is_the_exact_one():
    # Regression guard against tgq's own exact enumeration (run once: 89.7 s, 60 facets, volume
    # 39470533.20858718); the quality against tgq's exact quality, a different code path (the
    # expanding iteration and its certificate, not the enumeration); the volume against Qhull.
    g = tgq.read_grasp(PAPER / "N+1_2finger.json")
    w = tgq.grasp_wrench_set(g, certified=True)
    assert (w.arithmetic, w.certificate) == ("certified", "verified")
    assert len(w.offsets) == 60
    assert w.volume == 39470533.20858718
    assert float(Fraction(w.volume_exact)) == w.volume
    assert Fraction(w.quality_squared_exact) == tgq.quality(g, exact=True).quality_squared_exact
    assert w.volume == pytest.approx(39470533.208586894, rel=1e-9)  # Qhull (the C++ test's oracle)
    assert w.float_volume == pytest.approx(w.volume, rel=1e-12)
    assert np.allclose(np.linalg.norm(w.normals, axis=1), 1.0)


@pytest.mark.parametrize("name,volume,facets", [
    # tgq's exact enumeration (196 s; 151 facets); float gets it to 1e-13
    ("qhull_wide_merge.json", 62119802.44980236, 151),
    # tgq's exact enumeration (184 s; 434 facets, float splits 8 of them: 442)
    ("qhull_joggle_off.json", 9628712.5058603548, 434),
])
def test_certified_enumeration_gives_the_exact_volume_on_the_pinned_sums(name, volume, facets):
    w = tgq.grasp_wrench_set(tgq.read_grasp(DATA / name), certified=True)
    assert w.certificate == "verified"
    assert w.volume == pytest.approx(volume, rel=1e-15)
    assert len(w.offsets) == facets


def _small_cdd_cases():
    import json as _json
    index = _json.loads((Path(__file__).parent / "data" / "cdd" / "index.json").read_text())
    # coplanar_0 (160 points) also agrees (measured once: 138 facets, volume and q^2 equal) but
    # cdd takes 4 min on it; boundary_2 (117 points, the origin on the boundary) about 20 s.
    names = ("boundary_2",)
    return [c for c in index["cases"] if c["name"] in names]


@pytest.mark.parametrize("case", _small_cdd_cases(), ids=lambda c: c["name"])
def test_certified_enumeration_equals_cdd(case):
    # Independent oracle: cddlib's exact H-representation of the explicit sum (cdd.gmp) and an
    # exact pulling triangulation of it in Fractions (tests/cdd_exact.py::volume), from tgq's
    # exact contact wrenches: the same facets, q^2 and volume, as rationals.
    pytest.importorskip("cdd.gmp")
    import itertools

    import cdd_exact

    g = tgq.read_grasp(Path(__file__).parent / "data" / case["file"])
    sets = [[tuple(r) for r in tgq.contact_wrenches(g, c, exact=True)] for c in range(len(g.contacts))]
    points = {tuple(sum(x) for x in zip(*combo)) for combo in itertools.product(*sets)}
    w = tgq.grasp_wrench_set(g, certified=True)
    assert w.certificate in ("verified", "corrected")
    facets, equations = cdd_exact._facets(sorted(points))
    assert not equations and len(w.offsets) == len(facets)
    assert Fraction(w.volume_exact) == cdd_exact.volume(points, facets)
    assert Fraction(w.quality_squared_exact) == Fraction(case["quality_squared_exact"])


def test_the_result_is_a_documented_dataclass_with_strict_json():
    """tgq.grasp_wrench_set returns tgq.GraspWrenchSet (not the core's object): numpy arrays
    of the documented shapes, Fractions for the exact numbers, and a to_dict() that a strict
    parser reads back (regression guard against the core's own fields)."""
    import dataclasses

    import strict_json
    from tgq import _core

    import tgq.paper

    g = tgq.paper.baseline("N+1", 2, cone_edges=3, friction=0.2)  # small: about 1 s
    w = tgq.grasp_wrench_set(g, certified=True)
    core = _core.grasp_wrench_set(g, "float", True)
    assert isinstance(w, tgq.GraspWrenchSet) and dataclasses.is_dataclass(w)
    assert w.vertices.shape == (len(np.asarray(core.vertices)), 6) and w.normals.shape == (len(w.offsets), 6)
    assert w.quality == core.quality and w.volume == core.volume and w.certificate == core.certificate
    assert isinstance(w.quality_squared_exact, Fraction) and isinstance(w.volume_exact, Fraction)
    d = strict_json.loads(json.dumps(w.to_dict()))
    assert Fraction(d["quality_squared_exact"]) == w.quality_squared_exact
    assert len(d["normals"]) == len(d["offsets"]) == len(d["facet_vertices"])
