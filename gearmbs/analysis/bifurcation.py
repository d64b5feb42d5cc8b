"""Parameter sweeps of Eq. 13: bifurcation diagrams and frequency-response curves."""

from dataclasses import dataclass, field

import numpy as np

from ..errors import GearParameterError
from ..deprecation import positional_for_now
from ..errors import check_count as _count
from ..pair.params import DimensionlessParams, GearPairParams
from ..pair.sdof import as_dimensionless, dynamic_factor, simulate_batch
from ..system import as_system
from ..results import Result

DIRECTIONS = ("up", "down", "independent")


@dataclass
class Bifurcation(Result):
    """Result of a sweep of one dimensionless parameter.

    Attributes
    ----------
    name : str
        Swept parameter (``Omega``, ``sigma``, ``b``, ``e_1``, ``zeta``, ``F0``, ...).
    values : ndarray
        Parameter values, in the order integrated (descending for ``direction="down"``).
    points, points_du : list of ndarray
        Poincare u (and u') per value.
    rms, peak_to_peak, mean : ndarray
        Of u over the recorded window (``rms`` about the mean).
    dte_rms, dte_peak_to_peak : ndarray
        RMS (about the mean) and peak-to-peak of the dynamic transmission error
        ``x = u + e`` (Eq. 2, dimensionless).
    dynamic_factor : ndarray
        Peak mesh force over the static force F0 (NaN where F0 = 0).
    separations, backside_impacts : ndarray
        (-1 for a diverged value)
    lyapunov : ndarray or None
    diverged : ndarray of bool
        Values whose response grew past any physical range (a parametric instability):
        their statistics and points are NaN, and a continuation restarts after them.
    """

    name: str
    values: np.ndarray
    direction: str
    base: object
    points: list
    points_du: list
    rms: np.ndarray
    peak_to_peak: np.ndarray
    mean: np.ndarray
    dte_rms: np.ndarray
    dte_peak_to_peak: np.ndarray
    dynamic_factor: np.ndarray
    separations: np.ndarray
    backside_impacts: np.ndarray
    lyapunov: np.ndarray = None
    settings: dict = field(default_factory=dict)
    diverged: np.ndarray = None
    planned: np.ndarray = None
    last_state: tuple = None

    @property
    def partial(self):
        """True for an interrupted sweep: fewer values done than :attr:`planned`."""
        return self.planned is not None and len(self.values) < len(self.planned)

    def to_npz(self, path):
        """Save to ``.npz`` (points as a 2-D array, one row per value)."""
        from ..io import save_npz

        arrays = dict(
            values=self.values,
            points=np.array(self.points),
            points_du=np.array(self.points_du),
            rms=self.rms,
            peak_to_peak=self.peak_to_peak,
            mean=self.mean,
            dte_rms=self.dte_rms,
            dte_peak_to_peak=self.dte_peak_to_peak,
            dynamic_factor=self.dynamic_factor,
            separations=self.separations,
            backside_impacts=self.backside_impacts,
        )
        if self.lyapunov is not None:
            arrays["lyapunov"] = self.lyapunov
        if self.diverged is not None:
            arrays["diverged"] = self.diverged
        if self.planned is not None:
            arrays["planned"] = self.planned
        return save_npz(
            path,
            arrays,
            name=self.name,
            direction=self.direction,
            base=self.base.to_dict(),
            partial=self.partial,
            done=len(self.values),
            last_state=None if self.last_state is None else list(self.last_state),
            **self.settings,
        )

    @classmethod
    def from_npz(cls, path):
        """Read a sweep written by :meth:`to_npz` (e.g. a partial one, to resume)."""
        from ..io import load_npz
        from ..pair.params import DimensionlessParams

        try:
            a, meta = load_npz(path)
            missing = [k for k in ("name", "direction", "base") if k not in meta] + [
                k for k in ("values", "points", "points_du", "rms") if k not in a]  # fmt: skip
        except (KeyError, TypeError) as exc:  # load_npz names a file that is no gearmbs .npz
            raise GearParameterError("path", str(path), f"a sweep written by Bifurcation.to_npz "
                                     f"({type(exc).__name__}: {exc})") from None  # fmt: skip
        if missing:
            raise GearParameterError("path", str(path), "a sweep written by Bifurcation.to_npz "
                                     f"(it has no {', '.join(missing)})")  # fmt: skip
        base = meta["base"]
        base = DimensionlessParams(**{k: (tuple(map(tuple, v)) if k in ("stiffness", "error") else v)
                                      for k, v in base.items()})  # fmt: skip
        settings = {k: meta[k] for k in ("periods", "transient", "steps_per_period") if k in meta}
        last = meta.get("last_state")
        return cls(meta["name"], a["values"], meta["direction"], base, list(a["points"]),
                   list(a["points_du"]), a["rms"], a["peak_to_peak"], a["mean"], a["dte_rms"],
                   a["dte_peak_to_peak"], a["dynamic_factor"], a["separations"],
                   a["backside_impacts"], a.get("lyapunov"), settings, a.get("diverged"),
                   a.get("planned"), None if last is None else tuple(last))  # fmt: skip

    def to_csv(self, path):
        """Save the per-value summaries (not the section points) as CSV."""
        from ..io import save_csv

        cols = {
            self.name: self.values,
            "rms": self.rms,
            "peak_to_peak": self.peak_to_peak,
            "mean": self.mean,
            "dte_rms": self.dte_rms,
            "dte_peak_to_peak": self.dte_peak_to_peak,
            "dynamic_factor": self.dynamic_factor,
            "separations": self.separations,
            "backside_impacts": self.backside_impacts,
        }
        if self.lyapunov is not None:
            cols["lyapunov"] = self.lyapunov
        if self.diverged is not None:
            cols["diverged"] = self.diverged.astype(int)
        return save_csv(
            path,
            cols,
            header_comment=f"gearmbs sweep of {self.name}, "
            f"direction {self.direction}, base {self.base}"
            + (f"\nPARTIAL: {len(self.values)} of {len(self.planned)} values (interrupted)"
               if self.partial else ""),
        )

    def plot(self, **kwargs):
        """Bifurcation diagram (see :func:`gearmbs.plotting.plot_bifurcation`)."""
        from ..plotting import plot_bifurcation

        return plot_bifurcation(self, **kwargs)


