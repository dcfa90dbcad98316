"""Stepwise linear regression of grasp quality on design parameters (paper, II-B-5).

As in the paper: linear terms only, start from the model with no predictors, enter a
predictor when its p-value is below 0.05. Like MATLAB's ``stepwisefit`` (which the paper
used), a predictor already in the model is removed again if its p-value rises above 0.10
after later entries; with entry below removal threshold the procedure cannot cycle.

Predictors are divided by their baseline values (baseline = 1) and the response by its
mean (mean = 1), so each coefficient is an elasticity: the percentage change of quality
per 1 % change of the parameter. Fits and p-values come from statsmodels OLS.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

__all__ = ["RegressionResult", "stepwise", "normalized_stepwise"]


@dataclass
class RegressionResult:
    """A fitted stepwise model.

    ``coefficients``, ``conf_int`` (95 %) and ``pvalues`` are keyed by parameter name and
    hold only the selected predictors; ``selected`` lists them in order of entry;
    ``steps`` records each ("enter" | "remove", name, p-value).
    """

    names: List[str]
    selected: List[str]
    coefficients: Dict[str, float]
    conf_int: Dict[str, Tuple[float, float]]
    pvalues: Dict[str, float]
    intercept: float
    r2: float
    nobs: int
    steps: List[Tuple[str, str, float]] = field(default_factory=list)

    def coefficient(self, name: str) -> Optional[float]:
        """The coefficient of ``name``, or None if it is not in the model."""
        if name not in self.names:
            raise KeyError(f"unknown parameter {name!r}")
        return self.coefficients.get(name)


def _fit(y, X, cols):
    import statsmodels.api as sm

    design = sm.add_constant(X[:, cols], has_constant="add") if cols else np.ones((len(y), 1))
    return sm.OLS(y, design).fit()


def stepwise(X, y, names: Sequence[str], *, p_enter: float = 0.05,
             p_remove: float = 0.10, alpha: float = 0.05) -> RegressionResult:
    """Stepwise OLS of ``y`` on the columns of ``X`` (no normalisation; see
    :func:`normalized_stepwise`). ``alpha`` sets the confidence level (1 - alpha)."""
    X = np.asarray(X, dtype=float)
    y = np.asarray(y, dtype=float)
    names = list(names)
    if X.ndim != 2 or X.shape[1] != len(names) or X.shape[0] != y.shape[0]:
        raise ValueError(f"X: expected shape ({y.shape[0]}, {len(names)}), got {X.shape}")
    if not p_enter < p_remove:
        raise ValueError(f"p_enter ({p_enter}) must be below p_remove ({p_remove}), "
                         "otherwise stepwise selection can cycle")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(y))):
        raise ValueError("X, y: expected finite values (drop failed designs first)")

    selected: List[int] = []
    steps: List[Tuple[str, str, float]] = []
    # Each predictor can enter and leave only finitely often in practice; the cap guards
    # against pathological near-collinear data.
    for _ in range(4 * len(names) + 4):
        changed = False
        best_p, best_j = None, None
        for j in range(len(names)):
            if j in selected:
                continue
            p = _fit(y, X, selected + [j]).pvalues[-1]
            if np.isfinite(p) and (best_p is None or p < best_p):
                best_p, best_j = p, j
        if best_j is not None and best_p < p_enter:
            selected.append(best_j)
            steps.append(("enter", names[best_j], float(best_p)))
            changed = True
        if selected:
            pv = _fit(y, X, selected).pvalues[1:]
            worst = int(np.argmax(pv))
            if pv[worst] > p_remove:
                steps.append(("remove", names[selected[worst]], float(pv[worst])))
                del selected[worst]
                changed = True
        if not changed:
            break

    fit = _fit(y, X, selected)
    ci = fit.conf_int(alpha=alpha)
    sel_names = [names[j] for j in selected]
    return RegressionResult(
        names=names,
        selected=sel_names,
        coefficients={n: float(fit.params[k + 1]) for k, n in enumerate(sel_names)},
        conf_int={n: (float(ci[k + 1, 0]), float(ci[k + 1, 1])) for k, n in enumerate(sel_names)},
        pvalues={n: float(fit.pvalues[k + 1]) for k, n in enumerate(sel_names)},
        intercept=float(fit.params[0]),
        r2=float(fit.rsquared) if selected else 0.0,
        nobs=int(fit.nobs),
        steps=steps,
    )


def normalized_stepwise(params, quality, names: Sequence[str], baseline, **kwargs) -> RegressionResult:
    """The paper's regression: parameters / baseline, quality / mean(quality), then
    :func:`stepwise`. Rows with a non-finite quality (failed designs) are dropped."""
    params = np.asarray(params, dtype=float)
    quality = np.asarray(quality, dtype=float)
    baseline = np.asarray(baseline, dtype=float)
    keep = np.isfinite(quality)
    q = quality[keep]
    if q.size < 3 or q.mean() == 0:
        raise ValueError("quality: need at least 3 evaluated designs with a nonzero mean")
    return stepwise(params[keep] / baseline, q / q.mean(), names, **kwargs)
