"""Validation of the mesh stiffness and transmission error from geometry: the
potential-energy method (Ma et al. 2014) against ISO 6336-1 Method B and published examples,
helical pairs (ISO 21771 geometry, ISO 6336-1 helical stiffness) and the load across the face.

``python -m validation.geometry --out validation/geometry-report`` writes ``report.md``,
``results.json`` and figures: convergence of the energy integrals and of the sampling,
the potential-energy mean against ISO 6336-1 c_gamma_alpha over a range of tooth
numbers, the double-contact share against eps_alpha - 1, the loaded TE against F / k,
and the seed article's gears from geometry against the typical-value preset; helical
gears (ISO's c' and c_gamma by hand, the fluctuation against the overlap ratio, K_H_beta
of the face-width slices against ISO's formula, the lumped 12-coordinate pair's statics
and tilt); the bore boundary and the zero-torque limit of tip relief. The fast subsets are in
``tests/test_geometry.py`` and ``tests/test_helical.py``. About 15 s.
"""

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import gearmbs as gm
from gearmbs import geometry as G
from gearmbs.io import save_figure, save_text
from gearmbs.plotting import pyplot as _plt, plot_mesh_stiffness, plot_transmission_error


def pair(z1, z2, m=4e-3, b=0.02, bore_ratio=0.5, **kw):
    """A standard pair with bores of `bore_ratio` times the root diameter."""
    g = [G.SpurGear(teeth=z, module=m, face_width=b, **kw) for z in (z1, z2)]
    g = [G.SpurGear(teeth=x.teeth, module=m, face_width=b,
                    bore_diameter=bore_ratio * 2 * x.root_radius, **kw) for x in g]  # fmt: skip
    return G.GearPairGeometry(*g)


def convergence():
    p = pair(25, 40)
    rows = []
    ref = p.mesh_stiffness(points=160, samples=512)
    for points in (5, 10, 20, 40, 80):
        ms = p.mesh_stiffness(points=points, samples=512)
        rows.append(("points", points, abs(ms.mean / ref.mean - 1), float(np.max(np.abs(ms.k / ref.k - 1)))))
    for samples in (32, 64, 128, 256):
        ms = p.mesh_stiffness(samples=samples)
        h = ms.harmonics[0][0]
        rows.append(("samples", samples, abs(ms.mean / ref.mean - 1), abs(h / ref.harmonics[0][0] - 1)))
    return rows


def against_iso():
    rows = []
    for z1, z2 in ((17, 34), (20, 40), (25, 40), (30, 60), (40, 80), (62, 42)):
        for ratio in (0.3, 0.5, 0.7):
            p = pair(min(z1, z2), max(z1, z2), bore_ratio=ratio)
            pe = p.mesh_stiffness(torque=100.0)
            iso = p.mesh_stiffness("iso6336", torque=100.0)
            double = sum(e - s for s, e, n in pe.zones if n == 2) / p.mesh_angle
            rows.append({"z1": p.g1.teeth, "z2": p.g2.teeth, "bore/root": ratio,
                         "contact_ratio": p.contact_ratio,
                         "pe_mean_per_width": pe.mean / 0.02 / 1e9,
                         "iso_c_gamma_alpha": iso.details["c_gamma_alpha"],
                         "ratio": pe.mean / iso.mean, "sigma": pe.fluctuation,
                         "double_fraction_error": abs(double - (p.contact_ratio - 1))})  # fmt: skip
    return rows


def te_check():
    p = pair(25, 40)
    out = []
    for T in (10.0, 100.0, 400.0):
        te = p.transmission_error(T)
        ms = p.mesh_stiffness()
        out.append((T, float(np.max(np.abs(te.te * ms.k / te.force - 1)))))
    return out


def seed_comparison():
    typical = gm.presets.seed_paper()
    rows = []
    for bore in (0.0, 0.04, 0.06, 0.08):
        geo = gm.presets.seed_paper_geometry(bore_diameter=bore)
        rows.append({"bore_diameter": bore, "km": geo.km, "sigma": geo.stiffness[0][0] / geo.km,
                     "k2/km": geo.stiffness[1][0] / geo.km,
                     "Omega=0.85 input rpm": geo.input_speed * 60 / (2 * math.pi),
                     "F0": geo.dimensionless().F0})  # fmt: skip
    iso = G.seed_paper_geometry().mesh_stiffness("iso6336", torque=typical.T1)
    return typical, rows, iso