def _gather(futures, progress, total, sizes):
    """Results of the chunk futures in order (concurrent.futures or Dask), with a progress
    bar; on Ctrl-C or an error the pending chunks are cancelled at once."""
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=total, desc="gearmbs sweep (parallel)", unit="value")
    out = []
    try:
        for f, n in zip(futures, sizes):
            out.append(f.result())
            if bar is not None:
                bar.update(n)
        return out
    except BaseException:
        for f in futures:
            f.cancel()
        raise
    finally:
        if bar is not None:
            bar.close()


class SweepInterrupted(Exception):
    """A sweep stopped by Ctrl-C or an error; `partial` holds the values finished so far."""

    def __init__(self, partial, cause):
        self.partial = partial
        self.cause = cause
        done, total = len(partial.values) if partial else 0, len(partial.planned) if partial else 0
        super().__init__(f"sweep interrupted after {done} of {total} values"
                         f" ({type(cause).__name__}: {cause})" if str(cause) else
                         f"sweep interrupted after {done} of {total} values ({type(cause).__name__})")


def _run_chunk(plist, periods, transient, steps_per_period, tangent):
    return simulate_batch(plist, periods=periods, transient=transient,
                          steps_per_period=steps_per_period, tangent=tangent,
                          on_divergence="mark")  # fmt: skip


@positional_for_now("direction", "periods", "transient", "steps_per_period", "tangent",
                    "progress", "executor", "chunks", "resume")
