"""Figures from results: functions take results, return matplotlib figures, compute no physics."""

import numpy as np
from .deprecation import positional_for_now


def pyplot():
    """matplotlib.pyplot, on the Agg backend when there is no display."""
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg") and not _has_display():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


_plt = pyplot


def _has_display():
    import os

    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


@positional_for_now("periods_shown", "title", "spectrum")
def plot_result(result, kind="overview", *, periods_shown=20, title=None, spectrum=None):
    """Time history, spectrum and phase portrait (with Poincare points) of one run.

    Parameters
    ----------
    result : SDOFResult or MBSResult
    kind : {"overview", "time", "spectrum", "phase"}
        All three panels, or one of them.
    periods_shown : int
        Mesh periods of the time history shown (the last ones).
    spectrum : Spectrum, optional
        Precomputed spectrum (default: :func:`gearmbs.analysis.amplitude_spectrum`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from .analysis.spectrum import amplitude_spectrum

    kinds = ("overview", "time", "spectrum", "phase")
    if kind not in kinds:
        raise ValueError(f"`kind` = {kind!r} is not allowed: one of {kinds}.")
    plt = _plt()
    panels = ("time", "spectrum", "phase") if kind == "overview" else (kind,)
    fig, axes = plt.subplots(
        1, len(panels), figsize=(4.2 * len(panels), 3.4), squeeze=False, layout="constrained"
    )
    N = result.steps_per_period
    phys = getattr(result, "physical", None)
    u_label = (f"u = q / l (l = {phys.l * 1e6:g} um)" if phys is not None
               else "$u$ (mesh deflection / l)")  # fmt: skip
    for ax, panel in zip(axes[0], panels):
        if panel == "time":
            n = min(result.u.size, periods_shown * N + 1)
            if phys is not None:  # time in mesh periods, with the mesh period in ms
                T = 2 * np.pi / result.params.Omega
                ax.plot((result.tau[-n:] - result.tau[-n]) / T, result.u[-n:], lw=0.8)
                ax.set_xlabel(f"time (mesh periods; 1 mesh period = {2e3 * np.pi / phys.omega_e:.3g} ms)")
            else:
                ax.plot(result.tau[-n:], result.u[-n:], lw=0.8)
                ax.set_xlabel(r"$\tau = \omega_0 t$")
            ax.set_ylabel(u_label)
            ax.set_title("time history")
        elif panel == "spectrum":
            s = spectrum if spectrum is not None else amplitude_spectrum(result)
            ax.semilogy(s.order, np.maximum(s.amplitude, 1e-12), lw=0.8)
            ax.set_xlim(0, min(6, s.order[-1]))
            ax.set_ylim(bottom=max(1e-6, s.amplitude[1:].max() * 1e-6))
            ax.set_xlabel(r"frequency / mesh frequency")
            ax.set_ylabel("amplitude of u" + (" (um)" if phys is not None and phys.l == 1e-6 else ""))
            ax.set_title("spectrum")
        elif panel == "phase":
            ax.plot(result.u, result.du, lw=0.3, alpha=0.6)
            pu, pdu = result.poincare()
            ax.plot(pu, pdu, ".", ms=3, color="C3", label="Poincaré")
            ax.set_xlabel(u_label if phys is not None else r"$u$")
            ax.set_ylabel(r"$du/d\tau$")
            ax.set_title("phase portrait")
            # outside the axes: inside, it covered Poincare points of wide orbits
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    if title:
        fig.suptitle(title)
    return fig


@positional_for_now("title")
def plot_bifurcation(bif, ax=None, *, title=None):
    """Poincare u against the swept parameter; returns the figure."""
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    else:
        fig = ax.figure
    for v, pts in zip(bif.values, bif.points):
        ax.plot(np.full(len(pts), v), pts, ",k", alpha=0.5)
    ax.set_xlabel(bif.name)
    ax.set_ylabel(r"Poincaré $u$")
    ax.set_title(_wrap_title(ax, title or f"bifurcation diagram ({bif.direction} sweep)"),
                 fontsize=9)  # fmt: skip
    return fig


def _wrap_title(ax, text, fontsize=9):
    """Break a title into lines that fit the width of `ax` (long titles were clipped)."""
    import textwrap

    width_in = ax.figure.get_figwidth() * ax.get_position().width
    chars = max(20, int(width_in * 72 / (0.55 * fontsize)))  # mean glyph about 0.55 em
    return "\n".join(textwrap.wrap(text, chars)) if len(text) > chars else text


@positional_for_now("measure", "ax", "title")
def plot_frequency_response(curves, labels, *, measure="rms", ax=None, title=None):
    """One line per sweep of `measure` (``rms``, ``peak_to_peak``, ``dte_rms``,
    ``dte_peak_to_peak``, ``dynamic_factor``); returns the figure."""
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    else:
        fig = ax.figure
    for c, lab in zip(curves, labels):
        ax.plot(c.values, getattr(c, measure), ".-", ms=2, lw=0.8, label=lab)
    ax.set_xlabel(curves[0].name)
    ylabels = {
        "rms": "RMS of $u$",
        "peak_to_peak": "peak-to-peak of $u$",
        "dte_rms": "RMS of dynamic transmission error",
        "dte_peak_to_peak": "peak-to-peak of dynamic transmission error",
        "dynamic_factor": "dynamic factor",
    }
    ax.set_ylabel(ylabels.get(measure, measure))
    ax.legend()
    if title:
        ax.set_title(title)
    return fig


@positional_for_now("labels", "title")
def plot_overlay(tau, reference, other, *, labels=("SDOF", "exudyn"), title=None):
    """Two u(tau) histories and their difference (validation plots)."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 4.5), sharex=True, layout="constrained")
    a1.plot(tau, reference, lw=1.5, label=labels[0])
    a1.plot(tau, other, "--", lw=1.0, label=labels[1])
    a1.set_ylabel("$u$")
    a1.legend(fontsize=8)
    a2.plot(tau, other - reference, lw=0.8, color="C3")
    a2.set_ylabel("difference")
    a2.set_xlabel(r"$\tau$")
    if title:
        a1.set_title(title)
    return fig


