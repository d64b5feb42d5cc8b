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

from ..errors import GearParameterError
from ..errors import check_count as _count
from ..gearbox.assembly import assemble, check_one_slice, m_orthogonal_complement
from ..gearbox.solver import controller_gains, mesh_frequency_at
from ..pair.backlash import dead_zone, dead_zone_slope, make_flank_contact
from ..pair.excitation import derivative_harmonics
from ..pair.mesh import make_contact_force, make_two_flank_forces, mesh_excitation, step_numpy
from .oscillator import (Branch, BranchInterrupted, FourierBasis, continuation,
                         fourier_extremes, leave_period_doubling, newton_solve, odd_harmonics,
                         resample_coefficients, sample_count, special_points)
from ..deprecation import positional_for_now, renamed



def _lapack_lu():
    """LAPACK's complex LU factorisation and solve (scipy imported on first use)."""
    from scipy.linalg import get_lapack_funcs

    return get_lapack_funcs(("getrf", "getrs"), (np.zeros(1, complex),))


class GearboxHB:
    """The condensed harmonic-balance problem of a one-mesh gearbox.

    Parameters
    ----------
    config : dict, GearboxConfig or Assembly
        One mesh, linear bearings (no clearance); torque or speed drive. One flank
        (``flanks = "single"``: the unknowns are the harmonics of ``u = delta / l``) or
        two (``"two"``: those of the drive and the coast deflections ``delta`` and
        ``delta_c``, 2 (2H + 1) unknowns). ``phase = "angle"`` is taken at steady speed
        (see :attr:`phase_approximation`).
    harmonics, samples, subharmonic : int
        As :func:`gearmbs.harmonic_balance`.
    l : float
        Length unit of u (m).

    Attributes
    ----------
    phase_approximation : str or None
        With ``phase = "angle"`` the mesh phase is ``z1 theta1``, which carries the gear's
        own vibration; a periodic orbit at the mesh frequency needs a phase that advances
        at ``omega_e t``, so the harmonic balance evaluates k and e at ``omega_e t``: the
        steady-speed approximation (the difference is ``z1`` times the torsional
        vibration angle, of the order of its ratio to the base pitch). None for time phase.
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
        if m.flanks not in ("single", "two"):
            raise GearParameterError(f"{key}.flanks", m.flanks, "'single' or 'two'")
        self.phase_approximation = None
        if m.phase == "angle":
            self.phase_approximation = (
                f"{key}.phase = 'angle' taken at steady speed: k and e evaluated at omega_e t, "
                "the gear's vibration angle in the mesh phase neglected")  # fmt: skip
        elif m.phase != "time":
            raise GearParameterError(f"{key}.phase", m.phase, "'time' or 'angle'")
        for b, _ in a.bearings:
            if b.clearance > 0:
                raise GearParameterError(f"bearings[{b.name}].clearance", b.clearance,
                                         "0 for the harmonic balance (linear bearings)")  # fmt: skip
        self.assembly, self.config, self.mesh, self.vectors = a, cfg, m, mv
        self.H = _count("harmonics", harmonics, 0)
        self.nu = _count("subharmonic", subharmonic, 1)
        self.basis = FourierBasis(self.H, sample_count(samples, self.H))
        self.l = float(l)
        self.lines = 2 if m.flanks == "two" else 1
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
        # the gyroscopic matrix per unit Omega (it grows with the input speed)
        self.Gy1 = T.T @ a.reduced(a.gyroscopic(self.input_speed_per_Omega())) @ T
        self.f = T.T @ a.reduced(a.f)
        self.v = T.T @ mv.v[free]
        self.vc = T.T @ mv.vc[free]
        self.V = np.column_stack([self.v, self.vc][: self.lines])  # the lines of action
        self.km, self.c = mv.km, mv.c
        self.omega0 = math.sqrt(mv.km / mv.me)
        self.mesh_per_speed = mesh_frequency_at(cfg, m, 1.0)  # omega_e per unit input speed
        gate = None if m.gap_damping else dead_zone_slope
        self._force = make_contact_force(dead_zone, gate)
        self._two = make_two_flank_forces(make_flank_contact(np.maximum), step_numpy, gate)
        self._cache = {}

    @property
    def size(self):
        """Number of HB unknowns: ``lines (2H + 1)``."""
        return self.lines * (2 * self.H + 1)

    def input_speed(self, Omega):
        """Input speed (rad/s) at the mesh frequency ratio `Omega`."""
        return Omega * self.omega0 / self.mesh_per_speed

    def input_speed_per_Omega(self):
        return math.sqrt(self.vectors.km / self.vectors.me) / mesh_frequency_at(self.config, self.mesh, 1.0)

    def _receptance(self, Omega):
        """``(Gmat, D, C)``: the real receptance blocks km G_h (lines x lines per harmonic),
        the static part and the damping."""
        return self._receptance_and_slope(Omega)[:3]

    def _receptance_and_slope(self, Omega):
        """``(Gmat, D, C, dGmat)``: :meth:`_receptance` and the derivative of Gmat in Omega,
        ``dG = -km (Z^-T V)^T (dZ/dOmega) (Z^-1 V)`` from the same LU factors."""
        hit = self._cache.get(Omega)
        if hit is not None:
            return hit
        C = self.C0 + Omega * self.Gy1
        w1 = self.omega0 / self.nu  # dw / dOmega
        w = Omega * w1
        H, L, V = self.H, self.lines, self.V
        n1 = 2 * H + 1
        Gmat = np.zeros((L * n1, L * n1))
        dGmat = np.zeros_like(Gmat)
        D = np.zeros(L * n1)
        x = np.linalg.solve(self.K, np.column_stack([V, self.f]))
        G0 = self.km * (V.T @ x[:, :L])
        D0 = (V.T @ x[:, L]) / self.l
        for r in range(L):
            D[r * n1] = D0[r]
            for c_ in range(L):
                Gmat[r * n1, c_ * n1] = G0[r, c_]
        Vc = np.asfortranarray(V.astype(complex))
        C = C.astype(complex)
        Kc, Mc = self.K.astype(complex), self.M.astype(complex)
        _getrf, _getrs = _lapack_lu()
        for h in range(1, H + 1):
            hw = h * w
            lu, piv, _ = _getrf(Kc - hw**2 * Mc + (1j * hw) * C, overwrite_a=True)
            right = _getrs(lu, piv, Vc)[0]
            left = _getrs(lu, piv, Vc, trans=1)[0]
            # dZ / dOmega = (-2 h^2 w M + i h C) w1 + i h w Gy1
            dZr = (-2 * h * hw * w1) * (self.M @ right) + (1j * h * w1) * (C @ right) \
                + (1j * hw) * (self.Gy1 @ right)  # fmt: skip
            g = self.km * (V.T @ right)
            dg = -self.km * (left.T @ dZr)
            i = 2 * h - 1
            for r in range(L):
                for c_ in range(L):
                    for M_, z in ((Gmat, g[r, c_]), (dGmat, dg[r, c_])):
                        M_[r * n1 + i : r * n1 + i + 2, c_ * n1 + i : c_ * n1 + i + 2] = \
                            [[z.real, z.imag], [-z.imag, z.real]]  # fmt: skip
        out = (Gmat, D, C, dGmat)
        if len(self._cache) > 64:
            self._cache.clear()
        self._cache[Omega] = out
        return out

    def residual_lam(self, X, Omega):
        """``dR / dOmega`` of :meth:`residual` at fixed X (analytic: the receptance's slope
        and the velocities' and error rate's proportionality to Omega)."""
        Gmat, _, _, dGmat = self._receptance_and_slope(Omega)
        B, l, n1 = self.basis, self.l, 2 * self.H + 1
        u, ut, w, k, e, e_t, F, _ = self._forces(X, Omega)
        N = F / (self.km * l)
        N[0] -= u + (self.c * w / self.km) * ut
        w1 = self.omega0 / self.nu
        gates = self._gates(X, u, e)
        dN = []
        for r, gate in enumerate(gates):
            Xr = X[r * n1 : (r + 1) * n1]
            urt = ut if r == 0 else B.dE @ Xr
            sign = 1.0 if r == 0 else -1.0  # q_d' = l w u' - e', q_c' = l w u_c' + e'
            dq_t = l * w1 * urt - sign * e_t / Omega
            d = gate * self.c * dq_t / (self.km * l)
            if r == 0:
                d = d - (self.c * w1 / self.km) * ut
            dN.append(B.P @ d)
        PN = np.concatenate([B.P @ Ni for Ni in N])
        return dGmat @ PN + Gmat @ np.concatenate(dN)

    def _gates(self, X, u, e):
        """The damper's share on each line at the samples (as the forces apply it)."""
        m, l, b, n1 = self.mesh, self.l, self.mesh.backlash, 2 * self.H + 1
        q = l * u - e
        if self.lines == 1:
            return [np.ones_like(q) if m.gap_damping else dead_zone_slope(q, b)]
        qc = l * (self.basis.E @ X[n1:]) + e
        if m.gap_damping:
            wd = step_numpy(q - qc)
            return [wd, 1.0 - wd]
        return [step_numpy(q - b), step_numpy(qc - b)]

    def _series(self, X, Omega):
        """u, u_theta of the drive line on the samples, and the mesh excitation there."""
        B, m = self.basis, self.mesh
        w = Omega * self.omega0 / self.nu
        omega_e = Omega * self.omega0
        Xd = X[: 2 * self.H + 1]
        u, ut = B.E @ Xd, B.dE @ Xd
        k, e, e_t = mesh_excitation(self.nu * B.theta, self.km, m.stiffness_harmonics,
                                    m.error_mean, m.error, derivative_harmonics(m.error, omega_e),
                                    np.cos)  # fmt: skip
        return u, ut, w, k, e, e_t

    def _forces(self, X, Omega):
        """Samples ``(u, ut, w, k, e, e_t, F_line, Fnet)``: the force on each line (N,
        ``lines x samples``) and the net mesh force along the drive line."""
        u, ut, w, k, e, e_t = self._series(X, Omega)
        m, l, B = self.mesh, self.l, self.basis
        if self.lines == 1:
            F = self._force(k, e, e_t, l * u, l * w * ut, self.c, m.backlash)
            return u, ut, w, k, e, e_t, F[None, :], F
        Xc = X[2 * self.H + 1 :]
        uc, uct = B.E @ Xc, B.dE @ Xc
        fd, fc = self._two(k, e, e_t, l * u, l * w * ut, l * uc, l * w * uct, self.c, m.backlash)
        return u, ut, w, k, e, e_t, np.vstack([fd, fc]), fd - fc

    def residual(self, X, Omega, jac=True):
        """HB residual on the coefficients X (of u = delta / l, then of delta_c / l with two
        flanks), and its Jacobian."""
        Gmat, D, _ = self._receptance(Omega)
        B, m, l, n1 = self.basis, self.mesh, self.l, 2 * self.H + 1
        u, ut, w, k, e, e_t, F, _ = self._forces(X, Omega)
        N = F / (self.km * l)
        N[0] -= u + (self.c * w / self.km) * ut  # the drive line's linear part is in K, C
        R = X - D + Gmat @ np.concatenate([B.P @ Ni for Ni in N])
        if not jac:
            return R
        b = m.backlash
        q = l * u - e
        lines = [(q, 1.0)]
        if self.lines == 2:
            lines.append((l * (B.E @ X[n1:]) + e, -1.0))
        PJ = np.zeros((len(X), len(X)))
        for r, (qr, _) in enumerate(lines):
            slope = dead_zone_slope(qr, b) if self.lines == 1 else step_numpy(qr - b)
            if self.lines == 1:
                gate = 1.0 if m.gap_damping else slope
            elif m.gap_damping:  # the damper sits on the drive side of the gap (w), else the coast
                wd = step_numpy(q - lines[1][0])
                gate = wd if r == 0 else 1.0 - wd
            else:
                gate = slope
            dN_du = k * slope / self.km
            dN_dut = (self.c * w / self.km) * np.broadcast_to(gate, u.shape)
            if r == 0:
                dN_du, dN_dut = dN_du - 1.0, dN_dut - self.c * w / self.km
            PJ[r * n1 : (r + 1) * n1, r * n1 : (r + 1) * n1] = B.P @ (dN_du[:, None] * B.E + dN_dut[:, None] * B.dE)
        return R, np.eye(len(X)) + Gmat @ PJ

    def delta(self, X, Omega, t):
        """The mesh deflection (m) of the orbit X at times `t` (s), from its harmonics."""
        th = (Omega * self.omega0 / self.nu) * np.asarray(t, dtype=float)
        h = np.arange(1, self.H + 1)
        u = X[0] + np.cos(np.multiply.outer(th, h)) @ X[1 : 2 * self.H + 1 : 2] \
            + np.sin(np.multiply.outer(th, h)) @ X[2 : 2 * self.H + 1 : 2]  # fmt: skip
        return self.l * u

    def measures(self, X, Omega):
        """Peak-to-peak, RMS, mean, min and max of ``(delta - e) / l`` and the dynamic factor.

        The extremes are those of the series (:func:`gearmbs.periodic.fourier_extremes`):
        ``(delta - e) / l`` has harmonics of the orbit's fundamental and of the mesh
        frequency, so its coefficients follow exactly from the samples (their number
        exceeds twice the highest harmonic).
        """
        u, ut, w, k, e, e_t, _, F = self._forces(X, Omega)
        rel = u - e / self.l
        Fm = abs(np.mean(F)) or 1.0
        N = len(rel)
        c = np.fft.rfft(rel) / N
        Hr = max(self.H, self.nu * max((len(self.mesh.error), 1)))
        Hr = min(Hr, (N - 1) // 2)
        coef = np.zeros(2 * Hr + 1)
        coef[0] = c[0].real
        coef[1::2], coef[2::2] = 2 * c[1 : Hr + 1].real, -2 * c[1 : Hr + 1].imag
        lo, hi = fourier_extremes(coef)
        return (hi - lo, float(np.std(rel)), float(coef[0]), lo, hi, float(np.max(np.abs(F)) / Fm))

    @positional_for_now("steps_per_period")
    def multipliers(self, X, Omega, *, steps_per_period=512):
        """Floquet multipliers of the full linearised system along the orbit X (RK4).

        The variational equation is ``z' = (L + sum_f g_f r_f(t)) z``: the linear
        structure L (mean drive-line mesh stiffness included) and one rank-one term per line
        of action f, ``r_f(t) z = a_f(t) v_f.y + b_f(t) v_f.y'``
        (:meth:`_tangent_coefficients`), ``g_f = -M^-1 v_f``. RK4 commutes with a change of
        variables, so it is run in the eigenvector basis of L (``L = diag(lam)``), where one
        RK4 step is exactly

            ``z+ = p(h lam) z + sum_i G_i s_i``,   ``p(x) = 1 + x + x^2/2 + x^3/6 + x^4/24``,

        with the stage values ``s_i = r(t_i) y_i`` of the mesh terms (a triangular recursion
        over the four stages) and fixed ``G_i`` (polynomials in h lam times g). A step costs
        O(n^2) instead of the dense RK4's O(n^3), and the monodromy is the dense one's
        (similar to it: the same multipliers to rounding, 2e-13 on the example gearbox).

        No saltation is applied: where the mesh force jumps (``gap_damping = False``, the
        damper switching at contact; two flanks, where the damper passes from one flank to
        the other mid-gap while the gears also move laterally) these fixed-step multipliers
        are unreliable near |mu| = 1 (the pair's :func:`gearmbs.periodic.event_monodromy`
        shows the size of the effect). With a continuous force (one flank, gap damping)
        the field is continuous and only the RK4's order drops at the contact corners.
        """
        _, _, C = self._receptance(Omega)
        n, m = self.M.shape[0], self.lines
        Minv = np.linalg.inv(self.M)
        L = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ self.K, -Minv @ C]])
        lam, Vm = np.linalg.eig(L)
        # L is real: its eigenpairs come in conjugate pairs; written as [A, R, conj A] (A the
        # ones with Im > 0, R the real ones), Y = V^-1 M V has Y[conj i, j] = conj(Y[i,
        # conj j]): the rows of conj A follow from those of A, and only A and R are integrated.
        A, R = np.flatnonzero(lam.imag > 0), np.flatnonzero(lam.imag == 0)
        nA, nR = len(A), len(R)
        if 2 * nA + nR != 2 * n:
            raise RuntimeError("the linear structure's eigenvalues are not in conjugate pairs")
        lam = np.concatenate([lam[A], lam[R].real, np.conj(lam[A])])
        Vm = np.hstack([Vm[:, A], Vm[:, R].real, np.conj(Vm[:, A])])
        partner = np.concatenate([np.arange(nA) + nA + nR, np.arange(nR) + nA, np.arange(nA)])
        keep = np.arange(nA + nR)
        pair = np.arange(nA)
        g = np.linalg.solve(Vm, np.vstack([np.zeros((n, m)), -(Minv @ self.V)]))  # 2n x m
        ry, rd = self.V.T @ Vm[:n], self.V.T @ Vm[n:]  # m x 2n
        w = Omega * self.omega0 / self.nu
        steps = self.nu * steps_per_period
        h = 2 * math.pi / w / steps
        a_t, b_t = self._tangent_coefficients(X, Omega, h * np.arange(2 * steps + 1) / 2)
        x = h * lam
        p = 1 + x + x**2 / 2 + x**3 / 6 + x**4 / 24
        c = [np.ones_like(x), 1 + x / 2, 1 + x / 2 + x**2 / 4, 1 + x + x**2 / 2 + x**3 / 4]
        G = (h / 6) * np.hstack([((1 + x + x**2 / 2 + x**3 / 4) * g.T).T, ((2 + x + x**2 / 2) * g.T).T,
                                 ((2 + x) * g.T).T, g])  # fmt: skip
        rows = np.vstack([ry * ci for ci in c] + [rd * ci for ci in c])  # 8m x 2n
        # R.(lam^k g) for R = ry, rd (m x m): the stages' own mesh feedback (real)
        fy = [(ry @ (lam[:, None] ** k * g)).real for k in range(3)]
        fd = [(rd @ (lam[:, None] ** k * g)).real for k in range(3)]
        rows_k, rows_p = rows[:, keep], rows[:, pair]
        Gk, pk = G[keep], p[keep][:, None]
        Y = np.eye(2 * n, dtype=complex)[keep]
        S = np.empty((4 * m, 2 * n), dtype=complex)
        sl = [slice(i * m, (i + 1) * m) for i in range(8)]
        for j in range(steps):
            A1, A2, A4 = (a_t[:, 2 * j, None], a_t[:, 2 * j + 1, None], a_t[:, 2 * j + 2, None])
            B1, B2, B4 = (b_t[:, 2 * j, None], b_t[:, 2 * j + 1, None], b_t[:, 2 * j + 2, None])
            half = rows_p @ Y[:nA]
            Q = rows_k @ Y + np.conj(half[:, partner])
            F2 = [A2 * fy[k] + B2 * fd[k] for k in range(2)]
            F4 = [A4 * fy[k] + B4 * fd[k] for k in range(3)]
            s1 = A1 * Q[sl[0]] + B1 * Q[sl[4]]
            s2 = A2 * Q[sl[1]] + B2 * Q[sl[5]] + (h / 2) * (F2[0] @ s1)
            s3 = A2 * Q[sl[2]] + B2 * Q[sl[6]] + (h * h / 4) * (F2[1] @ s1) + (h / 2) * (F2[0] @ s2)
            s4 = (A4 * Q[sl[3]] + B4 * Q[sl[7]] + (h**3 / 4) * (F4[2] @ s1)
                  + (h * h / 2) * (F4[1] @ s2) + h * (F4[0] @ s3))  # fmt: skip
            S[sl[0]], S[sl[1]], S[sl[2]], S[sl[3]] = s1, s2, s3, s4
            Y *= pk
            Y += Gk @ S
        Y = np.vstack([Y, np.conj(Y[:nA][:, partner])])
        return np.linalg.eigvals(Y)

    def _tangent_coefficients(self, X, Omega, t):
        """``a_f(t)``, ``b_f(t)`` (lines x times) of the variational equation along the orbit
        X at times `t` (s): each line's mesh stiffness and damping less the linear part in
        K and C (the drive line's km and c)."""
        m, l, H, n1 = self.mesh, self.l, self.H, 2 * self.H + 1
        w = Omega * self.omega0 / self.nu
        omega_e = Omega * self.omega0
        t = np.asarray(t, dtype=float)
        th = w * t
        hh = np.arange(1, H + 1)
        cs, sn = np.cos(np.outer(th, hh)), np.sin(np.outer(th, hh))

        def series(Z):
            return Z[0] + cs @ Z[1::2] + sn @ Z[2::2]

        k, e, _ = mesh_excitation(omega_e * t, self.km, m.stiffness_harmonics, m.error_mean,
                                  m.error, derivative_harmonics(m.error, omega_e), np.cos)  # fmt: skip
        b = m.backlash
        q = l * series(X[:n1]) - e
        if self.lines == 1:
            slope = dead_zone_slope(q, b)
            gate = np.ones_like(q) if m.gap_damping else slope
            return (k * slope - self.km)[None, :], (self.c * (gate - 1.0))[None, :]
        qc = l * series(X[n1:]) + e
        sd, sc = step_numpy(q - b), step_numpy(qc - b)
        if m.gap_damping:
            wd = step_numpy(q - qc)
            gd, gc = wd, 1.0 - wd
        else:
            gd, gc = sd, sc
        return (np.vstack([k * sd - self.km, k * sc]),
                np.vstack([self.c * (gd - 1.0), self.c * gc]))  # fmt: skip

    def initial(self, Omega):
        """Start of Newton: the static deflection in drive contact (error mean and backlash
        added to the linear mesh's), no vibration; the coast line at its linear static
        deflection."""
        X = np.zeros(self.size)
        D = self._receptance(Omega)[1]
        d0 = D[0]
        X[0] = d0 + (self.mesh.error_mean + math.copysign(self.mesh.backlash, d0)) / self.l
        if self.lines == 2:
            X[2 * self.H + 1] = D[2 * self.H + 1]
        return X


