"""Grasp quality against an independent oracle and analytic facts.

Oracle: scipy's Qhull over the explicit Minkowski sum (tests/oracle.py),
which shares no code with tgq's C++ support-function iteration.
"""
import copy
import json
import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from scipy.spatial import QhullError

import oracle
import strategies
import tgq
import tgq.paper as paper

CASES = [(d, n) for d in paper.DESIGNS for n in paper.FINGER_COUNTS]


def grasp_of(d):
    return tgq.parse_grasp(json.dumps(d), "json")


@pytest.fixture(scope="module")
def oracle_baselines():
    return {c: oracle.evaluate(paper.grasp_dict(*c)) for c in CASES}


@pytest.mark.parametrize("case", CASES)
def test_baseline_matches_oracle_and_set_sizes(case, oracle_baselines):
    ref = oracle_baselines[case]
    r = tgq.quality(paper.baseline(*case))
    assert r.force_closure
    assert r.quality == pytest.approx(ref["quality"], rel=1e-9)
    sizes = [(c["fingertip_vertices"], c["object_vertices"]) for c in r.contacts]
    assert sizes == [tuple(c) if not isinstance(c, dict) else (c["fingertip_vertices"], c["object_vertices"])
                     for c in ref["contacts"]]


@pytest.mark.parametrize("case,target,tol", [(("2N", 3), 8.66, 1e-3), (("N+1", 3), 5.60, 1e-3),
                                             (("2N", 2), 2.59, 1e-2), (("N+1", 2), 1.71, 1e-2)])
def test_table1(case, target, tol):
    assert tgq.quality(paper.baseline(*case)).quality == pytest.approx(target, rel=tol)


@pytest.mark.parametrize("case", CASES)
def test_exact_equals_float(case):
    g = paper.baseline(*case)
    f = tgq.quality(g)
    e = tgq.quality(g, exact=True)
    assert isinstance(e.quality_squared_exact, Fraction)
    assert e.quality == pytest.approx(f.quality, rel=1e-12)
    # value is the correctly rounded square root of value_squared
    assert abs(Fraction(e.quality) ** 2 - e.quality_squared_exact) <= abs(Fraction(np.nextafter(e.quality, 0)) ** 2 - e.quality_squared_exact)


@pytest.mark.parametrize("case", CASES)
def test_certified_verifies_the_float_answer_on_the_baselines(case):
    g = paper.baseline(*case)
    r = tgq.quality(g, certified=True)
    # The float answer itself is proven, not recomputed (a float/exact tie
    # the float run cannot resolve would show up here as "corrected").
    assert r.certificate == "verified"
    assert r.exact_route == "certificate"
    assert r.float_quality == tgq.quality(g).quality
    assert r.quality_squared_exact == tgq.quality(g, exact=True).quality_squared_exact


@pytest.mark.parametrize("kwargs,got", [({}, "float arithmetic"), ({"certified": True}, "certified mode"),
                                        ({"exact": True, "certified": True}, "certified mode")])
def test_exact_search_outside_exact_mode_is_refused(kwargs, got):
    with pytest.raises(tgq.InvalidInputError, match=f"exact_search.*{got}"):
        tgq.quality(paper.baseline("N+1", 2), exact_search=True, **kwargs)


@pytest.mark.parametrize("case", [("N+1", 2), ("2N", 2)])
def test_exact_certificate_equals_exact_search(case):
    """Differential test; oracle: the expanding iteration decided step by step in rationals."""
    g = paper.baseline(*case)
    fast = tgq.quality(g, exact=True)
    slow = tgq.quality(g, exact=True, exact_search=True)
    assert (fast.exact_route, slow.exact_route) == ("certificate", "search")
    assert fast.quality_squared_exact == slow.quality_squared_exact
    assert fast.quality == slow.quality and fast.force_closure == slow.force_closure


def test_full_wrench_set_agrees_with_iteration():
    g = paper.baseline("N+1", 2)
    ws = tgq.grasp_wrench_set(g)
    q = tgq.quality(g).quality
    assert ws.force_closure
    assert ws.quality == pytest.approx(q, rel=1e-9)
    assert np.allclose(np.linalg.norm(ws.normals, axis=1), 1.0)
    # every vertex lies inside every facet's halfspace
    assert (ws.vertices @ ws.normals.T - ws.offsets <= 1e-9 * np.abs(ws.vertices).max()).all()
    assert ws.volume > 0


def test_quality_scales_linearly_with_tensions():
    base = paper.grasp_dict("N+1", 2)
    scaled = copy.deepcopy(base)
    for f in scaled["fingers"]:
        f["max_tensions"] = [3.0 * t for t in f["max_tensions"]]
    assert tgq.quality(grasp_of(scaled)).quality == pytest.approx(3.0 * tgq.quality(grasp_of(base)).quality, rel=1e-9)


def test_two_hard_antipodal_contacts_have_zero_quality():
    d = paper.grasp_dict("2N", 2)
    for c in d["contacts"]:
        c.pop("torsional_friction", None)
    r = tgq.quality(grasp_of(d))
    assert r.quality == 0.0 and not r.force_closure
    e = tgq.quality(grasp_of(d), exact=True)
    assert e.quality == 0.0 and not e.force_closure


def test_rigid_motion_invariance():
    d = paper.grasp_dict("N+1", 3)
    c = np.cos(0.7)
    s = np.sin(0.7)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    moved = strategies.apply_rigid_motion(d, R, np.array([0.1, -0.2, 0.3]))
    assert tgq.quality(grasp_of(moved)).quality == pytest.approx(tgq.quality(grasp_of(d)).quality, rel=1e-9)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(strategies.grasp_dicts())
