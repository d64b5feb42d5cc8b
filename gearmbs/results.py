"""The one result protocol: ``describe()``, ``to_npz``, ``to_csv`` (where tabular), ``plot``.

Result classes inherit :class:`Result` and get the four from their dataclass fields; a class
overrides what it knows better (its own columns, its own figure). Writing goes through
:mod:`gearmbs.io` (atomic, never through a link) and figures through
:mod:`gearmbs.plotting`, both imported only when asked for.
"""

import dataclasses

import numpy as np

from .errors import GearParameterError


def _fields(obj):
    if dataclasses.is_dataclass(obj):
        return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
    return {k: v for k, v in vars(obj).items() if not k.startswith("_")}


def _arrays(obj):
    """Numeric arrays and scalars among the fields (what an .npz can hold without pickle)."""
    out = {}
    for name, value in _fields(obj).items():
        if isinstance(value, (bool, int, float, np.number)) and not isinstance(value, bool):
            out[name] = np.asarray(value, float)
        elif isinstance(value, np.ndarray) and value.dtype.kind in "biuf":
            out[name] = value
        elif isinstance(value, (list, tuple)) and value and all(
                isinstance(v, np.ndarray) and v.dtype.kind in "biuf" and v.ndim == 1 for v in value):
            # ragged rows (Poincare points per value): stored one array per row
            for i, v in enumerate(value):
                out[f"{name}_{i}"] = v
    return out


class Result:
    """Mixin of every gearmbs result type (see the module docstring)."""

    #: name of the function in gearmbs.plotting that draws this result
    plot_function = "plot_fields"

    def describe(self):
        """A few lines naming the result, its scalars and the shapes of its arrays."""
        parts = []
        for name, value in _fields(self).items():
            if isinstance(value, (bool, int, float, np.number, str)) or value is None:
                parts.append(f"{name} = {value:.6g}" if isinstance(value, float) else
                             f"{name} = {value!r}")  # fmt: skip
            elif isinstance(value, np.ndarray):
                parts.append(f"{name}: array {value.shape}")
            elif isinstance(value, (list, tuple)):
                parts.append(f"{name}: {len(value)} entries")
        return f"{type(self).__name__}: " + "; ".join(parts)

    def columns(self):
        """The table of this result: its 1-D numeric fields of one common length."""
        arrays = {k: v for k, v in _arrays(self).items() if v.ndim == 1}
        if not arrays:
            return {}
        n = max(len(v) for v in arrays.values())
        return {k: v for k, v in arrays.items() if len(v) == n and n > 1}

    def to_npz(self, path):
        """Write the numeric fields and the description to `path` (:func:`gearmbs.io.save_npz`)."""
        from .io import save_npz

        return save_npz(path, _arrays(self), kind=type(self).__name__,
                        description=self.describe())  # fmt: skip

    def to_csv(self, path):
        """Write :meth:`columns` as CSV; a result with no table says so."""
        from .io import save_csv

        cols = self.columns()
        if not cols:
            raise GearParameterError("path", str(path), f"a .npz: a {type(self).__name__} has "
                                     "no table of equal-length columns (use to_npz)")  # fmt: skip
        return save_csv(path, cols, self.describe())

    def plot(self, **kwargs):
        """Draw the result (:mod:`gearmbs.plotting`); returns what the plotting function does."""
        from . import plotting

        return getattr(plotting, self.plot_function)(self, **kwargs)