@dataclass
class GearboxBranch(Branch):
    """A :class:`~gearmbs.Branch` of a gearbox: also the input speeds (rad/s).

    ``coefficients`` rows hold the drive line's 2H + 1 harmonics of ``u = delta / l``,
    then (two flanks) the coast line's.
    """

    input_speed: np.ndarray = None

    def orbit(self, i):
        """``(tau, u)`` of branch point `i` over one period: u = (delta - e) / l samples."""
        sys_ = self.params
        u, _, w, _, e, _ = sys_._series(self.coefficients[i], float(self.values[i]))
        return sys_.basis.theta / w * sys_.omega0, u - e / sys_.l

    def to_dict(self):
        return {"name": self.name, "nu": self.nu, "harmonics": self.harmonics,
                "config": self.params.config.to_dict(), "stop_reason": self.stop_reason,
                "phase_approximation": self.params.phase_approximation or "",
                "special": [vars(s) for s in self.special]}  # fmt: skip


def gearbox_amplitude_bound(sys_):
    """Largest peak-to-peak of ``(delta - e) / l`` a gearbox branch follows: 20 times the
    static mesh deflection plus the backlash and the error amplitudes (as
    :func:`gearmbs.periodic.amplitude_bound` for the pair)."""
    m = sys_.mesh
    scale = abs(sys_._receptance(1.0)[1][0]) + (m.backlash + sum(abs(a) for a, _ in m.error)) / sys_.l
    return 20.0 * scale if scale > 0 else math.inf


