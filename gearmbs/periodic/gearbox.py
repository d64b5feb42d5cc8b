"""Harmonic balance of a geared rotor-bearing system with one mesh, condensed on the mesh.

The structure is linear; only the mesh force is not, and it acts on the scalar deflection
``delta = v.q`` along the line of action. With the mesh at its mean stiffness kept in the
linear matrices, each harmonic h of ``delta`` obeys

    ``delta_h = d_h - G_h N_h``,  ``G_h = v^T Z_h^-1 v``,  ``Z_h = K - (h w)^2 M + i h w (C + Omega G)``

where N is the mesh force minus its linear part ``km delta + c delta'`` and ``d_0`` the
static deflection under the torques. The harmonic balance is solved on the 2H + 1
coefficients of ``delta`` alone (alternating frequency-time, with the package's one mesh
force :func:`gearmbs.mesh.make_contact_force` and :func:`gearmbs.mesh.mesh_excitation`),
so a shaft model of hundreds of coordinates costs one complex solve per harmonic and
speed, then as much as the SDOF oscillator. The rigid rotation of the train is projected
out exactly (as the modal solvers do); stability comes from the monodromy of the full
linearised system along the orbit (RK4 on all coordinates).

Units: ``u = delta / l`` (l = 1 um) and the mesh frequency ratio ``Omega = omega_e / omega_0``
with ``omega_0 = sqrt(km / m_e)`` of the mesh, so branches compare with the SDOF oscillator
of Eq. 13 (whose ``u`` is :attr:`GearboxOrbit.u` minus the error, the measures reported).
"""

import math
import time
from dataclasses import dataclass

import numpy as np

from ..gearbox.assembly import assemble, check_one_slice, m_orthogonal_complement
from ..pair.backlash import dead_zone, dead_zone_slope
from ..errors import GearParameterError
from ..pair.excitation import derivative_harmonics
from ..gearbox.solver import controller_gains, mesh_frequency_at
from ..pair.mesh import make_contact_force, mesh_excitation
from .oscillator import Branch, FourierBasis, newton_solve, sample_count, continuation, special_points
from ..errors import check_count as _count


