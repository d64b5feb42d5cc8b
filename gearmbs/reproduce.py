"""Reproduction of the seed article's Figs. 4-7 and the claims of its text.

Every figure uses the dimensionless parameters of :func:`reproduction_params`, i.e.
the ``seed_paper`` preset (Table 1 error harmonics; zeta = 0.05, F0 = 0.50, b/l = 5
chosen by ``validation/search_parameters.py``, since the paper states none of them).
Each ``fig*`` function writes its figure (PNG) and data (``.npz``) to `out` and returns
the paper's claims for that figure with what gearmbs finds (:class:`Claim`).
"""

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import presets
from .analysis.bifurcation import bifurcation, frequency_response
from .analysis.classify import classify_many
from .analysis.spectrum import amplitude_spectrum
from .io import save_figure, save_npz, save_text
from .pair.sdof import simulate
from .deprecation import positional_for_now

#: transient and recorded mesh periods for classification (the exponent's window)
CLASSIFY = dict(transient=300, periods=400, steps_per_period=256)
#: recorded periods for the plotted histories
SHOW = dict(transient=300, periods=100, steps_per_period=256)


@dataclass
class Claim:
    """One claim of the paper and what gearmbs finds under the reproduction parameters."""

    figure: str
    claim: str
    params: str
    found: str
    reproduced: bool


def reproduction_params(Omega=0.8, sigma=0.2, **changes):
    """The dimensionless set used for every figure (see the module docstring).

    ``changes`` are applied with :meth:`DimensionlessParams.with_value` (e.g. ``b=1.0``,
    ``e_1=6.5``).
    """
    p = presets.seed_paper(Omega=Omega, sigma=sigma).dimensionless()
    p = dataclasses.replace(p, F0=round(p.F0, 4), b=round(p.b, 6))
    for name, value in changes.items():
        p = p.with_value(name, value)
    return p


def _settle_note(c):
    """Where the classifier had to extend the transient, say to how many periods."""
    return f", after {c.transient} transient periods" if c.transient and c.transient > CLASSIFY["transient"] else ""


def _describe(c):
    kind = c.kind + (f" (period {c.period})" if c.period else "")
    return f"{kind}, lambda = {c.lyapunov:+.4f}, impacts {c.impact}{_settle_note(c)}"


def _save(fig, path):
    import matplotlib.pyplot as plt

    save_figure(fig, path)
    plt.close(fig)
    return path


def _label(p):
    return (
        f"zeta={p.zeta:g}, F0={p.F0:g}, b={p.b:g}, Omega={p.Omega:g}, "
        f"sigma={p.sigma:g}, e_1={p.error[0][0]:g}"
    )


#: how u and tau are scaled in the figures (the seed preset's l and omega_0)
U_UNIT = "u = q / l, l = 1 um: mesh deflection in micrometres"


def _sentence(p, varied):
    """The parameters held fixed in a figure, as a readable clause (`varied` left out)."""
    parts = {"zeta": f"damping ratio {p.zeta:g}", "F0": f"mean load F0 = {p.F0:.3g}",
             "b": f"half backlash {p.b:g} um", "sigma": f"stiffness fluctuation sigma = {p.sigma:g}",
             "Omega": f"frequency ratio {p.Omega:g}"}  # fmt: skip
    kept = [t for k, t in parts.items() if k != varied]
    return ", ".join(kept) + ", Table 1 error"


def _mesh_period_ms(Omega, sigma=0.2):
    """One mesh period (ms) of the seed preset at frequency ratio `Omega`."""
    ph = presets.seed_paper(Omega=Omega, sigma=sigma)
    return 2 * np.pi / ph.omega_e * 1e3


