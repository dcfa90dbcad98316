"""Time of tgq.quality next to scipy's Qhull on the explicit Minkowski sum.

For each of the paper's four unsimplified baselines, run side by side in one
process: tgq float quality from the grasp object (fingertip force sets
included), tgq's full facet enumeration (grasp_wrench_set), optionally tgq
exact and certified, and scipy's ConvexHull (options "Qx Q12") over the
explicit sum of the contacts' wrench sets. Prints medians over repeats and
the Qhull/tgq ratio measured in the same run.

    python benchmarks/quality.py [--repeats 5] [--exact]
"""
from __future__ import annotations

import argparse

import numpy as np
from scipy.spatial import ConvexHull

from timing import median_time

import tgq
import tgq.paper as paper


def explicit_sum(sets):
    total = sets[0]
    for s in sets[1:]:
        total = (total[:, None, :] + s[None, :, :]).reshape(-1, 6)
    return total


def qhull_quality(grasp):
    sets = [tgq.contact_wrenches(grasp, i) for i in range(len(grasp.contacts))]
    hull = ConvexHull(explicit_sum(sets), qhull_options="Qx Q12")
    return max(0.0, float(np.min(-hull.equations[:, -1])))



def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--exact", action="store_true", help="also time exact arithmetic (slow)")
    args = ap.parse_args(argv)
    rows = []
    for design in paper.DESIGNS:
        for fingers in paper.FINGER_COUNTS:
            g = paper.baseline(design, fingers)
            tf, qf = median_time(lambda: tgq.quality(g).value, max(args.repeats, 20))
            tq, qq = median_time(lambda: qhull_quality(g), args.repeats)
            tw, qw = median_time(lambda: tgq.grasp_wrench_set(g).quality, 1)
            nan = (float("nan"), float("nan"))
            te, qe = median_time(lambda: tgq.quality(g, exact=True).value, 1) if args.exact else nan
            tc, qc = median_time(lambda: tgq.quality(g, certified=True).value, 1) if args.exact else nan
            rows.append((f"{design} {fingers}-finger", qf, qq, abs(qf - qq) / qq, tf, tw, te, tc, tq, tq / tf))
    print(f"{'grasp':<16}{'tgq q (N)':>12}{'Qhull q':>12}{'rel diff':>10}{'tgq float':>12}{'tgq full':>10}"
          f"{'tgq exact':>11}{'certified':>11}{'Qhull':>9}{'Qhull/tgq':>11}")
    for name, qf, qq, rel, tf, tw, te, tc, tq, ratio in rows:
        print(f"{name:<16}{qf:>12.6f}{qq:>12.6f}{rel:>10.1e}{tf * 1e3:>10.2f}ms{tw:>9.2f}s{te:>10.2f}s{tc:>10.2f}s"
              f"{tq:>8.2f}s{ratio:>10.0f}x")
    import resource

    print(f"peak RSS of this process: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024} MB")


if __name__ == "__main__":
    main()
