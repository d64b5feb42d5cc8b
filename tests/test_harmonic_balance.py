"""Harmonic balance, continuation and Floquet stability (issue 9), fast subset.

The long runs (refined sweeps, convergence tables, the Mathieu boundary) are in
``python -m validation.harmonic_balance``.
"""

import math

import numpy as np
import pytest

import gearmbs as gm
from gearmbs.periodic import oscillator as hb
from gearmbs.pair.excitation import error_forcing_harmonics

SOFT = gm.DimensionlessParams(zeta=0.05, Omega=0.5, F0=0.1, b=1.0, error=[(0.02, 0.0)])


@pytest.fixture(scope="module")
def branch():
    return gm.frequency_response_hb(SOFT, "Omega", 0.5, 1.5, harmonics=15)


def test_linear_limit_is_the_exact_linear_response():
    p = gm.DimensionlessParams(zeta=0.05, Omega=0.9, F0=0.5, b=0.0, error=[(0.3, 0.2), (0.1, 1.0)])
    o = gm.harmonic_balance(p, harmonics=4)
    X = o.coefficients
    assert X[0] == pytest.approx(0.5, abs=1e-14)
    for j, (a, ph) in enumerate(error_forcing_harmonics(p.error, p.Omega), start=1):
        z = a * np.exp(1j * ph) / (1 - (j * p.Omega) ** 2 + 2j * p.zeta * j * p.Omega)
        assert X[2 * j - 1] == pytest.approx(z.real, abs=1e-14)
        assert X[2 * j] == pytest.approx(-z.imag, abs=1e-14)
    assert np.allclose(X[5:], 0.0, atol=1e-14)
    # Floquet of a linear damped oscillator: |mu| = exp(-zeta T) (RK4 at 512 steps/period)
    assert np.abs(o.multipliers) == pytest.approx(np.exp(-p.zeta * o.period), rel=1e-9)


def test_floquet_exponent_equals_the_lyapunov_exponent():
    """A stable orbit with contact loss: ln|mu_max| / T against Benettin's exponent."""
    p = SOFT.with_value("Omega", 0.95)
    o = gm.harmonic_balance(p, harmonics=25)
    assert o.stable and o.coefficients[0] - np.abs(o.coefficients[1:]).sum() < p.b  # loses contact
    lam = gm.largest_lyapunov(p, periods=400, transient=400, steps_per_period=512,
                              initial_state=o.state0)  # fmt: skip
    # finite-time bias of the estimate ~ 1 / (400 T)
    assert o.floquet_exponent == pytest.approx(lam, abs=2e-3)


def test_hb_against_shooting_and_simulation_on_an_impacting_orbit():
    p = SOFT.with_value("Omega", 0.95)
    o = gm.harmonic_balance(p, harmonics=40, samples=1024)
    s = gm.periodic_orbit(p, method="shooting", initial_state=o, harmonics=40)
    assert s.residual < 1e-9
    # the two orbits at tau = 0 and over one period (HB truncation ~ 1e-5 here)
    assert np.allclose(s.state0, o.state0, atol=1e-4)
    tau, u, _ = o.samples(512)
    assert np.max(np.abs(s.evaluate(tau)[0] - u)) < 2e-4
    assert np.allclose(np.sort(np.abs(s.multipliers)), np.sort(np.abs(o.multipliers)), rtol=1e-6)
    # a simulation started on the orbit stays on it
    r = gm.simulate(p, periods=5, transient=0, steps_per_period=512, initial_state=o.state0)
    assert np.max(np.abs(np.asarray(r.u)[:512] - u)) < 2e-4


def test_softening_folds_inside_the_sweep_jumps(branch):
    folds = sorted(s.value for s in branch.special if s.kind == "fold")
    assert len(folds) == 2
    low, high = folds
    values = np.arange(0.87, 0.94, 0.0025)
    up = gm.frequency_response(SOFT, values, direction="up", periods=60, transient=300)
    down = gm.frequency_response(SOFT, values[::-1], direction="down", periods=60, transient=300)
    i = np.argmax(np.abs(np.diff(up.peak_to_peak)))
    assert up.values[i] <= high <= up.values[i + 1]
    j = np.argmax(np.abs(np.diff(down.peak_to_peak)))
    assert down.values[j + 1] <= low <= down.values[j]
    # between the folds the middle branch is unstable, the others stable
    mid = (branch.values > low + 1e-3) & (branch.values < high - 1e-3)
    order = np.arange(len(branch.values))
    inner = order[(order > min(s.index for s in branch.special if s.kind == "fold"))
                  & (order < max(s.index for s in branch.special if s.kind == "fold"))]  # fmt: skip
    assert not branch.stable[inner].any() and mid[inner].any()
    assert branch.stable[: inner[0] - 1].all()
    # stable HB branch against the up sweep on its lower part
    # stable HB orbits, solved at the sweep's values from the nearest branch point
    lower = np.arange(inner[0])
    errs = []
    for W, pp in zip(up.values, up.peak_to_peak):
        if W > high - 0.005:
            continue
        i0 = lower[np.argmin(np.abs(branch.values[lower] - W))]
        o = gm.harmonic_balance(SOFT, Omega=W, harmonics=25, initial_state=branch.orbit(i0),
                                stability=False)  # fmt: skip
        errs.append(abs(np.ptp(o.samples(2048)[1]) / pp - 1))
    assert np.median(errs) < 1e-3 and max(errs) < 5e-3, (np.median(errs), max(errs))
    assert any(s.kind == "contact-loss" for s in branch.special)


