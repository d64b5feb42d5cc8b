"""A planetary stage in exudyn: planar rigid bodies, pin springs in the carrier frame, meshes.

Every member (sun, ring, carrier, planets) is a ``NodeRigidBody2D`` + ``ObjectRigidBody2D``
(absolute coordinates: displacement of the centre and rotation angle); the carrier body
turns, and the planets are bodies in the fixed frame carried by it, so the Coriolis and
centripetal effects of the turning carrier are in the model without being written. Per
planet one ``ObjectGenericODE2`` over (sun, ring, carrier, planet) with a Python
``forceUserFunction``: its sun mesh, ring mesh and pin bearing from
:meth:`gearmbs.planetary.dynamics.StageForces.planet` (the package's one mesh-force
formula, the pin resolved in the carrier frame). Central members' bearings and torsional
springs are linear ``ObjectGenericODE2`` matrices; torques are ``LoadCoordinate``.
"""

import dataclasses
import math
import time

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    LoadCoordinate,
    MarkerNodeCoordinate,
    NodeRigidBody2D,
    ObjectGenericODE2,
    ObjectRigidBody2D,
    SensorNode,
)

from .gearbox import recorded_states
from ..errors import DivergenceError, GearParameterError
from ..gearbox.description import GearboxConfig
from ..planetary.description import CENTRAL
from ..planetary.dynamics import PlanetaryResult, StageForces, check_stage_step, static_solution
from ..planetary.lumped import (PlanetaryCampbell, PlanetaryModes, gyroscopic_modes,
                                m_orthogonal_complement, mode_kinds, rigid_rotations)  # fmt: skip
from ..deprecation import positional_for_now


def linear_stage_config(config, damped=False):
    """The config with every stage mesh linear (no backlash, harmonics, errors), no pin
    errors, and (unless `damped`) no damping: the model exudyn linearises."""
    cfg = GearboxConfig.from_dict(config)
    st = cfg.planetary[0]
    zero = dict(backlash=0.0, stiffness_harmonics=(), error=(), error_mean=0.0)
    if not damped:
        zero["damping_ratio"] = 0.0
    ch = dict(sun_mesh=dataclasses.replace(st.sun_mesh, **zero),
              ring_mesh=dataclasses.replace(st.ring_mesh, **zero),
              pin_errors=tuple((0.0, 0.0) for _ in st.pin_errors))  # fmt: skip
    if not damped:
        for r in CENTRAL + ("planet",):
            m = getattr(st, r)
            b = dataclasses.replace(m.bearing, cxx=0.0, cyy=0.0, cxy=0.0, cyx=0.0)
            ch[r] = dataclasses.replace(m, bearing=b, torsional_damping=0.0)
    st = dataclasses.replace(st, **ch)
    op = dataclasses.replace(cfg.operation, input_torque=None, load_torque=None)
    return dataclasses.replace(cfg, planetary=(st,), operation=op)


