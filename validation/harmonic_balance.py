"""Validation of harmonic balance, continuation and Floquet stability against the linear
closed form, shooting on time integration and the Mathieu stability chart.

``python -m validation.harmonic_balance --out validation/hb-report`` writes ``report.md``,
``results.json`` and the branch figure (about a minute). Fast subset:
``tests/test_harmonic_balance.py``.
"""

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import gearmbs as gm
from gearmbs import periodic
from gearmbs.pair.excitation import error_forcing_harmonics
from gearmbs.io import save_figure, save_text

SOFT = gm.DimensionlessParams(zeta=0.05, Omega=0.5, F0=0.1, b=1.0, error=[(0.02, 0.0)])
PD_CASE = gm.DimensionlessParams(zeta=0.02, Omega=1.5, F0=0.5, b=0.2, stiffness=[(0.3, 0.0)],
                                 error=[(0.02, 0.0)])  # fmt: skip


def linear_limit():
    p = gm.DimensionlessParams(zeta=0.03, Omega=0.7, F0=0.4, b=0.0, error=[(0.3, 0.2), (0.1, 1.0), (0.05, 2.0)])
    X = gm.harmonic_balance(p, harmonics=6).coefficients
    err = abs(X[0] - 0.4)
    for j, (a, ph) in enumerate(error_forcing_harmonics(p.error, p.Omega), start=1):
        z = a * np.exp(1j * ph) / (1 - (j * p.Omega) ** 2 + 2j * p.zeta * j * p.Omega)
        err = max(err, abs(X[2 * j - 1] - z.real), abs(X[2 * j] + z.imag))
    return err


def convergence():
    rows = []
    for H, N in ((5, 64), (10, 128), (15, 128), (25, 256), (40, 512), (60, 1024)):
        br = gm.frequency_response_hb(SOFT, "Omega", 0.8, 1.0, harmonics=H, samples=N, step=0.002)
        folds = sorted(s.value for s in br.special if s.kind == "fold")
        o = gm.harmonic_balance(SOFT, Omega=0.95, harmonics=H, samples=N, stability=False)
        rows.append({"H": H, "N": N, "fold_low": folds[0], "fold_high": folds[1],
                     "ptp_at_0.95": float(np.ptp(o.samples(4096)[1]))})  # fmt: skip
    return rows


def hb_vs_shooting():
    p = SOFT.with_value("Omega", 0.95)
    rows = []
    for H in (10, 20, 40, 60):
        o = gm.harmonic_balance(p, harmonics=H, samples=max(128, 16 * H))
        s = gm.periodic_orbit(p, method="shooting", initial_state=o, harmonics=H, steps_per_period=1024)
        tau, u, _ = o.samples(1024)
        rows.append({"H": H, "max_u_difference": float(np.max(np.abs(s.evaluate(tau)[0] - u))),
                     "mu_hb": float(np.max(np.abs(o.multipliers))),
                     "mu_shooting": float(np.max(np.abs(s.multipliers)))})  # fmt: skip
    return rows


def floquet_vs_lyapunov():
    rows = []
    for W in (0.7, 0.95, 1.2):
        p = SOFT.with_value("Omega", W)
        o = gm.harmonic_balance(p, harmonics=25)
        lam = gm.largest_lyapunov(p, periods=2000, transient=400, steps_per_period=512,
                                  initial_state=o.state0)  # fmt: skip
        rows.append({"Omega": W, "floquet": o.floquet_exponent, "lyapunov": lam})
    return rows


def _exact_mu(zeta, sigma, Omega):
    """Monodromy of the damped Mathieu equation by solve_ivp at rtol 1e-12 (independent of RK4)."""
    def f(t, y):
        return [y[1], -2 * zeta * y[1] - (1 + sigma * math.cos(Omega * t)) * y[0]]

    T = 2 * math.pi / Omega
    cols = [solve_ivp(f, (0, T), e, rtol=1e-12, atol=1e-14, method="DOP853").y[:, -1] for e in ([1, 0], [0, 1])]
    return np.max(np.abs(np.linalg.eigvals(np.array(cols).T)))


