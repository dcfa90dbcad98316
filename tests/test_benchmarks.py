"""The grasps of benchmarks/quality.py have the sizes its tables claim: 4-5 contacts of 20-60
object vertices (builders only, nothing timed)."""
import json
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))

import grasps  # noqa: E402  (benchmarks/grasps.py)
import tgq  # noqa: E402


def _vertices(d):
    g = tgq.parse_grasp(json.dumps(d))
    return [c["object_vertices"] for c in tgq.quality(g).contacts]


@pytest.fixture(scope="module")
def larger():
    return grasps.larger_grasps()


def test_larger_grasps_have_4_to_5_contacts_of_20_to_60_vertices(larger):
    assert len(larger) >= 4
    for name, d in larger:
        v = _vertices(d)
        assert len(v) in (4, 5), name
        assert all(grasps.MIN_VERTICES <= x <= grasps.MAX_VERTICES for x in v), (name, v)
        assert 20 <= grasps.MIN_VERTICES and grasps.MAX_VERTICES <= 60


def test_memory_demo_is_five_contacts_of_about_60_vertices(larger):
    demo = dict(larger)[grasps.MEMORY_DEMO]
    v = _vertices(demo)
    assert len(v) == 5 and all(55 <= x <= 60 for x in v), v


def test_builders_are_reproducible(larger):
    again = grasps.larger_grasps()
    assert [json.dumps(d, sort_keys=True) for _, d in again] == [json.dumps(d, sort_keys=True) for _, d in larger]


def test_baselines_are_the_papers_four():
    assert [name for name, _ in grasps.baseline_grasps()] == ["2N 2-finger", "2N 3-finger", "N+1 2-finger", "N+1 3-finger"]
