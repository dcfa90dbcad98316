"""Monte Carlo design studies, as in the paper (section II-B-4).

Every design parameter (link lengths, maximal tensions, nonzero moment arms) is drawn
independently and uniformly in [0.8, 1.2] x its baseline value. Design ``i`` of a case is
drawn from its own generator, ``numpy.random.default_rng([seed, case_code, i])``, so any
design can be regenerated alone: the sample does not depend on ``n``, on the order in which
designs finish or on how many workers ran them, which is what makes a resumed study
identical to an uninterrupted one.

Designs are evaluated in chunks (one evaluation takes milliseconds, so one task per design
would be dominated by scheduling overhead) in a local process pool or on a Dask cluster,
and each result is committed to a :class:`tgq.store.StudyStore` as soon as its chunk
returns.
"""
from __future__ import annotations

import json
import math
import os
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..evaluate import Evaluator, evaluate_rows
from ..store import StudyStore, code_version

__all__ = [
    "LOW", "HIGH", "case_name", "case_code", "sample_design", "sample_designs",
    "TgqEvaluator", "StudyResults", "run_study", "convergence",
    "summarize", "count_above", "welch_p_value", "best_design", "code_version",
]

LOW, HIGH = 0.8, 1.2

# Fixed codes (not hash()) so the seed sequence of a case is the same in every process
# and every Python version.
_DESIGN_CODES = {"2N": 1, "N+1": 2}


def case_name(design: str, fingers: int) -> str:
    """The case label used as the study key, e.g. ``"N+1/2"``."""
    return f"{design}/{int(fingers)}"


def case_code(design: str, fingers: int) -> int:
    """The stable integer that identifies a case in the seed sequence."""
    try:
        return _DESIGN_CODES[design] * 100 + int(fingers)
    except KeyError:
        raise ValueError(f"design: expected one of {sorted(_DESIGN_CODES)}, got {design!r}") from None


def resolve_baseline(design: str, baseline: Optional[Dict[str, float]]) -> Tuple[List[str], np.ndarray]:
    """The parameter names and values of ``baseline`` (the design's own baseline if None),
    checked finite."""
    if baseline is None:
        from .. import paper  # lazily: the paper module may pull in the compiled core

        names = list(paper.parameter_names(design))
        values = paper.baseline_parameters(design)
        baseline = {k: values[k] for k in names}
    names = list(baseline)
    vec = np.array([float(baseline[k]) for k in names])
    if not np.all(np.isfinite(vec)):
        raise ValueError("baseline: expected finite parameter values")
    return names, vec


def sample_design(design: str, fingers: int, index: int, seed: int = 2012,
                  baseline: Optional[Dict[str, float]] = None) -> Dict[str, float]:
    """Parameters of design ``index`` of a case, as a dict name -> value."""
    names, vec = resolve_baseline(design, baseline)
    return dict(zip(names, _draw(vec, seed, case_code(design, fingers), index).tolist()))


def _draw(baseline_vec: np.ndarray, seed: int, code: int, index: int) -> np.ndarray:
    rng = np.random.default_rng([int(seed), int(code), int(index)])
    return baseline_vec * rng.uniform(LOW, HIGH, size=baseline_vec.shape[0])


def sample_designs(design: str, fingers: int, indices: Sequence[int], seed: int = 2012,
                   baseline: Optional[Dict[str, float]] = None) -> np.ndarray:
    """Parameter matrix (len(indices) x p) of the given designs, columns in baseline order."""
    names, vec = resolve_baseline(design, baseline)
    code = case_code(design, fingers)
    return np.array([_draw(vec, seed, code, i) for i in indices]).reshape(len(indices), len(names))


# --- evaluation --------------------------------------------------------------------------

