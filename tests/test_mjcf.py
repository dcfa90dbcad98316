"""tgq.mjcf: fingers imported from MuJoCo models, checked against MuJoCo itself and pycapacity.

Oracles:
- kinematics: MuJoCo's site_xpos and mj_jacSite at the imported posture and at other postures
  of the same chain (the DH table must be a faithful chain, not a snapshot);
- moment arms: minus gear times the central difference of MuJoCo's tendon lengths;
- tension limits: MuJoCo's actuator_force at zero and full activation (or control extremes);
- couplings: MuJoCo's constraint Jacobian (efc_J) of the joint equality;
- fingertip force sets: pycapacity's human.force_polytope on the same J, R and limits.
"""
import os
import pathlib
import subprocess
import sys
import warnings

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

import tgq  # noqa: E402
from tgq import mjcf  # noqa: E402

DATA = pathlib.Path(__file__).parent / "data" / "mjcf"
ROOT = pathlib.Path(__file__).resolve().parents[1]
TEST_XML = DATA / "finger.xml"
TEST_JOINTS = ["mcp_flex", "mcp_abd", "pip", "dip"]

# Central-difference step for tendon lengths: truncation ~h^2 L''' and rounding ~1e-16 L / h
# both stay near 1e-10 m, well inside the 1e-8 m the importer must meet.
H = 1e-6

MYO_FINGERS = {
    "thumb": (["cmc_flexion_r", "cmc_abduction_r", "mp_flexion_r", "ip_flexion_r"], "THtip_r"),
    **{name: ([f"mcp{k}_flexion_r", f"mcp{k}_abduction_r", f"pm{k}_flexion_r", f"md{k}_flexion_r"], f"{s}tip_r")
       for k, name, s in ((2, "index", "IF"), (3, "middle", "MF"), (4, "ring", "RF"), (5, "little", "LF"))},
}
# Three postures as fractions of each finger joint's range (proximal first), each with its own
# wrist posture (held fixed; 4 of the index finger's 7 muscles cross the wrist). Chosen so
# that every finger, the thumb included, has a 3-D force set at all three.
MYO_POSTURES = [
    ((0.2, 0.2, 0.8, 0.5), {"flexion_r": 0.0, "deviation_r": 0.0}),
    ((0.5, 0.4, 0.5, 0.6), {"flexion_r": 0.3, "deviation_r": 0.1}),
    ((0.7, 0.6, 0.6, 0.3), {"flexion_r": -0.2, "deviation_r": -0.05}),
]


@pytest.fixture(autouse=True)
def _in_tmp_path(tmp_path, monkeypatch):
    # MuJoCo appends its warnings (myo-sim's, bad models') to MUJOCO_LOG.TXT in the working
    # directory; keep that out of the checkout.
    monkeypatch.chdir(tmp_path)


@pytest.fixture(scope="module")
def myohand(tmp_path_factory):
    myo_sim = pytest.importorskip("myo_sim")
    here = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("myohand"))  # MuJoCo logs myo-sim's warning to the cwd
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # myo_sim warns about its own attach prefix
            return myo_sim.load_model("myohand_r")
    finally:
        os.chdir(here)


@pytest.fixture(scope="module")
def test_model():
    return mjcf.load_model(TEST_XML)


def _jid(m, name):
    return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)


def _myo_posture(m, joints, fractions, wrist):
    p = dict(wrist)
    for j, f in zip(joints, fractions):
        lo, hi = m.jnt_range[_jid(m, j)]
        p[j] = float(lo + f * (hi - lo))
    return p


def _mj_tip(m, qpos, site):
    """MuJoCo's own fingertip position and (dense, 3 x nv) translational Jacobian."""
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    jac = np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jac, None, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, site))
    return np.array(d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, site)]), jac


def _tendon_length_gradient(m, qpos, tendon, dofs):
    """d(tendon length)/dq at qpos by central differences, one hinge at a time."""
    d = mujoco.MjData(m)
    out = []
    for dof in dofs:
        adr = m.jnt_qposadr[m.dof_jntid[dof]]
        L = []
        for s in (1, -1):
            d.qpos[:] = qpos
            d.qpos[adr] += s * H
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_tendon(m, d)
            L.append(d.ten_length[tendon])
        out.append((L[0] - L[1]) / (2 * H))
    return np.array(out)


