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

from .beam import disc_matrices, shaft_matrices
from ..errors import GearParameterError
from .description import GearboxConfig, is_helical, mesh_pair_geometry
from .helical import slice_harmonics, slice_phase_shifts
from ..results import Result
from ..deprecation import positional_for_now

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")
#: coordinate groups used to name mode kinds
GROUPS = {"lateral": (0, 1, 3, 4), "axial": (2,), "torsional": (5,)}


@dataclass
class Node:
    """One station: its rotor (shaft or gear name), axial position (m), index."""

    rotor: str
    z: float
    index: int

    @property
    def carrier(self):
        """Deprecated name of :attr:`rotor`."""
        import warnings

        warnings.warn("Node.carrier is now Node.rotor; the old name goes in the next release",
                      DeprecationWarning, stacklevel=2)  # fmt: skip
        return self.rotor


def loaded_flank_offset(mesh, loaded):
    """Offset (m) of the linear mesh force ``km (line.q - offset)`` with flank `loaded`
    (``"drive"`` or ``"coast"``) of `mesh` (a :class:`gearmbs.gearbox.MeshSpec`) in contact.

    Drive contact ``e_m + b`` (``q_d = delta - e``); coast contact of two flanks
    ``b - e_m`` along ``v_c`` (``q_c = delta_c + e``); the one-line model in back contact
    along its (coast) line ``e_m - b`` (``f(q) = q + b`` for ``q < -b``).
    """
    if loaded == "drive":
        return mesh.error_mean + mesh.backlash
    if mesh.flanks == "two":
        return mesh.backlash - mesh.error_mean
    return mesh.error_mean - mesh.backlash


