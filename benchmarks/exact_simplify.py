"""Exact quality with and without object-set simplification, per Monte Carlo design.

Simplified object sets are not the exact sets' float images, so the exact path's certificate of
the float answer is the whole difference between a fast exact quality and the exact search.
For the first --designs Monte Carlo designs of a case (tgq.paper.montecarlo.sample_designs,
seeds 0..N-1), run side by side in one process: tgq.quality(g, exact=True) and
tgq.quality(g, exact=True, simplify=K), each the median of --repeats calls. Prints, per
design, both medians, their ratio and the simplified run's exact_route, then the median of
each column, the largest ratio and how many designs went to the exact search.

    python3 benchmarks/exact_simplify.py [--case N+1/2] [--designs 40] [--k 12] [--repeats 3]
"""
from __future__ import annotations

import argparse
import json
import statistics

from timing import median_time

import tgq
import tgq.paper
from tgq.paper import montecarlo


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="N+1/2", help="design/fingers, e.g. N+1/2")
    ap.add_argument("--designs", type=int, default=40)
    ap.add_argument("--k", type=int, default=12)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quiet", action="store_true", help="only the summary")
    a = ap.parse_args(argv)
    design, fingers = a.case.split("/")
    fingers = int(fingers)
    names = tgq.paper.parameter_names(design)
    print(f"{a.case}, exact arithmetic, k = {a.k}, median of {a.repeats} per design")
    head = f"{'design':>6} {'full (ms)':>10} {'k=%d (ms)' % a.k:>10} {'ratio':>7} {'route':>12}"
    if not a.quiet:
        print(head)
        print("-" * len(head))
    full_t, simp_t, ratios, routes = [], [], [], []
    for seed, p in enumerate(montecarlo.sample_designs(design, fingers, range(a.designs))):
        g = tgq.parse_grasp(json.dumps(tgq.paper.grasp_dict(design, fingers, dict(zip(names, p.tolist())))), "json")
        tf, _ = median_time(lambda: tgq.quality(g, exact=True), a.repeats)
        ts, r = median_time(lambda: tgq.quality(g, exact=True, simplify=a.k), a.repeats)
        full_t.append(tf)
        simp_t.append(ts)
        ratios.append(ts / tf)
        routes.append(r.exact_route)
        if not a.quiet:
            print(f"{seed:>6} {1e3 * tf:>10.2f} {1e3 * ts:>10.2f} {ts / tf:>7.2f} {r.exact_route:>12}")
    print(f"median: full {1e3 * statistics.median(full_t):.2f} ms, k={a.k} {1e3 * statistics.median(simp_t):.2f} ms, "
          f"ratio {statistics.median(ratios):.2f}; largest ratio {max(ratios):.2f} (design {ratios.index(max(ratios))}); "
          f"designs above 3x: {sum(x > 3 for x in ratios)} of {len(ratios)}; "
          f"exact search: {routes.count('search')}")


if __name__ == "__main__":
    main()
