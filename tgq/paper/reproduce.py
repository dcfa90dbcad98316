"""Reproduce the paper in one command: ``tgq paper --out DIR`` (or :func:`run_paper`).

Writes ``DIR/report.md`` (the paper's numbers, ours and their differences side by side,
with the figures), ``DIR/results.json`` (the same numbers, machine-readable) and the
figures; the Monte Carlo designs live in ``DIR/study.sqlite``, so an interrupted run
resumes where it stopped.

Choices that the paper leaves open, stated once here and in the report:

* gamma = 2.5 mm (see tgq.paper); Table I also shows the literal 1.25 mm reading.
* The Monte Carlo designs are evaluated without simplifying the object force sets: tgq is
  fast enough that the paper's reason to simplify (speed) is gone, so the study measures the
  true quality. Simplification to 12 vertices is reported separately, as its error and speed.
  ``--simplify K`` (``run_paper(simplify=K)``) additionally runs the same designs the paper's
  way, with every object force set simplified to K vertices, and reports that protocol's
  Monte Carlo summary and regressions next to the unsimplified ones.
* Table IV's "expected" uses our regression coefficient; its direction is our coefficient's
  sign, or the paper's when our model left the parameter out.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import sqlite3
import sys
import time
from typing import Callable, Dict, List, Optional

import numpy as np

from ..evaluate import outcome
from . import montecarlo as mc
from .montecarlo import TgqEvaluator, case_name
from .oat import one_at_a_time
from .regression import normalized_stepwise

__all__ = ["CASES", "run_paper", "main"]

#: The four cases in the paper's order.
CASES = (("2N", 2), ("N+1", 2), ("2N", 3), ("N+1", 3))
QUICK_N = 40
SIMPLIFY_K = 12
OPTIMIZE_EVALUATIONS = 2000
OPTIMIZE_QUICK = 150
#: Fig. 4b of the paper shows a set simplified to 10 vertices.
FIG4B_K = 10


_started = time.perf_counter()


def _say(msg: str) -> None:
    """A progress line on stderr, stamped with the seconds since the run started (so a slow
    stage shows, and how long each took)."""
    print(f"[tgq paper {time.perf_counter() - _started:6.1f} s] {msg}", file=sys.stderr, flush=True)


def _jsonable(x):
    """Plain JSON: NaN/inf become null (JSON has no NaN), numpy scalars become numbers."""
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, float)):
        x = float(x)
        return x if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def _timed(evaluate, params, repeat: int = 1):
    """(quality, median seconds over ``repeat`` calls)."""
    times, q = [], math.nan
    for _ in range(max(1, repeat)):
        start = time.perf_counter()
        q = outcome(evaluate(dict(params)))[0]
        times.append(time.perf_counter() - start)
    return q, float(np.median(times))


def _mean_sd(values) -> dict:
    v = np.asarray(values, dtype=float)
    return {"mean": float(v.mean()) if v.size else None,
            "sd": float(v.std(ddof=1)) if v.size > 1 else None, "n": int(v.size)}


# --- the steps ---------------------------------------------------------------------------

def _table1(make, paper) -> dict:
    out = {}
    for design, fingers in CASES:
        base = paper.baseline_parameters(design)
        row = {"paper": paper.PAPER_TABLE1[(design, fingers)],
               "float": outcome(make(design, fingers)(base))[0]}
        # The secondary columns must not sink the whole reproduction: a failure of that
        # one evaluation is reported in place of the number.
        columns = [("exact", {"exact": True})]
        if fingers == 2:
            columns.append(("float_literal_gamma", {"gamma": paper.LITERAL_GAMMA}))
        for col, kw in columns:
            try:
                row[col] = outcome(make(design, fingers, **kw)(base))[0]
            except (ValueError, ArithmeticError) as exc:
                row[col], row[col + "_error"] = None, f"{type(exc).__name__}: {exc}"
        out[case_name(design, fingers)] = row
        _say(f"Table I {case_name(design, fingers)}: paper {row['paper']:.3g} N, "
             f"ours {row['float']:.4g} N")
    return out


def _table2(make, paper, studies, m_float: int, m_exact: int) -> dict:
    out = {}
    for design, fingers in CASES:
        res = studies[(design, fingers)]
        mean, sd = paper.PAPER_TABLE2_SECONDS[(design, fingers)]
        row = {"paper": {"mean": mean, "sd": sd, "simplified_vertices": SIMPLIFY_K},
               "float": _mean_sd(res.seconds[res.ok])}
        rows = [res.params_dict(k) for k in np.flatnonzero(res.ok)[:max(m_float, m_exact)]]
        for key, kw, m in (("float_simplified", {"simplify": SIMPLIFY_K}, m_float),
                           ("exact", {"exact": True}, m_exact),
                           ("exact_simplified", {"exact": True, "simplify": SIMPLIFY_K}, m_exact)):
            ev, times, failed = make(design, fingers, **kw), [], 0
            for p in rows[:m]:
                try:
                    times.append(_timed(ev, p)[1])
                except (ValueError, ArithmeticError):
                    failed += 1
            row[key] = {**_mean_sd(times), "failed": failed}
        out[case_name(design, fingers)] = row
    return out


def _montecarlo(paper, studies, table1) -> dict:
    out = {}
    for design, fingers in CASES:
        res = studies[(design, fingers)]
        q = res.quality[res.ok]
        s = mc.summarize(q)
        conv = mc.convergence(q)
        row = {"n": s["n"], "mean": s["mean"], "sd": s["sd"], "converged": conv["converged"],
               "mean_change": conv["mean_change"], "cv_change": conv["cv_change"],
               "failed": int((~res.ok).sum())}
        out[case_name(design, fingers)] = row
    threshold = table1["2N/2"]["float"]
    res = studies[("N+1", 2)]
    best = mc.best_design(res)
    q2n, qn1 = studies[("2N", 2)].quality, res.quality
    out["N+1/2"].update({
        "beats_2N": mc.count_above(qn1, threshold),
        "beats_2N_threshold": threshold,
        "best": {"quality": best["quality"], "index": best["index"], "params": best["params"],
                 "relative": best["relative"]},
        "paper": {"beats_2N": paper.PAPER_NP1_BEATING_2N, "best_quality": paper.PAPER_NP1_BEST_QUALITY},
        # The paper: the two-finger means differ at p < 0.00001.
        "p_mean_differs_from_2N": mc.welch_p_value(q2n, qn1),
    })
    return out


def _table3(paper, studies, label: str = "regression") -> dict:
    out = {}
    for design, fingers in CASES:
        res = studies[(design, fingers)]
        fit = normalized_stepwise(res.params, res.quality, res.names, res.baseline)
        row = {
            "r2": fit.r2,
            "coefficients": {n: fit.coefficients.get(n) for n in res.names},
            "ci": {n: (list(fit.conf_int[n]) if n in fit.conf_int else None) for n in res.names},
            "pvalues": {n: fit.pvalues.get(n) for n in res.names},
            "selected": fit.selected,
        }
        if (design, fingers) == ("N+1", 2):
            row["paper"] = {n: paper.PAPER_TABLE3.get(n) for n in res.names}
            row["paper_ci"] = {n: (list(paper.PAPER_TABLE3_CI[n]) if n in paper.PAPER_TABLE3_CI
                                   else None) for n in res.names}
            row["paper_r2"] = paper.PAPER_TABLE3_R2
        out[case_name(design, fingers)] = row
        _say(f"{label} {case_name(design, fingers)}: R^2 = {fit.r2:.3f}, "
             f"{len(fit.selected)} of {len(res.names)} parameters significant")
    return out


def _table4(make, paper, table3) -> dict:
    coefs = table3["N+1/2"]["coefficients"]
    names = list(paper.PAPER_TABLE4)
    step = abs(next(iter(paper.PAPER_TABLE4.values()))[0])  # the paper's +-10 %
    oat = one_at_a_time("N+1", 2, names, coefs, step=step, evaluate=make("N+1", 2),
                        fallback_signs={k: v[0] for k, v in paper.PAPER_TABLE4.items()})
    rows = []
    for r in oat["rows"]:
        change, p_quality, p_actual = paper.PAPER_TABLE4[r["parameter"]]
        p_coef = paper.PAPER_TABLE3[r["parameter"]]
        rows.append({**r, "change": r["sign"] * oat["step"], "paper_change": change,
                     "paper_quality": p_quality, "paper_coefficient": p_coef,
                     "paper_expected": abs(p_coef) * abs(change), "paper_actual": p_actual})
    return {"baseline": {"paper": paper.PAPER_NP1_2FINGER_BASELINE, "ours": oat["baseline"]},
            "step": oat["step"], "rows": rows}


def _simplification(make, paper, repeat: int) -> dict:
    out = {}
    for design, fingers in CASES:
        base = paper.baseline_parameters(design)
        key = case_name(design, fingers)
        q_full, t_full = _timed(make(design, fingers), base, repeat)
        q_s, t_s = _timed(make(design, fingers, simplify=SIMPLIFY_K), base, repeat)
        row = {"k": SIMPLIFY_K, "quality": q_full, "quality_simplified": q_s,
               "error": q_s / q_full - 1 if q_full else None,
               "seconds": t_full, "seconds_simplified": t_s,
               "time_saved": 1 - t_s / t_full if t_full > 0 else None}
        if (design, fingers) in paper.PAPER_SIMPLIFICATION_SECONDS:
            pf, ps = paper.PAPER_SIMPLIFICATION_SECONDS[(design, fingers)]
            row["paper"] = {"seconds": pf, "seconds_simplified": ps, "time_saved": 1 - ps / pf,
                            "max_error": paper.PAPER_SIMPLIFICATION_MAX_ERROR}
        out[key] = row
    return out


def _simplified_protocol(make, paper, studies, table1, k: int, store: str, *, n, seed,
                         workers, dask, progress, resume) -> dict:
    """The paper's protocol: the same designs evaluated with object force sets simplified
    to ``k`` vertices (in their own store, since the evaluation differs), with the Monte
    Carlo summary and regressions of those qualities and their per-design error against the
    unsimplified study. The 2N threshold stays Table I's unsimplified baseline."""
    simplified = {}
    for design, fingers in CASES:
        _say(f"paper's protocol, k = {k}: Monte Carlo {case_name(design, fingers)}")
        simplified[(design, fingers)] = mc.run_study(
            design, fingers, n=n, seed=seed, store=store, workers=workers, dask=dask,
            progress=progress, evaluate=make(design, fingers, simplify=k), resume=resume)
    errors = {}
    for key, res in simplified.items():
        full = studies[key]
        if not np.array_equal(full.indices, res.indices) or not np.allclose(full.params, res.params):
            raise RuntimeError(f"{case_name(*key)}: the simplified study holds other designs "
                               "than the unsimplified one")
        rel = res.quality / full.quality - 1
        rel = rel[np.isfinite(rel)]
        errors[case_name(*key)] = {
            "n": int(rel.size),
            "mean": float(rel.mean()) if rel.size else None,
            "max_abs": float(np.abs(rel).max()) if rel.size else None,
            "changed": int(np.sum(np.abs(rel) > 1e-9)),
        }
    return {"k": k, "store": os.path.basename(store),
            "table3": _table3(paper, simplified, f"regression, k = {k},"), "montecarlo": _montecarlo(paper, simplified, table1),
            "error_vs_unsimplified": errors}


