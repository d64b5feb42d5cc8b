"""Geared rotor-bearing systems in exudyn: gears on flexible shafts and bearings.

Builders that put the parts into a ``MainSystem`` the caller owns, and
:class:`GearboxModel`, which builds a whole :class:`gearmbs.gearbox.GearboxConfig`:

- :func:`add_gear_body`: a ``NodeRigidBodyRxyz`` + ``ObjectRigidBody`` (mass, diametral and
  polar inertia; exudyn computes its gyroscopics);
- :func:`add_shaft`: ``NodeRigidBodyRxyz`` stations and one ``ObjectGenericODE2`` with the
  Timoshenko element matrices of :mod:`gearmbs.beam` (mass, stiffness, spin times the
  gyroscopic matrix as damping matrix);
- :func:`add_bearing`: linear spring-damper to ground (``ObjectGenericODE2`` matrices on the
  node's x, y, z), or a Python force with the radial clearance dead zone;
- :func:`add_lateral_mesh`: the nonlinear mesh along the line of action, a Python
  ``forceUserFunction`` of an ``ObjectGenericODE2`` over the two gear nodes, evaluating the
  package's one mesh-force formula at ``delta = v.q`` and returning ``-F v``; or the linear
  matrix mesh ``km v v^T``, ``c v v^T`` (C++ only).

Node coordinates are displacements from the reference (gear centres in the reference
coordinates, rotations starting from 0), so each node's rz is the unwrapped spin angle.
"""

import math
import time
from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    CoordinateConstraint,
    LoadCoordinate,
    MarkerNodeCoordinate,
    NodePointGround,
    NodeRigidBodyRxyz,
    ObjectGenericODE2,
    ObjectGround,
    ObjectRigidBody,
    SensorNode,
)

from ..gearbox.assembly import (Campbell, Modes, assemble, loaded_flank_offset, mode_kinds,
                        modes_from_matrices, state_space_modes, whirl_direction)
from ..gearbox.assembly import slice_contacts
from ..gearbox.description import mesh_pair_geometry
from ..gearbox.helical import slice_phase_shifts
from ..pair.backlash import dead_zone_slope, make_dead_zone, make_flank_contact, make_radial_dead_zone
from ..gearbox.beam import disc_matrices, shaft_matrices
from ..errors import DivergenceError, GearParameterError
from ..pair.excitation import derivative_harmonics
from ..gearbox.description import GearboxConfig
from ..gearbox.solver import GearboxResult, controller_gains, check_rk4_step, initial_state
from ..pair.mesh import make_two_flank_forces, mesh_excitation, mesh_force_at_phase, step_python
from ..deprecation import positional_for_now, renamed

MESHES = ("python", "linear")

_dz = make_dead_zone(min, max)
_two_math = make_two_flank_forces(make_flank_contact(max), step_python)
_two_math_gated = make_two_flank_forces(make_flank_contact(max), step_python, dead_zone_slope)
_radial = make_radial_dead_zone(math.sqrt, max)


@dataclass
class GearBody:
    """A gear's node and rigid body."""

    node: object
    body: object


GEAR_MODELS = ("matrix", "rigid-body")


@positional_for_now("node", "position", "spin", "initial", "model")
@renamed(initial="initial_state")
def add_gear_body(mbs, gear, *, node=None, position=(0.0, 0.0, 0.0), spin=0.0, initial_state=None,
                  model="matrix"):  # fmt: skip
    """Add a gear as a rigid disc: on an existing node (a shaft station) or a new one.

    Parameters
    ----------
    gear : GearSpec
        Mass, polar and diametral inertia.
    node : exudyn NodeIndex, optional
        A ``NodeRigidBodyRxyz`` to put the disc on; default a new node at `position` (m).
    spin : float
        Initial speed about +z (rad/s) of a new node; with ``model="matrix"`` also the
        speed of the disc's gyroscopic matrix.
    initial_state : (6,), optional
        Initial coordinates (displacements, small tilts, spin angle) of a new node.
    model : {"matrix", "rigid-body"}
        ``"rigid-body"``: exudyn's ``ObjectRigidBody`` (exact rigid-body dynamics, a
        rotation-dependent mass matrix that RK44 factorises at every stage: slow with
        shafts). ``"matrix"`` (default): the disc's constant mass matrix and its
        gyroscopic matrix at the speed `spin` in an ``ObjectGenericODE2`` (exact for
        small tilts at constant speed; the mass matrix of the whole system stays constant
        and is factorised once). The tests check the two against each other.
    """
    if model not in GEAR_MODELS:
        raise GearParameterError("model", model, f"one of {GEAR_MODELS}")
    if node is None:
        node = mbs.AddNode(NodeRigidBodyRxyz(
            referenceCoordinates=[*position, 0.0, 0.0, 0.0],
            initialCoordinates=list(initial_state) if initial_state is not None else [0.0] * 6,
            initialVelocities=[0, 0, 0, 0, 0, spin]))  # fmt: skip
    Id, Ip = gear.diametral_inertia, gear.polar_inertia
    if model == "rigid-body":
        body = mbs.AddObject(ObjectRigidBody(nodeNumber=node, mass=gear.mass,
                                             inertia=[Id, Id, Ip, 0.0, 0.0, 0.0]))  # fmt: skip
    else:
        Md, Gd = disc_matrices(gear.mass, Ip, Id)
        body = mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node], massMatrix=exu.MatrixContainer(Md),
                                               dampingMatrix=exu.MatrixContainer(spin * Gd)))  # fmt: skip
    return GearBody(node, body)


