"""Harmonic balance of a planetary stage: all 2N meshes at the one mesh frequency.

The lumped model of :mod:`gearmbs.planetary.lumped` in the carrier frame (carrier speed
W: ``M x'' + (C_b + W G) x' + (K_b - W^2 K_Omega) x + sum_k F_k V_k = f``) with each mesh's
force from the package's formula (:func:`gearmbs.mesh.make_contact_force`,
:func:`gearmbs.mesh.mesh_excitation`) at the time phase ``omega_m t - 2 pi s gamma_k``;
K_b, C_b hold the supports and pins only. The free rigid rotations are projected out
(``x = Z y``, as the modal solvers do). Unknowns: the real Fourier coefficients of y up to
harmonic H; alternating frequency-time with the analytic Jacobian; Newton. Stability from
the monodromy of the linearised system along the orbit (RK4 over one period). The same
model is integrated in time by :func:`lumped_time_response` for the comparison.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..pair.backlash import dead_zone, dead_zone_slope
from ..errors import GearParameterError
from ..pair.excitation import derivative_harmonics
from ..pair.mesh import make_contact_force, mesh_excitation
from .dynamics import StageForces, static_solution
from .lumped import (deflection_vectors, m_orthogonal_complement, mesh_damping, radii,
                     rigid_rotations, stage_matrices)  # fmt: skip
from ..deprecation import positional_for_now, renamed

_force = make_contact_force(dead_zone)


class StageSystem:
    """The carrier-frame nonlinear lumped stage at the nominal operating point."""

    def __init__(self, config):
        sf = config if isinstance(config, StageForces) else StageForces(config)
        st = sf.stage
        self.forces, self.stage = sf, st
        N = st.planets
        S = stage_matrices(st)
        Vs, Vr, Pr, Pt = deflection_vectors(st)
        V = np.vstack([Vs, Vr])
        km = np.array([st.sun_mesh.stiffness] * N + [st.ring_mesh.stiffness] * N)
        cm = np.repeat(mesh_damping(st), N)
        W = sf.speeds["carrier"]
        Kb = S.K - (km[:, None, None] * np.einsum("ki,kj->kij", V, V)).sum(0) - W**2 * S.K_Omega
        Cb = S.C - (cm[:, None, None] * np.einsum("ki,kj->kij", V, V)).sum(0) + W * S.G
        rc, rr, rs, rp = radii(st)
        f = np.zeros(S.n)
        f[8], f[5], f[2] = sf.torques[0] / rs, sf.torques[1] / rr, sf.torques[2] / rc
        E = sf.pin_errors
        f -= st.planet.bearing.kxx * (E[:, 1] @ Pr + E[:, 0] @ Pt)
        f[9::3] += st.planet.mass * W**2 * rc
        Z = m_orthogonal_complement(S.M, rigid_rotations(st))
        self.Z = Z
        self.M, self.K, self.C = (Z.T @ X @ Z for X in (S.M, Kb, Cb))
        self.f = Z.T @ f
        self.V = V @ Z
        self.km, self.cm = km, cm
        self.b = np.array([st.sun_mesh.backlash] * N + [st.ring_mesh.backlash] * N)
        self.meshes = [st.sun_mesh] * N + [st.ring_mesh] * N
        self.omega = sf.omega_m
        self.lag = 2.0 * np.pi * sf.sense * sf.gamma
        for ms in (st.sun_mesh, st.ring_mesh):
            if not ms.gap_damping:
                raise GearParameterError("gap_damping", False,
                                         "true for the stage's harmonic balance")  # fmt: skip
        self.n = Z.shape[1]

    def excitation(self, t):
        """(k, e, e_t) arrays (2N, len(t)) at times t (the one series per mesh)."""
        t = np.atleast_1d(t)
        out = np.zeros((3, len(self.meshes), len(t)))
        for k, ms in enumerate(self.meshes):
            ph = self.omega * t - self.lag[k]
            slope = derivative_harmonics(ms.error, self.omega)
            out[:, k] = mesh_excitation(ph, ms.stiffness, ms.stiffness_harmonics, ms.error_mean,
                                        ms.error, slope, np.cos)  # fmt: skip
        return out

    def mesh_forces(self, y, yd, exc):
        """Mesh forces (2N, samples) and their slopes dF/dd, dF/dd' for states (samples, n)."""
        d, dd = self.V @ y.T, self.V @ yd.T
        k, e, e_t = exc
        b, c = self.b[:, None], self.cm[:, None]
        F = _force(k, e, e_t, d, dd, c, b)
        return F, k * dead_zone_slope(d - e, b), np.broadcast_to(c, F.shape)



