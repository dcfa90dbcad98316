"""Import tendon-driven fingers from MuJoCo models (MJCF, e.g. MyoHand) as ``tgq.Finger``.

Needs the optional extra ``tgq[mujoco]`` (``mujoco``; ``myo-sim`` for the human hand).

A finger is a chain of hinge joints from the model, ending at a site (the fingertip), taken at
one posture:

* **kinematics**: the joint axes at the posture, re-expressed as a standard DH table (one row
  per joint) and a base pose, so that tgq's forward kinematics reproduces MuJoCo's fingertip
  position and Jacobian at every posture of the chain (not only the one imported);
* **moment arms**: ``R = -(actuator moment)^T`` on the finger's joints. MuJoCo's actuator
  moment is gear times the tendon Jacobian dL/dq, and a muscle pulls (negative actuator
  force), so a pulling tension t >= 0 gives joint torque ``R t`` as the spec requires;
* **tension limits**: each actuator's force interval at the posture and zero velocity.
  Muscles: passive force (MuJoCo's ``mju_muscleBias``) up to passive plus F0 times the active
  force-length factor (``mju_muscleGain``, which also resolves a negative F0 in the XML as
  ``scale / acc0``); the tension at full activation is what MuJoCo itself produces, so
  ``min_tensions`` is the passive force and ``max_tensions`` the passive plus active maximum.
  Other actuators: gain x control (or activation) range plus bias, clipped to ``forcerange``.
  An interval that straddles zero (a bidirectional motor) becomes an antagonist pair of
  tendons ``name+`` / ``name-``;
* **couplings** from joint equality constraints (linearised at the posture);
* joints upstream of the finger are held fixed at the posture; their muscles still count
  when they also cross the finger's joints. Free joints on the chain are refused.

The MuJoCo world frame is the object frame of the resulting grasp.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import List, Mapping, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from . import _core

__all__ = ["Imported", "MjcfError", "FingerSpec", "finger", "grasp", "import_finger", "load_model",
           "parse_finger_spec", "posture_qpos", "read_tendon_table", "sphere_contacts", "urdf_finger",
           "urdf_fingers"]


class MjcfError(_core.InvalidInputError):
    """A MuJoCo model that cannot become a tgq finger; the message names the element."""


# Below this cross-product norm s two unit joint axes are treated as parallel. Standard DH
# is ill-conditioned for nearly parallel axes: the exact common normal's feet lie ~L/s away,
# so rounding costs ~1e-16 L/s, while treating the axes as parallel costs ~s L (L: link
# length). The two balance at s = 1e-8, which bounds the fingertip error by about 1e-9 m for
# 5-cm links; outside 1e-11 < s < 1e-5 the error stays below 1e-12 m. Exactly parallel axes
# in a model come out of MuJoCo's quaternions with s ~ 1e-16.
_PARALLEL = 1e-8


def _mujoco():
    try:
        import mujoco
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("tgq.mjcf needs MuJoCo: pip install 'tgq[mujoco]' (or pip install mujoco)") from e
    return mujoco


def load_model(model):
    """``model`` as a ``mujoco.MjModel``: an MjModel passes through, a path (str or Path) to an
    MJCF or URDF file is compiled by MuJoCo, and ``"myo_sim:NAME"`` is myo-sim's model NAME
    (``myo_sim:myohand_r`` is MyoHand; myo-sim composes it in Python, so it has no file)."""
    mujoco = _mujoco()
    if isinstance(model, mujoco.MjModel):
        return model
    if isinstance(model, str) and model.startswith("myo_sim:"):
        try:
            import myo_sim
        except ImportError:
            raise MjcfError(f"model: {model!r} needs myo-sim (pip install myo-sim)") from None
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # myo-sim warns about its own attach prefix
            try:
                return myo_sim.load_model(model[len("myo_sim:"):])
            except (ValueError, KeyError) as e:
                raise MjcfError(f"model: myo-sim has no model {model[len('myo_sim:'):]!r} ({e})") from None
    if isinstance(model, (str, Path)):
        path = Path(model)
        if not path.is_file():
            raise MjcfError(f"model: expected an MJCF file, got {str(path)!r} (no such file)")
        try:
            return mujoco.MjModel.from_xml_path(str(path))
        except ValueError as e:
            first = str(e).strip().splitlines()[0] if str(e).strip() else "compile error"
            raise MjcfError(f"model: MuJoCo cannot load {str(path)!r}: {first}") from None
    raise MjcfError(f"model: expected a mujoco.MjModel or a file path, got {type(model).__name__}")


def _name(m, objtype, i) -> str:
    mujoco = _mujoco()
    n = mujoco.mj_id2name(m, objtype, int(i))
    return n if n else f"#{int(i)}"


def _id(m, objtype, name: str, field: str, kind: str) -> int:
    mujoco = _mujoco()
    i = mujoco.mj_name2id(m, objtype, str(name))
    if i < 0:
        raise MjcfError(f"{field}: no {kind} named {name!r} in the model")
    return i


def _ancestors(m, body: int) -> List[int]:
    """Bodies from the world's child down to ``body`` (world excluded)."""
    chain = []
    while body > 0:
        chain.append(body)
        body = int(m.body_parentid[body])
    return chain[::-1]


def _dense(values, rownnz, rowadr, colind, rows: int, cols: int) -> np.ndarray:
    """A MuJoCo sparse row matrix as a dense array (MuJoCo 3+ stores actuator moments sparse)."""
    values = np.asarray(values).ravel()
    out = np.zeros((rows, cols))
    for r in range(rows):
        a, k = int(rowadr[r]), int(rownnz[r])
        out[r, np.asarray(colind[a:a + k], dtype=int)] = values[a:a + k]
    return out


