"""The one-command reproduction: outputs, keys, resume, degraded modes, and the real core."""
import os
import re

import numpy as np
import pytest

import strict_json
from tgq import paper
from tgq.paper import reproduce
from tgq.paper.figures import fig3_force_sets, fig4b_simplification, fig8_histograms

CASE_KEYS = {"2N/2", "N+1/2", "2N/3", "N+1/3"}


class FakeEvaluator:
    """Stands in for TgqEvaluator: the paper's baseline quality of the case times a linear
    response with the paper's Table III elasticities (N+1) or a few made-up ones (2N);
    two-finger qualities scale with gamma as the real ones do; k = 12 loses 1 %."""

    calls = 0

    def __init__(self, design, fingers, *, exact=False, simplify=None, gamma=0.0025):
        self.design, self.fingers, self.simplify, self.gamma = design, fingers, simplify, gamma
        self.base = paper.baseline_parameters(design)
        self.b = (paper.PAPER_TABLE3 if design == "N+1"
                  else {"tension1": 0.4, "arm2,3": 0.3, "link2": -0.5})

    def __call__(self, params):
        FakeEvaluator.calls += 1
        q = paper.PAPER_TABLE1[(self.design, self.fingers)]
        q *= 1 + sum(b * (params[k] / self.base[k] - 1) for k, b in self.b.items())
        if self.fingers == 2:
            q *= self.gamma / 0.0025
        if self.simplify is not None:
            q *= 0.99
        return q


class FakeFailingLiteralGamma(FakeEvaluator):
    """An evaluator whose literal-gamma evaluation fails numerically."""

    def __call__(self, params):
        if self.gamma != 0.0025:
            raise ArithmeticError("did not converge")
        return super().__call__(params)


def links(report):
    return re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report)


def test_quick_run_writes_every_table_and_resumes(tmp_path, capsys):
    out = tmp_path / "paper"
    FakeEvaluator.calls = 0
    res = reproduce.run_paper(out, quick=True, workers=1, progress=False,
                              evaluator=FakeEvaluator)
    said = capsys.readouterr().err
    assert "fresh in" in said and "resuming from" not in said, said
    on_disk = strict_json.loads((out / "results.json").read_text())
    assert on_disk == res
    assert set(res) == {"table1", "table2", "table3", "table4", "montecarlo", "simplification"}

    t1 = res["table1"]
    assert set(t1) == CASE_KEYS
    for key, row in t1.items():
        design, fingers = key.split("/")
        assert row["paper"] == paper.PAPER_TABLE1[(design, int(fingers))]
        assert row["float"] == pytest.approx(row["paper"]) and row["exact"] == row["float"]
    assert t1["2N/2"]["float_literal_gamma"] == pytest.approx(t1["2N/2"]["float"] / 2)

    assert set(res["table2"]) == CASE_KEYS
    for row in res["table2"].values():
        assert row["float"]["n"] == 40 and row["float"]["mean"] > 0
        assert row["float_simplified"]["n"] == 3 and row["exact"]["n"] == 2
        assert {"mean", "sd"} <= set(row["paper"])

    t3 = res["table3"]["N+1/2"]
    assert set(t3["coefficients"]) == set(paper.parameter_names("N+1"))
    assert 0.99 < t3["r2"] <= 1  # the fake response is exactly linear
    # Exact linear response: the strong elasticities come back (normalised to the mean).
    assert t3["coefficients"]["tension1"] == pytest.approx(0.995, rel=0.05)
    assert t3["coefficients"]["tension2"] is None
    assert t3["paper"]["arm1,1"] == 1.01 and t3["paper_r2"] == 0.930
    assert len(res["table3"]["2N/2"]["coefficients"]) == 25

    t4 = res["table4"]
    assert t4["baseline"] == {"paper": 1.709, "ours": pytest.approx(1.71)}
    assert [r["parameter"] for r in t4["rows"]] == list(paper.PAPER_TABLE4)
    for r in t4["rows"]:
        assert r["change"] == pytest.approx(paper.PAPER_TABLE4[r["parameter"]][0])
        # The fake is linear, so actual = paper coefficient x 10 %.
        assert r["actual"] == pytest.approx(abs(paper.PAPER_TABLE3[r["parameter"]]) * 0.1)

    m = res["montecarlo"]
    assert set(m) == CASE_KEYS
    assert all({"n", "mean", "sd", "converged"} <= set(v) for v in m.values())
    assert m["N+1/2"]["n"] == 40
    assert 0 <= m["N+1/2"]["beats_2N"] <= 40
    best = m["N+1/2"]["best"]
    assert best["quality"] == pytest.approx(max(best["quality"], m["N+1/2"]["mean"]))
    assert set(best["params"]) == set(paper.parameter_names("N+1"))

    s = res["simplification"]["2N/3"]
    assert s["error"] == pytest.approx(-0.01)
    assert s["paper"]["time_saved"] == pytest.approx(1 - 9.10 / 39.9)

    report = (out / "report.md").read_text()
    for heading in ("Table I", "Table II", "Table III", "Table IV", "Monte Carlo",
                    "Simplification"):
        assert f"## {heading}" in report
    assert "| N+1/3 | 5.6 |" in report
    for link in links(report):
        assert not os.path.isabs(link) and (out / link).is_file()
    assert "fig8_histograms.png" in links(report)

    # Rerunning resumes from the store: no Monte Carlo design is evaluated again.
    first, FakeEvaluator.calls = FakeEvaluator.calls, 0
    again = reproduce.run_paper(out, quick=True, workers=1, progress=False,
                                evaluator=FakeEvaluator)
    assert again["montecarlo"] == res["montecarlo"]
    assert FakeEvaluator.calls == first - 4 * 40
    said = capsys.readouterr().err
    assert said.count("resuming from") == 4 and "fresh in" not in said, said


