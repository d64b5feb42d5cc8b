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

from ._compile import kernel
from .backlash import dead_zone, dead_zone_slope
from .errors import GearParameterError
from .mesh import make_contact_force
from .sdof import (_as_dimensionless, _count as _int, excitation_tables, forcing, physical_bound,
                   static_deflection, stiffness)

_force_gap = make_contact_force(dead_zone)
_force_contact = make_contact_force(dead_zone, dead_zone_slope)


def _samples(samples, H):
    """Time samples per period: given (> 2H), or the power of two >= max(8 H, 64)."""
    default = max(64, 1 << int(math.ceil(math.log2(8 * H + 1))))
    return _int("samples", default if samples is None else samples, 2 * H + 1)


class _Basis:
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


def _newton(f, X, tol, max_iter):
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
    k = kernel("_kernel")
    kt, gt, _ = excitation_tables(p, steps_per_period)
    h = 2 * math.pi / p.Omega / steps_per_period
    return k.monodromy(float(u0), float(du0), p.zeta, p.b, h, kt, gt, nu * steps_per_period,
                       steps_per_period, not p.gap_damping)  # fmt: skip


def floquet_multipliers(p, orbit_or_state, nu=1, steps_per_period=512):
    """Floquet multipliers of the orbit through `orbit_or_state` (a PeriodicOrbit or (u, u'))."""
    p, _ = _as_dimensionless(p)
    state = orbit_or_state.state0 if isinstance(orbit_or_state, PeriodicOrbit) else orbit_or_state
    _, _, M = _monodromy(p, nu, state[0], state[1], steps_per_period)
    return np.linalg.eigvals(M)


