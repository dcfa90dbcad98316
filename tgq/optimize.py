"""Maximise the grasp quality over design inputs in a box, with linear constraints.

Global search by CMA-ES (the ``cma`` package) in the box scaled to the unit cube, then a
local polish by SLSQP (scipy) with the one-sided derivatives of ``tgq.sensitivity`` as the
gradient and the linear constraints kept exactly, then a local-optimality check from those
derivatives: no feasible direction (a coordinate towards the inside of the box, or an
exchange along an active constraint) may raise the quality.

Every quality evaluation is numbered and written to the SQLite study store as it finishes.
CMA-ES with a fixed seed asks for the same points when it is told the same values, so a
killed run replays the stored evaluations bit for bit and goes on where it stopped.

The search space is a :class:`DesignSpace`: :class:`GraspInputs` varies numbers of a
grasp file (``tgq optimize FILE --vary 'fingers[*].max_tensions'``); the paper's design
families live in ``tgq.paper.PaperDesign``.
"""
from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _core, result_json
from .deprecation import warn_renamed
from .result_json import finite_or_none, fraction_text
from .evaluate import Evaluator, evaluate_rows
from .paths import expand_pattern, get_path, with_inputs

__all__ = ["LinearConstraint", "DesignSpace", "GraspInputs", "OptimizationResult", "optimize", "write_result"]


@dataclass(frozen=True)
class LinearConstraint:
    """``coefficients . x <= bound`` over a design space's parameters."""

    coefficients: Tuple[float, ...]
    bound: float
    label: str


class DesignSpace:
    """What ``optimize`` searches: named parameters in a box, linear constraints, and how a
    parameter vector becomes a grasp and gets its one-sided derivatives. Subclasses set
    ``names``, ``lower``, ``upper``, ``x0`` and ``constraints`` and implement the methods."""

    names: List[str]
    lower: np.ndarray
    upper: np.ndarray
    x0: np.ndarray
    constraints: List[LinearConstraint]
    label: str = "design"

    def grasp(self, x: np.ndarray):
        """The tgq.Grasp of parameter vector x."""
        raise NotImplementedError

    def evaluator(self) -> Callable[[Dict[str, float]], Tuple[float, bool]]:
        """A picklable callable name -> value dict -> (quality, force_closure)."""
        raise NotImplementedError

    def directions(self, model) -> List[Dict[str, float]]:
        """Per parameter, the change of the grasp's inputs (paths) per unit of it."""
        raise NotImplementedError

    @property
    def settings(self) -> dict:
        return {"space": self.label, "names": list(self.names), "lower": self.lower.tolist(),
                "upper": self.upper.tolist(),
                "constraints": [[list(c.coefficients), c.bound] for c in self.constraints]}

    def check(self) -> None:
        """Typed errors for empty boxes and constraints no point of the box satisfies."""
        if len(self.names) == 0:
            raise _core.InvalidInputError("params: expected at least one parameter to vary, got none")
        for n, lo, hi in zip(self.names, self.lower, self.upper):
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise _core.InvalidInputError(f"box: expected a finite interval lower < upper for {n}, got [{lo}, {hi}]")
        if not np.all((self.x0 >= self.lower) & (self.x0 <= self.upper)):
            raise _core.InvalidInputError("x0: expected a start inside the box")
        for c in self.constraints:
            a = np.asarray(c.coefficients)
            least = float(np.sum(np.where(a > 0, a * self.lower, a * self.upper)))
            if least > c.bound:
                raise _core.InvalidInputError(
                    f"{c.label}: infeasible in the box: its least value there is {least:g}, "
                    f"above the bound {c.bound:g}")


class _GraspInputEvaluator(Evaluator):
    """Picklable: the float quality of a grasp file with some inputs replaced; certified
    when the float path gives up."""

    certify_on_failure = True

    def __init__(self, text: str):
        self.text = text

    def grasp(self, params: Dict[str, float]):
        return with_inputs(_core.parse_grasp(self.text, "json"), params)

    def batch_rows(self, names, rows, threads, options):
        from .batch import grasp_input_rows

        return grasp_input_rows(self.text, names, rows, threads, **options)


