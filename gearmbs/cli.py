"""Command line: ``gearmbs simulate | sweep | response | validate | reproduce | gearbox |
mesh-stiffness``.

Parameters come from a preset (``--preset seed_paper``, physical), a TOML file
(``--config``) and flags, in that order of precedence (flags win). Every command writes
its figures (PNG) and data (``.npz`` / CSV) to the folder given by ``--out``.
"""

import argparse
import math
import os
import signal
import sys
from contextlib import contextmanager, nullcontext
from pathlib import Path

from .io import save_figure as _save_figure


def save_figure(fig, path):
    """Save a command's figure atomically and free it (a command draws many)."""
    return _save_figure(fig, path, close=True)

PARAM_HELP = {
    "zeta": "damping ratio zeta = c / (2 m_e omega_0) (Eq. 9, 13)",
    "Omega": "frequency ratio Omega = omega_e / omega_0 (Eq. 13)",
    "F0": "dimensionless mean load F0 = F_m / (m_e l omega_0^2) (Eq. 13)",
    "b": "half backlash in units of l, b/l (Eq. 14; the total backlash is 2b)",
    "sigma": "stiffness fluctuation coefficient sigma = k_1 / k_m (Eqs. 17-18)",
}


def _phase(text):
    """A phase in rad: a number, or ``pi``, ``-pi``, ``<x>*pi``, ``pi/<x>``."""
    t = text.strip().replace(" ", "")
    if "pi" not in t:
        return float(t)
    head, _, tail = t.partition("pi")
    factor = -1.0 if head == "-" else 1.0 if head in ("", "+") else float(head.rstrip("*"))
    if tail == "":
        return factor * math.pi
    if tail.startswith("/"):
        if float(tail[1:]) == 0:
            raise ValueError(f"phase {text!r}: division by zero")
        return factor * math.pi / float(tail[1:])
    raise ValueError(f"phase {text!r}: a number, pi, -pi, x*pi or pi/x")


def _harmonics(text):
    """Parse 'a1:phi1,a2:phi2' (amplitudes in units of l, phases in rad)."""
    out = []
    for item in text.split(","):
        if not item.strip():
            continue
        amp, _, ph = item.partition(":")
        try:
            pair = (float(amp), _phase(ph or "0"))
            if not all(map(math.isfinite, pair)):
                raise ValueError(f"{item.strip()!r} is not finite")
            out.append(pair)
        except (ValueError, ZeroDivisionError) as exc:
            raise ValueError(
                f"`--error` = {text!r} is not allowed: comma-separated "
                f"amplitude:phase pairs such as '3.45:0,0.26:pi' ({exc})"
            ) from None
    return out


CONFIG_KEYS = ("zeta", "Omega", "F0", "b", "sigma", "stiffness", "error", "preset",
               "preset_overrides")  # fmt: skip


class CLIError(Exception):
    """A command-line mistake: printed as one line, exit code 2."""


def _load_toml(path, known=CONFIG_KEYS):
    import difflib

    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    p = Path(path)
    if not p.exists():
        raise CLIError(f"--config {path}: no such file")
    if p.is_dir():
        raise CLIError(f"--config {path}: is a directory, not a TOML file")
    try:
        with open(p, "rb") as fh:
            cfg = tomllib.load(fh)
    except PermissionError:
        raise CLIError(f"--config {path}: not readable (permission denied)") from None
    except tomllib.TOMLDecodeError as exc:
        raise CLIError(f"--config {path}: not valid TOML ({exc})") from None
    if known is not None:
        for k in cfg:
            if k not in known:
                near = difflib.get_close_matches(k, known, n=1)
                hint = f"; did you mean {near[0]!r}?" if near else ""
                raise CLIError(f"--config {path}: unknown key {k!r} (known: {', '.join(known)}){hint}")
        for k in ("zeta", "Omega", "F0", "b", "sigma"):
            if k in cfg and (isinstance(cfg[k], bool) or not isinstance(cfg[k], (int, float))):
                raise CLIError(f"--config {path}: `{k}` = {cfg[k]!r} must be a number")
    return cfg


def _prepare_out(path):
    """Create the output folder, or say in one line why it cannot be used."""
    import tempfile

    if not str(path).strip():
        raise CLIError("--out '': an empty folder name; give the output folder, e.g. --out results")
    p = Path(path)
    if p.is_symlink() and not p.is_dir():
        raise CLIError(f"--out {path}: a symbolic link to no folder")
    if p.exists() and not p.is_dir():
        raise CLIError(f"--out {path}: exists and is not a folder")
    real = p.resolve()
    if real == Path(real.anchor) or real == Path.home().resolve():
        raise CLIError(f"--out {path}: the root or home folder is never a run folder; give a "
                       "folder of its own, e.g. --out results")  # fmt: skip
    try:
        p.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".gearmbs-write-test.", dir=p)  # a new file, never a link
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise CLIError(f"--out {path}: cannot write there ({exc.strerror or exc})") from None
    return p


#: integer flags and their smallest allowed value
INT_FLAGS = {"periods": 1, "transient": 0, "steps": 4, "num": 1, "workers": 1, "harmonics": 1,
             "nu": 1, "sweep": 0, "steps_per_period": 4}  # fmt: skip
#: float flags that must be finite (and those that must be > 0)
FLOAT_FLAGS = ("zeta", "Omega", "F0", "b", "sigma", "start", "stop", "step", "max_speed",
               "torque")  # fmt: skip
POSITIVE_FLAGS = ("step", "max_speed")


def check_args(args):
    """Refuse nonsense flags before anything runs or any folder is touched (one line, exit 2)."""
    for name, low in INT_FLAGS.items():
        v = getattr(args, name, None)
        if v is not None and v < low:
            raise CLIError(f"--{name.replace('_', '-')} {v}: must be >= {low}")
    for name in FLOAT_FLAGS:
        v = getattr(args, name, None)
        if v is None:
            continue
        if not math.isfinite(v):
            raise CLIError(f"--{name.replace('_', '-')} {v}: must be a finite number")
        if name in POSITIVE_FLAGS and v <= 0:
            raise CLIError(f"--{name.replace('_', '-')} {v}: must be > 0")
    if getattr(args, "error", None) is not None:
        _harmonics(args.error)
    if getattr(args, "preset", None) is not None:
        from gearmbs.presets import PRESETS

        if args.preset not in PRESETS:
            raise CLIError(f"--preset = {args.preset!r} is not allowed: one of {sorted(PRESETS)}")
    if (args.command == "response" or (args.command == "sweep" and args.num > 1)) \
            and args.start == args.stop:  # fmt: skip
        raise CLIError(f"--start and --stop are both {args.stop}: give a range")
    if args.command in ("simulate", "sweep", "response"):
        nbytes, seconds, knob = estimate_run(args)
        guard_resources(f"`{args.command}`", nbytes, seconds, knob)


