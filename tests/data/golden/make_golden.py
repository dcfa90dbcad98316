"""Build the golden corpus: grasp files with their exact answers, stored as rationals.

Run from anywhere (it writes next to itself)::

    PYTHONPATH=<dir holding the tgq package> python3 tests/data/golden/make_golden.py [--jobs 2]

It writes ``grasps/<name>.json`` (tgq-grasp/1, compact JSON) and ``index.json``: per grasp the
exact q^2 as "p/q" (``tgq.quality(exact=True)``), force closure, the per-contact fingertip and
object vertex counts of both the exact and the float path, the float quality, a wrench scale
(for absolute tolerances at zero quality) and how long the exact run took here.

Deterministic: every random draw comes from ``numpy.random.default_rng`` seeded by the case
name's index, and every rotation from scipy's ``Rotation.random`` seeded the same way, so the
same tgq and numpy/scipy give byte-identical files. (Hypothesis is not used for the corpus: its
examples are not reproducible across versions.)

Families:

- ``paper``: the four baselines of ``tests/data/grasps/paper``;
- ``montecarlo``: the paper's grasps with designs from ``tgq.paper.montecarlo.sample_design``
  (+-20 % on every parameter);
- ``random``: 2-4 finger grasps built like ``tests/strategies.grasp_dicts`` from a seeded
  generator, kept small (3-4 joints, few tendons and cone edges) so their exact answers are fast;
- ``degenerate``: the ladder of hard cases: coplanar and collinear contacts, antipodal hard
  contacts (exactly zero quality), the origin exactly on the boundary, tendons with zero moment
  arms, near-singular postures, tiny (1e-6) and huge (1e6) lengths and forces, mu = 1e-3 and
  32 cone edges.

Timings on the 2-core development machine, two cases at a time (a single run takes about
half as long): paper baselines 1.7-6.2 s each in exact arithmetic, Monte Carlo designs 2-14 s,
random grasps 2-13 s, the ladder 0.7-21 s (coplanar_1 is the slowest); 103 cases, 602 s of
exact time, about 5 minutes of wall time. ``exact_seconds`` in the index holds each case's.
One rung, ``singular_near_straight_1e-6``, is rejected by tgq (DegenerateInputError: singular
Jacobian); the index keeps its error message instead of answers.

Provenance. tgq produces every stored value; each case's ``confirmed_by`` then names, per value,
the independent tools that confirmed it, and ``tgq_only`` lists the values no tool confirmed:

- ``cdd-exact``: cddlib's exact arithmetic (tests/cdd_exact.py, through tests/data/cdd/derive.py):
  q^2 equal as rationals, and the exact vertex sets of every fingertip and object force set
  equal (their digests), which confirms the exact vertex counts ``contacts``;
- ``oracle-qhull``: the numpy/scipy oracle (tests/oracle.py, Qhull over the explicit sum): the
  float and the exact quality within 1e-9 relative (1e-9 of the wrench scale at zero), force
  closure, and the float vertex counts ``contacts_float``.

Both confirmers run after the tgq answers, one case at a time, each under a time cap (``--cdd-cap``,
``--oracle-cap``; a case over it stays unconfirmed by that tool). ``--cdd-from-index`` takes cdd's
answers from tests/data/cdd/index.json (the same derivation, already run) instead of re-running it;
``--provenance-only`` keeps the stored tgq answers and recomputes only the confirmations (of the
cases named by ``--only``, if given). The index was confirmed with ``--provenance-only
--cdd-from-index --oracle-cap 30`` (10 minutes here, one at a time), then ``--only`` with
``--oracle-cap 120`` for the four cases whose explicit sums took the oracle longer (paper_2N_3finger
90 s, edges_32_paper 34 s; mc_2N_3f_0 and random_14 still did not finish, so their float values are
``tgq_only``). singular_near_straight_1e-3's float vertex counts differ from the oracle's, so they
are ``tgq_only`` too; cdd confirms every exact q^2 and exact vertex set.
"""
from __future__ import annotations

