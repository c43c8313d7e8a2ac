#!/usr/bin/env python3
"""Microseconds per kinematics and collision call through the Python API.

Single calls include the Python-to-C++ crossing (about a microsecond); the
batch calls show the cost of the computation itself. Figures of the C++ core
alone come from the Google Benchmark binary (``scripts/dev bench`` runs both).

    python benchmarks/bench_kinematics.py [--n 2000]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import ikswitch


def per_call_us(fn, items, repeat=3):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for x in items:
            fn(x)
        best = min(best, time.perf_counter() - t0)
    return best / len(items) * 1e6


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2000, help="samples per figure")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    cell = ikswitch.Workcell(object="lshape")
    arm = cell.arms[0]
    Q = rng.uniform(arm.lower, arm.upper, size=(args.n, 6))
    Ts = arm.fk_batch(Q)

    rows = [
        ("fk (single call)", per_call_us(arm.fk, Q)),
        ("jacobian (single call)", per_call_us(arm.jacobian, Q)),
        ("ik, all solutions (single call)", per_call_us(arm.ik, Ts)),
    ]
    for name, fn, data in [("fk_batch", arm.fk_batch, Q), ("jacobian_batch", arm.jacobian_batch, Q),
                           ("ik_batch, all solutions", arm.ik_batch, Ts)]:
        t0 = time.perf_counter()
        fn(data)
        rows.append((f"{name} (per item)", (time.perf_counter() - t0) / len(data) * 1e6))

    # Validity of a composite configuration: both arms random, the object in the left gripper.
    Q2 = rng.uniform(arm.lower, arm.upper, size=(args.n, 6))
    configs = [([q1, q2], T) for q1, q2, T in zip(Q, Q2, Ts)]
    free = [c for c in configs if not cell.world.in_collision(c[0], object_pose=c[1], holding=[True, False])]

    def check(c):
        return cell.world.in_collision(c[0], object_pose=c[1], holding=[True, False])

    rows.append(("validity check, random configurations (single call)", per_call_us(check, configs)))
    if free:
        rows.append((f"validity check, collision-free only ({len(free)}) (single call)", per_call_us(check, free)))
    n_sol = np.mean([len(s) for s in arm.ik_batch(Ts)])

    print(f"ikswitch {ikswitch.__version__}, Denso VS060 workcell, {args.n} random samples")
    for name, us in rows:
        print(f"  {name:62s} {us:8.2f} us")
    print(f"  mean IK solutions per pose: {n_sol:.2f}")


if __name__ == "__main__":
    main()
