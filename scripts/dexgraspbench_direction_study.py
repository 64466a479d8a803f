#!/usr/bin/env python3
"""Works out, from the per-check object poses that `examples/direction_study.rs` records
(every direction of every grasp run through all its checks), what a direction order and an
early-stop rule do to DexGraspBench's six-direction verdicts, without simulating again:

- the exact verdicts (first check crossing 5 cm / 15 deg in any direction), checked against
  the peer's recorded ones;
- per direction, how often it fails; the MuJoCo steps of DexGraspBench's order, of every other
  order (best and worst), and of a given order;
- for settled-stop settings (min_checks, max_creep_m, max_creep_deg, as `SettledStop`): steps,
  verdict changes against the exact verdicts, and |delta_pos| differences on successes.

Usage: python3 scripts/dexgraspbench_direction_study.py study.jsonl ../shared/peer/dexgraspbench-example/grasps.jsonl
Standard library only. Numbers use the protocol defaults (10 checks x 50 steps, 2 x 10 x 10 approach steps).
"""
import itertools
import json
import math
import sys

TRANS, ANGLE, CHECKS, STEPS_PER_CHECK = 0.05, 15.0, 10, 50
NAMES = ["-x", "+x", "-y", "+y", "-z", "+z"]


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return (w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2)


def delta(p0, p1):
    dp = math.dist(p0[:3], p1[:3])
    q0 = p0[3:]
    n = sum(v * v for v in q0)
    inv = (q0[0] / n, -q0[1] / n, -q0[2] / n, -q0[3] / n)
    w = qmul(p1[3:], inv)[0]
    if abs(w) > 1:
        w = 1.0
    return dp, math.degrees(2 * math.acos(w))


def direction_outcome(initial, poses, settled=None):
    """(failed, check index it ended at, dp, da) for one direction, as protocol.rs `hold`."""
    prev = initial
    dp = da = 0.0
    for k, now in enumerate(poses):
        dp, da = delta(initial, now)
        if not (dp < TRANS and da < ANGLE):
            return True, k, dp, da
        if settled:
            mc, cm, cd = settled
            c_m, c_d = delta(prev, now)
            c_d = min(c_d, 360 - c_d)
            left = CHECKS - 1 - k
            if k + 1 >= mc and c_m <= cm and c_d <= cd and dp + left * c_m < TRANS and da + left * c_d < ANGLE:
                return False, k, dp, da
        prev = now
    return False, CHECKS - 1, dp, da


def evaluate(rec, order, settled=None):
    """(success, reported dp, steps) for one grasp under `order` (indices)."""
    tr = rec["trajectories"]
    if tr is None:
        return False, 100.0, 0
    steps = tr["approach_steps"]
    res = {}
    for d in order:
        failed, k, dp, da = direction_outcome(tr["initial"], tr["per_direction"][d], settled)
        steps += (k + 1) * STEPS_PER_CHECK
        res[d] = dp
        if failed:
            return False, dp, steps
    return True, res[5], steps


def main():
    study = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
    peer = {r["id"]: r["dexgraspbench"] for r in (json.loads(l) for l in open(sys.argv[2]) if l.strip())}
    lit = list(range(6))
    exact = {r["id"]: evaluate(r, lit) for r in study}
    n = len(study)
    agree = sum(exact[i][0] == peer[i]["success"] for i in exact)
    print(f"{n} grasps; exact: success {sum(v[0] for v in exact.values())}, agreement with recorded {agree}/{n}, "
          f"steps {sum(v[2] for v in exact.values())}")
    fails = [0] * 6
    first = [0] * 6
    rejected = 0
    for r in study:
        tr = r["trajectories"]
        if tr is None:
            rejected += 1
            continue
        f = [direction_outcome(tr["initial"], tr["per_direction"][d])[0] for d in range(6)]
        for d in range(6):
            fails[d] += f[d]
        if any(f):
            first[f.index(True)] += 1
    print(f"rejected for penetration {rejected}")
    print("fails per direction:", dict(zip(NAMES, fails)))
    print("first failing in DexGraspBench's order:", dict(zip(NAMES, first)))
    # Every order, in-sample, and its half-split out-of-sample check.
    def total(recs, order, settled=None):
        return sum(evaluate(r, order, settled)[2] for r in recs)
    scored = sorted((total(study, o), o) for o in itertools.permutations(range(6)))
    print(f"steps: DexGraspBench order {total(study, lit)}, best {scored[0][0]} {[NAMES[d] for d in scored[0][1]]}, "
          f"worst {scored[-1][0]}")
    even, odd = study[0::2], study[1::2]
    best_even = min(itertools.permutations(range(6)), key=lambda o: total(even, o))
    print(f"chosen on the even-indexed half {[NAMES[d] for d in best_even]}: odd half {total(odd, best_even)} steps "
          f"vs DexGraspBench order {total(odd, lit)}")
    for arg in sys.argv[3:]:
        order = [NAMES.index(x) for x in arg.split(",")]
        out = {r["id"]: evaluate(r, order) for r in study}
        changed = sum(out[i][0] != exact[i][0] for i in out)
        dsucc = max((abs(out[i][1] - exact[i][1]) for i in out if exact[i][0]), default=0)
        print(f"order {arg}: steps {total(study, order)}, verdict changes {changed}, max |d delta_pos| on successes {dsucc}")
    best = list(scored[0][1])
    for settled in [(2, 1e-4, 0.05), (2, 2e-4, 0.1), (2, 5e-4, 0.25), (2, 1e-3, 0.5), (2, 2e-3, 1.0),
                    (3, 5e-4, 0.25), (3, 1e-3, 0.5), (3, 2e-3, 1.0), (2, 1e9, 1e9), (3, 1e9, 1e9), (4, 1e9, 1e9)]:
        out = {r["id"]: evaluate(r, best, settled) for r in study}
        changed = [i for i in out if out[i][0] != exact[i][0]]
        d = [abs(out[i][1] - exact[i][1]) for i in out if exact[i][0] and out[i][0]]
        print(f"settled {settled} (best order): steps {sum(v[2] for v in out.values())}, verdict changes {len(changed)} "
              f"{changed[:4]}, |d delta_pos| mean {sum(d) / max(len(d), 1) * 1e3:.3f} mm max {max(d, default=0) * 1e3:.3f} mm")


if __name__ == "__main__":
    main()
