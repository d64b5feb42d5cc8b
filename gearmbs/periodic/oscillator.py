"""Periodic orbits of Eq. 13: harmonic balance, continuation, Floquet stability, shooting.

- :func:`harmonic_balance`: one periodic solution of fundamental ``Omega / nu`` by the
  alternating frequency-time method. The dead zone, k(tau), the right-hand side and the
  mesh-force combination are evaluated in the time domain with the package's single
  definitions (:func:`gearmbs.mesh.make_contact_force`, :func:`gearmbs.sdof.stiffness`,
  :func:`gearmbs.sdof.forcing`, :func:`gearmbs.backlash.dead_zone_slope`), and Newton uses
  the exact Jacobian (the dead zone's slope is 0 or 1).
- :func:`frequency_response_hb`: pseudo-arc-length continuation in any parameter that
  :meth:`DimensionlessParams.with_value` knows (``Omega``, ``sigma``, ``F0``, ``b``,
  ``zeta``, ``k_<n>``, ``e_<j>``), with a tangent predictor, step control and turning
  around folds; a :class:`Branch` with measures, Floquet multipliers and special points.
- Stability from the monodromy matrix of the variational equation, integrated by the
  compiled RK4 tangent kernel that the Lyapunov exponents use; :func:`periodic_orbit`
  with ``method="shooting"`` solves the same orbit by Newton on that monodromy.

The time origin is the one of :func:`gearmbs.simulate`: ``u(tau)`` with the excitation
phase ``Omega tau``; the HB unknowns are ``u = a_0 + sum_h a_h cos(h w tau) + b_h sin(h w tau)``
with ``w = Omega / nu``.
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..jit import kernel
from ..pair.backlash import dead_zone, dead_zone_slope
from ..errors import GearParameterError
from ..pair.mesh import make_contact_force
from ..errors import check_count as _int
from ..pair.sdof import (as_dimensionless, excitation_tables, forcing, physical_bound,
                         static_deflection, stiffness)
from ..deprecation import positional_for_now, renamed

class HBStartError(RuntimeError):
    """No periodic orbit to start a branch from (Newton failed from every start tried)."""


_force_gap = make_contact_force(dead_zone)
_force_contact = make_contact_force(dead_zone, dead_zone_slope)


#: (accepts(config), branch(config, start, stop, step, harmonics, samples, tol)) of the
#: systems whose harmonic balance another family provides (:mod:`gearmbs.planetary`)
HB_EXTENSIONS = []

def sample_count(samples, H):
    """Time samples per period: given (> 2H), or the power of two >= max(8 H, 64)."""
    default = max(64, 1 << int(math.ceil(math.log2(8 * H + 1))))
    return _int("samples", default if samples is None else samples, 2 * H + 1)


class FourierBasis:
    """Truncated Fourier basis over one period in theta = w tau, sampled at N points."""

    def __init__(self, H, N):
        self.H, self.N = H, N
        th = 2 * np.pi * np.arange(N) / N
        h = np.arange(1, H + 1)
        E = np.empty((N, 2 * H + 1))
        dE = np.zeros_like(E)
        E[:, 0] = 1.0
        c, s = np.cos(np.outer(th, h)), np.sin(np.outer(th, h))
        E[:, 1::2], E[:, 2::2] = c, s
        dE[:, 1::2], dE[:, 2::2] = -s * h, c * h
        ddE = np.zeros_like(E)
        ddE[:, 1::2], ddE[:, 2::2] = -c * h**2, -s * h**2
        self.theta, self.E, self.dE, self.ddE = th, E, dE, ddE
        w = np.full(2 * H + 1, 2.0 / N)
        w[0] = 1.0 / N
        self.P = E.T * w[:, None]  # Galerkin projection, P @ E = I for N > 2H


def _residual(p, X, basis, nu, jacobian=True):
    """HB residual of Eq. 13 and its Jacobian in X (AFT)."""
    w = p.Omega / nu
    tau = basis.theta / w
    u = basis.E @ X
    v = w * (basis.dE @ X)
    a = w * w * (basis.ddE @ X)
    k = stiffness(p, tau)
    force = (_force_gap if p.gap_damping else _force_contact)(k, 0.0, 0.0, u, v, 2 * p.zeta, p.b)
    R = basis.P @ (a + force - forcing(p, tau))
    if not jacobian:
        return R
    damp = 2 * p.zeta * (np.ones_like(u) if p.gap_damping else dead_zone_slope(u, p.b))
    Jt = (w * w) * basis.ddE + (damp * w)[:, None] * basis.dE + (k * dead_zone_slope(u, p.b))[:, None] * basis.E
    return R, basis.P @ Jt


def newton_solve(f, X, tol, max_iter):
    """Newton iteration on ``R, J = f(X)``: returns (X, converged, iterations)."""
    for it in range(1, max_iter + 1):
        R, J = f(X)
        try:
            dX = np.linalg.solve(J, -R)
        except np.linalg.LinAlgError:
            return X, False, it
        X = X + dX
        if np.linalg.norm(dX) <= tol * (1.0 + np.linalg.norm(X)):
            return X, True, it
    return X, False, max_iter


@dataclass(frozen=True)
class PeriodicOrbit:
    """One periodic solution of Eq. 13.

    Attributes
    ----------
    params : DimensionlessParams
    nu : int
        Period in mesh periods (``T = 2 pi nu / Omega``).
    coefficients : ndarray
        ``[a_0, a_1, b_1, a_2, b_2, ...]`` of ``u`` in harmonics of ``Omega / nu``.
    multipliers : ndarray
        Floquet multipliers (complex), from the monodromy of the variational equation.
    method : str
    residual : float
        HB: norm of the balanced residual; shooting: of the periodicity defect.
    """

    params: object
    nu: int
    coefficients: np.ndarray
    multipliers: np.ndarray
    method: str
    residual: float
    converged: bool = True

    @property
    def period(self):
        return 2 * math.pi * self.nu / self.params.Omega

    @property
    def stable(self):
        return bool(np.max(np.abs(self.multipliers)) < 1.0)

    @property
    def floquet_exponent(self):
        """``ln |mu_max| / T``: the largest Lyapunov exponent of the orbit (per unit tau)."""
        return float(np.log(np.max(np.abs(self.multipliers))) / self.period)

    def evaluate(self, tau):
        """u and u' at times `tau` from the Fourier coefficients."""
        w = self.params.Omega / self.nu
        th = w * np.asarray(tau, dtype=float)
        H = (len(self.coefficients) - 1) // 2
        h = np.arange(1, H + 1)
        a, b = self.coefficients[1::2], self.coefficients[2::2]
        c, s = np.cos(np.multiply.outer(th, h)), np.sin(np.multiply.outer(th, h))
        u = self.coefficients[0] + c @ a + s @ b
        du = w * (-(s * h) @ a + (c * h) @ b)
        return u, du

    def samples(self, n=512):
        """``(tau, u, du)`` at `n` points over one period."""
        tau = np.arange(n) * self.period / n
        u, du = self.evaluate(tau)
        return tau, u, du

    @property
    def state0(self):
        """``(u, u')`` at tau = 0 (a start state for :func:`gearmbs.simulate`)."""
        u, du = self.evaluate(0.0)
        return float(u), float(du)


def _monodromy(p, nu, u0, du0, steps_per_period):
    k = kernel("pair")
    kt, gt, _ = excitation_tables(p, steps_per_period)
    h = 2 * math.pi / p.Omega / steps_per_period
    return k.monodromy(float(u0), float(du0), p.zeta, p.b, h, kt, gt, nu * steps_per_period,
                       steps_per_period, not p.gap_damping)  # fmt: skip


