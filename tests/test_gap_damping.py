"""The mesh damper switched off in the backlash gap (gap_damping=False), in every solver.

Each solver is checked against an independent one with the option off, and the option is
shown to change the response (so the checks cannot pass by ignoring it).
"""

import dataclasses

import numpy as np
import pytest

import gearmbs as gm
from gearmbs.gearbox import lumped_pair_config
from gearmbs.lateral import simulate_lateral
from helpers import PAPER_ERROR

DP = gm.DimensionlessParams
ANISO = ({"kxx": 8e8, "kyy": 5e8}, {"kxx": 6e8, "kyy": 4e8})
RIGID = ({"kxx": 0, "kyy": 0, "rigid": True}, {"kxx": 0, "kyy": 0, "rigid": True})


def test_sdof_rk4_and_event_located_reference_agree_without_gap_damping():
    p = DP(zeta=0.05, Omega=1.3, F0=1.6, b=5.0, stiffness=[(0.2, 0.0)], error=PAPER_ERROR,
           gap_damping=False)  # fmt: skip
    # the damper jumps at every contact change, so fixed-step RK4 is first order there:
    # measured 7.9e-4, 2.3e-4, 4.3e-4, 6.7e-5 of the amplitude at 256..2048 steps
    a = gm.simulate(p, periods=10, transient=40, steps_per_period=512, method="adaptive")
    amp = np.ptp(a.u)
    for N, tol in ((512, 1e-3), (2048, 2e-4)):
        r = gm.simulate(p, periods=10, transient=40, steps_per_period=N)
        assert np.abs(r.u[::N // 512] - a.u).max() / amp < tol
    r = gm.simulate(p, periods=10, transient=40, steps_per_period=512)
    on = gm.simulate(dataclasses.replace(p, gap_damping=True), 10, 40, 512)
    assert r.summary.separations[0] >= 10
    assert np.abs(r.u - on.u).max() / amp > 1e-2
    # the damper is off exactly in the gap
    gap = np.abs(r.u) <= p.b
    assert np.allclose(r.force[gap], 0.0) and gap.any()


@pytest.mark.parametrize("user_function", ["python", "symbolic"])
def test_exudyn_torsional_connectors_honour_gap_damping(user_function):
    # against the standalone lateral solver on rigid bearings, which integrates the same
    # variables (the SDOF solver integrates q = x - e; with a damper that jumps at contact
    # changes the two discretisations differ at first order, 1e-3 at 128 steps)
    ph = gm.presets.seed_paper(Omega=1.3, T1=300.0, gap_damping=False)  # period 2, impacting
    ref = simulate_lateral(lumped_pair_config(ph, RIGID, phase="time"), 10, transient=20, steps_per_period=128)
    e = gm.mbs.GearPairModel(ph, user_function=user_function).simulate(
        10, 20, 128, initial_state=_start(ref))
    on = gm.mbs.GearPairModel(dataclasses.replace(ph, gap_damping=True),
                              user_function=user_function).simulate(periods=10, transient=20, steps_per_period=128,
                                                                    initial_state=_start(ref))  # fmt: skip
    amp = np.ptp(ref.u)
    assert np.abs(e.u - ref.u).max() < 1e-8 * amp
    assert np.abs(on.u - ref.u).max() > 1e-3 * amp
    assert np.allclose(e.mesh_force, ref.mesh_force, rtol=0, atol=1e-8 * np.ptp(ref.mesh_force))


@pytest.mark.parametrize("flanks, phase", [("single", "angle"), ("two", "time")])
def test_lateral_models_honour_gap_damping(flanks, phase):
    p = gm.presets.seed_paper(Omega=1.6, T1=150.0, gap_damping=False)
    cfg = lumped_pair_config(p, ANISO, orientation=35, flanks=flanks, phase=phase)
    assert cfg.meshes[0].gap_damping is False
    e = gm.mbs.GearboxModel(cfg).simulate(periods=6, transient=20, steps_per_period=128)
    s = simulate_lateral(cfg, periods=6, transient=20, steps_per_period=128)
    on = simulate_lateral(lumped_pair_config(dataclasses.replace(p, gap_damping=True), ANISO,
                                             orientation=35, flanks=flanks, phase=phase),
                          6, transient=20, steps_per_period=128)  # fmt: skip
    amp = np.ptp(s.delta)
    assert np.abs(e.delta - s.delta).max() < 1e-6 * amp
    assert np.abs(on.delta - s.delta).max() > 1e-3 * amp
    assert np.abs(e.mesh_force - s.mesh_force).max() < 1e-6 * np.ptp(s.mesh_force)


def test_lateral_pure_torsion_without_gap_damping_is_the_sdof_model():
    p = gm.presets.seed_paper(Omega=1.3, T1=300.0, gap_damping=False)
    one = simulate_lateral(lumped_pair_config(p, RIGID, phase="time"), 10, transient=20, steps_per_period=128)
    two = simulate_lateral(lumped_pair_config(p, RIGID, phase="time", flanks="two"), 10, transient=20, steps_per_period=128)
    assert np.abs(two.u - one.u).max() < 1e-9 * np.ptp(one.u)
    t = gm.mbs.GearPairModel(p).simulate(periods=10, transient=20, steps_per_period=128, initial_state=_start(one))
    assert np.abs(t.u - one.u).max() < 1e-9 * np.ptp(one.u)


def _start(r):
    return gm.lateral.dimensionless_start(r.assembly)


def test_energy_balance_without_gap_damping():
    p = gm.presets.seed_paper(Omega=1.3, T1=300.0, gap_damping=False)
    cfg = lumped_pair_config(p, ({"kxx": 8e8, "kyy": 5e8, "cxx": 2e3, "cyy": 2e3}, ANISO[1]))
    # the damper's jumps make both RK4 and the quadrature first order at contact changes:
    # measured 1.1e-2, 5.0e-3, 5.8e-4, 4.1e-4, 1.4e-4 at 128..2048 steps
    r = [gm.analysis.gearbox_energy_balance(simulate_lateral(cfg, 10, transient=100, steps_per_period=N)).relative_residual
         for N in (128, 1024)]  # fmt: skip
    assert r[1] < 1e-3 and r[1] < r[0] / 5


def test_a_batch_mixing_both_damper_laws_equals_separate_runs():
    p = DP(zeta=0.05, Omega=1.3, F0=1.6, b=5.0, stiffness=[(0.2, 0.0)], error=PAPER_ERROR)
    plist = [dataclasses.replace(p.with_value("Omega", w), gap_damping=g)
             for w, g in ((1.1, True), (1.3, False), (1.5, True), (1.7, False))]  # fmt: skip
    mixed = gm.simulate_batch(plist, periods=5, transient=10, steps_per_period=64, tangent=True)
    for i, q in enumerate(plist):
        one = gm.simulate_batch([q], periods=5, transient=10, steps_per_period=64, tangent=True)
        assert np.array_equal(mixed.poincare_u[i], one.poincare_u[0])
        assert mixed.lyapunov[i] == one.lyapunov[0]
