"""The 400-point Omega sweep: lanes against one trajectory at a time, C, and solve_ivp.

Omega in [0.5, 3.5], 300 transient + 100 recorded mesh periods, 256 steps per period,
the paper's error harmonics (Table 1), sigma = 0.2, zeta = 0.05, F0 = 1.6, b = 5 (the
seed_paper preset's dimensionless values). Printed, all measured side by side in this run
(medians of `--repeats`):

- ``import gearmbs`` in a fresh interpreter (median of 5), and the first kernel call of
  this process (a load from numba's on-disk cache once it has compiled);
- the batched RK4 with lanes (default) and with ``lanes=1`` (one trajectory at a time per
  core: the structure of the kernel before lanes, the same code), plain and with the
  tangent flow, and whether all results agree to the bit;
- a C version of the same work (benchmarks/c_reference.c, same stage tables, lanes,
  OpenMP on all cores), built when gcc is present, and whether its Poincare points equal
  the kernel's to the bit;
- solve_ivp(DOP853) one value at a time at an accuracy matched to the RK4 run: both
  errors (medians over values of the largest Poincare error) against the event-located
  adaptive reference (gm.simulate(method="adaptive"), restarted at every contact change)
  on `--subset` values whose orbit is stable, then solve_ivp at the loosest tolerance
  at least as accurate as RK4, timed on those values and scaled to 400; speed-ups in
  total and per core;
- peak resident memory.

    python benchmarks/bench_sweep.py [--repeats 5] [--subset 10]
"""

import argparse
import math
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import gearmbs as gm

ERROR = [(3.45, 0.0), (0.26, math.pi), (0.45, 0.0)]
HERE = Path(__file__).resolve().parent


def peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def import_time():
    code = "import time; t = time.perf_counter(); import gearmbs; print(time.perf_counter() - t)"
    runs = [float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                 check=True).stdout) for _ in range(5)]  # fmt: skip
    return statistics.median(runs)


def c_reference(params, repeats, poinc_u):
    gcc = shutil.which("gcc")
    if gcc is None:
        print("  C reference: skipped (no gcc on this machine)")
        return None
    from gearmbs.pair.sdof import excitation_tables, static_deflection

    N = 256
    with tempfile.TemporaryDirectory() as d:
        exe = Path(d) / "c_reference"
        build = subprocess.run([gcc, "-O3", "-march=native", "-ffp-contract=off", "-fopenmp",
                                str(HERE / "c_reference.c"), "-o", str(exe), "-lm"],
                               capture_output=True, text=True)  # fmt: skip
        if build.returncode != 0:
            print(f"  C reference: skipped (build failed: {build.stderr.strip()[:200]})")
            return None
        tabs = [excitation_tables(p, N) for p in params]
        for j, name in enumerate(("ktab", "gtab", "etab")):
            np.ascontiguousarray([t[j] for t in tabs]).tofile(f"{d}/{name}.bin")
        np.array([static_deflection(p) for p in params]).tofile(f"{d}/u0.bin")
        np.zeros(len(params)).tofile(f"{d}/du0.bin")
        np.array([p.zeta for p in params]).tofile(f"{d}/zeta.bin")
        np.array([p.b for p in params]).tofile(f"{d}/b.bin")
        np.array([p.period / N for p in params]).tofile(f"{d}/h.bin")
        Path(f"{d}/meta.txt").write_text(f"{len(params)} {N} {300 * N} {100 * N}\n")
        env = {**os.environ, "OMP_NUM_THREADS": str(os.cpu_count())}
        run = subprocess.run([str(exe), d, str(repeats)], capture_output=True, text=True,
                             env=env, check=True)  # fmt: skip
        t_c = statistics.median(float(x) for x in run.stdout.split())
        pc = np.fromfile(f"{d}/poinc.bin").reshape(len(params), 101, 2)
    same = int(np.sum(np.all(pc[:, :, 0] == poinc_u, axis=1)))
    return t_c, same