#: bytes per recorded RK4 step of `simulate`: tau, u, du and the physical t, q, x, force
#: (7 float64), the spectrum's complex FFT (16) and the figure's copies (about 4 more);
#: measured 31 B per step for the arrays alone (8000 periods: 63 MiB)
SIMULATE_BYTES_PER_STEP = 96
#: fixed RK4 steps per second of the numba kernel (measured 3.3e7: 20000 periods of 256
#: steps in 0.156 s on a 2-core machine); only for the time estimate
RK4_STEPS_PER_SECOND = 3e7
#: bytes per section point of a sweep (u and du'), plus 16 float64 summaries per value
SWEEP_BYTES = (16, 16 * 8)
#: bytes per (2H + 1)^2 of the harmonic balance (Jacobians, FFT matrices): measured
#: 189 MiB for H = 400, 49 MiB for H = 200 (310 B per (2H + 1)^2)
HB_BYTES_PER_H2 = 320
#: bytes per sample of `mesh-stiffness` (both methods and the loaded TE): measured
#: 114 MiB for 8192 samples (14.3 KiB each), 0.2 ms each
MESH_BYTES_PER_SAMPLE, MESH_SECONDS_PER_SAMPLE = 16 * 1024, 2e-4
#: longest run started without asking for fewer points (an hour): the numba kernels answer
#: Ctrl-C only between calls, so a longer single integration could not be stopped cleanly
MAX_SECONDS = 3600.0


def machine_memory():
    """``(available, total)`` bytes of RAM (Linux ``/proc/meminfo``; else sysconf)."""
    try:
        info = {}
        with open("/proc/meminfo") as fh:
            for line in fh:
                k, _, v = line.partition(":")
                info[k] = int(v.split()[0]) * 1024
        return info.get("MemAvailable", info["MemFree"]), info["MemTotal"]
    except (OSError, KeyError, ValueError, IndexError):
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
        return total, total


def _size(nbytes):
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if nbytes >= scale:
            return f"{nbytes / scale:.3g} {unit}"
    return f"{nbytes / 1024:.3g} KiB"


def _duration(seconds):
    for unit, scale in (("days", 86400), ("h", 3600), ("min", 60)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds:.3g} s"


def guard_resources(what, nbytes, seconds, knob):
    """Refuse a run whose memory estimate exceeds the machine's free memory, or whose time
    estimate exceeds :data:`MAX_SECONDS`, naming the figures and the flag to turn; say the
    time estimate of a run longer than a minute."""
    avail, total = machine_memory()
    if nbytes > avail:
        raise CLIError(f"{what} needs about {_size(nbytes)} of memory and this machine has "
                       f"{_size(avail)} free ({_size(total)} in all): {knob}")  # fmt: skip
    if seconds is not None and seconds > MAX_SECONDS:
        raise CLIError(f"{what} would take about {_duration(seconds)} (more than "
                       f"{_duration(MAX_SECONDS)}): {knob}")  # fmt: skip
    if seconds is not None and seconds > 60:
        print(f"gearmbs: {what}: about {_duration(seconds)} (estimate), {_size(nbytes)} of memory",
              file=sys.stderr)  # fmt: skip


def estimate_run(args):
    """Memory (bytes) and time (s) of a `simulate` or `sweep` from its flags, before it runs."""
    steps = args.steps
    if args.command == "simulate":
        recorded = args.periods * steps + 1
        classify = max(args.periods, 200) + args.transient  # classify integrates it again
        seconds = (args.transient * steps + recorded + classify * steps) / RK4_STEPS_PER_SECOND
        return (recorded * SIMULATE_BYTES_PER_STEP, seconds,
                "fewer --periods or --transient (or --steps)")  # fmt: skip
    if args.command == "sweep":
        per_value = args.periods * SWEEP_BYTES[0] + SWEEP_BYTES[1]
        seconds = args.num * (args.transient + args.periods) * steps / RK4_STEPS_PER_SECOND
        seconds *= (2 if args.lyapunov else 1) / max(args.workers, 1)
        return args.num * per_value, seconds, "fewer values (--num), --periods or --transient"
    if args.command == "response":
        hb = HB_BYTES_PER_H2 * (2 * args.harmonics + 1) ** 2
        return hb, None, "fewer --harmonics"
    return 0, None, ""


def gearbox_estimate(cfg, args):
    """Memory (bytes) of a gearbox command from the description, before anything is built.

    The assembly holds dense M, K, C, G and the eigen solver's copies (6 matrices of
    n x n float64, n = 6 per node); `campbell` keeps n frequencies and labels per speed;
    `simulate` stores a sample per step of the exudyn sensors (7 columns each for the
    position and velocity of every node) and two n-wide histories.
    """
    nodes = sum(s.elements + 1 for s in cfg.shafts) + len(cfg.gears) + len(cfg.bearings)
    n = 6 * nodes
    nbytes = 6 * 8 * n * n
    knob = "fewer shaft elements (`elements` in the file)"
    if args.action == "campbell":
        nbytes += args.num * n * (8 * 3 + 64)
        knob = "fewer speeds (--num) or " + knob
    elif args.action == "simulate":
        samples = (args.periods + args.transient) * (args.steps_per_period or 256) + 1
        nbytes += samples * 8 * (2 * 7 * nodes + 2 * n)
        knob = "fewer --periods, --transient or --steps-per-period, or " + knob
    elif args.action == "response":
        nbytes += HB_BYTES_PER_H2 * (2 * args.harmonics + 1) ** 2
        knob = "fewer --harmonics, or " + knob
    return nbytes, knob


