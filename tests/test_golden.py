"""The golden corpus (tests/data/golden, built by make_golden.py): today's answers against the
exact ones stored as rationals.

Float tolerance. The float path computes the same geometry from the same once-rounded inputs as
the exact one (see the grasp-format spec), through a handful of small linear solves and hulls;
measured on the corpus its quality is within ~1e-13 relative of the exact square root. 1e-9
relative leaves four orders of magnitude for the near-singular postures and 1e6 scalings of
the ladder while still catching any real geometric error (a wrong vertex or facet moves the
quality by far more). A zero exact quality has no relative scale: there the float answer must
be below 1e-9 times the wrench scale (the largest possible grasp wrench coordinate), the same
threshold tgq's float path uses to decide force closure.

Exact path: on every case it must reproduce q^2 exactly (string equality of "p/q"). The stored
answers came from the expanding iteration decided step by step in rationals (the ``exact_search``
route, the only exact route when the corpus was built), so these tests are also the differential
check of the certificate route against it. Certified mode must return the same rationals, and say
"corrected" wherever the float answer was not the exact one.
"""
import json
import math
from fractions import Fraction
from pathlib import Path

import pytest

import tgq

GOLDEN = Path(__file__).parent / "data" / "golden"
INDEX = json.loads((GOLDEN / "index.json").read_text())
CASES = [c for c in INDEX["cases"] if "error" not in c]
IDS = [c["name"] for c in CASES]
REL = 1e-9

def _grasp(case):
    return tgq.read_grasp(GOLDEN / case["file"])


def test_corpus_is_complete_and_small():
    families = {c["family"] for c in CASES}
    assert len(CASES) >= 100
    assert {"paper", "montecarlo", "random", "degenerate"} <= families
    tags = {t for c in CASES for t in c["tags"]}
    for rung in ("coplanar", "collinear", "antipodal", "origin_on_boundary", "zero_moment_arms", "near_singular",
                 "tiny", "huge", "small_mu", "many_edges"):
        assert rung in tags, rung
    size = sum(p.stat().st_size for p in GOLDEN.rglob("*") if p.is_file())
    assert size < 2 * 1024 * 1024
    # The ladder's zero rungs really are zero, exactly.
    for c in CASES:
        if "zero" in c["tags"]:
            assert c["quality_squared_exact"] == "0/1" and not c["force_closure"], c["name"]


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_float_matches_stored_exact(case):
    r = tgq.quality(_grasp(case))
    exact = math.sqrt(Fraction(case["quality_squared_exact"]))
    zero = 1e-9 * case["wrench_scale"]
    if exact <= zero:
        # Includes collinear_1: ideally q = 0, but exact arithmetic on the rounded inputs finds
        # force closure with q ~ 1e-16; float rightly calls that 0, so closure may differ here.
        assert r.quality <= zero
    else:
        assert r.quality == pytest.approx(exact, rel=REL, abs=0)
        assert r.force_closure == case["force_closure"]
    assert r.quality == pytest.approx(case["quality_float"], rel=REL, abs=1e-9 * case["wrench_scale"])


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_float_vertex_counts(case):
    r = tgq.quality(_grasp(case))
    counts = [{"fingertip_vertices": c["fingertip_vertices"], "object_vertices": c["object_vertices"]} for c in r.contacts]
    assert counts == case["contacts_float"]


def test_float_and_exact_counts_differ_only_by_split_vertices():
    """Where float and exact vertex counts differ, the exact set has extra vertices (one ideal
    vertex split by the once-rounded Jacobian into a cluster ~1e-31 apart, which float merges),
    never fewer."""
    for c in CASES:
        for e, f in zip(c["contacts"], c["contacts_float"]):
            assert e["fingertip_vertices"] >= f["fingertip_vertices"], c["name"]
            assert e["object_vertices"] == f["object_vertices"], c["name"]