def solve_ivp_matched(params, res, subset):
    """Errors of RK4 and of solve_ivp at several rtol against the event-located reference."""
    from scipy.integrate import solve_ivp

    from gearmbs.pair.backlash import dead_zone
    from gearmbs.pair.sdof import forcing, static_deflection, stiffness

    def ivp(p, rtol):
        def rhs(tau, y):
            return [y[1], forcing(p, tau) - 2 * p.zeta * y[1] - stiffness(p, tau) * dead_zone(y[0], p.b)]

        t_eval = (300 + np.arange(101)) * p.period
        sol = solve_ivp(rhs, (0.0, t_eval[-1]), [static_deflection(p), 0.0], method="DOP853",
                        rtol=rtol, atol=rtol * 1e-2, t_eval=t_eval)  # fmt: skip
        return sol.y[0]

    lam = gm.simulate_batch(params, periods=100, transient=300, tangent=True).lyapunov
    stable = [i for i in np.flatnonzero(lam < -1e-3)]
    pick = [stable[k] for k in np.linspace(0, len(stable) - 1, subset).round().astype(int)]
    err_rk4, refs = [], {}
    for i in pick:
        ref = gm.simulate(params[i], periods=100, transient=300, method="adaptive")
        refs[i] = ref.poincare()[0]
        err_rk4.append(np.max(np.abs(res.poincare_u[i] - refs[i])))
    # the median over values: a value whose runs settle on coexisting attractors (the
    # basins are fractal near grazing) measures the basin, not the integrator
    e_rk4 = float(np.median(err_rk4))
    chosen = None
    for rtol in (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
        t0 = time.perf_counter()
        errs = [np.max(np.abs(ivp(params[i], rtol) - refs[i])) for i in pick]
        dt = time.perf_counter() - t0
        print(f"    solve_ivp rtol={rtol:.0e}: median Poincare error {np.median(errs):.2e} "
              f"({dt / len(pick):.2f} s per value)")  # fmt: skip
        if np.median(errs) <= e_rk4:
            chosen = (rtol, float(np.median(errs)), dt / len(pick))
            break
    return e_rk4, len(stable), pick, chosen, int(np.sum(np.array(err_rk4) > 1e-2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--subset", type=int, default=10)
    args = ap.parse_args()
    cores = os.cpu_count()
    base = gm.DimensionlessParams(
        zeta=0.05, Omega=1.0, F0=1.6, b=5.0, stiffness=[(0.2, 0.0)], error=ERROR
    )
    omegas = np.linspace(0.5, 3.5, 400)
    params = [base.with_value("Omega", w) for w in omegas]
    rss0 = peak_rss_mb()
    t_import = import_time()
    t0 = time.perf_counter()
    gm.simulate_batch(params[:2], periods=1, transient=0, steps_per_period=256)
    load_s = time.perf_counter() - t0

    def sweep(lanes, tangent=False):
        return lambda: gm.simulate_batch(params, periods=100, transient=300,
                                         steps_per_period=256, tangent=tangent, lanes=lanes)  # fmt: skip

    # the variants take turns within each repeat, so a burst of load on the shared machine
    # falls on all of them alike
    variants = [sweep(None), sweep(1), sweep(None, True), sweep(1, True)]
    times = [[] for _ in variants]
    outs = [None] * len(variants)
    for _ in range(args.repeats):
        for k, fn in enumerate(variants):
            t0 = time.perf_counter()
            outs[k] = fn()
            times[k].append(time.perf_counter() - t0)
    t_lanes, t_one, t_lanes_t, t_one_t = (statistics.median(t) for t in times)
    res, res1, rest, rest1 = outs
    identical = (np.array_equal(res.poincare_u, res1.poincare_u)
                 and np.array_equal(rest.lyapunov, rest1.lyapunov)
                 and np.array_equal(res.u_rms, res1.u_rms))  # fmt: skip
    rss_batch = peak_rss_mb()
    steps = 400 * 400 * 256
    print(f"400-point Omega sweep, 300 + 100 periods, 256 steps/period ({steps:.3g} steps), "
          f"{cores} cores, medians of {args.repeats}")  # fmt: skip
    print(f"  import gearmbs: {t_import:.3f} s (median of 5 fresh interpreters)   target <= 0.25 s: "
          f"{'OK' if t_import <= 0.25 else 'MISSED'}")  # fmt: skip
    print(f"  first kernel call of this process (numba cache load; a compile only on the "
          f"first run after install): {load_s:.2f} s")  # fmt: skip
    print(f"  batched RK4, {gm._kernel.LANES} lanes:  {t_lanes:.3f} s   "
          f"({t_lanes * cores / steps * 1e9:.2f} ns per trajectory-step per core)")  # fmt: skip
    print(f"  batched RK4, 1 lane:    {t_one:.3f} s   (one trajectory at a time, as before lanes)")
    print(f"  speed-up from lanes: {t_one / t_lanes:.2f} x   target >= 3: "
          f"{'OK' if t_one / t_lanes >= 3 else 'MISSED'}")  # fmt: skip
    print(f"  with the tangent flow (Lyapunov): {t_lanes_t:.3f} s lanes, {t_one_t:.3f} s one lane "
          f"({t_one_t / t_lanes_t:.2f} x); results of lanes and one lane identical to the bit: "
          f"{identical}")  # fmt: skip
    c = c_reference(params, args.repeats, res.poincare_u)
    if c is not None:
        t_c, same = c
        print(f"  C reference (same work, {cores} cores, gcc -O3 -march=native): {t_c:.3f} s; "
              f"the kernel takes {t_lanes / t_c:.2f} x that   target <= 4: "
              f"{'OK' if t_lanes / t_c <= 4 else 'MISSED'}; Poincare points identical to the "
              f"bit for {same} of 400 values")  # fmt: skip
    print("  solve_ivp(DOP853) at matched accuracy, errors against the event-located reference:")
    e_rk4, n_stable, pick, chosen, basins = solve_ivp_matched(params, res, args.subset)
    print(f"    RK4 (256 steps/period): median Poincare error {e_rk4:.2e} on {len(pick)} of the "
          f"{n_stable} values with a stable orbit ({basins} of them settle on another "
          "attractor than the reference)")  # fmt: skip
    if chosen is None:
        print("    no tested rtol reached the RK4 accuracy")
    else:
        rtol, err, per_value = chosen
        t_ivp = per_value * 400
        print(f"    solve_ivp at rtol={rtol:.0e} (error {err:.2e} <= RK4's): {per_value:.2f} s per "
              f"value, {t_ivp:.0f} s for 400 on one core")  # fmt: skip
        print(f"    speed-up: {t_ivp / t_lanes:.0f} x in total, {t_ivp / (t_lanes * cores):.0f} x per "
              "core (the RK4 run uses all cores, solve_ivp one)")  # fmt: skip
    print(f"  peak RSS: {rss0:.0f} MB at start, {rss_batch:.0f} MB after the sweeps, "
          f"{peak_rss_mb():.0f} MB at the end   target < 500 MB: "
          f"{'OK' if peak_rss_mb() < 500 else 'MISSED'}")  # fmt: skip


if __name__ == "__main__":
    main()
