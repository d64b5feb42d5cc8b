"""The exudyn gear pair against the SDOF solver, and its building blocks."""

import dataclasses
import math

import exudyn as exu
import numpy as np
import pytest
from exudyn.itemInterface import (
    LoadCoordinate,
    MarkerNodeCoordinate,
    Node1D,
    ObjectRotationalMass1D,
)

import gearmbs as gm
from gearmbs.mbs import GearPairModel, add_mesh, mesh_force_expression


def S(**kw):
    """The seed_paper preset at 200 N m input torque (F0 = 1.62)."""
    return gm.presets.seed_paper(**{"T1": 200.0, **kw})


def compare(ph, rotors, uf, periods=6, transient=20, N=256):
    m = GearPairModel(ph, rotors=rotors, user_function=uf).simulate(periods, transient, N)
    s = gm.simulate(ph.dimensionless(), periods, transient, N)
    return m, s, float(np.max(np.abs(m.u - s.u)) / np.ptp(s.u))


@pytest.mark.parametrize("rotors", ["1d", "3d"])
@pytest.mark.parametrize("uf", ["symbolic", "python"])
def test_impacting_case_matches_sdof_at_equal_steps(rotors, uf):
    # paper's error harmonics, b = 1 um: double-sided impacts every period
    m, s, err = compare(S(sigma=0.2, b=1e-6), rotors, uf)
    assert s.summary.backside_impacts[0] > 0
    # RK4 on the two rotors equals RK4 on q up to the quadrature of e'(t) inside the
    # stages (O(h^4)) and the round-off of x = rb1 theta1 - rb2 theta2 (1e-9 here)
    assert err < 1e-6
    np.testing.assert_allclose(m.tau, s.tau, rtol=1e-12)


def test_contact_case_matches_closed_form_amplitude():
    ph = S(sigma=0.0, error=((0.3e-6, 0.0),))
    d = ph.dimensionless()
    m = GearPairModel(ph).simulate(periods=10, transient=300, steps_per_period=256)
    A = d.Omega**2 * 0.3 / math.hypot(1 - d.Omega**2, 2 * d.zeta * d.Omega)
    assert 0.5 * np.ptp(m.u) == pytest.approx(A, rel=1e-4)
    # the mean mesh force carries the load of Eq. 5
    assert np.mean(m.mesh_force[:-1]) == pytest.approx(ph.Fm, rel=1e-6)


def test_symbolic_and_python_connectors_agree_to_round_off():
    ph = S(Omega=1.3)
    a = GearPairModel(ph, user_function="symbolic").simulate(periods=4, transient=4, steps_per_period=128)
    b = GearPairModel(ph, user_function="python").simulate(periods=4, transient=4, steps_per_period=128)
    np.testing.assert_allclose(a.theta1, b.theta1, rtol=1e-13, atol=0)
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-8 * np.ptp(a.u))


def test_rotor_kinds_agree():
    ph = S(Omega=1.3)
    a = GearPairModel(ph, rotors="1d").simulate(periods=4, transient=4, steps_per_period=128)
    b = GearPairModel(ph, rotors="3d").simulate(periods=4, transient=4, steps_per_period=128)
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-8 * np.ptp(a.u))


def test_symbolic_connector_evaluates_the_shared_formula():
    ph = S(Omega=1.3, b=2e-6)
    m = GearPairModel(ph)
    sym = m.mesh._symbolic
    for t, x, v in ((0.0, 25e-6, 0.0), (3e-4, 21e-6, 1e-3), (7e-4, 10e-6, -2e-3)):
        expected = mesh_force_expression(
            t,
            x,
            v,
            ph.km,
            ph.c,
            ph.b,
            ph.omega_e,
            ph.stiffness,
            ph.error_mean,
            ph.error,
            math.cos,
            gm.pair.backlash.make_dead_zone(min, max),
        )
        got = sym.Evaluate(m.mbs, t, 0, x, v, ph.km, ph.c, 0, 0, 0, 0, 0, 0, 0)
        assert got == pytest.approx(expected, rel=1e-12, abs=1e-9)


