"""Output folders and files: nothing the user owns is removed or written through, runs do
not mix, and an interrupted run keeps what it computed (issue 18, "files and folders").

Most tests drive :func:`gearmbs.cli.main` with a stand-in for the command's work that
writes through the same :mod:`gearmbs.io` writers as the real commands (so the folder
handling is tested in well under a second); the sweep tests run the real, short sweep.
"""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import gearmbs.cli as cli
from gearmbs.errors import GearParameterError
from gearmbs.io import (LOCK, MANIFEST, check_manifest, read_manifest, remove_run_files,
                        save_csv, save_figure, save_npz, save_text)  # fmt: skip

SIM = ["simulate", "--periods", "10", "--transient", "20"]
SWEEP = ["sweep", "--param", "Omega", "--start", "0.8", "--stop", "1.2", "--num", "6",
         "--periods", "5", "--transient", "10"]  # fmt: skip


@pytest.fixture
def fake_simulate(monkeypatch):
    """`simulate` writing its data and figure through gearmbs.io, without the physics."""
    calls = []

    def work(args):
        out = Path(args.out)
        calls.append(out)
        save_npz(out / "simulation.npz", {"u": np.arange(4.0)})
        save_csv(out / "history.csv", {"tau": np.arange(4.0), "u": np.ones(4)})
        hook = getattr(work, "before_figure", None)
        if hook:
            hook(out)
        save_text(out / "simulation.png", "figure")
        return 0

    work.calls = calls
    monkeypatch.setattr(cli, "cmd_simulate", work)
    return work


def _snapshot(folder):
    return {p.name: p.read_bytes() for p in Path(folder).iterdir() if p.is_file()}


# ---- --overwrite -------------------------------------------------------------------------


def test_overwrite_never_removes_files_no_manifest_lists(tmp_path, fake_simulate, capsys):
    """Before: --overwrite on a folder without a manifest deleted thesis.tex, data.csv, ..."""
    out = tmp_path / "mine"
    out.mkdir()
    for name in ("thesis.tex", "data.csv", "notes.txt"):
        (out / name).write_text(f"the user's own {name}\n")
    before = _snapshot(out)
    assert cli.main(SIM + ["--out", str(out), "--overwrite"]) == 2
    err = capsys.readouterr().err
    assert "not listed" in err and "nothing was removed" in err and err.count("\n") == 1
    assert _snapshot(out) == before and not fake_simulate.calls  # untouched, the run never started


def test_overwrite_after_a_killed_run_refuses_its_unlisted_files(tmp_path, fake_simulate):
    """A manifest left 'running' with an empty list (an old kill -9) does not let --overwrite
    remove or orphan files it does not list; check_manifest reports them."""
    out = tmp_path / "killed"
    out.mkdir()
    (out / "sweep_Omega_up.npz").write_bytes(b"old")
    (out / MANIFEST).write_text(json.dumps({"command": "gearmbs sweep", "status": "running",
                                            "files": {}}))  # fmt: skip
    assert any("not listed" in p for p in check_manifest(out))
    assert cli.main(SIM + ["--out", str(out), "--overwrite"]) == 2
    assert (out / "sweep_Omega_up.npz").read_bytes() == b"old"


def test_overwrite_removes_the_listed_files_of_another_run(tmp_path, fake_simulate):
    out = tmp_path / "run"
    out.mkdir()
    (out / "old.csv").write_text("x\n1\n")
    (out / MANIFEST).write_text(json.dumps({"command": "gearmbs sweep", "status": "complete",
                                            "files": {"old.csv": {}}}))  # fmt: skip
    assert cli.main(SIM + ["--out", str(out)]) == 2  # refused without --overwrite
    assert (out / "old.csv").exists()
    assert cli.main(SIM + ["--out", str(out), "--overwrite"]) == 0
    assert not (out / "old.csv").exists()
    assert set(read_manifest(out)["files"]) == {"simulation.npz", "history.csv", "simulation.png"}
    assert check_manifest(out) == []


def test_remove_run_files_only_regular_files_inside_the_folder(tmp_path):
    """A manifest naming ../x, an absolute path, a link, a folder: only the plain file goes."""
    out, outside = tmp_path / "run", tmp_path / "outside"
    out.mkdir()
    outside.mkdir()
    victim = outside / "victim.txt"
    victim.write_text("keep me")
    (out / "ours.csv").write_text("x\n1\n")
    (out / "link.csv").symlink_to(victim)
    (out / "sub").mkdir()
    (out / "sub" / "inner.txt").write_text("keep")
    manifest = {"files": {"ours.csv": {}, "link.csv": {}, "sub": {}, "../outside/victim.txt": {},
                          str(victim): {}, "sub/inner.txt": {}}}  # fmt: skip
    removed = remove_run_files(out, manifest)
    assert [p.name for p in removed] == ["ours.csv"]
    assert victim.read_text() == "keep me" and (out / "link.csv").is_symlink()
    assert (out / "sub" / "inner.txt").exists()
    # the home folder is refused before anything (an empty list: nothing could go anyway)
    with pytest.raises(ValueError, match="root or home"):
        remove_run_files(Path.home(), {"files": {}})