@dataclass
class MeshVectors:
    """Mesh kinematics on the global coordinates (length n each).

    ``delta = v.q`` (drive flank), ``delta_c = vc.q`` (coast flank); ``phase_dof`` is the
    driving gear's rotation coordinate, ``phase_sign`` its running sense.
    ``slice_v``, ``slice_vc`` (slices, n), ``gap`` and ``shift`` (slices,): the face-width
    slices of a helical or sliced mesh (``None`` for a spur mesh of one slice), their lead
    gaps and stiffness phase leads; ``v`` and ``vc`` their means.

    ``loaded`` is the flank that carries the mean load, ``"drive"`` or ``"coast"``
    (reversed load: a negative torque, or the input on the mesh's driven gear). The
    one-line model (``flanks = "single"``) follows it: under a reversed load its line is
    the coast line, ``v = -v_c`` and ``vc = -v_d`` (so ``v.q`` equals the drive deflection
    in pure torsion and every formula of the one-line model is unchanged). The linear
    model is the loaded flank in contact: ``F = km (w.q - offset)``, generalised force
    ``-F w``, with ``w`` = :attr:`line` and ``offset`` = :attr:`offset`.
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
    loaded: str = "drive"
    two_flanks: bool = False
    slice_v: np.ndarray = None
    slice_vc: np.ndarray = None
    gap: np.ndarray = None
    shift: np.ndarray = None

    @property
    def slices(self):
        """Face-width slices (1: the mesh is its line :attr:`line`)."""
        return 1 if self.slice_v is None else len(self.slice_v)

    @property
    def lines(self):
        """``(slices, n)``: the loaded flank's line of each slice (:attr:`line` for one),
        each carrying ``km / slices``; :attr:`line` is their mean."""
        if self.slice_v is None:
            return self.line[None, :]
        return self.slice_vc if self.two_flanks and self.loaded == "coast" else self.slice_v

    @property
    def gaps(self):
        """``(slices,)`` initial gaps of the loaded flank's slices (m), signed like
        :meth:`offset`: the one-line model loaded on its back flank touches where
        ``line.q < offset``, so its gaps enter negated."""
        if self.gap is None:
            return np.zeros(1)
        return -self.gap if self.loaded == "coast" and not self.two_flanks else self.gap

    @property
    def line(self):
        """Line vector of the loaded flank in the linear model (``v``, or ``vc`` for a
        two-flank mesh loaded on its coast flank)."""
        return self.vc if self.two_flanks and self.loaded == "coast" else self.v

    def offset(self, mesh):
        """``offset`` of the linear loaded-flank force ``km (line.q - offset)`` (m), for
        its :class:`gearmbs.gearbox.MeshSpec` `mesh` (:func:`loaded_flank_offset`)."""
        return loaded_flank_offset(mesh, self.loaded)

    @property
    def sign(self):
        """+1, or -1 where the linear force is the coast force ``F_c`` of two flanks: the
        mesh force in the drive convention (``F_d - F_c``) is ``sign * km (line.q - offset)``."""
        return -1.0 if self.two_flanks and self.loaded == "coast" else 1.0


@dataclass
class Assembly:
    """Assembled linear system on all node coordinates (6 per node).

    Attributes
    ----------
    M, K, C : ndarray
        Mass, stiffness (bearings, shafts, meshes at km) and damping (bearings, meshes).
    G : dict
        Gyroscopic matrix per unit spin speed of each rotor.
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
        """``sum_c Omega_c G_c`` with every rotor at its ratio of `input_speed` (rad/s)."""
        out = np.zeros((self.n, self.n))
        for rotor, Gc in self.G.items():
            out += input_speed * self.config.speed_ratio(rotor) * Gc
        return out

    def rigid_rotation(self):
        """The rigid rotation of the gear train on the free coordinates (one column).

        Every node's rz turns by its rotor's signed speed ratio, so no mesh deflects and
        no shaft twists; it is the null vector of K that the modal solvers take out
        exactly (a threshold on small eigenvalues cannot tell it from soft physical modes
        next to very stiff bearings).
        """
        r = np.zeros(self.n)
        for nd in self.nodes:
            r[6 * nd.index + 5] = self.config.speed_ratio(nd.rotor)
        return r[self.free][:, None]

    def rigid_modes(self):
        """The rigid-body modes the kinematics predict, on the free coordinates (columns).

        Each rotor moves as a rigid body (translations, tilts ``ux = ry z``,
        ``uy = -rx z``, spin); the combinations that deflect no bearing (rows and columns
        of its stiffness, ``kzz``), no mesh (the loaded flank's line) and no locked
        coordinate are the rigid modes: the gear train's rotation, plus e.g. the tilt of
        a shaft on one bearing. A rank decision on this small, scaled constraint matrix
        (rows of unit length, tilts in lengths of the largest shaft or gear), not on
        eigenvalues, so stiff parts next to soft modes cannot confuse it.
        """
        cfg = self.config
        rotors = list(cfg.rotors)
        size = max([s.length for s in cfg.shafts] + [g.pitch_radius for g in cfg.gears])
        T = np.zeros((self.n, 6 * len(rotors)))
        for nd in self.nodes:
            i, j = 6 * nd.index, 6 * rotors.index(nd.rotor)
            for c in range(3):
                T[i + c, j + c] = 1.0
            for c in range(3, 6):
                T[i + c, j + c] = 1.0 / size
            T[i + 1, j + 3] = -nd.z / size
            T[i, j + 4] = nd.z / size
        eye = np.eye(self.n)
        rows = [eye[k] for k in self.locked]
        for b, i in self.bearings:
            Kb = np.array(b.K)
            for r in (*Kb, *Kb.T):
                row = np.zeros(self.n)
                row[[6 * i, 6 * i + 1]] = r
                rows.append(row)
            if b.kzz > 0:
                rows.append(eye[6 * i + 2])
            if b.ktilt > 0:
                rows += [eye[6 * i + 3], eye[6 * i + 4]]
        rows += [w for mv in self.meshes for w in mv.lines]
        A = np.array([r / np.linalg.norm(r) for r in rows if np.any(r)]).reshape(-1, self.n)
        if A.shape[0] == 0:
            return T[self.free]
        _, sv, vt = np.linalg.svd(A @ T)
        rank = int(np.sum(sv > 1e-9 * sv.max())) if sv.size else 0
        R = T @ vt[rank:].T
        return R[self.free]

    def reduced(self, A):
        """`A` restricted to the free coordinates (matrix or vector)."""
        f = self.free
        return A[np.ix_(f, f)] if A.ndim == 2 else A[f]

    def linear_mesh_offset(self):
        """Load vector of the meshes' dead-zone and mean-error offsets, loaded flanks in
        contact: ``F = km (w.q - offset)`` gives ``-F w = -km w w^T q + km offset w``
        (:class:`MeshVectors`)."""
        out = np.zeros(self.n)
        for mv, m in zip(self.meshes, self.config.meshes):
            if mv.slices == 1:
                out += mv.km * (mv.offset(m) + mv.gaps[0]) * mv.line
            else:
                out += (mv.km / mv.slices) * ((mv.offset(m) + mv.gaps) @ mv.lines)
        return out

    def static_state(self):
        """Static deflection under the mean torques, each mesh's loaded flank in contact.

        The rigid rotation is fixed by holding the input coordinate (its reaction is the
        input torque that balances the load). Returns the full coordinate vector (m, rad).
        With no load torque the meshes are not loaded and the result is zero. The loaded
        flank (:attr:`MeshVectors.loaded`) touches beyond the backlash, so the state is
        an equilibrium of the nonlinear model too.
        """
        q = np.zeros(self.n)
        load = self.config.load_torque
        if load == 0.0 and self.config.input_torque == 0.0:
            return q
        f = self.f + self.linear_mesh_offset()
        keep = np.setdiff1d(self.free, [self.input_dof])
        Kr = self.K[np.ix_(keep, keep)]
        q[keep] = np.linalg.solve(Kr, f[keep])
        return q

    def mesh_forces(self, q):
        """Linear mesh forces at the state q (N), loaded flanks in contact, in the drive
        convention: ``F_d - F_c`` (negative when the coast flank carries the load)."""
        return np.array([mv.sign * mv.km * np.mean(mv.lines @ q - mv.offset(m) - mv.gaps)
                         if mv.slices > 1 else mv.sign * mv.km * (mv.line @ q - mv.offset(m))
                         for mv, m in zip(self.meshes, self.config.meshes)])  # fmt: skip

    def contact_static_state(self, max_iterations=100):
        """Static deflection with every face-width slice touching through the dead zone.

        As :meth:`static_state`, but slice j of each mesh carries ``(km / n) max(w_j.q -
        offset - g_j, 0)`` (the flank contact of :mod:`gearmbs.pair.backlash`, its gap
        g_j from lead crowning, lead slope and misalignment, the shafts' own deflection
        and tilt entering through ``w_j``), so partial contact across the face appears
        where it should. Solved by active-set (semi-smooth) Newton: the equations are
        those of a convex energy; each iteration solves the linear system of the slices
        in contact.

        Returns
        -------
        (q, face_loads): the coordinates and ``{mesh name: FaceLoad}`` for the meshes
        whose gears have face widths (:class:`gearmbs.geometry.load_distribution.FaceLoad`,
        ``approach`` the mean slice deflection beyond the offset).
        """
        from ..geometry.load_distribution import FaceLoad
        from ..pair.backlash import make_flank_contact

        contact = make_flank_contact(np.maximum)
        cfg = self.config
        if cfg.load_torque == 0.0 and cfg.input_torque == 0.0:
            raise GearParameterError("operation.input_torque", 0.0,
                                     "a load (input_torque or load_torque) for contact statics")  # fmt: skip
        base = self.K.copy()
        for mv in self.meshes:
            base -= (mv.km / mv.slices) * (mv.lines.T @ mv.lines)
        keep = np.setdiff1d(self.free, [self.input_dof])
        # the one-line model on its back flank pushes with line.q < offset: flip it so
        # every loaded slice reads max(w.q - gap, 0) with a positive force
        flip = [-1.0 if mv.loaded == "coast" and not mv.two_flanks else 1.0 for mv in self.meshes]
        lines = [t * mv.lines for t, mv in zip(flip, self.meshes)]
        gaps = [t * (mv.offset(m) + mv.gaps) for t, mv, m in zip(flip, self.meshes, cfg.meshes)]
        active = [np.ones(mv.slices, bool) for mv in self.meshes]
        for it in range(1, max_iterations + 1):
            K = base.copy()
            f = self.f.copy()
            for mv, Wall, g, on in zip(self.meshes, lines, gaps, active):
                W = Wall[on]
                K += (mv.km / mv.slices) * (W.T @ W)
                f += (mv.km / mv.slices) * (g[on] @ W)
            q = np.zeros(self.n)
            try:
                q[keep] = np.linalg.solve(K[np.ix_(keep, keep)], f[keep])
            except np.linalg.LinAlgError:
                raise RuntimeError("contact_static_state: no slice of a mesh in contact; "
                                   "possible reasons: a gap far larger than the deflections "
                                   "(check lead_crowning, misalignment in rad)") from None  # fmt: skip
            now = [W @ q - g > 0.0 for W, g in zip(lines, gaps)]
            if all(np.array_equal(a, b) for a, b in zip(now, active)):
                break
            active = now
        else:
            raise RuntimeError(f"contact_static_state: the slices in contact did not settle in "
                               f"{max_iterations} iterations; possible reasons: a torque near "
                               "zero; try more slices or a smaller misalignment")  # fmt: skip
        out = {}
        for mv, m, W, g, t in zip(self.meshes, cfg.meshes, lines, gaps, flip):
            widths = [cfg.gear(m.driving).face_width, cfg.gear(m.driven).face_width]
            if None in widths:
                continue
            d = W @ q
            load = (mv.km / mv.slices) * contact(d, g)
            b = min(widths)
            z = (np.arange(mv.slices) + 0.5) * (b / mv.slices)
            out[m.name] = FaceLoad(z, load, t * mv.gaps, float(np.mean(d) - t * mv.offset(m)),
                                   float(np.sum(load)), b)  # fmt: skip
        return q, out

    def slice_forces(self, q, mesh=0):
        """Linear force on each face-width slice of mesh `mesh` (index or name) at the state
        `q` (N, loaded flank in contact, drive convention as :meth:`mesh_forces`): ``(km /
        n) (w_j.q - offset - g_j)``; they sum to the mesh force."""
        if isinstance(mesh, str):
            mesh = [mv.name for mv in self.meshes].index(mesh)
        mv, m = self.meshes[mesh], self.config.meshes[mesh]
        return mv.sign * (mv.km / mv.slices) * (mv.lines @ q - mv.offset(m) - mv.gaps)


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