def _int_option(where, value, low):
    """An integer option of a TOML file: refused (not truncated) unless a whole number >= low."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or value != int(value) or value < low:  # fmt: skip
        raise CLIError(f"{where} = {value!r}: must be a whole number >= {low}")
    return int(value)


def build_params(args):
    """DimensionlessParams (and the physical set, if any) from preset, config and flags."""
    import dataclasses

    import gearmbs as gm

    cfg = _load_toml(args.config) if args.config else {}
    preset = args.preset or cfg.get("preset")
    physical = None
    if preset:
        where = "--preset" if args.preset else f"--config {args.config}: `preset`"
        if not isinstance(preset, str) or preset not in gm.presets.PRESETS:
            raise CLIError(f"{where} = {preset!r} is not allowed: one of "
                           f"{sorted(gm.presets.PRESETS)}")  # fmt: skip
        overrides = cfg.get("preset_overrides", {})
        if not isinstance(overrides, dict):
            raise CLIError(f"--config {args.config}: `preset_overrides` = {overrides!r} must be a "
                           "table of the preset's keys ([preset_overrides] in TOML)")  # fmt: skip
        physical = gm.presets.get(preset, **overrides)
        p = physical.dimensionless()
    else:
        p = gm.DimensionlessParams(
            zeta=0.05,
            Omega=0.85,
            F0=0.5,
            b=5.0,
            stiffness=[(0.2, 0.0)],
            error=[(3.45, 0.0), (0.26, math.pi), (0.45, 0.0)],
        )
    values = {k: cfg[k] for k in ("zeta", "Omega", "F0", "b", "sigma") if k in cfg}
    if "stiffness" in cfg:
        p = dataclasses.replace(p, stiffness=cfg["stiffness"])
    if "error" in cfg:
        p = dataclasses.replace(p, error=cfg["error"])
    values.update({k: getattr(args, k) for k in PARAM_HELP if getattr(args, k) is not None})
    if args.error is not None:
        p = dataclasses.replace(p, error=_harmonics(args.error))
    for k, v in values.items():
        p = p.with_value(k, v)
    if physical is not None and (values or args.error is not None or "stiffness" in cfg):
        physical = None  # the flags changed the dimensionless set: no physical units
    return p, physical


def _add_param_flags(ap):
    g = ap.add_argument_group(
        "parameters (dimensionless, Eq. 13; flags override --config/--preset)"
    )
    g.add_argument(
        "--preset",
        help="physical preset (seed_paper: Tables 1-2 of the paper); its outputs include "
        "physical units unless other parameter flags change the dimensionless set",
    )
    g.add_argument(
        "--config",
        help="TOML file with any of zeta, Omega, F0, b, sigma, "
        "stiffness = [[k_n, phi_n], ...], error = [[e_j, theta_j], ...], "
        "preset = 'seed_paper', [preset_overrides]",
    )
    for k, h in PARAM_HELP.items():
        g.add_argument(f"--{k}", type=float, help=h)
    g.add_argument(
        "--error",
        help="error harmonics e_bj:theta_j in units of l and rad "
        "(Eq. 8, Table 1), e.g. '3.45:0,0.26:pi,0.45:0'",
    )
    r = ap.add_argument_group("integration")
    r.add_argument("--periods", type=int, default=100, help="recorded mesh periods (default 100)")
    r.add_argument(
        "--transient",
        type=int,
        default=300,
        help="discarded mesh periods before recording (default 300)",
    )
    r.add_argument("--steps", type=int, default=256, help="RK4 steps per mesh period (default 256)")
    ap.add_argument(
        "--out", default="gearmbs-output", help="output folder (default gearmbs-output)"
    )


def cmd_simulate(args):
    import matplotlib.pyplot as plt

    import gearmbs as gm
    from gearmbs.analysis import amplitude_spectrum, classify

    p, physical = build_params(args)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    r = gm.simulate(physical or p, periods=args.periods, transient=args.transient,
                    steps_per_period=args.steps, method=args.method)
    c = classify(
        p, transient=args.transient, periods=max(args.periods, 200), steps_per_period=args.steps
    )
    from gearmbs.io import save_csv

    r.to_npz(out / "simulation.npz")  # the data first: an interrupt while drawing keeps it
    spec = amplitude_spectrum(r)
    save_csv(out / "spectrum.csv", {"order": spec.order, "amplitude": spec.amplitude})
    save_csv(out / "history.csv", {"tau": r.tau, "u": r.u, "du": r.du}, header_comment=p.describe())
    fig = r.plot(
        title=__import__("textwrap").fill(p.describe(), 110) + f"\nresponse: {c.kind}"
        + (f" (period {c.period})" if c.period else "")
        + f", largest Lyapunov exponent {c.lyapunov:+.4f}, impacts {c.impact}"
    )
    save_figure(fig, out / "simulation.png")
    plt.close(fig)
    print(
        f"{c.kind}"
        + (f" (period {c.period})" if c.period else "")
        + f"; largest Lyapunov exponent {c.lyapunov:+.4f}; impacts: {c.impact} "
        f"({c.separations} separations, {c.backside_impacts} back-flank)"
    )
    print(f"wrote {out}/simulation.png, simulation.npz, history.csv, spectrum.csv")
    return 0


def cmd_sweep(args):
    import numpy as np

    from gearmbs.analysis import bifurcation
    from gearmbs.plotting import plot_frequency_response

    p, _ = build_params(args)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    values = np.linspace(args.start, args.stop, args.num)
    executor = None
    if args.workers > 1:
        if args.direction != "independent":
            print(
                "--workers needs --direction independent (continuation is sequential)",
                file=sys.stderr,
            )
            return 2
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        # fork after numba's worker threads have started is unsafe: spawn fresh workers
        executor = ProcessPoolExecutor(
            args.workers, mp_context=multiprocessing.get_context("spawn")
        )
    from gearmbs.analysis.bifurcation import Bifurcation, SweepInterrupted

    stem = f"sweep_{args.param}_{args.direction}"
    resume = None
    if args.resume:
        path = out / f"{stem}.npz"
        if not path.exists():
            raise CLIError(f"--resume: no {path} to continue (run the sweep without --resume)")
        resume = Bifurcation.from_npz(path)
        if not resume.partial:
            print(f"{path} is complete ({len(resume.values)} values); nothing to resume")
            return 0
        print(f"resuming {path}: {len(resume.values)} of {len(resume.planned)} values done")
    try:
        b = bifurcation(
            p,
            args.param,
            values,
            direction=args.direction,
            periods=args.periods,
            transient=args.transient,
            steps_per_period=args.steps,
            progress=True,
            tangent=args.lyapunov,
            executor=executor,
            resume=resume,
        )
    except SweepInterrupted as exc:
        ctrl_c = isinstance(exc.cause, KeyboardInterrupt)
        with signals_deferred():  # a second Ctrl-C must not cut the partial files short
            where = _save_partial_sweep(exc.partial, out, stem)
        part = exc.partial
        why = "interrupted" if ctrl_c else f"stopped by {type(exc.cause).__name__}: {exc.cause}"
        print(f"gearmbs: sweep {why} after {len(part.values)} of {len(part.planned)} values; "
              f"{where}", file=sys.stderr)  # fmt: skip
        return interrupt_exit_code() if ctrl_c else 1
    finally:
        if executor is not None:
            executor.shutdown(wait=False, cancel_futures=True)
    b.to_npz(out / f"{stem}.npz")  # the data first: an interrupt while drawing keeps it
    b.to_csv(out / f"{stem}.csv")
    save_figure(b.plot(), out / f"{stem}_bifurcation.png")
    save_figure(plot_frequency_response([b], [args.direction], measure="rms"),
                out / f"{stem}_rms.png")  # fmt: skip
    print(f"wrote {out}/{stem}_bifurcation.png, {stem}_rms.png, {stem}.npz, {stem}.csv")
    return 0


def _save_partial_sweep(part, out, stem):
    """Save an interrupted sweep's values (marked partial); returns what was done, in words.

    Nothing is saved when no value was finished, and a complete earlier result of the same
    sweep in `out` is never replaced by a partial one.
    """
    from gearmbs.analysis.bifurcation import Bifurcation
    from gearmbs.io import regular_file_in

    path = out / f"{stem}.npz"
    if len(part.values) == 0:
        return "no value was finished, nothing saved"
    if regular_file_in(out, path.name) is not None:
        try:
            earlier = Bifurcation.from_npz(path)
        except Exception:  # unreadable: the partial replaces it
            earlier = None
        if earlier is not None and not earlier.partial and len(earlier.values) > len(part.values):
            return (f"the complete results of the earlier run in {path} are kept (the partial "
                    "one of this run is not saved)")  # fmt: skip
    part.to_npz(path)
    part.to_csv(out / f"{stem}.csv")
    return (f"partial results in {path} and .csv (marked partial); continue with --resume")


def cmd_response(args):
    import numpy as np

    import gearmbs as gm
    from gearmbs.periodic import BranchInterrupted, HBStartError

    p, _ = build_params(args)
    out = Path(args.out)
    if args.method != "hb":
        raise CLIError("--method: only 'hb' (harmonic balance) is available; time-domain "
                       "sweeps are `gearmbs sweep`")  # fmt: skip
    p = p.with_value(args.param, args.start)
    stem = f"response_{args.param}_hb"
    try:
        br = gm.frequency_response_hb(p, args.param, args.start, args.stop,
                                      harmonics=args.harmonics, nu=args.nu,
                                      step=args.step, progress=True)  # fmt: skip
    except HBStartError as exc:
        raise CLIError(f"--start {args.start:g}: {exc}") from None
    except BranchInterrupted as exc:
        return _save_partial_branch(exc.partial, out, stem)
    sweeps = []
    if args.sweep:
        values = np.linspace(args.start, args.stop, args.sweep)
        for d, v in (("up", values), ("down", values[::-1])):
            sweeps.append(gm.frequency_response(p, v, name=args.param, direction=d,
                                                periods=args.periods, transient=args.transient,
                                                steps_per_period=args.steps))  # fmt: skip
    br.to_csv(out / f"{stem}.csv")
    br.to_npz(out / f"{stem}.npz")
    fig, _ = br.plot(sweep=sweeps or None)
    save_figure(fig, out / f"{stem}.png")
    print(f"{len(br.values)} orbits in {br.wall_time:.2f} s; "
          f"{int(np.sum(~br.stable))} unstable; the branch ended: {br.stop_reason}")  # fmt: skip
    for sp in br.special:
        print(f"  {sp.kind} at {args.param} = {sp.value:.6g} (peak-to-peak {sp.amplitude:.4g})")
    print(f"wrote {out}/{stem}.png, {stem}.csv, {stem}.npz")
    return 0


def _save_partial_branch(br, out, stem):
    """Ctrl-C during a branch: its points so far to `stem`.csv/.npz (the header says
    where it stopped), exit code 130."""
    br.to_csv(out / f"{stem}.csv")
    br.to_npz(out / f"{stem}.npz")
    print(f"gearmbs: {br.stop_reason}; the {len(br.values)} orbits so far are in "
          f"{out}/{stem}.csv and .npz (partial)", file=sys.stderr)
    return 130


def cmd_validate(args):
    from gearmbs.crosscheck import run_suite

    results = run_suite(args.out, quick=args.quick)
    print(f"report: {args.out}/report.md")
    return 0 if all(r.passed for r in results) else 1


def cmd_reproduce(args):
    from gearmbs.reproduce import claims_markdown, run

    claims = run(args.figure, args.out)
    if claims:
        print(claims_markdown(claims))
        print(
            f"{sum(c.reproduced for c in claims)} of {len(claims)} claims reproduced; "
            f"figures, data and claims.md in {args.out}/"
        )
    return 0


def _rpm_range(text):
    """``A:B`` (or ``A:B:N``, N ignored) -> first and last speed in rpm, both > 0."""
    try:
        a, b = (float(x) for x in text.split(":")[:2])
    except ValueError:
        raise CLIError(f"--rpm {text!r}: give first:last in rpm, e.g. 500:6000") from None
    if not (a > 0 and b > 0 and a != b):
        raise CLIError(f"--rpm {text!r}: need two different speeds > 0 (last < first: coast-down)")
    return a, b


def _rpm_grid(text):
    """``A:B:N`` -> N input speeds from A to B rpm."""
    import numpy as np

    try:
        a, b, n = text.split(":")
        a, b, n = float(a), float(b), int(n)
    except ValueError:
        raise CLIError(f"--rpm {text!r}: give first:last:count in rpm, e.g. 500:6000:56") from None
    if not (0 < a < b and n >= 2):
        raise CLIError(f"--rpm {text!r}: need 0 < first < last and count >= 2")
    return np.linspace(a, b, n)


def _gearbox_report(out, config_name, description, sections):
    """``report.md``: the description, the derived values, each table and figure of the run."""
    lines = [f"# gearmbs gearbox run: {config_name}", "",
             "## Description (values from geometry or defaults marked)", "", "```",
             description, "```", ""]  # fmt: skip
    for title, table, figures in sections:
        lines += [f"## {title}", ""]
        if table:
            lines += ["```", table, "```", ""]
        lines += [f"![{f}]({f})" for f in figures] + [""]
    files = sorted(p.name for p in out.iterdir() if p.suffix in (".csv", ".npz", ".txt"))
    lines += ["## Files", ""] + [f"- [{f}]({f})" for f in files]
    from gearmbs.io import save_text

    save_text(out / "report.md", "\n".join(lines) + "\n")


def cmd_gearbox(args):
    import numpy as np

    import gearmbs as gm
    from gearmbs.analysis.critical_speeds import (critical_speeds, default_orders,
                                                  energy_shares, mode_label)
    from gearmbs.gearbox.assembly import assemble, campbell
    from gearmbs.gearbox import GearboxConfig
    from gearmbs.io import save_csv, save_text
    from gearmbs.plotting import plot_campbell

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = GearboxConfig.from_toml(args.config)
    if cfg.planetary:
        from gearmbs.stage_cli import stage_command

        return stage_command(cfg, args.action, out, args.periods, args.transient,
                             args.steps_per_period, args.max_speed, args.num)  # fmt: skip
    description = cfg.describe()
    save_text(out / "description.txt", description + "\n")
    print(description)
    print()
    sections = []
    rpm_per = 60 / (2 * math.pi)
    nbytes, knob = gearbox_estimate(cfg, args)
    guard_resources(f"`gearbox {args.action}`", nbytes, None, knob)
    if args.action == "modes":
        a = assemble(cfg)
        md = gm.gearbox.assembly.modes(a)
        labels, mesh_share = [], []
        for j in range(md.omega.size):
            _, parts, mesh = energy_shares(a, md.shapes[:, j])
            labels.append(mode_label(md.kind[j], parts, mesh))
            mesh_share.append(max(mesh.values(), default=0.0))
        n = md.omega.size if args.all else min(args.show, md.omega.size)
        rows = [f"{'mode':>4s} {'f (Hz)':>11s} {'omega (rad/s)':>13s}  mode shape (kinetic-energy "
                "shares; mesh strain share)"]  # fmt: skip
        rows += [f"{j + 1:4d} {md.frequency_hz[j]:11.3f} {md.omega[j]:13.1f}  {labels[j]}"
                 for j in range(md.omega.size)]  # fmt: skip
        save_text(out / "modes.txt", "\n".join(rows) + "\n")  # every mode
        rows = rows[:n + 1]
        if n < md.omega.size:
            rows.append(f"... {md.omega.size - n} more modes up to {md.frequency_hz[-1]:.6g} Hz "
                        "(--all prints them; all are in modes.txt and modes.csv)")  # fmt: skip
        table = "\n".join(rows)
        save_csv(out / "modes.csv", {"mode": np.arange(1, md.omega.size + 1),
                                     "f_hz": md.frequency_hz, "omega_rad_s": md.omega,
                                     "kinetic_lateral": md.fractions[:, 0],
                                     "kinetic_axial": md.fractions[:, 1],
                                     "kinetic_torsional": md.fractions[:, 2],
                                     "strain_mesh": np.array(mesh_share)},
                 "kinds: " + " ".join(md.kind) + " (shares are fractions of 1: kinetic energy "
                 "per coordinate group, strain energy in the meshes)")  # fmt: skip
        print(table)
        sections.append(("Natural modes (at rest)", table, []))
    elif args.action == "campbell":
        w_in = cfg.operation.input_speed
        if args.max_rpm is not None:
            top = args.max_rpm / rpm_per
        elif args.max_speed is not None:
            top = args.max_speed
        elif w_in > 0:
            top = 2.5 * w_in
        else:
            raise CLIError("gearbox campbell: give --max-rpm (or operation.input_speed_rpm)")
        speeds = np.linspace(0.0, top, args.num)
        a = assemble(cfg)
        cb = campbell(a, speeds)
        orders = default_orders(cfg)
        cs = critical_speeds(a, speeds, orders=orders, campbell_data=cb)
        from gearmbs.analysis.critical_speeds import mode_labels

        labels = mode_labels(a, min(12, cb.frequencies.shape[1]))
        cols = {"speed_rpm": speeds * rpm_per, "speed_rad_s": speeds,
                "speed_hz": speeds / (2 * np.pi)}  # fmt: skip
        for j in range(cb.frequencies.shape[1]):
            cols[f"mode{j + 1}_hz"] = cb.frequencies[:, j] / (2 * np.pi)
        save_csv(out / "campbell.csv", cols, "natural frequencies in Hz against input speed; "
                 "whirl per mode at the top speed: " + " ".join(cb.whirl[-1]))  # fmt: skip
        cs.to_csv(out / "critical_speeds.csv")
        fig, _ = plot_campbell(cb, orders=orders, labels=labels, critical=cs,
                               title=f"Campbell diagram of {Path(args.config).name} "
                               "(solid: forward, dashed: backward whirl; o: critical speeds)")  # fmt: skip
        save_figure(fig, out / "campbell.png")
        table = cs.table()
        print("critical speeds (input speed where an excitation order meets a natural frequency):")
        print(cs.table(max_rows=None if args.all else args.show))
        print(f"campbell.png, campbell.csv and critical_speeds.csv in {out}/")
        sections.append(("Campbell diagram and critical speeds", table, ["campbell.png"]))
    elif args.action == "sweep":
        from gearmbs.analysis.dynamic_factor import iso_kv_for_mesh, linear_mesh_config, speed_sweep
        from gearmbs.plotting import plot_speed_sweep

        if args.rpm is None:
            raise CLIError("gearbox sweep: give --rpm first:last:count (input speeds in rpm)")
        rpm = _rpm_grid(args.rpm)
        kw = dict(periods=args.periods, transient=args.transient,
                  steps_per_period=args.steps_per_period)  # fmt: skip
        nl = speed_sweep(cfg, rpm, label="nonlinear", **kw)
        lin = speed_sweep(linear_mesh_config(cfg), rpm, label="linear mesh", **kw)
        try:
            iso = iso_kv_for_mesh(cfg, rpm)
        except gm.GearParameterError as exc:
            iso = None
            print(f"note: no ISO 6336-1 K_v ({exc})")
        cols = {"speed_rpm": rpm, "speed_rad_s": rpm / rpm_per, "speed_hz": rpm / 60,
                "mesh_frequency_hz": nl.mesh_frequency_hz}  # fmt: skip
        cols.update(nl.columns())
        cols.update(lin.columns("_linear"))
        if iso is not None:
            cols.update({"iso_resonance_ratio_N": iso.N, "iso_Kv": iso.Kv})
        save_csv(out / "sweep.csv", cols, f"{Path(args.config).name}: standalone solver, "
                 f"{args.transient} + {args.periods} mesh periods per speed; static mesh "
                 f"force {nl.static_force:.6g} N"
                 + (f"; ISO n_E1 = {iso.details['n_E1_input_rpm']:.6g} input rpm, N_S = "
                    f"{iso.N_S:.4g}" if iso is not None else ""))  # fmt: skip
        fig, _ = plot_speed_sweep([nl, lin], iso=iso,
                                  title=f"{Path(args.config).name}: response across speed")  # fmt: skip
        save_figure(fig, out / "sweep.png")
        rows = [f"{'speed (rpm)':>11s} {'mesh (Hz)':>10s} {'DTE p-p (um)':>12s} "
                f"{'DTE rms (um)':>12s} {'K_dyn':>7s} {'K_dyn lin':>9s} "
                f"{'ISO K_v':>7s} {'contact loss':>12s}"]  # fmt: skip
        for i in range(rpm.size):
            kv = f"{iso.Kv[i]:7.3f}" if iso is not None else f"{'-':>7s}"
            rows.append(f"{rpm[i]:11.1f} {nl.mesh_frequency_hz[i]:10.1f} {nl.dte_ptp[i] * 1e6:12.4g} "
                        f"{nl.dte_rms[i] * 1e6:12.4g} {nl.dynamic_factor[i]:7.3f} "
                        f"{lin.dynamic_factor[i]:9.3f} {kv} {100 * nl.contact_loss[i]:11.1f}%")  # fmt: skip
        table = "\n".join(rows)
        print(table)
        k = int(np.argmax(nl.dynamic_factor))
        print(f"largest dynamic factor {nl.dynamic_factor[k]:.4g} at {rpm[k]:.6g} rpm "
              f"(mesh {nl.mesh_frequency_hz[k]:.6g} Hz); sweep.png and sweep.csv in {out}/")  # fmt: skip
        sections.append(("Speed sweep (nonlinear and linear mesh, ISO 6336-1 K_v)", table,
                         ["sweep.png"]))  # fmt: skip
    elif args.action == "runup":
        from gearmbs.gearbox.runup import run_up

        if args.rpm is None:
            raise CLIError("gearbox runup: give --rpm first:last (rpm; last < first for a coast-down)")
        a0, a1 = _rpm_range(args.rpm)
        run = run_up(cfg, a0, a1, args.duration, steps_per_period=args.steps_per_period or 32)
        wf = run.waterfall()
        a = assemble(cfg)
        lo, hi = sorted((a0, a1))
        cs = critical_speeds(a, np.linspace(0.0, hi / rpm_per, 41), orders=default_orders(cfg))
        crit = [r.rpm for r in cs if lo <= r.rpm <= hi]
        orders = default_orders(cfg)
        mesh_factor = [f for lab, f in orders if lab.startswith("mesh")][0]
        cols = {"speed_rpm": wf.rpm, "speed_rad_s": wf.rpm / rpm_per,
                "mesh_frequency_hz": mesh_factor * wf.rpm / 60}  # fmt: skip
        for q in wf.amplitude:
            cols[f"mesh_order_{q.replace(' ', '_')}_{wf.units[q]}"] = wf.order(mesh_factor, q)
        save_csv(out / "runup_orders.csv", cols, f"{run.direction}: amplitude of the mesh order "
                 f"(order tracking, windows of {wf.meta['window']} samples = "
                 f"{wf.resolution_rpm:.4g} rpm)")  # fmt: skip
        from gearmbs.io import save_npz

        save_npz(out / "waterfall.npz", {"speed_rpm": wf.rpm, "frequency_hz": wf.frequency_hz,
                                         **{f"amplitude_{q.replace(' ', '_')}": v
                                            for q, v in wf.amplitude.items()}},
                 units=wf.units, direction=run.direction, window=wf.meta["window"])  # fmt: skip
        figs = []
        names = ["dte", "mesh_force"] + [q for q in wf.amplitude if q.startswith("bearing")][:1]
        for q in names:
            fname = "waterfall_" + q.replace(" ", "_") + ".png"
            fig, _ = wf.plot(q, orders=orders, critical=crit,
                             title=f"{run.direction} {a0:g} to {a1:g} rpm in {args.duration:g} s: "
                             f"{q}")  # fmt: skip
            save_figure(fig, out / fname)
            figs.append(fname)
        trk = cols["mesh_order_dte_um"]
        k = int(np.nanargmax(trk))
        table = (f"{run.direction} {a0:g} -> {a1:g} rpm in {args.duration:g} s "
                 f"({run.t.size} samples, {run.wall_time:.1f} s of integration); mesh-order DTE "
                 f"peak {trk[k]:.4g} um at {wf.rpm[k]:.6g} rpm (window resolution "
                 f"{wf.resolution_rpm:.4g} rpm)\ncritical speeds in the range:\n"
                 + "\n".join(cs.table().splitlines()[:1] + [ln for r, ln in zip(cs, cs.table().splitlines()[1:])
                                                            if lo <= r.rpm <= hi]))  # fmt: skip
        print(table)
        print(f"{', '.join(figs)}, runup_orders.csv and waterfall.npz in {out}/")
        sections.append(("Run-up: waterfall and order tracks", table, figs))
    elif args.action == "response":
        if args.start is None or args.stop is None:
            raise CLIError("gearbox response: give --start and --stop (mesh frequency ratio Omega)")
        from gearmbs.periodic import BranchInterrupted

        try:
            br = gm.frequency_response_hb(cfg, "Omega", args.start, args.stop,
                                          harmonics=args.harmonics, progress=True)  # fmt: skip
        except BranchInterrupted as exc:
            return _save_partial_branch(exc.partial, out, "response")
        except RuntimeError as exc:  # no orbit to start from
            raise CLIError(f"gearbox response --start {args.start:g}: {exc}") from None
        br.to_csv(out / "response.csv")
        fig, _ = br.plot(title=f"{Path(args.config).name}: periodic orbits by harmonic balance")
        save_figure(fig, out / "response.png")
        print(f"{len(br.values)} orbits in {br.wall_time:.2f} s (input speed "
              f"{br.input_speed.min():.5g} to {br.input_speed.max():.5g} rad/s = "
              f"{br.input_speed.min() * rpm_per:.5g} to {br.input_speed.max() * rpm_per:.5g} rpm), "
              f"{int(np.sum(~br.stable))} unstable; the branch ended: {br.stop_reason}")  # fmt: skip
        if br.params.phase_approximation:
            print(f"  approximation: {br.params.phase_approximation}")
        for sp in br.special:
            print(f"  {sp.kind} at Omega = {sp.value:.6g}")
        print(f"response.png and response.csv in {out}/")
        sections.append(("Harmonic-balance branch", None, ["response.png"]))
    else:
        m = gm.mbs.GearboxModel(cfg)
        res = m.simulate(periods=args.periods, transient=args.transient,
                         steps_per_period=args.steps_per_period or 256)  # fmt: skip
        res.to_npz(out / "gearbox.npz")
        fig, _ = res.plot()
        save_figure(fig, out / "gearbox.png")
        d = np.atleast_2d(res.delta)
        rows = []
        for mesh, row in zip(cfg.meshes, d):
            rows.append(f"{mesh.name}: DTE mean {row.mean() * 1e6:.4g} um (it includes the static "
                        f"deflection {cfg.static_mesh_force(mesh) / mesh.stiffness * 1e6:.4g} um), "
                        f"peak-to-peak {np.ptp(row) * 1e6:.4g} um")  # fmt: skip
        print("\n".join(rows))
        print(f"gearbox.npz and gearbox.png in {out}/ ({res.wall_time:.2f} s in exudyn)")
        sections.append(("Time simulation (exudyn)", "\n".join(rows), ["gearbox.png"]))
    if args.report:
        _gearbox_report(out, Path(args.config).name, description, sections)
        print(f"report.md in {out}/")
    return 0


def cmd_mesh_stiffness(args):
    import json

    from gearmbs import geometry
    from gearmbs.io import atomic_path

    cfg = _load_toml(args.config, known=None)
    pair, opts = geometry.pair_from_dict(cfg)
    torque = args.torque if args.torque is not None else opts.get("torque", 0.0)
    method = args.method or opts.get("method", "both")
    samples = _int_option(f"--config {args.config}: `samples`", opts.get("samples", 256), 16)
    nh = _int_option(f"--config {args.config}: `harmonics`", opts.get("harmonics", 10), 1)
    guard_resources("`mesh-stiffness`", samples * MESH_BYTES_PER_SAMPLE,
                    samples * MESH_SECONDS_PER_SAMPLE, "fewer `samples` in the file")  # fmt: skip
    methods = ["potential-energy", "iso6336"] if method == "both" else [method]
    out = Path(args.out)
    results = [pair.mesh_stiffness(m, torque=torque or None, samples=samples, harmonics=nh)
               for m in methods]  # fmt: skip
    print(f"{pair!r}")
    print(f"contact ratio {pair.contact_ratio:.4f}, working pressure angle "
          f"{math.degrees(pair.working_pressure_angle):.4f} deg, centre distance "
          f"{pair.centre_distance * 1e3:.4f} mm, normal backlash {pair.backlash * 1e6:.3g} um")  # fmt: skip
    summary = {"pair": repr(pair), "contact_ratio": pair.contact_ratio,
               "working_pressure_angle_deg": math.degrees(pair.working_pressure_angle),
               "centre_distance": pair.centre_distance, "backlash": pair.backlash,
               "torque": torque, "stiffness": {}}  # fmt: skip
    for ms in results:
        stem = f"mesh_stiffness_{ms.method}"
        ms.to_csv(out / f"{stem}.csv")
        summary["stiffness"][ms.method] = ms.to_dict()
        print(f"{ms.method}: mean {ms.mean:.5g} N/m ({ms.mean / pair.g1.face_width / 1e9:.4g} "
              f"N/(mm um)), min {ms.min:.5g}, max {ms.max:.5g}, sigma = k1/km {ms.fluctuation:.4f}")  # fmt: skip
        for n in ms.notes:
            print(f"  note: {n}")
    te = pair.transmission_error(torque, samples=samples)
    te.to_csv(out / "transmission_error.csv")
    summary["transmission_error"] = {"mean": te.mean, "peak_to_peak": te.peak_to_peak,
                                     "harmonics": [list(h) for h in te.harmonics(nh)]}  # fmt: skip
    print(f"loaded static TE at {torque:g} N m: mean {te.mean * 1e6:.4g} um, "
          f"peak-to-peak {te.peak_to_peak * 1e6:.4g} um")  # fmt: skip
    with atomic_path(out / "mesh_stiffness.json") as tmp:  # the data before the figures
        tmp.write_text(json.dumps(summary, indent=2, default=float))
    fig, _ = results[0].plot() if len(results) == 1 else __import__(
        "gearmbs.plotting", fromlist=["x"]).plot_mesh_stiffness(results)  # fmt: skip
    save_figure(fig, out / "mesh_stiffness.png")
    fig, _ = te.plot()
    save_figure(fig, out / "transmission_error.png")
    print(f"mesh_stiffness.png, transmission_error.png, CSV and mesh_stiffness.json in {out}/")
    return 0


def make_parser():
    ap = argparse.ArgumentParser(
        prog="gearmbs",
        description="Nonlinear dynamics of a spur gear pair with time-varying "
        "mesh stiffness, backlash and transmission error (dimensionless Eq. 13 of the seed "
        "article; exudyn multibody model).",
    )
    sub = ap.add_subparsers(dest="command", required=True)
    s = sub.add_parser("simulate", help="time history, spectrum, phase portrait, Poincare section")
    _add_param_flags(s)
    s.add_argument(
        "--method",
        choices=["rk4", "adaptive"],
        default="rk4",
        help="fixed-step RK4 (paper's method) or the adaptive event-locating reference",
    )
    s.set_defaults(func=cmd_simulate)
    w = sub.add_parser("sweep", help="bifurcation diagram and frequency response")
    _add_param_flags(w)
    w.add_argument(
        "--param",
        default="Omega",
        help="swept parameter: Omega, sigma, b, e_1, zeta, F0, k_<n>, e_<j>",
    )
    w.add_argument("--start", type=float, default=0.5)
    w.add_argument("--stop", type=float, default=3.5)
    w.add_argument("--num", type=int, default=200, help="number of values")
    w.add_argument(
        "--direction",
        choices=["up", "down", "independent"],
        default="up",
        help="continue the state upward / downward, or start each value afresh",
    )
    w.add_argument("--lyapunov", action="store_true", help="also the largest Lyapunov exponent")
    w.add_argument("--resume", action="store_true",
                   help="continue an interrupted up/down sweep from its partial .npz in --out")  # fmt: skip
    w.add_argument(
        "--workers", type=int, default=1, help="processes (with --direction independent)"
    )
    w.set_defaults(func=cmd_sweep)
    h = sub.add_parser("response", help="periodic orbits by harmonic balance with continuation "
                       "and Floquet stability (folds, period doubling, contact loss)")  # fmt: skip
    _add_param_flags(h)
    h.add_argument("--param", default="Omega", help="continuation parameter (as for sweep)")
    h.add_argument("--start", type=float, default=0.5)
    h.add_argument("--stop", type=float, default=1.5)
    h.add_argument("--method", default="hb", help="hb (harmonic balance)")
    h.add_argument("--harmonics", type=int, default=15, help="harmonics H (default 15)")
    h.add_argument("--nu", type=int, default=1, help="period in mesh periods (subharmonic)")
    h.add_argument("--step", type=float, default=0.01, help="initial arc-length step")
    h.add_argument("--sweep", type=int, default=0,
                   help="also up and down time-domain sweeps with this many values, overlaid")  # fmt: skip
    h.set_defaults(func=cmd_response)
    v = sub.add_parser("validate", help="exudyn model against the SDOF solver: report and plots")
    v.add_argument("--out", default="gearmbs-validation", help="report folder")
    v.add_argument("--quick", action="store_true", help="shorter runs")
    v.set_defaults(func=cmd_validate)
    r = sub.add_parser("reproduce", help="the paper's Figs. 4-7 and bifurcation diagrams")
    r.add_argument(
        "figure", nargs="+", choices=["fig4", "fig5", "fig6", "fig7", "bifurcation", "all"]
    )
    r.add_argument("--out", default="gearmbs-output", help="output folder (default gearmbs-output)")
    r.set_defaults(func=cmd_reproduce)
    g = sub.add_parser("gearbox", help="geared rotor-bearing system from a TOML description "
                       "(shafts, gears, bearings, meshes): modes, Campbell diagram, simulation")  # fmt: skip
    g.add_argument("config", help="TOML file (see examples/gearbox_two_shafts.toml)")
    g.add_argument("action", choices=["modes", "campbell", "simulate", "sweep", "runup", "response"])
    g.add_argument("--out", default="gearmbs-gearbox", help="output folder (default %(default)s)")
    g.add_argument("--periods", type=int, default=50,
                   help="simulate, sweep: recorded mesh periods (default %(default)s)")  # fmt: skip
    g.add_argument("--transient", type=int, default=50,
                   help="simulate, sweep: discarded mesh periods (default %(default)s)")  # fmt: skip
    g.add_argument("--steps-per-period", type=int, default=None, dest="steps_per_period",
                   help="simulate, sweep: RK4 steps per period of the first mesh (default: "
                   "256 for simulate; for sweep what the stiffest mode needs, at least 64)")  # fmt: skip
    g.add_argument("--rpm", default=None,
                   help="sweep: input speeds first:last:count in rpm, e.g. 500:6000:56; "
                   "runup: first:last (a coast-down when last < first)")  # fmt: skip
    g.add_argument("--duration", type=float, default=1.0,
                   help="runup: ramp time in s (default %(default)s)")  # fmt: skip
    g.add_argument("--max-speed", type=float, default=None, dest="max_speed",
                   help="campbell: top input speed (rad/s), default 2.5x the nominal")  # fmt: skip
    g.add_argument("--max-rpm", type=float, default=None, dest="max_rpm",
                   help="campbell: top input speed in rpm (instead of --max-speed)")  # fmt: skip
    g.add_argument("--num", type=int, default=41,
                   help="campbell: number of speeds (default %(default)s)")  # fmt: skip
    g.add_argument("--show", type=int, default=12,
                   help="modes, campbell: rows printed (default %(default)s)")  # fmt: skip
    g.add_argument("--all", action="store_true",
                   help="modes, campbell: print every mode / critical speed")  # fmt: skip
    g.add_argument("--report", action="store_true",
                   help="also write report.md (description, tables, figures) in --out")  # fmt: skip
    g.add_argument("--start", type=float, default=None,
                   help="response: first mesh frequency ratio Omega (harmonic balance)")  # fmt: skip
    g.add_argument("--stop", type=float, default=None, help="response: last Omega")
    g.add_argument("--harmonics", type=int, default=15, help="response: harmonics H")
    g.set_defaults(func=cmd_gearbox)
    k = sub.add_parser("mesh-stiffness", help="mesh stiffness and loaded transmission error from "
                       "gear geometry (ISO 6336-1 Method B, potential energy)")  # fmt: skip
    k.add_argument("config", help="TOML file with [gear1] and [gear2] (see examples/gear_pair.toml)")
    k.add_argument("--method", choices=["potential-energy", "iso6336", "both"], default=None,
                   help="default: the file's `method`, else both")  # fmt: skip
    k.add_argument("--torque", type=float, default=None, help="N m on gear 1 (default the file's)")
    k.add_argument("--out", default="gearmbs-mesh", help="output folder")
    k.set_defaults(func=cmd_mesh_stiffness)
    for sp in sub.choices.values():
        sp.add_argument("--overwrite", action="store_true",
                        help="remove the files another run's manifest lists in --out before "
                        "writing (by default refused; files no manifest lists are never "
                        "removed)")  # fmt: skip
    return ap


def _run_signature(argv):
    """The command a folder's files come from (flags that only steer the run left out)."""
    skip = {"--overwrite", "--resume"}
    return "gearmbs " + " ".join(a for a in argv if a not in skip)


