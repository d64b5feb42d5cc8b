"""Standalone solver of the dimensionless gear-pair oscillator, Eq. 13/14.

Two methods:

``"rk4"``
    Classical fixed-step fourth-order Runge-Kutta with an integer number of steps
    per mesh period (the paper's method), compiled and vectorised over batches of
    parameter sets (:func:`simulate_batch`).
``"adaptive"``
    A high-accuracy reference: SciPy's DOP853 at tight tolerance, restarted at
    every crossing ``u = +-b`` located by event detection, each contact region
    integrated with its own smooth branch of Eq. 14, so no step straddles a kink.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from . import stats as _stats
from ..jit import kernel
from .backlash import contact_region, dead_zone, dead_zone_branch, dead_zone_slope
from ..errors import DivergenceError, GearParameterError
from ..errors import check_count as _count
from ..deprecation import positional_for_now
from .excitation import error_forcing_harmonics, fourier_series
from .mesh import make_net_load, mesh_force_expression
from .params import DimensionlessParams, GearPairParams
from ..results import Result

METHODS = ("rk4", "adaptive")


def as_dimensionless(params, name="params"):
    """(DimensionlessParams, GearPairParams or None) of a parameter set of either kind."""
    if isinstance(params, DimensionlessParams):
        return params, None
    if isinstance(params, GearPairParams):
        return params.dimensionless(), params
    raise GearParameterError(
        name, params, "a gearmbs.DimensionlessParams or gearmbs.GearPairParams"
    )


def stiffness(p, tau):
    """Dimensionless mesh stiffness ``1 + sum k_n cos(n Omega tau + phi_n)`` (Eq. 13, 17)."""
    return fourier_series(p.Omega * np.asarray(tau), p.stiffness, 1.0)


def forcing(p, tau):
    """Right-hand side of Eq. 13, ``F0 + Omega^2 sum j^2 e_j cos(j Omega tau + theta_j)``."""
    return fourier_series(
        p.Omega * np.asarray(tau), error_forcing_harmonics(p.error, p.Omega), p.F0
    )


def static_deflection(p):
    """Static deflection u solving ``f(u) = F0`` at mean stiffness: ``F0 + sign(F0) b``.

    The paper starts its integration from this state (section "Numerical calculation").
    """
    return p.F0 + math.copysign(p.b, p.F0) if p.F0 != 0 else 0.0


def excitation_tables(p, steps_per_period):
    """k(tau), the right-hand side of Eq. 13 and e(tau) at the 2N RK4 stage phases.

    Entry m is at phase ``Omega tau = pi m / N`` (step starts and midpoints); e is the
    dimensionless error without its mean (which shifts x but not the dynamics).
    """
    phase = np.pi * np.arange(2 * steps_per_period) / steps_per_period
    k = fourier_series(phase, p.stiffness, 1.0)
    g = fourier_series(phase, error_forcing_harmonics(p.error, p.Omega), p.F0)
    e = fourier_series(phase, p.error, 0.0)
    return k, g, e


def physical_bound(p):
    """Largest |u| a gear response can take: 1e6 times ``1 + |F0| + b + sum e_j``.

    With l = 1 um that is metres of mesh deflection; a trajectory past it is growing
    without bound (a parametric instability, or a parameter set outside the physical
    range), and the solvers report it instead of integrating towards overflow.
    """
    return 1e6 * (1.0 + abs(p.F0) + p.b + sum(a for a, _ in p.error))


def excitation_tables_batch(plist, steps_per_period):
    """:func:`excitation_tables` for many parameter sets at once, to the bit the same.

    Members with equal stiffness or error harmonics share one evaluation of their series;
    the forcing of Eq. 13 (whose amplitudes scale with Omega^2) shares the cosines of equal
    harmonic phases (:func:`fourier_series` with a cache).
    """
    N = steps_per_period
    B = len(plist)
    phase = np.pi * np.arange(2 * N) / N
    ktab = np.empty((B, 2 * N))
    gtab = np.empty((B, 2 * N))
    etab = np.empty((B, 2 * N))
    k_cache, e_cache, cos_cache = {}, {}, {}
    for i, p in enumerate(plist):
        if p.stiffness not in k_cache:
            k_cache[p.stiffness] = fourier_series(phase, p.stiffness, 1.0)
        ktab[i] = k_cache[p.stiffness]
        if p.error not in e_cache:
            e_cache[p.error] = fourier_series(phase, p.error, 0.0)
        etab[i] = e_cache[p.error]
        gtab[i] = fourier_series(phase, error_forcing_harmonics(p.error, p.Omega), p.F0,
                                 cache=cos_cache)  # fmt: skip
    return ktab, gtab, etab


@dataclass
class BatchResult(Result):
    """Per-set summaries of a batched RK4 run (no step-by-step history).

    Attributes
    ----------
    params : list of DimensionlessParams
    poincare_u, poincare_du : ndarray, shape (B, periods + 1)
        Stroboscopic samples at ``tau = (transient + k) 2 pi / Omega``, k = 0..periods.
    final_u, final_du : ndarray, shape (B,)
        State at the end of the run (to continue from).
    u_min, u_max, u_mean, u_rms : ndarray
        Over the recorded window (every step).
    x_min, x_max, x_mean : ndarray
        The dynamic transmission error ``x = u + e`` (dimensionless, Eq. 2; without the
        mean error e_m), over the recorded window. See also :attr:`x_std`.
    force_max, force_min : ndarray
        Extremes of the dimensionless mesh force ``k(tau) f(u) + 2 zeta u'``; the dynamic
        factor is ``force_max / F0``.
    separations, backside_impacts : ndarray of int
        Entries into the gap ``|u| < b`` and onto the back (unloaded) flank: ``u < -b``
        for a mean load F0 >= 0, ``u > b`` for F0 < 0 (labels follow the loaded flank).
    gap_fraction, backside_fraction : ndarray
        Fraction of recorded steps spent in the gap and on the back flank.
    lyapunov : ndarray or None
        Largest Lyapunov exponent per unit tau (``tangent=True`` only).
    diverged : ndarray of bool
        Sets whose response left the physical range (``on_divergence="mark"``); their
        statistics and sections are NaN.
    divergence_tau : ndarray
        Where a set diverged: tau of the first mesh-period start past the bound (NaN
        for the others).
    """

    params: list
    periods: int
    transient: int
    steps_per_period: int
    poincare_u: np.ndarray
    poincare_du: np.ndarray
    final_u: np.ndarray
    final_du: np.ndarray
    u_min: np.ndarray
    u_max: np.ndarray
    u_mean: np.ndarray
    u_rms: np.ndarray
    x_min: np.ndarray
    x_max: np.ndarray
    x_mean: np.ndarray
    x_msq: np.ndarray
    force_max: np.ndarray
    force_min: np.ndarray
    separations: np.ndarray
    backside_impacts: np.ndarray
    gap_fraction: np.ndarray
    backside_fraction: np.ndarray
    lyapunov: np.ndarray = None
    trajectory_u: np.ndarray = field(default=None, repr=False)
    trajectory_du: np.ndarray = field(default=None, repr=False)
    diverged: np.ndarray = None
    divergence_tau: np.ndarray = None

    def __len__(self):
        return len(self.params)

    @property
    def peak_to_peak(self):
        """Peak-to-peak of u over the recorded window."""
        return self.u_max - self.u_min

    @property
    def u_std(self):
        """RMS of u about its mean."""
        return np.sqrt(np.maximum(self.u_rms**2 - self.u_mean**2, 0.0))

    @property
    def x_std(self):
        """RMS of the dynamic transmission error about its mean."""
        return np.sqrt(np.maximum(self.x_msq - self.x_mean**2, 0.0))

    @property
    def x_peak_to_peak(self):
        """Peak-to-peak of the dynamic transmission error."""
        return self.x_max - self.x_min

    @property
    def dynamic_factor(self):
        """Peak mesh force over the static force ``F0``; NaN where ``F0 = 0`` (no static load)."""
        return dynamic_factor(self.force_max, np.array([p.F0 for p in self.params]))


def dynamic_factor(force_max, F0):
    """Peak over static mesh force; NaN (by definition, not by failure) where ``F0 = 0``."""
    F0 = np.asarray(F0, dtype=float)
    safe = np.where(F0 != 0, F0, 1.0)
    return np.where(F0 != 0, np.asarray(force_max) / safe, np.nan)


@positional_for_now("periods", "transient", "steps_per_period", "initial_state", "tangent",
                    "record", "progress", "lanes", "on_divergence")
def simulate_batch(
    params,
    *,
    periods=100,
    transient=300,
    steps_per_period=256,
    initial_state=None,
    tangent=False,
    record=False,
    progress=False,
    lanes=None,
    on_divergence="raise",
):
    """Integrate many parameter sets of Eq. 13 with fixed-step RK4, in parallel.

    Parameters
    ----------
    params : sequence of DimensionlessParams or GearPairParams
        One trajectory per entry.
    periods : int
        Mesh periods recorded after the transient.
    transient : int
        Mesh periods integrated and discarded first (the paper discards "hundreds").
    steps_per_period : int
        RK4 steps per mesh period ``2 pi / Omega``.
    initial_state : None, (u0, du0), or array of shape (B, 2)
        Default: the static deflection with zero velocity (:func:`static_deflection`).
    tangent : bool
        Also integrate the variational equation and return the largest Lyapunov
        exponent (per unit tau), averaged over the recorded periods.
    record : bool
        Keep the full recorded trajectories (memory ``B * periods * steps_per_period``).
    progress : bool
        Show a tqdm progress bar over chunks of the batch.
    lanes : int, optional
        Trajectories integrated side by side by each core (default
        ``gearmbs._kernel.LANES``, or the batch size if smaller). Any value gives the same
        results to the bit; 1 integrates one trajectory at a time.
    on_divergence : {"raise", "mark"}
        What to do when a set's response leaves the physical range (non-finite, or
        ``|u|`` above :func:`physical_bound`, looked for once per mesh period): raise
        :class:`DivergenceError`, or mark it in ``diverged`` (NaN statistics) and carry
        on with the others (sweeps).

    Returns
    -------
    BatchResult

    Raises
    ------
    DivergenceError
        If any trajectory becomes non-finite (names the set and tau).
    """
    plist, periods, transient, N, state = _batch_inputs(params, periods, transient,
                                                        steps_per_period, initial_state)  # fmt: skip
    if on_divergence not in ("raise", "mark"):
        raise GearParameterError("on_divergence", on_divergence, "'raise' or 'mark'")
    B = len(plist)
    h = np.array([p.period / N for p in plist])
    n_skip, n_rec = transient * N, periods * N
    u0 = state[:, 0].copy()
    du0 = state[:, 1].copy()
    traj_shape = (B, n_rec + 1) if record else (B, 0)
    outs = (np.empty(traj_shape), np.empty(traj_shape), np.empty((B, periods + 1)),
            np.empty((B, periods + 1)), np.empty((B, _stats.N_STATS)),
            np.full(B, -1, dtype=np.int64))  # fmt: skip
    ubound = np.array([physical_bound(p) for p in plist])
    _run_kernel(plist, u0, du0, h, outs, ubound, n_skip, n_rec, N, tangent, progress, lanes)
    traj_u, traj_du, poinc_u, poinc_du, stats, fail = outs
    bad = np.flatnonzero(fail >= 0)
    if bad.size and on_divergence == "raise":
        i = int(bad[0])
        raise DivergenceError(
            plist[i],
            float(fail[i] * h[i]),
            hint=(f"{bad.size} of {B} sets diverged; the first is set {i}; |u| passed "
                  f"{ubound[i]:.3g} (1e6 times the size of its load, backlash and error: "
                  "outside any physical range) or became non-finite"),
        )  # fmt: skip
    diverged = fail >= 0
    if diverged.any():
        for arr in (stats, poinc_u, poinc_du):
            arr[diverged] = np.nan
        if record:
            traj_u[diverged] = np.nan
            traj_du[diverged] = np.nan
    return _batch_result(plist, periods, transient, N, h, u0, du0, outs, diverged, tangent,
                         record)  # fmt: skip


def _batch_inputs(params, periods, transient, steps_per_period, initial_state):
    """Checked inputs of :func:`simulate_batch`: the sets, counts and initial states."""
    if isinstance(params, (DimensionlessParams, GearPairParams)):
        raise GearParameterError(
            "params", params, "a sequence of parameter sets (use simulate for one)"
        )
    plist = [as_dimensionless(p, f"params[{i}]")[0] for i, p in enumerate(params)]
    if not plist:
        raise GearParameterError("params", params, "at least one parameter set")
    periods = _count("periods", periods, 1)
    transient = _count("transient", transient, 0)
    N = _count("steps_per_period", steps_per_period, 4)
    B = len(plist)
    state = np.empty((B, 2))
    if initial_state is None:
        state[:, 0] = [static_deflection(p) for p in plist]
        state[:, 1] = 0.0
    else:
        arr = np.asarray(initial_state, dtype=float)
        if arr.shape not in ((2,), (B, 2)) or not np.all(np.isfinite(arr)):
            raise GearParameterError(
                "initial_state", initial_state, f"finite (u0, du0) or an array of shape ({B}, 2)"
            )
        state[:] = arr
    return plist, periods, transient, N, state


def _run_kernel(plist, u0, du0, h, outs, ubound, n_skip, n_rec, N, tangent, progress, lanes):
    """Integrate the batch with the compiled kernel, writing into `outs` (and u0, du0)."""
    B = len(plist)
    zeta = np.array([p.zeta for p in plist])
    b = np.array([p.b for p in plist])
    ktab, gtab, etab = excitation_tables_batch(plist, N)
    # contiguous chunks: the kernel writes into views of the output arrays
    n_chunks = min(B, 20) if progress and B > 1 else 1
    bar = None
    if n_chunks > 1:
        from tqdm.auto import tqdm

        bar = tqdm(total=B, desc="gearmbs rk4", unit="set")
    # the loaded flank: u > b for a positive mean load, u < -b for a negative one
    side = np.array([1 if p.F0 >= 0 else -1 for p in plist], dtype=np.int64)
    gapd = np.array([1.0 if p.gap_damping else 0.0 for p in plist])
    K = kernel("pair")
    if lanes is None:
        lanes = min(K.LANES, B)
    elif isinstance(lanes, bool) or int(lanes) != lanes or lanes < 1:
        raise GearParameterError("lanes", lanes, "a positive integer")
    ins = (u0, du0, zeta, b, h, ktab, gtab, etab)
    # a group of lanes shares one damper law: a batch mixing both runs as two (copies in
    # and out); the usual uniform batch is integrated in place
    uniform = bool(np.all(gapd == gapd[0]))
    parts = [None] if uniform else [np.flatnonzero(gapd == 1.0), np.flatnonzero(gapd == 0.0)]
    for sel in parts:
        if sel is not None and sel.size == 0:
            continue
        arrays = [x if sel is None else x[sel] for x in ins + outs + (ubound, side, gapd)]
        n_sel = B if sel is None else sel.size
        part_edges = np.linspace(0, n_sel, min(n_chunks, n_sel) + 1).round().astype(int)
        for lo, hi in zip(part_edges[:-1], part_edges[1:]):
            a = [x[lo:hi] for x in arrays]
            K.rk4_batch(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], n_skip, n_rec, N,
                        tangent, a[8], a[9], a[10], a[11], a[12], a[13], a[14], a[15], a[16],
                        int(lanes))  # fmt: skip
            if bar is not None:
                bar.update(hi - lo)
        if sel is not None:
            for full, part in zip((u0, du0) + outs, arrays[:2] + arrays[8:14]):
                full[sel] = part
    if bar is not None:
        bar.close()


def _batch_result(plist, periods, transient, N, h, u0, du0, outs, diverged, tangent, record):
    """The :class:`BatchResult` of the kernel's outputs (statistics per recorded sample)."""
    traj_u, traj_du, poinc_u, poinc_du, stats, fail = outs
    n = periods * N + 1
    K = _stats
    return BatchResult(
        params=plist,
        periods=periods,
        transient=transient,
        steps_per_period=N,
        poincare_u=poinc_u,
        poincare_du=poinc_du,
        final_u=u0,
        final_du=du0,
        u_min=stats[:, K.STAT_UMIN],
        u_max=stats[:, K.STAT_UMAX],
        u_mean=stats[:, K.STAT_USUM] / n,
        u_rms=np.sqrt(stats[:, K.STAT_USQ] / n),
        x_min=stats[:, K.STAT_XMIN],
        x_max=stats[:, K.STAT_XMAX],
        x_mean=stats[:, K.STAT_XSUM] / n,
        x_msq=stats[:, K.STAT_XSQ] / n,
        force_max=stats[:, K.STAT_FMAX],
        force_min=stats[:, K.STAT_FMIN],
        # -1 marks a diverged set
        separations=np.where(diverged, -1, np.nan_to_num(stats[:, K.STAT_SEPARATIONS])).astype(int),
        backside_impacts=np.where(diverged, -1, np.nan_to_num(stats[:, K.STAT_BACKSIDE])).astype(int),
        gap_fraction=stats[:, K.STAT_GAPSTEPS] / n,
        backside_fraction=stats[:, K.STAT_BACKSTEPS] / n,
        lyapunov=stats[:, K.STAT_LOGSUM] / (periods * N * h) if tangent else None,
        trajectory_u=traj_u if record else None,
        trajectory_du=traj_du if record else None,
        diverged=diverged,
        divergence_tau=np.where(diverged, fail * h, np.nan),
    )