def test_damped_mathieu_tongue_edges():
    """b = 0, e = 0, F0 = 0: the trivial orbit loses stability at Omega ~ 2 only for sigma > 4 zeta."""
    zeta = 0.02

    def mu_max(sigma, Omega):
        p = gm.DimensionlessParams(zeta=zeta, Omega=Omega, F0=0.0, stiffness=[(sigma, 0.0)])
        return np.max(np.abs(hb.floquet_multipliers(p, (0.0, 0.0))))

    assert mu_max(0.06, 2.0) < 1.0  # sigma < 4 zeta: no tongue
    sigma = 0.2
    assert mu_max(sigma, 2.0) > 1.0
    from scipy.optimize import brentq

    lo = brentq(lambda W: mu_max(sigma, W) - 1.0, 1.8, 2.0)
    hi = brentq(lambda W: mu_max(sigma, W) - 1.0, 2.0, 2.2)
    half = math.sqrt(sigma**2 / 4 - 4 * zeta**2)
    # first-order estimate; the O(sigma^2) shift is ~ sigma^2 / 8 here
    assert lo == pytest.approx(2 - half, abs=sigma**2 / 4)
    assert hi == pytest.approx(2 + half, abs=sigma**2 / 4)
    # the period-doubling multiplier on the trivial branch: real, negative, |mu| = 1 at the edge
    p = gm.DimensionlessParams(zeta=zeta, Omega=hi, F0=0.0, stiffness=[(sigma, 0.0)])
    mu = hb.floquet_multipliers(p, (0.0, 0.0))
    assert np.min(mu.real) == pytest.approx(-1.0, abs=1e-8)


def test_continuation_in_other_parameters():
    p = SOFT.with_value("Omega", 0.8)
    br = gm.frequency_response_hb(p, "F0", 0.1, 0.3, harmonics=10)
    assert br.values[0] == pytest.approx(0.1) and br.values[-1] >= 0.3
    assert np.all(np.isfinite(br.peak_to_peak))


def test_branch_files_and_errors(branch, tmp_path):
    branch.to_csv(tmp_path / "b.csv")
    branch.to_npz(tmp_path / "b.npz")
    data = np.loadtxt(tmp_path / "b.csv", delimiter=",", skiprows=2)
    assert data.shape == (len(branch.values), 11)
    arrays, meta = gm.io.load_npz(tmp_path / "b.npz")
    assert np.allclose(arrays["Omega"], branch.values)
    assert {s["kind"] for s in meta["special"]} >= {"fold", "contact-loss"}
    fig, _ = branch.plot()
    assert fig is not None
    with pytest.raises(gm.GearParameterError, match="harmonics"):
        gm.harmonic_balance(SOFT, harmonics=-1)
    with pytest.raises(gm.GearParameterError, match="samples"):
        gm.harmonic_balance(SOFT, harmonics=10, samples=16)
    with pytest.raises(gm.GearParameterError, match="name"):
        gm.frequency_response_hb(SOFT, "omega", 0.5, 1.0)


# -- the lateral-torsional pair (condensed on the mesh) ----------------------------------------
RIGID = ({"kxx": 0, "kyy": 0, "rigid": True}, {"kxx": 0, "kyy": 0, "rigid": True})
DAMPED = ({"kxx": 8e8, "kyy": 5e8, "cxx": 2e4, "cyy": 2e4},
          {"kxx": 6e8, "kyy": 4e8, "cxx": 2e4, "cyy": 2e4})  # fmt: skip


