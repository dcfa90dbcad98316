"""Re-derive the cdd corpus: every grasp's exact answers from pycddlib's GMP arithmetic.

Run from anywhere (it writes next to itself; one process, so it leaves the other core free)::

    PYTHONPATH=<dir holding the tgq package> python3 tests/data/cdd/derive.py [--only NAME ...] [--cap 300]

The corpus is the golden corpus's grasps (tests/data/golden/grasps, referenced, not copied) and
the extra grasps built here into ``grasps/``, for the kinds the golden corpus lacks: coupled
fingers, minimal tensions, soft contacts with three and four contacts, five contacts, flat sets
(one contact; a finger whose tensions are pinned, so its force set is one point).

For each grasp, ``tests/cdd_exact.py`` (the oracle: cddlib) computes, with no tgq geometry:

- each fingertip force set's exact vertices from the rounded Jacobian, moment arms and tension
  limits (cdd's vertex enumeration in (f, t) space, projected, redundancy removed);
- each object force set's exact vertices, the same with the friction pyramid's facets added;
- the contact wrenches of those vertices by the spec's formula (compared with tgq's exact ones);
- the exact q^2 of the grasp wrench set from tgq's exact contact wrenches (cdd on a subset of the
  Minkowski sum, proved for the whole sum by its exact support function).

``index.json`` stores q^2 as "p/q", the vertex sets as counts and SHA-256 digests of their
canonical text (one vertex per line, "p/q" coordinates, sorted), and the seconds each part took
here. A case over ``--cap`` seconds (the whole case, in a child process) is recorded as
"timeout". tgq's own answers are not stored: the tests compare them with these.

Measured on a 2-core machine (one process, niced): 127 cases, 32 min
of wall time with ``--cap 120``; per case a median of 9 s (the 6-D proof 8.6 s, the 3-D stages
0.2 s) and at most 100 s; cdd ran on subsets of 4-51 points (median 24) of sums of up to 36,864
points, and the float-chosen subset was already exact on all but four cases (2-4 rounds there).
The two cases over 120 s there (five_01, random_04, while the other core was busy) took 65 s and
54 s when re-derived alone with ``--only five_01 random_04 --cap 300``.
"""
from __future__ import annotations

import argparse
import copy
import hashlib
import json
import sys
import time
from fractions import Fraction
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATA = HERE.parent
TESTS = DATA.parent
GOLDEN = DATA / "golden"
sys.path.insert(0, str(TESTS))
sys.path.insert(0, str(GOLDEN))

import cdd_exact  # noqa: E402  (tests/cdd_exact.py)
import make_golden  # noqa: E402  (tests/data/golden/make_golden.py: seeded random grasps)
import strategies  # noqa: E402

import tgq  # noqa: E402
from tgq.hull_tools import run_capped as _run_capped  # noqa: E402

GRASP_DIR = HERE / "grasps"
INDEX = HERE / "index.json"


# ----------------------------------------------------------------------------- extra grasps


def _coupled(d, rng):
    """Couple the last two joints of every four-joint finger (q3 = r q2, r in [0.5, 1]), when
    the coupled routing C^T R still produces torque in every direction."""
    d = copy.deepcopy(d)
    for f in d["fingers"]:
        n = len(f["dh"])
        if n != 4:
            continue
        C = np.zeros((4, 3))
        C[0, 0] = C[1, 1] = C[2, 2] = 1.0
        C[3, 2] = float(rng.uniform(0.5, 1.0))
        if not strategies.positively_spanning(C.T @ np.asarray(f["moment_arms"])):
            return None
        f["coupling"] = C.tolist()
    return d


def _with_min_tensions(d, rng, low, high):
    d = copy.deepcopy(d)
    for f in d["fingers"]:
        f["min_tensions"] = [float(t * rng.uniform(low, high)) for t in f["max_tensions"]]
    return d