@dataclass
class SDOFResult(Result):
    """Time history of one run of Eq. 13, after the transient.

    Attributes
    ----------
    params : DimensionlessParams
    tau, u, du : ndarray
        Dimensionless time, deflection ``u = q / l`` and velocity ``du/dtau``.
    physical : GearPairParams or None
        Set when the run came from physical parameters; enables ``t``, ``q``, ``x``,
        ``mesh_force``.
    method, transient, periods, steps_per_period
        How the run was made.
    summary : BatchResult or None
        The kernel's per-run statistics (rk4 only).
    """

    params: DimensionlessParams
    tau: np.ndarray
    u: np.ndarray
    du: np.ndarray
    method: str
    transient: int
    periods: int
    steps_per_period: int
    physical: GearPairParams = None
    summary: BatchResult = field(default=None, repr=False)

    def poincare(self):
        """Stroboscopic samples ``(u, du)`` at ``tau = (transient + k) 2 pi / Omega``."""
        N = self.steps_per_period
        return self.u[::N].copy(), self.du[::N].copy()

    @property
    def k(self):
        """Dimensionless mesh stiffness along the run."""
        return stiffness(self.params, self.tau)

    @property
    def force(self):
        """Dimensionless mesh force ``k(tau) f(u) + 2 zeta u'`` (units of ``k_m l``)."""
        p = self.params
        return mesh_force_expression(self.tau, self.u, self.du, 1.0, 2 * p.zeta, p.b, p.Omega,
                                     p.stiffness, 0.0, (), np.cos, dead_zone,
                                     contact=None if p.gap_damping else dead_zone_slope)  # fmt: skip

    @property
    def region(self):
        """Contact region per sample: +1 drive flank, 0 gap, -1 back flank."""
        return contact_region(self.u, self.params.b)

    def _phys(self):
        if self.physical is None:
            raise AttributeError(
                "physical quantities need a run started from gearmbs.GearPairParams"
            )
        return self.physical

    @property
    def t(self):
        """Time (s), ``tau / omega_0``."""
        return self.tau / self._phys().omega0

    @property
    def q(self):
        """Relative transmission error ``q = x - e`` (m)."""
        return self.u * self._phys().l

    @property
    def e(self):
        """Static transmission error e(t) (m), Eq. 8."""
        ph = self._phys()
        return fourier_series(ph.omega_e * self.t, ph.error, ph.error_mean)

    @property
    def x(self):
        """Dynamic transmission error ``x = q + e`` (m), Eq. 2."""
        return self.q + self.e

    @property
    def mesh_force(self):
        """Mesh force ``k(t) f(q) + c q'`` (N)."""
        ph = self._phys()
        return self.force * ph.km * ph.l

    def to_npz(self, path):
        """Save the history and parameters to a NumPy ``.npz`` file."""
        from ..io import save_npz

        data = {"tau": self.tau, "u": self.u, "du": self.du}
        if self.physical is not None:
            data.update(t=self.t, q=self.q, x=self.x, mesh_force=self.mesh_force)
        return save_npz(
            path,
            data,
            params=self.params,
            physical=self.physical,
            method=self.method,
            transient=self.transient,
            steps_per_period=self.steps_per_period,
        )

    def plot(self, kind="overview", **kwargs):
        """Plot the run (see :func:`gearmbs.plotting.plot_result`); returns the figure."""
        from ..plotting import plot_result

        return plot_result(self, kind=kind, **kwargs)


