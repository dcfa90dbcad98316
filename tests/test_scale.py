"""Scale invariance and symmetries of the float quality.

The quality is homogeneous of degree 1 in the tensions and independent of the unit of
length, of the order of fingers, contacts and tendons and of the frame: each test below
transforms a grasp one of these ways and checks the float answer against what it must be.
The references are exact statements about the math (q(s T) = s q(T)), checked against tgq's
own float answer at the natural scale and, on the ladder, against its exact answer: a
regression guard for the float path, with the exact path as the independent reference.
The hazard is range: at tensions x 1e+-100 an unscaled float path loses force closure
(quality 0), so every stage works at the unit scale and scales its answer back.
"""
from __future__ import annotations

import json
import math
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import strategies
import tgq

DATA = Path(__file__).parent / "data" / "grasps"
LADDER_GRASPS = sorted((DATA / "paper").glob("*2finger.json"))
EXPONENTS = [-300, -150, -100, -80, -50, 0, 50, 80, 100, 150, 300]
REL = 1e-9
SETTINGS = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                                           HealthCheck.filter_too_much])


def grasp_of(d):
    return tgq.parse_grasp(json.dumps(d))


def quality_or_none(d, **kw):
    """The quality, or None where the float path says it cannot decide (NumericalError)."""
    try:
        return tgq.quality(grasp_of(d), **kw)
    except tgq.NumericalError:
        return None


@pytest.mark.parametrize("path", LADDER_GRASPS, ids=[p.stem for p in LADDER_GRASPS])
def test_tension_ladder_float_equals_exact(path):
    d = json.loads(path.read_text())
    base = tgq.quality(grasp_of(d))
    assert base.force_closure and base.quality > 0
    for e in EXPONENTS:
        s = 10.0 ** e
        g = grasp_of(strategies.scale_tensions(d, s))
        r = tgq.quality(g)
        x = tgq.quality(g, exact=True)
        assert r.force_closure and x.force_closure, e
        assert r.quality == pytest.approx(x.quality, rel=REL), e
        assert r.quality == pytest.approx(s * base.quality, rel=REL), e
        # The sets themselves scale: the same vertex counts at every scale.
        assert r.contacts == base.contacts, e
        # exact: q^2 of the scaled grasp is that of the scaled tensions, as a rational.
        assert x.quality_squared_exact > 0


@pytest.mark.parametrize("path", LADDER_GRASPS[:1], ids=[p.stem for p in LADDER_GRASPS[:1]])
def test_power_of_two_scales_are_bit_for_bit(path):
    """Scaling every tension by 2^j is exact in binary floating point, and the float path
    normalises the tensions by a power of two first: the answer is exactly 2^j times."""
    d = json.loads(path.read_text())
    base = tgq.quality(grasp_of(d))
    for j in (-1000, -333, -64, -1, 1, 7, 64, 333, 1000):
        r = tgq.quality(grasp_of(strategies.scale_tensions(d, math.ldexp(1.0, j))))
        assert r.quality == math.ldexp(base.quality, j), j
        assert r.binding_offset == math.ldexp(base.binding_offset, j), j
        assert list(r.binding_normal) == list(base.binding_normal), j


@pytest.mark.parametrize("path", LADDER_GRASPS, ids=[p.stem for p in LADDER_GRASPS])
def test_length_ladder(path):
    # Lengths in units from 1e-300 m to 1e300 m: the forces do not change. On main the
    # fingertip Jacobian's J J^T left the double range at 1e+-200 and the posture was
    # reported singular.
    d = json.loads(path.read_text())
    base = tgq.quality(grasp_of(d))
    for e in (-300, -200, -100, 100, 200, 300):
        r = tgq.quality(grasp_of(strategies.scale_lengths(d, 10.0 ** e)))
        assert r.force_closure and r.quality == pytest.approx(base.quality, rel=REL), e
        assert r.contacts == base.contacts, e
    for j in (-900, -1, 1, 900):  # a power of two: bit for bit
        assert tgq.quality(grasp_of(strategies.scale_lengths(d, math.ldexp(1.0, j)))).quality == base.quality, j


