"""The nonlinear planetary stage: forces, static load sharing, standalone RK4 solver.

Absolute coordinates, one block ``(X, Y, theta)`` per member in the order of
:attr:`PlanetaryStage.member_names` (sun, ring, carrier, planet 1 ... N): displacements
of the centre from its reference position (central members at the origin, planet n at
``a (cos psi_n, sin psi_n)``) and the absolute rotation angle. The carrier body turns;
its angle ``phi`` sets the carrier frame, in which

- planet n's nominal centre is ``a e_r(phi + psi_n)`` and ``w_n`` its displacement from it;
- the sun-planet deflection is ``d_sn = t_sn . (X_s - w_n) + r_bs (theta_s - phi)
  + r_bp (theta_n - phi)`` with ``t_sn`` normal to ``e_r(phi + psi_n - alpha_s)``, the
  ring-planet one ``d_rn = t_rn . (X_r - w_n) + r_br (theta_r - phi) - r_bp (theta_n - phi)``
  with ``t_rn`` normal to ``e_r(phi + psi_n + alpha_r)``: the deflections of the notes
  (``docs/planetary.md``) for ``phi = 0``, and exactly zero for any rigid rotation
  of the whole stage;
- the pin bearing acts on the pin-minus-planet vector resolved in the carrier frame
  (radial, tangential), pin errors included.

Mesh forces from :func:`gearmbs.mesh.mesh_force_at_phase` (the package's one formula) at
the time phase ``omega_m t - 2 pi s gamma_k`` (:meth:`PlanetaryStage.mesh_phases`, s the
sense of the sun relative to the carrier). The same :meth:`StageForces.planet` serves the
exudyn model's user functions and the standalone solver.
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..pair.backlash import contact_region, dead_zone, dead_zone_slope, make_dead_zone
from ..errors import DivergenceError, GearParameterError
from ..pair.excitation import derivative_harmonics
from ..pair.mesh import make_contact_force, mesh_excitation
from .description import CENTRAL
from .lumped import (deflection_vectors, m_orthogonal_complement, radii, rigid_rotations,
                     stage_matrices)  # fmt: skip
from ..deprecation import positional_for_now, renamed

_dz = make_dead_zone(min, max)
_contact_np = make_contact_force(dead_zone)


def _stage_and_config(config):
    from ..gearbox.description import GearboxConfig

    cfg = GearboxConfig.from_dict(config)
    if not getattr(cfg, "planetary", ()):
        raise GearParameterError("config.planetary", (), "a planetary stage")
    return cfg, cfg.planetary[0]


class StageForces:
    """Operating point and forces of a stage (absolute coordinates, see the module).

    Attributes
    ----------
    stage : PlanetaryStage
    roles : (str, str, str or None)
        Input, load and held member roles.
    speeds : dict
        Nominal absolute speeds (rad/s) of "sun", "ring", "carrier", "planet".
    omega_m : float
        Mesh frequency ``z_s |Omega_s - Omega_c|`` (rad/s).
    torques : ndarray
        External torque on each central member's rotation (N m, sun, ring, carrier).
    """

    def __init__(self, config, input_speed=None):
        from .description import check_operation

        cfg, st = _stage_and_config(config)
        self.config, self.stage = cfg, st
        op = cfg.operation
        if op.drive != "torque":
            raise GearParameterError("operation.drive", op.drive,
                                     "'torque' for a planetary stage (give input_torque; the "
                                     "speed controller is not modelled for stages yet)")  # fmt: skip
        self.roles = check_operation(st, op)
        w_in = op.input_speed if input_speed is None else float(input_speed)
        self.input_speed = w_in
        inp, load, held = self.roles
        if held is not None:
            ws, wr, wc, wp = st.speed_ratios(inp, held)
        else:
            ws = wr = wc = wp = 0.0
            if w_in > 0:
                raise GearParameterError("operation.input_speed", w_in,
                                         "0 unless a member is held (torsional_stiffness > 0)")  # fmt: skip
        self.ratios = {"sun": ws, "ring": wr, "carrier": wc, "planet": wp}
        self.speeds = {k: v * w_in for k, v in self.ratios.items()}
        rel = self.speeds["sun"] - self.speeds["carrier"]
        self.sense = 1.0 if rel >= 0 else -1.0
        self.omega_m = st.sun.teeth * abs(rel)
        # torques: the balancing one through the speed ratio (no losses)
        r_in, r_load = self.ratios[inp], self.ratios[load]
        ratio = abs(r_in / r_load) if held is not None and r_load != 0 else 1.0
        T_in = op.input_torque if op.input_torque is not None else (
            0.0 if op.load_torque is None else op.load_torque / ratio)  # fmt: skip
        T_load = op.load_torque if op.load_torque is not None else T_in * ratio
        sign_load = math.copysign(1.0, r_load) if held is not None else 1.0
        T = np.zeros(3)
        T[CENTRAL.index(inp)] += T_in
        T[CENTRAL.index(load)] -= sign_load * T_load
        self.input_torque, self.load_torque, self.torques = T_in, T_load, T
        phases = st.mesh_phases()
        names = st.mesh_names
        self.gamma = np.array([phases[n] for n in names])  # fractions of a mesh period
        self._setup()

    def _setup(self):
        st = self.stage
        self.a = st.carrier.pitch_radius
        self.rbs, self.rbr, self.rbp_s, self.rbp_r = st.base_radii
        self.psi = np.array(st.psi)
        from .lumped import mesh_damping

        self.c_mesh = mesh_damping(st)
        self.kp, self.cp = st.planet.bearing.kxx, st.planet.bearing.cxx
        self.pin_errors = np.array(st.pin_errors, float).reshape(-1, 2)
        self._mesh = []
        for ms, c in zip((st.sun_mesh, st.ring_mesh), self.c_mesh):
            slope = derivative_harmonics(ms.error, self.omega_m)
            contact = None if ms.gap_damping else dead_zone_slope
            self._mesh.append((ms.stiffness, c, ms.backlash, ms.stiffness_harmonics,
                               ms.error_mean, ms.error, slope, make_contact_force(_dz, contact)))  # fmt: skip
        masses = [st.sun, st.ring, st.carrier] + [st.planet] * st.planets
        self._K9 = np.zeros((9, 9))
        self._C9 = np.zeros((9, 9))
        for j, r in enumerate(CENTRAL):
            m = getattr(st, r)
            i = 3 * j
            self._K9[i:i + 2, i:i + 2], self._C9[i:i + 2, i:i + 2] = m.bearing.K, m.bearing.C
            self._K9[i + 2, i + 2] = m.torsional_stiffness
            self._C9[i + 2, i + 2] = m.torsional_damping
        self.mass_diagonal = np.array([v for m in masses for v in (m.mass, m.mass, m.polar_inertia)])
        self.n = len(self.mass_diagonal)

    # ---- forces ---------------------------------------------------------------------------

    def mesh_phase(self, t, k):
        """Time phase of mesh k (index into :attr:`PlanetaryStage.mesh_names`)."""
        return self.omega_m * t - 2.0 * math.pi * self.sense * self.gamma[k]

    def planet(self, n, t, qs, vs, qr, vr, qc, vc, qp, vp):
        """Forces of planet n's two meshes and pin on (sun, ring, carrier, planet).

        Arguments are the (X, Y, theta) coordinates and rates of the four members. Returns
        ``(Q, d_s, d_r, F_s, F_r, pin)``: Q the 12 generalized forces (sun, ring, carrier,
        planet blocks), the deflections and mesh forces, and the pin's (radial,
        tangential) deflection and force on the planet (spring and damper) in the carrier
        frame.
        """
        cos, sin = math.cos, math.sin
        a, psi = self.a, self.psi[n]
        phi, dphi = qc[2], vc[2]
        b0 = phi + psi
        er = (cos(b0), sin(b0))
        et = (-er[1], er[0])
        # planet displacement from its nominal place on the turning carrier
        wx = qp[0] + a * cos(psi) - a * er[0]
        wy = qp[1] + a * sin(psi) - a * er[1]
        wdx = vp[0] - a * dphi * et[0]
        wdy = vp[1] - a * dphi * et[1]
        Q = [0.0] * 12
        out = []
        for mesh, (qm, vm, off, rb, rbp, sp) in enumerate((
                (qs, vs, 0, self.rbs, self.rbp_s, -self.stage.alpha_s),
                (qr, vr, 3, self.rbr, -self.rbp_r, self.stage.alpha_r))):  # fmt: skip
            beta = b0 + sp
            nx, ny = cos(beta), sin(beta)
            tx, ty = -ny, nx
            rx, ry = qm[0] - wx, qm[1] - wy
            rdx, rdy = vm[0] - wdx, vm[1] - wdy
            d = tx * rx + ty * ry + rb * (qm[2] - phi) + rbp * (qp[2] - phi)
            dd = (-dphi * (nx * rx + ny * ry) + tx * rdx + ty * rdy + rb * (vm[2] - dphi)
                  + rbp * (vp[2] - dphi))  # fmt: skip
            km, c, bl, kh, em, eh, slope, contact_force = self._mesh[mesh]
            k = mesh * self.stage.planets + n
            # mesh_force_at_phase with its contact-force closure built once
            kk, e, e_t = mesh_excitation(self.mesh_phase(t, k), km, kh, em, eh, slope, cos)
            F = contact_force(kk, e, e_t, d, dd, c, bl)
            gphi = -(nx * rx + ny * ry) + a * (tx * et[0] + ty * et[1]) - rb - rbp
            Q[off] -= F * tx
            Q[off + 1] -= F * ty
            Q[off + 2] -= F * rb
            Q[9] += F * tx
            Q[10] += F * ty
            Q[11] -= F * rbp
            Q[8] -= F * gphi
            out += [d, F]
        # pin: W = pin - planet centre, resolved in the carrier frame
        Et, Er = self.pin_errors[n]
        Wx = qc[0] - wx + Er * er[0] + Et * et[0]
        Wy = qc[1] - wy + Er * er[1] + Et * et[1]
        # d(pin)/dphi = (a + Er) e_t - Et e_r
        px, py = (a + Er) * et[0] - Et * er[0], (a + Er) * et[1] - Et * er[1]
        Wdx = vc[0] + dphi * px - vp[0]
        Wdy = vc[1] + dphi * py - vp[1]
        dr = er[0] * Wx + er[1] * Wy
        dt = et[0] * Wx + et[1] * Wy
        ddr = er[0] * Wdx + er[1] * Wdy + dphi * (et[0] * Wx + et[1] * Wy)
        ddt = et[0] * Wdx + et[1] * Wdy - dphi * (er[0] * Wx + er[1] * Wy)
        fr = self.kp * dr + self.cp * ddr
        ft = self.kp * dt + self.cp * ddt
        # gradients of dr, dt: X_c -> e_r, e_t; X_p -> -e_r, -e_t; phi below
        gr_phi = (et[0] * Wx + et[1] * Wy) + er[0] * px + er[1] * py
        gt_phi = -(er[0] * Wx + er[1] * Wy) + et[0] * px + et[1] * py
        Fx, Fy = fr * er[0] + ft * et[0], fr * er[1] + ft * et[1]
        Q[6] -= Fx
        Q[7] -= Fy
        Q[8] -= fr * gr_phi + ft * gt_phi
        Q[9] += Fx
        Q[10] += Fy
        return Q, out[0], out[2], out[1], out[3], (dr, dt, fr, ft)

    def supports(self, q, v):
        """Generalized forces of the central members' bearings and torsional springs (9)."""
        return -(self._K9 @ q[:9] + self._C9 @ v[:9])

    def generalized_forces(self, t, q, v):
        """All forces on the absolute coordinates (external torques included)."""
        Q = np.zeros(self.n)
        Q[:9] = self.supports(q, v)
        Q[[2, 5, 8]] += self.torques
        ql, vl = q.tolist(), v.tolist()
        qs, vs, qr, vr, qc, vc = ql[0:3], vl[0:3], ql[3:6], vl[3:6], ql[6:9], vl[6:9]
        for n in range(self.stage.planets):
            p = 9 + 3 * n
            Qn = self.planet(n, t, qs, vs, qr, vr, qc, vc, ql[p:p + 3], vl[p:p + 3])[0]
            Q[:9] += Qn[:9]
            Q[p:p + 3] += Qn[9:]
        return Q

    def mesh_histories(self, t, q, v):
        """Deflections, mesh forces (samples, 2N) and pin deflections and forces (samples,
        N, 4: radial and tangential deflection, radial and tangential force)."""
        S, N = len(t), self.stage.planets
        d, F = np.zeros((S, 2 * N)), np.zeros((S, 2 * N))
        pins = np.zeros((S, N, 4))
        for i in range(S):
            for n in range(N):
                p = 9 + 3 * n
                qi, vi = q[i], v[i]
                _, ds, dr, fs, fr, pin = self.planet(n, t[i], qi[0:3], vi[0:3], qi[3:6], vi[3:6],
                                                     qi[6:9], vi[6:9], qi[p:p + 3], vi[p:p + 3])  # fmt: skip
                d[i, n], d[i, N + n], F[i, n], F[i, N + n] = ds, dr, fs, fr
                pins[i, n] = pin
        return d, F, pins

    # ---- lumped coordinates <-> absolute ---------------------------------------------------

    def from_lumped(self, x):
        """Absolute coordinates (at carrier angle 0) of a lumped-coordinate vector."""
        rc, rr, rs, rp = radii(self.stage)
        q = np.zeros(self.n)
        for j, (blk, r) in enumerate((("sun", rs), ("ring", rr), ("carrier", rc))):
            i = 3 * ("carrier", "ring", "sun").index(blk)
            q[3 * j:3 * j + 2] = x[i:i + 2]
            q[3 * j + 2] = x[i + 2] / r
        for n, psi in enumerate(self.psi):
            z, e, u = x[9 + 3 * n:12 + 3 * n]
            q[9 + 3 * n] = z * math.cos(psi) - e * math.sin(psi)
            q[10 + 3 * n] = z * math.sin(psi) + e * math.cos(psi)
            q[11 + 3 * n] = u / rp
        return q

    def lumped_transform(self):
        """T with ``q_abs = T x`` at carrier angle 0 (:meth:`from_lumped` as a matrix)."""
        return np.column_stack([self.from_lumped(e) for e in np.eye(self.n)])

    def nominal_velocities(self, q0):
        """Rates of the steady operating motion at the start: nominal spins, planets
        orbiting, translations (steady in the carrier frame) turning with the carrier."""
        W = self.speeds["carrier"]
        v = np.zeros(self.n)
        for j, r in enumerate(CENTRAL):
            v[3 * j + 2] = self.speeds[r]
            v[3 * j], v[3 * j + 1] = -W * q0[3 * j + 1], W * q0[3 * j]
        for n, psi in enumerate(self.psi):
            p = 9 + 3 * n
            X = self.a * math.cos(psi) + q0[p]
            Y = self.a * math.sin(psi) + q0[p + 1]
            v[p], v[p + 1], v[p + 2] = -W * Y, W * X, self.speeds["planet"]
        return v


