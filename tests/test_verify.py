"""tgq.verify and ``tgq verify``: the paper's LRS check as a feature, and exact invariants.

Oracles: scipy's Qhull (float, explicit Minkowski sum), Debian's lrs and pycddlib (exact); the
property tests use only Fraction arithmetic written here.
"""
import itertools
import json
import os
import shutil
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import strict_json
import strategies
import tgq
import tgq.verify as tv
from tgq.cli import main

PAPER = sorted((Path(__file__).parent / "data" / "grasps" / "paper").glob("*.json"))
GOLDEN = Path(__file__).parent / "data" / "golden" / "grasps"
needs_lrs = pytest.mark.skipif(shutil.which("lrs") is None, reason="lrs (lrslib) not installed")
# lrs and cddlib need minutes for the exact wrench sums even of small grasps (~100 points whose
# coordinates have ~240-digit denominators), so runs here cap them at 2 s: a timeout is no failure.
SMALL = PAPER[0]
CAP = "2"
# Where a test needs lrs's answer for the 3-D sets (milliseconds), it must not depend on lrs
# finishing within CAP on a loaded machine: such tests take this cap, which only turns a hang
# into a failure, and skip the 6-D run, which never finishes anyway (_lrs_3d_only).
HANG_GUARD = 300.0


def _fractions(rows):
    return {tuple(Fraction(x) for x in r) for r in rows}


# ----------------------------------------------------------------------------- the paper's check


@pytest.mark.parametrize("path", PAPER, ids=[p.stem for p in PAPER])
def test_exact_quality_equals_qhull_float_quality(path):
    report = tv.verify(path, tools=("exact", "qhull"), timeout=1)
    exact = report.result("wrench set", "exact")
    qhull = report.result("wrench set", "qhull")
    assert exact.quality_squared > 0
    assert qhull.quality == pytest.approx(exact.quality, rel=1e-9)
    assert qhull.disagreement <= 1e-9
    assert report.ok, report.table()


@needs_lrs
@pytest.mark.parametrize("path", PAPER, ids=[p.stem for p in PAPER])
def test_lrs_confirms_fingertip_vertices(path):
    g = tgq.read_grasp(path)
    for i in range(len(g.fingers)):
        s = tgq.fingertip_force_set(g, i, exact=True)
        exact = _fractions(s.exact_vertices)
        facets, equations, vertices = tv.lrs_hull(sorted(exact), timeout=HANG_GUARD)
        assert set(vertices) == exact
        assert not equations and len(facets) == len(s.faces)


# ----------------------------------------------------------------------------- corruption is caught


def _drop_a_vertex(real):
    def corrupted(rows, timeout=20.0):
        facets, equations, vertices = real(rows, timeout)
        return facets, equations, vertices[1:]

    return corrupted


def _lrs_3d_only(real):
    """lrs on the 3-D sets, under the hang guard only; the 6-D sum reported as timed out at once
    (which is what it does under any cap a test can afford)."""
    def lrs(rows, timeout=20.0):
        if len(rows[0]) > 3:
            raise __import__("subprocess").TimeoutExpired("lrs", timeout)
        return real(rows, HANG_GUARD)

    return lrs


@needs_lrs
def test_verify_flags_a_corrupted_lrs_answer(monkeypatch):
    monkeypatch.setattr(tv, "lrs_hull", _lrs_3d_only(tv.lrs_hull))
    clean = tv.verify(SMALL, tools=("lrs",), timeout=HANG_GUARD)
    assert clean.ok, clean.table()
    assert any(r.tool == "lrs" and r.status == "ok" for r in clean.results), clean.table()
    monkeypatch.setattr(tv, "lrs_hull", _drop_a_vertex(tv.lrs_hull))
    bad = tv.verify(SMALL, tools=("lrs",), timeout=HANG_GUARD)
    assert not bad.ok
    assert all(r.tool == "lrs" for r in bad.failures)
    assert "!" in bad.table() and "DISAGREEMENT" in bad.table()
    assert bad.to_dict()["failures"]