def test_update_without_rebuilding_matches_a_fresh_model():
    ph = S(Omega=1.3)
    new = dataclasses.replace(
        ph,
        b=2e-6,
        zeta=0.07,
        T1=300.0,
        stiffness=((0.25 * ph.km, 0.3),),
        error=((4e-6, 0.1), (0.3e-6, 3.0), (0.5e-6, 0.2)),
    ).with_frequency_ratio(1.1)
    for uf in ("symbolic", "python"):
        m = GearPairModel(ph, user_function=uf)
        m.simulate(periods=2, transient=0, steps_per_period=64)
        m.update(new)
        a = m.simulate(periods=4, transient=4, steps_per_period=128)
        b = GearPairModel(new, user_function=uf).simulate(periods=4, transient=4, steps_per_period=128)
        np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-12 * np.ptp(b.u))
    # a different number of harmonics needs no rebuild either
    fewer = dataclasses.replace(new, error=new.error[:1], stiffness=())
    m.update(fewer)
    a = m.simulate(periods=4, transient=4, steps_per_period=128)
    b = GearPairModel(fewer, user_function=uf).simulate(periods=4, transient=4, steps_per_period=128)
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-12 * np.ptp(b.u))
    with pytest.raises(gm.GearParameterError, match="base radii"):
        m.update(dataclasses.replace(ph, gear1=dataclasses.replace(ph.gear1, z=63)))


def test_add_mesh_into_a_user_system():
    # the caller's own rotors, loads and solver settings; the mesh is the only gearmbs item
    ph = S(Omega=1.3)
    d = ph.dimensionless()
    x0 = ph.l * gm.static_deflection(d) + gm.fourier_series(0.0, ph.error, ph.error_mean)
    x0_t = gm.fourier_series(0.0, gm.pair.excitation.derivative_harmonics(ph.error, ph.omega_e))
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    markers, nodes = [], []
    for inertia, angle, speed in (
        (ph.gear1.inertia, x0 / ph.rb1, x0_t / ph.rb1),
        (ph.gear2.inertia, 0.0, 0.0),
    ):
        n = mbs.AddNode(
            Node1D(
                referenceCoordinates=[0.0], initialCoordinates=[angle], initialVelocities=[speed]
            )
        )
        mbs.AddObject(ObjectRotationalMass1D(nodeNumber=n, inertia=inertia))
        nodes.append(n)
        markers.append(mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=0)))
    mbs.AddLoad(LoadCoordinate(markerNumber=markers[0], load=ph.T1))
    mbs.AddLoad(LoadCoordinate(markerNumber=markers[1], load=-ph.T2))
    mesh = add_mesh(mbs, markers[0], markers[1], ph)
    assert mbs.GetObject(mesh.object_index)["factor1"] == pytest.approx(ph.rb1)
    mbs.Assemble()
    ss = exu.SimulationSettings()
    N, periods = 128, 6
    ss.timeIntegration.numberOfSteps = N * periods
    ss.timeIntegration.endTime = periods * 2 * math.pi / ph.omega_e
    ss.timeIntegration.verboseMode = 0
    ss.solution.file.write = False
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
    th1 = mbs.GetNodeOutput(nodes[0], exu.OutputVariableType.Coordinates)
    th2 = mbs.GetNodeOutput(nodes[1], exu.OutputVariableType.Coordinates)
    ref = GearPairModel(ph, rotating=False).simulate(periods, 0, N)
    assert ph.rb1 * th1 - ph.rb2 * th2 == pytest.approx(ref.x[-1], rel=1e-12)


def test_initial_state_and_outputs():
    ph = S(Omega=1.3, sigma=0.0, error=((0.3e-6, 0.0),))
    m = GearPairModel(ph).simulate(periods=2, transient=0, steps_per_period=64, initial_state=(3.0, 0.5))
    assert m.u[0] == pytest.approx(3.0, abs=1e-7)
    assert m.du[0] == pytest.approx(0.5, abs=1e-7)
    np.testing.assert_allclose(m.q, m.x - m.e)
    np.testing.assert_allclose(m.x, ph.rb1 * m.theta1 - ph.rb2 * m.theta2)
    assert m.omega1[0] == pytest.approx(ph.input_speed, rel=1e-3)


def test_initial_angles_and_speeds():
    ph = S(Omega=1.3)
    m = GearPairModel(ph)
    angles, speeds = m.initial_rotor_state(2.0, -1.0)
    a = m.simulate(periods=3, transient=0, steps_per_period=64, initial_state=(2.0, -1.0))
    b = m.simulate(periods=3, transient=0, steps_per_period=64, initial_angles=angles, initial_speeds=speeds)
    np.testing.assert_array_equal(a.theta1, b.theta1)
    c = m.simulate(periods=1, transient=0, steps_per_period=64, initial_angles=(1e-4, 2e-4), initial_speeds=(10.0, 5.0))
    assert (c.theta1[0], c.theta2[0], c.omega1[0], c.omega2[0]) == (1e-4, 2e-4, 10.0, 5.0)
    with pytest.raises(gm.GearParameterError, match="`initial_speeds`"):
        m.simulate(periods=1, transient=0, steps_per_period=64, initial_angles=(0.0, 0.0))
    with pytest.raises(gm.GearParameterError, match="`initial_state`"):
        m.simulate(periods=1, transient=0, steps_per_period=64, initial_state=(1.0, 0.0), initial_angles=(0, 0), initial_speeds=(0, 0))