def fig4(out, Omega=0.8):
    """Fig. 4a-c: sigma = 0, 0.4, 0.6 (time history, spectrum, phase portrait)."""
    from .plotting import pyplot as _plt

    out = Path(out)
    sigmas = (0.0, 0.4, 0.6)
    ps = [reproduction_params(Omega=Omega, sigma=s) for s in sigmas]
    cs = classify_many(ps, **CLASSIFY)
    runs = [simulate(p, **SHOW) for p in ps]
    plt = _plt()
    fig, axes = plt.subplots(3, 3, figsize=(13, 9.5), layout="constrained")
    T_ms = _mesh_period_ms(Omega)
    for row, s, r, c in zip(axes, sigmas, runs, cs):
        n = 20 * r.steps_per_period + 1
        periods = (r.tau[-n:] - r.tau[-n]) / (2 * np.pi / r.params.Omega)
        row[0].plot(periods, r.u[-n:], lw=0.8)
        row[0].set_ylabel(f"sigma = {s:g}\nu (um of mesh deflection)")
        row[0].set_title("time history, last 20 mesh periods", fontsize=9)
        spec = amplitude_spectrum(r)
        row[1].semilogy(spec.order, np.maximum(spec.amplitude, 1e-9), lw=0.8)
        row[1].set_xlim(0, 5)
        row[1].set_ylim(1e-4, None)
        row[1].set_ylabel("amplitude of u (um)")
        row[1].set_title("spectrum", fontsize=9)
        row[2].plot(r.u, r.du, lw=0.3, label="trajectory")
        pu, pdu = r.poincare()
        row[2].plot(pu, pdu, ".", ms=3, color="C3", label="Poincare points (once per mesh period)")
        row[2].set_ylabel("du/dtau")
        row[2].set_title(f"phase portrait: {c.kind}" + (f" (period {c.period})" if c.period else ""),
                         fontsize=9)  # fmt: skip
        row[2].legend(loc="upper right", fontsize=7)
    axes[-1][0].set_xlabel(f"time (mesh periods; one mesh period = {T_ms:.3g} ms)")
    axes[-1][1].set_xlabel("frequency / mesh frequency")
    axes[-1][2].set_xlabel("u (um)")
    fig.suptitle(f"Fig. 4: the response as the stiffness fluctuation sigma grows\n({_sentence(ps[0], 'sigma')})\n"
                 f"{U_UNIT}", fontsize=10)  # fmt: skip
    save_npz(
        out / "fig4.npz",
        {f"u_sigma{s:g}": r.u for s, r in zip(sigmas, runs)}
        | {f"du_sigma{s:g}": r.du for s, r in zip(sigmas, runs)}
        | {"tau": runs[0].tau},
        params=[p.to_dict() for p in ps],
    )
    _save(fig, out / "fig4.png")
    rms = [float(r.summary.u_std[0]) for r in runs]
    expected = [("periodic", 1), ("quasi-periodic", None), ("chaotic", None)]
    words = ["harmonic (period-1)", "quasi-periodic", "chaotic"]
    claims = [
        Claim(
            "4",
            f"sigma = {s:g}: {w}",
            _label(p),
            _describe(c),
            c.kind == k and (per is None or c.period == per),
        )
        for s, w, p, c, (k, per) in zip(sigmas, words, ps, cs, expected)
    ]
    claims.append(
        Claim(
            "4",
            "vibration amplitude grows with sigma",
            "as above",
            "RMS of u about its mean: " + ", ".join(f"{v:.3g}" for v in rms),
            bool(rms[0] < rms[1] < rms[2]),
        )
    )
    return claims