def test_random_grasps_match_oracle(d):
    r = tgq.quality(grasp_of(d))
    try:
        ref = oracle.evaluate(d)
    except QhullError:
        # Qhull itself gives up on some of these near-degenerate sums (QH6271
        # "wide merge", even with Q12); the exact path is the oracle then.
        e = tgq.quality(grasp_of(d), exact=True)
        assert r.force_closure == e.force_closure
        assert r.quality == pytest.approx(e.quality, rel=1e-9, abs=1e-9)
        return
    assert r.force_closure == ref["force_closure"] or abs(ref["quality"]) < 1e-9
    assert r.quality == pytest.approx(ref["quality"], rel=1e-9, abs=1e-9)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(strategies.degenerate_grasp_dicts())
def test_degenerate_grasps_give_zero(case):
    kind, d = case
    r = tgq.quality(grasp_of(d))
    assert r.quality == 0.0 and not r.force_closure, kind


@pytest.mark.parametrize("case", [c for c in CASES if c[1] == 2])
def test_monte_carlo_designs_match_oracle(case):
    """Perturbed designs (the paper's +-20 % sampling) move vertices off the
    symmetric positions; float sets must still match the oracle's sizes."""
    from tgq.paper import montecarlo

    for i in range(3):
        d = paper.grasp_dict(*case, montecarlo.sample_design(*case, i, seed=2012))
        ref = oracle.evaluate(d)
        r = tgq.quality(grasp_of(d))
        assert r.quality == pytest.approx(ref["quality"], rel=1e-9)
        assert [c["fingertip_vertices"] for c in r.contacts] == [c["fingertip_vertices"] for c in ref["contacts"]]
        assert [c["object_vertices"] for c in r.contacts] == [c["object_vertices"] for c in ref["contacts"]]


def test_thin_binding_facet_float_is_accurate_or_refuses():
    # The N+1 two-finger baseline with fingers[0].dh[2][1] = 1e-9: the float iteration's
    # binding simplex has condition 7e10 (six points nearly in a 4-flat) and its tilted normal
    # puts the distance at 1.721412786792 (-1.9e-8 relative) while Hull6's widened tolerance
    # still calls it supporting; certified mode says "verified" because the facet is right.
    # So the float answer is read off the plane fitted through the whole facet, or, where a
    # simplex within float error of the thin facet may be nearer, refused (which of the two
    # turns on the fingertip sets' last bits: at 1e-9 it refuses since the force map solves
    # the pivot joints' rows). Oracle: tgq's exact quality (its own exact path, certified
    # against the exact sets; not an independent tool) -- and the 1e-9 value was confirmed in
    # a numpy refit over the explicit sum.
    d = json.loads((Path(__file__).parent / "data" / "grasps" / "paper" / "N+1_2finger.json").read_text())
    answered = 0
    for twist in (1e-7, 1e-8, 1e-9, 1e-10):
        d["fingers"][0]["dh"][2][1] = twist
        g = grasp_of(d)
        x = tgq.quality(g, exact=True)
        if twist == 1e-9:
            assert x.quality == pytest.approx(1.721412819023, rel=1e-12)
        c = tgq.quality(g, certified=True)
        assert c.quality == x.quality and c.quality_squared_exact == x.quality_squared_exact
        try:
            r = tgq.quality(g)
        except tgq.NumericalError as e:
            assert "certified=True" in str(e)
            assert c.certificate == "corrected" and c.float_quality is None
            continue
        answered += 1
        assert r.force_closure
        assert r.quality == pytest.approx(x.quality, rel=1e-12), (twist, r.quality, x.quality)
        assert r.binding_offset == r.quality
        assert c.certificate == "verified"
        assert c.float_quality == pytest.approx(x.quality, rel=1e-12)
    assert answered >= 3  # measured: all but 1e-9


def test_old_result_names_still_work_with_a_deprecation_warning():
    """value, value_squared and float_value are the deprecated spellings of quality,
    quality_squared_exact and float_quality: the same numbers, each read warning once."""
    g = paper.baseline("N+1", 2)
    r = tgq.quality(g, exact=True)
    c = tgq.quality(g, certified=True)
    for result, old, new in ((r, "value", "quality"), (r, "value_squared", "quality_squared_exact"),
                             (c, "float_value", "float_quality")):
        with pytest.warns(DeprecationWarning, match=rf"QualityResult\.{old} is deprecated; use \.{new}"):
            assert getattr(result, old) == getattr(result, new)
    assert isinstance(r.quality_squared_exact, Fraction) and r.quality > 0


def test_to_dict_writes_every_rational_as_p_over_q():
    """One spelling of an exact rational in every result: "p/q" with q >= 1, integers too,
    in the quality result and the sensitivity result alike."""
    from tgq.result_json import fraction_text, strict

    assert fraction_text(Fraction(3)) == "3/1" and fraction_text(Fraction(-6, 4)) == "-3/2"
    assert fraction_text(None) is None
    assert strict({"a": [Fraction(1, 3), float("nan"), np.float64(2.5), np.int64(2), float("inf")]}) == \
        {"a": ["1/3", None, 2.5, 2, None]}
    g = paper.baseline("N+1", 2)
    q = tgq.quality(g, exact=True).to_dict()["quality_squared_exact"]
    tensions = [p for p in tgq.input_paths(g) if ".max_tensions[" in p]
    s = tgq.sensitivity(g, paths=tensions, exact=True).to_dict()
    assert q == s["quality_squared_exact"] and Fraction(q) > 0 and "/" in q
    exact = [v for entry in s["inputs"].values() for k, v in entry.items() if k.startswith("exact_") and v]
    assert exact and all("/" in v for v in exact)