def _optimize_case(space, evaluations: int, store: str, workers, dask, progress) -> dict:
    """``tgq optimize`` on one design space, as the report keeps it (module level: a worker
    process runs it)."""
    from ..optimize import optimize

    r = optimize(space, evaluations=evaluations, workers=workers, dask=dask, store=store, progress=progress)
    return {"quality": r.quality, "quality_squared_exact": r.to_dict()["quality_squared_exact"],
            "certificate": r.certificate, "evaluations": r.evaluations, "gradients": r.gradients,
            "seconds": r.seconds, "active_bounds": r.active_bounds,
            "active_constraints": r.active_constraints, "locally_optimal": r.locally_optimal,
            "improving_directions": r.improving_directions,
            "relative": {n: v / b for n, v, b in zip(r.names, r.x.tolist(), space.x0.tolist())},
            "history": r.history}


def _start_worker_server() -> str:
    """Start, in the background, the process that the optimisation workers are forked from,
    with tgq's optimiser, the paper's designs and SciPy's optimisers already imported (0.6 s
    per process, measured with warm caches; a spawned worker pays it again), and return the
    start method to use ("forkserver"; "spawn" where there is none). The server is a fresh
    interpreter, so its forks share none of this process's threads or HiGHS state, which a
    plain fork would copy half-made. ``cma`` is not preloaded: imported directly it loads
    matplotlib and scipy.stats (``tgq.optimize._import_cma`` says why it avoids that)."""
    import multiprocessing
    from multiprocessing import forkserver

    if "forkserver" not in multiprocessing.get_all_start_methods():
        return "spawn"
    forkserver.set_forkserver_preload(["tgq.optimize", "tgq.paper", "tgq.sensitivities", "scipy.optimize"])
    forkserver.ensure_running()
    return "forkserver"


