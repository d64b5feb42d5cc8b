"""Planetary stage speed: the 4-planet example stage in exudyn and in the standalone solver.

examples/planetary_stage.toml (4 planets, 8 nonlinear meshes, pins in the carrier frame),
`--periods` mesh periods (default 1000) x `--steps` RK4 steps per mesh period (default 64):
steps per second of exudyn's RK44 with the Python user functions and of the standalone
compiled RK4 (numba), and, per mesh, the ratio to the parallel-axis pair (the lumped
lateral-torsional seed pair on bearings, one mesh, the same step count) in exudyn and in the
compiled standalone solver: ``(stage steps/s x 8) / (pair steps/s x 1)``.

    python benchmarks/bench_planetary.py [--periods 1000] [--steps 64]
"""

import argparse
from pathlib import Path

import gearmbs as gm
from gearmbs.gearbox import GearboxConfig, lumped_pair_config
from gearmbs.lateral import simulate_lateral_batch
from gearmbs.planetary.dynamics import simulate_stage

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--periods", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=64)
    args = ap.parse_args(argv)
    P, N = args.periods, args.steps
    steps = P * N
    cfg = GearboxConfig.from_toml(ROOT / "examples" / "planetary_stage.toml")
    meshes = 2 * cfg.planetary[0].planets
    r = gm.mbs.GearboxModel(cfg).simulate(periods=P, transient=0, steps_per_period=N)
    exu_stage = steps / r.wall_time
    simulate_stage(cfg, periods=2, transient=0, steps_per_period=N)  # load the compiled kernel
    r = simulate_stage(cfg, periods=P, transient=0, steps_per_period=N)
    sa_stage = steps / r.wall_time

    pair = lumped_pair_config(gm.presets.seed_paper(), ({"kxx": 5e8, "kyy": 5e8},
                                                         {"kxx": 5e8, "kyy": 5e8}))  # fmt: skip
    r = gm.mbs.GearboxModel(pair).simulate(periods=P, transient=0, steps_per_period=N)
    exu_pair = steps / r.wall_time
    simulate_lateral_batch(pair, None, periods=2, transient=0, steps_per_period=N)  # compile
    import time

    t0 = time.perf_counter()
    simulate_lateral_batch(pair, None, periods=P, transient=0, steps_per_period=N)
    sa_pair = steps / (time.perf_counter() - t0)
    print(f"{P} mesh periods x {N} steps ({steps} steps), {meshes} stage meshes")
    print("| model | stage steps/s | pair steps/s | stage/pair per mesh |")
    print("|---|---|---|---|")
    print(f"| exudyn RK44, Python user functions | {exu_stage:.4g} | {exu_pair:.4g} | "
          f"{exu_stage * meshes / exu_pair:.3f} |")
    print(f"| standalone RK4, compiled (numba) | {sa_stage:.4g} | {sa_pair:.4g} | "
          f"{sa_stage * meshes / sa_pair:.4f} |")


if __name__ == "__main__":
    main()
