"""Cross-validation of the exudyn gear pair against the standalone SDOF solver.

Each case runs the exudyn model (both rotor kinds, both user-function kinds) and the
SDOF solver on the same physical parameters and compares the reduced u(tau):

- periodic and impacting cases: the maximum difference over the recorded window,
  relative to the response's peak-to-peak, against the SDOF RK4 at the same steps
  (at most 1e-6) and against the adaptive event-locating reference (at most 1e-4);
- chaotic cases: pointwise over a short initial horizon, then invariants: RMS,
  the distribution of Poincare points (two-sample Kolmogorov-Smirnov distance), and
  the sign of the largest Lyapunov exponent (SDOF variational equation; exudyn from
  the divergence of two runs started 1e-9 apart).

Run ``gearmbs validate --out DIR`` or ``python -m validation --out DIR``.
"""

import dataclasses
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import presets
from .analysis.classify import classify
from .analysis.energy import energy_balance
from .pair.sdof import simulate
from .io import save_figure, save_text

TOL_RK4 = 1e-6
TOL_ADAPTIVE = 1e-4
VARIANTS = (("1d", "symbolic"), ("1d", "python"), ("3d", "symbolic"), ("3d", "python"))


@dataclass
class Case:
    """One validation case: physical parameters and what the response is."""

    name: str
    description: str
    params: object
    chaotic: bool = False
    periods: int = 20
    transient: int = 100
    steps_per_period: int = 256


def cases(quick=False):
    """The validation cases (``quick``: shorter runs for the test suite)."""

    def S(**kw):  # the preset at the heavier load of 200 N m (F0 = 1.62)
        return presets.seed_paper(**{"T1": 200.0, **kw})

    out = [
        Case(
            "contact",
            "teeth always in contact (small error, constant stiffness)",
            S(sigma=0.0, error=((0.3e-6, 0.0),)),
        ),
        Case(
            "single-sided",
            "single-sided impacts (one error harmonic of 1.5 um)",
            S(sigma=0.0, error=((1.5e-6, 0.0),)),
        ),
        Case(
            "double-sided", "double-sided impacts (paper's error, b = 1 um)", S(sigma=0.0, b=1e-6)
        ),
        Case(
            "stiffness",
            "time-varying stiffness sigma = 0.3 near Omega = 2: period-2 "
            "parametric response with impacts",
            S(Omega=1.9, sigma=0.3, error=((0.1e-6, 0.0),)),
        ),
        Case(
            "paper-preset",
            "the seed_paper preset (Table 1 error harmonics, sigma = 0.2) at "
            "T1 = 200 N m, Omega = 1.3: period-2, double-sided",
            S(Omega=1.3),
        ),
        Case(
            "chaotic",
            "the seed_paper preset at T1 = 200 N m, Omega = 0.85: chaotic",
            S(),
            chaotic=True,
            periods=200,
            transient=300,
        ),
    ]
    if quick:
        # chaotic invariants need their 200 section points; periodic cases a short window
        out = [c if c.chaotic else dataclasses.replace(c, periods=10, transient=40) for c in out]
    return out


@dataclass
class CaseResult:
    name: str
    description: str
    chaotic: bool
    amplitude: float
    errors_rk4: dict = field(default_factory=dict)
    error_adaptive: float = float("nan")
    invariants: dict = field(default_factory=dict)
    energy_residual: float = float("nan")
    wall_times: dict = field(default_factory=dict)
    passed: bool = False
    notes: str = ""


def _ks_distance(a, b):
    """Two-sample Kolmogorov-Smirnov statistic."""
    a, b = np.sort(a), np.sort(b)
    grid = np.concatenate([a, b])
    return float(
        np.max(
            np.abs(
                np.searchsorted(a, grid, side="right") / a.size
                - np.searchsorted(b, grid, side="right") / b.size
            )
        )
    )


