"""One-sided derivatives of the quality (tgq.sensitivity).

Oracle: finite differences of tgq.quality itself. The derivatives come from the binding
facets' first-order programs (LP sensitivity), the difference quotients from re-running
the whole float pipeline on perturbed grasps, so the two share no derivative code. The
one-sided quotients are Richardson-extrapolated (2 D(h/2) - D(h)), which removes their
O(h) error, so that kinks (d+ != d-) are checked as sharply as smooth points.
Exact sensitivities (``exact=True``) are checked against the exact quality's own difference
quotients (q^2 is piecewise rational in a rational input, so the quotients of tgq's exact
q^2 converge to the exact derivative at rate h), against Euler's relation for the tensions
(q is homogeneous of degree 1 in them, so its relative derivative along all of them is
exactly 1), and against the float programs (two number types, one implementation: a
consistency check, not an oracle).
Second check, independent of tgq's quality iteration: every reported binding facet is a
supporting hyperplane of the explicit sum of the contact wrench sets at the quality's
distance.
"""
import json
import math
import random
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

import strict_json
import strategies
import tgq
import tgq.paper as paper
from tgq.paper import baselines
from tgq import _core, sensitivities
from tgq.paths import get_path, with_inputs

CASES = [(d, n) for d in paper.DESIGNS for n in paper.FINGER_COUNTS]
DATA = Path(__file__).parent / "data"


def _q(g):
    try:
        return tgq.quality(g).quality
    except tgq.NumericalError:  # near-degenerate perturbed sums: the exact answer
        return tgq.quality(g, certified=True).quality


def _q_exact(g):
    """The correctly rounded quality: on random grasps the float one can be 1e-12 off,
    which a difference step of 1e-5 would turn into a 1e-7 quotient error."""
    return tgq.quality(g, certified=True).quality


def _one_sided(g, path, value, sign, h, q0, q=_q):
    def quotient(step):
        return sign * (q(with_inputs(g, {path: value + sign * step})) - q0) / step
    return 2 * quotient(h / 2) - quotient(h)


def _size(g, path, v):
    """The input's own size, or for a zero input the size of its kind: a difference step
    far below that only measures the float path's rounding (about 1e-10 of q here)."""
    kind = _kind_size(json.loads(g.to_json()), path)
    # A denormal input (hypothesis draws them) is sized by its kind, as tgq sizes it.
    return max(abs(v), 1e-3 * kind) if v != 0 else kind


def _kind_size(data, path):
    finger = data["fingers"][int(path.split("[")[1].split("]")[0])] if path.startswith("fingers") else None
    if "tensions" in path:
        return max(finger["max_tensions"])
    if "moment_arms" in path:
        return max(abs(x) for row in finger["moment_arms"] for x in row)
    if ".dh[" in path and path.endswith(("[0]", "[2]")) or ".base[" in path:
        return max(abs(x) for row in finger["dh"] for x in (row[0], row[2])) or 1e-2
    return 1.0  # angles and the contacts' coefficients


def _check(g, result, paths, rel_step=1e-5, tol=1e-5, q=_q, ties=False):
    """Every derivative of ``paths`` equals its extrapolated one-sided quotient, to ``tol``
    of max(|d|, q / size) (the second term: a zero derivative is compared on the scale of
    the quality's typical derivative).

    ``ties``: tgq counts facets within 1e-10 of the set's size of the binding one as tied,
    so a kink it reports (d_plus != d_minus) can lie a little way off the input's value,
    inside the quotient's step; there the quotient mixes the two slopes and must lie
    between them (a random grasp had its kink 3e-6 of the input away: right quotients
    0.018961, slopes 0.018935 and 0.019032)."""
    q0 = q(g)
    kinks = 0
    for path in paths:
        s = result.inputs[path]
        v = s.value
        size = _size(g, path, v)
        h = rel_step * size
        scale = q0 / size
        kinks += not s.smooth
        for sign, d in ((1, s.d_plus), (-1, s.d_minus)):
            if sign < 0 and ("tensions" in path or "friction" in path) and v - h <= 0:
                continue  # the input cannot go below zero
            fd = _one_sided(g, path, v, sign, h, q0, q)
            slack = tol * max(abs(d), scale)
            if ties and not s.smooth:
                lo, hi = min(s.d_plus, s.d_minus), max(s.d_plus, s.d_minus)
                assert lo - slack <= fd <= hi + slack, (path, sign, s.d_plus, s.d_minus, fd)
                continue
            assert abs(fd - d) <= slack, (path, sign, d, fd)
    return kinks