class GraspInputs(DesignSpace):
    """Numbers of one grasp varied in a box relative to their values.

    ``patterns`` are input paths or patterns (``fingers[*].max_tensions``, see
    ``tgq.paths.expand_pattern``); every matched number x0 gets the box
    [box[0] x0, box[1] x0] (sorted), and zeros, which a relative box cannot move, are left
    fixed (listed in ``fixed``). ``budget`` adds, per finger, sum of its varied maximal
    tensions <= budget.
    """

    def __init__(self, grasp, patterns: Sequence[str], box=(0.8, 1.2), budget: Optional[float] = None):
        self.base = grasp
        self.text = grasp.to_json()
        data = json.loads(self.text)
        paths: List[str] = []
        for p in patterns:
            for q in expand_pattern(data, p):
                if q not in paths:
                    paths.append(q)
        values = [get_path(data, p) for p in paths]
        self.fixed = [p for p, v in zip(paths, values) if v == 0]
        self.names = [p for p, v in zip(paths, values) if v != 0]
        x0 = np.array([v for v in values if v != 0], dtype=float)
        a, b = float(box[0]), float(box[1])
        if not (0 <= a < b and math.isfinite(b)):
            raise _core.InvalidInputError(f"box: expected 0 <= lower < upper (factors of each value), got {box!r}")
        self.lower, self.upper, self.x0 = np.minimum(a * x0, b * x0), np.maximum(a * x0, b * x0), x0
        self.constraints = []
        if budget is not None:
            for f in range(len(data["fingers"])):
                coef = tuple(1.0 if n.startswith(f"fingers[{f}].max_tensions[") else 0.0 for n in self.names)
                if any(coef):
                    self.constraints.append(LinearConstraint(coef, float(budget), f"budget (fingers[{f}] tensions)"))
            if not self.constraints:
                raise _core.InvalidInputError("budget: expected some varied max_tensions to constrain, got none")
        self.label = "grasp"
        self.check()

    def grasp(self, x):
        return with_inputs(self.base, dict(zip(self.names, map(float, x))))

    def evaluator(self):
        return _GraspInputEvaluator(self.text)

    def directions(self, model):
        return [{n: 1.0} for n in self.names]

    def document(self, x) -> dict:
        return json.loads(self.grasp(x).to_json())


# ----------------------------------------------------------------------------- evaluation

#: seconds to wait for a Dask scheduler to answer: an address with nothing listening then
#: fails at once instead of after distributed's own 30 s
DASK_CONNECT_TIMEOUT = 5.0


def connect_scheduler(address):
    """A ``distributed.Client`` of the Dask scheduler at ``address``, or an
    ``InvalidInputError`` naming the address when none answers within
    ``DASK_CONNECT_TIMEOUT`` seconds."""
    from distributed import Client

    try:
        return Client(address, timeout=DASK_CONNECT_TIMEOUT)
    except (OSError, ValueError, TypeError) as exc:  # TimeoutError is an OSError
        raise _core.InvalidInputError(
            f"dask: expected the address of a running Dask scheduler, got {address!r} "
            f"(no scheduler answered within {DASK_CONNECT_TIMEOUT:g} s: {_first_line(exc)})") from None


def _first_line(exc) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


