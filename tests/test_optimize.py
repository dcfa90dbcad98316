"""tgq.optimize and `tgq optimize`.

Oracles: the Monte Carlo study's own designs (the optimiser must beat the best of a sample
of designs drawn in the same box), the one-sided derivatives at the answer (the
local-optimality check is re-derived here from tgq.sensitivity, and a design moved off an
active bound must not be better), and the store (a resumed run replays, not recomputes).
"""
import math
import sqlite3
import subprocess
import sys

import numpy as np
import pytest

import strict_json
import tgq
import tgq.paper as paper
from tgq.paper.montecarlo import run_study
from tgq.optimize import GraspInputs, optimize


@pytest.fixture(scope="module")
def np1(tmp_path_factory):
    store = tmp_path_factory.mktemp("opt") / "o.sqlite"
    space = paper.PaperDesign("N+1", 2)
    return space, optimize(space, evaluations=300, store=str(store), progress=False), store


def test_beats_the_monte_carlo_sample_and_stays_in_the_box(np1):
    space, r, _ = np1
    mc = run_study("N+1", 2, n=200, workers=1, progress=False)
    assert r.quality > np.nanmax(mc.quality) + 0.5      # the MC best of 200 is about 2.9 N
    assert r.quality >= 4.6 - 1e-9                     # the corner each parameter's derivative sign picks gives about 4.6 N
    assert np.all(r.x >= space.lower) and np.all(r.x <= space.upper)
    assert r.evaluations <= 300
    assert r.quality == pytest.approx(tgq.quality(space.grasp(r.x)).quality, rel=1e-15)
    assert r.certificate == "verified"
    from fractions import Fraction
    assert math.sqrt(Fraction(r.quality_squared_exact)) == pytest.approx(r.quality, rel=1e-12)
    # history: best so far, non-decreasing, ending at the answer
    h = np.array(r.history)
    assert np.all(np.diff(h[np.isfinite(h)]) >= 0) and h[-1] == pytest.approx(r.quality)


def test_local_optimality_against_the_derivatives(np1):
    space, r, _ = np1
    assert r.locally_optimal and not r.improving_directions
    s = tgq.sensitivity(space.grasp(r.x), paths=[])
    dirs = space.directions(s._model)
    for i, name in enumerate(space.names):
        up, down = s.derivative(dirs[i])
        if r.active_bounds.get(name) == "upper":
            assert down >= -1e-9          # lowering it would not help: its left slope is >= 0
        elif r.active_bounds.get(name) == "lower":
            assert up <= 1e-9
        else:
            assert up <= 1e-6 * r.quality / (space.upper[i] - space.lower[i])
    # and, directly: moving a parameter off its active bound does not raise the quality
    for i, name in enumerate(space.names):
        side = r.active_bounds.get(name)
        if side:
            x = np.array(r.x)
            x[i] += (-0.02 if side == "upper" else 0.02) * (space.upper[i] - space.lower[i])
            assert tgq.quality(space.grasp(x)).quality <= r.quality + 1e-9


def test_a_killed_run_resumes_from_the_store(np1):
    space, r, store = np1
    with sqlite3.connect(store) as db:
        before = db.execute("select count(*) from results").fetchone()[0]
    again = optimize(space, evaluations=300, store=str(store), progress=False, certify_best=False)
    with sqlite3.connect(store) as db:
        after = db.execute("select count(*) from results").fetchone()[0]
    assert before == after == r.evaluations
    assert again.quality == r.quality and np.array_equal(again.x, r.x)
    # a truncated store (a kill midway) is continued to the same answer
    with sqlite3.connect(store) as db:
        db.execute('delete from results where "index" >= 150')
    resumed = optimize(space, evaluations=300, store=str(store), progress=False, certify_best=False)
    assert resumed.quality == r.quality and np.array_equal(resumed.x, r.x)


def test_budget_constraint_holds():
    """850 N leaves tendon 1 (the one that carries the quality at these designs) at most
    850 - 4 x 160 = 210 N of its box's 240: the budget must bind, with the others at their
    lower bounds."""
    space = paper.PaperDesign("N+1", 2, ["tension1", "tension2", "tension3", "tension4", "tension5", "arm1,1"],
                              budget=850.0)
    r = optimize(space, evaluations=150, progress=False, certify_best=False)
    tensions = [v for n, v in zip(space.names, r.x) if n.startswith("tension")]
    assert sum(tensions) <= 850.0 * (1 + 1e-9)
    assert r.quality > r.start_quality
    assert r.active_constraints == ["budget 850 N"]
    assert tensions[0] == pytest.approx(210.0, rel=1e-6)


def test_grasp_file_inputs():
    g = paper.baseline("2N", 2)
    space = GraspInputs(g, ["fingers[*].max_tensions"], box=(0.9, 1.1))
    assert len(space.names) == 16 and space.names[0] == "fingers[0].max_tensions[0]"
    r = optimize(space, evaluations=60, progress=False, certify_best=False)
    assert r.quality >= r.start_quality
    # the quality is positively homogeneous in the tensions: all at +10 % is 1.1 x baseline,
    # so the optimum is at least that
    assert r.quality >= 1.1 * r.start_quality * (1 - 1e-9)