def test_tied_binding_facets_scale_too():
    # tgq.sensitivity reads every binding facet (QualityOptions::ties); their offsets are
    # quality-sized and must come back at the caller's scale like the quality's own.
    from tgq import _core

    d = json.loads(LADDER_GRASPS[0].read_text())
    base = _core.quality(grasp_of(d), "float", ties=True)
    assert base.ties
    for j in (-500, 3, 500):
        r = _core.quality(grasp_of(strategies.scale_tensions(d, math.ldexp(1.0, j))), "float", ties=True)
        assert [t.offset for t in r.ties] == [math.ldexp(t.offset, j) for t in base.ties], j
        assert [list(t.normal) for t in r.ties] == [list(t.normal) for t in base.ties], j


def test_exact_quality_squared_scales_by_the_square():
    d = json.loads(LADDER_GRASPS[0].read_text())
    q2 = tgq.quality(grasp_of(d), exact=True).quality_squared_exact
    for e in (-150, 3, 150):
        s = Fraction(10) ** e
        x = tgq.quality(grasp_of(strategies.scale_tensions(d, float(s))), exact=True)
        # float(s) is s rounded; the scaled tensions are those rounded products.
        assert x.quality_squared_exact == pytest.approx(q2 * s * s, rel=1e-12)
    c = tgq.quality(grasp_of(strategies.scale_tensions(d, 2.0**-500)), certified=True)
    assert c.certificate == "verified" and c.quality_squared_exact == q2 / 2**1000


def test_zero_quality_stays_zero_at_every_scale():
    # One finger cannot hold anything: the quality is 0 at every scale, not a tiny number.
    d = json.loads(LADDER_GRASPS[0].read_text())
    d["fingers"], d["contacts"] = d["fingers"][:1], d["contacts"][:1]
    for e in (-150, 0, 150):
        r = quality_or_none(strategies.scale_tensions(d, 10.0 ** e))
        assert r is None or (r.quality == 0 and not r.force_closure), e


def test_fingers_of_very_different_strength():
    # Each finger's 3-D sets are built at its own scale: a finger 1e-120 times as strong as
    # the other still gets its own sets (the same vertex counts, scaled). In 6-D it is below
    # the rounding of the strong finger's wrenches, so the quality is right to that absolute
    # accuracy (here it agrees with exact to 1e-12 of the strong finger's scale).
    d = json.loads(LADDER_GRASPS[0].read_text())
    weak = strategies.scale_tensions(dict(d, fingers=d["fingers"][1:]), 1e-120)
    weak = dict(d, fingers=d["fingers"][:1] + weak["fingers"])
    r = tgq.quality(grasp_of(weak))
    assert r.contacts == tgq.quality(grasp_of(d)).contacts
    x = tgq.quality(grasp_of(weak), exact=True)
    assert abs(r.quality - x.quality) <= 1e-12 * max(d["fingers"][0]["max_tensions"])


@settings(SETTINGS, max_examples=strategies.examples(30))
@given(strategies.grasp_dicts(max_sum_points=None), strategies.scale_factors())
def test_float_quality_scales_with_the_tensions(d, s):
    base = quality_or_none(d)
    assume(base is not None)
    r = quality_or_none(strategies.scale_tensions(d, s))
    if r is None:
        return  # the float path may give up, but then it says so
    assert r.force_closure == base.force_closure
    assert r.quality == pytest.approx(s * base.quality, rel=REL, abs=0)


@settings(SETTINGS, max_examples=strategies.examples(30))
@given(strategies.grasp_dicts(max_sum_points=None), strategies.scale_factors(-200, 200))
def test_float_quality_does_not_depend_on_the_unit_of_length(d, s):
    base = quality_or_none(d)
    assume(base is not None)
    try:
        r = tgq.quality(grasp_of(strategies.scale_lengths(d, s)))
    except tgq.NumericalError:
        return
    assert r.force_closure == base.force_closure
    # Forces do not change, but every length is rounded once more: 1e-9 relative of the
    # quality, or of the wrench scale when the quality is (numerically) zero.
    assert r.quality == pytest.approx(base.quality, rel=REL, abs=REL * max(d["fingers"][0]["max_tensions"]))


@settings(SETTINGS, max_examples=strategies.examples(25))
@given(strategies.grasp_dicts(max_sum_points=None), strategies.rigid_motions())
def test_float_quality_is_invariant_under_rigid_motions(d, motion):
    base = quality_or_none(d)
    assume(base is not None)
    r = quality_or_none(strategies.apply_rigid_motion(d, *motion))
    assume(r is not None)
    assert r.force_closure == base.force_closure or abs(base.quality) < 1e-9
    assert r.quality == pytest.approx(base.quality, rel=REL, abs=REL)