def actuator_moment(m, d) -> np.ndarray:
    """Dense nu x nv actuator moment matrix (gear x transmission Jacobian) of the current state."""
    if d.actuator_moment.size == m.nu * m.nv and not hasattr(d, "moment_rownnz"):
        return np.array(d.actuator_moment).reshape(m.nu, m.nv)
    return _dense(d.actuator_moment, d.moment_rownnz, d.moment_rowadr, d.moment_colind, m.nu, m.nv)


def tendon_jacobian(m, d) -> np.ndarray:
    """Dense ntendon x nv tendon Jacobian dL/dq. Recent MuJoCo stores it sparse, with the
    sparsity pattern in the model (``m.ten_J_rownnz`` ...); older versions store it dense."""
    J = np.asarray(d.ten_J).ravel()
    if hasattr(m, "ten_J_rownnz") and J.size != m.ntendon * m.nv:
        return _dense(J, m.ten_J_rownnz, m.ten_J_rowadr, m.ten_J_colind, m.ntendon, m.nv)
    if hasattr(d, "ten_J_rownnz") and J.size != m.ntendon * m.nv:
        return _dense(J, d.ten_J_rownnz, d.ten_J_rowadr, d.ten_J_colind, m.ntendon, m.nv)
    return J.reshape(m.ntendon, m.nv).copy()


# --- posture -----------------------------------------------------------------------------


def _joint_equalities(m):
    """Active joint equality constraints as (dependent joint, independent joint or -1, polycoef)."""
    mujoco = _mujoco()
    out = []
    for e in range(m.neq):
        if int(m.eq_type[e]) == mujoco.mjtEq.mjEQ_JOINT and m.eq_active0[e]:
            out.append((int(m.eq_obj1id[e]), int(m.eq_obj2id[e]), np.array(m.eq_data[e, :5], dtype=float)))
    return out


def _poly(c, x):
    return c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * c[4])))


def _dpoly(c, x):
    return c[1] + x * (2 * c[2] + x * (3 * c[3] + x * 4 * c[4]))


def posture_qpos(model, posture: Optional[Mapping[str, float]] = None) -> np.ndarray:
    """Full qpos for a posture: the model's reference ``qpos0`` with the named hinge/slide joints
    set, and joints fixed by joint equality constraints set from their polynomial (MuJoCo's
    rule: ``q1 - q1_0 = poly(q2 - q2_0)``). A joint given explicitly that breaks its equality
    by more than 1e-9 rad is an error."""
    mujoco = _mujoco()
    m = load_model(model)
    q = np.array(m.qpos0, dtype=float)
    given = set()
    for name, value in (posture or {}).items():
        j = _id(m, mujoco.mjtObj.mjOBJ_JOINT, name, f"posture[{name!r}]", "joint")
        if int(m.jnt_type[j]) not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            raise MjcfError(f"posture[{name!r}]: expected a hinge or slide joint, got a "
                            f"{mujoco.mjtJoint(m.jnt_type[j]).name[6:].lower()} joint")
        v = float(value)
        if not math.isfinite(v):
            raise MjcfError(f"posture[{name!r}]: expected a finite angle, got {value!r}")
        q[m.jnt_qposadr[j]] = v
        given.add(j)
    eqs = _joint_equalities(m)
    # Chained equalities (q1 from q2 from q3) settle in at most len(eqs) passes.
    for _ in range(len(eqs) + 1):
        for j1, j2, c in eqs:
            if j1 in given:
                continue
            x = 0.0 if j2 < 0 else q[m.jnt_qposadr[j2]] - m.qpos0[m.jnt_qposadr[j2]]
            q[m.jnt_qposadr[j1]] = m.qpos0[m.jnt_qposadr[j1]] + _poly(c, x)
    for j1, j2, c in eqs:
        if j1 in given:
            x = 0.0 if j2 < 0 else q[m.jnt_qposadr[j2]] - m.qpos0[m.jnt_qposadr[j2]]
            want = m.qpos0[m.jnt_qposadr[j1]] + _poly(c, x)
            if abs(q[m.jnt_qposadr[j1]] - want) > 1e-9:
                n1 = _name(m, mujoco.mjtObj.mjOBJ_JOINT, j1)
                raise MjcfError(f"posture[{n1!r}]: expected {want!r} (joint equality constraint), "
                                f"got {q[m.jnt_qposadr[j1]]!r}")
    return q


def _state(m, qpos):
    """MjData at qpos (zero velocity) with kinematics, tendons and transmissions computed."""
    mujoco = _mujoco()
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    mujoco.mj_tendon(m, d)
    mujoco.mj_transmission(m, d)
    return d


# --- kinematics --------------------------------------------------------------------------


def _common_normal(p1, u1, p2, u2, o, x_prev):
    """Common normal from line (p1, u1) to line (p2, u2): its foot f on line 1, unit direction x
    and length a >= 0. For parallel lines the normal is not unique; the one through ``o`` (a
    point on line 1) is taken so that the DH offset d along line 1 is zero, and coincident
    lines keep ``x_prev``."""
    c = np.cross(u1, u2)
    s = float(np.linalg.norm(c))
    if s > _PARALLEL:
        w = p1 - p2
        b, dd, e = float(u1 @ u2), float(u1 @ w), float(u2 @ w)
        t1 = (b * e - dd) / (s * s)
        f = p1 + t1 * u1
        t2 = (e - b * dd) / (s * s)
        g = p2 + t2 * u2
        # g - f is parallel to u1 x u2; taking the direction from the cross product is
        # exact even when the lines (nearly) intersect and g - f is rounding noise.
        x = c / s
        a = float((g - f) @ x)
        if a < 0:
            x, a = -x, -a
        return f, x, a
    f = o
    g = p2 + float((o - p2) @ u2) * u2
    v = g - f
    a = float(np.linalg.norm(v))
    if a <= 1e-15:
        return f, x_prev, 0.0
    return f, v / a, a


