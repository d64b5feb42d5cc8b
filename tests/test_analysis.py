"""Spectrum, classification, Lyapunov exponent, energy balance and sweeps."""

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import gearmbs as gm
from gearmbs import DimensionlessParams as DP
from gearmbs.analysis import (
    amplitude_spectrum,
    bifurcation,
    classify,
    detect_period,
    energy_balance,
    frequency_response,
    is_closed_curve,
    largest_lyapunov,
)
from helpers import PAPER_ERROR, linear_amplitude


def test_spectrum_of_linear_response_has_closed_form_peak(contact_params):
    p = contact_params
    r = gm.simulate(p, periods=64, transient=300, steps_per_period=128)
    s = amplitude_spectrum(r)
    order, amp = s.peak()
    assert order == pytest.approx(1.0)
    assert amp == pytest.approx(linear_amplitude(p.Omega, p.zeta, 0.2), rel=1e-3)
    assert s.amplitude[0] == pytest.approx(p.F0 + p.b, rel=1e-6)  # the mean


def test_spectrum_resolves_harmonics_on_bins(contact_params):
    p = DP(zeta=0.05, Omega=0.5, F0=30.0, b=1.0, error=[(0.0, 0.0), (0.1, 0.0)])
    r = gm.simulate(p, periods=32, transient=300, steps_per_period=128)
    s = amplitude_spectrum(r, window="rect")
    # forcing at twice the mesh frequency: 2 Omega = 1, at resonance: A = F / (2 zeta)
    F = (2 * p.Omega) ** 2 * 0.1
    i = int(np.argmin(np.abs(s.order - 2.0)))
    assert s.amplitude[i] == pytest.approx(F / (2 * p.zeta), rel=1e-3)
    with pytest.raises(gm.GearParameterError, match="`window`"):
        amplitude_spectrum(r, window="kaiser")


def test_detect_period_and_closed_curve_on_synthetic_sections():
    k = np.arange(400)
    # period 3 orbit
    pu, pdu = np.cos(2 * np.pi * k / 3), np.sin(2 * np.pi * k / 3)
    assert detect_period(pu, pdu) == 3
    assert not is_closed_curve(pu, pdu)
    # an irrational rotation on an ellipse: an invariant curve
    th = 2 * np.pi * k * (math.sqrt(5) - 1) / 2
    assert detect_period(np.cos(th), 3 * np.sin(th)) is None
    assert is_closed_curve(np.cos(th), 3 * np.sin(th))
    # three loops of a torus section (period-3 islands, each a small circle)
    cu = np.cos(2 * np.pi * k / 3) + 0.1 * np.cos(th / 3)
    cd = np.sin(2 * np.pi * k / 3) + 0.1 * np.sin(th / 3)
    assert is_closed_curve(cu, cd)
    # a random cloud
    rng = np.random.default_rng(1)
    assert not is_closed_curve(rng.normal(size=400), rng.normal(size=400))


def test_classify_periodic_contact(contact_params):
    c = classify(contact_params, transient=200, periods=100, steps_per_period=128)
    assert (c.kind, c.period, c.impact, c.separations) == ("periodic", 1, "none", 0)
    assert c.lyapunov == pytest.approx(-contact_params.zeta, abs=0.005)


def test_classify_period_two_parametric_response():
    # sigma = 0.3 > 4 zeta near Omega = 2: the subharmonic (period-2) parametric response
    p = DP(zeta=0.05, Omega=1.9, F0=1.6, b=5.0, stiffness=[(0.3, 0.0)], error=[(0.1, 0.0)])
    c = classify(p)
    assert c.kind == "periodic" and c.period == 2
    assert c.impact == "single-sided"


def test_classify_chaotic_case_against_independent_divergence():
    p = DP(zeta=0.05, Omega=0.85, F0=1.6, b=5.0, stiffness=[(0.2, 0.0)], error=PAPER_ERROR)
    c = classify(p)
    assert c.kind == "chaotic" and c.period is None and c.lyapunov > 0.02
    assert c.impact == "double-sided"
    # independent estimate: two adaptive (DOP853) runs started 1e-9 apart on the attractor
    a = gm.simulate(p, periods=40, transient=300, steps_per_period=64, method="adaptive")
    start = (a.u[0], a.du[0])
    b1 = gm.simulate(
        p, periods=40, transient=0, steps_per_period=64, method="adaptive", initial_state=start
    )
    b2 = gm.simulate(
        p,
        periods=40,
        transient=0,
        steps_per_period=64,
        method="adaptive",
        initial_state=(start[0] + 1e-9, start[1]),
    )
    d = np.hypot(b1.u - b2.u, b1.du - b2.du)
    i = np.flatnonzero(d > 1e-2)[0]
    rate = math.log(d[i] / 1e-9) / (b1.tau[i] - b1.tau[0])
    # a finite-time divergence rate fluctuates about the exponent: agree within a factor 2
    assert 0.5 * c.lyapunov < rate < 2 * c.lyapunov


