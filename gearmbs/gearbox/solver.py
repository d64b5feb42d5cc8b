"""Lateral-torsional gear systems: closed forms and the standalone compiled RK4 solver.

The standalone reference for the exudyn gearbox model, as :mod:`gearmbs.sdof` is for the
torsional pair: the linear matrices of :func:`gearmbs.assembly.assemble` (bearings,
shafts, discs, gyroscopics at the running speed) plus the nonlinear meshes (k, dead zone,
e, damping, one or two flanks, phase from time or from the gear angle) and bearing
clearances, integrated by the compiled batched kernel of :mod:`gearmbs._lateral_kernel`.

The lumped pair (gears on bearing springs, 6 DOF) also has closed forms:
:func:`lumped_pair_matrices` and the secular equation :func:`secular_equation`.
"""

import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from .assembly import DOF_NAMES, assemble, mesh_contacts
from ..pair.backlash import make_radial_dead_zone, dead_zone, dead_zone_slope, make_flank_contact
from ..errors import DivergenceError, GearParameterError
from ..pair.excitation import derivative_harmonics, fourier_series
from ..jit import kernel
from ..pair.mesh import make_contact_force, make_two_flank_forces, mesh_excitation, step_numpy
from ..results import Result
from ..deprecation import positional_for_now

_radial = make_radial_dead_zone(math.sqrt, max)

#: (accepts(config), solve(config, speeds, ...)) of descriptions another family integrates
#: (planetary stages: :mod:`gearmbs.planetary`)
BATCH_EXTENSIONS = []

TABLE_POINTS = 2048

_contact_np = make_contact_force(dead_zone)
_contact_np_gated = make_contact_force(dead_zone, dead_zone_slope)
_two_np = make_two_flank_forces(make_flank_contact(np.maximum), step_numpy)
_two_np_gated = make_two_flank_forces(make_flank_contact(np.maximum), step_numpy, dead_zone_slope)


def lumped_pair_matrices(m1, m2, I1, I2, rb1, rb2, km, bearings, alpha, psi):
    """M, K of the lumped pair, q = [x1, y1, theta1, x2, y2, theta2] (closed form).

    ``K = K_bearings + km v v^T`` with ``v = [nx, ny, rb1, -nx, -ny, rb2]``,
    ``n = (sin(alpha - psi), cos(alpha - psi))`` (radians); `bearings` is
    ``((k1xx, k1xy, k1yx, k1yy), (k2xx, k2xy, k2yx, k2yy))``.
    """
    n = (math.sin(alpha - psi), math.cos(alpha - psi))
    v = np.array([n[0], n[1], rb1, -n[0], -n[1], rb2])
    M = np.diag([m1, m1, I1, m2, m2, I2])
    K = km * np.outer(v, v)
    for g, (kxx, kxy, kyx, kyy) in enumerate(bearings):
        K[3 * g:3 * g + 2, 3 * g:3 * g + 2] += [[kxx, kxy], [kyx, kyy]]
    return M, K


def secular_equation(lam, m1, m2, me, km, k1, k2, alpha, psi):
    """Residual of the secular equation of the lumped pair on diagonal bearings.

    ``1/km - 1/(lam me) + sum_i [nx^2/(kix - lam mi) + ny^2/(kiy - lam mi)]`` with
    ``lam = omega^2``, ``k_i = (kix, kiy)``; its roots are the coupled natural frequencies
    (matrix-determinant lemma on ``det(K_b - lam M + km v v^T)``).
    """
    nx, ny = math.sin(alpha - psi), math.cos(alpha - psi)
    s = 0.0
    for (kx, ky), m in ((k1, m1), (k2, m2)):
        s += nx * nx / (kx - lam * m) + ny * ny / (ky - lam * m)
    return 1.0 / km - 1.0 / (lam * me) + s