class GearboxHB:
    """The condensed harmonic-balance problem of a one-mesh gearbox.

    Parameters
    ----------
    config : dict, GearboxConfig or Assembly
        One mesh with ``flanks = "single"`` and ``phase = "time"``, linear bearings (no
        clearance); torque or speed drive.
    harmonics, samples, subharmonic : int
        As :func:`gearmbs.harmonic_balance`.
    l : float
        Length unit of u (m).
    """

    def __init__(self, config, harmonics=15, samples=None, subharmonic=1, l=1e-6):
        a = config if hasattr(config, "M") and hasattr(config, "meshes") else assemble(config)
        cfg = a.config
        if len(a.meshes) != 1:
            raise GearParameterError("config.meshes", [m.name for m in cfg.meshes],
                                     "exactly one mesh for the harmonic balance (several meshes "
                                     "have incommensurate mesh frequencies in general)")  # fmt: skip
        check_one_slice(a, "the harmonic balance")
        m, mv = cfg.meshes[0], a.meshes[0]
        key = f"meshes[{m.name}]"
        if m.flanks != "single":
            raise GearParameterError(f"{key}.flanks", m.flanks, "'single' for the harmonic balance")
        if m.phase != "time":
            raise GearParameterError(f"{key}.phase", m.phase,
                                     "'time' for the harmonic balance (the mesh is evaluated at "
                                     "omega_e t; with 'angle' its phase also carries the gear's "
                                     "vibration)")  # fmt: skip
        for b, _ in a.bearings:
            if b.clearance > 0:
                raise GearParameterError(f"bearings[{b.name}].clearance", b.clearance,
                                         "0 for the harmonic balance (linear bearings)")  # fmt: skip
        self.assembly, self.config, self.mesh, self.vectors = a, cfg, m, mv
        self.H = _count("harmonics", harmonics, 0)
        self.nu = _count("subharmonic", subharmonic, 1)
        self.basis = FourierBasis(self.H, sample_count(samples, self.H))
        self.l = float(l)
        free = a.free
        Mr, Kr, Cr = a.reduced(a.M), a.reduced(a.K), a.reduced(a.C)
        kc, cc, dof = controller_gains(a)
        if kc or cc:  # the speed controller holds the input rotation: no rigid mode
            i = int(np.flatnonzero(free == dof)[0])
            Kr[i, i] += kc
            Cr[i, i] += cc
            T = np.eye(len(free))
        else:
            T = m_orthogonal_complement(Mr, a.rigid_rotation())
        self.T, self.free = T, free
        self.M, self.K, self.C0 = T.T @ Mr @ T, T.T @ Kr @ T, T.T @ Cr @ T
        self.f = T.T @ a.reduced(a.f)
        self.v = T.T @ mv.v[free]
        self.km, self.c = mv.km, mv.c
        self.omega0 = math.sqrt(mv.km / mv.me)
        self.mesh_per_speed = mesh_frequency_at(cfg, m, 1.0)  # omega_e per unit input speed
        self._force = make_contact_force(dead_zone, None if m.gap_damping else dead_zone_slope)
        self._cache = {}

    def input_speed(self, Omega):
        """Input speed (rad/s) at the mesh frequency ratio `Omega`."""
        return Omega * self.omega0 / self.mesh_per_speed

    def _receptance(self, Omega):
        """``(Gmat, D, C)``: the real receptance blocks km G_h, the static part and the damping."""
        hit = self._cache.get(Omega)
        if hit is not None:
            return hit
        a = self.assembly
        C = self.C0 + self.T.T @ a.reduced(a.gyroscopic(self.input_speed(Omega))) @ self.T
        w = Omega * self.omega0 / self.nu
        H = self.H
        Gmat = np.zeros((2 * H + 1, 2 * H + 1))
        D = np.zeros(2 * H + 1)
        rhs = np.column_stack([self.v, self.f])
        x = np.linalg.solve(self.K, rhs)
        Gmat[0, 0] = self.km * (self.v @ x[:, 0])
        D[0] = (self.v @ x[:, 1]) / self.l
        for h in range(1, H + 1):
            Z = self.K - (h * w) ** 2 * self.M + 1j * h * w * C
            g = self.km * (self.v @ np.linalg.solve(Z, self.v.astype(complex)))
            i = 2 * h - 1
            Gmat[i : i + 2, i : i + 2] = [[g.real, g.imag], [-g.imag, g.real]]
        out = (Gmat, D, C)
        if len(self._cache) > 64:
            self._cache.clear()
        self._cache[Omega] = out
        return out

    def _series(self, X, Omega):
        """u, u_theta on the samples, and the mesh excitation there."""
        B, m = self.basis, self.mesh
        w = Omega * self.omega0 / self.nu
        omega_e = Omega * self.omega0
        u, ut = B.E @ X, B.dE @ X
        k, e, e_t = mesh_excitation(self.nu * B.theta, self.km, m.stiffness_harmonics,
                                    m.error_mean, m.error, derivative_harmonics(m.error, omega_e),
                                    np.cos)  # fmt: skip
        return u, ut, w, k, e, e_t

    def residual(self, X, Omega, jac=True):
        """HB residual on the coefficients X of u = delta / l, and its Jacobian."""
        Gmat, D, _ = self._receptance(Omega)
        B, m, l = self.basis, self.mesh, self.l
        u, ut, w, k, e, e_t = self._series(X, Omega)
        F = self._force(k, e, e_t, l * u, l * w * ut, self.c, m.backlash)
        N = F / (self.km * l) - u - (self.c * w / self.km) * ut
        R = X - D + Gmat @ (B.P @ N)
        if not jac:
            return R
        q = l * u - e
        gate = 1.0 if m.gap_damping else dead_zone_slope(q, m.backlash)
        dN_du = k * dead_zone_slope(q, m.backlash) / self.km - 1.0
        dN_dut = (self.c * w / self.km) * (gate - 1.0)
        J = np.eye(len(X)) + Gmat @ (B.P @ (dN_du[:, None] * B.E + np.broadcast_to(dN_dut, u.shape)[:, None] * B.dE))
        return R, J

    def delta(self, X, Omega, t):
        """The mesh deflection (m) of the orbit X at times `t` (s), from its harmonics."""
        th = (Omega * self.omega0 / self.nu) * np.asarray(t, dtype=float)
        h = np.arange(1, self.H + 1)
        u = X[0] + np.cos(np.multiply.outer(th, h)) @ X[1::2] + np.sin(np.multiply.outer(th, h)) @ X[2::2]
        return self.l * u

    def measures(self, X, Omega):
        """Peak-to-peak, RMS, mean, min and max of ``(delta - e) / l`` and the dynamic factor."""
        B, m, l = self.basis, self.mesh, self.l
        u, ut, w, k, e, e_t = self._series(X, Omega)
        rel = u - e / l
        F = self._force(k, e, e_t, l * u, l * w * ut, self.c, m.backlash)
        Fm = abs(np.mean(F)) or 1.0
        return (float(np.ptp(rel)), float(np.std(rel)), float(np.mean(rel)), float(rel.min()),
                float(rel.max()), float(np.max(np.abs(F)) / Fm))  # fmt: skip

    def multipliers(self, X, Omega, steps_per_period=512):
        """Floquet multipliers of the full linearised system along the orbit X (RK4)."""
        _, _, C = self._receptance(Omega)
        m, l, H = self.mesh, self.l, self.H
        n = self.M.shape[0]
        Minv = np.linalg.inv(self.M)
        MK, MC, mv = Minv @ self.K, Minv @ C, Minv @ self.v
        w = Omega * self.omega0 / self.nu
        omega_e = Omega * self.omega0
        steps = self.nu * steps_per_period
        period = 2 * math.pi / w
        h = period / steps
        hh = np.arange(1, H + 1)
        de = derivative_harmonics(m.error, omega_e)

        def coeffs(t):
            th = w * t
            c, s = np.cos(hh * th), np.sin(hh * th)
            u = X[0] + c @ X[1::2] + s @ X[2::2]
            k, e, _ = mesh_excitation(np.array([omega_e * t]), self.km, m.stiffness_harmonics,
                                      m.error_mean, m.error, de, np.cos)  # fmt: skip
            q = l * u - e[0]
            gate = 1.0 if m.gap_damping else float(dead_zone_slope(q, m.backlash))
            return k[0] * float(dead_zone_slope(q, m.backlash)) - self.km, self.c * (gate - 1.0)

        def rhs(z, ab):
            a_t, b_t = ab
            y, yd = z[:n], z[n:]
            mesh = a_t * (self.v @ y) + b_t * (self.v @ yd)
            return np.vstack([yd, -MK @ y - MC @ yd - np.outer(mv, mesh)])

        Z = np.eye(2 * n)
        for j in range(steps):
            t = j * h
            c0, c1, c2 = coeffs(t), coeffs(t + h / 2), coeffs(t + h)
            k1 = rhs(Z, c0)
            k2 = rhs(Z + h / 2 * k1, c1)
            k3 = rhs(Z + h / 2 * k2, c1)
            k4 = rhs(Z + h * k3, c2)
            Z = Z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return np.linalg.eigvals(Z)

    def initial(self, Omega):
        """Start of Newton: the static deflection in drive contact (error mean and backlash
        added to the linear mesh's), no vibration."""
        X = np.zeros(2 * self.H + 1)
        d0 = self._receptance(Omega)[1][0]
        X[0] = d0 + (self.mesh.error_mean + math.copysign(self.mesh.backlash, d0)) / self.l
        return X