def _check_moment_arms(m, imp, dofs):
    """Every tendon column is sign x gear x dL/dq (sign -1 for a pulling actuator), the oracle
    being the central difference of MuJoCo's tendon (or joint) lengths."""
    R = np.asarray(imp.finger.moment_arms)
    worst = 0.0
    for col, (a, sign) in enumerate(zip(imp.actuators, imp.signs)):
        gear = m.actuator_gear[a, 0]
        if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_TENDON:
            grad = _tendon_length_gradient(m, imp.qpos, m.actuator_trnid[a, 0], dofs)
        else:  # joint transmission: the actuator length is gear x q
            grad = np.array([1.0 if m.dof_jntid[dof] == m.actuator_trnid[a, 0] else 0.0 for dof in dofs])
        expected = sign * gear * grad
        worst = max(worst, np.abs(R[:, col] - expected).max())
    assert worst <= 1e-8, worst
    return worst


def _mj_actuator_force(m, qpos, a, u):
    """MuJoCo's actuator force at qpos, zero velocity, with activation (muscles) or control u."""
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    if m.actuator_dyntype[a] == mujoco.mjtDyn.mjDYN_MUSCLE:
        d.act[m.actuator_actadr[a]] = u
    else:
        d.ctrl[a] = u
    mujoco.mj_fwdPosition(m, d)
    mujoco.mj_fwdVelocity(m, d)
    mujoco.mj_fwdActuation(m, d)
    return float(d.actuator_force[a])


def _check_limits(m, imp):
    """Tension limits are MuJoCo's actuator forces at the activation/control extremes."""
    f = imp.finger
    for col, (a, sign) in enumerate(zip(imp.actuators, imp.signs)):
        if m.actuator_dyntype[a] == mujoco.mjtDyn.mjDYN_MUSCLE:
            ends = [_mj_actuator_force(m, imp.qpos, a, u) for u in (0.0, 1.0)]
        else:
            ends = [_mj_actuator_force(m, imp.qpos, a, u) for u in m.actuator_ctrlrange[a]]
        # the part of the force interval on this column's side of zero, as a tension
        t = sorted(max(0.0, sign * e) for e in ends)
        np.testing.assert_allclose([f.min_tensions[col], f.max_tensions[col]], t, rtol=1e-12, atol=1e-12)


def _vertices_match(tgq_vertices, J, R, tmin, tmax):
    """Vertex sets of tgq's and pycapacity's fingertip force sets agree (relative 1e-9)."""
    from scipy.spatial import ConvexHull

    human = pytest.importorskip("pycapacity.human")
    poly = human.force_polytope(J, R, tmin, tmax, 1e-10)
    W = np.asarray(poly.vertices, dtype=float).T
    # pycapacity's vertices include points inside faces; the hull keeps the vertices.
    W = W[ConvexHull(W).vertices]
    V = np.asarray(tgq_vertices, dtype=float)
    scale = np.abs(V).max()
    gap = max(max(np.linalg.norm(W - v, axis=1).min() for v in V),
              max(np.linalg.norm(V - w, axis=1).min() for w in W)) / scale
    assert len(V) == len(W), (len(V), len(W))
    assert gap <= 1e-9, gap
    return gap


def _single(f):
    return tgq.Grasp([f], [tgq.Contact(f.name, [0.0, 0.0, 1.0])], torque_scale=1.0)


def _retarget(f, q):
    """The same imported finger at other joint angles (same DH, base, tendons)."""
    return tgq.Finger(f.name, f.dh, q, f.moment_arms, f.max_tensions, base=f.base,
                      min_tensions=f.min_tensions, coupling=f.coupling)


# --- MyoHand ------------------------------------------------------------------------------


@pytest.mark.parametrize("finger_name", list(MYO_FINGERS))
def test_myohand_finger_matches_mujoco_and_pycapacity(myohand, finger_name):
    m = myohand
    joints, site = MYO_FINGERS[finger_name]
    dofs = [m.jnt_dofadr[_jid(m, j)] for j in joints]
    postures = [_myo_posture(m, joints, fr, wrist) for fr, wrist in MYO_POSTURES]
    for k, p in enumerate(postures):
        imp = mjcf.import_finger(m, joints, site, p, finger_name)
        f = imp.finger
        assert len(imp.tendon_names) in (5, 6, 7) and all(s == -1 for s in imp.signs)  # muscles pull
        # kinematics at this posture and at the other two (same wrist): a faithful chain
        for p2 in postures:
            q2 = [p2[j] for j in joints]
            qpos = imp.qpos.copy()
            for j, v in zip(joints, q2):
                qpos[m.jnt_qposadr[_jid(m, j)]] = v
            pos, jac = _mj_tip(m, qpos, site)
            kin = tgq.finger_kinematics(_retarget(f, q2))
            assert np.abs(kin.fingertip - pos).max() <= 1e-12
            assert np.abs(kin.jacobian - jac[:, dofs]).max() <= 1e-12
        _check_moment_arms(m, imp, dofs)
        _check_limits(m, imp)
        P = tgq.fingertip_force_set(_single(f), 0)
        assert P.dimension == 3
        _vertices_match(P.vertices, tgq.finger_kinematics(f).jacobian, np.asarray(f.moment_arms),
                        np.asarray(f.min_tensions), np.asarray(f.max_tensions))


