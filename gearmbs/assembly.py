"""Linear matrices of a geared rotor-bearing system, assembled in plain NumPy.

From a :class:`gearmbs.gearbox.GearboxConfig`: nodes with six coordinates each
(``[ux, uy, uz, rx, ry, rz]``, as exudyn's ``NodeRigidBodyRxyz``), Timoshenko shaft
elements (:mod:`gearmbs.beam`), rigid discs, bearings and the mesh in contact with its
mean stiffness ``km v v^T``. The standalone lateral-torsional solver
(:mod:`gearmbs.lateral`) integrates these matrices; the exudyn model
(:mod:`gearmbs.mbs.gearbox`) is built from the same description by its own builders and
checked against them, as the tests do.
"""

import math
from dataclasses import dataclass

import numpy as np

from .beam import disc_matrices, timoshenko_element
from .errors import GearParameterError
from .gearbox import GearboxConfig

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")
#: coordinate groups used to name mode kinds
GROUPS = {"lateral": (0, 1, 3, 4), "axial": (2,), "torsional": (5,)}


@dataclass
class Node:
    """One station: its carrier (shaft or gear name), axial position (m), index."""

    carrier: str
    z: float
    index: int


@dataclass
class MeshVectors:
    """Mesh kinematics on the global coordinates (length n each).

    ``delta = v.q`` (drive flank), ``delta_c = vc.q`` (coast flank); ``phase_dof`` is the
    driving gear's rotation coordinate, ``phase_sign`` its running sense.
    """

    name: str
    v: np.ndarray
    vc: np.ndarray
    km: float
    c: float
    nodes: tuple
    phase_dof: int
    phase_sign: int
    teeth: int
    me: float


@dataclass
class Assembly:
    """Assembled linear system on all node coordinates (6 per node).

    Attributes
    ----------
    M, K, C : ndarray
        Mass, stiffness (bearings, shafts, meshes at km) and damping (bearings, meshes).
    G : dict
        Gyroscopic matrix per unit spin speed of each carrier.
    locked : ndarray of int
        Coordinates held at zero (uz, rx, ry of gears carried by bearings; uz of shafts at
        their thrust bearing).
    f : ndarray
        Constant load vector: input and load torques.
    meshes : list of MeshVectors
    bearings : list of (BearingSpec, node index)
    """

    config: GearboxConfig
    nodes: list
    gear_node: dict
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    G: dict
    locked: np.ndarray
    f: np.ndarray
    meshes: list
    bearings: list
    input_dof: int
    load_dof: int

    @property
    def n(self):
        return 6 * len(self.nodes)

    @property
    def free(self):
        """Indices of the coordinates that are not locked."""
        mask = np.ones(self.n, bool)
        mask[self.locked] = False
        return np.flatnonzero(mask)

    def dof(self, node, name):
        """Global index of coordinate `name` (``"ux"``..``"rz"``) of node index `node`."""
        return 6 * node + DOF_NAMES.index(name)

    def gyroscopic(self, input_speed):
        """``sum_c Omega_c G_c`` with every carrier at its ratio of `input_speed` (rad/s)."""
        out = np.zeros((self.n, self.n))
        for carrier, Gc in self.G.items():
            out += input_speed * self.config.speed_ratio(carrier) * Gc
        return out

    def rigid_rotation(self):
        """The rigid rotation of the gear train on the free coordinates (one column).

        Every node's rz turns by its carrier's signed speed ratio, so no mesh deflects and
        no shaft twists; it is the null vector of K that the modal solvers take out
        exactly (a threshold on small eigenvalues cannot tell it from soft physical modes
        next to very stiff bearings).
        """
        r = np.zeros(self.n)
        for nd in self.nodes:
            r[6 * nd.index + 5] = self.config.speed_ratio(nd.carrier)
        return r[self.free][:, None]

    def reduced(self, A):
        """`A` restricted to the free coordinates (matrix or vector)."""
        f = self.free
        return A[np.ix_(f, f)] if A.ndim == 2 else A[f]

    def linear_mesh_offset(self):
        """Load vector of the meshes' dead-zone and mean-error offsets in drive contact.

        ``F = km (delta - e_m - b)`` gives ``-F v = -km v v^T q + km (e_m + b) v``.
        """
        out = np.zeros(self.n)
        for mv, m in zip(self.meshes, self.config.meshes):
            out += mv.km * (m.error_mean + m.backlash) * mv.v
        return out

    def static_state(self):
        """Static deflection under the mean torques, meshes in drive-flank contact.

        The rigid rotation is fixed by holding the input coordinate (its reaction is the
        input torque that balances the load). Returns the full coordinate vector (m, rad).
        With no load torque the meshes are not loaded and the result is zero.
        """
        q = np.zeros(self.n)
        load = self.config.load_torque
        if load == 0.0 and self.config.input_torque == 0.0:
            return q
        side = 1.0 if load >= 0 else -1.0
        f = self.f.copy()
        for mv, m in zip(self.meshes, self.config.meshes):
            f += mv.km * (m.error_mean + side * m.backlash) * mv.v
        keep = np.setdiff1d(self.free, [self.input_dof])
        Kr = self.K[np.ix_(keep, keep)]
        q[keep] = np.linalg.solve(Kr, f[keep])
        return q

    def mesh_forces(self, q):
        """Linear (drive-contact) mesh forces ``km (v.q - e_m - b)`` at the state q (N)."""
        return np.array([mv.km * (mv.v @ q - m.error_mean - m.backlash)
                         for mv, m in zip(self.meshes, self.config.meshes)])  # fmt: skip