def mathieu():
    zeta = 0.02
    rows = []

    def mu_rk4(sigma, W):
        p = gm.DimensionlessParams(zeta=zeta, Omega=W, F0=0.0, stiffness=[(sigma, 0.0)])
        return np.max(np.abs(periodic.floquet_multipliers(p, (0.0, 0.0), steps_per_period=1024)))

    for sigma in (0.06, 0.1, 0.2, 0.3):
        row = {"sigma": sigma, "tongue": bool(mu_rk4(sigma, 2.0) > 1)}
        if row["tongue"]:
            half = math.sqrt(sigma**2 / 4 - 4 * zeta**2)
            row["first_order"] = (2 - half, 2 + half)
            row["rk4_floquet"] = (brentq(lambda W: mu_rk4(sigma, W) - 1, 1.5, 2.0, xtol=1e-12),
                                  brentq(lambda W: mu_rk4(sigma, W) - 1, 2.0, 2.5, xtol=1e-12))  # fmt: skip
            row["exact_floquet"] = (brentq(lambda W: _exact_mu(zeta, sigma, W) - 1, 1.5, 2.0, xtol=1e-10),
                                    brentq(lambda W: _exact_mu(zeta, sigma, W) - 1, 2.0, 2.5, xtol=1e-10))  # fmt: skip
        rows.append(row)
    return rows


def folds_in_sweeps(step=1e-3):
    br = gm.frequency_response_hb(SOFT, "Omega", 0.5, 1.5, harmonics=25)
    folds = sorted(s.value for s in br.special if s.kind == "fold")
    values = np.arange(0.85, 0.95 + step / 2, step)
    up = gm.frequency_response(SOFT, values, direction="up", periods=50, transient=400)
    down = gm.frequency_response(SOFT, values[::-1], direction="down", periods=50, transient=400)
    i = int(np.argmax(np.abs(np.diff(up.peak_to_peak))))
    j = int(np.argmax(np.abs(np.diff(down.peak_to_peak))))
    # the stable HB branch against the sweeps' peak-to-peak, orbit by orbit
    errs = []
    for sw in (up, down):
        for W, pp in zip(sw.values, sw.peak_to_peak):
            near = np.argsort(np.abs(br.values - W))
            start = next(k for k in near if br.stable[k])
            try:
                o = gm.harmonic_balance(SOFT, Omega=W, harmonics=25, initial_state=br.orbit(start))
            except RuntimeError:  # Newton from a far branch point: not this comparison's orbit
                continue
            if o.stable and abs(np.ptp(o.samples(2048)[1]) / pp - 1) < 0.05:  # the same branch
                errs.append(abs(np.ptp(o.samples(2048)[1]) / pp - 1))
    return br, up, down, {"folds": folds, "up_bracket": (up.values[i], up.values[i + 1]),
                          "down_bracket": (down.values[j + 1], down.values[j]),
                          "ptp_rel_median": float(np.median(errs)), "ptp_rel_max": float(np.max(errs)),
                          "compared": len(errs)}  # fmt: skip