class _Optimizations:
    """``tgq optimize`` on every case in the Monte Carlo box, beside the study's best design,
    and N+1 under the 2N tension budget beside the 2N baseline (the paper's question).

    The six runs are independent (each its own study in ``store``, each seeded). With
    ``processes`` > 1 they start in that many worker processes when this object is made, and
    run while the caller goes on; ``collect`` waits for them. With one process they run in
    ``collect``. The results are the same either way."""

    def __init__(self, paper, store: str, *, evaluations: int, workers, dask, progress,
                 processes: int = 1, start_method: str = "spawn"):
        self.evaluations, self.store = evaluations, store
        self.workers, self.dask, self.progress = workers, dask, progress
        # The 2N runs take about three times the N+1 ones (their derivative points):
        # submitted first, they do not leave one worker finishing alone.
        self.jobs = [(case_name(d, f), "cases", paper.PaperDesign(d, f))
                     for d, f in sorted(CASES, key=lambda c: c[0] != "2N")]
        self.jobs += [(case_name("N+1", f), "budget",
                       paper.PaperDesign("N+1", f, budget=paper.BASELINE_TENSION_SUM)) for f in (2, 3)]
        self.pool, self.futures = None, {}
        self.pending = {(key, part) for key, part, _ in self.jobs}
        processes = max(1, min(int(processes), len(self.jobs)))
        if processes > 1 and dask is None:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            self.pool = ProcessPoolExecutor(processes, mp_context=multiprocessing.get_context(start_method))
            for key, part, space in self.jobs:
                self._said("optimising", key, part)
                self.futures[(key, part)] = self.pool.submit(_optimize_case, space, evaluations, store, None,
                                                             None, False)

    def _said(self, what, key, part, row=None) -> None:
        budget = " under the 2N tension budget (1000 N)" if part == "budget" else ""
        if row is None:
            _say(f"{what} {key}{budget} ({self.evaluations} evaluations at most)")
        else:
            _say(f"{what} {key}{budget}: {row['quality']:.5g} N after {row['evaluations']} evaluations and "
                 f"{row['gradients']} derivative points")

    def cancel(self) -> None:
        """Stop the workers without waiting for their runs (each run's evaluations are in
        the store already, so a rerun resumes them)."""
        if self.pool is not None:
            for proc in list((getattr(self.pool, "_processes", None) or {}).values()):
                proc.terminate()
            self.pool.shutdown(wait=False, cancel_futures=True)
            self.pool = None

    def collect(self, part: Optional[str] = None) -> Dict[tuple, dict]:
        """(case, "cases" or "budget") -> the run's row, for the runs of ``part`` (every run
        when None), waiting for the workers (or, with one process, running them now)."""
        rows = {}
        for key, p, space in self.jobs:
            if part is not None and p != part:
                continue
            self.pending.discard((key, p))
            if self.pool is not None:
                rows[(key, p)] = self.futures[(key, p)].result()
            else:
                self._said("optimising", key, p)
                rows[(key, p)] = _optimize_case(space, self.evaluations, self.store, self.workers, self.dask,
                                                self.progress)
            self._said("optimised", key, p, rows[(key, p)])
        if self.pool is not None and not self.pending:
            self.pool.shutdown()
            self.pool = None
        return rows


def _optimization(rows, evaluations: int, studies, table1) -> dict:
    """The report's optimisation section: each case's run beside the study's best design,
    and N+1 under the budget beside the 2N baseline."""
    out = {"evaluations": evaluations, "cases": {}, "budget": {}}
    for design, fingers in CASES:
        key = case_name(design, fingers)
        row = rows[(key, "cases")]
        res = studies[(design, fingers)]
        mc_best = mc.best_design(res)
        row["montecarlo_best"] = {"quality": mc_best["quality"], "index": mc_best["index"], "n": int(res.ok.sum())}
        out["cases"][key] = row
    for fingers in (2, 3):
        key = case_name("N+1", fingers)
        row = rows[(key, "budget")]
        row["baseline_2N"] = table1[case_name("2N", fingers)]["float"]
        out["budget"][key] = row
    return out