def test_cli_imports_myohand_by_name(tmp_path, myohand):
    out = tmp_path / "pinch.toml"
    thumb, index = MYO_FINGERS["thumb"], MYO_FINGERS["index"]
    r = _tgq("import-mjcf", "myo_sim:myohand_r", "--finger", f"thumb={','.join(thumb[0])}:{thumb[1]}",
             "--finger", f"index={','.join(index[0])}:{index[1]}", "--posture", "mcp2_flexion_r=0.6", "-o", out, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    g = tgq.read_grasp(out)
    assert [f.name for f in g.fingers] == ["thumb", "index"] and [f.tendons for f in g.fingers] == [5, 7]
    np.testing.assert_array_equal(g.fingers[1].moment_arms,
                                  mjcf.finger(myohand, *index, {"mcp2_flexion_r": 0.6}).moment_arms)
    r = _tgq("import-mjcf", "myo_sim:nosuch", "--finger", "x=a:b", "-o", out, cwd=tmp_path)
    assert r.returncode == 2 and "myo-sim has no model 'nosuch'" in r.stderr


def test_myohand_index_wrist_muscles_count(myohand):
    """Holding the wrist fixed keeps the 4 wrist-crossing index muscles, and their limits
    follow the wrist posture (force-length factor), while the finger's own chain is the same."""
    joints, site = MYO_FINGERS["index"]
    p = {"mcp2_flexion_r": 0.6, "mcp2_abduction_r": 0.05, "pm2_flexion_r": 0.7, "md2_flexion_r": 0.4}
    a = mjcf.import_finger(myohand, joints, site, {**p, "flexion_r": -0.5})
    b = mjcf.import_finger(myohand, joints, site, {**p, "flexion_r": 0.5})
    assert a.tendon_names == b.tendon_names
    assert sorted(n[:-2] for n in a.tendon_names) == sorted(
        ["FDS2", "FDP2", "EDC2", "EIP", "RI2", "LU_RB2", "UI_UB2"])
    assert np.abs(a.finger.max_tensions - b.finger.max_tensions).max() > 1.0
    np.testing.assert_allclose(a.finger.dh, b.finger.dh, atol=1e-12)
    with pytest.raises(mjcf.MjcfError, match="upstream"):
        mjcf.finger(myohand, joints, site, p, hold_fixed="none")


# --- the test model: coupling, geared tendon, bidirectional actuator ------------------------

POSTURES = [{"wrist": 0.3, "mcp_flex": 0.4, "mcp_abd": 0.1, "pip": 0.5},
            {"wrist": -0.4, "mcp_flex": 1.1, "mcp_abd": -0.3, "pip": 1.2},
            {"wrist": 0.0, "mcp_flex": 0.0, "mcp_abd": 0.25, "pip": 0.1}]


def _dofs(m, joints=TEST_JOINTS):
    return [m.jnt_dofadr[_jid(m, j)] for j in joints]


@pytest.mark.parametrize("k", range(3))
def test_test_model_against_mujoco(test_model, k):
    m = test_model
    imp = mjcf.import_finger(m, TEST_JOINTS, "tip", POSTURES[k], "f")
    f = imp.finger
    # the wrist-only muscle crosses no finger joint; the bidirectional motor is a pair
    assert imp.tendon_names == ["FLX", "EXT", "GEARED", "ABD+", "ABD-"]
    assert imp.signs == [-1, -1, -1, 1, -1]
    dofs = _dofs(m)
    _check_moment_arms(m, imp, dofs)
    _check_limits(m, imp)
    R = np.asarray(f.moment_arms)
    # geared fixed tendon: gear 3 times the coefficients, pull-only motor up to 10 N
    np.testing.assert_allclose(R[:, 2], [0.03, 0, 0.018, 0], atol=1e-15)
    assert (f.min_tensions[2], f.max_tensions[2]) == (0.0, 10.0)
    # bidirectional motor on mcp_abd, gear 0.5, control -2..2
    np.testing.assert_allclose(R[:, 3], [0, 0.5, 0, 0], atol=0)
    np.testing.assert_allclose(R[:, 4], [0, -0.5, 0, 0], atol=0)
    assert list(f.max_tensions[3:]) == [2.0, 2.0] and list(f.min_tensions[3:]) == [0.0, 0.0]

    # coupling dip = 0.8 pip: C spans the null space of MuJoCo's equality constraint rows
    C = np.asarray(f.coupling)
    np.testing.assert_allclose(C, [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0.8]], atol=0)
    d = mujoco.MjData(m)
    d.qpos[:] = imp.qpos
    mujoco.mj_fwdPosition(m, d)
    rows = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    efc_J = np.asarray(d.efc_J).reshape(d.nefc, m.nv)[rows]
    assert efc_J.shape[0] == 1 and abs(d.efc_pos[rows]).max() <= 1e-15  # posture satisfies it
    assert np.abs(efc_J[:, dofs] @ C).max() <= 1e-15
    assert np.linalg.matrix_rank(C) == 3

    # kinematics (intersecting, skew and parallel axes) at every posture of the chain
    for p in POSTURES:
        qpos = mjcf.posture_qpos(m, {**p, "wrist": POSTURES[k]["wrist"]})
        q = [qpos[m.jnt_qposadr[_jid(m, j)]] for j in TEST_JOINTS]
        kin = tgq.finger_kinematics(_retarget(f, q))
        pos, jac = _mj_tip(m, qpos, "tip")
        assert np.abs(kin.fingertip - pos).max() <= 1e-12
        assert np.abs(kin.joint_jacobian - jac[:, dofs]).max() <= 1e-12
        assert np.abs(kin.jacobian - jac[:, dofs] @ C).max() <= 1e-12

    # fingertip force set of the coupled finger: pycapacity on J C and C^T R
    P = tgq.fingertip_force_set(_single(f), 0)
    kin = tgq.finger_kinematics(f)
    _vertices_match(P.vertices, kin.jacobian, C.T @ R, np.asarray(f.min_tensions), np.asarray(f.max_tensions))