def test_simplified_protocol_reported_side_by_side(tmp_path):
    res = reproduce.run_paper(tmp_path, n=12, quick=True, workers=1, progress=False,
                              evaluator=FakeEvaluator, simplify=12)
    sp = res["simplified_protocol"]
    assert sp["k"] == 12
    assert (tmp_path / sp["store"]).is_file() and sp["store"] != "study.sqlite"
    for key in CASE_KEYS:
        # The fake loses exactly 1 % with k = 12, on every design.
        err = sp["error_vs_unsimplified"][key]
        assert err["n"] == 12 and err["changed"] == 12
        assert err["mean"] == pytest.approx(-0.01) and err["max_abs"] == pytest.approx(0.01)
        assert sp["montecarlo"][key]["mean"] == pytest.approx(0.99 * res["montecarlo"][key]["mean"])
        assert sp["montecarlo"][key]["failed"] == 0
    # Same designs, quality scaled by 0.99: the elasticities (quality / mean) are unchanged.
    t3, t3s = res["table3"]["N+1/2"], sp["table3"]["N+1/2"]
    assert t3s["selected"] == t3["selected"]
    for name in t3["selected"]:
        assert t3s["coefficients"][name] == pytest.approx(t3["coefficients"][name])
    # The threshold stays the unsimplified 2N baseline.
    assert sp["montecarlo"]["N+1/2"]["beats_2N_threshold"] == res["table1"]["2N/2"]["float"]
    report = (tmp_path / "report.md").read_text()
    assert "### The paper's protocol: object force sets simplified to 12 vertices" in report
    assert "| ours, k = 12 | k = 12 − paper |" in report
    assert "| N+1, two fingers | paper | ours | ours, k = 12 |" in report
    assert "| 2N/3 |" in report.split("### The paper's protocol")[1]
    # Without the option the results and report carry no second protocol.
    plain = reproduce.run_paper(tmp_path / "plain", n=12, workers=1, progress=False,
                                evaluator=FakeEvaluator, quick=True)
    assert "simplified_protocol" not in plain
    assert "paper's protocol" not in (tmp_path / "plain" / "report.md").read_text()
    with pytest.raises(ValueError, match="at least 4"):
        reproduce.run_paper(tmp_path / "bad", n=12, evaluator=FakeEvaluator, simplify=3)


def test_failed_secondary_evaluation_is_reported_in_place(tmp_path):
    res = reproduce.run_paper(tmp_path, n=12, quick=True, workers=1, progress=False,
                              evaluator=FakeFailingLiteralGamma)
    report = (tmp_path / "report.md").read_text()
    row = res["table1"]["N+1/2"]
    assert row["float_literal_gamma"] is None and "did not converge" in row["float_literal_gamma_error"]
    assert row["float"] == pytest.approx(1.71)
    assert "| N+1/2 | 1.71 | 1.71 | 1.71 | +0 % | failed (2) |" in report
    assert "(2) N+1/2 float_literal_gamma: ArithmeticError: did not converge" in report
    assert res["montecarlo"]["2N/2"]["n"] == 12


def test_cli_options_reach_run_paper(monkeypatch, tmp_path):
    seen = {}
    monkeypatch.setattr(reproduce, "run_paper", lambda out, **kw: seen.update(out=out, **kw))
    assert reproduce.main(["--out", str(tmp_path), "--n", "7", "--seed", "3", "--workers", "2",
                           "--dask", "tcp://h:8786", "--no-resume", "--quick",
                           "--simplify", "12"]) == 0
    assert seen == {"out": str(tmp_path), "n": 7, "seed": 3, "workers": 2,
                    "dask": "tcp://h:8786", "resume": False, "progress": True, "quick": True,
                    "simplify": 12, "optimize_processes": 2}
    seen.clear()
    assert reproduce.main(["--out", str(tmp_path)]) == 0
    assert seen["simplify"] is None
    assert seen["optimize_processes"] == (os.cpu_count() or 1)  # the CLI's default: every core
    with pytest.raises(SystemExit):
        reproduce.main(["--n", "0"])
    with pytest.raises(SystemExit):
        reproduce.main(["--simplify", "3"])


