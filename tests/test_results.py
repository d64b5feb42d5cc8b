"""The one result protocol: describe, to_npz, to_csv (where tabular), plot."""

import numpy as np
import pytest

import gearmbs as gm
from gearmbs.io import load_npz
from gearmbs.results import Result

P = gm.DimensionlessParams(zeta=0.05, Omega=0.85, F0=3.0, b=1.0, error=[(0.2, 0.0)])


def _results():
    r = gm.simulate(P, periods=6, transient=20, steps_per_period=64)
    return {
        "SDOFResult": r,
        "BatchResult": gm.simulate_batch([P, P.with_value("Omega", 0.9)], periods=4,
                                         transient=4, steps_per_period=64),
        "Classification": gm.classify(P, transient=100, periods=50, steps_per_period=64),
        "Spectrum": gm.amplitude_spectrum(r),
        "EnergyBalance": gm.analysis.energy_balance(r),
        "Bifurcation": gm.bifurcation(P, "Omega", [0.8, 0.9], periods=4, transient=10,
                                      steps_per_period=64),
        "Sections": gm.system.as_system(P).sections("Omega", [0.8, 0.9], periods=4,
                                                    transient=10, steps_per_period=64),
    }


@pytest.fixture(scope="module")
def results():
    return _results()


def test_every_result_follows_the_protocol(results, tmp_path):
    for name, res in results.items():
        assert isinstance(res, Result), name
        text = res.describe()
        assert isinstance(text, str) and type(res).__name__ in text, name
        path = res.to_npz(tmp_path / f"{name}.npz")
        arrays, meta = load_npz(path)
        assert arrays, name
        fig = res.plot()
        assert fig is not None, name


def test_npz_round_trip_keeps_the_numbers(results, tmp_path):
    r = results["SDOFResult"]
    arrays, _ = load_npz(r.to_npz(tmp_path / "r.npz"))
    for key in ("u", "du"):
        np.testing.assert_array_equal(arrays[key], getattr(r, key))


def test_csv_where_tabular_and_a_clear_error_where_not(results, tmp_path):
    c = results["Classification"]
    path = c.to_csv(tmp_path / "c.csv")
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    names = lines[0].split(",")
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    np.testing.assert_allclose(data[:, names.index("poincare_u")], c.poincare_u, rtol=1e-15)
    with pytest.raises(gm.GearParameterError, match="no table"):
        results["EnergyBalance"].to_csv(tmp_path / "e.csv")