def test_largest_lyapunov_signs():
    linear = DP(zeta=0.03, Omega=0.7, F0=1.0, error=[(0.2, 0.0)])
    assert largest_lyapunov(linear, periods=300) == pytest.approx(-0.03, abs=1e-3)
    mathieu = DP(zeta=0.05, Omega=2.0, F0=0.0, stiffness=[(0.5, 0.0)])
    # unstable Mathieu case: positive, and equal to the Floquet rate ln|mu_max| / T of a
    # monodromy integrated independently (DOP853, rtol 1e-12)
    lam = largest_lyapunov(
        mathieu, periods=40, transient=5, steps_per_period=128, initial_state=(1e-9, 0.0)
    )
    from scipy.integrate import solve_ivp

    T = 2 * math.pi / mathieu.Omega

    def rhs(t, y):
        k = 1 + 0.5 * math.cos(2.0 * t)
        return [y[1], -0.1 * y[1] - k * y[0], y[3], -0.1 * y[3] - k * y[2]]

    y = solve_ivp(rhs, (0, T), [1, 0, 0, 1], method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
    rate = math.log(np.abs(np.linalg.eigvals([[y[0], y[2]], [y[1], y[3]]])).max()) / T
    # finite-time bias ln(c) / (40 T), c the start's share of the growing Floquet vector,
    # O(1) here: ~1e-4 at most (5e-6 measured); a sign error would be off by 2 * rate
    assert rate > 0.05 and lam == pytest.approx(rate, abs=1e-4)


def test_energy_balance_holds_and_converges():
    p = DP(zeta=0.05, Omega=1.3, F0=1.6, b=5.0, stiffness=[(0.2, 0.0)], error=PAPER_ERROR)
    res = []
    for N in (128, 512):
        r = gm.simulate(p, periods=10, transient=100, steps_per_period=N)
        eb = energy_balance(p, r.tau, r.u, r.du)
        assert eb.dissipated > 0 and abs(eb.parametric_work) > 0
        res.append(eb.relative_residual)
    # RK4 trajectory and Simpson quadrature: the residual falls at least 10x for 4x steps
    assert res[1] < 1e-5 and res[1] < res[0] / 10


def test_energy_balance_exact_for_closed_form_orbit():
    # u = F0 + b + A cos(Omega tau - psi) solves the contact-keeping linear case exactly
    zeta, Om, e1, b, F0 = 0.05, 0.85, 0.2, 1.0, 3.0
    p = DP(zeta=zeta, Omega=Om, F0=F0, b=b, error=[(e1, 0.0)])
    A = linear_amplitude(Om, zeta, e1)
    psi = math.atan2(2 * zeta * Om, 1 - Om**2)
    tau = np.linspace(0, 3 * p.period, 3 * 512 + 1)
    u = F0 + b + A * np.cos(Om * tau - psi)
    du = -A * Om * np.sin(Om * tau - psi)
    eb = energy_balance(p, tau, u, du)
    assert eb.dissipated == pytest.approx(3 * math.pi * 2 * zeta * Om * A**2, rel=1e-9)
    assert eb.relative_residual < 1e-9


@pytest.fixture
def sweep_base():
    return DP(zeta=0.05, Omega=1.0, F0=0.5, b=5.0, stiffness=[(0.2, 0.0)], error=PAPER_ERROR)


def test_bifurcation_independent_matches_batch(sweep_base):
    values = np.linspace(0.6, 2.0, 8)
    b = bifurcation(
        sweep_base,
        "Omega",
        values,
        direction="independent",
        periods=20,
        transient=50,
        steps_per_period=128,
    )
    s = gm.simulate_batch([sweep_base.with_value("Omega", v) for v in values], periods=20, transient=50, steps_per_period=128)
    np.testing.assert_array_equal(np.array(b.points), s.poincare_u)
    with ThreadPoolExecutor(2) as ex:
        b2 = bifurcation(
            sweep_base,
            "Omega",
            values,
            direction="independent",
            periods=20,
            transient=50,
            steps_per_period=128,
            executor=ex,
            chunks=3,
        )
    np.testing.assert_array_equal(np.array(b2.points), s.poincare_u)


def test_continuation_up_and_down(sweep_base):
    values = np.linspace(0.6, 1.4, 9)
    up = bifurcation(
        sweep_base, "Omega", values, direction="up", periods=10, transient=50, steps_per_period=128
    )
    down = bifurcation(
        sweep_base,
        "Omega",
        values,
        direction="down",
        periods=10,
        transient=50,
        steps_per_period=128,
    )
    np.testing.assert_allclose(up.values, values)
    np.testing.assert_allclose(down.values, values[::-1])
    # each step continues the previous final state: rerun step 2 by hand
    first = gm.simulate_batch([sweep_base.with_value("Omega", values[0])], periods=10, transient=50, steps_per_period=128)
    second = gm.simulate_batch(
        [sweep_base.with_value("Omega", values[1])],
        periods=10,
        transient=50,
        steps_per_period=128,
        initial_state=[(first.final_u[0], first.final_du[0])],
    )
    np.testing.assert_array_equal(up.points[1], second.poincare_u[0])


def test_frequency_response_files(tmp_path, sweep_base):
    fr = frequency_response(
        sweep_base,
        np.linspace(0.6, 1.2, 5),
        periods=10,
        transient=30,
        steps_per_period=64,
        tangent=True,
    )
    assert fr.rms.shape == (5,) and fr.lyapunov.shape == (5,)
    assert np.all(fr.dynamic_factor >= 1.0)
    arrays, meta = gm.io.load_npz(fr.to_npz(tmp_path / "fr.npz"))
    np.testing.assert_array_equal(arrays["rms"], fr.rms)
    assert meta["name"] == "Omega" and meta["gearmbs_version"] == gm.__version__
    assert meta["base"]["zeta"] == 0.05
    path = fr.to_csv(tmp_path / "fr.csv")
    assert path.read_text().startswith("# gearmbs sweep of Omega")
    data = np.genfromtxt(path, delimiter=",", names=True, skip_header=1)
    np.testing.assert_allclose(data["rms"], fr.rms)


@pytest.mark.parametrize(
    "kw, fragment",
    [
        (dict(direction="sideways"), "`direction`"),
        (dict(values=[]), "`values`"),
        (dict(name="omega"), "`name`"),
        (dict(executor=object()), "`executor`"),
    ],
)
def test_bifurcation_argument_errors(sweep_base, kw, fragment):
    args = dict(name="Omega", values=[1.0, 1.1], direction="up")
    args.update(kw)
    with pytest.raises(gm.GearParameterError, match=fragment):
        bifurcation(sweep_base, args.pop("name"), args.pop("values"), **args)


def test_dask_local_cluster(sweep_base):
    distributed = pytest.importorskip("dask.distributed")
    values = np.linspace(0.6, 2.0, 6)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        b = bifurcation(
            sweep_base,
            "Omega",
            values,
            direction="independent",
            periods=10,
            transient=20,
            steps_per_period=64,
            executor=client,
            chunks=3,
        )
    s = gm.simulate_batch([sweep_base.with_value("Omega", v) for v in values], periods=10, transient=20, steps_per_period=64)
    np.testing.assert_array_equal(np.array(b.points), s.poincare_u)


def test_unbounded_growth_is_called_unbounded_and_raised_by_simulate():
    # linear Mathieu case, parametrically unstable: sigma = 0.3 > 4 zeta at Omega = 2
    p = gm.DimensionlessParams(zeta=0.05, Omega=2.0, F0=0.1, b=0.0, stiffness=[(0.3, 0.0)])
    c = gm.classify(p)
    assert c.kind == "unbounded" and c.lyapunov > 0 and "grew past" in c.evidence
    with pytest.raises(gm.DivergenceError, match="beyond any physical range"):
        gm.simulate(p)
    stable = p.with_value("sigma", 0.1)
    bif = gm.bifurcation(p, "sigma", [0.1, 0.3, 0.12], direction="up")
    assert list(bif.diverged) == [False, False, True]  # sorted: 0.1, 0.12, 0.3
    assert np.isnan(bif.rms[2]) and np.isfinite(bif.rms[:2]).all()
    ind = gm.bifurcation(p, "sigma", [0.3, 0.1], direction="independent")
    assert list(ind.diverged) == [True, False]
    assert gm.classify(stable).kind == "periodic"


def test_impact_labels_follow_the_loaded_flank_mirror_symmetry():
    # (F0, theta_j) -> (-F0, theta_j + pi) mirrors the response, u -> -u
    p = gm.DimensionlessParams(zeta=0.05, Omega=0.85, F0=0.5, b=1.0, stiffness=[(0.2, 0.0)],
                               error=[(0.6, 0.3)])  # fmt: skip
    m = gm.DimensionlessParams(zeta=0.05, Omega=0.85, F0=-0.5, b=1.0, stiffness=[(0.2, 0.0)],
                               error=[(0.6, 0.3 + math.pi)])  # fmt: skip
    a, b = gm.classify(p, transient=200, periods=60), gm.classify(m, transient=200, periods=60)
    assert np.allclose(b.poincare_u, -a.poincare_u, rtol=0, atol=1e-9 * np.abs(a.poincare_u).max())
    assert (a.kind, a.period, a.impact) == (b.kind, b.period, b.impact)
    assert (a.separations, a.backside_impacts) == (b.separations, b.backside_impacts)
    assert a.separations > 0  # the case exercises the labels


# -- labels must not be read off a transient ----------------------------------------------------
SPIRAL = gm.DimensionlessParams(zeta=0.0005, Omega=1 / (2 + 1 / 11), F0=1.0, b=0.0,
                                error=[(0.0135, 0.0)])  # fmt: skip


def test_a_slowly_converging_orbit_is_not_a_long_period():
    """Linear, lightly damped: the section spirals into one point turning 2 pi / 11 per period."""
    from gearmbs.analysis import period_residuals

    s = gm.simulate_batch([SPIRAL], periods=200, transient=300, steps_per_period=256)
    r = period_residuals(s.poincare_u[0], s.poincare_du[0])
    # a fixed tolerance on the first n would say 11 here (points 11 apart nearly coincide)
    assert r[10] < 1e-4 < r[0]
    c = gm.classify(SPIRAL)
    assert (c.kind, c.period) == ("periodic", 1) and c.transient > 300
    assert "transient extended" in c.evidence
    capped = gm.classify(SPIRAL, max_transient=300)
    assert capped.kind == "undetermined" and "still settling" in capped.evidence


def test_fig7_omega_185_settles_to_period_3():
    p = gm.presets.seed_paper(Omega=1.85).dimensionless()
    c = gm.classify(p)
    assert (c.kind, c.period) == ("periodic", 3)
    # the same orbit after a long transient, and period 6 read off the default window before
    long = gm.classify(p, transient=5000, max_transient=5000)
    assert (long.kind, long.period) == ("periodic", 3)


def test_detect_period_takes_the_best_hypothesis_and_its_smallest_divisor():
    from gearmbs.analysis import detect_period

    k = np.arange(120)
    base = np.array([0.0, 1.0, 0.4])[k % 3]
    # period 3, with a tiny period-6 wobble: both 3 and 6 under the tolerance, 3 is it
    pu = base + 2e-6 * (k % 6 >= 3)
    assert detect_period(pu, 0 * pu, rtol=1e-4) == 3
    # the wobble above the tolerance: only 6 explains it
    assert detect_period(base + 1e-3 * (k % 6 >= 3), 0 * pu, rtol=1e-4) == 6


def test_parallel_sweep_cancels_pending_chunks_on_ctrl_c():
    import sys

    B = sys.modules["gearmbs.analysis.bifurcation"]

    class Fut:
        def __init__(self, boom=False):
            self.boom, self.cancelled = boom, False

        def result(self):
            if self.boom:
                raise KeyboardInterrupt
            return "ok"

        def cancel(self):
            self.cancelled = True

    futs = [Fut(), Fut(boom=True), Fut(), Fut()]
    with pytest.raises(KeyboardInterrupt):
        B._gather(futs, progress=False, total=4, sizes=[1, 1, 1, 1])
    assert all(f.cancelled for f in futs[2:])
    assert B._gather([Fut(), Fut()], progress=True, total=2, sizes=[1, 1]) == ["ok", "ok"]