# ---- static solution and load sharing ---------------------------------------------------


@dataclass
class LoadSharing:
    """Static (or time-averaged) planet loads.

    Attributes
    ----------
    sun_forces, ring_forces : ndarray
        Mesh force of each planet's sun and ring mesh (N).
    shares : ndarray
        Each planet's share of the sun mesh load, ``F_sn / sum F_s`` (sums to 1).
    K_gamma : float
        ISO 6336 mesh load factor ``N max F_sn / sum F_s``.
    pin_forces : ndarray
        (N, 2) pin bearing force on each planet (radial, tangential) in the carrier frame.
    """

    sun_forces: np.ndarray
    ring_forces: np.ndarray
    shares: np.ndarray
    K_gamma: float
    pin_forces: np.ndarray = None


@positional_for_now("pin_forces")
def load_sharing(sun_forces, ring_forces=None, *, pin_forces=None):
    """:class:`LoadSharing` from the planets' sun mesh forces (N each)."""
    F = np.asarray(sun_forces, float)
    tot = F.sum()
    if tot == 0:
        raise GearParameterError("sun_forces", F, "a loaded stage (nonzero total mesh force)")
    # the most loaded planet in the sense of the load (a driven sun loads its coast side)
    return LoadSharing(F, None if ring_forces is None else np.asarray(ring_forces, float),
                       F / tot, float(len(F) * (F * np.sign(tot)).max() / abs(tot)), pin_forces)  # fmt: skip