def extra_cases():
    """(name, kinds, grasp dict) of the grasps this corpus adds, in a fixed order."""
    out = []
    small = dict(max_tendons=5, max_edges=4)
    i = 0
    while len([c for c in out if "coupled" in c[1]]) < 6:
        rng = make_golden._rng("cdd-coupled", i)
        i += 1
        fingers = 2 + (i % 2)
        d = make_golden.random_grasp(rng, fingers, joints=(4, 4), soft=(fingers == 2), **small)
        d = _coupled(d, rng)
        if d is not None:
            out.append((f"coupled_{len(out):02d}", ["coupled", f"{fingers}f"] + (["soft"] if fingers == 2 else []), d))
    for j in range(6):
        rng = make_golden._rng("cdd-min", j)
        fingers = 2 + (j % 2)
        d = make_golden.random_grasp(rng, fingers, joints=(3, 3), soft=(fingers == 2), **small)
        high = 0.1 if j < 4 else 0.4  # small minima keep force closure; larger ones often lose it
        out.append((f"min_tensions_{j:02d}", ["min_tensions", f"{fingers}f"], _with_min_tensions(d, rng, 0.0, high)))
    for j in range(2):
        # Large minimal tensions: the fingertip sets move off the origin.
        rng = make_golden._rng("cdd-minhigh", j)
        d = make_golden.random_grasp(rng, 2, joints=(3, 3), soft=True, **small)
        out.append((f"min_tensions_high_{j:02d}", ["min_tensions", "2f"], _with_min_tensions(d, rng, 0.6, 0.9)))
    for j in range(6):
        rng = make_golden._rng("cdd-soft3", j)
        fingers = 3 if j < 4 else 4
        d = make_golden.random_grasp(rng, fingers, joints=(3, 3), soft=True, max_tendons=4, max_edges=3 if fingers == 4 else 4)
        out.append((f"soft{fingers}_{j:02d}", ["soft", f"{fingers}f"], d))
    for j in range(2):
        rng = make_golden._rng("cdd-five", j)
        # Five fingertips spread over the sphere (a Fibonacci lattice, randomly turned).
        k = np.arange(5) + 0.5
        z, phi = 1 - 2 * k / 5, np.pi * (1 + 5 ** 0.5) * k
        dirs = np.column_stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z])
        dirs = dirs @ make_golden._rotation(rng).T
        d = make_golden.random_grasp(rng, 5, joints=(3, 3), soft=False, max_tendons=4, max_edges=3, directions=dirs)
        out.append((f"five_{j:02d}", ["5f"], d))
    for j in range(2):
        # One contact: its wrench set spans at most four dimensions, the grasp wrench set is flat.
        rng = make_golden._rng("cdd-one", j)
        d = make_golden.random_grasp(rng, 1, joints=(3, 3), soft=(j == 1), **small)
        out.append((f"one_contact_{j:02d}", ["flat", "1f"] + (["soft"] if j == 1 else []), d))
    # A finger whose tensions are pinned (min = max): its force set is a single point.
    rng = make_golden._rng("cdd-pinned", 0)
    d = make_golden.random_grasp(rng, 3, joints=(3, 3), soft=False, **small)
    f = d["fingers"][0]
    f["min_tensions"] = list(f["max_tensions"])
    out.append(("pinned_finger", ["flat", "min_tensions", "point_set", "3f"], d))
    return out


def all_cases():
    """(name, file relative to tests/data, kinds) of every corpus case."""
    golden = json.loads((GOLDEN / "index.json").read_text())
    cases = [(name, f"cdd/grasps/{name}.json", kinds) for name, kinds, _ in extra_cases()]
    cases += [(c["name"], f"golden/{c['file']}", [c["family"]] + c["tags"]) for c in golden["cases"] if "error" not in c]
    return cases


def write_extra_grasps():
    GRASP_DIR.mkdir(exist_ok=True)
    for old in GRASP_DIR.glob("*.json"):
        old.unlink()
    for name, _, d in extra_cases():
        tgq.parse_grasp(json.dumps(d), "json")  # one tgq accepts
        (GRASP_DIR / f"{name}.json").write_text(json.dumps(d, separators=(",", ":")) + "\n")


# ----------------------------------------------------------------------------- derivation


def digest(vertices) -> str:
    """SHA-256 of a vertex set's canonical text: sorted rows of "p/q" coordinates."""
    rows = sorted(set(tuple(Fraction(x) for x in v) for v in vertices))
    text = "\n".join(" ".join(cdd_exact.ratio(x) for x in v) for v in rows)
    return hashlib.sha256(text.encode()).hexdigest()


