"""Validation of the lateral-torsional gearbox models against closed forms (Timoshenko
beam frequencies of a simply supported shaft, the Jeffcott rotor's whirl) and an independent
NumPy assembly.

``python -m validation.gearbox --out validation/gearbox-report`` writes ``report.md``,
``results.json`` and plots. Each check compares against a closed form or an independent
method and states its tolerance; the fast subset lives in ``tests/test_gearbox.py``.
"""

import json
import math
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

import gearmbs as gm
from gearmbs.analysis import gearbox_energy_balance
from gearmbs.gearbox.assembly import assemble, campbell, modes
from gearmbs.gearbox.beam import cowper_shear_coefficient, section, simply_supported_frequencies
from gearmbs.gearbox.beam import pinned_shaft_frequencies
from gearmbs.gearbox import GearboxConfig, disc_on_shaft_config, lumped_pair_config
from gearmbs.lateral import lumped_pair_matrices, secular_roots, simulate_lateral
from gearmbs.io import save_figure, save_text
from gearmbs.plotting import pyplot as _plt

ROOT = Path(__file__).resolve().parents[1]
SEED = gm.presets.seed_paper()
BEARINGS = {
    "anisotropic": ({"kxx": 8e8, "kyy": 5e8}, {"kxx": 6e8, "kyy": 4e8}),
    "isotropic": ({"kxx": 6e8, "kyy": 6e8}, {"kxx": 6e8, "kyy": 6e8}),
}
RIGID = ({"kxx": 0, "kyy": 0, "rigid": True}, {"kxx": 0, "kyy": 0, "rigid": True})


@dataclass
class Check:
    name: str
    measured: float
    tolerance: float
    detail: str

    @property
    def passed(self):
        return bool(self.measured <= self.tolerance)


def lumped_modes():
    out = []
    for label, psi in (("anisotropic", 0.0), ("anisotropic", 35.0), ("isotropic", 0.0),
                       ("isotropic", 50.0)):  # fmt: skip
        b = BEARINGS[label]
        cfg = lumped_pair_config(SEED, b, orientation=psi)
        asm = assemble(cfg)
        g1, g2 = cfg.gears
        mv = asm.meshes[0]
        bk = tuple((d["kxx"], 0.0, 0.0, d["kyy"]) for d in b)
        M, K = lumped_pair_matrices(g1.mass, g2.mass, g1.polar_inertia, g2.polar_inertia,
                                    g1.base_radius, g2.base_radius, mv.km, bk,
                                    math.radians(20), math.radians(psi))  # fmt: skip
        import scipy.linalg as sla

        w2 = sla.eigh(K, M, eigvals_only=True)
        w_an = np.sqrt(w2[w2 > 1e-6 * w2.max()])
        roots = np.sqrt(secular_roots(g1.mass, g2.mass, mv.me, mv.km, (b[0]["kxx"], b[0]["kyy"]),
                                      (b[1]["kxx"], b[1]["kyy"]), math.radians(20),
                                      math.radians(psi)))  # fmt: skip
        w_exu = gm.mbs.GearboxModel(cfg, mesh="linear").modes().omega
        # isotropic bearings: the modes perpendicular to n sit on the poles ki/mi
        coupled = w_an if label == "anisotropic" else np.array(
            [w for w in w_an if min(abs(w**2 - d["kxx"] / m) for d, m in
                                    zip(b, (g1.mass, g2.mass))) > 1e-6 * w**2])  # fmt: skip
        err = max(np.max(np.abs(w_exu / w_an - 1)), np.max(np.abs(coupled / roots - 1)))
        out.append(Check(f"lumped pair modes, {label} bearings, psi = {psi:g} deg", err, 1e-10,
                         "exudyn linearisation vs analytic 6x6 vs secular equation; Hz: "
                         + ", ".join(f"{w / 2 / math.pi:.6f}" for w in w_exu)))  # fmt: skip
    return out