def _stations(shaft, config):
    L = shaft.length
    pts = list(np.linspace(0.0, L, shaft.elements + 1))
    pts += [g.position for g in config.gears if g.shaft == shaft.name]
    pts += [b.position for b in config.bearings if b.shaft == shaft.name]
    pts.sort()
    out = [pts[0]]
    for p in pts[1:]:
        if p - out[-1] > 1e-9 * L:
            out.append(p)
        else:
            out[-1] = out[-1] if out[-1] in (0.0, L) else p
    return out


def _node_at(nodes, carrier, z):
    best = min((nd for nd in nodes if nd.carrier == carrier), key=lambda nd: abs(nd.z - z))
    return best.index


def assemble(config):
    """Assemble the linear system of `config` (dict, TOML layout, or GearboxConfig)."""
    config = GearboxConfig.from_dict(config)
    if getattr(config, "planetary", ()):
        raise GearParameterError("config.planetary", [st.name for st in config.planetary],
                                 "absent here: planetary stages are modelled by "
                                 "gm.mbs.GearboxModel, gm.lateral.simulate_lateral_batch, "
                                 "gm.frequency_response_hb and gearmbs.planetary")  # fmt: skip
    nodes = []
    for s in config.shafts:
        for z in _stations(s, config):
            nodes.append(Node(s.name, float(z), len(nodes)))
    for g in config.gears:
        if g.shaft is None:
            nodes.append(Node(g.name, 0.0, len(nodes)))
    n = 6 * len(nodes)
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    G = {c: np.zeros((n, n)) for c in config.carriers}
    locked = []
    for s in config.shafts:
        idx = [nd.index for nd in nodes if nd.carrier == s.name]
        for a, b in zip(idx[:-1], idx[1:]):
            Me, Ke, Ge = timoshenko_element(nodes[b].z - nodes[a].z, s.outer_diameter,
                                            s.inner_diameter, s.E, s.G, s.density)  # fmt: skip
            sl = np.r_[6 * a:6 * a + 6, 6 * b:6 * b + 6]
            M[np.ix_(sl, sl)] += Me
            K[np.ix_(sl, sl)] += Ke
            G[s.name][np.ix_(sl, sl)] += Ge
    gear_node = {}
    for g in config.gears:
        i = _node_at(nodes, g.shaft, g.position) if g.shaft else _node_at(nodes, g.name, 0.0)
        gear_node[g.name] = i
        Md, Gd = disc_matrices(g.mass, g.polar_inertia, g.diametral_inertia)
        sl = slice(6 * i, 6 * i + 6)
        M[sl, sl] += Md
        G[config.carrier(g.name)][sl, sl] += Gd
        if g.shaft is None:
            locked += [6 * i + 2, 6 * i + 3, 6 * i + 4]
    bearings = []
    for b in config.bearings:
        i = gear_node[b.gear] if b.gear else _node_at(nodes, b.shaft, b.position)
        if b.rigid:
            locked += [6 * i, 6 * i + 1]
            continue
        bearings.append((b, i))
        xy = [6 * i, 6 * i + 1]
        K[np.ix_(xy, xy)] += np.array(b.K)
        C[np.ix_(xy, xy)] += np.array(b.C)
        K[6 * i + 2, 6 * i + 2] += b.kzz
    for s in config.shafts:
        mine = [b for b in config.bearings if b.shaft == s.name]
        if not any(b.kzz > 0 for b in mine):
            locked.append(6 * _node_at(nodes, s.name, mine[0].position) + 2)
    meshes = []
    for m in config.meshes:
        (nx, ny), sense, rb1, rb2 = config.mesh_geometry(m)
        i1, i2 = gear_node[m.driving], gear_node[m.driven]
        # coast flank: the other common tangent, n_c = mirror of n about the line of centres
        psi = math.radians(m.orientation)
        ex, ey = math.cos(psi), math.sin(psi)
        dot = nx * ex + ny * ey
        ncx, ncy = 2 * dot * ex - nx, 2 * dot * ey - ny
        v = np.zeros(n)
        vc = np.zeros(n)
        v[[6 * i1, 6 * i1 + 1, 6 * i1 + 5]] = (nx, ny, sense * rb1)
        v[[6 * i2, 6 * i2 + 1, 6 * i2 + 5]] += (-nx, -ny, sense * rb2)
        vc[[6 * i1, 6 * i1 + 1, 6 * i1 + 5]] = (ncx, ncy, -sense * rb1)
        vc[[6 * i2, 6 * i2 + 1, 6 * i2 + 5]] += (-ncx, -ncy, -sense * rb2)
        c = config.mesh_damping(m)
        K += m.stiffness * np.outer(v, v)
        C += c * np.outer(v, v)
        meshes.append(MeshVectors(m.name, v, vc, m.stiffness, c, (i1, i2), 6 * i1 + 5, sense,
                                  config.gear(m.driving).teeth, config.equivalent_mass(m)))  # fmt: skip
    op = config.operation
    input_node = (gear_node[op.input] if op.input in gear_node else
                  _node_at(nodes, op.input, op.input_position) if op.input else
                  gear_node[config.meshes[0].driving] if config.meshes else 0)  # fmt: skip
    load_node = (gear_node[op.load] if op.load in gear_node else
                 _node_at(nodes, op.load, op.load_position) if op.load else
                 gear_node[config.meshes[-1].driven] if config.meshes else input_node)  # fmt: skip
    f = np.zeros(n)
    s_in = config.sense(config.input_carrier)
    s_out = config.sense(config.load_carrier)
    f[6 * input_node + 5] += s_in * config.input_torque
    f[6 * load_node + 5] -= s_out * config.load_torque
    if np.any(np.diag(M)[np.setdiff1d(np.arange(n), locked)] <= 0):
        raise GearParameterError("config", "a massless coordinate",
                                 "every free coordinate with mass (check inertias)")  # fmt: skip
    return Assembly(config, nodes, gear_node, M, K, C, G, np.array(sorted(set(locked)), int), f,
                    meshes, bearings, 6 * input_node + 5, 6 * load_node + 5)  # fmt: skip