def _sensitivities(paper, table3, table4) -> dict:
    """The exact one-sided elasticities of the N+1 two-finger baseline beside the paper's
    regression (Table III) and ours, and the +-10 % predictions they make beside Table IV."""
    sens = paper.sensitivity("N+1", 2)
    rows = {}
    for name, s in sens.items():
        rows[name] = {**s, "paper": paper.PAPER_TABLE3.get(name),
                      "regression": table3["N+1/2"]["coefficients"].get(name)}
    q0 = table4["baseline"]["ours"]
    predictions = []
    for r in table4["rows"]:
        s = sens[r["parameter"]]
        e = s["elasticity_plus"] if r["change"] > 0 else s["elasticity_minus"]
        predictions.append({"parameter": r["parameter"], "change": r["change"],
                            "predicted": e * r["change"], "actual": r["actual"],
                            "regression_expected": r["expected"], "paper_actual": r["paper_actual"],
                            "quality": r["quality"], "baseline": q0})
    return {"case": "N+1/2", "elasticities": rows, "table4": predictions}


def _cone_edges(contact: dict) -> np.ndarray:
    """Edge directions of a contact's friction pyramid as the grasp format defines them."""
    n = np.asarray(contact["normal"], dtype=float)
    n /= np.linalg.norm(n)
    ref = np.asarray(contact.get("cone_reference", [1.0, 0.0, 0.0]), dtype=float)
    if "cone_reference" not in contact and abs(n @ ref) > 1 - 1e-12:
        ref = np.array([0.0, 1.0, 0.0])
    t = ref - (ref @ n) * n
    t /= np.linalg.norm(t)
    k, mu = int(contact.get("cone_edges", 8)), float(contact["friction"])
    ang = 2 * np.pi * np.arange(k) / k
    return n + mu * (np.cos(ang)[:, None] * t + np.sin(ang)[:, None] * np.cross(n, t))


def _figures(out_dir, paper, studies, table1) -> Dict[str, str]:
    """Write the figures; returns name -> file name."""
    import tgq

    from . import figures

    out: Dict[str, str] = {}
    q2n, qn1 = studies[("2N", 2)].quality, studies[("N+1", 2)].quality
    out["fig8"] = os.path.basename(figures.fig8_histograms(
        q2n, qn1, table1["2N/2"]["float"], os.path.join(out_dir, "fig8_histograms.png")))
    grasp = TgqEvaluator("2N", 2).grasp()
    tip = tgq.fingertip_force_set(grasp, 0)
    cut = tgq.object_force_set(grasp, 0)
    edges = _cone_edges(paper.grasp_dict("2N", 2)["contacts"][0])
    out["fig3"] = os.path.basename(figures.fig3_force_sets(
        tip, cut, os.path.join(out_dir, "fig3_force_sets.png"), cone_edges=edges,
        title="2N baseline, top finger: fingertip force set and its friction-cone cut"))

    # The paper's Fig. 4b shows a set with more vertices than its target; take the
    # baseline contact with the most object-set vertices.
    best = None
    for design, fingers in CASES:
        grasp = TgqEvaluator(design, fingers).grasp()
        for i in range(fingers):
            s = tgq.object_force_set(grasp, i)
            if best is None or len(s.vertices) > len(best[2].vertices):
                best = (design, fingers, s, grasp, i)
    design, fingers, before, grasp, i = best
    after = tgq.object_force_set(grasp, i, simplify=FIG4B_K)
    out["fig4b"] = os.path.basename(figures.fig4b_simplification(
        before, after, os.path.join(out_dir, "fig4b_simplification.png"),
        title=f"{design} baseline, {fingers}-finger grasp, contact {i + 1}: object force "
              f"set simplified to {FIG4B_K} vertices by edge collapse"))
    return out


# --- report ------------------------------------------------------------------------------

def _f(x, digits=4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}g}"


def _pct(x, digits=3) -> str:
    return "–" if x is None else f"{100 * x:+.{digits}g} %"


def _share(x) -> str:
    return "–" if x is None else f"{100 * x:.2g} %"


def _rel(ours, paper) -> Optional[float]:
    return None if ours is None or paper in (None, 0) else ours / paper - 1


def _percent(x, digits=3) -> str:
    return f"{100 * x:.{digits}g} %"


def _mm(metres) -> str:
    return f"{1e3 * metres:g} mm"


