"""The 400-point Omega sweep: batched RK4 against one-at-a-time solve_ivp(DOP853).

Omega in [0.5, 3.5], 300 transient + 100 recorded mesh periods, 256 steps per period,
the paper's error harmonics (Table 1), sigma = 0.2, zeta = 0.05, F0 = 1.6, b = 5 (the
seed_paper preset's dimensionless values). The batched RK4 is timed on all 400 values
(median of `--repeats`, after one untimed run that compiles the kernel, whose time is
printed too); solve_ivp is timed on a fixed subset of 20 values, one trajectory at a
time over the same time span, and scaled to 400. Peak memory is the process's peak
resident set size (ru_maxrss), read after each phase.

    python benchmarks/bench_sweep.py [--repeats 5] [--subset 20]
"""

import argparse
import math
import resource
import statistics
import time

import numpy as np
from scipy.integrate import solve_ivp

import gearmbs as gm
from gearmbs.backlash import dead_zone
from gearmbs.sdof import forcing, stiffness

ERROR = [(3.45, 0.0), (0.26, math.pi), (0.45, 0.0)]


def peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def solve_ivp_one(p, transient, periods):
    def rhs(tau, y):
        return [
            y[1],
            forcing(p, tau) - 2 * p.zeta * y[1] - stiffness(p, tau) * dead_zone(y[0], p.b),
        ]

    T = p.period
    t_eval = (transient + np.arange(periods + 1)) * T
    y0 = [gm.static_deflection(p), 0.0]
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), y0, method="DOP853", rtol=1e-8, t_eval=t_eval)
    return sol.y[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--subset", type=int, default=20)
    args = ap.parse_args()
    base = gm.DimensionlessParams(
        zeta=0.05, Omega=1.0, F0=1.6, b=5.0, stiffness=[(0.2, 0.0)], error=ERROR
    )
    omegas = np.linspace(0.5, 3.5, 400)
    params = [base.with_value("Omega", w) for w in omegas]
    rss0 = peak_rss_mb()

    t0 = time.perf_counter()
    gm.simulate_batch(params[:2], periods=1, transient=0, steps_per_period=256)
    compile_s = time.perf_counter() - t0
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        res = gm.simulate_batch(params, periods=100, transient=300, steps_per_period=256)
        times.append(time.perf_counter() - t0)
    t_batch = statistics.median(times)
    rss_batch = peak_rss_mb()

    idx = np.linspace(0, 399, args.subset).round().astype(int)
    t0 = time.perf_counter()
    diffs = []
    for i in idx:
        ref = solve_ivp_one(params[i], 300, 100)
        diffs.append(np.max(np.abs(ref - res.poincare_u[i])))
    t_subset = time.perf_counter() - t0
    t_ivp = t_subset * 400 / args.subset

    print("400-point Omega sweep, 300 + 100 periods, 256 steps/period (102400 steps per value)")
    print(f"  kernel compile (first call, cached on disk afterwards): {compile_s:.2f} s")
    print(
        f"  batched RK4, all 400 values:  median {t_batch:.3f} s of {args.repeats} "
        f"(min {min(times):.3f}, max {max(times):.3f})   target < 10 s: "
        f"{'OK' if t_batch < 10 else 'MISSED'}"
    )
    print(
        f"  solve_ivp DOP853 rtol=1e-8:   {t_subset:.2f} s for {args.subset} values, "
        f"scaled to 400: {t_ivp:.1f} s"
    )
    ratio = t_ivp / t_batch
    print(f"  speed-up: {ratio:.0f} x   target >= 100: {'OK' if ratio >= 100 else 'MISSED'}")
    print(
        f"  peak RSS: {rss0:.0f} MB at start, {rss_batch:.0f} MB after the batched sweep, "
        f"{peak_rss_mb():.0f} MB at the end   target < 500 MB: "
        f"{'OK' if peak_rss_mb() < 500 else 'MISSED'}"
    )
    print(
        f"  (Poincare u of RK4 vs DOP853 on the subset: median |diff| {np.median(diffs):.2e}; "
        "chaotic values diverge by nature)"
    )


if __name__ == "__main__":
    main()
