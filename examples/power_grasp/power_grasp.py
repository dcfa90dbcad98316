"""The quality of a whole-hand power grasp (tgq-grasp/2): power_grasp.json beside this script.

Two fingers and a thumb hang from a 2-joint wrist; each touches the object with its proximal,
middle and distal phalanx (9 contacts, 8-edge friction pyramids). Besides the fingers' own
tendons, four tendons are shared: a deep and a superficial flexor and an extensor that cross
both fingers and the wrist, and a thumb flexor that crosses the wrist. Its wrench set is no
Minkowski sum of per-contact sets, so tgq computes it by the LP route: one linear program over
all contacts and tendons per support query.

    python examples/power_grasp/power_grasp.py [--exact]   # --exact: about 40 s on a loaded 2-core machine
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import tgq

HERE = Path(__file__).resolve().parent


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exact", action="store_true", help="also the certified rational q^2")
    args = ap.parse_args()

    g = tgq.read_grasp(HERE / "power_grasp.json")
    print(f"{len(g.fingers)} fingers, {len(g.contacts)} contacts, {len(g.tendons)} shared tendons, "
          f"Minkowski-shaped: {g.is_minkowski()}")
    t0 = time.perf_counter()
    r = tgq.quality(g)
    ms = 1e3 * (time.perf_counter() - t0)
    print(f"quality {r.quality:.6g} N (route {r.route}, force closure {r.force_closure}, "
          f"bounded {r.bounded}, {r.support_queries} support programs, {ms:.1f} ms)")
    if r.binding_normal is not None:
        print("binding facet normal", [round(float(x), 4) for x in r.binding_normal])
    if args.exact:
        t0 = time.perf_counter()
        e = tgq.quality(g, certified=True)
        ms = 1e3 * (time.perf_counter() - t0)
        q2 = e.quality_squared_exact
        print(f"certified: q^2 = a rational of {q2.numerator.bit_length()}/{q2.denominator.bit_length()} "
              f"bits, q = {e.quality:.15g} N, float answer {e.certificate} ({ms:.0f} ms)")


if __name__ == "__main__":
    main()