def _node_at(nodes, rotor, z):
    best = min((nd for nd in nodes if nd.rotor == rotor), key=lambda nd: abs(nd.z - z))
    return best.index


def _loaded_flanks(K, f, locked, input_dof, specs, lines):
    """The flank of each mesh that carries the mean load: ``"drive"`` or ``"coast"``.

    In a gear train without closed loops the static mesh forces follow from the torques
    alone, whatever the stiffnesses: solve the drive-contact static problem under the
    torques (input coordinate held, no offsets) and read the sign of each mesh force.
    An unloaded mesh (force below 1e-9 of the largest) counts as drive.
    """
    if not specs or not np.any(f):
        return ["drive"] * len(specs)
    Kd = K.copy()
    for m, (v, _, _, _) in zip(specs, lines):
        Kd += m.stiffness * np.outer(v, v)
    keep = np.setdiff1d(np.arange(len(f)), list(locked) + [input_dof])
    q = np.zeros(len(f))
    # least squares: a part free to tilt (one bearing) leaves K singular, while the
    # torques, and so the mesh forces, stay determined
    q[keep] = np.linalg.lstsq(Kd[np.ix_(keep, keep)], f[keep], rcond=None)[0]
    F = np.array([m.stiffness * (v @ q) for m, (v, _, _, _) in zip(specs, lines)])
    tol = 1e-9 * np.abs(F).max()
    return ["coast" if Fj < -tol else "drive" for Fj in F]


