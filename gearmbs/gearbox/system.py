"""A gearbox as a :class:`gearmbs.system.System`: sections of one mesh's deflection.

The compiled standalone solver (:func:`gearmbs.gearbox.solver.simulate_lateral_batch`)
integrates one run per input speed; the section is read off the chosen mesh in the
variables of Eq. 13: ``u = (delta - e) / l`` and ``du/dtau = (delta' - e') / (l omega0)``,
``tau = omega0 t``, ``omega0 = sqrt(km / me)`` of that mesh. The error is evaluated at the
time phase ``omega_e t``: exact for ``phase = "time"`` meshes, and for ``phase = "angle"``
the steady-speed approximation (the gear angle's phase differs by the torsional vibration,
a few 1e-3 rad on the seed pair).
"""

import math

import numpy as np

from ..errors import GearParameterError
from ..pair.backlash import contact_region
from ..pair.excitation import derivative_harmonics, fourier_series
from ..system import Sections, register
from .assembly import Assembly, assemble, check_one_slice
from .description import GearboxConfig
from .solver import mesh_frequency_at, simulate_lateral_batch

SPEED_PARAMETERS = ("Omega", "input_speed", "input_speed_rpm")


class GearboxSystem:
    """A gearbox, swept over its input speed (as ``Omega``, ``input_speed`` or ``_rpm``).

    Parameters
    ----------
    config : GearboxConfig, dict or Assembly
    mesh : int or str
        The mesh whose deflection is the section (default the first).
    length : float
        Length scale l (m) of ``u``; default 1 um, as :class:`gearmbs.GearPairParams`.
    """

    kind = "gearbox"

    def __init__(self, config, *, mesh=0, length=1e-6):
        self.assembly = config if isinstance(config, Assembly) else assemble(config)
        self.config = cfg = self.assembly.config
        check_one_slice(self.assembly, "the gearbox system")
        names = [m.name for m in cfg.meshes]
        if not names:
            raise GearParameterError("config.meshes", [], "at least one mesh")
        if isinstance(mesh, str):
            if mesh not in names:
                raise GearParameterError("mesh", mesh, f"one of {names}")
            mesh = names.index(mesh)
        if isinstance(mesh, bool) or not isinstance(mesh, int) or not 0 <= mesh < len(names):
            raise GearParameterError("mesh", mesh, f"a mesh name or an index in [0, {len(names)})")
        self.mesh = mesh
        spec, mv = cfg.meshes[mesh], self.assembly.meshes[mesh]
        self.omega0 = math.sqrt(mv.km / mv.me)
        if not (isinstance(length, (int, float)) and math.isfinite(length) and length > 0):
            raise GearParameterError("length", length, "a positive length (m)")
        self.length = float(length)
        self.state_size = 2 * len(self.assembly.free)
        # mesh frequency per unit input speed
        self._per_speed = mesh_frequency_at(cfg, spec, 1.0)

    def speeds(self, name, values):
        """Input speeds (rad/s) of a sweep of `name` over `values`."""
        v = np.atleast_1d(np.asarray(values, float))
        if name == "input_speed":
            return v
        if name == "input_speed_rpm":
            return v * (2 * math.pi / 60.0)
        if name == "Omega":
            return v * self.omega0 / self._per_speed
        raise GearParameterError("name", name, f"one of {SPEED_PARAMETERS} for a gearbox (its "
                                 "compiled batch runs over the input speed)")  # fmt: skip

    def value(self, name):
        speed = self.config.operation.input_speed
        return {"input_speed": speed, "input_speed_rpm": speed * 60.0 / (2 * math.pi),
                "Omega": speed * self._per_speed / self.omega0}[name]  # fmt: skip

    def sections(self, name, values, *, periods, transient, steps_per_period,
                 initial_states=None):  # fmt: skip
        if initial_states is not None:
            raise GearParameterError("initial_states", "given", "None for a gearbox: each run "
                                     "starts from its static preload")  # fmt: skip
        speeds = self.speeds(name, values)
        b = simulate_lateral_batch(self.assembly, speeds, periods=periods, transient=transient,
                                   steps_per_period=steps_per_period, record="delta",
                                   lyapunov=True)  # fmt: skip
        spec, mv = self.config.meshes[self.mesh], self.assembly.meshes[self.mesh]
        free, n, l, w0 = self.assembly.free, len(self.assembly.free), self.length, self.omega0
        omega_e = speeds * self._per_speed
        N = b.steps_per_period
        t_sec = (b.n_skip + N * np.arange(periods + 1))[None, :] * b.h[:, None]
        ph = omega_e[:, None] * t_sec
        e = fourier_series(ph, spec.error, spec.error_mean)
        e_t = omega_e[:, None] * fourier_series(ph, derivative_harmonics(spec.error, 1.0))
        v = mv.v[free]
        pu = (b.poincare_state[:, :, :n] @ v - e) / l
        pdu = (b.poincare_state[:, :, n:] @ v - e_t) / (l * w0)
        # the whole recorded window, for the contact counts
        t_all = (b.n_skip + np.arange(b.delta.shape[2]))[None, :] * b.h[:, None]
        u_all = (b.delta[:, self.mesh, :] - fourier_series(omega_e[:, None] * t_all, spec.error,
                                                           spec.error_mean)) / l  # fmt: skip
        region = contact_region(u_all, spec.backlash / l)
        loaded = 1 if self.config.operation.input_torque >= 0 else -1
        entered = region[:, 1:] != region[:, :-1]
        seps = np.sum(entered & (region[:, 1:] == 0), axis=1)
        backs = np.sum(entered & (region[:, 1:] == -loaded), axis=1)
        diverged = b.failed >= 0
        tau_fail = np.where(diverged, b.failed * b.h * w0, np.nan)
        Omega = omega_e / w0
        return Sections(name, np.asarray(values, float).ravel(), pu, pdu, b.lyapunov / w0,
                        seps.astype(int), backs.astype(int), diverged, tau_fail, None,
                        2 * math.pi / Omega, u_all.mean(axis=1), u_all.std(axis=1),
                        np.ptp(u_all, axis=1))  # fmt: skip

    def describe(self):
        m = self.config.meshes[self.mesh]
        return (f"gearbox: {len(self.config.meshes)} mesh(es), {self.state_size} states; "
                f"section of mesh {m.name!r} (u = (delta - e) / {self.length:.3g} m, "
                f"omega0 = {self.omega0:.6g} rad/s)")  # fmt: skip


def _is_gearbox(obj):
    if isinstance(obj, (GearboxConfig, Assembly)):
        return True
    if isinstance(obj, dict):
        return "meshes" in obj and "gears" in obj
    return hasattr(obj, "config") and isinstance(getattr(obj, "config"), GearboxConfig)


def _adapter(obj):
    if not isinstance(obj, (GearboxConfig, Assembly, dict)):
        obj = obj.config  # a GearboxModel
    return GearboxSystem(obj)


register(_is_gearbox, _adapter)
