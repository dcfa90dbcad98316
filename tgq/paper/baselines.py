"""The four baseline grasps of Inouye, Kutch & Valero-Cuevas (IEEE T-RO 28(4), 2012).

The paper's figures are lost, so the grasps are rebuilt as ``shared/paper/SETUP.md`` describes;
this module turns that description into ``tgq-grasp/1`` dicts, with every design parameter of
the Monte Carlo study overridable.

Finger. Four revolute joints in standard DH, rows ``[a, alpha, d, theta_offset]``:
``[0, 90°, 0, 0]`` (ad-abduction, with the first flexion axis intersecting it) and three
flexion hinges ``[link_i, 0, 0, 0]``. In the finger frame (x distal, y dorsal, z = x × y) the
DH frame {0} is x0 = x_f, y0 = -z_f, z0 = y_f, so joint 1 turns about the dorsal axis and
joints 2-4 about +z_f, where positive rotation is *extension*. Baseline posture
q = [0°, +45°, -45°, -45°], which puts the fingertip level with joint 2, 48.284 mm distal.

Tendons. SETUP.md writes the routings flexion-positive. The file convention is "positive
moment arm = positive torque about the joint's DH axis", and that axis is extension-positive
for joints 2-4, so rows 2-4 are negated here and row 1 is kept. The oracle confirms the
choice: with the opposite signs the fingers pull instead of push and the qualities are far
from Table I. The N+1 tensions that hold the posture with no output are proportional to
[8, 4, 2, 1, 1] either way (a sign flip of a row does not change the null space).

Grasps. A sphere of radius R = 60 mm centred at the object origin, torques about the centre
scaled by 1/R. Each finger frame is a rotation of the object frame about x: 0° for the top
finger, 180° for the bottom one, ±30° for the two top fingers of the three-finger grasp;
its contact is at R·y_f and the inward normal is -y_f (the fingers push palmar-ward).

Where the base sits. The spec defines the contact point as the fingertip, so the base is
translated such that forward kinematics at the grasp's posture puts the fingertip exactly on
its contact point, computed with the actual link lengths: a Monte Carlo design with longer or
shorter links still touches the sphere at the same point with the same finger orientation,
and only its Jacobian changes. (At the baseline the base is 48.284 mm behind the contact
along -x_f.)

Soft-finger constant. The paper says the rotational coefficient is "2.5 times the linear
coefficient (in millimetre)", literally gamma = 1.25 mm at R = 60 mm. That reading gives two-
finger qualities of exactly half the published ones; the published numbers come back with
lambda·gamma = 1/24, i.e. gamma = 2.5 mm at R = 60 mm (equivalently 1.25 mm on a sphere of
*diameter* 60 mm, as the lab's later paper states). The default is therefore
``gamma=0.0025``; pass ``gamma=LITERAL_GAMMA`` for the literal reading. Two-finger grasps are
soft contacts, three-finger grasps hard contacts, so only the former depend on gamma.

The friction pyramid keeps the spec's default ``cone_reference``; SETUP.md notes its rotation
about the normal changes none of the four baseline qualities.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..grasp_io import to_toml
from .published import PAPER_MC_RANGE

DESIGNS = ("2N", "N+1")
FINGER_COUNTS = (2, 3)

#: Baseline design values: link length (m), tension sum (N), moment-arm magnitude (m).
BASELINE_LINK = 0.02
BASELINE_TENSION_SUM = 1000.0
BASELINE_ARM = 0.005
#: Sphere radius (m), friction coefficient and pyramid edges of the paper's grasps.
BASELINE_RADIUS = 0.06
BASELINE_FRICTION = 0.5
BASELINE_CONE_EDGES = 8
#: gamma that reproduces the published two-finger values, and the paper's literal wording.
RECONSTRUCTED_GAMMA = 0.0025
LITERAL_GAMMA = 0.00125
#: Baseline posture (rad): 0° ad-abduction, 45° extension, 45° flexion, 45° flexion.
BASELINE_POSTURE = (0.0, math.radians(45.0), math.radians(-45.0), math.radians(-45.0))

# Routing signs as SETUP.md prints them: flexion-positive, rows = joints, columns = tendons.
_FLEXION_PATTERNS = {
    "2N": (
        (+1, -1, 0, 0, 0, 0, 0, 0),
        (0, 0, +1, -1, +1, -1, +1, -1),
        (0, 0, 0, 0, +1, -1, +1, -1),
        (0, 0, 0, 0, 0, 0, +1, -1),
    ),
    "N+1": (
        (-1, +1, +1, +1, +1),
        (0, -1, +1, +1, +1),
        (0, 0, -1, +1, +1),
        (0, 0, 0, -1, +1),
    ),
}

# Joints 2-4 turn about +z_f, which is extension: a flexor produces negative torque there.
_JOINT_SIGN = (1, -1, -1, -1)

# ----------------------------------------------------------------------- parameters


def check_design(design):
    if design not in DESIGNS:
        raise ValueError(f"design: expected one of {DESIGNS}, got {design!r}")


def routing_pattern(design) -> np.ndarray:
    """Signs of the moment arms in the file's (DH-axis-positive) convention, 4 x l."""
    check_design(design)
    return np.array(_FLEXION_PATTERNS[design], dtype=float) * np.array(_JOINT_SIGN)[:, None]


