"""Wall time per simulated 22 s walking crossing (paper bridge, 10 elements, default step).

Prints, for the coupled and iterative solvers, the median over repeated runs,
the throughput of a 100-crossing batch, and the ratio against a
straightforward dense implementation of the same coupled model that
assembles the (bridge + pedestrian) matrices in physical DOFs and calls
``numpy.linalg.solve`` at every step.

Run:  python benchmarks/bench_simulate.py [--repeats N] [--batch N]
Targets (issue 2): coupled <= 20 ms, iterative <= 100 ms, coupled >= 50x the dense baseline.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from pedsense.simulate import Scenario, simulate
from pedsense.simulate.reference import dense_single_walker


def crossing(solver: str, seed: int = 0) -> Scenario:
    return Scenario.from_dict({
        "ambient": {"seed": seed},
        "simulation": {"solver": solver},
        "pedestrians": [{"activity": "walking", "gait": "normal", "mass_kg": 60.0}],
    })


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        tic = time.perf_counter()
        fn()
        times.append(time.perf_counter() - tic)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--batch", type=int, default=100)
    args = ap.parse_args()

    for solver in ("coupled", "iterative"):
        simulate(crossing(solver))  # compile / warm the caches
    dt, sub = crossing("coupled").resolved_time_step_s()
    print(f"22 s walking crossing, 10 elements, time step {dt * 1e3:g} ms ({sub} sub-steps/sample)")
    med = {}
    for solver in ("coupled", "iterative"):
        sc = crossing(solver)
        med[solver] = median_time(lambda sc=sc: simulate(sc), args.repeats)
        print(f"  {solver:9s}: median {med[solver] * 1e3:7.2f} ms per crossing (whole simulate())")
    for solver in ("coupled", "iterative"):
        scs = [crossing(solver, seed) for seed in range(args.batch)]
        tic = time.perf_counter()
        for sc in scs:
            simulate(sc)
        wall = time.perf_counter() - tic
        print(f"  {solver:9s}: batch of {args.batch}: {wall:.2f} s, {args.batch / wall:.0f} crossings/s")
    sc = crossing("coupled")
    base = median_time(lambda: dense_single_walker(sc), 3)
    print(f"  dense per-step numpy.linalg.solve baseline: median {base * 1e3:.0f} ms per crossing")
    print(f"  speed-up of coupled over the dense baseline: {base / med['coupled']:.0f}x")
    # the baseline is the same model (point-sampled): check it agrees
    point = Scenario.from_dict({**sc.to_dict(), "simulation": {"anti_alias": False}})
    ours = simulate(point).pedestrian_acceleration_mps2[0]
    ref = dense_single_walker(sc)
    err = np.sqrt(np.mean((ours - ref) ** 2)) / np.sqrt(np.mean(ref**2))
    print(f"  relative RMS difference coupled vs dense baseline: {err:.2e}")


if __name__ == "__main__":
    main()