import argparse
import copy
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from fractions import Fraction
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

HERE = Path(__file__).resolve().parent
TESTS = HERE.parents[1]
sys.path.insert(0, str(TESTS))

import strategies  # noqa: E402  (tests/strategies.py: kinematics, placement, routing helpers)

import tgq  # noqa: E402
import tgq.paper as paper  # noqa: E402
from tgq.paper import montecarlo  # noqa: E402

PAPER_DIR = TESTS / "data" / "grasps" / "paper"
GRASP_DIR = HERE / "grasps"
INDEX = HERE / "index.json"


# ----------------------------------------------------------------------------- random grasps


def _rng(tag: str, i: int):
    # Seed from a stable hash of the family tag (Python's hash() is salted per process).
    return np.random.default_rng([sum(ord(c) * 31**k for k, c in enumerate(tag)) % 2**32, i])


def _rotation(rng):
    return Rotation.random(random_state=int(rng.integers(2**32))).as_matrix()


def _kinematics(rng, joints):
    """A random revolute finger (dh, posture, tip in {0}) away from singularity."""
    while True:
        dh = []
        for _ in range(joints):
            a = float(rng.uniform(0.01, 0.05))
            alpha = float(rng.choice([0.0, math.pi / 2, -math.pi / 2])) if rng.random() < 0.7 else float(rng.uniform(-math.pi, math.pi))
            d = 0.0 if rng.random() < 0.5 else float(rng.uniform(-0.02, 0.02))
            dh.append([a, alpha, d, 0.0])
        posture = [float(x) for x in rng.uniform(-math.pi / 2, math.pi / 2, joints)]
        tip, J = strategies._local_kinematics(dh, posture)
        s = np.linalg.svd(J, compute_uv=False)
        if s[-1] >= 1e-2 * s[0]:
            return dh, posture, tip


def _routing(rng, joints, max_tendons, zero_fraction=0.0):
    """An n x l moment-arm matrix whose tendons can produce torque in every direction."""
    while True:
        ell = int(rng.integers(joints + 1, max(joints + 1, min(2 * joints, max_tendons)) + 1))
        R = rng.choice([-1.0, 1.0], size=(joints, ell)) * rng.uniform(0.002, 0.01, (joints, ell))
        R[rng.random((joints, ell)) < zero_fraction] = 0.0
        if strategies.positively_spanning(R):
            return R


def random_grasp(rng, fingers, *, joints=(3, 4), max_tendons=5, max_edges=6, soft=None,
                 zero_fraction=0.0, directions=None, mu=None, edges=None):
    """A random grasp dict: fingertips on a sphere near a spread arrangement (or exactly on
    ``directions``), inward normals, random pyramid and tensions."""
    radius = float(rng.uniform(0.02, 0.1))
    centre = rng.uniform(-0.1, 0.1, 3)
    if directions is None:
        arrangement = strategies._spread_directions(fingers) @ _rotation(rng).T
        out = []
        for a in arrangement:
            v = a + 0.6 * rng.uniform(0, 1) * _unit(rng.normal(size=3))
            out.append(v / np.linalg.norm(v))
        directions = np.array(out)
    soft = (fingers == 2 and rng.random() < 0.5) if soft is None else soft
    finger_list, contacts = [], []
    for i in range(fingers):
        n_joints = int(rng.integers(joints[0], joints[1] + 1))
        dh, posture, tip = _kinematics(rng, n_joints)
        R = _routing(rng, n_joints, max_tendons, zero_fraction)
        contact = centre + radius * directions[i]
        name = f"f{i}"
        finger_list.append({
            "name": name,
            "base": strategies.place_base(_rotation(rng), tip, contact).tolist(),
            "dh": dh,
            "posture": posture,
            "moment_arms": R.tolist(),
            "max_tensions": [float(x) for x in rng.uniform(10.0, 200.0, R.shape[1])],
        })
        c = {
            "finger": name,
            "normal": (-directions[i]).tolist(),
            "friction": float(rng.uniform(0.2, 1.0)) if mu is None else mu,
            "cone_edges": int(rng.integers(3, max_edges + 1)) if edges is None else edges,
        }
        if soft:
            c["torsional_friction"] = float(rng.uniform(0.0005, 0.005))
        contacts.append(c)
    return {
        "format": "tgq-grasp/1",
        "grasp": {"torque_origin": centre.tolist(), "torque_scale": 1.0 / radius},
        "fingers": finger_list,
        "contacts": contacts,
    }


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


