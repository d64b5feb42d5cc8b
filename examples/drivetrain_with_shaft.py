"""Put the gear mesh into a larger exudyn model: motor, elastic input shaft, gear pair.

The mesh connector is added with :func:`gearmbs.mbs.add_mesh` between rotors this script
builds itself; a torsional spring-damper (the input shaft) couples a motor inertia to the
pinion. With a very stiff shaft, motor and pinion turn as one body and the mesh response
approaches that of the rigid pair whose pinion carries the motor's inertia too::

    python examples/drivetrain_with_shaft.py [OUT]
"""

import math
import sys
from pathlib import Path

import exudyn as exu
import numpy as np
from exudyn.itemInterface import LoadCoordinate, ObjectConnectorCoordinateSpringDamper, SensorNode

import gearmbs as gm
from gearmbs.mbs import add_mesh, add_rotor

MOTOR_INERTIA = 0.05  # kg m^2


def run(shaft_stiffness, phys, periods=60, N=256):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    d = phys.dimensionless()
    x0 = phys.l * gm.static_deflection(d) + gm.fourier_series(0.0, phys.error, phys.error_mean)
    x0_t = gm.fourier_series(0.0, gm.pair.excitation.derivative_harmonics(phys.error, phys.omega_e))
    twist = phys.T1 / shaft_stiffness  # static shaft twist carrying T1
    # start at the operating speed (the mesh excitation runs at omega_e from t = 0), with
    # the SDOF reference's initial state: static deflection, u' = 0
    w1 = phys.input_speed + x0_t / phys.rb1
    w2 = phys.input_speed * phys.gear1.z / phys.gear2.z
    motor = add_rotor(mbs, MOTOR_INERTIA, angle=x0 / phys.rb1 + twist, speed=w1)
    pinion = add_rotor(mbs, phys.gear1.inertia, angle=x0 / phys.rb1, speed=w1)
    wheel = add_rotor(mbs, phys.gear2.inertia, speed=w2)
    mbs.AddObject(
        ObjectConnectorCoordinateSpringDamper(
            markerNumbers=[pinion.marker, motor.marker],
            stiffness=shaft_stiffness,
            damping=2 * 0.02 * math.sqrt(shaft_stiffness * MOTOR_INERTIA),
        )
    )
    mbs.AddLoad(LoadCoordinate(markerNumber=motor.marker, load=phys.T1))
    mbs.AddLoad(LoadCoordinate(markerNumber=wheel.marker, load=-phys.T2))
    mesh = add_mesh(mbs, pinion.marker, wheel.marker, phys)
    sensors = [
        mbs.AddSensor(
            SensorNode(
                nodeNumber=r.node,
                storeInternal=True,
                writeToFile=False,
                outputVariableType=exu.OutputVariableType.Coordinates,
            )
        )
        for r in (pinion, wheel)
    ]
    mbs.Assemble()
    ss = exu.SimulationSettings()
    T = 2 * math.pi / phys.omega_e
    ss.timeIntegration.numberOfSteps = periods * N
    ss.timeIntegration.endTime = periods * T
    ss.timeIntegration.verboseMode = 0
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 0.5 * T / N
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
    (t, th1), (_, th2) = [mbs.GetSensorStoredData(s).T for s in sensors]
    q = (
        phys.rb1 * th1
        - phys.rb2 * th2
        - gm.fourier_series(phys.omega_e * t, phys.error, phys.error_mean)
    )
    del mesh  # the connector (and its symbolic expression) lives as long as mbs needs it
    return t * phys.omega0, q / phys.l


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "gearmbs-output")
    out.mkdir(parents=True, exist_ok=True)
    import dataclasses

    phys = gm.presets.seed_paper(Omega=1.3, T1=200.0)  # period-2 with impacts when rigid
    rigid = dataclasses.replace(
        phys, gear1=dataclasses.replace(phys.gear1, inertia=phys.gear1.inertia + MOTOR_INERTIA)
    )
    # same mesh frequency, so tau of the rigid pair is rescaled to the gear pair's omega_0
    r = gm.simulate(rigid, periods=60, transient=0, steps_per_period=256)
    ref_tau, ref_u = r.t * phys.omega0, r.u
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4), layout="constrained")
    ax.plot(ref_tau, ref_u, lw=1.5, label="rigid pair, pinion + motor inertia (SDOF)")
    for k in (1e4, 1e6, 1e8):
        tau, u = run(k, phys)
        # fluctuation about the mean (an RMS including the mean would hide a different
        # response behind the common static deflection)
        (std, mean), (std_r, mean_r) = ((np.std(v[-5120:]), np.mean(v[-5120:]))
                                        for v in (u, ref_u))  # fmt: skip
        print(f"shaft {k:.0e} N m/rad: over the last 20 periods u = {mean:.4g} +- {std:.4g} "
              f"(RMS about the mean); rigid pair {mean_r:.4g} +- {std_r:.4g}")  # fmt: skip
        ax.plot(tau, u, lw=0.7, label=f"shaft {k:.0e} N m/rad")
    ax.set_xlabel(r"$\tau$")
    ax.set_ylabel("$u$")
    ax.legend(fontsize=8)
    fig.savefig(out / "drivetrain_with_shaft.png", dpi=120)
    print(f"wrote {out}/drivetrain_with_shaft.png")
