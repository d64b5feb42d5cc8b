"""Bad input is a one-line error naming the flag or key (exit 2 on the command line), and a
likely unit slip is a named warning (issue 18, "input holes"). Every case here raised a
traceback, ran on nonsense, or named the wrong key before."""

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import gearmbs as gm
from gearmbs.cli import main
from gearmbs.gearbox import GearboxConfig

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
GEARBOX = ROOT / "examples" / "gearbox_two_shafts.toml"
PAIR = ROOT / "examples" / "gear_pair.toml"


def _example():
    with open(GEARBOX, "rb") as fh:
        return tomllib.load(fh)


def _one_line_exit_2(argv, capsys, fragment):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("gearmbs: error:"), err
    assert fragment in err, err
    return err


@pytest.mark.parametrize("argv, fragment", [
    (["simulate", "--error", "1:pi/0"], "--error"),            # was ZeroDivisionError
    (["simulate", "--error", "nan:0"], "--error"),
    (["simulate", "--sigma", "nan"], "--sigma"),               # named `stiffness[0]`
    (["simulate", "--preset", "nope"], "--preset"),            # named `name`
    (["response", "--step", "0"], "--step"),                   # 5000 identical orbits
    (["response", "--stop", "inf"], "--stop"),                 # ran to Omega 238
    (["response", "--harmonics", "0"], "--harmonics"),         # IndexError
    (["response", "--start", "1.0", "--stop", "1.0"], "--start"),
    (["sweep", "--num", "0"], "--num"),
    (["simulate", "--periods", "0"], "--periods"),
    (["gearbox", str(GEARBOX), "response", "--start", "nan", "--stop", "1"], "--start"),
    (["gearbox", str(GEARBOX), "campbell", "--num", "0"], "--num"),  # "min() arg is an empty..."
    (["gearbox", str(GEARBOX), "campbell", "--max-speed", "-5"], "--max-speed"),
])  # fmt: skip
def test_nonsense_flags_are_refused_by_name(tmp_path, capsys, argv, fragment):
    _one_line_exit_2(argv + ["--out", str(tmp_path / "out")], capsys, fragment)
    assert not (tmp_path / "out").exists()  # refused before any folder is made