class _Runner:
    """Numbers evaluations, replays stored ones, runs new ones here, in a pool or on Dask,
    and writes each one to the store as soon as it is known."""

    def __init__(self, space, db, study, workers, dask, progress, total):
        self.space, self.db, self.study = space, db, study
        self.evaluate = space.evaluator()
        self.stored = {r.index: r for r in db.results(study)}
        self.count = 0
        self.records: List[Tuple[np.ndarray, float, Optional[bool]]] = []
        self.pool = self.client = None
        nworkers = max(1, int(workers or 1))
        if dask is not None:
            from distributed import Client

            self.client = dask if isinstance(dask, Client) else connect_scheduler(dask)
            self.own_client = not isinstance(dask, Client)
        elif nworkers > 1:
            from concurrent.futures import ProcessPoolExecutor

            self.pool = ProcessPoolExecutor(max_workers=nworkers)
        self.nworkers = nworkers
        self.bar = None
        if progress and sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc=f"optimize {space.label}", unit="eval", file=sys.stderr)

    def close(self):
        if self.bar is not None:
            self.bar.close()
        if self.pool is not None:
            self.pool.shutdown(cancel_futures=True)
        if self.client is not None and self.own_client:
            self.client.close()

    def __call__(self, xs: Sequence[np.ndarray]) -> List[float]:
        """Qualities of the points (NaN where the design failed)."""
        batch, results = [], {}
        for x in xs:
            x = [float(v) for v in x]
            index = self.count
            self.count += 1
            row = self.stored.get(index)
            if row is not None:
                if row.params != x:
                    raise _core.InvalidInputError(
                        f"store: evaluation {index} of the stored run was made at another point; "
                        "this run is not a continuation of it (use another store or --no-resume)")
                results[index] = (row.quality, row.force_closure)
            else:
                batch.append((index, x))
        if batch:
            chunks = [batch[k::self.nworkers] for k in range(self.nworkers)] if (self.pool or self.client) else [batch]
            chunks = [c for c in chunks if c]
            if self.client is not None:
                rows = [r for f in self.client.map(evaluate_rows, [self.evaluate] * len(chunks),
                                                   [self.space.names] * len(chunks), chunks, pure=False)
                        for r in f.result()]
            elif self.pool is not None:
                futures = [self.pool.submit(evaluate_rows, self.evaluate, self.space.names, c) for c in chunks]
                rows = [r for f in futures for r in f.result()]
            else:
                rows = evaluate_rows(self.evaluate, self.space.names, batch, None)  # every core
            params = dict(batch)
            rows = sorted(rows)
            self.db.add_results(self.study, [(index, params[index], q, fc, secs, err)
                                             for index, q, fc, secs, err in rows])
            for index, q, fc, _, _ in rows:
                results[index] = (q, fc)
        first = self.count - len(xs)
        out = []
        for k, x in enumerate(xs):
            q, fc = results[first + k]
            self.records.append((np.array(x, dtype=float), q, fc))
            out.append(q)
        if self.bar is not None:
            self.bar.update(len(xs))
            best = max((r[1] for r in self.records if math.isfinite(r[1])), default=math.nan)
            self.bar.set_postfix(best=f"{best:.4g}")
        return out


# ----------------------------------------------------------------------------- result

@dataclass
class OptimizationResult:
    """The best design found and how it was found."""

    names: List[str]
    x: np.ndarray
    quality: float
    quality_squared_exact: Optional[Fraction]
    certificate: str
    evaluations: int
    gradients: int
    seconds: float
    start_quality: float
    active_bounds: Dict[str, str]
    active_constraints: List[str]
    locally_optimal: bool
    improving_directions: List[str]
    history: List[float] = field(default_factory=list)   # best quality after each evaluation
    grasp: object = None

    def to_dict(self) -> dict:
        return {
            "quality": self.quality,
            "quality_squared_exact": fraction_text(self.quality_squared_exact),
            "certificate": self.certificate,
            "start_quality": finite_or_none(self.start_quality),
            "evaluations": self.evaluations,
            "gradients": self.gradients,
            "seconds": self.seconds,
            "params": dict(zip(self.names, self.x.tolist())),
            "active_bounds": self.active_bounds,
            "active_constraints": self.active_constraints,
            "locally_optimal": self.locally_optimal,
            "improving_directions": self.improving_directions,
        }


def _feasible(space, x, slack=1e-9) -> bool:
    for c in space.constraints:
        a = np.asarray(c.coefficients)
        if float(a @ x) > c.bound + slack * max(abs(c.bound), 1.0):
            return False
    return True


def _one_sided(space, x):
    """Quality and per-parameter (d_plus, d_minus) at x, and the local model."""
    from .sensitivities import sensitivity

    r = sensitivity(space.grasp(x), paths=[])
    dirs = space.directions(r._model)
    d = r.derivatives(dirs).reshape(len(dirs), 2)
    return r, d[:, 0], d[:, 1]


def _corner(space, d_plus, d_minus, q) -> np.ndarray:
    """The point the start's one-sided derivatives point to: each parameter at the bound its
    derivative favours. A parameter whose gain either way is below 1e-7 of the quality over
    its box width (``_locality``'s "no gain") stays at the start: the sign of a derivative
    that is 0 up to rounding would pick its bound at random."""
    span = space.upper - space.lower
    q = q if math.isfinite(q) and q > 0 else 1.0
    gain = np.maximum(d_plus, -d_minus)
    return np.where(gain <= 1e-7 * q / span, space.x0, np.where(d_plus > -d_minus, space.upper, space.lower))


