"""The pure-Python face of the C++ pipeline: grasp I/O, the stages and quality.

Every function takes ``exact=False``; with ``exact=True`` the same C++ code
runs on GMP rationals (see the grasp-format spec for what is rounded once).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import Optional, Union

import numpy as np

from . import _core

FingerRef = Union[int, str]


def _arith(exact: bool) -> _core.Arithmetic:
    return _core.Arithmetic.EXACT if exact else _core.Arithmetic.FLOAT


def _finger_index(grasp, finger: FingerRef) -> int:
    if isinstance(finger, str):
        i = grasp.finger_index(finger)
        if i < 0:
            names = ", ".join(repr(f.name) for f in grasp.fingers)
            raise _core.InvalidInputError(f"finger: expected one of {names}, got {finger!r}")
        return i
    return int(finger)


def finger_kinematics(finger: _core.Finger):
    """Fingertip position and Jacobians (object frame) of one finger."""
    return _core.finger_kinematics(finger)


def fingertip_force_set(grasp, finger: FingerRef, *, exact: bool = False):
    """Strong-sense fingertip force set of a finger (a ``Polytope3``, N)."""
    return _core.fingertip_force_set(grasp, _finger_index(grasp, finger), _arith(exact))


def friction_cone(grasp, contact: int) -> np.ndarray:
    """Edge directions (k x 3) of a contact's inscribed friction pyramid."""
    return _core.friction_cone(grasp, int(contact))


def object_force_set(grasp, contact: int, *, exact: bool = False, simplify: Optional[int] = None,
                     conservative: bool = False):
    """Fingertip force set cut by the friction pyramid (a ``Polytope3``, N).

    ``simplify=k`` returns it simplified to at most k >= 4 vertices, as
    ``quality(..., simplify=k)`` uses it (see ``simplify_force_set``).
    """
    if simplify is None:
        return _core.object_force_set(grasp, int(contact), _arith(exact))
    return _core.simplified_object_force_set(grasp, int(contact), int(simplify), bool(conservative), _arith(exact))


def simplify_force_set(polytope, max_vertices: int, *, conservative: bool = False, exact: bool = False):
    """A ``Polytope3`` with at most ``max_vertices`` (>= 4) vertices approximating
    ``polytope``: Garland-Heckbert (QSlim) quadric-error edge collapse of its
    boundary, then the convex hull. The plain result may poke slightly
    outside; ``conservative=True`` pulls such points back onto the boundary,
    so the result is contained in ``polytope`` (exactly with ``exact=True``,
    which uses the exact vertices when present). Sets of dimension < 3 or
    already small enough are returned unchanged."""
    return _core.simplify_force_set(polytope, int(max_vertices), bool(conservative), _arith(exact))


def contact_wrenches(grasp, contact: int, *, exact: bool = False) -> np.ndarray:
    """Object wrenches (m x 6) of a contact; exact values via ``exact=True``
    are returned as an object array of ``Fraction``."""
    w = _core.contact_wrenches(grasp, int(contact), _arith(exact))
    if not exact:
        return np.asarray(w.wrenches)
    return np.array(w.exact_wrenches, dtype=object).reshape(-1, 6)


def grasp_wrench_set(grasp, *, exact: bool = False, certified: bool = False):
    """The full grasp wrench set: vertices, true facets (unit normals and
    offsets), volume and the quality read off its facets.

    The float enumeration raises ``NumericalError`` where its hull cannot stay
    convex. ``certified=True`` runs it and then proves it exactly on the exact
    contact sets (every boundary simplex on an exact supporting hyperplane, the
    simplices a cycle winding once around the interior): facets, offsets, force
    closure, ``quality_squared_exact`` and ``volume_exact`` are then the exact
    ones, computed from that proof. ``certificate`` is "verified" when the float
    run itself was proved, "corrected" when another enumeration had to be (the
    float one of the exact sets rounded once, else the exact one);
    ``float_volume`` is the float answer that was checked."""
    return _core.grasp_wrench_set(grasp, _arith(exact), bool(certified))