def _report(info, results, figs) -> str:
    """The markdown report. Every number of the paper it prints comes from tgq.paper.published
    (through the results or directly), none is written here."""
    from .. import paper

    t1, t2, t3, t4 = (results[k] for k in ("table1", "table2", "table3", "table4"))
    mcr, simp = results["montecarlo"], results["simplification"]
    sp = results.get("simplified_protocol")
    L: List[str] = []
    add = L.append
    add("# Inouye, Kutch & Valero-Cuevas (IEEE T-RO 2012), reproduced with tgq\n")
    add(f"Generated {info['date']} by tgq {info['code_version']}; {info['n']} Monte Carlo designs "
        f"per case, seed {info['seed']}, store `{info['store']}`. Soft-finger constant "
        f"gamma = {_mm(paper.RECONSTRUCTED_GAMMA)} (the value that reproduces the published two-finger "
        f"numbers; the paper's literal {_mm(paper.LITERAL_GAMMA)} is shown alongside). Monte Carlo "
        f"designs are evaluated without simplification (the paper simplified to "
        f"{paper.PAPER_SIMPLIFIED_VERTICES} vertices for speed)"
        + (f"; the paper's protocol, object force sets simplified to {sp['k']} vertices, is "
           "shown alongside" if sp else "") + ".\n")
    if info.get("evaluator"):
        add(f"Evaluator: `{info['evaluator']}`.\n")

    add("## Table I: baseline grasp quality (N)\n")
    add("| case | paper | ours (float) | ours (exact) | float vs paper | "
        f"gamma = {_mm(paper.LITERAL_GAMMA)} (literal) |")
    add("|---|---|---|---|---|---|")
    notes = []

    def cell(r, col):
        if r.get(col) is not None:
            return _f(r[col], 6)
        if f"{col}_error" in r:
            notes.append(f"{r['key']} {col}: {r[f'{col}_error']}")
            return f"failed ({len(notes)})"
        return "–"

    for key, r in t1.items():
        r = {**r, "key": key}
        add(f"| {key} | {r['paper']} | {_f(r['float'], 6)} | {cell(r, 'exact')} | "
            f"{_pct(_rel(r['float'], r['paper']))} | {cell(r, 'float_literal_gamma')} |")
    add("")
    for k, note in enumerate(notes, 1):
        add(f"({k}) {note}  ")
    if notes:
        add("")

    add("## Table II: time per evaluation, mean (SD)\n")
    k = paper.PAPER_SIMPLIFIED_VERTICES
    add(f"The paper's times are {paper.PAPER_MACHINE}, with object force sets simplified to {k} "
        "vertices; ours are per design, including building and parsing the grasp, on this machine.\n")
    add(f"| case | paper (s, k = {k}) | ours (ms): float | float, k = {SIMPLIFY_K} | exact | "
        f"exact, k = {SIMPLIFY_K} |")
    add("|---|---|---|---|---|---|")

    def ms(d):
        if d.get("mean") is None:
            return "–"
        sd = "–" if d.get("sd") is None else f"{1e3 * d['sd']:.3g}"
        return f"{1e3 * d['mean']:.3g} ({sd}), n = {d['n']}"

    for key, r in t2.items():
        add(f"| {key} | {r['paper']['mean']} ({r['paper']['sd']}) | {ms(r['float'])} | "
            f"{ms(r['float_simplified'])} | {ms(r['exact'])} | {ms(r['exact_simplified'])} |")
    add("")

    add("## Monte Carlo study\n")
    lo, hi = paper.PAPER_MC_RANGE
    conv = paper.PAPER_MC_CONVERGENCE
    add(f"Every parameter uniform in [{lo}, {hi}] x baseline, independently. Converged: the "
        f"running mean and coefficient of variation each vary by less than {_percent(conv['tolerance'])} "
        f"over the last {_percent(conv['tail'])} of designs (the paper's criterion; variation measured as "
        "the range over that tail relative to the final value).\n")
    add("| case | n | mean (N) | SD (N) | mean varies | CV varies | converged | failed |")
    add("|---|---|---|---|---|---|---|---|")
    for key, r in mcr.items():
        add(f"| {key} | {r['n']} | {_f(r['mean'])} | {_f(r['sd'])} | "
            f"{_share(r['mean_change'])} | {_share(r['cv_change'])} | "
            f"{'yes' if r['converged'] else 'no'} | {r['failed']} |")
    add("")
    r = mcr["N+1/2"]
    rs = sp["montecarlo"]["N+1/2"] if sp else None

    def beats_row(label, paper_cell, fmt):
        add(f"| {label} | {paper_cell} | {fmt(r)} |" + (f" {fmt(rs)} |" if rs else ""))

    add("| N+1, two fingers | paper | ours |" + (f" ours, k = {sp['k']} |" if sp else ""))
    add("|---|---|---|" + ("---|" if sp else ""))
    beats_row("designs above the 2N baseline", f"{r['paper']['beats_2N']} of {paper.PAPER_MC_ITERATIONS}",
              lambda x: f"{x['beats_2N']} of {x['n']} (threshold {_f(x['beats_2N_threshold'])} N)")
    beats_row("best design (N)", r["paper"]["best_quality"],
              lambda x: f"{_f(x['best']['quality'])} (design {x['best']['index']})")
    for name, label in (("tension1", "tension 1"), ("arm1,1", "moment arm 1,1")):
        beats_row(f"best: {label} vs baseline", _pct(paper.PAPER_NP1_BEST_RELATIVE[name], 2),
                  lambda x, name=name: _pct(x["best"]["relative"].get(name, 1) - 1, 2))
    beats_row("p, 2N and N+1 means equal (Welch)", f"< {np.format_float_positional(paper.PAPER_MEANS_DIFFER_P)}",
              lambda x: f"{x['p_mean_differs_from_2N']:.2g}")
    add("")
    if sp:
        add(f"### The paper's protocol: object force sets simplified to {sp['k']} vertices\n")
        add("The same designs, evaluated with every object force set simplified first, as the "
            "paper did for speed. Error = simplified / unsimplified quality − 1 per design; "
            "the 2N threshold above stays Table I's unsimplified baseline.\n")
        add("| case | mean (N) | SD (N) | converged | failed | R^2 | designs changed | "
            "mean error | largest error |")
        add("|---|---|---|---|---|---|---|---|---|")
        for key, m in sp["montecarlo"].items():
            e, t = sp["error_vs_unsimplified"][key], sp["table3"][key]
            add(f"| {key} | {_f(m['mean'])} | {_f(m['sd'])} | {'yes' if m['converged'] else 'no'} "
                f"| {m['failed']} | {t['r2']:.3f} | {e['changed']} of {e['n']} | "
                f"{_pct(e['mean'], 2)} | {_share(e['max_abs'])} |")
        add("")
    add("![Fig. 8: two-finger Monte Carlo histograms](" + figs["fig8"] + ")\n")

    add("## Table III: stepwise regression, N+1, two fingers (elasticities)\n")
    add(f"Stepwise OLS, empty start model, entry at p < {paper.PAPER_STEPWISE_P_ENTER:g} (the paper's), "
        "removal at p > 0.10 (MATLAB's stepwisefit default); parameters / baseline, quality / mean.\n")
    r = t3["N+1/2"]
    rs = sp["table3"]["N+1/2"] if sp else None
    add(f"R^2: paper {r['paper_r2']}, ours {r['r2']:.3f}"
        + (f", ours with k = {sp['k']} (the paper's protocol) {rs['r2']:.3f}" if rs else "")
        + ".\n")
    extra = f" ours, k = {sp['k']} | k = {sp['k']} − paper |" if rs else ""
    add("| parameter | paper | paper 95 % CI | ours | our 95 % CI | ours − paper |" + extra)
    add("|---|---|---|---|---|---|" + ("---|---|" if rs else ""))

    def ci(c):
        return "–" if c is None else f"({c[0]:.3g}, {c[1]:.3g})"

    def diff(o, p):
        return "–" if p is None or o is None else f"{o - p:+.3f}"

    for name in r["coefficients"]:
        p, o = r["paper"][name], r["coefficients"][name]
        line = (f"| {name} | {_f(p, 3)} | {ci(r['paper_ci'][name])} | {_f(o, 3)} | "
                f"{ci(r['ci'][name])} | {diff(o, p)} |")
        if rs:
            o_s = rs["coefficients"][name]
            line += f" {_f(o_s, 3)} | {diff(o_s, p)} |"
        add(line)
    for name, intended in paper.PAPER_TABLE3_CI_INTENDED.items():
        add(f"\n(The paper prints {ci(paper.PAPER_TABLE3_CI[name])} for {name}, almost surely a typo "
            f"for about {ci(intended)}.)\n")
    add("Other cases (not in the paper):\n")
    add("| case | R^2 | significant elasticities, in order of entry |")
    add("|---|---|---|")
    for key, rr in t3.items():
        if key == "N+1/2":
            continue
        terms = ", ".join(f"{n} {rr['coefficients'][n]:+.3f}" for n in rr["selected"]) or "none"
        add(f"| {key} | {rr['r2']:.3f} | {terms} |")
    add("")

    add("## Table IV: one parameter at a time, N+1, two fingers\n")
    b = t4["baseline"]
    step = abs(next(iter(paper.PAPER_TABLE4.values()))[0])
    add(f"Baseline quality: paper {b['paper']} N, ours {_f(b['ours'], 5)} N. Expected = "
        f"|coefficient| x {_percent(step)}; actual = re-evaluated quality / baseline − 1.\n")
    add("| change | paper quality | ours | paper coef. | our coef. | paper expected | "
        "our expected | paper actual | our actual |")
    add("|---|---|---|---|---|---|---|---|---|")
    for row in t4["rows"]:
        add(f"| {row['parameter']} {row['change']:+.0%} | {row['paper_quality']} | "
            f"{_f(row['quality'], 4)} | {row['paper_coefficient']} | {_f(row['coefficient'], 3)} | "
            f"{_pct(row['paper_expected'])} | {_pct(row['expected'])} | "
            f"{_pct(row['paper_actual'])} | {_pct(row['actual'])} |")
    diffs = [row for row in t4["rows"] if row["paper_change"] != row["change"]]
    if diffs:
        add("\nDirection differs from the paper for: " + ", ".join(d["parameter"] for d in diffs))
    add("")

    add(f"## Simplification of the object force sets to {SIMPLIFY_K} vertices\n")
    saved = sorted((1 - s / f, key, f, s) for key, (f, s) in paper.PAPER_SIMPLIFICATION_SECONDS.items())
    add(f"Paper: < {_percent(paper.PAPER_SIMPLIFICATION_MAX_ERROR)} quality error; time saved "
        + " to ".join(f"{_percent(x, 2)} ({d}, {n} fingers: {f} → {s} s)" for x, (d, n), f, s in saved) + ".\n")
    add("| baseline | quality (N) | k = 12 (N) | error | ms | k = 12 ms | "
        "time saved | paper time saved |")
    add("|---|---|---|---|---|---|---|---|")
    for key, s in simp.items():
        paper_saved = f"{s['paper']['time_saved']:.0%}" if "paper" in s else "–"
        add(f"| {key} | {_f(s['quality'], 5)} | {_f(s['quality_simplified'], 5)} | "
            f"{_pct(s['error'])} | {1e3 * s['seconds']:.3g} | "
            f"{1e3 * s['seconds_simplified']:.3g} | {s['time_saved']:.0%} | {paper_saved} |")
    add("")

    if results.get("sensitivity"):
        _report_sensitivity(add, results["sensitivity"])
    if results.get("optimization"):
        _report_optimization(add, results["optimization"], figs)

    add("## Figures 3 and 4b\n")
    for key, caption in (("fig3", "Fig. 3: a fingertip force set and its cut by the friction cone"),
                         ("fig4b", "Fig. 4b: an object force set before and after simplification")):
        add(f"![{caption}]({figs[key]})\n")
    return "\n".join(L) + "\n"