@positional_for_now("ncols", "title")
def plot_phase_portraits(results, labels, *, ncols=3, title=None):
    """Grid of phase portraits with Poincare points (Figs. 5 and 7).

    One legend below the panels (inside a panel it covered Poincare points); axes in um of
    mesh deflection when the results carry physical parameters.
    """
    plt = _plt()
    n = len(results)
    nrows = -(-n // ncols)
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(3.6 * ncols, 3.1 * nrows + 0.4), squeeze=False, layout="constrained"
    )
    for k, (ax, r, lab) in enumerate(zip(axes.flat, results, labels)):
        ax.plot(r.u, r.du, lw=0.3, alpha=0.6, label="trajectory")
        pu, pdu = r.poincare()
        ax.plot(pu, pdu, ".", ms=2.5, color="C3", label="Poincare points (once per mesh period)")
        ax.set_title(_wrap_title(ax, str(lab)), fontsize=9)
        phys = getattr(r, "physical", None)
        if phys is not None:
            ax.set_xlabel(f"u = q / l (l = {phys.l * 1e6:g} um)")
        else:
            ax.set_xlabel("u (mesh deflection / l, dimensionless)")
        ax.set_ylabel(r"$du/d\tau$ (dimensionless)")
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.legend(*_merged_handles(axes.flat[:1]), loc="outside lower center", ncols=2, fontsize=8,
               frameon=False)  # fmt: skip
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