@dataclass
class GearboxBranch(Branch):
    """A :class:`~gearmbs.Branch` of a gearbox: also the input speeds (rad/s)."""

    input_speed: np.ndarray = None

    def orbit(self, i):
        """``(tau, u)`` of branch point `i` over one period: u = (delta - e) / l samples."""
        sys_ = self.params
        u, _, w, _, e, _ = sys_._series(self.coefficients[i], float(self.values[i]))
        return sys_.basis.theta / w * sys_.omega0, u - e / sys_.l

    def to_dict(self):
        return {"name": self.name, "nu": self.nu, "harmonics": self.harmonics,
                "config": self.params.config.to_dict(),
                "special": [vars(s) for s in self.special]}  # fmt: skip


def gearbox_frequency_response_hb(config, start, stop, harmonics=15, samples=None, subharmonic=1,
                                  step=0.01, min_step=1e-5, max_step=None, max_points=5000,
                                  tol=1e-10, stability=True, steps_per_period=256,
                                  progress=False):  # fmt: skip
    """Branch of periodic orbits of a one-mesh gearbox over the mesh frequency ratio Omega.

    Parameters as :func:`gearmbs.frequency_response_hb`; `start` and `stop` are values
    of ``Omega = omega_e / sqrt(km / me)`` (the input speed follows,
    :attr:`GearboxBranch.input_speed`). Stability from the monodromy of all coordinates,
    `steps_per_period` RK4 steps per mesh period.
    """
    t0 = time.perf_counter()
    sys_ = GearboxHB(config, harmonics, samples, subharmonic)
    X = sys_.initial(float(start))
    Y = continuation(sys_.residual, X, start, stop, name="Omega", step=step, min_step=min_step,
                     max_step=max_step, max_points=max_points, tol=tol, progress=progress)  # fmt: skip
    values, C = Y[:, -1], Y[:, :-1]
    meas = np.array([sys_.measures(X, W) for X, W in zip(C, values)])
    pp, rms, mean, umin, umax, dyn = meas.T
    n_mu = 2 * sys_.M.shape[0]
    mu = np.full((len(values), n_mu), np.nan + 0j)
    if stability:
        for i, (X, W) in enumerate(zip(C, values)):
            mu[i] = sys_.multipliers(X, W, steps_per_period)
    stable = np.max(np.abs(mu), axis=1) < 1.0
    b = sys_.mesh.backlash / sys_.l
    special = special_points(values, Y, pp, mu if stability else None, umin, b)
    return GearboxBranch("Omega", sys_, sys_.nu, sys_.H, values, C, pp, rms, mean, umin, umax, dyn,
                         umin < b, umin < -b, mu, stable, special, time.perf_counter() - t0,
                         input_speed=np.array([sys_.input_speed(W) for W in values]))  # fmt: skip


def gearbox_harmonic_balance(config, Omega, harmonics=15, samples=None, subharmonic=1,
                             initial=None, tol=1e-11, stability=True, steps_per_period=256):  # fmt: skip
    """One periodic orbit of a one-mesh gearbox at the mesh frequency ratio `Omega`.

    Returns ``(coefficients of u = delta / l, multipliers or None, GearboxHB)``.
    """
    sys_ = GearboxHB(config, harmonics, samples, subharmonic)
    X = sys_.initial(Omega) if initial is None else np.asarray(initial, float)
    X, ok, _ = newton_solve(lambda Y: sys_.residual(Y, Omega), X, tol, 60)
    if not ok:
        raise RuntimeError(f"gearbox harmonic balance did not converge at Omega = {Omega:g}; "
                           "follow the branch with gearbox_frequency_response_hb")  # fmt: skip
    mu = sys_.multipliers(X, Omega, steps_per_period) if stability else None
    return X, mu, sys_