@dataclass
class Modes:
    """Undamped natural modes (rigid-body modes left out).

    Attributes
    ----------
    omega : ndarray
        Natural frequencies (rad/s), ascending.
    shapes : ndarray
        Mode shapes on all coordinates (columns, mass-normalised on the free ones).
    kind : list of str
        ``"torsional"``, ``"lateral"``, ``"axial"`` or ``"coupled"`` (no group holds 95 % of
        the mode's kinetic energy).
    fractions : ndarray
        Kinetic-energy fraction per group (columns: lateral, axial, torsional).
    """

    omega: np.ndarray
    shapes: np.ndarray
    kind: list
    fractions: np.ndarray

    @property
    def frequency_hz(self):
        return self.omega / (2 * math.pi)

    def table(self):
        """Plain-text table: index, Hz, kind, energy fractions."""
        lines = ["mode  f (Hz)        kind        lateral  axial  torsional"]
        for i, (f, k, fr) in enumerate(zip(self.frequency_hz, self.kind, self.fractions), 1):
            lines.append(f"{i:4d}  {f:12.4f}  {k:10s}  {fr[0]:.3f}    {fr[1]:.3f}  {fr[2]:.3f}")
        return "\n".join(lines)


def mode_kinds(M, shapes, n_nodes, threshold=0.95):
    """Kind of each mode from its kinetic-energy distribution over coordinate groups."""
    fr = np.zeros((shapes.shape[1], 3))
    for j in range(shapes.shape[1]):
        phi = shapes[:, j]
        total = phi @ M @ phi
        for g, idx in enumerate(GROUPS.values()):
            sel = np.zeros_like(phi)
            cols = [6 * k + i for k in range(n_nodes) for i in idx]
            sel[cols] = phi[cols]
            fr[j, g] = (sel @ M @ phi) / total
    kinds = []
    for row in fr:
        g = int(np.argmax(row))
        kinds.append(list(GROUPS)[g] if row[g] >= threshold else "coupled")
    return kinds, fr