def check_one_slice(assembly, where):
    """Refuse a mesh of several face-width slices in a model `where` that evaluates one
    contact per mesh (so far: the gearbox system of the periodic analyses, the harmonic
    balance, the energy balance); the assembly, the standalone solver and exudyn take the
    slices."""
    for mv in assembly.meshes:
        if mv.slices > 1:
            raise GearParameterError(f"meshes[{mv.name}].slices", mv.slices,
                                     f"1 for {where}, which evaluates one contact per mesh "
                                     "(the 3-D line of action at the mid-planes); the "
                                     "face-width slices are in the linear assembly, modes "
                                     "and statics")  # fmt: skip


class AxialSupportWarning(UserWarning):
    """A helical mesh's axial force or tilting moment goes into a held coordinate (no
    axial or tilt bearing there): the model is right, but no bearing force reports it."""


@dataclass
class Contact:
    """One contact spring of a mesh as the nonlinear models evaluate it: the mesh itself,
    or one of its face-width slices.

    ``delta = v.q`` (drive flank), ``delta_c = vc.q`` (coast flank), stiffness
    ``km + sum k_h cos(h phi + phi_h)`` (`stiffness_harmonics`, a slice's shifted by its
    stagger, :func:`gearmbs.gearbox.helical.slice_phase_shifts`, and divided by the
    slices), damping `c`, and the mesh's error with mean `error_mean` and half backlash
    `backlash`: a slice's lead gap g sits on the loaded flank as ``backlash + g/2`` and
    ``error_mean +- g/2`` (+ when the drive flank carries the load), which leaves the
    other flank's contact where it was.
    """

    mesh: int
    v: np.ndarray
    vc: np.ndarray
    km: float
    c: float
    backlash: float
    error_mean: float
    stiffness_harmonics: tuple


def slice_contacts(mesh, index, V, Vc, gap, shift, km, c, loaded):
    """The :class:`Contact` s of the face-width slices of `mesh` (its
    :class:`gearmbs.gearbox.MeshSpec`, number `index`) with lines `V`, `Vc` (rows), lead
    gaps `gap` and stiffness phase leads `shift`, sharing `km` and `c`; `loaded` is the
    flank carrying the load (see :class:`Contact`)."""
    n = len(V)
    side = 1.0 if loaded == "drive" else -1.0
    return [Contact(index, V[j], Vc[j], km / n, c / n, mesh.backlash + gap[j] / 2,
                    mesh.error_mean + side * gap[j] / 2,
                    slice_harmonics(mesh.stiffness_harmonics, shift[j], 1.0 / n))
            for j in range(n)]  # fmt: skip


def mesh_contacts(assembly):
    """The :class:`Contact` s of every mesh, mesh by mesh, on the global coordinates (a
    spur mesh of one slice: one contact with the mesh's own values)."""
    out = []
    for k, (mv, m) in enumerate(zip(assembly.meshes, assembly.config.meshes)):
        if mv.slice_v is None:
            out.append(Contact(k, mv.v, mv.vc, mv.km, mv.c, m.backlash, m.error_mean,
                               m.stiffness_harmonics))  # fmt: skip
        else:
            out += slice_contacts(m, k, mv.slice_v, mv.slice_vc, mv.gap, mv.shift, mv.km, mv.c,
                                  mv.loaded)  # fmt: skip
    return out


def _add_slices(mv, config, mesh, n, loaded):
    """Fill the face-width slices of `mv` (global coordinates) from
    :meth:`GearboxConfig.mesh_slices`; ``v`` and ``vc`` become their means."""
    V12, Vc12, _, gap = config.mesh_slices(mesh, loaded)
    i1, i2 = mv.nodes
    at = np.r_[6 * i1:6 * i1 + 6, 6 * i2:6 * i2 + 6]
    mv.slice_v = np.zeros((len(V12), n))
    mv.slice_vc = np.zeros((len(V12), n))
    for j in range(len(V12)):
        np.add.at(mv.slice_v[j], at, V12[j])
        np.add.at(mv.slice_vc[j], at, Vc12[j])
    mv.gap = gap
    mv.shift = slice_phase_shifts(mesh_pair_geometry(config, mesh), len(V12))
    mv.v, mv.vc = mv.slice_v.mean(axis=0), mv.slice_vc.mean(axis=0)