@dataclass
class StaticSolution:
    """Static equilibrium of the stage in the lumped coordinates (carrier frame).

    Attributes
    ----------
    x : ndarray
        Lumped coordinates (m).
    q : ndarray
        The same in absolute coordinates at carrier angle 0.
    deflections : ndarray
        (2N,) mesh deflections (sun-planet meshes first).
    sharing : LoadSharing or None
        None for an unloaded stage (no shares to speak of).
    iterations : int
    """

    x: np.ndarray
    q: np.ndarray
    deflections: np.ndarray
    sharing: LoadSharing
    iterations: int


@positional_for_now("max_iter")
def static_solution(config, carrier_speed=None, *, max_iter=50):
    """Static equilibrium under the mean torques, mean errors and pin errors.

    Newton's method on the lumped model with the meshes' force from the package's
    formula (mean stiffness, dead zone, mean error): piecewise linear, so it ends when the
    contact states repeat. At carrier speed (default the nominal one) the centripetal
    terms and the planets' centrifugal force are included. A free rigid rotation is
    held by the gauge ``R^T M x = 0``; torques that do not balance are refused.
    """
    sf = config if isinstance(config, StageForces) else StageForces(config)
    st = sf.stage
    N = st.planets
    S = stage_matrices(st)
    Vs, Vr, Pr, Pt = deflection_vectors(st)
    V = np.vstack([Vs, Vr])
    W = sf.speeds["carrier"] if carrier_speed is None else carrier_speed
    km = np.array([st.sun_mesh.stiffness] * N + [st.ring_mesh.stiffness] * N)
    b = np.array([st.sun_mesh.backlash] * N + [st.ring_mesh.backlash] * N)
    em = np.array([st.sun_mesh.error_mean] * N + [st.ring_mesh.error_mean] * N)
    K0 = S.K - (km[:, None, None] * np.einsum("ki,kj->kij", V, V)).sum(0) - W**2 * S.K_Omega
    rc, rr, rs, rp = radii(st)
    f = np.zeros(S.n)
    # torques (sun, ring, carrier) on u = r theta
    f[8] += sf.torques[0] / rs
    f[5] += sf.torques[1] / rr
    f[2] += sf.torques[2] / rc
    E = sf.pin_errors
    kp = st.planet.bearing.kxx
    f -= kp * (E[:, 1] @ Pr + E[:, 0] @ Pt)
    for n in range(N):
        f[9 + 3 * n] += st.planet.mass * W**2 * rc  # centrifugal, radial
    R = rigid_rotations(st)
    nr = R.shape[1]
    if nr and np.abs(R.T @ f).max() > 1e-9 * np.abs(R).max() * (np.abs(f).max() + 1e-300):
        raise GearParameterError("operation", (sf.input_torque, sf.load_torque),
                                 "torques that balance through the stage (the rigid rotation "
                                 "would accelerate)")  # fmt: skip
    # x = Z y: the free rigid rotations are gauged out (R^T M x = 0)
    Z = m_orthogonal_complement(S.M, R)
    K0z = Z.T @ K0 @ Z
    Vz = V @ Z
    fz = Z.T @ f
    y = np.linalg.solve(K0z + (Vz.T * km) @ Vz, fz + Vz.T @ (km * em))
    # start in contact on the side each mesh is loaded to (drive side for a positive load)
    side = np.where(Vz @ y - em >= 0, 1.0, -1.0)
    y = np.linalg.solve(K0z + (Vz.T * km) @ Vz, fz + Vz.T @ (km * (em + side * b)))

    def energy(y):
        # convex: the dead zone's integral is f^2 / 2
        return 0.5 * y @ K0z @ y - fz @ y + 0.5 * np.sum(km * dead_zone(Vz @ y - em, b) ** 2)

    def residual(y):
        return K0z @ y + Vz.T @ _contact_np(km, em, 0.0, Vz @ y, 0.0, 0.0, b) - fz

    scale = np.abs(fz).max() + 1e-300
    for it in range(1, max_iter + 1):
        d = Vz @ y
        F = _contact_np(km, em, 0.0, d, 0.0, 0.0, b)
        # a mesh in the gap gets a trace of stiffness in the step direction only, so that
        # a member free inside the backlash is moved into contact (the line search
        # limits the step); the residual, and so the solution, is exact
        slope = km * np.maximum(dead_zone_slope(d - em, b), 1e-6)
        res = K0z @ y + Vz.T @ F - fz
        step = np.linalg.lstsq(K0z + (Vz.T * slope) @ Vz, -res, rcond=None)[0]
        E0, alpha = energy(y), 1.0
        # Newton on a piecewise-quadratic energy: take the full step if it lowers the
        # residual (the energy of stiff supports is too large to compare at round-off),
        # else backtrack on the energy past a kink
        if np.abs(residual(y + step)).max() >= np.abs(res).max():
            while energy(y + alpha * step) > E0 + 1e-14 * abs(E0) and alpha > 1e-12:
                alpha *= 0.5
        y = y + alpha * step
        # piecewise linear: a full step that stays in its contact region is exact
        # (up to the round-off of the stiffest terms)
        region = contact_region(d - em, b)
        roundoff = 1e-13 * np.abs(K0z).max() * np.abs(y).max() + 1e-11 * scale
        if (alpha == 1.0 and np.array_equal(region, contact_region(Vz @ y - em, b))
                and np.abs(residual(y)).max() < roundoff) or np.abs(res).max() < roundoff:  # fmt: skip
            break
    else:
        raise GearParameterError("max_iter", max_iter,
                                 "enough Newton iterations for the static solution (the "
                                 "contact states did not settle; check the loads and backlash)")  # fmt: skip
    x = Z @ y
    d = V @ x
    F = _contact_np(km, em, 0.0, d, 0.0, 0.0, b)
    pins = np.column_stack([kp * (Pr @ x + E[:, 1]), kp * (Pt @ x + E[:, 0])])
    sharing = load_sharing(F[:N], F[N:], pin_forces=pins) if F[:N].sum() != 0 else None
    return StaticSolution(x, sf.from_lumped(x), d, sharing, it)


