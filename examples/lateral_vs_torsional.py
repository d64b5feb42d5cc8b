"""How bearing compliance moves the mesh resonance and the regimes of the seed pair.

Left: the natural frequencies of the lumped lateral-torsional pair against bearing
stiffness, relative to the torsional omega0 = sqrt(km/me), marker area by the share of the
mode's strain energy stored in the mesh (the mesh modes). Right: Poincare bifurcation
diagrams over the frequency ratio, torsional (SDOF solver) against lateral-torsional
(gears on 5e8 N/m bearings, standalone compiled solver), both from the static preload::

    python examples/lateral_vs_torsional.py [OUT]
"""

import sys
from pathlib import Path

import numpy as np

import gearmbs as gm
from gearmbs.gearbox.assembly import assemble, modes
from gearmbs.gearbox import lumped_pair_config
from gearmbs.lateral import simulate_lateral_batch
from gearmbs.plotting import pyplot as _plt

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "gearmbs-output")
    out.mkdir(parents=True, exist_ok=True)
    p = gm.presets.seed_paper(Omega=1.0)
    w0 = p.omega0
    ks = np.logspace(7, 12, 26)
    freq, share = [], []
    for k in ks:
        a = assemble(lumped_pair_config(p, ({"kxx": k, "kyy": k}, {"kxx": k, "kyy": k})))
        md = modes(a)
        phi = md.shapes
        mesh_energy = a.meshes[0].km * (a.meshes[0].v @ phi) ** 2
        freq.append(md.omega / w0)
        share.append(mesh_energy / np.einsum("ij,ik,kj->j", phi, a.K, phi))
    freq, share = np.array(freq), np.array(share)
    Omegas = np.linspace(0.5, 2.0, 76)
    tors = gm.bifurcation(p.dimensionless(), "Omega", Omegas, direction="independent",
                          periods=40, transient=200, steps_per_period=128)  # fmt: skip
    kb = 5e8
    cfg = lumped_pair_config(p, ({"kxx": kb, "kyy": kb}, {"kxx": kb, "kyy": kb}))
    speeds = Omegas * w0 / p.gear1.z
    lat = simulate_lateral_batch(cfg, speeds, periods=40, transient=200, steps_per_period=128,
                                 record="none")  # fmt: skip
    a = lat.assembly
    v = a.meshes[0].v[a.free]
    m = cfg.meshes[0]
    e0 = gm.fourier_series(0.0, m.error, m.error_mean)  # the section is at phase 0
    u_lat = (lat.poincare_state[:, :, : len(v)] @ v - e0) / p.l
    plt = _plt()
    fig, (ax0, ax1, ax2) = plt.subplots(1, 3, figsize=(15, 4.5))
    for j in range(freq.shape[1]):
        ax0.scatter(ks, freq[:, j], s=60 * share[:, j] + 2, color=f"C{j}")
    ax0.set_xscale("log")
    ax0.axhline(1.0, color="k", lw=0.8)
    ax0.set_xlabel("bearing stiffness (N/m), all four directions")
    ax0.set_ylabel("natural frequency / omega0")
    ax0.set_title("modes of the lumped pair (area: mesh energy share)")
    for ax, pts, title in ((ax1, tors.points, "torsional (Eq. 13)"),
                           (ax2, list(u_lat), f"lateral-torsional, bearings {kb:.0e} N/m")):  # fmt: skip
        for x, y in zip(Omegas, pts):
            ax.plot(np.full(len(y), x), y, ",k", alpha=0.6)
        ax.set_xlabel("Omega = omega_e / omega0 (torsional)")
        ax.set_ylabel("Poincare u")
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(out / "lateral_vs_torsional.png", dpi=120)
    i = int(np.argmin(np.abs(ks - kb)))
    j = np.argsort(share[i])[::-1][:2]
    print(f"at {kb:.0e} N/m bearings the two modes with most mesh energy are at "
          f"{freq[i, j[0]]:.3f} and {freq[i, j[1]]:.3f} omega0 (shares {share[i, j[0]]:.2f}, "
          f"{share[i, j[1]]:.2f}); "
          f"peak DTE at Omega = {Omegas[np.argmax(tors.dte_peak_to_peak)]:.2f} (torsional) and "
          f"{Omegas[np.argmax(np.ptp(u_lat, axis=1))]:.2f} (lateral)")
    print(f"wrote {out / 'lateral_vs_torsional.png'}")
