"""Data files people can load elsewhere: NumPy ``.npz`` with the parameters as JSON."""

import dataclasses
import json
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


def save_npz(path, arrays, **metadata):
    """Write `arrays` and `metadata` (as a JSON string under ``"metadata"``) to `path`.

    The metadata always carries the gearmbs version. Load with
    ``np.load(path)`` and ``json.loads(str(data["metadata"]))``.
    """
    from . import __version__

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {"gearmbs_version": __version__}
    meta.update({k: _jsonable(v) for k, v in metadata.items()})
    np.savez(path, metadata=json.dumps(meta, default=_jsonable), **arrays)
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
    path.parent.mkdir(parents=True, exist_ok=True)
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    comment = "".join(f"# {line}\n" for line in header_comment.splitlines())
    with open(path, "w") as fh:
        fh.write(comment)
        np.savetxt(fh, data, delimiter=",", header=",".join(names), comments="")
    return path
