"""Speed of the exudyn mesh connectors and the SDOF solver on the same run.

1000 mesh periods x 100 RK4 steps of the seed_paper preset (Omega = 0.85, sigma = 0.2,
Table 1 error): the Python user function, the symbolic user function, exudyn's built-in
linear SpringDamperExt (no user function, same factors; a different, linear model, so
only its speed is compared) and the SDOF solver (one trajectory, and a batch of 8).
Repeats are interleaved and medians reported.

    python benchmarks/bench_connector.py [--repeats 5]
"""

import argparse
import dataclasses
import statistics
import time

import gearmbs as gm
from gearmbs.mbs import GearPairModel

PERIODS, N = 1000, 100


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    ph = gm.presets.seed_paper()
    d = ph.dimensionless()
    steps = PERIODS * N
    models = {uf: GearPairModel(ph, user_function=uf) for uf in ("python", "symbolic", "none")}
    # where the symbolic connector's time goes: the same connector without e(t)
    models["symbolic, no e(t)"] = GearPairModel(dataclasses.replace(ph, error=()))
    gm.simulate_batch([d], periods=PERIODS, transient=0, steps_per_period=N)  # compile outside the timing
    times = {k: [] for k in (*models, "sdof", "sdof x8")}
    for _ in range(args.repeats):
        for uf, m in models.items():
            times[uf].append(m.simulate(PERIODS, 0, N).wall_time)
        t0 = time.perf_counter()
        gm.simulate_batch([d], periods=PERIODS, transient=0, steps_per_period=N)
        times["sdof"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        gm.simulate_batch([d] * 8, periods=PERIODS, transient=0, steps_per_period=N)
        times["sdof x8"].append((time.perf_counter() - t0) / 8)
    med = {k: statistics.median(v) for k, v in times.items()}
    sps = {k: steps / v for k, v in med.items()}
    labels = {
        "python": "exudyn + Python user function",
        "symbolic": "exudyn + symbolic user function",
        "none": "exudyn built-in linear connector",
        "symbolic, no e(t)": "(symbolic user function without e(t))",
        "sdof": "SDOF rk4, 1 trajectory",
        "sdof x8": "SDOF rk4, batch of 8 (per trajectory)",
    }
    print(f"{PERIODS} mesh periods x {N} steps = {steps} steps; median of {args.repeats}")
    for k, lab in labels.items():
        print(f"  {lab:40s} {med[k] * 1e3:9.1f} ms  {sps[k]:12.3g} steps/s")
    r1 = sps["symbolic"] / sps["python"]
    r2 = sps["symbolic"] / sps["none"]
    for label, ratio, target in (
        ("symbolic / python speed:         ", r1, 3.0),
        ("symbolic / built-in linear speed:", r2, 0.55),
    ):
        verdict = "OK" if ratio >= target else "MISSED"
        print(f"{label} {ratio:6.2f}  (target >= {target:g})  {verdict}")
    print(f"SDOF / symbolic speed:            {sps['sdof'] / sps['symbolic']:6.1f}")
    print(
        "The symbolic tree has no common-subexpression elimination: the dead zone reads\n"
        "x - e(t) twice, so the three error harmonics cost 6 cosines, e'(t) 3 more, k(t) 1."
    )


if __name__ == "__main__":
    main()