@positional_for_now("orders", "max_modes", "title", "labels", "critical")
def plot_campbell(campbell, ax=None, *, orders=(), max_modes=12, title=None, labels=None,
                  critical=None):
    """Campbell diagram: damped natural frequencies (Hz) against input speed (rpm).

    Forward whirl solid, backward dashed, no lateral motion dotted. `orders` is a
    sequence of ``(label, factor)``: excitation lines ``f = factor * speed`` (e.g. the
    mesh frequency, ``factor = z1``, or the 1x running speed), drawn in grey and named at
    their ends. `labels` names the modes (one per mode, lowest first, e.g.
    :func:`gearmbs.analysis.critical_speeds.mode_labels`) in a legend outside the axes;
    `critical` (a :class:`gearmbs.analysis.critical_speeds.CriticalSpeeds`) marks the crossings.
    """
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(10 if labels else 7, 5), layout="constrained")
    else:
        fig = ax.figure
    rpm = campbell.speeds * 60 / (2 * np.pi)
    styles = {"forward": "-", "backward": "--", "none": ":"}
    n = min(max_modes, campbell.frequencies.shape[1])
    for j in range(n):
        f = campbell.frequencies[:, j] / (2 * np.pi)
        w = campbell.whirl[:, j]
        first = True
        for kind, ls in styles.items():
            sel = w == kind
            if np.any(sel):
                lab = None
                if labels is not None and first and j < len(labels):
                    lab = f"{j + 1}: {f[0]:.0f} Hz, {labels[j]}"
                    first = False
                color = plt.cm.tab20(j % 20) if n > 10 else f"C{j}"  # distinct for 12 modes
                ax.plot(rpm[sel], f[sel], ls, color=color, marker=".", ms=3, label=lab)
    fmax = campbell.frequencies[:, :n].max() / (2 * np.pi)
    for label, factor in orders:
        ax.plot(rpm, factor * campbell.speeds / (2 * np.pi), "-", color="0.45", lw=0.8)
        f_end = factor * campbell.speeds[-1] / (2 * np.pi)
        if f_end <= 1.05 * fmax:
            ax.annotate(label, (rpm[-1], f_end), fontsize=7, ha="right", va="bottom")
        else:  # the line leaves through the top: name it there
            ax.annotate(label, (1.05 * fmax / factor * 60, 1.05 * fmax), fontsize=7,
                        ha="right", va="top", rotation=0)  # fmt: skip
    if critical is not None:
        rows = [r for r in critical if r.frequency_hz <= 1.05 * fmax]
        if rows:
            ax.plot([r.rpm for r in rows], [r.frequency_hz for r in rows], "o", mfc="none",
                    mec="k", ms=6, label="critical speeds")  # fmt: skip
    ax.set_xlim(rpm[0], rpm[-1])
    ax.set_ylim(0, 1.05 * fmax)
    ax.set_xlabel("input speed (rpm)")
    ax.set_ylabel("natural frequency (Hz)")
    ax.set_title(title or "Campbell diagram (solid: forward, dashed: backward whirl)")
    if labels is not None:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, title="modes at rest",
                  title_fontsize=7, frameon=False)  # fmt: skip
    return fig, ax


@positional_for_now("orders", "title")
def plot_gearbox_result(result, periods_shown=10, *, orders=8, title=None):
    """DTE history and the spectra of the DTE and the bearing forces over mesh orders."""
    from .analysis.spectrum import signal_spectrum

    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    N = result.steps_per_period
    d = np.atleast_2d(result.delta)
    n = min(d.shape[1], periods_shown * N + 1)
    names = [m.name for m in result.assembly.config.meshes]
    for k, name in enumerate(names):
        axes[0].plot(result.t[:n] * 1e3, (d[k, :n] - d[k].mean()) * 1e6, label=name)
        sp = signal_spectrum(d[k], N)
        sel = sp.order <= orders
        axes[1].plot(sp.order[sel], sp.amplitude[sel] * 1e6, label=name)
    axes[0].set_xlabel("t (ms)")
    axes[0].set_ylabel("DTE about its mean (um)")
    axes[1].set_xlabel("order (multiples of the first mesh frequency)")
    axes[1].set_ylabel("DTE amplitude (um)")
    for name, F in result.bearing_forces.items():
        sp = signal_spectrum(np.hypot(F[:, 0], F[:, 1]), N)
        sel = sp.order <= orders
        axes[2].semilogy(sp.order[sel][1:], sp.amplitude[sel][1:], label=name)
    axes[2].set_xlabel("order")
    axes[2].set_ylabel("|bearing force| amplitude (N)")
    for ax in axes:
        ax.legend(fontsize=8)
    fig.suptitle(title or "gearbox response")
    fig.tight_layout()
    return fig, axes


