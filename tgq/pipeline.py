"""The pure-Python face of the C++ pipeline: grasp I/O, the stages and quality.

Every function takes ``exact=False``; with ``exact=True`` the same C++ code
runs on GMP rationals (see the grasp-format spec for what is rounded once).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Optional, Union

import numpy as np

from . import _core
from .deprecation import renamed_attribute
from .result_json import finite_or_none, fraction_text, strict

FingerRef = Union[int, str]
#: a contact: its index, or the name of the finger it belongs to (one contact per finger)
ContactRef = Union[int, str]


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


def contact_index(grasp, contact: ContactRef) -> int:
    """The index of ``contact`` in ``grasp.contacts``: an index, or the name of the finger of
    exactly one contact; anything else is an ``InvalidInputError`` naming ``contact``."""
    n = len(grasp.contacts)
    if isinstance(contact, str):
        found = [i for i, c in enumerate(grasp.contacts) if c.finger == contact]
        if len(found) != 1:
            names = ", ".join(repr(c.finger) for c in grasp.contacts)
            raise _core.InvalidInputError(f"contact: expected an index in 0..{n - 1} or the finger of one contact "
                                          f"({names}), got {contact!r}")
        return found[0]
    if isinstance(contact, bool) or not isinstance(contact, (int, np.integer)):
        raise _core.InvalidInputError(f"contact: expected an index or a finger name, got {contact!r}")
    if not 0 <= int(contact) < n:
        raise _core.InvalidInputError(f"contact: expected an index in 0..{n - 1}, got {contact}")
    return int(contact)


def finger_kinematics(finger: _core.Finger):
    """Fingertip position and Jacobians (object frame) of one finger."""
    return _core.finger_kinematics(finger)


def hand_kinematics(grasp: _core.Grasp):
    """Every contact's object-frame point and its 3 x (all hand joints) Jacobian
    (``points``, ``jacobians``; finger f's joint i is column ``joint_offset[f] + i``),
    over the tree of parents (tgq-grasp/2)."""
    return _core.hand_kinematics(grasp)


def fingertip_force_set(grasp, finger: FingerRef, *, exact: bool = False):
    """Strong-sense fingertip force set of a finger (a ``Polytope3``, N)."""
    return _core.fingertip_force_set(grasp, _finger_index(grasp, finger), _arith(exact))


def friction_cone(grasp, contact: ContactRef) -> np.ndarray:
    """Edge directions (k x 3) of a contact's inscribed friction pyramid; ``contact`` is an
    index or the name of the contact's finger, as everywhere a contact is named."""
    return _core.friction_cone(grasp, contact_index(grasp, contact))


def object_force_set(grasp, contact: ContactRef, *, exact: bool = False, simplify: Optional[int] = None,
                     conservative: bool = False):
    """Fingertip force set cut by the friction pyramid (a ``Polytope3``, N).

    ``simplify=k`` returns it simplified to at most k >= 4 vertices, as
    ``quality(..., simplify=k)`` uses it (see ``simplify_force_set``).
    """
    if simplify is None:
        return _core.object_force_set(grasp, contact_index(grasp, contact), _arith(exact))
    return _core.simplified_object_force_set(grasp, contact_index(grasp, contact), int(simplify),
                                             bool(conservative), _arith(exact))


def simplify_force_set(polytope, max_vertices: int, *, conservative: bool = False, exact: bool = False):
    """A ``Polytope3`` with at most ``max_vertices`` (>= 4) vertices approximating
    ``polytope``: Garland-Heckbert (QSlim) quadric-error edge collapse of its
    boundary, then the convex hull. The plain result may poke slightly
    outside; ``conservative=True`` pulls such points back onto the boundary,
    so the result is contained in ``polytope`` (exactly with ``exact=True``,
    which uses the exact vertices when present). Sets of dimension < 3 or
    already small enough are returned unchanged."""
    return _core.simplify_force_set(polytope, int(max_vertices), bool(conservative), _arith(exact))


def contact_wrenches(grasp, contact: ContactRef, *, exact: bool = False) -> np.ndarray:
    """Object wrenches (m x 6) of a contact; exact values via ``exact=True``
    are returned as an object array of ``Fraction``."""
    w = _core.contact_wrenches(grasp, contact_index(grasp, contact), _arith(exact))
    if not exact:
        return np.asarray(w.wrenches)
    return np.array(w.exact_wrenches, dtype=object).reshape(-1, 6)


@dataclass
class GraspWrenchSet:
    """The grasp wrench set, fully enumerated (``grasp_wrench_set``).

    ``dimension`` is 6, or -1 for an empty or flat set; ``vertices`` (n x 6) its extreme
    points; ``normals`` (k x 6, unit, outward) and ``offsets`` (k) its true facets
    (``normals @ w <= offsets`` on the set), with ``facet_vertices`` the vertex indices on each;
    ``simplices`` the simplicial facets of the triangulated boundary; ``volume`` and
    ``quality`` (the least offset, 0 without ``force_closure``) in float. ``volume_exact``
    and ``quality_squared_exact`` (Fractions) come with ``exact=True`` or ``certified=True``;
    ``certificate`` and ``float_volume`` (the float volume that was checked, None where the
    float enumeration gave up) with ``certified=True``. ``to_dict()`` is strict JSON.
    """

    dimension: int
    vertices: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    facet_vertices: list
    simplices: int
    volume: float
    quality: float
    force_closure: bool
    arithmetic: str
    volume_exact: Optional[Fraction] = None
    quality_squared_exact: Optional[Fraction] = None
    certificate: str = ""
    float_volume: Optional[float] = None

    def to_dict(self) -> dict:
        """Every field, arrays as nested lists, rationals as "p/q"."""
        return strict({
            "dimension": self.dimension,
            "quality": self.quality,
            "force_closure": self.force_closure,
            "volume": self.volume,
            "arithmetic": self.arithmetic,
            "vertices": self.vertices,
            "normals": self.normals,
            "offsets": self.offsets,
            "facet_vertices": self.facet_vertices,
            "simplices": self.simplices,
            "volume_exact": self.volume_exact,
            "quality_squared_exact": self.quality_squared_exact,
            "certificate": self.certificate,
            "float_volume": self.float_volume,
        })


def grasp_wrench_set(grasp, *, exact: bool = False, certified: bool = False) -> GraspWrenchSet:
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
    ``float_volume`` is the float answer that was checked. Returns a
    :class:`GraspWrenchSet`."""
    w = _core.grasp_wrench_set(grasp, _arith(exact), bool(certified))
    return GraspWrenchSet(
        dimension=int(w.dimension),
        vertices=np.asarray(w.vertices, dtype=float).reshape(-1, 6),
        normals=np.asarray(w.normals, dtype=float).reshape(-1, 6),
        offsets=np.asarray(w.offsets, dtype=float).ravel(),
        facet_vertices=[list(f) for f in w.facet_vertices],
        simplices=int(w.simplices),
        volume=float(w.volume),
        quality=float(w.quality),
        force_closure=bool(w.force_closure),
        arithmetic=w.arithmetic,
        volume_exact=w.volume_exact,
        quality_squared_exact=w.quality_squared_exact,
        certificate=w.certificate,
        float_volume=finite_or_none(w.float_volume) if certified else None,
    )


@dataclass
class QualityResult:
    """Grasp quality and how it was obtained.

    ``quality`` (N) is the radius of the largest origin-centred ball in the grasp wrench set,
    0 without ``force_closure``; ``quality_squared_exact`` its exact square (a ``Fraction``)
    from ``exact=True`` or ``certified=True``; ``binding_*`` the facet nearest the origin (unit
    normal, offset, and each support point as one wrench index per contact);
    ``certificate`` ("verified" or "corrected") and ``float_quality`` (the float answer that
    was checked, None where the float run gave up) from ``certified=True``; ``exact_route``
    ("certificate" or "search") from ``exact=True``. ``to_dict()`` is the CLI's JSON object.
    """

    quality: float
    force_closure: bool
    arithmetic: str
    contacts: list
    quality_squared_exact: Optional[Fraction] = None
    binding_normal: Optional[np.ndarray] = None
    binding_offset: Optional[float] = None
    binding_support: list = field(default_factory=list)
    iterations: int = 0
    support_queries: int = 0
    hull_vertices: int = 0
    certificate: str = ""
    float_quality: Optional[float] = None
    exact_route: str = ""
    route: str = ""
    bounded: bool = True
    recession_directions: list = field(default_factory=list)

    value = renamed_attribute("value", "quality")
    value_squared = renamed_attribute("value_squared", "quality_squared_exact")
    float_value = renamed_attribute("float_value", "float_quality")

    def to_dict(self) -> dict:
        """The spec's result object (plus a few documented extra keys), strict JSON."""
        d = {
            "quality": self.quality,
            "force_closure": self.force_closure,
            "contacts": self.contacts,
            "arithmetic": self.arithmetic,
            "support_queries": self.support_queries,
        }
        if self.quality_squared_exact is not None:
            v = self.quality_squared_exact
            d["quality_squared_exact"] = "inf" if v == math.inf else fraction_text(v)
        if self.binding_normal is not None:
            d["binding_facet"] = {
                "normal": [finite_or_none(x) for x in self.binding_normal],
                "offset": finite_or_none(self.binding_offset),
                "support": self.binding_support,
            }
        if self.certificate:
            d["certificate"] = self.certificate
            # NaN when the float run gave up before the exact check took over.
            d["float_quality"] = finite_or_none(self.float_quality)
        if self.exact_route:
            d["exact_route"] = self.exact_route
        if self.route == "lp":
            d["bounded"] = self.bounded
            d["recession_directions"] = [[float(x) for x in r] for r in self.recession_directions]
        if d["quality"] == math.inf:  # JSON has no infinity: the spec's string
            d["quality"] = "inf"
        if self.float_quality == math.inf:
            d["float_quality"] = "inf"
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
            exact_search: bool = False, route: str = "auto") -> QualityResult:
    """Radius (N) of the largest origin-centred ball inside the feasible grasp
    wrench set; 0 without force closure.

    ``exact=True`` computes it in exact rational arithmetic
    (``quality_squared_exact`` is a Fraction, ``quality`` its correctly rounded
    square root). It runs the float iteration on the exact sets and proves its answer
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
    ``route`` picks the program: ``"sum"``, the paper's Minkowski sum of
    per-contact sets (one fingertip contact per finger, private tendons);
    ``"lp"``, one support linear program over all contacts and tendons per
    query (any tgq-grasp/2 grasp: several contacts per finger, contacts on any
    link, shared tendons, parent chains); ``"auto"`` (default), the sum
    exactly when the grasp has that shape. On the LP route ``bounded`` is
    False when the set is unbounded (``recession_directions`` holds the unit
    directions found), and ``quality`` is ``inf`` when the set is all of
    wrench space; with exact arithmetic it computes the iteration in
    rationals on exact support programs (``exact_route == "search"``).
    The GIL is released during the computation.
    """
    if not isinstance(route, str):
        raise _core.InvalidInputError(f'route: expected "auto", "sum" or "lp", got {route!r}')
    r = _core.quality(grasp, _arith(exact), certified, max_iterations,
                      0 if simplify is None else simplify_count(simplify), conservative, exact_search, False, route)
    contacts = [
        {"fingertip_vertices": c.fingertip_vertices, "object_vertices": c.object_vertices, "wrenches": c.wrenches}
        for c in r.contacts
    ]
    return QualityResult(
        quality=r.value,
        force_closure=r.force_closure,
        arithmetic=r.arithmetic,
        contacts=contacts,
        quality_squared_exact=r.value_squared,
        binding_normal=np.asarray(r.binding.normal).ravel() if r.has_binding else None,
        binding_offset=r.binding.offset if r.has_binding else None,
        binding_support=[list(s) for s in r.binding.support] if r.has_binding else [],
        iterations=r.iterations,
        support_queries=r.support_queries,
        hull_vertices=r.hull_vertices,
        certificate=r.certificate,
        float_quality=r.float_value if certified and not math.isnan(r.float_value) else None,
        exact_route=r.exact_route,
        route=r.route,
        bounded=r.bounded,
        recession_directions=[np.asarray(d).ravel() for d in r.recession_directions],
    )
