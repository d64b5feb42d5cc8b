"""Classification of a steady response: periodic (period n), quasi-periodic or chaotic."""

from dataclasses import dataclass

import numpy as np

from ..deprecation import positional_for_now
from ..errors import GearParameterError
from ..pair.params import DimensionlessParams, GearPairParams
from ..pair.sdof import as_dimensionless, simulate_batch
from ..system import as_system
from ..results import Result

KINDS = ("periodic", "quasi-periodic", "chaotic", "unbounded", "undetermined")


def period_residuals(pu, pdu, *, max_period=16):
    """``r_n = max_k |P_{k+n} - P_k|`` for n = 1..max_period, relative to the section's spread.

    Points are compared in the (u, u') plane, scaled by the larger of the two peak-to-peak
    ranges (at least 1), so ``r_n`` is the worst mismatch of a period-n hypothesis.
    """
    pts = np.column_stack([pu, pdu])
    scale = max(np.ptp(pu), np.ptp(pdu), 1.0)
    top = min(max_period, len(pts) - 1)
    return np.array([np.max(np.abs(pts[n:] - pts[:-n])) / scale for n in range(1, top + 1)])


@positional_for_now("max_period", "rtol")
def detect_period(pu, pdu, *, max_period=16, rtol=1e-4):
    """The period n <= `max_period` that best explains a Poincare section, else None.

    The best hypothesis is the n with the smallest residual :func:`period_residuals`;
    it counts when below `rtol`. Its multiples explain the section as well, so the answer
    is the smallest divisor of it that is also below `rtol`. (Taking the first n under the
    tolerance instead reads a slowly turning spiral of a converging orbit, whose points n
    apart happen to nearly coincide, as period n.)
    """
    r = period_residuals(pu, pdu, max_period=max_period)
    if len(r) == 0:
        return None
    best = int(np.argmin(r)) + 1
    if r[best - 1] >= rtol:
        return None
    return next(d for d in range(1, best + 1) if best % d == 0 and r[d - 1] < rtol)


@positional_for_now("rtol", "floor", "max_period", "period_rtol")
def settled(pu, pdu, *, rtol=0.1, floor=1e-4, max_period=16, period_rtol=1e-4):
    """Whether a recorded section is stationary rather than still converging.

    Two signs of a transient: the section's two halves differ in extent by more than
    `rtol` (a spiral into a fixed point; extents below `floor` times the response scale
    count as collapsed), or a period hypothesis that nearly holds (residual
    :func:`period_residuals` below 1e-2) fits the second half at least twice as well as
    the first while the first still misses by more than `period_rtol` / 10 (an orbit
    homing in on a period-n cycle, which a fixed tolerance would read as a multiple of n).
    """
    h = len(pu) // 2
    scale = max(np.ptp(pu), np.ptp(pdu), 1.0)
    for x in (pu, pdu):
        a, b = np.ptp(x[:h]), np.ptp(x[h:])
        if max(a, b) > floor * scale and abs(a - b) > rtol * max(a, b):
            return False
    if h > 2 * max_period:
        r = period_residuals(pu, pdu, max_period=max_period)
        first = period_residuals(pu[:h], pdu[:h], max_period=max_period) * max(np.ptp(pu[:h]), np.ptp(pdu[:h]), 1.0) / scale
        second = period_residuals(pu[h:], pdu[h:], max_period=max_period) * max(np.ptp(pu[h:]), np.ptp(pdu[h:]), 1.0) / scale
        near = r[: len(first)] < 1e-2
        if np.any(near & (first > period_rtol / 10) & (second < 0.5 * first)):
            return False
    return True