def rigid_limit(plots):
    out = []
    rows = []
    for k in (1e9, 1e10, 1e11, 1e12, 1e13):
        b = ({"kxx": k, "kyy": k}, {"kxx": k, "kyy": k})
        w = modes(assemble(lumped_pair_config(SEED, b))).omega
        rows.append((k, float(np.min(np.abs(w / SEED.omega0 - 1)))))
    slope = math.log10(rows[-2][1] / rows[-1][1])
    out.append(Check("rigid-bearing limit: mesh mode -> sqrt(km/me) as 1/k", abs(slope - 1.0),
                     0.05, "k (N/m) and |w/omega0 - 1|: "
                     + "; ".join(f"{k:.0e}: {e:.3e}" for k, e in rows)))  # fmt: skip
    p = gm.presets.seed_paper(Omega=1.3, T1=300.0)
    cfg = lumped_pair_config(p, RIGID, phase="time")
    e = gm.mbs.GearboxModel(cfg).simulate(periods=100, transient=100, steps_per_period=256)
    start = gm.lateral.dimensionless_start(e.assembly)
    t = gm.mbs.GearPairModel(p).simulate(periods=100, transient=100, steps_per_period=256, initial_state=start)
    s = gm.simulate(p, periods=100, transient=100, steps_per_period=256, initial_state=start)
    out.append(Check("rigid bearings: exudyn gearbox = exudyn torsional model (Eq. 1)",
                     float(np.max(np.abs(e.u - t.u)) / np.ptp(t.u)), 1e-9,
                     "same variables, same RK4 steps; relative to the peak-to-peak of u"))  # fmt: skip
    out.append(Check("rigid bearings: exudyn gearbox = SDOF solver (Eq. 13)",
                     float(np.max(np.abs(e.u - s.u)) / np.ptp(s.u)), 1e-6,
                     "the SDOF solver integrates q = x - e: RK4 truncation differs at O(h^4)"))  # fmt: skip
    cfg = lumped_pair_config(SEED, BEARINGS["anisotropic"], orientation=35)
    asm = assemble(cfg)
    q = asm.static_state()
    # the drive line written out (notes), not the code's mesh_geometry
    nx, ny = math.sin(math.radians(20 - 35)), math.cos(math.radians(20 - 35))
    err = 0.0
    for (b, i), sign in zip(asm.bearings, (-1, 1)):
        force = np.array(b.K) @ q[[6 * i, 6 * i + 1]]
        err = max(err, np.max(np.abs(force - sign * SEED.Fm * np.array([nx, ny]))) / SEED.Fm)
    out.append(Check("static bearing reactions = mean mesh force on the line of action", err,
                     1e-12, f"Fm = T1/rb1 = {SEED.Fm:.2f} N along n = ({nx:.4f}, {ny:.4f})"))  # fmt: skip
    return out