class TgqEvaluator(Evaluator):
    """The default evaluator: builds the paper's grasp for a design and asks tgq for its quality
    (``tgq.evaluate.Evaluator``; a chunk goes through ``tgq.batch`` in one call).

    Picklable (plain attributes only) so it can be shipped to pool or Dask workers. Calling
    it with a dict name -> value returns ``(quality, force_closure)``.
    """

    def __init__(self, design: str, fingers: int, *, exact: bool = False,
                 simplify: Optional[int] = None, gamma: float = 0.0025):
        self.design, self.fingers = design, int(fingers)
        self.exact, self.simplify, self.gamma = bool(exact), simplify, float(gamma)

    @property
    def settings(self) -> dict:
        """What identifies the evaluation in the store (two runs must agree to share a study)."""
        return {"evaluator": "tgq.quality", "exact": self.exact, "simplify": self.simplify,
                "gamma": self.gamma}

    def grasp(self, params: Optional[Dict[str, float]] = None):
        """The tgq.Grasp of a design (the baseline when ``params`` is None)."""
        import tgq
        from .. import paper

        data = paper.grasp_dict(self.design, self.fingers, params, gamma=self.gamma)
        return tgq.parse_grasp(json.dumps(data), "json")

    def batch_rows(self, names, rows, threads, options):
        from .family import paper_rows

        return paper_rows(self.design, self.fingers, self.gamma, names, rows, threads, **options)

    def __repr__(self):
        return (f"TgqEvaluator({self.design!r}, {self.fingers}, exact={self.exact}, "
                f"simplify={self.simplify}, gamma={self.gamma})")


def _settings_of(evaluate) -> dict:
    settings = getattr(evaluate, "settings", None)
    if isinstance(settings, dict):
        return dict(settings)
    # Functions are named by themselves, callable instances by their class: the identity
    # of the computation, not of incidental options such as a test's artificial delay.
    target = evaluate if hasattr(evaluate, "__qualname__") else type(evaluate)
    return {"evaluator": f"{target.__module__}.{target.__qualname__}"}


# --- results -----------------------------------------------------------------------------

@dataclass
class StudyResults:
    """The stored results of a study, in index order.

    ``quality`` is NaN for failed designs (their message is in ``errors``); ``ok`` masks
    the designs that evaluated.
    """

    case: str
    names: List[str]
    baseline: np.ndarray
    indices: np.ndarray
    params: np.ndarray
    quality: np.ndarray
    force_closure: List[Optional[bool]]
    seconds: np.ndarray
    errors: Dict[int, str]

    @property
    def ok(self) -> np.ndarray:
        """Mask of the designs that produced a quality."""
        return np.isfinite(self.quality)

    def params_dict(self, row: int) -> Dict[str, float]:
        """Parameters of the design in ``row`` as a dict name -> value."""
        return dict(zip(self.names, self.params[row].tolist()))


def _load(store: StudyStore, study, baseline_vec: np.ndarray) -> StudyResults:
    rows = store.results(study)
    p = len(study.parameter_names)
    return StudyResults(
        case=study.case,
        names=list(study.parameter_names),
        baseline=baseline_vec,
        indices=np.array([r.index for r in rows], dtype=int),
        params=np.array([r.params for r in rows], dtype=float).reshape(len(rows), p),
        quality=np.array([r.quality for r in rows], dtype=float),
        force_closure=[r.force_closure for r in rows],
        seconds=np.array([r.seconds for r in rows], dtype=float),
        errors={r.index: r.error for r in rows if r.error},
    )


def _chunks(items: List, size: int) -> List[List]:
    return [items[k:k + size] for k in range(0, len(items), size)]


