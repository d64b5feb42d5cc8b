"""Lazy access to the compiled kernels, so that ``import gearmbs`` does not import numba.

The first process after an install (empty numba cache) compiles the kernels; it says so
once, on standard error. Later processes load the compiled code from the cache.
"""

import importlib
import os
import sys
from pathlib import Path

_DESCRIPTION = {
    "_kernel": "the batched SDOF RK4 kernel",
    "_lateral_kernel": "the lateral-torsional RK4 kernel",
}
_loaded = {}


def _cached(name):
    # where numba keeps the cache: NUMBA_CACHE_DIR if set, else next to the module, else
    # the user-wide cache directory
    if os.environ.get("NUMBA_CACHE_DIR"):
        places = [Path(os.environ["NUMBA_CACHE_DIR"])]
    else:
        places = [Path(__file__).resolve().parent / "__pycache__", Path.home() / ".cache" / "numba"]
    return any(any(p.rglob(f"{name}.*.nbi")) for p in places if p.is_dir())


def kernel(name):
    """The compiled kernel module `name` (``"_kernel"`` or ``"_lateral_kernel"``)."""
    mod = _loaded.get(name)
    if mod is None:
        if not _cached(name):
            print(f"gearmbs: compiling {_DESCRIPTION.get(name, name)} (first run after install, "
                  "10-60 s; later runs load it from the cache)", file=sys.stderr, flush=True)  # fmt: skip
        mod = _loaded[name] = importlib.import_module(f"gearmbs.{name}")
    return mod
