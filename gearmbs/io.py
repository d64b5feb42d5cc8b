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
    from . import __version__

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


def save_figure(fig, path, dpi=120):
    """Save a matplotlib figure atomically (see :func:`atomic_path`)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".") or "png")
    return path