def secular_roots(m1, m2, me, km, k1, k2, alpha, psi):
    """All roots omega^2 of :func:`secular_equation` (rad^2/s^2), by bracketing between poles."""
    from scipy.optimize import brentq

    poles = sorted({k1[0] / m1, k1[1] / m1, k2[0] / m2, k2[1] / m2})
    edges = [0.0] + poles + [10.0 * (km / me + km / m1 + km / m2 + max(poles))]
    roots = []
    for a, b in zip(edges[:-1], edges[1:]):
        lo, hi = a + 1e-12 * (b - a) + (1e-9 if a == 0 else 0), b - 1e-12 * (b - a)

        def g(lam):
            return secular_equation(lam, m1, m2, me, km, k1, k2, alpha, psi)

        if g(lo) * g(hi) < 0:
            roots.append(brentq(g, lo, hi, xtol=1e-14 * hi, rtol=1e-15, maxiter=500))
    return np.array(roots)


@dataclass
class GearboxResult(Result):
    """Recorded part of a gearbox run (standalone solver or exudyn model).

    Built from full coordinate histories; every quantity follows from them with the
    package's single formulas. Arrays over meshes are squeezed for a single mesh.

    Attributes
    ----------
    t : ndarray
        Time (s).
    coordinates, velocities : ndarray
        (samples, 6 * nodes) histories of all node coordinates (locked ones zero).
    """

    def columns(self):
        """Time (s) and, per mesh, the deflection (m) and the mesh force (N)."""
        names = [m.name for m in self.assembly.config.meshes]
        d = np.atleast_2d(self.delta)
        F = np.atleast_2d(self.mesh_force)
        cols = {"t_s": self.t}
        for i, n in enumerate(names):
            cols[f"{n}_delta_m"] = d[i]
            cols[f"{n}_force_N"] = F[i]
        return cols

    assembly: object
    t: np.ndarray
    coordinates: np.ndarray
    velocities: np.ndarray
    steps_per_period: int
    theta_ref: np.ndarray
    l: float = 1e-6
    wall_time: float = field(default=float("nan"))
    lyapunov: float = float("nan")
    input_speed: float = None

    def _squeeze(self, a):
        return a[0] if a.shape[0] == 1 else a

    def _phases(self):
        a, cfg = self.assembly, self.assembly.config
        out = []
        for k, (mv, m) in enumerate(zip(a.meshes, cfg.meshes)):
            if m.phase == "angle":
                ph = mv.teeth * mv.phase_sign * (self.coordinates[:, mv.phase_dof] - self.theta_ref[k])
                rate = mv.teeth * mv.phase_sign * self.velocities[:, mv.phase_dof]
            else:
                speed = cfg.operation.input_speed if self.input_speed is None else self.input_speed
                w = mesh_frequency_at(cfg, m, speed)
                ph, rate = w * self.t, np.full_like(self.t, w)
            out.append((ph, rate))
        return out

    @property
    def delta(self):
        """Mesh deflection ``v.q`` (m), per mesh: the drive flank's (for the one-line
        model under a reversed load, along its coast line, ``-v_c.q``; see
        :class:`gearmbs.assembly.MeshVectors`)."""
        return self._squeeze(np.array([self.coordinates @ mv.v for mv in self.assembly.meshes]))

    x = delta

    @property
    def e(self):
        """Static transmission error at each mesh's phase (m)."""
        cfg = self.assembly.config
        return self._squeeze(np.array([fourier_series(ph, m.error, m.error_mean)
                                       for (ph, _), m in zip(self._phases(), cfg.meshes)]))  # fmt: skip

    @property
    def q(self):
        """``delta - e`` (m), the q of Eq. 6 along the line of action."""
        return self.delta - self.e

    def _contact_forces(self):
        # the force of every contact (each mesh, or each of its face-width slices)
        a, cfg = self.assembly, self.assembly.config
        phases = self._phases()
        out = []
        for c in mesh_contacts(a):
            (ph, rate), m = phases[c.mesh], cfg.meshes[c.mesh]
            x = contact_excitation(c, m)
            k, e, e_t = mesh_excitation(ph, c.km, x.stiffness_harmonics, x.error_mean,
                                        m.error, derivative_harmonics(m.error, 1.0), np.cos,
                                        rate)  # fmt: skip
            d, dd = self.coordinates @ c.v, self.velocities @ c.v
            if m.flanks == "two":
                dc, ddc = self.coordinates @ c.vc, self.velocities @ c.vc
                two = _two_np if m.gap_damping else _two_np_gated
                fd, fc = two(k, e, e_t, d, dd, dc, ddc, c.c, c.backlash)
                out.append((c.mesh, fd - fc))
            else:
                one = _contact_np if m.gap_damping else _contact_np_gated
                out.append((c.mesh, one(k, e, e_t, d, dd, c.c, c.backlash)))
        return out

    @property
    def mesh_force(self):
        """Mesh force along the line of action (N): the one-line force, or ``F_d - F_c``
        (summed over the face-width slices)."""
        forces = self._contact_forces()
        out = []
        for k in range(len(self.assembly.meshes)):
            mine = [f for j, f in forces if j == k]
            out.append(mine[0] if len(mine) == 1 else np.sum(mine, axis=0))
        return self._squeeze(np.array(out))

    def _mesh_index(self, mesh):
        names = [mv.name for mv in self.assembly.meshes]
        if isinstance(mesh, str):
            if mesh not in names:
                raise GearParameterError("mesh", mesh, f"one of {names}")
            return names.index(mesh)
        if isinstance(mesh, bool) or not isinstance(mesh, int) or not 0 <= mesh < len(names):
            raise GearParameterError("mesh", mesh, f"a mesh name or an index in [0, {len(names)})")
        return mesh

    def face_load(self, mesh=0):
        """Load per face-width slice over time, ``(samples, slices)`` (N, in the drive
        convention of :attr:`mesh_force`; the rows sum to it). One column for a mesh of
        one slice."""
        k = self._mesh_index(mesh)
        return np.column_stack([f for j, f in self._contact_forces() if j == k])

    def face_load_factor(self, mesh=0):
        """Face load factor ``K_H_beta = w_max / w_m`` (ISO 6336-1: peak over mean load
        per unit face width) at each sample, ``(samples,)``: ``n max_j |F_j| / |sum_j F_j|``
        over the loaded flank's slices. NaN where the mesh carries no load (the teeth
        apart: the factor is undefined there)."""
        w = self.face_load(mesh)
        total = w.sum(axis=1)
        out = np.full(len(total), np.nan)
        on = np.abs(total) > 0
        sgn = np.sign(total[on])[:, None]
        out[on] = w.shape[1] * np.max(w[on] * sgn, axis=1) / np.abs(total[on])
        return out

    @property
    def omega0(self):
        mv = self.assembly.meshes[0]
        return math.sqrt(mv.km / mv.me)

    @property
    def tau(self):
        """``omega0 t`` with omega0 = sqrt(km/me) of the first mesh."""
        return self.t * self.omega0

    @property
    def u(self):
        """``q / l`` (dimensionless, Eq. 13)."""
        return self.q / self.l

    def _node_xy(self, i, rates=False):
        src = self.velocities if rates else self.coordinates
        return src[:, [6 * i, 6 * i + 1]]

    @property
    def gear_displacements(self):
        """{gear: (samples, 2) centre displacement (x, y) (m)}."""
        return {g: self._node_xy(i) for g, i in self.assembly.gear_node.items()}

    @property
    def theta(self):
        """{gear: rotation angle about +z (rad)}."""
        return {g: self.coordinates[:, 6 * i + 5] for g, i in self.assembly.gear_node.items()}

    @property
    def omega(self):
        """{gear: angular speed about +z (rad/s)}."""
        return {g: self.velocities[:, 6 * i + 5] for g, i in self.assembly.gear_node.items()}

    @property
    def bearing_forces(self):
        """{bearing: (samples, 2) force (Fx, Fy) the journal puts on the housing (N)}.

        ``K u + C u'``; with a clearance, K acts on the deflection beyond it.
        """
        out = {}
        for b, i in self.assembly.bearings:
            u, ud = self._node_xy(i), self._node_xy(i, True)
            if b.clearance > 0:
                s = np.vectorize(_radial, otypes=[float])(u[:, 0], u[:, 1], b.clearance)
                u = u * s[:, None]
            out[b.name] = u @ np.array(b.K).T + ud @ np.array(b.C).T
        return out

    def poincare(self):
        """``(u, du/dtau)`` of the first mesh once per mesh period."""
        N = self.steps_per_period
        u = np.atleast_2d(self.u)[0]
        du = np.gradient(u, self.tau)
        return u[::N].copy(), du[::N].copy()

    def coordinate(self, node, name):
        """History of coordinate `name` (``"ux"``..``"rz"``) of node index `node`."""
        return self.coordinates[:, 6 * node + DOF_NAMES.index(name)]

    def to_npz(self, path):
        """Save t, coordinates, delta, mesh force and the gearbox description to ``.npz``."""
        from ..io import save_npz

        arrays = {"t": self.t, "coordinates": self.coordinates, "velocities": self.velocities,
                  "delta": np.atleast_2d(self.delta), "mesh_force": np.atleast_2d(self.mesh_force)}  # fmt: skip
        for name, f in self.bearing_forces.items():
            arrays[f"bearing_force_{name}"] = f
        return save_npz(path, arrays, gearbox=self.assembly.config.to_dict(),
                        steps_per_period=self.steps_per_period)  # fmt: skip

    def plot(self, **kwargs):
        """DTE history, spectrum over mesh orders and bearing forces
        (:func:`gearmbs.plotting.plot_gearbox_result`)."""
        from ..plotting import plot_gearbox_result

        return plot_gearbox_result(self, **kwargs)


