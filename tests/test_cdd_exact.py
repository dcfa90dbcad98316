"""tgq's exact answers confirmed by a second, independent exact tool.

Oracle: cddlib through pycddlib's GMP arithmetic (``cdd.gmp``), driven by ``tests/cdd_exact.py``,
which shares no geometry code with tgq. The corpus (``tests/data/cdd/index.json``, re-derived by
``tests/data/cdd/derive.py``) holds cdd's exact q^2 of each grasp wrench set (from tgq's exact
contact wrenches) and cdd's exact vertex sets of every fingertip and object force set (from the
once-rounded inputs alone). In CI tgq's side runs on every case, and cdd's side is re-run on the
cases that fit a budget of about two and a half minutes (measured by the derivation's timings).
"""
import json
import math
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

import tgq

pytest.importorskip("cdd.gmp")  # pycddlib >= 3 (the test extra)
import cdd  # noqa: E402

import cdd_exact  # noqa: E402

DATA = Path(__file__).parent / "data"
sys.path.insert(0, str(DATA / "cdd"))
import derive  # noqa: E402  (tests/data/cdd/derive.py)

INDEX = json.loads((DATA / "cdd" / "index.json").read_text())
CASES = [c for c in INDEX["cases"] if "status" not in c]
IDS = [c["name"] for c in CASES]
CDD_BUDGET_SECONDS = 180.0  # of the derivation's timings (niced, other core busy): about 1.5-2 min in CI


def _grasp(case):
    return tgq.read_grasp(DATA / case["file"])


def _ci_cases():
    """The cheapest case of every kind first, then the cheapest others, within the budget."""
    by_cost = sorted(CASES, key=lambda c: c["seconds"])
    chosen, spent, kinds = [], 0.0, set()
    for c in by_cost:
        new = set(c["kinds"]) | {c["kind"]}
        if not new <= kinds and spent + c["seconds"] <= CDD_BUDGET_SECONDS:
            chosen.append(c)
            spent += c["seconds"]
            kinds |= new
    for c in by_cost:
        if c not in chosen and spent + c["seconds"] <= CDD_BUDGET_SECONDS:
            chosen.append(c)
            spent += c["seconds"]
    return chosen


CI_CASES = _ci_cases()


def test_corpus_size_and_kinds():
    """The cdd corpus (oracle: cddlib) holds at least 60 confirmed grasps of every degenerate kind."""
    assert len(CASES) >= 60
    kinds = {k for c in CASES for k in c["kinds"]}
    for kind in ("coplanar", "collinear", "antipodal", "origin_on_boundary", "coupled", "min_tensions", "soft",
                 "flat", "4f", "5f", "baseline", "near_singular", "tiny", "huge"):
        assert kind in kinds, kind
    answers = {c["kind"] for c in CASES}
    assert {"positive", "zero", "flat", "empty"} <= answers
    assert all(c["wrenches_equal_tgq"] for c in CASES)
    # The CI subset still covers every kind of answer, and both cheap and multi-second cases.
    assert {c["kind"] for c in CI_CASES} == answers
    assert len(CI_CASES) >= 20


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_tgq_exact_quality_equals_cdd(case):
    """Oracle: cddlib's exact q^2 (stored): tgq's exact value_squared must equal it as a rational."""
    r = tgq.quality(_grasp(case), exact=True)
    assert cdd_exact.ratio(r.quality_squared_exact or 0) == case["quality_squared_exact"]
    assert r.force_closure == (case["kind"] == "positive")


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_tgq_exact_vertex_sets_equal_cdd(case):
    """Oracle: cddlib's exact vertex enumeration (stored as digests): tgq's exact fingertip and
    object force sets have the same vertices, none missing and none extra."""
    g = _grasp(case)
    for i, ref in enumerate(case["fingertips"]):
        v = tgq.fingertip_force_set(g, i, exact=True).exact_vertices
        assert (len(v), derive.digest(v)) == (ref["vertices"], ref["sha256"]), f"fingertip {i}"
    for c, ref in enumerate(case["objects"]):
        v = tgq.object_force_set(g, c, exact=True).exact_vertices
        assert (len(v), derive.digest(v)) == (ref["vertices"], ref["sha256"]), f"object {c}"


@pytest.mark.parametrize("case", CI_CASES, ids=[c["name"] for c in CI_CASES])
def test_cdd_rederives_the_corpus_and_agrees_with_tgq(case):
    """Oracle: cddlib, re-run here: its answers are the stored ones, and tgq's."""
    got = derive.derive(str(DATA / case["file"]))
    for key in ("quality_squared_exact", "kind", "fingertips", "objects", "wrenches_equal_tgq"):
        assert got[key] == case[key], key
    r = tgq.quality(_grasp(case), exact=True)
    assert Fraction(got["quality_squared_exact"]) == Fraction(r.quality_squared_exact or 0)


# ----------------------------------------------------------------------------- the oracle itself


def _cross(scale=1):
    return [tuple(Fraction(scale * s) if i == k else Fraction(0) for i in range(6)) for k in range(6) for s in (1, -1)]