# ----------------------------------------------------------------------------- transforms


def scaled_lengths(d, s):
    """Every length times s (DH a and d, base translations, moment arms, torque origin and
    1/torque_scale). Forces J^-T R T and wrenches [f; lambda d x f] are unchanged in exact
    real arithmetic, so only rounding separates the answer from the unscaled one."""
    d = copy.deepcopy(d)
    for f in d["fingers"]:
        f["dh"] = [[a * s, al, dd * s, off] for a, al, dd, off in f["dh"]]
        f["base"] = [row[:3] + [row[3] * s] for row in f["base"][:3]] + [f["base"][3]]
        f["moment_arms"] = [[x * s for x in row] for row in f["moment_arms"]]
    g = d["grasp"]
    g["torque_origin"] = [x * s for x in g.get("torque_origin", [0.0, 0.0, 0.0])]
    g["torque_scale"] = g["torque_scale"] / s
    for c in d["contacts"]:
        if "torsional_friction" in c:
            c["torsional_friction"] *= s
    return d


def scaled_forces(d, s):
    """Every tension limit times s: the quality scales by exactly s in exact real arithmetic."""
    d = copy.deepcopy(d)
    for f in d["fingers"]:
        f["max_tensions"] = [t * s for t in f["max_tensions"]]
        if "min_tensions" in f:
            f["min_tensions"] = [t * s for t in f["min_tensions"]]
    return d


def hard(d):
    d = copy.deepcopy(d)
    for c in d["contacts"]:
        c.pop("torsional_friction", None)
    return d


def with_contacts(d, **fields):
    d = copy.deepcopy(d)
    for c in d["contacts"]:
        c.update(fields)
    return d


def _move_tip(finger, contact_point):
    tip, _ = strategies._local_kinematics(finger["dh"], finger["posture"])
    rot = np.asarray(finger["base"])[:3, :3]
    finger["base"] = strategies.place_base(rot, tip, contact_point).tolist()


# ----------------------------------------------------------------------------- the corpus