def contact_excitation(contact, mesh):
    """The excitation of a :class:`gearmbs.gearbox.assembly.Contact` of `mesh`, as an object
    with the :class:`MeshSpec` fields :func:`excitation_tables` and
    :func:`gearmbs.pair.mesh.mesh_excitation` read: the mesh itself for a one-slice mesh."""
    if (contact.stiffness_harmonics is mesh.stiffness_harmonics and contact.km == mesh.stiffness
            and contact.error_mean == mesh.error_mean):  # fmt: skip
        return mesh
    return SimpleNamespace(stiffness=contact.km, stiffness_harmonics=contact.stiffness_harmonics,
                           error_mean=contact.error_mean, error=mesh.error,
                           backlash=contact.backlash)  # fmt: skip


def excitation_tables(mesh, points=TABLE_POINTS):
    """Periodic tables over one mesh cycle: k - km, dk/dphase, e, de/dphase, d2e/dphase2."""
    ph = np.linspace(0.0, 2 * np.pi, points, endpoint=False)
    kh, eh = mesh.stiffness_harmonics, mesh.error
    return (fourier_series(ph, kh, 0.0), fourier_series(ph, derivative_harmonics(kh, 1.0)),
            fourier_series(ph, eh, mesh.error_mean), fourier_series(ph, derivative_harmonics(eh, 1.0)),
            fourier_series(ph, derivative_harmonics(eh, 1.0, order=2)))  # fmt: skip