def test_cdd_quality_of_hand_computed_sums():
    """The cdd oracle on sums whose q^2 is known by hand."""
    cube = [tuple(Fraction(x) for x in p) for p in np.array(np.meshgrid(*[[-1, 1]] * 6)).reshape(6, -1).T]
    # The cube [-1, 1]^6: facets at distance 1.
    assert cdd_exact.quality_squared([cube])["q2"] == 1
    # Cross-polytope {+-e_i}: facets x.s = 1 (s in {+-1}^6), distance 1/sqrt(6); the sum of it and
    # twice it is three times it: q^2 = 9/6, proved on a subset of the 144 sum points.
    assert cdd_exact.quality_squared([_cross()])["q2"] == Fraction(1, 6)
    r = cdd_exact.quality_squared([_cross(), _cross(2)])
    assert (r["q2"], r["kind"]) == (Fraction(3, 2), "positive")
    assert r["subset"] < r["sum_points"] == 144
    # The cube shifted by 1 and 2 along x: the origin on its boundary, then outside: q = 0.
    for shift in (1, 2):
        r = cdd_exact.quality_squared([cube, [tuple(Fraction(shift if i == 0 else 0) for i in range(6))]])
        assert (r["q2"], r["kind"]) == (0, "zero")
    # A flat sum (the cube's first three coordinates only): no 6-D ball.
    flat = [tuple(p[:3]) + (Fraction(0),) * 3 for p in cube]
    assert cdd_exact.quality_squared([flat, flat])["kind"] == "flat"
    # An empty summand (a contact that exerts no force).
    assert cdd_exact.quality_squared([cube, []])["kind"] == "empty"


def test_the_exact_loop_repairs_a_poor_float_subset():
    """Oracle: cddlib. With a third of the float-chosen subset left out, the nearest facet of the
    subset's hull no longer supports the sum; the exact support function must find the violators
    and the answer must still be tgq's exactly. From a single point the loop first has to leave
    the flat case."""
    r = cdd_exact.quality_squared([_cross(), _cross(2)], seed={(0, 0)})
    assert (r["q2"], r["rounds"]) == (Fraction(3, 2), 2)
    case = _smallest("positive", "min_tensions")
    g = _grasp(case)
    sets = [[tuple(w) for w in tgq.contact_wrenches(g, c, exact=True)] for c in range(len(g.contacts))]
    full = sorted(cdd_exact._float_seed(cdd_exact._Sum(sets)))
    r = cdd_exact.quality_squared(sets, seed=set(full) - set(full[::3]))
    assert r["rounds"] > 1
    assert r["q2"] == Fraction(tgq.quality(g, exact=True).value_squared)


def test_integer_rows_give_the_same_facets_as_fractions():
    """cdd's conversion is conic: a point handed over as (t, t x) gives the same facets."""
    rng = np.random.default_rng(3)
    pts = [tuple(Fraction(int(n), int(d)) for n, d in zip(rng.integers(-50, 50, 4), rng.integers(1, 30, 4)))
           for _ in range(12)]
    mat = cdd.gmp.matrix_from_array([[1] + list(p) for p in pts], rep_type=cdd.RepType.GENERATOR)
    plain = cdd.gmp.copy_inequalities(cdd.gmp.polyhedron_from_matrix(mat))
    ours, _ = cdd_exact._facets(pts)

    def canon(rows):
        return sorted(tuple(cdd_exact._integer_row([Fraction(x) for x in r])) for r in rows)

    assert canon(ours) == canon([r for r in plain.array if any(x != 0 for x in r[1:])])


def _smallest(kind, prefix=""):
    return min((c for c in CASES if c["kind"] == kind and c["name"].startswith(prefix)), key=lambda c: c["quality_seconds"])


def test_mutation_scaled_wrenches_scale_q2_exactly():
    """Oracle: cddlib. Scaling every exact contact wrench by s = 1 + 2^-40 must scale q^2 by s^2
    exactly: so the comparison above is sharp to the last bit, and cdd does not merely echo."""
    case = _smallest("positive")
    g = _grasp(case)
    s = 1 + Fraction(1, 2**40)
    sets = [[tuple(s * x for x in w) for w in tgq.contact_wrenches(g, c, exact=True)] for c in range(len(g.contacts))]
    q2 = Fraction(tgq.quality(g, exact=True).value_squared)
    got = cdd_exact.quality_squared(sets)["q2"]
    assert got == s * s * q2 and got != q2


def test_mutation_one_added_wrench_beyond_the_binding_facet_changes_q2():
    """Oracle: cddlib. A wrench added to one contact just beyond tgq's binding facet (a support
    wrench pushed along the facet's normal) only enlarges the set, and on a grasp with a single
    binding facet it must make q^2 grow."""
    case = _smallest("positive", "min_tensions")  # random_31 also works, in 18 s
    g = _grasp(case)
    r = tgq.quality(g, exact=True)
    sets = [[tuple(w) for w in tgq.contact_wrenches(g, c, exact=True)] for c in range(len(g.contacts))]
    u = [Fraction(float(x)) for x in r.binding_normal]
    i = r.binding_support[0][0]
    sets[0].append(tuple(x + Fraction(1, 1000) * y for x, y in zip(sets[0][i], u)))
    got = cdd_exact.quality_squared(sets)["q2"]
    assert got > Fraction(r.quality_squared_exact)


def test_mutation_one_ulp_in_the_jacobian_changes_the_vertex_set(monkeypatch):
    """Oracle: cddlib. The vertex sets are compared exactly: one ulp in one Jacobian entry
    gives cdd a different fingertip set from tgq's."""
    case = _smallest("positive")
    g = _grasp(case)
    finger = g.fingers[0]
    ref = derive.digest(tgq.fingertip_force_set(g, 0, exact=True).exact_vertices)
    assert derive.digest(cdd_exact.fingertip_vertices(finger)) == ref
    real = cdd_exact.finger_inputs

    def nudged(f):
        J, R, lo, hi = real(f)
        J = [list(row) for row in J]
        i, j = max(((i, j) for i in range(3) for j in range(len(J[0]))), key=lambda ij: abs(J[ij[0]][ij[1]]))
        J[i][j] = Fraction(float(np.nextafter(float(J[i][j]), math.inf)))
        return J, R, lo, hi

    monkeypatch.setattr(cdd_exact, "finger_inputs", nudged)
    assert derive.digest(cdd_exact.fingertip_vertices(finger)) != ref
