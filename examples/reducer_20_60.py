"""A 20/60 reducer (examples/reducer_20_60.toml) from gear data to an engineer's answers.

Teeth, module, face width, bores, shafts and bearings only: masses, inertias, mesh
stiffness and damping come from the geometry and documented defaults, listed first. Writes
to the folder given (default gearmbs-output/reducer):

- ``description.txt``: every derived and default value;
- ``critical_speeds.csv`` and ``campbell.png``: labelled modes, order lines, crossings;
- ``dynamic_factor.png`` / ``.csv``: the computed dynamic factor (nonlinear and linear
  mesh) against ISO 6336-1 K_v (Method B) across speed, for the reducer and the seed pair;
- ``waterfall_dte_*.png``: run-ups through the first mesh-dominated critical speed, with
  the linear and the nonlinear mesh::

    python examples/reducer_20_60.py [OUT]

With ``GEARMBS_EXAMPLE_QUICK=1`` (the test suite's smoke run) the sweeps take 5 speeds and
the run-ups 0.02 s: the same code path, coarse figures.
"""

import math
import os
import sys
from pathlib import Path

import numpy as np

import gearmbs as gm
from gearmbs.gearbox.assembly import assemble, campbell
from gearmbs.analysis.critical_speeds import critical_speeds, default_orders, mode_labels
from gearmbs.analysis.dynamic_factor import iso_kv_for_mesh, linear_mesh_config, speed_sweep
from gearmbs.gearbox import GearboxConfig, lumped_pair_config
from gearmbs.io import save_csv, save_figure
from gearmbs.plotting import plot_campbell, plot_speed_sweep
from gearmbs.gearbox.runup import run_up

HERE = Path(__file__).resolve().parent
RPM = 2 * math.pi / 60
QUICK = os.environ.get("GEARMBS_EXAMPLE_QUICK") == "1"
POINTS = 5 if QUICK else 41
RAMP = 0.02 if QUICK else 0.2  # s


def dynamic_factor(cfg, name, out, rpm):
    """Nonlinear and linear sweeps with ISO K_v; figure and CSV; returns the peak speeds."""
    nl = speed_sweep(cfg, rpm, periods=20, transient=150, label="nonlinear")
    lin = speed_sweep(linear_mesh_config(cfg), rpm, periods=20, transient=150, label="linear mesh")
    iso = iso_kv_for_mesh(cfg, rpm)
    fig, _ = plot_speed_sweep([nl, lin], iso=iso,
                              title=f"{name}: dynamic factor against ISO 6336-1")
    save_figure(fig, out / f"dynamic_factor_{name}.png", close=True)
    cols = {"speed_rpm": rpm, "mesh_frequency_hz": nl.mesh_frequency_hz,
            "iso_resonance_ratio_N": iso.N, "iso_Kv": iso.Kv}  # fmt: skip
    cols.update(nl.columns())
    cols.update(lin.columns("_linear"))
    save_csv(out / f"dynamic_factor_{name}.csv", cols,
             f"{name}: ISO n_E1 = {iso.details['n_E1_input_rpm']:.6g} input rpm")  # fmt: skip
    nE = iso.details["n_E1_input_rpm"]
    k = int(np.argmax(lin.dynamic_factor))
    print(f"{name}: ISO n_E1 = {nE:.6g} input rpm, N_S = {iso.N_S:.3f}; linear dynamic factor "
          f"peaks at N = {rpm[k] / nE:.3f} ({lin.dynamic_factor[k]:.3f}; ISO K_v there "
          f"{iso.Kv[k]:.3f}), nonlinear peak {nl.dynamic_factor.max():.3f} at N = "
          f"{rpm[int(np.argmax(nl.dynamic_factor))] / nE:.3f}")  # fmt: skip
    return nE


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "gearmbs-output/reducer")
    out.mkdir(parents=True, exist_ok=True)
    cfg = GearboxConfig.from_toml(HERE / "reducer_20_60.toml")
    text = cfg.describe()
    gm.io.save_text(out / "description.txt", text + "\n")
    print(text)

    a = assemble(cfg)
    speeds = np.linspace(0.0, 35000 * RPM, 36)
    cb = campbell(a, speeds)
    orders = default_orders(cfg)
    cs = critical_speeds(a, speeds, orders=orders, campbell_data=cb)
    cs.to_csv(out / "critical_speeds.csv")
    fig, _ = plot_campbell(cb, orders=orders, labels=mode_labels(a, 12), critical=cs)
    save_figure(fig, out / "campbell.png", close=True)
    print(cs.table(max_rows=12))
    first = cs.first_mesh_dominated("mesh mesh")
    print(f"first mesh-dominated critical speed of the mesh order: {first.rpm:.6g} rpm "
          f"({first.frequency_hz:.6g} Hz, {first.label})")

    nE = dynamic_factor(cfg, "reducer", out, np.linspace(3000, 33000, POINTS))
    seed = lumped_pair_config(gm.presets.seed_paper(), ({"kxx": 8e8, "kyy": 5e8},
                                                        {"kxx": 6e8, "kyy": 4e8}))  # fmt: skip
    seed_nE = iso_kv_for_mesh(seed, [1.0]).details["n_E1_input_rpm"]
    dynamic_factor(seed, "seed_pair", out, np.linspace(0.4, 2.4, POINTS) * seed_nE)

    # the linear mesh meets the table's critical speed; the nonlinear one (backlash,
    # contact loss at resonance) softens and peaks lower on a run-up
    lo, hi = 0.8 * first.rpm, 1.2 * first.rpm
    for name, c in (("linear_mesh", linear_mesh_config(cfg)), ("nonlinear", cfg)):
        wf = run_up(c, lo, hi, RAMP).waterfall()
        title = f"run-up {lo:.0f} to {hi:.0f} rpm in {RAMP:g} s, {name}: DTE"
        fig, _ = wf.plot("dte", orders=orders, critical=[r.rpm for r in cs], title=title)
        save_figure(fig, out / f"waterfall_dte_{name}.png", close=True)
        trk = wf.order(first.factor, "mesh_force")
        k = int(np.argmax(trk))
        print(f"run-up {lo:.0f} -> {hi:.0f} rpm in {RAMP:g} s, {name}: mesh-order force peak "
              f"{trk[k]:.5g} N at {wf.rpm[k]:.6g} rpm (table {first.rpm:.6g} rpm, window "
              f"{wf.resolution_rpm:.4g} rpm)")  # fmt: skip
    print(f"figures and tables in {out}/")
