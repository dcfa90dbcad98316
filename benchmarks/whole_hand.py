"""Whole-hand grasps (tgq-grasp/2) through the LP route, side by side in one run:

- `power 9c`: examples/power_grasp/power_grasp.json, a three-finger power grasp with 3 contacts
  per finger (9 contacts, 8-edge pyramids), 4 shared tendons and a 2-joint wrist; float and
  exact (targets: float median <= 20 ms, exact <= 1 s);
- `five 15c`: a five-finger grasp built here, 3 contacts per finger (15), 40 tendons (28
  private, 12 shared across a finger and the wrist), float (target <= 100 ms);
- the paper's four baselines, float, through route="lp" next to their sum route (target: the
  LP within 10x of the sum).

Wall time of tgq.quality per call (ms), median over --repeats calls; answers are printed with
the times (the baselines' two routes are checked to agree to 1e-12 relative first).

    cd /tmp && PYTHONPATH=<dir holding tgq> python3 -P benchmarks/whole_hand.py [--repeats 15]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import time
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "power_grasp" / "power_grasp.json"


def five_finger_grasp():
    """Five 4-joint fingers on a 2-joint wrist, 3 contacts each (proximal, middle, tip), tendons:
    5 private per finger (the paper's N+1 routing), 3 private at the wrist, and per long finger
    a superficial flexor, a deep flexor and an extensor crossing that finger and the wrist."""
    import numpy as np

    import tgq
    from tgq.paper.baselines import routing_pattern

    sig = routing_pattern("N+1")
    dh = [[0.0, math.pi / 2, 0, 0], [0.045, 0, 0, 0], [0.03, 0, 0, 0], [0.025, 0, 0, 0]]
    wrist = {"name": "wrist", "base": np.eye(4).tolist(), "dh": [[0.0, -math.pi / 2, 0, math.pi / 2], [0.05, 0, 0, 0]],
             "posture": [0.05, -0.05], "moment_arms": [[0.015, -0.015, 0.004], [0.012, 0.012, -0.01]],
             "max_tensions": [300.0, 300.0, 200.0], "shared_moment_arms": {}}
    down = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
    up = [[1, 0, 0], [0, 0, 1], [0, -1, 0]]
    fingers, tendons, contacts = [wrist], [], []
    for k, z in enumerate((0.03, 0.01, -0.01, -0.03)):
        name = f"f{k + 1}"
        base = np.eye(4)
        base[:3, :3], base[:3, 3] = down, [0.0, 0.0, z]
        f = {"name": name, "parent": "wrist", "base": base.tolist(), "dh": dh, "posture": [0.02 * k, 0.9, 0.9, 0.7],
             "moment_arms": (0.006 * sig).tolist(), "max_tensions": [50.0] * 5, "shared_moment_arms": {}}
        for t, col, scale, wr in (("fds", 3, 1.0, [0.01, 0.002]), ("fdp", 4, 1.0, [0.011, -0.002]),
                                  ("edc", 4, -0.8, [-0.01, 0.0])):
            arms = 0.006 * sig[:, col] * scale if scale > 0 else -0.8 * np.abs(0.006 * sig[:, col])
            f["shared_moment_arms"][f"{t}{k + 1}"] = arms.tolist()
            wrist["shared_moment_arms"][f"{t}{k + 1}"] = wr
            tendons.append({"name": f"{t}{k + 1}", "max_tension": 100.0})
        fingers.append(f)
    thumb_base = np.eye(4)
    thumb_base[:3, :3], thumb_base[:3, 3] = up, [-0.03, 0.03, 0.0]
    fingers.append({"name": "thumb", "parent": "wrist", "base": thumb_base.tolist(), "dh": dh,
                    "posture": [0.0, 0.8, 0.6, 0.5], "moment_arms": (0.006 * sig).tolist(),
                    "max_tensions": [60.0] * 5})
    for f in fingers[1:]:
        for link, point in ((2, [-0.022, 0.009, 0.0]), (3, [-0.015, 0.008, 0.0]), (4, [0.0, 0.0, 0.0])):
            contacts.append({"finger": f["name"], "normal": [1.0, 0, 0], "friction": 0.6, "cone_edges": 8,
                             "link": link, "point": point})
    doc = {"format": "tgq-grasp/2", "grasp": {"torque_origin": [0, 0, 0], "characteristic_length": 0.04},
           "fingers": fingers, "tendons": tendons, "contacts": contacts}
    kin = tgq.hand_kinematics(tgq.parse_grasp(json.dumps(doc), "json"))
    pts = np.array(kin.points)
    centre = pts.mean(axis=0)
    for c, p in zip(contacts, pts):  # inward normals, towards the object's centre
        c["normal"] = ((centre - p) / np.linalg.norm(centre - p)).tolist()
    doc["grasp"]["torque_origin"] = centre.tolist()
    return tgq.parse_grasp(json.dumps(doc), "json")


def timed(f, repeats):
    out, secs = None, []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        secs.append(time.perf_counter() - t0)
    return out, 1e3 * statistics.median(secs)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--exact-repeats", type=int, default=3)
    args = ap.parse_args()

    import tgq
    from tgq import paper

    print(f"repeats {args.repeats} (exact {args.exact_repeats}), load {os.getloadavg()[0]:.1f}")
    print(f"{'grasp':<12} {'route':<6} {'arith':<6} {'ms':>10} {'quality':>14} {'queries':>8} {'bounded':>8}")

    def row(name, g, route, exact, repeats, target=""):
        r, ms = timed(lambda: tgq.quality(g, route=route, exact=exact), repeats)
        print(f"{name:<12} {route:<6} {'exact' if exact else 'float':<6} {ms:>10.2f} {r.quality:>14.6g} "
              f"{r.support_queries:>8} {str(r.bounded):>8} {target}")
        return r, ms

    power = tgq.read_grasp(EXAMPLE)
    row("power 9c", power, "lp", False, args.repeats, "(target <= 20 ms)")
    row("power 9c", power, "lp", True, args.exact_repeats, "(target <= 1000 ms)")
    row("five 15c", five_finger_grasp(), "lp", False, args.repeats, "(target <= 100 ms)")
    for design, fingers in ((d, f) for d in paper.DESIGNS for f in paper.FINGER_COUNTS):
        g = paper.baseline(design, fingers)
        s, ms_sum = row(f"{design}/{fingers}", g, "sum", False, args.repeats)
        lp, ms_lp = row(f"{design}/{fingers}", g, "lp", False, args.repeats)
        assert abs(lp.quality - s.quality) <= 1e-12 * s.quality, (design, fingers, lp.quality, s.quality)
        print(f"{'':<12} lp/sum {ms_lp / ms_sum:.2f}x (target <= 10x)")


if __name__ == "__main__":
    main()
