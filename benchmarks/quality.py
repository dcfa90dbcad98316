"""Time and peak memory of tgq.quality next to scipy's Qhull, CGAL's dD triangulation and lrs.

Rows: the paper's four unsimplified baselines and six larger grasps (4-5 contacts, 20-60
vertices per object force set; see benchmarks/grasps.py). Columns, all measured in this run,
one tool at a time, each in its own subprocess (so that its peak RSS is its own):

- tgq float: tgq.quality(g), median of max(20, --repeats) calls;
- tgq certified: tgq.quality(g, certified=True), median of --repeats;
- tgq exact: tgq.quality(g, exact=True), median of --repeats;
- tgq full: tgq.grasp_wrench_set(g) (full facet enumeration), median of --repeats;
- Qhull: scipy's ConvexHull ("Qx Q12") on the explicit Minkowski sum (building the sum
  included), median of --repeats;
- CGAL dD: benchmarks/cgal_dd_hull.cpp (Triangulation<Epick_d<6>>) on the explicit sum, once;
- lrs: Debian's lrs facet enumeration of the explicit sum as exact rationals, once.

Every tool runs under the cap (--cap seconds of wall time for all its repeats, "> cap" when
exceeded) and an address-space limit (--memory-limit MB). Qhull, CGAL dD and lrs are skipped
when the explicit sum has more than --max-points points. Ratios are the tool's median time
over Qhull's median time in the same run (Qhull/tgq for tgq float).

    python3 -P benchmarks/quality.py [--repeats 3] [--cap 30] [--quick] [--no-external]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import resource
import signal
import statistics
import struct
import subprocess
import sys
import tempfile
import threading
import time
from fractions import Fraction
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))  # timing.py and grasps.py (also under python -P)

import numpy as np  # noqa: E402

from tgq.hull_tools import format_v_file, parse_lrs_block  # noqa: E402

BUILD = HERE / ".build"
CGAL_SOURCE = HERE / "cgal_dd_hull.cpp"
CGAL_BINARY = BUILD / "cgal_dd_hull"
CGAL_COMPILE = ["g++", "-O2", "-std=c++17", "-DNDEBUG", "-DCGAL_NDEBUG", "-I/usr/include/eigen3",
                str(CGAL_SOURCE), "-o", str(CGAL_BINARY), "-lgmpxx", "-lgmp"]
TGQ_TOOLS = ("float", "certified", "exact", "full")
EXTERNAL_TOOLS = ("qhull", "dd", "lrs")
AGREEMENT = 1e-6  # relative difference of qualities accepted between tools
SINGLE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


# ----------------------------------------------------------------------------- helpers


def explicit_sum(sets):
    total = sets[0]
    for s in sets[1:]:
        total = (total[:, None, :] + s[None, :, :]).reshape(-1, 6)
    return total


def quality_from_halfspaces(normals, offsets):
    """min over facets {x : n.x <= b} of b / |n|; 0 if the origin is not strictly inside."""
    d = offsets / np.linalg.norm(normals, axis=1)
    return max(0.0, float(np.min(d)))


def qhull_quality(grasp):
    import tgq
    from scipy.spatial import ConvexHull

    sets = [tgq.contact_wrenches(grasp, i) for i in range(len(grasp.contacts))]
    hull = ConvexHull(explicit_sum(sets), qhull_options="Qx Q12")
    q = quality_from_halfspaces(hull.equations[:, :-1], -hull.equations[:, -1])
    return q, f"{len(hull.equations)} simplicial facets"


def vmhwm_kb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    return -1


# ----------------------------------------------------------------------------- child side


def worker(tool, grasp_file, repeats, budget):
    """Run one tgq tool (or Qhull) on a grasp file; print one JSON line."""
    import tgq

    g = tgq.read_grasp(grasp_file)
    calls = {
        "idle": lambda: (0.0, None),
        "float": lambda: (tgq.quality(g).value, None),
        "certified": lambda: (lambda r: (r.value, r.certificate))(tgq.quality(g, certified=True)),
        "exact": lambda: (lambda r: (r.value, r.exact_route))(tgq.quality(g, exact=True)),
        "full": lambda: (lambda w: (w.quality, f"{len(np.asarray(w.offsets))} facets"))(tgq.grasp_wrench_set(g)),
        "qhull": lambda: qhull_quality(g),
    }
    fn = calls[tool]
    times, value = [], None
    start = time.perf_counter()
    for _ in range(repeats):
        t = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t)
        if time.perf_counter() - start > budget / 2:  # leave the cap for the first call alone
            break
    print(json.dumps({"seconds": statistics.median(times), "repeats": len(times), "quality": value[0],
                      "extra": value[1], "vmhwm_kb": vmhwm_kb()}))


# ----------------------------------------------------------------------------- parent side


def run_capped(cmd, cap, memory_mb, stdin_path=None, env=None):
    """Run cmd with a wall-time cap and an address-space limit. Returns (status, stdout,
    wall seconds, peak RSS in MB of that child alone, from wait4). status: "ok", "cap",
    "memory" (killed or failed at the limit) or "error: ...".
    """
    def limits():
        if memory_mb:
            resource.setrlimit(resource.RLIMIT_AS, (memory_mb << 20, memory_mb << 20))

    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err, \
            open(stdin_path or os.devnull, "rb") as stdin:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdin=stdin, stdout=out, stderr=err, env=env, preexec_fn=limits,
                                start_new_session=True)
        timed_out = threading.Event()

        def kill():
            timed_out.set()
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass

        timer = threading.Timer(cap, kill)
        timer.start()
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        timer.cancel()
        proc.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read().decode(errors="replace"), err.read().decode(errors="replace")
    peak_mb = usage.ru_maxrss / 1024
    if timed_out.is_set():
        return "cap", stdout, wall, peak_mb
    if proc.returncode != 0:
        text = stderr.strip().splitlines()[-1] if stderr.strip() else f"exit {proc.returncode}"
        if "MemoryError" in stderr or "bad_alloc" in stderr or "Cannot allocate" in stderr \
                or "out of memory" in stderr.lower():
            return "memory", stdout, wall, peak_mb
        return f"error: {text[:120]}", stdout, wall, peak_mb
    return "ok", stdout, wall, peak_mb


def python_cmd(*args):
    return [sys.executable, "-P", str(Path(__file__).resolve()), *args]


def child_env():
    env = dict(os.environ)
    env.update(SINGLE_THREAD)
    return env


def ensure_cgal():
    """Compile cgal_dd_hull.cpp into benchmarks/.build/ when missing or older than its source."""
    if CGAL_BINARY.exists() and CGAL_BINARY.stat().st_mtime >= CGAL_SOURCE.stat().st_mtime:
        return True
    BUILD.mkdir(exist_ok=True)
    print(f"compiling {CGAL_SOURCE.name} (about half a minute) ...", file=sys.stderr, flush=True)
    r = subprocess.run(CGAL_COMPILE, capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stderr[-2000:], file=sys.stderr)
        return False
    return True


def write_binary_points(points, path):
    with open(path, "wb") as f:
        f.write(b"TGQB" + struct.pack("<Q", len(points)))
        f.write(np.ascontiguousarray(points, dtype="<f8").tobytes())


def write_lrs_input(points, path):
    """V-representation of the points, each double written as its exact rational value."""
    with open(path, "w") as f:
        f.write(format_v_file("grasp_wrench_set", [tuple(Fraction(float(x)) for x in row) for row in points]))


def lrs_quality(text):
    """(quality, facets) from lrs's H-representation: rows b a (b + a.x >= 0)."""
    rows, _ = parse_lrs_block(text)
    if not rows:
        return None, 0
    best = None
    for b, *a in rows:
        if b <= 0:  # the origin is on or outside this facet
            return 0.0, len(rows)
        d2 = b * b / sum(x * x for x in a)  # exact squared distance
        best = d2 if best is None or d2 < best else best
    return math.sqrt(best), len(rows)


