"""Run-up and coast-down through the resonances, and the waterfall (order map) of a run.

A speed ramp: the gearbox's rigid rotation follows a reference angle ``Theta(t)`` whose
speed goes linearly from the first to the last speed. The speed controller (a spring-damper
to the reference, with the ramp's acceleration fed forward) acts on the rigid rotation
only, as a torque distributed over the rotors like their inertias: being M-orthogonal to
every elastic mode, it holds the mean speed without adding stiffness or damping to any of
them (an idealised test-rig drive; a controller on the input coordinate alone would damp
the mesh mode through the pinion). The load torque stays as configured. The meshes take
their phase from the driving gear's angle (``phase = "angle"``) or from the reference
(``"time"``), so the excitation frequency follows the actual speed, as in a test rig. The
linear structure (shafts, bearings, gyroscopics at the reference speed) comes from
:mod:`gearmbs.assembly`, the mesh force from the package's single formula
(:mod:`gearmbs.mesh`), integrated with fixed-step RK4.

The waterfall splits the recorded signals into windows, each at its mean speed, and
takes their amplitude spectra: the colour map over speed and frequency NVH engineers read
a run-up with; :meth:`Waterfall.order` tracks one order (its amplitude against speed).
"""

import math
from dataclasses import dataclass, field

import numpy as np

from ..pair.backlash import dead_zone, make_flank_contact
from ..errors import DivergenceError, GearParameterError
from ..pair.excitation import derivative_harmonics
from ..pair.mesh import make_contact_force, make_two_flank_forces, mesh_excitation
from ..deprecation import positional_for_now

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm

_one_flank = make_contact_force(dead_zone)
_two_flanks = make_two_flank_forces(make_flank_contact(max), lambda x: 1.0 if x >= 0 else 0.0)


@dataclass
class RunUp:
    """Recorded run-up (or coast-down).

    Attributes
    ----------
    t : ndarray
        Time (s).
    speed : ndarray
        Reference input speed (rad/s); :attr:`rpm` in rpm.
    input_speed : ndarray
        Actual input rotor speed (rad/s).
    delta, mesh_force : ndarray
        (meshes, samples): mesh deflection (the DTE, m) and mesh force (N).
    bearing_forces : dict
        {bearing: (samples, 2)} force the journal puts on the housing (N).
    """

    config: object
    t: np.ndarray
    speed: np.ndarray
    input_speed: np.ndarray
    delta: np.ndarray
    mesh_force: np.ndarray
    bearing_forces: dict
    h: float
    direction: str
    wall_time: float = float("nan")

    @property
    def rpm(self):
        return self.speed / RPM

    @positional_for_now("quantities")
    def waterfall(self, window=None, overlap=0.5, *, quantities=None):
        """The order map of the run (:func:`waterfall`)."""
        return waterfall(self, window=window, overlap=overlap, quantities=quantities)


