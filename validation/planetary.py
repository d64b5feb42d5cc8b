"""Validation of the planetary-stage models (Lin & Parker's lumped model and its structure).

``python -m validation.planetary --out validation/planetary-report`` writes ``report.md``,
``results.json`` and plots. Each check compares against a closed form or an independent
method and states its tolerance; the fast subset lives in ``tests/test_planetary.py``.
"""

import json
import math
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

import gearmbs as gm
from gearmbs.gearbox import GearboxConfig
from gearmbs.io import atomic_path, save_figure
from gearmbs.planetary.dynamics import simulate_stage, static_solution
from gearmbs.planetary.lumped import (deflection_vectors, lumped_campbell, lumped_modes,
                                      rigid_rotations, stage_matrices)  # fmt: skip
from gearmbs.planetary.plotting import plot_campbell, plot_load_shares, plot_mesh_forces

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "planetary_stage.toml"


@dataclass
class Check:
    name: str
    measured: float
    tolerance: float
    detail: str

    @property
    def passed(self):
        return bool(self.measured <= self.tolerance)


def _table(N, teeth, **over):
    zs, zp, zr = teeth
    d = dict(name="stage", planets=N, module=3e-3,
             sun=dict(teeth=zs, mass=2.0, polar_inertia=4e-3, bearing=dict(k=1e8)),
             ring=dict(teeth=zr, mass=8.0, polar_inertia=0.2, torsional_stiffness=1e8,
                       bearing=dict(k=1e8)),
             carrier=dict(mass=6.0, polar_inertia=0.1, bearing=dict(k=1e8)),
             planet=dict(teeth=zp, mass=1.0, polar_inertia=1.5e-3, bearing=dict(k=1e8)),
             # undamped meshes unless a check says otherwise (the gearbox default is 0.05)
             sun_mesh=dict(stiffness=5e8, damping_ratio=0.0),
             ring_mesh=dict(stiffness=5e8, damping_ratio=0.0))  # fmt: skip
    for k, v in over.items():
        d[k] = {**d[k], **v} if isinstance(v, dict) and isinstance(d.get(k), dict) else v
    return d


def _config(N, teeth, op=None, **over):
    op = op if op is not None else dict(input="stage.sun", load="stage.carrier",
                                        input_torque=200.0, input_speed=200.0)  # fmt: skip
    return GearboxConfig.from_dict({"planetary": [_table(N, teeth, **over)], "operation": op})


TEETH = {3: (24, 24, 72), 4: (30, 20, 70), 5: (30, 20, 70), 6: (30, 24, 78)}


def structured_modes():
    out = []
    for N in (3, 4, 5, 6):
        st = _config(N, TEETH[N]).planetary[0]
        m = lumped_modes(st)
        worst = 0.0
        for j, kind in enumerate(m.kind):
            v = m.shapes[:, j] / np.abs(m.shapes[:, j]).max()
            if kind == "rotational":
                P = v[9:].reshape(N, 3)
                worst = max(worst, np.abs(P - P[0]).max(), np.abs(v[[0, 1, 3, 4, 6, 7]]).max())
            elif kind == "planet":
                worst = max(worst, np.abs(v[:9]).max())
            elif kind == "translational":
                worst = max(worst, np.abs(v[[2, 5, 8]]).max())
            else:
                worst = 1.0
        counts = {k: m.kind.count(k) for k in ("rotational", "translational", "planet")}
        want = {"rotational": 5, "translational": 12, "planet": 3 * (N - 3)}
        out.append(Check(f"structured modes, N = {N}", worst if counts == want else 1.0, 1e-10,
                         f"kinds {counts} (+1 rigid rotation); largest amplitude that the "
                         "structure forbids, relative to the mode's largest"))  # fmt: skip
    return out


def exudyn_linearisation(out_dir):
    out = []
    cfg = GearboxConfig.from_toml(EXAMPLE)
    st = cfg.planetary[0]
    m = gm.mbs.GearboxModel(cfg)
    me, ml = m.modes(), lumped_modes(st)
    out.append(Check("exudyn modes = lumped model (example stage)",
                     float(np.abs(me.omega / ml.omega - 1).max()), 1e-6,
                     f"{len(ml.omega)} modes; kinds equal: {me.kind == ml.kind}"))  # fmt: skip
    W = np.linspace(0.0, 2.5 * m.forces.speeds["carrier"], 21)
    ce, cl = m.campbell(W), lumped_campbell(st, W)
    shift = float(np.abs(cl.frequencies[-1] / cl.frequencies[0] - 1).max())
    out.append(Check("exudyn Campbell (turning carrier, planets as bodies) = gyroscopic lumped "
                     "model M, W G, K - W^2 K_Omega",
                     float(np.abs(ce.frequencies / cl.frequencies - 1).max()), 1e-6,
                     f"21 carrier speeds to {W[-1]:.0f} rad/s; largest frequency shift by the "
                     f"speed {shift:.2e}"))  # fmt: skip
    wc = m.forces.ratios["carrier"]
    order = st.sun.teeth * abs((m.forces.ratios["sun"] - wc) / wc)
    fig, _ = plot_campbell(ce, order)
    save_figure(fig, out_dir / "campbell.png", close=True)
    return out