@positional_for_now("position", "spin", "initial", "held")
@renamed(initial="initial_state")
def add_shaft(mbs, shaft, stations, *, position=(0.0, 0.0), spin=0.0, initial_state=None, held=()):
    """Add a flexible shaft: nodes at the axial `stations` (m) and its FE matrices.

    Returns ``(nodes, generic_object)``. The spin `spin` (rad/s) multiplies the element
    gyroscopic matrix in the damping matrix (exact for small deflections of an
    axisymmetric shaft at that speed). `initial` is an (stations, 6) array of initial
    coordinates. `held` lists the shaft's coordinates (``6 * station + i``) that
    constraints hold at zero: their couplings are removed from the matrices, as exudyn
    1.13's RK44 would otherwise let the reaction forces on them leak into the motion.
    """
    nodes = []
    for k, z in enumerate(stations):
        ic = list(initial_state[k]) if initial_state is not None else [0.0] * 6
        nodes.append(mbs.AddNode(NodeRigidBodyRxyz(
            referenceCoordinates=[position[0], position[1], z, 0.0, 0.0, 0.0],
            initialCoordinates=ic, initialVelocities=[0, 0, 0, 0, 0, spin])))  # fmt: skip
    M, K, G = shaft_matrices(shaft, stations)
    for i in held:
        for X in (M, K, G):
            d = X[i, i]
            X[i, :] = 0.0
            X[:, i] = 0.0
            X[i, i] = d if X is M else 0.0
    obj = mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=exu.MatrixContainer(M),
                                          stiffnessMatrix=exu.MatrixContainer(K),
                                          dampingMatrix=exu.MatrixContainer(spin * G)))  # fmt: skip
    return nodes, obj, G


@positional_for_now("ground_marker")
def add_bearing(mbs, node, bearing, *, ground_marker=None):
    """Add a bearing to ground at a ``NodeRigidBodyRxyz`` node.

    Linear: stiffness/damping matrices on (x, y), ``kzz`` on z and ``ktilt`` on the tilts
    rx, ry. With a clearance, a
    Python force: K acts on the deflection beyond the clearance circle. ``rigid``: x and y
    locked by ``CoordinateConstraint`` (needs `ground_marker`).
    """
    if bearing.rigid:
        if ground_marker is None:
            raise GearParameterError("ground_marker", None, "a ground coordinate marker")
        for c in (0, 1):
            mk = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=c))
            mbs.AddObject(CoordinateConstraint(markerNumbers=[ground_marker, mk]))
        return None
    K = np.zeros((6, 6))
    C = np.zeros((6, 6))
    K[2, 2] = bearing.kzz
    K[3, 3] = K[4, 4] = bearing.ktilt
    if bearing.clearance == 0:
        K[:2, :2] = bearing.K
        C[:2, :2] = bearing.C
        return mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node], massMatrix=exu.MatrixContainer(np.zeros((6, 6))),
                                               stiffnessMatrix=exu.MatrixContainer(K),
                                               dampingMatrix=exu.MatrixContainer(C)))  # fmt: skip
    Kb, Cb, clr = np.array(bearing.K), np.array(bearing.C), bearing.clearance

    def force(mbs, t, itemNumber, q, q_t):
        s = _radial(q[0], q[1], clr)
        ex, ey = s * q[0], s * q[1]
        return [-(Kb[0, 0] * ex + Kb[0, 1] * ey + Cb[0, 0] * q_t[0] + Cb[0, 1] * q_t[1]),
                -(Kb[1, 0] * ex + Kb[1, 1] * ey + Cb[1, 0] * q_t[0] + Cb[1, 1] * q_t[1]),
                0.0, 0.0, 0.0, 0.0]  # fmt: skip

    return mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node], massMatrix=exu.MatrixContainer(np.zeros((6, 6))),
                                           stiffnessMatrix=exu.MatrixContainer(K),
                                           forceUserFunction=force))  # fmt: skip


