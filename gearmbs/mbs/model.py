"""The two-inertia torsional gear pair of Eq. 1 as an exudyn multibody model."""

import math
import time
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    CoordinateConstraint,
    LoadCoordinate,
    MarkerNodeCoordinate,
    Node1D,
    NodePointGround,
    NodeRigidBodyRxyz,
    ObjectGround,
    ObjectRigidBody,
    ObjectRotationalMass1D,
    SensorNode,
)

from ..pair.backlash import dead_zone, dead_zone_slope
from ..deprecation import positional_for_now, renamed
from ..errors import DivergenceError, GearParameterError
from ..pair.excitation import derivative_harmonics, fourier_series
from ..pair.params import GearPairParams
from ..errors import check_count as _count
from ..pair.sdof import static_deflection
from ..pair.mesh import mesh_force_expression
from .connector import add_mesh
from ..results import Result

ROTORS = ("1d", "3d")
SOLVERS = {
    "rk4": exu.DynamicSolverType.RK44,
    "generalized-alpha": exu.DynamicSolverType.GeneralizedAlpha,
}


@dataclass
class Rotor:
    """Items of one gear rotor: its node, body, rotation-coordinate marker and index."""

    node: object
    body: object
    marker: object
    coordinate: int
    sense: int = 1


@positional_for_now("kind", "angle", "speed", "ground_marker", "sense", "mass")
def add_rotor(mbs, inertia, *, kind="1d", angle=0.0, speed=0.0, ground_marker=None, sense=1,
              mass=1.0):  # fmt: skip
    """Add a rigid gear rotor turning about its axis (z for ``"3d"``).

    ``"1d"``: ``Node1D`` + ``ObjectRotationalMass1D``. ``"3d"``: ``NodeRigidBodyRxyz`` +
    ``ObjectRigidBody`` with the five other coordinates locked to `ground_marker`'s
    coordinate by ``CoordinateConstraint`` (RK44 eliminates these by fixing them at 0),
    ready for shafts and bearings to replace the locks (:mod:`gearmbs.mbs.gearbox` builds
    gears on bearings and shafts). A ``"3d"`` rotor turns physically in its running
    `sense` about +z (``-1``: clockwise, as the driven gear of a pair); `angle` and `speed`
    are given in that running sense and `mass` (kg) is the body's mass. Returns a
    :class:`Rotor` whose marker is the unwrapped rotation angle about +z.
    """
    if sense not in (1, -1):
        raise GearParameterError("sense", sense, "+1 or -1")
    if kind == "1d":
        node = mbs.AddNode(
            Node1D(
                referenceCoordinates=[0.0], initialCoordinates=[angle], initialVelocities=[speed]
            )
        )
        body = mbs.AddObject(ObjectRotationalMass1D(nodeNumber=node, inertia=inertia))
        coordinate = 0
    elif kind == "3d":
        node = mbs.AddNode(
            NodeRigidBodyRxyz(
                referenceCoordinates=[0.0] * 6,
                initialCoordinates=[0, 0, 0, 0, 0, sense * angle],
                initialVelocities=[0, 0, 0, 0, 0, sense * speed],
            )
        )
        # transverse inertia of a thin disc; only the polar one enters the pure-torsion model
        body = mbs.AddObject(
            ObjectRigidBody(
                nodeNumber=node, mass=mass, inertia=[inertia / 2, inertia / 2, inertia, 0, 0, 0]
            )
        )
        coordinate = 5
        for i in range(5):
            mk = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=i))
            mbs.AddObject(CoordinateConstraint(markerNumbers=[ground_marker, mk]))
    else:
        raise GearParameterError("rotors", kind, f"one of {ROTORS}")
    marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
    return Rotor(node, body, marker, coordinate, sense if kind == "3d" else 1)