def test_gearbox_hb_with_rigid_bearings_is_the_sdof_orbit():
    from gearmbs.gearbox import lumped_pair_config
    from gearmbs.periodic.gearbox import gearbox_harmonic_balance

    for Om in (2.5, 3.5):
        P = gm.presets.seed_paper(Omega=Om)
        X, mu, sys_ = gearbox_harmonic_balance(lumped_pair_config(P, RIGID), Om, harmonics=20)
        o = gm.harmonic_balance(P.dimensionless(), harmonics=20)
        u, _, _, _, e, _ = sys_._series(X, Om)
        _, u_sdof, _ = o.samples(len(u))
        assert np.max(np.abs(u - e / sys_.l - u_sdof)) < 1e-11 * np.ptp(u_sdof)
        assert np.sort(np.abs(mu)) == pytest.approx(np.sort(np.abs(o.multipliers)), rel=1e-9)


def test_gearbox_hb_against_the_lateral_time_integration():
    import dataclasses

    from gearmbs.gearbox import lumped_pair_config
    from gearmbs.lateral import simulate_lateral
    from gearmbs.periodic.gearbox import GearboxHB, gearbox_harmonic_balance

    Om = 2.5
    cfg = lumped_pair_config(gm.presets.seed_paper(Omega=Om), DAMPED)
    speed = GearboxHB(cfg).input_speed(Om)
    cfg = dataclasses.replace(cfg, operation=dataclasses.replace(cfg.operation, input_speed=speed))
    X, mu, sys_ = gearbox_harmonic_balance(cfg, Om, harmonics=30, steps_per_period=512)
    assert sys_.M.shape == (5, 5)  # 6 coordinates less the rigid rotation
    r = simulate_lateral(cfg, periods=2, transient=600, steps_per_period=512)
    d = np.atleast_2d(r.delta)[0][:512]
    # impacting orbit, 30 harmonics: HB truncation and RK4 error about 1e-4 of the p-p
    assert np.max(np.abs(sys_.delta(X, Om, r.t[:512]) - d)) < 5e-4 * np.ptp(d)
    assert np.max(np.abs(mu)) < 1
    # Floquet against the kernel's Lyapunov exponent (1/s); the next multiplier pair is
    # only 2.2x faster, so the estimate needs a long window (-380.1 after 300 periods,
    # -384.43 after 1000, -384.48 after 3000, against -384.77)
    floquet = np.log(np.max(np.abs(mu))) * Om * sys_.omega0 / (2 * np.pi)
    lam = simulate_lateral(cfg, periods=1000, transient=600, steps_per_period=512, lyapunov=True)
    assert lam.lyapunov == pytest.approx(floquet, rel=0.003)


def test_gearbox_branch_and_its_limits():
    from gearmbs.gearbox import lumped_pair_config

    cfg = lumped_pair_config(gm.presets.seed_paper(Omega=2.5), DAMPED)
    br = gm.frequency_response_hb(cfg, "Omega", 2.4, 2.8, harmonics=15, stability=False)
    assert br.values[0] == pytest.approx(2.4) and br.values[-1] >= 2.8
    assert np.all(np.diff(br.input_speed) > 0)
    with pytest.raises(gm.GearParameterError, match="Omega"):
        gm.frequency_response_hb(cfg, "sigma", 0.1, 0.2)
    with pytest.raises(gm.GearParameterError, match="initial"):
        gm.frequency_response_hb(cfg, "Omega", 2.4, 2.8, initial_state=np.zeros(3))
    # `initial` and `steps_per_period` reach the gearbox path: a branch started from its own
    # last orbit at 2.8 begins there, and the multipliers follow the RK4 steps given
    # (|mu| of an RK4 monodromy changes with the step; identical steps give identical mu)
    back = gm.frequency_response_hb(cfg, "Omega", br.values[-1], 2.7, harmonics=15, max_points=3,
                                    initial_state=br.coefficients[-1], steps_per_period=64)  # fmt: skip
    assert np.array_equal(back.coefficients[0], br.coefficients[-1]) or np.allclose(
        back.coefficients[0], br.coefficients[-1], rtol=1e-9, atol=1e-12)
    mu64 = back.params.multipliers(back.coefficients[0], back.values[0], steps_per_period=64)
    assert np.array_equal(np.sort(np.abs(back.multipliers[0])), np.sort(np.abs(mu64)))
    mu256 = back.params.multipliers(back.coefficients[0], back.values[0], steps_per_period=256)
    assert not np.allclose(np.abs(mu64), np.abs(mu256), rtol=1e-9, atol=0)


