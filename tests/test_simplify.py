"""Object-set simplification (the paper's section II-A-4) end to end.

The paper reports under 2 % quality error from simplifying every object
force set to 12 vertices; the conservative variant must bound the
unsimplified quality from below, exactly in exact arithmetic.
"""
from fractions import Fraction

import numpy as np
import pytest

import oracle
import tgq
import tgq.paper as paper

CASES = [(d, n) for d in paper.DESIGNS for n in paper.FINGER_COUNTS]
K = 12


@pytest.fixture(scope="module")
def full():
    return {c: tgq.quality(paper.baseline(*c)).quality for c in CASES}


@pytest.mark.parametrize("case", CASES)
def test_simplified_quality_within_two_percent(case, full):
    r = tgq.quality(paper.baseline(*case), simplify=K)
    assert r.force_closure
    assert all(c["object_vertices"] <= K for c in r.contacts)
    assert abs(r.quality - full[case]) <= 0.02 * full[case]


@pytest.mark.parametrize("case", CASES)
def test_conservative_quality_is_a_lower_bound(case, full):
    r = tgq.quality(paper.baseline(*case), simplify=K, conservative=True)
    assert all(c["object_vertices"] <= K for c in r.contacts)
    # Float rounding only: the sets are contained up to a few ulps.
    assert r.quality <= full[case] * (1 + 1e-12)
    assert r.quality >= 0.9 * full[case]


@pytest.mark.parametrize("case", CASES)
def test_conservative_quality_is_an_exact_lower_bound(case):
    g = paper.baseline(*case)
    e = tgq.quality(g, exact=True)
    c = tgq.quality(g, exact=True, simplify=K, conservative=True)
    assert isinstance(c.quality_squared_exact, Fraction)
    assert c.quality_squared_exact <= e.quality_squared_exact
    assert c.quality_squared_exact > 0


def test_object_set_simplified_to_ten_vertices():
    g = paper.baseline("N+1", 2)
    before = tgq.object_force_set(g, 0)
    after = tgq.object_force_set(g, 0, simplify=10)
    assert before.vertices.shape[0] > 10
    assert after.dimension == 3
    assert after.vertices.shape[0] <= 10
    exact = tgq.object_force_set(g, 0, exact=True, simplify=10, conservative=True)
    assert exact.vertices.shape[0] <= 10
    assert len(exact.exact_vertices) == exact.vertices.shape[0]
    # The public set-level call gives the same set as the stage option.
    again = tgq.simplify_force_set(before, 10)
    assert sorted(map(tuple, np.round(again.vertices, 9))) == sorted(map(tuple, np.round(after.vertices, 9)))


@pytest.mark.parametrize("case", [("2N", 2), ("N+1", 2)])
def test_quality_uses_the_simplified_sets(case):
    """Qhull over the explicit sum of wrenches built (in numpy) from the
    simplified object sets gives the quality tgq reports with simplify."""
    d = paper.grasp_dict(*case)
    g = paper.baseline(*case)
    fingers = {f["name"]: f for f in d["fingers"]}
    lam = oracle.grasp_lambda(d)
    origin = d["grasp"].get("torque_origin", [0.0, 0.0, 0.0])
    sets = []
    for i, c in enumerate(d["contacts"]):
        obj = np.asarray(tgq.object_force_set(g, i, simplify=K).vertices)
        sets.append(oracle.contact_wrenches(obj, oracle.fingertip_position(fingers[c["finger"]]), c["normal"],
                                            origin, lam, c.get("torsional_friction", 0.0)))
    ref, _ = oracle.largest_ball_radius(oracle.minkowski_sum(sets))
    assert tgq.quality(g, simplify=K).quality == pytest.approx(ref, rel=1e-9)


def test_bad_budgets_are_input_errors():
    g = paper.baseline("N+1", 2)
    for k in (0, 3, -1):
        with pytest.raises(tgq.InvalidInputError, match="simplify"):
            tgq.quality(g, simplify=k)
        with pytest.raises(tgq.InvalidInputError, match="simplify"):
            tgq.object_force_set(g, 0, simplify=k)