@pytest.mark.parametrize("case", CASES)
def test_baselines_match_one_sided_differences(case):
    g = paper.baseline(*case)
    r = tgq.sensitivity(g)
    assert r.quality == pytest.approx(tgq.quality(g).quality, rel=1e-15)
    assert set(r.inputs) == set(tgq.input_paths(g))
    kinks = _check(g, r, list(r.inputs))
    # The baselines are symmetric: their binding facets come in mirror pairs, and a change
    # of one finger breaks the tie, so some inputs must have a kink.
    assert len(r.binding_normals) >= 2
    assert kinks > 0


def test_tensions_and_arms_at_the_np1_baseline():
    """Known values at the N+1 two-finger baseline: raising one tendon's maximal tension of one
    finger cannot help (the mirror facet binds), lowering it hurts."""
    g = paper.baseline("N+1", 2)
    r = tgq.sensitivity(g, paths=["fingers[0].max_tensions[0]"])
    s = r.inputs["fingers[0].max_tensions[0]"]
    assert s.d_plus == pytest.approx(0.0, abs=1e-12)
    assert s.d_minus > 1e-3
    assert not s.smooth
    assert s.elasticity_minus == pytest.approx(s.value / r.quality * s.d_minus)


def test_binding_facets_support_the_explicit_sum():
    for case in CASES:
        g = paper.baseline(*case)
        r = tgq.sensitivity(g, paths=[])
        sets = [tgq.contact_wrenches(g, c) for c in range(len(g.contacts))]
        for a in r.binding_normals:
            support = sum(float((w @ a).max()) for w in sets)
            assert support == pytest.approx(r.quality, rel=1e-12), case
        # distinct hyperplanes: no two reported normals are the same facet
        n = r.binding_normals
        for i in range(len(n)):
            for j in range(i):
                assert np.linalg.norm(n[i] - n[j]) > 1e-8


def test_ties_option_leaves_the_quality_alone():
    for case in CASES:
        g = paper.baseline(*case)
        plain = _core.quality(g, "float")
        tied = _core.quality(g, "float", ties=True)
        assert tied.value == plain.value
        assert list(tied.binding.support) == list(plain.binding.support)
        assert len(tied.ties) >= 1 and len(plain.ties) == 0
    with pytest.raises(tgq.InvalidInputError, match="ties"):
        _core.quality(paper.baseline("N+1", 2), "exact", ties=True)


def test_direction_of_a_shared_parameter():
    """The derivative along 'the same input of both fingers' is not the sum of the per-finger
    one-sided values at a kink; the directional derivative is checked against its quotient."""
    g = paper.baseline("N+1", 2)
    r = tgq.sensitivity(g, paths=[])
    direction = {f"fingers[{i}].max_tensions[0]": 1.0 for i in range(2)}
    up, down = r.derivative(direction)
    q0 = _q(g)
    v = 200.0
    for sign, d in ((1, up), (-1, down)):
        def quotient(step):
            return sign * (_q(with_inputs(g, {p: v + sign * step for p in direction})) - q0) / step
        fd = 2 * quotient(1e-3) - quotient(2e-3)
        assert fd == pytest.approx(d, rel=1e-5, abs=1e-9)
    # raising tendon 1 on both fingers does help (the tie is not broken), unlike one finger
    assert up > 1e-3


@settings(max_examples=6, deadline=None, suppress_health_check=list(HealthCheck))
@given(strategies.grasp_dicts(max_sum_points=600), strategies.st.integers(0, 2**31 - 1))
def test_random_grasps_match_one_sided_differences(d, seed):
    g = tgq.parse_grasp(json.dumps(d), "json")
    try:
        r = tgq.sensitivity(g, paths=[])
    except tgq.DegenerateInputError:
        return  # a flat wrench set: nothing to differentiate (tested below)
    except tgq.NumericalError as exc:
        # Documented: on near-degenerate sets the float quality itself can refuse (and
        # names the exact path); the sensitivities start from it.
        assert "exact" in str(exc) or "certified" in str(exc), exc
        return
    paths = random.Random(seed).sample(tgq.input_paths(g), 12)
    try:
        r = tgq.sensitivity(g, paths=paths)
    except tgq.NumericalError as exc:
        # Documented: where the wrench set is degenerate at a binding facet (for example the
        # origin on its boundary, q = 0, no force closure), a first-order program can be
        # infeasible, and the error says so rather than give a derivative.
        assert "degenerate" in str(exc), exc
        return
    if not r.force_closure:
        for s in r.inputs.values():
            assert s.d_minus <= 0.0 <= s.d_plus
        return
    _check(g, r, paths, q=_q_exact, ties=True)