def test_cli_gearbox_response(tmp_path, capsys):
    from pathlib import Path

    from gearmbs.cli import main

    cfg = Path(__file__).resolve().parents[1] / "examples" / "gear_pair_on_bearings.toml"
    assert main(["gearbox", str(cfg), "response", "--start", "2.4", "--stop", "2.6",
                 "--harmonics", "10", "--out", str(tmp_path)]) == 0  # fmt: skip
    data = np.loadtxt(tmp_path / "response.csv", delimiter=",", skiprows=2)
    assert data[0, 0] == pytest.approx(2.4) and data[-1, 0] >= 2.6
    assert (tmp_path / "response.png").stat().st_size > 0
    assert main(["gearbox", str(cfg), "response", "--out", str(tmp_path)]) == 2
    assert "--start" in capsys.readouterr().err


def test_branch_switching_at_period_doubling():
    """The nu = 2 branch leaving a period doubling, checked by simulation at a fixed Omega.

    No stability flag is read at a position along the branch: the child must end inside
    the parent's window (or rejoin it), and the claim checked is physical: at Omega = 2.0,
    inside the child's range, the child carries a stable period-2 orbit that a time
    integration started off it (by 5 % of its peak-to-peak) converges to.
    """
    p = gm.DimensionlessParams(zeta=0.02, Omega=1.9, F0=0.5, b=0.2, stiffness=[(0.3, 0.0)],
                               error=[(0.02, 0.0)])  # fmt: skip
    br = gm.frequency_response_hb(p, "Omega", 1.9, 2.3, harmonics=15, step=0.005)
    pd = [s for s in br.special if s.kind == "period-doubling"]
    assert len(pd) == 1 and len(br.children) == 1
    child = br.children[0]
    assert child.nu == 2 and child.harmonics == 30
    # it leaves at the doubling point, and ends where it leaves the parent's window or rejoins
    assert child.values[0] == pytest.approx(pd[0].value, abs=2e-3)
    lo, hi = br.values.min(), br.values.max()
    assert np.all((child.values >= lo - 0.05) & (child.values <= hi + 0.05))
    assert "left the window" in child.stop_reason or "rejoined" in child.stop_reason
    assert len(child.values) < 1000 and child.verified.all()
    # at Omega = 2.0, from the nearest child point on the stable side
    W = 2.0
    assert child.values.min() < W < child.values.max()
    cand = np.flatnonzero(child.stable)
    i = cand[np.argmin(np.abs(child.values[cand] - W))]
    o = gm.harmonic_balance(p, Omega=W, harmonics=30, nu=2, initial_state=child.orbit(i))
    assert o.stable
    tau, u_hb, _ = o.samples(1024)
    pp = np.ptp(u_hb)
    assert pp > 3 * np.ptp(gm.harmonic_balance(p, Omega=W, harmonics=15).samples(512)[1])
    start = (o.state0[0] + 0.05 * pp, o.state0[1])
    r = gm.simulate(o.params, periods=2, transient=400, steps_per_period=512, initial_state=start)
    u = np.asarray(r.u)[:1024]
    # RK4 at 512 steps and 30 harmonics on an impacting orbit: ~1e-4 of the p-p; the
    # transient from 5 % decays as |mu|^200 (|mu| < 0.9); the orbit shifted by one mesh
    # period is the same orbit, and the perturbed start may settle on either phase
    err = min(np.max(np.abs(u - u_hb)), np.max(np.abs(u - np.roll(u_hb, 512))))
    assert err < 1e-3 * pp
    section = u[::512]
    assert abs(section[0] - section[1]) > 0.01 * pp  # two Poincare points: period 2


def test_gearbox_hb_with_two_flanks_against_the_time_integration():
    """Two flanks, condensed on the drive and coast deflections: both deflections match
    the compiled two-flank integration as closely as the one-flank HB matches its own
    (1.1e-4 of the p-p). On this orbit the coast flank is in its gap and acts through the
    gap damper's share only (no back-side contact: the seed pair's load keeps it apart)."""
    import dataclasses

    from gearmbs.gearbox import lumped_pair_config
    from gearmbs.lateral import simulate_lateral
    from gearmbs.periodic.gearbox import GearboxHB, gearbox_harmonic_balance

    Om = 2.5
    cfg = lumped_pair_config(gm.presets.seed_paper(Omega=Om), DAMPED, flanks="two")
    speed = GearboxHB(cfg).input_speed(Om)
    cfg = dataclasses.replace(cfg, operation=dataclasses.replace(cfg.operation, input_speed=speed))
    X, mu, sys_ = gearbox_harmonic_balance(cfg, Om, harmonics=30, steps_per_period=512)
    assert sys_.lines == 2 and len(X) == 2 * 61
    F = sys_._forces(X, Om)[6]
    assert F[1].max() > 0.01 * F[0].max()  # the coast line's damper works in the gap
    r = simulate_lateral(cfg, periods=2, transient=600, steps_per_period=512)
    d = np.atleast_2d(r.delta)[0][:512]
    assert np.max(np.abs(sys_.delta(X, Om, r.t[:512]) - d)) < 5e-4 * np.ptp(d)
    dc = (r.coordinates @ sys_.assembly.meshes[0].vc)[:512]
    assert np.max(np.abs(sys_.delta(X[61:], Om, r.t[:512]) - dc)) < 5e-4 * np.ptp(dc)
    assert np.max(np.abs(mu)) < 1