def harmonic_balance(p, Omega=None, harmonics=15, samples=None, subharmonic=1, initial=None,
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
    subharmonic : int
        nu: the fundamental is ``Omega / nu`` (period nu mesh periods).
    initial : PeriodicOrbit, array of coefficients, or None
        Start of Newton; default the linear response about the static deflection.
    stability : bool
        Also the Floquet multipliers (compiled monodromy, `steps_per_period` RK4 steps).
    """
    p, _ = _as_dimensionless(p)
    if Omega is not None:
        p = p.with_value("Omega", Omega)
    H = _int("harmonics", harmonics, 0)
    nu = _int("subharmonic", subharmonic, 1)
    N = _samples(samples, H)
    basis = _Basis(H, N)
    X = _initial(p, H, nu, initial)
    X, ok, _ = _newton(lambda Y: _residual(p, Y, basis, nu), X, tol, max_iter)
    res = float(np.linalg.norm(_residual(p, X, basis, nu, jacobian=False)))
    orbit = PeriodicOrbit(p, nu, X, np.array([]), "harmonic-balance", res, ok)
    if not ok:
        raise RuntimeError(
            f"harmonic balance did not converge at Omega = {p.Omega:g} (nu = {nu}, H = {H}; "
            f"residual {res:.3g}); start from a nearby solution (`initial`), or use "
            "frequency_response_hb to follow the branch, or periodic_orbit(method='shooting')")
    if stability:
        mu = floquet_multipliers(p, orbit, nu, steps_per_period)
        orbit = PeriodicOrbit(p, nu, X, mu, "harmonic-balance", res, ok)
    return orbit


def _initial(p, H, nu, initial):
    if isinstance(initial, PeriodicOrbit):
        initial = _resample(initial.coefficients, initial.nu, nu, H)
    if initial is not None:
        X = np.asarray(initial, dtype=float)
        if X.shape != (2 * H + 1,):
            X = _resize(X, H)
        return X
    # linear response about the static deflection, contact assumed
    X = np.zeros(2 * H + 1)
    X[0] = static_deflection(p)
    from .excitation import error_forcing_harmonics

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


def _resample(X, nu_from, nu_to, H):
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


def shooting(p, initial, nu=1, steps_per_period=512, tol=1e-11, max_iter=40):
    """Periodic orbit by shooting on the compiled RK4 flow: Newton on ``phi_T(x0) - x0 = 0``."""
    p, _ = _as_dimensionless(p)
    x = np.array(initial.state0 if isinstance(initial, PeriodicOrbit) else initial, dtype=float)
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


def periodic_orbit(p, Omega=None, method="hb", nu=1, harmonics=15, initial=None,
                   steps_per_period=512, samples=None):  # fmt: skip
    """A periodic orbit by harmonic balance (``"hb"``) or by shooting (``"shooting"``).

    Shooting starts from `initial` (a PeriodicOrbit or (u, u')), or from a harmonic-balance
    solution; its orbit is sampled over one period by the same RK4 and expanded in
    `harmonics` harmonics for the returned :class:`PeriodicOrbit`.
    """
    p, _ = _as_dimensionless(p)
    if Omega is not None:
        p = p.with_value("Omega", Omega)
    if method in ("hb", "harmonic-balance"):
        return harmonic_balance(p, harmonics=harmonics, subharmonic=nu, initial=initial,
                                steps_per_period=steps_per_period, samples=samples)  # fmt: skip
    if method != "shooting":
        raise GearParameterError("method", method, "'hb' or 'shooting'")
    if initial is None:
        initial = harmonic_balance(p, harmonics=harmonics, subharmonic=nu, stability=False)
    x, mu, defect = shooting(p, initial, nu, steps_per_period)
    from .sdof import simulate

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

    def orbit(self, i):
        """The :class:`PeriodicOrbit` at branch point `i`."""
        p = self.params.with_value(self.name, float(self.values[i]))
        return PeriodicOrbit(p, self.nu, self.coefficients[i], self.multipliers[i],
                             "harmonic-balance", float("nan"))  # fmt: skip

    def to_dict(self):
        return {"name": self.name, "nu": self.nu, "harmonics": self.harmonics,
                "params": self.params.to_dict(),
                "special": [vars(s) for s in self.special]}  # fmt: skip

    def _columns(self):
        return {self.name: self.values, "peak_to_peak": self.peak_to_peak, "rms": self.rms,
                "mean": self.mean, "u_min": self.u_min, "u_max": self.u_max,
                "dynamic_factor": self.dynamic_factor, "contact_loss": self.contact_loss * 1.0,
                "back_impact": self.back_impact * 1.0,
                "mu_max": np.max(np.abs(self.multipliers), axis=1),
                "stable": self.stable * 1.0}  # fmt: skip

    def to_csv(self, path):
        from .io import save_csv

        specials = "; ".join(f"{s.kind} at {self.name} = {s.value:.6g}" for s in self.special)
        return save_csv(path, self._columns(), f"gearmbs harmonic-balance branch (nu = {self.nu}, "
                        f"H = {self.harmonics}); special points: {specials or 'none'}")  # fmt: skip

    def to_npz(self, path):
        from .io import save_npz

        arrays = self._columns()
        arrays["coefficients"] = self.coefficients
        arrays["multipliers_real"] = self.multipliers.real
        arrays["multipliers_imag"] = self.multipliers.imag
        return save_npz(path, arrays, **self.to_dict())

    def plot(self, sweep=None, measure="peak_to_peak", ax=None, title=None):
        from .plotting import plot_branch

        return plot_branch(self, sweep=sweep, measure=measure, ax=ax, title=title)


def _measures(p, X, basis, nu):
    w = p.Omega / nu
    u = basis.E @ X
    v = w * (basis.dE @ X)
    k = stiffness(p, basis.theta / w)
    force = (_force_gap if p.gap_damping else _force_contact)(k, 0.0, 0.0, u, v, 2 * p.zeta, p.b)
    F0 = abs(p.F0) if p.F0 != 0 else 1.0
    return (float(np.ptp(u)), float(np.std(u)), float(np.mean(u)), float(u.min()), float(u.max()),
            float(np.max(np.abs(force)) / F0))  # fmt: skip


def frequency_response_hb(p, name="Omega", start=0.7, stop=1.3, harmonics=15, samples=None,
                          subharmonic=1, step=0.01, min_step=1e-5, max_step=None,
                          max_points=5000, tol=1e-10, stability=True, steps_per_period=512,
                          initial=None, progress=False, switch=1):  # fmt: skip
    """Branch of periodic orbits from `start` to `stop` of parameter `name` (arc length).

    Parameters
    ----------
    p : DimensionlessParams, GearPairParams, or a gearbox (dict, GearboxConfig, Assembly)
        All other parameters. A gearbox with one mesh is solved condensed on its mesh
        deflection (:mod:`gearmbs.periodic_gearbox`), over ``name = "Omega"``.
    name : str
        ``Omega``, ``sigma``, ``F0``, ``b``, ``zeta``, ``k_<n>``, ``e_<j>``.
    start, stop : float
        The branch is followed from `start` (solved by Newton there) until the parameter
        passes `stop` (or leaves [min, max] of the two), turning around folds on the way.
    harmonics, samples, subharmonic : int
        As :func:`harmonic_balance`.
    step, min_step, max_step : float
        Initial, smallest and largest arc-length step (in the scaled variables).
    stability : bool
        Floquet multipliers at every point (compiled monodromy, milliseconds each).
    switch : int
        At each period doubling, follow the emerging branch of twice the period (with
        twice the harmonics) into :attr:`Branch.children`, down to `switch` levels
        (0: none). Needs `stability`.

    Returns
    -------
    Branch
    """
    if isinstance(p, dict) or hasattr(p, "meshes"):  # a gearbox description or assembly
        if name != "Omega":
            raise GearParameterError("name", name, "'Omega' for a gearbox (the mesh frequency ratio)")
        if p.get("planetary") if isinstance(p, dict) else getattr(p, "planetary", ()):
            from .planetary.harmonic import stage_frequency_response

            return stage_frequency_response(p, start, stop, step, harmonics, samples, tol)
        from .periodic_gearbox import gearbox_frequency_response_hb

        return gearbox_frequency_response_hb(p, start, stop, harmonics=harmonics, samples=samples,
                                             subharmonic=subharmonic, step=step, min_step=min_step,
                                             max_step=max_step, max_points=max_points, tol=tol,
                                             stability=stability, progress=progress)  # fmt: skip
    p, _ = _as_dimensionless(p)
    t0 = time.perf_counter()
    H = _int("harmonics", harmonics, 0)
    nu = _int("subharmonic", subharmonic, 1)
    N = _samples(samples, H)
    basis = _Basis(H, N)
    def R(X, lam, jac=True):
        return _residual(p.with_value(name, lam), X, basis, nu, jac)

    X = _initial(p.with_value(name, start), H, nu, initial)
    Y = continuation(R, X, start, stop, name=name, step=step, min_step=min_step,
                     max_step=max_step, max_points=max_points, tol=tol, progress=progress,
                     until=_unbounded(p, name))  # fmt: skip
    br = _make_branch(p, name, nu, H, basis, Y, stability, steps_per_period, time.perf_counter() - t0)
    levels = _int("switch", switch, 0)
    if levels and stability:
        for sp in br.special:
            if sp.kind == "period-doubling":
                child = branch_at_period_doubling(br, sp, step=step, min_step=min_step,
                                                  max_step=max_step, max_points=min(max_points, 1000), tol=tol,
                                                  steps_per_period=steps_per_period,
                                                  switch=levels - 1)  # fmt: skip
                if child is not None:
                    br.children.append(child)
    return br


def _merge_folds(folds, values):
    """Turns of the parameter that sit within a hair of each other are one fold (an odd
    number of turns) or a wiggle of the corrector near a fold (an even number: none)."""
    tol = 2e-3 * float(np.ptp(values))
    out, group = [], []
    for f in folds + [None]:
        if f is not None and group and abs(f.value - group[-1].value) < tol:
            group.append(f)
            continue
        if group and len(group) % 2 == 1:
            out.append(group[len(group) // 2])
        group = [f] if f is not None else []
    return out


def _unbounded(p, name):
    """Stop a branch whose orbit grows past any physical range (:func:`gearmbs.sdof.physical_bound`)."""
    def until(X, lam):
        return float(np.sum(np.abs(X))) > physical_bound(p.with_value(name, lam))

    return until


def branch_at_period_doubling(branch, point, step=0.01, min_step=1e-5, max_step=None,
                              max_points=1000, tol=1e-10, steps_per_period=512, switch=0):  # fmt: skip
    """The branch of period ``2 nu`` that emerges at a period-doubling `point` of `branch`.

    At the doubling the orbit, written in harmonics of ``Omega / (2 nu)``, is a branch
    point: the Jacobian there is singular along odd harmonics. The new branch leaves it
    along that null vector (the smallest singular vector of the odd-harmonic block) and is
    followed until it rejoins the period-``nu`` orbit (its odd harmonics vanish) or leaves
    the parent's parameter range. Returns a :class:`Branch` (None if no branch leaves).
    """
    t0 = time.perf_counter()
    p, name, nu, H = branch.params, branch.name, branch.nu, branch.harmonics
    basis1 = _Basis(H, branch.samples)
    lam = float(point.value)
    X1, ok, _ = _newton(lambda Y: _residual(p.with_value(name, lam), Y, basis1, nu),
                        branch.coefficients[point.index - 1], tol, 60)  # fmt: skip
    if not ok:
        return None
    nu2, H2 = 2 * nu, 2 * H
    basis2 = _Basis(H2, 2 * branch.samples)
    X2 = _resample(X1, nu, nu2, H2)

    def R2(X, lm, jac=True):
        return _residual(p.with_value(name, lm), X, basis2, nu2, jac)

    odd = np.array([i for h in range(1, H2 + 1, 2) for i in (2 * h - 1, 2 * h)])
    J = R2(X2, lam)[1]
    phi = np.zeros(2 * H2 + 1)
    phi[odd] = np.linalg.svd(J[np.ix_(odd, odd)])[2][-1]
    tan = np.append(phi, 0.0)
    scale = max(1.0, float(np.ptp(basis1.E @ X1)))
    eps = 1e-3 * scale

    def R2_lam(X, lm):
        d = 1e-7 * max(1.0, abs(lm))
        return (R2(X, lm + d, False) - R2(X, lm - d, False)) / (2 * d)

    yc, ok, _ = _corrector(R2, R2_lam, np.append(X2 + eps * phi, lam), tan, tol)
    odd_amp = float(np.linalg.norm(yc[odd])) if ok else 0.0
    if not ok or odd_amp < 0.1 * eps:
        return None
    tan = _tangent(R2(yc[:-1], yc[-1])[1], R2_lam(yc[:-1], yc[-1]), np.append(phi, 0.0))
    grown = [False]
    unbounded = _unbounded(p, name)

    def rejoined(X, lm):
        a = np.linalg.norm(X[odd])
        grown[0] = grown[0] or a > 5 * eps
        return (grown[0] and a < 0.5 * eps) or unbounded(X, lm)

    lo, hi = float(np.min(branch.values)), float(np.max(branch.values))
    Y = continuation(R2, yc[:-1], yc[-1], hi if tan[-1] >= 0 else lo, name=name, step=step,
                     min_step=min_step, max_step=max_step, max_points=max_points, tol=tol,
                     tangent=tan, until=rejoined)  # fmt: skip
    child = _make_branch(p, name, nu2, H2, basis2, Y, True, steps_per_period,
                         time.perf_counter() - t0)  # fmt: skip
    if switch:
        for sp in child.special:
            if sp.kind == "period-doubling" and sp.index > 1:
                c = branch_at_period_doubling(child, sp, step, min_step, max_step, max_points,
                                              tol, steps_per_period, switch - 1)  # fmt: skip
                if c is not None:
                    child.children.append(c)
    return child


def continuation(R, X, start, stop, name="parameter", step=0.01, min_step=1e-5, max_step=None,
                 max_points=5000, tol=1e-10, progress=False, tangent=None, until=None):  # fmt: skip
    """Pseudo-arc-length continuation of ``R(X, lam) = 0`` from `start` until `stop` is passed.

    The branch ends where it leaves the interval between `start` and `stop` (past `stop`,
    or back past `start` after a fold). `R(X, lam, jac=True)` returns the residual and,
    with `jac`, its Jacobian in X; the
    derivative in lam is taken by central differences. Tangent predictor, Newton corrector
    on the arc-length-augmented system, step control by corrector iterations and by the
    turning of the tangent, so folds are turned around. Returns the points ``[X, lam]`` as
    rows.

    With `tangent` (a unit vector ``[dX, dlam]``) the branch leaves ``(X, start)`` along it,
    as at a branch point, instead of starting with Newton there and the tangent toward
    `stop`; it is followed while its parameter stays within the range of `start` and `stop`
    widened by half its width. `until(X, lam)` returning True ends it early.
    """
    start, stop = float(start), float(stop)
    if start == stop:
        raise GearParameterError("stop", stop, "a value other than `start`")
    lo, hi = min(start, stop), max(start, stop)
    max_step = max_step if max_step is not None else 5 * step
    direction = 1.0 if stop > start else -1.0  # the first tangent points toward `stop`

    def R_lam(X, lam):
        d = 1e-7 * max(1.0, abs(lam))
        return (R(X, lam + d, False) - R(X, lam - d, False)) / (2 * d)

    if tangent is None:
        X, ok, _ = _newton(lambda Y: R(Y, start), X, tol, 60)
        if not ok:
            raise RuntimeError(f"harmonic balance found no solution at {name} = {start:g} to "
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
    while len(pts) < max_points:
        pred = y + ds * tan
        yc, ok, it = _corrector(R, R_lam, pred, tan, tol)
        if not ok:
            ds *= 0.5
            if ds < min_step:
                break
            continue
        J, Rl = R(yc[:-1], yc[-1])[1], R_lam(yc[:-1], yc[-1])
        new_tan = _tangent(J, Rl, tan)
        if new_tan @ tan < 0.98 and ds > min_step:  # turned more than ~11 degrees: refine
            ds *= 0.5
            continue
        y, tan = yc, new_tan
        pts.append(y.copy())
        if progress and len(pts) % 50 == 0:
            print(f"  {len(pts)} points, {name} = {y[-1]:.5g}", flush=True)
        ds = min(ds * (1.5 if it <= 3 else 1.0 if it <= 6 else 0.7), max_step)
        if until is not None and until(y[:-1], y[-1]):
            break
        if tangent is None and not lo - 1e-12 <= y[-1] <= hi + 1e-12:
            break  # the branch left the window: past `stop`, or turned back past `start`
        if not lo - 0.5 * (hi - lo) <= y[-1] <= hi + 0.5 * (hi - lo):
            break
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
    y = pred.copy()
    n = len(y) - 1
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
        y = y + dy
        if np.linalg.norm(dy) <= tol * (1 + np.linalg.norm(y)):
            return y, True, it
        if not np.all(np.isfinite(y)):
            return y, False, it
    return y, False, max_iter


def _make_branch(p, name, nu, H, basis, Y, stability, steps_per_period, wall):
    values, C = Y[:, -1], Y[:, :-1]
    meas = np.array([_measures(p.with_value(name, lam), X, basis, nu) for X, lam in zip(C, values)])
    pp, rms, mean, umin, umax, dyn = meas.T
    mu = np.full((len(values), 2), np.nan + 0j)
    if stability:
        for i, (X, lam) in enumerate(zip(C, values)):
            q = p.with_value(name, lam)
            u0 = X[0] + np.sum(X[1::2])
            du0 = (q.Omega / nu) * np.sum(np.arange(1, H + 1) * X[2::2])
            mu[i] = floquet_multipliers(q, (u0, du0), nu, steps_per_period)
    stable = np.max(np.abs(mu), axis=1) < 1.0
    b = p.b if name != "b" else values
    loss = umin < b
    back = umin < -np.asarray(b)
    special = special_points(values, Y, pp, mu if stability else None, umin, b)
    return Branch(name, p, nu, H, values, C, pp, rms, mean, umin, umax, dyn, loss, back, mu,
                  stable, special, wall, samples=basis.N)  # fmt: skip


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
    special = _merge_folds(special, values)
    if mu is not None:
        amax = np.max(np.abs(mu), axis=1) - 1.0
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