@positional_for_now("steps_per_period", "record_every", "controller_frequency")
def run_up(config, start_rpm, stop_rpm, duration, *, steps_per_period=32, record_every=1,
           controller_frequency=None):  # fmt: skip
    """Integrate a linear speed ramp of the input from `start_rpm` to `stop_rpm`.

    Parameters
    ----------
    config : dict or GearboxConfig
    start_rpm, stop_rpm : float
        Input speeds (rpm) at the start and end; ``stop < start`` is a coast-down.
    duration : float
        Ramp time (s). A slow ramp (many damping time constants ``1 / (zeta omega)`` per
        resonance bandwidth) approaches the steady response.
    steps_per_period : int
        RK4 steps per period of the first mesh at the top speed (the step is also kept
        below the explicit RK4 limit of the stiffest mode).
    record_every : int
        Keep every n-th step.
    controller_frequency : float, optional
        Natural frequency (rad/s) of the rigid rotation held by the speed controller
        (critically damped); default a tenth of the lowest natural frequency.

    Returns
    -------
    RunUp
    """
    import time

    from .assembly import assemble
    from .description import GearboxConfig
    from .solver import initial_state, max_frequency

    cfg = GearboxConfig.from_dict(config)
    for name, v in (("start_rpm", start_rpm), ("stop_rpm", stop_rpm), ("duration", duration)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise GearParameterError(name, v, "a positive number")
    if start_rpm == stop_rpm:
        raise GearParameterError("stop_rpm", stop_rpm, "a speed other than start_rpm")
    for name, v, lo in (("steps_per_period", steps_per_period, 8),
                        ("record_every", record_every, 1)):  # fmt: skip
        if isinstance(v, bool) or int(v) != v or v < lo:
            raise GearParameterError(name, v, f"an integer >= {lo}")
    if not cfg.meshes:
        raise GearParameterError("config.meshes", [], "at least one mesh")
    if any(b.clearance > 0 for b in cfg.bearings):
        loose = [b.name for b in cfg.bearings if b.clearance > 0]
        raise GearParameterError("bearings.clearance", loose,
                                 "no bearing clearance in a run-up (not modelled here yet)")
    a = assemble(cfg)
    free = a.free
    pos = {g: k for k, g in enumerate(free)}
    w0, w1 = start_rpm * RPM, stop_rpm * RPM
    T = float(duration)
    alpha = (w1 - w0) / T
    m0 = cfg.meshes[0]
    z0 = cfg.gear(m0.driving).teeth * abs(cfg.speed_ratio(cfg.rotor(m0.driving)))
    h = min(2 * math.pi / (z0 * max(w0, w1)) / steps_per_period, 2.0 / max_frequency(a))
    n_steps = int(math.ceil(T / h))
    h = T / n_steps
    # linear part without the meshes; gyroscopics per unit input speed
    Klin, Clin = a.K.copy(), a.C.copy()
    for mv in a.meshes:
        Klin -= mv.km * np.outer(mv.v, mv.v)
        Clin -= mv.c * np.outer(mv.v, mv.v)
    Mr = a.reduced(a.M)
    Minv = np.linalg.inv(Mr)
    AK, AC, AG = Minv @ a.reduced(Klin), Minv @ a.reduced(Clin), Minv @ a.reduced(a.gyroscopic(1.0))
    # speed controller on the rigid rotation r (every rotor at its signed ratio, so the
    # rigid angle r^T M q / r^T M r runs forward): it adds r * u to the accelerations
    r = np.zeros(a.n)
    for nd in a.nodes:
        r[6 * nd.index + 5] = cfg.speed_ratio(nd.rotor)
    rr = r[free]
    Mrr = Mr @ rr
    I_eq = float(rr @ Mrr)
    if controller_frequency is None:
        from .assembly import modes

        controller_frequency = 0.1 * float(modes(a).omega[0])
    kc, cc = controller_frequency**2, 2 * controller_frequency  # per unit inertia
    s_in = cfg.sense(cfg.input_rotor)
    k_in = pos[a.input_dof]
    Mf = Minv @ np.asarray(a.f)[free]
    V = np.array([mv.v[free] for mv in a.meshes])
    Vc = np.array([mv.vc[free] for mv in a.meshes])
    MV, MVc = V @ Minv.T, Vc @ Minv.T
    meshes = list(cfg.meshes)
    phase_k = [pos[mv.phase_dof] for mv in a.meshes]
    qf, vf = initial_state(a, w0, preload=True)
    q, v = qf[free].copy(), vf[free].copy()
    theta0 = float(Mrr @ q) / I_eq
    ref0 = [q[k] for k in phase_k]
    slopes = [derivative_harmonics(m.error, 1.0) for m in meshes]
    ratio = [mv.teeth * abs(cfg.speed_ratio(cfg.rotor(m.driving)))
             for mv, m in zip(a.meshes, meshes)]  # fmt: skip

    def forces(t, q, v):
        Om = w0 + alpha * t
        Th = w0 * t + 0.5 * alpha * t * t
        out = []
        for j, (m, mv) in enumerate(zip(meshes, a.meshes)):
            if m.phase == "angle":
                ph = mv.teeth * mv.phase_sign * (q[phase_k[j]] - ref0[j])
                rate = mv.teeth * mv.phase_sign * v[phase_k[j]]
            else:
                ph, rate = ratio[j] * Th, ratio[j] * Om
            k, e, e_t = mesh_excitation(ph, m.stiffness, m.stiffness_harmonics, m.error_mean,
                                        m.error, slopes[j], math.cos, rate)  # fmt: skip
            d, dd = V[j] @ q, V[j] @ v
            if m.flanks == "two":
                fd, fc = _two_flanks(k, e, e_t, d, dd, Vc[j] @ q, Vc[j] @ v, mv.c, m.backlash)
            else:
                fd, fc = _one_flank(k, e, e_t, d, dd, mv.c, m.backlash), 0.0
            out.append((fd, fc, d))
        ctrl = alpha + kc * (Th - (Mrr @ q / I_eq - theta0)) + cc * (Om - Mrr @ v / I_eq)
        return out, ctrl, Om

    def acc(t, q, v):
        fl, ctrl, Om = forces(t, q, v)
        a_ = Mf - AK @ q - AC @ v - Om * (AG @ v) + ctrl * rr
        for j, (fd, fc, _) in enumerate(fl):
            a_ -= fd * MV[j] + fc * MVc[j]
        return a_

    n_rec = n_steps // int(record_every) + 1
    nm = len(meshes)
    rec_t = np.empty(n_rec)
    rec_w = np.empty(n_rec)
    rec_d = np.empty((nm, n_rec))
    rec_f = np.empty((nm, n_rec))
    brg = [(b, pos.get(6 * i), pos.get(6 * i + 1)) for b, i in a.bearings]
    rec_b = {b.name: np.empty((n_rec, 2)) for b, _, _ in brg}
    rec_win = np.empty(n_rec)

    def record(i, t, q, v):
        fl, _, Om = forces(t, q, v)
        rec_t[i], rec_w[i], rec_win[i] = t, Om, s_in * v[k_in]
        for j, (fd, fc, d) in enumerate(fl):
            rec_d[j, i], rec_f[j, i] = d, fd - fc
        for b, ix, iy in brg:
            u = np.array([q[ix] if ix is not None else 0.0, q[iy] if iy is not None else 0.0])
            ud = np.array([v[ix] if ix is not None else 0.0, v[iy] if iy is not None else 0.0])
            rec_b[b.name][i] = np.array(b.K) @ u + np.array(b.C) @ ud

    started = time.perf_counter()
    record(0, 0.0, q, v)
    k_rec = 1
    t = 0.0
    for step in range(1, n_steps + 1):
        k1v = acc(t, q, v)
        k1q = v
        k2q = v + 0.5 * h * k1v
        k2v = acc(t + 0.5 * h, q + 0.5 * h * k1q, k2q)
        k3q = v + 0.5 * h * k2v
        k3v = acc(t + 0.5 * h, q + 0.5 * h * k2q, k3q)
        k4q = v + h * k3v
        k4v = acc(t + h, q + h * k3q, k4q)
        q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        t = step * h
        if not np.all(np.isfinite(q)):
            raise DivergenceError(cfg, t, hint="the run-up state became non-finite")
        if step % record_every == 0 and k_rec < n_rec:
            record(k_rec, t, q, v)
            k_rec += 1
    sl = slice(0, k_rec)
    return RunUp(cfg, rec_t[sl], rec_w[sl], rec_win[sl], rec_d[:, sl], rec_f[:, sl],
                 {b: x[sl] for b, x in rec_b.items()}, h * record_every,
                 "run-up" if w1 > w0 else "coast-down", time.perf_counter() - started)  # fmt: skip


@dataclass
class Waterfall:
    """Amplitude spectra of a run in windows, each at its mean speed.

    Attributes
    ----------
    rpm : ndarray
        Mean input speed of each window (rpm).
    frequency_hz : ndarray
        Frequencies of the spectra (Hz).
    amplitude : dict
        {quantity: (windows, frequencies)} single-sided amplitudes (Hann window,
        amplitude-corrected): ``"dte"`` (um) and ``"mesh_force"`` (N) of the first mesh,
        ``"bearing <name>"`` (N, radial force magnitude).
    units : dict
        Unit of each quantity.
    resolution_rpm : float
        Speed change across one window (the ramp's resolution).
    """

    rpm: np.ndarray
    frequency_hz: np.ndarray
    amplitude: dict
    units: dict
    resolution_rpm: float
    direction: str = "run-up"
    meta: dict = field(default_factory=dict)

    def order(self, factor, quantity="dte"):
        """Amplitude of the order ``f = factor * speed`` against speed (order tracking).

        The order's frequency sweeps across bins within a window; its amplitude is taken
        from the energy in the band it crosses (plus two bins of Hann leakage either
        side), ``A = sqrt(4 sum |X_k|^2 / (n sum w^2))`` by Parseval, so a chirp is not
        under-read as a single bin would.
        """
        A = self.amplitude[quantity]
        n = self.meta["window"]
        w = np.hanning(n)
        scale = 2.0 / w.sum()
        df = self.frequency_hz[1] - self.frequency_hz[0]
        half = 0.5 * factor * self.resolution_rpm / 60.0 + 2.0 * df
        out = np.empty(self.rpm.size)
        for i, r in enumerate(self.rpm):
            sel = np.abs(self.frequency_hz - factor * r / 60.0) <= half
            X2 = np.sum((A[i, sel] / scale) ** 2)
            out[i] = math.sqrt(4.0 * X2 / (n * np.sum(w * w))) if np.any(sel) else np.nan
        return out

    @positional_for_now("critical", "title")
    def plot(self, quantity="dte", orders=(), *, critical=None, title=None):
        """Colour map with the order lines (:func:`gearmbs.plotting.plot_waterfall`)."""
        from ..plotting import plot_waterfall

        return plot_waterfall(self, quantity, orders=orders, critical=critical, title=title)


@positional_for_now("overlap", "quantities")
def waterfall(run, window=None, *, overlap=0.5, quantities=None):
    """Order map of a :class:`RunUp`.

    Parameters
    ----------
    window : int, optional
        Samples per window; default the power of two nearest to 64 periods of the first
        mesh frequency at the mean speed.
    overlap : float
        Fraction of a window shared with the next, in [0, 0.9].
    quantities : sequence of str, optional
        Default: the DTE and force of the first mesh and every bearing's radial force.
    """
    n = run.t.size
    if window is None:
        cfg = run.config
        m = cfg.meshes[0]
        z = cfg.gear(m.driving).teeth * abs(cfg.speed_ratio(cfg.rotor(m.driving)))
        period = 2 * math.pi / (z * np.mean(run.speed))
        window = 2 ** int(round(math.log2(64 * period / run.h)))
    window = int(window)
    if not 16 <= window <= n:
        raise GearParameterError("window", window, f"16 to {n} samples (the run's length)")
    if not 0.0 <= overlap <= 0.9:
        raise GearParameterError("overlap", overlap, "in [0, 0.9]")
    hop = max(1, int(window * (1 - overlap)))
    starts = np.arange(0, n - window + 1, hop)
    w = np.hanning(window)
    scale = 2.0 / w.sum()
    sig = {"dte": (run.delta[0] * 1e6, "um"), "mesh_force": (run.mesh_force[0], "N")}
    for b, F in run.bearing_forces.items():
        sig[f"bearing {b}"] = (np.hypot(F[:, 0], F[:, 1]), "N")
    if quantities is not None:
        unknown = [q for q in quantities if q not in sig]
        if unknown:
            raise GearParameterError("quantities", unknown[0], f"one of {sorted(sig)}")
        sig = {q: sig[q] for q in quantities}
    amp = {}
    for name, (x, _) in sig.items():
        rows = []
        for s0 in starts:
            seg = x[s0:s0 + window]
            rows.append(np.abs(np.fft.rfft((seg - seg.mean()) * w)) * scale)
        amp[name] = np.array(rows)
    rpm = np.array([run.rpm[s0:s0 + window].mean() for s0 in starts])
    res = float(abs(run.rpm[window - 1] - run.rpm[0]))
    return Waterfall(rpm, np.fft.rfftfreq(window, run.h), amp, {k: u for k, (_, u) in sig.items()},
                     res, run.direction, {"window": window, "overlap": overlap})  # fmt: skip