def test_figures_from_fake_geometry(tmp_path):
    t = np.linspace(0, 2 * np.pi, 6, endpoint=False)
    ring = np.c_[np.cos(t), np.sin(t)] * 100
    prism = np.vstack([np.c_[ring, np.full(6, -50)], np.c_[ring, np.full(6, 50)]])
    faces = [list(range(6))[::-1], list(range(6, 12))] + [
        [k, (k + 1) % 6, (k + 1) % 6 + 6, k + 6] for k in range(6)]
    small = (prism * 0.5, faces)
    for path in (fig3_force_sets((prism, faces), small, tmp_path / "a.png",
                                 cone_edges=np.array([[0.5, -1, 0], [-0.5, -1, 0]])),
                 fig4b_simplification((prism, faces), small, tmp_path / "b.png"),
                 fig8_histograms([2.5, 2.6, 2.7], [1.5, 2.7, 1.6], 2.59, tmp_path / "c.png")):
        with open(path, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="vertices"):
        fig4b_simplification((prism[:, :2], faces), small, tmp_path / "d.png")


def test_quick_run_with_the_real_core_reproduces_table1(tmp_path):
    res = reproduce.run_paper(tmp_path, n=8, quick=True, workers=2, progress=False)
    for key, row in res["table1"].items():
        # SETUP.md: three-finger values to 4 figures, two-finger 0.5-0.7 % above.
        assert row["float"] == pytest.approx(row["paper"], rel=0.01), key
        if row["exact"] is not None:
            assert row["exact"] == pytest.approx(row["float"], rel=1e-9), key
    for key in ("2N/2", "N+1/2"):
        assert res["table1"][key]["float_literal_gamma"] == pytest.approx(
            res["table1"][key]["float"] / 2, rel=0.02)
    assert res["table4"]["baseline"]["ours"] == pytest.approx(1.709, rel=0.01)
    assert (tmp_path / "report.md").is_file()


def test_optimisations_in_worker_processes_match_one_process(tmp_path):
    """`tgq paper`'s six optimisations in two processes forked from the preloaded worker
    server give the rows one process gives (oracle: the same runs in this process; each run
    is seeded, so only the seconds may differ)."""
    def rows(processes, store):
        start = reproduce._start_worker_server() if processes > 1 else "spawn"
        opt = reproduce._Optimizations(paper, str(store), evaluations=40, workers=None, dask=None,
                                       progress=False, processes=processes, start_method=start)
        assert (opt.pool is not None) == (processes > 1)
        return opt.collect()

    one, two = rows(1, tmp_path / "one.sqlite"), rows(2, tmp_path / "two.sqlite")
    assert set(one) == set(two) and len(one) == 6
    for key in one:
        a, b = dict(one[key]), dict(two[key])
        assert a.pop("seconds") > 0 and b.pop("seconds") > 0
        assert a == b, key
    assert {part for _, part in one} == {"cases", "budget"}


def test_cancelled_optimisations_stop_their_workers(tmp_path):
    opt = reproduce._Optimizations(paper, str(tmp_path / "o.sqlite"), evaluations=2000, workers=None,
                                   dask=None, progress=False, processes=2,
                                   start_method=reproduce._start_worker_server())
    procs = list(opt.pool._processes.values())
    assert procs
    opt.cancel()
    for p in procs:
        p.join(timeout=10)
        assert not p.is_alive()
    assert opt.pool is None


def _published_numbers():
    """Every number in tgq.paper.published as text, as a report would print it."""
    from tgq.paper import published

    def walk(x):
        if isinstance(x, dict):
            for k, v in x.items():
                yield from walk(k)
                yield from walk(v)
        elif isinstance(x, (list, tuple)):
            for v in x:
                yield from walk(v)
        elif isinstance(x, (int, float)) and not isinstance(x, bool):
            yield x

    out = set()
    for name in dir(published):
        if name.startswith("PAPER_"):
            for x in walk(getattr(published, name)):
                if isinstance(x, int) and abs(x) < 20:
                    continue  # "2 fingers", "Table 3": too common to mean the paper's number
                out |= {repr(x), f"{x:g}", f"{abs(x):g}", f"{100 * abs(x):g} %"}
    return out


def test_report_writer_takes_every_paper_number_from_the_published_table():
    # Oracle: the text of the report functions' own literals. A paper number written there
    # (instead of read from tgq.paper.published) would go stale when the table is corrected.
    import ast
    import inspect
    import re

    tree = ast.parse(inspect.getsource(reproduce))
    numbers = _published_numbers()
    assert "2.59" in numbers and "23.7" in numbers and "15 %" in numbers  # the scan sees the table
    found = []
    for fn in tree.body:
        if isinstance(fn, ast.FunctionDef) and fn.name.startswith("_report"):
            for node in ast.walk(fn):
                if isinstance(node, ast.Constant) and isinstance(node.value, str):
                    for tok in numbers:
                        if re.search(rf"(?<![\w.]){re.escape(tok)}(?![\w]|\.\d)", node.value):
                            found.append((fn.name, tok, node.value))
    assert found == []