FIG7_OMEGAS = (0.8, 1.15, 1.85, 2.35, 3.0, 3.5)


def seed_response():
    """The Fig. 7 frequency ratios under the typical-value and the geometry preset."""
    rows = []
    for Omega in FIG7_OMEGAS:
        row = {"Omega": Omega}
        for name, p in (("typical", gm.presets.seed_paper(Omega=Omega)),
                        ("geometry", gm.presets.seed_paper_geometry(Omega=Omega, bore_diameter=0.06))):  # fmt: skip
            c = gm.classify(p.dimensionless())
            period = f" {c.period}" if c.kind == "periodic" else ""
            row[name] = f"{c.kind}{period}"
        rows.append(row)
    return rows


def against_ross():
    """ROSS GearElementTVMS's published example (docstring): 62/62, m 2 mm, b 20 mm, bore 35 mm."""
    E, Gs = 211e9, 81.2e9
    g = G.SpurGear(teeth=62, module=2e-3, face_width=0.02, bore_diameter=0.035, E=E,
                   poisson=E / (2 * Gs) - 1)  # fmt: skip
    pair = G.GearPairGeometry(g, g)
    ms = pair.mesh_stiffness(samples=512)
    ref = 4.29787128e8
    return {"ross_max": ref, "max": ms.max, "mean": ms.mean, "ratio": ms.max / ref,
            "straight": pair.mesh_stiffness(samples=512, root="straight").max / ref,
            "base": pair.mesh_stiffness(samples=512, root="base-circle").max / ref}  # fmt: skip


# -- helical gears, the bore boundary, tip relief at zero load ------------------------------------------------
def helical_pair(beta, b, mn=3e-3, x=(0.0, 0.0), bore=0.035):
    return G.GearPairGeometry(G.HelicalGear(20, mn, 20.0, beta, b, profile_shift=x[0], bore_diameter=bore),
                              G.HelicalGear(60, mn, 20.0, -beta, b, profile_shift=x[1], bore_diameter=bore))  # fmt: skip


def helical_iso_case():
    """ISO 6336-1 Method B for z 20/60, m_n 3 mm, alpha_n 20, beta 15, b 30 mm, T1 100 N m,
    by hand (the formulas typed out here) against the code."""
    p = helical_pair(15.0, 0.030)
    det, notes = p.iso6336(100.0)
    beta, an = math.radians(15.0), math.radians(20.0)
    bb = math.asin(math.sin(beta) * math.cos(an))
    zn1, zn2 = 20 / (math.cos(bb) ** 2 * math.cos(beta)), 60 / (math.cos(bb) ** 2 * math.cos(beta))
    q = 0.04723 + 0.15551 / zn1 + 0.25791 / zn2
    cth = 1 / q
    CB = (1 + 0.5 * (1.2 - 1.25)) * 1.0
    cp = cth * 0.8 * 1.0 * CB * math.cos(beta)
    eps = p.contact_ratio
    hand = {"beta_b (deg)": math.degrees(bb), "z_n1": zn1, "z_n2": zn2, "q' (mm um/N)": q,
            "c'_th": cth, "C_B": CB, "cos beta": math.cos(beta), "c' (N/(mm um))": cp,
            "eps_alpha": eps, "c_gamma_alpha": cp * (0.75 * eps + 0.25),
            "c_gamma_beta": 0.85 * cp * (0.75 * eps + 0.25)}  # fmt: skip
    code = {"beta_b (deg)": math.degrees(p.base_helix_angle), "z_n1": det["z_n"][0], "z_n2": det["z_n"][1],
            "q' (mm um/N)": det["q_prime"], "c'_th": det["c_th"], "C_B": det["C_B"],
            "cos beta": det["cos_beta"], "c' (N/(mm um))": det["c_prime"], "eps_alpha": det["contact_ratio"],
            "c_gamma_alpha": det["c_gamma_alpha"], "c_gamma_beta": det["c_gamma_beta"]}  # fmt: skip
    pe = p.mesh_stiffness(torque=100.0)
    return {"hand": hand, "code": code, "notes": notes,
            "pe_mean_per_width": pe.mean / 0.03 / 1e9, "specific_load": det["specific_load"]}