def _report_sensitivity(add, sens) -> None:
    from .. import paper

    add("## Exact sensitivities of the N+1 two-finger baseline (beside Table III)\n")
    add("One-sided elasticities p/q dq/dp from the binding facets' first-order programs "
        "(`tgq.paper.sensitivity`), not from a regression: + for an increase of the "
        "parameter, - for a decrease (they differ at a kink). Every finger shares the design. "
        "Beside them, the paper's stepwise regression (Table III) and ours over the Monte Carlo "
        f"designs; a regression averages over the whole [{paper.PAPER_MC_RANGE[0]}, {paper.PAPER_MC_RANGE[1]}] "
        "x baseline box, the elasticity is local.\n")
    add("| parameter | elasticity + | elasticity - | paper (regression) | ours (regression) |")
    add("|---|---|---|---|---|")
    for name, r in sens["elasticities"].items():
        add(f"| {name} | {_f(r['elasticity_plus'], 3)} | {_f(r['elasticity_minus'], 3)} | "
            f"{_f(r['paper'], 3)} | {_f(r['regression'], 3)} |")
    step = abs(next(iter(paper.PAPER_TABLE4.values()))[0])
    add(f"\n### Table IV: +-{_percent(step)} changes predicted by the elasticities\n")
    add("| change | predicted by the elasticity | predicted by our regression | actual (tgq) | "
        "paper actual |")
    add("|---|---|---|---|---|")
    for r in sens["table4"]:
        add(f"| {r['parameter']} {r['change']:+.0%} | {_pct(r['predicted'])} | "
            f"{_pct(r['regression_expected'])} | {_pct(r['actual'])} | {_pct(r['paper_actual'])} |")
    add("")


