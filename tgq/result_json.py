"""Results as strict JSON: what every ``to_dict`` and every ``--json`` output is made of.

JSON has no NaN or Infinity (RFC 8259), and a strict parser rejects Python's ``NaN``
extension, so a number with no finite value is written as ``null``. Exact rationals are
strings ``"p/q"`` in lowest terms with ``q >= 1``, integers included (``"3/1"``), so a reader
splits every one the same way.
"""
from __future__ import annotations

import json
import math
from fractions import Fraction
from typing import Optional

import numpy as np

__all__ = ["fraction_text", "finite_or_none", "strict", "dumps"]


def fraction_text(x) -> Optional[str]:
    """``"p/q"`` of a rational (a ``Fraction`` or an integer), None for None."""
    if x is None:
        return None
    x = Fraction(x)
    return f"{x.numerator}/{x.denominator}"


def finite_or_none(x) -> Optional[float]:
    """``float(x)``, or None when x is None, NaN or infinite."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def strict(obj):
    """``obj`` with numpy scalars and arrays made plain, non-finite floats made None and
    Fractions made ``"p/q"``, recursively through dicts, lists and tuples."""
    if isinstance(obj, dict):
        return {str(k): strict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [strict(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [strict(v) for v in obj.tolist()]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return finite_or_none(obj)
    if isinstance(obj, Fraction):
        return fraction_text(obj)
    return obj


def dumps(obj, **kwargs) -> str:
    """``json.dumps`` of ``strict(obj)``, refusing NaN and Infinity outright."""
    return json.dumps(strict(obj), allow_nan=False, **kwargs)