def cases():
    """(name, family, tags, grasp dict) of every golden case, in a fixed order."""
    out = []
    for p in sorted(PAPER_DIR.glob("*.json")):
        out.append((f"paper_{p.stem}", "paper", ["baseline"], json.loads(p.read_text())))

    for design in paper.DESIGNS:
        for fingers in paper.FINGER_COUNTS:
            for i in range(4 if fingers == 2 else 2):
                d = paper.grasp_dict(design, fingers, montecarlo.sample_design(design, fingers, i, seed=2012))
                out.append((f"mc_{design.replace('+', 'p')}_{fingers}f_{i}", "montecarlo", ["perturbed"], d))

    for i in range(56):
        rng = _rng("random", i)
        fingers = (2, 2, 3, 3, 4)[i % 5]
        budget = {2: dict(joints=(3, 4), max_tendons=6, max_edges=8), 3: dict(joints=(3, 4), max_tendons=5, max_edges=6),
                  4: dict(joints=(3, 3), max_tendons=4, max_edges=4)}[fingers]
        # Two hard contacts never have force closure (no torque about the line through them),
        # so random two-finger grasps are soft; the antipodal rungs of the ladder cover hard ones.
        out.append((f"random_{i:02d}", "random", [f"{fingers}f"], random_grasp(rng, fingers, soft=(fingers == 2) or None, **budget)))

    deg = []
    # Coplanar contacts: fingertips and normals on one great circle (the three-finger paper
    # grasps are of this kind too), three and four of them.
    for i in range(3):
        rng = _rng("coplanar", i)
        k = 3 + (i % 2)
        ang = 2 * np.pi * np.arange(k) / k + rng.uniform(-0.3, 0.3, k)
        dirs = np.column_stack([np.cos(ang), np.sin(ang), np.zeros(k)]) @ _rotation(rng).T
        deg.append((f"coplanar_{i}", ["coplanar"], random_grasp(rng, k, joints=(3, 3), max_tendons=4, max_edges=4, directions=dirs)))
    # Collinear contacts: three fingertips on one line, two of them antipodal.
    for i in range(2):
        rng = _rng("collinear", i)
        axis = _unit(rng.normal(size=3))
        perp = _unit(np.cross(axis, rng.normal(size=3)))
        d = random_grasp(rng, 3, joints=(3, 3), max_tendons=4, max_edges=4, directions=np.array([axis, -axis, perp]))
        centre = np.asarray(d["grasp"]["torque_origin"])
        r = 1.0 / d["grasp"]["torque_scale"]
        _move_tip(d["fingers"][2], centre + 0.5 * r * axis)  # third tip on the same line, inside
        deg.append((f"collinear_{i}", ["collinear"], d))
    # Antipodal hard contacts: no resistance to torque about the line through them, q = 0.
    deg.append(("antipodal_paper_2N", ["antipodal", "zero"], hard(paper.grasp_dict("2N", 2))))
    deg.append(("antipodal_paper_Np1", ["antipodal", "zero"], hard(paper.grasp_dict("N+1", 2))))
    for i in range(3):
        rng = _rng("antipodal", i)
        axis = _unit(rng.normal(size=3))
        deg.append((f"antipodal_{i}", ["antipodal", "zero"],
                    random_grasp(rng, 2, soft=False, directions=np.array([axis, -axis]))))
    # The origin exactly on the boundary: both fingers push along the same normal, so every
    # grasp wrench has f.n >= 0 and f = 0 (zero tension) is feasible: q = 0 exactly.
    for i in range(3):
        rng = _rng("boundary", i)
        axis = _unit(rng.normal(size=3))
        d = random_grasp(rng, 2, soft=(i == 2), directions=np.array([axis, axis]))
        centre = np.asarray(d["grasp"]["torque_origin"])
        r = 1.0 / d["grasp"]["torque_scale"]
        shift = _unit(np.cross(axis, rng.normal(size=3))) * 0.5 * r
        _move_tip(d["fingers"][1], centre + r * axis + shift)
        deg.append((f"boundary_{i}", ["origin_on_boundary", "zero"], d))
    # Tendons with zero moment arms: sparse routings, and a slack tendon (all arms zero).
    for i in range(3):
        rng = _rng("zero_arms", i)
        d = random_grasp(rng, 2 + (i % 2), joints=(3, 3), max_tendons=5, max_edges=5, zero_fraction=0.4)
        f = d["fingers"][0]
        for row in f["moment_arms"]:
            row.append(0.0)
        f["max_tensions"].append(50.0)
        deg.append((f"zero_arms_{i}", ["zero_moment_arms"], d))
    # Near-singular postures: the paper finger nearly straight (the last two hinges at 1e-3
    # and 1e-6 rad) and nearly folded.
    for tag, q in (("near_straight_1e-3", (0.0, 0.3, -1e-3, -1e-3)), ("near_straight_1e-6", (0.0, 0.3, -1e-6, 1e-6)),
                   ("near_folded", (0.0, math.radians(45), -math.radians(179.9), -math.radians(0.5)))):
        deg.append((f"singular_{tag}", ["near_singular"], paper.grasp_dict("N+1", 2, posture=q)))
    # Tiny and huge scales, of lengths and of forces.
    for s, tag in ((1e-6, "tiny"), (1e6, "huge")):
        deg.append((f"{tag}_lengths_paper", ["scale", tag], scaled_lengths(paper.grasp_dict("N+1", 2), s)))
        deg.append((f"{tag}_forces_paper", ["scale", tag], scaled_forces(paper.grasp_dict("N+1", 2), s)))
        rng = _rng(tag, 0)
        r = random_grasp(rng, 3, joints=(3, 3), max_tendons=4, max_edges=4)
        deg.append((f"{tag}_lengths_random", ["scale", tag], scaled_lengths(r, s)))
        deg.append((f"{tag}_forces_random", ["scale", tag], scaled_forces(r, s)))
    # mu near 0 and many cone edges.
    deg.append(("mu_1e-3_paper", ["small_mu"], with_contacts(paper.grasp_dict("2N", 2), friction=1e-3)))
    rng = _rng("mu", 0)
    deg.append(("mu_1e-3_random", ["small_mu"], random_grasp(rng, 3, joints=(3, 3), max_tendons=4, mu=1e-3)))
    deg.append(("edges_32_paper", ["many_edges"], with_contacts(paper.grasp_dict("N+1", 2), cone_edges=32)))
    rng = _rng("edges", 0)
    deg.append(("edges_32_random", ["many_edges"], random_grasp(rng, 2, joints=(3, 3), max_tendons=4, edges=32)))
    out += [(n, "degenerate", t, d) for n, t, d in deg]
    return out