def stage_tables(mesh, steps_per_period):
    """k - km, e and de/dphase at the 2N RK4 stage phases ``pi s / N`` of a mesh cycle."""
    ph = np.pi * np.arange(2 * steps_per_period) / steps_per_period
    return np.array([fourier_series(ph, mesh.stiffness_harmonics, 0.0),
                     fourier_series(ph, mesh.error, mesh.error_mean),
                     fourier_series(ph, derivative_harmonics(mesh.error, 1.0))])  # fmt: skip


@positional_for_now("preload")
def initial_state(assembly, input_speed=None, *, preload=True):
    """Full coordinates and velocities at the start: static preload, every rotor at its
    ratio of `input_speed` (rad/s; default the nominal one)."""
    if input_speed is None:
        input_speed = assembly.config.operation.input_speed
    q = assembly.static_state() if preload else np.zeros(assembly.n)
    v = np.zeros(assembly.n)
    for nd in assembly.nodes:
        v[6 * nd.index + 5] = input_speed * assembly.config.speed_ratio(nd.rotor)
    return q, v


def dimensionless_start(assembly, l=1e-6):
    """The dimensionless state ``(u0, du0)`` of Eq. 13 at the start of a gearbox run.

    The static preload with zero deflection rate, seen along the first mesh:
    ``u0 = (v.q0 - e(0)) / l`` and ``du0 = -e'(0) / (l omega0)``; give it as
    ``initial_state`` to the SDOF solver or the torsional exudyn model to start them in
    the same state (the rigid-bearing comparisons do).
    """
    q0 = assembly.static_state()
    m, mv = assembly.config.meshes[0], assembly.meshes[0]
    e0 = fourier_series(0.0, m.error, m.error_mean)
    e0_t = fourier_series(0.0, derivative_harmonics(m.error, assembly.config.mesh_frequency(m)))
    return ((mv.v @ q0 - e0) / l, -e0_t / (l * math.sqrt(mv.km / mv.me)))