def test_gearbox_hb_on_flexible_shafts_against_time_integration():
    """The example gearbox as written (two FE shafts, four bearings, 105 coordinates after
    the rigid rotation, two flanks, angle phase): the condensed HB against the compiled
    integration. The HB takes the angle phase at steady speed; the integration does not,
    and the difference (1.1e-3 of the p-p here, against 1.1e-4 with time phase) is that
    approximation."""
    import dataclasses
    import tomllib
    from pathlib import Path

    from gearmbs.gearbox import GearboxConfig
    from gearmbs.lateral import simulate_lateral
    from gearmbs.periodic.gearbox import GearboxHB, gearbox_harmonic_balance

    path = Path(__file__).resolve().parents[1] / "examples" / "gearbox_two_shafts.toml"
    d = tomllib.loads(path.read_text())
    assert d["meshes"][0]["flanks"] == "two" and d["meshes"][0]["phase"] == "angle"
    cfg = GearboxConfig.from_dict(d)
    Om = 0.6
    speed = GearboxHB(cfg).input_speed(Om)
    cfg = dataclasses.replace(cfg, operation=dataclasses.replace(cfg.operation, input_speed=speed))
    X, mu, sys_ = gearbox_harmonic_balance(cfg, Om, harmonics=20, stability=False)
    assert sys_.M.shape == (105, 105) and "steady speed" in sys_.phase_approximation
    # lightly damped shaft modes settle slowly: with time phase the difference is 2.2e-4
    # of the p-p after 300 periods, 1.1e-4 after 600 (the transient, not the HB)
    r = simulate_lateral(cfg, periods=2, transient=600, steps_per_period=256)
    d = np.atleast_2d(r.delta)[0][:256]
    assert np.max(np.abs(sys_.delta(X, Om, r.t[:256]) - d)) < 3e-3 * np.ptp(d)


def test_a_strongly_impacting_branch_ends_in_its_window_with_one_fold():
    """The seed preset's resonance: the large-amplitude branch folds back and leaves the
    window at its start; the corrector's wiggles near the fold are not folds."""
    p = gm.presets.seed_paper().dimensionless()
    br = gm.frequency_response_hb(p, "Omega", 0.7, 1.3, harmonics=15, switch=0)
    folds = [s.value for s in br.special if s.kind == "fold"]
    assert len(folds) == 1 and 0.885 < folds[0] < 0.89
    assert br.values.min() >= 0.7 - 0.01 and br.values[-1] < 0.7
    # without backlash there is no gap to lose contact into: only back-flank impacts
    lin = gm.DimensionlessParams(zeta=0.05, Omega=1, F0=1.0, b=0.0, error=[(0.1, 0.0)])
    kinds = {s.kind for s in gm.frequency_response_hb(lin, "Omega", 0.7, 1.3).special}
    assert kinds == {"back-impact"}


def test_extremes_are_those_of_the_fourier_series():
    """A linear branch (b = 0, no stiffness variation): u = F0 + A cos(Omega tau - phi) with
    A = Omega^2 e / |1 - Omega^2 + 2 i zeta Omega|, so p-p = 2A to rounding (samples were off
    by up to (pi / N)^2 A / 2)."""
    zeta, F0, e = 0.05, 0.5, 0.1
    lin = gm.DimensionlessParams(zeta=zeta, Omega=0.7, F0=F0, b=0.0, error=[(e, 0.3)])
    br = gm.frequency_response_hb(lin, "Omega", 0.7, 1.3, harmonics=3, stability=False)
    W = br.values
    A = e * W**2 / np.abs(1 - W**2 + 2j * zeta * W)
    assert np.allclose(br.peak_to_peak, 2 * A, rtol=1e-12, atol=0)
    assert np.allclose(br.u_max, F0 + A, rtol=1e-12) and np.allclose(br.u_min, F0 - A, rtol=1e-12)
    # a general series against a fine grid (its error (pi / 2e5)^2 * 25 / 2 ~ 3e-9)
    rng = np.random.default_rng(7)
    X = rng.normal(size=21) / np.repeat(np.arange(1, 12), 2)[:21]
    th = np.linspace(0, 2 * np.pi, 200001)
    h = np.arange(1, 11)
    u = X[0] + np.cos(np.outer(th, h)) @ X[1::2] + np.sin(np.outer(th, h)) @ X[2::2]
    lo, hi = hb.fourier_extremes(X)
    assert lo <= u.min() + 1e-12 and hi >= u.max() - 1e-12
    assert lo == pytest.approx(u.min(), abs=1e-8) and hi == pytest.approx(u.max(), abs=1e-8)