class Cell:
    """One tool on one grasp: status, median seconds, quality, peak MB, note."""

    def __init__(self, status, seconds=None, quality=None, peak_mb=None, note=""):
        self.status, self.seconds, self.quality, self.peak_mb, self.note = status, seconds, quality, peak_mb, note


def run_tgq_tool(tool, grasp_file, repeats, cap, memory_mb):
    status, out, wall, peak = run_capped(python_cmd("--worker", tool, grasp_file, str(repeats), str(cap)),
                                         cap, memory_mb, env=child_env())
    if status != "ok":
        return Cell(status, peak_mb=peak)
    r = json.loads(out.strip().splitlines()[-1])
    note = "" if r["extra"] is None else str(r["extra"])
    return Cell("ok", r["seconds"], r["quality"], r["vmhwm_kb"] / 1024, note)


def run_dd(points_file, cap, memory_mb):
    status, out, wall, peak = run_capped([str(CGAL_BINARY)], cap, memory_mb, stdin_path=points_file)
    if status != "ok":
        return Cell(status, peak_mb=peak)
    kv = dict(item.split("=") for item in out.split())
    return Cell("ok", float(kv["seconds"]), float(kv["quality"]), peak,
                f"{kv['hull_facets']} simplicial facets ({kv['exact_facets']} thin ones exactly), "
                f"triangulation {float(kv['triangulation_seconds']):.2f}s of {float(kv['seconds']):.2f}s")