def _report_optimization(add, opt, figs) -> None:
    from .. import paper

    add("## Optimisation: the best design in the Monte Carlo box\n")
    lo, hi = paper.PAPER_MC_RANGE
    add(f"`tgq optimize`: CMA-ES in the [{lo}, {hi}] x baseline box, then SLSQP with the exact "
        f"one-sided derivatives, at most {opt['evaluations']} quality evaluations (gradients "
        f"counted apart). The Monte Carlo best is the best of this report's study.\n")
    add("| case | Monte Carlo best (N) | designs | optimized (N) | evaluations | gradients | seconds | "
        "parameters at a bound | locally optimal |")
    add("|---|---|---|---|---|---|---|---|---|")
    for key, r in opt["cases"].items():
        m = r["montecarlo_best"]
        add(f"| {key} | {_f(m['quality'], 4)} | {m['n']} | {_f(r['quality'], 5)} | {r['evaluations']} | "
            f"{r['gradients']} | {r['seconds']:.1f} | {len(r['active_bounds'])} of {len(r['relative'])} | "
            f"{'yes' if r['locally_optimal'] else 'no: ' + ', '.join(r['improving_directions'])} |")
    add("")
    if figs.get("optimization"):
        add(f"![best quality against evaluations]({figs['optimization']})\n")
    add("### Can N+1 match 2N with the same tension budget?\n")
    budget = f"{paper.BASELINE_TENSION_SUM:g} N"
    add(f"N+1 optimised with each finger's maximal tensions summing to at most {budget}, the 2N "
        "baseline's total, against the 2N baseline.\n")
    add(f"| case | 2N baseline (N) | N+1 optimized under {budget} (N) | evaluations | seconds | "
        "active constraints |")
    add("|---|---|---|---|---|---|")
    for key, r in opt["budget"].items():
        add(f"| {key} | {_f(r['baseline_2N'], 4)} | {_f(r['quality'], 5)} | {r['evaluations']} | "
            f"{r['seconds']:.1f} | {', '.join(r['active_constraints']) or 'none'} |")
    add("")


# --- entry points ------------------------------------------------------------------------

