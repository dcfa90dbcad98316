"""The paper's design family as a batch template (``tgq.batch``), the study's side of batch
evaluation.

:class:`PaperFamily` drives link lengths, tensions and moment-arm magnitudes shared by every
finger, joint angles ``q1..q4``, and the bases placed so that each fingertip stays on its
contact point. That placement is the one input derived nonlinearly from the parameters; it is
computed here for all rows at once, with the same floating-point operations
``paper.grasp_dict`` uses, so a batch gives the same bits as building and evaluating each
grasp alone (tests/test_batch.py checks that).
"""
from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .. import _core
from ..batch import BatchResult, DesignTemplate, quality_many
from . import baselines as paper

__all__ = ["PaperFamily", "paper_rows"]

def _clean(x: np.ndarray) -> np.ndarray:
    # paper._clean over arrays: values below 1e-15 are meant as zeros.
    return np.where(np.abs(x) < 1e-15, 0.0, x)


class PaperFamily:
    """The paper's design family ``(design, fingers)`` over the parameters ``names`` (some of
    ``paper.parameter_names(design)`` and the joint angles ``q1..q4``; the others stay at
    the baseline), as a template.

    ``quality_many(P)`` evaluates the rows of P (columns in ``names`` order) exactly as
    ``paper.grasp_dict(design, fingers, params, gamma=..., posture=...)`` followed by
    ``tgq.quality`` would, row by row; a magnitude that is negative or not finite is a row
    error ``ValueError: params['name']: ...`` as there.
    """

    def __init__(self, design: str, fingers: int, names: Optional[Sequence[str]] = None, *,
                 gamma: float = 0.0025):
        paper.check_design(design)
        self.design, self.fingers, self.gamma = design, int(fingers), float(gamma)
        known = paper.parameter_names(design)
        self.names = list(names) if names is not None else list(known)
        for n in self.names:
            if n not in known and n not in paper.POSTURE_NAMES:
                raise ValueError(f"params: unknown parameter {n!r} for design {design}; "
                                 f"expected one of {known + list(paper.POSTURE_NAMES)}")
        if len(set(self.names)) != len(self.names):
            raise ValueError(f"names: expected distinct names, got {self.names}")
        base = paper.grasp_dict(design, fingers, gamma=self.gamma)
        self._grasp = _core.parse_grasp(__import__("json").dumps(base), "json")
        pattern = paper.routing_pattern(design)
        self._rotations = [rot for _, rot in paper.finger_rotations(self.fingers)]
        self._baseline = paper.baseline_parameters(design)
        slots = []
        for n in self.names:
            if n in paper.POSTURE_NAMES:
                k = paper.POSTURE_NAMES.index(n)
                slots.append([(f"fingers[{f}].posture[{k}]", 1.0) for f in range(self.fingers)])
            elif n.startswith("link"):
                slots.append([(f"fingers[{f}].dh[{int(n[4:])}][0]", 1.0) for f in range(self.fingers)])
            elif n.startswith("tension"):
                slots.append([(f"fingers[{f}].max_tensions[{int(n[7:]) - 1}]", 1.0) for f in range(self.fingers)])
            else:
                i, j = (int(x) - 1 for x in n[3:].split(","))
                slots.append([(f"fingers[{f}].moment_arms[{i}][{j}]", float(pattern[i, j]))
                              for f in range(self.fingers)])
        # The base translations follow the links and the posture (fingertips on the sphere).
        slots += [[(f"fingers[{f}].base[{r}][3]", 1.0)] for f in range(self.fingers) for r in range(3)]
        self.template = DesignTemplate(self._grasp, slots)

    def raw(self, P) -> Tuple[np.ndarray, List[Optional[str]]]:
        """The template's parameter matrix for the rows of P (the parameters, then each
        finger's base translation), and per row the error grasp_dict would raise (None if
        none). A failed row's inputs are replaced by the baseline's."""
        P = np.array(P, dtype=float).reshape(-1, len(self.names))
        n = P.shape[0]
        errors: List[Optional[str]] = [None] * n
        for c, name in enumerate(self.names):
            col = P[:, c]
            bad = ~np.isfinite(col) if name in paper.POSTURE_NAMES else ~(np.isfinite(col) & (col >= 0))
            for i in np.flatnonzero(bad):
                if errors[i] is None:
                    errors[i] = (f"ValueError: params[{name!r}]: expected a finite magnitude >= 0, got {col[i]}"
                                 if name not in paper.POSTURE_NAMES else
                                 f"ValueError: posture: expected finite joint angles, got {col[i]}")
        failed = np.array([e is not None for e in errors], dtype=bool)
        if failed.any():
            for c, name in enumerate(self.names):
                P[failed, c] = (paper.BASELINE_POSTURE[paper.POSTURE_NAMES.index(name)]
                                if name in paper.POSTURE_NAMES else self._baseline[name])
        links = np.empty((n, 3))
        posture = np.empty((n, 4))
        for k in range(3):
            name = f"link{k + 1}"
            links[:, k] = P[:, self.names.index(name)] if name in self.names else self._baseline[name]
        for k, name in enumerate(paper.POSTURE_NAMES):
            posture[:, k] = P[:, self.names.index(name)] if name in self.names else paper.BASELINE_POSTURE[k]
        tip = _fingertips(links, posture)
        cols = [P[:, c] if not self.names[c].startswith("arm") else _clean(P[:, c]) for c in range(len(self.names))]
        contact_cols = []
        for rot in self._rotations:
            base_rot = rot @ paper.DH0_IN_FINGER
            contact = paper.BASELINE_RADIUS * rot[:, 1]
            moved = np.matmul(base_rot, tip[:, :, None])[:, :, 0]
            contact_cols += [_clean(contact[r] - moved[:, r]) for r in range(3)]
        return np.column_stack(cols + contact_cols) if n else np.zeros((0, self.template.parameters)), errors

    def quality_many(self, P, **options) -> BatchResult:
        """:func:`quality_many` over the rows of P (columns in ``names`` order)."""
        R, errors = self.raw(P)
        r = quality_many(self.template, R, **options)
        for i, e in enumerate(errors):
            if e is not None:
                r.quality[i], r.force_closure[i], r.errors[i] = math.nan, False, e
        return r


