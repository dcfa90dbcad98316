"""tgq's whole-hand (tgq-grasp/2) qualities against independent oracles, and physical invariants.

Oracles, neither sharing code with tgq:
- HiGHS via scipy (``oracle.hand_quality``, tests/oracle.py): one scipy HiGHS LP per support
  query over all contacts and tendons, and an expanding scipy Qhull inner hull; it brackets the
  float quality from both sides (lower: the inner hull's ball, upper: the least support value
  found).
- cdd via pycddlib (``cdd_exact.hand_quality_squared``, tests/cdd_exact.py): cddlib in GMP
  rationals, the polytope of (edge weights, torsions, tensions) in H-form from the once-rounded
  inputs, its vertices, their wrench images and the facets of their hull; the exact least
  squared facet distance.

The invariants (hypothesis, tgq against tgq, so regression guards of physics rather than
oracles): a shared tendon never beats two private copies of it, one contact more never
lowers the quality, nor does welding a wrist rigid; rigid motions of the whole grasp and
relabelling fingers, contacts and tendons leave it unchanged.

Every grasp goes to tgq as a file: the dict is written as JSON and read by ``tgq.read_grasp``.
"""
from __future__ import annotations

import itertools
import json
import math
from fractions import Fraction

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import cdd_exact
import oracle
import tgq
from strategies import (drop_contact, exact_hand_dicts, examples, hand_relabellings, is_coupled, move_hand,
                        privatize_tendon, rigid_motions, variables_bounded, weld_wrist, whole_hand_dicts)

HAND = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                                      HealthCheck.data_too_large])
REL = 1e-9  # float agreement: tgq's LP and the oracle's each hold about 1e-10 relative


def _numbers(r):
    """(float quality, exact q^2 or None) of a tgq result: the one place that names them."""
    return r.quality, r.quality_squared_exact


@pytest.fixture(scope="module")
def grasp_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("whole_hand")


_written = itertools.count()


def _quality(d, directory, **kw):
    """tgq's result for a grasp dict, read from a JSON file as a user's would be. Where float
    says it cannot decide (NumericalError: a thin binding facet on a near-degenerate set), the
    answer a user is pointed to, certified=True, is the one checked."""
    path = directory / f"grasp_{next(_written)}.json"
    path.write_text(json.dumps(d))
    g = tgq.read_grasp(path)
    try:
        return tgq.quality(g, **kw)
    except tgq.NumericalError as e:
        assert not kw and "certified=True" in str(e), str(e)
        return tgq.quality(g, certified=True)


def _value(d, directory, **kw):
    return _numbers(_quality(d, directory, **kw))[0]


def _slack(*values):
    finite = [abs(v) for v in values if math.isfinite(v)]
    return REL * max([1.0] + finite)


def _in_bracket(value, r):
    if r["kind"] == "inf":
        return value == math.inf
    s = _slack(r["upper"])
    return r["lower"] - s <= value <= r["upper"] + s


def _not_above(a, b):
    """a <= b up to the float tolerance (either may be +inf)."""
    return b == math.inf or a <= b + _slack(a, b)


def _same(a, b):
    return (a == b == math.inf) or (math.isfinite(a) and math.isfinite(b) and abs(a - b) <= _slack(a, b))


def _show(grasp):
    return json.dumps(grasp)


coupled_hands = whole_hand_dicts().filter(is_coupled)


@settings(HAND, max_examples=examples(30))
@given(coupled_hands)
def test_float_quality_lies_in_the_highs_oracle_bracket(grasp_dir, grasp):
    """Oracle: HiGHS via scipy (oracle.hand_quality, support LPs and a Qhull inner hull) on random
    coupled /2 grasps: tgq's quality lies in the oracle's two-sided bracket, force closure
    follows it, +inf exactly when the oracle's rays span wrench space, and boundedness and
    every recession direction tgq reports hold for the oracle's polyhedron."""
    r = oracle.hand_quality(grasp)
    res = _quality(grasp, grasp_dir)
    q = _numbers(res)[0]
    assert _in_bracket(q, r), (q, r["kind"], r["lower"], r["upper"], _show(grasp))
    if r["lower"] > _slack(r["upper"]):
        assert res.force_closure, _show(grasp)
    if r["upper"] <= 0.0:
        assert not res.force_closure, _show(grasp)
    if r["rays"]:
        assert not res.bounded, _show(grasp)
    if variables_bounded(grasp):
        assert res.bounded, _show(grasp)
    for direction in res.recession_directions:
        assert oracle.recession_residual(grasp, direction) <= 1e-7, (list(direction), _show(grasp))


@settings(HAND, max_examples=examples(10))
@given(exact_hand_dicts())
def test_exact_quality_squared_equals_cdd(grasp_dir, grasp):
    """Oracle: cdd via pycddlib (cdd_exact.hand_quality_squared, GMP rationals): tgq's exact q^2
    of a small bounded coupled /2 grasp equals cdd's as a rational, from the same once-rounded
    inputs (exact_hand_dicts makes them exact in any order of operations)."""
    ref = cdd_exact.hand_quality_squared(grasp)
    res = _quality(grasp, grasp_dir, exact=True)
    q2 = _numbers(res)[1]
    assert Fraction(q2 or 0) == ref["q2"], (cdd_exact.ratio(q2 or 0), cdd_exact.ratio(ref["q2"]), _show(grasp))
    assert res.force_closure == (ref["kind"] == "positive"), _show(grasp)
    assert res.bounded, _show(grasp)