def _claim_out(out, signature, overwrite):
    """Refuse an output folder holding another run's files, unless `overwrite`.

    Another run: a manifest with a different command, or files without a manifest. With
    `overwrite` the files the previous run's manifest lists are removed first (regular
    files inside the folder only), so two runs' files never mix; files no manifest lists
    are never removed: such a folder is refused even with `overwrite`. Returns the
    previous manifest of the same command (its files are carried over), else None.
    """
    from gearmbs.io import ManifestError, load_manifest, remove_run_files, run_files

    files = run_files(out)
    try:
        prev = load_manifest(out)
    except ManifestError as exc:
        if not files:
            return None  # only a broken manifest: this run's replaces it
        raise CLIError(f"--out {out}: {exc} gearmbs removes nothing on its word; choose "
                       "another folder") from None  # fmt: skip
    if prev is not None and prev.get("command") == signature:
        return prev  # the same run again (or resumed): it rewrites its own files
    if not files:
        return None
    listed = set(prev.get("files", {})) if prev is not None else set()
    unlisted = [f.name for f in files if f.name not in listed]
    what = (f"the files of another run (`{prev.get('command')}`, {prev.get('status')})"
            if prev is not None else f"{len(files)} files without a gearmbs manifest")  # fmt: skip
    if not overwrite:
        raise CLIError(f"--out {out}: holds {what}; choose another folder or pass --overwrite")
    if unlisted:
        shown = ", ".join(unlisted[:5]) + (", ..." if len(unlisted) > 5 else "")
        raise CLIError(f"--out {out}: --overwrite removes only the files a gearmbs manifest "
                       f"lists, and {len(unlisted)} files here are not listed ({shown}); move "
                       "them or choose another folder (nothing was removed)")  # fmt: skip
    remove_run_files(out, prev)
    return None


