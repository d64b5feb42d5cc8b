"""A helical reducer on flexible shafts (examples/helical_reducer.toml): statics and dynamics.

Prints and writes to the folder given (default: gearmbs-output/helical):

- the thrust-bearing forces against ``F_t tan(beta)`` and the tilt of the shafts at the
  gears under the input torque;
- the load distribution across the face (face-width slices through the dead zone, the
  shafts' own deflection included) as built, with lead crowning and with a misalignment,
  and each face load factor K_H_beta (``face_load.png``, ``face_load.csv``);
- the natural frequencies (``modes.txt``);
- a run of the nonlinear sliced mesh in the standalone solver (the face load factor over
  time) and, with 6 slices, in exudyn at equal steps, ``dte.png``::

    python examples/helical_reducer.py [OUT]
"""

import dataclasses
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import gearmbs as gm  # noqa: E402
from gearmbs.gearbox import GearboxConfig  # noqa: E402
from gearmbs.gearbox.assembly import assemble, modes  # noqa: E402
from gearmbs.gearbox.solver import simulate_lateral  # noqa: E402
from gearmbs.io import save_csv  # noqa: E402

HERE = Path(__file__).resolve().parent


def with_mesh(cfg, **changes):
    """`cfg` with its one mesh changed (slices, lead keys)."""
    return dataclasses.replace(cfg, meshes=(dataclasses.replace(cfg.meshes[0], **changes),))


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "gearmbs-output/helical")
    out.mkdir(parents=True, exist_ok=True)
    cfg = GearboxConfig.from_toml(HERE / "helical_reducer.toml")
    p = cfg.gear("pinion")
    T = cfg.input_torque
    Ft = T / p.pitch_radius
    print(f"{cfg.meshes[0].slices} face-width slices; F_t = {Ft:.1f} N at the reference circle, "
          f"F_t tan(beta) = {Ft * math.tan(math.radians(p.helix_angle)):.1f} N")

    a = assemble(cfg)
    q, loads = a.contact_static_state()
    for b, i in a.bearings:
        if b.kzz > 0:
            print(f"thrust bearing {b.name}: {-b.kzz * q[6 * i + 2]:+.1f} N along z")
    for g, i in a.gear_node.items():
        tilt = math.hypot(q[6 * i + 3], q[6 * i + 4])
        print(f"tilt of the shaft at {g}: {tilt * 1e6:.2f} urad")

    cases = {"as built": {}, "lead crowning 10 um": {"lead_crowning": 10e-6},
             "misalignment 0.2 mrad": {"misalignment": 2e-4}}  # fmt: skip
    fig, ax = plt.subplots(figsize=(6, 3.5))
    rows = []
    for label, change in cases.items():
        _, fl = assemble(with_mesh(cfg, **change)).contact_static_state()
        fl = fl["mesh"]
        print(f"{label:24s} K_H_beta = {fl.face_load_factor:.3f}, contact over "
              f"{fl.contact_width * 1e3:.1f} of {fl.face_width * 1e3:.0f} mm")
        ax.plot(fl.z * 1e3, fl.line_load / 1e3, label=f"{label} (K_Hb {fl.face_load_factor:.2f})")
        rows.append(fl.line_load)
    ax.set_xlabel("position across the face (mm)")
    ax.set_ylabel("line load (N/mm)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "face_load.png", dpi=120)
    cols = {"z_m": fl.z, **{f"line_load_N_per_m {k}": r for k, r in zip(cases, rows)}}
    save_csv(out / "face_load.csv", cols, "helical reducer: line load across the face")

    (out / "modes.txt").write_text(modes(a).table() + "\n")

    # dynamics: every slice its own contact, the stiffness staggered across the face
    s = simulate_lateral(cfg, periods=10, transient=20, steps_per_period=256)
    kh = s.face_load_factor("mesh")
    print(f"standalone, {cfg.meshes[0].slices} slices: DTE {np.ptp(s.delta) * 1e6:.2f} um peak to "
          f"peak, K_H_beta over time {np.nanmin(kh):.3f} .. {np.nanmax(kh):.3f}")
    few = with_mesh(cfg, slices=6)  # exudyn evaluates the slices in Python: fewer of them
    s6 = simulate_lateral(few, periods=6, transient=4, steps_per_period=256)
    e = gm.mbs.GearboxModel(few).simulate(periods=6, transient=4, steps_per_period=256)
    err = np.max(np.abs(e.delta - s6.delta)) / np.ptp(s6.delta)
    print(f"6 slices, exudyn ({e.wall_time:.1f} s) vs standalone at equal steps: "
          f"max |d delta| / peak-to-peak = {err:.1e}")
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
    ax.plot(s.t * 1e3, s.delta * 1e6, label=f"standalone, {cfg.meshes[0].slices} slices")
    ax.plot(s6.t * 1e3, s6.delta * 1e6, label="standalone, 6 slices")
    ax.plot(e.t * 1e3, e.delta * 1e6, "--", label="exudyn, 6 slices")
    ax.set_ylabel("mesh deflection (um)")
    ax.legend(fontsize=8)
    bx.plot(s.t * 1e3, kh)
    bx.set_xlabel("t (ms)")
    bx.set_ylabel("K_H_beta")
    fig.tight_layout()
    fig.savefig(out / "dte.png", dpi=120)