@positional_for_now("periods", "transient", "steps_per_period", "method", "initial_state",
                    "rtol", "atol")
def simulate(
    params,
    *,
    periods=100,
    transient=300,
    steps_per_period=256,
    method="rk4",
    initial_state=None,
    rtol=1e-11,
    atol=1e-12,
):
    """Integrate Eq. 13 for one parameter set and return the recorded history.

    Parameters
    ----------
    params : DimensionlessParams or GearPairParams
        Physical parameters are converted with :meth:`GearPairParams.dimensionless`
        and the result offers ``t``, ``q``, ``x`` and ``mesh_force`` too.
    periods : int
        Mesh periods recorded after the transient.
    transient : int
        Mesh periods integrated and discarded first.
    steps_per_period : int
        RK4 steps per mesh period; for ``"adaptive"`` the output sampling.
    method : {"rk4", "adaptive"}
        See the module docstring.
    initial_state : (u0, du0), optional
        Default: static deflection, zero velocity.
    rtol, atol : float
        Tolerances of the adaptive method (absolute in units of l).

    Returns
    -------
    SDOFResult

    Examples
    --------
    >>> import gearmbs as gm
    >>> p = gm.DimensionlessParams(zeta=0.05, Omega=0.85, F0=0.1, b=1.0,
    ...                            stiffness=[(0.2, 0.0)], error=[(0.2, 0.0)])
    >>> r = gm.simulate(p, periods=10, transient=50, steps_per_period=64)
    >>> r.u.shape
    (641,)
    """
    p, phys = as_dimensionless(params)
    if method not in METHODS:
        raise GearParameterError("method", method, f"one of {METHODS}")
    if method == "rk4":
        s = simulate_batch(
            [p],
            periods=periods,
            transient=transient,
            steps_per_period=steps_per_period,
            initial_state=None if initial_state is None else [initial_state],
            record=True,
        )
        N = s.steps_per_period
        tau = (transient * N + np.arange(periods * N + 1)) * (p.period / N)
        return SDOFResult(
            p,
            tau,
            s.trajectory_u[0],
            s.trajectory_du[0],
            method,
            transient,
            periods,
            N,
            physical=phys,
            summary=s,
        )
    periods = _count("periods", periods, 1)
    transient = _count("transient", transient, 0)
    N = _count("steps_per_period", steps_per_period, 4)
    tau, u, du = _adaptive(p, periods, transient, N, initial_state, rtol, atol)
    return SDOFResult(p, tau, u, du, method, transient, periods, N, physical=phys)


