"""The paper's baseline grasps (tgq.paper) and the oracle's reproduction of Table I."""

import json
import math
import tomllib

import numpy as np
import pytest

import oracle
from tgq import paper

CASES = [(d, f) for f in paper.FINGER_COUNTS for d in paper.DESIGNS]
# SETUP.md: an independent implementation matches three-finger values to four figures and
# lands 0.5-0.7 % above the two-finger ones.
TOLERANCE = {2: 0.01, 3: 0.001}
# Sizes SETUP.md measured: fingertip and object force set vertices per design, and
# Minkowski-sum points before pruning per grasp.
FINGERTIP_VERTICES = {"2N": 12, "N+1": 17}
OBJECT_VERTICES = {"2N": 17, "N+1": 11}
SUM_POINTS = {("2N", 2): 1156, ("N+1", 2): 484, ("2N", 3): 4913, ("N+1", 3): 1331}


@pytest.fixture(scope="module")
def results():
    """Oracle results of the four baselines, computed once (about 10 s in all)."""
    return {case: oracle.evaluate(paper.grasp_dict(*case)) for case in CASES}


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{c[1]}finger")
def test_oracle_reproduces_table1(results, case):
    quality = results[case]["quality"]
    target = paper.PAPER_TABLE1[case]
    assert abs(quality - target) <= TOLERANCE[case[1]] * target, quality
    assert results[case]["force_closure"]


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{c[1]}finger")
def test_oracle_set_sizes(results, case):
    design, fingers = case
    counts = results[case]["contacts"]
    assert len(counts) == fingers
    for c in counts:
        assert c["fingertip_vertices"] == FINGERTIP_VERTICES[design]
        assert c["object_vertices"] == OBJECT_VERTICES[design]
    assert results[case]["sum_points"] == SUM_POINTS[case]


def test_literal_gamma_halves_two_finger_quality(results):
    # SETUP.md: the paper's literal gamma = 1.25 mm gives half the published two-finger value
    # (not exactly half of ours: the binding facets are not all torsion-limited).
    literal = oracle.quality(paper.grasp_dict("N+1", 2, gamma=paper.LITERAL_GAMMA))
    half = paper.PAPER_TABLE1[("N+1", 2)] / 2
    assert abs(literal - half) <= 0.01 * half, literal
    assert literal < 0.51 * results[("N+1", 2)]["quality"]


def test_rows_2_to_4_must_be_extension_negative():
    # With SETUP's flexion-positive signs used as-is the N+1 fingers flex against their DH
    # axes and the quality falls far below Table I: the sign conversion matters.
    g = paper.grasp_dict("N+1", 2)
    for f in g["fingers"]:
        f["moment_arms"] = [f["moment_arms"][0]] + [[-x for x in row] for row in f["moment_arms"][1:]]
    assert oracle.quality(g) < 0.5 * paper.PAPER_TABLE1[("N+1", 2)]


def test_parameter_names():
    names = {d: paper.parameter_names(d) for d in paper.DESIGNS}
    assert len(names["2N"]) == 25 and len(names["N+1"]) == 22
    assert names["N+1"][:8] == ["link1", "link2", "link3"] + [f"tension{j}" for j in range(1, 6)]
    assert names["N+1"][8:] == [
        "arm1,1", "arm1,2", "arm1,3", "arm1,4", "arm1,5",
        "arm2,2", "arm2,3", "arm2,4", "arm2,5",
        "arm3,3", "arm3,4", "arm3,5",
        "arm4,4", "arm4,5",
    ]  # fmt: skip
    assert names["2N"][11:15] == ["arm1,1", "arm1,2", "arm2,3", "arm2,4"]
    # Table III is keyed by the same names.
    assert set(paper.PAPER_TABLE3) <= set(names["N+1"])
    assert set(paper.PAPER_TABLE4) <= set(names["N+1"])