def test_negative_muscle_force_is_scale_over_acc0(test_model):
    """FLX has force="-1": its active maximum is scale / acc0 times the force-length factor
    (MuJoCo's rule), the factor taken from MuJoCo's gain curve with unit force."""
    m = test_model
    a = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "FLX")
    imp = mjcf.import_finger(m, TEST_JOINTS, "tip", POSTURES[0])
    col = imp.tendon_names.index("FLX")
    d = mujoco.MjData(m)
    d.qpos[:] = imp.qpos
    mujoco.mj_fwdPosition(m, d)
    prm = np.array(m.actuator_gainprm[a, :9])
    prm[2] = 1.0
    factor = -mujoco.mju_muscleGain(d.actuator_length[a], 0.0, m.actuator_lengthrange[a], m.actuator_acc0[a], prm)
    assert 0.1 < factor <= 1.0
    active = imp.finger.max_tensions[col] - imp.finger.min_tensions[col]
    np.testing.assert_allclose(active, 200000 / m.actuator_acc0[a] * factor, rtol=1e-12)


def test_passive_force_is_min_tension(test_model):
    imp = mjcf.import_finger(test_model, TEST_JOINTS, "tip", POSTURES[0])
    col = imp.tendon_names.index("EXT")  # EXT's length range is set so it is stretched here
    assert imp.finger.min_tensions[col] > 1.0


def test_grasp_on_sphere_and_geom(test_model):
    m = test_model
    f = mjcf.finger(m, TEST_JOINTS, "tip", POSTURES[0], "f")
    tip = tgq.finger_kinematics(f).fingertip
    ball = np.array([0.0, 0.09, 0.06])
    for g in (mjcf.grasp([f], ("sphere", ball, 0.02)), mjcf.grasp([f], "ball", model=m)):
        n = np.asarray(g.contacts[0].normal)
        np.testing.assert_allclose(n / np.linalg.norm(n), (ball - tip) / np.linalg.norm(ball - tip), atol=1e-15)
        np.testing.assert_allclose(g.torque_origin, ball, atol=0)
        assert g.torque_scale == pytest.approx(50.0)


