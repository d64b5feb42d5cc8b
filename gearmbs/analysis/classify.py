"""Classification of a steady response: periodic (period n), quasi-periodic or chaotic."""

from dataclasses import dataclass

import numpy as np

from ..errors import GearParameterError
from ..sdof import _as_dimensionless, simulate_batch

KINDS = ("periodic", "quasi-periodic", "chaotic", "unbounded", "undetermined")


def detect_period(pu, pdu, max_period=16, rtol=1e-4):
    """Smallest n <= `max_period` with ``P_{k+n} = P_k`` for all Poincare points, else None.

    Points are compared in the (u, u') plane, relative to the spread of the response
    (``rtol`` times the larger of the two peak-to-peak ranges, at least ``rtol``).
    """
    pts = np.column_stack([pu, pdu])
    scale = max(np.ptp(pu), np.ptp(pdu), 1.0) * rtol
    for n in range(1, min(max_period, len(pts) - 1) + 1):
        if np.max(np.abs(pts[n:] - pts[:-n])) < scale:
            return n
    return None


def is_closed_curve(pu, pdu, flatness=0.25, neighbours=6):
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


def _stationary(pu, pdu, rtol=0.1):
    """Both halves of the section have the same extent (a spiral into a point does not)."""
    h = len(pu) // 2
    for x in (pu, pdu):
        a, b = np.ptp(x[:h]), np.ptp(x[h:])
        if abs(a - b) > rtol * max(a, b, 1e-300):
            return False
    return True


@dataclass
class Classification:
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
    """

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


def classify(
    params,
    transient=300,
    periods=200,
    steps_per_period=256,
    initial_state=None,
    max_period=16,
    rtol=1e-4,
    lyapunov_tol=None,
):
    """Classify the steady response of Eq. 13 (evidence: section, exponent, contacts).

    Rules, in order: a Poincare section repeating with period n <= `max_period` is
    period-n; otherwise an exponent above `lyapunov_tol` is chaotic; an exponent within
    ``+-lyapunov_tol`` of zero *and* a section on one smooth closed curve is
    quasi-periodic; anything else is undetermined.

    Parameters
    ----------
    params : DimensionlessParams or GearPairParams
    transient, periods, steps_per_period : int
        As for :func:`gearmbs.simulate`; the exponent is averaged over `periods`.
    initial_state : (u0, du0), optional
    max_period : int
        Longest period looked for.
    rtol : float
        Relative tolerance of the period test.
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
    p, _ = _as_dimensionless(params)
    return classify_many(
        [p],
        transient,
        periods,
        steps_per_period,
        None if initial_state is None else [initial_state],
        max_period,
        rtol,
        lyapunov_tol,
    )[0]


def classify_many(
    params,
    transient=300,
    periods=200,
    steps_per_period=256,
    initial_state=None,
    max_period=16,
    rtol=1e-4,
    lyapunov_tol=None,
):
    """:func:`classify` for a sequence of parameter sets, integrated as one batch."""
    plist = [_as_dimensionless(q, f"params[{i}]")[0] for i, q in enumerate(params)]
    if lyapunov_tol is not None and not lyapunov_tol > 0:
        raise GearParameterError("lyapunov_tol", lyapunov_tol, "> 0")
    s = simulate_batch(plist, periods, transient, steps_per_period, initial_state=initial_state,
                       tangent=True, on_divergence="mark")  # fmt: skip
    out = []
    for i, p in enumerate(plist):
        pu, pdu = s.poincare_u[i], s.poincare_du[i]
        if s.diverged[i]:
            tau = float(s.divergence_tau[i])
            from ..sdof import physical_bound, static_deflection

            u0 = initial_state[i][0] if initial_state is not None else static_deflection(p)
            rate = np.log(physical_bound(p) / max(abs(u0), 1.0)) / max(tau, 1e-300)
            why = (f"|u| grew past {physical_bound(p):.3g} by tau = {tau:.4g}: a mean growth "
                   f"rate of at least {rate:.3g} per unit tau")  # fmt: skip
            out.append(Classification("unbounded", None, float(rate), "unbounded", -1, -1, pu,
                                      pdu, why, p))  # fmt: skip
            continue
        lam = float(s.lyapunov[i])
        tol = lyapunov_tol or 5.0 / (periods * p.period)
        n = detect_period(pu, pdu, max_period, rtol)
        if n is not None:
            kind, why = "periodic", f"Poincare section repeats every {n} mesh period(s)"
        elif lam > tol:
            kind, why = "chaotic", f"no period <= {max_period} and exponent {lam:.3g} > {tol:.2g}"
        elif abs(lam) <= tol and is_closed_curve(pu, pdu) and _stationary(pu, pdu):
            kind, why = (
                "quasi-periodic",
                (
                    f"exponent {lam:.3g} within +-{tol:.2g} "
                    "and the section fills a stationary closed curve"
                ),
            )
        elif lam < -tol:
            kind, why = (
                "undetermined",
                (
                    f"attracting (exponent {lam:.3g}) but no period <= "
                    f"{max_period}: a longer period, or an orbit still "
                    "converging (raise `transient`)"
                ),
            )
        else:
            kind, why = (
                "undetermined",
                (
                    f"no period <= {max_period}, exponent {lam:.3g}, "
                    "section not a stationary closed curve"
                ),
            )
        seps, backs = int(s.separations[i]), int(s.backside_impacts[i])
        impact = "none" if seps == 0 else ("double-sided" if backs > 0 else "single-sided")
        out.append(Classification(kind, n, lam, impact, seps, backs, pu, pdu, why, p))
    return out