# ---- standalone solver -------------------------------------------------------------------


@dataclass
class PlanetaryResult:
    """Recorded part of a stage run (exudyn model or standalone solver).

    Attributes
    ----------
    t : ndarray
        Time (s).
    coordinates, velocities : ndarray
        (samples, 3 (N + 3)) absolute coordinates (see :mod:`gearmbs.planetary.dynamics`).
    member_names, mesh_names : tuple
    """

    forces: StageForces
    t: np.ndarray
    coordinates: np.ndarray
    velocities: np.ndarray
    steps_per_period: int
    wall_time: float = float("nan")
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def member_names(self):
        return self.forces.stage.member_names

    @property
    def mesh_names(self):
        return self.forces.stage.mesh_names

    def _histories(self):
        if "h" not in self._cache:
            self._cache["h"] = self.forces.mesh_histories(self.t, self.coordinates, self.velocities)
        return self._cache["h"]

    @property
    def delta(self):
        """Mesh name -> deflection history (m)."""
        d = self._histories()[0]
        return {n: d[:, k] for k, n in enumerate(self.mesh_names)}

    @property
    def mesh_force(self):
        """Mesh name -> force history (N), e.g. ``res.mesh_force["stage.sun-planet2"]``."""
        F = self._histories()[1]
        return {n: F[:, k] for k, n in enumerate(self.mesh_names)}

    @property
    def theta(self):
        """Member name -> absolute rotation angle history (rad)."""
        return {n: self.coordinates[:, 3 * j + 2] for j, n in enumerate(self.member_names)}

    @property
    def bearing_forces(self):
        """Member name -> (samples, 2) bearing force: central members the force the bearing
        puts on the member (x, y, fixed frame); planets the pin force on the planet
        (radial, tangential, carrier frame)."""
        st, q, v = self.forces.stage, self.coordinates, self.velocities
        out = {}
        for j, r in enumerate(CENTRAL):
            m = getattr(st, r)
            sl = slice(3 * j, 3 * j + 2)
            out[st.member_names[j]] = -(q[:, sl] @ np.array(m.bearing.K).T
                                        + v[:, sl] @ np.array(m.bearing.C).T)  # fmt: skip
        pins = self._histories()[2]
        for n in range(st.planets):
            out[st.member_names[3 + n]] = pins[:, n, 2:]
        return out

    @property
    def pin_deflections(self):
        """(samples, N, 2) pin deflections (radial, tangential) in the carrier frame (m)."""
        return self._histories()[2][:, :, :2]

    @property
    def load_sharing(self):
        """:class:`LoadSharing` of the time-averaged sun mesh forces."""
        F = self._histories()[1]
        N = self.forces.stage.planets
        return load_sharing(F[:, :N].mean(0), F[:, N:].mean(0))

    @property
    def load_shares(self):
        """Each planet's share of the time-averaged sun mesh load."""
        return self.load_sharing.shares

    @property
    def K_gamma_peak(self):
        """``max_t N max_n F_sn(t) / sum_n F_sn(t)``: the instantaneous mesh load factor."""
        F = self._histories()[1][:, :self.forces.stage.planets]
        F = F * np.sign(F.sum(1, keepdims=True))
        return float((F.shape[1] * F.max(1) / F.sum(1)).max())

    def to_npz(self, path):
        """Save t, coordinates, velocities, mesh deflections and forces (rows in the order of
        :attr:`mesh_names`), bearing forces and the description to ``.npz`` (atomically)."""
        from ..io import save_npz

        d, F, _ = self._histories()
        arrays = {"t": self.t, "coordinates": self.coordinates, "velocities": self.velocities,
                  "delta": d.T, "mesh_force": F.T}  # fmt: skip
        for name, f in self.bearing_forces.items():
            arrays[f"bearing_force_{name}"] = f
        return save_npz(path, arrays, gearbox=self.forces.config.to_dict(),
                        mesh_names=list(self.mesh_names), member_names=list(self.member_names),
                        steps_per_period=self.steps_per_period)  # fmt: skip

    def plot(self, **kwargs):
        """Mesh forces of all planets (:func:`gearmbs.planetary.plotting.plot_mesh_forces`)."""
        from .plotting import plot_mesh_forces

        return plot_mesh_forces(self, **kwargs)

    def contact_loss(self):
        """Mesh name -> fraction of samples with the deflection inside the backlash or on
        the back side (``d - e <= b``)."""
        st = self.forces.stage
        N = st.planets
        d = self._histories()[0]
        out = {}
        for k, n in enumerate(self.mesh_names):
            ms = st.sun_mesh if k < N else st.ring_mesh
            out[n] = float(np.mean(d[:, k] - ms.error_mean <= ms.backlash))
        return out