def _angle(x_from, x_to, axis) -> float:
    return math.atan2(float(np.cross(x_from, x_to) @ axis), float(x_from @ x_to))


def dh_from_axes(anchors, axes, tip, q) -> Tuple[np.ndarray, np.ndarray]:
    """Standard DH rows ``[a, alpha, d, theta_offset]`` and the 4x4 base pose of a revolute
    chain given, at joint angles ``q``, its joint axes (world points ``anchors`` and unit
    directions ``axes``, proximal first) and the fingertip point ``tip``.

    Frame i-1's z is joint i's axis and x_i is the common normal from axis i to axis i+1. The
    last frame is free: its x points from the last axis to the tip and its z stays parallel to
    the last axis (alpha = 0), so the tip, which only needs cylindrical coordinates about the
    last axis, is that frame's origin. The base frame sits on joint 1's axis at the foot of
    the first common normal with x_0 = x_1, so d_1 = 0 and theta_offset_1 = -q_1.

    Consecutive axes closer to parallel than about 1e-5 rad (but not exactly parallel) cost
    accuracy, up to about 1e-9 m at the fingertip (see ``_PARALLEL``).
    """
    P = np.asarray(tip, dtype=float)
    A = [np.asarray(p, dtype=float) for p in anchors]
    U = [np.asarray(u, dtype=float) / np.linalg.norm(u) for u in axes]
    n = len(U)

    def normal(i, o, x_prev):
        # the common normal from axis i to axis i+1, or to the tip for the last axis
        if i + 1 < n:
            return _common_normal(A[i], U[i], A[i + 1], U[i + 1], o, x_prev)
        f = A[i] + float((P - A[i]) @ U[i]) * U[i]
        v = P - f
        a = float(np.linalg.norm(v))
        return (f, x_prev, 0.0) if a <= 1e-15 else (f, v / a, a)

    # Frame 0: for the first normal any point of axis 1 may serve as o for the parallel case.
    f1, x1, a1 = normal(0, A[0], _perpendicular(U[0]))
    base = np.eye(4)
    base[:3, 0], base[:3, 2] = x1, U[0]
    base[:3, 1] = np.cross(U[0], x1)
    base[:3, 3] = f1
    rows = []
    o, x = f1, x1
    for i in range(n):
        f, xi, a = (f1, x1, a1) if i == 0 else normal(i, o, x)
        d = float((f - o) @ U[i])
        theta = _angle(x, xi, U[i])
        alpha = _angle(U[i], U[i + 1], xi) if i + 1 < n else 0.0
        rows.append([a, alpha, d, theta - float(q[i])])
        o, x = f + a * xi, xi
    return np.array(rows), base


def _perpendicular(u):
    e = np.eye(3)[int(np.argmin(np.abs(u)))]
    v = e - float(e @ u) * u
    return v / np.linalg.norm(v)


# --- the finger --------------------------------------------------------------------------


def _chain(m, joint_ids: Sequence[int], site: int, joints: Sequence[str], tip: str, hold_fixed: str):
    """Checks that the joints form a chain ending at the site; returns the joints upstream of
    the first listed one that move the fingertip (held fixed). ``tip`` names the fingertip in
    messages ("site 'IFtip_r'")."""
    mujoco = _mujoco()
    J = mujoco.mjtJoint
    path = [j for b in _ancestors(m, int(m.site_bodyid[site])) for j in range(m.njnt) if m.jnt_bodyid[j] == b]
    pos = {j: k for k, j in enumerate(path)}
    for k, j in enumerate(path):
        if int(m.jnt_type[j]) == J.mjJNT_FREE:
            raise MjcfError(f"joint {_name(m, mujoco.mjtObj.mjOBJ_JOINT, j)!r}: a free joint moves "
                            f"{tip}; tgq fingers have a fixed base (weld the hand instead)")
    for k, (name, j) in enumerate(zip(joints, joint_ids)):
        if j not in pos:
            raise MjcfError(f"joints[{k}]: joint {name!r} is not in the chain from the world to {tip}")
        if int(m.jnt_type[j]) != J.mjJNT_HINGE:
            raise MjcfError(f"joints[{k}]: joint {name!r} is a {J(m.jnt_type[j]).name[6:].lower()} joint; "
                            f"tgq fingers have revolute (hinge) joints only")
        if k and pos[j] <= pos[joint_ids[k - 1]]:
            raise MjcfError(f"joints[{k}]: joint {name!r} must come after {joints[k - 1]!r} in the chain "
                            f"from the world to {tip} (proximal first)")
    listed = set(joint_ids)
    first = pos[joint_ids[0]]
    for j in path[first:]:
        if j not in listed:
            raise MjcfError(f"joint {_name(m, mujoco.mjtObj.mjOBJ_JOINT, j)!r}: moves {tip} "
                            f"between the finger's joints but is not listed in joints")
    upstream = path[:first]
    if upstream and hold_fixed != "upstream":
        raise MjcfError(f"joint {_name(m, mujoco.mjtObj.mjOBJ_JOINT, upstream[0])!r}: lies upstream of the "
                        f"finger and moves {tip}; list it or hold it fixed (hold_fixed='upstream')")
    return upstream