@dataclass
class QualityResult:
    """Grasp quality and how it was obtained."""

    value: float
    force_closure: bool
    arithmetic: str
    contacts: list
    value_squared: Optional[Fraction] = None
    binding_normal: Optional[np.ndarray] = None
    binding_offset: Optional[float] = None
    binding_support: list = field(default_factory=list)
    iterations: int = 0
    support_queries: int = 0
    hull_vertices: int = 0
    certificate: str = ""
    float_value: Optional[float] = None
    exact_route: str = ""

    def to_dict(self) -> dict:
        """The spec's result object (plus a few documented extra keys)."""
        d = {
            "quality": self.value,
            "force_closure": self.force_closure,
            "contacts": self.contacts,
            "arithmetic": self.arithmetic,
            "support_queries": self.support_queries,
        }
        if self.value_squared is not None:
            v = self.value_squared
            d["quality_squared_exact"] = f"{v.numerator}/{v.denominator}"
        if self.binding_normal is not None:
            d["binding_facet"] = {
                "normal": [float(x) for x in self.binding_normal],
                "offset": self.binding_offset,
                "support": self.binding_support,
            }
        if self.certificate:
            d["certificate"] = self.certificate
            d["float_quality"] = self.float_value
        if self.exact_route:
            d["exact_route"] = self.exact_route
        return d


def simplify_count(k) -> int:
    """The vertex count of a ``simplify=k`` request, for the core (at least 4)."""
    # The core reads 0 as "unsimplified"; an explicit request must not be.
    k = int(k)
    if k < 4:
        raise _core.InvalidInputError(f"simplify: expected at least 4 vertices, got {k}")
    return k


def quality(grasp, *, exact: bool = False, certified: bool = False, max_iterations: int = 200000,
            simplify: Optional[int] = None, conservative: bool = False,
            exact_search: bool = False) -> QualityResult:
    """Radius (N) of the largest origin-centred ball inside the feasible grasp
    wrench set; 0 without force closure.

    ``exact=True`` computes it in exact rational arithmetic
    (``value_squared`` is a Fraction, ``value`` its correctly rounded square
    root). It runs the float iteration on the exact sets and proves its answer
    exactly (``exact_route == "certificate"``), or, when that proof fails,
    runs the iteration itself in rationals (``"search"``; forced with
    ``exact_search=True``, which is slower and serves as an independent check).
    ``certified=True`` runs the float path and then checks that answer
    exactly: ``certificate`` is "verified" when the check holds, "corrected"
    when it failed and the answer was computed exactly instead.
    ``simplify=k`` first simplifies every object force set to at most k >= 4
    vertices, as the paper does for speed (see ``simplify_force_set``); with
    ``conservative=True`` the simplified sets lie inside the originals, so
    the value is a lower bound of the unsimplified quality.
    The GIL is released during the computation.
    """
    r = _core.quality(grasp, _arith(exact), certified, max_iterations,
                      0 if simplify is None else simplify_count(simplify), conservative, exact_search)
    contacts = [
        {"fingertip_vertices": c.fingertip_vertices, "object_vertices": c.object_vertices, "wrenches": c.wrenches}
        for c in r.contacts
    ]
    return QualityResult(
        value=r.value,
        force_closure=r.force_closure,
        arithmetic=r.arithmetic,
        contacts=contacts,
        value_squared=r.value_squared,
        binding_normal=np.asarray(r.binding.normal).ravel() if r.has_binding else None,
        binding_offset=r.binding.offset if r.has_binding else None,
        binding_support=[list(s) for s in r.binding.support] if r.has_binding else [],
        iterations=r.iterations,
        support_queries=r.support_queries,
        hull_vertices=r.hull_vertices,
        certificate=r.certificate,
        float_value=r.float_value if certified else None,
        exact_route=r.exact_route,
    )