def test_verify_flags_a_slightly_wrong_float_quality(monkeypatch):
    real = tv.explicit_minkowski_sum
    monkeypatch.setattr(tv, "explicit_minkowski_sum", lambda sets: real(sets) * (1 + 1e-7))
    bad = tv.verify(PAPER[0], tools=("exact", "qhull"), timeout=1)
    r = bad.result("wrench set", "qhull")
    assert r.disagreement == pytest.approx(1e-7, rel=1e-3)
    assert not bad.ok
    # ... but the same error passes a tolerance above it.
    assert tv.verify(PAPER[0], tools=("exact", "qhull"), timeout=1, tolerance=1e-6).ok


def test_timeouts_are_listed_not_failures(monkeypatch):
    # cdd never answers (the child waits forever), so the cap is certain to expire.
    monkeypatch.setattr(tv, "cdd_hull", lambda rows: __import__("threading").Event().wait())
    report = tv.verify(PAPER[0], tools=("exact", "cddlib"), timeout=0.5)
    assert report.timeouts and all(r.tool == "cddlib" for r in report.timeouts)
    assert report.ok
    assert "timed out" in report.table()
    json.dumps(report.to_dict())


# ----------------------------------------------------------------------------- CLI


def test_cli_verify_ok_json(capsys):
    assert main(["verify", str(SMALL), "--timeout", CAP, "--json"]) == 0
    d = strict_json.loads(capsys.readouterr().out)
    assert d["ok"] and {r["tool"] for r in d["results"]} == set(tv.TOOLS)


@needs_lrs
def test_cli_verify_exit_1_on_disagreement(monkeypatch, capsys):
    # The CLI's part is the exit status and the table; finding the disagreement is
    # test_verify_flags_a_corrupted_lrs_answer's. So the report comes from that same check,
    # without the other tools' capped runs.
    real = tv.verify
    monkeypatch.setattr(tv, "lrs_hull", _drop_a_vertex(_lrs_3d_only(tv.lrs_hull)))
    monkeypatch.setattr(tv, "verify", lambda path, tolerance, timeout: real(path, tools=("lrs",), tolerance=tolerance,
                                                                            timeout=HANG_GUARD))
    assert main(["verify", str(SMALL), "--timeout", CAP]) == 1
    assert "DISAGREEMENT" in capsys.readouterr().out