def _coupling(m, joint_ids: Sequence[int], qpos) -> Optional[np.ndarray]:
    """q = C q_independent from the joint equalities among the finger's joints (linearised at
    the posture); None when no finger joint is coupled."""
    eqs = {j1: (j2, c) for j1, j2, c in _joint_equalities(m)}
    col = {j: k for k, j in enumerate(joint_ids)}
    if not any(j in eqs for j in joint_ids):
        return None

    def row(j, depth=0):
        # dq_j as a combination of the finger joints' velocities; a joint equality to a joint
        # outside the finger (held fixed) or to nothing locks the dependent joint.
        r = np.zeros(len(joint_ids))
        if j in eqs and depth <= len(eqs):
            j2, c = eqs[j]
            if j2 < 0:
                return r
            slope = _dpoly(c, qpos[m.jnt_qposadr[j2]] - m.qpos0[m.jnt_qposadr[j2]])
            return slope * row(j2, depth + 1)
        if j in col:
            r[col[j]] = 1.0
        return r

    full = np.array([row(j) for j in joint_ids])
    independent = [k for k, j in enumerate(joint_ids) if j not in eqs]
    return full[:, independent]


def _check_tendon_lengths(m, d, first_body: int) -> None:
    """Refuse actuated spatial tendons of zero length that touch the finger's moving bodies:
    MuJoCo then reports zero moments (a zero-length tendon has no direction), which would
    silently drop the tendon. A fixed tendon's length is a linear form in q and may be zero
    anywhere, so only spatial ones are checked."""
    mujoco = _mujoco()
    O, W = mujoco.mjtObj, mujoco.mjtWrap
    for a in range(m.nu):
        if int(m.actuator_trntype[a]) != mujoco.mjtTrn.mjTRN_TENDON:
            continue
        t = int(m.actuator_trnid[a, 0])
        adr, num = int(m.tendon_adr[t]), int(m.tendon_num[t])
        if num == 0 or int(m.wrap_type[adr]) == W.mjWRAP_JOINT or abs(float(d.ten_length[t])) > 1e-12:
            continue
        bodies = []
        for w in range(adr, adr + num):
            if int(m.wrap_type[w]) == W.mjWRAP_SITE:
                bodies.append(int(m.site_bodyid[m.wrap_objid[w]]))
            elif int(m.wrap_type[w]) in (W.mjWRAP_SPHERE, W.mjWRAP_CYLINDER):
                bodies.append(int(m.geom_bodyid[m.wrap_objid[w]]))
        if any(first_body in _ancestors(m, b) for b in bodies):
            raise MjcfError(f"tendon {_name(m, O.mjOBJ_TENDON, t)!r} (actuator {_name(m, O.mjOBJ_ACTUATOR, a)!r}): "
                            f"zero length at the posture; its moment arms are undefined")


def _force_interval(m, d, a: int) -> Tuple[float, float]:
    """The actuator's force interval at the current state and zero velocity."""
    mujoco = _mujoco()
    G, B, D = mujoco.mjtGain, mujoco.mjtBias, mujoco.mjtDyn
    name = _name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a)
    length = float(d.actuator_length[a])
    gp, bp = np.array(m.actuator_gainprm[a, :9], dtype=float), np.array(m.actuator_biasprm[a, :9], dtype=float)
    if int(m.actuator_gaintype[a]) == G.mjGAIN_MUSCLE:
        lr = np.array(m.actuator_lengthrange[a], dtype=float)
        if not lr[1] > lr[0]:
            raise MjcfError(f"actuator {name!r}: muscle length range is empty ({lr[0]!r}, {lr[1]!r}); "
                            f"MuJoCo cannot normalise its length")
        acc0 = float(m.actuator_acc0[a])
        # Force-length at zero velocity; mju_muscleGain applies MuJoCo's own F0 rule
        # (a negative force attribute means scale / acc0).
        gain = mujoco.mju_muscleGain(length, 0.0, lr, acc0, gp)
        bias = (mujoco.mju_muscleBias(length, lr, acc0, bp)
                if int(m.actuator_biastype[a]) == B.mjBIAS_MUSCLE else 0.0)
        # Activation lies in [0, 1] and settles at the control, so a control range caps it.
        u_lo, u_hi = 0.0, 1.0
        if m.actuator_ctrllimited[a]:
            u_lo, u_hi = max(0.0, float(m.actuator_ctrlrange[a, 0])), min(1.0, float(m.actuator_ctrlrange[a, 1]))
    elif int(m.actuator_gaintype[a]) in (G.mjGAIN_FIXED, G.mjGAIN_AFFINE):
        gain = gp[0] + (gp[1] * length if int(m.actuator_gaintype[a]) == G.mjGAIN_AFFINE else 0.0)
        if int(m.actuator_biastype[a]) == B.mjBIAS_NONE:
            bias = 0.0
        elif int(m.actuator_biastype[a]) == B.mjBIAS_AFFINE:
            bias = bp[0] + bp[1] * length
        else:
            raise MjcfError(f"actuator {name!r}: bias type {B(m.actuator_biastype[a]).name} is not supported")
        dyn = int(m.actuator_dyntype[a])
        if dyn == D.mjDYN_NONE or dyn in (D.mjDYN_FILTER, D.mjDYN_FILTEREXACT) and not m.actuator_actlimited[a]:
            # the force follows the control (a filter's activation settles at it)
            lim, rng = m.actuator_ctrllimited[a], m.actuator_ctrlrange[a]
        elif dyn in (D.mjDYN_INTEGRATOR, D.mjDYN_FILTER, D.mjDYN_FILTEREXACT):
            lim, rng = m.actuator_actlimited[a], m.actuator_actrange[a]
        else:
            raise MjcfError(f"actuator {name!r}: dynamics type {D(dyn).name} is not supported")
        u_lo, u_hi = (float(rng[0]), float(rng[1])) if lim else (-math.inf, math.inf)
    else:
        raise MjcfError(f"actuator {name!r}: gain type {G(m.actuator_gaintype[a]).name} is not supported")
    with np.errstate(invalid="ignore"):
        ends = [gain * u + bias if gain != 0 else bias for u in (u_lo, u_hi)]
    lo, hi = min(ends), max(ends)
    if m.actuator_forcelimited[a]:
        flo, fhi = (float(x) for x in m.actuator_forcerange[a])
        lo, hi = min(max(lo, flo), fhi), min(max(hi, flo), fhi)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise MjcfError(f"actuator {name!r}: no force limit (expected a forcerange, or a ctrlrange "
                        f"with a fixed gain), got force interval [{lo}, {hi}]")
    return lo, hi