def _random_chain(seed):
    """MJCF of a random 5-hinge chain whose consecutive axes are skew, parallel, anti-parallel,
    coincident or intersecting, with a tip site that may lie on the last axis."""
    rng = np.random.default_rng(seed)
    axes, pos = [rng.normal(size=3)], [np.zeros(3)]
    for _ in range(4):
        kind = rng.integers(5)
        a = rng.normal(size=3)
        p = rng.normal(size=3) * 0.03
        if kind == 1:
            a = axes[-1] * rng.uniform(0.5, 2)  # parallel
        elif kind == 2:
            a = -axes[-1]  # anti-parallel
        elif kind == 3:
            a, p = axes[-1], axes[-1] * rng.uniform(-0.02, 0.02)  # coincident
        elif kind == 4:
            p = np.zeros(3)  # intersecting (same anchor)
        axes.append(a), pos.append(p)
    tip = axes[-1] * 0.02 if seed % 3 == 0 else rng.normal(size=3) * 0.02
    fmt = lambda v: " ".join(repr(float(x)) for x in v)  # noqa: E731
    body = f'<site name="tip" pos="{fmt(tip)}"/>'
    for k in reversed(range(5)):
        body = (f'<body name="b{k}" pos="{fmt(pos[k])}"><joint name="j{k}" axis="{fmt(axes[k])}"/>'
                f'<geom size=".005" mass=".01"/>{body}</body>')
    return f"""<mujoco><worldbody><body name="base" pos="0.1 -0.2 0.3" euler="0.3 -0.5 1.1">
      <geom size=".01" mass=".1"/>{body}</body></worldbody>
      <actuator><motor name="m" joint="j2" ctrlrange="-1 1"/></actuator></mujoco>"""


@pytest.mark.parametrize("seed", range(12))
def test_dh_of_random_chains(seed):
    """DH from joint axes in every geometric case: MuJoCo's forward kinematics is the oracle."""
    m = mujoco.MjModel.from_xml_string(_random_chain(seed))
    joints = [f"j{k}" for k in range(5)]
    rng = np.random.default_rng(100 + seed)
    q0 = rng.uniform(-1, 1, 5)
    f = mjcf.finger(m, joints, "tip", dict(zip(joints, q0)))
    for _ in range(6):
        q = rng.uniform(-3, 3, 5)
        pos, jac = _mj_tip(m, q, "tip")
        # the spec's DH formula, evaluated here, holds at every posture (singular ones too)
        assert np.abs(_dh_tip(f, q) - pos).max() <= 1e-12
        if np.linalg.matrix_rank(jac, tol=1e-9) == 3:  # tgq's kinematics refuses singular postures
            kin = tgq.finger_kinematics(_retarget(f, q))
            assert np.abs(kin.fingertip - pos).max() <= 1e-12
            assert np.abs(kin.jacobian - jac).max() <= 1e-12