def test_generalized_alpha_is_available_and_close():
    ph = S(sigma=0.0, error=((0.3e-6, 0.0),))
    ga = GearPairModel(ph).simulate(periods=4, transient=20, steps_per_period=256,
                                    method="generalized-alpha")
    rk = GearPairModel(ph).simulate(periods=4, transient=20, steps_per_period=256)
    # implicit, second order, numerically damped: only a loose agreement is expected
    assert np.max(np.abs(ga.u - rk.u)) / np.ptp(rk.u) < 0.05


@pytest.mark.parametrize(
    "kw, fragment",
    [
        (dict(rotors="2d"), "`rotors`"),
        (dict(user_function="cpp"), "`user_function`"),
    ],
)
def test_model_argument_errors(kw, fragment):
    with pytest.raises(gm.GearParameterError, match=fragment):
        GearPairModel(S(), **kw)


def test_simulate_argument_errors():
    m = GearPairModel(S())
    with pytest.raises(gm.GearParameterError, match="`method`"):
        m.simulate(periods=1, transient=0, steps_per_period=16, method="euler")
    with pytest.raises(gm.GearParameterError, match="`steps_per_period`"):
        m.simulate(periods=1, transient=0, steps_per_period=1)
    with pytest.raises(gm.GearParameterError, match="`params`"):
        GearPairModel(S().dimensionless())


def test_no_files_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    GearPairModel(S()).simulate(periods=1, transient=0, steps_per_period=16)
    assert list(tmp_path.iterdir()) == []


def test_two_models_keep_their_own_symbolic_parameters():
    m1 = GearPairModel(S(Omega=1.3, b=1e-6))
    first = m1.simulate(periods=3, transient=0, steps_per_period=64)
    m2 = GearPairModel(S(Omega=1.1, b=5e-6, zeta=0.1))
    other = m2.simulate(periods=3, transient=0, steps_per_period=64)
    again = m1.simulate(periods=3, transient=0, steps_per_period=64)
    np.testing.assert_array_equal(first.theta1, again.theta1)
    ref = GearPairModel(S(Omega=1.1, b=5e-6, zeta=0.1), user_function="python").simulate(periods=3, transient=0, steps_per_period=64)
    np.testing.assert_allclose(other.u, ref.u, rtol=0, atol=1e-8 * np.ptp(ref.u))


def test_result_plot_and_file(tmp_path):
    res = GearPairModel(S(Omega=1.3)).simulate(periods=4, transient=4, steps_per_period=64)
    fig = res.plot()
    assert len(fig.axes) == 3
    arrays, meta = gm.io.load_npz(res.to_npz(tmp_path / "run.npz"))
    np.testing.assert_array_equal(arrays["mesh_force"], res.mesh_force)
    assert meta["physical"]["gear1"]["z"] == 62
    with pytest.raises(ValueError, match="`kind`"):
        res.plot(kind="bode")


def test_exudyn_is_imported_only_in_gearmbs_mbs():
    import pathlib

    root = pathlib.Path(gm.__file__).parent
    for path in root.rglob("*.py"):
        if path.parent.name == "mbs":
            continue
        text = path.read_text()
        assert "import exudyn" not in text and "from exudyn" not in text, path


def test_3d_rotors_turn_gear_2_clockwise():
    import exudyn as exu

    ph = gm.presets.seed_paper()
    m = GearPairModel(ph, rotors="3d")
    res = m.simulate(periods=2, transient=2, steps_per_period=64)
    w2 = m.mbs.GetNodeOutput(m.rotor2.node, exu.OutputVariableType.AngularVelocity)[2]
    assert w2 < 0 and res.omega2.min() > 0  # physical about +z; reported in its running sense
    ref = GearPairModel(ph, rotors="1d").simulate(periods=2, transient=2, steps_per_period=64)
    assert np.max(np.abs(res.u - ref.u)) < 1e-9 * np.ptp(ref.u)


def test_a_one_element_initial_state_is_named():
    with pytest.raises(gm.GearParameterError, match="initial_state"):
        GearPairModel(gm.presets.seed_paper()).simulate(periods=2, transient=2, steps_per_period=16, initial_state=(1.0,))