def test_branch_ends_with_a_reason_instead_of_crashing():
    """Issue 18: a corrector that left Omega > 0 raised GearParameterError after 0.0 s; now
    a failed step is halved and the branch reaches its window's end. Each point is checked
    as an orbit of the RK4 flow (the periodicity defect), independently of the HB."""
    p = gm.DimensionlessParams(zeta=0.05, Omega=0.5, F0=0.1, b=2.0, stiffness=[(0.15, 0.0)],
                               error=[(0.06, 0.0)])  # fmt: skip
    br = gm.frequency_response_hb(p, "Omega", 0.5, 1.5, harmonics=15, switch=0)
    assert br.values[-1] >= 1.5 and "passed `stop`" in br.stop_reason
    assert br.verified.all() and np.all(br.values > 0)


def test_lightly_damped_branch_reaches_its_window_end():
    """zeta = 0.005, impacting: the unstable back-bent branch grazes contacts that the
    default 128 samples turn into corners (the step used to collapse at Omega 0.668 and the
    branch end silently); with the samples doubled there it goes on to the window's start.
    Every point is an orbit of the RK4 flow (defect below 1 % of the p-p)."""
    p = gm.DimensionlessParams(zeta=0.005, Omega=0.65, F0=0.1, b=0.5, error=[(0.01, 0.0)])
    br = gm.frequency_response_hb(p, "Omega", 0.65, 1.0, harmonics=15, switch=0)
    assert br.values[-1] < 0.65 and "left the window" in br.stop_reason, br.stop_reason
    assert [s.kind for s in br.special if s.kind == "fold"] == ["fold"]
    assert br.verified.all()
    # the upper part is unstable (a multiplier outside the unit circle) by shooting too
    i = int(np.argmax(br.peak_to_peak))
    s = gm.periodic_orbit(br.orbit(i).params, method="shooting", initial_state=br.orbit(i))
    assert np.max(np.abs(s.multipliers)) > 1 and not br.stable[i]


def test_amplitude_bound_ends_a_branch():
    """The branch ends where its p-p passes `max_amplitude` (closed-form linear p-p 2A)."""
    zeta, e = 0.02, 0.1
    lin = gm.DimensionlessParams(zeta=zeta, Omega=0.7, F0=0.5, b=0.0, error=[(e, 0.0)])
    br = gm.frequency_response_hb(lin, "Omega", 0.7, 1.3, harmonics=3, stability=False,
                                  max_amplitude=1.0)  # fmt: skip
    W = br.values
    two_a = 2 * e * W**2 / np.abs(1 - W**2 + 2j * zeta * W)
    assert two_a[-1] > 1.0 and np.all(two_a[:-1] <= 1.0) and "amplitude bound" in br.stop_reason
    assert W[-1] < 1.0  # below the resonance, whose p-p is 2 e / (2 zeta) = 5
    assert hb.amplitude_bound(lin) == pytest.approx(20 * (0.5 + 0.1))


