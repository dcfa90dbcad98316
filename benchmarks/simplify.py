"""Quality and time of tgq.quality with and without object-set simplification.

For each of the paper's four baselines, run side by side in one process:
unsimplified, simplified to k vertices (QSlim-style quadric edge collapse),
and simplified conservatively (contained in the original sets, so a lower
bound). Prints the quality, the relative error against the unsimplified
value and the median time of tgq.quality. The paper reports under 2 % error
at k = 12.

    python benchmarks/simplify.py [--k 12] [--repeats 20] [--exact]
"""
from __future__ import annotations

import argparse

from timing import median_time

import tgq
import tgq.paper as paper



def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--k", type=int, default=12)
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--exact", action="store_true", help="time exact arithmetic instead of float (slow)")
    args = ap.parse_args(argv)
    reps = 1 if args.exact else args.repeats
    variants = (("full", {}), ("simplified", {"simplify": args.k}),
                ("conservative", {"simplify": args.k, "conservative": True}))
    print(f"{'exact' if args.exact else 'float'} arithmetic, k = {args.k}, median of {reps}")
    print(f"{'grasp':<15}{'object verts':>13}{'variant':>14}{'q (N)':>11}{'rel err':>10}{'time (ms)':>11}{'speed-up':>10}")
    for design in paper.DESIGNS:
        for fingers in paper.FINGER_COUNTS:
            g = paper.baseline(design, fingers)
            base_q = base_t = None
            for name, kw in variants:
                t, r = median_time(lambda: tgq.quality(g, exact=args.exact, **kw), reps)
                if base_q is None:
                    base_q, base_t = r.value, t
                verts = "/".join(str(c["object_vertices"]) for c in r.contacts)
                label = f"{design} {fingers}-finger" if name == "full" else ""
                print(f"{label:<15}{verts:>13}{name:>14}{r.value:>11.5f}{(r.value - base_q) / base_q:>+10.2%}"
                      f"{1e3 * t:>11.2f}{base_t / t:>9.2f}x")


if __name__ == "__main__":
    main()
