"""Fingertip force sets and the quality of perturbed designs: another tgq (--old) next to this
one and to pycapacity, in one run.

Every contender runs in its own subprocess (single-threaded BLAS), one
after the other, so that the ratios are valid on this noisy machine and each peak RSS is its own:

- `new`: the tgq package this script is run with (PYTHONPATH, as in the README);
- `old`: another tgq package given with --old DIR (a directory holding a `tgq` package, e.g. a
  copy of main's `tgq/` with main's `_core*.so`); left out when not given;
- `pycapacity`: `pycapacity.human.force_polytope(J, R, t_min, t_max, tol)` (the same strong-sense
  set, J the 3 x n object-frame Jacobian, R the moment arms), fingertip sets only.

Tables:

1. Perturbed designs: 100 Monte Carlo designs per paper case (tgq.paper.montecarlo.sample_designs,
   tgq.paper.grasp_dict, grasps parsed before timing). Per design the best of 2 calls of
   tgq.quality(g) (float), and the stages alone: every fingertip_force_set, every
   object_force_set(g, c), every contact_wrenches(g, c). Median and p95 over the designs,
   in ms. Then the four baselines: float quality (median of 20) and exact quality (median of 5).
2. Tendon ladder: l = 5 ... 40 tendons on random 4-joint fingers (fixed seeds), three of them
   in the paper's three-finger grasp (routing and limits replaced). Fingertip force set (one
   finger, median) and float quality (median), ms; `> cap` when one call would exceed --cap
   seconds (a core that enumerates the 2^l bases reaches it); peak RSS of the child at l = 40.
3. Peer: fingertip force sets of the paper fingers and random fingers (l = 5..12), ms per set,
   and the largest distance between pycapacity's vertices (hulled by scipy first, since its
   vertex list holds non-vertices) and tgq's, relative to the set's size.

    cd /tmp && PYTHONPATH=<dir holding tgq> python3 -P benchmarks/stages.py --old /tmp/tgq_old [--designs 100]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve()
SINGLE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
CASES = (("2N", 2), ("2N", 3), ("N+1", 2), ("N+1", 3))
LADDER = (5, 8, 12, 16, 20, 24, 32, 40)


# ----------------------------------------------------------------------------- children

def _median(xs):
    xs = sorted(xs)
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def _p95(xs):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(0.95 * (len(xs) - 1))))]


def _best(f, calls=2):
    best = float("inf")
    for _ in range(calls):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best


def _timed(f, repeats):
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return _median(out)


def _peak_rss_mb():
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def child_designs(n_designs):
    import tgq
    import tgq.paper
    from tgq.paper import montecarlo

    rows = {}
    for design, fingers in CASES:
        names = tgq.paper.parameter_names(design)
        params = montecarlo.sample_designs(design, fingers, range(n_designs))
        grasps = [tgq.parse_grasp(json.dumps(tgq.paper.grasp_dict(design, fingers, dict(zip(names, p.tolist())))),
                                  "json") for p in params]
        q, tip, obj, wr = [], [], [], []
        for g in grasps:
            q.append(_best(lambda: tgq.quality(g)))
            tip.append(_best(lambda: [tgq.fingertip_force_set(g, i) for i in range(len(g.fingers))]))
            obj.append(_best(lambda: [tgq.object_force_set(g, c) for c in range(len(g.contacts))]))
            wr.append(_best(lambda: [tgq.contact_wrenches(g, c) for c in range(len(g.contacts))]))
        base = tgq.paper.baseline(design, fingers)
        rows[f"{design} {fingers}f"] = {
            "quality": [_median(q), _p95(q)], "fingertip": [_median(tip), _p95(tip)],
            "object": [_median(obj), _p95(obj)], "wrenches": [_median(wr), _p95(wr)],
            "baseline": _timed(lambda: tgq.quality(base), 20),
            "baseline_exact": _timed(lambda: tgq.quality(base, exact=True), 5),
            "value": _median([tgq.quality(g).value for g in grasps[:20]]),
        }
    return rows


def _random_finger_dict(l, seed):
    import numpy as np

    rng = np.random.default_rng([14, l, seed])
    arms = rng.choice([-1.0, 1.0], size=(4, l)) * rng.uniform(0.002, 0.01, size=(4, l))
    # the first four tendons span every joint-torque sign pattern often enough to hold
    # force closure; the rest are random
    arms[:, :4] = np.array([[1, -1, 1, -1], [1, 1, -1, -1], [1, -1, -1, 1], [-1, 1, 1, -1]]) * 0.006
    return arms, rng.uniform(10, 30, size=l)


def ladder_grasp(l, seed=0):
    import tgq
    import tgq.paper

    data = tgq.paper.grasp_dict("2N", 3)
    arms, tmax = _random_finger_dict(l, seed)
    for f in data["fingers"]:
        f["moment_arms"] = arms.tolist()
        f["max_tensions"] = tmax.tolist()
        f.pop("min_tensions", None)
    return tgq.parse_grasp(json.dumps(data), "json")


def child_ladder(ls, cap):
    import tgq

    rows = {}
    for l in ls:
        g = ladder_grasp(l)
        t = time.perf_counter()
        try:
            s = tgq.fingertip_force_set(g, 0)
        except tgq.TgqError as e:
            rows[l] = {"error": type(e).__name__}
            continue
        first = time.perf_counter() - t
        row = {"vertices": int(s.vertices.shape[0])}
        row["fingertip"] = first if first > 0.2 else _timed(lambda: tgq.fingertip_force_set(g, 0), 5)
        # the quality builds three such sets: skip it when that alone would pass the cap
        if 3 * first < cap:
            t = time.perf_counter()
            r = tgq.quality(g)
            qt = time.perf_counter() - t
            row["quality"] = qt if qt > 0.2 else _timed(lambda: tgq.quality(g), 5)
            row["value"] = r.value
        rows[l] = row
    rows["rss"] = _peak_rss_mb()
    return rows


def peer_fingers():
    """(label, grasp, finger index) of the paper fingers and random fingers l = 5..12."""
    import tgq
    import tgq.paper

    out = [(f"paper {d}", tgq.paper.baseline(d, 2), 0) for d in ("2N", "N+1")]
    for l in (5, 6, 8, 10, 12):
        out.append((f"random l={l}", ladder_grasp(l, seed=1), 0))
    return out


def child_peer(tool):
    import numpy as np
    import tgq

    rows = {}
    for label, g, fi in peer_fingers():
        f = g.fingers[fi]
        if tool == "pycapacity":
            import pycapacity.human as human
            from scipy.spatial import ConvexHull

            J = np.asarray(tgq.finger_kinematics(f).jacobian)
            R = np.asarray(f.moment_arms)
            mins = None if f.min_tensions is None else np.asarray(f.min_tensions, dtype=float).ravel()
            lo = np.zeros(R.shape[1]) if mins is None or mins.size == 0 else mins
            hi = np.asarray(f.max_tensions, dtype=float).ravel()
            res = {}

            def run():
                res["p"] = human.force_polytope(J, R, lo, hi, 1e-10)

            t = _timed(run, 3)
            v = np.asarray(res["p"].vertices).T
            v = v[ConvexHull(v).vertices]
        else:
            t = _timed(lambda: tgq.fingertip_force_set(g, fi), 5)
            v = np.asarray(tgq.fingertip_force_set(g, fi).vertices)
        rows[label] = {"time": t, "vertices": v.tolist()}
    return rows


def child_main(args):
    what = args.child
    if what == "designs":
        out = child_designs(args.designs)
    elif what == "ladder":
        out = child_ladder([int(x) for x in args.ls.split(",")], args.cap)
    elif what.startswith("peer-"):
        out = child_peer(what[5:])
    else:
        raise SystemExit(f"unknown child {what}")
    print(json.dumps(out))


# ----------------------------------------------------------------------------- parent

def _fastest(results):
    """Per case and figure, the smaller of several child_designs runs (None if one failed)."""
    if any(r is None for r in results):
        return None
    out = {}
    for case, row in results[0].items():
        out[case] = {}
        for key, v in row.items():
            vals = [r[case][key] for r in results]
            if key == "value":
                out[case][key] = v
            elif isinstance(v, list):
                out[case][key] = [min(x[i] for x in vals) for i in range(len(v))]
            else:
                out[case][key] = min(vals)
    return out


def run_child(path, what, args, extra=(), timeout=None):
    env = dict(os.environ, **SINGLE_THREAD)
    if path is not None:
        env["PYTHONPATH"] = str(path)
    cmd = [sys.executable, "-P", str(HERE), "--child", what, "--designs", str(args.designs), "--cap", str(args.cap), *extra]
    try:
        p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None
    if p.returncode != 0:
        sys.stderr.write(p.stderr[-3000:])
        return None
    return json.loads(p.stdout.strip().splitlines()[-1])


def ms(x):
    return "-" if x is None else (f"{1e3 * x:.2f}" if x < 10 else f"{x:.1f} s")


def table(title, header, rows):
    print(f"\n{title}")
    widths = [max(len(str(r[i])) for r in [header] + rows) for i in range(len(header))]
    line = "  ".join(str(h).rjust(w) for h, w in zip(header, widths))
    print(line)
    print("-" * len(line))
    for r in rows:
        print("  ".join(str(c).rjust(w) for c, w in zip(r, widths)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--old", type=Path, help="directory holding the old tgq package")
    ap.add_argument("--designs", type=int, default=100)
    ap.add_argument("--cap", type=float, default=30.0, help="seconds per ladder call before `> cap`")
    ap.add_argument("--child")
    ap.add_argument("--ls", default=",".join(map(str, LADDER)))
    ap.add_argument("--skip", default="", help="comma list of tables to skip: designs,ladder,peer")
    args = ap.parse_args()
    if args.child:
        return child_main(args)
    new_path = os.environ.get("PYTHONPATH")
    tools = [("new", new_path)] + ([("old", str(args.old))] if args.old else [])
    skip = set(args.skip.split(","))

    if "designs" not in skip:
        # Each contender twice, in the order A B B A, and each figure the smaller of its two
        # runs: the first child after an idle spell ran 30-60 % slower on this machine (the
        # CPU coming up to speed), which favoured whichever contender went second.
        runs = {name: [] for name, _ in tools}
        for name, path in tools + tools[::-1]:
            runs[name].append(run_child(path, "designs", args))
        res = {name: _fastest(r) for name, r in runs.items()}
        rows = []
        for case in [f"{d} {f}f" for d, f in CASES]:
            row = [case]
            for stage in ("quality", "fingertip", "object", "wrenches"):
                for name, _ in tools:
                    r = res[name]
                    row.append("-" if r is None else f"{ms(r[case][stage][0])} / {ms(r[case][stage][1])}")
            rows.append(row)
        header = ["case"] + [f"{stage} {name}" for stage in ("quality", "tips", "objects", "wrenches") for name, _ in tools]
        table(f"Perturbed designs ({args.designs} per case): median / p95 ms per design "
              "(tips: every fingertip_force_set; objects: every object_force_set(g, c); "
              "wrenches: every contact_wrenches(g, c))", header, rows)
        rows = []
        for case in [f"{d} {f}f" for d, f in CASES]:
            row = [case]
            for key in ("baseline", "baseline_exact"):
                for name, _ in tools:
                    r = res[name]
                    row.append("-" if r is None else ms(r[case][key]))
            if all(res[n] for n, _ in tools) and len(tools) > 1:
                row.append(f"{abs(res['new'][case]['value'] - res['old'][case]['value']):.1e}")
            rows.append(row)
        header = ["baseline"] + [f"{k} {name}" for k in ("float", "exact") for name, _ in tools]
        if len(tools) > 1:
            header.append("|median q new-old|")
        table("Paper baselines: tgq.quality, ms (float median of 20, exact median of 5)", header, rows)

    if "ladder" not in skip:
        res = {}
        for name, path in tools:
            out = {}
            for l in LADDER:
                # one child per rung for the old core: a rung past the cap is killed, not waited for
                if name == "old":
                    r = run_child(path, "ladder", args, ["--ls", str(l)], timeout=4 * args.cap + 30)
                    out[str(l)] = None if r is None else r[str(l)]
                    if r is None or "quality" not in r[str(l)]:
                        for rest in LADDER[LADDER.index(l) + 1:]:
                            out[str(rest)] = None
                        break
                else:
                    r = run_child(path, "ladder", args)
                    out = r
                    break
            res[name] = out
        rows = []
        for l in LADDER:
            row = [l]
            for key in ("vertices", "fingertip", "quality"):
                for name, _ in tools:
                    r = (res[name] or {}).get(str(l))
                    if r is None:
                        row.append("> cap" if key != "vertices" else "-")
                    elif "error" in r:
                        row.append(r["error"])
                    elif key == "vertices":
                        row.append(r["vertices"])
                    else:
                        row.append(ms(r.get(key)) if key in r else "> cap")
            rows.append(row)
        header = ["l"] + [f"{k} {name}" for k in ("verts", "tip ms", "quality ms") for name, _ in tools]
        table("Tendon ladder: random 4-joint fingers, three in the 2N three-finger grasp", header, rows)
        if res.get("new"):
            print(f"peak RSS of the new child after the whole ladder (l = 40 included): {res['new']['rss']:.1f} MB")

    if "peer" not in skip:
        import numpy as np

        peer = {name: run_child(path, "peer-tgq", args) for name, path in tools}
        peer["pycapacity"] = run_child(new_path, "peer-pycapacity", args)
        rows = []
        for label in peer["new"]:
            row = [label]
            ref = np.array(peer["new"][label]["vertices"])
            scale = np.abs(ref).max()
            for name in [n for n, _ in tools] + ["pycapacity"]:
                row.append(ms(peer[name][label]["time"]) if peer.get(name) else "-")
            row.append(len(ref))
            for name in [n for n, _ in tools if n != "new"] + ["pycapacity"]:
                if not peer.get(name):
                    row.append("-")
                    continue
                v = np.array(peer[name][label]["vertices"])
                d = max(np.linalg.norm(ref[:, None] - v[None], axis=2).min(axis=1).max(),
                        np.linalg.norm(v[:, None] - ref[None], axis=2).min(axis=1).max())
                row.append(f"{len(v)} / {d / scale:.1e}")
            rows.append(row)
        header = (["finger"] + [f"{n} ms" for n, _ in tools] + ["pycapacity ms", "verts new"]
                  + [f"{n} verts / dist" for n, _ in tools if n != "new"] + ["pycapacity verts / dist"])
        table("Fingertip force sets: tgq next to pycapacity.human.force_polytope "
              "(dist: Hausdorff distance to tgq new, relative)", header, rows)


if __name__ == "__main__":
    main()