def _branch(sys_, Y, stability, steps_per_period, t0, reason, progress=False):
    """A :class:`GearboxBranch` from continuation points; Ctrl-C during the multipliers
    leaves the rest NaN and says so in the reason."""
    values, C = Y[:, -1], Y[:, :-1]
    meas = np.array([sys_.measures(X, W) for X, W in zip(C, values)])
    pp, rms, mean, umin, umax, dyn = meas.T
    mu = np.full((len(values), 2 * sys_.M.shape[0]), np.nan + 0j)
    interrupted = False
    if stability:
        try:
            for i, (X, W) in enumerate(zip(C, values)):
                mu[i] = sys_.multipliers(X, W, steps_per_period=steps_per_period)
                if progress and (i + 1) % 25 == 0:
                    print(f"  Floquet multipliers: {i + 1} of {len(values)}", flush=True)
        except KeyboardInterrupt:
            interrupted = True
            reason = f"{reason}; interrupted (Ctrl-C) in the multipliers after {i} points"
    stable = np.max(np.abs(mu), axis=1) < 1.0
    b = sys_.mesh.backlash / sys_.l
    special = special_points(values, Y, pp, mu if stability else None, umin, b)
    br = GearboxBranch("Omega", sys_, sys_.nu, sys_.H, values, C, pp, rms, mean, umin, umax, dyn,
                       umin < b, umin < -b, mu, stable, special, time.perf_counter() - t0,
                       samples=sys_.basis.N, stop_reason=reason,
                       input_speed=np.array([sys_.input_speed(W) for W in values]))  # fmt: skip
    return br, interrupted