@settings(HAND, max_examples=examples(5))
@given(whole_hand_dicts(shared=True, min_fingers=2))
def test_a_shared_tendon_never_beats_two_private_copies(grasp_dir, grasp):
    """Physics (tgq against tgq): one tension for several fingers is a constraint the private
    copies do not have."""
    assume("tendons" in grasp)
    name = grasp["tendons"][0]["name"]
    assert _not_above(_value(grasp, grasp_dir), _value(privatize_tendon(grasp, name), grasp_dir)), _show(grasp)


@settings(HAND, max_examples=examples(5))
@given(whole_hand_dicts(min_fingers=2), st.data())
def test_one_contact_more_never_lowers_the_quality(grasp_dir, grasp, data):
    """Physics (tgq against tgq): a contact can always exert zero force."""
    assume(len(grasp["contacts"]) >= 2)
    i = data.draw(st.integers(0, len(grasp["contacts"]) - 1))
    assert _not_above(_value(drop_contact(grasp, i), grasp_dir), _value(grasp, grasp_dir)), (i, _show(grasp))


@settings(HAND, max_examples=examples(5))
@given(whole_hand_dicts(wrist=True))
def test_welding_the_wrist_never_lowers_the_quality(grasp_dir, grasp):
    """Physics (tgq against tgq): a welded wrist drops the wrist's balance equations and
    nothing else."""
    assert _not_above(_value(grasp, grasp_dir), _value(weld_wrist(grasp), grasp_dir)), _show(grasp)


@settings(HAND, max_examples=examples(5))
@given(whole_hand_dicts(), rigid_motions())
def test_rigid_motions_leave_the_quality_unchanged(grasp_dir, grasp, motion):
    """Physics (tgq against tgq): moving the whole grasp moves its wrench set rigidly."""
    assert _same(_value(grasp, grasp_dir), _value(move_hand(grasp, *motion), grasp_dir)), _show(grasp)


@settings(HAND, max_examples=examples(5))
@given(whole_hand_dicts().flatmap(lambda g: st.tuples(st.just(g), hand_relabellings(g))))
def test_relabelling_leaves_the_quality_unchanged(grasp_dir, pair):
    """Physics (tgq against tgq): names and orders of fingers, contacts and tendons carry no
    meaning."""
    grasp, relabelled = pair
    assert _same(_value(grasp, grasp_dir), _value(relabelled, grasp_dir)), (_show(grasp), _show(relabelled))


@pytest.mark.parametrize("transform", ["privatize", "drop", "weld", "move", "relabel"])
def test_the_transformations_act_as_stated_on_the_highs_oracle(transform):
    """The transformations above as HiGHS via scipy (oracle.hand_quality) sees them, so that a
    failure above is tgq's, not the transformation's (this one runs without tgq's /2)."""

    @settings(HAND, max_examples=2)
    @given(whole_hand_dicts(min_fingers=2, max_fingers=3, wrist=True, shared=True, palm=False), st.data())
    def check(grasp, data):
        q = oracle.hand_quality(grasp)["upper"]
        if transform == "privatize":
            assert _not_above(q, oracle.hand_quality(privatize_tendon(grasp, grasp["tendons"][0]["name"]))["upper"])
        elif transform == "drop":
            assume(len(grasp["contacts"]) >= 2)
            assert _not_above(oracle.hand_quality(drop_contact(grasp, 0))["upper"], q)
        elif transform == "weld":
            assert _not_above(q, oracle.hand_quality(weld_wrist(grasp))["upper"])
        elif transform == "move":
            assert _same(q, oracle.hand_quality(move_hand(grasp, *data.draw(rigid_motions())))["upper"])
        else:
            assert _same(q, oracle.hand_quality(data.draw(hand_relabellings(grasp)))["upper"])

    check()


@settings(HAND, max_examples=examples(10))
@given(whole_hand_dicts())
def test_the_oracles_once_rounded_inputs_are_tgqs_bits(grasp_dir, grasp):
    """Regression guard of the rounding convention (tgq against the oracles' scalar recipe,
    not an oracle): every contact's object-frame point and its Jacobian over the hand's joints
    (tgq.hand_kinematics) and every friction pyramid (tgq.friction_cone) are bit for bit the
    values tests/oracle.py computes, which cdd_exact takes as its exact input."""
    import numpy as np

    path = grasp_dir / f"grasp_{next(_written)}.json"
    path.write_text(json.dumps(grasp))
    g = tgq.read_grasp(path)
    kin = tgq.hand_kinematics(g)
    frames = oracle.hand_frames(grasp)
    offsets = list(itertools.accumulate([len(f["dh"]) for f in grasp["fingers"]], initial=0))
    for ci, c in enumerate(grasp["contacts"]):
        point, jac = oracle.contact_kinematics(grasp, ci, frames)
        assert list(point) == list(np.asarray(kin.points[ci]).ravel()), (ci, _show(grasp))
        J = np.asarray(kin.jacobians[ci])
        mine = np.zeros_like(J)
        for h, Jh in jac.items():
            Jh = np.asarray(Jh, dtype=float).reshape(3, -1)
            mine[:, offsets[h]:offsets[h] + Jh.shape[1]] = Jh
        assert np.array_equal(mine, J), (ci, _show(grasp))
        assert np.array_equal(np.asarray(oracle.scalar_cone_edges(c)), np.asarray(tgq.friction_cone(g, ci))), ci