def _arm_names(design):
    pattern = routing_pattern(design)
    return [
        (f"arm{i + 1},{j + 1}", i, j)
        for i in range(pattern.shape[0])
        for j in range(pattern.shape[1])
        if pattern[i, j] != 0
    ]


def parameter_names(design) -> list[str]:
    """The Monte Carlo parameters of a design, in a fixed order: ``link1..3``,
    ``tension1..l``, then ``arm{joint},{tendon}`` for each nonzero moment arm, row-major."""
    tendons = routing_pattern(design).shape[1]
    return (
        [f"link{i}" for i in (1, 2, 3)]
        + [f"tension{j}" for j in range(1, tendons + 1)]
        + [name for name, _, _ in _arm_names(design)]
    )


def baseline_parameters(design) -> dict[str, float]:
    """Baseline values of parameter_names(design): links 0.02 m, tensions 1000/l N, moment-arm
    magnitudes 0.005 m (signs come from the routing)."""
    names = parameter_names(design)
    tendons = routing_pattern(design).shape[1]
    values = {}
    for name in names:
        if name.startswith("link"):
            values[name] = BASELINE_LINK
        elif name.startswith("tension"):
            values[name] = BASELINE_TENSION_SUM / tendons
        else:
            values[name] = BASELINE_ARM
    return values


def _resolve_parameters(design, params):
    values = baseline_parameters(design)
    for name, value in (params or {}).items():
        if name not in values:
            raise ValueError(
                f"params: unknown parameter {name!r} for design {design}; "
                f"expected one of {list(values)}"
            )
        value = float(value)
        if not math.isfinite(value) or value < 0:
            raise ValueError(f"params[{name!r}]: expected a finite magnitude >= 0, got {value}")
        values[name] = value
    return values


# ----------------------------------------------------------------------- geometry


