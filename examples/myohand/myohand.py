"""MyoHand (myo-sim) in tgq: five imported fingers, and a precision grasp found by posture search.

    python examples/myohand/myohand.py [--samples 60] [--seed 1] [--save DIR]

1. Imports MyoHand's five fingers with ``tgq.mjcf`` (wrist held fixed at 0) at a mid-range
   posture and prints each fingertip force set: muscles, vertex count, maximal force.
2. Searches postures for a precision grasp of a sphere: a thumb-index pinch (soft contacts:
   two hard contacts cannot resist torque about the line between them) and a
   thumb-index-middle tripod (soft, then hard contacts). Each finger's posture is sampled
   uniformly in its joint ranges (``--samples`` per finger); the pinch tries every thumb and
   index pair, the tripods the thumb and index postures of the best pinches with every
   middle-finger sample. A combination counts when its fingertips fit a sphere of diameter
   ``--diameter`` (min, max): the pinch's sphere is centred between the two tips, the
   tripod's at the tips' circumcentre. The contact normals point from each tip to the centre.
   It keeps the combination of highest quality with force closure in which every finger
   contributes (each object force set is 3-D).
3. For that grasp it reports the quality, and the quality with each object force set
   simplified to 12 vertices (as the paper did for human fingers) and its error.
"""
from __future__ import annotations

import argparse
import itertools
import sys
import time
import warnings

import numpy as np

import tgq
from tgq import mjcf

FINGERS = {
    "thumb": (["cmc_flexion_r", "cmc_abduction_r", "mp_flexion_r", "ip_flexion_r"], "THtip_r"),
    "index": (["mcp2_flexion_r", "mcp2_abduction_r", "pm2_flexion_r", "md2_flexion_r"], "IFtip_r"),
    "middle": (["mcp3_flexion_r", "mcp3_abduction_r", "pm3_flexion_r", "md3_flexion_r"], "MFtip_r"),
    "ring": (["mcp4_flexion_r", "mcp4_abduction_r", "pm4_flexion_r", "md4_flexion_r"], "RFtip_r"),
    "little": (["mcp5_flexion_r", "mcp5_abduction_r", "pm5_flexion_r", "md5_flexion_r"], "LFtip_r"),
}
WRIST = {"pro_sup_r": 0.0, "deviation_r": 0.0, "flexion_r": 0.0}
FRICTION = 1.0  # skin on a dry object is about 0.5-1.5


def load():
    import mujoco
    import myo_sim

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # myo_sim warns about its attach prefix
        m = myo_sim.load_model("myohand_r")
    ranges = {j: tuple(m.jnt_range[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)])
              for joints, _ in FINGERS.values() for j in joints}
    return m, ranges


def force_set(f):
    g = tgq.Grasp([f], [tgq.Contact(f.name, [0.0, 0.0, 1.0])], torque_scale=1.0)
    return tgq.fingertip_force_set(g, 0)


def sample_fingers(m, ranges, name, n, rng):
    """n imported copies of one finger at uniformly sampled postures, with their tips."""
    joints, site = FINGERS[name]
    out = []
    for _ in range(n):
        p = dict(WRIST)
        p.update({j: rng.uniform(*ranges[j]) for j in joints})
        f = mjcf.finger(m, joints, site, p, name)
        out.append((f, np.asarray(tgq.finger_kinematics(f).fingertip), p))
    return out


def circumcentre(a, b, c):
    ab, ac = b - a, c - a
    n = np.cross(ab, ac)
    return a + (np.dot(ac, ac) * np.cross(n, ab) + np.dot(ab, ab) * np.cross(ac, n)) / (2 * np.dot(n, n))