def _locality(space, x, result, d_plus, d_minus, q) -> Tuple[bool, List[str], Dict[str, str], List[str]]:
    """Which feasible directions raise the quality, from the one-sided derivatives."""
    span = space.upper - space.lower
    tol_b = 1e-7 * span
    at_lo = x <= space.lower + tol_b
    at_hi = x >= space.upper - tol_b
    active = [c for c in space.constraints
              if float(np.asarray(c.coefficients) @ x) >= c.bound - 1e-7 * max(abs(c.bound), 1.0)]
    blocks_up = np.zeros(len(x), bool)
    blocks_down = np.zeros(len(x), bool)
    for c in active:
        a = np.asarray(c.coefficients)
        blocks_up |= a > 0
        blocks_down |= a < 0
    # A gain below 1e-7 of the quality over the whole box width is no gain.
    gain_tol = 1e-7 * max(q, 1e-300) / span
    improving = []
    for i, n in enumerate(space.names):
        if not at_hi[i] and not blocks_up[i] and d_plus[i] > gain_tol[i]:
            improving.append(f"+{n}")
        if not at_lo[i] and not blocks_down[i] and d_minus[i] < -gain_tol[i]:
            improving.append(f"-{n}")
    # Exchanges along an active constraint: raise one parameter, lower another at the same
    # constraint value.
    dirs = space.directions(result._model)
    for c in active:
        a = np.asarray(c.coefficients)
        members = [i for i in range(len(x)) if a[i] > 0]
        for i in members:
            for j in members:
                if i == j or at_hi[i] or at_lo[j]:
                    continue
                direction: Dict[str, float] = {}
                for k, w in ((i, 1.0 / a[i]), (j, -1.0 / a[j])):
                    for p, v in dirs[k].items():
                        direction[p] = direction.get(p, 0.0) + w * v
                up, _ = result.derivative(direction)
                if up > 1e-7 * max(q, 1e-300) / max(span[i], span[j]):
                    improving.append(f"+{space.names[i]}-{space.names[j]}")
    bounds = {n: ("lower" if at_lo[i] else "upper") for i, n in enumerate(space.names) if at_lo[i] or at_hi[i]}
    return not improving, improving, bounds, [c.label for c in active]


def _import_cma():
    """The ``cma`` package, imported without the modules it loads only for its own plots.

    cma 4 imports ``matplotlib.pyplot`` and ``scipy.stats`` at import time, each inside a
    ``try`` that falls back when the import fails: 1.9 s of its 2.2 s import (cma 4.6.0 on a
    2-core machine), paid again by every worker process of ``tgq paper``, and pyplot
    fixes matplotlib's backend for the whole process. tgq uses neither (no cma plots, no
    surrogate models), so the two are made unimportable while cma loads, unless the process
    has imported them already, and importable again right after. The search itself is the
    same: its random numbers and updates do not touch them. A program that wants
    ``cma.plot`` imports ``matplotlib.pyplot`` before calling ``optimize``."""
    if "cma" in sys.modules:
        return sys.modules["cma"]
    import warnings

    blocked = [m for m in ("matplotlib", "scipy.stats") if m not in sys.modules]
    for m in blocked:
        sys.modules[m] = None  # an import of it raises ImportError
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # cma's note that its plots are unavailable
            import cma
    finally:
        for m in blocked:
            if m in sys.modules and sys.modules[m] is None:
                del sys.modules[m]
    return cma