def controller_gains(assembly):
    """(kc, cc, dof) of the input speed controller, or zeros for a torque drive."""
    cfg = assembly.config
    op = cfg.operation
    if op.drive != "speed":
        return 0.0, 0.0, assembly.input_dof
    Iin = assembly.M[assembly.input_dof, assembly.input_dof]
    mv = assembly.meshes[0] if assembly.meshes else None
    w_ref = 0.3 * math.sqrt(mv.km / mv.me) if mv else 100.0
    kc = op.controller_stiffness if op.controller_stiffness is not None else Iin * w_ref**2
    cc = op.controller_damping if op.controller_damping is not None else 2 * math.sqrt(kc * Iin)
    return kc, cc, assembly.input_dof


def _rigid_projector(M, R):
    """``I - R (R^T M R)^-1 R^T M``: removes the rigid rotation R from a perturbation."""
    return np.eye(M.shape[0]) - R @ np.linalg.solve(R.T @ M @ R, R.T @ M)


def max_frequency(assembly):
    """Highest natural frequency (rad/s) of the linear system: it sets the explicit RK4
    step limit ``h omega_max < 2.78``."""
    import scipy.linalg as sla

    # general problem: cross-coupled bearings make K non-symmetric (eigh would read one
    # triangle); the largest |lambda| bounds the explicit step either way
    w2 = sla.eigvals(assembly.reduced(assembly.K), assembly.reduced(assembly.M))
    return float(np.sqrt(np.abs(w2).max()))


def mesh_frequency_at(config, mesh, input_speed):
    """Mesh frequency (rad/s) of `mesh` at `input_speed`: ``z1 |ratio| input_speed``."""
    return config.gear(mesh.driving).teeth * abs(config.speed_ratio(config.rotor(mesh.driving))) * input_speed


def check_rk4_step(assembly, steps_per_period, input_speed):
    """Raise a clear error when RK4 would be unstable at this step (see :func:`max_frequency`)."""
    w = max_frequency(assembly)
    T = 2 * math.pi / mesh_frequency_at(assembly.config, assembly.config.meshes[0], input_speed)
    need = math.ceil(T * w / 2.5)
    if steps_per_period < need:
        raise GearParameterError(
            "steps_per_period", steps_per_period,
            f">= {need} for a stable explicit RK4 step: the highest natural frequency is "
            f"{w / (2 * math.pi):.4g} Hz (stiff bearings, or short shaft elements: their axial "
            "and torsional modes); raise steps_per_period or use fewer/longer elements")  # fmt: skip


@positional_for_now("periods", "transient", "steps_per_period", "record", "lyapunov", "preload",
                    "lanes")