def test_preset_overrides_must_be_a_table(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text('preset = "seed_paper"\npreset_overrides = "x"\n')  # was TypeError
    _one_line_exit_2(["simulate", "--config", str(cfg), "--out", str(tmp_path / "o")], capsys,
                     "preset_overrides")  # fmt: skip


@pytest.mark.parametrize("line, key", [("samples = 8.5", "samples"),  # was truncated to 8
                                       ("harmonics = 0", "harmonics")])  # fmt: skip
def test_mesh_stiffness_whole_number_options(tmp_path, capsys, line, key):
    cfg = tmp_path / "pair.toml"
    cfg.write_text(f"{line}\n" + PAIR.read_text())
    _one_line_exit_2(["mesh-stiffness", str(cfg), "--out", str(tmp_path / "o")], capsys, key)


def _three_gears(orientation2):
    """The example with a second wheel on its own shaft meshing the pinion."""
    c = _example()
    c["shafts"].append(dict(c["shafts"][1], name="output2"))
    c["gears"].append(dict(c["gears"][1], name="wheel2", shaft="output2"))
    for b in [b for b in c["bearings"] if b["shaft"] == "output"]:
        c["bearings"].append(dict(b, name=b["name"] + "-2", shaft="output2"))
    c["meshes"].append(dict(c["meshes"][0], name="mesh2", driven="wheel2",
                            orientation=orientation2))  # fmt: skip
    return c


def _set(table, index, key, value):
    def change(c):
        c[table][index][key] = value

    return change


@pytest.mark.parametrize("change, key", [
    (_set("meshes", 0, "error", [5e-6, 0.0]), "meshes[mesh].error"),     # TypeError
    (_set("meshes", 0, "error", 5e-6), "meshes[mesh].error"),            # TypeError
    (_set("meshes", 0, "stiffness_harmonics", 8e7), "meshes[mesh].stiffness_harmonics"),
    (_set("shafts", 0, "elements", math.inf), "shafts[input].elements"),  # OverflowError
    (_set("shafts", 0, "elements", math.nan), "shafts[input].elements"),  # no key named
    (_set("shafts", 0, "length", "0.3"), "shafts[input].length"),        # accepted as a string
    (_set("gears", 0, "tip_relief", {"lenght": 3e-3, "amount": 1e-5}),
     "gears[pinion].tip_relief.lenght"),                                 # TypeError
    (_set("gears", 0, "tip_relief", {"amount": 1e-5}), "gears[pinion].tip_relief.length"),
    (lambda c: c["gears"].append(dict(c["gears"][0], name="twin")), "gears[twin].position"),
])  # fmt: skip
def test_gearbox_holes_name_the_key(change, key):
    c = _example()
    change(c)
    with pytest.raises(gm.GearParameterError) as exc:
        GearboxConfig.from_dict(c)
    assert f"`{key}`" in str(exc.value)


def test_two_wheels_in_one_direction_from_a_pinion_are_refused():
    with pytest.raises(gm.GearParameterError, match=r"meshes\[mesh2\].orientation"):
        GearboxConfig.from_dict(_three_gears(30.0 + 360.0))  # the same direction as mesh's 30
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cfg = GearboxConfig.from_dict(_three_gears(210.0))  # opposite sides: a real layout
    assert len(cfg.meshes) == 2


def test_a_gear_pair_file_tip_relief_without_length_is_named():
    with open(PAIR, "rb") as fh:
        cfg = tomllib.load(fh)
    cfg["gear1"]["tip_relief"] = {"amount": 1e-5}  # was TypeError from TipRelief()
    with pytest.raises(gm.GearParameterError, match=r"gear1\.tip_relief\.length"):
        gm.geometry.pair_from_dict(cfg)


@pytest.mark.parametrize("change, key", [
    (_set("gears", 0, "module", 4), "gears[pinion].module"),             # mm for m
    (_set("gears", 0, "module", 16.0), "gears[pinion].pitch_diameter"),  # 400 m pitch diameter
    (_set("shafts", 0, "length", 300), "shafts[input].length"),
    (_set("gears", 0, "mass", 2000), "gears[pinion].mass"),
    (_set("bearings", 0, "kxx", 200), "bearings[input-drive-end].kxx"),
    (lambda c: c["operation"].__setitem__("input_speed", 3e5), "operation.input_speed"),
    (_set("meshes", 0, "error_mean", 1.0), "meshes[mesh].error_mean"),
    (_set("gears", 0, "face_width", 20), "gears[pinion].face_width"),
])  # fmt: skip
def test_gearbox_unit_slips_warn_by_name(change, key):
    c = _example()
    change(c)
    with pytest.warns(gm.GearUnitWarning) as rec:
        GearboxConfig.from_dict(c)
    assert any(f"`{key}`" in str(w.message) for w in rec)


def test_the_example_gearbox_raises_no_unit_warning():
    """The control: real values (a 25-tooth 4 mm pinion of 2 kg, ...) pass silently."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        GearboxConfig.from_dict(_example())


def test_gear_mass_warning_follows_the_disc_of_its_size():
    """The bound is independent of the table: a solid steel disc of the pitch diameter and
    face width, rho pi d^2 b / 4 (1.233 kg for d = 0.1 m, b = 0.02 m); 30 times that warns,
    a tenth of 30 times does not."""
    disc = 7850.0 * math.pi / 4 * 0.1**2 * 0.02
    assert disc == pytest.approx(1.233, rel=1e-3)
    for mass, warns in ((3.0 * disc, False), (31.0 * disc, True), (disc / 31.0, True)):
        c = _example()
        c["gears"][0]["mass"] = mass
        with warnings.catch_warnings(record=True) as rec:
            warnings.simplefilter("always")
            GearboxConfig.from_dict(c)
        assert any("gears[pinion].mass" in str(w.message) for w in rec) == warns, mass


def test_sweep_files_and_resume_arguments_are_checked(tmp_path):
    from gearmbs.analysis.bifurcation import Bifurcation, bifurcation
    from gearmbs.io import save_npz

    np.savez(tmp_path / "foreign.npz", x=np.arange(3))  # was KeyError
    save_npz(tmp_path / "other.npz", {"x": np.arange(3)})  # gearmbs's, but no sweep
    (tmp_path / "junk.npz").write_text("junk")
    for name, fragment in (("foreign", "written by gearmbs"), ("other", "no name"),
                           ("junk", "written by gearmbs")):  # fmt: skip
        with pytest.raises(gm.GearParameterError, match=fragment):
            Bifurcation.from_npz(tmp_path / f"{name}.npz")
    p = gm.DimensionlessParams(zeta=0.05, Omega=0.8, F0=0.5, b=1.0)
    with pytest.raises(gm.GearParameterError, match="`resume`"):
        bifurcation(p, "Omega", [0.8, 0.9], resume="x", periods=5, transient=5)


# ---- resource guards ---------------------------------------------------------------------

GIB = 2**30


def _figure(err):
    """The memory figure of a refusal, in bytes ('needs about 229 GiB of memory')."""
    import re

    value, unit = re.search(r"needs about ([\d.e+]+) (KiB|MiB|GiB|TiB)", err).groups()
    return float(value) * {"KiB": 2**10, "MiB": 2**20, "GiB": 2**30, "TiB": 2**40}[unit]


@pytest.mark.parametrize("argv, lower_bound, knob", [
    # the recorded history alone: 7 float64 per step, 1e7 periods x 256 steps
    (["simulate", "--periods", "10000000"], 7 * 8 * 256e7, "--periods"),
    # one (2H + 1)^2 float64 Jacobian of the harmonic balance
    (["response", "--harmonics", "100000"], 8 * 200001.0**2, "--harmonics"),
    # the Poincare points: u and du' per recorded period per value
    (["sweep", "--num", "100000000"], 16 * 100 * 1e8, "--num"),
])  # fmt: skip
def test_runs_beyond_the_machine_are_refused_with_the_figure(tmp_path, capsys, monkeypatch,
                                                             argv, lower_bound, knob):
    """Before: these started and tried 19 GiB to 1.5 TiB. The figure reported is at least
    the closed-form size of what the result must hold, and the flag to turn is named."""
    import time

    import gearmbs.cli as cli

    monkeypatch.setattr(cli, "machine_memory", lambda: (16 * GIB, 16 * GIB))
    t0 = time.perf_counter()
    err = _one_line_exit_2(argv + ["--out", str(tmp_path / "o")], capsys, knob)
    assert time.perf_counter() - t0 < 2.0  # refused up front, nothing ran
    assert lower_bound <= _figure(err) <= 50 * lower_bound  # the measured models: 4 to 40x


def test_a_transient_of_hours_is_refused_with_the_estimate(tmp_path, capsys):
    """Before: --transient 1e9 just ran (about 5 h in one numba call, deaf to Ctrl-C)."""
    err = _one_line_exit_2(["simulate", "--transient", "1000000000", "--out", str(tmp_path)],
                           capsys, "would take about")  # fmt: skip
    assert "--transient" in err


@pytest.mark.parametrize("elements, action, extra, lower_bound", [
    (100000, "modes", [], 2 * 8 * (6 * 2 * 100001.0) ** 2),     # dense M and K
    (8, "campbell", ["--num", "10000000"], 8 * 1e7 * 6 * 18),    # a frequency per mode
    (8, "simulate", ["--periods", "100000000"], 8 * 1e8 * 256 * 6 * 18),  # one sample per step
])  # fmt: skip
def test_gearbox_runs_beyond_the_machine_are_refused(tmp_path, capsys, monkeypatch, elements,
                                                     action, extra, lower_bound):
    import gearmbs.cli as cli

    monkeypatch.setattr(cli, "machine_memory", lambda: (16 * GIB, 16 * GIB))
    cfg = tmp_path / "g.toml"
    cfg.write_text(GEARBOX.read_text().replace("elements = 8", f"elements = {elements}"))
    err = _one_line_exit_2(["gearbox", str(cfg), action] + extra + ["--out", str(tmp_path / "o")],
                           capsys, "needs about")  # fmt: skip
    assert lower_bound <= _figure(err) <= 50 * lower_bound  # the measured models: 4 to 40x


def test_mesh_stiffness_samples_beyond_the_machine_are_refused(tmp_path, capsys, monkeypatch):
    import gearmbs.cli as cli

    monkeypatch.setattr(cli, "machine_memory", lambda: (16 * GIB, 16 * GIB))
    cfg = tmp_path / "pair.toml"
    cfg.write_text("samples = 100000000\n" + PAIR.read_text())
    err = _one_line_exit_2(["mesh-stiffness", str(cfg), "--out", str(tmp_path / "o")], capsys,
                           "samples")  # fmt: skip
    assert _figure(err) >= 8 * 1e8 * 4  # at least angle, k, pairs and TE per sample


def test_the_default_runs_pass_the_guards():
    """The control: the README's default runs need little and are not refused."""
    import gearmbs.cli as cli

    for argv in (["simulate"], ["sweep"], ["response"]):
        args = cli.make_parser().parse_args(argv)
        nbytes, seconds, _ = cli.estimate_run(args)
        assert nbytes < 256 * 2**20 and (seconds is None or seconds < 60)