def helical_fluctuation():
    """RMS and first-harmonic fluctuation against the overlap ratio (beta 15 deg, the face
    width set by eps_beta), relative to the same gears cut straight. 401 samples (prime)
    resolve the slicing's own ripple at n / eps_beta times the mesh frequency."""
    rows = []
    for eps in (0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0):
        b = eps * math.pi * 3e-3 / math.sin(math.radians(15.0))
        hel, spur = helical_pair(15.0, b), helical_pair(0.0, b)
        kh, ks = hel.mesh_stiffness(samples=401), spur.mesh_stiffness(samples=401)
        rows.append({"eps_beta": eps, "b_mm": b * 1e3, "slices": hel.default_slices(),
                     "rms_ratio": (np.std(kh.k) / kh.mean) / (np.std(ks.k) / ks.mean),
                     "first_harmonic_ratio": kh.fluctuation / ks.fluctuation,
                     "mean_ratio": kh.mean / ks.mean})  # fmt: skip
    conv = []
    b = math.pi * 3e-3 / math.sin(math.radians(15.0))
    spur = helical_pair(0.0, b).mesh_stiffness(samples=401)
    for n in (6, 12, 24, 48, 96):
        kh = helical_pair(15.0, b).mesh_stiffness(samples=401, slices=n)
        conv.append({"slices": n, "mean": kh.mean, "rms_ratio": (np.std(kh.k) / kh.mean) / (np.std(spur.k) / spur.mean)})
    return rows, conv


def face_load_rows():
    """K_H_beta of the slices (200) against ISO 6336-1's simplified formula, c_gamma_beta b
    as the stiffness, a linear misalignment F_beta_y across the face."""
    from gearmbs.geometry import load_distribution as FL

    p = helical_pair(15.0, 0.030)
    T = 200.0
    det, _ = p.iso6336(T)
    c = det["c_gamma_beta"] * 1e9  # N/m^2
    F = T / p.g1.base_radius
    rows = []
    for fby in (2e-6, 5e-6, 10e-6, 20e-6, 40e-6, 80e-6):
        fl = FL.face_load(c * 0.03, F, 0.03, slices=200, misalignment=fby / 0.03)
        rows.append({"F_beta_y_um": fby * 1e6, "K_slices": fl.face_load_factor,
                     "K_iso": FL.iso_face_load_factor(c, fby, F, 0.03), "contact_width_mm": fl.contact_width * 1e3})
    return rows


def lumped_rows():
    """The lumped helical pair: statics against F_t tan(beta) and F_a r_w; a misalignment
    relieved by gear 1's tilt spring against the closed form of the slope left."""
    from gearmbs.geometry import load_distribution as FL
    from gearmbs.gearbox import helical as H

    p = helical_pair(15.0, 0.030)
    bearings = ({"radial": 3e8, "axial": 2e8, "tilt": 4e5}, {"radial": 5e8, "axial": 1e8, "tilt": 9e5})
    T = 120.0
    st = H.LumpedHelicalPair(p, bearings, mesh_stiffness=5e8).statics(T)
    Fa = T / p.g1.pitch_radius * math.tan(math.radians(15.0))
    rw = [g.base_radius / math.cos(p.working_pressure_angle) for g in (p.g1, p.g2)]
    statics = {"F_t tan(beta)": Fa, "axial reactions": [float(x) for x in st["axial_force"]],
               "F_a r_w": [Fa * r for r in rw], "tilting moments": [float(x) for x in st["tilting_moment"]]}
    spur = helical_pair(0.0, 0.030)
    n, k, b, gamma = 20, 5e8, 0.03, 1e-4
    ks = k * b**2 * (n**2 - 1) / (12 * n**2)
    F = T / spur.g1.base_radius
    rigid = {"radial": 1e16, "axial": 1e16, "tilt": 1e16}
    tilt = []
    for ratio in (0.1, 1.0, 10.0, 1e12):
        model = H.LumpedHelicalPair(spur, (dict(rigid, tilt=ratio * ks), rigid), mesh_stiffness=k, slices=n)
        fl = model.contact_statics(T, misalignment=gamma)["face_load"]
        ref = FL.face_load(k, F, b, slices=n, misalignment=gamma * ratio / (ratio + 1))
        tilt.append({"k_t/k_s": ratio, "K lumped": fl.face_load_factor, "K closed form": ref.face_load_factor})
    return statics, tilt


