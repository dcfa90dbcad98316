"""Monte Carlo studies: sampling, determinism, crash-and-resume, Dask, statistics.

The evaluators below are module-level classes so that pool workers, a subprocess and
Dask workers can import them (this directory is on sys.path under pytest, and is put
there explicitly for the subprocess).
"""
import hashlib
import math
import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from tgq.paper import montecarlo as mc
from tgq import paper

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DESIGN, FINGERS = "N+1", 2
BASE = paper.baseline_parameters(DESIGN)


def noise(values, sd):
    """Deterministic pseudo-noise from the parameter bits (same in every process)."""
    digest = hashlib.sha256(np.asarray(values, dtype=float).tobytes()).digest()
    return sd * np.random.default_rng(int.from_bytes(digest[:8], "little")).standard_normal()


class LinearQuality:
    """q = q0 * (1 + sum_j b_j (x_j / base_j - 1)) + noise: known elasticities b_j."""

    def __init__(self, elasticities, baseline, q0=1.7, sd=0.0):
        self.b, self.base, self.q0, self.sd = dict(elasticities), dict(baseline), q0, sd

    def __call__(self, params):
        rel = sum(b * (params[k] / self.base[k] - 1) for k, b in self.b.items())
        return self.q0 * (1 + rel) + noise(list(params.values()), self.sd)


class SlowQuality(LinearQuality):
    """LinearQuality that takes ``delay`` seconds per design (a long-running study).

    With ``gate`` (a file path), only the first ``open_for`` evaluations, counted over all
    processes, return; every later one blocks until the process is killed. A kill then lands
    midway for certain, however fast or slow the machine is.
    """

    def __init__(self, delay, gate=None, open_for=0, **kw):
        super().__init__({"tension1": 1.0, "arm1,1": 1.0, "link2": -0.4}, BASE, **kw)
        self.delay, self.gate, self.open_for = delay, gate, open_for

    def __call__(self, params):
        if self.gate is not None:
            # O_APPEND writes are atomic, so the file's size counts the calls of every worker.
            fd = os.open(self.gate, os.O_WRONLY | os.O_APPEND | os.O_CREAT)
            try:
                os.write(fd, b".")
            finally:
                os.close(fd)
            if os.path.getsize(self.gate) > self.open_for:
                while True:
                    time.sleep(3600)
        time.sleep(self.delay)
        return super().__call__(params)


class FailsOn:
    """Raises ``error`` for designs whose link1 exceeds a threshold."""

    def __init__(self, error):
        self.error = error

    def __call__(self, params):
        if params["link1"] > BASE["link1"] * 1.1:
            raise self.error("no force closure can be computed")
        return 1.0


def as_tuple(res):
    return res.indices.tolist(), res.params.tolist(), res.quality.tolist()


# --- sampling ----------------------------------------------------------------------

def test_samples_are_uniform_in_the_paper_range():
    x = mc.sample_designs(DESIGN, FINGERS, range(2000), seed=1) / np.array(list(BASE.values()))
    assert x.shape == (2000, 22)
    assert x.min() >= 0.8 and x.max() <= 1.2
    # Uniform on [0.8, 1.2]: mean 1, SD 0.4 / sqrt(12); independent columns.
    assert abs(x.mean() - 1) < 0.003
    assert abs(x.std() - 0.4 / math.sqrt(12)) < 0.003
    corr = np.corrcoef(x.T)[np.triu_indices(22, 1)]
    assert np.abs(corr).max() < 0.1


def test_design_depends_only_on_seed_case_and_index():
    d = mc.sample_design(DESIGN, FINGERS, 17, seed=5)
    assert list(d) == paper.parameter_names(DESIGN)
    assert d == mc.sample_design(DESIGN, FINGERS, 17, seed=5)
    assert d != mc.sample_design(DESIGN, FINGERS, 17, seed=6)
    assert d != mc.sample_design(DESIGN, FINGERS, 18, seed=5)
    assert list(mc.sample_design(DESIGN, 3, 17, seed=5).values()) != list(d.values())
    matrix = mc.sample_designs(DESIGN, FINGERS, [3, 17], seed=5)
    assert matrix[1].tolist() == list(d.values())


