"""Data files people can load elsewhere: NumPy ``.npz`` with the parameters as JSON."""

import dataclasses
import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np


def _jsonable(obj):
    if dataclasses.is_dataclass(obj):
        return dataclasses.asdict(obj)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return obj


@contextmanager
def atomic_path(path):
    """Yield a temporary path next to `path`; rename it onto `path` only on success.

    A run killed or failing while it writes leaves the earlier file intact, and a reader
    never sees half a file (the rename is atomic on one file system).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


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
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files if k != "metadata"}
        meta = json.loads(str(data["metadata"]))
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


#: name of the manifest every command-line run writes last into its output folder
MANIFEST = "gearmbs-manifest.json"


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


def run_files(folder):
    """The files of a run's folder (not the manifest, not hidden temporary files)."""
    folder = Path(folder)
    return sorted(f for f in folder.iterdir()
                  if f.is_file() and f.name != MANIFEST and not f.name.startswith("."))  # fmt: skip


def write_manifest(folder, command, started, status="complete", files=None):
    """Write the manifest of a run into `folder` (atomically, last).

    It records the gearmbs version, the command, the status (``"running"``,
    ``"complete"``, ``"interrupted"``, ``"failed"``), the start and end time, and for each
    file written since `started` (a :func:`time.time` value) its size, SHA-256, CSV row
    count or ``.npz`` array shapes; :func:`check_manifest` compares them with the files.
    """
    import time

    from .version import __version__

    folder = Path(folder)
    if files is None:
        files = [f for f in run_files(folder) if f.stat().st_mtime >= started - 1.0]
    meta = {"gearmbs_version": __version__, "command": command, "status": status,
            "started": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(started)),
            "finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
            "files": {f.name: _describe_file(f) for f in files}}  # fmt: skip
    with atomic_path(folder / MANIFEST) as tmp:
        tmp.write_text(json.dumps(meta, indent=1))
    return folder / MANIFEST


def read_manifest(folder):
    """The manifest of `folder` as a dict, or None if there is none (or it is unreadable)."""
    path = Path(folder) / MANIFEST
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def check_manifest(folder):
    """Problems with the files of a run folder against its manifest (empty list: all good).

    Reports a missing manifest, a run that did not complete, and each listed file that is
    missing, truncated or changed (size, checksum, CSV rows).
    """
    folder = Path(folder)
    meta = read_manifest(folder)
    if meta is None:
        return [f"{folder}: no {MANIFEST} (not a complete gearmbs run)"]
    problems = []
    if meta.get("status") != "complete":
        problems.append(f"{folder}: the run is marked {meta.get('status')!r}, not complete")
    for name, want in meta.get("files", {}).items():
        path = folder / name
        if not path.exists():
            problems.append(f"{name}: listed in the manifest but missing")
            continue
        got = _describe_file(path)
        for key in ("bytes", "rows", "sha256"):
            if key in want and got.get(key) != want[key]:
                problems.append(f"{name}: {key} {got.get(key)} differs from the manifest's {want[key]}")
                break
    return problems