def check_stage_step(forces, steps_per_period):
    """Refuse a step at which explicit RK4 is unstable for the stage's highest mode
    (``omega_max h`` must stay below 2.5 of RK4's 2.83 limit)."""
    from .lumped import lumped_modes

    w = lumped_modes(forces.stage).omega.max()
    need = math.ceil(2 * math.pi / forces.omega_m * w / 2.5)
    if steps_per_period < need:
        raise GearParameterError("steps_per_period", steps_per_period,
                                 f">= {need} for a stable explicit RK4 step: the stage's highest "
                                 f"natural frequency is {w / (2 * math.pi):.4g} Hz (stiff "
                                 "bearings or torsional supports); raise steps_per_period")  # fmt: skip


SOLVERS = ("compiled", "numpy")


@positional_for_now("transient", "steps_per_period", "preload", "input_speed", "solver")
@renamed(solver="method")
def simulate_stage(config, periods=100, *, transient=300, steps_per_period=256, preload=True,
                   input_speed=None, method="compiled"):  # fmt: skip
    """Integrate the nonlinear stage with classical RK4 at fixed steps (standalone).

    Same forces as the exudyn model (:meth:`StageForces.planet`), diagonal mass matrix;
    `steps_per_period` per mesh period ``2 pi / omega_m``; starts from the static solution
    (`preload`) in the steady operating motion. ``solver="compiled"`` (numba,
    :mod:`gearmbs.planetary._kernel`) or ``"numpy"`` (the Python forces step by step; the
    tests hold the two together). Returns :class:`PlanetaryResult`.
    """
    if method not in SOLVERS:
        raise GearParameterError("method", method, f"one of {SOLVERS}")
    for name, v, lo in (("periods", periods, 1), ("transient", transient, 0),
                        ("steps_per_period", steps_per_period, 4)):  # fmt: skip
        if isinstance(v, bool) or int(v) != v or v < lo:
            raise GearParameterError(name, v, f"an integer >= {lo}")
    sf = config if isinstance(config, StageForces) else StageForces(config, input_speed)
    if sf.omega_m <= 0:
        raise GearParameterError("operation.input_speed", sf.input_speed,
                                 "> 0 to simulate (the mesh period sets the step)")  # fmt: skip
    N = int(steps_per_period)
    check_stage_step(sf, N)
    q = static_solution(sf).q if preload else np.zeros(sf.n)
    v = sf.nominal_velocities(q)
    h = 2 * math.pi / sf.omega_m / N
    steps = (int(transient) + int(periods)) * N
    first = int(transient) * N
    rec = steps - first + 1
    Q = np.zeros((rec, sf.n))
    Vv = np.zeros((rec, sf.n))
    inv_m = 1.0 / sf.mass_diagonal
    if method == "compiled":
        return _simulate_compiled(sf, q, v, h, steps, first, N)
    f = sf.generalized_forces
    t0 = time.perf_counter()
    t = 0.0
    for i in range(steps + 1):
        if i >= first:
            Q[i - first], Vv[i - first] = q, v
        if i == steps:
            break
        a1 = inv_m * f(t, q, v)
        a2 = inv_m * f(t + h / 2, q + h / 2 * v, v + h / 2 * a1)
        a3 = inv_m * f(t + h / 2, q + h / 2 * (v + h / 2 * a1), v + h / 2 * a2)
        a4 = inv_m * f(t + h, q + h * (v + h / 2 * a2), v + h * a3)
        q = q + h * (v + h / 6 * (a1 + a2 + a3))
        v = v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        t = (i + 1) * h
        if not np.all(np.isfinite(v)):
            raise DivergenceError(sf.config, t, hint="planetary stage, standalone RK4")
    wall = time.perf_counter() - t0
    tt = (first + np.arange(rec)) * h
    return PlanetaryResult(sf, tt, Q, Vv, N, wall_time=wall)