def optimize(space: DesignSpace, *, evaluations: int = 2000, seed: int = 2012, workers: Optional[int] = 1,
             dask=None, store=None, resume: bool = True, progress: bool = True, sigma: float = 0.3,
             polish: bool = True, certify_best: bool = True, exact: Optional[bool] = None) -> OptimizationResult:
    """Maximise the quality over ``space`` with at most ``evaluations`` quality evaluations.

    CMA-ES (``sigma``: initial step in box widths) from the space's start and from the
    corner its derivatives point to, then SLSQP from the best point with the one-sided
    derivatives as gradient (``gradients`` counts the points whose derivatives were computed,
    apart from the quality evaluations; each point once).
    ``store``: SQLite file of the evaluations (a temporary one if None); with ``resume`` a
    stored run is replayed and continued. ``workers`` processes, or ``dask`` (a
    ``distributed.Client`` or scheduler address), evaluate CMA-ES's populations.
    ``certify_best``: also compute the best design's exact q^2 (``quality_squared_exact``)
    and check its float quality exactly (``certificate``); the search itself is in float
    either way. ``exact`` is the deprecated spelling of ``certify_best``.
    """
    if exact is not None:
        warn_renamed("optimize(exact=...)", "optimize(certify_best=...)")
        certify_best = bool(exact)
    cma = _import_cma()
    from scipy.optimize import minimize
    from threadpoolctl import threadpool_limits

    from .store import StudyStore, code_version

    space.check()
    evaluations = int(evaluations)
    if evaluations < 10:
        raise _core.InvalidInputError(f"evaluations: expected at least 10, got {evaluations}")
    started = time.perf_counter()
    p = len(space.names)
    lo, span = space.lower, space.upper - space.lower
    to_x = lambda z: lo + np.clip(z, 0.0, 1.0) * span          # noqa: E731
    to_z = lambda x: (np.asarray(x, dtype=float) - lo) / span  # noqa: E731
    polish_budget = min(max(evaluations // 4, 20), evaluations // 2) if polish else 0
    cma_budget = evaluations - polish_budget - 2   # the start and the corner

    # One BLAS thread for the search's own linear algebra (CMA-ES's eigendecompositions, the
    # derivative programs' small solves): the answer's last bits then do not depend on the
    # machine's BLAS threading (with OpenBLAS's 2 threads here, a 40-evaluation 2N/2 run
    # ended 2.4e-15 away from one with 1), and a second thread only spins on matrices of
    # 25 x 25 at most (7.8 CPU-s against 5.2 for a 2N/2 run, the same wall time).
    blas = threadpool_limits(limits=1, user_api="blas")
    tmp = None
    if store is None:
        tmp = tempfile.TemporaryDirectory(prefix="tgq-optimize-")
        store = os.path.join(tmp.name, "optimize.sqlite")
    settings = dict(space.settings, algorithm="cma+slsqp", sigma=sigma, polish=polish)
    try:
        with StudyStore(store) as db:
            case = f"optimize {space.label}"
            if not resume:
                db.delete_study(case)
            study = db.open_study(case, evaluations, seed, space.names, settings=settings, code_version=code_version())
            run = _Runner(space, db, study, workers, dask, progress, evaluations)
            # The derivatives of a point are computed once: SLSQP's last gradient point is
            # where the kink search and the final check start. ``gradients`` counts points.
            derivatives: Dict[bytes, Tuple[object, np.ndarray, np.ndarray]] = {}

            def one_sided(x):
                nonlocal gradients
                key = np.asarray(x, dtype=float).tobytes()
                if key not in derivatives:
                    derivatives[key] = _one_sided(space, x)
                    gradients += 1
                return derivatives[key]

            gradients = 0
            try:
                q_start = run([space.x0])[0]
                # The corner the start's derivatives point to: every parameter at the bound
                # its one-sided derivative favours (kept only if it meets the constraints).
                result0, dp0, dm0 = one_sided(space.x0)
                corner = _corner(space, dp0, dm0, q_start)
                starts = [to_z(space.x0)]
                if _feasible(space, corner) and not np.array_equal(corner, space.x0):
                    run([corner])
                    starts.append(to_z(corner))

                q_ref = q_start if math.isfinite(q_start) and q_start > 0 else 1.0

                def penalty(x):
                    total = 0.0
                    for c in space.constraints:
                        a = np.asarray(c.coefficients)
                        total += max(0.0, float(a @ x) - c.bound) / max(abs(c.bound), 1e-300)
                    return 10.0 * q_ref * total

                per_start = max(cma_budget // len(starts), 1)
                for k, z0 in enumerate(starts):
                    es = cma.CMAEvolutionStrategy(
                        np.clip(z0, 0.0, 1.0), sigma if k == 0 else sigma / 2,
                        {"bounds": [0.0, 1.0], "seed": seed + k, "verbose": -9, "maxfevals": per_start})
                    used = 0
                    while not es.stop() and used < per_start:
                        zs = es.ask()
                        zs = zs[:max(1, per_start - used)] if used + len(zs) > per_start else zs
                        xs = [to_x(z) for z in zs]
                        qs = run(xs)
                        used += len(xs)
                        if len(zs) < es.popsize:
                            break
                        es.tell(zs, [(-q if math.isfinite(q) else 0.0) + penalty(x) for q, x in zip(qs, xs)])

                def best_feasible():
                    ok = [(q, x) for x, q, _ in run.records if math.isfinite(q) and _feasible(space, x)]
                    return max(ok, key=lambda t: t[0]) if ok else (math.nan, space.x0)

                q_best, x_best = best_feasible()
                if polish and math.isfinite(q_best):
                    left = evaluations - run.count

                    def value(z):
                        nonlocal left
                        if left <= 0:
                            raise StopIteration
                        left -= 1
                        q = run([to_x(z)])[0]
                        return -(q if math.isfinite(q) else 0.0)

                    def gradient(z):
                        _, dp, dm = one_sided(to_x(z))
                        # A subgradient for ascent: the one-sided slope that raises q.
                        return -np.where(dp > 0, dp, np.where(dm < 0, dm, 0.0)) * span

                    cons = [{"type": "ineq",
                             "fun": (lambda z, a=np.asarray(c.coefficients), b=c.bound: (b - a @ to_x(z)) / max(abs(b), 1e-300)),
                             "jac": (lambda z, a=np.asarray(c.coefficients), b=c.bound: -(a * span) / max(abs(b), 1e-300))}
                            for c in space.constraints]
                    try:
                        minimize(value, to_z(x_best), jac=gradient, method="SLSQP", bounds=[(0.0, 1.0)] * p,
                                 constraints=cons, options={"maxiter": 100, "ftol": 1e-12})
                    except (StopIteration, _core.TgqError):
                        pass  # out of evaluations, or a degenerate point: keep the best so far
                    q_best, x_best = best_feasible()
                    # SLSQP assumes a smooth objective and can stall at a kink short of a
                    # bound the one-sided derivatives point to: move each such coordinate
                    # towards that bound, the whole way first and then a quarter as far
                    # each time (the slope holds only up to the next kink), keeping the
                    # first step that raises the quality. (Only the whole way was tried
                    # before: a 2N/2 run then ended with -arm4,7 still improving.)
                    for _ in range(6):
                        if run.count >= evaluations:
                            break
                        try:
                            res, dp, dm = one_sided(x_best)
                        except _core.TgqError:
                            break
                        moved = False
                        for i in np.argsort(-np.maximum(dp, -dm) * span):
                            if run.count >= evaluations:
                                break
                            target = space.upper[i] if dp[i] > -dm[i] else space.lower[i]
                            if max(dp[i], -dm[i]) <= 1e-7 * q_best / span[i] or target == x_best[i]:
                                continue
                            for step in (1.0, 0.25, 0.0625, 0.015625):
                                if run.count >= evaluations:
                                    break
                                x = np.array(x_best)
                                x[i] = target if step == 1.0 else x_best[i] + step * (target - x_best[i])
                                if not _feasible(space, x):
                                    continue
                                q = run([x])[0]
                                if math.isfinite(q) and q > q_best:
                                    q_best, x_best, moved = q, x, True
                                    break
                        if not moved:
                            break
            finally:
                run.close()
            history, best = [], -math.inf
            for x, q, _ in run.records:
                if math.isfinite(q) and _feasible(space, x):
                    best = max(best, q)
                history.append(best if best > -math.inf else math.nan)
            total = run.count
    finally:
        blas.restore_original_limits()
        if tmp is not None:
            tmp.cleanup()

    g = space.grasp(x_best)
    q2, certificate = None, ""
    if certify_best:
        ex = _core.quality(g, "exact")
        q2 = ex.value_squared
        certificate = _core.quality(g, "float", True).certificate
    local, improving, bounds, active = True, [], {}, []
    try:
        res, dp, dm = one_sided(x_best)
        local, improving, bounds, active = _locality(space, x_best, res, dp, dm, q_best)
    except _core.TgqError as exc:  # no binding facet to differentiate at the best point
        local, improving = False, [f"not checked: {exc}"]
    return OptimizationResult(list(space.names), np.asarray(x_best, dtype=float), float(q_best), q2, certificate,
                              total, gradients, time.perf_counter() - started, float(q_start), bounds, active,
                              local, improving, history, g)


def write_result(result: OptimizationResult, space: DesignSpace, out) -> List[str]:
    """Write ``out/optimized.json`` (the best design as a tgq-grasp/1 file) and
    ``out/result.json`` (the CLI contract: quality, quality_squared_exact, evaluations,
    seconds, params, active_bounds, locally_optimal, and more). Returns their paths."""
    from pathlib import Path

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    grasp_path = out / "optimized.json"
    grasp_path.write_text(json.dumps(space.document(result.x), indent=2) + "\n")
    result_path = out / "result.json"
    d = result.to_dict()
    d["space"] = space.label
    d["box"] = {n: [float(a), float(b)] for n, a, b in zip(space.names, space.lower, space.upper)}
    d["history"] = result.history
    result_path.write_text(result_json.dumps(d, indent=2) + "\n")
    return [str(grasp_path), str(result_path)]