def kinematics():
    out = []
    for held, want in (("ring", 1 + 70 / 30), ("carrier", -70 / 30)):
        over = {"ring": dict(torsional_stiffness=1e9 if held == "ring" else 0.0),
                "carrier": dict(torsional_stiffness=1e9 if held == "carrier" else 0.0)}
        st = _config(4, TEETH[4], op={}, **over).planetary[0]
        R = rigid_rotations(st)[:, 0]
        rc = st.carrier.pitch_radius
        rbs, rbr, _, _ = st.base_radii
        ratio = (R[8] / rbs) / ((R[2] / rc) if held == "ring" else (R[5] / rbr))
        out.append(Check(f"rigid rotation with the {held} held: Willis ratio",
                         abs(ratio / want - 1), 1e-12,
                         f"theta_s / theta_{'c' if held == 'ring' else 'r'} = {ratio:.12g}, "
                         f"closed form {want:.12g}"))  # fmt: skip
    return out


def counting_rule():
    st = _config(4, (31, 19, 69), sun_mesh=dict(damping_ratio=0.05),
                 ring_mesh=dict(damping_ratio=0.05)).planetary[0]  # fmt: skip
    S = stage_matrices(st)
    Vs, Vr, _, _ = deflection_vectors(st)
    V = np.vstack([Vs, Vr])
    g = np.array(list(st.mesh_phases().values()))
    worst, rows = 0.0, []
    for l in range(1, 9):
        f = (5e8 * V * 1e-6 * np.exp(-2j * math.pi * l * g)[:, None]).sum(0)
        w = 3000.0 * l
        x = np.linalg.solve(S.K - w**2 * S.M + 1j * w * S.C, f)
        sc = np.abs(x).max()
        tr, ro = np.abs(x[[0, 1, 3, 4, 6, 7]]).max() / sc, np.abs(x[[2, 5, 8]]).max() / sc
        if (l * 31) % 4 == 0:
            kind, cancelled = "rotational", tr
        elif (l * 31 + 1) % 4 == 0 or (l * 31 - 1) % 4 == 0:
            kind, cancelled = "translational", ro
        else:
            kind, cancelled = "planet", max(tr, ro)
        worst = max(worst, cancelled)
        rows.append(f"l={l}: {kind}")
    return [Check("counting rule: forced response to harmonics l = 1..8 (N = 4, z_s = 31)",
                  worst, 1e-12, "largest cancelled central-member amplitude / response; "
                  + ", ".join(rows))]  # fmt: skip


def load_sharing(out_dir):
    out = []
    rigid = dict(bearing=dict(k=1e15))
    for N in (3, 4, 5):
        e = np.array([10e-6] + [0.0] * (N - 1))
        cfg = _config(N, TEETH[N], sun=rigid, ring=rigid, carrier=rigid,
                      planet=dict(pin_errors=[[v, 0.0] for v in e]))  # fmt: skip
        st = cfg.planetary[0]
        sol = static_solution(cfg, carrier_speed=0.0)
        k, kp, c = 5e8, 1e8, math.cos(st.alpha_s)
        B = -k * kp * c / (kp + 2 * k * c * c)
        want = 200.0 / (N * st.base_radii[0]) + B * (e - e.mean())
        out.append(Check(f"pin error, fixed sun, N = {N}: F_n = F + B (e_n - mean e)",
                         float(np.abs(sol.sharing.sun_forces / want - 1).max()), 1e-5,
                         f"K_gamma {sol.sharing.K_gamma:.4f}; B = -k k_p cos a / (k_p + 2 k cos^2 a)"))  # fmt: skip
        fl = static_solution(_config(N, TEETH[N], sun=dict(bearing=dict(k=0.0)), ring=rigid,
                                     carrier=rigid, planet=dict(pin_errors=[[v, 0.0] for v in e])),
                             carrier_speed=0.0).sharing  # fmt: skip
        if N == 3:
            out.append(Check("floating sun, N = 3: equal sharing", abs(fl.K_gamma - 1), 1e-9,
                             f"K_gamma fixed {sol.sharing.K_gamma:.4f} -> floating {fl.K_gamma:.9f}"))  # fmt: skip
        else:
            out.append(Check(f"floating sun, N = {N}: sharing improves", 0.0 if (
                fl.sun_forces.min() > sol.sharing.sun_forces.min()) else 1.0, 0.5,
                f"K_gamma fixed {sol.sharing.K_gamma:.4f} -> floating {fl.K_gamma:.4f}; "
                f"least-loaded planet {sol.sharing.sun_forces.min():.1f} -> {fl.sun_forces.min():.1f} N"))  # fmt: skip
    # dynamic load sharing of the example against its static solution
    cfg = GearboxConfig.from_toml(EXAMPLE)
    m = gm.mbs.GearboxModel(cfg)
    res = m.simulate(periods=50, transient=150, steps_per_period=64)
    static = static_solution(m.forces).sharing
    dyn = res.load_sharing
    out.append(Check("example stage: time-averaged load shares = static shares",
                     float(np.abs(dyn.shares - static.shares).max()), 1e-3,
                     f"static {np.round(static.shares, 5).tolist()}, dynamic "
                     f"{np.round(dyn.shares, 5).tolist()}; K_gamma static {static.K_gamma:.4f}, "
                     f"dynamic {dyn.K_gamma:.4f}, instantaneous peak {res.K_gamma_peak:.4f}; the "
                     "tolerance covers the mesh-stiffness variation and the turning pin loads "
                     "(second order in the static deflection / radius)"))  # fmt: skip
    fig, _ = plot_mesh_forces(res)
    save_figure(fig, out_dir / "mesh_forces.png", close=True)
    fig, _ = plot_load_shares(static, dyn)
    save_figure(fig, out_dir / "load_shares.png", close=True)
    return out