def _rot_x(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


# Columns: the DH frame {0} axes in finger coordinates (x0 = x_f, y0 = -z_f, z0 = y_f).
DH0_IN_FINGER = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def _dh_table(values):
    return [
        [0.0, math.pi / 2, 0.0, 0.0],
        [values["link1"], 0.0, 0.0, 0.0],
        [values["link2"], 0.0, 0.0, 0.0],
        [values["link3"], 0.0, 0.0, 0.0],
    ]


def _fingertip_in_dh0(dh, posture):
    """Fingertip position in DH frame {0}; the same DH formula the spec prescribes."""
    T = np.eye(4)
    for (a, alpha, d, offset), q in zip(dh, posture):
        th = q + offset
        ct, st, ca, sa = math.cos(th), math.sin(th), math.cos(alpha), math.sin(alpha)
        T = T @ np.array(
            [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [0.0, sa, ca, d],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
    return T[:3, 3]


def finger_rotations(fingers):
    """(name, rotation of the finger frame in the object frame) for each finger of a grasp."""
    if fingers == 2:
        return [("top", _rot_x(0.0)), ("bottom", _rot_x(math.pi))]
    if fingers == 3:
        return [
            ("bottom", _rot_x(math.pi)),
            ("top_plus", _rot_x(math.radians(30.0))),
            ("top_minus", _rot_x(math.radians(-30.0))),
        ]
    raise ValueError(f"fingers: expected one of {FINGER_COUNTS}, got {fingers!r}")


def _clean(x):
    # rot_x(pi) has 1.2e-16 where 0 is meant; exact zeros keep the files readable and make
    # the symmetric grasps exactly symmetric.
    return 0.0 if abs(x) < 1e-15 else float(x)


def grasp_dict(
    design,
    fingers,
    params=None,
    *,
    gamma=RECONSTRUCTED_GAMMA,
    friction=BASELINE_FRICTION,
    cone_edges=BASELINE_CONE_EDGES,
    radius=BASELINE_RADIUS,
    posture=None,
) -> dict:
    """A complete ``tgq-grasp/1`` dict of one of the paper's grasps.

    ``params`` overrides any subset of parameter_names(design) (magnitudes; signs come from
    the routing); every finger of the hand gets the same design. ``gamma`` is the soft-finger
    torsional coefficient of the two-finger grasps (three-finger grasps are hard contacts).
    ``posture`` (4 angles, rad) defaults to the paper's; each base is placed so that the
    fingertip at that posture lies exactly on its contact point.
    """
    check_design(design)
    values = _resolve_parameters(design, params)
    pattern = routing_pattern(design)
    arms = np.zeros_like(pattern)
    for name, i, j in _arm_names(design):
        arms[i, j] = pattern[i, j] * values[name]
    tensions = [values[f"tension{j}"] for j in range(1, pattern.shape[1] + 1)]
    q = [float(x) for x in (BASELINE_POSTURE if posture is None else posture)]
    if len(q) != 4:
        raise ValueError(f"posture: expected 4 joint angles, got {len(q)}")
    if not radius > 0:
        raise ValueError(f"radius: expected a number > 0, got {radius}")
    dh = _dh_table(values)
    tip0 = _fingertip_in_dh0(dh, q)

    finger_list, contacts = [], []
    for name, rot in finger_rotations(fingers):
        base_rot = rot @ DH0_IN_FINGER
        contact = radius * rot[:, 1]
        base = np.eye(4)
        base[:3, :3] = base_rot
        base[:3, 3] = contact - base_rot @ tip0
        finger_list.append(
            {
                "name": name,
                "base": [[_clean(x) for x in row] for row in base],
                "dh": dh,
                "posture": q,
                "moment_arms": [[_clean(x) for x in row] for row in arms],
                "max_tensions": tensions,
            }
        )
        contact_entry = {
            "finger": name,
            "normal": [_clean(-x) for x in rot[:, 1]],
            "friction": float(friction),
            "cone_edges": int(cone_edges),
        }
        if fingers == 2:
            contact_entry["torsional_friction"] = float(gamma)
        contacts.append(contact_entry)
    return {
        "format": "tgq-grasp/1",
        "grasp": {"torque_origin": [0.0, 0.0, 0.0], "torque_scale": 1.0 / radius},
        "fingers": finger_list,
        "contacts": contacts,
    }


def baseline(design, fingers, **kwargs):
    """One of the paper's grasps as a ``tgq.Grasp`` (keyword arguments as grasp_dict)."""
    from tgq import _core

    return _core.parse_grasp(json.dumps(grasp_dict(design, fingers, **kwargs)), "json")


# ----------------------------------------------------------------------- files


def write_baselines(directory, fmt="json") -> list[Path]:
    """Write the four baseline grasps to ``directory`` (created if needed) as
    ``{design}_{fingers}finger.{fmt}``; fmt is "json" or "toml". Returns the paths."""
    if fmt not in ("json", "toml"):
        raise ValueError(f"fmt: expected 'json' or 'toml', got {fmt!r}")
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for fingers in FINGER_COUNTS:
        for design in DESIGNS:
            data = grasp_dict(design, fingers)
            path = directory / f"{design}_{fingers}finger.{fmt}"
            text = json.dumps(data, indent=2) + "\n" if fmt == "json" else to_toml(data)
            path.write_text(text)
            paths.append(path)
    return paths


# ----------------------------------------------------------------------- sensitivities


def parameter_direction(design, fingers, name, model):
    """The change of every grasp input per unit of paper parameter ``name``: the parameter
    is shared by every finger, and a link length or a joint angle (``q1``..``q4``) also
    moves each base, since grasp_dict places the base so that the fingertip stays on its
    contact point."""
    pattern = routing_pattern(design)
    direction = {}
    for f in range(fingers):
        if name.startswith("link") or name.startswith("q"):
            jets = model.jets[f]
            if name.startswith("link"):
                i = int(name[4:])
                path, key = f"fingers[{f}].dh[{i}][0]", ("dh", (i, 0))
            else:
                i = int(name[1:]) - 1
                path, key = f"fingers[{f}].posture[{i}]", ("posture", (i,))
            direction[path] = 1.0
            d_tip = jets.d_tip[jets.index[key]]
            for r in range(3):
                direction[f"fingers[{f}].base[{r}][3]"] = -float(d_tip[r])
        elif name.startswith("tension"):
            direction[f"fingers[{f}].max_tensions[{int(name[7:]) - 1}]"] = 1.0
        else:
            i, j = (int(x) - 1 for x in name[3:].split(","))
            direction[f"fingers[{f}].moment_arms[{i}][{j}]"] = float(pattern[i, j])
    return direction


def sensitivity(design, fingers, params=None, *, names=None, exact=False, **kwargs) -> dict:
    """One-sided derivatives and elasticities of a paper grasp's quality with respect to its
    design parameters (``parameter_names(design)``: ``link1``, ``tension1``, ``arm1,1``, ...).

    Each parameter is shared by every finger, so its derivative is the directional
    derivative of ``tgq.sensitivity`` along all fingers' copies at once (at a kink this is
    not the sum of the per-finger one-sided values). Returns name -> dict with ``value``,
    ``d_plus``, ``d_minus`` (N per unit) and ``elasticity_plus``/``elasticity_minus``
    (value / q times them). ``params`` and keyword arguments are as for ``grasp_dict``;
    ``names`` restricts the parameters. With ``exact=True`` the tension and moment-arm
    parameters also get ``exact_elasticity_plus``/``exact_elasticity_minus``
    (``fractions.Fraction``, from ``tgq.sensitivity(..., exact=True)``); link lengths, which
    reach the exact sets through rounded cosines, stay float.
    """
    from fractions import Fraction

    import tgq

    values = _resolve_parameters(design, params)
    g = baseline(design, fingers, params=params, **kwargs)
    result = tgq.sensitivity(g, paths=[])
    exact_result = tgq.sensitivity(g, paths=[], exact=True) if exact else None
    q = result.quality
    out = {}
    for name in names or parameter_names(design):
        if name not in values:
            raise ValueError(f"names: unknown parameter {name!r} for design {design}; "
                             f"expected one of {list(values)}")
        direction = parameter_direction(design, fingers, name, result._model)
        v = values[name]
        rel = exact_result.exact_relative_derivative(direction) if exact_result is not None else None
        if rel is not None:
            e_up, e_down = Fraction(v) * rel[0], Fraction(v) * rel[1]
            out[name] = {"value": v, "d_plus": exact_result.quality * float(rel[0]),
                         "d_minus": exact_result.quality * float(rel[1]),
                         "elasticity_plus": float(e_up), "elasticity_minus": float(e_down),
                         "exact_elasticity_plus": e_up, "exact_elasticity_minus": e_down}
            continue
        up, down = result.derivative(direction)
        out[name] = {"value": v, "d_plus": up, "d_minus": down,
                     "elasticity_plus": v / q * up if q else math.nan,
                     "elasticity_minus": v / q * down if q else math.nan}
    return out


# ----------------------------------------------------------------------- postures

#: Names of the four joint angles a design may vary (every finger shares them).
POSTURE_NAMES = ("q1", "q2", "q3", "q4")