def _mesh_lines(config, m, held, loaded="drive"):
    """Drive and coast line vectors over the 12 coordinates of the two gear nodes.

    The one-line model under a reversed load (`loaded` ``"coast"``) takes the coast line,
    ``v = -v_c`` (as :class:`gearmbs.assembly.MeshVectors`).
    """
    v, vc, s = config.mesh_lines(m, loaded)
    for i in held:
        v[i] = vc[i] = 0.0
    return v, vc, s


def _local_contacts(config, m, held, loaded):
    """The face-width slices of a mesh as contacts over its two gear nodes' 12
    coordinates (:func:`gearmbs.gearbox.assembly.slice_contacts`), held entries zeroed."""
    V, Vc, s, gap = config.mesh_slices(m, loaded)
    V, Vc = V.copy(), Vc.copy()
    V[:, list(held)] = Vc[:, list(held)] = 0.0
    shift = slice_phase_shifts(mesh_pair_geometry(config, m), len(V))
    return slice_contacts(m, 0, V, Vc, gap, shift, m.stiffness, config.mesh_damping(m), loaded), s


def _sliced_mesh_force(config, m, theta_ref, held, loaded):
    # as lateral_mesh_force, summed over the slices, each through the one contact formula
    contacts, s = _local_contacts(config, m, held, loaded)
    rows = [([i for i in range(12) if c.v[i] or c.vc[i]], list(c.v), list(c.vc), c.km, c.c,
             c.backlash, c.error_mean, c.stiffness_harmonics) for c in contacts]  # fmt: skip
    z = config.gear(m.driving).teeth
    angle = m.phase == "angle"
    we = config.mesh_frequency(m)
    slope = derivative_harmonics(m.error, 1.0 if angle else we)
    eh = m.error
    two = m.flanks == "two"
    cos = math.cos
    contact = None if m.gap_damping else dead_zone_slope
    two_forces = _two_math if m.gap_damping else _two_math_gated

    def force(mbs, t, itemNumber, q, q_t):
        if angle:
            phase, rate = z * s * (q[5] - theta_ref), z * s * q_t[5]
        else:
            phase, rate = we * t, None
        out = [0.0] * 12
        for active, v, vc, km, c, b, em, kh in rows:
            d = dd = 0.0
            for i in active:
                d += v[i] * q[i]
                dd += v[i] * q_t[i]
            if two:
                kk, e, e_t = mesh_excitation(phase, km, kh, em, eh, slope, cos, rate)
                dc = ddc = 0.0
                for i in active:
                    dc += vc[i] * q[i]
                    ddc += vc[i] * q_t[i]
                fd, fc = two_forces(kk, e, e_t, d, dd, dc, ddc, c, b)
                for i in active:
                    out[i] -= fd * v[i] + fc * vc[i]
            else:
                F = mesh_force_at_phase(phase, d, dd, km, c, b, kh, em, eh, slope, cos, _dz, rate,
                                        contact)  # fmt: skip
                for i in active:
                    out[i] -= F * v[i]
        return out

    return force