@positional_for_now("flatness", "neighbours")
def is_closed_curve(pu, pdu, *, flatness=0.25, neighbours=6):
    """Whether Poincare points lie on smooth curves (the section of a torus).

    Each point's `neighbours` nearest neighbours (in coordinates scaled by their
    ranges) are fitted by a line: on a curve the spread across the fit is small
    against the spread along it. True when the median of that ratio is below
    `flatness` and the points do not repeat (a finite set of points is periodic,
    not a curve). Works for sections made of several closed loops too.
    """
    from scipy.spatial import cKDTree

    M = len(pu)
    if M < 4 * neighbours:
        return False
    x = np.column_stack(
        [(pu - pu.mean()) / max(np.ptp(pu), 1e-300), (pdu - pdu.mean()) / max(np.ptp(pdu), 1e-300)]
    )
    if detect_period(pu, pdu, max_period=M // 4) is not None:
        return False
    _, idx = cKDTree(x).query(x, k=neighbours + 1)
    ratios = []
    for nb in idx:
        pts = x[nb] - x[nb].mean(axis=0)
        sv = np.linalg.svd(pts, compute_uv=False)
        ratios.append(sv[1] / max(sv[0], 1e-300))
    return float(np.median(ratios)) < flatness


@dataclass
class Classification(Result):
    """What kind of steady response a parameter set shows, with the evidence.

    Attributes
    ----------
    kind : str
        ``"periodic"``, ``"quasi-periodic"``, ``"chaotic"``, ``"unbounded"`` (the response
        grows past any physical range: a parametric instability, or parameters outside
        the physical range; ``lyapunov`` is then its mean growth rate) or
        ``"undetermined"`` (the evidence fits none: e.g. a slowly converging orbit near a
        bifurcation).
    period : int or None
        n for period-n motion (in mesh periods), else None.
    lyapunov : float
        Largest Lyapunov exponent per unit tau.
    impact : str
        ``"none"``, ``"single-sided"`` (separations, no back-flank contact) or
        ``"double-sided"`` (``"unbounded"`` for an unbounded response).
    separations, backside_impacts : int
        Counts over the analysed window.
    poincare_u, poincare_du : ndarray
        The section the decision used.
    evidence : str
        One sentence on why.
    transient : int
        Mesh periods discarded before the analysed window: `transient`, or more when the
        section was not yet stationary and the run was extended.
    """

    plot_function = "plot_section"

    kind: str
    period: int
    lyapunov: float
    impact: str
    separations: int
    backside_impacts: int
    poincare_u: np.ndarray
    poincare_du: np.ndarray
    evidence: str
    params: object = None
    transient: int = None


@positional_for_now("transient", "periods", "steps_per_period", "initial_state", "max_period",
                    "rtol", "lyapunov_tol", "max_transient")
def classify(
    params,
    *,
    transient=300,
    periods=200,
    steps_per_period=256,
    initial_state=None,
    max_period=16,
    rtol=1e-4,
    lyapunov_tol=None,
    max_transient=None,
):
    """Classify the steady response of Eq. 13 (evidence: section, exponent, contacts).

    First the section must be stationary (:func:`settled`): an attracting or neutral
    response whose section still shrinks or drifts is integrated on, doubling the transient
    each time, up to `max_transient` mesh periods; past it the label is ``"undetermined"``
    ("still settling", with the evidence). Then, in order: a section best explained by a
    period n <= `max_period` (:func:`detect_period`) is period-n; otherwise an exponent above `lyapunov_tol` is chaotic; an exponent within
    ``+-lyapunov_tol`` of zero *and* a section on one smooth closed curve is
    quasi-periodic; anything else is undetermined.

    Parameters
    ----------
    params : DimensionlessParams, GearPairParams or any system
        A gearbox (config, dict or model) or another :class:`gearmbs.system.System` is
        classified by :func:`classify_system` from the section of its mesh deflection.
    transient, periods, steps_per_period : int
        As for :func:`gearmbs.simulate`; the exponent is averaged over `periods`.
    initial_state : (u0, du0), optional
    max_period : int
        Longest period looked for.
    rtol : float
        Relative tolerance of the period test.
    max_transient : int, optional
        Cap of the automatic extension (default 8 times `transient`, at least 800).
    lyapunov_tol : float, optional
        Default ``5 / tau_total`` (tau_total = periods * 2 pi / Omega): the finite-time
        exponent of a neutral direction is biased by O(1/tau_total) (0.4 / tau_total
        measured on a linear oscillator), so a larger value is evidence of chaos. A
        slowly attracting orbit can fall within the band too; the stationarity and
        curve tests of the section then keep it from being called quasi-periodic.

    Returns
    -------
    Classification

    Examples
    --------
    >>> import gearmbs as gm
    >>> p = gm.DimensionlessParams(zeta=0.05, Omega=0.85, F0=3.0, b=1.0, error=[(0.2, 0.0)])
    >>> c = gm.classify(p, transient=100, periods=50, steps_per_period=64)
    >>> c.kind, c.period, c.impact
    ('periodic', 1, 'none')
    """
    if not isinstance(params, (DimensionlessParams, GearPairParams)):
        return classify_system(params, transient=transient, periods=periods,
                               steps_per_period=steps_per_period, max_period=max_period,
                               rtol=rtol, lyapunov_tol=lyapunov_tol)  # fmt: skip
    p, _ = as_dimensionless(params)
    return classify_many(
        [p],
        transient=transient,
        periods=periods,
        steps_per_period=steps_per_period,
        initial_state=None if initial_state is None else [initial_state],
        max_period=max_period,
        rtol=rtol,
        lyapunov_tol=lyapunov_tol,
        max_transient=max_transient,
    )[0]


@positional_for_now("transient", "periods", "steps_per_period", "initial_state", "max_period",
                    "rtol", "lyapunov_tol", "max_transient")
def classify_many(
    params,
    *,
    transient=300,
    periods=200,
    steps_per_period=256,
    initial_state=None,
    max_period=16,
    rtol=1e-4,
    lyapunov_tol=None,
    max_transient=None,
):
    """:func:`classify` for a sequence of parameter sets, integrated as one batch."""
    plist = [as_dimensionless(q, f"params[{i}]")[0] for i, q in enumerate(params)]
    if lyapunov_tol is not None and not lyapunov_tol > 0:
        raise GearParameterError("lyapunov_tol", lyapunov_tol, "> 0")
    cap = 8 * max(int(transient), 100) if max_transient is None else max_transient
    if isinstance(cap, bool) or int(cap) != cap or cap < transient:
        raise GearParameterError("max_transient", max_transient, f"an integer >= transient = {transient}")
    s = simulate_batch(plist, periods=periods, transient=transient,
                       steps_per_period=steps_per_period, initial_state=initial_state,
                       tangent=True, on_divergence="mark")  # fmt: skip
    B = len(plist)
    keys = ("poincare_u", "poincare_du", "lyapunov", "separations", "backside_impacts",
            "diverged", "divergence_tau", "final_u", "final_du")  # fmt: skip
    run = {k: np.array(getattr(s, k), copy=True) for k in keys}
    used = np.full(B, int(transient))
    tols = [lyapunov_tol or 5.0 / (periods * p.period) for p in plist]

    def settling(i):
        # an attracting or neutral response whose section still shrinks or drifts
        return (not run["diverged"][i] and run["lyapunov"][i] <= tols[i]
                and not settled(run["poincare_u"][i], run["poincare_du"][i],
                                max_period=max_period, period_rtol=rtol))  # fmt: skip

    pending = [i for i in range(B) if settling(i)]
    total = int(transient)
    while pending:
        extra = min(max(total, 100), cap - total - periods)
        if extra < 0:
            break
        s2 = simulate_batch([plist[i] for i in pending], periods=periods, transient=extra,
                            steps_per_period=steps_per_period,
                            initial_state=np.column_stack([run["final_u"][pending],
                                                           run["final_du"][pending]]),
                            tangent=True, on_divergence="mark")  # fmt: skip
        for k in keys:
            run[k][pending] = getattr(s2, k)
        total += periods + extra
        used[pending] = total
        pending = [i for i in pending if settling(i)]
    out = []
    for i, p in enumerate(plist):
        pu, pdu = run["poincare_u"][i], run["poincare_du"][i]
        if run["diverged"][i]:
            tau = float(run["divergence_tau"][i])
            from ..pair.sdof import physical_bound, static_deflection

            u0 = initial_state[i][0] if initial_state is not None else static_deflection(p)
            rate = np.log(physical_bound(p) / max(abs(u0), 1.0)) / max(tau, 1e-300)
            why = (f"|u| grew past {physical_bound(p):.3g} by tau = {tau:.4g}: a mean growth "
                   f"rate of at least {rate:.3g} per unit tau")  # fmt: skip
            out.append(Classification("unbounded", None, float(rate), "unbounded", -1, -1, pu,
                                      pdu, why, p, int(used[i])))  # fmt: skip
            continue
        lam = float(run["lyapunov"][i])
        tol = tols[i]
        n = None
        if i in pending:
            h = len(pu) // 2
            change = max(abs(np.ptp(x[:h]) - np.ptp(x[h:])) / max(np.ptp(x[:h]), np.ptp(x[h:]), 1e-300)
                         for x in (pu, pdu))  # fmt: skip
            kind, why = "undetermined", (
                f"still settling after {used[i]} transient mesh periods: the section's extent "
                f"changed by {change:.0%} between its halves (raise `max_transient`)")
        else:
            n = detect_period(pu, pdu, max_period=max_period, rtol=rtol)
            if n is not None:
                kind, why = "periodic", f"Poincare section repeats every {n} mesh period(s)"
            elif lam > tol:
                kind, why = "chaotic", f"no period <= {max_period} and exponent {lam:.3g} > {tol:.2g}"
            elif abs(lam) <= tol and is_closed_curve(pu, pdu):
                kind, why = "quasi-periodic", (f"exponent {lam:.3g} within +-{tol:.2g} and the "
                                               "section fills a stationary closed curve")  # fmt: skip
            elif lam < -tol:
                kind, why = "undetermined", (f"attracting (exponent {lam:.3g}) and settled, but "
                                             f"no period <= {max_period}")  # fmt: skip
            else:
                kind, why = "undetermined", (f"no period <= {max_period}, exponent {lam:.3g}, "
                                             "section not a closed curve")  # fmt: skip
        if used[i] > transient and kind != "undetermined":
            why += f" (transient extended to {used[i]} mesh periods until the section was stationary)"
        seps, backs = int(run["separations"][i]), int(run["backside_impacts"][i])
        impact = "none" if seps == 0 else ("double-sided" if backs > 0 else "single-sided")
        out.append(Classification(kind, n, lam, impact, seps, backs, pu, pdu, why, p, int(used[i])))
    return out


def _label(pu, pdu, lam, tol, max_period, rtol):
    """(kind, period, why) of a stationary section and its exponent (see :func:`classify`)."""
    n = detect_period(pu, pdu, max_period=max_period, rtol=rtol)
    if n is not None:
        return "periodic", n, f"Poincare section repeats every {n} mesh period(s)"
    if lam > tol:
        return "chaotic", None, f"no period <= {max_period} and exponent {lam:.3g} > {tol:.2g}"
    if abs(lam) <= tol and is_closed_curve(pu, pdu):
        return "quasi-periodic", None, (f"exponent {lam:.3g} within +-{tol:.2g} and the "
                                        "section fills a stationary closed curve")  # fmt: skip
    if lam < -tol:
        return "undetermined", None, (f"attracting (exponent {lam:.3g}) and settled, but no "
                                      f"period <= {max_period}")  # fmt: skip
    return "undetermined", None, (f"no period <= {max_period}, exponent {lam:.3g}, section "
                                  "not a closed curve")  # fmt: skip


@positional_for_now("values")
def classify_system(system, name=None, *, values=None, transient=300, periods=200,
                    steps_per_period=256, max_period=16, rtol=1e-4, lyapunov_tol=None):
    """Classify the response of any :class:`gearmbs.system.System` (a gearbox, ...).

    The same tests as :func:`classify` on the section the system provides (for a gearbox:
    its mesh deflection in the variables of Eq. 13), one label per value of parameter
    `name` (default: the system at its own operating point). Runs are not extended: a
    section that is not yet stationary is ``"undetermined"`` (raise `transient`).

    Returns
    -------
    Classification, or a list of them when `values` is given
    """
    sys_ = as_system(system)
    if isinstance(sys_, _oscillator_type()) and name is None:
        return classify(sys_.params, transient=transient, periods=periods,
                        steps_per_period=steps_per_period, max_period=max_period, rtol=rtol,
                        lyapunov_tol=lyapunov_tol)  # fmt: skip
    if name is None:
        name = "Omega"
    single = values is None
    vals = [sys_.value(name)] if single else list(np.atleast_1d(values))
    sec = sys_.sections(name, vals, periods=periods, transient=transient,
                        steps_per_period=steps_per_period)  # fmt: skip
    out = []
    for i in range(len(vals)):
        pu, pdu, lam = sec.poincare_u[i], sec.poincare_du[i], float(sec.lyapunov[i])
        tol = lyapunov_tol or 5.0 / (periods * sec.mesh_period[i])
        seps, backs = int(sec.separations[i]), int(sec.backside_impacts[i])
        if sec.diverged[i]:
            out.append(Classification("unbounded", None, float("nan"), "unbounded", -1, -1, pu,
                                      pdu, f"the state became non-finite at tau = "
                                      f"{sec.divergence_tau[i]:.4g}", sys_, int(transient)))
            continue
        if not settled(pu, pdu, max_period=max_period, period_rtol=rtol) and lam <= tol:
            kind, n, why = "undetermined", None, (
                f"still settling after {transient} transient mesh periods (raise `transient`)")
        else:
            kind, n, why = _label(pu, pdu, lam, tol, max_period, rtol)
        impact = "none" if seps == 0 else ("double-sided" if backs > 0 else "single-sided")
        out.append(Classification(kind, n, lam, impact, seps, backs, pu, pdu, why, sys_,
                                  int(transient)))  # fmt: skip
    return out[0] if single else out


def _oscillator_type():
    from ..pair.system import OscillatorSystem

    return OscillatorSystem