@settings(SETTINGS, max_examples=strategies.examples(25))
@given(st.data())
def test_float_quality_ignores_order_names_and_tendon_labels(data):
    d = data.draw(strategies.grasp_dicts(max_sum_points=None))
    finger_order, contact_order, names, orders = data.draw(strategies.grasp_relabellings(d))
    base = quality_or_none(d)
    assume(base is not None)
    other = strategies.permute_grasp(strategies.relabel_tendons(d, orders), finger_order, contact_order, names)
    r = quality_or_none(other)
    assume(r is not None)
    assert r.force_closure == base.force_closure or abs(base.quality) < 1e-9
    assert r.quality == pytest.approx(base.quality, rel=REL, abs=REL)
    # Each contact's sets are the same sets: the counts follow the contacts.
    assert [r.contacts[contact_order.index(i)] for i in range(len(contact_order))] == base.contacts


def _vertex_sets_match(float_set, exact_set, rel):
    """Every float vertex within rel (of the set's size) of one exact vertex, and as many of them."""
    exact = [[float(Fraction(x)) for x in v] for v in exact_set.exact_vertices]
    size = max(abs(x) for v in exact for x in v)
    assert len(float_set.vertices) == len(exact)
    for v in float_set.vertices:
        gap = min(max(abs(a - b) for a, b in zip(v, w)) for w in exact)
        assert gap <= rel * size, (gap, size)


@pytest.mark.parametrize("path", LADDER_GRASPS[:1], ids=[p.stem for p in LADDER_GRASPS[:1]])
def test_standalone_fingertip_force_set_ladder(path):
    # tgq.fingertip_force_set called on its own must scale as the pipeline does: the float 3-D
    # hull's triple test is of degree 4 in the forces, and at tensions x 1e80 an unscaled hull
    # of the N+1 set overflows and keeps 8 vertices instead of 17. So it is built at the unit
    # scale, as the pipeline builds it.
    # Oracle: tgq's exact fingertip set of the same scaled grasp (exact rationals, no range).
    d = json.loads(path.read_text())
    for e in range(-300, 301, 25):
        g = grasp_of(strategies.scale_tensions(d, 10.0 ** e))
        for finger in range(len(d["fingers"])):
            try:
                f = tgq.fingertip_force_set(g, finger)
            except tgq.NumericalError:
                continue  # a typed refusal is allowed; a wrong set is not
            _vertex_sets_match(f, tgq.fingertip_force_set(g, finger, exact=True), REL)


def test_standalone_fingertip_force_set_power_of_two_is_bit_for_bit():
    d = json.loads(LADDER_GRASPS[0].read_text())
    base = tgq.fingertip_force_set(grasp_of(d), 0).vertices
    for j in (-900, -266, 266, 900):
        got = tgq.fingertip_force_set(grasp_of(strategies.scale_tensions(d, math.ldexp(1.0, j))), 0).vertices
        assert (got == base * math.ldexp(1.0, j)).all(), j


# Contact inputs. The friction pyramid's edges n + mu (cos t + sin b) are rounded to doubles
# and both arithmetics cut by them; exact rationals have no range, so `exact=True` on the same
# grasp is the oracle for float (and certified must give exactly its value).
FRICTIONS = [1.7e308, 1e300, 0.5, 1e-2, 1e-4, 1e-5, 1e-6, 1e-8, 1e-10, 1e-12, 1e-20, 1e-100, 1e-300, 1e-310, 5e-324]


def _with_contact(d, which, **fields):
    d = json.loads(json.dumps(d))
    d["contacts"][which].update(fields)
    return d