def shafts(plots):
    out = []
    L, do, di = 1.0, 0.1, 0.04
    table = {}
    for shear in (False, True):
        ref = simply_supported_frequencies(4, L, do, di, shear=shear, rotary_inertia=shear)
        errs = []
        for ne in (4, 8, 16, 32, 64):
            errs.append(np.abs(pinned_shaft_frequencies(ne, L, do, di, shear=shear,
                                                        rotary_inertia=shear) / ref - 1))
        table[shear] = np.array(errs)
        order = np.log2(errs[-2][0] / errs[-1][0])
        name = "Timoshenko" if shear else "Euler-Bernoulli"
        out.append(Check(f"{name} simply supported shaft, 4 modes at 64 elements",
                         float(errs[-1].max()), 1e-3 if shear else 2e-6,
                         f"observed order of mode 1: {order:.2f}; errors at 4..64 elements, "
                         f"mode 1: " + ", ".join(f"{e[0]:.2e}" for e in errs)))  # fmt: skip
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    ne = np.array([4, 8, 16, 32, 64])
    for shear, ls in ((False, "-"), (True, "--")):
        for j in range(4):
            ax.loglog(ne, table[shear][:, j], ls + "o", color=f"C{j}",
                      label=f"{'Timoshenko' if shear else 'EB'} mode {j + 1}")  # fmt: skip
    ax.set_xlabel("elements")
    ax.set_ylabel("|f_FE / f_exact - 1|")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("simply supported shaft: FE against closed forms")
    fig.tight_layout()
    save_figure(fig, plots / "shaft_convergence.png", dpi=120)
    # Jeffcott rotor
    Ls, E, G, m = 0.6, 2.1e11, 2.1e11 / 2.6, 10.0
    cfg = _single_shaft(density=1.0, L=Ls)
    A, I_, _ = section(0.03)
    ks = 1.0 / (Ls**3 / (48 * E * I_) + Ls / (4 * cowper_shear_coefficient(0.03, 0, 0.3) * G * A))
    md = modes(assemble(cfg))
    lat = [w for w, k in zip(md.omega, md.kind) if k == "lateral"][0]
    out.append(Check("Jeffcott rotor (light Timoshenko shaft, central disc)",
                     abs(lat / math.sqrt(ks / m) - 1), 1e-4,
                     "w^2 = k_s/m, k_s = 1/(L^3/(48EI) + L/(4 kappa G A)); shaft mass 4e-5 of "
                     "the disc"))  # fmt: skip
    # whirl of a spinning rigid rotor
    k, Lr, (mr, Ip, Id) = 1e6, 0.4, (10.0, 0.2, 0.1)
    cfg = _single_shaft(E=1e14, density=1.0, k=k, L=Lr, disc=(mr, Ip, Id), elements=2)
    asm = assemble(cfg)
    speeds = np.linspace(0.0, 1500.0, 31)
    cb = campbell(asm, speeds)
    cbe = gm.mbs.GearboxModel(cfg, mesh="linear").campbell(speeds[::10])
    a = Lr / 2
    worst = 0.0
    for i, W in enumerate(speeds):
        fwd = (Ip * W + math.sqrt((Ip * W) ** 2 + 8 * Id * k * a * a)) / (2 * Id)
        bwd = (-Ip * W + math.sqrt((Ip * W) ** 2 + 8 * Id * k * a * a)) / (2 * Id)
        for w in (fwd, bwd, math.sqrt(2 * k / mr)):
            worst = max(worst, np.min(np.abs(cb.frequencies[i] / w - 1)))
    out.append(Check("spinning rigid rotor: forward/backward conical whirl vs closed form",
                     worst, 1e-3, "It w^2 -/+ Ip Omega w - 2 k a^2 = 0, 0-1500 rad/s; the "
                     "shaft is 3e3 times stiffer than the bearings (5e-4 bound)"))  # fmt: skip
    out.append(Check("spinning rigid rotor: exudyn rigid bodies vs NumPy gyroscopic matrices",
                     float(np.max(np.abs(cbe.frequencies[:, :4] / cb.frequencies[::10, :4] - 1))),
                     1e-7, "complex eigenvalues at 0, 500, 1000, 1500 rad/s (E = 1e14 Pa: "
                     "conditioning)"))  # fmt: skip
    fig, ax = plt.subplots(figsize=(6, 4))
    cb.plot(ax=ax)
    W = speeds
    ax.plot(W * 60 / 2 / math.pi, (Ip * W + np.sqrt((Ip * W) ** 2 + 8 * Id * k * a * a)) / (2 * Id) / 2 / math.pi, "k:", label="closed form")  # noqa: E501
    ax.plot(W * 60 / 2 / math.pi, (-Ip * W + np.sqrt((Ip * W) ** 2 + 8 * Id * k * a * a)) / (2 * Id) / 2 / math.pi, "k:")  # noqa: E501
    ax.legend()
    save_figure(fig, plots / "whirl.png", dpi=120)
    # example gearbox: exudyn against the NumPy assembly
    cfg = GearboxConfig.from_toml(ROOT / "examples" / "gearbox_two_shafts.toml")
    m = gm.mbs.GearboxModel(cfg)
    w_np, w_ex = modes(m.assembly).omega, m.modes().omega
    out.append(Check("example gearbox (2 FE shafts, 4 bearings): exudyn vs NumPy assembly",
                     float(np.max(np.abs(w_ex / w_np - 1))), 1e-6,
                     f"{len(w_np)} modes, {w_np[0] / 2 / math.pi:.2f}-{w_np[-1] / 2 / math.pi:.0f} Hz"))  # fmt: skip
    cb_np = campbell(m.assembly, [300.0, 3000.0])
    cb_ex = m.campbell([300.0, 3000.0])
    out.append(Check("example gearbox Campbell: exudyn vs NumPy (gyroscopics)",
                     float(np.max(np.abs(cb_ex.frequencies[:, :30] / cb_np.frequencies[:, :30] - 1))),
                     1e-6, "lowest 30 complex modes at 300 and 3000 rad/s"))  # fmt: skip
    return out