@pytest.mark.parametrize("eps", [0.0, 1e-14, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-2])
def test_dh_of_nearly_parallel_axes(eps):
    """Standard DH is ill-conditioned for nearly parallel consecutive axes: the importer's
    documented bound is 1e-9 m there (angles 1e-11..1e-5 rad) and 1e-12 m elsewhere."""
    xml = f"""<mujoco><worldbody><body><joint name="j0" axis="0 0 1"/><geom size=".005" mass=".01"/>
      <body pos="0.03 0.01 0.004"><joint name="j1" axis="1 0 0"/><geom size=".005" mass=".01"/>
      <body pos="0 0.04 0.01"><joint name="j2" axis="1 {eps!r} 0"/><geom size=".005" mass=".01"/>
      <site name="tip" pos="0.002 0.03 -0.004"/></body></body></body></worldbody>
      <actuator><motor joint="j1" ctrlrange="-1 1"/></actuator></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    f = mjcf.finger(m, ["j0", "j1", "j2"], "tip", {"j0": 0.2, "j1": 0.3, "j2": 0.1})
    rng = np.random.default_rng(0)
    bound = 1e-9 if 1e-11 < eps < 1e-5 else 1e-12
    for _ in range(5):
        q = rng.uniform(-2, 2, 3)
        pos, _ = _mj_tip(m, q, "tip")
        assert np.abs(_dh_tip(f, q) - pos).max() <= bound


def _dh_tip(f, q):
    """Fingertip by the spec: base . prod Rz(q_i + theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)."""
    T = np.asarray(f.base, dtype=float)
    for (a, alpha, d, theta), qi in zip(np.asarray(f.dh), q):
        ct, st, ca, sa = np.cos(qi + theta), np.sin(qi + theta), np.cos(alpha), np.sin(alpha)
        T = T @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                          [0, sa, ca, d], [0, 0, 0, 1]])
    return T[:3, 3]


def test_tendon_jacobian_times_gear_is_actuator_moment(test_model):
    m = test_model
    d = mjcf._state(m, mjcf.posture_qpos(m, POSTURES[1]))
    T, M = mjcf.tendon_jacobian(m, d), mjcf.actuator_moment(m, d)
    for a in range(m.nu):
        if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_TENDON:
            np.testing.assert_allclose(M[a], m.actuator_gear[a, 0] * T[m.actuator_trnid[a, 0]], rtol=0, atol=1e-15)


# --- URDF with a side table of tendons ------------------------------------------------------

URDF = DATA / "finger.urdf"
TABLE = DATA / "finger_tendons.toml"


def _urdf_tip(path, joints, tip_link, offset, q):
    """Fingertip and Jacobian by URDF's own rules, read straight from the XML (independent of
    MuJoCo): each joint is origin(xyz, rpy = Rz Ry Rx) then a turn about its axis."""
    import xml.etree.ElementTree as ET

    def rot(axis, angle):
        k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K

    rows = {j.get("name"): j for j in ET.parse(path).getroot().iter("joint")}
    child = {j.find("child").get("link"): j for j in rows.values()}
    chain, link = [], tip_link
    while link in child:
        chain.append(child[link])
        link = child[link].find("parent").get("link")
    R, p, axes, origins = np.eye(3), np.zeros(3), [], []
    for j in reversed(chain):
        o = j.find("origin")
        xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        r, pi, y = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
        p = p + R @ xyz
        R = R @ rot([0, 0, 1], y) @ rot([0, 1, 0], pi) @ rot([1, 0, 0], r)
        if j.get("type") == "revolute":
            axis = [float(v) for v in j.find("axis").get("xyz").split()]
            axes.append(R @ (np.asarray(axis) / np.linalg.norm(axis)))
            origins.append(p.copy())
            R = R @ rot(axis, q[joints.index(j.get("name"))])
    tip = p + R @ np.asarray(offset)
    return tip, np.array([np.cross(a, tip - o) for a, o in zip(axes, origins)]).T


def test_urdf_finger_against_urdf_kinematics():
    entry = mjcf.read_tendon_table(TABLE)[0]
    post = {"abduct": 0.1, "flex1": 0.4, "flex2": 0.5, "flex3": 0.3}
    (f,) = mjcf.urdf_fingers(URDF, TABLE, post)
    joints = entry["joints"]
    np.testing.assert_array_equal(f.moment_arms, entry["moment_arms"])
    np.testing.assert_array_equal(f.max_tensions, entry["max_tensions"])
    np.testing.assert_array_equal(f.min_tensions, entry["min_tensions"])
    rng = np.random.default_rng(3)
    for q in [np.array([post[j] for j in joints])] + [rng.uniform(-1, 1.5, 4) for _ in range(3)]:
        tip, jac = _urdf_tip(URDF, joints, entry["tip"], entry["tip_offset"], q)
        kin = tgq.finger_kinematics(_retarget(f, q))
        assert np.abs(kin.fingertip - tip).max() <= 1e-12
        assert np.abs(kin.jacobian - jac).max() <= 1e-12


def test_urdf_cli_and_table_errors(tmp_path):
    out = tmp_path / "robot.json"
    r = _tgq("import-mjcf", URDF, "--tendons", TABLE, "--posture", "flex1=0.4", "-o", out, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert tgq.read_grasp(out).fingers[0].tendons == 5
    bad = tmp_path / "bad.toml"
    head = '[[fingers]]\nname="x"\ntip="fingertip"\n'
    three = 'joints=["flex1","flex2","flex3"]\n'
    for text, message in [
        ('[[fingers]]\nname="x"\njoints=["flex1"]\ntip="nolink"\nmoment_arms=[[0.01]]\nmax_tensions=[1.0]',
         r"^fingers\[0\]\.tip: no link named 'nolink' in finger\.urdf$"),
        (head + three + 'moment_arms=[[0.01]]\nmax_tensions=[1.0]',
         r"^fingers\[0\]\.moment_arms: expected 3 rows"),
        (head + 'joints=["flex1"]\nmoment_arms=[[0.01]]',
         r"^fingers\[0\]\.max_tensions: missing$"),
        (head + three + 'moment_arms=[[0.01],[0.01],[0.01]]\nmax_tensions=[1.0, 2.0]',
         r"^fingers\[0\]\.max_tensions: expected 1 numbers, got 2$"),
    ]:
        bad.write_text(text)
        with pytest.raises(mjcf.MjcfError, match=message):
            mjcf.urdf_fingers(URDF, bad)


GEOMS = """<mujoco><worldbody>
  <geom name="sphere" type="sphere" size="0.02" pos="0.1 0 0"/>
  <geom name="capsule" type="capsule" size="0.01 0.03" pos="0 0.1 0" euler="0.3 0.2 0.1"/>
  <geom name="cylinder" type="cylinder" size="0.015 0.02" pos="0 0 0.1" euler="-0.4 0.1 0.7"/>
  <geom name="box" type="box" size="0.02 0.01 0.03" pos="0.1 0.1 0" euler="0.5 -0.2 0.3"/>
  <body name="probe" mocap="true"><geom name="probe" type="sphere" size="1e-4" contype="0" conaffinity="0"/></body>
