"""Batch evaluation: the qualities of many parameter vectors of one design family in one call.

A :class:`DesignTemplate` is a grasp whose numeric inputs (the paths ``tgq.input_paths``
names, e.g. ``fingers[0].max_tensions[2]``) are driven by parameter slots; a slot may drive
several inputs, each with a coefficient. :func:`quality_many` evaluates every row of an
n x p parameter matrix in C++, on a few threads with the GIL released, with no grasp text or
Python dict per design; a row whose grasp is invalid (or degenerate, or numerically hopeless)
is reported with its typed error, never as a silent 0.

The paper's design family as a template is ``tgq.paper.family.PaperFamily`` (the study's side).
The evaluators of the Monte Carlo study and of ``tgq.optimize`` reach this module through
``tgq.evaluate`` (one route for both: a chunk in one call, design by design only where a
chunk cannot be batched).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from .deprecation import renamed_attribute
from .pipeline import simplify_count
from .result_json import strict

__all__ = ["DesignTemplate", "BatchResult", "quality_many"]

# RowStatus codes of the core, by the Python names of the errors they stand for.
_ERROR_NAMES = {1: "InvalidInputError", 2: "DegenerateInputError", 3: "NumericalError", 4: "TgqError"}

Slot = Union[str, Sequence[Tuple[str, float]]]


class DesignTemplate:
    """A grasp with parameter slots.

    ``slots``: one entry per parameter (column of the matrix), either an input path (the
    parameter is written there as is) or a list of ``(path, coefficient)`` pairs (each input
    gets coefficient x parameter). Inputs no slot names keep the grasp's values. Raises
    ``InvalidInputError`` naming ``slots[k][j].path`` for a path that names no input of the
    grasp or an input written twice.
    """

    def __init__(self, grasp, slots: Sequence[Slot]):
        if not isinstance(grasp, _core.Grasp):
            raise _core.InvalidInputError(f"grasp: expected a tgq.Grasp, got {type(grasp).__name__}")
        if isinstance(slots, str):
            raise _core.InvalidInputError(f"slots: expected a list of paths or of (path, coefficient) lists, got {slots!r}")
        norm = [[(s, 1.0)] if isinstance(s, str) else [(p, c) for p, c in s] for s in slots]
        self._core = _core.DesignTemplate(grasp, norm)
        self.slots = norm

    @property
    def parameters(self) -> int:
        """Number of slots (columns of a parameter matrix)."""
        return self._core.parameters

    @property
    def grasp(self):
        """The template's own grasp (every slot at the value the grasp holds)."""
        return self._core.grasp

    def instantiate(self, x) -> _core.Grasp:
        """The validated grasp of one parameter vector."""
        return self._core.instantiate([float(v) for v in x])


@dataclass
class BatchResult:
    """Per-row outcome of :func:`quality_many`: ``quality`` (N, NaN where the row failed),
    ``force_closure``, ``errors`` (None, or ``"InvalidInputError: ..."`` etc., the spelling a
    study store records), ``seconds`` (the row's own evaluation time) and ``certified`` (rows
    the float path gave up on and ``certify_on_failure`` recomputed)."""

    quality: np.ndarray
    force_closure: np.ndarray
    errors: List[Optional[str]]
    seconds: np.ndarray
    certified: np.ndarray

    value = renamed_attribute("value", "quality")

    def to_dict(self) -> dict:
        """Per-row lists, strict JSON (a failed row's quality is null)."""
        return strict({"quality": self.quality, "force_closure": self.force_closure, "errors": self.errors,
                       "seconds": self.seconds, "certified": self.certified})

    @property
    def ok(self) -> np.ndarray:
        """Mask of the rows that produced a quality."""
        return np.array([e is None for e in self.errors], dtype=bool)

    def rows(self) -> List[Tuple[float, Optional[bool], float, Optional[str]]]:
        """``(quality, force_closure, seconds, error)`` per row, as the study runners store
        them (force_closure None where the row failed)."""
        return [(float(q), None if e else bool(fc), float(s), e)
                for q, fc, s, e in zip(self.quality, self.force_closure, self.seconds, self.errors)]


def _threads(threads) -> int:
    if threads is None:
        return 0
    t = int(threads)
    if t < 1:
        raise _core.InvalidInputError(f"threads: expected a number >= 1 (or None for every core), got {threads!r}")
    return t


def quality_many(template: DesignTemplate, parameters, *, exact: bool = False, certified: bool = False,
                 simplify: Optional[int] = None, conservative: bool = False, certify_on_failure: bool = False,
                 threads: Optional[int] = None, max_iterations: int = 200000) -> BatchResult:
    """The quality of every row of ``parameters`` (n x template.parameters).

    Options as ``tgq.quality``; ``certify_on_failure`` recomputes certified the float rows
    whose iteration gives up (as ``tgq optimize`` does); ``threads`` defaults to every core
    (and is never more than the cores).
    """
    core = template._core if isinstance(template, DesignTemplate) else template
    if not isinstance(core, _core.DesignTemplate):
        raise _core.InvalidInputError(f"template: expected a tgq.batch.DesignTemplate, got {type(template).__name__}")
    try:
        P = np.asarray(parameters, dtype=float)
    except (TypeError, ValueError):
        raise _core.InvalidInputError(f"parameters: expected an n x {core.parameters} array of numbers, "
                                      f"got {type(parameters).__name__}") from None
    if P.ndim == 1 and P.size == 0:
        P = P.reshape(0, core.parameters)
    k = 0 if simplify is None else simplify_count(simplify)
    r = _core.quality_many(core, P, "exact" if exact else "float", bool(certified), k, bool(conservative),
                           bool(certify_on_failure), _threads(threads), int(max_iterations))
    errors = [None if s == 0 else f"{_ERROR_NAMES.get(int(s), 'TgqError')}: {m}"
              for s, m in zip(r["status"], r["message"])]
    return BatchResult(r["value"], r["force_closure"], errors, r["seconds"], r["certified"])


_GRASP_TEMPLATES: dict = {}


def grasp_input_rows(text: str, names, rows, threads=None, **options):
    """``(quality, force_closure, seconds, error)`` of a grasp file (JSON text) with the
    inputs ``names`` set to each row, as ``tgq.paths.with_inputs`` would set them, or None
    when a name is no slot path of the template (the caller then goes design by design)."""
    key = (text, tuple(names))
    t = _GRASP_TEMPLATES.get(key)
    if t is None:
        try:
            t = DesignTemplate(_core.parse_grasp(text, "json"), list(names))
        except _core.InvalidInputError:
            return None
        if len(_GRASP_TEMPLATES) > 16:
            _GRASP_TEMPLATES.clear()
        _GRASP_TEMPLATES[key] = t
    return quality_many(t, np.asarray(rows, dtype=float).reshape(len(rows), len(names)), threads=threads,
                        **options).rows()