def _warn_axial_holds(config, meshes, nodes, locked):
    """Warn where a helical mesh pushes on a held uz, rx or ry (see
    :class:`AxialSupportWarning`)."""
    import warnings

    held = set(locked)
    for mv, m in zip(meshes, config.meshes):
        if not is_helical(config, m):
            continue
        for gear, i in zip((m.driving, m.driven), mv.nodes):
            rotor = nodes[i].rotor
            mine = [nd.index for nd in nodes if nd.rotor == rotor]
            uz = [6 * k + 2 for k in mine if 6 * k + 2 in held]
            tilt = (6 * i + 3) in held
            if not uz and not tilt:
                continue
            what = []
            if uz and not any(b.kzz > 0 for b in config.bearings
                              if b.shaft == rotor or b.gear == rotor):  # fmt: skip
                what.append("its axial force F_t tan(beta) goes into the axial hold of "
                            f"{rotor!r} (give a bearing `kzz` to see it as a bearing force)")  # fmt: skip
            if tilt:
                what.append("its tilting moment goes into the held tilts of gear "
                            f"{gear!r} (give its bearings `ktilt`)")  # fmt: skip
            if what:
                warnings.warn(f"meshes[{m.name}] is helical: " + "; ".join(what),
                              AxialSupportWarning, stacklevel=3)


def assemble(config):
    """Assemble the linear system of `config` (dict, TOML layout, or GearboxConfig).

    In named steps: the stations (:func:`_stations_of`), the shafts' and discs' matrices
    (:func:`_structure`), the bearings (:func:`_bearings`), the loads (:func:`_loads`) and
    the meshes on the flank that carries the load (:func:`_meshes`).
    """
    config = GearboxConfig.from_dict(config)
    if getattr(config, "planetary", ()):
        raise GearParameterError("config.planetary", [st.name for st in config.planetary],
                                 "absent here: planetary stages are modelled by "
                                 "gm.mbs.GearboxModel, gm.lateral.simulate_lateral_batch, "
                                 "gm.frequency_response_hb and gearmbs.planetary")  # fmt: skip
    nodes = _stations_of(config)
    n = 6 * len(nodes)
    M, K, C, G, gear_node, locked = _structure(config, nodes, n)
    bearings = _bearings(config, nodes, gear_node, K, C, locked)
    f, input_node, load_node = _loads(config, nodes, gear_node, n)
    meshes = _meshes(config, gear_node, n, K, C, f, locked, input_node)
    _warn_axial_holds(config, meshes, nodes, locked)
    if np.any(np.diag(M)[np.setdiff1d(np.arange(n), locked)] <= 0):
        raise GearParameterError("config", "a massless coordinate",
                                 "every free coordinate with mass (check inertias)")  # fmt: skip
    return Assembly(config, nodes, gear_node, M, K, C, G, np.array(sorted(set(locked)), int), f,
                    meshes, bearings, 6 * input_node + 5, 6 * load_node + 5)  # fmt: skip


def _stations_of(config):
    """The nodes: each shaft's stations in order, then the gears carried by bearings."""
    nodes = []
    for s in config.shafts:
        for z in _stations(s, config):
            nodes.append(Node(s.name, float(z), len(nodes)))
    for g in config.gears:
        if g.shaft is None:
            nodes.append(Node(g.name, 0.0, len(nodes)))
    return nodes


def _structure(config, nodes, n):
    """M, K (shafts), C, the gyroscopic matrix per rotor, the gears' nodes and the
    coordinates the discs on bearings leave locked."""
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    G = {c: np.zeros((n, n)) for c in config.rotors}
    locked = []
    for s in config.shafts:
        idx = [nd.index for nd in nodes if nd.rotor == s.name]  # consecutive stations
        Ms, Ks, Gs = shaft_matrices(s, [nodes[i].z for i in idx])
        sl = slice(6 * idx[0], 6 * idx[-1] + 6)
        M[sl, sl] += Ms
        K[sl, sl] += Ks
        G[s.name][sl, sl] += Gs
    gear_node = {}
    for g in config.gears:
        i = _node_at(nodes, g.shaft, g.position) if g.shaft else _node_at(nodes, g.name, 0.0)
        gear_node[g.name] = i
        Md, Gd = disc_matrices(g.mass, g.polar_inertia, g.diametral_inertia)
        sl = slice(6 * i, 6 * i + 6)
        M[sl, sl] += Md
        G[config.rotor(g.name)][sl, sl] += Gd
        if g.shaft is None:
            own = [b for b in config.bearings if b.gear == g.name and not b.rigid]
            locked += [] if any(b.kzz > 0 for b in own) else [6 * i + 2]
            locked += [] if any(b.ktilt > 0 for b in own) else [6 * i + 3, 6 * i + 4]
    return M, K, C, G, gear_node, locked