@dataclass
class MBSResult(Result):
    """Recorded part of an exudyn gear-pair run.

    Attributes
    ----------
    t, theta1, theta2, omega1, omega2 : ndarray
        Time (s), rotation angles (rad) and speeds (rad/s).
    x, x_t : ndarray
        Dynamic transmission error ``rb1 theta1 - rb2 theta2`` (m) and its rate.
    e : ndarray
        Static transmission error e(t) (m).
    q : ndarray
        Reduced coordinate ``x - e`` (m), the q of Eq. 6.
    mesh_force : ndarray
        ``k(t) f(q) + c q'`` (N).
    tau, u, du : ndarray
        The same run in the dimensionless variables of Eq. 13.
    """

    params: GearPairParams
    t: np.ndarray
    theta1: np.ndarray
    theta2: np.ndarray
    omega1: np.ndarray
    omega2: np.ndarray
    steps_per_period: int
    wall_time: float = field(default=float("nan"))

    @property
    def x(self):
        return self.params.rb1 * self.theta1 - self.params.rb2 * self.theta2

    @property
    def x_t(self):
        return self.params.rb1 * self.omega1 - self.params.rb2 * self.omega2

    @property
    def e(self):
        p = self.params
        return fourier_series(p.omega_e * self.t, p.error, p.error_mean)

    @property
    def e_t(self):
        p = self.params
        return fourier_series(p.omega_e * self.t, derivative_harmonics(p.error, p.omega_e))

    @property
    def q(self):
        return self.x - self.e

    @property
    def q_t(self):
        return self.x_t - self.e_t

    @property
    def mesh_force(self):
        p = self.params
        return mesh_force_expression(
            self.t,
            self.x,
            self.x_t,
            p.km,
            p.c,
            p.b,
            p.omega_e,
            p.stiffness,
            p.error_mean,
            p.error,
            np.cos,
            dead_zone,
            contact=None if p.gap_damping else dead_zone_slope,
        )

    @property
    def tau(self):
        return self.t * self.params.omega0

    @property
    def u(self):
        return self.q / self.params.l

    @property
    def du(self):
        return self.q_t / (self.params.l * self.params.omega0)

    def poincare(self):
        """``(u, du)`` once per mesh period, from the first recorded sample."""
        N = self.steps_per_period
        return self.u[::N].copy(), self.du[::N].copy()

    def plot(self, kind="overview", **kwargs):
        """Time history, spectrum and phase portrait of u (:func:`gearmbs.plotting.plot_result`)."""
        from ..plotting import plot_result

        return plot_result(self, kind=kind, **kwargs)

    def to_npz(self, path):
        """Save the histories (physical and dimensionless) and the parameters to ``.npz``."""
        from ..io import save_npz

        names = ("t", "theta1", "theta2", "omega1", "omega2", "x", "q", "mesh_force", "tau", "u")
        return save_npz(
            path,
            {n: getattr(self, n) for n in names},
            physical=self.params,
            steps_per_period=self.steps_per_period,
        )