def test_results_independent_of_n_workers_and_chunking(tmp_path):
    ev = LinearQuality({"tension1": 1.0}, BASE, sd=0.01)
    small = mc.run_study(DESIGN, FINGERS, n=12, seed=3, store=tmp_path / "a.sqlite",
                         workers=1, evaluate=ev, progress=False)
    large = mc.run_study(DESIGN, FINGERS, n=30, seed=3, store=tmp_path / "b.sqlite",
                         workers=2, chunk=4, evaluate=ev, progress=False)
    assert large.indices.tolist() == list(range(30))
    assert small.params.tolist() == large.params[:12].tolist()
    assert small.quality.tolist() == large.quality[:12].tolist()
    # The stored params are exactly what sampling gives.
    assert large.params.tolist() == mc.sample_designs(DESIGN, FINGERS, range(30), seed=3).tolist()
    # Rerunning does nothing new and returns the same.
    again = mc.run_study(DESIGN, FINGERS, n=30, seed=3, store=tmp_path / "b.sqlite",
                         workers=2, evaluate=ev, progress=False)
    assert as_tuple(again) == as_tuple(large)
    assert np.array_equal(again.seconds, large.seconds)


def test_a_different_seed_in_the_same_store_is_refused(tmp_path):
    ev = LinearQuality({}, BASE)
    mc.run_study(DESIGN, FINGERS, n=3, seed=1, store=tmp_path / "s.sqlite", workers=1,
                 evaluate=ev, progress=False)
    from tgq.store import StoreMismatchError

    with pytest.raises(StoreMismatchError):
        mc.run_study(DESIGN, FINGERS, n=3, seed=2, store=tmp_path / "s.sqlite", workers=1,
                     evaluate=ev, progress=False)
    fresh = mc.run_study(DESIGN, FINGERS, n=3, seed=2, store=tmp_path / "s.sqlite", workers=1,
                         evaluate=ev, progress=False, resume=False)
    assert fresh.params.tolist() == mc.sample_designs(DESIGN, FINGERS, range(3), seed=2).tolist()


def test_design_errors_are_recorded_and_other_errors_abort(tmp_path):
    res = mc.run_study(DESIGN, FINGERS, n=20, seed=0, store=tmp_path / "s.sqlite", workers=2,
                       evaluate=FailsOn(ArithmeticError), progress=False)
    bad = res.params[:, 0] > BASE["link1"] * 1.1
    assert 0 < bad.sum() < 20
    assert np.isnan(res.quality[bad]).all() and (res.quality[~bad] == 1.0).all()
    assert sorted(res.errors) == res.indices[bad].tolist()
    assert all(e.startswith("ArithmeticError: no force closure") for e in res.errors.values())
    assert mc.summarize(res.quality)["n"] == int((~bad).sum())

    with pytest.raises(RuntimeError, match="no force closure"):
        mc.run_study(DESIGN, FINGERS, n=20, seed=0, store=tmp_path / "t.sqlite", workers=1,
                     evaluate=FailsOn(RuntimeError), progress=False)


# --- resume after a crash ------------------------------------------------------------

def count_rows(path):
    try:
        con = sqlite3.connect(path, timeout=5)
        try:
            return con.execute("SELECT COUNT(*) FROM results").fetchone()[0]
        finally:
            con.close()
    except sqlite3.OperationalError:  # the writer has not created the tables yet
        return 0