def _bearings(config, nodes, gear_node, K, C, locked):
    """Add the bearings to K and C (rigid ones lock their node); returns (bearing, node)."""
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
        K[6 * i + 3, 6 * i + 3] += b.ktilt
        K[6 * i + 4, 6 * i + 4] += b.ktilt
    for s in config.shafts:
        mine = [b for b in config.bearings if b.shaft == s.name]
        if not any(b.kzz > 0 for b in mine):
            locked.append(6 * _node_at(nodes, s.name, mine[0].position) + 2)
    return bearings


def _loads(config, nodes, gear_node, n):
    """The torque vector and the input and load nodes."""
    op = config.operation
    input_node = (gear_node[op.input] if op.input in gear_node else
                  _node_at(nodes, op.input, op.input_position) if op.input else
                  gear_node[config.meshes[0].driving] if config.meshes else 0)  # fmt: skip
    load_node = (gear_node[op.load] if op.load in gear_node else
                 _node_at(nodes, op.load, op.load_position) if op.load else
                 gear_node[config.meshes[-1].driven] if config.meshes else input_node)  # fmt: skip
    f = np.zeros(n)
    s_in = config.sense(config.input_rotor)
    s_out = config.sense(config.load_rotor)
    f[6 * input_node + 5] += s_in * config.input_torque
    f[6 * load_node + 5] -= s_out * config.load_torque
    return f, input_node, load_node


def _meshes(config, gear_node, n, K, C, f, locked, input_node):
    """Each mesh's vectors on the global coordinates, on the flank that carries the load,
    added to K and C (per slice for sliced meshes); returns the MeshVectors."""
    lines = []
    for m in config.meshes:
        i1, i2 = gear_node[m.driving], gear_node[m.driven]
        v12, vc12, sense = config.mesh_lines(m)
        at = np.r_[6 * i1:6 * i1 + 6, 6 * i2:6 * i2 + 6]
        v = np.zeros(n)
        vc = np.zeros(n)
        np.add.at(v, at, v12)
        np.add.at(vc, at, vc12)
        lines.append((v, vc, sense, (i1, i2)))
    loaded = _loaded_flanks(K, f, locked, 6 * input_node + 5, config.meshes, lines)
    meshes = []
    for m, (v, vc, sense, (i1, i2)), side in zip(config.meshes, lines, loaded):
        two = m.flanks == "two"
        if side == "coast" and not two:
            # the one-line model follows the loaded flank: its line is the coast line
            v, vc = -vc, -v
        mv = MeshVectors(m.name, v, vc, m.stiffness, config.mesh_damping(m), (i1, i2),
                         6 * i1 + 5, sense, config.gear(m.driving).teeth,
                         config.equivalent_mass(m), side, two)  # fmt: skip
        if (m.slices or 1) > 1 or is_helical(config, m):
            _add_slices(mv, config, m, n, side)
        if mv.slices == 1:
            K += mv.km * np.outer(mv.line, mv.line)
            C += mv.c * np.outer(mv.line, mv.line)
        else:  # K += (k / n) sum_j w_j w_j^T
            W = mv.lines
            K += (mv.km / mv.slices) * (W.T @ W)
            C += (mv.c / mv.slices) * (W.T @ W)
        meshes.append(mv)
    return meshes


class SoftModeWarning(RuntimeWarning):
    """A natural mode so soft against the stiffest one that round-off limits its accuracy
    (``omega^2 < 1e-11 omega_max^2``: relative error about ``1e-16 omega_max^2 / omega^2``,
    1e-5 or more),
    or a mode with ``omega^2 <= 0`` that the train's kinematics do not predict."""


@dataclass
class Modes(Result):
    """Undamped natural modes (the rigid-body modes the kinematics predict left out).

    Attributes
    ----------
    omega : ndarray
        Natural frequencies (rad/s), ascending: ``Re sqrt(lambda)``.
    shapes : ndarray
        Mode shapes on all coordinates (columns, mass-normalised on the free ones;
        complex where :attr:`is_complex`).
    kind : list of str
        ``"torsional"``, ``"lateral"``, ``"axial"`` or ``"coupled"`` (no group holds 95 % of
        the mode's kinetic energy).
    fractions : ndarray
        Kinetic-energy fraction per group (columns: lateral, axial, torsional).
    eigenvalues : ndarray
        ``lambda = omega^2`` of ``K phi = lambda M phi`` (complex dtype: with a
        non-symmetric K, e.g. cross-coupled bearings ``kxy != kyx``, they may be complex).
    is_complex : bool
        Some eigenvalue has ``|Im lambda| > 1e-8 |lambda|``: the modes are complex
        (circulatory stiffness); then ``Im sqrt(lambda)`` is a growth/decay rate.
    rigid : int
        Rigid-body modes left out (:meth:`Assembly.rigid_modes`).
    note : str
        Plain-text remark (complex modes, soft modes near round-off), empty if none.
    """

    plot_function = "plot_modes"

    def columns(self):
        """Mode number, natural frequency in rad/s and Hz (the kinds are in :meth:`table`)."""
        w = np.asarray(self.omega, float)
        return {"mode": np.arange(1, w.size + 1), "omega_rad_s": w, "f_hz": w / (2 * np.pi)}

    omega: np.ndarray
    shapes: np.ndarray
    kind: list
    fractions: np.ndarray
    eigenvalues: np.ndarray = None
    is_complex: bool = False
    rigid: int = 0
    note: str = ""

    @property
    def frequency_hz(self):
        return self.omega / (2 * math.pi)

    def table(self):
        """Plain-text table: index, Hz, kind, energy fractions."""
        lines = ["mode  f (Hz)        kind        lateral  axial  torsional"]
        for i, (f, k, fr) in enumerate(zip(self.frequency_hz, self.kind, self.fractions), 1):
            lines.append(f"{i:4d}  {f:12.4f}  {k:10s}  {fr[0]:.3f}    {fr[1]:.3f}  {fr[2]:.3f}")
        if self.note:
            lines.append(f"note: {self.note}")
        return "\n".join(lines)


