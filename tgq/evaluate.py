"""Evaluating many design points: the one route the Monte Carlo study and the optimiser share.

An evaluator is a picklable callable ``params dict -> (quality, force_closure)`` (a float or a
result object with ``value`` is accepted too: :func:`outcome`). :func:`evaluate_rows` runs a
chunk of numbered points through one: in a single call to its ``evaluate_many(names, rows,
threads)`` when it has one that answers (``tgq.batch``: C++ threads, no grasp text per
point), else point by point, recording a point's own typed failure with it.

:class:`Evaluator` is the base of the library's and the study's evaluators
(``tgq.optimize.GraspInputs``, ``tgq.paper``'s design families): a subclass says how a point
becomes a grasp (:meth:`Evaluator.grasp`) and, where it can, how a chunk becomes one batch
(:meth:`Evaluator.batch_rows`); the quality options and the fallback live here once.
"""
from __future__ import annotations

import math
import time
from typing import Dict, List, Optional, Sequence, Tuple

from . import _core, pipeline

__all__ = ["Evaluator", "evaluate_rows", "outcome"]

Row = Tuple[int, float, Optional[bool], float, Optional[str]]


def outcome(value) -> Tuple[float, Optional[bool]]:
    """``(quality, force_closure)`` of what an evaluator returned: a float, a
    ``(quality, force_closure)`` pair or a tgq result object."""
    if hasattr(value, "quality") or hasattr(value, "force_closure"):
        q = float(value.quality if hasattr(value, "quality") else value.value)   # tgq's, or the core's
        return q, bool(getattr(value, "force_closure", q > 0))
    if isinstance(value, tuple):
        q, fc = value
        return float(q), None if fc is None else bool(fc)
    q = float(value)
    return q, q > 0


def evaluate_rows(evaluate, names: Sequence[str], chunk: Sequence[Tuple[int, Sequence[float]]],
                  threads: Optional[int] = 1) -> List[Row]:
    """``[(index, params)] -> [(index, quality, force_closure, seconds, error)]``.

    An evaluator with ``evaluate_many`` gets the whole chunk at once (on ``threads`` threads;
    None: every core) unless it answers None. Otherwise point by point: ValueError and
    ArithmeticError (the families of tgq's typed errors: invalid or degenerate input,
    numerical failure) belong to a point and are recorded with it; anything else means the
    environment or the code is broken and aborts the run instead of filling a store with a
    thousand copies of one error.
    """
    many = getattr(evaluate, "evaluate_many", None)
    rows = many(names, [p for _, p in chunk], threads) if many is not None and chunk else None
    if rows is not None:
        return [(index,) + tuple(r) for (index, _), r in zip(chunk, rows)]
    out = []
    for index, params in chunk:
        start = time.perf_counter()
        try:
            q, fc = outcome(evaluate(dict(zip(names, params))))
            err = None
        except (ValueError, ArithmeticError) as exc:
            q, fc, err = math.nan, None, f"{type(exc).__name__}: {exc}"
        out.append((index, q, fc, time.perf_counter() - start, err))
    return out


class Evaluator:
    """A picklable evaluator of design points: ``grasp(params)`` builds a point's grasp and
    ``quality(grasp)`` evaluates it with this evaluator's options; calling it with a dict
    name -> value returns ``(quality, force_closure)``.

    Options (class or instance attributes): ``exact`` (exact arithmetic), ``simplify`` (object
    force sets simplified to that many vertices, or None), ``certify_on_failure`` (a float
    evaluation that gives up with NumericalError is recomputed certified, as the optimiser
    wants a number for every point). ``evaluate_many`` gives the same answers for a whole
    chunk through :meth:`batch_rows`, unless a subclass changed how one point is evaluated
    (then the batch would not be its answers, and it answers None).
    """

    exact: bool = False
    simplify: Optional[int] = None
    certify_on_failure: bool = False

    def grasp(self, params: Dict[str, float]):
        """The tgq.Grasp of a point."""
        raise NotImplementedError

    def batch_rows(self, names: Sequence[str], rows, threads: Optional[int], options: dict):
        """``(quality, force_closure, seconds, error)`` per row by ``tgq.batch`` with
        ``options`` (those of :func:`tgq.batch.quality_many`), or None when these names
        cannot be batched (the caller then goes point by point)."""
        return None

    @property
    def options(self) -> dict:
        """This evaluator's quality options, as :func:`tgq.batch.quality_many` takes them."""
        return {"exact": bool(self.exact), "simplify": self.simplify,
                "certify_on_failure": bool(self.certify_on_failure) and not self.exact}

    def quality(self, grasp):
        """tgq.quality of a grasp with this evaluator's options (the full result object)."""
        quality = pipeline.quality   # looked up at call time, so a test can stand in for it
        kwargs = {"exact": bool(self.exact)}
        if self.simplify is not None:
            kwargs["simplify"] = int(self.simplify)
        try:
            return quality(grasp, **kwargs)
        except _core.NumericalError:
            if not self.options["certify_on_failure"]:
                raise
            return quality(grasp, certified=True, **kwargs)   # the float path gave up

    def __call__(self, params: Dict[str, float]) -> Tuple[float, bool]:
        q, force_closure = outcome(self.quality(self.grasp(params)))
        return q, bool(force_closure)

    def evaluate_many(self, names, rows, threads=None):
        """Many points in one call: ``(quality, force_closure, seconds, error)`` per row, the
        answers of ``__call__``; None if they cannot be batched."""
        cls = type(self)
        owner = next(c for c in cls.__mro__ if "batch_rows" in c.__dict__)
        if any(getattr(cls, m) is not getattr(owner, m) for m in ("__call__", "quality", "grasp")):
            return None   # a subclass changed how one point is evaluated
        return self.batch_rows(names, rows, threads, self.options)