def _single_shaft(E=2.1e11, density=7850.0, k=None, L=0.6, disc=(10.0, 0.05, 0.025), elements=8):
    return disc_on_shaft_config(L, 0.03, disc=disc, bearing_stiffness=k, elements=elements, E=E, density=density)


def nonlinear(plots, quick):
    out = []
    # 100 + 100 periods: the free rotation is neutral, so round-off differences between
    # the two codes shift the angle-based mesh phase linearly in time (1e-6 after ~300)
    P, T = (40, 40) if quick else (100, 100)
    cases = [
        ("lumped pair, periodic (Omega 1.3, T1 300 N m), one flank, angle phase",
         lumped_pair_config(gm.presets.seed_paper(Omega=1.3, T1=300.0), BEARINGS["anisotropic"],
                            orientation=35, phase="angle")),
        ("lumped pair, impacting one-sided (T1 150 N m, Omega 0.7), two flanks, time phase",
         lumped_pair_config(gm.presets.seed_paper(Omega=0.7, T1=150.0), BEARINGS["anisotropic"],
                            orientation=35, flanks="two", phase="time")),
        ("lumped pair, back-side impacts (T1 150 N m, Omega 1.6), two flanks, time phase",
         lumped_pair_config(gm.presets.seed_paper(Omega=1.6, T1=150.0), BEARINGS["anisotropic"],
                            orientation=35, flanks="two", phase="time")),
        ("lumped pair, bearing clearance 2 um, speed controller",
         _controlled(lumped_pair_config(gm.presets.seed_paper(Omega=1.3, T1=300.0),
                                        ({"kxx": 8e8, "kyy": 8e8, "clearance": 2e-6},
                                         BEARINGS["anisotropic"][1])))),
        ("example gearbox (FE shafts, 4 bearings), two flanks, angle phase",
         GearboxConfig.from_toml(ROOT / "examples" / "gearbox_two_shafts.toml")),
    ]  # fmt: skip
    plt = _plt()
    fig, axes = plt.subplots(len(cases), 1, figsize=(9, 2.2 * len(cases)))
    for ax, (name, cfg) in zip(axes, cases):
        t0 = time.perf_counter()
        e = gm.mbs.GearboxModel(cfg).simulate(periods=P, transient=T, steps_per_period=256)
        t1 = time.perf_counter()
        s = simulate_lateral(cfg, periods=P, transient=T, steps_per_period=256)
        amp = float(np.ptp(s.delta))
        err = float(np.max(np.abs(e.delta - s.delta)) / amp)
        ferr = max(float(np.max(np.abs(e.bearing_forces[b] - s.bearing_forces[b])) /
                         np.ptp(s.bearing_forces[b])) for b in s.bearing_forces)  # fmt: skip
        b_ = cfg.meshes[0].backlash
        q = np.atleast_2d(s.q)[0]
        contact = (f"in the gap {np.mean(np.abs(q) < b_):.0%} of the time, on the back flank "
                   f"{np.mean(q < -b_):.0%}; largest Lyapunov exponent "
                   f"{_lyap(cfg, P, T):.3g} 1/s")  # fmt: skip
        out.append(Check(f"exudyn vs standalone: {name}", max(err, ferr), 1e-6,
                         f"DTE {err:.2e}, bearing forces {ferr:.2e} of their peak-to-peak "
                         f"({amp * 1e6:.3f} um); {contact}; {T}+{P} periods x 256 steps; "
                         f"exudyn {t1 - t0:.1f} s"))  # fmt: skip
        n = 10 * 256
        ax.plot(s.t[:n] * 1e3, s.delta[:n] * 1e6, "k-", lw=1.5, label="standalone")
        ax.plot(e.t[:n] * 1e3, e.delta[:n] * 1e6, "C1--", lw=1, label="exudyn")
        ax.set_title(name, fontsize=8)
        ax.set_ylabel("DTE (um)")
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("t (ms)")
    fig.tight_layout()
    save_figure(fig, plots / "nonlinear_overlay.png", dpi=110)
    # invariants of a chaotic response (pointwise agreement ends after the divergence time)
    p = gm.presets.seed_paper(Omega=1.6, T1=150.0)
    cfg = lumped_pair_config(p, BEARINGS["anisotropic"], orientation=35, phase="angle")
    Pc = 100 if quick else 400
    lam = _lyap(cfg, Pc, T)
    s = simulate_lateral(cfg, Pc, transient=T, steps_per_period=256)
    e = gm.mbs.GearboxModel(cfg).simulate(periods=Pc, transient=T, steps_per_period=256)
    stats = {}
    for name, r in (("standalone", s), ("exudyn", e)):
        stats[name] = (float(np.std(r.delta)), float(np.mean(r.delta)),
                       float(np.mean(np.abs(r.q) < p.b)))  # fmt: skip
    diverged = float(np.max(np.abs(e.delta - s.delta)) / np.ptp(s.delta))
    rel = max(abs(stats["exudyn"][k] / stats["standalone"][k] - 1) for k in range(3))
    out.append(Check("chaotic lumped pair (T1 150 N m, Omega 1.6, one flank, angle phase): "
                     "RMS, mean and gap fraction, exudyn vs standalone", rel,
                     0.15 if quick else 0.05,
                     f"largest Lyapunov exponent {lam:.0f} 1/s ({lam / p.omega0:.3f} per tau); "
                     f"{Pc} periods; (RMS um, mean um, gap fraction): "
                     + "; ".join(f"{k} ({v[0] * 1e6:.3f}, {v[1] * 1e6:.3f}, {v[2]:.3f})"
                                 for k, v in stats.items())
                     + f"; the histories themselves differ by {diverged:.2f} of the "
                     "peak-to-peak (chaos)"))  # fmt: skip
    return out


