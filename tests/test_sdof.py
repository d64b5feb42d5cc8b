"""The standalone SDOF solver of Eq. 13 against closed-form and independent answers."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gearmbs as gm
from gearmbs import DimensionlessParams as DP

from helpers import PAPER_ERROR, linear_amplitude


def test_static_equilibrium_is_kept():
    # no alternating excitation: the static deflection u = F0 + b is a fixed point
    p = DP(zeta=0.05, Omega=0.85, F0=0.4, b=1.3)
    r = gm.simulate(p, periods=5, transient=5, steps_per_period=32)
    np.testing.assert_allclose(r.u, 1.7, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.du, 0.0, atol=1e-12)
    assert gm.static_deflection(p) == pytest.approx(1.7)
    assert gm.static_deflection(DP(zeta=0.05, Omega=1, F0=-0.4, b=1.3)) == pytest.approx(-1.7)


@pytest.mark.parametrize("Omega", [0.5, 0.85, 1.0, 1.6, 3.0])
def test_linear_steady_state_amplitude(Omega):
    zeta, e1 = 0.05, 0.2
    A = linear_amplitude(Omega, zeta, e1)
    p = DP(zeta=zeta, Omega=Omega, F0=A + 1.0, b=1.0, error=[(e1, 0.3)])
    # transient decays as exp(-zeta tau): 300 periods leave < exp(-zeta*2*pi*300/3.0) = 2e-14
    r = gm.simulate(p, periods=20, transient=300, steps_per_period=256)
    assert r.summary.separations[0] == 0
    amp = 0.5 * (r.u.max() - r.u.min())
    # the sampled maximum misses the peak by at most A (1 - cos(pi/256)) = 7.5e-5 A
    assert amp == pytest.approx(A, rel=1e-4)
    assert r.u.mean() == pytest.approx(p.F0 + p.b, abs=1e-3 * A)


def test_onset_of_contact_loss_where_amplitude_reaches_F0():
    zeta, Omega, e1 = 0.05, 0.85, 0.2
    A = linear_amplitude(Omega, zeta, e1)
    psi = math.atan2(2 * zeta * Omega, 1 - Omega**2)
    for factor, loses_contact in ((1.01, False), (0.99, True)):
        p = DP(zeta=zeta, Omega=Omega, F0=factor * A, b=0.5, error=[(e1, 0.0)])
        # start on the linear steady orbit u = F0 + b + A cos(Omega tau - psi): from rest
        # the transient overshoots, separates and may settle on a coexisting impacting orbit
        start = (p.F0 + p.b + A * math.cos(psi), A * Omega * math.sin(psi))
        s = gm.simulate_batch(
            [p], periods=20, transient=50, steps_per_period=256, initial_state=start
        )
        assert (s.separations[0] > 0) == loses_contact
        if not loses_contact:
            # minimum deflection of the linear response: F0 + b - A
            assert s.u_min[0] == pytest.approx(p.F0 + p.b - A, abs=1e-4 * A)


def test_rk4_observed_order_is_four():
    # contact-keeping, time-varying stiffness and three error harmonics: smooth dynamics
    p = DP(zeta=0.05, Omega=1.3, F0=30.0, b=1.0, stiffness=[(0.2, 0.0)], error=PAPER_ERROR)
    ref = gm.simulate(
        p, periods=2, transient=8, steps_per_period=64, method="adaptive", rtol=1e-13, atol=1e-13
    )
    errs = []
    for N in (32, 64, 128):
        r = gm.simulate(p, periods=2, transient=8, steps_per_period=N)
        assert r.summary.separations[0] == 0
        errs.append(np.abs(r.u[:: N // 32] - ref.u[:: 64 // 32]).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 3.7) & (orders < 4.3)), orders


def test_rk4_and_adaptive_agree_on_impacting_case():
    # the paper's error harmonics with sigma = 0.2 at Omega = 1.3: periodic with a
    # separation every period (checked), double-sided kinks resolved by the reference
    p = DP(zeta=0.05, Omega=1.3, F0=1.6, b=5.0, stiffness=[(0.2, 0.0)], error=PAPER_ERROR)
    r = gm.simulate(p, periods=10, transient=40, steps_per_period=512)
    a = gm.simulate(p, periods=10, transient=40, steps_per_period=512, method="adaptive")
    assert r.summary.separations[0] >= 10
    amp = np.ptp(a.u)
    assert np.abs(r.u - a.u).max() / amp < 1e-4
    np.testing.assert_allclose(r.tau, a.tau, rtol=1e-14)


def _floquet_multipliers(zeta, sigma, Omega):
    """Monodromy matrix of u'' + 2 zeta u' + (1 + sigma cos Omega tau) u = 0 (DOP853)."""
    T = 2 * math.pi / Omega

    def rhs(t, y):
        k = 1 + sigma * math.cos(Omega * t)
        return [y[1], -2 * zeta * y[1] - k * y[0], y[3], -2 * zeta * y[3] - k * y[2]]

    y = solve_ivp(rhs, (0, T), [1, 0, 0, 1], method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
    return np.linalg.eigvals(np.array([[y[0], y[2]], [y[1], y[3]]]))


@pytest.mark.parametrize("sigma, unstable", [(0.14, False), (0.26, True)])
def test_principal_parametric_resonance(sigma, unstable):
    # first-order theory: at Omega = 2 the trivial solution is unstable for sigma > 4 zeta
    zeta, Omega = 0.05, 2.0
    mult = _floquet_multipliers(zeta, sigma, Omega)
    rho = np.abs(mult).max()
    assert (rho > 1) == unstable
    p = DP(zeta=zeta, Omega=Omega, F0=0.0, b=0.0, stiffness=[(sigma, 0.0)])
    r = gm.simulate(p, periods=60, transient=0, steps_per_period=128, initial_state=(1e-3, 0.0))
    pu, pdu = r.poincare()
    norm = np.hypot(pu, pdu)
    rate = np.log(norm[-1] / norm[20]) / 40  # per period, after the other mode has decayed
    assert rate == pytest.approx(math.log(rho), abs=0.02 * abs(math.log(rho)) + 1e-4)


def _hill_determinant(zeta, sigma, K=10):
    """Hill's determinant of u'' + 2 zeta u' + (1 + sigma cos 2 tau) u = 0 on the period-2pi
    (period-doubled) solutions ``sum_{m odd} a_m cos m tau + b_m sin m tau``, m < 2K.

    Balancing cos m tau and sin m tau: ``(1 - m^2) a_m + 2 zeta m b_m + sigma/2 (a_{m-2} +
    a_{m+2}) = 0`` and ``(1 - m^2) b_m - 2 zeta m a_m + sigma/2 (b_{m-2} + b_{m+2}) = 0``,
    where for m = 1 the term from cos(-tau) adds +sigma/2 a_1 and sin(-tau) adds -sigma/2 b_1.
    It vanishes on the boundary of the tongue at Omega = 2 (K = 1 gives sigma = 4 zeta).
    """
    m = np.arange(1, 2 * K, 2)
    n = len(m)
    A = np.zeros((2 * n, 2 * n))
    for i, mi in enumerate(m):
        A[i, i] = A[n + i, n + i] = 1 - mi**2
        A[i, n + i], A[n + i, i] = 2 * zeta * mi, -2 * zeta * mi
        for j, mj in enumerate(m):
            if abs(mj - mi) == 2:
                A[i, j] = A[n + i, n + j] = sigma / 2
    A[0, 0] += sigma / 2
    A[n, n] -= sigma / 2
    return np.linalg.det(A)


@pytest.mark.parametrize("zeta", [0.02, 0.05])
def test_stability_boundary_brackets_four_zeta(zeta):
    """The package's Floquet multipliers (compiled RK4 monodromy) put the edge of the
    principal tongue where Hill's determinant does (frequency domain, independent), and
    both within the O(zeta^2) error of the first-order sigma = 4 zeta."""
    from scipy.optimize import brentq

    from gearmbs.periodic import floquet_multipliers

    def mu_max(sigma):
        p = DP(zeta=zeta, Omega=2.0, F0=0.0, b=0.0, stiffness=[(sigma, 0.0)])
        return np.abs(floquet_multipliers(p, (0.0, 0.0))).max() - 1.0

    hill = brentq(lambda s: _hill_determinant(zeta, s), 2 * zeta, 8 * zeta, xtol=1e-14)
    hill5 = brentq(lambda s: _hill_determinant(zeta, s, K=5), 2 * zeta, 8 * zeta, xtol=1e-14)
    assert hill5 == pytest.approx(hill, rel=1e-12)  # converged in the truncation K
    package = brentq(mu_max, 2 * zeta, 8 * zeta, xtol=1e-14)
    # RK4 at 512 steps per period: the monodromy to ~1e-11 (measured 1e-11 relative)
    assert package == pytest.approx(hill, rel=1e-8)
    assert abs(hill / (4 * zeta) - 1) < zeta**2
    rho = [np.abs(_floquet_multipliers(zeta, s, 2.0)).max() for s in (0.99 * hill, 1.01 * hill)]
    assert rho[0] < 1 < rho[1]  # and the DOP853 monodromy agrees on either side


def test_batch_matches_single_runs():
    base = DP(zeta=0.05, Omega=1.0, F0=0.5, b=1.0, stiffness=[(0.3, 0.0)], error=PAPER_ERROR)
    ps = [base.with_value("Omega", w) for w in (0.7, 1.15, 2.35)]
    s = gm.simulate_batch(ps, periods=10, transient=20, steps_per_period=128)
    for i, p in enumerate(ps):
        r = gm.simulate(p, periods=10, transient=20, steps_per_period=128)
        np.testing.assert_array_equal(s.poincare_u[i], r.poincare()[0])
        assert s.u_max[i] == r.u.max() and s.u_min[i] == r.u.min()
        assert s.u_rms[i] == pytest.approx(np.sqrt(np.mean(r.u**2)), rel=1e-12)
        force = r.force
        assert s.force_max[i] == pytest.approx(force.max(), rel=1e-12)
        seps = np.count_nonzero((r.region[1:] == 0) & (r.region[:-1] != 0))
        assert s.separations[i] == seps
        x = r.u + gm.fourier_series(p.Omega * r.tau, p.error)  # Eq. 2 without e_m
        assert s.x_max[i] == pytest.approx(x.max(), rel=1e-12)
        assert s.x_std[i] == pytest.approx(x.std(), rel=1e-8)
        assert s.u_std[i] == pytest.approx(r.u.std(), rel=1e-8)


def test_continuation_from_final_state():
    p = DP(zeta=0.05, Omega=1.3, F0=0.5, b=1.0, stiffness=[(0.2, 0.0)], error=PAPER_ERROR)
    full = gm.simulate_batch([p], periods=10, transient=10, steps_per_period=64)
    first = gm.simulate_batch([p], periods=10, transient=0, steps_per_period=64)
    second = gm.simulate_batch(
        [p],
        periods=10,
        transient=0,
        steps_per_period=64,
        initial_state=[(first.final_u[0], first.final_du[0])],
    )
    np.testing.assert_allclose(second.poincare_u, full.poincare_u, rtol=0, atol=1e-12)


def test_lyapunov_of_linear_damped_oscillator_is_minus_zeta():
    # a linear flow's tangent-vector log norm is -zeta tau plus a bounded oscillating term
    # (the phase-plane norm is not the modal one), so the finite-time estimate is off by
    # O(1/tau_total); measured 0.37 / tau_total here, asserted below 1 / tau_total
    p = DP(zeta=0.04, Omega=0.7, F0=0.5, b=0.0, error=[(0.3, 0.0)])
    for periods in (200, 800):
        s = gm.simulate_batch(
            [p], periods=periods, transient=20, steps_per_period=128, tangent=True
        )
        assert abs(s.lyapunov[0] + 0.04) < 1.0 / (periods * p.period)


def test_physical_units(contact_params):
    ph = gm.presets.seed_paper(sigma=0.0, T1=2000.0, error=((0.3e-6, 0.0),))
    r = gm.simulate(ph, periods=3, transient=50, steps_per_period=64)
    assert r.physical is ph
    np.testing.assert_allclose(r.t, r.tau / ph.omega0)
    np.testing.assert_allclose(r.q, r.u * 1e-6)
    e = ph.error_mean + 0.3e-6 * np.cos(ph.omega_e * r.t)
    np.testing.assert_allclose(r.x, r.q + e, rtol=1e-14)
    # the mean mesh force balances the input torque (Eq. 5) over whole periods
    assert np.mean(r.mesh_force[:-1]) == pytest.approx(ph.Fm, rel=1e-4)
    with pytest.raises(AttributeError, match="GearPairParams"):
        gm.simulate(contact_params, periods=1, transient=0, steps_per_period=16).q


@pytest.mark.parametrize(
    "kw, fragment",
    [
        (dict(periods=0), "`periods`"),
        (dict(transient=-1), "`transient`"),
        (dict(steps_per_period=2), "`steps_per_period`"),
        (dict(method="euler"), "`method`"),
        (dict(initial_state=(float("nan"), 0.0)), "`initial_state`"),
        (dict(periods=2.5), "`periods`"),
    ],
)
def test_argument_errors(contact_params, kw, fragment):
    with pytest.raises(gm.GearParameterError, match=fragment):
        gm.simulate(contact_params, **kw)


def test_bad_params_type():
    with pytest.raises(gm.GearParameterError, match="`params`"):
        gm.simulate({"zeta": 0.1})
    with pytest.raises(gm.GearParameterError, match="sequence"):
        gm.simulate_batch(DP(zeta=0.1, Omega=1.0, F0=0.1))


def test_divergence_raises_with_set_and_time():
    # 4 steps per period at Omega = 0.1 is far beyond RK4's stability limit
    p = DP(zeta=0.05, Omega=0.1, F0=0.1, error=[(0.1, 0.0)])
    with pytest.raises(gm.DivergenceError, match="tau =") as exc:
        gm.simulate(p, periods=200, transient=0, steps_per_period=4)
    assert exc.value.params == p and exc.value.tau > 0
    assert "steps_per_period" in str(exc.value)


def test_progress_chunks_give_the_same_results():
    base = DP(zeta=0.05, Omega=1.0, F0=0.5, b=1.0, stiffness=[(0.3, 0.0)], error=PAPER_ERROR)
    ps = [base.with_value("Omega", w) for w in np.linspace(0.6, 2.0, 25)]
    a = gm.simulate_batch(ps, periods=5, transient=10, steps_per_period=64)
    b = gm.simulate_batch(ps, periods=5, transient=10, steps_per_period=64, progress=True)
    np.testing.assert_array_equal(a.poincare_u, b.poincare_u)
    np.testing.assert_array_equal(a.final_du, b.final_du)


def test_dynamic_factor_is_nan_only_without_static_load():
    ps = [DP(zeta=0.05, Omega=2.0, F0=F0, error=[(0.1, 0.0)]) for F0 in (0.0, 1.0)]
    s = gm.simulate_batch(ps, periods=5, transient=10, steps_per_period=64)
    assert np.isnan(s.dynamic_factor[0])
    assert s.dynamic_factor[1] == pytest.approx(s.force_max[1] / 1.0)


@pytest.mark.parametrize("tangent", [False, True])
def test_lanes_give_the_one_lane_results_to_the_bit(tangent):
    # 21 sets: a full group of 16 lanes and a short one; impacting, chaotic and linear cases
    base = gm.DimensionlessParams(zeta=0.05, Omega=1.0, F0=1.6, b=5.0, stiffness=[(0.2, 0.0)],
                                  error=[(3.45, 0.0), (0.26, math.pi), (0.45, 0.0)])  # fmt: skip
    plist = [base.with_value("Omega", w) for w in np.linspace(0.5, 3.5, 21)]
    kw = dict(periods=20, transient=30, steps_per_period=64, tangent=tangent, record=True)
    ref = gm.simulate_batch(plist, lanes=1, **kw)
    for lanes in (16, 5):
        res = gm.simulate_batch(plist, lanes=lanes, **kw)
        for name in ("poincare_u", "poincare_du", "final_u", "u_min", "u_max", "u_rms",
                     "x_mean", "force_max", "separations", "backside_impacts", "trajectory_u"):
            assert np.array_equal(getattr(res, name), getattr(ref, name)), name
        if tangent:
            assert np.array_equal(res.lyapunov, ref.lyapunov)


def test_batched_excitation_tables_equal_the_single_ones_to_the_bit():
    from gearmbs.pair.sdof import excitation_tables, excitation_tables_batch

    base = gm.DimensionlessParams(zeta=0.05, Omega=1.0, F0=1.6, b=5.0, stiffness=[(0.2, 0.0)],
                                  error=[(3.45, 0.0), (0.26, math.pi), (0.45, 0.0)])  # fmt: skip
    plist = [base.with_value("Omega", w) for w in (0.5, 1.3, 2.9)]
    plist += [base.with_value("sigma", 0.4), base.with_value("e_2", 0.0), base.with_value("F0", 0.0)]
    batch = excitation_tables_batch(plist, 32)
    for i, p in enumerate(plist):
        for table, single in zip(batch, excitation_tables(p, 32)):
            assert np.array_equal(table[i], single)


def test_first_run_with_an_empty_cache_says_it_compiles_once(tmp_path):
    import os
    import subprocess
    import sys

    code = ("import gearmbs as gm; p = gm.DimensionlessParams(zeta=0.05, Omega=1.0, F0=1.0); "
            "gm.simulate(p, periods=2, transient=2, steps_per_period=16); gm.simulate(p, periods=2, transient=2, steps_per_period=16)")  # fmt: skip
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                           check=True) for _ in range(2)]  # fmt: skip
    assert runs[0].stderr.count("gearmbs: compiling") == 1
    assert "compiling" not in runs[1].stderr
