"""Batch evaluation: parameters to quality, design by design next to tgq.batch, in one run.

Per paper case, the first --designs Monte Carlo designs (tgq.paper.montecarlo.sample_designs):

- `per design`: one design at a time: sample_design (the dict), then TgqEvaluator's
  grasp_dict -> json -> parse_grasp -> tgq.quality, one after the other;
- `batch 1t`: PaperFamily(design, fingers).quality_many(P, threads=1) on the parameter
  matrix: base placement for all rows, then the core's rows on one thread;
- `batch`: the same on every core (the machine's throughput; the ratio to `batch 1t` is the
  parallel speed-up, not a per-design cost).

Wall time of the whole call divided by the designs (ms per design), median and p95 of the
per-row times the core reports (ms), over --repeats repeats (median of the repeats' totals).
Answers are checked equal (bit for bit) between the routes before anything is printed.

With --study N, a second table: tgq.paper.montecarlo.run_study of N designs per case on every core
(fresh temporary store), the per-design route (a process pool calling the evaluator design by
design) next to the batch route (chunks on threads in this process): wall seconds,
and the two studies' qualities compared bit for bit.

    cd /tmp && PYTHONPATH=<dir holding tgq> python3 -P benchmarks/batch.py [--designs 200]
"""
from __future__ import annotations

import argparse
import os
import statistics
import time


CASES = (("2N", 2), ("2N", 3), ("N+1", 2), ("N+1", 3))


def _p95(xs):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(0.95 * (len(xs) - 1))))]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--designs", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--study", type=int, default=0, help="designs per case of the run_study table (0: none)")
    args = ap.parse_args()

    import tgq
    from tgq.paper import montecarlo as mc
    from tgq.paper.family import PaperFamily

    cores = os.cpu_count()
    print(f"designs per case {args.designs}, repeats {args.repeats}, cores {cores}, "
          f"load {os.getloadavg()[0]:.1f}")
    print(f"{'case':<7} {'route':<11} {'ms/design':>10} {'row median':>11} {'row p95':>8} {'vs per design':>14}")
    for design, fingers in CASES:
        idx = list(range(args.designs))
        ev = mc.TgqEvaluator(design, fingers)

        def per_design():
            out, secs = [], []
            for i in idx:
                t = time.perf_counter()
                p = mc.sample_design(design, fingers, i)
                out.append(ev(p)[0])
                secs.append(time.perf_counter() - t)
            return out, secs

        fam = PaperFamily(design, fingers)

        def batched(threads):
            def run():
                P = mc.sample_designs(design, fingers, idx)
                r = fam.quality_many(P, threads=threads)
                return r.value.tolist(), r.seconds.tolist()
            return run

        routes = [("per design", per_design), ("batch 1t", batched(1)), ("batch", batched(None))]
        totals = {k: [] for k, _ in routes}
        rows = {}
        answers = {}
        for _ in range(args.repeats):
            for name, fn in routes:
                t = time.perf_counter()
                values, secs = fn()
                totals[name].append(time.perf_counter() - t)
                rows[name] = secs
                answers[name] = values
        ref = answers["per design"]
        for name, values in answers.items():
            if values != ref:
                raise SystemExit(f"{design}/{fingers}: {name} answers differ from the per-design route")
        base = statistics.median(totals["per design"])
        for name, _ in routes:
            tot = statistics.median(totals[name])
            r = rows[name]
            print(f"{design + '/' + str(fingers):<7} {name:<11} {1e3 * tot / len(idx):>10.3f} "
                  f"{1e3 * statistics.median(r):>11.3f} {1e3 * _p95(r):>8.3f} {base / tot:>13.2f}x")
    if args.study:
        _study(args.study)
    del tgq


class PerDesign:
    """The paper's evaluator without evaluate_many: the study's old, design-by-design route."""

    def __init__(self, design, fingers):
        from tgq.paper import montecarlo as mc

        self.inner = mc.TgqEvaluator(design, fingers)
        self.settings = self.inner.settings

    def __call__(self, params):
        return self.inner(params)


def _study(n):
    from tgq.paper import montecarlo as mc

    print(f"\nrun_study, {n} designs per case, workers {os.cpu_count()}, load {os.getloadavg()[0]:.1f}")
    print(f"{'case':<7} {'per design s':>12} {'batch s':>8} {'ratio':>6}  same bits")
    for design, fingers in CASES:
        t = time.perf_counter()
        old = mc.run_study(design, fingers, n=n, progress=False, evaluate=PerDesign(design, fingers))
        t_old = time.perf_counter() - t
        t = time.perf_counter()
        new = mc.run_study(design, fingers, n=n, progress=False)
        t_new = time.perf_counter() - t
        same = old.quality.tolist() == new.quality.tolist() and old.errors == new.errors
        print(f"{design + '/' + str(fingers):<7} {t_old:>12.2f} {t_new:>8.2f} {t_old / t_new:>5.2f}x  {same}")


if __name__ == "__main__":
    main()