def fig5(out, Omega=0.85, bs=(0.5, 1.0, 2.0, 5.0, 10.0, 20.0)):
    """Fig. 5: phase portraits for growing backlash, constant stiffness, Omega = 0.85."""
    from .plotting import plot_phase_portraits

    out = Path(out)
    ps = [reproduction_params(Omega=Omega, sigma=0.0, b=b) for b in bs]
    cs = classify_many(ps, **CLASSIFY)
    runs = [simulate(p, **SHOW) for p in ps]
    labels = [
        f"b/l = {b:g}: {c.kind}" + (f" {c.period}" if c.period else "") for b, c in zip(bs, cs)
    ]
    save_npz(
        out / "fig5.npz",
        {f"u_b{b:g}": r.u for b, r in zip(bs, runs)}
        | {f"du_b{b:g}": r.du for b, r in zip(bs, runs)},
        params=[p.to_dict() for p in ps],
    )
    _save(
        plot_phase_portraits(
            runs, labels, title=f"Fig. 5: phase portraits as the backlash grows\n({_sentence(ps[0], 'b')})\n{U_UNIT}"
        ),
        out / "fig5.png",
    )
    kinds = [c.kind for c in cs]
    first_chaos = next((i for i, k in enumerate(kinds) if k == "chaotic"), None)
    small_periodic = first_chaos is not None and all(
        cs[i].kind == "periodic" and cs[i].period == 1 for i in range(first_chaos)
    )
    dyn = [float(r.summary.dynamic_factor[0]) for r in runs]
    seps = [int(c.separations) for c in cs]
    return [
        Claim(
            "5",
            "small backlash: single-frequency (period-1) response, little changed by b",
            f"b/l in {bs}",
            ", ".join(
                f"b={b:g}: {c.kind}{' ' + str(c.period) if c.period else ''}{_settle_note(c)}"
                for b, c in zip(bs, cs)
            ),
            bool(small_periodic and first_chaos > 1),
        ),
        Claim(
            "5",
            "larger backlash: the response turns chaotic",
            "as above",
            f"first chaotic at b/l = {bs[first_chaos]:g}"
            if first_chaos is not None
            else "no chaotic response in the range",
            first_chaos is not None,
        ),
        Claim(
            "5",
            "larger backlash: mesh impacts more serious",
            "as above",
            "dynamic factor "
            + ", ".join(f"{v:.2f}" for v in dyn)
            + "; separations "
            + ", ".join(map(str, seps)),
            bool(dyn[-1] > dyn[0]),
        ),
    ]


def fig6(out, errors=(3.45, 6.5), omegas=None):
    """Fig. 6: frequency response for two first-harmonic error amplitudes."""
    from .plotting import plot_frequency_response

    out = Path(out)
    omegas = np.linspace(0.5, 3.5, 121) if omegas is None else np.asarray(omegas)
    curves = [
        frequency_response(reproduction_params(e_1=e), omegas, direction="up", **SHOW)
        for e in errors
    ]
    fig = plot_frequency_response(
        curves,
        [f"e_1 = {e:g}" for e in errors],
        measure="rms",
        title="Fig. 6: frequency response, two error amplitudes",
    )
    fig.axes[0].axvline(0.85, color="0.5", lw=0.8, ls=":")
    for e, c in zip(errors, curves):
        c.to_npz(out / f"fig6_e{e:g}.npz")
        c.to_csv(out / f"fig6_e{e:g}.csv")
    _save(fig, out / "fig6.png")
    at = [simulate(reproduction_params(Omega=0.85, e_1=e), **SHOW) for e in errors]
    rms = [float(r.summary.u_std[0]) for r in at]
    frac = float(np.mean(curves[1].rms > curves[0].rms))
    return [
        Claim(
            "6",
            "at Omega = 0.85 the larger error amplitude (6.5) gives a much larger response",
            _label(at[0].params) + " vs e_1 = 6.5",
            f"RMS of u: {rms[0]:.3g} vs {rms[1]:.3g} (ratio {rms[1] / rms[0]:.2f})",
            bool(rms[1] > 1.2 * rms[0]),
        ),
        Claim(
            "6",
            "across Omega the larger error amplitude gives the larger response",
            f"Omega in [{omegas[0]:g}, {omegas[-1]:g}], {omegas.size} values, up sweep",
            f"larger RMS at {100 * frac:.0f} % of the Omega values",
            frac > 0.9,
        ),
    ]


FIG7 = (
    (0.8, "periodic", 1, "period-1 (T = 2 pi / Omega)"),
    (1.15, "chaotic", None, "chaotic"),
    (1.85, "periodic", 2, "period-2 (harmonic, twice the period)"),
    (2.35, "quasi-periodic", None, "quasi-periodic"),
    (3.0, "chaotic", None, "chaotic"),
    (3.5, "periodic", 1, "harmonic (period-1)"),
)


