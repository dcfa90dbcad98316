"""tgq.batch against the per-grasp path.

The oracle of every bit-equality test is the per-grasp route, design by design: the paper's
``grasp_dict`` -> JSON -> ``parse_grasp`` -> ``tgq.quality`` (or ``tgq.paths.with_inputs``
for grasp files). It is the same core underneath, so these are parity tests of the batch
plumbing (slots, derived base placement, threads, error rows), not of the quality itself,
which the golden and oracle tests cover.
"""
import math

import numpy as np
import pytest

import tgq
from tgq import batch, paper
from tgq.paper import design as paper_design
from tgq.paper import montecarlo as mc
from tgq.paper.family import PaperFamily
from tgq.evaluate import evaluate_rows
from tgq.optimize import GraspInputs


def _per_design(design, fingers, names, rows, **kw):
    ev = mc.TgqEvaluator(design, fingers, **kw)
    return [ev(dict(zip(names, r))) for r in rows]


@pytest.mark.parametrize("design,fingers", [("2N", 2), ("N+1", 2), ("2N", 3), ("N+1", 3)])
def test_paper_family_same_bits_as_grasp_dict(design, fingers):
    names = paper.parameter_names(design)
    P = mc.sample_designs(design, fingers, range(12))
    r = PaperFamily(design, fingers).quality_many(P, threads=2)
    expected = _per_design(design, fingers, names, P)
    assert all(e is None for e in r.errors)
    assert [float(q) for q in r.quality] == [q for q, _ in expected]
    assert [bool(f) for f in r.force_closure] == [f for _, f in expected]


def test_paper_family_with_joint_angles_same_bits_as_paper_evaluator():
    names = ["link2", "tension3", "arm2,4", "q2", "q4"]
    ev = paper_design._PaperEvaluator("N+1", 3, paper.RECONSTRUCTED_GAMMA)
    rng = np.random.default_rng(7)
    base = paper.baseline_parameters("N+1")
    rows = []
    for _ in range(8):
        rows.append([base["link2"] * rng.uniform(0.8, 1.2), base["tension3"] * rng.uniform(0.8, 1.2),
                     base["arm2,4"] * rng.uniform(0.8, 1.2),
                     paper.BASELINE_POSTURE[1] + rng.uniform(-0.3, 0.3),
                     paper.BASELINE_POSTURE[3] + rng.uniform(-0.3, 0.3)])
    many = ev.evaluate_many(names, rows, 2)
    one = [ev(dict(zip(names, x))) for x in rows]
    assert [(q, fc) for q, fc, _, _ in many] == one
    # The angles moved the bases: not every row has the baseline's quality.
    assert len({q for q, _ in one}) == len(one)


def test_grasp_inputs_evaluator_same_bits_as_with_inputs():
    g = paper.baseline("2N", 2)
    space = GraspInputs(g, ["fingers[*].max_tensions", "contacts[0].friction", "fingers[1].dh[2][0]"])
    ev = space.evaluator()
    rng = np.random.default_rng(3)
    xs = [space.lower + rng.uniform(size=len(space.names)) * (space.upper - space.lower) for _ in range(6)]
    many = evaluate_rows(ev, space.names, list(enumerate(xs)), 2)
    one = [ev(dict(zip(space.names, x))) for x in xs]
    assert [(q, fc) for _, q, fc, _, _ in many] == one


def test_invalid_rows_are_reported_like_the_per_design_path():
    names = paper.parameter_names("N+1")
    P = mc.sample_designs("N+1", 2, range(3))
    P[1, names.index("tension2")] = -5.0
    P[2, names.index("link1")] = math.nan
    rows = evaluate_rows(mc.TgqEvaluator("N+1", 2), names, list(enumerate(P.tolist())))

    class PerDesign:  # no evaluate_many: the old loop
        def __call__(self, params):
            return mc.TgqEvaluator("N+1", 2)(params)

    old = evaluate_rows(PerDesign(), names, list(enumerate(P.tolist())))
    assert rows[0][1] == old[0][1] and rows[0][4] is None
    for new, ref in zip(rows[1:], old[1:]):
        assert math.isnan(new[1]) and new[2] is None
        assert new[4] == ref[4] and new[4].startswith("ValueError: params[")


def test_an_evaluator_that_changes_one_design_is_not_batched():
    # The batch gives the answers of the base class's __call__; a subclass that evaluates a
    # design otherwise must be asked design by design, or the study would store other numbers.
    class Doubled(mc.TgqEvaluator):
        def __call__(self, params):
            q, fc = super().__call__(params)
            return 2 * q, fc

    names = paper.parameter_names("N+1")
    P = mc.sample_designs("N+1", 2, range(2)).tolist()
    assert mc.TgqEvaluator("N+1", 2).evaluate_many(names, P) is not None
    assert Doubled("N+1", 2).evaluate_many(names, P) is None
    rows = evaluate_rows(Doubled("N+1", 2), names, list(enumerate(P)))
    assert [r[1] for r in rows] == [2 * mc.TgqEvaluator("N+1", 2)(dict(zip(names, p)))[0] for p in P]