class Imported(NamedTuple):
    """An imported finger with what the core ``Finger`` does not keep: which actuator each
    tendon column comes from (``sign`` +1 or -1: tension t gives actuator force sign * t)."""

    finger: "_core.Finger"
    tendon_names: List[str]
    actuators: List[int]
    signs: List[int]
    qpos: np.ndarray


def finger(model, joints: Sequence[str], tip_site: str, posture: Optional[Mapping[str, float]] = None,
           name: Optional[str] = None, *, hold_fixed: str = "upstream", tolerance: float = 0.0):
    """A ``tgq.Finger`` from a MuJoCo model (``import_finger(...).finger``; see there)."""
    return import_finger(model, joints, tip_site, posture, name, hold_fixed=hold_fixed, tolerance=tolerance).finger


def import_finger(model, joints: Sequence[str], tip_site: str, posture: Optional[Mapping[str, float]] = None,
                  name: Optional[str] = None, *, hold_fixed: str = "upstream", tolerance: float = 0.0) -> Imported:
    """A finger from a MuJoCo model, as an ``Imported`` record (the ``tgq.Finger`` and its
    tendons' actuator names).

    ``model``: a ``mujoco.MjModel`` or a path to an MJCF file. ``joints``: the finger's hinge
    joint names, proximal first (coupled joints included). ``tip_site``: the site at the
    fingertip. ``posture``: joint name -> angle (rad) for the joints that matter (the finger's
    and every joint its muscles cross); others stay at the model's reference ``qpos0``, and
    joints set by joint equality constraints follow them. ``name``: the finger's name
    (default: the tip site's). ``hold_fixed="upstream"`` holds joints between the world and
    the first listed joint fixed at the posture (``"none"`` refuses them instead).

    Tendons are the actuators with a nonzero moment on the finger's joints, named after the
    actuator (a bidirectional one gives ``name+`` and ``name-``). Actuators whose moment on
    every finger joint is at most ``tolerance`` are left out.

    Raises ``MjcfError`` (a ``tgq.InvalidInputError``) naming the element for a missing site
    or joint, joints that are not a chain, a free joint, a zero-length tendon, an actuator
    with no force limit and unsupported transmissions.
    """
    mujoco = _mujoco()
    O = mujoco.mjtObj
    m = load_model(model)
    joints = [str(j) for j in joints]
    if not joints:
        raise MjcfError("joints: expected at least one joint name, got none")
    if len(set(joints)) != len(joints):
        raise MjcfError(f"joints: expected distinct joint names, got {joints}")
    if hold_fixed not in ("upstream", "none"):
        raise MjcfError(f"hold_fixed: expected 'upstream' or 'none', got {hold_fixed!r}")
    site = _id(m, O.mjOBJ_SITE, tip_site, "tip_site", "site")
    jids = [_id(m, O.mjOBJ_JOINT, j, f"joints[{k}]", "joint") for k, j in enumerate(joints)]
    _chain(m, jids, site, joints, f"site {tip_site!r}", hold_fixed)
    qpos = posture_qpos(m, posture)
    d = _state(m, qpos)
    dofs = [int(m.jnt_dofadr[j]) for j in jids]
    q = np.array([qpos[m.jnt_qposadr[j]] for j in jids])
    dh, base = dh_from_axes(d.xanchor[jids], d.xaxis[jids], d.site_xpos[site], q)

    _check_tendon_lengths(m, d, int(m.jnt_bodyid[jids[0]]))
    moment = actuator_moment(m, d)[:, dofs]  # nu x n
    cols, tmin, tmax, names, acts, signs = [], [], [], [], [], []
    for a in range(m.nu):
        if not np.any(np.abs(moment[a]) > tolerance):
            continue
        aname = _name(m, O.mjOBJ_ACTUATOR, a)
        trn = int(m.actuator_trntype[a])
        if trn not in (mujoco.mjtTrn.mjTRN_TENDON, mujoco.mjtTrn.mjTRN_JOINT, mujoco.mjtTrn.mjTRN_JOINTINPARENT):
            raise MjcfError(f"actuator {aname!r}: transmission {mujoco.mjtTrn(trn).name} is not supported "
                            f"(tendon or joint transmissions only)")
        lo, hi = _force_interval(m, d, a)
        r = moment[a]
        # Force f acts as moment^T f. A pulling tension t >= 0 is t = -f for a force interval
        # at or below zero (muscles), t = f at or above it; straddling zero, two antagonists.
        if hi <= 0:
            cols.append(-r), tmin.append(-hi + 0.0), tmax.append(-lo + 0.0), names.append(aname), signs.append(-1)
        elif lo >= 0:
            cols.append(r), tmin.append(lo), tmax.append(hi), names.append(aname), signs.append(1)
        else:
            cols += [r, -r]
            tmin += [0.0, 0.0]
            tmax += [hi, -lo]
            names += [aname + "+", aname + "-"]
            signs += [1, -1]
        acts += [a] * (len(cols) - len(acts))
    if not cols:
        raise MjcfError(f"joints: no actuator acts on joints {joints}")
    R = np.array(cols).T
    C = _coupling(m, jids, qpos)
    f = _core.Finger(name if name is not None else tip_site, dh, q, R, np.array(tmax), base=base,
                     min_tensions=np.array(tmin), coupling=C)
    return Imported(f, names, acts, signs, qpos)