@pytest.mark.parametrize("where", ["/", "~", ""])
def test_out_root_home_and_empty_are_refused(where):
    """Before: --out "" skipped every check and wrote into the current folder."""
    with pytest.raises(cli.CLIError, match="--out"):
        cli._prepare_out(os.path.expanduser(where))


def test_out_empty_string_exits_2_and_writes_nothing(tmp_path, monkeypatch, fake_simulate):
    monkeypatch.chdir(tmp_path)
    assert cli.main(SIM + ["--out", ""]) == 2
    assert list(tmp_path.iterdir()) == [] and not fake_simulate.calls


# ---- links and atomic writes -------------------------------------------------------------


@pytest.mark.parametrize("writer", ["npz", "csv", "text", "figure"])
def test_no_writer_writes_through_a_symbolic_link(tmp_path, writer):
    """Before: modes.txt, claims.md, results.json, report.md were written through links."""
    target = tmp_path / "outside.txt"
    target.write_text("the user's file")
    link = tmp_path / "run" / f"out.{'png' if writer == 'figure' else writer}"
    link.parent.mkdir()
    link.symlink_to(target)

    class Fig:  # a stand-in with matplotlib's savefig signature
        def savefig(self, path, dpi=None, format=None):
            Path(path).write_text("png")

    write = {"npz": lambda: save_npz(link, {"x": np.zeros(2)}),
             "csv": lambda: save_csv(link, {"x": np.zeros(2)}),
             "text": lambda: save_text(link, "text"),
             "figure": lambda: save_figure(Fig(), link)}[writer]  # fmt: skip
    with pytest.raises(GearParameterError, match="symbolic link") as exc:
        write()
    assert str(link) in str(exc.value)
    assert target.read_text() == "the user's file" and link.is_symlink()
    assert sorted(p.name for p in link.parent.iterdir()) == [link.name]  # no temporary left