@positional_for_now("title")
def plot_mesh_stiffness(stiffness, harmonics=12, *, title=None):
    """Mesh stiffness over one mesh cycle with the double-contact zones shaded, and its spectrum.

    `stiffness` is one :class:`~gearmbs.geometry.MeshStiffness` or a sequence of them
    (e.g. the potential-energy curve and the ISO 6336 mean).
    """
    plt = _plt()
    items = list(stiffness) if isinstance(stiffness, (list, tuple)) else [stiffness]
    fig, (ax, axs) = plt.subplots(1, 2, figsize=(12, 4.2), gridspec_kw={"width_ratios": [3, 2]})
    first = items[0]
    cycle = first.angle[-1] + (first.angle[1] - first.angle[0])
    for start, end, pairs in first.zones:
        if pairs >= 2:
            ax.axvspan(start / cycle, end / cycle, color="0.9", lw=0)
    for j, ms in enumerate(items):
        label = f"{ms.method}: mean {ms.mean / 1e9:.4g} N/um"
        ax.plot(ms.angle / cycle, ms.k / 1e9, color=f"C{j}", label=label)
        h = ms.harmonics[:harmonics]
        if h:
            n = np.arange(1, len(h) + 1)
            w = 0.8 / len(items)
            axs.bar(n + (j - (len(items) - 1) / 2) * w, [a / ms.mean * 100 for a, _ in h], w,
                    color=f"C{j}", label=ms.method)  # fmt: skip
    ax.set_xlabel("mesh cycle (fraction of one base pitch of gear 1; shaded: two pairs in contact)")
    ax.set_ylabel("mesh stiffness k (N/um = 1e9 N/m)")
    ax.set_xlim(0, 1)
    ax.legend(fontsize=8, loc="lower left")
    axs.set_xlabel("harmonic n of the mesh frequency")
    axs.set_ylabel("amplitude k_n / k_m (%)")
    axs.legend(fontsize=8)
    fig.suptitle(title or "Mesh stiffness over one mesh cycle and its harmonics")
    fig.tight_layout()
    return fig, (ax, axs)


def plot_transmission_error(te, title=None):
    """Loaded static transmission error (um) and the load share of each tooth pair."""
    plt = _plt()
    fig, (ax, axl) = plt.subplots(1, 2, figsize=(12, 4.2))
    cycle = te.angle[-1] + (te.angle[1] - te.angle[0])
    x = te.angle / cycle
    ax.plot(x, te.te * 1e6, label=f"loaded TE (mean {te.mean * 1e6:.3g} um, "
            f"p-p {te.peak_to_peak * 1e6:.3g} um)")  # fmt: skip
    ax.plot(x, te.force / te.k_tangent * 1e6, "--", label="F / k (elastic part)")
    ax.set_xlabel("mesh cycle (fraction of one base pitch of gear 1)")
    ax.set_ylabel("static transmission error along the line of action (um)")
    ax.set_xlim(0, 1)
    ax.legend(fontsize=8)
    for i in range(te.load_share.shape[1]):
        if np.any(te.load_share[:, i] > 0):
            axl.plot(x, te.load_share[:, i], label=f"pair entered {i} base pitches earlier")
    axl.set_xlabel("mesh cycle (fraction of one base pitch of gear 1)")
    axl.set_ylabel("share of the normal force")
    axl.set_ylim(-0.05, 1.05)
    axl.legend(fontsize=8)
    fig.suptitle(title or f"Loaded static transmission error, T1 = {te.torque:g} N m")
    fig.tight_layout()
    return fig, (ax, axl)


@positional_for_now("measure", "ax", "title")
def plot_branch(branch, sweep=None, *, measure="peak_to_peak", ax=None, title=None):
    """A harmonic-balance branch (stable solid, unstable dashed, special points marked),
    optionally over time-domain sweeps (a :class:`~gearmbs.Bifurcation` or a list of them)."""
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(8, 5))
    else:
        fig = ax.figure
    x, y = branch.values, getattr(branch, measure)
    st = branch.stable
    for i in range(len(x) - 1):
        ok = st[i] and st[i + 1]
        ax.plot(x[i : i + 2], y[i : i + 2], "-" if ok else "--", color="C0", lw=1.6 if ok else 1.0)
    ax.plot([], [], "-", color="C0", label=f"HB, stable (nu = {branch.nu}, H = {branch.harmonics})")
    ax.plot([], [], "--", color="C0", label="HB, unstable")
    for j, child in enumerate(branch.children):  # period-doubled branches
        cx, cy, cs = child.values, getattr(child, measure), child.stable
        for i in range(len(cx) - 1):
            ok = cs[i] and cs[i + 1]
            ax.plot(cx[i : i + 2], cy[i : i + 2], "-" if ok else "--", color="C7", lw=1.4 if ok else 0.8)
        if j == 0:
            ax.plot([], [], "-", color="C7", label=f"period-doubled branch (nu = {child.nu})")
    sweeps = [] if sweep is None else (sweep if isinstance(sweep, (list, tuple)) else [sweep])
    for j, sw in enumerate(sweeps):
        ax.plot(sw.values, getattr(sw, measure), "o^v"[j % 3], ms=3, color=f"C{j + 1}",
                label=f"time domain, {sw.direction} sweep")  # fmt: skip
    markers = {"fold": ("s", "k"), "period-doubling": ("D", "C3"), "neimark-sacker": ("*", "C4"),
               "contact-loss": ("x", "C5"), "back-impact": ("+", "C6")}  # fmt: skip
    seen = set()
    for s in branch.special:
        mk, col = markers.get(s.kind, ("o", "k"))
        yv = s.amplitude if measure == "peak_to_peak" else float(np.interp(s.value, x, y))
        ax.plot(s.value, yv, mk, color=col, ms=8, mfc="none",
                label=s.kind if s.kind not in seen else None)  # fmt: skip
        seen.add(s.kind)
    ax.set_xlabel(branch.name)
    ax.set_ylabel({"peak_to_peak": "peak-to-peak of u", "rms": "RMS of u about its mean",
                   "dynamic_factor": "dynamic factor (peak mesh force / F0)"}.get(measure, measure))  # fmt: skip
    ax.legend(fontsize=8)
    ax.set_title(title or "Periodic orbits by harmonic balance with Floquet stability")
    return fig, ax