@dataclass
class PlanetaryBatch:
    """Standalone runs of a stage at several input speeds (``simulate_lateral_batch``).

    ``delta`` and ``mesh_force`` are (speeds, meshes, samples) in the order of
    :attr:`PlanetaryStage.mesh_names`; :meth:`result` gives each run's
    :class:`PlanetaryResult`.
    """

    speeds: np.ndarray
    results: list
    mesh_names: tuple

    @property
    def delta(self):
        return np.array([[r.delta[n] for n in self.mesh_names] for r in self.results])

    @property
    def mesh_force(self):
        return np.array([[r.mesh_force[n] for n in self.mesh_names] for r in self.results])

    def peak_to_peak(self, mesh=0):
        """Peak-to-peak of mesh `mesh`'s deflection per speed (m)."""
        d = self.delta[:, mesh, :]
        return d.max(axis=1) - d.min(axis=1)

    def result(self, k=0):
        return self.results[k]


@positional_for_now("periods", "transient", "steps_per_period", "record", "lyapunov", "preload",
                    "lanes")
def simulate_stage_batch(config, speeds=None, *, periods=100, transient=300, steps_per_period=256,
                         record="delta", lyapunov=False, preload=True, lanes=None):  # fmt: skip
    """:func:`simulate_stage` at each input speed (rad/s; default the nominal one), the
    stage branch of :func:`gearmbs.lateral.simulate_lateral_batch` (same arguments;
    every run keeps its full state, `lanes` does not apply)."""
    if lyapunov:
        raise GearParameterError("lyapunov", lyapunov,
                                 "False for a planetary stage (not implemented for stages yet)")  # fmt: skip
    if record not in ("delta", "state", "none"):
        raise GearParameterError("record", record, "one of 'delta', 'state', 'none'")
    cfg, st = _stage_and_config(config)
    nominal = cfg.operation.input_speed
    speeds = np.atleast_1d(np.asarray([nominal] if speeds is None else speeds, float))
    if speeds.ndim != 1 or not np.all(np.isfinite(speeds)) or np.any(speeds <= 0):
        raise GearParameterError("speeds", speeds, "positive finite input speeds (rad/s)")
    results = [simulate_stage(cfg, periods, transient=transient, steps_per_period=steps_per_period, preload=preload, input_speed=w)
               for w in speeds]  # fmt: skip
    return PlanetaryBatch(speeds, results, st.mesh_names)