def test_core_rows_with_invalid_grasps_carry_the_typed_error():
    t = batch.DesignTemplate(paper.baseline("2N", 2), ["contacts[0].friction", "fingers[1].max_tensions[2]"])
    r = batch.quality_many(t, [[0.5, 125.0], [-0.1, 125.0], [0.5, 100.0]], threads=2)
    assert r.ok.tolist() == [True, False, True]
    assert r.errors[1].startswith("InvalidInputError: contacts[0].friction")
    assert math.isnan(r.quality[1]) and r.quality[0] > 0 and r.quality[2] != r.quality[0]


def test_bad_templates_and_matrices_are_typed_errors():
    g = paper.baseline("N+1", 2)
    with pytest.raises(tgq.InvalidInputError, match=r"slots\[0\]\[0\].path"):
        batch.DesignTemplate(g, ["fingers[0].max_tensions[7]"])
    with pytest.raises(tgq.InvalidInputError, match=r"slots\[1\]\[0\].path"):
        batch.DesignTemplate(g, ["grasp.torque_scale", "grasp.torque_scale"])
    with pytest.raises(tgq.InvalidInputError, match="slots"):
        batch.DesignTemplate(g, [[("fingers[0].posture[0]", "x")]])
    t = batch.DesignTemplate(g, ["grasp.torque_scale"])
    with pytest.raises(tgq.InvalidInputError, match="columns"):
        batch.quality_many(t, np.ones((2, 3)))
    with pytest.raises(tgq.InvalidInputError, match="2-D"):
        batch.quality_many(t, np.ones((2, 1, 1)))
    with pytest.raises(tgq.InvalidInputError, match="threads"):
        batch.quality_many(t, np.ones((2, 1)) * 16.0, threads=0)
    assert batch.quality_many(t, np.zeros((0, 1))).quality.shape == (0,)
    with pytest.raises(tgq.InvalidInputError, match="parameters"):
        batch.quality_many(t, [["a"]])
    with pytest.raises(tgq.InvalidInputError, match="grasp"):
        batch.DesignTemplate({"fingers": []}, ["grasp.torque_scale"])
    with pytest.raises(tgq.InvalidInputError, match="template"):
        batch.quality_many("fingers[0].posture[0]", np.ones((1, 1)))


def test_exact_batch_matches_exact_quality():
    names = paper.parameter_names("N+1")
    P = mc.sample_designs("N+1", 2, [5])
    r = PaperFamily("N+1", 2).quality_many(P, exact=True)
    g = mc.TgqEvaluator("N+1", 2).grasp(dict(zip(names, P[0])))
    assert r.quality[0] == tgq.quality(g, exact=True).quality


def test_run_study_with_batch_equals_design_by_design():
    class PerDesign:
        settings = {"evaluator": "per-design"}

        def __call__(self, params):
            return mc.TgqEvaluator("2N", 2)(params)

    a = mc.run_study("2N", 2, n=24, workers=2, progress=False)
    b = mc.run_study("2N", 2, n=24, workers=1, progress=False, evaluate=PerDesign())
    assert a.quality.tolist() == b.quality.tolist()
    assert a.errors == b.errors == {}


def test_simplified_batch_same_bits_as_simplified_evaluator():
    # The paper's protocol (object force sets simplified to 12 vertices) through the batch.
    names = paper.parameter_names("2N")
    P = mc.sample_designs("2N", 3, range(4))
    r = PaperFamily("2N", 3).quality_many(P, simplify=12, threads=2)
    assert [float(q) for q in r.quality] == [q for q, _ in _per_design("2N", 3, names, P, simplify=12)]
    assert r.quality.tolist() != PaperFamily("2N", 3).quality_many(P).quality.tolist()


def test_exact_rows_on_two_threads_equal_one_thread():
    # Rows share nothing but the template; a race in the exact path would show up here as a
    # changed q^2 (probabilistically: the rows run concurrently only when a core is free).
    P = mc.sample_designs("N+1", 2, range(4))
    fam = PaperFamily("N+1", 2)
    a = fam.quality_many(P, exact=True, threads=1)
    b = fam.quality_many(P, exact=True, threads=2)
    assert a.quality.tolist() == b.quality.tolist() and a.errors == b.errors == [None] * 4


def test_inputs_no_slot_can_write_fall_back_to_the_per_design_route():
    # A normal is a number of the file but not a design input a slot writes: the optimiser's
    # evaluator must then evaluate design by design, not fail.
    g = paper.baseline("2N", 2)
    space = GraspInputs(g, ["contacts[0].normal[1]"])
    ev = space.evaluator()
    assert ev.evaluate_many(space.names, [[-1.0]]) is None
    rows = evaluate_rows(ev, space.names, [(0, [-1.0])])
    assert rows[0][1] == ev({"contacts[0].normal[1]": -1.0})[0] and rows[0][4] is None