def run_paper(out_dir, *, n: int = 1000, seed: int = 2012, workers: Optional[int] = None,
              dask=None, resume: bool = True, progress: bool = True, quick: bool = False,
              evaluator: Optional[Callable] = None, simplify: Optional[int] = None,
            optimize_processes: int = 1) -> dict:
    """Reproduce every table and figure of the paper into ``out_dir``.

    ``n`` designs per case (``quick`` caps it at 40 and shortens the timing samples);
    ``workers``/``dask`` as in :func:`tgq.paper.montecarlo.run_study`; ``optimize_processes``
    runs the six optimisations side by side in that many worker processes, started once the
    timed work is done and running while the regressions and figures are made (``tgq
    paper`` uses every core; a script that asks for more than 1 needs the ``if __name__ ==
    "__main__":`` guard that such processes require); ``resume=False`` discards
    the stored designs of ``out_dir/study.sqlite``. ``evaluator`` is a factory with
    :class:`tgq.paper.montecarlo.TgqEvaluator`'s signature, ``(design, fingers, *, exact=False,
    simplify=None, gamma=0.0025) -> picklable callable params -> quality`` (default
    TgqEvaluator: the real tgq core). ``simplify=k`` also runs every Monte Carlo design the
    paper's way, object force sets simplified to k vertices (store
    ``out_dir/study_simplified<k>.sqlite``), and adds ``results["simplified_protocol"]``:
    its Monte Carlo summary, regressions and per-design error against the unsimplified
    study. Returns the dict written to ``results.json``.
    """
    if simplify is not None and int(simplify) < 4:
        raise ValueError(f"simplify: expected at least 4 vertices, got {simplify}")
    from .. import paper

    global _started
    _started = time.perf_counter()
    make = evaluator or TgqEvaluator
    if quick:
        n = min(int(n), QUICK_N)
    os.makedirs(out_dir, exist_ok=True)
    store = os.path.join(out_dir, "study.sqlite")
    info = {"date": _dt.datetime.now().isoformat(timespec="seconds"), "n": n, "seed": seed,
            "code_version": mc.code_version(), "store": os.path.basename(store),
            "evaluator": None if evaluator is None else getattr(evaluator, "__qualname__", repr(evaluator)),
            "simplify": simplify}

    _say(f"writing to {out_dir}; Table I baselines")
    table1 = _table1(make, paper)

    studies = {}
    client = None
    if isinstance(dask, str):
        from ..optimize import connect_scheduler

        client = dask = connect_scheduler(dask)  # one connection for all four studies
    # Said of the store as it was before this run: the first study creates it.
    resuming = resume and os.path.exists(store)
    try:
        for design, fingers in CASES:
            _say(f"Monte Carlo {case_name(design, fingers)}: {n} designs "
                 f"({'resuming from' if resuming else 'fresh in'} {store})")
            studies[(design, fingers)] = mc.run_study(
                design, fingers, n=n, seed=seed, store=store, workers=workers, dask=dask,
                progress=progress, evaluate=make(design, fingers), resume=resume)
        protocol = None
        if simplify is not None:
            protocol = _simplified_protocol(
                make, paper, studies, table1, int(simplify),
                os.path.join(out_dir, f"study_simplified{int(simplify)}.sqlite"), n=n, seed=seed,
                workers=workers, dask=dask, progress=progress, resume=resume)
    finally:
        if client is not None:
            client.close()

    # The timed work (the study's per-design seconds above, Table II's exact runs and the
    # simplification below) runs before the optimisation workers start, on an otherwise
    # idle machine; the worker server's imports (one process) overlap the single-threaded
    # timings.
    optimizing = evaluator is None  # a test's stand-in evaluator has no derivatives nor grasps
    processes = 1 if quick else max(1, int(optimize_processes))  # a quick run's are shorter than a start
    parallel = optimizing and processes > 1 and dask is None
    start_method = _start_worker_server() if parallel else "spawn"
    _say("timings (Table II) and simplification")
    table2 = _table2(make, paper, studies, 3 if quick else 20, 2 if quick else 5)
    simplification = _simplification(make, paper, 2 if quick else 5)
    opt = None
    if optimizing:
        opt = _Optimizations(paper, os.path.join(out_dir, "optimize.sqlite"),
                             evaluations=OPTIMIZE_QUICK if quick else OPTIMIZE_EVALUATIONS, workers=workers,
                             dask=dask, progress=progress, processes=processes if parallel else 1,
                             start_method=start_method)
    try:
        _say("regressions (Table III)")
        table3 = _table3(paper, studies)
        _say("one-at-a-time checks (Table IV)")
        table4 = _table4(make, paper, table3)
        montecarlo = _montecarlo(paper, studies, table1)

        results = {"table1": table1, "table2": table2, "table3": table3, "table4": table4,
                   "montecarlo": montecarlo, "simplification": simplification}
        if protocol is not None:
            results["simplified_protocol"] = protocol
        if optimizing:
            _say("sensitivities (exact one-sided elasticities)")
            results["sensitivity"] = _sensitivities(paper, table3, table4)
        _say("figures")
        # These figures need none of the optimisations' results: drawn while the workers run.
        figs: Dict[str, str] = _figures(out_dir, paper, studies, table1)
        if opt is not None:
            # The cases' runs are submitted first; their figure is drawn while the budget
            # runs finish.
            rows = opt.collect("cases")
            from . import figures

            curves = {key: (rows[(key, "cases")]["history"], studies[(d, f)].quality)
                      for d, f in CASES for key in [case_name(d, f)]}
            figs["optimization"] = os.path.basename(figures.fig_optimization(
                curves, os.path.join(out_dir, "optimization.png")))
            rows.update(opt.collect("budget"))
            results["optimization"] = _optimization(rows, opt.evaluations, studies, table1)
    except BaseException:
        if opt is not None:
            opt.cancel()  # or the interpreter's exit would wait for the workers' runs
        raise
    results = _jsonable(results)
    with open(os.path.join(out_dir, "results.json"), "w") as fh:
        json.dump(results, fh, indent=2)
        fh.write("\n")
    with open(os.path.join(out_dir, "report.md"), "w") as fh:
        fh.write(_report(info, results, figs))
    _say(f"done: {os.path.join(out_dir, 'report.md')}")
    return results


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="tgq paper",
        description="Reproduce Inouye, Kutch & Valero-Cuevas (IEEE T-RO 2012): tables, "
                    "Monte Carlo study, regression and figures.")
    p.add_argument("-o", "--out", default="paper-results",
                   help="output directory (report.md, results.json, figures, study.sqlite)")
    p.add_argument("--n", type=int, default=1000, help="Monte Carlo designs per case (default 1000)")
    p.add_argument("--seed", type=int, default=2012, help="study seed (default 2012)")
    p.add_argument("--workers", type=int, default=None,
                   help="local worker processes (default: all cores), for the Monte Carlo designs "
                        "and the six optimisations")
    p.add_argument("--dask", default=None, metavar="ADDRESS",
                   help="run the Monte Carlo designs on this Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--no-resume", action="store_true",
                   help="discard designs already stored in OUT/study.sqlite")
    p.add_argument("--quick", action="store_true",
                   help=f"a fast smoke run ({QUICK_N} designs per case)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument("--simplify", type=int, default=None, metavar="K",
                   help="also evaluate every design the paper's way, object force sets "
                        f"simplified to K vertices (the paper used {SIMPLIFY_K}), and report "
                        "both protocols side by side")
    return p


def main(argv=None) -> int:
    """CLI entry point (``tgq paper ...``). Returns the process exit status."""
    args = _parser().parse_args(argv)
    if args.n < 1:
        _parser().error(f"--n: expected a positive count, got {args.n}")
    if args.workers is not None and args.workers < 1:
        _parser().error(f"--workers: expected a positive count, got {args.workers}")
    if args.simplify is not None and args.simplify < 4:
        _parser().error(f"--simplify: expected at least 4 vertices, got {args.simplify}")
    from .. import _core

    try:
        run_paper(args.out, n=args.n, seed=args.seed, workers=args.workers, dask=args.dask,
                  resume=not args.no_resume, progress=not args.no_progress, quick=args.quick,
                  simplify=args.simplify, optimize_processes=args.workers or os.cpu_count() or 1)
    except (_core.TgqError, ValueError) as e:  # a bad option, an unreachable scheduler, a foreign store
        print(f"tgq: error: {e}", file=sys.stderr)
        return 2
    except sqlite3.DatabaseError as e:
        print(f"tgq: error: --out: expected a usable store in {args.out!r}, got {e}", file=sys.stderr)
        return 2
    except OSError as e:  # the output directory or a file in it cannot be written
        reason = "a file, not a directory, is there" if isinstance(e, FileExistsError) else (e.strerror or str(e))
        if e.filename is not None and str(e.filename) != str(args.out):
            reason += f": {str(e.filename)!r}"
        print(f"tgq: error: --out: expected a place that can be written, got {str(args.out)!r} ({reason})",
              file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