def run_study(design: str, fingers: int, n: int = 1000, seed: int = 2012, *, store=None,
              workers: Optional[int] = None, dask=None, progress: bool = True,
              evaluate: Optional[Callable] = None, chunk: Optional[int] = None,
              resume: bool = True, baseline: Optional[Dict[str, float]] = None) -> StudyResults:
    """Evaluate designs ``0..n-1`` of a case, skipping those already in the store.

    Parameters
    ----------
    design, fingers : the case, e.g. ``("N+1", 2)``.
    n, seed : number of designs and the study seed.
    store : path of the SQLite store (created if absent); None uses a temporary file.
    workers : local worker processes (default: all cores); 1 runs in this process.
    dask : a ``distributed.Client`` or a scheduler address; runs chunks on that cluster
        instead of the local pool.
    progress : show a tqdm bar on stderr (only when stderr is a terminal).
    evaluate : picklable callable ``params dict -> quality`` (or ``(quality, force_closure)``);
        default :class:`TgqEvaluator` ``(design, fingers)``.
    chunk : designs per task; default aims at ~8 tasks per worker, at most 64 designs each.
    resume : False deletes a stored study of this case first.
    baseline : dict name -> baseline value (default ``tgq.paper.baseline_parameters``).

    Returns
    -------
    StudyResults
        Every stored design in index order. Raises :class:`tgq.store.StoreMismatchError` if
        the store holds this case with other settings.
    """
    names, base = resolve_baseline(design, baseline)
    if evaluate is None:
        evaluate = TgqEvaluator(design, fingers)
    case = case_name(design, fingers)
    tmpdir = None
    if store is None:
        tmpdir = tempfile.TemporaryDirectory(prefix="tgq-study-")
        store = os.path.join(tmpdir.name, "study.sqlite")
    try:
        with StudyStore(store) as db:
            if not resume:
                db.delete_study(case)
            study = db.open_study(case, n, seed, names, settings=_settings_of(evaluate),
                                  code_version=code_version())
            todo = db.missing(study)
            if todo:
                _run(db, study, design, fingers, seed, base, names, todo, evaluate,
                     workers, dask, progress, chunk)
            return _load(db, study, base)
    finally:
        if tmpdir is not None:
            tmpdir.cleanup()


def _run(db, study, design, fingers, seed, base, names, todo, evaluate, workers, dask,
         progress, chunk):
    code = case_code(design, fingers)
    params = {i: _draw(base, seed, code, i).tolist() for i in todo}
    nworkers = max(1, int(workers or os.cpu_count() or 1))
    if chunk is None:
        chunk = max(1, min(64, math.ceil(len(todo) / (8 * nworkers))))
    tasks = _chunks([(i, params[i]) for i in todo], int(chunk))

    def persist(rows, bar):
        db.add_results(study, [(index, params[index], q, fc, secs, err) for index, q, fc, secs, err in rows])
        if bar is not None:
            bar.update(len(rows))

    def make_bar():
        if not progress or not sys.stderr.isatty():
            return None
        from tqdm import tqdm

        return tqdm(total=study.n, initial=study.n - len(todo), desc=study.case,
                    unit="design", file=sys.stderr, smoothing=0.1)

    if dask is not None:
        from distributed import Client
        from distributed import as_completed as dask_completed

        client = dask if isinstance(dask, Client) else Client(dask)
        try:
            futures = [client.submit(evaluate_rows, evaluate, names, t, pure=False)
                       for t in tasks]
            bar = make_bar()
            try:
                for fut in dask_completed(futures):
                    persist(fut.result(), bar)
            finally:
                if bar is not None:
                    bar.close()
        finally:
            if client is not dask:
                client.close()
    elif nworkers == 1 or hasattr(evaluate, "evaluate_many"):
        # A batch evaluator runs its chunks here on nworkers threads instead of processes.
        bar = make_bar()
        try:
            for t in tasks:
                persist(evaluate_rows(evaluate, names, t, nworkers), bar)
        finally:
            if bar is not None:
                bar.close()
    else:
        pool = ProcessPoolExecutor(max_workers=min(nworkers, len(tasks)))
        try:
            # Submit before the bar exists: the pool forks its workers on the first
            # submission, and forking while tqdm's monitor thread runs can deadlock a child.
            futures = [pool.submit(evaluate_rows, evaluate, names, t) for t in tasks]
            bar = make_bar()
            try:
                for fut in as_completed(futures):
                    persist(fut.result(), bar)
            finally:
                if bar is not None:
                    bar.close()
        except BaseException:
            # On an error or Ctrl-C, drop the queued chunks instead of finishing them.
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        pool.shutdown(wait=True)