@dataclass
class StageOrbit:
    """A periodic orbit of the stage (mesh period) by harmonic balance.

    Attributes
    ----------
    coefficients : ndarray
        (2H + 1, n) real Fourier coefficients of the reduced coordinates y
        (mean, cos 1, sin 1, ...).
    omega : float
        Mesh frequency (rad/s).
    multipliers : ndarray
        Floquet multipliers (monodromy eigenvalues).
    residual : float
        Final relative residual.
    """

    system: StageSystem
    coefficients: np.ndarray
    omega: float
    multipliers: np.ndarray
    residual: float
    iterations: int

    @property
    def stable(self):
        return bool(np.all(np.abs(self.multipliers) < 1.0))

    def state(self, t):
        """(y, y') at times t (arrays (len(t), n))."""
        E, Ed = _basis(np.atleast_1d(t), self.coefficients.shape[0] // 2, self.omega)
        return E @ self.coefficients, Ed @ self.coefficients

    def mesh_force(self, t):
        """Mesh forces (2N, len(t)) along the orbit (N)."""
        y, yd = self.state(t)
        return self.system.mesh_forces(y, yd, self.system.excitation(np.atleast_1d(t)))[0]


def _basis(t, H, w):
    cols = [np.ones_like(t)]
    dcols = [np.zeros_like(t)]
    for h in range(1, H + 1):
        cols += [np.cos(h * w * t), np.sin(h * w * t)]
        dcols += [-h * w * np.sin(h * w * t), h * w * np.cos(h * w * t)]
    return np.column_stack(cols), np.column_stack(dcols)


@positional_for_now("samples", "tol", "max_iter", "initial")
@renamed(initial="initial_state")
def stage_orbit(config, harmonics=15, *, samples=None, tol=1e-10, max_iter=40, initial_state=None):
    """The mesh-periodic orbit of a stage by harmonic balance, with Floquet multipliers.

    Starts from the static solution; Newton on the Galerkin residual of the reduced
    equations with the analytic Jacobian of the mesh forces (dead zone slope times k(t),
    damping). Orbits that keep every mesh in contact converge in a few iterations; orbits
    with tooth separation need a continuation that stages do not have yet (the Newton
    iteration then fails with a clear error). Returns :class:`StageOrbit`.
    """
    sy = config if isinstance(config, StageSystem) else StageSystem(config)
    if sy.omega <= 0:
        raise GearParameterError("operation.input_speed", sy.forces.input_speed,
                                 "> 0 (the mesh frequency sets the period)")  # fmt: skip
    H = int(harmonics)
    S = int(samples or max(64, 8 * H))
    w = sy.omega
    T = 2 * math.pi / w
    t = np.arange(S) * T / S
    E, Ed = _basis(t, H, w)
    Edd = np.column_stack([np.zeros(S)] + sum(
        ([-(h * w) ** 2 * np.cos(h * w * t), -(h * w) ** 2 * np.sin(h * w * t)]
         for h in range(1, H + 1)), []))  # fmt: skip
    P = np.linalg.pinv(E)  # Galerkin projection on the samples
    exc = sy.excitation(t)
    n = sy.n
    Y = np.zeros((2 * H + 1, n))
    if initial_state is not None:  # coefficients of a neighbouring orbit (continuation)
        m = min(len(initial_state), len(Y))
        Y[:m] = np.asarray(initial_state)[:m]
    else:
        Y[0] = np.linalg.lstsq(sy.Z, static_solution(sy.forces).x, rcond=None)[0]
    scale = np.abs(sy.f).max() + np.abs(sy.K @ Y[0]).max()
    for it in range(1, max_iter + 1):
        y, yd, ydd = E @ Y, Ed @ Y, Edd @ Y
        F, gk, gc = sy.mesh_forces(y, yd, exc)
        r_t = ydd @ sy.M.T + yd @ sy.C.T + y @ sy.K.T + F.T @ sy.V - sy.f
        R = P @ r_t
        res = np.abs(R).max() / scale
        if res < tol:
            break
        # J[(i, a), (j, b)] = sum_s P[i, s] (A_s E[s, j] + B_s Ed[s, j] + M Edd[s, j])[a, b]
        A = sy.K[None] + np.einsum("ks,ka,kb->sab", gk, sy.V, sy.V)
        B = sy.C[None] + np.einsum("ks,ka,kb->sab", gc, sy.V, sy.V)
        J = (np.einsum("is,sj,sab->iajb", P, E, A) + np.einsum("is,sj,sab->iajb", P, Ed, B)
             + np.einsum("is,sj,ab->iajb", P, Edd, sy.M))  # fmt: skip
        m = (2 * H + 1) * n
        dY = np.linalg.solve(J.reshape(m, m), -R.reshape(m))
        Y = Y + dY.reshape(2 * H + 1, n)
    else:
        raise GearParameterError("max_iter", max_iter,
                                 f"enough Newton iterations (residual {res:.2e}): orbits "
                                 "with tooth separation are not reached from the static start "
                                 "(no continuation for stages yet); raise `harmonics`")  # fmt: skip
    orbit = StageOrbit(sy, Y, w, np.array([]), float(res), it)
    orbit.multipliers = floquet_multipliers(orbit)
    return orbit


@renamed(steps="steps_per_period")
def floquet_multipliers(orbit, steps_per_period=None):
    """Eigenvalues of the monodromy of ``M z'' + (C + dF/dd' V V^T) z' + (K + dF/dd V V^T) z = 0``
    along the orbit (RK4 over one period, `steps` default 32 per harmonic)."""
    sy = orbit.system
    H = orbit.coefficients.shape[0] // 2
    n = sy.n
    ns = int(steps_per_period or 32 * max(H, 4))
    T = 2 * math.pi / orbit.omega
    h = T / ns
    Minv = np.linalg.inv(sy.M)
    # the mesh slopes along the orbit at every RK4 stage time, in one evaluation
    ts = np.arange(2 * ns + 1) * (h / 2)
    y, yd = orbit.state(ts)
    _, gk, gc = sy.mesh_forces(y, yd, sy.excitation(ts))
    Z0, I = np.zeros((n, n)), np.eye(n)

    def A(i):
        Kt = sy.K + (sy.V.T * gk[:, i]) @ sy.V
        Ct = sy.C + (sy.V.T * gc[:, i]) @ sy.V
        return np.block([[Z0, I], [-Minv @ Kt, -Minv @ Ct]])

    Phi = np.eye(2 * n)
    A2 = A(0)
    for i in range(ns):
        A0, A1, A2 = A2, A(2 * i + 1), A(2 * i + 2)
        k1 = A0 @ Phi
        k2 = A1 @ (Phi + h / 2 * k1)
        k3 = A1 @ (Phi + h / 2 * k2)
        k4 = A2 @ (Phi + h * k3)
        Phi = Phi + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.linalg.eigvals(Phi)


@positional_for_now("steps_per_period", "y0")
def lumped_time_response(config, periods, *, steps_per_period=64, y0=None):
    """RK4 of the same carrier-frame lumped model from the static solution (or `y0`):
    ``(t, y, y')`` of the last period (``steps_per_period + 1`` samples)."""
    sy = config if isinstance(config, StageSystem) else StageSystem(config)
    T = 2 * math.pi / sy.omega
    h = T / steps_per_period
    if y0 is None:
        y = np.linalg.lstsq(sy.Z, static_solution(sy.forces).x, rcond=None)[0]
        v = np.zeros(sy.n)
    else:
        y, v = (np.array(a, float) for a in y0)
    # k, e, e_t at the RK4 stage times of one period (a period is a whole number of steps)
    tab = sy.excitation(np.arange(2 * steps_per_period) * h / 2)
    Minv = np.linalg.inv(sy.M)

    def acc(s, y, v):
        exc = tab[:, :, s % (2 * steps_per_period)][:, :, None]
        F = sy.mesh_forces(y[None], v[None], exc)[0][:, 0]
        return Minv @ (sy.f - sy.C @ v - sy.K @ y - sy.V.T @ F)

    out_y, out_v = [], []
    total = periods * steps_per_period
    for i in range(total + 1):
        if i >= total - steps_per_period:
            out_y.append(y.copy())
            out_v.append(v.copy())
        if i == total:
            break
        s = 2 * i
        a1 = acc(s, y, v)
        a2 = acc(s + 1, y + h / 2 * v, v + h / 2 * a1)
        a3 = acc(s + 1, y + h / 2 * (v + h / 2 * a1), v + h / 2 * a2)
        a4 = acc(s + 2, y + h * (v + h / 2 * a2), v + h * a3)
        y = y + h * (v + h / 6 * (a1 + a2 + a3))
        v = v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
    tt = (total - steps_per_period + np.arange(steps_per_period + 1)) * h
    return tt, np.array(out_y), np.array(out_v)


@dataclass
class StageBranch:
    """Periodic orbits of a stage over the mesh frequency ratio.

    Attributes
    ----------
    values : ndarray
        ``Omega = omega_m / omega_0`` with ``omega_0 = sqrt(k_s / m_e)`` of the sun mesh.
    input_speed : ndarray
        rad/s.
    orbits : list of StageOrbit
    stable : ndarray of bool
    peak_to_peak : ndarray
        (2N meshes, points) peak-to-peak mesh force along each orbit (N).
    mesh_names : tuple
    """

    values: np.ndarray
    input_speed: np.ndarray
    orbits: list
    stable: np.ndarray
    peak_to_peak: np.ndarray
    mesh_names: tuple


@positional_for_now("step", "harmonics", "samples", "tol")
def stage_frequency_response(config, start, stop, *, step=0.01, harmonics=12, samples=None,
                             tol=1e-10):  # fmt: skip
    """Orbits from `start` to `stop` of the mesh frequency ratio Omega, each started from
    the previous one (natural continuation: no folds, no tooth separation; a failing
    Newton iteration ends with a clear error). The stage branch of
    :func:`gearmbs.frequency_response_hb`."""
    import dataclasses

    from ..gearbox.description import GearboxConfig

    cfg = GearboxConfig.from_dict(config)
    sf = StageForces(cfg)
    st = sf.stage
    rbs, _, rbp, _ = st.base_radii
    me = 1.0 / (rbs**2 / st.sun.polar_inertia + rbp**2 / st.planet.polar_inertia)
    w0 = math.sqrt(st.sun_mesh.stiffness / me)
    per_input = st.sun.teeth * abs(sf.ratios["sun"] - sf.ratios["carrier"])
    if per_input == 0:
        raise GearParameterError("operation", cfg.operation, "a stage with a held member")
    if not (step > 0):
        raise GearParameterError("step", step, "> 0")
    num = max(2, int(math.ceil(abs(stop - start) / step - 1e-9)) + 1)
    values = np.linspace(start, stop, num)
    if np.any(values <= 0):
        raise GearParameterError("start", start, "a positive mesh frequency ratio")
    orbits, prev = [], None
    for W in values:
        op = dataclasses.replace(cfg.operation, input_speed=W * w0 / per_input)
        o = stage_orbit(dataclasses.replace(cfg, operation=op), harmonics, samples=samples, tol=tol,
                        initial_state=prev)  # fmt: skip
        orbits.append(o)
        prev = o.coefficients
    ts = [np.linspace(0.0, 2 * math.pi / o.omega, 8 * harmonics + 1) for o in orbits]
    ptp = np.array([np.ptp(o.mesh_force(t), axis=1) for o, t in zip(orbits, ts)]).T
    return StageBranch(values, values * w0 / per_input, orbits,
                       np.array([o.stable for o in orbits]), ptp, st.mesh_names)  # fmt: skip
