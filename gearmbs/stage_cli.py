"""``gearmbs gearbox STAGE.toml modes | campbell | simulate`` for a planetary stage."""

from pathlib import Path

import numpy as np

from .errors import GearParameterError


def stage_command(cfg, action, out, periods=50, transient=50, steps_per_period=256,
                  max_speed=None, num=41):  # fmt: skip
    """Run one CLI action on a stage config and write its files into `out`."""
    import gearmbs as gm
    from .io import save_csv, save_figure
    from .planetary.dynamics import static_solution
    from .planetary.plotting import plot_campbell, plot_load_shares, plot_mesh_forces

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    st = cfg.planetary[0]
    m = gm.mbs.GearboxModel(cfg)
    if action == "modes":
        md = m.modes()
        (out / "modes.txt").write_text(md.table() + "\n")
        save_csv(out / "modes.csv", {"omega_rad_s": md.omega, "f_hz": md.frequency_hz,
                                     "central_rotation": md.fractions[:, 0],
                                     "central_translation": md.fractions[:, 1],
                                     "planets": md.fractions[:, 2]},
                 "kinds: " + " ".join(md.kind))  # fmt: skip
        print(md.table())
    elif action == "campbell":
        if m.forces.ratios["carrier"] == 0:
            raise GearParameterError(f"planetary[{st.name}].carrier.torsional_stiffness",
                                     st.carrier.torsional_stiffness,
                                     "0 for a Campbell diagram over carrier speed (this stage "
                                     "holds its carrier: its modes do not depend on the speed "
                                     "in the planar model; see `modes`)")  # fmt: skip
        wc = m.forces.speeds["carrier"]
        top = max_speed or 2.5 * (wc if wc else 100.0)
        speeds = np.linspace(0.0, top, num)
        cb = m.campbell(speeds)
        rel = m.forces.ratios["sun"] - m.forces.ratios["carrier"]
        wcr = m.forces.ratios["carrier"]
        order = st.sun.teeth * abs(rel / wcr) if wcr else None
        fig, _ = plot_campbell(cb, order)
        save_figure(fig, out / "campbell.png", close=True)
        cols = {"carrier_speed_rad_s": speeds}
        for j in range(cb.frequencies.shape[1]):
            cols[f"mode{j + 1}_hz"] = cb.frequencies[:, j] / (2 * np.pi)
        save_csv(out / "campbell.csv", cols, "kinds at the top speed: " + " ".join(cb.kind[-1]))
        print(f"campbell.png and campbell.csv in {out}/")
    elif action == "simulate":
        res = m.simulate(periods=periods, transient=transient, steps_per_period=steps_per_period)
        cols = {"t_s": res.t}
        cols.update({f"{n}_N": F for n, F in res.mesh_force.items()})
        save_csv(out / "mesh_forces.csv", cols)
        res.to_npz(out / "planetary.npz")
        fig, _ = plot_mesh_forces(res)
        save_figure(fig, out / "mesh_forces.png", close=True)
        static = static_solution(m.forces).sharing
        fig, _ = plot_load_shares(static, res.load_sharing)
        save_figure(fig, out / "load_shares.png", close=True)
        for n, F in res.mesh_force.items():
            print(f"{n}: mean {F.mean():.5g} N, peak-to-peak {np.ptp(F):.4g} N")
        print("load shares (static):  " + " ".join(f"{s:.4f}" for s in static.shares)
              + f"  K_gamma {static.K_gamma:.4f}")
        dyn = res.load_sharing
        print("load shares (dynamic): " + " ".join(f"{s:.4f}" for s in dyn.shares)
              + f"  K_gamma {dyn.K_gamma:.4f} (peak {res.K_gamma_peak:.4f})")
        print(f"mesh_forces.csv, planetary.npz, mesh_forces.png, load_shares.png in {out}/ "
              f"({res.wall_time:.2f} s in exudyn)")
    else:
        raise GearParameterError("action", action,
                                 "modes, campbell or simulate for a planetary stage (for "
                                 "orbits by harmonic balance use gm.frequency_response_hb)")  # fmt: skip
    return 0
