"""Data files people can load elsewhere: NumPy ``.npz`` with the parameters as JSON."""

import dataclasses
import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .errors import GearParameterError


def _jsonable(obj):
    if dataclasses.is_dataclass(obj):
        return dataclasses.asdict(obj)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return obj


def _umask():
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def refuse_unsafe_target(path):
    """Refuse to write `path` when it is a symbolic link or exists as anything but a file.

    gearmbs never writes through a link: the link could point anywhere (another user's
    file, a system file), and replacing its target is data loss the user did not ask for.
    """
    path = Path(path)
    if path.is_symlink():
        raise GearParameterError("path", str(path), "a regular file or a new name, not a "
                                 "symbolic link (gearmbs never writes through a link; remove "
                                 "the link or choose another folder)")  # fmt: skip
    if path.exists() and not path.is_file():
        raise GearParameterError("path", str(path), "a regular file or a new name, not a "
                                 "folder, device or pipe")  # fmt: skip


@contextmanager
def atomic_path(path):
    """Yield a temporary path next to `path`; rename it onto `path` only on success.

    A run killed or failing while it writes leaves the earlier file intact, and a reader
    never sees half a file (the rename is atomic on one file system). A `path` that is a
    symbolic link (or a folder, a device) is refused before anything is written
    (:func:`refuse_unsafe_target`). The file is listed in the manifest of the command-line
    run writing into its folder, if any, as soon as it is in place.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    refuse_unsafe_target(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp's 0600 is for the temporary name only
    try:
        yield Path(tmp)
        refuse_unsafe_target(path)  # a link put there while we wrote is refused too
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    if _ACTIVE_RUN is not None:
        _ACTIVE_RUN.record(path)


def save_text(path, text):
    """Write `text` to `path` atomically and never through a link (see :func:`atomic_path`)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return path


def save_npz(path, arrays, **metadata):
    """Write `arrays` and `metadata` (as a JSON string under ``"metadata"``) to `path`.

    The metadata always carries the gearmbs version. Load with
    ``np.load(path)`` and ``json.loads(str(data["metadata"]))``.
    """
    from .version import __version__

    path = Path(path)
    meta = {"gearmbs_version": __version__}
    meta.update({k: _jsonable(v) for k, v in metadata.items()})
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:  # a file object: np.savez would append ".npz" to a name
            np.savez(fh, metadata=json.dumps(meta, default=_jsonable), **arrays)
    return path