def mode_kinds(M, shapes, n_nodes, threshold=0.95):
    """Kind of each mode from its kinetic-energy distribution over coordinate groups."""
    fr = np.zeros((shapes.shape[1], 3))
    for j in range(shapes.shape[1]):
        phi = shapes[:, j]
        total = np.real(np.conj(phi) @ M @ phi)
        for g, idx in enumerate(GROUPS.values()):
            sel = np.zeros_like(phi)
            cols = [6 * k + i for k in range(n_nodes) for i in idx]
            sel[cols] = phi[cols]
            fr[j, g] = np.real(np.conj(sel) @ M @ phi) / total
    kinds = []
    for row in fr:
        g = int(np.argmax(row))
        kinds.append(list(GROUPS)[g] if row[g] >= threshold else "coupled")
    return kinds, fr


def m_orthogonal_complement(M, R):
    """Orthonormal basis of the M-orthogonal complement of the columns of R."""
    if R is None or R.shape[1] == 0:
        return np.eye(M.shape[0])
    _, _, vt = np.linalg.svd((M @ R).T)
    return vt[R.shape[1]:].T


def modes_from_matrices(M, K, free, n_nodes, R=None, soft_tol=1e-11):
    """Undamped modes of ``(K, M)`` on the `free` coordinates without the rigid modes R.

    R (free coordinates x r, K R = 0 and R^T K = 0) is projected out exactly: every mode
    with ``lambda != 0`` is M-orthogonal to it. Nothing else is dropped. A symmetric K
    (to 1e-13 of its largest entry) takes the symmetric solver; otherwise the general
    problem (``scipy.linalg.eig``), as cross-coupled bearings or a numerical
    linearisation make K non-symmetric, and the modes may be complex
    (:attr:`Modes.is_complex`). A mode with ``|lambda| < soft_tol lambda_max`` (or
    ``lambda <= 0``) warns (:class:`SoftModeWarning`): it is soft enough for round-off
    to matter, or a rigid mode the kinematics did not predict.
    """
    import warnings

    import scipy.linalg as sla

    Mr, Kr = M[np.ix_(free, free)], K[np.ix_(free, free)]
    Z = m_orthogonal_complement(Mr, R)
    Kz, Mz = Z.T @ Kr @ Z, Z.T @ Mr @ Z
    scale = np.abs(Kz).max() if Kz.size else 0.0
    notes = []
    if Kz.shape[0] == 0:
        w2, vec = np.zeros(0, complex), np.zeros((0, 0), complex)
    elif np.abs(Kz - Kz.T).max() <= 1e-13 * scale:
        w2, vec = sla.eigh(0.5 * (Kz + Kz.T), 0.5 * (Mz + Mz.T))
        w2 = w2.astype(complex)
    else:
        w2, vec = sla.eig(Kz, Mz)
        order = np.lexsort((w2.imag, w2.real))
        w2, vec = w2[order], vec[:, order]
    big = np.abs(w2).max() if w2.size else 0.0
    cplx = np.abs(w2.imag) > 1e-8 * np.abs(w2)
    is_complex = bool(np.any(cplx))
    if is_complex:
        notes.append(f"{int(cplx.sum())} complex eigenvalues (non-symmetric stiffness): "
                     "omega = Re sqrt(lambda), Im sqrt(lambda) a growth/decay rate")  # fmt: skip
    else:
        w2, vec = w2.real.astype(complex), vec.real
    soft = (np.abs(w2) < soft_tol * big) | (w2.real <= 0)
    if np.any(soft):
        msg = (f"{int(soft.sum())} mode(s) with omega^2 below {soft_tol:g} of the largest "
               f"({big:.3g} rad^2/s^2) or <= 0, beyond the {R.shape[1] if R is not None else 0} "
               "rigid mode(s) the kinematics predict: round-off limits their accuracy "
               "(relative error about 1e-16 omega_max^2 / omega^2); check very stiff parts "
               "(a huge G or bearing stiffness) or an unsupported direction")  # fmt: skip
        notes.append(msg)
        warnings.warn(msg, SoftModeWarning, stacklevel=3)
    w = np.sqrt(w2).real if is_complex else np.sqrt(np.maximum(w2.real, 0.0))
    if is_complex:
        order = np.argsort(w, kind="stable")
        w, w2, vec = w[order], w2[order], vec[:, order]
    phi = Z @ vec
    norm = np.sqrt(np.real(np.einsum("ij,ik,kj->j", np.conj(phi), Mr, phi)))
    phi = phi / np.where(norm > 0, norm, 1.0)
    shapes = np.zeros((M.shape[0], len(w)), complex if is_complex else float)
    shapes[free] = phi
    kinds, fr = mode_kinds(M, shapes, n_nodes)
    return Modes(w, shapes, kinds, fr, w2, is_complex, 0 if R is None else R.shape[1],
                 "; ".join(notes))