@pytest.mark.parametrize("content", ["{not json", '{"format": "tgq-grasp/1"}', None])
def test_cli_verify_exit_2_on_bad_input(tmp_path, capsys, content):
    path = tmp_path / "bad.json"
    if content is not None:
        path.write_text(content)
    assert main(["verify", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("tgq: error:") and err.count("\n") == 1 and "Traceback" not in err


# ----------------------------------------------------------------------------- exact invariants


def _solve_plane(points):
    """A nonzero (a, b) with a.p = b for every point (Fractions, Gaussian elimination on
    [p, -1]); the points must span a hyperplane."""
    rows = [list(p) + [Fraction(-1)] for p in points]
    n = len(rows[0])
    pivots, r = [], 0
    for c in range(n):
        k = next((i for i in range(r, len(rows)) if rows[i][c] != 0), None)
        if k is None:
            continue
        rows[r], rows[k] = rows[k], rows[r]
        for i in range(len(rows)):
            if i != r and rows[i][c] != 0:
                f = rows[i][c] / rows[r][c]
                rows[i] = [x - f * y for x, y in zip(rows[i], rows[r])]
        pivots.append(c)
        r += 1
    free = [c for c in range(n) if c not in pivots]
    assert len(free) == 1, "points do not span exactly a hyperplane"
    x = [Fraction(0)] * n
    x[free[0]] = Fraction(1)
    for i, c in enumerate(pivots):
        x[c] = -rows[i][free[0]] / rows[i][c]
    return x[:-1], x[-1]


def _check_polytope3(poly):
    verts = [tuple(Fraction(x) for x in r) for r in poly.exact_vertices]
    if poly.dimension < 3:
        return
    for face in poly.faces:
        a, b, c = (verts[face[i]] for i in range(3))
        u = [q - p for p, q in zip(a, b)]
        v = [q - p for p, q in zip(a, c)]
        # Faces run counter-clockwise seen from outside, so this normal points outward.
        n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        off = sum(x * y for x, y in zip(n, a))
        assert any(n)
        for i in face:
            assert sum(x * y for x, y in zip(n, verts[i])) == off  # exactly planar face
        for p in verts:
            assert sum(x * y for x, y in zip(n, p)) <= off  # every vertex inside or on


def _tiny_grasps(max_sum_points=400):
    return strategies.grasp_dicts(min_fingers=2, max_fingers=2, torsion=True, max_sum_points=max_sum_points)


def _three_edges(d):
    for c in d["contacts"]:
        c["cone_edges"] = 3
    return d


# tgq's exact full enumeration needs ~10 s for a 60-point sum and ~100 s for 200 points, so
# the support-function property runs on two-finger soft grasps with 3-edge pyramids and at
# most 64 sum points: 2 examples by default, 10 with TGQ_SLOW=1.
_SUPPORT_EXAMPLES = 10 if os.environ.get("TGQ_SLOW") == "1" else 2


def _grasp(d):
    return tgq.parse_grasp(json.dumps(d), "json")


@settings(max_examples=6, deadline=None, suppress_health_check=list(HealthCheck))
@given(_tiny_grasps())
def test_exact_vertices_inside_exact_faces(d):
    g = _grasp(d)
    for i in range(len(g.fingers)):
        _check_polytope3(tgq.fingertip_force_set(g, i, exact=True))
    for j in range(len(g.contacts)):
        _check_polytope3(tgq.object_force_set(g, j, exact=True))


def _exact_wrench_vertices(g):
    """The grasp wrench set's vertices as exact sums: each float vertex matched to the nearest
    point of the explicit exact Minkowski sum (tiny grasps only). Also returns that sum."""
    sets = [[tuple(r) for r in tgq.contact_wrenches(g, i, exact=True)] for i in range(len(g.contacts))]
    sums = sorted({tuple(a + b for a, b in zip(*combo)) for combo in itertools.product(*sets)})
    ws = tgq.grasp_wrench_set(g, exact=True)
    S = np.array([[float(x) for x in p] for p in sums])
    V = np.asarray(ws.vertices)
    idx = [int(np.argmin(np.max(np.abs(S - v), axis=1))) for v in V]
    return ws, [sums[i] for i in idx], sets, sums


@settings(max_examples=_SUPPORT_EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))
@given(_tiny_grasps(None).map(_three_edges).filter(lambda d: strategies._sum_points(d) <= 64), st.lists(st.tuples(*[st.integers(-5, 5)] * 6).filter(any), min_size=3, max_size=3),
       st.integers(1, 7))
def test_wrench_set_support_is_sum_of_contact_supports(d, directions, denominator):
    g = _grasp(d)
    ws, verts, sets, sums = _exact_wrench_vertices(g)
    if ws.dimension != 6:
        return
    for c in directions:
        c = [Fraction(x, denominator) for x in c]
        dot = lambda p: sum(x * y for x, y in zip(c, p))  # noqa: E731
        assert max(dot(v) for v in verts) == sum(max(dot(w) for w in s) for s in sets)
    # Every facet of the exact set supports every exact sum point.
    for facet in ws.facet_vertices[:20]:
        pts = [verts[i] for i in facet]
        # Six affinely independent points of the facet determine its hyperplane.
        chosen = _independent(pts, 6)
        a, b = _solve_plane(chosen)
        inside = next(p for p in verts if sum(x * y for x, y in zip(a, p)) != b)
        if sum(x * y for x, y in zip(a, inside)) > b:
            a, b = [-x for x in a], -b
        assert all(sum(x * y for x, y in zip(a, p)) == b for p in pts)
        assert all(sum(x * y for x, y in zip(a, p)) <= b for p in sums)


def _independent(points, k):
    """k affinely independent points among points (exact)."""
    chosen = [points[0]]
    basis = []
    for p in points[1:]:
        v = [x - y for x, y in zip(p, points[0])]
        for bvec, piv in basis:
            if v[piv] != 0:
                f = v[piv] / bvec[piv]
                v = [x - f * y for x, y in zip(v, bvec)]
        piv = next((i for i, x in enumerate(v) if x != 0), None)
        if piv is not None:
            basis.append((v, piv))
            chosen.append(p)
            if len(chosen) == k:
                return chosen
    raise AssertionError("facet does not span a hyperplane")