def _adaptive(p, periods, transient, N, initial_state, rtol, atol):
    if initial_state is None:
        y = np.array([static_deflection(p), 0.0])
    else:
        y = np.asarray(initial_state, dtype=float)
        if y.shape != (2,) or not np.all(np.isfinite(y)):
            raise GearParameterError("initial_state", initial_state, "finite (u0, du0)")
    h = p.period / N
    tau_out = (transient * N + np.arange(periods * N + 1)) * h
    tau_end = tau_out[-1]
    forcing_h = error_forcing_harmonics(p.error, p.Omega)
    two_zeta, b, Om = 2.0 * p.zeta, p.b, p.Omega

    # the one mesh force on the smooth branch of each region; without gap damping the
    # damper acts on the contact branches only
    branch_load = {r: make_net_load(lambda x, bb, r=r: dead_zone_branch(x, bb, r),
                                    None if p.gap_damping else (lambda x, bb, r=r: abs(r)))
                   for r in (-1, 0, 1)}  # fmt: skip

    def rhs(tau, y, region):
        ph = Om * tau
        k = fourier_series(ph, p.stiffness, 1.0, math.cos)
        g = fourier_series(ph, forcing_h, p.F0, math.cos)
        return [y[1], branch_load[region](g, k, y[0], y[1], two_zeta, b)]

    def boundary(level, direction):
        def ev(tau, y, region):
            return y[0] - level

        ev.terminal = True
        ev.direction = direction
        return ev

    # (event, region entered) for each region; with b = 0 the gap is empty
    up_b, down_b = boundary(b, 1.0), boundary(b, -1.0)
    up_mb, down_mb = boundary(-b, 1.0), boundary(-b, -1.0)
    below = 0 if b > 0 else -1
    above = 0 if b > 0 else 1
    transitions = {
        1: [(down_b, below, b)],
        0: [(up_b, 1, b), (down_mb, -1, -b)],
        -1: [(up_mb, above, -b)],
    }
    region = int(contact_region(y[0], b))
    if region == 0 and b == 0:
        region = 1 if y[1] >= 0 else -1
    tau = 0.0
    out_u = np.empty_like(tau_out)
    out_du = np.empty_like(tau_out)
    filled = 0
    max_step = h * N / 8
    while tau < tau_end:
        events = transitions[region]
        lo = np.searchsorted(tau_out, tau, side="left")
        from scipy.integrate import solve_ivp

        sol = solve_ivp(
            rhs,
            (tau, tau_end),
            y,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            events=[e for e, _, _ in events],
            args=(region,),
            dense_output=True,
            max_step=max_step,
        )
        if sol.status == -1:
            raise DivergenceError(p, tau, hint=f"solve_ivp: {sol.message}")
        t_stop = sol.t[-1]
        hi = np.searchsorted(tau_out, t_stop, side="right")
        if hi > lo:
            vals = sol.sol(tau_out[lo:hi])
            out_u[lo:hi], out_du[lo:hi] = vals
            filled = hi
        y = sol.y[:, -1].copy()
        if not np.all(np.isfinite(y)):
            raise DivergenceError(p, t_stop)
        if sol.status == 1:
            fired = next(i for i, te in enumerate(sol.t_events) if te.size)
            _, region, level = events[fired]
            y[0] = level  # restart exactly on the kink so the event cannot fire again
        tau = t_stop
    if filled < tau_out.size:
        raise DivergenceError(p, tau, hint="the adaptive integration stopped early")
    return tau_out, out_u, out_du