def plot_fields(result, title=None):
    """The table of any result (:meth:`gearmbs.results.Result.columns`) against its first
    column, one panel per quantity; for results without a figure of their own."""
    plt = _plt()
    cols = result.columns()
    if len(cols) < 2:
        raise ValueError(f"{type(result).__name__} has no table to plot; see describe()")
    names = list(cols)
    x = names[0]
    fig, axes = plt.subplots(len(names) - 1, 1, figsize=(7, 1.8 + 1.6 * (len(names) - 1)),
                             sharex=True, squeeze=False, layout="constrained")  # fmt: skip
    for ax, name in zip(axes[:, 0], names[1:]):
        ax.plot(cols[x], cols[name], ".-", ms=3)
        ax.set_ylabel(name)
    axes[-1, 0].set_xlabel(x)
    fig.suptitle(title or type(result).__name__)
    return fig, axes[:, 0]


def plot_section(result, title=None):
    """Poincare section of a classification (u, du/dtau once per mesh period)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 4.2), layout="constrained")
    ax.plot(result.poincare_u, result.poincare_du, ".", ms=4)
    ax.set_xlabel("u (mesh deflection / l)")
    ax.set_ylabel("du/dtau")
    period = f", period {result.period}" if result.period else ""
    ax.set_title(title or f"{result.kind}{period}, impacts: {result.impact}", fontsize=10)
    return fig, ax


@positional_for_now("title")
def plot_spectrum(spectrum, max_order=8, *, title=None):
    """Amplitude against frequency in mesh orders."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 3.2), layout="constrained")
    keep = spectrum.order <= max_order
    ax.semilogy(spectrum.order[keep], np.maximum(spectrum.amplitude[keep], 1e-16))
    ax.set_xlabel("frequency / mesh frequency")
    ax.set_ylabel("amplitude")
    ax.set_title(title or "amplitude spectrum", fontsize=10)
    return fig, ax


def plot_energy_balance(balance, title=None):
    """The terms of an energy balance as bars (supplied positive, dissipated negative)."""
    plt = _plt()
    terms = {k: float(v) for k, v in vars(balance).items()
             if isinstance(v, (int, float, np.floating))}  # fmt: skip
    fig, ax = plt.subplots(figsize=(6, 3.2), layout="constrained")
    ax.barh(list(terms), list(terms.values()))
    ax.set_xlabel("energy over the window")
    ax.set_title(title or f"residual {balance.relative_residual:.2e} (relative)", fontsize=10)
    return fig, ax