</worldbody></mujoco>"""


@pytest.mark.parametrize("geom", ["sphere", "capsule", "cylinder", "box"])
def test_geom_normals_against_mujoco_distance(geom):
    """Outside a geom, the contact normal is MuJoCo's nearest-point direction (mj_geomDistance
    from the geom to a tiny probe sphere at the fingertip), in face, edge and corner regions."""
    m = mujoco.MjModel.from_xml_string(GEOMS)
    d = mujoco.MjData(m)
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, geom)
    probe = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "probe")
    rng = np.random.default_rng(7)
    mujoco.mj_forward(m, d)
    for _ in range(20):
        d.mocap_pos[0] = d.geom_xpos[g] + rng.normal(size=3) * 0.04
        mujoco.mj_forward(m, d)
        fromto = np.zeros(6)
        if mujoco.mj_geomDistance(m, d, g, probe, 1.0, fromto) <= 1e-3:
            continue  # inside or touching: no direction to compare
        expected = fromto[3:] - fromto[:3]
        got = mjcf._geom_normal(m, d, g, d.mocap_pos[0])
        np.testing.assert_allclose(got, expected / np.linalg.norm(expected), atol=1e-12)


# --- command line -------------------------------------------------------------------------


def _env():
    # Subprocesses must import the tgq under test: the installed package in CI, a source tree
    # with a built core during development. Its parent directory is whichever that is.
    return {**os.environ, "PYTHONPATH": str(pathlib.Path(tgq.__file__).resolve().parents[1])}


def _tgq(*args, cwd):
    return subprocess.run([sys.executable, "-P", "-m", "tgq.cli", *map(str, args)], capture_output=True, text=True,
                          env=_env(), cwd=cwd)


def test_cli_import_then_quality_and_plot(tmp_path, test_model):
    out = tmp_path / "hand.toml"
    r = _tgq("import-mjcf", TEST_XML, "--finger", "f=mcp_flex,mcp_abd,pip,dip:tip", "--posture",
             *(f"{k}={v}" for k, v in POSTURES[0].items()), "--object", "geom:ball", "-o", out, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    g = tgq.read_grasp(out)
    f = mjcf.finger(test_model, TEST_JOINTS, "tip", POSTURES[0], "f")
    for field in ("dh", "base", "posture", "moment_arms", "max_tensions", "min_tensions", "coupling"):
        np.testing.assert_array_equal(getattr(g.fingers[0], field), getattr(f, field))
    png = tmp_path / "c0.png"
    r = _tgq("plot", out, "--contact", "0", "-o", png, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_marks_binding_wrenches(tmp_path):
    import tgq.paper
    from tgq.plot import plot_contact

    g = tgq.paper.baseline("N+1", 2)
    r = tgq.quality(g)
    path = plot_contact(g, 1, tmp_path / "b.png", quality=r)
    assert pathlib.Path(path).stat().st_size > 10000
    with pytest.raises(tgq.InvalidInputError, match="contact"):
        plot_contact(g, 2, tmp_path / "x.png")


# --- bad models ---------------------------------------------------------------------------

BODY = """<mujoco><compiler autolimits="true"/><worldbody>
  {free}<body name="a" pos="0 0 0"><joint name="j1" axis="1 0 0"/><geom size=".01" mass=".1"/>
    <site name="s1" pos="0 0 -0.01"/>
    <body name="b" pos="0 0.05 0"><joint name="j2" axis="1 0 0"/>
      <geom size=".01" mass=".1"/><site name="s2" pos="{s2}"/><site name="tip" pos="0 0.03 0"/>
      <body name="c" pos="0 0.03 0"><joint name="sl" type="slide" axis="0 1 0"/><geom size=".01" mass=".1"/>
        <site name="tipc" pos="0 0.02 0"/></body></body></body>{free_end}
  <body name="other"><joint name="j3" axis="0 1 0"/><geom size=".01" mass=".1"/></body>
  </worldbody>
  <tendon><spatial name="t"><site site="s1"/><site site="s2"/></spatial></tendon>
  <actuator>{act}</actuator></mujoco>"""


def _bad(tmp_path, free="", s2="0 -0.02 -0.01", act='<motor name="m" tendon="t" ctrlrange="-1 0"/>'):
    p = tmp_path / "bad.xml"
    # a free joint must be alone in its body: it gets a root body around the finger
    p.write_text(BODY.format(free=f'<body name="root">{free}<geom size=".01" mass=".1"/>' if free else "",
                             free_end="</body>" if free else "", s2=s2, act=act))
    return p


@pytest.mark.parametrize("joints,site,kw,message", [
    (["j1", "j2"], "nosuch", {}, r"^tip_site: no site named 'nosuch' in the model$"),
    (["j1", "nosuch"], "tip", {}, r"^joints\[1\]: no joint named 'nosuch'"),
    (["j1", "j3"], "tip", {}, r"^joints\[1\]: joint 'j3' is not in the chain from the world to site 'tip'$"),
    (["j2", "j1"], "tip", {}, r"^joints\[1\]: joint 'j1' must come after 'j2'"),
    (["j1"], "tip", {}, r"^joint 'j2': moves site 'tip' between the finger's joints but is not listed"),
    (["j1", "j2", "sl"], "tipc", {}, r"^joints\[2\]: joint 'sl' is a slide joint"),
    (["j1", "j2"], "tip", {"posture": {"j9": 0.1}}, r"^posture\['j9'\]: no joint named 'j9'"),
    (["j1", "j2"], "tip", {"hold_fixed": "all"}, r"^hold_fixed: expected 'upstream' or 'none'"),
])
def test_bad_finger_arguments(tmp_path, joints, site, kw, message):
    with pytest.raises(mjcf.MjcfError, match=message):
        mjcf.finger(_bad(tmp_path), joints, site, **kw)


def test_free_joint_refused(tmp_path):
    with pytest.raises(mjcf.MjcfError, match=r"^joint 'fj': a free joint moves site 'tip'; tgq fingers have a fixed base"):
        mjcf.finger(_bad(tmp_path, free='<freejoint name="fj"/>'), ["j1", "j2"], "tip")


def test_zero_length_tendon(tmp_path):
    # s2 sits exactly on s1 (b is 0.05 along y from a): the spatial tendon has zero length
    m = _bad(tmp_path, s2="0 -0.05 -0.01")
    with pytest.raises(mjcf.MjcfError, match=r"^tendon 't' \(actuator 'm'\): zero length"):
        mjcf.finger(m, ["j1", "j2"], "tip")


def test_no_force_limit(tmp_path):
    with pytest.raises(mjcf.MjcfError, match=r"^actuator 'm': no force limit"):
        mjcf.finger(_bad(tmp_path, act='<motor name="m" tendon="t"/>'), ["j1", "j2"], "tip")


def test_bad_files_and_cli_errors(tmp_path):
    with pytest.raises(mjcf.MjcfError, match="^model: expected an MJCF file"):
        mjcf.finger(tmp_path / "missing.xml", ["j1"], "tip")
    (tmp_path / "broken.xml").write_text("<mujoco><worldbody><body></mujoco>")
    with pytest.raises(mjcf.MjcfError, match="^model: MuJoCo cannot load"):
        mjcf.finger(tmp_path / "broken.xml", ["j1"], "tip")
    with pytest.raises(mjcf.MjcfError, match="^--finger: expected name=joint"):
        mjcf.parse_finger_spec("index:tip")
    assert issubclass(mjcf.MjcfError, tgq.InvalidInputError)
    r = _tgq("import-mjcf", _bad(tmp_path), "--finger", "x=j1,j3:tip", "-o", tmp_path / "h.toml", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "joint 'j3' is not in the chain" in r.stderr


def test_myohand_example_prints_its_table(myohand, tmp_path):
    """examples/myohand runs in one command; a small search keeps it to seconds here."""
    r = subprocess.run([sys.executable, "-P", str(ROOT / "examples" / "myohand" / "myohand.py"), "--samples", "12",
                        "--seeds", "2"], capture_output=True, text=True, cwd=tmp_path, env=_env())
    assert r.returncode in (0, 1), r.stderr  # 1: no force closure found with so few samples
    rows = [line.split() for line in r.stdout.splitlines()]
    table = {row[0]: row[1:] for row in rows if row and row[0] in MYO_FINGERS}
    assert sorted(table) == sorted(MYO_FINGERS)
    assert [table[n][1] for n in MYO_FINGERS] == ["5", "7", "6", "6", "7"]  # muscles per finger
    assert "pinch (thumb, index; soft)" in r.stdout and "tripod (thumb, index, middle; hard)" in r.stdout