def _lyap(cfg, P, T):
    return float(gm.lateral.simulate_lateral_batch(cfg, None, periods=P, transient=T, steps_per_period=256, record="none",
                                                   lyapunov=True).lyapunov[0])  # fmt: skip


def _controlled(cfg):
    d = cfg.to_dict()
    d["operation"]["drive"] = "speed"
    return GearboxConfig.from_dict(d)


def options():
    out = []
    p = gm.presets.seed_paper(Omega=1.3, T1=300.0)
    one = simulate_lateral(lumped_pair_config(p, RIGID, phase="time"), 100, transient=100, steps_per_period=256)
    two = simulate_lateral(lumped_pair_config(p, RIGID, phase="time", flanks="two"), 100, transient=100, steps_per_period=256)
    out.append(Check("two flanks = one flank in pure torsion",
                     float(np.max(np.abs(two.delta - one.delta)) / np.ptp(one.delta)), 1e-12,
                     "rigid bearings: q_c = -q_d, so F_d - F_c is the one-line force"))  # fmt: skip
    # at constant mean speed (speed-controlled input) the mesh phase from the angle differs
    # from omega_e t only by the speed ripple; the DTE difference must be of that order
    rows = []
    for f in (0.3, 1.0, 3.0):
        res = {}
        for ph in ("angle", "time"):
            d = _controlled(lumped_pair_config(p, BEARINGS["anisotropic"], phase=ph)).to_dict()
            I1 = p.gear1.inertia
            kc = I1 * (f * 0.3 * p.omega0) ** 2
            d["operation"].update(controller_stiffness=kc, controller_damping=2 * math.sqrt(kc * I1))
            res[ph] = simulate_lateral(d, 100, transient=100, steps_per_period=256)
        a, t = res["angle"], res["time"]
        dphi = p.gear1.z * np.max(np.abs(a.theta["gear1"] - a.theta_ref[0] - p.input_speed * a.t))
        diff = float(np.max(np.abs(a.delta - t.delta)) / np.ptp(t.delta))
        rows.append((f, dphi, diff))
    worst = max(d / ph for _, ph, d in rows)
    out.append(Check("angle phase = time phase to the order of the speed ripple", worst, 1.0,
                     "speed-controlled input, three controller stiffnesses: (largest mesh-phase "
                     "difference z1 |theta1 - Omega1 t| rad, DTE difference / peak-to-peak) = "
                     + "; ".join(f"({ph:.2e}, {d:.2e})" for _, ph, d in rows)))  # fmt: skip
    for ph in ("time", "angle"):
        cfg = lumped_pair_config(p, ({"kxx": 8e8, "kyy": 5e8, "cxx": 2e3, "cyy": 2e3},
                                     BEARINGS["anisotropic"][1]), phase=ph)  # fmt: skip
        rows = []
        for N in (128, 256, 512):
            eb = gearbox_energy_balance(simulate_lateral(cfg, 50, transient=200, steps_per_period=N))
            rows.append(eb.relative_residual)
        out.append(Check(f"energy balance over 50 periods ({ph} phase)", rows[-1], 1e-4,
                         "residual / dissipated at 128, 256, 512 steps: "
                         + ", ".join(f"{r:.1e}" for r in rows)
                         + " (Simpson quadrature of the sampled, kinked histories)"))  # fmt: skip
    return out