class PlanetaryModel:
    """A planetary stage in exudyn, built from a description with ``[[planetary]]``.

    ``gm.mbs.GearboxModel(config)`` returns one for such a config.

    Parameters
    ----------
    config : dict or GearboxConfig
    preload : bool
        Start from the static solution under the mean loads (and the centrifugal force),
        in the steady operating motion.
    input_speed : float, optional
        Overrides ``operation.input_speed`` (rad/s).

    Attributes
    ----------
    mbs, system_container : exudyn objects
    nodes, bodies : dict
        Member name -> exudyn node / body.
    planet_objects : list
        The per-planet mesh and pin objects.
    forces : gearmbs.planetary.dynamics.StageForces
    """

    def __init__(self, config, mesh="python", preload=True, gear_model=None, input_speed=None):
        if mesh != "python":
            raise GearParameterError("mesh", mesh, "'python' for a planetary stage")
        self.config = GearboxConfig.from_dict(config)
        self.stage = self.config.planetary[0]
        self.preload = preload
        self.forces = StageForces(self.config, input_speed)
        q0 = static_solution(self.forces).q if preload else np.zeros(self.forces.n)
        self._build(self.forces, q0, self.forces.nominal_velocities(q0))

    @classmethod
    def from_toml(cls, path, **kwargs):
        return cls(GearboxConfig.from_toml(path), **kwargs)

    def _build(self, sf, q0, v0):
        st = sf.stage
        self.system_container = exu.SystemContainer()
        mbs = self.mbs = self.system_container.AddSystem()
        members = [st.sun, st.ring, st.carrier] + [st.planet] * st.planets
        refs = [(0.0, 0.0)] * 3 + [(sf.a * math.cos(p), sf.a * math.sin(p)) for p in sf.psi]
        self.nodes, self.bodies = {}, {}
        for j, (name, m, ref) in enumerate(zip(st.member_names, members, refs)):
            sl = slice(3 * j, 3 * j + 3)
            nd = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[ref[0], ref[1], 0.0],
                                             initialCoordinates=list(q0[sl]),
                                             initialVelocities=list(v0[sl])))  # fmt: skip
            self.nodes[name] = nd
            self.bodies[name] = mbs.AddObject(ObjectRigidBody2D(nodeNumber=nd, mass=m.mass,
                                                                inertia=m.polar_inertia))  # fmt: skip
        zero3 = exu.MatrixContainer(np.zeros((3, 3)))
        self.support_objects = {}
        for j, r in enumerate(CENTRAL):
            m = getattr(st, r)
            K = np.zeros((3, 3))
            C = np.zeros((3, 3))
            K[:2, :2], C[:2, :2] = m.bearing.K, m.bearing.C
            K[2, 2], C[2, 2] = m.torsional_stiffness, m.torsional_damping
            self.support_objects[st.member_names[j]] = mbs.AddObject(ObjectGenericODE2(
                nodeNumbers=[self.nodes[st.member_names[j]]], massMatrix=zero3,
                stiffnessMatrix=exu.MatrixContainer(K), dampingMatrix=exu.MatrixContainer(C)))  # fmt: skip
        zero12 = exu.MatrixContainer(np.zeros((12, 12)))
        self.planet_objects = []
        central = [self.nodes[n] for n in st.member_names[:3]]
        for n in range(st.planets):
            self.planet_objects.append(mbs.AddObject(ObjectGenericODE2(
                nodeNumbers=central + [self.nodes[st.member_names[3 + n]]], massMatrix=zero12,
                forceUserFunction=_planet_user_function(sf, n))))  # fmt: skip
        self.loads = {}
        for j, T in enumerate(sf.torques):
            if T != 0.0:
                mk = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=central[j], coordinate=2))
                self.loads[st.member_names[j]] = mbs.AddLoad(LoadCoordinate(markerNumber=mk, load=T))
        out = exu.OutputVariableType
        self._sensors = [(mbs.AddSensor(SensorNode(nodeNumber=nd, outputVariableType=out.Coordinates,
                                                   storeInternal=True, writeToFile=False)),
                          mbs.AddSensor(SensorNode(nodeNumber=nd, outputVariableType=out.Coordinates_t,
                                                   storeInternal=True, writeToFile=False)))
                         for nd in self.nodes.values()]  # fmt: skip
        mbs.Assemble()

    # ---- linear analysis -------------------------------------------------------------------

    def mesh_phases(self):
        """Mesh name -> phase as a fraction of a mesh period (:meth:`PlanetaryStage.mesh_phases`)."""
        return self.stage.mesh_phases()

    def linearized(self, carrier_speed=0.0, damped=False):
        """exudyn's linearisation ``(M, K, D)`` in absolute coordinates, on a copy with
        linear meshes, at the undeflected state with the carrier turning at
        `carrier_speed` (rad/s) and every member at its nominal speed."""
        lin = PlanetaryModel.__new__(PlanetaryModel)
        lin.config = linear_stage_config(self.config, damped)
        lin.stage = lin.config.planetary[0]
        wc = self.forces.ratios["carrier"]
        if carrier_speed and wc == 0:
            raise GearParameterError("carrier_speed", carrier_speed,
                                     "0: the carrier is held in this stage")  # fmt: skip
        sf = StageForces(lin.config, input_speed=carrier_speed / wc if carrier_speed else 0.0) \
            if carrier_speed else _forces_at_rest(lin.config)
        lin.forces = sf
        q0 = np.zeros(sf.n)
        lin._build(sf, q0, sf.nominal_velocities(q0))
        ss = exu.SimulationSettings()
        ss.solution.file.write = False
        # the user functions are smooth: a larger difference step than exudyn's 1e-7 keeps
        # the round-off of its numerical derivatives out of the results
        ss.staticSolver.newton.numericalDifferentiation.relativeEpsilon = 1e-5
        M, K, D = exu.solver.ComputeLinearizedSystem(lin.mbs, ss)[:3]
        return tuple(np.asarray(X.todense() if hasattr(X, "todense") else X) for X in (M, K, D))

    def _rotating_frame(self, W, damped=False):
        # q_abs = R(W t) T x: at t = 0, T' = W J T and T'' = -W^2 P T (J rotates the
        # translations by 90 deg, P keeps them); substitute and project with T^T
        M, K, D = self.linearized(W, damped)
        T = self.forces.lumped_transform()
        n = T.shape[0]
        J = np.zeros((n, n))
        P = np.zeros((n, n))
        for j in range(n // 3):
            J[3 * j, 3 * j + 1], J[3 * j + 1, 3 * j] = -1.0, 1.0
            P[3 * j, 3 * j] = P[3 * j + 1, 3 * j + 1] = 1.0
        Mr = T.T @ M @ T
        Dr = T.T @ (2 * W * M @ J + D) @ T
        Kr = T.T @ (K - W**2 * M @ P + W * D @ J) @ T
        return Mr, Kr, Dr

    def modes(self, speed=0.0):
        """Undamped modes from exudyn's linearisation, in the lumped coordinates
        (:class:`gearmbs.planetary.lumped.PlanetaryModes`, rad/s ascending, rigid modes
        out, ``.kind``). With a carrier `speed` (rad/s): the gyroscopic system's
        frequencies, shapes as real parts."""
        import scipy.linalg

        R = rigid_rotations(self.stage)
        if speed:
            M, K, D = self._rotating_frame(speed)
            lam, vec = gyroscopic_modes(M, K, D, R)
            kinds, fr = mode_kinds(M, vec.real, tol=1e-6)
            return PlanetaryModes(lam.imag, vec.real, kinds, fr)
        M, K, _ = self._rotating_frame(0.0)
        Z = m_orthogonal_complement(M, R)
        Mz, Kz = Z.T @ M @ Z, Z.T @ K @ Z
        lam, v = scipy.linalg.eig(Kz, Mz)
        order = np.argsort(lam.real)
        lam, v = lam.real[order], Z @ v.real[:, order]
        v /= np.sqrt(np.einsum("ij,ij->j", v, M @ v))
        kinds, fr = mode_kinds(M, v)
        return PlanetaryModes(np.sqrt(np.maximum(lam, 0.0)), v, kinds, fr)

    def campbell(self, carrier_speeds, damped=False):
        """Complex modes against carrier speed (rad/s) from exudyn's linearisation in the
        carrier frame (:class:`gearmbs.planetary.lumped.PlanetaryCampbell`)."""
        speeds = np.atleast_1d(np.asarray(carrier_speeds, float))
        R = rigid_rotations(self.stage)
        rows = []
        for W in speeds:
            M, K, D = self._rotating_frame(W, damped)
            lam, vec = gyroscopic_modes(M, K, D, R)
            rows.append((lam.imag, -lam.real / np.abs(lam), mode_kinds(M, vec, tol=1e-6)[0]))
        w = min(len(r[0]) for r in rows)
        return PlanetaryCampbell(speeds, np.array([r[0][:w] for r in rows]),
                                 np.array([r[1][:w] for r in rows]), [r[2][:w] for r in rows])  # fmt: skip

    # ---- time integration -------------------------------------------------------------------

    @positional_for_now("steps_per_period")
    def simulate(self, periods=100, transient=300, *, steps_per_period=256):
        """Integrate with exudyn's RK44 at fixed steps (per mesh period ``2 pi / omega_m``).

        Returns a :class:`gearmbs.planetary.dynamics.PlanetaryResult`: ``mesh_force``,
        ``delta``, ``theta``, ``bearing_forces`` by name, ``load_sharing``.
        """
        for name, v, lo in (("periods", periods, 1), ("transient", transient, 0),
                            ("steps_per_period", steps_per_period, 4)):  # fmt: skip
            if isinstance(v, bool) or int(v) != v or v < lo:
                raise GearParameterError(name, v, f"an integer >= {lo}")
        sf = self.forces
        if sf.omega_m <= 0:
            raise GearParameterError("operation.input_speed", sf.input_speed,
                                     "> 0 to simulate (the mesh period sets the step)")  # fmt: skip
        N = int(steps_per_period)
        check_stage_step(sf, N)
        h = 2 * math.pi / sf.omega_m / N
        steps = (int(transient) + int(periods)) * N
        ss = exu.SimulationSettings()
        ti = ss.timeIntegration
        ti.numberOfSteps = steps
        ti.endTime = steps * h
        ti.verboseMode = 0
        ti.automaticStepSize = False
        ss.solution.file.write = False
        ss.solution.sensors.writePeriod = 0.5 * h
        ss.show.computationTime = False
        ss.show.statistics = False
        self.mbs.Assemble()
        before = exu.config.printToConsole
        exu.config.printToConsole = False
        t0 = time.perf_counter()
        try:
            ok = self.mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
        finally:
            exu.config.printToConsole = before
        wall = time.perf_counter() - t0
        t, Q, Qd = recorded_states(self.mbs, self._sensors, ok, steps, 3, sf.n, self.config)
        sl = slice(int(transient) * N, None)
        res = PlanetaryResult(sf, t[sl], Q[sl], Qd[sl], N, wall_time=wall)
        if not np.all(np.isfinite(res.coordinates)):
            raise DivergenceError(self.config, float(res.t[-1]), hint="non-finite coordinates")
        return res


def _forces_at_rest(cfg):
    op = dataclasses.replace(cfg.operation, input_speed=0.0, input_torque=None, load_torque=None)
    return StageForces(dataclasses.replace(cfg, operation=op))


def _planet_user_function(sf, n):
    planet = sf.planet

    def force(mbs, t, itemNumber, q, q_t):
        q, v = list(q), list(q_t)
        return planet(n, t, q[0:3], v[0:3], q[3:6], v[3:6], q[6:9], v[6:9], q[9:12], v[9:12])[0]

    return force