def nonlinear(quick):
    mesh = dict(stiffness_harmonics=[[2.0e8, 0.0]], backlash=5e-6, damping_ratio=0.02)
    cfg = _config(4, TEETH[4], sun_mesh=mesh, ring_mesh=mesh,
                  planet=dict(pin_errors=[[40e-6, 0], [0, 0], [0, 1e-6], [0, 0]]),
                  op=dict(input="stage.sun", load="stage.carrier", input_torque=20.0,
                          input_speed=200.0))  # fmt: skip
    P = 20 if quick else 100
    kw = dict(periods=P, transient=0, steps_per_period=48)
    r1 = gm.mbs.GearboxModel(cfg, preload=False).simulate(**kw)
    r2 = simulate_stage(cfg, preload=False, **kw)
    F1, F2 = (np.array(list(r.mesh_force.values())) for r in (r1, r2))
    d = np.array(list(r2.delta.values()))
    sep = int((np.abs(d) < 5e-6).any(axis=1).sum())
    back = int((d < -5e-6).any(axis=1).sum())
    return [Check("exudyn = standalone RK4 at equal steps (impacts, separation, back side)",
                  # round-off grows through the impacts: 1e-8 after 12 periods, 2e-8 after 100
                  float(np.abs(F1 - F2).max() / np.abs(F2).max()), 1e-6,
                  f"{P} mesh periods at 48 steps from the undeflected start; meshes with "
                  f"separation {sep}, with back-side contact {back}; exudyn "
                  f"{r1.wall_time:.2f} s, standalone {r2.wall_time:.2f} s")]  # fmt: skip


def energy():
    from gearmbs.pair.backlash import dead_zone

    cfg = _config(4, TEETH[4], planet=dict(pin_errors=[[20e-6, 0], [0, 0], [0, 0], [0, 0]]),
                  op=dict(input="stage.sun", load="stage.carrier", input_torque=50.0,
                          input_speed=300.0))  # fmt: skip
    st = cfg.planetary[0]
    rows = []
    for n in (96, 192, 384):
        r = simulate_stage(cfg, periods=3, transient=0, steps_per_period=n, preload=False)
        q, v = r.coordinates, r.velocities
        m = r.forces.mass_diagonal
        kin = 0.5 * (v**2 * m).sum(1)
        d = np.array(list(r.delta.values()))
        el = 0.5 * 5e8 * (dead_zone(d, 0.0) ** 2).sum(0) + 0.5 * 1e8 * (r.pin_deflections**2).sum((1, 2))
        for j, mm in enumerate((st.sun, st.ring, st.carrier)):
            el += 0.5 * 1e8 * (q[:, 3 * j:3 * j + 2] ** 2).sum(1) + 0.5 * mm.torsional_stiffness * q[:, 3 * j + 2] ** 2
        E = kin + el - q[:, [2, 5, 8]] @ r.forces.torques
        rows.append(float(np.abs(E - E[0]).max() / el.max()))
    return [Check("energy balance on the turning carrier (undamped)", rows[-1], 1e-6,
                  "drift / elastic energy at 96, 192, 384 steps: "
                  + ", ".join(f"{x:.1e}" for x in rows) + " (RK4: falls as h^4 or faster)")]  # fmt: skip