def _fingertips(links: np.ndarray, posture: np.ndarray) -> np.ndarray:
    """paper._fingertip_in_dh0 for every row: the same DH products in the same order (the
    stacked matmul multiplies each row's 4 x 4 matrices as the single-design code does),
    with the angles' sines and cosines from ``math`` as there."""
    n = links.shape[0]
    T = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    rows = [(0.0, math.pi / 2)] + [(None, 0.0)] * 3
    for k, (a, alpha) in enumerate(rows):
        a = np.full(n, 0.0) if a is not None else links[:, k - 1]
        th = posture[:, k] + 0.0
        ct = np.array([math.cos(x) for x in th.tolist()])
        st = np.array([math.sin(x) for x in th.tolist()])
        ca, sa = math.cos(alpha), math.sin(alpha)
        A = np.zeros((n, 4, 4))
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 2], A[:, 0, 3] = ct, -st * ca, st * sa, a * ct
        A[:, 1, 0], A[:, 1, 1], A[:, 1, 2], A[:, 1, 3] = st, ct * ca, -ct * sa, a * st
        A[:, 2, 1], A[:, 2, 2] = sa, ca
        A[:, 3, 3] = 1.0
        T = np.matmul(T, A)
    return T[:, :3, 3]


# ----------------------------------------------------------------------------- evaluators

_FAMILIES: dict = {}


def _family(design, fingers, names, gamma) -> PaperFamily:
    # One template per family and parameter list in each process: building it parses a grasp.
    key = (design, int(fingers), tuple(names), float(gamma))
    fam = _FAMILIES.get(key)
    if fam is None:
        if len(_FAMILIES) > 64:
            _FAMILIES.clear()
        fam = _FAMILIES[key] = PaperFamily(design, fingers, names, gamma=gamma)
    return fam


def paper_rows(design, fingers, gamma, names, rows, threads=None, **options):
    """``(quality, force_closure, seconds, error)`` of the paper designs ``rows`` (parameter
    lists in ``names`` order), or None when ``names`` are not all parameters of the family
    (the caller then evaluates design by design, each failure reported on its own row)."""
    known = set(paper.parameter_names(design)) | set(paper.POSTURE_NAMES)
    if not set(names) <= known or len(set(names)) != len(names):
        return None
    fam = _family(design, fingers, names, gamma)
    return fam.quality_many(np.asarray(rows, dtype=float).reshape(len(rows), len(names)), threads=threads,
                            **options).rows()