def bifurcation(
    params,
    name,
    values,
    *,
    direction="up",
    periods=100,
    transient=300,
    steps_per_period=256,
    tangent=False,
    progress=False,
    executor=None,
    chunks=None,
    resume=None,
):
    """Sweep parameter `name` over `values`, recording Poincare points per value.

    Parameters
    ----------
    params : DimensionlessParams, GearPairParams or any system
        Base parameter set; a gearbox (config, dict or model) is swept over its input
        speed (`name` ``"Omega"``, ``"input_speed"`` or ``"input_speed_rpm"``), each value
        from its static preload (``direction="independent"``), in one compiled batch.
    name : str
        Any name accepted by :meth:`DimensionlessParams.with_value`.
    values : array_like
        Parameter values.
    direction : {"up", "down", "independent"}
        ``"up"``/``"down"``: values sorted ascending/descending, each run continuing
        from the previous final state (so jumps and coexisting branches show);
        ``transient`` periods are discarded at each value. ``"independent"``: every
        value from the static deflection, batched in parallel (and across processes or
        a cluster with `executor`).
    periods, transient, steps_per_period : int
        Per value.
    tangent : bool
        Also compute the largest Lyapunov exponent per value.
    progress : bool
        tqdm progress bar.
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Only with ``direction="independent"``: chunks are submitted with
        ``executor.submit`` (process pools, Dask clusters). Give a
        ``ProcessPoolExecutor`` the ``"spawn"`` context
        (``mp_context=multiprocessing.get_context("spawn")``): forking a process whose
        numba threads are running can hang or break the pool.
    chunks : int, optional
        Number of chunks for the executor (default: 4 per worker or 8).
    resume : Bifurcation, optional
        A partial sweep of the same parameters and values (from :class:`SweepInterrupted`
        or :meth:`Bifurcation.from_npz`): its values are kept and the sweep continues from
        its last state.

    Returns
    -------
    Bifurcation

    Raises
    ------
    SweepInterrupted
        On Ctrl-C or an error during a continuation sweep, with the finished values in
        ``.partial`` (resume with ``resume=exc.partial``).
    """
    if not isinstance(params, (DimensionlessParams, GearPairParams)):
        return _system_bifurcation(params, name, values, direction, periods, transient,
                                   steps_per_period)  # fmt: skip
    p, _ = as_dimensionless(params)
    if direction not in DIRECTIONS:
        raise GearParameterError("direction", direction, f"one of {DIRECTIONS}")
    values = np.asarray(values, dtype=float)
    if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
        raise GearParameterError("values", values, "a non-empty 1-D array of finite numbers")
    p.with_value(name, values[0])  # validates the name early
    periods = _count("periods", periods, 1)
    transient = _count("transient", transient, 0)
    N = _count("steps_per_period", steps_per_period, 4)
    if executor is not None and direction != "independent":
        raise GearParameterError(
            "executor", executor, "None unless direction='independent' (continuation is sequential)"
        )
    settings = dict(periods=periods, transient=transient, steps_per_period=N)
    if direction == "independent":
        results = _independent_runs(p, name, values, settings, tangent, progress, executor,
                                    chunks)  # fmt: skip
        return _assemble(name, values, direction, p, results, tangent, settings, None, None)
    return _continuation_runs(p, name, values, direction, settings, tangent, progress, resume)


def _independent_runs(p, name, values, settings, tangent, progress, executor, chunks):
    """Every value from the static deflection: one batch, or chunks on an executor."""
    periods, transient, N = (settings[k] for k in ("periods", "transient", "steps_per_period"))
    plist = [p.with_value(name, v) for v in values]
    if executor is None:
        return [simulate_batch(plist, periods=periods, transient=transient, steps_per_period=N,
                               tangent=tangent, progress=progress, on_divergence="mark")]  # fmt: skip
    n = chunks or 8
    parts = [list(c) for c in np.array_split(np.arange(len(plist)), min(n, len(plist)))]
    futures = [
        executor.submit(_run_chunk, [plist[i] for i in c], periods, transient, N, tangent)
        for c in parts
    ]
    return _gather(futures, progress, len(plist), [len(c) for c in parts])


def _continuation_runs(p, name, values, direction, settings, tangent, progress, resume):
    """Values in sweep order, each from the previous final state; interruptible, resumable."""
    periods, transient, N = (settings[k] for k in ("periods", "transient", "steps_per_period"))
    values_sorted = np.sort(values) if direction == "up" else np.sort(values)[::-1]
    # every value is validated before the first step
    plist = [p.with_value(name, v) for v in values_sorted]
    results, state, start = [], None, 0
    if resume is not None:
        _check_resume(resume, name, direction, p, values_sorted, settings, tangent)
        start = len(resume.values)
        state = None if resume.last_state is None else [resume.last_state]
    it = range(start, len(plist))
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(it, desc=f"gearmbs sweep {name} {direction}", initial=start,
                  total=len(plist))  # fmt: skip
    try:
        for k in it:
            r = simulate_batch([plist[k]], periods=periods, transient=transient,
                               steps_per_period=N, initial_state=state,
                               tangent=tangent, on_divergence="mark")  # fmt: skip
            # a diverged value is marked (NaN) and the next starts afresh from the
            # static deflection
            state = None if r.diverged[0] else [(r.final_u[0], r.final_du[0])]
            results.append(r)
    except (KeyboardInterrupt, Exception) as exc:
        partial = _assemble(name, values_sorted, direction, p, results, tangent, settings,
                            state, resume)  # fmt: skip
        raise SweepInterrupted(partial, exc) from exc
    return _assemble(name, values_sorted, direction, p, results, tangent, settings, state,
                     resume)  # fmt: skip


