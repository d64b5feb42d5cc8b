"""The README's example and the docstring examples run as written."""

import doctest
import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MODULES = [
    "gearmbs.pair.backlash",
    "gearmbs.pair.excitation",
    "gearmbs.geometry.spur",
    "gearmbs.pair.params",
    "gearmbs.pair.sdof",
    "gearmbs.analysis.spectrum",
    "gearmbs.analysis.classify",
    "gearmbs.mbs.model",
]


def test_readme_python_example(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)[0]
    ns = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert ns["c"].kind in ("periodic", "quasi-periodic", "chaotic", "undetermined")
    assert (tmp_path / "sweep.npz").exists() and (tmp_path / "sweep.csv").exists()


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    result = doctest.testmod(
        mod, extraglobs={"np": __import__("numpy")}, optionflags=doctest.NORMALIZE_WHITESPACE
    )
    assert result.failed == 0
    assert result.attempted > 0


def test_readme_gearbox_example(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    code = next(b for b in blocks if "GearboxModel.from_toml" in b)
    monkeypatch.chdir(ROOT)
    ns = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert ns["modes"].omega[0] > 0 and set(ns["modes"].kind) >= {"lateral", "torsional"}
    assert ns["res"].delta.shape == ns["res"].t.shape
    assert ns["b"].peak_to_peak().shape == (3,)


def test_import_gearmbs_leaves_the_heavy_libraries_alone():
    # import time is measured in benchmarks/bench_sweep.py; here: what gets imported
    import subprocess
    import sys

    code = ("import sys, gearmbs; print(sorted(m for m in ('numba', 'scipy', 'matplotlib', "
            "'exudyn', 'tqdm') if m in sys.modules))")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_readme_geometry_example():
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    code = next(b for b in blocks if "GearPairGeometry" in b)
    ns = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert ns["p"].km == ns["ms"].mean and ns["te"].force > 0


def test_readme_harmonic_balance_example():
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    code = next(b for b in blocks if "frequency_response_hb" in b)
    ns = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert {s.kind for s in ns["br"].special} >= {"fold"} and ns["s"].residual < 1e-9