@positional_for_now("theta_ref", "held", "loaded")
def lateral_mesh_force(config, mesh, *, theta_ref=0.0, held=(), loaded="drive"):
    """The Python ``forceUserFunction(mbs, t, itemNumber, q, q_t)`` of the lateral mesh.

    Returns ``-F v`` (one flank) or ``-F_d v - F_c v_c`` (two flanks) over the 12
    coordinates of the driving and driven gear nodes; see :func:`add_lateral_mesh`. A
    mesh of several face-width slices sums them, each its own contact
    (:func:`gearmbs.gearbox.assembly.slice_contacts`).
    """
    config = GearboxConfig.from_dict(config)
    m = mesh if not isinstance(mesh, str) else config.mesh(mesh)
    if (m.slices or 1) > 1:
        return _sliced_mesh_force(config, m, theta_ref, held, _check_loaded(loaded))
    v, vc, s = _mesh_lines(config, m, held, _check_loaded(loaded))
    active = [i for i in range(12) if v[i] or vc[i]]
    km, b = m.stiffness, m.backlash
    c = config.mesh_damping(m)
    z = config.gear(m.driving).teeth
    angle = m.phase == "angle"
    we = config.mesh_frequency(m)
    slope = derivative_harmonics(m.error, 1.0 if angle else we)
    kh, eh, em = m.stiffness_harmonics, m.error, m.error_mean
    two = m.flanks == "two"
    cos = math.cos
    contact = None if m.gap_damping else dead_zone_slope
    two_forces = _two_math if m.gap_damping else _two_math_gated

    def force(mbs, t, itemNumber, q, q_t):
        d = dd = 0.0
        for i in active:
            d += v[i] * q[i]
            dd += v[i] * q_t[i]
        if angle:
            phase, rate = z * s * (q[5] - theta_ref), z * s * q_t[5]
        else:
            phase, rate = we * t, None
        if two:
            kk, e, e_t = mesh_excitation(phase, km, kh, em, eh, slope, cos, rate)
            dc = ddc = 0.0
            for i in active:
                dc += vc[i] * q[i]
                ddc += vc[i] * q_t[i]
            fd, fc = two_forces(kk, e, e_t, d, dd, dc, ddc, c, b)
            return [-fd * v[i] - fc * vc[i] for i in range(12)]
        F = mesh_force_at_phase(phase, d, dd, km, c, b, kh, em, eh, slope, cos, _dz, rate,
                                contact)  # fmt: skip
        return [-F * vi for vi in v]

    return force


def _check_loaded(loaded):
    if loaded not in ("drive", "coast"):
        raise GearParameterError("loaded", loaded, "'drive' or 'coast'")
    return loaded


@positional_for_now("user_function", "theta_ref", "held", "loaded")
def add_lateral_mesh(mbs, node1, node2, config, mesh, *, user_function="python", theta_ref=0.0,
                     held=(), loaded="drive"):  # fmt: skip
    """Add the lateral-torsional mesh between two gear nodes (``NodeRigidBodyRxyz``).

    ``delta = n.(u1 - u2) + s (rb1 theta1 + rb2 theta2)`` along the drive-side line of
    action (:meth:`GearboxConfig.mesh_geometry`), force from
    :func:`gearmbs.mesh.mesh_force_at_phase` (one flank) or the two-flank forces, applied
    as ``-F v``. Phase ``z1 s (theta1 - theta_ref)`` (angle) or ``omega_e t`` (time).

    Parameters
    ----------
    config : GearboxConfig
    mesh : MeshSpec or str
    user_function : {"python", "linear"}
        ``"linear"``: ``km w w^T`` and ``c w w^T`` with the loaded flank's offset
        ``km offset w`` as a constant force (no k(t), e(t) or backlash), ``w`` the loaded
        flank's line (:func:`gearmbs.assembly.loaded_flank_offset`).
    held : sequence of int
        Local coordinates (0-11 over the two nodes) held at zero by constraints: the mesh
        puts no force on them (exudyn 1.13's RK44 lets forces on coordinates it eliminates
        leak into the motion; see the tests).
    loaded : {"drive", "coast"}
        The flank that carries the mean load (:attr:`gearmbs.assembly.MeshVectors.loaded`):
        the linear mesh is that flank in contact, and the one-line model's line follows it.
    """
    if user_function not in MESHES:
        raise GearParameterError("user_function", user_function, f"one of {MESHES}")
    config = GearboxConfig.from_dict(config)
    m = mesh if not isinstance(mesh, str) else config.mesh(mesh)
    v, vc, s = _mesh_lines(config, m, held, _check_loaded(loaded))
    km = m.stiffness
    c = config.mesh_damping(m)
    zero = exu.MatrixContainer(np.zeros((12, 12)))
    if user_function == "linear" and (m.slices or 1) > 1:
        # sum_j (k / n) w_j w_j^T and the slices' offsets, loaded flanks in contact
        contacts, _ = _local_contacts(config, m, held, loaded)
        W = np.array([c.vc if (loaded == "coast" and m.flanks == "two") else c.v
                      for c in contacts])  # fmt: skip
        off = loaded_flank_offset(m, loaded) + np.array(
            [-g if loaded == "coast" and m.flanks != "two" else g
             for g in config.mesh_slices(m, loaded)[3]])  # fmt: skip
        kn, cn = km / len(W), c / len(W)
        return mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=[node1, node2], massMatrix=zero,
            stiffnessMatrix=exu.MatrixContainer(kn * W.T @ W),
            dampingMatrix=exu.MatrixContainer(cn * W.T @ W),
            forceVector=list(kn * (off @ W))))  # fmt: skip
    if user_function == "linear":
        w = np.array(vc if (loaded == "coast" and m.flanks == "two") else v)
        vv = np.outer(w, w)
        return mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=[node1, node2], massMatrix=zero,
            stiffnessMatrix=exu.MatrixContainer(km * vv), dampingMatrix=exu.MatrixContainer(c * vv),
            forceVector=list(km * loaded_flank_offset(m, loaded) * w)))  # fmt: skip
    force = lateral_mesh_force(config, m, theta_ref=theta_ref, held=held, loaded=loaded)
    return mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node1, node2], massMatrix=zero,
                                           forceUserFunction=force))  # fmt: skip