def search(samples, centre_of, diameter, soft):
    """Force-closure grasps over the combinations of per-finger samples, best first, with
    counts: combinations tried, fitting the sphere, closed, decided exactly, closed without
    every finger."""
    ranked, tried, fits, closed, exact, idle = [], 0, 0, 0, 0, 0
    for combo in itertools.product(*samples):
        tried += 1
        tips = [c[1] for c in combo]
        centre = centre_of(tips)
        radius = float(np.mean([np.linalg.norm(t - centre) for t in tips]))
        if not diameter[0] <= 2 * radius <= diameter[1]:
            continue
        fits += 1
        fingers = [c[0] for c in combo]
        contacts = [tgq.Contact(f.name, (centre - t) / np.linalg.norm(centre - t), FRICTION, 8,
                                torsional_friction=soft) for f, t in zip(fingers, tips)]
        g = tgq.Grasp(fingers, contacts, torque_scale=1.0 / radius, torque_origin=tuple(centre))
        try:
            r = tgq.quality(g)
        except tgq.NumericalError:
            # near-degenerate sets (a thumb set close to flat): the exact path decides them
            exact += 1
            r = tgq.quality(g, exact=True)
        if r.force_closure and min(c["object_vertices"] for c in r.contacts) < 4:
            # closure without every finger: a fingertip that can push nothing (MyoHand's
            # thumb at many postures) leaves the others to close the grasp alone
            idle += 1
        elif r.force_closure:
            closed += 1
            ranked.append((r, g, combo, 2 * radius))
    ranked.sort(key=lambda x: -x[0].quality)
    return ranked, tried, fits, closed, exact, idle


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--samples", type=int, default=60, help="postures sampled per finger (default 60)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--diameter", type=float, nargs=2, default=(0.02, 0.08), metavar=("MIN", "MAX"),
                    help="sphere diameter range in m (default 0.02 0.08)")
    ap.add_argument("--seeds", type=int, default=5,
                    help="thumb and index postures of the best pinches reused for the tripods (default 5)")
    ap.add_argument("--save", metavar="DIR", help="write the best grasps there as tgq-grasp/1 TOML files")
    ap.add_argument("--gamma", type=float, default=0.005, help="pinch torsional friction (m, default 0.005)")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    m, ranges = load()
    rng = np.random.default_rng(args.seed)

    print("MyoHand fingers at mid-range joint angles, wrist 0 (strong-sense fingertip force sets)")
    print(f"{'finger':<8}{'joints':>7}{'muscles':>9}{'vertices':>10}{'max force (N)':>15}")
    for name, (joints, site) in FINGERS.items():
        p = dict(WRIST)
        p.update({j: 0.5 * (ranges[j][0] + ranges[j][1]) for j in joints})
        f = mjcf.finger(m, joints, site, p, name)
        P = force_set(f)
        fmax = float(np.linalg.norm(P.vertices, axis=1).max())
        print(f"{name:<8}{len(joints):>7}{f.tendons:>9}{len(P.vertices):>10}{fmax:>15.2f}"
              + ("" if P.dimension == 3 else f"   (dimension {P.dimension})"))

    samples = {n: sample_fingers(m, ranges, n, args.samples, rng) for n in ("thumb", "index", "middle")}
    flat = sum(force_set(f).dimension < 3 for f, _, _ in samples["thumb"])
    print(f"\nthumb: {flat} of {args.samples} sampled postures give a flat or zero force set")

    # Stage 1, the pinch: every thumb sample against every index sample. Stage 2, the
    # tripods: the thumb and index postures of the best pinches (at most --seeds of each)
    # against every middle-finger sample, so that the search stays a few thousand grasps.
    pinch = search([samples["thumb"], samples["index"]], lambda t: (t[0] + t[1]) / 2, args.diameter, args.gamma)
    report("pinch (thumb, index; soft)", ["thumb", "index"], pinch, args.diameter, args.save and f"{args.save}/pinch.toml")
    seeds = [[], []]
    for _, _, combo, _ in pinch[0]:
        for k in range(2):
            if len(seeds[k]) < args.seeds and all(combo[k] is not s for s in seeds[k]):
                seeds[k].append(combo[k])
    found = bool(pinch[0])
    for soft, kind in ((args.gamma, "soft"), (0.0, "hard")):
        tripod = search(seeds + [samples["middle"]], lambda t: circumcentre(*t), args.diameter, soft)
        report(f"tripod (thumb, index, middle; {kind})", ["thumb", "index", "middle"], tripod, args.diameter,
               args.save and f"{args.save}/tripod_{kind}.toml")
        found |= bool(tripod[0])
    print(f"\n({time.perf_counter() - t0:.1f} s)")
    return 0 if found else 1


def report(label, names, result, diameter_range, save=None):
    ranked, tried, fits, closed, exact, idle = result
    print(f"\n{label}: {tried} combinations, {fits} fit a sphere of diameter "
          f"{diameter_range[0] * 100:.0f}-{diameter_range[1] * 100:.0f} cm, {closed} with force closure"
          + (f" (and {idle} more where some finger's object force set is flat or {{0}}, not counted)" if idle else "")
          + (f" ({exact} decided in exact arithmetic after a float NumericalError)" if exact else ""))
    if not ranked:
        print("  no force closure found")
        return
    r, g, combo, diameter = ranked[0]
    print(f"  best: sphere diameter {diameter * 100:.2f} cm, quality {r.quality:.4f} N")
    print("  fingertip/object force set vertices: "
          + ", ".join(f"{c['fingertip_vertices']}/{c['object_vertices']}" for c in r.contacts))
    how = ""
    try:
        r12 = tgq.quality(g, simplify=12)
    except tgq.NumericalError as e:
        # the float simplification can fail on some sets; the exact one is the fallback
        how = f" (exact arithmetic: the float simplification raised '{e}')"
        r12 = tgq.quality(g, simplify=12, exact=True)
    print(f"  simplified to 12 vertices: quality {r12.quality:.4f} N, "
          f"error {100 * (r12.quality - r.quality) / r.quality:+.2f} %{how}")
    for n, c in zip(names, combo):
        print(f"  {n:<7}" + " ".join(f"{j}={c[2][j]:+.3f}" for j in FINGERS[n][0]))
    if save:
        import os

        os.makedirs(os.path.dirname(save) or ".", exist_ok=True)
        print(f"  written to {tgq.write_grasp(g, save)}")


if __name__ == "__main__":
    sys.exit(main())