def _unbounded(sys_, max_amplitude):
    bound = gearbox_amplitude_bound(sys_) if max_amplitude is None else float(max_amplitude)
    E, n1 = sys_.basis.E, 2 * sys_.H + 1

    def until(X, W):
        pp = float(np.ptp(E @ X[:n1]))
        if pp > bound or not np.isfinite(pp):
            return (f"the peak-to-peak {pp:.4g} passed the amplitude bound {bound:.4g} at "
                    f"Omega = {W:.6g} (`max_amplitude`)")
        return False

    return until


@positional_for_now("harmonics", "samples", "subharmonic", "step", "min_step", "max_step",
                    "max_points", "tol", "stability", "steps_per_period", "progress", "initial",
                    "switch", "max_amplitude")
@renamed(subharmonic="nu")
@renamed(initial="initial_state")
def gearbox_frequency_response_hb(config, start, stop, *, harmonics=15, samples=None, nu=1,
                                  step=0.01, min_step=1e-5, max_step=None, max_points=5000,
                                  tol=1e-10, stability=True, steps_per_period=256,
                                  progress=False, initial_state=None, switch=1,
                                  max_amplitude=None):  # fmt: skip
    """Branch of periodic orbits of a one-mesh gearbox over the mesh frequency ratio Omega.

    Parameters as :func:`gearmbs.frequency_response_hb`; `start` and `stop` are values
    of ``Omega = omega_e / sqrt(km / me)`` (the input speed follows,
    :attr:`GearboxBranch.input_speed`). Stability from the monodromy of all coordinates,
    `steps_per_period` RK4 steps per mesh period. `initial`: the coefficients to start
    Newton from at `start` (:attr:`GearboxBranch.coefficients` rows), default the static
    deflection. `switch`: follow the period-doubled branch at each period doubling into
    :attr:`Branch.children`, down to `switch` levels. Ctrl-C raises
    :class:`gearmbs.periodic.BranchInterrupted` carrying the branch so far.
    """
    t0 = time.perf_counter()
    sys_ = GearboxHB(config, harmonics, samples, nu)
    X = gearbox_start_orbit(sys_, float(start), initial=initial_state, tol=tol)
    info = {}
    Y = continuation(sys_.residual, X, start, stop, name="Omega", step=step, min_step=min_step,
                     max_step=max_step, max_points=max_points, tol=tol, progress=progress,
                     until=_unbounded(sys_, max_amplitude), info=info,
                     R_lam=sys_.residual_lam)  # fmt: skip
    br, stopped = _branch(sys_, Y, stability, steps_per_period, t0, info["stop_reason"], progress)
    if info.get("interrupted") or stopped:
        raise BranchInterrupted(br)
    levels = _count("switch", switch, 0)
    if levels and stability:
        for sp in br.special:
            if sp.kind == "period-doubling":
                child = _gearbox_doubling(br, sp, step, min_step, max_step, min(max_points, 1000),
                                          tol, steps_per_period, levels - 1, max_amplitude)  # fmt: skip
                if child is not None:
                    br.children.append(child)
    return br