def test_errors_name_the_argument():
    g = paper.baseline("N+1", 2)
    with pytest.raises(tgq.InvalidInputError, match="paths"):
        tgq.sensitivity(g, paths=["fingers[0].nothing[0]"])
    r = tgq.sensitivity(g, paths=[])
    with pytest.raises(tgq.InvalidInputError, match="direction"):
        r.derivative({"fingers[9].posture[0]": 1.0})


def test_flat_wrench_set_is_a_typed_error():
    # One hard contact: the wrench set lies in a 3-D subspace of wrench space.
    data = paper.grasp_dict("N+1", 2)
    data["fingers"] = data["fingers"][:1]
    data["contacts"] = data["contacts"][:1]
    del data["contacts"][0]["torsional_friction"]
    g = tgq.parse_grasp(json.dumps(data), "json")
    with pytest.raises(tgq.DegenerateInputError, match="flat"):
        tgq.sensitivity(g)


def test_paths_round_trip():
    g = paper.baseline("2N", 3)
    data = json.loads(g.to_json())
    for path in tgq.input_paths(g):
        v = get_path(data, path)
        assert math.isfinite(v)
    g2 = with_inputs(g, {"fingers[1].max_tensions[3]": 7.5, "contacts[2].friction": 0.25})
    assert np.asarray(g2.fingers[1].max_tensions)[3] == 7.5
    assert g2.contacts[2].friction == 0.25
    with pytest.raises(tgq.InvalidInputError, match="path"):
        with_inputs(g, {"fingers[0].name": 1.0})


@pytest.mark.parametrize("case", [("N+1", 2), ("2N", 3)])
def test_paper_parameters_match_differences_of_rebuilt_grasps(case):
    """tgq.paper.sensitivity against quotients of grasps rebuilt by grasp_dict (which moves
    every finger's copy and re-places the bases), an independent route to the same change."""
    design, fingers = case
    names = ["link1", "link2", "tension1", "arm1,1", "arm2,3"]
    s = paper.sensitivity(design, fingers, names=[n for n in names if n in paper.parameter_names(design)])
    s.update(_posture_sensitivity(design, fingers))
    q0 = _q(paper.baseline(design, fingers))
    for name, r in s.items():
        v = r["value"]
        h = 1e-5 * abs(v)

        def q_at(x):
            if name.startswith("q"):
                posture = list(paper.BASELINE_POSTURE)
                posture[int(name[1]) - 1] = x
                return _q(paper.baseline(design, fingers, posture=posture))
            return _q(paper.baseline(design, fingers, params={name: x}))

        for sign, d in ((1, r["d_plus"]), (-1, r["d_minus"])):
            def quotient(step):
                return sign * (q_at(v + sign * step) - q0) / step
            fd = 2 * quotient(h / 2) - quotient(h)
            assert abs(fd - d) <= 1e-5 * max(abs(d), q0 / abs(v)), (name, sign, d, fd)
        if name in paper.PAPER_TABLE3 and case == ("N+1", 2):
            # the local elasticity and the paper's regression coefficient agree in sign
            assert math.copysign(1, r["elasticity_plus"]) == math.copysign(1, paper.PAPER_TABLE3[name])


def _posture_sensitivity(design, fingers):
    """The joint angles' one-sided derivatives along the directions PaperDesign uses."""
    g = paper.baseline(design, fingers)
    r = tgq.sensitivity(g, paths=[])
    out = {}
    for name in ("q2", "q3"):
        up, down = r.derivative(baselines.parameter_direction(design, fingers, name, r._model))
        v = paper.BASELINE_POSTURE[int(name[1]) - 1]
        out[name] = {"value": v, "d_plus": up, "d_minus": down,
                     "elasticity_plus": v / r.quality * up, "elasticity_minus": v / r.quality * down}
    return out


# ----------------------------------------------------------------------------- exact