def kernel_tables(sf, steps_per_period):
    """(2N, 3, 2 steps_per_period): k, e and de/dt of every mesh at the RK4 stage times
    ``t = s h / 2`` of one mesh period, from the one Fourier series at the meshes' phases."""
    from ..pair.excitation import fourier_series

    st = sf.stage
    N = st.planets
    ph0 = np.pi * np.arange(2 * steps_per_period) / steps_per_period
    tab = np.zeros((2 * N, 3, 2 * steps_per_period))
    for k in range(2 * N):
        ms = st.sun_mesh if k < N else st.ring_mesh
        ph = ph0 - 2.0 * np.pi * sf.sense * sf.gamma[k]
        slope = derivative_harmonics(ms.error, sf.omega_m)
        tab[k] = (fourier_series(ph, ms.stiffness_harmonics, ms.stiffness),
                  fourier_series(ph, ms.error, ms.error_mean), fourier_series(ph, slope, 0.0))
    return tab


def _simulate_compiled(sf, q0, v0, h, steps, first, spp):
    from .. import jit  # noqa: F401  (numba only when the compiled solver runs)
    from . import kernel as _kernel

    st = sf.stage
    N = st.planets
    rec = steps - first + 1
    Q = np.zeros((rec, sf.n))
    V = np.zeros((rec, sf.n))
    args = (N, sf.a, np.asarray(sf.psi, float), np.array([-st.alpha_s, st.alpha_r]),
            np.array([sf.rbs, sf.rbr]), np.array([sf.rbp_s, -sf.rbp_r]), np.array(sf.c_mesh),
            np.array([st.sun_mesh.backlash, st.ring_mesh.backlash]),
            np.array([st.sun_mesh.gap_damping, st.ring_mesh.gap_damping]),
            kernel_tables(sf, spp), sf.pin_errors, sf.kp, sf.cp, sf._K9, sf._C9,
            np.asarray(sf.torques, float))  # fmt: skip
    t0 = time.perf_counter()
    fail = _kernel.rk4_stage(q0, v0, h, steps, first, spp, 1.0 / sf.mass_diagonal, *args, Q, V)
    wall = time.perf_counter() - t0
    if fail >= 0:
        raise DivergenceError(sf.config, fail * h, hint="planetary stage, compiled RK4")
    tt = (first + np.arange(rec)) * h
    return PlanetaryResult(sf, tt, Q, V, spp, wall_time=wall)