class GearPairModel:
    """Two rigid rotors coupled by the nonlinear mesh connector, in exudyn (Eq. 1).

    Parameters
    ----------
    params : GearPairParams
        Physical parameters.
    rotors : {"1d", "3d"}
        1-DOF rotational masses (fast) or 3D rigid bodies turning about z (to attach
        shafts and bearings later); both give the same q(t).
    user_function : {"symbolic", "python", "none"}
        Mesh connector implementation (see :func:`gearmbs.mbs.add_mesh`); ``"none"`` is
        exudyn's built-in linear spring-damper (no backlash, no k(t), no e(t)).
    rotating : bool
        Start the rotors at their nominal speeds (input speed ``omega_e / z1``); the
        relative motion, and so q(t), does not depend on it.

    Examples
    --------
    >>> import gearmbs as gm
    >>> m = gm.mbs.GearPairModel(gm.presets.seed_paper())
    >>> res = m.simulate(periods=5, transient=5, steps_per_period=64)
    >>> res.u.shape
    (321,)
    """

    def __init__(self, params, rotors="1d", user_function="symbolic", rotating=True):
        if not isinstance(params, GearPairParams):
            raise GearParameterError("params", params, "a gearmbs.GearPairParams")
        if rotors not in ROTORS:
            raise GearParameterError("rotors", rotors, f"one of {ROTORS}")
        self.rotors = rotors
        self.user_function = user_function
        self.rotating = rotating
        self.system_container = exu.SystemContainer()
        self.mbs = self.system_container.AddSystem()
        mbs = self.mbs
        ground = None
        if rotors == "3d":
            gnode = mbs.AddNode(NodePointGround())
            mbs.AddObject(ObjectGround())
            ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=gnode, coordinate=0))
        # "3d": solid-disc masses, gear 2 physically clockwise (its angle about +z is
        # minus its running angle), so the mesh and load act on it with that sign
        masses = [7850.0 * math.pi * g.pitch_radius**2 * g.face_width
                  for g in (params.gear1, params.gear2)]  # fmt: skip
        self.rotor1 = add_rotor(mbs, params.gear1.inertia, kind=rotors, ground_marker=ground,
                                mass=masses[0])  # fmt: skip
        self.rotor2 = add_rotor(mbs, params.gear2.inertia, kind=rotors, ground_marker=ground,
                                sense=-1, mass=masses[1])  # fmt: skip
        s2 = self.rotor2.sense
        self.load1 = mbs.AddLoad(LoadCoordinate(markerNumber=self.rotor1.marker, load=params.T1))
        self.load2 = mbs.AddLoad(LoadCoordinate(markerNumber=self.rotor2.marker,
                                                load=-s2 * params.T2))  # fmt: skip
        self.mesh = add_mesh(mbs, self.rotor1.marker, self.rotor2.marker, params, user_function=user_function,
                             driven_sense=s2)  # fmt: skip
        out = exu.OutputVariableType
        self._sensors = [
            mbs.AddSensor(
                SensorNode(
                    nodeNumber=r.node, outputVariableType=v, storeInternal=True, writeToFile=False
                )
            )
            for r in (self.rotor1, self.rotor2)
            for v in (out.Coordinates, out.Coordinates_t)
        ]
        self.params = params
        mbs.Assemble()

    def update(self, params):
        """Change parameter values between runs without rebuilding (see
        :meth:`MeshConnector.update` for what must stay fixed)."""
        if (params.gear1.inertia, params.gear2.inertia) != (
            self.params.gear1.inertia,
            self.params.gear2.inertia,
        ):
            raise GearParameterError(
                "params", "different inertias", "the inertias the model was built with"
            )
        self.mesh.update(params)
        self.mbs.SetLoadParameter(self.load1, "load", params.T1)
        self.mbs.SetLoadParameter(self.load2, "load", -self.rotor2.sense * params.T2)
        self.params = params

    def initial_rotor_state(self, u0, du0):
        """Angles and speeds ``((theta1, theta2), (omega1, omega2))`` giving the
        dimensionless initial state (u0, du0) of Eq. 13, on top of the nominal rotation."""
        p = self.params
        x0 = u0 * p.l + fourier_series(0.0, p.error, p.error_mean)
        x0_t = du0 * p.l * p.omega0 + fourier_series(0.0, derivative_harmonics(p.error, p.omega_e))
        w1 = p.input_speed if self.rotating else 0.0
        w2 = w1 * p.gear1.z / p.gear2.z
        return (x0 / p.rb1, 0.0), (w1 + x0_t / p.rb1, w2)

    def _set_rotor_state(self, angles, speeds):
        for rotor, angle, speed in zip((self.rotor1, self.rotor2), angles, speeds):
            n = 1 if rotor.coordinate == 0 else 6
            ang = [0.0] * n
            spd = [0.0] * n
            ang[rotor.coordinate] = rotor.sense * angle
            spd[rotor.coordinate] = rotor.sense * speed
            self.mbs.SetNodeParameter(rotor.node, "initialCoordinates", ang)
            self.mbs.SetNodeParameter(rotor.node, "initialVelocities", spd)
        # initial values take effect only after Assemble (exudyn 1.13)
        self.mbs.Assemble()

    @renamed(solver="method")
    @positional_for_now("periods", "transient", "steps_per_period", "method", "initial_state",
                        "initial_angles", "initial_speeds")
    def simulate(
        self,
        *,
        periods=100,
        transient=300,
        steps_per_period=256,
        method="rk4",
        initial_state=None,
        initial_angles=None,
        initial_speeds=None,
    ):
        """Run the model and return the recorded part after `transient` mesh periods.

        Parameters
        ----------
        periods, transient : int
            Mesh periods recorded, and integrated first and discarded.
        steps_per_period : int
            Fixed time steps per mesh period ``2 pi / omega_e`` (default as the SDOF solver).
        method : {"rk4", "generalized-alpha"}
            Explicit RK44 (default) or implicit generalized-alpha (``solver=`` in earlier
            releases).
        initial_state : None or (u0, du0)
            Dimensionless initial q and dq/dtau; default: the static deflection, at rest
            relative to the nominal rotation (same as the SDOF solver).
        initial_angles, initial_speeds : (float, float), optional
            Rotor angles (rad) and speeds (rad/s) instead of `initial_state` (both needed).

        Returns
        -------
        MBSResult
        """
        periods = _count("periods", periods, 1)
        transient = _count("transient", transient, 0)
        N = _count("steps_per_period", steps_per_period, 4)
        if method not in SOLVERS:
            raise GearParameterError("method", method, f"one of {sorted(SOLVERS)}")
        p = self.params
        d = p.dimensionless()
        if initial_angles is not None or initial_speeds is not None:
            if initial_state is not None:
                raise GearParameterError(
                    "initial_state",
                    initial_state,
                    "None when initial_angles/initial_speeds are given",
                )
            for name, v in (("initial_angles", initial_angles), ("initial_speeds", initial_speeds)):
                if v is None or len(v) != 2 or not all(math.isfinite(float(a)) for a in v):
                    raise GearParameterError(name, v, "two finite numbers (gear 1, gear 2)")
            angles, speeds = initial_angles, initial_speeds
        else:
            if initial_state is None:
                u0, du0 = static_deflection(d), 0.0
            else:
                try:
                    u0, du0 = (float(x) for x in initial_state)
                except (TypeError, ValueError):
                    raise GearParameterError("initial_state", initial_state,
                                             "two finite numbers (u0, du0)") from None  # fmt: skip
            if not (math.isfinite(u0) and math.isfinite(du0)):
                raise GearParameterError("initial_state", initial_state, "finite (u0, du0)")
            angles, speeds = self.initial_rotor_state(u0, du0)
        self._set_rotor_state(angles, speeds)

        T = 2 * math.pi / p.omega_e
        steps = (transient + periods) * N
        ss = exu.SimulationSettings()
        ti = ss.timeIntegration
        ti.numberOfSteps = steps
        ti.endTime = steps * (T / N)
        ti.verboseMode = 0
        ti.solverType = SOLVERS[method]
        ti.automaticStepSize = False
        if method == "generalized-alpha":
            ti.newton.useModifiedNewton = True
            # exudyn 1.13's analytic Jacobian of SpringDamperExt ignores factor0/factor1
            ti.newton.numericalDifferentiation.forODE2 = True
        ss.solution.file.write = False
        ss.solution.sensors.writePeriod = 0.5 * T / N
        ss.show.computationTime = False
        ss.show.statistics = False
        t0 = time.perf_counter()
        ok = self.mbs.SolveDynamic(ss, solverType=SOLVERS[method])
        wall = time.perf_counter() - t0
        data = [self.mbs.GetSensorStoredData(s) for s in self._sensors]
        t = data[0][:, 0]
        if not ok or t.size != steps + 1:
            raise DivergenceError(
                d,
                float(t[-1] * p.omega0) if t.size else 0.0,
                hint=f"exudyn SolveDynamic returned {ok} after {t.size} of {steps + 1} samples",
            )
        col = 1 + self.rotor1.coordinate
        sl = slice(transient * N, None)
        res = MBSResult(
            p,
            t[sl],
            data[0][sl, col],
            self.rotor2.sense * data[2][sl, col],
            data[1][sl, col],
            self.rotor2.sense * data[3][sl, col],
            N,
            wall,
        )
        if not np.all(np.isfinite(res.x)):
            raise DivergenceError(d, float(res.tau[np.argmin(np.isfinite(res.x))]))
        return res