EXACT_PATHS = ["fingers[0].max_tensions[0]", "fingers[1].max_tensions[2]", "fingers[0].moment_arms[0][0]",
               "fingers[1].moment_arms[2][3]", "fingers[1].base[0][3]", "grasp.torque_scale",
               "fingers[0].dh[1][0]"]


def _perturbed_np1():
    """The N+1 two-finger baseline with its symmetry broken by rational factors."""
    data = paper.grasp_dict("N+1", 2)
    for i, f in enumerate(data["fingers"]):
        f["max_tensions"] = [t * (1 + 0.125 * ((i + k) % 3)) for k, t in enumerate(f["max_tensions"])]
        f["moment_arms"][2][3] *= 1.25 if i else 0.75
    return tgq.parse_grasp(json.dumps(data), "json")


def test_exact_sensitivities_equal_the_float_programs():
    # Consistency of the two number types (tgq against tgq), to 1e-12 of max(|d|, q/size),
    # at the baseline with its four tied facets (perturbed designs: below).
    g = paper.baseline("N+1", 2)
    f = tgq.sensitivity(g, paths=EXACT_PATHS)
    e = tgq.sensitivity(g, paths=EXACT_PATHS, exact=True)
    assert e.exact and e.quality_squared_exact == tgq.quality(g, exact=True).quality_squared_exact
    assert len(e.binding_normals) == len(f.binding_normals)
    for p in EXACT_PATHS:
        a, b = e.inputs[p], f.inputs[p]
        scale = max(abs(b.d_plus), abs(b.d_minus), f.quality / _size(g, p, b.value))
        assert abs(a.d_plus - b.d_plus) <= 1e-12 * scale, (p, a.d_plus, b.d_plus)
        assert abs(a.d_minus - b.d_minus) <= 1e-12 * scale, (p, a.d_minus, b.d_minus)
        # Rational inputs get exact values; link lengths reach the exact sets through
        # rounded cosines and do not.
        assert a.exact == (".dh[" not in p)
        if a.exact:
            q2 = e.quality_squared_exact
            assert a.exact_d_squared_plus == 2 * q2 * a.exact_elasticity_plus / Fraction(a.value)
            assert float(a.exact_elasticity_plus) == pytest.approx(a.elasticity_plus, rel=1e-15, abs=1e-300)
        else:
            assert a.exact_elasticity_plus is None


def test_exact_derivatives_of_q2_match_exact_difference_quotients():
    # Oracle: tgq's exact q^2 on rationally perturbed grasps. Where q^2 is rational in the
    # input (one binding facet on each side), (q^2(p + h) - q^2(p)) / h = d(q^2) + O(h).
    g = _perturbed_np1()
    paths = ["fingers[0].max_tensions[0]", "fingers[1].moment_arms[2][3]", "fingers[1].base[0][3]"]
    e = tgq.sensitivity(g, paths=paths, exact=True)
    q2 = e.quality_squared_exact
    for p in paths:
        s = e.inputs[p]
        for sign, d in ((1, s.exact_d_squared_plus), (-1, s.exact_d_squared_minus)):
            h = Fraction(_size(g, p, s.value)) / 2**24
            q2h = tgq.quality(with_inputs(g, {p: float(Fraction(s.value) + sign * h)}), exact=True).quality_squared_exact
            quotient = (q2h - q2) / (sign * h)
            assert abs(quotient - d) <= 1e-5 * max(abs(d), q2 / abs(Fraction(_size(g, p, s.value)))), (p, sign, float(quotient), float(d))


@pytest.mark.parametrize("which", ["baseline", "perturbed"])
def test_exact_relative_derivative_along_all_tensions_is_one(which):
    # Euler: q(s t) = s q(t) for all tensions t (max and min) scaled together, so along
    # the direction t the relative derivative is exactly 1 on both sides.
    g = paper.baseline("N+1", 2) if which == "baseline" else _perturbed_np1()
    e = tgq.sensitivity(g, paths=[], exact=True)
    data = json.loads(g.to_json())
    direction = {p: get_path(data, p) for p in tgq.input_paths(g) if "tensions" in p}
    assert e._model.relative_derivative_exact(direction) == (1, 1)