def _hand_lines(psi_deg, alpha=math.radians(20.0)):
    """Drive and coast line vectors of the seed pair on bearings, from the notes."""
    psi = math.radians(psi_deg)
    rb1, rb2 = (0.5 * 2.5e-3 * z * math.cos(alpha) for z in (62, 42))
    n = (math.sin(alpha - psi), math.cos(alpha - psi))
    nc = (math.cos(psi) * math.sin(alpha) + math.sin(psi) * math.cos(alpha),
          math.sin(psi) * math.sin(alpha) - math.cos(psi) * math.cos(alpha))  # fmt: skip
    return (np.array([n[0], n[1], rb1, -n[0], -n[1], rb2]),
            np.array([nc[0], nc[1], -rb1, -nc[0], -nc[1], -rb2]), rb1)  # fmt: skip


def _hand_omega(cfg, line):
    """Roots of the general problem ``(K_b + km w w^T) phi = lambda M phi``, rigid root out."""
    import scipy.linalg as sla

    g1, g2 = cfg.gears
    M = np.diag([g1.mass, g1.mass, g1.polar_inertia, g2.mass, g2.mass, g2.polar_inertia])
    K = SEED.km * np.outer(line, line)
    for j, b in enumerate(cfg.bearings):
        K[3 * j:3 * j + 2, 3 * j:3 * j + 2] += np.array(b.K)
    lam = sla.eig(K, M, right=False)
    lam = lam[np.argsort(np.abs(lam))][1:]
    return np.sort(np.sqrt(lam.astype(complex)).real)