def boundary_rows():
    """Bore boundary and zero-torque tip relief (z 20/60, m 3 mm, b 30 mm, steel)."""
    import warnings

    bores = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gm.GearUnitWarning)
        for bore in (0.0, 0.005, 0.02, 0.035):
            p = G.GearPairGeometry(G.SpurGear(20, 3e-3, face_width=0.03, bore_diameter=bore),
                                   G.SpurGear(60, 3e-3, face_width=0.03, bore_diameter=bore))  # fmt: skip
            ms = p.mesh_stiffness()
            bores.append({"bore_mm": bore * 1e3, "pe_mean": ms.mean, "iso": p.mesh_stiffness("iso6336").mean,
                          "extrapolated": any("extrapolation" in n for n in ms.notes)})
    rel = G.TipRelief(10e-6, 3e-3)
    p = G.GearPairGeometry(G.SpurGear(20, 3e-3, face_width=0.03, tip_relief=rel, bore_diameter=0.035),
                           G.SpurGear(60, 3e-3, face_width=0.03, tip_relief=rel, bore_diameter=0.035))  # fmt: skip
    a, b = p.mesh_stiffness(), p.mesh_stiffness(torque=1e-6)
    relief = {"no_torque_min": a.min, "no_torque_mean": a.mean, "tiny_torque_min": b.min,
              "tiny_torque_mean": b.mean, "max_rel_diff": float(np.max(np.abs(a.k - b.k)) / b.mean)}
    return bores, relief