def test_write_probe_and_run_never_follow_links_in_out(tmp_path, fake_simulate, capsys):
    """Before: d/.gearmbs-write-test linked outside truncated the outside file."""
    target = tmp_path / "precious.txt"
    target.write_text("precious")
    out = tmp_path / "d"
    out.mkdir()
    (out / ".gearmbs-write-test").symlink_to(target)
    (out / "history.csv").symlink_to(target)
    assert cli.main(SIM + ["--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "history.csv" in err and "symbolic link" in err
    assert target.read_text() == "precious"


def test_written_files_keep_the_usual_permissions(tmp_path):
    mask = os.umask(0o022)
    try:
        path = save_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o644  # not mkstemp's 0600


# ---- the manifest as the run goes, and the lock ------------------------------------------


def test_files_are_listed_as_they_are_written(tmp_path, fake_simulate):
    """A run killed after its data (kill -9 cannot be caught) leaves them listed."""
    seen = {}
    fake_simulate.before_figure = lambda out: seen.update(read_manifest(out))
    out = tmp_path / "run"
    assert cli.main(SIM + ["--out", str(out)]) == 0
    assert seen["status"] == "running" and set(seen["files"]) == {"simulation.npz", "history.csv"}
    assert seen["files"]["history.csv"]["rows"] == 4
    assert read_manifest(out)["status"] == "complete" and check_manifest(out) == []
    assert not (out / LOCK).exists()


def test_a_second_run_into_a_locked_folder_is_refused(tmp_path, fake_simulate, capsys):
    """Before: two runs started 1 s apart were both accepted and mixed their files."""
    out = tmp_path / "run"
    fake_simulate.before_figure = lambda o: results.append(cli.main(SIM + ["--out", str(o)]))
    results = []
    assert cli.main(SIM + ["--out", str(out)]) == 0
    assert results == [2]  # the run started while the first one was writing
    assert "another gearmbs run" in capsys.readouterr().err
    assert len(fake_simulate.calls) == 1 and check_manifest(out) == []


def test_a_stale_lock_of_a_dead_process_is_taken_over(tmp_path, fake_simulate):
    out = tmp_path / "run"
    out.mkdir()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()  # its pid now names no process (reuse within the test is negligible)
    import socket

    (out / LOCK).write_text(json.dumps({"pid": dead.pid, "host": socket.gethostname(),
                                        "command": "gearmbs sweep"}))  # fmt: skip
    assert cli.main(SIM + ["--out", str(out)]) == 0
    assert not (out / LOCK).exists()


# ---- check_manifest on malformed manifests -----------------------------------------------


@pytest.mark.parametrize("manifest, fragment", [
    ([1, 2], "a JSON object, not a list"),
    ({"status": "complete", "files": ["a.csv"]}, "files"),
    ({"status": "complete", "files": None}, "files"),
    ({"status": "complete", "files": {"a.csv": 3}}, "files"),
    ("not json {", "readable JSON"),
])  # fmt: skip
def test_check_manifest_names_a_malformed_manifest(tmp_path, manifest, fragment):
    text = manifest if isinstance(manifest, str) else json.dumps(manifest)
    (tmp_path / MANIFEST).write_text(text)
    problems = check_manifest(tmp_path)
    assert len(problems) == 1 and "malformed manifest" in problems[0] and fragment in problems[0]


def test_check_manifest_opens_only_regular_files_inside_the_folder(tmp_path):
    """Before: a manifest listing /dev/zero hung; a folder crashed; absolute paths were hashed."""
    out = tmp_path / "run"
    out.mkdir()
    (out / "sub").mkdir()
    (tmp_path / "outside.csv").write_text("x\n1\n")
    (out / "zero").symlink_to("/dev/zero")
    files = {name: {"bytes": 1, "sha256": "0"} for name in
             ("/dev/zero", "zero", "sub", "../outside.csv",
              str(tmp_path / "outside.csv"))}  # fmt: skip
    (out / MANIFEST).write_text(json.dumps({"status": "complete", "files": files}))
    problems = check_manifest(out)  # returns at once: nothing above is read
    assert len(problems) == 5
    assert sum("not a file name inside the folder" in p for p in problems) == 3
    assert sum("not a regular file" in p for p in problems) == 2


def test_a_manifest_that_is_a_link_is_not_followed(tmp_path):
    (tmp_path / MANIFEST).symlink_to("/dev/zero")
    problems = check_manifest(tmp_path)
    assert len(problems) == 1 and "regular file" in problems[0]


# ---- interrupts --------------------------------------------------------------------------


def test_interrupt_while_drawing_keeps_the_data(tmp_path, fake_simulate):
    """Before: Ctrl-C while the figures were drawn lost the data (written after them)."""
    def ctrl_c(out):
        raise KeyboardInterrupt

    fake_simulate.before_figure = ctrl_c
    out = tmp_path / "run"
    assert cli.main(SIM + ["--out", str(out)]) == 130
    meta = read_manifest(out)
    assert meta["status"] == "interrupted"
    assert set(meta["files"]) == {"simulation.npz", "history.csv"}
    assert check_manifest(out) == [f"{out}: the run is marked 'interrupted', not complete"]


def test_real_commands_write_data_before_figures(tmp_path, monkeypatch):
    """The sweep's .npz and .csv exist, complete, when its first figure is being saved."""
    from gearmbs.analysis.bifurcation import Bifurcation

    seen = []

    def figure(fig, path):
        seen.append(sorted(p.name for p in path.parent.iterdir() if not p.name.startswith(".")))
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "save_figure", figure)
    out = tmp_path / "sweep"
    assert cli.main(SWEEP + ["--out", str(out)]) == 130
    assert "sweep_Omega_up.npz" in seen[0] and "sweep_Omega_up.csv" in seen[0]
    b = Bifurcation.from_npz(out / "sweep_Omega_up.npz")
    assert not b.partial and len(b.values) == 6


def _interrupt_at(monkeypatch, call, action):
    B = sys.modules["gearmbs.analysis.bifurcation"]
    real, calls = B.simulate_batch, [0]

    def batch(*a, **k):
        calls[0] += 1
        if calls[0] == call:
            action()
        return real(*a, **k)

    monkeypatch.setattr(B, "simulate_batch", batch)
    return real


def test_sigterm_is_handled_like_ctrl_c(tmp_path, monkeypatch, capsys):
    """Before: SIGTERM left no partial and a 'running' manifest. Now: partial, 143."""
    from gearmbs.analysis.bifurcation import Bifurcation

    _interrupt_at(monkeypatch, 3, lambda: os.kill(os.getpid(), signal.SIGTERM))
    before = signal.getsignal(signal.SIGTERM)
    out = tmp_path / "term"
    assert cli.main(SWEEP + ["--out", str(out)]) == 143
    part = Bifurcation.from_npz(out / "sweep_Omega_up.npz")
    assert part.partial and len(part.values) == 2
    assert read_manifest(out)["status"] == "interrupted"
    assert signal.getsignal(signal.SIGTERM) is before  # main() leaves the handlers as found
    assert "--resume" in capsys.readouterr().err


def test_a_second_ctrl_c_while_saving_leaves_no_traceback(tmp_path, monkeypatch):
    """Before: a double Ctrl-C raised inside write_manifest and left it 'running'."""
    from gearmbs.io import RunFolder

    _interrupt_at(monkeypatch, 3, lambda: os.kill(os.getpid(), signal.SIGINT))
    real_write = RunFolder.write

    def write(self, status):
        if status != "running":
            os.kill(os.getpid(), signal.SIGINT)  # the second Ctrl-C, during the last write
        return real_write(self, status)

    monkeypatch.setattr(RunFolder, "write", write)
    out = tmp_path / "twice"
    assert cli.main(SWEEP + ["--out", str(out)]) == 130
    assert read_manifest(out)["status"] == "interrupted"


def test_ctrl_c_in_the_first_value_saves_nothing_unreadable(tmp_path, monkeypatch, capsys):
    """Before: a partial with 0 values was saved that --resume could not read."""
    def ctrl_c():
        raise KeyboardInterrupt

    real = _interrupt_at(monkeypatch, 1, ctrl_c)
    out = tmp_path / "first"
    assert cli.main(SWEEP + ["--out", str(out)]) == 130
    assert "nothing saved" in capsys.readouterr().err
    assert not (out / "sweep_Omega_up.npz").exists()
    B = sys.modules["gearmbs.analysis.bifurcation"]
    monkeypatch.setattr(B, "simulate_batch", real)
    assert cli.main(SWEEP + ["--out", str(out), "--resume"]) == 2
    assert "no " in capsys.readouterr().err


def test_ctrl_c_in_a_rerun_keeps_the_complete_results(tmp_path, monkeypatch, capsys):
    out = tmp_path / "rerun"
    assert cli.main(SWEEP + ["--out", str(out)]) == 0
    complete = (out / "sweep_Omega_up.npz").read_bytes()

    def ctrl_c():
        raise KeyboardInterrupt

    _interrupt_at(monkeypatch, 3, ctrl_c)
    assert cli.main(SWEEP + ["--out", str(out)]) == 130
    assert (out / "sweep_Omega_up.npz").read_bytes() == complete
    assert "are kept" in capsys.readouterr().err
    assert "sweep_Omega_up.npz" in read_manifest(out)["files"]  # still listed, unchanged


def test_a_resume_that_cannot_work_removes_nothing(tmp_path, monkeypatch, capsys):
    """Before: `--transient 301 --resume --overwrite` (a typo) deleted the partial first."""
    def ctrl_c():
        raise KeyboardInterrupt

    _interrupt_at(monkeypatch, 3, ctrl_c)
    out = tmp_path / "part"
    assert cli.main(SWEEP + ["--out", str(out)]) == 130
    before = _snapshot(out)
    typo = [a if a != "10" else "11" for a in SWEEP]  # --transient 11
    assert cli.main(typo + ["--out", str(out), "--resume", "--overwrite"]) == 2
    assert "nothing was removed" in capsys.readouterr().err
    assert _snapshot(out) == before


def test_an_interrupt_turned_into_another_error_is_reported_as_interrupted(tmp_path,
                                                                        monkeypatch, capsys):
    """exudyn turns Ctrl-C inside a user function into its own error (gearbox simulate
    exited 2, 'failed'): a run that received the signal is reported interrupted, 130."""
    def work(args):
        try:
            os.kill(os.getpid(), signal.SIGINT)
        except KeyboardInterrupt:
            raise RuntimeError("Error in Python USER FUNCTION\n(exudyn's message)") from None
        return 0

    monkeypatch.setattr(cli, "cmd_simulate", work)
    out = tmp_path / "exu"
    assert cli.main(SIM + ["--out", str(out)]) == 130
    assert read_manifest(out)["status"] == "interrupted"
    assert "USER FUNCTION" not in capsys.readouterr().err


# ---- words that belong to the project ----------------------------------------------------


def test_docstrings_and_help_cite_no_work_items_or_files_outside_the_repository():
    """Module docstrings (the validation modules' --help) cite the literature or the
    repository's own files, never our issue numbers or notes outside the repository."""
    import ast
    import re

    root = Path(__file__).resolve().parents[1]
    bad = re.compile(r"\bissues? #?\d+|shared/notes|\.\./shared")
    found = []
    for path in sorted(root.glob("gearmbs/**/*.py")) + sorted(root.glob("validation/*.py")):
        tree = ast.parse(path.read_text())
        for node in [tree] + [n for n in ast.walk(tree)
                              if isinstance(n, (ast.FunctionDef, ast.ClassDef))]:  # fmt: skip
            doc = ast.get_docstring(node) or ""
            found += [f"{path.relative_to(root)}: {m.group()}" for m in bad.finditer(doc)]
    help_text = cli.make_parser().format_help() + "".join(
        sp.format_help() for sp in cli.make_parser()._subparsers._group_actions[0].choices.values())
    found += [f"gearmbs --help: {m.group()}" for m in bad.finditer(help_text)]
    assert found == []