def _divergence_rate(run_a, run_b, amplitude):
    """Growth rate per unit tau of the distance of two nearby runs, before saturation."""
    d = np.hypot(run_a.u - run_b.u, run_a.du - run_b.du)
    d0 = d[0] if d[0] > 0 else 1e-9
    hit = np.flatnonzero(d > 1e-2 * amplitude)
    if hit.size == 0:
        return float(np.log(max(d[-1], 1e-300) / d0) / (run_a.tau[-1] - run_a.tau[0]))
    i = hit[0]
    return float(np.log(d[i] / d0) / (run_a.tau[i] - run_a.tau[0]))


def run_case(case, variants=VARIANTS, with_adaptive=True):
    """Run one case; returns a :class:`CaseResult` and the histories for plotting."""
    from .mbs import GearPairModel

    ph = case.params
    d = ph.dimensionless()
    N = case.steps_per_period
    ref = simulate(d, periods=case.periods, transient=case.transient, steps_per_period=N)
    amp = float(np.ptp(ref.u))
    res = CaseResult(case.name, case.description, case.chaotic, amp)
    histories = {"SDOF rk4": ref}
    for rotors, uf in variants:
        model = GearPairModel(ph, rotors=rotors, user_function=uf)
        m = model.simulate(periods=case.periods, transient=case.transient, steps_per_period=N)
        key = f"exudyn {rotors}/{uf}"
        histories[key] = m
        res.wall_times[key] = m.wall_time
        if not case.chaotic:
            res.errors_rk4[key] = float(np.max(np.abs(m.u - ref.u)) / amp)
    # energy balance on the exudyn history: holds to within the integration error
    m = histories["exudyn 1d/symbolic"] if "exudyn 1d/symbolic" in histories else ref
    res.energy_residual = energy_balance(d, m.tau, m.u, m.du).relative_residual
    if not case.chaotic:
        if with_adaptive:
            a = simulate(d, periods=case.periods, transient=case.transient, steps_per_period=N,
                         method="adaptive")
            res.error_adaptive = float(np.max(np.abs(a.u - ref.u)) / amp)
            worst_mbs_vs_adaptive = max(
                float(np.max(np.abs(h.u - a.u)) / amp)
                for k, h in histories.items()
                if k.startswith("exudyn")
            )
            res.invariants["exudyn vs adaptive"] = worst_mbs_vs_adaptive
            histories["SDOF adaptive"] = a
        res.passed = (
            max(res.errors_rk4.values()) <= TOL_RK4
            and (not with_adaptive or res.invariants["exudyn vs adaptive"] <= TOL_ADAPTIVE)
            and res.energy_residual < TOL_ADAPTIVE
        )
        return res, histories

    # chaotic: a short pointwise horizon from the same start, then invariants
    short = simulate(d, periods=5, transient=0, steps_per_period=N)
    model = GearPairModel(ph, rotors="1d", user_function="symbolic")
    m_short = model.simulate(periods=5, transient=0, steps_per_period=N)
    res.invariants["pointwise, first 5 periods"] = float(
        np.max(np.abs(m_short.u - short.u)) / np.ptp(short.u)
    )
    c = classify(d, transient=case.transient, periods=case.periods, steps_per_period=N)
    res.invariants["SDOF Lyapunov exponent"] = c.lyapunov
    u0 = short.u[0]
    m_pert = model.simulate(periods=60, transient=0, steps_per_period=N,
                            initial_state=(u0 + 1e-9, 0.0))
    m_base = model.simulate(periods=60, transient=0, steps_per_period=N)
    res.invariants["exudyn divergence rate"] = _divergence_rate(m_base, m_pert, amp)
    ok = res.invariants["pointwise, first 5 periods"] <= TOL_RK4
    ok &= (res.invariants["SDOF Lyapunov exponent"] > 0) and (
        res.invariants["exudyn divergence rate"] > 0
    )
    for key, h in histories.items():
        if not key.startswith("exudyn"):
            continue
        rms_ref = np.sqrt(np.mean(ref.u**2))
        rms_rel = abs(np.sqrt(np.mean(h.u**2)) - rms_ref) / rms_ref
        ks = _ks_distance(h.poincare()[0], ref.poincare()[0])
        res.invariants[f"{key}: RMS rel. diff"] = float(rms_rel)
        res.invariants[f"{key}: Poincare KS distance"] = ks
        # 201 section points per run: a KS distance of 0.2 has p ~ 6e-4 for equal laws;
        # RMS of a chaotic attractor over 200 periods agrees to a few per cent
        ok &= rms_rel < 0.05 and ks < 0.2
    res.passed = bool(ok and res.energy_residual < TOL_ADAPTIVE)
    return res, histories