@positional_for_now("nu", "steps_per_period")
def floquet_multipliers(p, orbit_or_state, *, nu=1, steps_per_period=512):
    """Floquet multipliers of the orbit through `orbit_or_state` (a PeriodicOrbit or (u, u')).

    With ``gap_damping = False`` the damper switches at contact and the vector field jumps;
    for a PeriodicOrbit the monodromy is then taken between located contact changes with
    their saltation matrices (:func:`event_monodromy`). From a bare state it is the
    compiled fixed-step RK4 tangent, which has no saltation: unreliable across such jumps.
    """
    p, _ = as_dimensionless(p)
    if isinstance(orbit_or_state, PeriodicOrbit) and not p.gap_damping:
        return np.linalg.eigvals(event_monodromy(p, orbit_or_state.coefficients, nu, steps_per_period))
    state = orbit_or_state.state0 if isinstance(orbit_or_state, PeriodicOrbit) else orbit_or_state
    _, _, M = _monodromy(p, nu, state[0], state[1], steps_per_period)
    return np.linalg.eigvals(M)


def contact_events(p, X, nu=1, grid=None):
    """Times in one period ``[0, 2 pi nu / Omega)`` where the HB orbit X crosses a contact
    (``u = b`` or ``u = -b``), located on the Fourier series (sign changes on a grid of
    `grid` points, default 32 per harmonic and at least 512, then Brent's method)."""
    from scipy.optimize import brentq

    H = (len(X) - 1) // 2
    w = p.Omega / nu
    T = 2 * math.pi / w
    h = np.arange(1, H + 1)

    def u(t):
        th = w * np.asarray(t, dtype=float)
        return X[0] + np.cos(np.multiply.outer(th, h)) @ X[1::2] + np.sin(np.multiply.outer(th, h)) @ X[2::2]

    n = grid or max(512, 32 * H)
    t = T * np.arange(n + 1) / n
    ug = u(t)
    events = []
    for level in ((p.b, -p.b) if p.b > 0 else (0.0,)):
        d = ug - level
        for i in np.flatnonzero(d[:-1] * d[1:] < 0):
            events.append(brentq(lambda s: float(u(s)) - level, t[i], t[i + 1], xtol=1e-15 * T))
    return np.sort(np.array(events)), T


def event_monodromy(p, X, nu=1, steps_per_period=512):
    """Monodromy of the variational equation along the HB orbit X, integrated piecewise
    between located contact changes (:func:`contact_events`), with the saltation matrix at
    each.

    Within a segment the contact state is fixed, so ``w'' + 2 zeta g w' + k(tau) f' w = 0``
    is smooth and RK4 (about `steps_per_period` steps per mesh period, landing on the
    events) keeps its order. With ``gap_damping = False`` the damper switches at contact and
    the vector field jumps: crossing ``u = +-b`` with velocity v, the saltation matrix
    ``S = I + (f+ - f-) e_u^T / v = [[1, 0], [-2 zeta (g+ - g-), 1]]`` (the stiffness term is
    continuous because f(+-b) = 0). With ``gap_damping = True`` the field is continuous and
    S = I. A grazing orbit (v -> 0 at an event) is where any monodromy is unreliable.
    """
    events, T = contact_events(p, X, nu)
    w = p.Omega / nu
    H = (len(X) - 1) // 2
    hh = np.arange(1, H + 1)
    cuts = np.concatenate([[0.0], events, [T]])
    M = np.eye(2)
    g_prev = None
    for a, b in zip(cuts[:-1], cuts[1:]):
        if b - a <= 0:
            continue
        mid = 0.5 * (a + b)
        th = w * mid
        um = X[0] + np.cos(hh * th) @ X[1::2] + np.sin(hh * th) @ X[2::2]
        fp = float(dead_zone_slope(um, p.b))
        g = 1.0 if p.gap_damping else fp
        if g_prev is not None and g != g_prev:
            M = np.array([[1.0, 0.0], [-2 * p.zeta * (g - g_prev), 1.0]]) @ M
        g_prev = g
        n = max(1, int(math.ceil((b - a) / T * nu * steps_per_period)))
        hs = (b - a) / n
        ts = a + hs * np.arange(2 * n + 1) / 2
        k = stiffness(p, ts) * fp
        Phi = np.eye(2)
        for j in range(n):
            A = [np.array([[0.0, 1.0], [-k[2 * j + i], -2 * p.zeta * g]]) for i in range(3)]
            k1 = A[0] @ Phi
            k2 = A[1] @ (Phi + hs / 2 * k1)
            k3 = A[1] @ (Phi + hs / 2 * k2)
            k4 = A[2] @ (Phi + hs * k3)
            Phi = Phi + hs / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        M = Phi @ M
    # the period closes the loop: the contact state at T is the one at 0
    um0 = X[0] + np.sum(X[1::2])
    g0 = 1.0 if p.gap_damping else float(dead_zone_slope(um0, p.b))
    if g_prev is not None and g0 != g_prev:
        M = np.array([[1.0, 0.0], [-2 * p.zeta * (g0 - g_prev), 1.0]]) @ M
    return M


@positional_for_now("harmonics", "samples", "subharmonic", "initial", "tol", "max_iter",
                    "stability", "steps_per_period")
@renamed(initial="initial_state")
@renamed(subharmonic="nu")
def harmonic_balance(p, Omega=None, *, harmonics=15, samples=None, nu=1, initial_state=None,
                     tol=1e-11, max_iter=60, stability=True, steps_per_period=512):  # fmt: skip
    """One periodic solution of Eq. 13 by harmonic balance (AFT, Newton, exact Jacobian).

    Parameters
    ----------
    p : DimensionlessParams or GearPairParams
    Omega : float, optional
        Frequency ratio (default ``p.Omega``).
    harmonics : int
        H, harmonics of ``Omega / nu`` kept.
    samples : int, optional
        Time samples per period for the nonlinear terms (default ``max(8 H, 64)``, a power
        of two); must exceed 2H.
    nu : int
        nu: the fundamental is ``Omega / nu`` (period nu mesh periods).
    initial_state : PeriodicOrbit, array of coefficients, or None
        Start of Newton; default the linear response about the static deflection.
    stability : bool
        Also the Floquet multipliers (compiled monodromy, `steps_per_period` RK4 steps).
    """
    p, _ = as_dimensionless(p)
    if Omega is not None:
        p = p.with_value("Omega", Omega)
    H = _int("harmonics", harmonics, 0)
    nu = _int("nu", nu, 1)
    N = sample_count(samples, H)
    basis = FourierBasis(H, N)
    X = _initial(p, H, nu, initial_state)
    X, ok, _ = newton_solve(lambda Y: _residual(p, Y, basis, nu), X, tol, max_iter)
    res = float(np.linalg.norm(_residual(p, X, basis, nu, jacobian=False)))
    orbit = PeriodicOrbit(p, nu, X, np.array([]), "harmonic-balance", res, ok)
    if not ok:
        raise RuntimeError(
            f"harmonic balance did not converge at Omega = {p.Omega:g} (nu = {nu}, H = {H}; "
            f"residual {res:.3g}); start from a nearby solution (`initial`), or use "
            "frequency_response_hb to follow the branch, or periodic_orbit(method='shooting')")
    if stability:
        mu = floquet_multipliers(p, orbit, nu=nu, steps_per_period=steps_per_period)
        orbit = PeriodicOrbit(p, nu, X, mu, "harmonic-balance", res, ok)
    return orbit