def run(out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    conv = convergence()
    iso_rows = against_iso()
    te_rows = te_check()
    typical, seed_rows, seed_iso = seed_comparison()
    response = seed_response()
    ross = against_ross()
    hiso = helical_iso_case()
    hfl, hconv = helical_fluctuation()
    flrows = face_load_rows()
    bores, relief = boundary_rows()
    lstat, ltilt = lumped_rows()
    p = pair(25, 40, tip_relief=(10e-6, 3e-3))
    ms = p.mesh_stiffness(torque=100.0)
    fig, _ = plot_mesh_stiffness([ms, p.mesh_stiffness("iso6336", torque=100.0)],
                                 title="z 25/40, m 4 mm, b 20 mm, tip relief 10 um over 3 mm, "
                                       "T1 = 100 N m")  # fmt: skip
    save_figure(fig, out / "mesh_stiffness.png")
    fig, _ = plot_transmission_error(p.transmission_error(100.0))
    save_figure(fig, out / "transmission_error.png")
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    for ratio, mk in ((0.3, "o"), (0.5, "s"), (0.7, "^")):
        sel = [r for r in iso_rows if r["bore/root"] == ratio]
        ax.plot([r["z1"] for r in sel], [r["ratio"] for r in sel], mk, label=f"bore/root {ratio}")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xlabel("pinion teeth z1")
    ax.set_ylabel("potential-energy mean / ISO c_gamma_alpha b")
    ax.legend()
    fig.tight_layout()
    save_figure(fig, out / "pe_vs_iso.png")
    fig, ax = plt.subplots(figsize=(6, 4))
    e = np.linspace(0.02, 3.0, 300)
    ax.semilogy(e, np.abs(np.sin(np.pi * e) / (np.pi * e)), "k-", lw=0.8, label="|sinc(pi eps_beta)| (first harmonic, continuous face)")
    ax.semilogy([r["eps_beta"] for r in hfl], [max(r["first_harmonic_ratio"], 1e-17) for r in hfl], "o", label="first harmonic / spur's")
    ax.semilogy([r["eps_beta"] for r in hfl], [r["rms_ratio"] for r in hfl], "s", label="RMS fluctuation / spur's")
    ax.axhline(0.1, color="r", lw=0.6, ls="--")
    ax.set_xlabel("overlap ratio eps_beta")
    ax.set_ylabel("helical / spur")
    ax.set_ylim(1e-4, 2)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, out / "helical_fluctuation.png")
    from gearmbs.geometry import load_distribution as FL

    hp = helical_pair(15.0, 0.030)
    fig, ax = plt.subplots(figsize=(6, 4))
    for kw, lab in (({}, "aligned"), ({"lead_crowning": 10e-6}, "crowning 10 um"),
                    ({"misalignment": 2e-4}, "misalignment 0.2 mrad"),
                    ({"misalignment": 2e-4, "lead_crowning": 10e-6}, "both")):  # fmt: skip
        fl = FL.pair_face_load(hp, 200.0, slices=60, **kw)
        ax.plot(fl.z * 1e3, fl.line_load / 1e3, label=f"{lab}: K_H_beta {fl.face_load_factor:.2f}")
    ax.set_xlabel("across the face z (mm)")
    ax.set_ylabel("load per width (N/mm)")
    ax.set_title("z 20/60, m_n 3 mm, beta 15 deg, b 30 mm, T1 200 N m", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, out / "face_load.png")
    wall = time.perf_counter() - t0
    checks = [
        ("energy integrals converged at 40 Gauss points (mean, rel.)",
         next(r[2] for r in conv if r[:2] == ("points", 40)), 1e-10),
        ("double-contact share = eps_alpha - 1 (to the sampling step)",
         max(r["double_fraction_error"] for r in iso_rows), 1.0 / 256),
        ("loaded TE of unmodified profiles = F / k(theta)", max(e for _, e in te_rows), 1e-12),
        ("largest stiffness against ROSS's published 62/62 example (relative difference)",
         abs(ross["ratio"] - 1), 0.1),
        ("potential-energy mean within 30 % of ISO c_gamma_alpha b (bore/root 0.5)",
         max(abs(r["ratio"] - 1) for r in iso_rows if r["bore/root"] == 0.5), 0.3),
        ("helical ISO c', c_gamma_alpha, c_gamma_beta: code against the hand-worked case (rel.)",
         max(abs(hiso["code"][k] / v - 1) for k, v in hiso["hand"].items()), 1e-12),
        ("RMS fluctuation at eps_beta = 1 and 2 over the spur pair's (default slices)",
         max(r["rms_ratio"] for r in hfl if r["eps_beta"] in (1.0, 2.0)), 0.1),
        ("K_H_beta of 200 slices against ISO 6336-1's simplified formula (rel.)",
         max(abs(r["K_slices"] / r["K_iso"] - 1) for r in flrows), 1e-2),
        ("no-torque stiffness with tip relief = the zero-load limit (rel.)", relief["max_rel_diff"], 1e-12),
        ("lumped helical pair: axial reactions = F_t tan(beta), tilting moments = F_a r_w (rel.)",
         max(max(abs(abs(a) / lstat["F_t tan(beta)"] - 1) for a in lstat["axial reactions"]),
             max(abs(m / r - 1) for m, r in zip(lstat["tilting moments"], lstat["F_a r_w"]))), 1e-9),
        ("lumped K_H_beta with gear 1's tilt spring against the slope-left closed form (rel.)",
         max(abs(r["K lumped"] / r["K closed form"] - 1) for r in ltilt), 1e-6),
    ]  # fmt: skip
    lines = ["# Mesh stiffness from geometry: validation report", "",
             "Regenerate with `python -m validation.geometry --out validation/geometry-report` "
             f"({wall:.0f} s).", "", "## Checks", "",
             "| check | measured | tolerance | |", "|---|---|---|---|"]  # fmt: skip
    for name, val, tol in checks:
        lines.append(f"| {name} | {val:.3g} | {tol:.3g} | {'ok' if val <= tol else 'FAIL'} |")
    lines += ["", "## Convergence (z 25/40): relative change against 160 points, 512 samples", "",
              "| refined | value | mean | max of k (points) / first harmonic (samples) |",
              "|---|---|---|---|"]  # fmt: skip
    lines += [f"| {a} | {b} | {c:.2e} | {d:.2e} |" for a, b, c, d in conv]
    lines += ["", "## Potential energy against ISO 6336-1 Method B (m 4 mm, b 20 mm, T1 100 N m)", "",
              "Bores as a fraction of the root diameter: the fillet-foundation term of Sainsot "
              "et al. depends on the rim (h_f = r_f / r_int); ISO's C_R = 1 assumes solid discs.", "",
              "| z1/z2 | bore/root | eps_alpha | PE mean N/(mm um) | ISO c_gamma_alpha | ratio | sigma = k1/km |",
              "|---|---|---|---|---|---|---|"]  # fmt: skip
    lines += [f"| {r['z1']}/{r['z2']} | {r['bore/root']} | {r['contact_ratio']:.4f} | "
              f"{r['pe_mean_per_width']:.3f} | {r['iso_c_gamma_alpha']:.3f} | {r['ratio']:.3f} | "
              f"{r['sigma']:.3f} |" for r in iso_rows]  # fmt: skip
    ratios = [r["ratio"] for r in iso_rows]
    lines += ["", "## Against another code", "",
              "ROSS's `GearElementTVMS`/`Mesh` docstring example (62/62 teeth, m 2 mm, b 20 mm, bore "
              f"35 mm, E 211 GPa, G 81.2 GPa) gives a largest mesh stiffness of 4.298e8 N/m; gearmbs "
              f"gives {ross['max']:.4g} N/m ({ross['ratio'] - 1:+.1%}; mean {ross['mean']:.4g} N/m). Both "
              "model the fillet as the rack's trochoid with Sainsot's foundation; ROSS takes the "
              "root angle from a rack formula and the foundation lever to the contact point, "
              "gearmbs the fillet's angle on the root circle and Sainsot's lever to the centreline. "
              "The simpler root models give: straight extension of the base thickness "
              f"{ross['straight'] - 1:+.1%}, clamped on the base circle {ross['base'] - 1:+.1%}."]
    lines += ["", f"Ratio PE / ISO: median {np.median(ratios):.3f}, range {min(ratios):.3f} to "
              f"{max(ratios):.3f}.", "",
              "## The seed article's gears (Table 2: z 62/42, m 2.5 mm, b 85 mm)", "",
              f"Typical-value preset `seed_paper`: km = {typical.km:.4g} N/m (ISO's typical 20 "
              f"N/(mm um) x 85 mm), one harmonic sigma = {typical.stiffness[0][0] / typical.km:.2f}. "
              f"ISO 6336-1 Method B for these gears at T1 = {typical.T1:g} N m: c_gamma_alpha = "
              f"{seed_iso.details['c_gamma_alpha']:.3f} N/(mm um), km = {seed_iso.mean:.4g} N/m "
              f"(specific load {seed_iso.details['specific_load']:.3g} N/mm).", "",
              "`seed_paper_geometry` (potential energy), by bore diameter:", "",
              "| bore (m) | km (N/m) | sigma = k1/km | k2/km | input rpm at Omega 0.85 | F0 |",
              "|---|---|---|---|---|---|"]  # fmt: skip
    lines += [f"| {r['bore_diameter']:g} | {r['km']:.4g} | {r['sigma']:.3f} | {r['k2/km']:.3f} | "
              f"{r['Omega=0.85 input rpm']:.0f} | {r['F0']:.3f} |" for r in seed_rows]  # fmt: skip
    lines += ["", "A solid blank (bore 0) is clamped on an assumed shaft seat of half its root "
              "diameter; the bores given are the clamp itself. The first harmonic sigma is near the "
              "paper's 0.2, with a second harmonic that the paper's one-harmonic Eq. 17 leaves out.",
              "", "Steady response at the frequency ratios of Fig. 7 (zeta 0.05, F0 from T1 = 62 N m, "
              "b = 5 um, Table 1 error; `gm.classify`):", "",
              "| Omega | `seed_paper` (km 1.7e9, sigma 0.2) | `seed_paper_geometry` (bore 60 mm) |",
              "|---|---|---|"]  # fmt: skip
    lines += [f"| {r['Omega']:g} | {r['typical']} | {r['geometry']} |" for r in response]
    lines += ["", "## Helical gears", "",
              "### ISO 6336-1 Method B, hand-worked: z 20/60, m_n 3 mm, alpha_n 20, beta 15 deg, x 0/0, "
              "b 30 mm, T1 100 N m, steel", "",
              "By hand: beta_b = asin(sin beta cos alpha_n); z_n = z / (cos^2 beta_b cos beta); "
              "q' = 0.04723 + 0.15551 / z_n1 + 0.25791 / z_n2 (x = 0); c'_th = 1 / q'; "
              "C_B = [1 + 0.5 (1.2 - h_fP*)] [1 - 0.02 (20 - alpha_n)] = 0.975; C_M = 0.8, C_R = 1; "
              "c' = c'_th C_M C_R C_B cos beta (specific load "
              f"{hiso['specific_load']:.1f} N/mm >= 100: no low-load factor); c_gamma_alpha = "
              "c' (0.75 eps_alpha + 0.25); c_gamma_beta = 0.85 c_gamma_alpha.", "",
              "| quantity | by hand | code |", "|---|---|---|"]  # fmt: skip
    lines += [f"| {k} | {v:.7g} | {hiso['code'][k]:.7g} |" for k, v in hiso["hand"].items()]
    lines += ["", f"Potential energy (slices {helical_pair(15.0, 0.03).default_slices()}): mean "
              f"{hiso['pe_mean_per_width']:.3f} N/(mm um) of face width against ISO's c_gamma_alpha "
              f"{hiso['code']['c_gamma_alpha']:.3f}.", "",
              "### Mesh stiffness fluctuation against the overlap ratio (beta 15 deg, b from eps_beta)", "",
              "Each slice is the transverse spur pair shifted by z tan(beta_b) along the line of action; "
              "harmonic h is the spur pair's times the slices' Dirichlet kernel, sinc(pi h eps_beta) for "
              "a continuous face: the first harmonic vanishes at integer eps_beta, the rest falls with n.", "",
              "| eps_beta | b (mm) | slices | RMS / spur's | first harmonic / spur's | mean / spur's |",
              "|---|---|---|---|---|---|"]  # fmt: skip
    lines += [f"| {r['eps_beta']:g} | {r['b_mm']:.2f} | {r['slices']} | {r['rms_ratio']:.4f} | "
              f"{r['first_harmonic_ratio']:.2e} | {r['mean_ratio']:.4f} |" for r in hfl]  # fmt: skip
    lines += ["", "Slices at eps_beta = 1 (the mean does not move; the RMS the slicing leaves falls with n):", "",
              "| slices | mean (N/m) | RMS / spur's |", "|---|---|---|"]
    lines += [f"| {r['slices']} | {r['mean']:.6g} | {r['rms_ratio']:.4f} |" for r in hconv]
    lines += ["", "![](helical_fluctuation.png)", "",
              "### Face load factor: slices against ISO 6336-1's simplified K_H_beta", "",
              "The same pair at T1 = 200 N m, stiffness c_gamma_beta b, a gap F_beta_y growing linearly "
              "across the face; ISO: K = 1 + c_gamma_beta F_beta_y b / (2 F_m) up to 2, else "
              "sqrt(2 c_gamma_beta F_beta_y b / F_m) (the closed forms of a uniform foundation). "
              "The slices' peak sits half a slice inside the face end.", "",
              "| F_beta_y (um) | K slices | K ISO | contact width (mm) |", "|---|---|---|---|"]  # fmt: skip
    lines += [f"| {r['F_beta_y_um']:g} | {r['K_slices']:.4f} | {r['K_iso']:.4f} | {r['contact_width_mm']:.2f} |"
              for r in flrows]  # fmt: skip
    lines += ["", "![](face_load.png)", "",
              "### The lumped helical pair (12 coordinates, `gearmbs.gearbox.helical`)", "",
              f"Statics at T1 = {120:g} N m (bearings: radial 3e8 / 5e8 N/m, axial 2e8 / 1e8 N/m, "
              "tilt 4e5 / 9e5 N m/rad, mesh 5e8 N/m): axial bearing reactions "
              f"{lstat['axial reactions'][0]:.3f} / {lstat['axial reactions'][1]:.3f} N against "
              f"F_t tan(beta) = {lstat['F_t tan(beta)']:.3f} N; tilting moments "
              f"{lstat['tilting moments'][0]:.4f} / {lstat['tilting moments'][1]:.4f} N m against "
              f"F_a r_w = {lstat['F_a r_w'][0]:.4f} / {lstat['F_a r_w'][1]:.4f} N m.", "",
              "A misalignment of 0.1 mrad on the spur pair (20 slices), gear 1 on a tilt spring k_t: "
              "the loads tilt it until the gap slope left is s k_t / (k_t + k_s), with "
              "k_s = k b^2 (n^2 - 1) / (12 n^2) the slices' tilting stiffness; "
              "`LumpedHelicalPair.contact_statics` (each slice through the dead zone's flank "
              "contact) against `face_load` of that slope:", "",
              "| k_t / k_s | K_H_beta lumped | closed form |", "|---|---|---|"]  # fmt: skip
    lines += [f"| {r['k_t/k_s']:g} | {r['K lumped']:.6f} | {r['K closed form']:.6f} |" for r in ltilt]
    lines += ["",
              "## The bore, and the tip relief at zero torque", "",
              "z 20/60, m 3 mm, b 30 mm, E 206 GPa (ISO's steel reference, so E/E_st = 1). Sainsot's "
              "foundation clamps each rim at its bore on a rigid shaft; a solid blank (bore 0) is clamped "
              "on an assumed shaft seat of half its root diameter (before: the fit extrapolated to "
              "h_f = 7, half the stiffness); a small bore still lies outside the fit (warned).", "",
              "| bore (mm) | PE mean (N/m) | ISO (N/m) | fit extrapolated |", "|---|---|---|---|"]  # fmt: skip
    lines += [f"| {r['bore_mm']:g} | {r['pe_mean']:.4g} | {r['iso']:.4g} | {'yes' if r['extrapolated'] else 'no'} |"
              for r in bores]  # fmt: skip
    lines += ["", f"Tip relief 10 um over 3 mm on both gears, bore 35 mm: no torque min "
              f"{relief['no_torque_min']:.4g}, mean {relief['no_torque_mean']:.4g} N/m; 1e-6 N m: min "
              f"{relief['tiny_torque_min']:.4g}, mean {relief['tiny_torque_mean']:.4g} N/m (before the "
              "fix the no-torque call dropped every relieved pair, k = 0 wherever all were relieved).", ""]
    lines += ["", "![](mesh_stiffness.png)", "", "![](transmission_error.png)", "",
              "![](pe_vs_iso.png)", ""]  # fmt: skip
    save_text(out / "report.md", "\n".join(lines))
    save_text(out / "results.json", json.dumps(
        {"convergence": conv, "against_iso": iso_rows, "te": te_rows, "seed": seed_rows, "seed_response": response, "ross": ross,
         "helical_iso": hiso, "helical_fluctuation": hfl, "helical_slices": hconv, "face_load": flrows,
         "bores": bores, "zero_torque_relief": relief, "lumped_statics": lstat,
         "lumped_tilt": ltilt,
         "checks": [{"name": n, "measured": v, "tolerance": t} for n, v, t in checks]},
        indent=1, default=float))  # fmt: skip
    return checks


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m validation.geometry", description=__doc__)
    ap.add_argument("--out", default="validation/geometry-report")
    args = ap.parse_args(argv)
    checks = run(args.out)
    for name, val, tol in checks:
        print(f"{'ok  ' if val <= tol else 'FAIL'} {val:.2e} <= {tol:.0e}  {name}")
    return 0 if all(v <= t for _, v, t in checks) else 1


if __name__ == "__main__":
    sys.exit(main())