def derive_stages(g):
    """cdd's 3-D answers for a grasp: per finger and per contact, the vertex count and digest;
    whether the wrenches of cdd's object vertices equal tgq's exact contact wrenches."""
    t = time.perf_counter()
    tips = []
    for f in g.fingers:
        v = cdd_exact.fingertip_vertices(f)
        tips.append({"vertices": len(v), "sha256": digest(v)})
    objects, same = [], True
    for c in range(len(g.contacts)):
        v = cdd_exact.object_vertices(g, c)
        objects.append({"vertices": len(v), "sha256": digest(v)})
        mine = set(cdd_exact.wrenches_of(g, c, v))
        same &= mine == {tuple(r) for r in tgq.contact_wrenches(g, c, exact=True)}
    return {"fingertips": tips, "objects": objects, "wrenches_equal_tgq": same,
            "stages_seconds": round(time.perf_counter() - t, 3)}


def derive_quality(g):
    """cdd's exact q^2 from tgq's exact contact wrenches."""
    sets = [[tuple(r) for r in tgq.contact_wrenches(g, c, exact=True)] for c in range(len(g.contacts))]
    t = time.perf_counter()
    r = cdd_exact.quality_squared(sets)
    return {"quality_squared_exact": cdd_exact.ratio(r["q2"]), "kind": r["kind"], "rounds": r["rounds"],
            "subset": r["subset"], "sum_points": r["sum_points"], "cdd_seconds": round(r["cdd_seconds"], 3),
            "quality_seconds": round(time.perf_counter() - t, 3)}


def derive(path):
    g = tgq.read_grasp(path)
    out = derive_stages(g)
    out.update(derive_quality(g))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", help="re-derive only these cases (the others keep their entries)")
    ap.add_argument("--cap", type=float, default=300.0, help="seconds per case before it is recorded as a timeout")
    args = ap.parse_args(argv)
    write_extra_grasps()
    old = {}
    if INDEX.exists():
        old = {c["name"]: c for c in json.loads(INDEX.read_text())["cases"]}
    cases = all_cases()
    entries = []
    start = time.perf_counter()
    for k, (name, file, kinds) in enumerate(cases):
        if args.only and name not in args.only and name in old:
            entries.append(old[name])
            continue
        t = time.perf_counter()
        status, value = _run_capped(derive, (str(DATA / file),), args.cap)
        entry = {"name": name, "file": file, "kinds": kinds}
        if status == "ok":
            entry.update(value)
        else:
            entry["status"] = status if status == "timeout" else f"error: {value}"
        entry["seconds"] = round(time.perf_counter() - t, 3)
        entries.append(entry)
        g = tgq.read_grasp(DATA / file)
        agree = ""
        if status == "ok":
            vs = Fraction(tgq.quality(g, exact=True).value_squared or 0)
            agree = "agrees" if cdd_exact.ratio(vs) == entry["quality_squared_exact"] else "DISAGREES with tgq"
        print(f"{name}: {entry.get('status', entry.get('kind'))} {entry['seconds']} s {agree}", flush=True)
        # Written after every case, with the stored entries of the cases still to come, so that an
        # interrupted run loses nothing.
        rest = [old[n] for n, _, _ in cases[k + 1:] if n in old]
        INDEX.write_text(json.dumps(_index(entries + rest), indent=1) + "\n")
    INDEX.write_text(json.dumps(_index(entries), indent=1) + "\n")
    print(f"{len(entries)} cases, wall {time.perf_counter() - start:.1f} s")


def _index(entries):
    return {
        "format": "tgq-cdd/1",
        "generator": "tests/data/cdd/derive.py",
        "oracle": "cddlib via pycddlib (cdd.gmp), exact rationals; tests/cdd_exact.py",
        "meaning": "quality_squared_exact: cdd's exact q^2 of the grasp wrench set built from tgq's exact contact "
                   "wrenches; fingertips/objects: cdd's exact vertex sets from the once-rounded inputs (count and "
                   "SHA-256 of the sorted 'p/q' rows); wrenches_equal_tgq: the spec's wrenches of cdd's object "
                   "vertices equal tgq's exact contact wrenches; seconds: the whole case here, one process",
        "cases": entries,
    }


if __name__ == "__main__":
    main()