def _wrench_scale(g) -> float:
    """Sum over contacts of their largest wrench coordinate: bounds every grasp wrench."""
    return float(sum(np.abs(tgq.contact_wrenches(g, i)).max(initial=0.0) for i in range(len(g.contacts))))


def evaluate(item):
    """Exact and float answers of one case (run in a worker process)."""
    name, family, tags, d = item
    g = tgq.parse_grasp(json.dumps(d), "json")
    entry = {"name": name, "file": f"grasps/{name}.json", "family": family, "tags": tags}
    try:
        f = tgq.quality(g)
        t = time.perf_counter()
        e = tgq.quality(g, exact=True)
        entry["exact_seconds"] = round(time.perf_counter() - t, 3)
    except tgq.TgqError as err:
        entry["error"] = f"{type(err).__name__}: {err}"
        return entry
    vs = e.value_squared or 0
    from fractions import Fraction

    vs = Fraction(vs)
    entry.update(
        quality_squared_exact=f"{vs.numerator}/{vs.denominator}",
        quality_exact=e.value,
        force_closure=e.force_closure,
        quality_float=f.value,
        force_closure_float=f.force_closure,
        contacts=[{"fingertip_vertices": c["fingertip_vertices"], "object_vertices": c["object_vertices"]} for c in e.contacts],
        contacts_float=[{"fingertip_vertices": c["fingertip_vertices"], "object_vertices": c["object_vertices"]} for c in f.contacts],
        wrench_scale=_wrench_scale(g),
    )
    return entry


# ----------------------------------------------------------------------------- provenance

CDD_INDEX = HERE.parent / "cdd" / "index.json"
TOOLS = {
    "cdd-exact": "cddlib via pycddlib cdd.gmp (tests/cdd_exact.py, tests/data/cdd/derive.py): exact q^2 equal as "
                 "rationals; exact fingertip and object vertex sets equal",
    "oracle-qhull": "tests/oracle.py (numpy/scipy, Qhull over the explicit Minkowski sum): quality within 1e-9 "
                    "relative (1e-9 x wrench_scale at zero), force closure and float vertex counts equal",
}
CONFIRMABLE = ("quality_squared_exact", "quality_exact", "force_closure", "contacts", "quality_float",
               "force_closure_float", "contacts_float")


