"""Gearbox speeds: the exudyn two-shaft gearbox with its mesh kinds, and the 6-DOF sweep.

1. The example gearbox (examples/gearbox_two_shafts.toml: two Timoshenko shafts of 8
   elements, four bearings, nonlinear two-flank mesh), `--periods` mesh periods x 256 RK44
   steps in exudyn, median of `--repeats`: steps per second with the Python mesh user
   function and with the linear matrix mesh (C++ only), and the ratio of their step times.
   A symbolic (C++-evaluated) mesh is not possible on 3D nodes in exudyn 1.13.6: any
   symbolic vector of 8 or more entries crashes the interpreter (the mesh of two
   NodeRigidBodyRxyz has 12); the script shows this in a subprocess.
2. The lumped lateral-torsional pair (6 DOF, seed pair on 5e8 N/m bearings) over a
   400-point speed sweep with the compiled standalone solver against the SDOF sweep of
   the same size (300 + 100 periods, 256 steps), side by side: time per trajectory-step
   and its ratio, against the SDOF kernel with lanes and with one lane (its structure
   when the target was set).

3. The slices' cost: the helical reducer (examples/helical_reducer.toml) with 1, 4, 12
   and 48 face-width slices, steps per second in the standalone solver and in exudyn.

    python benchmarks/bench_gearbox.py [--periods 1000] [--repeats 3]
"""

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import gearmbs as gm
from gearmbs.gearbox import GearboxConfig, lumped_pair_config
from gearmbs.lateral import simulate_lateral_batch

ROOT = Path(__file__).resolve().parents[1]

SYMBOLIC_12 = """
import exudyn as exu
esym = exu.symbolic
esym.SetRecording(True)
q = esym.Vector('q', [0.0] * 12)
print((q[0] * esym.Real(2.0) + q[5]))
"""


def exudyn_rates(periods, repeats):
    cfg = GearboxConfig.from_toml(ROOT / "examples" / "gearbox_two_shafts.toml")
    out = {}
    for mesh in ("python", "linear"):
        m = gm.mbs.GearboxModel(cfg, mesh=mesh)
        times = []
        for _ in range(repeats):
            r = m.simulate(periods=periods, transient=0, steps_per_period=256)
            times.append(r.wall_time)
        out[mesh] = statistics.median(times)
        print(f"exudyn, {mesh:6s} mesh: {periods * 256} steps, median {out[mesh]:.2f} s "
              f"({periods * 256 / out[mesh]:.0f} steps/s; runs {', '.join(f'{t:.2f}' for t in times)})")  # fmt: skip
    print(f"Python mesh / linear matrix mesh step time: {out['python'] / out['linear']:.2f} "
          f"(target for a symbolic mesh <= 1.30)")  # fmt: skip
    proc = subprocess.run([sys.executable, "-c", SYMBOLIC_12], capture_output=True, text=True)
    print(f"symbolic 12-entry vector in exudyn {__import__('exudyn').__version__}: "
          f"exit code {proc.returncode} ({'crash' if proc.returncode < 0 else 'ok'})")
    return out


def sweep_rates(repeats):
    p = gm.presets.seed_paper()
    kb = 5e8
    cfg = lumped_pair_config(p, ({"kxx": kb, "kyy": kb}, {"kxx": kb, "kyy": kb}), phase="time")
    Omegas = np.linspace(0.5, 3.5, 400)
    speeds = Omegas * p.omega0 / p.gear1.z
    d = p.dimensionless()
    sdof = [d.with_value("Omega", w) for w in Omegas]
    steps = 400 * (300 + 100) * 256
    simulate_lateral_batch(cfg, speeds[:2], periods=2, transient=2, steps_per_period=256, record="none")  # compile / cache load
    gm.simulate_batch(sdof[:2], periods=2, transient=2, steps_per_period=256)
    tl, ts, t1 = [], [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate_lateral_batch(cfg, speeds, periods=100, transient=300, steps_per_period=256, record="none")
        tl.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        gm.simulate_batch(sdof, periods=100, transient=300, steps_per_period=256)
        ts.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        gm.simulate_batch(sdof, periods=100, transient=300, steps_per_period=256, lanes=1)
        t1.append(time.perf_counter() - t0)
    ml, ms, m1 = statistics.median(tl), statistics.median(ts), statistics.median(t1)
    print(f"400-speed sweep, lumped 6-DOF pair: median {ml:.2f} s ({ml / steps * 1e9:.1f} wall-clock "
          f"ns per trajectory-step); SDOF with lanes: {ms:.2f} s ({ms / steps * 1e9:.1f} ns); "
          f"SDOF one trajectory at a time per core (the kernel before lanes): {m1:.2f} s "
          f"({m1 / steps * 1e9:.1f} ns)")  # fmt: skip
    print(f"6-DOF / SDOF per trajectory-step: {ml / m1:.2f} against the kernel before lanes, "
          f"{ml / ms:.2f} against the SDOF kernel with lanes (target <= 3)")  # fmt: skip
    return ml, ms


def slice_rates(periods, repeats, slices=(1, 4, 12, 48)):
    """Steps per second of the helical reducer (examples/helical_reducer.toml) against its
    number of face-width slices: the standalone kernel (one speed) and exudyn's Python mesh
    (a tenth of the periods: it evaluates every slice in Python)."""
    import dataclasses

    from gearmbs.lateral import simulate_lateral

    cfg = GearboxConfig.from_toml(ROOT / "examples" / "helical_reducer.toml")
    base = {}
    for n in slices:
        c = dataclasses.replace(cfg, meshes=(dataclasses.replace(cfg.meshes[0], slices=n),))
        simulate_lateral(c, 2, transient=0, steps_per_period=256)  # compile / cache load
        ts, te = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            simulate_lateral(c, periods, transient=0, steps_per_period=256)
            ts.append(time.perf_counter() - t0)
            te.append(gm.mbs.GearboxModel(c).simulate(max(periods // 10, 1), 0, 256).wall_time)
        rs = periods * 256 / statistics.median(ts)
        re = max(periods // 10, 1) * 256 / statistics.median(te)
        base.setdefault("s", rs)
        base.setdefault("e", re)
        print(f"helical reducer, {n:3d} slices: standalone {rs:9.0f} steps/s "
              f"({rs / base['s']:.2f} of one slice), exudyn {re:7.0f} steps/s "
              f"({re / base['e']:.2f} of one slice)")  # fmt: skip


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--periods", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    exudyn_rates(args.periods, args.repeats)
    sweep_rates(args.repeats)
    slice_rates(args.periods, args.repeats)


if __name__ == "__main__":
    main()
