# Speed of the paper's open-loop run, and of 10^4 perturbed runs through the batch path.
"""Time quadlib.simulate on the paper's 3-s run and quadlib.simulate_batch on 10^4 runs.

Run: .venv/bin/python benchmarks/bench_simulate.py
"""

import statistics
import time

import numpy as np

import quadlib
from quadlib import PAPER_MOTOR_RPM, PAPER_T_SPAN, PAPER_X0


def timed(f, repeat):
    out = []
    for _ in range(repeat):
        start = time.perf_counter()
        f()
        out.append(time.perf_counter() - start)
    return out


def main():
    u = np.array(PAPER_MOTOR_RPM) ** 2
    quadlib.simulate(PAPER_X0, u, PAPER_T_SPAN)  # warm-up
    runs = timed(lambda: quadlib.simulate(PAPER_X0, u, PAPER_T_SPAN, rtol=1e-9, atol=1e-9), 51)
    res = quadlib.simulate(PAPER_X0, u, PAPER_T_SPAN)
    print(f"paper run, RK45, rtol = atol = 1e-9: median {statistics.median(runs) * 1e3:.2f} ms "
          f"(min {min(runs) * 1e3:.2f} ms) over 51 runs; {res.nfev} evaluations, {res.t.size} steps")

    rng = np.random.default_rng(2)
    N = 10_000
    x0 = np.tile(PAPER_X0, (N, 1))
    x0[:, :3] += rng.normal(scale=0.01, size=(N, 3))  # rate perturbations [rad/s]
    x0[:, 6:9] += rng.normal(scale=0.1, size=(N, 3))
    m = 40
    loop = timed(lambda: [quadlib.simulate(x0[i], u, PAPER_T_SPAN) for i in range(m)], 1)[0] / m
    print(f"loop of simulate() calls (RK45, rtol 1e-9): {loop * 1e3:.2f} ms per trajectory")
    ref = quadlib.simulate(x0[0], u, PAPER_T_SPAN, rtol=1e-12, atol=1e-12)
    for dt in (1e-3, 5e-3):
        start = time.perf_counter()
        batch = quadlib.simulate_batch(x0, u, PAPER_T_SPAN, dt=dt)
        t_batch = time.perf_counter() - start
        err = np.abs(batch.x[-1, 0] - ref.x[-1]).max()
        print(f"batch of {N} runs, RK4 dt = {dt * 1e3:g} ms over 3 s: {t_batch:.1f} s total = "
              f"{t_batch / N * 1e3:.2f} ms per trajectory, {loop / (t_batch / N):.1f}x faster than the loop "
              f"(final-state error vs RK45 at 1e-12: {err:.1e})")


if __name__ == "__main__":
    main()