def _complement(M, R):
    """Orthonormal basis of the M-orthogonal complement of the columns of R."""
    if R is None or R.shape[1] == 0:
        return np.eye(M.shape[0])
    _, _, vt = np.linalg.svd((M @ R).T)
    return vt[R.shape[1]:].T


def modes_from_matrices(M, K, free, n_nodes, R=None, zero_tol=1e-13):
    """Undamped modes of ``(K, M)`` on the `free` coordinates without the rigid modes R.

    R (free coordinates x r) is projected out exactly; any further mode with
    ``omega^2 < zero_tol * omega_max^2`` (a direction with no support) is dropped too.
    """
    import scipy.linalg as sla

    Mr, Kr = M[np.ix_(free, free)], K[np.ix_(free, free)]
    Z = _complement(Mr, R)
    w2, vec = sla.eigh(Z.T @ Kr @ Z, Z.T @ Mr @ Z)
    keep = w2 > zero_tol * w2.max()
    w = np.sqrt(w2[keep])
    shapes = np.zeros((M.shape[0], keep.sum()))
    shapes[free] = Z @ vec[:, keep]
    kinds, fr = mode_kinds(M, shapes, n_nodes)
    return Modes(w, shapes, kinds, fr)


def state_space_modes(M, K, D, R=None, zero_tol=1e-13):
    """Complex modes of ``M q'' + D q' + K q = 0`` without the rigid modes R.

    Eigenvalues with positive imaginary part, ascending, and the displacement parts of
    their eigenvectors; solved in the M-orthogonal complement of R (the rigid rotation
    neither couples to the gyroscopic nor to the mesh damping terms).
    """
    Z = _complement(M, R)
    Mz, Kz, Dz = (Z.T @ X @ Z for X in (M, K, D))
    m = Mz.shape[0]
    A = np.block([[np.zeros((m, m)), np.eye(m)],
                  [-np.linalg.solve(Mz, Kz), -np.linalg.solve(Mz, Dz)]])  # fmt: skip
    lam, vec = np.linalg.eig(A)
    keep = (lam.imag > 0) & (np.abs(lam) ** 2 > zero_tol * np.abs(lam).max() ** 2)
    lam, vec = lam[keep], Z @ vec[:m, keep]
    order = np.argsort(lam.imag)
    return lam[order], vec[:, order]