def test_cli_prints_the_api_values_and_names_bad_patterns(capsys):
    from pathlib import Path

    from tgq import cli

    path = Path(__file__).parent / "data" / "grasps" / "paper" / "N+1_2finger.json"
    assert cli.main(["sensitivity", str(path), "--paths", "fingers[*].max_tensions[0]", "--json"]) == 0
    out = strict_json.loads(capsys.readouterr().out)
    r = tgq.sensitivity(tgq.read_grasp(str(path)), paths=["fingers[0].max_tensions[0]", "fingers[1].max_tensions[0]"])
    assert set(out["inputs"]) == set(r.inputs)
    for p, s in r.inputs.items():
        assert out["inputs"][p]["d_minus"] == s.d_minus and out["inputs"][p]["d_plus"] == s.d_plus
    assert cli.main(["sensitivity", str(path), "--paths", "contacts[0].normal"]) == 2
    assert "--paths" in capsys.readouterr().err
    assert cli.main(["sensitivity", str(path), "--paths", "nothing[*]"]) == 2
    assert "--paths: 'nothing[*]' matches no number" in capsys.readouterr().err


@settings(max_examples=5, deadline=None, suppress_health_check=list(HealthCheck))
@given(strategies.st.sampled_from([("N+1", 2), ("2N", 2)]), strategies.st.integers(0, 2**31 - 1))
def test_perturbed_designs_exact_equals_float(case, seed):
    # Consistency of the two number types (tgq against tgq) on the designs a study
    # evaluates: every tension, moment arm and link length of every finger scaled by its own
    # factor in [0.8, 1.2]. The float programs' faces are slabs 1e-15 of the set's size
    # thick, so 1e-9 of the scale here.
    rng = np.random.default_rng(seed)
    data = paper.grasp_dict(*case)
    for f in data["fingers"]:
        f["max_tensions"] = [t * rng.uniform(0.8, 1.2) for t in f["max_tensions"]]
        f["moment_arms"] = [[r * rng.uniform(0.8, 1.2) for r in row] for row in f["moment_arms"]]
        for row in f["dh"]:
            row[0] *= rng.uniform(0.8, 1.2)
    g = tgq.parse_grasp(json.dumps(data), "json")
    paths = random.Random(seed).sample(tgq.input_paths(g), 5)
    f = tgq.sensitivity(g, paths=paths)
    e = tgq.sensitivity(g, paths=paths, exact=True)
    for p in paths:
        a, b = e.inputs[p], f.inputs[p]
        scale = max(abs(b.d_plus), abs(b.d_minus), f.quality / _size(g, p, b.value))
        assert abs(a.d_plus - b.d_plus) <= 1e-9 * scale and abs(a.d_minus - b.d_minus) <= 1e-9 * scale, (p, a, b)


def test_paper_parameters_exact():
    # The exact elasticities of the shared tension and moment-arm parameters against the float
    # ones (tgq against tgq), and one fact of this baseline: its quality is carried by
    # tendon 1 alone, so it is homogeneous of degree 1 in tension1 and the elasticity is
    # exactly 1 on both sides.
    names = ["link1", "tension1", "tension2", "arm1,1", "arm2,5"]
    f = paper.sensitivity("N+1", 2, names=names)
    e = paper.sensitivity("N+1", 2, names=names, exact=True)
    assert "exact_elasticity_plus" not in e["link1"]
    assert e["tension1"]["exact_elasticity_plus"] == e["tension1"]["exact_elasticity_minus"] == 1
    for n in names[1:]:
        for side in ("plus", "minus"):
            exact = e[n][f"exact_elasticity_{side}"]
            assert isinstance(exact, Fraction)
            assert float(exact) == pytest.approx(f[n][f"elasticity_{side}"], rel=1e-12, abs=1e-12)


# ----------------------------------------------------------------------------- reduced programs

def _random_direction(model, rng, k=3):
    """k random inputs, each moved by up to its own size (as _one_sided scales directions)."""
    paths = list(model.inputs)
    chosen = rng.choice(len(paths), size=min(k, len(paths)), replace=False)
    return {paths[i]: float(rng.uniform(-1, 1)) * model._size(paths[i]) for i in chosen}


def _reduced_against_joint(model, directions):
    """Per facet program and direction (both signs): (reduced value, joint value), the joint
    program being the one solved per direction by HiGHS, which the reduced one replaces."""
    S = sensitivities
    pairs = []
    for direction in directions:
        deltas = model._deltas(direction)
        for dl in (deltas, [S._Delta(-d.W, -d.A, -d.b, -d.Eq) for d in deltas]):
            for p in model._programs():
                if p.reduced is None:
                    continue
                pairs.append((p._reduced_value(dl), p._joint_value(dl)))
    return pairs