# --- contacts ----------------------------------------------------------------------------


def _geom_normal(m, d, g: int, p) -> np.ndarray:
    """Outward unit surface normal of geom g for a fingertip at p (world frame): for a point
    outside a sphere, capsule, cylinder or box, the direction from the nearest surface point
    to p; inside, the normal of the nearest face. For an ellipsoid, the gradient of its
    implicit function at p (the surface normal when p is on the surface)."""
    mujoco = _mujoco()
    T = mujoco.mjtGeom
    R = np.array(d.geom_xmat[g]).reshape(3, 3)
    x = R.T @ (np.asarray(p, dtype=float) - d.geom_xpos[g])  # in the geom frame
    s = np.array(m.geom_size[g], dtype=float)
    t = int(m.geom_type[g])
    if t == T.mjGEOM_SPHERE:
        v = x
    elif t == T.mjGEOM_CAPSULE:
        v = x - np.array([0.0, 0.0, np.clip(x[2], -s[1], s[1])])
    elif t == T.mjGEOM_ELLIPSOID:
        v = x / s[:3] ** 2  # gradient of sum (x_i / s_i)^2
    elif t in (T.mjGEOM_CYLINDER, T.mjGEOM_BOX):
        if t == T.mjGEOM_BOX:
            q = np.clip(x, -s[:3], s[:3])  # nearest point of the solid box
            depth = s[:3] - np.abs(x)  # inside: distance to each face pair
            inward = np.zeros(3)
            k = int(np.argmin(depth))
            inward[k] = np.sign(x[k]) or 1.0
        else:
            rho = math.hypot(x[0], x[1])
            scale = min(1.0, s[0] / rho) if rho > 0 else 1.0
            q = np.array([x[0] * scale, x[1] * scale, np.clip(x[2], -s[1], s[1])])
            side, cap = s[0] - rho, s[1] - abs(x[2])
            inward = (np.array([x[0], x[1], 0.0]) if side < cap and rho > 0
                      else np.array([0.0, 0.0, np.sign(x[2]) or 1.0]))
        v = x - q if np.any(x != q) else inward
    else:
        raise MjcfError(f"geom {_name(m, mujoco.mjtObj.mjOBJ_GEOM, g)!r}: type {T(t).name} is not supported "
                        f"(sphere, capsule, ellipsoid, cylinder or box)")
    nv = float(np.linalg.norm(v))
    if nv == 0:
        raise MjcfError(f"geom {_name(m, mujoco.mjtObj.mjOBJ_GEOM, g)!r}: the fingertip is at its centre; "
                        f"no surface normal")
    return R @ (v / nv)


def sphere_contacts(fingers, centre, *, friction: float = 0.5, cone_edges: int = 8,
                    torsional_friction: float = 0.0) -> list:
    """One ``tgq.Contact`` per finger with the inward normal of a sphere centred at ``centre``:
    the unit vector from the fingertip to the centre."""
    c = np.asarray(centre, dtype=float)
    out = []
    for k, f in enumerate(fingers):
        tip = np.asarray(_core.finger_kinematics(f).fingertip, dtype=float)
        v = c - tip
        if not np.linalg.norm(v) > 0:
            raise MjcfError(f"fingers[{k}]: fingertip {f.name!r} is at the sphere's centre; no normal")
        out.append(_core.Contact(f.name, v / np.linalg.norm(v), friction, cone_edges,
                                 torsional_friction=torsional_friction))
    return out


def grasp(fingers, obj, *, model=None, posture: Optional[Mapping[str, float]] = None, friction: float = 0.5,
          cone_edges: int = 8, torsional_friction: float = 0.0, torque_scale: Optional[float] = None):
    """A ``tgq.Grasp`` of imported fingers on an object, one contact per fingertip.

    ``obj`` is ``("sphere", centre)`` or ``("sphere", centre, radius)``, or the name of a
    geom of ``model`` (sphere, capsule, ellipsoid, cylinder or box), placed at ``posture``.
    Each contact sits at its fingertip (the spec's rule) with the inward normal of the
    object's surface nearest to it. Torques are taken about the object's centre, scaled by
    ``torque_scale`` (default 1 / the object's radius, or bounding radius for a geom).
    """
    fingers = list(fingers)
    if not fingers:
        raise MjcfError("fingers: expected at least one finger, got none")
    if isinstance(obj, (tuple, list)) and obj and obj[0] == "sphere":
        centre = np.asarray(obj[1], dtype=float)
        if centre.shape != (3,):
            raise MjcfError(f"obj: expected a sphere centre of 3 numbers, got {obj[1]!r}")
        tips = [np.asarray(_core.finger_kinematics(f).fingertip) for f in fingers]
        radius = float(obj[2]) if len(obj) > 2 else float(np.mean([np.linalg.norm(t - centre) for t in tips]))
        contacts = sphere_contacts(fingers, centre, friction=friction, cone_edges=cone_edges,
                                   torsional_friction=torsional_friction)
    elif isinstance(obj, str):
        if model is None:
            raise MjcfError(f"model: expected the MuJoCo model that holds geom {obj!r}, got None")
        mujoco = _mujoco()
        m = load_model(model)
        gid = _id(m, mujoco.mjtObj.mjOBJ_GEOM, obj, "obj", "geom")
        d = _state(m, posture_qpos(m, posture))
        centre, radius = np.array(d.geom_xpos[gid]), float(m.geom_rbound[gid])
        contacts = []
        for f in fingers:
            tip = np.asarray(_core.finger_kinematics(f).fingertip, dtype=float)
            contacts.append(_core.Contact(f.name, -_geom_normal(m, d, gid, tip), friction, cone_edges,
                                          torsional_friction=torsional_friction))
    else:
        raise MjcfError(f"obj: expected ('sphere', centre[, radius]) or a geom name, got {obj!r}")
    if torque_scale is None:
        if not radius > 0:
            raise MjcfError(f"obj: expected a positive object radius, got {radius!r}")
        torque_scale = 1.0 / radius
    return _core.Grasp(fingers, contacts, torque_scale=float(torque_scale), torque_origin=tuple(centre))