def run_lrs(lrs_file, cap, memory_mb):
    status, out, wall, peak = run_capped(["lrs", lrs_file], cap, memory_mb)
    if status != "ok":
        return Cell(status, peak_mb=peak)
    q, facets = lrs_quality(out)
    if q is None:
        return Cell("error: no H-representation in lrs output", peak_mb=peak)
    return Cell("ok", wall, q, peak, f"{facets} facets")


# ----------------------------------------------------------------------------- table


def fmt_time(c, ref=None):
    if c is None:
        return "-"
    if c.status == "cap":
        return "> cap"
    if c.status == "memory":
        return "> mem"
    if c.status.startswith("skipped"):
        return "skipped"
    if c.status != "ok":
        return "error"
    s = f"{c.seconds * 1e3:.1f}ms" if c.seconds < 0.1 else f"{c.seconds:.2f}s"
    if ref is not None and ref.status == "ok" and ref.seconds > 0:
        s += f" ({c.seconds / ref.seconds:.2g}x)"
    return s


def fmt_mb(c):
    if c is None or c.peak_mb is None:
        return "-"
    return f"{c.peak_mb:.0f}" + ("" if c.status == "ok" else "*")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="repeats of the tgq certified/exact/full and Qhull "
                    "timings (tgq float: at least 20)")
    ap.add_argument("--cap", type=float, default=30.0, help="wall-time cap in seconds per tool and grasp")
    ap.add_argument("--memory-limit", type=int, default=6144, help="address-space limit (MB) of each child")
    ap.add_argument("--max-points", type=int, default=2_000_000,
                    help="skip Qhull, CGAL dD and lrs when the explicit sum is larger")
    ap.add_argument("--quick", action="store_true", help="baselines only, 10 s caps")
    ap.add_argument("--no-external", action="store_true", help="leave out CGAL dD and lrs")
    ap.add_argument("--worker", nargs=4, metavar=("TOOL", "GRASP", "REPEATS", "BUDGET"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        tool, path, repeats, budget = args.worker
        return worker(tool, path, int(repeats), float(budget))

    import grasps
    import tgq

    cap = min(args.cap, 10.0) if args.quick else args.cap
    cases = grasps.baseline_grasps() + ([] if args.quick else grasps.larger_grasps())
    external = [] if args.no_external else ["dd", "lrs"]
    if "dd" in external and not ensure_cgal():
        print("CGAL dD column left out: compilation failed", file=sys.stderr)
        external.remove("dd")
    tmp = tempfile.TemporaryDirectory(prefix="tgq-bench-")
    results = []
    for name, d in cases:
        path = os.path.join(tmp.name, "grasp.json")
        with open(path, "w") as f:
            json.dump(d, f)
        g = tgq.read_grasp(path)
        vertices = [c["object_vertices"] for c in tgq.quality(g).contacts]
        n_points = math.prod(len(tgq.contact_wrenches(g, i)) for i in range(len(vertices)))
        row = {"name": name, "vertices": vertices, "points": n_points}
        print(f"[{time.strftime('%H:%M:%S')}] {name}: {len(vertices)} contacts, {n_points:.3g} sum points",
              file=sys.stderr, flush=True)
        for tool in TGQ_TOOLS:
            reps = max(20, args.repeats) if tool == "float" else args.repeats
            row[tool] = run_tgq_tool(tool, path, reps, cap, args.memory_limit)
        tools = ["qhull"] + external
        if n_points > args.max_points:
            for tool in tools:
                row[tool] = Cell(f"skipped ({n_points:.2g} points)")
        else:
            row["qhull"] = run_tgq_tool("qhull", path, args.repeats, cap, args.memory_limit)
            if external:
                pts = explicit_sum([tgq.contact_wrenches(g, i) for i in range(len(vertices))])
                if "dd" in external:
                    bin_path = os.path.join(tmp.name, "points.bin")
                    write_binary_points(pts, bin_path)
                    row["dd"] = run_dd(bin_path, cap, args.memory_limit)
                    os.remove(bin_path)
                if "lrs" in external:
                    lrs_path = os.path.join(tmp.name, "points.ext")
                    write_lrs_input(pts, lrs_path)
                    row["lrs"] = run_lrs(lrs_path, cap, args.memory_limit)
                    os.remove(lrs_path)
                del pts
        results.append(row)
    idle = run_tgq_tool("idle", path, 1, cap, args.memory_limit)
    print_tables(results, ["qhull"] + external, cap, args, idle)


def print_tables(results, ext_tools, cap, args, idle):
    labels = {"float": "tgq float", "certified": "certified", "exact": "exact", "full": "full enum",
              "qhull": "Qhull", "dd": "CGAL dD", "lrs": "lrs"}
    tools = list(TGQ_TOOLS) + ext_tools
    name_w = max(len(r["name"]) for r in results) + 2
    print(f"Times: median seconds; (r x) = time / Qhull's time in this run; cap {cap:g} s per tool, "
          f"memory limit {args.memory_limit} MB; Qhull/dD/lrs skipped above {args.max_points:.0e} sum points.")
    head = f"{'grasp':<{name_w}}{'object vertices':<22}{'sum pts':>9}{'quality (N)':>13}"
    head += "".join(f"{labels[t]:>{18 if t != 'float' else 10}}" for t in tools) + f"{'Qhull/tgq':>11}"
    print(head)
    for r in results:
        verts = ",".join(str(v) for v in r["vertices"])
        q = r["float"].quality if r["float"].status == "ok" else float("nan")
        line = f"{r['name']:<{name_w}}{verts:<22}{r['points']:>9.3g}{q:>13.6f}"
        for t in tools:
            ref = r["qhull"] if t not in ("float", "qhull") else None
            line += f"{fmt_time(r[t], ref):>{18 if t != 'float' else 10}}"
        qh = r["qhull"]
        line += f"{(qh.seconds / r['float'].seconds):>10.0f}x" if qh.status == "ok" and r["float"].status == "ok" \
            else f"{'-':>11}"
        print(line)
    print()
    print(f"Peak RSS (MB) of each tool's own process (VmHWM, or wait4's ru_maxrss for dD/lrs); an idle "
          f"Python child with tgq imported peaks at {idle.peak_mb:.0f} MB; * = the run did not finish.")
    print(f"{'grasp':<{name_w}}" + "".join(f"{labels[t]:>12}" for t in tools))
    for r in results:
        print(f"{r['name']:<{name_w}}" + "".join(f"{fmt_mb(r[t]):>12}" for t in tools))
    print()
    print(f"Qualities (N) where the tool finished; agreement = max relative difference to tgq exact "
          f"(else tgq float); flagged above {AGREEMENT:g}.")
    print(f"{'grasp':<{name_w}}" + "".join(f"{labels[t]:>19}" for t in tools) + "  agreement")
    problems = []
    for r in results:
        ref = r["exact"] if r["exact"].status == "ok" else r["float"]
        line, worst = f"{r['name']:<{name_w}}", 0.0
        for t in tools:
            c = r[t]
            if c.status == "ok" and c.quality is not None:
                line += f"{c.quality:>19.12g}"
                if ref.status == "ok":
                    rel = abs(c.quality - ref.quality) / max(abs(ref.quality), 1e-300)
                    worst = max(worst, rel)
                    if rel > AGREEMENT:
                        problems.append(f"{r['name']}: {labels[t]} {c.quality!r} vs {ref.quality!r}")
            else:
                line += f"{(c.status if not c.status.startswith('skipped') else 'skipped'):>19.19}"
        print(line + f"  {worst:.1e}" + ("  MISMATCH" if worst > AGREEMENT else ""))
    print()
    for r in results:
        notes = []
        for t in tools:
            c = r[t]
            if c.status.startswith("skipped") and t == "qhull":
                notes.append(f"Qhull, CGAL dD and lrs {c.status}")
            elif c.status.startswith("error"):
                notes.append(f"{labels[t]} {c.status}")
            elif c.note:
                notes.append(f"{labels[t]}: {c.note}")
        if notes:
            print(f"  {r['name']}: " + "; ".join(notes))
    for p in problems:
        print("  DISAGREEMENT " + p)
    import grasps

    for r in results:
        if r["name"] == grasps.MEMORY_DEMO:
            c = r["float"]
            print()
            print(f"Memory demo: {len(r['vertices'])} contacts x {max(r['vertices'])} object vertices, "
                  f"{r['points']:.2g} points in the explicit sum (Qhull/dD/lrs not attempted): tgq float "
                  f"{fmt_time(c)} median, peak RSS {fmt_mb(c)} MB (idle child {idle.peak_mb:.0f} MB), "
                  f"quality {c.quality if c.status == 'ok' else c.status}.")


if __name__ == "__main__":
    main()
