"""The exudyn gear pair against the standalone SDOF solver, with physical outputs.

Builds the two-rotor model of Eq. 1 from the seed_paper preset (3D rigid rotors, symbolic
mesh connector), runs it, and overlays its reduced u(tau) on the SDOF solution::

    python examples/exudyn_gear_pair.py [OUT]
"""

import sys
from pathlib import Path

import numpy as np

import gearmbs as gm
from gearmbs.mbs import GearPairModel
from gearmbs.plotting import plot_overlay

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "gearmbs-output")
    out.mkdir(parents=True, exist_ok=True)
    phys = gm.presets.seed_paper(Omega=1.3, T1=200.0)  # period-2 with impacts
    model = GearPairModel(phys, rotors="3d", user_function="symbolic")
    res = model.simulate(periods=10, transient=100, steps_per_period=256)
    ref = gm.simulate(phys.dimensionless(), periods=10, transient=100, steps_per_period=256)
    err = np.max(np.abs(res.u - ref.u)) / np.ptp(ref.u)
    print(f"exudyn ({res.wall_time:.2f} s) vs SDOF: max |du| / peak-to-peak = {err:.1e}")
    print(
        f"mean mesh force {res.mesh_force.mean():.1f} N (Fm = {phys.Fm:.1f} N), "
        f"peak {res.mesh_force.max():.1f} N; input speed {res.omega1.mean() * 30 / np.pi:.0f} rpm"
    )
    fig = plot_overlay(
        ref.tau,
        ref.u,
        res.u,
        labels=("SDOF rk4", "exudyn 3d/symbolic"),
        title="seed_paper preset at Omega = 1.3, T1 = 200 N m",
    )
    fig.savefig(out / "exudyn_gear_pair.png", dpi=120)
    gm.io.save_npz(
        out / "exudyn_gear_pair.npz",
        dict(
            t=res.t,
            theta1=res.theta1,
            theta2=res.theta2,
            x=res.x,
            q=res.q,
            mesh_force=res.mesh_force,
        ),
        physical=phys,
    )
    print(f"wrote {out}/exudyn_gear_pair.png and .npz")