def test_rejected_cases_still_rejected():
    """Cases tgq refused when the corpus was built (a 1e-6 rad near-straight finger is
    declared singular) must still be refused with the same error, not answered silently."""
    rejected = [c for c in INDEX["cases"] if "error" in c]
    assert rejected
    for c in rejected:
        with pytest.raises(tgq.TgqError) as info:
            tgq.quality(_grasp(c))
        assert f"{type(info.value).__name__}: {info.value}" == c["error"]


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_exact_reproduces_stored_rationals(case):
    r = tgq.quality(_grasp(case), exact=True)
    vs = r.quality_squared_exact or Fraction(0)
    assert f"{vs.numerator}/{vs.denominator}" == case["quality_squared_exact"]
    assert r.force_closure == case["force_closure"]
    counts = [{"fingertip_vertices": c["fingertip_vertices"], "object_vertices": c["object_vertices"]} for c in r.contacts]
    assert counts == case["contacts"]


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_certified_returns_the_stored_rationals(case):
    r = tgq.quality(_grasp(case), certified=True)
    vs = r.quality_squared_exact or Fraction(0)
    assert f"{vs.numerator}/{vs.denominator}" == case["quality_squared_exact"]
    assert r.certificate in ("verified", "corrected")
    exact = math.sqrt(Fraction(case["quality_squared_exact"]))
    if r.certificate == "verified":
        # A verified float answer is the exact one to float accuracy.
        assert r.float_quality == pytest.approx(exact, rel=1e-12, abs=1e-12 * case["wrench_scale"])


# ----------------------------------------------------------------------------- provenance

CDD_INDEX = Path(__file__).parent / "data" / "cdd" / "index.json"


def test_every_stored_value_names_who_confirmed_it():
    """Each case says, per expected value, which independent tools confirmed it (make_golden.py's
    ``confirm``), and lists in ``tgq_only`` what only tgq produced."""
    tools = INDEX["tools"]
    assert set(tools) == {"cdd-exact", "oracle-qhull"}
    for c in INDEX["cases"]:
        assert set(c["confirmed_by"]) <= set(c), c["name"]
        for key, by in c["confirmed_by"].items():
            assert set(by) <= set(tools), c["name"]
            assert (not by) == (key in c["tgq_only"]), (c["name"], key)
        assert set(c["tgq_only"]) <= set(c), c["name"]
    confirmed = [c for c in CASES if "cdd-exact" in c["confirmed_by"]["quality_squared_exact"]]
    assert len(confirmed) >= 60
    # Every exact q^2 is confirmed by at least one tool (cdd exactly, or the oracle's float value).
    assert all(c["confirmed_by"]["quality_exact"] for c in CASES)


def test_cdd_confirmations_are_the_cdd_corpus_answers():
    """Oracle: cddlib (tests/data/cdd/index.json). A q^2 marked cdd-confirmed is cdd's answer, and
    no case that cdd answered is left unconfirmed: that would be a disagreement."""
    cdd = {c["file"]: c for c in json.loads(CDD_INDEX.read_text())["cases"] if "status" not in c}
    for c in CASES:
        ref = cdd.get("golden/" + c["file"])
        if "cdd-exact" in c["confirmed_by"]["quality_squared_exact"]:
            assert ref["quality_squared_exact"] == c["quality_squared_exact"], c["name"]
            assert "cdd-exact" in c["confirmed_by"]["contacts"], c["name"]
        else:
            assert ref is None, c["name"]


def test_oracle_confirmations_hold_on_the_cheapest_cases():
    """Oracle: tests/oracle.py (Qhull over the explicit sum), re-run on three cheap cases that say
    it confirmed their float quality and counts."""
    import oracle

    claimed = [c for c in CASES if "oracle-qhull" in c["confirmed_by"]["quality_float"]
               and "oracle-qhull" in c["confirmed_by"]["contacts_float"] and c["quality_float"] > 0]
    for c in sorted(claimed, key=lambda c: c["exact_seconds"])[:3]:
        ref = oracle.evaluate(json.loads((GOLDEN / c["file"]).read_text()))
        assert ref["quality"] == pytest.approx(c["quality_float"], rel=REL)
        assert [(x["fingertip_vertices"], x["object_vertices"]) for x in ref["contacts"]] == \
            [(x["fingertip_vertices"], x["object_vertices"]) for x in c["contacts_float"]]