def _digest_sets(g):
    sys.path.insert(0, str(HERE.parent / "cdd"))
    import derive  # tests/data/cdd/derive.py

    tips = [derive.digest(tgq.fingertip_force_set(g, i, exact=True).exact_vertices) for i in range(len(g.fingers))]
    objs = [derive.digest(tgq.object_force_set(g, c, exact=True).exact_vertices) for c in range(len(g.contacts))]
    return tips, objs


def _cdd_answer(path, cap, from_index):
    """cdd's answers for a grasp file: from the cdd corpus's index, or derived here under cap."""
    if from_index:
        if not CDD_INDEX.exists():
            return None
        rel = "golden/" + str(Path(path).relative_to(HERE))
        for c in json.loads(CDD_INDEX.read_text())["cases"]:
            if c["file"] == rel and "status" not in c:
                return c
        return None
    sys.path.insert(0, str(HERE.parent / "cdd"))
    import derive
    from tgq.hull_tools import run_capped as _run_capped

    status, value = _run_capped(derive.derive, (str(path),), cap)
    return value if status == "ok" else None


def _oracle_answer(d, cap):
    import oracle  # tests/oracle.py
    from tgq.hull_tools import run_capped as _run_capped

    def run(d):
        r = oracle.evaluate(d)
        return {"quality": r["quality"], "force_closure": r["force_closure"], "contacts": r["contacts"]}

    status, value = _run_capped(run, (d,), cap)
    return value if status == "ok" else None