@settings(max_examples=4, deadline=None, suppress_health_check=list(HealthCheck))
@given(strategies.grasp_dicts(max_fingers=2, max_sum_points=None), strategies.st.integers(0, 2**31 - 1))
def test_reduced_programs_equal_the_joint_ones_on_random_grasps(d, seed):
    # Oracle: the joint first-order program (x and dx together, every direction solved by
    # HiGHS), the route the reduced programs replace: tgq against tgq. The two are the same
    # optimum by LP duality (module docstring); here they agree to 1e-9 of the wrench set's
    # size (a direction moves each input by at most its own size, so that is the scale of
    # the derivatives). Facets whose duals are not unique (a contact whose face is {0} has
    # more active rows than variables) take the joint program for every direction; the
    # four derandomized grasps have both kinds. The grasps are not limited by their explicit
    # sum's size (no oracle sum here), which keeps drawing them cheap.
    g = tgq.parse_grasp(json.dumps(d), "json")
    S = sensitivities
    try:
        model = S._LocalModel(g)
        programs = model._programs()
    except tgq.DegenerateInputError:
        return
    rng = np.random.default_rng(seed)
    size = max(float(np.abs(w).max()) for w in model.wrenches)
    for reduced, joint in _reduced_against_joint(model, [_random_direction(model, rng) for _ in range(3)]):
        assert abs(reduced - joint) <= 1e-9 * max(abs(joint), size), (reduced, joint)
    for p in programs:
        if p.reduced is None:
            assert any(dual is None for dual in p.duals)


@pytest.mark.parametrize("case", [("2N", 3), ("N+1", 2)])
def test_reduced_programs_equal_the_joint_ones_at_the_baselines(case):
    # The baselines' facets are degenerate (8-12 vertices per contact face) and tied in
    # mirror pairs; every one of their programs is reduced. Oracle as above (tgq against
    # tgq), along every paper parameter's direction, to 1e-12 of the quality's scale.
    g = paper.baseline(*case)
    S = sensitivities
    model = S._LocalModel(g)
    assert all(p.reduced is not None for p in model._programs())
    directions = [baselines.parameter_direction(*case, name, model) for name in paper.parameter_names(case[0])]
    pairs = _reduced_against_joint(model, directions)
    assert len(pairs) == 2 * len(directions) * len(model._programs())
    for (reduced, joint), name in zip(pairs, [n for n in paper.parameter_names(case[0])
                                              for _ in range(2 * len(model._programs()))]):
        value = paper.baseline_parameters(case[0])[name]
        assert abs(reduced - joint) <= 1e-12 * max(abs(joint), model.quality / value), (name, reduced, joint)


def test_exact_reduced_programs_give_the_joint_programs_fractions():
    # In rationals the reduced program is decided exactly, so it is the joint program's
    # exact optimum, the same Fraction (tgq against tgq), here along rational inputs of the
    # perturbed N+1 grasp.
    S = sensitivities
    model = S._LocalModel(_perturbed_np1(), exact=True)
    programs = model._programs()
    assert all(p.reduced is not None for p in programs)
    direction = {"fingers[0].max_tensions[0]": Fraction(3), "fingers[1].moment_arms[2][3]": Fraction(1, 512),
                 "grasp.torque_scale": Fraction(-1, 4)}
    for reduced, joint in _reduced_against_joint(model, [direction]):
        assert isinstance(reduced, Fraction) and reduced == joint


def test_float_lp_reuses_bases_only_where_they_are_optimal():
    # Oracle: a fresh HiGHS solve of the same program (no stored bases). A box cut by rows
    # through its corner (1, 1, 1) (a degenerate vertex: six rows tight there), with random
    # costs: the reused bases must give HiGHS's optimum, and must be used.
    from tgq import _lp

    rng = np.random.default_rng(7)
    n = 3
    cuts = [[1, 1, 0], [0, 1, 1], [1, 0, 1]]
    A = np.vstack([np.eye(n), cuts])
    upper = [1.0] * n + [2.0] * len(cuts)
    lower = [-1.0] * n + [None] * len(cuts)
    lp = _lp.FloatLP(A, np.zeros(n), lower, upper, maximize=True)
    reused = 0
    for _ in range(40):
        c = rng.normal(size=n) * (rng.random(n) < 0.8)
        lp.set_costs(np.arange(n), c)
        before = len(lp._bases)
        value = lp.solve("a test program", reuse=True)[0]
        reused += len(lp._bases) == before
        fresh = _lp.FloatLP(A, c, lower, upper, maximize=True).solve("a test program")[0]
        assert value == pytest.approx(fresh, rel=1e-12, abs=1e-12)
    assert 0 < reused < 40
    # A change of anything but the costs forgets the bases (their vertices may be infeasible).
    lp.set_row_bounds(0, -1.0, 0.5)
    assert not lp._bases
    lp.set_costs(np.arange(n), [1.0, 0.0, 0.0])
    assert lp.solve("a test program", reuse=True)[0] == pytest.approx(0.5, rel=1e-12)