def load_npz(path):
    """Read a file written by :func:`save_npz`: returns ``(arrays, metadata)``."""
    import zipfile

    try:
        with np.load(path, allow_pickle=False) as data:
            if not hasattr(data, "files") or "metadata" not in data.files:
                raise ValueError("no `metadata` entry")
            arrays = {k: data[k] for k in data.files if k != "metadata"}
            meta = json.loads(str(data["metadata"]))
    except (ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise GearParameterError("path", str(path),
                                 f"an .npz file written by gearmbs ({exc})") from None
    if not isinstance(meta, dict):
        raise GearParameterError("path", str(path), "an .npz file written by gearmbs (its metadata "
                                 "is not a JSON object)")  # fmt: skip
    return arrays, meta


def save_csv(path, columns, header_comment=""):
    """Write equal-length 1-D `columns` (a dict) as CSV with a header row."""
    path = Path(path)
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    comment = "".join(f"# {line}\n" for line in header_comment.splitlines())
    with atomic_path(path) as tmp:
        with open(tmp, "w") as fh:
            fh.write(comment)
            np.savetxt(fh, data, delimiter=",", header=",".join(names), comments="")
    return path


def save_figure(fig, path, dpi=120, close=False):
    """Save a matplotlib figure atomically (see :func:`atomic_path`); `close` frees it."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".") or "png")
    if close:
        import matplotlib.pyplot as plt

        plt.close(fig)
    return path


#: name of the manifest every command-line run keeps in its output folder
MANIFEST = "gearmbs-manifest.json"
#: name of the lock file a command-line run holds in its output folder while it runs
LOCK = ".gearmbs-lock"
#: a manifest larger than this is not a gearmbs manifest (it lists a few dozen files)
MAX_MANIFEST_BYTES = 1 << 22

#: the :class:`RunFolder` the command line is writing into (files are listed as written)
_ACTIVE_RUN = None


def _sha256(path):
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _csv_rows(path):
    with open(path) as fh:
        lines = [ln for ln in fh if ln.strip() and not ln.startswith("#")]
    return max(len(lines) - 1, 0)  # less the header


def _describe_file(path):
    entry = {"bytes": path.stat().st_size, "sha256": _sha256(path)}
    if path.suffix == ".csv":
        entry["rows"] = _csv_rows(path)
    elif path.suffix == ".npz":
        with np.load(path, allow_pickle=False) as data:
            entry["arrays"] = {k: list(data[k].shape) for k in data.files if k != "metadata"}
    return entry


def regular_file_in(folder, name):
    """The path of `name` in `folder` if it is a regular file right inside it, else None.

    `name` must be a plain file name (no folder part, not ``..``, not absolute) and the
    file must not be a symbolic link: the only files gearmbs hashes or removes.
    """
    import stat

    if not regular_file_name(name):
        return None
    path = Path(folder) / name
    try:
        mode = os.lstat(path).st_mode
    except (OSError, ValueError):
        return None
    return path if stat.S_ISREG(mode) else None


def run_files(folder):
    """The files of a run's folder (not the manifest, not hidden temporary files)."""
    folder = Path(folder)
    return sorted(f for f in folder.iterdir()
                  if f.name != MANIFEST and not f.name.startswith(".")
                  and regular_file_in(folder, f.name) is not None)  # fmt: skip


def _manifest_text(command, started, status, entries):
    import time

    from .version import __version__

    meta = {"gearmbs_version": __version__, "command": command, "status": status,
            "started": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(started)),
            "finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
            "files": entries}  # fmt: skip
    return json.dumps(meta, indent=1)


