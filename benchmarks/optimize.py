"""tgq optimize against the Monte Carlo study, per paper case, optionally another tgq (--old) next to this one.

For each case: the best of N Monte Carlo designs (the paper's protocol, uniform in the
[0.8, 1.2] x baseline box; tgq.paper.montecarlo.run_study), and `tgq.optimize` in the same box
with at most 2,000 quality evaluations; then N+1 (two and three fingers) optimised under
the 2N tension budget (each finger's maximal tensions sum to at most 1000 N), beside the
2N baseline: the paper's question whether fewer tendons can match 2N. Both run in this
process's machine, one after the other, so their seconds compare.

With ``--old DIR`` (a directory holding another tgq package) every case runs twice, each in
its own subprocess, old and new one after the other (so both see the same load), and the
tables get one row per version. ``deriv ms`` is the median over the optimisation's
derivative points of the time ``tgq.optimize`` spends on one (the one-sided derivatives of
every parameter).

    cd /tmp && PYTHONPATH=<dir holding tgq> python3 -P benchmarks/optimize.py [--mc 10000] [--workers 2] [--old DIR]
"""
import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve()


def run_case(case, budget, mc, evaluations, workers):
    """One optimisation (and, without a budget, its Monte Carlo study) in this process."""
    import numpy as np

    import tgq
    import tgq.optimize as opt
    import tgq.paper as paper
    from tgq.paper.montecarlo import run_study

    design, fingers = case.split("/")
    fingers = int(fingers)
    row = {"case": case}
    if budget is None:
        t = time.perf_counter()
        study = run_study(design, fingers, n=mc, workers=workers, progress=False)
        row.update(mc_best=float(np.nanmax(study.quality)), mc_s=time.perf_counter() - t)
    else:
        row["baseline_2N"] = tgq.quality(paper.baseline("2N", fingers)).value
    # The derivative points' times, from the function optimize calls for each one.
    points = []
    one_sided = opt._one_sided

    def timed(space, x):
        t = time.perf_counter()
        try:
            return one_sided(space, x)
        finally:
            points.append(time.perf_counter() - t)

    opt._one_sided = timed
    try:
        r = opt.optimize(paper.PaperDesign(design, fingers, budget=budget), evaluations=evaluations,
                         workers=workers, progress=False)
    finally:
        opt._one_sided = one_sided
    row.update(quality=r.quality, evaluations=r.evaluations, gradients=r.gradients, seconds=r.seconds,
               deriv_ms=1e3 * float(np.median(points)) if points else None,
               locally_optimal=r.locally_optimal, improving=r.improving_directions,
               active=f"{len(r.active_bounds)} of {len(r.names)}")
    return row


def run_child(path, case, budget, args):
    env = dict(os.environ)
    if path is not None:
        env["PYTHONPATH"] = str(path)
    cmd = [sys.executable, "-P", str(HERE), "--child", case, "--budget", str(budget), "--mc", str(args.mc),
           "--evaluations", str(args.evaluations), "--workers", str(args.workers)]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        sys.stderr.write(p.stderr[-3000:])
        raise SystemExit(f"{case}: the child failed")
    return json.loads(p.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mc", type=int, default=10000, help="Monte Carlo designs per case (default 10000)")
    ap.add_argument("--evaluations", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cases", nargs="+", default=["N+1/2", "2N/2", "N+1/3", "2N/3"])
    ap.add_argument("--old", type=Path, help="directory holding the old tgq package (runs both)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--budget", default="None", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        budget = None if args.budget == "None" else float(args.budget)
        print(json.dumps(run_case(args.child, budget, args.mc, args.evaluations, args.workers)))
        return
    versions = [("old", args.old), ("new", os.environ.get("PYTHONPATH"))] if args.old else [("", None)]

    def rows(case, budget):
        for name, path in versions:
            if path is None and not name:
                yield name, run_case(case, budget, args.mc, args.evaluations, args.workers)
            else:
                yield name, run_child(path, case, budget, args)

    tag = "| version " if args.old else ""
    print(f"| case {tag}| MC designs | MC best (N) | MC s | optimized (N) | evaluations | gradients | deriv ms | s | "
          "locally optimal | active bounds |")
    print("|---" * (11 + bool(args.old)) + "|")
    for case in args.cases:
        for name, r in rows(case, None):
            v = f"| {name} " if args.old else ""
            print(f"| {case} {v}| {args.mc} | {r['mc_best']:.4f} | {r['mc_s']:.1f} | {r['quality']:.4f} | "
                  f"{r['evaluations']} | {r['gradients']} | {r['deriv_ms']:.1f} | {r['seconds']:.1f} | "
                  f"{'yes' if r['locally_optimal'] else 'no'} | {r['active']} |", flush=True)
    print()
    print(f"| N+1 under the 2N budget (sum of max tensions <= 1000 N) {tag}| 2N baseline (N) | optimized N+1 (N) | "
          "evaluations | gradients | deriv ms | s | locally optimal |")
    print("|---" * (8 + bool(args.old)) + "|")
    for fingers in (2, 3):
        for name, r in rows(f"N+1/{fingers}", 1000.0):
            v = f"| {name} " if args.old else ""
            print(f"| N+1/{fingers} {v}| {r['baseline_2N']:.4f} | {r['quality']:.4f} | {r['evaluations']} | "
                  f"{r['gradients']} | {r['deriv_ms']:.1f} | {r['seconds']:.1f} | "
                  f"{'yes' if r['locally_optimal'] else 'no: ' + ', '.join(r['improving'])} |", flush=True)


if __name__ == "__main__":
    main()
