"""Instructions inside tgq.quality, another tgq (--old) next to this one, counted by callgrind.

Wall times on a machine shared with other builds move by 2x from one minute to the next;
callgrind's instruction counts do not depend on the load, so they give before/after ratios
that one run can be trusted with. Each contender runs under
`valgrind --tool=callgrind --toggle-collect='tgq::quality(*'` (only instructions executed
inside tgq.quality count: no imports, no grasp parsing), one after the other:

- `float`: tgq.quality(g) of the first N Monte Carlo designs of each paper case
  (tgq.paper.montecarlo.sample_designs, seeds 0..N-1), grasps parsed before counting;
- `exact`: tgq.quality(b, exact=True) of the four paper baselines;
- `late` (with --store, a `tgq paper` output's optimize.sqlite): tgq.quality(g) of the designs
  that the case's optimisation evaluated from its 1000th on (the first N of them), where the
  search has closed in on its optimum and many facets nearly tie.

Columns: instructions per design (float) or per baseline (exact), in millions, for `old`
(the tgq package in the directory given with --old, e.g. a copy of main's `tgq/` with
main's `_core*.so`) and `new` (the one on PYTHONPATH), and old / new.

    cd /tmp && PYTHONPATH=<dir holding tgq> python3 -P benchmarks/instructions.py --old /tmp/tgq_old [--designs 10]
        [--store paper-results/optimize.sqlite]
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve()
CASES = (("2N", 2), ("2N", 3), ("N+1", 2), ("N+1", 3))


#: the first evaluation of an optimisation that the `late` route counts
LATE_FROM = 1000


def late_grasps(store, design, fingers, n):
    """The grasps of evaluations LATE_FROM .. LATE_FROM + n - 1 of the paper optimisation of
    (design, fingers) in the study store ``store`` (empty when it has no such study)."""
    import tgq.paper
    from tgq.store import StudyStore

    space = tgq.paper.PaperDesign(design, fingers)
    with StudyStore(store) as db:
        study = db.get_study(f"optimize {space.label}")
        rows = [] if study is None else [r for r in db.results(study) if LATE_FROM <= r.index < LATE_FROM + n]
    return [space.grasp(np.array(r.params, dtype=float)) for r in sorted(rows, key=lambda r: r.index)]


def child(what, design, fingers, n, store=None):
    import tgq
    import tgq.paper
    from tgq.paper import montecarlo

    if what == "late":
        grasps = late_grasps(store, design, fingers, n)
        if len(grasps) < n:
            raise SystemExit(f"--store: {store} holds {len(grasps)} evaluations of the {design}/{fingers} "
                             f"optimisation from the {LATE_FROM}th on, expected {n}")
        for g in grasps:
            tgq.quality(g)
    elif what == "float":
        names = tgq.paper.parameter_names(design)
        params = montecarlo.sample_designs(design, fingers, range(n))
        grasps = [tgq.parse_grasp(json.dumps(tgq.paper.grasp_dict(design, fingers, dict(zip(names, p.tolist())))),
                                  "json") for p in params]
        for g in grasps:
            tgq.quality(g)
    else:
        tgq.quality(tgq.paper.baseline(design, fingers), exact=True)


def count(pkg_dir, what, design, fingers, n, store=None):
    env = dict(os.environ, PYTHONPATH=str(pkg_dir), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cg.out"
        cmd = ["valgrind", "--tool=callgrind", "--toggle-collect=tgq::quality(*", f"--callgrind-out-file={out}",
               sys.executable, "-P", str(HERE), "--child", what, design, str(fingers), str(n)]
        if store is not None:
            cmd += ["--store", str(Path(store).resolve())]
        r = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=tmp)
        if r.returncode != 0:
            raise SystemExit(f"callgrind child failed ({what} {design} {fingers}):\n{r.stderr[-2000:]}")
        m = re.search(r"I\s+refs:\s+([\d,]+)", r.stderr)
        if not m:
            raise SystemExit("no instruction count in callgrind's output")
        return int(m.group(1).replace(",", ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, required=False, help="directory holding the old tgq package")
    ap.add_argument("--designs", type=int, default=10, help="Monte Carlo designs per case (float)")
    ap.add_argument("--store", type=Path, help="a tgq paper output's optimize.sqlite: adds the late route")
    ap.add_argument("--child", nargs=4)
    a = ap.parse_args()
    if a.child:
        what, design, fingers, n = a.child
        child(what, design, int(fingers), int(n), a.store)
        return
    if a.store is not None and not a.store.is_file():
        raise SystemExit(f"--store: expected a study store file (optimize.sqlite of a tgq paper run), got {a.store}")
    new_dir = next((p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p), None)
    if new_dir is None:
        raise SystemExit("set PYTHONPATH to the directory holding the new tgq package")
    contenders = [("new", Path(new_dir))] + ([("old", a.old)] if a.old else [])
    print(f"Instructions inside tgq.quality (callgrind), millions: float per design (mean of {a.designs} "
          "Monte Carlo designs), exact per baseline" + (
              f", late per design (mean of {a.designs} optimisation evaluations from the {LATE_FROM}th on)"
              if a.store else ""))
    head = f"{'case':>8} {'route':>6}" + "".join(f" {name:>9}" for name, _ in contenders) + (
        "  old/new" if a.old else "")
    print(head)
    print("-" * len(head))
    for design, fingers in CASES:
        routes = [("float", a.designs), ("exact", 1)] + ([("late", a.designs)] if a.store else [])
        for what, n in routes:
            counts = {name: count(d, what, design, fingers, n, a.store if what == "late" else None) / n / 1e6
                      for name, d in contenders}
            row = f"{design + ' ' + str(fingers) + 'f':>8} {what:>6}" + "".join(
                f" {counts[name]:9.2f}" for name, _ in contenders)
            if a.old:
                row += f"  {counts['old'] / counts['new']:7.2f}x"
            print(row, flush=True)


if __name__ == "__main__":
    main()