def confirm(entry, *, cdd_cap=120.0, oracle_cap=60.0, cdd_from_index=False):
    """Add ``confirmed_by`` and ``tgq_only`` to a case entry (see the module docstring)."""
    path = HERE / entry["file"]
    confirmed = {k: [] for k in CONFIRMABLE}
    if "error" in entry:
        entry["confirmed_by"], entry["tgq_only"] = {}, ["error"]
        return entry
    g = tgq.read_grasp(path)
    cdd = _cdd_answer(path, cdd_cap, cdd_from_index)
    if cdd is not None:
        q2_ok = cdd["quality_squared_exact"] == entry["quality_squared_exact"]
        tips, objs = _digest_sets(g)
        sets_ok = (tips == [t["sha256"] for t in cdd["fingertips"]] and objs == [o["sha256"] for o in cdd["objects"]])
        counts = [{"fingertip_vertices": cdd["fingertips"][g.finger_index(c.finger)]["vertices"],
                   "object_vertices": cdd["objects"][i]["vertices"]} for i, c in enumerate(g.contacts)]
        if q2_ok:
            confirmed["quality_squared_exact"].append("cdd-exact")
            q = math.sqrt(Fraction(cdd["quality_squared_exact"]))
            if entry["quality_exact"] == q or math.isclose(entry["quality_exact"], q, rel_tol=1e-15):
                confirmed["quality_exact"].append("cdd-exact")
            if entry["force_closure"] == (cdd["kind"] == "positive"):
                confirmed["force_closure"].append("cdd-exact")
        if sets_ok and counts == entry["contacts"]:
            confirmed["contacts"].append("cdd-exact")
    d = json.loads(path.read_text())
    ref = _oracle_answer(d, oracle_cap)
    if ref is not None:
        zero = 1e-9 * entry["wrench_scale"]

        def close(q):
            return (ref["quality"] <= zero and q <= zero) or math.isclose(q, ref["quality"], rel_tol=1e-9)

        nonzero = ref["quality"] > zero
        if close(entry["quality_float"]):
            confirmed["quality_float"].append("oracle-qhull")
        if close(entry["quality_exact"]):
            confirmed["quality_exact"].append("oracle-qhull")
        # Near zero the oracle's float closure test cannot decide (collinear_1: q ~ 1e-16).
        if nonzero and ref["force_closure"] == entry["force_closure"]:
            confirmed["force_closure"].append("oracle-qhull")
        if (nonzero and ref["force_closure"] == entry["force_closure_float"]) or (not nonzero and not entry["force_closure_float"]):
            confirmed["force_closure_float"].append("oracle-qhull")
        oc = [{"fingertip_vertices": c["fingertip_vertices"], "object_vertices": c["object_vertices"]} for c in ref["contacts"]]
        if oc == entry["contacts_float"]:
            confirmed["contacts_float"].append("oracle-qhull")
        if oc == entry["contacts"] and "cdd-exact" not in confirmed["contacts"]:
            confirmed["contacts"].append("oracle-qhull")
    entry["confirmed_by"] = confirmed
    entry["tgq_only"] = [k for k in CONFIRMABLE if not confirmed[k]] + ["wrench_scale"]
    return entry


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--cdd-cap", type=float, default=120.0, help="seconds per case for cdd's confirmation")
    ap.add_argument("--oracle-cap", type=float, default=60.0, help="seconds per case for the oracle's confirmation")
    ap.add_argument("--cdd-from-index", action="store_true", help="take cdd's answers from tests/data/cdd/index.json")
    ap.add_argument("--provenance-only", action="store_true", help="keep the stored tgq answers, redo the confirmations")
    ap.add_argument("--only", nargs="*", help="with --provenance-only: redo only these cases' confirmations")
    args = ap.parse_args(argv)
    if args.provenance_only:
        index = json.loads(INDEX.read_text())
        _provenance(index, args)
        return
    items = cases()
    GRASP_DIR.mkdir(exist_ok=True)
    for old in GRASP_DIR.glob("*.json"):
        old.unlink()
    for name, _, _, d in items:
        # Validate (and normalise) through tgq's reader, so every file is one tgq accepts.
        tgq.parse_grasp(json.dumps(d), "json")
        (GRASP_DIR / f"{name}.json").write_text(json.dumps(d, separators=(",", ":")) + "\n")
    start = time.perf_counter()
    entries = []
    with ProcessPoolExecutor(args.jobs) as pool:
        for e in pool.map(evaluate, items):
            entries.append(e)
            print(f"{e['name']}: {e.get('exact_seconds', e.get('error'))}", flush=True)
    total = time.perf_counter() - start
    index = {
        "format": "tgq-golden/1",
        "generator": "tests/data/golden/make_golden.py",
        "meaning": "quality_squared_exact is tgq.quality(grasp, exact=True).value_squared; contacts are the exact "
                   "path's vertex counts, contacts_float the float path's; wrench_scale bounds every grasp wrench "
                   "coordinate (sum over contacts of the largest |coordinate|)",
        "cases": entries,
    }
    _provenance(index, args)
    errors = [e["name"] for e in entries if "error" in e]
    print(f"{len(entries)} cases, {len(errors)} with errors {errors}, exact total {sum(e.get('exact_seconds', 0) for e in entries):.1f} s, "
          f"wall {total:.1f} s")


def _provenance(index, args):
    """Confirm every case's values with the independent tools (one at a time) and write the index."""
    index["provenance"] = ("tgq produced every value; confirmed_by names, per value, the independent tools that "
                           "confirmed it (see tools); tgq_only lists the values that only tgq produced")
    index["tools"] = TOOLS
    for e in index["cases"]:
        if getattr(args, "only", None) and e["name"] not in args.only:
            continue
        t = time.perf_counter()
        confirm(e, cdd_cap=args.cdd_cap, oracle_cap=args.oracle_cap, cdd_from_index=args.cdd_from_index)
        print(f"{e['name']}: tgq only {e['tgq_only']} ({time.perf_counter() - t:.1f} s)", flush=True)
        INDEX.write_text(json.dumps(index, indent=1) + "\n")
    INDEX.write_text(json.dumps(index, indent=1) + "\n")


if __name__ == "__main__":
    main()