@positional_for_now("title")
def plot_modes(modes, max_modes=30, *, title=None):
    """Natural frequencies (Hz) as stems, coloured by mode kind."""
    plt = _plt()
    f = np.asarray(modes.omega, float)[:max_modes] / (2 * np.pi)
    kinds = list(modes.kind)[:max_modes]
    fig, ax = plt.subplots(figsize=(7, 3.4), layout="constrained")
    for kind in dict.fromkeys(kinds):
        sel = [i for i, k in enumerate(kinds) if k == kind]
        ax.stem(np.array(sel) + 1, f[sel], label=kind, linefmt=None, basefmt=" ")
    ax.set_xlabel("mode")
    ax.set_ylabel("natural frequency (Hz)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.set_title(title or f"{len(f)} lowest modes", fontsize=10)
    return fig, ax


@positional_for_now("critical", "title")
def plot_speed_sweep(sweeps, iso=None, *, critical=None, title=None):
    """Response across input speed in engineering units: DTE, dynamic factor, bearing
    forces and contact loss against rpm (mesh frequency on the top axis).

    Parameters
    ----------
    sweeps : sequence of :class:`gearmbs.analysis.dynamic_factor.SpeedSweep`
        Overlaid (e.g. the nonlinear and the linear model), each named by its ``label``.
    iso : IsoKv, optional
        ISO 6336-1 K_v at the same speeds, drawn on the dynamic-factor panel.
    critical : sequence of float, optional
        Critical speeds (rpm) marked as vertical lines.
    """
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True, layout="constrained")
    a_dte, a_kv, a_brg, a_loss = axes.flat
    for j, sw in enumerate(sweeps):
        ls = "-" if j == 0 else "--"
        a_dte.plot(sw.rpm, sw.dte_ptp * 1e6, ls, color=f"C{j}", lw=1.2,
                   label=f"{sw.label}: peak-to-peak")  # fmt: skip
        a_dte.plot(sw.rpm, sw.dte_rms * 1e6, ls, color=f"C{j}", lw=0.7, alpha=0.7,
                   label=f"{sw.label}: RMS")  # fmt: skip
        a_kv.plot(sw.rpm, sw.dynamic_factor, ls, color=f"C{j}", label=f"{sw.label}: max F / F_static")
        for k, (b, amp) in enumerate(sw.bearing_force_amplitude.items()):
            a_brg.plot(sw.rpm, amp, ls, color=f"C{(k + 2) % 10}", lw=1.0,
                       label=f"{b}" if j == 0 else None)  # fmt: skip
        a_loss.plot(sw.rpm, 100 * sw.contact_loss, ls, color=f"C{j}", label=sw.label)
    if iso is not None:
        a_kv.plot(sweeps[0].rpm, iso.Kv, "k:", lw=1.5, label="ISO 6336-1 K_v (Method B)")
        nE = iso.details.get("n_E1_input_rpm")
        lo, hi = sweeps[0].rpm.min(), sweeps[0].rpm.max()
        if nE:
            for n in (iso.N_S, 1.15, 1.5):
                if lo <= n * nE <= hi:
                    a_kv.axvline(n * nE, color="0.6", lw=0.6, ls="-.")
            if lo <= nE <= hi:
                a_kv.axvline(nE, color="k", lw=0.8, ls="-.", label=f"ISO N = 1 ({nE:.0f} rpm)")
    for rpm in critical or ():
        for ax in axes.flat:
            ax.axvline(rpm, color="0.75", lw=0.6, zorder=0)
    a_dte.set_xlim(sweeps[0].rpm.min(), sweeps[0].rpm.max())
    a_dte.set_ylabel("dynamic transmission error (um)")
    a_kv.set_ylabel("dynamic factor (1)")
    a_brg.set_ylabel("bearing force amplitude (N)\n(half peak-to-peak of |F|)")
    a_loss.set_ylabel("contact loss (% of the time)")
    for ax in axes[1]:
        ax.set_xlabel("input speed (rpm)")
    sw = sweeps[0]
    z = sw.mesh_frequency_hz[0] / sw.rpm[0]  # Hz per rpm
    for ax in axes[0]:
        top = ax.secondary_xaxis("top", functions=(lambda r, z=z: r * z, lambda f, z=z: f / z))
        top.set_xlabel("mesh frequency (Hz)")
    fig.legend(*_merged_handles(axes.flat), loc="outside lower center", ncols=4, fontsize=7,
               frameon=False)  # fmt: skip
    fig.suptitle(title or "response across speed")
    return fig, axes


def _merged_handles(axes):
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    return handles, labels