def test_killed_run_resumes_to_exactly_the_uninterrupted_result(tmp_path):
    # 20 evaluations return, then every worker blocks: with chunks of 2 on 2 workers at least
    # 9 chunks (18 rows) and at most 20 rows are stored when the kill comes, whatever the timing.
    n, delay, store, open_for = 120, 0.03, str(tmp_path / "killed.sqlite"), 20
    gate = str(tmp_path / "gate")
    script = textwrap.dedent(f"""
        import sys
        sys.path[:0] = [{HERE!r}]  # the installed tgq, not the source tree
        from test_montecarlo import SlowQuality
        from tgq.paper.montecarlo import run_study
        run_study({DESIGN!r}, {FINGERS}, n={n}, seed=11, store={store!r}, workers=2, chunk=2,
                  evaluate=SlowQuality({delay}, gate={gate!r}, open_for={open_for}, sd=0.01),
                  progress=False)
    """)
    # Own session, so the kill reaches the pool workers too (a real crash takes them all).
    proc = subprocess.Popen([sys.executable, "-c", script], start_new_session=True, cwd=tmp_path,
                            stderr=subprocess.PIPE)
    try:
        # The deadline only turns a hang into a failure; no outcome depends on it.
        deadline = time.monotonic() + 300
        while count_rows(store) < (open_for - 2) or os.path.getsize(gate) <= open_for + 1:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "the study never got going"
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    con = sqlite3.connect(store)
    kept = dict(con.execute('SELECT "index", seconds FROM results').fetchall())
    con.close()
    done_before = len(kept)
    assert open_for - 2 <= done_before <= open_for, "the gate lets exactly open_for evaluations through"

    resumed = mc.run_study(DESIGN, FINGERS, n=n, seed=11, store=store, workers=2,
                           evaluate=SlowQuality(0.0, sd=0.01), progress=False)
    reference = mc.run_study(DESIGN, FINGERS, n=n, seed=11, store=tmp_path / "ref.sqlite",
                             workers=1, evaluate=SlowQuality(0.0, sd=0.01), progress=False)
    assert resumed.indices.tolist() == list(range(n))  # none missing, none twice
    assert as_tuple(resumed) == as_tuple(reference)
    # Rows stored before the kill were kept, not recomputed: they carry their first timings
    # (slow: the killed run slept `delay` per design) unchanged.
    kept_rows = [i for i in resumed.indices.tolist() if i in kept]
    assert len(kept_rows) == done_before
    for i in kept_rows:
        assert resumed.seconds[i] == kept[i] and kept[i] >= delay
    con = sqlite3.connect(store)
    assert con.execute('SELECT COUNT(*), COUNT(DISTINCT "index") FROM results').fetchone() == (n, n)
    con.close()


# --- Dask ----------------------------------------------------------------------------