def _check_resume(out, args, prev, signature):
    """Before anything in `out` is touched: refuse a ``--resume`` that cannot work."""
    from gearmbs.analysis.bifurcation import Bifurcation
    from gearmbs.io import regular_file_in

    if prev is None or prev.get("command") != signature:
        held = "no gearmbs run" if prev is None else f"the run `{prev.get('command')}`"
        raise CLIError(f"--resume: {out} holds {held}, not `{signature}`; resume with the flags "
                       "of the interrupted run (nothing was removed)")  # fmt: skip
    name = f"sweep_{args.param}_{args.direction}.npz"
    if regular_file_in(out, name) is None:
        raise CLIError(f"--resume: no {out / name} to continue (run the sweep without --resume)")
    try:
        Bifurcation.from_npz(out / name)
    except Exception as exc:  # any unreadable file: say so in one line, remove nothing
        raise CLIError(f"--resume: {out / name} is not a readable gearmbs sweep "
                       f"({type(exc).__name__}: {exc}); nothing was removed") from None  # fmt: skip


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that every interrupt path saves what was computed."""


#: the signals (SIGINT, SIGTERM) received during the current command
_SIGNALLED = []


def _on_signal(signum, frame):
    _SIGNALLED.append(signum)
    raise Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def interrupt_exit_code():
    """130 after Ctrl-C, 143 after SIGTERM (128 + the signal number, as shells report)."""
    return 128 + signal.SIGTERM if signal.SIGTERM in _SIGNALLED else 130


def _set_handlers(handler):
    """Set `handler` for SIGINT and SIGTERM; returns the previous ones ({} off the main thread)."""
    prev = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            prev[sig] = signal.signal(sig, handler)
        except ValueError:  # not the main thread: signals stay as they are
            break
    return prev


def _restore_handlers(prev):
    for sig, h in prev.items():
        signal.signal(sig, h)


@contextmanager
def signals_deferred():
    """Hold off Ctrl-C and SIGTERM (recorded, not raised) while results are being saved.

    A second Ctrl-C while the partial results or the manifest are written would otherwise
    leave them half done; the run ends as interrupted right after.
    """
    prev = _set_handlers(lambda signum, frame: _SIGNALLED.append(signum))
    try:
        yield
    finally:
        _restore_handlers(prev)


def main(argv=None):
    import gearmbs as gm
    from gearmbs.io import RunFolder

    argv = list(sys.argv[1:] if argv is None else argv)
    args = make_parser().parse_args(argv)
    run, claimed, status = None, False, "failed"
    signature = _run_signature(argv)
    _SIGNALLED.clear()
    handlers = _set_handlers(_on_signal)

    def interrupted():
        nonlocal status
        status = "interrupted"
        print("gearmbs: interrupted" + (" (SIGTERM)" if signal.SIGTERM in _SIGNALLED else ""),
              file=sys.stderr)  # fmt: skip
        return interrupt_exit_code()

    try:
        check_args(args)
        if hasattr(args, "out"):
            folder = _prepare_out(args.out)
            run = RunFolder(folder, signature).lock()
            prev = _claim_out(folder, signature, getattr(args, "overwrite", False)) \
                if not getattr(args, "resume", False) else None  # fmt: skip
            if getattr(args, "resume", False):
                from gearmbs.io import load_manifest

                prev = load_manifest(folder)
                _check_resume(folder, args, prev, signature)
            run.carry_over(prev)
            run.write("running")
            claimed = True  # from here on this run's manifest is kept up to date
        with run if run is not None else nullcontext():
            rc = args.func(args)
        if rc in (130, 143) or (_SIGNALLED and rc != 0):
            status = "interrupted"
        else:
            status = {0: "complete"}.get(rc, "failed")
        return rc
    except KeyboardInterrupt:
        return interrupted()
    except (gm.GearParameterError, gm.DivergenceError, ValueError, CLIError) as exc:
        if _SIGNALLED:  # e.g. exudyn turning Ctrl-C in a user function into its own error
            return interrupted()
        print(f"gearmbs: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a full disk, a file vanishing under us
        if _SIGNALLED:
            return interrupted()
        print(f"gearmbs: error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except Exception:
        if _SIGNALLED:
            return interrupted()
        raise
    finally:
        with signals_deferred():
            if run is not None:
                try:
                    if claimed and run.folder.is_dir():
                        run.write(status)
                except (OSError, ValueError):
                    pass
                finally:
                    run.unlock()
        _restore_handlers(handlers)


if __name__ == "__main__":
    sys.exit(main())
