"""The LP route of tgq.quality (whole hands, tgq-grasp/2).

Oracles: the sum route (per-contact polytopes summed by the expanding
iteration, no linear program) on the paper's Minkowski-shaped baselines; and
an independent support program solved by HiGHS (scipy.optimize.linprog) on
coupled grasps, built here from the grasp's fields, tgq.hand_kinematics
(itself checked against finite differences in test_kinematics) and
tgq.friction_cone. The binding facet must support the set at the quality's
distance and the ball must lie inside the set along random directions."""

import json
import math
import pathlib

import numpy as np
import pytest
from scipy.optimize import linprog

import tgq
from tgq import paper

DATA = pathlib.Path(__file__).parent / "data" / "grasps"
BASELINES = [(d, f) for d in paper.DESIGNS for f in paper.FINGER_COUNTS]


@pytest.mark.parametrize("design,fingers", BASELINES)
def test_baselines_through_the_lp_agree_with_the_sum(design, fingers):
    g = paper.baseline(design, fingers)
    s, l = tgq.quality(g, route="sum"), tgq.quality(g, route="lp")
    assert (s.route, l.route) == ("sum", "lp") and tgq.quality(g).route == "sum"
    assert l.force_closure == s.force_closure and l.bounded
    assert abs(l.quality - s.quality) <= 1e-12 * s.quality


@pytest.mark.parametrize("design", paper.DESIGNS)
def test_exact_lp_route_equals_the_exact_sum_on_two_finger_baselines(design):
    g = paper.baseline(design, 2)
    e_lp = tgq.quality(g, exact=True, route="lp")
    e_sum = tgq.quality(g, exact=True, route="sum")
    assert e_lp.quality_squared_exact == e_sum.quality_squared_exact
    assert abs(e_lp.quality - tgq.quality(g, route="lp").quality) <= 1e-12 * e_lp.quality


def support_oracle(g):
    """h_W(u) by HiGHS over alpha >= 0 (pyramid edges, doubled at soft contacts) and the
    tensions in their bounds, subject to J^T f = R t at every (coupled) joint coordinate."""
    kin = tgq.hand_kinematics(g)
    rows, offset = 0, []
    for f in g.fingers:
        offset.append(rows)
        rows += f.joints if f.coupling is None else f.coupling.shape[1]

    def coords(fi, v):
        c = g.fingers[fi].coupling
        return np.asarray(v) if c is None else c.T @ np.asarray(v)

    cols, wrenches, bounds = [], [], []
    lam, origin = g.torque_scale, np.asarray(g.torque_origin)
    for ci, c in enumerate(g.contacts):
        n = np.asarray(c.normal) / np.linalg.norm(c.normal)
        d = kin.points[ci] - origin
        for e in tgq.friction_cone(g, ci):
            load = np.zeros(rows)
            for fi, f in enumerate(g.fingers):
                jf = kin.jacobians[ci][:, kin.joint_offset[fi]:kin.joint_offset[fi] + f.joints]
                if f.joints:
                    load[offset[fi]:offset[fi] + len(coords(fi, jf.T @ e))] = coords(fi, jf.T @ e)
            torsion = [lam * c.torsional_friction * (e @ n) * n * s for s in ((1, -1) if c.torsional_friction else (0,))]
            for tau in torsion:
                cols.append(load)
                wrenches.append(np.concatenate([e, lam * np.cross(d, e) + tau]))
                bounds.append((0, None))
    generators = len(cols)

    def tendon(lo, hi, arms):
        col = np.zeros(rows)
        for fi, r in arms:
            col[offset[fi]:offset[fi] + len(coords(fi, r))] = -coords(fi, r)
        cols.append(col)
        bounds.append((lo, hi))

    for fi, f in enumerate(g.fingers):
        ma = f.moment_arms
        if ma.ndim == 2 and ma.shape[0] == f.joints:
            mins = f.min_tensions if f.min_tensions is not None else np.zeros(ma.shape[1])
            for j in range(ma.shape[1]):
                tendon(mins[j], f.max_tensions[j], [(fi, ma[:, j])])
    for t in g.tendons:
        tendon(t.min_tension, t.max_tension,
               [(fi, f.shared_moment_arms[t.name]) for fi, f in enumerate(g.fingers) if t.name in f.shared_moment_arms])
    a = np.array(cols).T
    w = np.array(wrenches)

    def h(u):
        cost = np.zeros(len(cols))
        cost[:generators] = -(w @ u)
        res = linprog(cost, A_eq=a, b_eq=np.zeros(rows), bounds=bounds, method="highs")
        if res.status == 3:
            return math.inf
        assert res.status == 0, res.message
        return -res.fun
    return h


def coupled_hand():
    """valid_two_finger's hand with its thumb's first tendon shared with the index finger,
    a second index contact on link 2 and a soft one on the thumb's link 1."""
    g = tgq.read_grasp(DATA / "valid_two_finger.json")
    fingers = g.fingers
    index, thumb = fingers
    index.shared_moment_arms = {"flexor": [0.004, 0.01, 0.008]}
    thumb.shared_moment_arms = {"flexor": [0.0, 0.009, 0.007]}
    contacts = g.contacts
    extra = tgq.Contact("index", [1, 0.2, 0], friction=0.5, cone_edges=4, link=2, point=[-0.01, 0.004, 0])
    soft = tgq.Contact("thumb", [-1, 0.1, 0], friction=0.4, cone_edges=5, link=1, point=[-0.01, 0, 0.002],
                       torsional_friction=0.004)
    return tgq.Grasp([index, thumb], contacts + [extra, soft], torque_scale=g.torque_scale,
                     torque_origin=g.torque_origin, tendons=[tgq.Tendon("flexor", 30.0, min_tension=0.5)])


