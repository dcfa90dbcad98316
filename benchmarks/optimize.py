"""tgq optimize against the Monte Carlo study, per paper case (issue 13).

For each case: the best of N Monte Carlo designs (the paper's protocol, uniform in the
[0.8, 1.2] x baseline box; tgq.paper.montecarlo.run_study), and `tgq.optimize` in the same box
with at most 2,000 quality evaluations; then N+1 (two and three fingers) optimised under
the 2N tension budget (each finger's maximal tensions sum to at most 1000 N), beside the
2N baseline: the paper's question whether fewer tendons can match 2N. Both run in this
process's machine, one after the other, so their seconds compare.

    cd /tmp && PYTHONPATH=<dir holding tgq> python3 -P benchmarks/optimize.py [--mc 10000] [--workers 2]
"""
import argparse
import time

import numpy as np

import tgq
import tgq.paper as paper
from tgq.paper.montecarlo import run_study
from tgq.optimize import optimize


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mc", type=int, default=10000, help="Monte Carlo designs per case (default 10000)")
    ap.add_argument("--evaluations", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cases", nargs="+", default=["N+1/2", "2N/2", "N+1/3", "2N/3"])
    args = ap.parse_args()
    print("| case | MC designs | MC best (N) | MC s | optimized (N) | evaluations | gradients | s | "
          "locally optimal | active bounds |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for case in args.cases:
        design, fingers = case.split("/")
        fingers = int(fingers)
        t = time.perf_counter()
        mc = run_study(design, fingers, n=args.mc, workers=args.workers, progress=False)
        mc_s = time.perf_counter() - t
        r = optimize(paper.PaperDesign(design, fingers), evaluations=args.evaluations, workers=args.workers,
                     progress=False)
        print(f"| {case} | {args.mc} | {np.nanmax(mc.quality):.4f} | {mc_s:.1f} | {r.quality:.4f} | "
              f"{r.evaluations} | {r.gradients} | {r.seconds:.1f} | {'yes' if r.locally_optimal else 'no'} | "
              f"{len(r.active_bounds)} of {len(r.names)} |", flush=True)
    print()
    print("| N+1 under the 2N budget (sum of max tensions <= 1000 N) | 2N baseline (N) | optimized N+1 (N) | "
          "evaluations | s | locally optimal |")
    print("|---|---|---|---|---|---|")
    for fingers in (2, 3):
        q2n = tgq.quality(paper.baseline("2N", fingers)).value
        r = optimize(paper.PaperDesign("N+1", fingers, budget=1000.0), evaluations=args.evaluations,
                     workers=args.workers, progress=False)
        print(f"| N+1/{fingers} | {q2n:.4f} | {r.quality:.4f} | {r.evaluations} | {r.seconds:.1f} | "
              f"{'yes' if r.locally_optimal else 'no: ' + ', '.join(r.improving_directions)} |", flush=True)


if __name__ == "__main__":
    main()
