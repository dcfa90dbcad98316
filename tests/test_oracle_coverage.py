"""tgq against the independent test oracle on the features the other oracle comparisons miss:
coupled fingers, minimal tensions, soft contacts with three or more contacts, and grasps of four
or more contacts.

Oracle: scipy's Qhull over the explicit Minkowski sum (tests/oracle.py, numpy/scipy only, sharing
no code with tgq): its own DH kinematics, coupling (J C, C^T R), tension bounds [t_min, t_max],
friction pyramid, torsion and largest-ball radius. The grasps are the cdd corpus's (built by
tests/data/cdd/derive.py) and the golden corpus's four-finger random ones, those whose explicit
sums the oracle handles in a few seconds.
"""
import json
import math
from fractions import Fraction
from pathlib import Path

import pytest

import oracle
import tgq

DATA = Path(__file__).parent / "data"
CASES = {
    # name: (file under tests/data, features it covers)
    "coupled_01": ("cdd/grasps/coupled_01.json", {"coupled", "soft"}),
    "coupled_03": ("cdd/grasps/coupled_03.json", {"coupled", "soft"}),
    "coupled_04": ("cdd/grasps/coupled_04.json", {"coupled", "3 contacts", "zero"}),
    "coupled_05": ("cdd/grasps/coupled_05.json", {"coupled", "soft"}),
    "coupled_00": ("cdd/grasps/coupled_00.json", {"coupled", "3 contacts"}),
    "min_tensions_01": ("cdd/grasps/min_tensions_01.json", {"min_tensions", "3 contacts"}),
    "min_tensions_04": ("cdd/grasps/min_tensions_04.json", {"min_tensions", "soft"}),
    "min_tensions_03": ("cdd/grasps/min_tensions_03.json", {"min_tensions", "zero"}),
    "min_tensions_00": ("cdd/grasps/min_tensions_00.json", {"min_tensions", "empty object set"}),
    "pinned_finger": ("cdd/grasps/pinned_finger.json", {"min_tensions", "point fingertip set"}),
    "soft3_00": ("cdd/grasps/soft3_00.json", {"soft", "3 contacts"}),
    "soft3_02": ("cdd/grasps/soft3_02.json", {"soft", "3 contacts"}),
    "one_contact_01": ("cdd/grasps/one_contact_01.json", {"soft", "flat"}),
    "random_09": ("golden/grasps/random_09.json", {"4 contacts"}),
    "random_44": ("golden/grasps/random_44.json", {"4 contacts"}),
}
REL = 1e-9


def _dict(name):
    return json.loads((DATA / CASES[name][0]).read_text())


def test_the_cases_cover_the_features():
    """The grasps compared with the oracle below really have the features they stand for."""
    covered = set().union(*(f for _, f in CASES.values()))
    assert {"coupled", "min_tensions", "soft", "3 contacts", "4 contacts"} <= covered
    for name, (_, features) in CASES.items():
        d = _dict(name)
        n = len(d["contacts"])
        if "coupled" in features:
            assert any("coupling" in f for f in d["fingers"]), name
        if "min_tensions" in features:
            assert any(any(t > 0 for t in f.get("min_tensions", [])) for f in d["fingers"]), name
        if "soft" in features:
            assert all(c.get("torsional_friction", 0) > 0 for c in d["contacts"]), name
        if "3 contacts" in features:
            assert n >= 3, name
        if "4 contacts" in features:
            assert n >= 4, name
    soft3 = [n for n, (_, f) in CASES.items() if "soft" in f and len(_dict(n)["contacts"]) >= 3]
    assert len(soft3) >= 2


@pytest.fixture(scope="module")
def references():
    return {}


def _reference(references, name):
    if name not in references:
        references[name] = oracle.evaluate(_dict(name))
    return references[name]


@pytest.mark.parametrize("name", sorted(CASES))
def test_float_quality_and_set_sizes_match_oracle(name, references):
    """Oracle: scipy Qhull over the explicit Minkowski sum (tests/oracle.py)."""
    ref = _reference(references, name)
    g = tgq.read_grasp(DATA / CASES[name][0])
    r = tgq.quality(g)
    scale = sum(max((abs(x) for row in w for x in row), default=0.0) for w in ref["wrench_sets"]) or 1.0
    if ref["quality"] <= 1e-9 * scale:
        assert r.quality <= 1e-9 * scale and not r.force_closure
    else:
        assert r.force_closure
        assert r.quality == pytest.approx(ref["quality"], rel=REL)
    counts = [(c["fingertip_vertices"], c["object_vertices"]) for c in r.contacts]
    assert counts == [(c["fingertip_vertices"], c["object_vertices"]) for c in ref["contacts"]]


@pytest.mark.parametrize("name", sorted(CASES))
def test_exact_quality_matches_oracle(name, references):
    """Oracle: scipy Qhull over the explicit Minkowski sum; tgq's exact sqrt(q^2) must agree to
    float accuracy (the oracle is float)."""
    ref = _reference(references, name)
    r = tgq.quality(tgq.read_grasp(DATA / CASES[name][0]), exact=True)
    q = math.sqrt(Fraction(r.quality_squared_exact or 0))
    assert q == pytest.approx(ref["quality"], rel=REL, abs=1e-12)