def test_coupled_quality_against_highs():
    g = coupled_hand()
    assert g.format_version == 2 and not g.is_minkowski()
    r = tgq.quality(g)
    assert r.route == "lp" and r.force_closure and r.quality > 0
    h = support_oracle(g)
    # The thumb's link-1 contact loads one joint only: along some of its forces no joint
    # resists, and HiGHS finds no finite support along the directions reported.
    assert not r.bounded and r.recession_directions
    for d in r.recession_directions:
        assert h(np.asarray(d)) == math.inf
    # The binding facet supports the set at the quality's distance ...
    assert abs(h(r.binding_normal) - r.quality) <= 1e-9 * r.quality
    # ... and the ball of that radius is inside it along any direction.
    rng = np.random.default_rng(7)
    for _ in range(40):
        u = rng.normal(size=6)
        u /= np.linalg.norm(u)
        assert h(u) >= r.quality * (1 - 1e-9)


def test_whole_hand_file_is_unbounded_and_its_facet_supports():
    g = tgq.read_grasp(DATA / "valid_whole_hand.json")
    r = tgq.quality(g)
    assert r.route == "lp"
    h = support_oracle(g)
    for d in r.recession_directions:  # the set goes on forever along each: no finite support there
        assert h(np.asarray(d)) == math.inf
    if r.force_closure and math.isfinite(r.quality):
        assert abs(h(r.binding_normal) - r.quality) <= 1e-9 * r.quality
    d = r.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["bounded"] == r.bounded


def test_sum_route_refuses_a_coupled_grasp_and_route_is_checked():
    g = coupled_hand()
    with pytest.raises(tgq.InvalidInputError, match=r'^route: expected "auto" or "lp" for a grasp that is not'):
        tgq.quality(g, route="sum")
    with pytest.raises(tgq.InvalidInputError, match=r'^route: expected "auto", "sum" or "lp", got "fast"'):
        tgq.quality(g, route="fast")


def test_infinite_quality_is_written_as_the_string_inf():
    g = tgq.read_grasp(DATA / "valid_two_finger.json")
    palm = tgq.Finger("palm", np.zeros((0, 4)), [], np.zeros((0, 0)), [])
    contacts = []
    for axis in range(3):
        for sgn in (1, -1):
            for off in (1, -1):
                p, n = np.zeros(3), np.zeros(3)
                p[axis], p[(axis + 1) % 3], n[axis] = -0.05 * sgn, 0.02 * off, sgn
                contacts.append(tgq.Contact("palm", n, friction=0.5, cone_edges=4, link=0, point=p))
    box = tgq.Grasp(g.fingers + [palm], contacts, torque_scale=g.torque_scale)
    for exact in (False, True):
        r = tgq.quality(box, exact=exact)
        assert r.quality == math.inf and r.force_closure and not r.bounded
        d = r.to_dict()
        assert d["quality"] == "inf"
        assert json.loads(json.dumps(d, allow_nan=False))["quality"] == "inf"
        if exact:
            assert d["quality_squared_exact"] == "inf"


def test_per_contact_stages_refuse_a_coupled_grasp():
    """No per-contact sets exist for a whole hand: the stages that enumerate them (and the
    grasp wrench set, their sum) raise a typed error rather than answer for another set."""
    g = coupled_hand()
    for call in (lambda: tgq.grasp_wrench_set(g), lambda: tgq.fingertip_force_set(g, 0),
                 lambda: tgq.contact_wrenches(g, 0)):
        with pytest.raises(tgq.InvalidInputError, match=r"^grasp: expected a grasp whose wrench set is a Minkowski sum"):
            call()


def test_power_grasp_example_against_highs():
    """examples/power_grasp: its binding facet supports the set at the quality's distance (HiGHS
    support program) and the ball lies inside along random directions."""
    g = tgq.read_grasp(DATA.parent.parent.parent / "examples" / "power_grasp" / "power_grasp.json")
    assert len(g.contacts) == 9 and len(g.tendons) == 4 and not g.is_minkowski()
    r = tgq.quality(g)
    assert r.route == "lp" and r.force_closure and r.bounded and r.quality > 0
    h = support_oracle(g)
    assert abs(h(r.binding_normal) - r.quality) <= 1e-9 * r.quality
    rng = np.random.default_rng(11)
    for _ in range(30):
        u = rng.normal(size=6)
        assert h(u / np.linalg.norm(u)) >= r.quality * (1 - 1e-9)


def test_a_friction_near_overflow_is_a_typed_refusal_in_float_and_an_answer_certified(tmp_path):
    # valid_whole_hand.json with one friction of 5e301: rounding makes a support program
    # inside the bounding box look unbounded in float. That must be NumericalError naming the
    # way out, never an untyped exception; certified mode answers.
    d = json.loads((DATA / "valid_whole_hand.json").read_text())
    d["contacts"][2]["friction"] = 5e301
    path = tmp_path / "huge_friction.json"
    path.write_text(json.dumps(d))
    g = tgq.read_grasp(path)
    with pytest.raises(tgq.NumericalError, match="certified=True or exact"):
        tgq.quality(g)
    r = tgq.quality(g, certified=True)
    assert r.route == "lp" and r.quality >= 0 and r.quality_squared_exact is not None