def test_float_lp_solves_many_costs_as_one_at_a_time():
    # Oracle: a fresh HiGHS solve per cost (no stored bases), on the degenerate corner of
    # test_float_lp_reuses_bases_only_where_they_are_optimal. solve_costs must give each
    # cost HiGHS's optimum, run HiGHS for fewer costs than it is given (the stored bases
    # serve the rest), and serve a later call from the bases this one stored.
    from tgq import _lp

    rng = np.random.default_rng(11)
    n = 3
    A = np.vstack([np.eye(n), [[1, 1, 0], [0, 1, 1], [1, 0, 1]]])
    upper, lower = [1.0] * n + [2.0] * 3, [-1.0] * n + [None] * 3
    lp = _lp.FloatLP(A, np.zeros(n), lower, upper, maximize=True)
    costs = rng.normal(size=(60, n)) * (rng.random((60, n)) < 0.8)
    runs = []
    solve = _lp.solve
    try:
        _lp.solve = lambda h, what: runs.append(what) or solve(h, what)
        values = lp.solve_costs(costs, "a test program")
        first = len(runs)
        again = lp.solve_costs(costs[:10], "a test program")
    finally:
        _lp.solve = solve
    for c, v in zip(costs, values):
        fresh = _lp.FloatLP(A, c, lower, upper, maximize=True).solve("a test program")[0]
        assert v == pytest.approx(fresh, rel=1e-12, abs=1e-12)
    assert 0 < first < len(costs)
    assert len(runs) == first and np.array_equal(again, values[:10])
    assert lp.solve_costs(np.zeros((0, n)), "a test program").shape == (0,)
    with pytest.raises(ValueError, match="R x 3"):
        lp.solve_costs(np.zeros((2, n + 1)), "a test program")


def _joint_derivatives(model, directions):
    """(d_plus, d_minus) per direction from the joint first-order programs (x and dx
    together, each direction solved by HiGHS on its own), combined as the model combines
    its programs: the least over binding facets, scaled back, clamped at q = 0."""
    S = sensitivities
    out = []
    for direction in directions:
        got = model._scaled(direction)
        if got is None:
            out.append((0.0, 0.0))
            continue
        deltas, scale = got
        up = min(p._joint_value(deltas) for p in model._programs()) * scale
        down = -min(p._joint_value(S._negated(deltas)) for p in model._programs()) * scale
        out.append(model._clamped(float(up), float(down)))
    return np.array(out)


@settings(max_examples=4, deadline=None, suppress_health_check=list(HealthCheck))
@given(strategies.grasp_dicts(max_fingers=2, max_sum_points=None), strategies.st.integers(0, 2**31 - 1))
def test_derivatives_of_many_directions_equal_the_joint_programs(d, seed):
    # Oracle: the joint first-order programs, one HiGHS solve per direction and facet
    # (_joint_derivatives), where derivatives() solves each facet's reduced program for all
    # the costs at once from stored bases: tgq against tgq, but another program for the same
    # optimum (LP duality, module docstring), as in the reduced-against-joint tests above,
    # to 1e-9 of the wrench set's size. derivative() is derivatives() of one direction. The
    # finite-difference tests above (the independent oracle) go through the batch too. A
    # direction that moves no input gives (0, 0).
    g = tgq.parse_grasp(json.dumps(d), "json")
    try:
        r = tgq.sensitivity(g, paths=[])
    except (tgq.DegenerateInputError, tgq.NumericalError):
        return
    rng = np.random.default_rng(seed)
    model = r._model
    directions = [_random_direction(model, rng) for _ in range(6)] + [{next(iter(model.inputs)): 0.0}]
    try:
        batch = r.derivatives(directions)
        joint = _joint_derivatives(model, directions)
    except tgq.NumericalError:
        return   # a degenerate first-order program (documented); either route raises it
    size = max(float(np.abs(w).max()) for w in model.wrenches)
    assert batch.shape == (len(directions), 2)
    assert np.abs(batch - joint).max() <= 1e-9 * max(float(np.abs(joint).max()), size), (batch, joint)
    assert np.array_equal(batch[-1], [0.0, 0.0])
    # alone, a direction's costs may be served by another stored basis: the same to rounding
    assert np.abs(np.array(r.derivative(directions[0])) - batch[0]).max() <= 1e-12 * max(float(np.abs(joint).max()), size)