def modes(assembly, speed=0.0):
    """Undamped natural modes of an :class:`Assembly` (gyroscopics are not in real modes;
    see :func:`campbell`); `speed` is accepted for the interface of the exudyn model and
    must be 0."""
    if speed != 0.0:
        raise GearParameterError("speed", speed, "0 for undamped real modes; use campbell()")
    return modes_from_matrices(assembly.M, assembly.K, assembly.free, len(assembly.nodes),
                               assembly.rigid_rotation())  # fmt: skip


@dataclass
class Campbell:
    """Complex eigenvalues against speed, with whirl direction.

    Attributes
    ----------
    speeds : ndarray
        Input speeds (rad/s).
    frequencies : ndarray
        Damped natural frequencies (rad/s), shape (speeds, modes), ascending per speed.
    damping : ndarray
        Damping ratios, same shape.
    whirl : ndarray of str
        ``"forward"``, ``"backward"`` or ``"none"`` (no lateral motion) per entry.
    """

    speeds: np.ndarray
    frequencies: np.ndarray
    damping: np.ndarray
    whirl: np.ndarray

    def plot(self, ax=None, orders=()):
        """Campbell diagram (:func:`gearmbs.plotting.plot_campbell`)."""
        from .plotting import plot_campbell

        return plot_campbell(self, ax=ax, orders=orders)


def whirl_direction(shape, nodes, sense_of):
    """Forward/backward whirl of a complex mode shape from the lateral orbits.

    A node with ``ux = a``, ``uy = b`` (complex amplitudes of ``e^{i w t}``, w > 0) orbits
    counter-clockwise where ``Im(a conj(b)) > 0``; the mode whirls forward when the
    amplitude-weighted orbit sense agrees with the nodes' running sense.
    """
    total = 0.0
    for nd in nodes:
        a, b = shape[6 * nd.index], shape[6 * nd.index + 1]
        total += sense_of(nd.carrier) * float(np.imag(a * np.conj(b)))
    scale = np.sum(np.abs(shape[0::6]) ** 2 + np.abs(shape[1::6]) ** 2)
    if scale == 0 or abs(total) < 1e-6 * scale:
        return "none"
    return "forward" if total > 0 else "backward"


def campbell(assembly, speeds, damped=False):
    """Complex eigenvalues of ``M q'' + (C + G(Omega)) q' + K q = 0`` at each input speed.

    Parameters
    ----------
    speeds : array_like
        Input speeds (rad/s); every carrier turns at its ratio of it.
    damped : bool
        Include bearing and mesh damping (default: gyroscopics only).
    """
    speeds = np.atleast_1d(np.asarray(speeds, float))
    free = assembly.free
    Mr = assembly.reduced(assembly.M)
    Kr = assembly.reduced(assembly.K)
    Cr = assembly.reduced(assembly.C) if damped else np.zeros_like(Mr)
    R = assembly.rigid_rotation()
    rows_f, rows_d, rows_w = [], [], []
    for s in speeds:
        Gr = assembly.reduced(assembly.gyroscopic(s))
        lam, vec = state_space_modes(Mr, Kr, Cr + Gr, R)
        full = np.zeros((assembly.n, vec.shape[1]), complex)
        full[free] = vec
        rows_f.append(lam.imag)
        rows_d.append(-lam.real / np.abs(lam))
        rows_w.append([whirl_direction(full[:, j], assembly.nodes, assembly.config.sense)
                       for j in range(full.shape[1])])  # fmt: skip
    width = min(len(r) for r in rows_f)
    return Campbell(speeds, np.array([r[:width] for r in rows_f]),
                    np.array([r[:width] for r in rows_d]),
                    np.array([r[:width] for r in rows_w]))  # fmt: skip