def _initial(p, H, nu, initial):
    if isinstance(initial, PeriodicOrbit):
        initial = resample_coefficients(initial.coefficients, initial.nu, nu, H)
    if initial is not None:
        X = np.asarray(initial, dtype=float)
        if X.shape != (2 * H + 1,):
            X = _resize(X, H)
        return X
    # linear response about the static deflection, contact assumed
    X = np.zeros(2 * H + 1)
    X[0] = static_deflection(p)
    from ..pair.excitation import error_forcing_harmonics

    for j, (amp, ph) in enumerate(error_forcing_harmonics(p.error, p.Omega), start=1):
        hh = j * nu
        if hh > H:
            break
        wj = j * p.Omega
        z = amp * np.exp(1j * ph) / (1 - wj**2 + 2j * p.zeta * wj)
        X[2 * hh - 1], X[2 * hh] = z.real, -z.imag
    return X


def _resize(X, H):
    out = np.zeros(2 * H + 1)
    n = min(len(X), len(out))
    out[:n] = X[:n]
    return out


def resample_coefficients(X, nu_from, nu_to, H):
    """Coefficients of an orbit of period nu_from in harmonics of Omega / nu_to."""
    if nu_to % nu_from:
        raise GearParameterError("subharmonic", nu_to, f"a multiple of the initial orbit's {nu_from}")
    r = nu_to // nu_from
    out = np.zeros(2 * H + 1)
    out[0] = X[0]
    for h in range(1, (len(X) - 1) // 2 + 1):
        if h * r <= H:
            out[2 * h * r - 1], out[2 * h * r] = X[2 * h - 1], X[2 * h]
    return out


@positional_for_now("nu", "steps_per_period", "tol", "max_iter")
@renamed(initial="initial_state")
def shooting(p, initial_state, *, nu=1, steps_per_period=512, tol=1e-11, max_iter=40):
    """Periodic orbit by shooting on the compiled RK4 flow: Newton on ``phi_T(x0) - x0 = 0``."""
    p, _ = as_dimensionless(p)
    x = np.array(initial_state.state0 if isinstance(initial_state, PeriodicOrbit) else initial_state, dtype=float)
    for _ in range(max_iter):
        u, v, M = _monodromy(p, nu, x[0], x[1], steps_per_period)
        r = np.array([u, v]) - x
        dx = np.linalg.solve(M - np.eye(2), -r)
        x = x + dx
        if np.linalg.norm(dx) <= tol * (1 + np.linalg.norm(x)):
            u, v, M = _monodromy(p, nu, x[0], x[1], steps_per_period)
            return x, np.linalg.eigvals(M), float(np.linalg.norm(np.array([u, v]) - x))
    raise RuntimeError(f"shooting did not converge at Omega = {p.Omega:g} (nu = {nu}); "
                       "start closer to the orbit (e.g. from harmonic_balance)")


@positional_for_now("method", "nu", "harmonics", "initial", "steps_per_period", "samples")
@renamed(initial="initial_state")
def periodic_orbit(p, Omega=None, *, method="hb", nu=1, harmonics=15, initial_state=None,
                   steps_per_period=512, samples=None):  # fmt: skip
    """A periodic orbit by harmonic balance (``"hb"``) or by shooting (``"shooting"``).

    Shooting starts from `initial` (a PeriodicOrbit or (u, u')), or from a harmonic-balance
    solution; its orbit is sampled over one period by the same RK4 and expanded in
    `harmonics` harmonics for the returned :class:`PeriodicOrbit`.
    """
    p, _ = as_dimensionless(p)
    if Omega is not None:
        p = p.with_value("Omega", Omega)
    if method in ("hb", "harmonic-balance"):
        return harmonic_balance(p, harmonics=harmonics, nu=nu, initial_state=initial_state,
                                steps_per_period=steps_per_period, samples=samples)  # fmt: skip
    if method != "shooting":
        raise GearParameterError("method", method, "'hb' or 'shooting'")
    if initial_state is None:
        initial_state = harmonic_balance(p, harmonics=harmonics, nu=nu, stability=False)
    x, mu, defect = shooting(p, initial_state, nu=nu, steps_per_period=steps_per_period)
    from ..pair.sdof import simulate

    r = simulate(p, periods=nu, transient=0, steps_per_period=steps_per_period, initial_state=tuple(x))
    u = np.asarray(r.u)[: nu * steps_per_period]
    c = np.fft.rfft(u) / len(u)
    H = min(harmonics, len(u) // 2 - 1)
    X = np.zeros(2 * H + 1)
    X[0] = c[0].real
    X[1::2], X[2::2] = 2 * c[1 : H + 1].real, -2 * c[1 : H + 1].imag
    return PeriodicOrbit(p, nu, X, mu, "shooting", defect)


# -- continuation -------------------------------------------------------------------------
@dataclass(frozen=True)
class SpecialPoint:
    """A detected point on a branch: ``kind`` in ``fold``, ``period-doubling``,
    ``neimark-sacker``, ``contact-loss`` (the drive flank separates: min u crosses b),
    ``back-impact`` (min u crosses -b); ``value`` the parameter, ``index`` the branch
    point after it."""

    kind: str
    value: float
    index: int
    amplitude: float = float("nan")


@dataclass
class Branch:
    """A branch of periodic orbits from :func:`frequency_response_hb`.

    Arrays along the branch: ``values`` (the continuation parameter), ``coefficients``
    (rows of Fourier coefficients of u), ``peak_to_peak``, ``rms`` (of u about its mean),
    ``mean``, ``u_min``, ``u_max``, ``dynamic_factor`` (peak mesh force over F0),
    ``contact_loss`` (the drive flank separates somewhere on the orbit), ``back_impact``,
    ``multipliers`` (2 per point), ``stable``; ``special`` the detected points.
    ``u_min``/``u_max`` are the extremes of the Fourier series (:func:`fourier_extremes`),
    not of samples. ``defect``: the periodicity defect of the RK4 flow started on each
    point, ``|phi_T(x0) - x0|`` over the peak-to-peak (NaN without stability); ``verified``:
    defect below :data:`ORBIT_DEFECT` (the point is an orbit of the flow, not an artefact of
    the truncation). ``stop_reason``: why the branch ended.
    """

    name: str
    params: object
    nu: int
    harmonics: int
    values: np.ndarray
    coefficients: np.ndarray
    peak_to_peak: np.ndarray
    rms: np.ndarray
    mean: np.ndarray
    u_min: np.ndarray
    u_max: np.ndarray
    dynamic_factor: np.ndarray
    contact_loss: np.ndarray
    back_impact: np.ndarray
    multipliers: np.ndarray
    stable: np.ndarray
    special: list
    wall_time: float = 0.0
    children: list = field(default_factory=list)
    samples: int = None
    stop_reason: str = ""
    defect: np.ndarray = None

    @property
    def verified(self):
        d = np.full(len(self.values), np.nan) if self.defect is None else self.defect
        return d < ORBIT_DEFECT

    def orbit(self, i):
        """The :class:`PeriodicOrbit` at branch point `i`."""
        p = self.params.with_value(self.name, float(self.values[i]))
        return PeriodicOrbit(p, self.nu, self.coefficients[i], self.multipliers[i],
                             "harmonic-balance", float("nan"))  # fmt: skip

    def to_dict(self):
        return {"name": self.name, "nu": self.nu, "harmonics": self.harmonics,
                "params": self.params.to_dict(), "stop_reason": self.stop_reason,
                "special": [vars(s) for s in self.special]}  # fmt: skip

    def _columns(self):
        return {self.name: self.values, "peak_to_peak": self.peak_to_peak, "rms": self.rms,
                "mean": self.mean, "u_min": self.u_min, "u_max": self.u_max,
                "dynamic_factor": self.dynamic_factor, "contact_loss": self.contact_loss * 1.0,
                "back_impact": self.back_impact * 1.0,
                "mu_max": np.max(np.abs(self.multipliers), axis=1),
                "stable": self.stable * 1.0}  # fmt: skip

    def to_csv(self, path):
        from ..io import save_csv

        specials = "; ".join(f"{s.kind} at {self.name} = {s.value:.6g}" for s in self.special)
        return save_csv(path, self._columns(), f"gearmbs harmonic-balance branch (nu = {self.nu}, "
                        f"H = {self.harmonics}); special points: {specials or 'none'}; "
                        f"ended: {self.stop_reason or 'unknown'}")  # fmt: skip

    def to_npz(self, path):
        from ..io import save_npz

        arrays = self._columns()
        arrays["coefficients"] = self.coefficients
        arrays["multipliers_real"] = self.multipliers.real
        arrays["multipliers_imag"] = self.multipliers.imag
        return save_npz(path, arrays, **self.to_dict())

    @positional_for_now("ax", "title")
    def plot(self, sweep=None, measure="peak_to_peak", *, ax=None, title=None):
        from ..plotting import plot_branch

        return plot_branch(self, sweep=sweep, measure=measure, ax=ax, title=title)


def fourier_extremes(coefficients):
    """Minimum and maximum over theta of ``a_0 + sum_h a_h cos(h theta) + b_h sin(h theta)``.

    The extremes of the series itself, not of samples: the largest and smallest of a dense
    grid (16 points per harmonic) are refined by safeguarded Newton on ``u'(theta) = 0``
    to rounding, so a single harmonic of amplitude A gives ``u_max - u_min = 2 A``.

    Parameters
    ----------
    coefficients : array_like
        ``[a_0, a_1, b_1, a_2, b_2, ...]``.

    Returns
    -------
    (float, float)
    """
    X = np.asarray(coefficients, dtype=float)
    H = (len(X) - 1) // 2
    if H == 0:
        return float(X[0]), float(X[0])
    h = np.arange(1, H + 1)
    a, b = X[1 : 2 * H : 2], X[2 : 2 * H + 1 : 2]
    n = max(64, 16 * H)
    th = 2 * np.pi * np.arange(n) / n
    u = X[0] + np.cos(np.outer(th, h)) @ a + np.sin(np.outer(th, h)) @ b
    dth = 2 * np.pi / n
    out = []
    for i, sign in ((int(np.argmin(u)), -1.0), (int(np.argmax(u)), 1.0)):
        t, best = th[i], u[i]
        lo, hi = t - dth, t + dth
        for _ in range(50):
            c, s = np.cos(h * t), np.sin(h * t)
            d1 = h @ (b * c - a * s)
            d2 = -(h * h) @ (a * c + b * s)
            if d2 * sign >= 0:  # not locally concave toward the extremum: bisect the bracket
                t_new = 0.5 * (lo + hi)
            else:
                t_new = t - d1 / d2
                if not lo <= t_new <= hi:
                    t_new = 0.5 * (lo + hi)
            if (d1 > 0) == (sign > 0):
                lo = t
            else:
                hi = t
            if abs(t_new - t) < 1e-15 * (1 + abs(t)):
                t = t_new
                break
            t = t_new
        val = float(X[0] + np.cos(h * t) @ a + np.sin(h * t) @ b)
        out.append(min(val, best) if sign < 0 else max(val, best))
    return out[0], out[1]


def _measures(p, X, basis, nu):
    w = p.Omega / nu
    u = basis.E @ X
    v = w * (basis.dE @ X)
    k = stiffness(p, basis.theta / w)
    force = (_force_gap if p.gap_damping else _force_contact)(k, 0.0, 0.0, u, v, 2 * p.zeta, p.b)
    F0 = abs(p.F0) if p.F0 != 0 else 1.0
    umin, umax = fourier_extremes(X)
    return (umax - umin, float(np.std(u)), float(X[0]), umin, umax,
            float(np.max(np.abs(force)) / F0))  # fmt: skip


@positional_for_now("harmonics", "samples", "subharmonic", "step", "min_step", "max_step",
                    "max_points", "tol", "stability", "steps_per_period", "initial", "progress",
                    "switch", "max_amplitude")
@renamed(initial="initial_state")
@renamed(subharmonic="nu")
def frequency_response_hb(p, name="Omega", start=0.7, stop=1.3, *, harmonics=15, samples=None,
                          nu=1, step=0.01, min_step=1e-5, max_step=None,
                          max_points=5000, tol=1e-10, stability=True, steps_per_period=None,
                          initial_state=None, progress=False, switch=1, max_amplitude=None):  # fmt: skip
    """Branch of periodic orbits from `start` to `stop` of parameter `name` (arc length).

    Parameters
    ----------
    p : DimensionlessParams, GearPairParams, or a gearbox (dict, GearboxConfig, Assembly)
        All other parameters. A gearbox with one mesh is solved condensed on its mesh
        deflection (:mod:`gearmbs.periodic_gearbox`), over ``name = "Omega"``.
    name : str
        ``Omega``, ``sigma``, ``F0``, ``b``, ``zeta``, ``k_<n>``, ``e_<j>``.
    start, stop : float
        The branch is followed from `start` until the parameter passes `stop` (or leaves
        [min, max] of the two), turning around folds on the way. The orbit at `start` is
        solved by Newton from `initial`, or from the linear response, or else from a time
        integration at `start` (:func:`start_orbit`); :class:`HBStartError` if none converges.
    harmonics, samples, nu : int
        As :func:`harmonic_balance`.
    step, min_step, max_step : float
        Initial, smallest and largest arc-length step (in the scaled variables).
    stability : bool
        Floquet multipliers at every point (compiled monodromy, milliseconds each).
    steps_per_period : int, optional
        RK4 steps per mesh period of the monodromy (default 512 for the pair, 256 for a
        gearbox).
    initial_state : PeriodicOrbit or array, optional
        Start of Newton at `start` (for a gearbox: its coefficient vector).
    switch : int
        At each period doubling, follow the emerging branch of twice the period (with
        twice the harmonics) into :attr:`Branch.children`, down to `switch` levels
        (0: none). Needs `stability`.
    progress : bool
        Print the point count every 50 points (and the multipliers' progress for a
        gearbox). Ctrl-C raises :class:`BranchInterrupted` with the branch so far.
    max_amplitude : float, optional
        The branch ends where the peak-to-peak passes it (default :func:`amplitude_bound`).

    The branch says why it ended in :attr:`Branch.stop_reason` (passed `stop`, turned
    back past `start`, the amplitude bound, a collapsed step and its cause, max_points).

    Returns
    -------
    Branch
    """
    if isinstance(p, dict) or hasattr(p, "meshes"):  # a gearbox description or assembly
        if name != "Omega":
            raise GearParameterError("name", name, "'Omega' for a gearbox (the mesh frequency ratio)")
        for accepts, branch in HB_EXTENSIONS:  # systems of other families (planetary stages)
            if accepts(p):
                return branch(p, start, stop, step=step, harmonics=harmonics, samples=samples,
                              tol=tol)
        from .gearbox import gearbox_frequency_response_hb

        return gearbox_frequency_response_hb(p, start, stop, harmonics=harmonics, samples=samples,
                                             nu=nu, step=step, min_step=min_step,
                                             max_step=max_step, max_points=max_points, tol=tol,
                                             stability=stability, progress=progress,
                                             steps_per_period=steps_per_period or 256,
                                             initial_state=initial_state, switch=switch,
                                             max_amplitude=max_amplitude)  # fmt: skip
    p, _ = as_dimensionless(p)
    steps_per_period = _int("steps_per_period", steps_per_period or 512, 4)
    t0 = time.perf_counter()
    H = _int("harmonics", harmonics, 0)
    nu = _int("nu", nu, 1)
    N = sample_count(samples, H)
    basis = FourierBasis(H, N)
    def R(X, lam, jac=True):
        return _residual(p.with_value(name, lam), X, basis, nu, jac)

    X, _ = start_orbit(p.with_value(name, start), H, nu=nu, samples=basis.N, initial=initial_state, tol=tol)
    info = {}
    Y = continuation(R, X, start, stop, name=name, step=step, min_step=min_step,
                     max_step=max_step, max_points=max_points, tol=tol, progress=progress,
                     until=_unbounded(p, name, basis, max_amplitude), info=info)  # fmt: skip
    # A step that collapses where the orbit grazes a contact is most often the sampling:
    # each time sample that crosses the contact puts a corner into the AFT residual, a
    # spurious non-smooth turn of the discrete branch. Go on from the last point with
    # twice the samples, up to 8 times the first.
    N0 = basis.N
    while info["stop_reason"].startswith("the step fell") and basis.N < 8 * N0 and len(Y) > 1 \
            and len(Y) < max_points:  # fmt: skip
        basis = FourierBasis(H, 2 * basis.N)
        k = len(Y) - min(5, len(Y) - 1)  # a few points back, off the corner
        lam_k = float(Y[k - 1, -1])
        Xk, ok, _ = newton_solve(lambda Z: R(Z, lam_k), Y[k - 1, :-1], tol, 60)
        if not ok:
            break
        Y = np.vstack([Y[: k - 1], np.append(Xk, lam_k)])
        sec = Y[-1] - Y[-2]
        info = {}
        more = continuation(R, Y[-1, :-1], Y[-1, -1], stop, name=name, step=step,
                            min_step=min_step, max_step=max_step, max_points=max_points - len(Y) + 1,
                            tol=tol, progress=progress, tangent=sec / np.linalg.norm(sec),
                            until=_unbounded(p, name, basis, max_amplitude),
                            window=(min(start, stop), max(start, stop)), info=info)  # fmt: skip
        Y = np.vstack([Y, more[1:]])
    br = _make_branch(p, name, nu, H, basis, Y, stability, steps_per_period, time.perf_counter() - t0)
    br.stop_reason = info["stop_reason"]
    if info.get("interrupted"):
        raise BranchInterrupted(br)
    if stability:
        br.special = [refine_period_doubling(br, sp, steps_per_period=steps_per_period) if sp.kind == "period-doubling"
                      else sp for sp in br.special]  # fmt: skip
    levels = _int("switch", switch, 0)
    if levels and stability:
        for sp in br.special:
            if sp.kind == "period-doubling":
                child = branch_at_period_doubling(br, sp, step=step, min_step=min_step,
                                                  max_step=max_step, max_points=min(max_points, 1000), tol=tol,
                                                  steps_per_period=steps_per_period,
                                                  switch=levels - 1, max_amplitude=max_amplitude)  # fmt: skip
                if child is not None:
                    br.children.append(child)
    return br


def converged_multipliers(p, X, nu, steps_per_period=512, rtol=1e-9, max_steps=32768):
    """Floquet multipliers of the HB orbit X with the RK4 steps doubled until the largest
    modulus changes by less than `rtol` (relative) or `max_steps` per period is reached.

    Where the vector field has a corner (contact changes) fixed-step RK4 loses its order
    and a 512-step monodromy can be off by a percent; doubling converges it (first order
    at worst). Returns ``(multipliers, steps_per_period used, last relative change)``.
    """
    H = (len(X) - 1) // 2
    w = p.Omega / nu
    u0 = X[0] + np.sum(X[1::2])
    du0 = w * np.sum(np.arange(1, H + 1) * X[2::2])
    N = steps_per_period
    mu = np.linalg.eigvals(_monodromy(p, nu, u0, du0, N)[2])
    change = math.inf
    while N < max_steps:
        N *= 2
        new = np.linalg.eigvals(_monodromy(p, nu, u0, du0, N)[2])
        change = abs(np.max(np.abs(new)) - np.max(np.abs(mu))) / np.max(np.abs(new))
        mu = new
        if change < rtol:
            break
    return mu, N, change


@positional_for_now("steps_per_period", "tol", "max_iter")
def refine_period_doubling(branch, point, *, steps_per_period=512, tol=1e-9, max_iter=40):
    """A period-doubling `point` of `branch` located by bisection on its critical multiplier.

    Between the branch points that bracket it, the orbit is solved by Newton at the
    bisected parameter (from the bracket's interpolated coefficients) and
    ``max |mu| - 1`` evaluated with a converged monodromy (:func:`converged_multipliers`),
    until the bracket is narrower than `tol` (relative). A bracket across which the
    corrector fails, or whose ends do not differ in stability with the converged
    multipliers, leaves the point as it was.
    """
    from dataclasses import replace

    p, name, nu = branch.params, branch.name, branch.nu
    basis = FourierBasis(branch.harmonics, branch.samples)
    i = point.index
    la, lb = float(branch.values[i - 1]), float(branch.values[i])
    Xa, Xb = branch.coefficients[i - 1], branch.coefficients[i]

    def crit(lam):
        t = (lam - la) / (lb - la) if lb != la else 0.5
        q = p.with_value(name, lam)
        X, ok, _ = newton_solve(lambda Y: _residual(q, Y, basis, nu), (1 - t) * Xa + t * Xb, 1e-12, 60)
        if not ok:
            return None, None
        mu = converged_multipliers(q, X, nu, steps_per_period)[0]
        return float(np.max(np.abs(mu)) - 1.0), X

    fa, _ = crit(la)
    fb, _ = crit(lb)
    if fa is None or fb is None or fa * fb >= 0:
        return point
    a, b = la, lb
    for _ in range(max_iter):
        m = 0.5 * (a + b)
        fm, Xm = crit(m)
        if fm is None:
            return point
        if fm * fa < 0:
            b = m
        else:
            a, fa = m, fm
        if abs(b - a) <= tol * max(1.0, abs(m)):
            break
    lam = 0.5 * (a + b)
    return replace(point, value=float(lam))


def _merge_folds(folds, values, amax=None):
    """Turns of the parameter that sit within a hair of each other are one fold (an odd
    number of turns) or a wiggle of the corrector near a fold (an even number: none).

    With `amax` (``max |mu| - 1`` along the branch) a group is decided by stability
    instead: at a fold one real multiplier passes +1, so the stability flips once per fold;
    the k flips over the group's span (k of the parity of its turns, at most their number;
    a flip counts where the stability holds for two points on either side) are k folds,
    each the turn nearest its flip. A close hysteresis loop (two turns, the
    orbit unstable between them) is thus kept, a wiggle (no flip) dropped.
    """
    tol = 2e-3 * float(np.ptp(values))
    out, group = [], []
    for f in folds + [None]:
        if f is not None and group and abs(f.value - group[-1].value) < tol:
            group.append(f)
            continue
        if group:
            out.extend(_decide_group(group, amax))
        group = [f] if f is not None else []
    return out


def _decide_group(group, amax):
    if len(group) == 1:
        return group
    if amax is not None:
        # a flip counts where stability holds for two points on each side: near |mu| = 1
        # the RK4 monodromy of an impacting orbit flickers, and a flicker is no fold
        lo, hi = max(group[0].index - 2, 2), min(group[-1].index + 2, len(amax) - 2)
        flips = [j for j in range(lo, hi + 1) if amax[j - 1] * amax[j] < 0
                 and amax[j - 2] * amax[j - 1] > 0 and amax[j] * amax[j + 1] > 0]  # fmt: skip
        k = len(flips)
        if 1 <= k <= len(group) and (len(group) - k) % 2 == 0:
            return sorted({min(group, key=lambda f: abs(f.index - j)).index: min(
                group, key=lambda f: abs(f.index - j)) for j in flips}.values(),
                key=lambda f: f.index)  # fmt: skip
    return [group[len(group) // 2]] if len(group) % 2 == 1 else []


ORBIT_DEFECT = 1e-2
"""Largest periodicity defect (over the peak-to-peak) of a verified branch point."""


def amplitude_bound(p):
    """Largest peak-to-peak of u a branch follows: 20 times ``|F0| + b + sum e_j``.

    Past it the dynamic mesh force is an order of magnitude above the static load plus the
    backlash and error scale (gear standards' dynamic factors are 1 to 2), outside the
    elastic range the linear tooth model assumes and beyond any tooth's strength: such an
    orbit is a property of the piecewise-linear model, not a gear's response. Without
    load, backlash or error (a pure Mathieu problem) the bound is
    :func:`gearmbs.sdof.physical_bound`.
    """
    scale = abs(p.F0) + p.b + sum(abs(a) for a, _ in p.error)
    return 20.0 * scale if scale > 0 else physical_bound(p)


def _unbounded(p, name, basis, max_amplitude=None):
    """End a branch whose orbit grows past `max_amplitude` (default :func:`amplitude_bound`)."""
    def until(X, lam):
        q = p.with_value(name, lam)
        bound = amplitude_bound(q) if max_amplitude is None else float(max_amplitude)
        pp = float(np.ptp(basis.E @ X))
        if pp > bound or not np.isfinite(pp):
            return (f"the peak-to-peak {pp:.4g} passed the amplitude bound {bound:.4g} "
                    f"at {name} = {lam:.6g} (`max_amplitude`)")
        return False

    return until


@positional_for_now("nu", "samples", "initial", "tol", "steps_per_period")
@renamed(initial="initial_state")
def start_orbit(p, harmonics, *, nu=1, samples=None, initial_state=None, tol=1e-11, steps_per_period=256):
    """Fourier coefficients of a periodic orbit at `p` to start a branch from.

    Newton on the harmonic balance from `initial`, else from the linear response about
    the static deflection, else from a time integration (the transient decays to 1e-6 of
    its start, at least 300 and at most 5000 mesh periods) expanded in `harmonics`
    harmonics of ``Omega / nu``. Returns ``(coefficients, source)`` with `source` in
    ``"initial_state"``, ``"linear"``, ``"time-integration"``; raises :class:`HBStartError`.
    """
    from ..errors import DivergenceError
    from ..pair.sdof import simulate

    H = _int("harmonics", harmonics, 0)
    basis = FourierBasis(H, sample_count(samples, H))

    def f(Y):
        return _residual(p, Y, basis, nu)

    X, ok, _ = newton_solve(f, _initial(p, H, nu, initial_state), tol, 60)
    if ok:
        return X, "initial_state" if initial_state is not None else "linear"
    T = 2 * math.pi / p.Omega
    transient = 5000 if p.zeta <= 0 else int(min(5000, max(300, math.ceil(14 / (p.zeta * T)))))
    N = steps_per_period
    why = ""
    try:
        r = simulate(p, periods=nu + 1, transient=transient, steps_per_period=N)
        u = np.asarray(r.u)[: nu * N]
        c = np.fft.rfft(u) / len(u)
        X0 = np.zeros(2 * H + 1)
        hm = min(H, len(c) - 1)
        X0[0] = c[0].real
        X0[1 : 2 * hm + 1 : 2], X0[2 : 2 * hm + 1 : 2] = 2 * c[1 : hm + 1].real, -2 * c[1 : hm + 1].imag
        X, ok, _ = newton_solve(f, X0, tol, 60)
        if ok:
            return X, "time-integration"
        drift = abs(float(np.asarray(r.u)[nu * N]) - u[0]) / max(float(np.ptp(u)), 1e-300)
        why = (f"; the time integration after {transient} periods repeats to {drift:.2g} of its "
               f"peak-to-peak over {nu} period(s)")
    except DivergenceError as exc:
        why = f"; the time integration diverged ({exc})"
    raise HBStartError(f"no periodic orbit of period {nu} found at Omega = {p.Omega:g} to start "
                       f"the branch (Newton failed from the linear response and from a time "
                       f"integration{why}); start elsewhere, raise `harmonics`, or give `initial`")


@positional_for_now("step", "min_step", "max_step", "max_points", "tol", "steps_per_period",
                    "switch", "max_amplitude")
def branch_at_period_doubling(branch, point, *, step=0.01, min_step=1e-5, max_step=None,
                              max_points=1000, tol=1e-10, steps_per_period=512, switch=0,
                              max_amplitude=None):  # fmt: skip
    """The branch of period ``2 nu`` that emerges at a period-doubling `point` of `branch`.

    At the doubling the orbit, written in harmonics of ``Omega / (2 nu)``, is a branch
    point: the Jacobian there is singular along odd harmonics. The new branch leaves it
    along that null vector (the smallest singular vector of the odd-harmonic block) and is
    followed until it rejoins the period-``nu`` orbit (its odd harmonics vanish), leaves
    the parent's parameter range, or passes the amplitude bound (`max_amplitude`, default
    :func:`amplitude_bound`); it is cut before its first point that is not an orbit of the
    flow (:attr:`Branch.verified`). :attr:`Branch.stop_reason` says which. Returns a
    :class:`Branch` (None if no branch leaves).
    """
    t0 = time.perf_counter()
    p, name, nu, H = branch.params, branch.name, branch.nu, branch.harmonics
    basis1 = FourierBasis(H, branch.samples)
    lam = float(point.value)
    X1, ok, _ = newton_solve(lambda Y: _residual(p.with_value(name, lam), Y, basis1, nu),
                        branch.coefficients[point.index - 1], tol, 60)  # fmt: skip
    if not ok:
        return None
    nu2, H2 = 2 * nu, 2 * H
    basis2 = FourierBasis(H2, 2 * branch.samples)
    X2 = resample_coefficients(X1, nu, nu2, H2)

    def R2(X, lm, jac=True):
        return _residual(p.with_value(name, lm), X, basis2, nu2, jac)

    odd = odd_harmonics(H2)
    scale = max(1.0, float(np.ptp(basis1.E @ X1)))
    left = leave_period_doubling(R2, X2, lam, odd, scale, tol)
    if left is None:
        return None
    yc, tan, eps = left
    grown = [False]
    unbounded = _unbounded(p, name, basis2, max_amplitude)

    def rejoined(X, lm):
        a = np.linalg.norm(X[odd])
        grown[0] = grown[0] or a > 5 * eps
        if grown[0] and a < 0.5 * eps:
            return f"rejoined the period-{nu} branch at {name} = {lm:.6g}"
        return unbounded(X, lm)

    lo, hi = float(np.min(branch.values)), float(np.max(branch.values))
    info = {}
    Y = continuation(R2, yc[:-1], yc[-1], hi if tan[-1] >= 0 else lo, name=name, step=step,
                     min_step=min_step, max_step=max_step, max_points=max_points, tol=tol,
                     tangent=tan, until=rejoined, window=(lo, hi), info=info)  # fmt: skip
    child = _make_branch(p, name, nu2, H2, basis2, Y, True, steps_per_period,
                         time.perf_counter() - t0)  # fmt: skip
    child.stop_reason = info["stop_reason"]
    bad = np.flatnonzero(~child.verified)
    if len(bad):
        i = int(bad[0])
        if i == 0:
            return None
        reason = (f"cut before point {i} ({name} = {child.values[i]:.6g}): not an orbit of "
                  f"the flow (periodicity defect {child.defect[i]:.2g} of the peak-to-peak; "
                  "raise `harmonics`)")  # fmt: skip
        child = _make_branch(p, name, nu2, H2, basis2, Y[:i], True, steps_per_period,
                             time.perf_counter() - t0)  # fmt: skip
        child.stop_reason = reason
    if switch:
        for sp in child.special:
            if sp.kind == "period-doubling" and sp.index > 1:
                c = branch_at_period_doubling(child, sp, step=step, min_step=min_step, max_step=max_step, max_points=max_points,
                                              tol=tol, steps_per_period=steps_per_period, switch=switch - 1)  # fmt: skip
                if c is not None:
                    child.children.append(c)
    return child


def odd_harmonics(H, lines=1):
    """Indices of the odd harmonics' coefficients in ``lines`` stacked blocks of 2H + 1."""
    one = [i for h in range(1, H + 1, 2) for i in (2 * h - 1, 2 * h)]
    return np.array([r * (2 * H + 1) + i for r in range(lines) for i in one], dtype=int)


def leave_period_doubling(R2, X2, lam, odd, scale, tol=1e-10):
    """First point and tangent of the period-doubled branch at a period doubling.

    `X2` is the period-nu orbit written in harmonics of ``Omega / (2 nu)`` (its odd
    harmonics zero) and `R2` the residual of period 2 nu; at the doubling its Jacobian is
    singular along the odd harmonics (`odd`). The branch leaves along that null vector
    (the smallest singular vector of the odd block): a corrector from ``X2 + eps phi``
    with ``eps = 1e-3 scale``. Returns ``(point [X, lam], unit tangent, eps)`` or None when
    no branch with odd harmonics leaves.
    """
    J = R2(X2, lam)[1]
    phi = np.zeros(len(X2))
    phi[odd] = np.linalg.svd(J[np.ix_(odd, odd)])[2][-1]
    tan = np.append(phi, 0.0)
    eps = 1e-3 * scale

    def R2_lam(X, lm):
        d = 1e-7 * max(1.0, abs(lm))
        return (R2(X, lm + d, False) - R2(X, lm - d, False)) / (2 * d)

    yc, ok, _ = _corrector(R2, R2_lam, np.append(X2 + eps * phi, lam), tan, tol)
    odd_amp = float(np.linalg.norm(yc[odd])) if ok else 0.0
    if not ok or odd_amp < 0.1 * eps:
        return None
    tan = _tangent(R2(yc[:-1], yc[-1])[1], R2_lam(yc[:-1], yc[-1]), np.append(phi, 0.0))
    return yc, tan, eps


class BranchInterrupted(KeyboardInterrupt):
    """Ctrl-C during a branch: `partial` holds the :class:`Branch` up to there (its
    ``stop_reason`` says so; points whose stability was not reached have NaN multipliers)."""

    def __init__(self, partial):
        super().__init__(partial.stop_reason)
        self.partial = partial


def continuation(R, X, start, stop, name="parameter", step=0.01, min_step=1e-5, max_step=None,
                 max_points=5000, tol=1e-10, progress=False, tangent=None, until=None,
                 window=None, info=None, R_lam=None):  # fmt: skip
    """Pseudo-arc-length continuation of ``R(X, lam) = 0`` from `start` until `stop` is passed.

    The branch ends where it leaves the interval between `start` and `stop` (past `stop`,
    or back past `start` after a fold). `R(X, lam, jac=True)` returns the residual and,
    with `jac`, its Jacobian in X; the
    derivative in lam is taken by central differences. Tangent predictor, Newton corrector
    on the arc-length-augmented system, step control by corrector iterations and by the
    turning of the tangent, so folds are turned around. Returns the points ``[X, lam]`` as
    rows.

    A corrector that leaves the parameter's domain (R raises
    :class:`~gearmbs.GearParameterError`, e.g. ``Omega <= 0``), does not converge, or
    lands farther from its predictor than the step (it jumped to another branch) counts as
    a failed step: the step is halved, and the branch ends when it falls below `min_step`.

    With `tangent` (a unit vector ``[dX, dlam]``) the branch leaves ``(X, start)`` along it,
    as at a branch point, instead of starting with Newton there and the tangent toward
    `stop`; it is followed while its parameter stays within `window` (``(lo, hi)``; default
    the range of `start` and `stop` widened by half its width). `until(X, lam)` returning
    True or a non-empty string (the reason) ends it early.

    `info`, a dict, receives ``stop_reason``: why the branch ended, in words. `R_lam(X,
    lam)`, if given, is the derivative in lam (instead of central differences).
    """
    start, stop = float(start), float(stop)
    if start == stop:
        raise GearParameterError("stop", stop, "a value other than `start`")
    lo, hi = min(start, stop), max(start, stop)
    if window is None:
        window = (lo - 0.5 * (hi - lo), hi + 0.5 * (hi - lo))
    max_step = max_step if max_step is not None else 5 * step
    direction = 1.0 if stop > start else -1.0  # the first tangent points toward `stop`
    info = {} if info is None else info

    def fd_lam(X, lam):
        d = 1e-7 * max(1.0, abs(lam))
        return (R(X, lam + d, False) - R(X, lam - d, False)) / (2 * d)

    R_lam = R_lam or fd_lam
    if tangent is None:
        X, ok, _ = newton_solve(lambda Y: R(Y, start), X, tol, 60)
        if not ok:
            raise HBStartError(f"harmonic balance found no solution at {name} = {start:g} to "
                               "start the branch; start elsewhere or give `initial`")  # fmt: skip
        y = np.append(X, start)
        # tangent at the start, pointing toward stop
        tan = _tangent(R(X, start)[1], R_lam(X, start), None)
        if tan[-1] * direction < 0:
            tan = -tan
    else:
        y, tan = np.append(X, start), np.asarray(tangent, float)
    pts = [y.copy()]
    ds = step
    reason = f"max_points = {max_points} reached at {name} = {y[-1]:.6g}"
    why_failed = ""
    while len(pts) < max_points:
        pred = y + ds * tan
        try:
            yc, ok, it = _corrector(R, R_lam, pred, tan, tol)
            if ok and np.linalg.norm(yc - pred) > max(ds, 10 * min_step):
                ok, why_failed = False, "the corrector jumped away from the predictor"
            elif not ok:
                why_failed = "the corrector did not converge"
            if ok:
                J, Rl = R(yc[:-1], yc[-1])[1], R_lam(yc[:-1], yc[-1])
                new_tan = _tangent(J, Rl, tan)
        except GearParameterError as exc:  # the corrector left the parameter's domain
            ok, why_failed = False, f"the corrector left the domain ({exc})"
        except np.linalg.LinAlgError:
            ok, why_failed = False, "a singular Jacobian"
        except KeyboardInterrupt:
            reason = f"interrupted (Ctrl-C) at {name} = {y[-1]:.6g} after {len(pts)} points"
            info["interrupted"] = True
            break
        if not ok:
            ds *= 0.5
            if ds < min_step:
                reason = (f"the step fell below min_step = {min_step:g} at {name} = {y[-1]:.6g}: "
                          f"{why_failed} (a non-smooth point the harmonics or samples do not resolve: "
                          "raise `harmonics` or `samples`, or lower `min_step`)")  # fmt: skip
                break
            continue
        if new_tan @ tan < 0.98 and ds > min_step:  # turned more than ~11 degrees: refine
            ds *= 0.5
            continue
        y, tan = yc, new_tan
        pts.append(y.copy())
        if progress and len(pts) % 50 == 0:
            print(f"  {len(pts)} points, {name} = {y[-1]:.5g}", flush=True)
        ds = min(ds * (1.5 if it <= 3 else 1.0 if it <= 6 else 0.7), max_step)
        stop_now = until(y[:-1], y[-1]) if until is not None else False
        if stop_now:
            reason = stop_now if isinstance(stop_now, str) else f"`until` at {name} = {y[-1]:.6g}"
            break
        if tangent is None and not lo - 1e-12 <= y[-1] <= hi + 1e-12:
            # the branch left the window: past `stop`, or turned back past `start`
            end = "passed `stop`" if (y[-1] - stop) * direction > 0 else "turned back past `start`"
            reason = f"{end} ({name} = {y[-1]:.6g})"
            break
        if not window[0] <= y[-1] <= window[1]:
            reason = f"left the window [{window[0]:.6g}, {window[1]:.6g}] at {name} = {y[-1]:.6g}"
            break
    if len(pts) >= max_points:
        reason = f"max_points = {max_points} reached at {name} = {y[-1]:.6g}"
    info["stop_reason"] = reason
    return np.array(pts)


def _tangent(J, Rl, previous):
    """Unit null vector of [J | R_lam], oriented like `previous`."""
    n = J.shape[0]
    A = np.zeros((n + 1, n + 1))
    A[:n, :n], A[:n, n] = J, Rl
    A[n] = previous if previous is not None else np.append(np.zeros(n), 1.0)
    rhs = np.zeros(n + 1)
    rhs[n] = 1.0
    t = np.linalg.solve(A, rhs)
    t /= np.linalg.norm(t)
    if previous is not None and t @ previous < 0:
        t = -t
    return t


def _corrector(R, R_lam, pred, tan, tol, max_iter=12):
    """Newton on ``[R(X, lam); tan . (y - pred)] = 0``, damped by halving a step that raises
    the residual or leaves the parameter's domain: where a time sample crosses a contact
    the AFT Jacobian jumps, and a full step from the predictor can throw the iterate far
    off the branch."""
    y = pred.copy()
    n = len(y) - 1

    def norm_at(z):
        try:
            return math.hypot(float(np.linalg.norm(R(z[:-1], z[-1], False))), float(tan @ (z - pred)))
        except GearParameterError:
            return math.inf

    for it in range(1, max_iter + 1):
        r, J = R(y[:-1], y[-1])
        A = np.empty((n + 1, n + 1))
        A[:n, :n], A[:n, n] = J, R_lam(y[:-1], y[-1])
        A[n] = tan
        rhs = np.append(-r, -(tan @ (y - pred)))
        try:
            dy = np.linalg.solve(A, rhs)
        except np.linalg.LinAlgError:
            return y, False, it
        if not np.all(np.isfinite(dy)):
            return y, False, it
        r0 = float(np.linalg.norm(rhs))
        for _ in range(6):
            if norm_at(y + dy) <= max(r0, 1e-300) * (1 + 1e-6) or np.linalg.norm(dy) <= tol:
                break
            dy = 0.5 * dy
        y = y + dy
        if np.linalg.norm(dy) <= tol * (1 + np.linalg.norm(y)):
            return y, True, it
    return y, False, max_iter


def _make_branch(p, name, nu, H, basis, Y, stability, steps_per_period, wall):
    values, C = Y[:, -1], Y[:, :-1]
    meas = np.array([_measures(p.with_value(name, lam), X, basis, nu) for X, lam in zip(C, values)])
    pp, rms, mean, umin, umax, dyn = meas.T
    mu = np.full((len(values), 2), np.nan + 0j)
    defect = np.full(len(values), np.nan)
    if stability:
        for i, (X, lam) in enumerate(zip(C, values)):
            q = p.with_value(name, lam)
            u0 = X[0] + np.sum(X[1::2])
            w = q.Omega / nu
            du0 = w * np.sum(np.arange(1, H + 1) * X[2::2])
            uT, duT, M = _monodromy(q, nu, u0, du0, steps_per_period)
            if not q.gap_damping:  # the field jumps at contact: saltation at located events
                M = event_monodromy(q, X, nu, steps_per_period)
            mu[i] = np.linalg.eigvals(M)
            defect[i] = math.hypot(uT - u0, (duT - du0) / w) / max(pp[i], 1e-12 * (1 + abs(u0)))
    stable = np.max(np.abs(mu), axis=1) < 1.0
    b = p.b if name != "b" else values
    loss = umin < b
    back = umin < -np.asarray(b)
    special = special_points(values, Y, pp, mu if stability else None, umin, b)
    return Branch(name, p, nu, H, values, C, pp, rms, mean, umin, umax, dyn, loss, back, mu,
                  stable, special, wall, samples=basis.N, defect=defect)  # fmt: skip


def special_points(values, Y, pp, mu, umin, b):
    """Folds (the parameter turns), period doubling and Neimark-Sacker (the critical Floquet
    multiplier, `mu` rows; None skips them), contact loss and back impacts (min u through
    +-b) along a branch of points `Y` with parameter `values` and peak-to-peak `pp`."""
    special = []
    dv = np.diff(values)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(Y, axis=0), axis=1))])
    for i in range(1, len(dv)):
        small = 1e-7 * max(1.0, abs(values[i]))  # the vertical start of a period-doubled branch
        if dv[i - 1] * dv[i] < 0 and min(abs(dv[i - 1]), abs(dv[i])) > small:
            # the parameter turns: the extremum of a parabola in arc length
            s3, v3, a3 = arc[i - 1 : i + 2], values[i - 1 : i + 2], pp[i - 1 : i + 2]
            cv, ca = np.polyfit(s3, v3, 2), np.polyfit(s3, a3, 2)
            sf = -cv[1] / (2 * cv[0]) if cv[0] != 0 else s3[1]
            sf = min(max(sf, s3[0]), s3[2])
            special.append(SpecialPoint("fold", float(np.polyval(cv, sf)), i,
                                        float(np.polyval(ca, sf))))  # fmt: skip
    amax = None if mu is None else np.max(np.abs(mu), axis=1) - 1.0
    special = _merge_folds(special, values, amax)
    if mu is not None:
        for i in range(1, len(values)):
            if amax[i - 1] * amax[i] < 0:
                # the multiplier outside the unit circle on the unstable side names the bifurcation
                crit = mu[i] if amax[i] > 0 else mu[i - 1]
                m = crit[np.argmax(np.abs(crit))]
                if abs(m.imag) > 1e-9:
                    kind = "neimark-sacker"
                elif m.real < 0:
                    kind = "period-doubling"
                else:
                    continue  # a real multiplier through +1: the fold, found from the parameter
                f = amax[i - 1] / (amax[i - 1] - amax[i])
                special.append(SpecialPoint(kind, float(values[i - 1] + f * (values[i] - values[i - 1])),
                                            i, float(pp[i - 1] + f * (pp[i] - pp[i - 1]))))  # fmt: skip
    bb = np.broadcast_to(np.asarray(b, dtype=float), np.shape(umin))
    for kind, arr in (("contact-loss", umin - bb), ("back-impact", umin + bb)):
        for i in range(1, len(values)):
            if kind == "contact-loss" and bb[i - 1] == 0 and bb[i] == 0:
                continue  # no gap: leaving the drive flank is the back impact itself
            if arr[i - 1] * arr[i] < 0:
                s = arr[i - 1] / (arr[i - 1] - arr[i])
                special.append(SpecialPoint(kind, float(values[i - 1] + s * (values[i] - values[i - 1])),
                                            i, float(pp[i - 1] + s * (pp[i] - pp[i - 1]))))  # fmt: skip
    special.sort(key=lambda s: s.index)
    return special