# --- URDF: kinematics from the robot description, tendons from a side table ---------------


def _table_error(where: str, msg: str) -> MjcfError:
    return MjcfError(f"{where}: {msg}")


def _numbers(value, where: str, shape) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise _table_error(where, f"expected numbers, got {value!r}") from None
    if a.shape != shape:
        want = " x ".join(map(str, shape)) if len(shape) > 1 else f"{shape[0]}"
        got = " x ".join(map(str, a.shape)) or "a scalar"
        raise _table_error(where, f"expected {want} numbers, got {got}")
    if not np.all(np.isfinite(a)):
        raise _table_error(where, "expected finite numbers")
    return a


def read_tendon_table(path) -> list:
    """The finger entries of a tendon side table (TOML or JSON): ``[[fingers]]`` with
    ``name``, ``joints`` (URDF revolute joints, proximal first), ``tip`` (a link: the
    fingertip is its origin plus optional ``tip_offset``, in the link frame),
    ``moment_arms`` (n x l, the spec's sign), ``max_tensions``, optional ``min_tensions``
    and ``tendon_names``."""
    import json

    path = Path(path)
    if not path.is_file():
        raise MjcfError(f"tendons: expected a side-table file, got {str(path)!r} (no such file)")
    text = path.read_text()
    try:
        if path.suffix == ".toml":
            import tomllib

            data = tomllib.loads(text)
        else:
            data = json.loads(text)
    except ImportError:  # pragma: no cover - Python < 3.11
        raise MjcfError("tendons: TOML side tables need Python 3.11 (tomllib); use JSON") from None
    except ValueError as e:
        raise MjcfError(f"{path.name}: not valid {path.suffix[1:].upper()}: {e}") from None
    fingers = data.get("fingers") if isinstance(data, dict) else None
    if not isinstance(fingers, list) or not fingers:
        raise MjcfError(f"{path.name}: fingers: expected a non-empty array of tables")
    return fingers


def _urdf_model(model, entries, where: str = "fingers"):
    """MuJoCo's compile of a URDF (or MJCF) file with one site per side-table entry at its
    fingertip, named ``tgq_tip_<k>``."""
    mujoco = _mujoco()
    if not isinstance(model, (str, Path)):
        raise MjcfError(f"model: expected a URDF file path, got {type(model).__name__}")
    path = Path(model)
    if not path.is_file():
        raise MjcfError(f"model: expected a URDF or MJCF file, got {str(path)!r} (no such file)")
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as e:
        raise MjcfError(f"model: MuJoCo cannot load {str(path)!r}: {str(e).strip().splitlines()[0]}") from None
    for k, entry in enumerate(entries):
        at = f"{where}[{k}]"
        for key in ("name", "joints", "tip", "moment_arms", "max_tensions"):
            if key not in entry:
                raise _table_error(f"{at}.{key}", "missing")
        link = spec.body(str(entry["tip"]))
        if link is None:
            raise _table_error(f"{at}.tip", f"no link named {entry['tip']!r} in {path.name}")
        offset = _numbers(entry.get("tip_offset", [0.0, 0.0, 0.0]), f"{at}.tip_offset", (3,))
        # MuJoCo fuses massless links (often the fingertip link) into their parents on
        # compile; a site added before compiling moves with it, so the tip survives.
        link.add_site(name=f"tgq_tip_{k}", pos=offset)
    try:
        return spec.compile()
    except ValueError as e:
        raise MjcfError(f"model: MuJoCo cannot compile {str(path)!r}: {str(e).strip().splitlines()[0]}") from None


def _urdf_finger_in(m, k: int, entry: Mapping, posture, where: str, hold_fixed: str):
    mujoco = _mujoco()
    joints = [str(j) for j in entry["joints"]]
    n = len(joints)
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"tgq_tip_{k}")
    jids = [_id(m, mujoco.mjtObj.mjOBJ_JOINT, j, f"{where}.joints[{i}]", "joint") for i, j in enumerate(joints)]
    if not jids:
        raise _table_error(f"{where}.joints", "expected at least one joint name, got none")
    _chain(m, jids, site, joints, f"link {str(entry['tip'])!r}", hold_fixed)
    shape = np.shape(entry["moment_arms"])
    if len(shape) != 2 or shape[0] != n or shape[1] == 0:
        raise _table_error(f"{where}.moment_arms", f"expected {n} rows (one per joint) of tendon moment arms, "
                           f"got shape {shape}")
    R = _numbers(entry["moment_arms"], f"{where}.moment_arms", shape)
    nt = shape[1]
    tmax = _numbers(entry["max_tensions"], f"{where}.max_tensions", (nt,))
    tmin = _numbers(entry.get("min_tensions", np.zeros(nt)), f"{where}.min_tensions", (nt,))
    if np.any(tmin < 0) or np.any(tmax < tmin):
        raise _table_error(f"{where}.max_tensions", "expected 0 <= min_tensions <= max_tensions")
    qpos = posture_qpos(m, posture)
    d = _state(m, qpos)
    q = np.array([qpos[m.jnt_qposadr[j]] for j in jids])
    dh, base = dh_from_axes(d.xanchor[jids], d.xaxis[jids], d.site_xpos[site], q)
    return _core.Finger(str(entry["name"]), dh, q, R, tmax, base=base, min_tensions=tmin,
                        coupling=_coupling(m, jids, qpos))


