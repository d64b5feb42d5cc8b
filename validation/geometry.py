"""Validation of the mesh stiffness and transmission error from geometry: the
potential-energy method (Ma et al. 2014) against ISO 6336-1 Method B and published examples.

``python -m validation.geometry --out validation/geometry-report`` writes ``report.md``,
``results.json`` and figures: convergence of the energy integrals and of the sampling,
the potential-energy mean against ISO 6336-1 c_gamma_alpha over a range of tooth
numbers, the double-contact share against eps_alpha - 1, the loaded TE against F / k,
and the seed article's gears from geometry against the typical-value preset. The fast
subset is in ``tests/test_geometry.py``. About 20 s.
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
from gearmbs.plotting import _plt, plot_mesh_stiffness, plot_transmission_error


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
    lines += ["", "A solid blank lies outside Sainsot's fit range (h_f <= 7 is used), which makes "
              "the foundation soft; with a 40 mm shaft seat the geometry gives a km within 2 % of "
              "the typical value 1.7e9 N/m (2.0e9 with 60 mm, 2.1e9 with 80 mm) and a first "
              "harmonic sigma = 0.22-0.23, near the paper's 0.2, but also a second harmonic of "
              "0.14 that the paper's one-harmonic Eq. 17 leaves out.",
              "", "Steady response at the frequency ratios of Fig. 7 (zeta 0.05, F0 from T1 = 62 N m, "
              "b = 5 um, Table 1 error; `gm.classify`):", "",
              "| Omega | `seed_paper` (km 1.7e9, sigma 0.2) | `seed_paper_geometry` (bore 60 mm) |",
              "|---|---|---|"]  # fmt: skip
    lines += [f"| {r['Omega']:g} | {r['typical']} | {r['geometry']} |" for r in response]
    lines += ["", "![](mesh_stiffness.png)", "", "![](transmission_error.png)", "",
              "![](pe_vs_iso.png)", ""]  # fmt: skip
    save_text(out / "report.md", "\n".join(lines))
    save_text(out / "results.json", json.dumps(
        {"convergence": conv, "against_iso": iso_rows, "te": te_rows, "seed": seed_rows, "seed_response": response, "ross": ross,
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