def _gearbox_doubling(branch, point, step, min_step, max_step, max_points, tol, steps_per_period,
                      switch, max_amplitude):  # fmt: skip
    """The period-2nu branch of a gearbox at a period doubling (as
    :func:`gearmbs.periodic.branch_at_period_doubling`): followed inside the parent's window
    until it rejoins, passes the amplitude bound or ends; cut before its first point that
    is not an orbit of the flow (its multipliers are then unreliable too)."""
    t0 = time.perf_counter()
    sys1 = branch.params
    lam = float(point.value)
    X1, ok, _ = newton_solve(lambda Z: sys1.residual(Z, lam), branch.coefficients[point.index - 1], tol, 60)
    if not ok:
        return None
    H, nu, L, n1 = sys1.H, sys1.nu, sys1.lines, 2 * sys1.H + 1
    sys2 = GearboxHB(sys1.assembly, 2 * H, 2 * sys1.basis.N, 2 * nu, sys1.l)
    X2 = np.concatenate([resample_coefficients(X1[r * n1 : (r + 1) * n1], nu, 2 * nu, 2 * H) for r in range(L)])
    odd = odd_harmonics(2 * H, L)
    scale = max(1.0, float(np.ptp(sys1.basis.E @ X1[:n1])))
    left = leave_period_doubling(sys2.residual, X2, lam, odd, scale, tol)
    if left is None:
        return None
    yc, tan, eps = left
    grown = [False]
    unbounded = _unbounded(sys2, max_amplitude)

    def rejoined(X, W):
        a = np.linalg.norm(X[odd])
        grown[0] = grown[0] or a > 5 * eps
        if grown[0] and a < 0.5 * eps:
            return f"rejoined the period-{nu} branch at Omega = {W:.6g}"
        return unbounded(X, W)

    lo, hi = float(np.min(branch.values)), float(np.max(branch.values))
    info = {}
    Y = continuation(sys2.residual, yc[:-1], yc[-1], hi if tan[-1] >= 0 else lo, name="Omega",
                     step=step, min_step=min_step, max_step=max_step, max_points=max_points,
                     tol=tol, tangent=tan, until=rejoined, window=(lo, hi), info=info,
                     R_lam=sys2.residual_lam)  # fmt: skip
    child, stopped = _branch(sys2, Y, True, steps_per_period, t0, info["stop_reason"])
    if info.get("interrupted") or stopped:
        raise BranchInterrupted(child)
    return child


