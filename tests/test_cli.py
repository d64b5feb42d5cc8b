"""The command line and the example scripts."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import gearmbs as gm
from gearmbs.cli import build_params, main, make_parser

ROOT = Path(__file__).resolve().parents[1]


def test_simulate_writes_figure_and_data(tmp_path, capsys):
    rc = main(
        [
            "simulate",
            "--Omega",
            "1.3",
            "--F0",
            "1.6",
            "--periods",
            "10",
            "--transient",
            "20",
            "--steps",
            "64",
            "--out",
            str(tmp_path),
        ]
    )
    assert rc == 0
    for name in ("simulation.png", "simulation.npz", "history.csv", "spectrum.csv"):
        assert (tmp_path / name).stat().st_size > 0
    arrays, meta = gm.io.load_npz(tmp_path / "simulation.npz")
    assert arrays["u"].shape == (10 * 64 + 1,)
    assert meta["params"]["Omega"] == 1.3
    assert "Lyapunov" in capsys.readouterr().out


def test_preset_gives_physical_outputs(tmp_path):
    assert (
        main(
            [
                "simulate",
                "--preset",
                "seed_paper",
                "--periods",
                "5",
                "--transient",
                "5",
                "--steps",
                "32",
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    arrays, _ = gm.io.load_npz(tmp_path / "simulation.npz")
    assert {"t", "q", "x", "mesh_force"} <= set(arrays)


def test_config_file_and_flag_precedence(tmp_path):
    cfg = tmp_path / "run.toml"
    cfg.write_text("zeta = 0.08\nOmega = 2.0\nerror = [[1.0, 0.0], [0.5, 3.14]]\n")
    args = make_parser().parse_args(
        ["simulate", "--config", str(cfg), "--Omega", "1.5", "--sigma", "0.3"]
    )
    p, phys = build_params(args)
    assert (p.zeta, p.Omega, p.sigma) == (0.08, 1.5, 0.3)
    assert p.error == ((1.0, 0.0), (0.5, 3.14))
    assert phys is None
    args = make_parser().parse_args(["simulate", "--error", "3.45:0,0.26:pi"])
    assert build_params(args)[0].error[1][1] == pytest.approx(np.pi)


SWEEP = "sweep --num 5 --start 0.8 --stop 1.2 --periods 5 --transient 10 --steps 64".split()


def test_sweep_writes_files(tmp_path):
    assert main(SWEEP + ["--out", str(tmp_path)]) == 0
    arrays, meta = gm.io.load_npz(tmp_path / "sweep_Omega_up.npz")
    assert arrays["points"].shape == (5, 6)
    assert (tmp_path / "sweep_Omega_up_bifurcation.png").exists()


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["simulate", "--zeta", "-1"], "`zeta`"),
        (["simulate", "--error", "1:x"], "`--error`"),
        (["sweep", "--param", "omega", "--num", "3"], "`name`"),
    ],
)
def test_bad_input_exits_2_with_message(tmp_path, capsys, argv, fragment):
    assert main(argv + ["--out", str(tmp_path)]) == 2
    assert fragment in capsys.readouterr().err


def test_help_names_every_parameter_symbol(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    text = capsys.readouterr().out
    for symbol in ("zeta", "Omega", "F0", "b/l", "sigma", "e_bj", "Eq. 13", "Eq. 14"):
        assert symbol in text


def test_reproduce_writes_claims(tmp_path):
    assert main(["reproduce", "fig7", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "fig7.png").exists()
    text = (tmp_path / "claims.md").read_text()
    assert text.count("| 7 |") == 6


@pytest.mark.parametrize("script", sorted(p.name for p in (ROOT / "examples").glob("*.py")))
def test_example_runs(tmp_path, script):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / script), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
        # the examples' smoke run: the same code, coarser grids where an example has them
        env={**os.environ, "MPLBACKEND": "Agg", "GEARMBS_EXAMPLE_QUICK": "1"},
    )
    assert proc.returncode == 0, proc.stderr
    assert list(tmp_path.glob("*.png"))


def test_no_public_function_swallows_unknown_keywords():
    from gearmbs.analysis import bifurcation, classify, frequency_response
    from gearmbs.reproduce import reproduction_params

    p = gm.DimensionlessParams(zeta=0.05, Omega=1.0, F0=0.5)
    for call in (
        lambda: gm.simulate(p, period=3),
        lambda: gm.simulate_batch([p], steps=3),
        lambda: classify(p, transients=3),
        lambda: bifurcation(p, "Omega", [1.0], step=1),
        lambda: frequency_response(p, [1.0], foo=1),
    ):
        with pytest.raises(TypeError):
            call()
    with pytest.raises(gm.GearParameterError):
        gm.presets.seed_paper(torque=3.0)
    with pytest.raises(gm.GearParameterError):
        reproduction_params(omega=3.0)


def test_sweep_across_processes(tmp_path):
    args = SWEEP + ["--direction", "independent"]
    assert main(args + ["--workers", "2", "--out", str(tmp_path / "par")]) == 0
    assert main(args + ["--out", str(tmp_path / "seq")]) == 0
    par, _ = gm.io.load_npz(tmp_path / "par" / "sweep_Omega_independent.npz")
    seq, _ = gm.io.load_npz(tmp_path / "seq" / "sweep_Omega_independent.npz")
    np.testing.assert_array_equal(par["points"], seq["points"])


@pytest.mark.parametrize(
    "setup, argv_tail, fragment",
    [
        (lambda d: None, ["--config", "{d}/missing.toml"], "no such file"),
        (lambda d: (d / "cfgdir").mkdir(), ["--config", "{d}/cfgdir"], "is a directory"),
        (lambda d: (d / "bad.toml").write_text("omega = 1.15\n"), ["--config", "{d}/bad.toml"],
         "did you mean 'Omega'"),
        (lambda d: (d / "t.toml").write_text("zeta = 'a'\n"), ["--config", "{d}/t.toml"],
         "must be a number"),
        (lambda d: (d / "x.toml").write_text("zeta = [\n"), ["--config", "{d}/x.toml"],
         "not valid TOML"),
        (lambda d: (d / "afile").write_text(""), ["--out", "{d}/afile"], "not a folder"),
    ],
)
def test_cli_file_mistakes_give_one_line_and_exit_2(tmp_path, capsys, setup, argv_tail, fragment):
    setup(tmp_path)
    argv = ["simulate", "--periods", "2", "--transient", "2", "--steps", "16"]
    argv += [a.format(d=tmp_path) for a in argv_tail]
    if "--out" not in argv_tail:
        argv += ["--out", str(tmp_path / "out")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_cli_gearbox_missing_config(tmp_path, capsys):
    assert main(["gearbox", str(tmp_path / "none.toml"), "modes", "--out", str(tmp_path)]) == 2
    assert "No such file" in capsys.readouterr().err


def test_a_failed_write_leaves_the_earlier_file_intact(tmp_path, monkeypatch):
    from gearmbs.io import load_npz, save_csv, save_npz

    path = tmp_path / "run.npz"
    save_npz(path, {"x": np.arange(3.0)}, note="first")
    csv = save_csv(tmp_path / "run.csv", {"x": np.arange(3.0)})
    before = csv.read_text()

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez", broken)
    monkeypatch.setattr(np, "savetxt", broken)
    with pytest.raises(OSError):
        save_npz(path, {"x": np.arange(5.0)}, note="second")
    with pytest.raises(OSError):
        save_csv(csv, {"x": np.arange(5.0)})
    arrays, meta = load_npz(path)
    assert meta["note"] == "first" and arrays["x"].size == 3
    assert csv.read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv", "run.npz"]  # no leftovers


def test_interrupted_sweep_is_saved_partial_and_resumes(tmp_path, monkeypatch, capsys):
    """Ctrl-C in the middle of an up sweep: the finished values are saved marked partial,
    exit code 130, and --resume completes it to the same numbers as an uninterrupted run."""
    import sys

    import numpy as np

    from gearmbs.analysis.bifurcation import Bifurcation
    from gearmbs.cli import main

    B = sys.modules["gearmbs.analysis.bifurcation"]
    argv = ["sweep", "--param", "Omega", "--start", "0.8", "--stop", "1.2", "--num", "8",
            "--periods", "10", "--transient", "20"]  # fmt: skip
    assert main(argv + ["--out", str(tmp_path / "full")]) == 0
    real, calls = B.simulate_batch, [0]

    def interrupted(*a, **k):
        calls[0] += 1
        if calls[0] == 4:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(B, "simulate_batch", interrupted)
    out = tmp_path / "cut"
    assert main(argv + ["--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert "after 3 of 8 values" in err and "--resume" in err
    part = Bifurcation.from_npz(out / "sweep_Omega_up.npz")
    assert part.partial and len(part.values) == 3
    assert "PARTIAL" in (out / "sweep_Omega_up.csv").read_text()
    monkeypatch.setattr(B, "simulate_batch", real)
    assert main(argv + ["--out", str(out), "--resume"]) == 0
    done = Bifurcation.from_npz(out / "sweep_Omega_up.npz")
    ref = Bifurcation.from_npz(tmp_path / "full" / "sweep_Omega_up.npz")
    assert not done.partial and np.array_equal(done.rms, ref.rms)
    assert np.array_equal(np.array(done.points), np.array(ref.points))


def test_manifest_and_foreign_out_folders(tmp_path, capsys):
    from gearmbs.cli import main
    from gearmbs.io import MANIFEST, check_manifest, read_manifest

    out = tmp_path / "run"
    sim = ["simulate", "--Omega", "0.9", "--periods", "10", "--transient", "20", "--out", str(out)]
    assert main(sim) == 0
    meta = read_manifest(out)
    assert meta["status"] == "complete" and meta["command"].startswith("gearmbs simulate")
    csvs = [n for n in meta["files"] if n.endswith(".csv")]
    assert csvs and all(meta["files"][n]["rows"] > 0 for n in csvs)
    assert check_manifest(out) == []
    # a truncated CSV no longer passes
    path = out / csvs[0]
    text = path.read_text().splitlines(keepends=True)
    path.write_text("".join(text[: len(text) // 2]))
    assert any(csvs[0] in p for p in check_manifest(out))
    # the same command again is fine; another one into the same folder is refused
    assert main(sim) == 0 and check_manifest(out) == []
    sweep = ["sweep", "--num", "3", "--periods", "5", "--transient", "5", "--out", str(out)]
    assert main(sweep) == 2
    assert "another run" in capsys.readouterr().err
    before = set(read_manifest(out)["files"])
    assert main(sweep + ["--overwrite"]) == 0
    after = {p.name for p in out.iterdir()} - {MANIFEST}
    assert not (before & after)  # the simulate files are gone: no mixing
    assert read_manifest(out)["command"].startswith("gearmbs sweep")
    # files without a manifest are another run too
    other = tmp_path / "other"
    other.mkdir()
    (other / "results.csv").write_text("x\n1\n")
    assert main(sim[:-1] + [str(other)]) == 2


def test_simulate_files_say_what_they_hold_in_words(tmp_path):
    from gearmbs.cli import main

    assert main(["simulate", "--preset", "seed_paper", "--periods", "10", "--transient", "20",
                 "--out", str(tmp_path)]) == 0  # fmt: skip
    head = (tmp_path / "history.csv").read_text().splitlines()[0]
    assert "damping ratio 0.05" in head and "DimensionlessParams(" not in head