def _check_resume(resume, name, direction, p, values_sorted, settings, tangent):
    if not isinstance(resume, Bifurcation):
        raise GearParameterError("resume", resume, "a partial Bifurcation (SweepInterrupted's "
                                 "`partial`, or Bifurcation.from_npz of a partial sweep) or None")  # fmt: skip
    """A partial sweep can be continued only with the same parameters, values and settings."""
    same = (resume.name == name and resume.direction == direction and resume.base == p
            and resume.planned is not None and len(resume.planned) == len(values_sorted)
            and np.allclose(resume.planned, values_sorted, rtol=0, atol=0)
            and {k: resume.settings.get(k) for k in settings} == settings
            and (resume.lyapunov is not None) == bool(tangent))  # fmt: skip
    if not same:
        raise GearParameterError("resume", f"sweep of {resume.name} ({len(resume.values)} values)",
                                 "a partial sweep of the same parameter, values, base parameters, "
                                 "direction and settings")  # fmt: skip


def _assemble(name, values_sorted, direction, p, results, tangent, settings, state, resume):
    """The Bifurcation of the values finished so far (a resumed sweep's first part first)."""
    def cat(attr):
        parts = [getattr(r, attr) for r in results]
        if resume is not None:
            old = getattr(resume, {"u_std": "rms", "u_mean": "mean", "x_std": "dte_rms",
                                   "x_peak_to_peak": "dte_peak_to_peak"}.get(attr, attr), None)  # fmt: skip
            if attr in ("poincare_u", "poincare_du"):
                old = np.array(resume.points if attr == "poincare_u" else resume.points_du)
            if old is not None:
                parts = [np.asarray(old)] + parts
        if not parts:
            return np.zeros(0)
        return np.concatenate(parts)

    n = (len(resume.values) if resume is not None else 0) + sum(len(r.params) for r in results)
    pu, pdu = cat("poincare_u"), cat("poincare_du")
    F0 = np.array([q.F0 for r in results for q in r.params])
    dyn = dynamic_factor(cat("force_max") if results else np.zeros(0), F0) if results else np.zeros(0)
    if resume is not None:
        dyn = np.concatenate([resume.dynamic_factor, dyn])
    return Bifurcation(
        name=name,
        values=values_sorted[:n],
        direction=direction,
        base=p,
        points=list(pu),
        points_du=list(pdu),
        rms=cat("u_std"),
        peak_to_peak=cat("peak_to_peak"),
        mean=cat("u_mean"),
        dte_rms=cat("x_std"),
        dte_peak_to_peak=cat("x_peak_to_peak"),
        dynamic_factor=dyn,
        separations=cat("separations"),
        backside_impacts=cat("backside_impacts"),
        lyapunov=cat("lyapunov") if tangent else None,
        settings=settings,
        diverged=cat("diverged").astype(bool),
        planned=np.asarray(values_sorted),
        last_state=None if state is None else tuple(float(x) for x in state[0]),
    )


@positional_for_now("name", "direction")
def frequency_response(params, values, *, name="Omega", direction="up", **kwargs):
    """Frequency-response curve: :func:`bifurcation` over `name` (default Omega).

    Use the returned ``rms``, ``peak_to_peak`` and ``dynamic_factor`` arrays. Any system
    :func:`bifurcation` takes (a gearbox with ``direction="independent"``) works too.
    """
    return bifurcation(params, name, values, direction=direction, **kwargs)


def _system_bifurcation(system, name, values, direction, periods, transient, steps_per_period):
    """:func:`bifurcation` of a system other than the oscillator, from its sections."""
    sys_ = as_system(system, "params")
    if direction != "independent":
        raise GearParameterError("direction", direction, f"'independent' for a {sys_.kind} "
                                 "(each run starts from its static preload)")  # fmt: skip
    values = np.asarray(values, dtype=float)
    if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
        raise GearParameterError("values", values, "a non-empty 1-D array of finite numbers")
    periods = _count("periods", periods, 1)
    transient = _count("transient", transient, 0)
    steps_per_period = _count("steps_per_period", steps_per_period, 4)
    sec = sys_.sections(name, values, periods=periods, transient=transient,
                        steps_per_period=steps_per_period)  # fmt: skip
    nan = np.full(values.size, np.nan)
    return Bifurcation(name, values, direction, sys_, list(sec.poincare_u),
                       list(sec.poincare_du), sec.u_rms, sec.u_peak_to_peak, sec.u_mean,
                       nan, nan, nan, sec.separations, sec.backside_impacts,
                       lyapunov=sec.lyapunov, diverged=sec.diverged,
                       settings=dict(periods=periods, transient=transient,
                                     steps_per_period=steps_per_period, system=sys_.kind))
