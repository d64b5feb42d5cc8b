"""The same work timed on two source trees side by side: is this revision any slower?

Runs each case in a fresh interpreter per tree (numba caches warmed first, not timed; the
median of three calls per interpreter), alternating trees, and prints the medians over the
repeats and the ratio new/old:

- ``sweep``: the 400-point Omega sweep of bench_sweep.py (batched SDOF RK4, 300 + 100
  mesh periods, 256 steps per period);
- ``gearbox``: the example gearbox in the standalone compiled solver, 8 input speeds,
  20 + 20 mesh periods;
- ``hb``: a harmonic-balance branch of the oscillator from Omega 0.5 to 1.5.

    python benchmarks/compare_revisions.py OLD_TREE [NEW_TREE] [--repeats 5]

``OLD_TREE`` is a checkout of the older revision (``git worktree add /tmp/old REV``);
``NEW_TREE`` defaults to this repository.
"""

import argparse
import statistics
import subprocess
import sys
from pathlib import Path

CASES = {
    "sweep": """
import gearmbs as gm, numpy as np
p = gm.DimensionlessParams(zeta=0.05, Omega=1.0, F0=1.6, b=5.0, stiffness=[(0.2, 0.0)],
                           error=[(3.45, 0.0), (0.26, 3.141592653589793), (0.45, 0.0)])
plist = [p.with_value("Omega", w) for w in np.linspace(0.5, 3.5, 400)]
run = lambda: gm.simulate_batch(plist, periods=100, transient=300, steps_per_period=256)
""",
    "gearbox": """
import gearmbs as gm, numpy as np
cfg = gm.gearbox.GearboxConfig.from_toml(ROOT + "/examples/gearbox_two_shafts.toml")
speeds = np.linspace(200.0, 400.0, 8)
run = lambda: gm.lateral.simulate_lateral_batch(cfg, speeds, periods=20, transient=20,
                                                steps_per_period=320)
""",
    "hb": """
import gearmbs as gm
p = gm.DimensionlessParams(zeta=0.05, Omega=0.5, F0=0.1, b=1.0, stiffness=[(0.1, 0.0)],
                           error=[(0.05, 0.0)])
run = lambda: gm.frequency_response_hb(p, "Omega", 0.5, 1.5, harmonics=15)
""",
}

TIMER = """
import sys, time, warnings
warnings.simplefilter("ignore")
ROOT = sys.argv[1]
sys.path.insert(0, ROOT)
{setup}
run()  # warm (numba cache load, first-call costs)
times = []
for _ in range(3):
    t = time.perf_counter(); run(); times.append(time.perf_counter() - t)
print(sorted(times)[1])  # the median of three calls in this interpreter
"""


def time_case(tree, case):
    code = TIMER.format(setup=CASES[case])
    out = subprocess.run([sys.executable, "-c", code, str(tree)], capture_output=True,
                         text=True, cwd=tree)  # fmt: skip
    if out.returncode != 0:
        raise RuntimeError(f"{case} on {tree} failed:\n{out.stderr[-2000:]}")
    return float(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path, nargs="?", default=Path(__file__).resolve().parents[1])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cases", default=",".join(CASES))
    args = ap.parse_args(argv)
    print(f"old: {args.old}\nnew: {args.new}\n")
    print(f"{'case':8s} {'old median (s)':>15s} {'new median (s)':>15s} {'new/old':>8s}")
    for case in args.cases.split(","):
        times = {"old": [], "new": []}
        for _ in range(args.repeats):
            for key in ("old", "new"):
                times[key].append(time_case(getattr(args, key), case))
        mo, mn = statistics.median(times["old"]), statistics.median(times["new"])
        print(f"{case:8s} {mo:15.4f} {mn:15.4f} {mn / mo:8.3f}", flush=True)


if __name__ == "__main__":
    main()