def harmonic_balance():
    from gearmbs.planetary.harmonic import StageSystem, lumped_time_response, stage_orbit

    mesh = dict(stiffness_harmonics=[[1.0e8, 0.3]], error=[[2e-6, 0.0]], damping_ratio=0.05)
    brg = dict(bearing=dict(k=1e8, c=2e3))
    cfg = _config(4, TEETH[4], ring=dict(torsional_stiffness=1e8, torsional_damping=20.0,
                                         bearing=dict(k=1e8, c=2e3)),
                  sun=brg, carrier=brg, sun_mesh=mesh, ring_mesh=mesh,
                  planet=dict(pin_errors=[[5e-6, 0], [0, 0], [0, 0], [0, 0]],
                              bearing=dict(k=1e8, c=2e3)))  # fmt: skip
    sy = StageSystem(cfg)
    orbit = stage_orbit(sy, harmonics=12)
    rows = []
    for spp in (64, 128):
        t, y, _ = lumped_time_response(sy, 120, steps_per_period=spp)
        yh, _ = orbit.state(t)
        rows.append(float(np.abs(y - yh).max() / np.abs(yh - yh.mean(0)).max()))
    out = [Check("harmonic balance = time integration from the static start (same model)",
                 rows[-1], 1e-5, f"all 8 meshes at one frequency, pin error, carrier at "
                 f"{sy.forces.speeds['carrier']:.0f} rad/s; H = 12; 120 periods of RK4 at 64, 128 "
                 f"steps: {rows[0]:.1e}, {rows[1]:.1e} (RK4's h^4)")]  # fmt: skip
    # Floquet multipliers against the monodromy by finite differences of the time integrator
    y0, v0 = orbit.state(np.array([0.0]))
    n = sy.n
    Phi = np.zeros((2 * n, 2 * n))
    base = np.concatenate([y0[0], v0[0]])
    scale_y = np.abs(orbit.coefficients).max()
    for j in range(2 * n):
        cols = []
        for sgn in (1.0, -1.0):
            z = base.copy()
            eps = 1e-4 * scale_y * (1.0 if j < n else sy.omega)
            z[j] += sgn * eps
            _, y, v = lumped_time_response(sy, 1, steps_per_period=128, y0=(z[:n], z[n:]))
            cols.append(np.concatenate([y[-1], v[-1]]))
        Phi[:, j] = (cols[0] - cols[1]) / (2 * eps)
    mu_fd = np.sort(np.abs(np.linalg.eigvals(Phi)))[::-1][:6]
    mu = np.sort(np.abs(orbit.multipliers))[::-1][:6]
    out.append(Check("Floquet multipliers = monodromy by finite differences of RK4",
                     float(np.abs(mu - mu_fd).max()), 1e-4,
                     f"six largest |mu|: {np.round(mu, 5).tolist()} (HB) vs "
                     f"{np.round(mu_fd, 5).tolist()}; stable: {orbit.stable}"))  # fmt: skip
    r = simulate_stage(cfg, periods=1, transient=400, steps_per_period=128)
    t = r.t
    F = orbit.mesh_force(t)
    Fa = np.array(list(r.mesh_force.values()))
    out.append(Check("harmonic balance (carrier-frame lumped) vs absolute nonlinear model",
                     float(np.abs(Fa - F).max() / np.ptp(F, axis=1).max()), 5e-3,
                     "mesh forces after 400 periods of the compiled solver, relative to their "
                     "oscillation: the two models differ at second order (lines of action "
                     "and pins turning with the carrier)"))  # fmt: skip
    return out


def run(out, quick=False):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    checks = (structured_modes() + exudyn_linearisation(out) + kinematics() + counting_rule()
              + load_sharing(out) + nonlinear(quick) + energy() + harmonic_balance())  # fmt: skip
    lines = ["# Planetary stage validation", "",
             f"Generated by `python -m validation.planetary --out {out}`"
             f"{' --quick' if quick else ''} in {time.perf_counter() - t0:.0f} s "
             f"(gearmbs {gm.__version__}).", "",
             "| check | measured | tolerance | pass | detail |", "|---|---|---|---|---|"]  # fmt: skip
    for c in checks:
        lines.append(f"| {c.name} | {c.measured:.2e} | {c.tolerance:.0e} | "
                     f"{'yes' if c.passed else '**no**'} | {c.detail} |")  # fmt: skip
    lines += ["", "Plots: `campbell.png`, `mesh_forces.png`, `load_shares.png` (example stage)."]
    with atomic_path(out / "report.md") as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    with atomic_path(out / "results.json") as tmp:
        tmp.write_text(json.dumps([asdict(c) | {"passed": c.passed} for c in checks], indent=1))
    return checks


def main(argv=None):
    from validation.checks import report_main

    return report_main("python -m validation.planetary", __doc__, "validation/planetary-report", run, argv)


if __name__ == "__main__":
    sys.exit(main())