def simulate_lateral_batch(config, speeds=None, *, periods=100, transient=300,
                           steps_per_period=256, record="delta", lyapunov=False,
                           preload=True, lanes=None):  # fmt: skip
    """Integrate the gearbox at several input speeds in parallel (compiled RK4).

    Parameters
    ----------
    config : dict, GearboxConfig or Assembly
    speeds : array_like, optional
        Input speeds (rad/s); default the nominal one. Mesh frequencies, gyroscopics,
        initial spin and the time step (`steps_per_period` per period of the first mesh)
        follow each speed; torques stay as configured.
    record : {"delta", "state", "none"}
        Mesh deflections and forces at every step, or also every coordinate (memory:
        samples x 12 x free coordinates per member), or Poincare sections only.
    lyapunov : bool
        Largest Lyapunov exponent (1/s) from a companion trajectory.
    lanes : int, optional
        Speeds integrated side by side per core (default
        ``gearmbs._lateral_kernel.LANES``, or fewer for a small batch); any value gives the
        same results to the bit.

    Returns
    -------
    LateralBatch
    """
    for accepts, solve in BATCH_EXTENSIONS:  # systems modelled by other families
        if accepts(config):
            return solve(config, speeds, periods=periods, transient=transient,
                         steps_per_period=steps_per_period, record=record, lyapunov=lyapunov,
                         preload=preload, lanes=lanes)  # fmt: skip
    a = config if hasattr(config, "meshes") and hasattr(config, "M") else assemble(config)
    cfg = a.config
    if not a.meshes:
        raise GearParameterError("config.meshes", [], "at least one mesh")
    for name, v, lo in (("periods", periods, 1), ("transient", transient, 0),
                        ("steps_per_period", steps_per_period, 4)):  # fmt: skip
        if isinstance(v, bool) or int(v) != v or v < lo:
            raise GearParameterError(name, v, f"an integer >= {lo}")
    if record not in ("delta", "state", "none"):
        raise GearParameterError("record", record, "one of 'delta', 'state', 'none'")
    nominal = cfg.operation.input_speed
    speeds = np.atleast_1d(np.asarray([nominal] if speeds is None else speeds, float))
    if speeds.ndim != 1 or not np.all(np.isfinite(speeds)) or np.any(speeds <= 0):
        raise GearParameterError("speeds" if nominal > 0 or speeds is None else "speeds", speeds,
                                 "positive finite input speeds (rad/s; set "
                                 "operation.input_speed > 0 to simulate at the nominal one)")  # fmt: skip
    free = a.free
    n = len(free)
    B = len(speeds)
    N = int(steps_per_period)
    # the slowest member has the longest step
    check_rk4_step(a, N, speeds.min())
    Mr = a.reduced(a.M)
    Minv = np.linalg.inv(Mr)
    # meshes and clearance bearings are evaluated nonlinearly in the kernel
    Klin = a.K.copy()
    Clin = a.C.copy()
    for mv in a.meshes:
        if mv.slices == 1:
            Klin -= mv.km * np.outer(mv.line, mv.line)
            Clin -= mv.c * np.outer(mv.line, mv.line)
        else:  # the assembly's (k / n) sum_j w_j w_j^T
            W = mv.lines
            Klin -= (mv.km / mv.slices) * (W.T @ W)
            Clin -= (mv.c / mv.slices) * (W.T @ W)
    # the kernel evaluates contacts: each mesh, or each face-width slice of it
    contacts = mesh_contacts(a)
    owner = np.array([c.mesh for c in contacts], np.int64)
    brg = [(b, i) for b, i in a.bearings if b.clearance > 0]
    for b, i in brg:
        xy = [6 * i, 6 * i + 1]
        Klin[np.ix_(xy, xy)] -= np.array(b.K)
        Clin[np.ix_(xy, xy)] -= np.array(b.C)
    pos = {g: k for k, g in enumerate(free)}
    brg_idx = np.array([[pos[6 * i], pos[6 * i + 1]] for _, i in brg], np.int64).reshape(-1, 2)
    brg_K = np.array([b.K for b, _ in brg], float).reshape(-1, 2, 2)
    brg_C = np.array([b.C for b, _ in brg], float).reshape(-1, 2, 2)
    brg_c = np.array([b.clearance for b, _ in brg], float)
    Kr = a.reduced(Klin)
    D = np.empty((B, n, n))
    f = np.empty((B, n))
    q0 = np.empty((B, n))
    v0 = np.empty((B, n))
    h = np.empty(B)
    nm = len(a.meshes)
    omega_e = np.empty((B, nm))
    theta_ref = np.empty((B, nm))
    ctrl = np.zeros((B, 5))
    kc, cc, cdof = controller_gains(a)
    s_in = cfg.sense(cfg.input_rotor)
    for k, s in enumerate(speeds):
        D[k] = a.reduced(Clin + a.gyroscopic(s))
        f[k] = a.reduced(a.f)
        qf, vf = initial_state(a, s, preload=preload)
        q0[k], v0[k] = qf[free], vf[free]
        for m, mm in enumerate(cfg.meshes):
            omega_e[k, m] = mesh_frequency_at(cfg, mm, s)
            theta_ref[k, m] = qf[a.meshes[m].phase_dof]
        h[k] = 2 * math.pi / omega_e[k, 0] / N
        if kc or cc:
            ctrl[k] = (kc, cc, s_in * s, qf[cdof], pos[cdof])
    V = np.array([c.v[free] for c in contacts])
    Vc = np.array([c.vc[free] for c in contacts])
    specs = [contact_excitation(c, cfg.meshes[c.mesh]) for c in contacts]
    tabs = [excitation_tables(m) for m in specs]
    ktab, kdtab, etab, edtab, eddtab = (np.array([t[j] for t in tabs]) for j in range(5))
    # time-phase meshes at the first mesh's frequency: exact values at the 2N stage phases
    w0 = cfg.mesh_frequency(cfg.meshes[0])
    staged = np.array([m.phase == "time" and math.isclose(cfg.mesh_frequency(m), w0, rel_tol=1e-15)
                       for m in cfg.meshes])[owner]  # fmt: skip
    stab = np.array([stage_tables(m, N) for m in specs])
    n_skip, n_rec = int(transient) * N, int(periods) * N
    rec_idx = np.arange(n, dtype=np.int64)
    S = n_rec + 1
    traj = np.empty((B, S if record == "state" else 0, 2 * n))
    dl = np.empty((B, len(contacts), S if record != "none" else 0))
    fr = np.empty_like(dl)
    poinc = np.empty((B, int(periods) + 1, 2 * n))
    lyap = np.full(B, np.nan)
    fail = np.full(B, -1, np.int64)
    kern = kernel("gearbox")
    if lanes is None:
        lanes = min(kern.LANES, B)
    elif isinstance(lanes, bool) or int(lanes) != lanes or lanes < 1:
        raise GearParameterError("lanes", lanes, "a positive integer")

    # the kernel takes the linear part premultiplied by M^-1, as one sparse [MK, MD]
    # (exact zeros dropped: the lumped pair's is block-diagonal, FE shafts are banded)
    MK = Minv @ Kr
    MD = np.einsum("ab,kbc->kac", Minv, D)
    Mf = f @ Minv.T
    A = np.concatenate([np.broadcast_to(MK, MD.shape), MD], axis=2)
    pattern = np.any(A != 0.0, axis=0)
    rowptr = np.concatenate([[0], np.cumsum(pattern.sum(axis=1))]).astype(np.int64)
    rows, cols = np.nonzero(pattern)
    vals = np.ascontiguousarray(A[:, rows, cols])
    kern.rk4_lateral_batch(q0, v0, h, n_skip, n_rec, N, Minv, rowptr, cols.astype(np.int64),
                           vals, Mf, V, Vc,
                           np.array([c.km for c in contacts]), np.array([c.c for c in contacts]),
                           np.array([c.backlash for c in contacts]),
                           np.array([m.flanks == "two" for m in cfg.meshes])[owner],
                           np.array([m.phase == "angle" for m in cfg.meshes])[owner],
                           np.array([pos[mv.phase_dof] for mv in a.meshes], np.int64)[owner],
                           np.array([mv.phase_sign for mv in a.meshes], float)[owner],
                           np.array([mv.teeth for mv in a.meshes], float)[owner],
                           np.ascontiguousarray(theta_ref[:, owner]),
                           np.ascontiguousarray(omega_e[:, owner]),
                           ktab, kdtab, etab, edtab, eddtab, brg_idx, brg_K, brg_C, brg_c, ctrl,
                           rec_idx, traj, dl, fr, poinc, 1e-9 if lyapunov else 0.0,
                           _rigid_projector(Mr, a.rigid_rotation()), lyap, fail, V @ Minv.T,
                           Vc @ Minv.T, staged, stab,
                           np.array([m.gap_damping for m in cfg.meshes])[owner], int(lanes))  # fmt: skip
    contact_force = None
    if len(contacts) > nm:  # per mesh: the mean slice deflection (v.q), the summed force
        contact_force = fr
        dl = np.stack([dl[:, owner == k].mean(axis=1) for k in range(nm)], axis=1)
        fr = np.stack([fr[:, owner == k].sum(axis=1) for k in range(nm)], axis=1)
    return LateralBatch(a, speeds, h, N, n_skip, traj, dl, fr, poinc, lyap, fail, theta_ref,
                        contact_force)  # fmt: skip


