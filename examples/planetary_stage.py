"""A four-planet stage: sun input, ring held, carrier output (examples/planetary_stage.toml).

Prints the mode-type table, the mesh phases, the mesh forces of all planets and the load
shares (static and dynamic, planet 1 with a 10 um pin error); writes modes.txt,
campbell.png, mesh_forces.png and load_shares.png to the folder given (default
gearmbs-output/planetary; the figures in docs/ come from ``python
examples/planetary_stage.py docs/planetary``)::

    python examples/planetary_stage.py [OUT]
"""

import os
import sys
from pathlib import Path

import numpy as np

import gearmbs as gm
from gearmbs.gearbox import GearboxConfig
from gearmbs.io import save_figure
from gearmbs.planetary.dynamics import static_solution
from gearmbs.planetary.plotting import plot_campbell, plot_load_shares, plot_mesh_forces

HERE = Path(__file__).resolve().parent

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "gearmbs-output/planetary")
    out.mkdir(parents=True, exist_ok=True)
    cfg = GearboxConfig.from_toml(HERE / "planetary_stage.toml")
    m = gm.mbs.GearboxModel(cfg)
    md = m.modes()
    gm.io.save_text(out / "modes.txt", md.table() + "\n")
    print(md.table())
    print("mesh phases (fractions of a mesh period):")
    for name, g in m.mesh_phases().items():
        print(f"  {name:22s} {g:.4f}")

    f = m.forces
    # GEARMBS_EXAMPLE_QUICK=1: the test suite's smoke run (same code, coarser grids)
    quick = os.environ.get("GEARMBS_EXAMPLE_QUICK") == "1"
    speeds = np.linspace(0.0, 2.5 * f.speeds["carrier"], 6 if quick else 26)
    cb = m.campbell(speeds)
    order = cfg.planetary[0].sun.teeth * abs((f.ratios["sun"] - f.ratios["carrier"]) / f.ratios["carrier"])
    fig, _ = plot_campbell(cb, order)
    save_figure(fig, out / "campbell.png", close=True)

    res = m.simulate(periods=10 if quick else 50, transient=30 if quick else 150,
                     steps_per_period=64)
    fig, _ = plot_mesh_forces(res)
    save_figure(fig, out / "mesh_forces.png", close=True)
    static = static_solution(f).sharing
    fig, _ = plot_load_shares(static, res.load_sharing)
    save_figure(fig, out / "load_shares.png", close=True)
    for name, F in res.mesh_force.items():
        print(f"{name:22s} mean {F.mean():8.2f} N  peak-to-peak {np.ptp(F):7.2f} N")
    print("load shares, static: ", np.round(static.shares, 4), f"K_gamma {static.K_gamma:.4f}")
    dyn = res.load_sharing
    print("load shares, dynamic:", np.round(dyn.shares, 4), f"K_gamma {dyn.K_gamma:.4f}, "
          f"instantaneous peak {res.K_gamma_peak:.4f}")
    print(f"figures in {out}/ ({res.wall_time:.1f} s in exudyn)")