def state_space_modes(M, K, D, R=None, zero_tol=1e-13, rigid_extra=0):
    """Complex modes of ``M q'' + D q' + K q = 0`` without the rigid modes R.

    Eigenvalues with positive imaginary part, ascending, and the displacement parts of
    their eigenvectors; solved in the M-orthogonal complement of R (the rigid rotation
    neither couples to the gyroscopic nor to the mesh damping terms). `rigid_extra`
    further rigid modes the kinematics predict (e.g. a shaft tilting on one bearing,
    which gyroscopics couple, so it stays in) give up to ``2 rigid_extra`` roots with
    ``|lambda|^2 < zero_tol |lambda|_max^2``: those are left out, nothing else. A kept
    root below 1e-11 of the largest warns (:class:`SoftModeWarning`).
    """
    import warnings

    Z = m_orthogonal_complement(M, R)
    Mz, Kz, Dz = (Z.T @ X @ Z for X in (M, K, D))
    m = Mz.shape[0]
    A = np.block([[np.zeros((m, m)), np.eye(m)],
                  [-np.linalg.solve(Mz, Kz), -np.linalg.solve(Mz, Dz)]])  # fmt: skip
    lam, vec = np.linalg.eig(A)
    mod2 = np.abs(lam) ** 2
    big = mod2.max() if mod2.size else 0.0
    small = np.flatnonzero(mod2 < zero_tol * big)
    drop = np.zeros(len(lam), bool)
    drop[small[np.argsort(mod2[small])][:2 * int(rigid_extra)]] = True
    near = ~drop & (mod2 < 1e-11 * big)
    if np.any(near):
        warnings.warn(f"{int(near.sum())} root(s) with |lambda|^2 below 1e-11 of the largest "
                      f"({big:.3g} 1/s^2) beyond the rigid modes the kinematics predict: "
                      "round-off limits their accuracy (very stiff parts, or an unsupported "
                      "direction)", SoftModeWarning, stacklevel=3)  # fmt: skip
    keep = (lam.imag > 0) & ~drop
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
                               assembly.rigid_modes())  # fmt: skip


@dataclass
class Campbell(Result):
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

    def columns(self):
        """Speed (rad/s, rpm) and each mode's damped frequency (Hz) and damping ratio."""
        cols = {"speed_rad_s": self.speeds, "speed_rpm": self.speeds * 60 / (2 * np.pi)}
        for k in range(self.frequencies.shape[1]):
            cols[f"mode{k + 1}_hz"] = self.frequencies[:, k] / (2 * np.pi)
            cols[f"mode{k + 1}_damping"] = self.damping[:, k]
        return cols

    speeds: np.ndarray
    frequencies: np.ndarray
    damping: np.ndarray
    whirl: np.ndarray

    def plot(self, ax=None, orders=()):
        """Campbell diagram (:func:`gearmbs.plotting.plot_campbell`)."""
        from ..plotting import plot_campbell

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
        total += sense_of(nd.rotor) * float(np.imag(a * np.conj(b)))
    scale = np.sum(np.abs(shape[0::6]) ** 2 + np.abs(shape[1::6]) ** 2)
    if scale == 0 or abs(total) < 1e-6 * scale:
        return "none"
    return "forward" if total > 0 else "backward"


@positional_for_now("damped")
def campbell(assembly, speeds, *, damped=False):
    """Complex eigenvalues of ``M q'' + (C + G(Omega)) q' + K q = 0`` at each input speed.

    Parameters
    ----------
    speeds : array_like
        Input speeds (rad/s); every rotor turns at its ratio of it.
    damped : bool
        Include bearing and mesh damping (default: gyroscopics only).
    """
    speeds = np.atleast_1d(np.asarray(speeds, float))
    free = assembly.free
    Mr = assembly.reduced(assembly.M)
    Kr = assembly.reduced(assembly.K)
    Cr = assembly.reduced(assembly.C) if damped else np.zeros_like(Mr)
    R = assembly.rigid_rotation()
    extra = assembly.rigid_modes().shape[1] - R.shape[1]
    rows_f, rows_d, rows_w = [], [], []
    for s in speeds:
        Gr = assembly.reduced(assembly.gyroscopic(s))
        lam, vec = state_space_modes(Mr, Kr, Cr + Gr, R, rigid_extra=extra)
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