class GearboxModel:
    """A geared rotor-bearing system in exudyn, built from a description.

    Parameters
    ----------
    config : dict, GearboxConfig
        The description (TOML layout, see :mod:`gearmbs.gearbox`), or use
        :meth:`from_toml`.
    mesh : {"python", "linear"}
        Nonlinear mesh (Python user function) or the linear matrix mesh.
    preload : bool
        Start from the static deflection under the mean torques (each mesh on its loaded
        flank, :meth:`gearmbs.assembly.Assembly.static_state`).
    gear_model : {"matrix", "rigid-body"}
        How gears enter (:func:`add_gear_body`).

    Attributes
    ----------
    mbs, system_container : exudyn objects (add your own parts, then ``mbs.Assemble()``).
    nodes : list of NodeIndex
        Same order and coordinates as ``assembly.nodes`` (6 per node).
    gear_bodies, bearing_objects, mesh_objects, shaft_objects : dict
        exudyn items by name.
    assembly : gearmbs.assembly.Assembly
        The NumPy matrices of the same description (the independent reference).

    Examples
    --------
    >>> import gearmbs as gm
    >>> from gearmbs.gearbox import lumped_pair_config
    >>> cfg = lumped_pair_config(gm.presets.seed_paper(),
    ...                          ({"kxx": 8e8, "kyy": 5e8}, {"kxx": 6e8, "kyy": 4e8}))
    >>> m = gm.mbs.GearboxModel(cfg)
    >>> [round(f, 3) for f in m.modes().omega[:2] / 6.283185307179586]
    [735.155, 1131.661]
    """

    def __new__(cls, config=None, *args, **kwargs):
        # a description with a planetary stage builds the stage model instead
        if (config.get("planetary") if isinstance(config, dict)
                else getattr(config, "planetary", ())):  # fmt: skip
            from .planetary import PlanetaryModel

            return PlanetaryModel(config, *args, **kwargs)
        return super().__new__(cls)

    def __init__(self, config, mesh="python", preload=True, gear_model="matrix"):
        if mesh not in MESHES:
            raise GearParameterError("mesh", mesh, f"one of {MESHES}")
        if gear_model not in GEAR_MODELS:
            raise GearParameterError("gear_model", gear_model, f"one of {GEAR_MODELS}")
        self.gear_model = gear_model
        self.config = GearboxConfig.from_dict(config)
        self.mesh_kind = mesh
        self.preload = preload
        self.assembly = assemble(self.config)
        self._build(self.config.operation.input_speed)

    @classmethod
    def from_toml(cls, path, **kwargs):
        """Read the description from a TOML file."""
        return cls(GearboxConfig.from_toml(path), **kwargs)

    def _build(self, input_speed, spin=True, mesh=None):
        cfg, a = self.config, self.assembly
        self.system_container = exu.SystemContainer()
        mbs = self.mbs = self.system_container.AddSystem()
        gnode = mbs.AddNode(NodePointGround())
        mbs.AddObject(ObjectGround())
        self.ground_marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=gnode, coordinate=0))
        q0, v0 = initial_state(a, input_speed, preload=self.preload)
        if not spin:
            v0[:] = 0.0
        self._q0, self._v0 = q0, v0
        pos = rotor_positions(cfg)
        self.nodes = [None] * len(a.nodes)
        self.shaft_objects = {}
        self._shaft_G = {}
        for s in cfg.shafts:
            idx = [nd.index for nd in a.nodes if nd.rotor == s.name]
            stations = [a.nodes[i].z for i in idx]
            w = v0[6 * idx[0] + 5]
            held = [6 * k + c for k, i in enumerate(idx) for c in range(6) if 6 * i + c in a.locked]
            nodes, obj, G = add_shaft(mbs, s, stations, position=pos[s.name], spin=w,
                                      initial_state=[q0[6 * i:6 * i + 6] for i in idx], held=held)  # fmt: skip
            for i, nd in zip(idx, nodes):
                self.nodes[i] = nd
            self.shaft_objects[s.name] = obj
            self._shaft_G[s.name] = G
        self.gear_bodies = {}
        for g in cfg.gears:
            i = a.gear_node[g.name]
            if g.shaft is None:
                gb = add_gear_body(mbs, g, position=(*pos[g.name], 0.0), spin=v0[6 * i + 5],
                                   initial_state=q0[6 * i:6 * i + 6], model=self.gear_model)  # fmt: skip
                self.nodes[i] = gb.node
            else:
                gb = add_gear_body(mbs, g, node=self.nodes[i], spin=v0[6 * i + 5],
                                   model=self.gear_model)  # fmt: skip
            self.gear_bodies[g.name] = gb
        locked = set(a.locked.tolist())
        self.bearing_objects = {}
        for b in cfg.bearings:
            i = a.gear_node[b.gear] if b.gear else _node_of(a, b.shaft, b.position)
            self.bearing_objects[b.name] = add_bearing(mbs, self.nodes[i], b, ground_marker=self.ground_marker)
            if b.rigid:
                locked -= {6 * i, 6 * i + 1}
        for k in sorted(locked):
            mk = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=self.nodes[k // 6], coordinate=k % 6))
            mbs.AddObject(CoordinateConstraint(markerNumbers=[self.ground_marker, mk]))
        self.mesh_objects = {}
        self._theta_ref = []
        for mspec, mv in zip(cfg.meshes, a.meshes):
            i1, i2 = mv.nodes
            ref = q0[mv.phase_dof]
            self._theta_ref.append(ref)
            held = [6 * j + c for j, node in enumerate((i1, i2)) for c in range(6)
                    if 6 * node + c in a.locked]  # fmt: skip
            self.mesh_objects[mspec.name] = add_lateral_mesh(
                mbs, self.nodes[i1], self.nodes[i2], cfg, mspec, user_function=mesh or self.mesh_kind, theta_ref=ref, held=held,
                loaded=mv.loaded)
        s_in, s_out = cfg.sense(cfg.input_rotor), cfg.sense(cfg.load_rotor)
        mk_in = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=self.nodes[a.input_dof // 6], coordinate=5))
        mk_out = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=self.nodes[a.load_dof // 6], coordinate=5))
        self.input_load = mbs.AddLoad(LoadCoordinate(markerNumber=mk_in, load=s_in * cfg.input_torque))
        self.output_load = mbs.AddLoad(LoadCoordinate(markerNumber=mk_out, load=-s_out * cfg.load_torque))
        self.controller = None
        kc, cc, dof = controller_gains(a)
        if kc or cc:
            W = s_in * input_speed
            th0 = q0[dof]

            def torque(mbs, t, itemNumber, q, q_t):
                return [0, 0, 0, 0, 0, kc * (W * t + th0 - q[5]) + cc * (W - q_t[5])]

            self.controller = mbs.AddObject(ObjectGenericODE2(
                nodeNumbers=[self.nodes[dof // 6]], massMatrix=exu.MatrixContainer(np.zeros((6, 6))),
                forceUserFunction=torque))  # fmt: skip
        out = exu.OutputVariableType
        self._sensors = [(mbs.AddSensor(SensorNode(nodeNumber=nd, outputVariableType=out.Coordinates,
                                                   storeInternal=True, writeToFile=False)),
                          mbs.AddSensor(SensorNode(nodeNumber=nd, outputVariableType=out.Coordinates_t,
                                                   storeInternal=True, writeToFile=False)))
                         for nd in self.nodes]  # fmt: skip
        mbs.Assemble()

    # ---- linear analysis -----------------------------------------------------------------

    def linearized(self, speed=0.0, damped=False):
        """exudyn's linearisation ``(M, K, D)`` on the free coordinates, at input `speed`.

        Built on a copy of the model with the linear matrix mesh (mean stiffness, each
        mesh's loaded flank in contact: the coast line under a reversed load), at the given spin (exudyn's rigid bodies give their gyroscopic terms;
        the shafts' spin-times-G damping matrices are set for that speed).
        """
        lin = GearboxModel.__new__(GearboxModel)
        lin.config, lin.assembly, lin.mesh_kind, lin.preload = (self.config, self.assembly,
                                                                "linear", self.preload)  # fmt: skip
        lin.gear_model = self.gear_model
        lin._build(speed, spin=bool(speed))
        ss = exu.SimulationSettings()
        ss.solution.file.write = False
        # with gear_model="matrix" the linearised model is linear: a larger difference
        # step than exudyn's 1e-7 keeps the round-off of its numerical derivatives (about
        # eps / epsilon of each entry, 1e-10 on the lumped pair's frequencies) out of the
        # results (1e-14); rigid bodies have quadratic velocity terms and keep 1e-7
        eps = 1e-4 if self.gear_model == "matrix" else 1e-7
        ss.staticSolver.newton.numericalDifferentiation.relativeEpsilon = eps
        M, K, D = exu.solver.ComputeLinearizedSystem(lin.mbs, ss)[:3]
        M, K, D = (np.asarray(X.todense() if hasattr(X, "todense") else X) for X in (M, K, D))
        if not damped:
            D = D - self.assembly.C  # bearing and mesh damping of the linear model
        f = self.assembly.free
        return M[np.ix_(f, f)], K[np.ix_(f, f)], D[np.ix_(f, f)]

    def modes(self, speed=0.0):
        """Undamped natural modes from exudyn's linearisation (rigid-body modes left out).

        At ``speed = 0`` the real modes (:class:`gearmbs.assembly.Modes`, ascending
        omega in rad/s, a kind per mode). With a speed, the undamped gyroscopic system's
        frequencies (imaginary parts), shapes as real parts of the complex modes.
        """
        M, K, D = self.linearized(speed)
        a = self.assembly
        f = a.free
        Mfull = np.zeros((a.n, a.n))
        Mfull[np.ix_(f, f)] = M
        if speed == 0.0:
            Kfull = np.zeros((a.n, a.n))
            Kfull[np.ix_(f, f)] = K
            return modes_from_matrices(Mfull, Kfull, f, len(a.nodes), a.rigid_modes())
        lam, vec = state_space_modes(M, K, D, a.rigid_rotation(),
                                     rigid_extra=a.rigid_modes().shape[1] - 1)
        shapes = np.zeros((a.n, len(lam)))
        shapes[f] = vec.real
        kinds, fr = mode_kinds(Mfull, shapes, len(a.nodes))
        return Modes(lam.imag, shapes, kinds, fr)

    def campbell(self, speeds, damped=False):
        """Complex eigenvalues against input speed (rad/s), with whirl direction, from
        exudyn's linearisation (:class:`gearmbs.assembly.Campbell`)."""
        speeds = np.atleast_1d(np.asarray(speeds, float))
        a = self.assembly
        extra = a.rigid_modes().shape[1] - 1
        rows = []
        for s in speeds:
            M, K, D = self.linearized(s, damped)
            lam, vec = state_space_modes(M, K, D, a.rigid_rotation(), rigid_extra=extra)
            full = np.zeros((a.n, vec.shape[1]), complex)
            full[a.free] = vec
            rows.append((lam.imag, -lam.real / np.abs(lam),
                         [whirl_direction(full[:, j], a.nodes, self.config.sense)
                          for j in range(full.shape[1])]))  # fmt: skip
        w = min(len(r[0]) for r in rows)
        return Campbell(speeds, np.array([r[0][:w] for r in rows]),
                        np.array([r[1][:w] for r in rows]), np.array([r[2][:w] for r in rows]))  # fmt: skip

    # ---- time integration -----------------------------------------------------------------

    @positional_for_now("steps_per_period")
    def simulate(self, periods=100, transient=300, *, steps_per_period=256):
        """Integrate with exudyn's RK44 at fixed steps (per period of the first mesh).

        Returns a :class:`gearmbs.lateral.GearboxResult` of the recorded part.
        """
        for name, v, lo in (("periods", periods, 1), ("transient", transient, 0),
                            ("steps_per_period", steps_per_period, 4)):  # fmt: skip
            if isinstance(v, bool) or int(v) != v or v < lo:
                raise GearParameterError(name, v, f"an integer >= {lo}")
        if not self.config.meshes:
            raise GearParameterError("config.meshes", [], "at least one mesh")
        N = int(steps_per_period)
        if self.config.operation.input_speed <= 0:
            raise GearParameterError("operation.input_speed", self.config.operation.input_speed,
                                     "> 0 to simulate (the mesh period sets the step)")  # fmt: skip
        check_rk4_step(self.assembly, N, self.config.operation.input_speed)
        T = 2 * math.pi / self.config.mesh_frequency(self.config.meshes[0])
        steps = (int(transient) + int(periods)) * N
        ss = exu.SimulationSettings()
        ti = ss.timeIntegration
        ti.numberOfSteps = steps
        ti.endTime = steps * (T / N)
        ti.verboseMode = 0
        ti.automaticStepSize = False
        ss.solution.file.write = False
        if len(self.assembly.free) > 30:
            # FE shafts: the sparse solve of the (constant) mass matrix is 20 % faster
            ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        ss.solution.sensors.writePeriod = 0.5 * T / N
        ss.show.computationTime = False
        ss.show.statistics = False
        # initial values take effect only after Assemble (exudyn 1.13)
        self.mbs.Assemble()
        t0 = time.perf_counter()
        # the Python user functions allocate their return lists: exudyn's per-run
        # "memory allocations" warning says so and nothing else (failures are detected
        # from the return value and the sample count below)
        before = exu.config.printToConsole
        exu.config.printToConsole = False
        try:
            ok = self.mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
        finally:
            exu.config.printToConsole = before
        wall = time.perf_counter() - t0
        a = self.assembly
        t, Q, Qd = recorded_states(self.mbs, self._sensors, ok, steps, 6, a.n, self.config)
        sl = slice(int(transient) * N, None)
        res = GearboxResult(a, t[sl], Q[sl], Qd[sl], N, np.array(self._theta_ref),
                            wall_time=wall)  # fmt: skip
        if not np.all(np.isfinite(res.coordinates)):
            raise DivergenceError(self.config, float(res.t[-1]), hint="non-finite coordinates")
        return res


def _node_of(a, rotor, z):
    return min((nd for nd in a.nodes if nd.rotor == rotor), key=lambda nd: abs(nd.z - z)).index


def rotor_positions(config):
    """Centre (x, y) of each rotor's axis (m): the input at the origin, each driven
    rotor at the centre distance along its mesh's line of centres."""
    cfg = GearboxConfig.from_dict(config)
    pos = {cfg.input_rotor if cfg.meshes else cfg.rotors[0]: (0.0, 0.0)}
    changed = True
    while changed:
        changed = False
        for m in cfg.meshes:
            a, b = cfg.rotor(m.driving), cfg.rotor(m.driven)
            d = cfg.gear(m.driving).pitch_radius + cfg.gear(m.driven).pitch_radius
            psi = math.radians(m.orientation)
            if a in pos and b not in pos:
                pos[b] = (pos[a][0] + d * math.cos(psi), pos[a][1] + d * math.sin(psi))
                changed = True
            elif b in pos and a not in pos:
                pos[a] = (pos[b][0] - d * math.cos(psi), pos[b][1] - d * math.sin(psi))
                changed = True
    for c in cfg.rotors:
        pos.setdefault(c, (0.0, 0.0))
    return pos


def carrier_positions(config):
    """Deprecated name of :func:`rotor_positions`."""
    import warnings

    warnings.warn("carrier_positions is now rotor_positions; the old name goes in the next "
                  "release", DeprecationWarning, stacklevel=2)  # fmt: skip
    return rotor_positions(config)


def recorded_states(mbs, sensors, ok, total_steps, width, n, config):
    """Time and the coordinate and velocity histories of a run from its node sensors (a
    (coordinates, velocities) sensor pair per node, `width` coordinates each, into `n`
    columns); a run that stopped early raises :class:`DivergenceError`."""
    first = mbs.GetSensorStoredData(sensors[0][0])
    S = first.shape[0]
    if not ok or S != total_steps + 1:
        raise DivergenceError(config, float(first[-1, 0]) if S else 0.0,
                              hint=f"exudyn SolveDynamic returned {ok} after {S} of "
                              f"{total_steps + 1} samples")  # fmt: skip
    Q = np.zeros((S, n))
    Qd = np.zeros((S, n))
    for k, (sc, sv) in enumerate(sensors):
        Q[:, width * k:width * k + width] = mbs.GetSensorStoredData(sc)[:, 1:]
        Qd[:, width * k:width * k + width] = mbs.GetSensorStoredData(sv)[:, 1:]
    return first[:, 0], Q, Qd