def test_cli_response_starts_from_a_time_integration(tmp_path, capsys):
    """The README's `gearmbs response` with the default parameters: at Omega 0.5 the linear
    start does not converge, the branch starts from a time integration (whose p-p it
    matches); where no period-1 orbit is found (Omega 0.9, the response is not periodic)
    one line and exit code 2."""
    from gearmbs.cli import build_params, main, make_parser

    assert main(["response", "--start", "0.5", "--stop", "0.55", "--out", str(tmp_path)]) == 0
    data = np.loadtxt(tmp_path / "response_Omega_hb.csv", delimiter=",", skiprows=2)
    p, _ = build_params(make_parser().parse_args(["response"]))
    r = gm.simulate(p.with_value("Omega", 0.5), periods=20, transient=400, steps_per_period=512)
    assert data[0, 0] == pytest.approx(0.5) and data[-1, 0] >= 0.55
    # 15 harmonics on a strongly impacting orbit: 2e-4 of the p-p (1.2e-4 measured)
    assert data[0, 1] == pytest.approx(np.ptp(r.u), rel=5e-4)
    capsys.readouterr()
    assert main(["response", "--start", "0.9", "--stop", "1.0", "--out", str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--start 0.9" in err and "Traceback" not in err
    sec = np.asarray(gm.simulate(p.with_value("Omega", 0.9), periods=8, transient=400).u)[::256]
    assert np.ptp(sec) > 1e-3 * np.ptp(r.u)  # indeed not period 1


def test_ctrl_c_keeps_the_branch_so_far(monkeypatch, tmp_path, capsys):
    """Ctrl-C in the middle of a branch: BranchInterrupted carries the points so far, the
    same as the first points of the uninterrupted branch; the CLI saves them and exits 130."""
    from gearmbs.cli import main

    full = gm.frequency_response_hb(SOFT, "Omega", 0.5, 1.5, harmonics=10, switch=0)
    real = hb._corrector
    calls = [0]

    def interrupted(*a, **k):
        calls[0] += 1
        if calls[0] > 12:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(hb, "_corrector", interrupted)
    with pytest.raises(hb.BranchInterrupted) as exc:
        gm.frequency_response_hb(SOFT, "Omega", 0.5, 1.5, harmonics=10, switch=0)
    part = exc.value.partial
    n = len(part.values)
    assert 2 <= n < len(full.values) and "interrupted" in part.stop_reason
    assert np.array_equal(part.values, full.values[:n])
    assert np.array_equal(part.peak_to_peak, full.peak_to_peak[:n])
    calls[0] = 0
    argv = ["response", "--F0", "0.1", "--b", "1", "--sigma", "0", "--error", "0.02:0",
            "--zeta", "0.05", "--harmonics", "10", "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 130
    csv = tmp_path / "response_Omega_hb.csv"
    assert "interrupted" in csv.read_text().splitlines()[0]
    assert "partial" in capsys.readouterr().err


def test_a_close_hysteresis_loop_is_two_folds():
    """Issue 18: a loop 2e-4 wide in Omega (two turns with unstable orbits between them)
    used to be merged away as a corrector wiggle. Stability decides: two flips, two folds.
    Independently, inside the loop a time integration started on either stable HB orbit
    stays there for 400 periods: two coexisting orbits of different peak-to-peak."""
    p = gm.DimensionlessParams(zeta=0.03, Omega=1.4, F0=0.2, b=0.3, stiffness=[(0.2, 0)],
                               error=[(0.1, 0), (0.03, 0.5)])  # fmt: skip
    br = gm.frequency_response_hb(p, "Omega", 1.4, 0.6, harmonics=25, switch=0)
    folds = sorted((s for s in br.special if s.kind == "fold"), key=lambda s: s.index)
    close = [(a, b) for a, b in zip(folds, folds[1:]) if abs(a.value - b.value) < 1e-3]
    assert len(folds) == 4 and len(close) == 1
    a, b = close[0]
    lo, hi = min(a.value, b.value), max(a.value, b.value)
    inside = (br.values > lo) & (br.values < hi) & br.stable
    idx = np.arange(len(br.values))
    first = idx[inside & (idx < min(a.index, b.index))][-1]  # the branch before the loop
    second = idx[inside & (idx > max(a.index, b.index))][0]  # and after it
    W = br.values[first]
    pps = []
    for i in (first, second):
        o = br.orbit(i)
        # the second orbit, started at the first one's Omega (2e-4 away, inside the loop)
        r = gm.simulate(o.params.with_value("Omega", W), periods=2, transient=400,
                        steps_per_period=512, initial_state=o.state0)  # fmt: skip
        u = np.asarray(r.u)[:512]
        # HB truncation at 25 harmonics on this impacting orbit: ~1e-4 of the p-p; the
        # second orbit moves by its slope over 2e-4 in Omega (~1e-3)
        assert np.ptp(u) == pytest.approx(br.peak_to_peak[i], rel=5e-3)
        pps.append(np.ptp(u))
    assert abs(pps[0] - pps[1]) > 0.01 * max(pps)  # two coexisting orbits at one Omega


def _hill_period_doubling(zeta, sigma, W, K=10):
    """Hill's determinant of u'' + 2 zeta u' + (1 + sigma cos W tau) u = 0 on the solutions
    of period 4 pi / W, ``sum_{m odd} a_m cos(m W tau / 2) + b_m sin(m W tau / 2)``: each
    harmonic balances ``(1 - (m W/2)^2) a_m + 2 zeta (m W/2) b_m + sigma/2 (a_{m-2} +
    a_{m+2})`` (and the sine's twin), m = 1 also picking up +-sigma/2 from cos(-x), sin(-x).
    Zero at the edges of the principal tongue."""
    m = np.arange(1, 2 * K, 2)
    n = len(m)
    A = np.zeros((2 * n, 2 * n))
    for i, mi in enumerate(m):
        wm = mi * W / 2
        A[i, i] = A[n + i, n + i] = 1 - wm**2
        A[i, n + i], A[n + i, i] = 2 * zeta * wm, -2 * zeta * wm
        for j, mj in enumerate(m):
            if abs(mj - mi) == 2:
                A[i, j] = A[n + i, n + j] = sigma / 2
    A[0, 0] += sigma / 2
    A[n, n] -= sigma / 2
    return np.linalg.det(A)


def test_period_doubling_located_by_bisection_on_the_multiplier():
    """A coarse branch (step 0.05) of the trivial orbit through the principal tongue: the
    doublings are bisected on the critical multiplier, and sit where Hill's determinant
    (frequency domain, independent) puts the tongue's edges, to 1e-8 (interpolating
    between the coarse points was 2.5e-2 and 6.3e-2 off)."""
    from scipy.optimize import brentq

    zeta, sigma = 0.02, 0.2
    p = gm.DimensionlessParams(zeta=zeta, Omega=1.7, F0=0.0, stiffness=[(sigma, 0.0)])
    br = gm.frequency_response_hb(p, "Omega", 1.7, 2.3, harmonics=5, step=0.05, switch=0)
    pd = sorted(s.value for s in br.special if s.kind == "period-doubling")
    edges = [brentq(lambda W: _hill_period_doubling(zeta, sigma, W), a, b, xtol=1e-14)
             for a, b in ((1.8, 2.0), (2.0, 2.2))]  # fmt: skip
    assert len(pd) == 2 and np.allclose(pd, edges, rtol=0, atol=1e-8)


def test_multipliers_with_a_switching_damper_take_the_saltation():
    """gap_damping = False: the damper switches at contact and the vector field jumps. The
    multipliers (event-located monodromy with saltation matrices) against an independent
    monodromy: central differences of the nonlinear flow itself (compiled RK4, 8192 steps,
    which integrates through the jump; its error there is first order, ~1e-4), while the
    fixed-step tangent kernel without saltation is 2.4e-3 off."""
    p = gm.DimensionlessParams(zeta=0.05, Omega=0.95, F0=0.1, b=1.0, error=[(0.02, 0.0)],
                               gap_damping=False)  # fmt: skip
    o = gm.harmonic_balance(p, harmonics=40, samples=1024)
    assert len(hb.contact_events(p, o.coefficients)[0]) == 2  # loses and regains contact
    x0, N, eps = np.array(o.state0), 8192, 1e-6
    J = np.zeros((2, 2))
    for i in range(2):
        e = np.zeros(2)
        e[i] = eps
        ends = []
        for x in (x0 + e, x0 - e):
            r = gm.simulate(p, periods=2, transient=0, steps_per_period=N, initial_state=tuple(x))
            ends.append(np.array([r.u[N], r.du[N]]))  # the state one period later
        J[:, i] = (ends[0] - ends[1]) / (2 * eps)
    fd = np.sort_complex(np.linalg.eigvals(J))
    mu = np.sort_complex(o.multipliers)
    assert np.max(np.abs(mu - fd)) < 2e-4
    no_saltation = np.sort_complex(np.linalg.eigvals(hb._monodromy(p, 1, x0[0], x0[1], 512)[2]))
    assert np.max(np.abs(no_saltation - fd)) > 5 * np.max(np.abs(mu - fd))


def test_gearbox_ctrl_c_in_the_multipliers_keeps_the_branch(monkeypatch):
    """Ctrl-C while the gearbox branch's multipliers are computed: BranchInterrupted with
    every orbit of the continuation, the multipliers done so far equal to those of the
    uninterrupted branch and NaN after."""
    from gearmbs.gearbox import lumped_pair_config
    from gearmbs.periodic.gearbox import GearboxHB

    cfg = lumped_pair_config(gm.presets.seed_paper(Omega=2.5), DAMPED)
    full = gm.frequency_response_hb(cfg, "Omega", 2.4, 2.6, harmonics=10)
    real = GearboxHB.multipliers
    calls = [0]

    def interrupted(self, *a, **k):
        calls[0] += 1
        if calls[0] > 3:
            raise KeyboardInterrupt
        return real(self, *a, **k)

    monkeypatch.setattr(GearboxHB, "multipliers", interrupted)
    with pytest.raises(hb.BranchInterrupted) as exc:
        gm.frequency_response_hb(cfg, "Omega", 2.4, 2.6, harmonics=10)
    part = exc.value.partial
    assert "interrupted" in part.stop_reason and np.array_equal(part.values, full.values)
    assert np.array_equal(part.multipliers[:3], full.multipliers[:3])
    assert np.all(np.isnan(part.multipliers[3:]))