# --- analysis ----------------------------------------------------------------------------

def _finite(qualities) -> np.ndarray:
    q = np.asarray(qualities, dtype=float)
    return q[np.isfinite(q)]


def convergence(qualities, tail: float = 0.2, tolerance: float = 0.02) -> dict:
    """The paper's convergence criterion over the designs in index order.

    Converged when the running mean and the running coefficient of variation (SD / mean)
    each vary by less than ``tolerance`` over the last ``tail`` fraction of iterations.
    "Vary" is measured strictly, as the range (max - min) of the running statistic over
    that tail relative to its final value. Returns ``mean_change``, ``cv_change`` (both as
    fractions) and ``converged``.
    """
    q = _finite(qualities)
    if q.size < 3:
        return {"mean_change": math.nan, "cv_change": math.nan, "converged": False}
    k = np.arange(1, q.size + 1)
    mean = np.cumsum(q) / k
    # Running SD (ddof=1) from running sums: qualities are O(1) N with a CV of ~0.1-0.3,
    # so the cancellation in sum(q^2) - k mean^2 costs only a few digits.
    sq = np.cumsum(q * q)
    var = np.full(q.size, np.nan)
    var[1:] = (sq[1:] - k[1:] * mean[1:] ** 2) / (k[1:] - 1)
    cv = np.sqrt(np.maximum(var, 0.0)) / mean
    start = max(1, int(math.floor((1.0 - tail) * q.size)) - 1)
    tail_mean, tail_cv = mean[start:], cv[start:]

    def change(x):
        spread = float(x.max() - x.min())
        if spread == 0.0:
            return 0.0
        return spread / abs(float(x[-1])) if x[-1] != 0 else math.inf

    mc, cc = change(tail_mean), change(tail_cv)
    return {"mean_change": mc, "cv_change": cc, "converged": bool(mc < tolerance and cc < tolerance)}


def summarize(qualities) -> dict:
    """n (evaluated designs), mean and SD (ddof=1) of the qualities."""
    q = _finite(qualities)
    return {"n": int(q.size), "mean": float(q.mean()) if q.size else math.nan,
            "sd": float(q.std(ddof=1)) if q.size > 1 else math.nan}


def count_above(qualities, threshold: float) -> int:
    """How many designs have a quality strictly greater than ``threshold``."""
    return int(np.sum(_finite(qualities) > threshold))


def welch_p_value(a, b) -> float:
    """Two-sided p-value of Welch's t-test that the finite qualities ``a`` and ``b`` have
    equal means (unequal variances; scipy.stats.ttest_ind(equal_var=False) gives the same).
    Written out with scipy.special because importing scipy.stats costs ``tgq paper`` about a
    second of CPU for this one number."""
    from scipy import special

    x, y = _finite(a), _finite(b)
    if x.size < 2 or y.size < 2:
        return math.nan
    vx, vy = x.var(ddof=1) / x.size, y.var(ddof=1) / y.size
    se2 = vx + vy
    if se2 == 0:
        return math.nan
    t = (x.mean() - y.mean()) / math.sqrt(se2)
    df = se2 * se2 / (vx * vx / (x.size - 1) + vy * vy / (y.size - 1))  # Welch-Satterthwaite
    return float(2 * special.stdtr(df, -abs(t)))


def best_design(results: StudyResults) -> dict:
    """The highest-quality design: index, quality, params dict and params / baseline."""
    if not results.ok.any():
        raise ValueError(f"study {results.case}: no design evaluated successfully")
    row = int(np.nanargmax(results.quality))
    return {"index": int(results.indices[row]), "quality": float(results.quality[row]),
            "params": results.params_dict(row),
            "relative": dict(zip(results.names, (results.params[row] / results.baseline).tolist()))}