def urdf_finger(model, entry: Mapping, posture: Optional[Mapping[str, float]] = None, *,
                hold_fixed: str = "upstream"):
    """A ``tgq.Finger`` from a robot description (URDF, loaded by MuJoCo) and one side-table
    entry (see ``read_tendon_table``). The kinematics come from the description as for MJCF
    (joint axes at the posture as DH); the moment arms and tension limits, which a URDF does
    not have, from the entry, in the spec's convention."""
    m = _urdf_model(model, [entry])
    return _urdf_finger_in(m, 0, entry, posture, "fingers[0]", hold_fixed)


def urdf_fingers(model, table, posture: Optional[Mapping[str, float]] = None) -> list:
    """Every finger of a side table (a path or the list ``read_tendon_table`` returns)."""
    entries = read_tendon_table(table) if isinstance(table, (str, Path)) else list(table)
    m = _urdf_model(model, entries)
    return [_urdf_finger_in(m, k, e, posture, f"fingers[{k}]", "upstream") for k, e in enumerate(entries)]


# --- the command line's finger syntax -----------------------------------------------------


class FingerSpec(tuple):
    """(name, joints, tip_site) parsed from ``name=joint,joint,...:site``."""

    __slots__ = ()

    def __new__(cls, name, joints, site):
        return super().__new__(cls, (name, tuple(joints), site))

    name = property(lambda s: s[0])
    joints = property(lambda s: s[1])
    site = property(lambda s: s[2])


def parse_finger_spec(text: str) -> FingerSpec:
    """Parse ``name=joint,joint,...:tip_site`` (the ``--finger`` argument)."""
    name, eq, rest = text.partition("=")
    joints, colon, site = rest.rpartition(":")
    if not eq or not colon or not name or not site or not joints:
        raise MjcfError(f"--finger: expected name=joint,joint,...:tip_site, got {text!r}")
    return FingerSpec(name, [j for j in joints.split(",") if j], site)


def _parse_posture(items) -> dict:
    out = {}
    for item in items or []:
        name, eq, value = str(item).partition("=")
        try:
            out[name] = float(value)
        except ValueError:
            eq = ""
        if not eq or not name:
            raise MjcfError(f"--posture: expected JOINT=ANGLE, got {item!r}")
    return out


def _parse_object(text):
    if text is None:
        return None
    kind, colon, rest = str(text).partition(":")
    if kind == "geom" and rest:
        return rest
    if kind == "sphere" and rest:
        try:
            v = [float(x) for x in rest.split(",")]
        except ValueError:
            v = []
        if len(v) in (3, 4):
            return ("sphere", v[:3]) + ((v[3],) if len(v) == 4 else ())
    raise MjcfError(f"--object: expected sphere:X,Y,Z[,R] or geom:NAME, got {text!r}")


def write_hand(model, fingers, path, *, posture=None, hold_fixed: str = "upstream", obj=None,
               friction: float = 0.5, tendons=None):
    """What ``tgq import-mjcf`` does: import ``fingers`` (``FingerSpec`` or
    ``name=joint,...:site`` strings) at ``posture`` (a dict, or ``JOINT=ANGLE`` strings) and
    write them with one contact per fingertip as a tgq-grasp/1 file (.toml or .json). With
    ``tendons`` (a side-table path, see ``read_tendon_table``), ``model`` is a URDF and the
    fingers are the table's.

    The spec needs contacts, so each fingertip gets one, at the fingertip: on ``obj``
    (``"sphere:X,Y,Z[,R]"``, ``"geom:NAME"`` or what ``grasp`` accepts) when given; otherwise
    on a sphere centred at the fingertips' centroid, and a lone finger's contact normal is the
    z axis of its tip site (of its tip link for a URDF) with torques about the fingertip.
    Returns the written path.
    """
    from .grasp_io import write_grasp

    mujoco = _mujoco()
    post = posture if isinstance(posture, Mapping) else _parse_posture(posture)
    if tendons is not None:
        if fingers:
            raise MjcfError("--finger: expected no --finger with --tendons (the side table lists the fingers)")
        entries = read_tendon_table(tendons)
        m = _urdf_model(model, entries)
        made = [_urdf_finger_in(m, k, e, post, f"fingers[{k}]", hold_fixed) for k, e in enumerate(entries)]
        sites = [f"tgq_tip_{k}" for k in range(len(entries))]
    else:
        m = load_model(model)
        specs = [s if isinstance(s, tuple) else parse_finger_spec(s) for s in fingers or []]
        if not specs:
            raise MjcfError("--finger: expected at least one finger, got none")
        made = [finger(m, s.joints, s.site, post, s.name, hold_fixed=hold_fixed) for s in specs]
        sites = [s.site for s in specs]
    if isinstance(obj, str):
        obj = _parse_object(obj)
    if obj is None and len(made) == 1:
        sid = _id(m, mujoco.mjtObj.mjOBJ_SITE, sites[0], "tip_site", "site")
        d = _state(m, posture_qpos(m, post))
        normal = np.array(d.site_xmat[sid]).reshape(3, 3)[:, 2]
        tip = np.asarray(_core.finger_kinematics(made[0]).fingertip)
        reach = float(np.linalg.norm(tip - np.asarray(made[0].base)[:3, 3])) or 1.0
        g = _core.Grasp(made, [_core.Contact(made[0].name, normal, friction)], torque_scale=1.0 / reach,
                        torque_origin=tuple(tip))
    else:
        if obj is None:
            tips = np.array([_core.finger_kinematics(f).fingertip for f in made])
            obj = ("sphere", tips.mean(axis=0))
        g = grasp(made, obj, model=m, posture=post, friction=friction)
    return write_grasp(g, path)