@dataclass
class LateralBatch(Result):
    """Results of :func:`simulate_lateral_batch`, one row per input speed.

    ``delta`` and ``mesh_force`` are (speeds, meshes, samples); ``poincare_state`` the free
    state once per mesh period; ``lyapunov`` in 1/s; ``failed`` the first non-finite step
    (-1 if none); ``contact_force`` (speeds, contacts, samples) the force of every
    face-width slice (:func:`gearmbs.gearbox.assembly.mesh_contacts`) when a mesh has
    several, else None.
    """

    def columns(self):
        """Per input speed (rad/s, rpm): each mesh's deflection peak-to-peak and RMS (m)."""
        cols = {"speed_rad_s": self.speeds, "speed_rpm": self.speeds * 60 / (2 * np.pi)}
        if self.delta.shape[2]:
            for i, m in enumerate(self.assembly.config.meshes):
                cols[f"{m.name}_delta_pp_m"] = self.peak_to_peak(i)
                cols[f"{m.name}_delta_rms_m"] = self.rms(i)
        return cols

    assembly: object
    speeds: np.ndarray
    h: np.ndarray
    steps_per_period: int
    n_skip: int
    state: np.ndarray
    delta: np.ndarray
    mesh_force: np.ndarray
    poincare_state: np.ndarray
    lyapunov: np.ndarray
    failed: np.ndarray
    theta_ref: np.ndarray
    contact_force: np.ndarray = None

    def peak_to_peak(self, mesh=0):
        """Peak-to-peak of the mesh deflection per speed (m)."""
        d = self.delta[:, mesh, :]
        return d.max(axis=1) - d.min(axis=1)

    def rms(self, mesh=0):
        """RMS of the mesh deflection about its mean per speed (m)."""
        return self.delta[:, mesh, :].std(axis=1)

    def result(self, k=0):
        """Member k as a :class:`GearboxResult` (needs ``record="state"``)."""
        if self.state.shape[1] == 0:
            raise GearParameterError("record", "delta", "'state' to rebuild full results")
        if self.failed[k] >= 0:
            raise DivergenceError(self.assembly.config, float(self.failed[k] * self.h[k]),
                                  hint="the lateral-torsional state became non-finite")  # fmt: skip
        a = self.assembly
        free = a.free
        S = self.state.shape[1]
        Q = np.zeros((S, a.n))
        Qd = np.zeros((S, a.n))
        n = len(free)
        Q[:, free] = self.state[k, :, :n]
        Qd[:, free] = self.state[k, :, n:]
        t = (self.n_skip + np.arange(S)) * self.h[k]
        return GearboxResult(a, t, Q, Qd, self.steps_per_period, self.theta_ref[k],
                             lyapunov=float(self.lyapunov[k]),
                             input_speed=float(self.speeds[k]))  # fmt: skip


@positional_for_now("transient", "steps_per_period", "lyapunov", "preload")
def simulate_lateral(config, periods=100, *, transient=300, steps_per_period=256, lyapunov=False,
                     preload=True):  # fmt: skip
    """One run of the standalone lateral-torsional solver; returns a :class:`GearboxResult`."""
    b = simulate_lateral_batch(config, None, periods=periods, transient=transient, steps_per_period=steps_per_period, record="state",
                               lyapunov=lyapunov, preload=preload)  # fmt: skip
    return b.result(0)