def test_friction_ladder_float_equals_exact_or_raises():
    # The failures guarded against, on the N+1 two-finger grasp: a float cut of the fingertip
    # set that comes out flat (quality 0 without force closure, frictions 1e-10 to 1e-310),
    # pyramid planes that underflow to zero (the friction-0.5 answer at 5e-324), and edges that
    # overflow near the top of the double range.
    d = json.loads(LADDER_GRASPS[0].read_text())
    for mu in FRICTIONS:
        g = grasp_of(_with_contact(d, 0, friction=mu))
        x = tgq.quality(g, exact=True)
        assert x.force_closure and x.quality > 0, mu
        assert all(math.isfinite(v) for v in x.binding_normal), mu
        assert sum(v * v for v in x.binding_normal) == pytest.approx(1.0), mu
        c = tgq.quality(g, certified=True)
        assert c.quality_squared_exact == x.quality_squared_exact, mu
        try:
            r = tgq.quality(g)
        except tgq.NumericalError as err:
            assert "certified=True or exact" in str(err), mu
            continue
        assert r.force_closure, mu
        assert r.quality == pytest.approx(x.quality, rel=REL), mu
    # The ladder must still be answered in float where float resolves it.
    assert tgq.quality(grasp_of(_with_contact(d, 0, friction=1e-4))).force_closure


def test_a_pyramid_below_the_normals_rounding_is_refused_by_both_arithmetics():
    # A normal off the axes: at mu = 1e-20 every edge n + mu u rounds to n, the pyramid's planes
    # are zero and would keep the whole fingertip set (the unbounded-friction answer, 1.707 N).
    # The oracle is the definition: a pyramid of 1 direction is not a cone.
    d = _with_contact(json.loads(LADDER_GRASPS[0].read_text()), 0, normal=[0.1, -1.0, 0.05], friction=1e-20)
    for kw in ({}, {"exact": True}, {"certified": True}):
        with pytest.raises(tgq.NumericalError, match=r"contacts\[0\]\.friction"):
            tgq.quality(grasp_of(d), **kw)


@pytest.mark.parametrize("path", LADDER_GRASPS, ids=[p.stem for p in LADDER_GRASPS])
def test_normal_and_cone_reference_at_any_scale(path):
    # The format asks only for a nonzero normal, so lengths 1e-300 and 1e300 are valid (their
    # squares leave the double range). A direction scaled by a power of two first (exact) is
    # the direction itself: bit for bit.
    d = json.loads(path.read_text())
    base = tgq.quality(grasp_of(d))
    for s in (1e-300, 1e300, 5e-324, 1.7e308, math.ldexp(1.0, -1070), 3.0):
        scaled = json.loads(json.dumps(d))
        for c in scaled["contacts"]:
            # 5e-324 and 1.7e308 (whose entries are 0 or +-1) keep only the sign of each entry.
            c["cone_reference"] = [s * x for x in strategies._default_reference(c)]
            c["normal"] = [x * s for x in c["normal"]]
        r = tgq.quality(grasp_of(scaled))
        assert r.quality == base.quality and r.contacts == base.contacts, s


# Every numeric input of the format, scaled or set to an extreme finite value (subnormals and
# near overflow included): float equals exact (the oracle) to 1e-9 of the quality plus 1e-12 of
# the largest wrench (the documented accuracy, docs/limits.md), or raises a typed error; where
# exact itself raises, float must raise too. Never a silent wrong number, NaN or crash.
def _largest_wrench(g):
    return max(float(abs(tgq.contact_wrenches(g, i, exact=True)).max()) for i in range(len(g.contacts)))


@settings(SETTINGS, max_examples=strategies.examples(30))
@given(strategies.grasp_dicts(max_fingers=2, max_sum_points=400), st.sampled_from(strategies.NUMERIC_INPUTS),
       strategies.extreme_factors(), st.integers(0, 1))
def test_every_numeric_input_at_extreme_scales_float_equals_exact_or_raises(d, field, s, which):
    edited = strategies.scale_numeric_input(d, field, s, which)
    try:
        g = grasp_of(edited)
    except tgq.InvalidInputError:
        return  # e.g. a tension or length that overflowed to inf: refused, naming the field
    try:
        x = tgq.quality(g, exact=True)
    except tgq.TgqError:
        with pytest.raises(tgq.TgqError):
            tgq.quality(g)
        return
    try:
        r = tgq.quality(g)
    except (tgq.NumericalError, tgq.DegenerateInputError):
        return
    assert math.isfinite(r.quality) and (r.binding_normal is None or all(map(math.isfinite, r.binding_normal)))
    tol = REL * x.quality + 1e-12 * _largest_wrench(g)
    assert abs(r.quality - x.quality) <= tol, (field, s, r.quality, x.quality)