def linear_answers():
    """Linear answers: cross-coupled bearings, a reversed load, soft modes, against hand-built matrices."""
    out = []
    cross = ({"kxx": 8e8, "kyy": 5e8, "kxy": 5e7, "kyx": -5e7}, {"kxx": 6e8, "kyy": 4e8})
    cfg = lumped_pair_config(SEED, cross, orientation=35, flanks="two")
    v, vc, rb1 = _hand_lines(35.0)
    ref = _hand_omega(cfg, v)
    w_asm = modes(assemble(cfg)).omega
    w_exu = gm.mbs.GearboxModel(cfg, mesh="linear").modes().omega
    err = max(np.max(np.abs(w_asm / ref - 1)), np.max(np.abs(w_exu / ref - 1)))
    out.append(Check("cross-coupled bearings (kxy = -kyx = 5e7): modes vs general eigenproblem",
                     err, 1e-9, "NumPy assembly and exudyn vs scipy.linalg.eig on the hand-built "
                     "6x6; Hz: " + ", ".join(f"{w / 2 / math.pi:.4f}" for w in ref)))  # fmt: skip
    ex = assemble(GearboxConfig.from_toml(ROOT / "examples" / "gearbox_two_shafts.toml"))
    md, cb = modes(ex), campbell(ex, [0.0])
    k = min(len(md.omega), cb.frequencies.shape[1])
    out.append(Check("example gearbox (kxy = -kyx = 1e7): modes() vs Campbell at rest",
                     float(np.max(np.abs(md.omega[:k] / cb.frequencies[0][:k] - 1))), 1e-9,
                     f"{k} modes; real eigenproblem (general) vs state-space eig"))  # fmt: skip
    d = cfg.to_dict()
    for label, op, line in (
        ("negative input torque", dict(input_torque=-SEED.T1), vc),
        ("input on the driven gear", dict(input="gear2", load="gear1", load_torque=SEED.T1,
                                          input_torque=SEED.T1 * 42 / 62), v),
    ):  # fmt: skip
        for flanks in ("two", "single"):
            d["meshes"][0]["flanks"] = flanks
            d["operation"] = dict(input_speed=SEED.input_speed, **op)
            c = GearboxConfig.from_dict(d)
            a = assemble(c)
            ref = _hand_omega(c, line)
            q = a.static_state()[a.free]
            margin = line @ q + SEED.error_mean - SEED.b
            err = max(np.max(np.abs(modes(a).omega / ref - 1)),
                      abs(margin / (SEED.T1 / rb1 / SEED.km) - 1))  # fmt: skip
            out.append(Check(f"reversed load ({label}, {flanks} flank(s)): loaded line in modes "
                             "and preload", err, 1e-9,
                             f"modes vs hand K_b + km w w^T; loaded flank beyond the backlash by "
                             f"{margin * 1e6:.4f} um = F/km"))  # fmt: skip
    return out


def run(out, quick=False):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    checks = (lumped_modes() + linear_answers() + rigid_limit(out) + shafts(out)
              + nonlinear(out, quick) + options())  # fmt: skip
    lines = ["# Gearbox validation (lateral-torsional models)", "",
             f"Generated by `python -m validation.gearbox --out {out}`"
             f"{' --quick' if quick else ''} in {time.perf_counter() - t0:.0f} s "
             f"(gearmbs {gm.__version__}).", "",
             "| check | measured | tolerance | pass | detail |", "|---|---|---|---|---|"]  # fmt: skip
    for c in checks:
        lines.append(f"| {c.name} | {c.measured:.2e} | {c.tolerance:.0e} | "
                     f"{'yes' if c.passed else '**no**'} | {c.detail} |")  # fmt: skip
    lines += ["", "Plots: `shaft_convergence.png`, `whirl.png`, `nonlinear_overlay.png`."]
    save_text(out / "report.md", "\n".join(lines) + "\n")
    save_text(out / "results.json", json.dumps([asdict(c) | {"passed": c.passed} for c in checks],
                                               indent=1))  # fmt: skip
    return checks


def main(argv=None):
    from validation.checks import report_main

    return report_main("python -m validation.gearbox", __doc__, "validation/gearbox-report", run, argv)


if __name__ == "__main__":
    sys.exit(main())
