"""The paper's design families as search spaces of ``tgq.optimize``.

``PaperDesign(design, fingers)`` varies the shared design parameters of one of the paper's
grasps (and, optionally, the joint angles ``q1``..``q4`` with the bases following so that the
fingertips stay on the sphere); its evaluator builds each point with
:func:`tgq.paper.baselines.grasp_dict` and evaluates many points at once through
:mod:`tgq.paper.family`.
"""
from __future__ import annotations

import json
import math

import numpy as np

from .. import _core
from ..evaluate import Evaluator
from ..optimize import DesignSpace, LinearConstraint
from .baselines import (BASELINE_POSTURE, FINGER_COUNTS, POSTURE_NAMES, RECONSTRUCTED_GAMMA, baseline_parameters,
                        check_design, grasp_dict, parameter_direction, parameter_names)
from .family import paper_rows
from .published import PAPER_MC_RANGE


class _PaperEvaluator(Evaluator):
    """Picklable: the float quality of one of the paper's grasps with some parameters (and
    joint angles q1..q4) replaced; certified when the float path gives up."""

    certify_on_failure = True

    def __init__(self, design, fingers, gamma):
        self.design, self.fingers, self.gamma = design, int(fingers), float(gamma)

    def grasp(self, params):
        posture = list(BASELINE_POSTURE)
        design_params = {}
        for k, v in params.items():
            if k in POSTURE_NAMES:
                posture[POSTURE_NAMES.index(k)] = v
            else:
                design_params[k] = v
        return _core.parse_grasp(json.dumps(grasp_dict(self.design, self.fingers, design_params, gamma=self.gamma,
                                                       posture=posture)), "json")

    def batch_rows(self, names, rows, threads, options):
        return paper_rows(self.design, self.fingers, self.gamma, names, rows, threads, **options)


class PaperDesign(DesignSpace):
    """One of the paper's design families as a ``tgq.optimize`` search space.

    ``names``: a subset of ``parameter_names(design)`` (default all) and of the joint
    angles ``q1``..``q4`` (shared by every finger; the bases follow so that the fingertips
    stay on the sphere). Design parameters get the box ``box`` x baseline (the Monte Carlo
    box by default), joint angles baseline +- ``posture_range`` radians. ``budget`` adds
    sum of the design's maximal tensions (one finger's; every finger shares them) <= budget.
    """

    def __init__(self, design, fingers, names=None, *, box=PAPER_MC_RANGE, budget=None,
                 posture_range=math.radians(20.0), gamma=RECONSTRUCTED_GAMMA):
        check_design(design)
        if fingers not in FINGER_COUNTS:
            raise ValueError(f"fingers: expected one of {FINGER_COUNTS}, got {fingers!r}")
        self.design, self.fingers, self.gamma = design, int(fingers), float(gamma)
        known = parameter_names(design) + list(POSTURE_NAMES)
        self.names = list(names) if names else parameter_names(design)
        for n in self.names:
            if n not in known:
                raise _core.InvalidInputError(f"params: unknown parameter {n!r} for design {design}; "
                                              f"expected some of {known}")
        if len(set(self.names)) != len(self.names):
            raise _core.InvalidInputError(f"params: expected distinct names, got {self.names}")
        a, b = float(box[0]), float(box[1])
        if not (0 < a < b and math.isfinite(b)):
            raise _core.InvalidInputError(f"box: expected 0 < lower < upper (factors of the baseline), got {box!r}")
        base = baseline_parameters(design)
        x0, lo, hi = [], [], []
        for n in self.names:
            if n in POSTURE_NAMES:
                v = BASELINE_POSTURE[POSTURE_NAMES.index(n)]
                x0.append(v), lo.append(v - posture_range), hi.append(v + posture_range)
            else:
                x0.append(base[n]), lo.append(a * base[n]), hi.append(b * base[n])
        self.x0, self.lower, self.upper = (np.array(v, dtype=float) for v in (x0, lo, hi))
        self.constraints = []
        if budget is not None:
            coef = tuple(1.0 if n.startswith("tension") else 0.0 for n in self.names)
            if not any(coef):
                raise _core.InvalidInputError("budget: expected some tension parameters to constrain, got none")
            # Tensions that are not varied keep their baseline values, which use up budget.
            fixed = sum(v for k, v in base.items() if k.startswith("tension") and k not in self.names)
            self.constraints.append(LinearConstraint(coef, float(budget) - fixed, f"budget {budget:g} N"))
        self.label = f"{design}/{fingers}" + (f" budget {budget:g} N" if budget is not None else "")
        self.check()

    @property
    def settings(self):
        return dict(super().settings, gamma=self.gamma)

    def _split(self, x):
        posture = list(BASELINE_POSTURE)
        params = {}
        for n, v in zip(self.names, x):
            if n in POSTURE_NAMES:
                posture[POSTURE_NAMES.index(n)] = float(v)
            else:
                params[n] = float(v)
        return params, posture

    def document(self, x):
        params, posture = self._split(x)
        return grasp_dict(self.design, self.fingers, params, gamma=self.gamma, posture=posture)

    def grasp(self, x):
        return _core.parse_grasp(json.dumps(self.document(x)), "json")

    def evaluator(self):
        return _PaperEvaluator(self.design, self.fingers, self.gamma)

    def directions(self, model):
        return [parameter_direction(self.design, self.fingers, n, model) for n in self.names]