@positional_for_now("initial", "tol", "transient")
@renamed(initial="initial_state")
def gearbox_start_orbit(sys_, Omega, *, initial_state=None, tol=1e-10, transient=300):
    """Coefficients of a periodic orbit of `sys_` (a :class:`GearboxHB`) at `Omega` to start
    a branch: Newton from `initial`, else from the static deflection, else from a time
    integration of the gearbox at that speed (`transient` mesh periods, the compiled
    lateral solver), expanded in the HB's harmonics. Raises
    :class:`gearmbs.periodic.HBStartError`."""
    import dataclasses

    from ..gearbox.solver import simulate_lateral
    from .oscillator import HBStartError

    X = sys_.initial(Omega) if initial_state is None else np.asarray(initial_state, dtype=float)
    if X.shape != (sys_.size,):
        raise GearParameterError("initial_state", f"an array of shape {X.shape}",
                                 f"{sys_.size} coefficients (lines x (2H + 1))")  # fmt: skip
    X1, ok, _ = newton_solve(lambda Z: sys_.residual(Z, Omega), X, tol, 60)
    if ok:
        return X1
    cfg = sys_.config
    cfg = dataclasses.replace(cfg, operation=dataclasses.replace(
        cfg.operation, input_speed=sys_.input_speed(Omega)))  # fmt: skip
    N = 256
    r = simulate_lateral(cfg, periods=sys_.nu + 1, transient=transient, steps_per_period=N)
    q = r.coordinates[: sys_.nu * N]
    series = [q @ sys_.vectors.v, q @ sys_.vectors.vc][: sys_.lines]
    H = sys_.H
    X0 = []
    for y in series:
        c = np.fft.rfft(y / sys_.l) / len(y)
        Z = np.zeros(2 * H + 1)
        hm = min(H, len(c) - 1)
        Z[0] = c[0].real
        Z[1 : 2 * hm + 1 : 2], Z[2 : 2 * hm + 1 : 2] = 2 * c[1 : hm + 1].real, -2 * c[1 : hm + 1].imag
        X0.append(Z)
    X1, ok, _ = newton_solve(lambda Z: sys_.residual(Z, Omega), np.concatenate(X0), tol, 60)
    if ok:
        return X1
    d = series[0]
    drift = abs(float(r.coordinates[sys_.nu * N] @ sys_.vectors.v) - d[0]) / max(float(np.ptp(d)), 1e-300)
    raise HBStartError(f"no periodic orbit of period {sys_.nu} found at Omega = {Omega:g} to start "
                       f"the branch (Newton failed from the static deflection and from a time "
                       f"integration, which repeats to {drift:.2g} of its peak-to-peak after "
                       f"{transient} periods); start elsewhere, raise `harmonics`, or give `initial`")


@positional_for_now("harmonics", "samples", "subharmonic", "initial", "tol", "stability",
                    "steps_per_period")
@renamed(initial="initial_state")
@renamed(subharmonic="nu")
def gearbox_harmonic_balance(config, Omega, *, harmonics=15, samples=None, nu=1,
                             initial_state=None, tol=1e-11, stability=True, steps_per_period=256):  # fmt: skip
    """One periodic orbit of a one-mesh gearbox at the mesh frequency ratio `Omega`.

    Returns ``(coefficients, multipliers or None, GearboxHB)``: the coefficients of
    ``u = delta / l`` (and, with two flanks, then of ``delta_c / l``).
    """
    sys_ = GearboxHB(config, harmonics, samples, nu)
    X = sys_.initial(Omega) if initial_state is None else np.asarray(initial_state, float)
    X, ok, _ = newton_solve(lambda Y: sys_.residual(Y, Omega), X, tol, 60)
    if not ok:
        raise RuntimeError(f"gearbox harmonic balance did not converge at Omega = {Omega:g}; "
                           "follow the branch with gearbox_frequency_response_hb")  # fmt: skip
    mu = sys_.multipliers(X, Omega, steps_per_period=steps_per_period) if stability else None
    return X, mu, sys_
