"""A single-stage gearbox on two flexible shafts and four bearings (examples/gearbox_two_shafts.toml).

Writes to the folder given (default: gearmbs-output/gearbox):
modes.txt (natural frequencies and mode kinds), campbell.png, response.png (DTE and
bearing-force spectra over mesh orders from the exudyn model), speed_sweep.png/.csv
(dynamic response across input speed from the compiled standalone solver)::

    python examples/gearbox_two_shafts.py [OUT]
"""

import os
import sys
from pathlib import Path

import numpy as np

import gearmbs as gm
from gearmbs.gearbox.assembly import campbell
from gearmbs.gearbox import GearboxConfig
from gearmbs.io import save_csv
from gearmbs.lateral import simulate_lateral, simulate_lateral_batch
from gearmbs.plotting import pyplot as _plt

HERE = Path(__file__).resolve().parent

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "gearmbs-output/gearbox")
    out.mkdir(parents=True, exist_ok=True)
    cfg = GearboxConfig.from_toml(HERE / "gearbox_two_shafts.toml")
    model = gm.mbs.GearboxModel(cfg)
    md = model.modes()
    table = md.table()
    gm.io.save_text(out / "modes.txt", table + "\n")
    print("\n".join(table.splitlines()[:13]))

    # GEARMBS_EXAMPLE_QUICK=1: the test suite's smoke run (same code, coarser grids)
    quick = os.environ.get("GEARMBS_EXAMPLE_QUICK") == "1"
    z1 = cfg.gear("pinion").teeth
    speeds = np.linspace(1.0, 800.0, 9 if quick else 41)
    fig, _ = campbell(model.assembly, speeds).plot(
        orders=[("1x", 1.0), (f"mesh ({z1}x)", float(z1))])  # fmt: skip
    fig.savefig(out / "campbell.png", dpi=120)

    n = 10 if quick else 40
    res = model.simulate(periods=n, transient=n, steps_per_period=256)
    ref = simulate_lateral(cfg, periods=n, transient=n, steps_per_period=256)
    diff = np.max(np.abs(res.delta - ref.delta)) / np.ptp(ref.delta)
    print(f"exudyn vs standalone DTE: {diff:.2e} of its peak-to-peak; "
          f"{n * 256 * 2 / res.wall_time:.0f} exudyn steps/s")  # fmt: skip
    fig, _ = res.plot(title="two-shaft gearbox at 300 rad/s (exudyn)")
    fig.savefig(out / "response.png", dpi=120)
    res.to_npz(out / "response.npz")

    # the slowest speed has the longest step: 800 steps per mesh period keep RK4 stable
    # down to 100 rad/s (the shafts' axial modes near 72 kHz set the limit)
    sweep_speeds = np.linspace(100.0, 700.0, 7 if quick else 31)
    b = simulate_lateral_batch(cfg, sweep_speeds, periods=5 if quick else 20,
                               transient=10 if quick else 40, steps_per_period=800)
    mesh_hz = sweep_speeds * z1 / (2 * np.pi)
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(mesh_hz, b.peak_to_peak() * 1e6, "o-", label="peak-to-peak")
    ax.plot(mesh_hz, 2 * np.sqrt(2) * b.rms() * 1e6, "s--", label="2 sqrt(2) RMS")
    for f in md.frequency_hz[:12]:
        if mesh_hz[0] <= f <= mesh_hz[-1]:
            ax.axvline(f, color="0.8", lw=0.8)
    ax.set_xlabel("mesh frequency (Hz); grey: natural frequencies")
    ax.set_ylabel("DTE (um)")
    ax.legend()
    ax.set_title("dynamic response across speed (standalone solver)")
    fig.tight_layout()
    fig.savefig(out / "speed_sweep.png", dpi=120)
    save_csv(out / "speed_sweep.csv", {"input_speed_rad_s": sweep_speeds, "mesh_hz": mesh_hz,
                                        "dte_peak_to_peak_m": b.peak_to_peak(),
                                        "dte_rms_m": b.rms()})  # fmt: skip
    print(f"wrote {out}")
