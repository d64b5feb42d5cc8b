"""Lazy access to the compiled kernels, so that ``import gearmbs`` does not import numba.

The first process after an install (empty numba cache) compiles the kernels; it says so
once, on standard error. Later processes load the compiled code from the cache.
"""

import importlib
import os
import sys
from pathlib import Path

# kernel name -> (module, what it is); the old flat names are accepted too
_KERNELS = {
    "pair": ("gearmbs.pair.kernel", "the batched SDOF RK4 kernel"),
    "gearbox": ("gearmbs.gearbox.kernel", "the lateral-torsional RK4 kernel"),
}
_KERNELS["_kernel"] = _KERNELS["pair"]
_KERNELS["_lateral_kernel"] = _KERNELS["gearbox"]
_loaded = {}


def _cached(module):
    # where numba keeps the cache: NUMBA_CACHE_DIR if set, else next to the module, else
    # the user-wide cache directory
    if os.environ.get("NUMBA_CACHE_DIR"):
        places = [Path(os.environ["NUMBA_CACHE_DIR"])]
    else:
        folder = Path(__file__).resolve().parent.joinpath(*module.split(".")[1:-1])
        places = [folder / "__pycache__", Path.home() / ".cache" / "numba"]
    leaf = module.rpartition(".")[2]
    return any(any(p.rglob(f"{leaf}.*.nbi")) for p in places if p.is_dir())


def kernel(name):
    """The compiled kernel module `name`: ``"pair"`` (the SDOF oscillator) or ``"gearbox"``."""
    if name not in _KERNELS:
        raise ValueError(f"kernel = {name!r}: not a gearmbs kernel; use one of 'pair', 'gearbox'")
    module, what = _KERNELS[name]
    mod = _loaded.get(module)
    if mod is None:
        if not _cached(module):
            print(f"gearmbs: compiling {what} (first run after install, "
                  "10-60 s; later runs load it from the cache)", file=sys.stderr, flush=True)  # fmt: skip
        mod = _loaded[module] = importlib.import_module(module)
    return mod