def fig7(out):
    """Fig. 7: phase portraits at Omega = 0.8, 1.15, 1.85, 2.35, 3.0, 3.5."""
    from .plotting import plot_phase_portraits

    out = Path(out)
    ps = [reproduction_params(Omega=w) for w, *_ in FIG7]
    cs = classify_many(ps, **CLASSIFY)
    runs = [simulate(p, **SHOW) for p in ps]
    labels = [
        f"Omega = {w:g}: {c.kind}" + (f" {c.period}" if c.period else "")
        for (w, *_), c in zip(FIG7, cs)
    ]
    save_npz(
        out / "fig7.npz",
        {f"u_Omega{w:g}": r.u for (w, *_), r in zip(FIG7, runs)}
        | {f"du_Omega{w:g}": r.du for (w, *_), r in zip(FIG7, runs)},
        params=[p.to_dict() for p in ps],
    )
    _save(
        plot_phase_portraits(
            runs,
            labels,
            title=f"Fig. 7: phase portraits at six frequency ratios\n({_sentence(ps[0], 'Omega')})\n{U_UNIT}",
        ),
        out / "fig7.png",
    )
    return [
        Claim(
            "7",
            f"Omega = {w:g}: {words}",
            _label(p),
            _describe(c),
            c.kind == kind and (per is None or c.period == per),
        )
        for (w, kind, per, words), p, c in zip(FIG7, ps, cs)
    ]


def bifurcation_diagrams(out, n=300):
    """Bifurcation diagrams in Omega (up and down sweeps) and sigma, not in the paper."""
    from .plotting import pyplot as _plt

    out = Path(out)
    plt = _plt()
    p = reproduction_params()
    omegas = np.linspace(0.5, 3.5, n)
    fig, axes = plt.subplots(3, 1, figsize=(9, 10), layout="constrained")
    for ax, direction in zip(axes[:2], ("up", "down")):
        b = bifurcation(p, "Omega", omegas, direction=direction, **SHOW)
        b.plot(ax=ax, title=f"Poincare points over the frequency ratio, {direction} sweep ({_sentence(p, 'Omega')})")
        b.to_npz(out / f"bifurcation_Omega_{direction}.npz")
    sig = bifurcation(p, "sigma", np.linspace(0.0, 0.8, n // 2), direction="up", **SHOW)
    sig.plot(ax=axes[2], title=f"Poincare points over the stiffness fluctuation, up sweep ({_sentence(p, 'sigma')})")
    sig.to_npz(out / "bifurcation_sigma.npz")
    _save(fig, out / "bifurcation.png")
    return []


FIGURES = {
    "fig4": fig4,
    "fig5": fig5,
    "fig6": fig6,
    "fig7": fig7,
    "bifurcation": bifurcation_diagrams,
}


def claims_markdown(claims):
    """The claims as a Markdown table."""
    lines = [
        f"Classified after {CLASSIFY['transient']} transient mesh periods (longer where the Poincare "
        f"section was not yet stationary, as noted) over {CLASSIFY['periods']} recorded periods, "
        f"{CLASSIFY['steps_per_period']} RK4 steps per period.",
        "",
        "| Fig. | claim of the paper | parameters | gearmbs finds | reproduced |",
        "|---|---|---|---|---|",
    ]
    for c in claims:
        lines.append(
            f"| {c.figure} | {c.claim} | {c.params} | {c.found} | "
            f"{'yes' if c.reproduced else '**no**'} |"
        )
    return "\n".join(lines) + "\n"


@positional_for_now("log")
def run(figures, out, *, log=print):
    """Run the named figures (keys of :data:`FIGURES`, or ``"all"``) into `out`."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    names = list(FIGURES) if "all" in figures else list(figures)
    for name in names:  # all names checked before the first figure runs
        if name not in FIGURES:
            raise ValueError(
                f"`figure` = {name!r} is not allowed: one of {sorted(FIGURES)} or 'all'."
            )
    claims = []
    import time

    t0 = time.perf_counter()
    for k, name in enumerate(names, start=1):
        log(f"[{k}/{len(names)}] {name} ... ({time.perf_counter() - t0:.0f} s so far)")
        got = FIGURES[name](out)
        claims += got
        log(
            f"{name}: wrote {out / (name + '.png')}"
            + (f"; {sum(c.reproduced for c in got)} of {len(got)} claims reproduced" if got else "")
        )
    if claims:
        save_text(out / "claims.md", claims_markdown(claims))
    return claims