def test_baseline_parameters():
    for design, tendons in (("2N", 8), ("N+1", 5)):
        values = paper.baseline_parameters(design)
        assert list(values) == paper.parameter_names(design)
        assert values["link2"] == 0.02
        assert values["tension1"] == pytest.approx(1000 / tendons)
        assert values["arm1,1"] == 0.005


def test_baseline_dict_shape():
    g = paper.grasp_dict("N+1", 2)
    assert g["format"] == "tgq-grasp/1"
    assert g["grasp"]["torque_scale"] == pytest.approx(1 / 0.06)
    f = g["fingers"][0]
    np.testing.assert_allclose(f["posture"], np.radians([0, 45, -45, -45]))
    assert f["dh"][0] == [0.0, math.pi / 2, 0.0, 0.0]
    assert f["max_tensions"] == [200.0] * 5
    assert all(c["torsional_friction"] == 0.0025 for c in g["contacts"])
    assert all("torsional_friction" not in c for c in paper.grasp_dict("N+1", 3)["contacts"])


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{c[1]}finger")
def test_fingertips_touch_the_sphere_with_inward_normals(case):
    # Perturbed links must still put every fingertip on its contact (the base moves instead).
    params = {"link1": 0.023, "link2": 0.017, "link3": 0.021}
    g = paper.grasp_dict(*case, params=params, radius=0.05)
    for finger, contact in zip(g["fingers"], g["contacts"]):
        tip = oracle.fingertip_position(finger)
        np.testing.assert_allclose(tip, -0.05 * np.array(contact["normal"]), atol=1e-15)
        rot = np.array(finger["base"])[:3, :3]
        np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-15)
        assert np.linalg.det(rot) == pytest.approx(1.0)


def test_overrides_change_only_their_entries():
    base = paper.grasp_dict("N+1", 2)
    params = {"arm1,5": 0.006, "arm3,3": 0.004, "tension2": 150.0, "link2": 0.025}
    g = paper.grasp_dict("N+1", 2, params)
    for f0, f in zip(base["fingers"], g["fingers"]):
        R0, R = np.array(f0["moment_arms"]), np.array(f["moment_arms"])
        changed = np.argwhere(R0 != R).tolist()
        assert changed == [[0, 4], [2, 2]]
        # magnitudes replaced, signs kept from the routing
        assert R[0, 4] == 0.006 * np.sign(R0[0, 4])
        assert R[2, 2] == 0.004 * np.sign(R0[2, 2])
        assert f["max_tensions"] == [200.0, 150.0, 200.0, 200.0, 200.0]
        assert [row[0] for row in f["dh"]] == [0.0, 0.02, 0.025, 0.02]
    with pytest.raises(ValueError, match="arm1,6"):
        paper.grasp_dict("N+1", 2, {"arm1,6": 0.005})
    with pytest.raises(ValueError, match="tension1"):
        paper.grasp_dict("N+1", 2, {"tension1": -1.0})


def test_np1_no_output_tensions():
    R = np.array(paper.grasp_dict("N+1", 2)["fingers"][0]["moment_arms"])
    _, s, vt = np.linalg.svd(R)
    assert s[-1] > 1e-6  # rank 4: a one-dimensional null space
    t = vt[-1] / vt[-1][-1]
    np.testing.assert_allclose(t, [8, 4, 2, 1, 1], rtol=1e-12)
    assert np.allclose(R @ t, 0)


@pytest.mark.parametrize("fmt, load", [("json", json.loads), ("toml", tomllib.loads)])
def test_write_baselines_round_trips(tmp_path, fmt, load):
    paths = paper.write_baselines(tmp_path, fmt=fmt)
    assert sorted(p.name for p in paths) == sorted(
        f"{d}_{f}finger.{fmt}" for d, f in CASES
    )
    for path in paths:
        design, fingers = path.stem.split("_")
        assert load(path.read_text()) == paper.grasp_dict(design, int(fingers[0]))


def test_baseline_returns_a_grasp():
    core = pytest.importorskip("tgq._core")
    grasp = paper.baseline("2N", 3)
    assert isinstance(grasp, core.Grasp)