def test_derivatives_of_the_paper_directions_equal_the_joint_programs():
    # As above (oracle: the joint programs, tgq against tgq), on a grasp that always gets
    # here: the 2N three-finger baseline, whose mirror-tied facets share bases across
    # directions, along every paper parameter's direction, to 1e-12 of the quality's scale.
    g = paper.baseline("2N", 3)
    r = tgq.sensitivity(g, paths=[])
    directions = [baselines.parameter_direction("2N", 3, name, r._model) for name in paper.parameter_names("2N")]
    batch = r.derivatives(directions)
    joint = _joint_derivatives(r._model, directions)
    assert np.abs(batch - joint).max() <= 1e-12 * max(float(np.abs(joint).max()), r.quality)
    # not a comparison of zeros: 12 of the 50 one-sided slopes are well above rounding
    assert np.count_nonzero(np.abs(joint) > 1e-6 * r.quality) >= 10


def test_derivatives_name_an_unknown_input_and_run_exact_one_by_one():
    r = tgq.sensitivity(paper.baseline("N+1", 2), paths=[])
    with pytest.raises(tgq.InvalidInputError, match="fingers\\[9\\]"):
        r.derivatives([{"fingers[9].max_tensions[0]": 1.0}])
    with pytest.raises(tgq.InvalidInputError, match="directions\\[1\\].*str"):
        r.derivatives([{"grasp.torque_scale": 1.0}, "grasp.torque_scale"])
    assert r.derivatives([]).shape == (0, 2)
    # In rationals the batch is the loop: the same floats.
    e = tgq.sensitivity(_perturbed_np1(), paths=[], exact=True)
    dirs = [{"fingers[0].max_tensions[0]": 1.0}, {"grasp.torque_scale": -1.0}]
    assert np.array_equal(e.derivatives(dirs), np.array([e.derivative(dv) for dv in dirs]))


def test_boundary_grasp_without_force_closure_is_a_typed_error():
    """Drawn by Hypothesis (test_random_grasps_match_one_sided_differences, seed 169364): no
    force closure, the origin on the boundary of the wrench set to 1e-16, q = 0. At the
    binding facet the first-order program of these inputs can be infeasible; the answer is
    then a NumericalError that says the wrench set is degenerate there, not a derivative.
    Whether it is infeasible turns on the float sets' last bits (it was until the fingertip
    force map solved the pivot joints' rows instead of the normal equations); where the
    programs do answer, the derivatives must be the quality's one-sided differences (the
    oracle; all 0 here, measured)."""
    path = DATA / "grasps" / "regression" / "sensitivity_boundary_no_closure.json"
    g = tgq.parse_grasp(path.read_text(), "json")
    q = tgq.quality(g)
    assert not q.force_closure and q.quality == 0.0
    assert tgq.quality(g, certified=True).quality == 0.0
    r = tgq.sensitivity(g, paths=[])
    assert not r.force_closure and r.quality == 0.0
    paths = random.Random(169364).sample(tgq.input_paths(g), 12)
    try:
        r = tgq.sensitivity(g, paths=paths)
    except tgq.NumericalError as exc:
        assert "degenerate" in str(exc)
        return
    data = json.loads(g.to_json())
    for path in paths:
        v, s = get_path(data, path), r.inputs[path]
        h = 1e-6 * _size(g, path, v)
        assert s.d_plus == pytest.approx(_one_sided(g, path, v, 1, h, 0.0, q=_q_exact), abs=1e-6), path
        if not ("tensions" in path and v - h < 0):  # a tension below 0 is not an input
            assert s.d_minus == pytest.approx(_one_sided(g, path, v, -1, h, 0.0, q=_q_exact), abs=1e-6), path