def period_doubling(step=0.005):
    br = gm.frequency_response_hb(PD_CASE, "Omega", 1.5, 2.5, harmonics=15, step=0.005)
    pd = [s.value for s in br.special if s.kind == "period-doubling"]
    values = pd[0] + step * np.arange(-6, 7)
    b = gm.bifurcation(PD_CASE, "Omega", values, direction="up", periods=64, transient=600)
    counts = [len(np.unique(np.round(pts, 4))) for pts in b.points]
    onset = next((v for v, c in zip(b.values, counts) if c == 2), float("nan"))
    # the period-2 branch switched to at the doubling, checked by simulation from its orbits
    child_err = []
    for child in br.children:
        for i in np.flatnonzero(child.stable)[:: max(1, int(child.stable.sum()) // 5)]:
            o = child.orbit(int(i))
            r = gm.simulate(o.params, periods=100, transient=100, steps_per_period=512,
                            initial_state=o.state0)  # fmt: skip
            child_err.append(abs(np.ptp(r.u) / np.ptp(o.samples(4096)[1]) - 1))
    return br, {"hb_pd": pd, "time_domain_onset": float(onset), "step": step,
                "children": len(br.children), "child_ptp_rel_max": float(max(child_err)),
                "counts": dict(zip(map(float, np.round(b.values, 5)), counts))}  # fmt: skip


GEAR_BEARINGS = ({"kxx": 8e8, "kyy": 5e8, "cxx": 2e4, "cyy": 2e4},
                 {"kxx": 6e8, "kyy": 4e8, "cxx": 2e4, "cyy": 2e4})  # fmt: skip


def gearbox_checks():
    """The condensed gearbox HB: rigid-bearing limit, time integration, Floquet, a branch."""
    import dataclasses

    from gearmbs.gearbox import lumped_pair_config
    from gearmbs.lateral import simulate_lateral, simulate_lateral_batch
    from gearmbs.periodic.gearbox import GearboxHB, gearbox_harmonic_balance

    rigid = ({"kxx": 0, "kyy": 0, "rigid": True}, {"kxx": 0, "kyy": 0, "rigid": True})
    lim = 0.0
    for Om in (2.5, 3.0, 3.5):
        P = gm.presets.seed_paper(Omega=Om)
        X, mu, s = gearbox_harmonic_balance(lumped_pair_config(P, rigid), Om, harmonics=20)
        o = gm.harmonic_balance(P.dimensionless(), harmonics=20)
        u, _, _, _, e, _ = s._series(X, Om)
        lim = max(lim, float(np.max(np.abs(u - e / s.l - o.samples(len(u))[1])) / np.ptp(u - e / s.l)))
    Om = 2.5
    cfg = lumped_pair_config(gm.presets.seed_paper(Omega=Om), GEAR_BEARINGS)
    cfg = dataclasses.replace(cfg, operation=dataclasses.replace(
        cfg.operation, input_speed=GearboxHB(cfg).input_speed(Om)))  # fmt: skip
    X, mu, s = gearbox_harmonic_balance(cfg, Om, harmonics=40, samples=512, steps_per_period=1024)
    r = simulate_lateral(cfg, periods=2, transient=800, steps_per_period=1024)
    d = np.atleast_2d(r.delta)[0][:1024]
    sim_err = float(np.max(np.abs(s.delta(X, Om, r.t[:1024]) - d)) / np.ptp(d))
    floquet = float(np.log(np.max(np.abs(mu))) * Om * s.omega0 / (2 * np.pi))
    lyap = float(simulate_lateral(cfg, periods=3000, transient=600, steps_per_period=512,
                                  lyapunov=True).lyapunov)  # fmt: skip
    br = gm.frequency_response_hb(cfg, "Omega", 2.0, 3.5, harmonics=25)
    speeds = np.linspace(br.input_speed[0], br.input_speed[-1], 16)[1:-1]
    batch = simulate_lateral_batch(cfg, speeds, periods=20, transient=1500, steps_per_period=512)
    Om_b = speeds * s.mesh_per_speed / s.omega0
    rel, unstable = [], 0
    for W, pp in zip(Om_b, batch.peak_to_peak()):  # the HB orbit at each batch speed
        k = int(np.argmin(np.abs(br.values - W)))
        Xw, muw, hbw = gearbox_harmonic_balance(cfg, float(W), harmonics=25,
                                                initial_state=br.coefficients[k])  # fmt: skip
        if np.max(np.abs(muw)) >= 1:  # past the doubling the integration leaves this orbit
            unstable += 1
            continue
        rel.append(abs(np.ptp(hbw.basis.E @ Xw) * s.l / pp - 1))
    rel = np.array(rel)
    return br, Om_b, batch.peak_to_peak(), {
        "rigid_limit": lim, "time_integration": sim_err, "floquet": floquet, "lyapunov": lyap,
        "batch_ptp_rel_median": float(np.median(rel)), "batch_ptp_rel_max": float(np.max(rel)),
        "batch_compared": len(rel), "batch_unstable": unstable,
        "branch_points": len(br.values), "branch_seconds": br.wall_time,
        "special": [(sp.kind, sp.value) for sp in br.special]}  # fmt: skip


def robustness():
    """The continuation's robustness at full length: a lightly damped branch over its whole window,
    the README command's default parameters, and the example gearbox as written (two
    flanks, angle phase) against its integration with angle and with time phase."""
    import dataclasses
    import math
    import tomllib

    from gearmbs.gearbox import GearboxConfig
    from gearmbs.lateral import simulate_lateral
    from gearmbs.periodic.gearbox import GearboxHB, gearbox_harmonic_balance

    res = {}
    light = gm.DimensionlessParams(zeta=0.005, Omega=0.6, F0=0.1, b=0.5, error=[(0.01, 0.0)])
    t = time.process_time()
    br = gm.frequency_response_hb(light, "Omega", 0.6, 1.4, harmonics=15, switch=0)
    res["light"] = {"points": len(br.values), "cpu_s": time.process_time() - t,
                    "end": float(br.values[-1]), "stop_reason": br.stop_reason,
                    "unverified": int(np.sum(~br.verified))}  # fmt: skip
    default = gm.DimensionlessParams(zeta=0.05, Omega=0.5, F0=0.5, b=5.0, stiffness=[(0.2, 0.0)],
                                     error=[(3.45, 0.0), (0.26, math.pi), (0.45, 0.0)])  # fmt: skip
    t = time.process_time()
    br = gm.frequency_response_hb(default, "Omega", 0.5, 1.5, harmonics=15)
    res["readme_defaults"] = {"points": len(br.values), "cpu_s": time.process_time() - t,
                              "stop_reason": br.stop_reason, "children": len(br.children),
                              "unverified": int(np.sum(~br.verified)),
                              "special": [(sp.kind, sp.value) for sp in br.special]}  # fmt: skip
    path = Path(__file__).resolve().parents[1] / "examples" / "gearbox_two_shafts.toml"
    errs = {}
    for phase in ("angle", "time"):
        d = tomllib.loads(path.read_text())
        d["meshes"][0]["phase"] = phase
        cfg = GearboxConfig.from_dict(d)
        Om = 0.6
        cfg = dataclasses.replace(cfg, operation=dataclasses.replace(
            cfg.operation, input_speed=GearboxHB(cfg).input_speed(Om)))  # fmt: skip
        X, _, sys_ = gearbox_harmonic_balance(cfg, Om, harmonics=20, stability=False)
        r = simulate_lateral(cfg, periods=2, transient=600, steps_per_period=256)
        dl = np.atleast_2d(r.delta)[0][:256]
        errs[phase] = float(np.max(np.abs(sys_.delta(X, Om, r.t[:256]) - dl)) / np.ptp(dl))
    res["gearbox_two_flanks"] = errs
    return res


def run(out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    lin = linear_limit()
    conv = convergence()
    shoot = hb_vs_shooting()
    fl = floquet_vs_lyapunov()
    ma = mathieu()
    br, up, down, fold = folds_in_sweeps()
    pdbr, pd = period_doubling()
    gbr, _, _, gb = gearbox_checks()
    i18 = robustness()
    fig, _ = gbr.plot(title="Seed pair on bearing springs (lumped lateral-torsional, 5 DOF)")
    save_figure(fig, out / "gearbox_branch.png")
    fig, _ = br.plot(sweep=[up, down], title="Softening resonance: zeta 0.05, F0 0.1, b 1, e_1 0.02")
    save_figure(fig, out / "branch.png")
    fig, _ = pdbr.plot(title="Parametric resonance: period doubling of the period-1 orbit")
    save_figure(fig, out / "period_doubling.png")
    wall = time.perf_counter() - t0
    tongue = [r for r in ma if r["tongue"]]
    checks = [
        ("linear limit: HB = exact linear response", lin, 1e-13),
        ("HB vs shooting (H = 60): max |u difference|", shoot[-1]["max_u_difference"], 1e-5),
        ("Floquet exponent vs Lyapunov exponent (max abs difference)",
         max(abs(r["floquet"] - r["lyapunov"]) for r in fl), 1e-3),
        ("Mathieu tongue absent for sigma < 4 zeta", float(ma[0]["tongue"]), 0.0),
        ("Mathieu edges: RK4 Floquet vs exact Floquet boundary",
         max(abs(a - b) for r in tongue for a, b in zip(r["rk4_floquet"], r["exact_floquet"])), 1e-6),
        ("Mathieu edges vs first-order estimate, relative to sigma^2",
         max(abs(a - b) / r["sigma"] ** 2 for r in tongue for a, b in zip(r["rk4_floquet"], r["first_order"])), 0.25),
        ("upper fold inside the up-sweep jump (step 1e-3)",
         0.0 if fold["up_bracket"][0] <= fold["folds"][1] <= fold["up_bracket"][1] else 1.0, 0.0),
        ("lower fold inside the down-sweep jump (step 1e-3)",
         0.0 if fold["down_bracket"][0] <= fold["folds"][0] <= fold["down_bracket"][1] else 1.0, 0.0),
        ("stable HB vs sweeps, peak-to-peak, max relative (median in the text)", fold["ptp_rel_max"], 1e-3),
        ("period doubling: HB point vs time-domain onset (one sweep step)",
         abs(pd["hb_pd"][0] - pd["time_domain_onset"]), pd["step"]),
        ("period-2 branches from the doublings vs simulation from their orbits, p-p (max rel.)",
         pd["child_ptp_rel_max"], 1e-3),
        ("gearbox HB, rigid bearings = SDOF HB (max abs u difference / p-p)", gb["rigid_limit"], 1e-10),
        ("gearbox HB vs compiled lateral integration, 5-DOF pair (max / p-p)", gb["time_integration"], 5e-4),
        ("gearbox Floquet vs lateral Lyapunov (relative)",
         abs(gb["floquet"] / gb["lyapunov"] - 1), 3e-3),
        ("gearbox branch vs lateral batch p-p of the DTE on stable orbits, max relative",
         gb["batch_ptp_rel_max"], 1e-3),
        ("lightly damped branch (zeta 0.005) ends at its window (Omega past 0.6)",
         max(i18["light"]["end"] - 0.6, 0.0), 0.0),
        ("lightly damped branch: points that are not orbits of the RK4 flow",
         float(i18["light"]["unverified"]), 0.0),
        ("README defaults: points of the branch that are not orbits of the RK4 flow",
         float(i18["readme_defaults"]["unverified"]), 0.0),
        ("example gearbox (two flanks), time phase: HB vs integration (max / p-p)",
         i18["gearbox_two_flanks"]["time"], 2e-4),
        ("example gearbox (two flanks), angle phase at steady speed: HB vs integration",
         i18["gearbox_two_flanks"]["angle"], 3e-3),
    ]  # fmt: skip
    lines = ["# Harmonic balance, continuation and Floquet stability: validation report", "",
             f"Regenerate with `python -m validation.harmonic_balance --out validation/hb-report` ({wall:.0f} s).",
             "", "| check | measured | tolerance | |", "|---|---|---|---|"]  # fmt: skip
    for name, v, tol in checks:
        lines.append(f"| {name} | {v:.3g} | {tol:.3g} | {'ok' if v <= tol else 'FAIL'} |")
    lines += ["", "## Convergence in H and N (softening resonance)", "",
              "| H | N | lower fold | upper fold | p-p of u at Omega 0.95 |", "|---|---|---|---|---|"]
    lines += [f"| {r['H']} | {r['N']} | {r['fold_low']:.7f} | {r['fold_high']:.7f} | {r['ptp_at_0.95']:.8f} |" for r in conv]
    lines += ["", "## HB against shooting (Omega 0.95, impacting orbit)", "",
              "| H | max abs u difference | max abs mu, HB | max abs mu, shooting |", "|---|---|---|---|"]
    lines += [f"| {r['H']} | {r['max_u_difference']:.2e} | {r['mu_hb']:.8f} | {r['mu_shooting']:.8f} |" for r in shoot]
    lines += ["", "## Floquet against Lyapunov", "", "| Omega | ln abs mu_max / T | Lyapunov (2000 periods) |",
              "|---|---|---|"]
    lines += [f"| {r['Omega']} | {r['floquet']:.6f} | {r['lyapunov']:.6f} |" for r in fl]
    lines += ["", "## Damped Mathieu (b = 0, e = 0, zeta = 0.02): principal tongue at Omega ~ 2", "",
              "| sigma | tongue | first order 2 -+ sqrt(sigma^2/4 - 4 zeta^2) | RK4 Floquet | exact Floquet (DOP853) |",
              "|---|---|---|---|---|"]
    for r in ma:
        if r["tongue"]:
            f = lambda t: f"{t[0]:.6f}, {t[1]:.6f}"  # noqa: E731
            lines.append(f"| {r['sigma']} | yes | {f(r['first_order'])} | {f(r['rk4_floquet'])} | {f(r['exact_floquet'])} |")
        else:
            lines.append(f"| {r['sigma']} | no (sigma < 4 zeta = 0.08) | | | |")
    lines += ["", "## Folds against time-domain sweeps", "",
              f"HB folds (H 25): {fold['folds'][0]:.6f}, {fold['folds'][1]:.6f}; up-sweep jump in "
              f"[{fold['up_bracket'][0]:.4f}, {fold['up_bracket'][1]:.4f}], down-sweep jump in "
              f"[{fold['down_bracket'][0]:.4f}, {fold['down_bracket'][1]:.4f}] (400 settling periods per value: "
              "near a fold the orbit attracts slowly). Peak-to-peak of the stable HB orbits against the "
              f"{fold['compared']} sweep values on the same branch: median {fold['ptp_rel_median']:.1e}, "
              f"max {fold['ptp_rel_max']:.1e} (relative).", "", "![](branch.png)", "",
              "## Period doubling", "",
              f"zeta 0.02, F0 0.5, b 0.2, sigma 0.3, e_1 0.02: HB/Floquet period doubling at Omega = "
              f"{', '.join(f'{v:.5f}' for v in pd['hb_pd'])}; an up sweep (step {pd['step']}) first shows two "
              f"Poincare points at Omega = {pd['time_domain_onset']:.5f}. At each doubling the branch of twice "
              f"the period is followed ({pd['children']} branches, grey); simulations started on its stable "
              f"orbits keep their peak-to-peak to {pd['child_ptp_rel_max']:.1e}.", "", "![](period_doubling.png)", "",
              "## The lateral-torsional pair", "",
              "The seed pair with its gears on bearing springs (kxx/kyy 8e8/5e8 and 6e8/4e8 N/m, "
              "2e4 N s/m), solved condensed on the mesh deflection (`gm.frequency_response_hb(config, "
              f"'Omega', ...)`): {gb['branch_points']} orbits from Omega 2 to 3.5 with the Floquet "
              f"multipliers of all 5 coordinates in {gb['branch_seconds']:.1f} s; special points "
              + ", ".join(f"{k} at {v:.4f}" for k, v in gb["special"]) + ". "
              f"Floquet exponent {gb['floquet']:.2f} 1/s, the lateral kernel's Lyapunov exponent over "
              f"3000 periods {gb['lyapunov']:.2f} 1/s. Peak-to-peak of the DTE against independent runs "
              f"of `simulate_lateral_batch` at the {gb['batch_compared']} speeds where the HB orbit "
              f"is stable: median {gb['batch_ptp_rel_median']:.1e}, max {gb['batch_ptp_rel_max']:.1e} "
              f"(relative); at {gb['batch_unstable']} speeds past the period doubling the integration "
              "settles elsewhere, as the Floquet multipliers say it must.", "", "![](gearbox_branch.png)", "",
              "## Robustness at full length", "",
              f"Lightly damped (zeta 0.005, F0 0.1, b 0.5, e_1 0.01, Omega 0.6 to 1.4): "
              f"{i18['light']['points']} orbits in {i18['light']['cpu_s']:.1f} s CPU, ended: "
              f"{i18['light']['stop_reason']}. README defaults (`gearmbs response --start 0.5 "
              f"--stop 1.5`): {i18['readme_defaults']['points']} orbits and "
              f"{i18['readme_defaults']['children']} period-2 branches in "
              f"{i18['readme_defaults']['cpu_s']:.1f} s CPU, ended: "
              f"{i18['readme_defaults']['stop_reason']}. The example gearbox as written (two flanks, "
              "angle phase, 105 coordinates) at Omega 0.6: HB against the compiled integration "
              f"{i18['gearbox_two_flanks']['angle']:.1e} of the p-p with angle phase (the steady-speed "
              f"approximation), {i18['gearbox_two_flanks']['time']:.1e} with time phase.", ""]
    save_text(out / "report.md", "\n".join(lines))
    save_text(out / "results.json", json.dumps({"linear": lin, "convergence": conv, "shooting": shoot,
                                                "floquet": fl, "mathieu": ma, "folds": fold, "pd": pd,
                                                "gearbox": gb, "robustness": i18},
                                               indent=1, default=float))  # fmt: skip
    return checks


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m validation.harmonic_balance", description=__doc__)
    ap.add_argument("--out", default="validation/hb-report")
    args = ap.parse_args(argv)
    checks = run(args.out)
    for name, v, tol in checks:
        print(f"{'ok  ' if v <= tol else 'FAIL'} {v:.2e} <= {tol:.0e}  {name}")
    return 0 if all(v <= t for _, v, t in checks) else 1


if __name__ == "__main__":
    sys.exit(main())
