"""tgq: feasible grasp wrench sets and grasp quality of tendon-driven hands.

The method of Inouye, Kutch & Valero-Cuevas (IEEE T-RO 2012): from a hand's
design (DH kinematics, tendon moment arms, tension limits) and a grasp
(contacts, friction, soft-finger torsion), compute each fingertip's feasible
force set, cut it by the friction pyramid, map it to object wrenches, and
return the largest origin-centred ball inside the Minkowski sum over
contacts. Every stage runs in floating point or, with ``exact=True``, in
exact rational arithmetic from the once-rounded inputs on.

Quick use::

    import tgq
    g = tgq.read_grasp("grasp.json")
    r = tgq.quality(g)            # r.quality (N), r.force_closure
    r = tgq.quality(g, exact=True)  # r.quality_squared_exact is a fractions.Fraction
    r.to_dict()                   # the CLI's --json object

Every result is a dataclass with ``to_dict()`` (strict JSON, rationals as "p/q").
"""
from __future__ import annotations

from ._core import (
    Arithmetic,
    Contact,
    DegenerateInputError,
    Finger,
    Grasp,
    InvalidInputError,
    NumericalError,
    Tendon,
    TgqError,
)
from .grasp_io import parse_grasp, read_grasp, write_grasp
from .pipeline import (
    GraspWrenchSet,
    QualityResult,
    contact_wrenches,
    fingertip_force_set,
    finger_kinematics,
    friction_cone,
    grasp_wrench_set,
    hand_kinematics,
    object_force_set,
    quality,
    simplify_force_set,
)
from ._version import __version__
from .sensitivities import InputSensitivity, SensitivityResult, input_paths, sensitivity

__all__ = [
    "Arithmetic",
    "Contact",
    "DegenerateInputError",
    "Finger",
    "Grasp",
    "GraspWrenchSet",
    "InputSensitivity",
    "InvalidInputError",
    "NumericalError",
    "QualityResult",
    "SensitivityResult",
    "Tendon",
    "TgqError",
    "contact_wrenches",
    "finger_kinematics",
    "fingertip_force_set",
    "friction_cone",
    "grasp_wrench_set",
    "hand_kinematics",
    "input_paths",
    "object_force_set",
    "parse_grasp",
    "quality",
    "read_grasp",
    "sensitivity",
    "simplify_force_set",
    "write_grasp",
]