@positional_for_now("orders", "critical", "title", "ax", "max_frequency")
def plot_waterfall(waterfall, quantity="dte", *, orders=(), critical=None, title=None, ax=None,
                   max_frequency=None):
    """Order map of a run-up: amplitude (colour, dB re the largest) over input speed (rpm)
    and frequency (Hz), with the excitation orders drawn as lines.

    `waterfall` is a :class:`gearmbs.gearbox.runup.Waterfall`; `orders` ``(label, factor)`` as for
    :func:`plot_campbell`; `critical` critical speeds (rpm) marked on the speed axis;
    `max_frequency` (Hz) the top of the map, default 1.25 times the highest order line.
    """
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(8, 5), layout="constrained")
    else:
        fig = ax.figure
    A = waterfall.amplitude[quantity]
    ref = A.max() if A.max() > 0 else 1.0
    db = 20 * np.log10(np.maximum(A / ref, 1e-6))
    mesh = ax.pcolormesh(waterfall.rpm, waterfall.frequency_hz, db.T, shading="nearest",
                         vmin=-60, vmax=0, cmap="viridis")  # fmt: skip
    fmax = waterfall.frequency_hz[-1]
    if max_frequency is not None:
        fmax = min(fmax, max_frequency)
    elif orders:
        fmax = min(fmax, 1.25 * max(f for _, f in orders) * waterfall.rpm.max() / 60.0)
    for label, factor in orders:
        f = factor * waterfall.rpm / 60.0
        ax.plot(waterfall.rpm, f, "w--", lw=0.8)
        i = np.flatnonzero(f <= fmax)
        if i.size:
            ax.annotate(label, (waterfall.rpm[i[-1]], f[i[-1]]), color="w", fontsize=7,
                        ha="right", va="bottom")  # fmt: skip
    for rpm in critical or ():
        if waterfall.rpm.min() <= rpm <= waterfall.rpm.max():
            ax.axvline(rpm, color="r", lw=0.6, ls=":")
    ax.set_xlim(waterfall.rpm.min(), waterfall.rpm.max())
    ax.set_ylim(0, fmax)
    ax.set_xlabel("input speed (rpm)")
    ax.set_ylabel("frequency (Hz)")
    unit = waterfall.units.get(quantity, "")
    fig.colorbar(mesh, ax=ax, label=f"{quantity} amplitude (dB re {ref:.3g} {unit})")
    ax.set_title(title or f"order map of the {waterfall.direction} ({quantity})")
    return fig, ax


def layout_problems(fig):
    """Texts that stick out of the figure and legends that cover plotted points.

    Returns a list of plain-language problems (empty when the figure is clean): any title,
    axis label, tick label or legend whose bounding box leaves the figure, and any legend
    inside an axes that covers a data point of that axes.
    """
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    box = fig.bbox
    problems = []

    def inside(bb):
        tol = 1.0  # pixel
        return (bb.x0 >= box.x0 - tol and bb.y0 >= box.y0 - tol and bb.x1 <= box.x1 + tol
                and bb.y1 <= box.y1 + tol)  # fmt: skip

    texts = list(fig.texts) + ([fig._suptitle] if fig._suptitle is not None else [])
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        texts += [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label]
        for axis, lim in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
            lo, hi = min(lim), max(lim)
            texts += [t for loc, t in zip(axis.get_majorticklocs(), axis.get_majorticklabels())
                      if lo <= loc <= hi and t.get_visible()]  # drawn ticks only
        texts += list(ax.texts)
    for t in texts:
        if t.get_visible() and t.get_text().strip():
            bb = t.get_window_extent(r)
            if not inside(bb):
                problems.append(f"text {t.get_text()!r} is clipped by the figure edge")
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    for lg in legends:
        bb = lg.get_window_extent(r)
        if not inside(bb):
            problems.append("a legend sticks out of the figure")
    for ax in fig.axes:
        lg = ax.get_legend()
        if lg is None:
            continue
        bb = lg.get_window_extent(r)
        for line in ax.get_lines():
            xy = line.get_xydata()
            if xy.size == 0:
                continue
            pts = ax.transData.transform(xy)
            hit = ((pts[:, 0] > bb.x0) & (pts[:, 0] < bb.x1) & (pts[:, 1] > bb.y0)
                   & (pts[:, 1] < bb.y1))  # fmt: skip
            if np.any(hit) and line.get_marker() not in (None, "None", "", " "):
                problems.append(f"the legend of {ax.get_title()!r} covers {int(hit.sum())} points "
                                f"of {line.get_label()!r}")  # fmt: skip
    return problems
