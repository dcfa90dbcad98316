"""One-at-a-time checks of the regression (the paper's Table IV).

Each chosen parameter is moved by ``step`` (10 %) from its baseline, all others held at
baseline, in the direction the regression says increases quality (the sign of its
elasticity). The regression predicts a relative increase of ``|coefficient| x step``; the
design is re-evaluated to get the actual one.
"""
from __future__ import annotations

from typing import Callable, Dict, Optional, Sequence

__all__ = ["one_at_a_time"]


def one_at_a_time(design: str, fingers: int, parameters: Sequence[str],
                  coefficients: Dict[str, Optional[float]], *, step: float = 0.10,
                  evaluate: Optional[Callable] = None,
                  baseline: Optional[Dict[str, float]] = None,
                  fallback_signs: Optional[Dict[str, int]] = None) -> dict:
    """Evaluate +/- ``step`` changes of single parameters.

    ``coefficients`` maps names to elasticities (None or absent: not in the model). The
    direction is the coefficient's sign; for a parameter the model left out, the sign is
    taken from ``fallback_signs`` (e.g. the paper's) and the expected increase is None.
    ``evaluate`` is a callable params dict -> quality (or (quality, force_closure)),
    default :class:`tgq.paper.montecarlo.TgqEvaluator`.

    Returns ``{"baseline": q0, "step": step, "rows": [...]}``, each row with ``parameter``,
    ``sign`` (+1/-1), ``coefficient``, ``quality``, ``expected`` and ``actual`` (relative
    increases as fractions).
    """
    from ..evaluate import outcome
    from .montecarlo import TgqEvaluator, resolve_baseline

    names, vec = resolve_baseline(design, baseline)
    base = dict(zip(names, vec.tolist()))
    if evaluate is None:
        evaluate = TgqEvaluator(design, fingers)
    q0 = outcome(evaluate(dict(base)))[0]
    if not q0 > 0:
        raise ValueError(f"baseline quality of {design}/{fingers} is {q0}; relative changes "
                         "need a positive baseline")
    rows = []
    for name in parameters:
        if name not in base:
            raise KeyError(f"unknown parameter {name!r} for design {design!r}")
        coef = coefficients.get(name)
        if coef is not None and coef != 0:
            sign = 1 if coef > 0 else -1
        elif fallback_signs and name in fallback_signs:
            sign = 1 if fallback_signs[name] > 0 else -1
        else:
            raise ValueError(f"{name}: not in the regression model and no fallback sign given")
        params = dict(base)
        params[name] = base[name] * (1 + sign * step)
        q = outcome(evaluate(params))[0]
        rows.append({
            "parameter": name,
            "sign": sign,
            "coefficient": coef,
            "quality": q,
            "expected": None if coef is None else abs(coef) * step,
            "actual": q / q0 - 1,
        })
    return {"baseline": q0, "step": step, "rows": rows}