def _write_manifest_text(folder, text):
    path = Path(folder) / MANIFEST
    refuse_unsafe_target(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return path


def write_manifest(folder, command, started, status="complete", files=None):
    """Write the manifest of a run into `folder` (atomically).

    It records the gearmbs version, the command, the status (``"running"``,
    ``"complete"``, ``"interrupted"``, ``"failed"``), the start and end time, and for each
    file written since `started` (a :func:`time.time` value) its size, SHA-256, CSV row
    count or ``.npz`` array shapes; :func:`check_manifest` compares them with the files.
    """
    folder = Path(folder)
    if files is None:
        files = [f for f in run_files(folder) if f.stat().st_mtime >= started - 1.0]
    entries = {f.name: _describe_file(f) for f in files}
    return _write_manifest_text(folder, _manifest_text(command, started, status, entries))


class ManifestError(GearParameterError):
    """A manifest that is not a gearmbs manifest (not JSON, not an object, bad entries)."""


def load_manifest(folder):
    """The manifest of `folder` as a dict; None if there is none.

    Raises :class:`ManifestError` (a :class:`ValueError`) naming the problem when the
    manifest is a link, not a regular file, too large, not JSON, or not a JSON object
    whose ``"files"`` is an object of objects.
    """
    path = Path(folder) / MANIFEST
    if not os.path.lexists(path):
        return None
    if regular_file_in(folder, MANIFEST) is None:
        raise ManifestError(MANIFEST, str(path), "a regular file (not a link, folder or device)")
    if path.stat().st_size > MAX_MANIFEST_BYTES:
        raise ManifestError(MANIFEST, str(path), f"at most {MAX_MANIFEST_BYTES} bytes")
    try:
        meta = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ManifestError(MANIFEST, str(path), f"readable JSON ({exc})") from None
    if not isinstance(meta, dict):
        raise ManifestError(MANIFEST, str(path), f"a JSON object, not a {type(meta).__name__}")
    files = meta.get("files", {})
    if not isinstance(files, dict) or not all(isinstance(v, dict) for v in files.values()):
        raise ManifestError(f"{MANIFEST}: files", files if len(repr(files)) < 200 else "...",
                            "an object of {file name: {bytes, sha256, ...}}")  # fmt: skip
    return meta


def read_manifest(folder):
    """The manifest of `folder` as a dict, or None if there is none (or it is unreadable)."""
    try:
        return load_manifest(folder)
    except (OSError, ManifestError):
        return None


def check_manifest(folder):
    """Problems with the files of a run folder against its manifest (empty list: all good).

    Reports a missing or malformed manifest, a run that did not complete, each listed file
    that is missing, not a regular file right inside the folder, truncated or changed
    (size, checksum, CSV rows), and files of the folder the manifest does not list. Only
    regular files inside the folder are ever opened.
    """
    folder = Path(folder)
    try:
        meta = load_manifest(folder)
    except (OSError, ManifestError) as exc:
        return [f"{folder}: malformed manifest: {exc}"]
    if meta is None:
        return [f"{folder}: no {MANIFEST} (not a complete gearmbs run)"]
    problems = []
    if meta.get("status") != "complete":
        problems.append(f"{folder}: the run is marked {meta.get('status')!r}, not complete")
    listed = meta.get("files", {})
    for name, want in listed.items():
        if not regular_file_name(name):
            problems.append(f"{name!r}: listed in the manifest but not a file name inside the "
                            "folder (not opened)")  # fmt: skip
            continue
        path = regular_file_in(folder, name)
        if path is None:
            there = os.path.lexists(folder / name)
            problems.append(f"{name}: listed in the manifest but "
                            + ("not a regular file (a link, folder or device: not opened)"
                               if there else "missing"))  # fmt: skip
            continue
        try:
            got = _describe_file(path)
        except (OSError, ValueError) as exc:
            problems.append(f"{name}: unreadable ({exc})")
            continue
        for key in ("bytes", "rows", "sha256"):
            if key in want and got.get(key) != want[key]:
                problems.append(f"{name}: {key} {got.get(key)} differs from the manifest's {want[key]}")
                break
    for f in run_files(folder):
        if f.name not in listed:
            problems.append(f"{f.name}: in the folder but not listed in the manifest")
    return problems


def regular_file_name(name):
    """True if `name` is a plain file name (no folder part, not ``.``/``..``, not absolute)."""
    return (isinstance(name, str) and name not in ("", ".", "..") and "/" not in name
            and "\\" not in name and "\0" not in name and not os.path.isabs(name))  # fmt: skip


class RunFolderError(ValueError):
    """An output folder a run cannot use (locked by another run, unsafe to clear)."""


def _process_start(pid):
    """The start time of process `pid` in clock ticks since boot (Linux), or None."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return int(fh.read().rpartition(")")[2].split()[19])
    except (OSError, ValueError, IndexError):
        return None


def _lock_holder_alive(info):
    """True if the process a lock file names is still running (on this machine)."""
    import socket

    pid = info.get("pid")
    if not isinstance(pid, int) or isinstance(pid, bool) or pid <= 0:
        return False
    if info.get("host") != socket.gethostname():
        return True  # another machine's run on a shared disk: cannot tell, so respect it
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass  # alive, another user's
    except OSError:
        return False
    start = _process_start(pid)
    return start is None or info.get("process_start") in (None, start)  # a reused pid is stale


class RunFolder:
    """The output folder of one command-line run: locked while it runs, files listed as written.

    The lock is the file :data:`LOCK` holding the process id, the machine and the command;
    a second run into the same folder is refused while the first one's process lives, and a
    lock left by a killed run (its process gone) is taken over. Every file written into the
    folder through :func:`atomic_path` while the run is active is entered into the manifest
    at once (status ``"running"``), so a run killed with ``kill -9`` leaves a manifest that
    lists what it wrote.
    """

    def __init__(self, folder, command):
        import time

        self.folder = Path(folder)
        self.command = command
        self.started = time.time()
        self.entries = {}
        self._locked = False

    def lock(self):
        """Take the folder's lock, or raise :class:`RunFolderError` naming its holder."""
        import socket
        import time

        path = self.folder / LOCK
        info = {"pid": os.getpid(), "host": socket.gethostname(),
                "process_start": _process_start(os.getpid()), "command": self.command,
                "started": time.strftime("%Y-%m-%dT%H:%M:%S")}  # fmt: skip
        flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
        for _ in range(2):
            try:
                fd = os.open(path, flags, 0o644)
            except FileExistsError:
                self._clear_stale_lock(path)
                continue
            with os.fdopen(fd, "w") as fh:
                fh.write(json.dumps(info))
            self._locked = True
            return self
        raise RunFolderError(f"{self.folder}: another gearmbs run took the lock {path} just now")

    def _clear_stale_lock(self, path):
        import time

        if regular_file_in(self.folder, LOCK) is None:
            raise RunFolderError(f"{path}: not a gearmbs lock file (a link, folder or device); "
                                 "remove it or choose another folder")  # fmt: skip
        try:
            with open(path) as fh:
                info = json.loads(fh.read(4096) or "null")
        except (OSError, ValueError):
            info = None
        if not isinstance(info, dict):
            if time.time() - path.stat().st_mtime < 5.0:  # a lock being written right now
                raise RunFolderError(f"{self.folder}: another gearmbs run is starting there; "
                                     "wait for it or choose another folder")  # fmt: skip
        elif _lock_holder_alive(info):
            raise RunFolderError(
                f"{self.folder}: another gearmbs run (process {info.get('pid')} on "
                f"{info.get('host')}, `{info.get('command')}`, since {info.get('started')}) is "
                f"writing there; wait for it or choose another folder (if that run is gone, "
                f"remove {path})")
        os.unlink(path)  # stale: its process is gone

    def unlock(self):
        """Give the lock back (only if this run holds it)."""
        if self._locked:
            self._locked = False
            try:
                os.unlink(self.folder / LOCK)
            except FileNotFoundError:
                pass

    def carry_over(self, previous):
        """Keep the entries of the same command's earlier run for its files still unchanged."""
        for name, want in (previous or {}).get("files", {}).items():
            path = regular_file_in(self.folder, name)
            if path is not None:
                got = _describe_file(path)
                if all(got.get(k) == want.get(k) for k in ("bytes", "sha256")):
                    self.entries[name] = got

    def record(self, path):
        """Enter a file just written into the manifest (ignored outside this folder)."""
        path = Path(path)
        if path.name == MANIFEST or path.name.startswith("."):
            return
        try:
            inside = path.parent.resolve() == self.folder.resolve()
        except OSError:
            return
        if inside and regular_file_in(self.folder, path.name) is not None:
            self.entries[path.name] = _describe_file(path)
            self.write("running")

    def write(self, status):
        """Write the manifest with `status` and the files listed so far."""
        return _write_manifest_text(self.folder, _manifest_text(self.command, self.started,
                                                                status, self.entries))  # fmt: skip

    def __enter__(self):
        global _ACTIVE_RUN
        _ACTIVE_RUN = self
        return self

    def __exit__(self, *exc):
        global _ACTIVE_RUN
        if _ACTIVE_RUN is self:
            _ACTIVE_RUN = None
        return False


def remove_run_files(folder, manifest):
    """Remove the files `manifest` lists from `folder`: only regular files right inside it.

    Links, folders, devices and names with a folder part are left alone, and the root and
    home folders are never touched. Returns the removed paths.
    """
    folder = Path(folder)
    real = folder.resolve()
    if real == Path(real.anchor) or real == Path.home().resolve():
        raise RunFolderError(f"{folder}: gearmbs never removes files from the root or home folder")
    removed = []
    for name in manifest.get("files", {}):
        path = regular_file_in(folder, name)
        if path is not None and path.parent.resolve() == real:
            path.unlink()
            removed.append(path)
    return removed