def test_dask_cluster_gives_the_local_result(tmp_path):
    distributed = pytest.importorskip("distributed")
    ev = LinearQuality({"tension1": 1.0, "link2": -0.4}, BASE, sd=0.01)
    local = mc.run_study(DESIGN, FINGERS, n=40, seed=9, store=tmp_path / "local.sqlite",
                         workers=1, evaluate=ev, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            with distributed.get_task_stream(client) as stream:
                remote = mc.run_study(DESIGN, FINGERS, n=40, seed=9,
                                      store=tmp_path / "dask.sqlite", dask=client, chunk=5,
                                      evaluate=ev, progress=False)
            assert len(stream.data) == 8  # 40 designs in chunks of 5, all on the cluster
        by_address = mc.run_study(DESIGN, FINGERS, n=10, seed=9, store=tmp_path / "addr.sqlite",
                                  dask=cluster.scheduler_address, evaluate=ev, progress=False)
    assert as_tuple(by_address) == tuple(x[:10] for x in as_tuple(local))
    assert as_tuple(remote) == as_tuple(local)


# --- statistics ----------------------------------------------------------------------

def test_convergence_matches_a_direct_computation():
    q = np.random.default_rng(0).uniform(1, 2, 50)
    got = mc.convergence(q)
    means = [q[:k].mean() for k in range(1, 51)]
    cvs = [q[:k].std(ddof=1) / q[:k].mean() if k > 1 else np.nan for k in range(1, 51)]
    tail_m, tail_c = np.array(means[39:]), np.array(cvs[39:])  # iterations 40..50
    assert got["mean_change"] == pytest.approx((tail_m.max() - tail_m.min()) / tail_m[-1])
    assert got["cv_change"] == pytest.approx((tail_c.max() - tail_c.min()) / tail_c[-1])
    assert got["converged"] == (got["mean_change"] < 0.02 and got["cv_change"] < 0.02)


def test_convergence_verdicts():
    rng = np.random.default_rng(1)
    assert mc.convergence(rng.uniform(1, 2, 1000))["converged"]
    ramp = mc.convergence(np.linspace(1, 2, 1000))
    assert not ramp["converged"] and ramp["mean_change"] > 0.05
    assert mc.convergence(np.ones(100)) == {"mean_change": 0.0, "cv_change": 0.0,
                                            "converged": True}
    assert not mc.convergence([1.0, 2.0])["converged"]


def test_summary_threshold_and_best(tmp_path):
    ev = LinearQuality({"tension1": 1.0}, BASE)
    res = mc.run_study(DESIGN, FINGERS, n=50, seed=4, store=tmp_path / "s.sqlite", workers=1,
                       evaluate=ev, progress=False)
    s = mc.summarize(res.quality)
    assert s == {"n": 50, "mean": pytest.approx(res.quality.mean()),
                 "sd": pytest.approx(res.quality.std(ddof=1))}
    assert mc.count_above(res.quality, 1.7) == int((res.quality > 1.7).sum())
    best = mc.best_design(res)
    # The quality grows only with tension1, so the best design has the largest tension1.
    assert best["index"] == int(np.argmax(res.params[:, res.names.index("tension1")]))
    assert best["quality"] == res.quality.max()
    assert best["relative"]["tension1"] == pytest.approx(best["params"]["tension1"] / BASE["tension1"])


def test_welch_p_value_matches_scipy_stats():
    # Oracle: scipy.stats.ttest_ind(equal_var=False), which tgq paper does not import.
    from scipy import stats

    rng = np.random.default_rng(7)
    for n1, n2, shift, scale in ((1000, 1000, 0.0, 1.0), (1000, 1000, 0.05, 1.3), (30, 400, 0.4, 0.2),
                                 (5, 7, 2.0, 5.0), (1000, 1000, 0.5, 1.0)):
        a = rng.normal(1.0, 1.0, n1)
        b = rng.normal(1.0 + shift, scale, n2)
        want = stats.ttest_ind(a, b, equal_var=False).pvalue
        assert mc.welch_p_value(a, b) == pytest.approx(want, rel=1e-9, abs=1e-300)
    # Failed designs (NaN) are left out, as the study's summaries do.
    a, b = rng.normal(0, 1, 50), rng.normal(0.3, 1, 60)
    with_nan = np.concatenate([a, [np.nan, np.inf]])
    assert mc.welch_p_value(with_nan, b) == pytest.approx(stats.ttest_ind(a, b, equal_var=False).pvalue, rel=1e-9)
    assert math.isnan(mc.welch_p_value([1.0], b)) and math.isnan(mc.welch_p_value(np.ones(5), np.ones(5)))


def test_default_evaluator_settings_identify_the_study():
    ev = mc.TgqEvaluator("2N", 3, simplify=12)
    assert ev.settings == {"evaluator": "tgq.quality", "exact": False, "simplify": 12,
                           "gamma": 0.0025}
    assert mc._settings_of(SlowQuality(0.5)) == mc._settings_of(SlowQuality(0.0))


class _Result:
    def __init__(self, value, force_closure):
        self.value, self.force_closure = value, force_closure


def test_default_evaluator_calls_the_tgq_contract(monkeypatch, tmp_path):
    import json

    import tgq

    seen = []

    def parse_grasp(text, fmt):
        assert fmt == "json"
        return json.loads(text)

    def quality(grasp, exact=False):
        seen.append(exact)
        arms = grasp["fingers"][0]["moment_arms"]
        return _Result(1000 * abs(arms[0][0]), True)

    monkeypatch.setattr(tgq, "parse_grasp", parse_grasp, raising=False)
    # tgq.quality is tgq.pipeline.quality, which the evaluator looks up when it runs.
    monkeypatch.setattr(tgq.pipeline, "quality", quality)
    # The design-by-design contract: the batch route (tgq.batch, tested against this route in
    # test_batch.py) bypasses tgq.parse_grasp and tgq.quality, so it is switched off here.
    monkeypatch.setattr(mc.TgqEvaluator, "evaluate_many", lambda self, names, rows, threads=None: None)
    res = mc.run_study(DESIGN, FINGERS, n=5, seed=1, store=tmp_path / "s.sqlite", workers=1,
                       progress=False)
    arm11 = res.params[:, res.names.index("arm1,1")]
    assert res.quality.tolist() == pytest.approx((1000 * arm11).tolist())
    assert res.force_closure == [True] * 5 and seen == [False] * 5
    assert mc.TgqEvaluator(DESIGN, FINGERS, exact=True)(BASE) == (pytest.approx(5.0), True)
    assert seen[-1] is True
    # An error inside tgq.quality reaches the caller as it is.
    monkeypatch.setattr(tgq.pipeline, "quality", lambda g, **kw: len(None))
    with pytest.raises(TypeError):
        mc.TgqEvaluator(DESIGN, FINGERS)(BASE)
