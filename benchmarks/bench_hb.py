"""Harmonic balance against time-domain sweeps for the same frequency-response information.

The softening resonance of ``zeta = 0.05, F0 = 0.1, b = 1, error = [(0.02, 0)]`` over
Omega in [0.5, 1.5]: the whole HB curve with Floquet stability and special points, against
up and down RK4 sweeps (continuation of the state) with a step of 1e-3, the resolution that
brackets the folds to 1e-3. Prints both wall times (median of repeats, the variants taking
turns) and their ratio, and checks that the sweeps' jumps bracket the HB folds.

    python benchmarks/bench_hb.py [--repeats 3] [--step 1e-3]

With ``--gearbox``: a branch of ``--points`` (100) orbits with Floquet multipliers on
``examples/gearbox_two_shafts.toml`` as written (105 coordinates, two flanks, angle phase
at steady speed), from Omega 0.5 upwards: wall times of the continuation and of the
multipliers, per point.

    python benchmarks/bench_hb.py --gearbox [--points 100]
"""

import argparse
import statistics
import time

import numpy as np

import gearmbs as gm

P = gm.DimensionlessParams(zeta=0.05, Omega=0.5, F0=0.1, b=1.0, error=[(0.02, 0.0)])


def run_hb():
    t = time.perf_counter()
    br = gm.frequency_response_hb(P, "Omega", 0.5, 1.5, harmonics=15)
    return time.perf_counter() - t, br


def run_sweeps(step, periods, transient):
    values = np.arange(0.5, 1.5 + step / 2, step)
    t = time.perf_counter()
    up = gm.frequency_response(P, values, direction="up", periods=periods, transient=transient)
    down = gm.frequency_response(P, values[::-1], direction="down", periods=periods,
                                 transient=transient)  # fmt: skip
    return time.perf_counter() - t, up, down


def run_gearbox(points):
    from pathlib import Path

    from gearmbs.gearbox import GearboxConfig

    path = Path(__file__).resolve().parents[1] / "examples" / "gearbox_two_shafts.toml"
    cfg = GearboxConfig.from_toml(path)
    t, c = time.perf_counter(), time.process_time()
    br = gm.frequency_response_hb(cfg, "Omega", 0.5, 1.5, harmonics=15, max_points=points,
                                  stability=False)  # fmt: skip
    t_cont, c_cont = time.perf_counter() - t, time.process_time() - c
    t, c = time.perf_counter(), time.process_time()
    mu = [br.params.multipliers(X, W, steps_per_period=256) for X, W in zip(br.coefficients, br.values)]
    t_mu, c_mu = time.perf_counter() - t, time.process_time() - c
    n = len(br.values)
    print(f"gearbox_two_shafts.toml: {n} orbits, Omega {br.values[0]:.4f} to {br.values[-1]:.4f}, "
          f"H = 15, {br.params.M.shape[0]} coordinates, {br.params.lines} lines of action")
    print(f"   continuation {t_cont:.2f} s ({1e3 * t_cont / n:.0f} ms per orbit), Floquet "
          f"multipliers ({2 * br.params.M.shape[0]} per orbit, 256 RK4 steps per period) "
          f"{t_mu:.2f} s ({1e3 * t_mu / n:.0f} ms per orbit), total {t_cont + t_mu:.2f} s wall, "
          f"{c_cont + c_mu:.2f} s CPU ({c_cont:.2f} + {c_mu:.2f})")
    print(f"   max |mu| {max(np.max(np.abs(m)) for m in mu):.9f}; the branch ended: {br.stop_reason}")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--gearbox", action="store_true", help="the example gearbox's branch")
    ap.add_argument("--points", type=int, default=100, help="--gearbox: orbits on the branch")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--step", type=float, default=1e-3)
    ap.add_argument("--periods", type=int, default=50, help="recorded periods per sweep value")
    ap.add_argument("--transient", type=int, default=400, help="settling periods per sweep value")
    args = ap.parse_args(argv)
    if args.gearbox:
        return run_gearbox(args.points)
    run_hb()  # compile and warm up both paths
    run_sweeps(0.05, 10, 10)
    t_hb, t_sw = [], []
    for _ in range(args.repeats):
        t, br = run_hb()
        t_hb.append(t)
        t, up, down = run_sweeps(args.step, args.periods, args.transient)
        t_sw.append(t)
    folds = sorted(s.value for s in br.special if s.kind == "fold")
    i = int(np.argmax(np.abs(np.diff(up.peak_to_peak))))
    j = int(np.argmax(np.abs(np.diff(down.peak_to_peak))))
    up_jump = (up.values[i], up.values[i + 1])
    down_jump = (down.values[j + 1], down.values[j])
    print(f"HB: {len(br.values)} orbits, H = 15, with Floquet multipliers and special points")
    for s in br.special:
        print(f"   {s.kind:14s} Omega = {s.value:.6f}")
    print(f"sweeps: 2 x {len(up.values)} values (step {args.step:g}, {args.transient} + "
          f"{args.periods} periods each)")  # fmt: skip
    print(f"   up jump between Omega = {up_jump[0]:.4f} and {up_jump[1]:.4f}; "
          f"down jump between {down_jump[0]:.4f} and {down_jump[1]:.4f}")  # fmt: skip
    ok = up_jump[0] <= folds[1] <= up_jump[1] and down_jump[0] <= folds[0] <= down_jump[1]
    print(f"   HB folds inside the sweep brackets: {'yes' if ok else 'NO'}")
    mh, ms = statistics.median(t_hb), statistics.median(t_sw)
    print(f"wall time, median of {args.repeats}: HB {mh:.3f} s, sweeps {ms:.2f} s, "
          f"ratio {ms / mh:.0f}x (target >= 10x)")  # fmt: skip
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
