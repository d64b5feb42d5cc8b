"""The system interface: one classify / bifurcation for the oscillator and for gearboxes."""

import numpy as np
import pytest

import gearmbs as gm
from gearmbs.gearbox import GearboxSystem, lumped_pair_config
from gearmbs.pair import OscillatorSystem
from gearmbs.system import System, as_system

STIFF = {"kxx": 1e12, "kyy": 1e12}


def _rigid_pair():
    phys = gm.presets.seed_paper()
    return phys, lumped_pair_config(phys, (STIFF, STIFF))


def test_as_system_dispatches_and_names_bad_input():
    phys, cfg = _rigid_pair()
    assert isinstance(as_system(phys), OscillatorSystem)
    assert isinstance(as_system(phys.dimensionless()), OscillatorSystem)
    g = as_system(cfg)
    assert isinstance(g, GearboxSystem) and isinstance(g, System)
    assert g.state_size == 12  # two gears on bearings: x, y, theta each, and their rates
    # the gearbox's Omega is the mesh frequency over sqrt(km / me) of the mesh: the pair's
    assert g.value("Omega") == pytest.approx(phys.dimensionless().Omega, rel=1e-12)
    with pytest.raises(gm.GearParameterError, match="system"):
        as_system(42)
    with pytest.raises(gm.GearParameterError, match="name"):
        g.speeds("zeta", [0.1])


def test_gearbox_sections_match_the_oscillator_in_the_rigid_bearing_limit():
    # bearings 1e12 N/m against a 1.7e9 N/m mesh: the mesh mode moves by km / kb ~ 2e-3
    # relative, so the sections agree to a few 1e-3 of the response's peak-to-peak
    # (measured: up to 5e-3 of it). Both start from the same state (the gearbox's preload,
    # dimensionless_start): the seed pair has coexisting orbits at several of these
    # ratios, and the static deflection of Eq. 13 lies in another basin than the preload.
    from gearmbs.gearbox import assemble
    from gearmbs.gearbox.solver import dimensionless_start

    phys, cfg = _rigid_pair()
    vals = [0.6, 0.8, 1.6, 2.0]
    sec = as_system(cfg).sections("Omega", vals, periods=20, transient=200, steps_per_period=256)
    for i, v in enumerate(vals):
        ph = phys.with_frequency_ratio(v)
        u0 = dimensionless_start(assemble(lumped_pair_config(ph, (STIFF, STIFF))))
        ref = gm.simulate_batch([ph.dimensionless()], periods=20, transient=200,
                                steps_per_period=256, initial_state=[u0])  # fmt: skip
        scale = float(ref.u_max[0] - ref.u_min[0])
        assert scale > 1.0  # a real response, not the trivial solution
        assert np.max(np.abs(sec.poincare_u[i] - ref.poincare_u[0])) < 1e-2 * scale
        assert np.max(np.abs(sec.poincare_du[i] - ref.poincare_du[0])) < 1e-2 * scale
        assert sec.u_peak_to_peak[i] == pytest.approx(scale, rel=1e-2)
        assert sec.separations[i] == ref.separations[0]
    # classification, here from each solver's own start, at ratios with one attractor
    robust = [0.6, 0.8]
    cg = gm.analysis.classify_system(cfg, "Omega", values=robust, transient=200, periods=40)
    cs = gm.analysis.classify_many([phys.dimensionless().with_value("Omega", v) for v in robust],
                                   transient=200, periods=40)  # fmt: skip
    assert [(c.kind, c.period, c.impact) for c in cg] == [(c.kind, c.period, c.impact) for c in cs]
    bg = gm.bifurcation(cfg, "Omega", robust, direction="independent", periods=10,
                        transient=200)  # fmt: skip
    bs = gm.bifurcation(phys, "Omega", robust, direction="independent", periods=10,
                        transient=200)  # fmt: skip
    for a, b, pp in zip(bg.points, bs.points, bs.peak_to_peak):
        assert np.max(np.abs(a - b)) < 1e-2 * pp


def test_classify_takes_a_gearbox_and_finds_the_period_of_its_dte():
    # independent check: the period read straight off the recorded mesh deflection
    _, cfg = _rigid_pair()
    c = gm.classify(cfg, transient=200, periods=40)
    r = gm.lateral.simulate_lateral(cfg, periods=8, transient=200, steps_per_period=256)
    d = r.delta[0] if r.delta.ndim > 1 else r.delta
    N = 256
    def repeats(n):
        return np.max(np.abs(d[n * N:] - d[:-n * N])) < 1e-6 * np.ptp(d)
    period = next(n for n in range(1, 5) if repeats(n))
    assert c.kind == "periodic" and c.period == period


def test_gearbox_bifurcation_needs_independent_runs():
    _, cfg = _rigid_pair()
    with pytest.raises(gm.GearParameterError, match="direction"):
        gm.bifurcation(cfg, "Omega", [0.8], direction="up")


def test_readme_system_example_runs():
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    code = next(b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "as_system" in b
                or "gm.classify(cfg" in b)  # fmt: skip
    ns = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert ns["c"].kind == "periodic" and ns["c"].period == 1
    assert len(ns["bif"].points) == 2


def test_old_module_names_are_the_same_modules():
    import importlib
    import warnings

    import gearmbs.gearbox.solver
    import gearmbs.pair.sdof

    import sys

    sys.modules.pop("gearmbs.sdof", None)  # an earlier import would skip the finder
    with pytest.warns(DeprecationWarning, match="gearmbs.pair.sdof"):
        old = importlib.import_module("gearmbs.sdof")
    assert old is gearmbs.pair.sdof
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # gearmbs.lateral is a permanent short name
        assert importlib.import_module("gearmbs.lateral") is gearmbs.gearbox.solver


def test_old_call_forms_warn_and_give_the_same_answer():
    p = gm.DimensionlessParams(zeta=0.05, Omega=0.85, F0=3.0, b=1.0, error=[(0.2, 0.0)])
    new = gm.simulate(p, periods=3, transient=5, steps_per_period=64)
    with pytest.warns(DeprecationWarning, match="by keyword"):
        old = gm.simulate(p, 3, 5, 64)
    np.testing.assert_array_equal(old.u, new.u)
    with pytest.warns(DeprecationWarning, match="initial_state"):
        gm.harmonic_balance(p, harmonics=3, initial=None, stability=False)
