"""Stepwise linear regression of grasp quality on design parameters (paper, II-B-5).

As in the paper: linear terms only, start from the model with no predictors, enter a
predictor when its p-value is below 0.05. Like MATLAB's ``stepwisefit`` (which the paper
used), a predictor already in the model is removed again if its p-value rises above 0.10
after later entries; with entry below removal threshold the procedure cannot cycle.

Predictors are divided by their baseline values (baseline = 1) and the response by its
mean (mean = 1), so each coefficient is an elasticity: the percentage change of quality
per 1 % change of the parameter. Fits and p-values are ordinary least squares with an
intercept, t-based, as statsmodels' OLS gives them (tests/test_regression.py compares the two);
every fit of the search is solved from one centred cross-product matrix of the data, so the
hundreds of candidate fits a search makes cost a small solve each, not a pass over the data.
"""
from __future__ import annotations

import math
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


class _CrossProducts:
    """The centred cross-products of the predictors and the response. With an intercept in
    the model, the slopes of the least-squares fit on any subset S of the columns solve
    G_SS b = g_S (the intercept is then mean(y) - mean(X_S) . b), and the residual sum of
    squares is yy - g_S . b. Centring keeps G well conditioned for predictors that vary
    around a common level (the normalised parameters vary around 1)."""

    def __init__(self, X: np.ndarray, y: np.ndarray):
        self.X, self.y = X, y
        self.n = len(y)
        self.x_mean, self.y_mean = X.mean(axis=0), y.mean()
        Z = np.column_stack([X - self.x_mean, y - self.y_mean])
        G = Z.T @ Z
        self.G, self.g, self.yy = G[:-1, :-1], G[:-1, -1], float(G[-1, -1])

    def fit(self, cols: Sequence[int], alpha: float = 0.05, residuals: bool = False) -> "_Fit":
        """The fit on ``cols``; ``residuals``: its residual sum of squares from the residuals
        themselves (a pass over the data, as for the reported fit) rather than yy - g . b."""
        from scipy import special

        cols = list(cols)
        k = len(cols)
        df = self.n - k - 1
        if k:
            G = self.G[np.ix_(cols, cols)]
            try:
                inv = np.linalg.inv(G)
            except np.linalg.LinAlgError:
                return _Fit.singular(k)
            b = inv @ self.g[cols]
            mean = self.x_mean[cols]
            intercept = self.y_mean - mean @ b
        else:
            inv, b, mean, intercept = np.zeros((0, 0)), np.zeros(0), np.zeros(0), self.y_mean
        # yy - g . b loses about eps yy / rss of its relative accuracy to cancellation: at
        # most 1e-12 while the fit leaves 1e-4 of yy unexplained (the study's fits leave
        # 2 % or more); a closer fit gets its sum from the residuals.
        rss = self.yy - float(self.g[cols] @ b)
        if residuals or rss < 1e-4 * self.yy:
            r = self.y - intercept - self.X[:, cols] @ b
            rss = float(r @ r)
        s2 = rss / df if df > 0 else math.nan
        var = np.concatenate([[s2 * (1.0 / self.n + mean @ inv @ mean)], s2 * np.diag(inv)])
        params = np.concatenate([[intercept], b])
        with np.errstate(divide="ignore", invalid="ignore"):
            se = np.sqrt(var)
            t = params / se
        # Student's t with df degrees of freedom: P(T < -|t|) and the (1 - alpha/2) quantile.
        pvalues = 2 * special.stdtr(df, -np.abs(t))
        half = special.stdtrit(df, 1 - alpha / 2) * se
        r2 = 1.0 - rss / self.yy if self.yy > 0 else math.nan
        return _Fit(params, pvalues, np.column_stack([params - half, params + half]), r2, self.n)


@dataclass
class _Fit:
    params: np.ndarray      # intercept, then the slopes in the order of the columns given
    pvalues: np.ndarray
    conf_int: np.ndarray    # rows (lower, upper)
    rsquared: float
    nobs: int

    @staticmethod
    def singular(k: int) -> "_Fit":
        nan = np.full(k + 1, math.nan)
        return _Fit(nan, nan, np.column_stack([nan, nan]), math.nan, 0)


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

    data = _CrossProducts(X, y)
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
            p = data.fit(selected + [j]).pvalues[-1]
            if np.isfinite(p) and (best_p is None or p < best_p):
                best_p, best_j = p, j
        if best_j is not None and best_p < p_enter:
            selected.append(best_j)
            steps.append(("enter", names[best_j], float(best_p)))
            changed = True
        if selected:
            pv = data.fit(selected).pvalues[1:]
            worst = int(np.argmax(pv))
            if pv[worst] > p_remove:
                steps.append(("remove", names[selected[worst]], float(pv[worst])))
                del selected[worst]
                changed = True
        if not changed:
            break

    fit = data.fit(selected, alpha, residuals=True)
    ci = fit.conf_int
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
