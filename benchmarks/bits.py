"""Float answers of two tgq packages on the same Monte Carlo designs, compared bit for bit.

A change to the float path either keeps every answer's bits or moves them; this says which,
and by how much. Per paper case, the first --designs Monte Carlo designs
(tgq.paper.montecarlo.sample_designs, seeds 0..N-1) are evaluated by tgq.quality(g) in one
subprocess per package (the one on PYTHONPATH, `new`, and the one in the directory given with
--old), and the table gives:

- `identical`: designs whose float quality is the same double in both;
- `max rel diff`: the largest |q_new - q_old| / |q_old| over the designs;
- `vertex counts differ`: designs where any contact's fingertip or object force set has
  another vertex count.

    cd /tmp && PYTHONPATH=<dir holding tgq> python3 -P benchmarks/bits.py --old /tmp/tgq_old [--designs 400]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve()
CASES = (("2N", 2), ("2N", 3), ("N+1", 2), ("N+1", 3))


def child(n: int) -> None:
    import tgq
    import tgq.paper
    from tgq.paper import montecarlo

    out = {}
    for design, fingers in CASES:
        names = tgq.paper.parameter_names(design)
        rows = []
        for p in montecarlo.sample_designs(design, fingers, range(n)):
            g = tgq.parse_grasp(json.dumps(tgq.paper.grasp_dict(design, fingers, dict(zip(names, p.tolist())))),
                                "json")
            r = tgq.quality(g)
            rows.append([r.value, [[c["fingertip_vertices"], c["object_vertices"]] for c in r.contacts]])
        out[f"{design}/{fingers}"] = rows
    json.dump(out, sys.stdout)


def answers(pkg_dir: Path, n: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(pkg_dir), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    r = subprocess.run([sys.executable, "-P", str(HERE), "--child", str(n)], env=env, capture_output=True,
                       text=True, cwd="/")
    if r.returncode != 0:
        raise SystemExit(f"child for {pkg_dir} failed:\n{r.stderr[-2000:]}")
    return json.loads(r.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, help="directory holding the old tgq package")
    ap.add_argument("--designs", type=int, default=400, help="Monte Carlo designs per case")
    ap.add_argument("--child", type=int, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child is not None:
        child(a.child)
        return
    new_dir = next((p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p), None)
    if new_dir is None or a.old is None:
        raise SystemExit("set PYTHONPATH to the directory holding the new tgq package and give --old DIR")
    new, old = answers(Path(new_dir), a.designs), answers(a.old, a.designs)
    print(f"Float tgq.quality, new ({new_dir}) against old ({a.old}), first {a.designs} Monte Carlo designs per case")
    head = f"{'case':>6} {'designs':>8} {'identical':>10} {'max rel diff':>13} {'vertex counts differ':>21}"
    print(head)
    print("-" * len(head))
    for key in new:
        pairs = list(zip(new[key], old[key]))
        same = sum(qn == qo for (qn, _), (qo, _) in pairs)
        rel = max((abs(qn - qo) / abs(qo) if qo else abs(qn) for (qn, _), (qo, _) in pairs), default=0.0)
        counts = sum(vn != vo for (_, vn), (_, vo) in pairs)
        print(f"{key:>6} {len(pairs):>8} {same:>10} {rel:>13.2e} {counts:>21}")


if __name__ == "__main__":
    main()