def test_errors_name_the_argument():
    with pytest.raises(tgq.InvalidInputError, match="params"):
        paper.PaperDesign("N+1", 2, ["nope"])
    with pytest.raises(tgq.InvalidInputError, match="box"):
        paper.PaperDesign("N+1", 2, box=(1.2, 0.8))
    with pytest.raises(tgq.InvalidInputError, match="budget"):
        paper.PaperDesign("N+1", 2, budget=10.0)
    with pytest.raises(tgq.InvalidInputError, match="vary"):
        GraspInputs(paper.baseline("N+1", 2), ["fingers[*].nothing"])
    with pytest.raises(tgq.InvalidInputError, match="evaluations"):
        optimize(paper.PaperDesign("N+1", 2), evaluations=3)


def _cli(*args):
    return subprocess.run([sys.executable, "-P", "-m", "tgq.cli", "optimize", *args], capture_output=True, text=True)


def test_cli_writes_the_contract(tmp_path):
    out = _cli("--case", "N+1/2", "--params", "tension1", "arm1,1", "arm1,5", "--evaluations", "40",
               "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    d = strict_json.loads((tmp_path / "result.json").read_text())
    for key in ("quality", "quality_squared_exact", "evaluations", "seconds", "params", "active_bounds",
                "locally_optimal"):
        assert key in d
    assert set(d["params"]) == {"tension1", "arm1,1", "arm1,5"}
    g = tgq.read_grasp(tmp_path / "optimized.json")
    assert tgq.quality(g).quality == pytest.approx(d["quality"], rel=1e-15)
    bad = _cli("--case", "N+1/2", "--budget", "10", "--out", str(tmp_path))
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "budget" in bad.stderr
    bad = _cli("--case", "N+2/2", "--out", str(tmp_path))
    assert bad.returncode == 2 and "design" in bad.stderr


def test_posture_mode_keeps_the_fingertips_on_the_sphere():
    space = paper.PaperDesign("N+1", 2, ["q2", "q3", "q4"], posture_range=math.radians(15.0))
    r = optimize(space, evaluations=60, progress=False, certify_best=False)
    assert r.quality >= r.start_quality
    g = space.grasp(r.x)
    for finger in g.fingers:
        tip = np.asarray(tgq.finger_kinematics(finger).fingertip).ravel()
        assert np.linalg.norm(tip) == pytest.approx(paper.BASELINE_RADIUS, rel=1e-12)
    assert np.all(np.abs(r.x - space.x0) <= math.radians(15.0) + 1e-12)


def test_the_corner_start_leaves_parameters_without_gain_at_the_start():
    """The second CMA-ES start moves each parameter to the bound its derivatives favour,
    and leaves at the start those whose gain is rounding noise (a derivative 0 up to 1e-11 of
    a 300 N-per-unit slope picked a bound at random, and moved whole trajectories)."""
    from tgq.optimize import _corner

    space = paper.PaperDesign("N+1", 2)
    p = len(space.names)
    q = 2.0
    span = space.upper - space.lower
    d_plus, d_minus = np.zeros(p), np.zeros(p)
    d_plus[0], d_minus[0] = 5.0, 5.0         # raises q upwards: upper bound
    d_plus[1], d_minus[1] = -3.0, -3.0       # lowering raises q: lower bound
    d_plus[2], d_minus[2] = 1e-11, -1e-11    # noise either way: stays
    d_plus[3], d_minus[3] = 1e-3 * q / span[3], 0.0  # a real gain upwards, however small: upper
    c = _corner(space, d_plus, d_minus, q)
    assert c[0] == space.upper[0] and c[1] == space.lower[1] and c[3] == space.upper[3]
    assert c[2] == space.x0[2]
    assert np.array_equal(c[4:], space.x0[4:])   # every zero derivative stays


def test_cma_loads_without_its_plotting_imports():
    """tgq.optimize imports cma with matplotlib and scipy.stats made unimportable (they cost
    most of cma's import and pyplot would fix the process's matplotlib backend), and leaves
    both importable afterwards; a process that imported matplotlib itself keeps cma's
    plotting. Each case in a fresh interpreter, where cma is not imported yet."""
    import os

    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    fresh = ("import sys; from tgq.optimize import _import_cma; cma = _import_cma(); "
             "assert 'matplotlib' not in sys.modules and 'scipy.stats' not in sys.modules; "
             "import cma.s; assert cma.s._pyplot is None; "
             "import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot, scipy.stats; "
             "assert cma.CMAEvolutionStrategy([0.5, 0.5], 0.3, {'verbose': -9}).ask()")
    preloaded = ("import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot; "
                 "from tgq.optimize import _import_cma; cma = _import_cma(); import cma.s; "
                 "assert cma.s._pyplot is not None")
    for code in (fresh, preloaded):
        done = subprocess.run([sys.executable, "-P", "-c", code], env=env, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr


def test_exact_is_the_deprecated_spelling_of_certify_best():
    space = paper.PaperDesign("N+1", 2, ["tension1"])
    with pytest.warns(DeprecationWarning, match=r"optimize\(exact=\.\.\.\) is deprecated; use optimize\(certify_best"):
        old = optimize(space, evaluations=10, progress=False, exact=False)
    new = optimize(space, evaluations=10, progress=False, certify_best=False)
    assert old.quality == new.quality and old.quality_squared_exact is None and old.certificate == ""
    best = optimize(space, evaluations=10, progress=False)
    assert best.certificate in ("verified", "corrected") and best.quality_squared_exact is not None