def run_suite(out=None, quick=False, with_plots=True, log=print):
    """Run all cases; write ``report.md``, ``results.json`` and overlay PNGs to `out`."""
    results = []
    out = Path(out) if out is not None else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    for case in cases(quick):
        t0 = time.perf_counter()
        r, hist = run_case(case)
        log(f"{case.name:14s} {'PASS' if r.passed else 'FAIL'}  ({time.perf_counter() - t0:.1f} s)")
        results.append(r)
        if out is not None and with_plots:
            _overlay(out / f"{case.name}.png", case, hist)
    if out is not None:
        save_text(out / "results.json",
                  json.dumps([dataclasses.asdict(r) for r in results], indent=2, default=float))
        save_text(out / "report.md", report_markdown(results))
    return results


def _overlay(path, case, hist):
    from .plotting import plot_overlay

    ref = hist["SDOF rk4"]
    m = hist["exudyn 1d/symbolic"]
    n = min(ref.u.size, 10 * case.steps_per_period + 1)
    fig = plot_overlay(
        ref.tau[:n],
        ref.u[:n],
        m.u[:n],
        labels=("SDOF rk4", "exudyn 1d/symbolic"),
        title=f"{case.name}: {case.description}",
    )
    save_figure(fig, path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)


def report_markdown(results):
    """The suite's results as a Markdown table."""
    lines = [
        "# gearmbs validation: exudyn model against the SDOF solver",
        "",
        f"Tolerances: exudyn vs SDOF RK4 at equal steps <= {TOL_RK4:g} and vs the adaptive "
        f"reference <= {TOL_ADAPTIVE:g} (max |du| / peak-to-peak of u); chaotic cases: "
        "pointwise over 5 periods, then RMS (< 5 %), Poincare KS distance (< 0.2) and a "
        "positive Lyapunov exponent. Energy residual: |dissipated - supplied + change of "
        "energy| / largest term, on the exudyn 1d/symbolic history (<= 1e-4).",
        "",
        "| case | kind | worst exudyn vs RK4 | exudyn vs adaptive | SDOF RK4 vs adaptive "
        "| energy residual | result |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in results:
        if r.chaotic:
            inv = r.invariants
            worst_rms = max(v for k, v in inv.items() if k.endswith("RMS rel. diff"))
            worst_ks = max(v for k, v in inv.items() if k.endswith("KS distance"))
            col = (
                f"pointwise (5 periods) {inv['pointwise, first 5 periods']:.1e}; RMS "
                f"{worst_rms:.1e}; KS {worst_ks:.2f}; lambda SDOF "
                f"{inv['SDOF Lyapunov exponent']:.3f}, exudyn {inv['exudyn divergence rate']:.3f}"
            )
            lines.append(
                f"| {r.name} | chaotic | {col} | - | - | {r.energy_residual:.1e} | "
                f"{'pass' if r.passed else 'FAIL'} |"
            )
        else:
            lines.append(
                f"| {r.name} | periodic | {max(r.errors_rk4.values()):.1e} | "
                f"{r.invariants.get('exudyn vs adaptive', float('nan')):.1e} | "
                f"{r.error_adaptive:.1e} | {r.energy_residual:.1e} | "
                f"{'pass' if r.passed else 'FAIL'} |"
            )
    lines += ["", "Cases:", ""] + [f"- **{r.name}**: {r.description}" for r in results]
    return "\n".join(lines) + "\n"
