"""Critical speeds of a gearbox from its Campbell data, and modal energy shares.

A critical speed is an input speed at which an excitation order (a shaft's 1x, 2x, a mesh
frequency or its harmonics, each a fixed multiple of the input speed) equals a natural
frequency. Each one is reported with the mode's kind, the parts (shafts, or gears on
their own bearings) that hold most of its kinetic energy, and the share of its strain
energy in each mesh: a *mesh-dominated* mode is the one the mesh excitation drives
hardest. Plain data only (no matplotlib); the Campbell figure labels its lines with
:func:`mode_labels`.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..gearbox.assembly import GROUPS, assemble, campbell, modes, state_space_modes
from ..errors import GearParameterError
from ..deprecation import positional_for_now

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm


def _assembly(system):
    return system if hasattr(system, "M") and hasattr(system, "meshes") else assemble(system)


def default_orders(config, mesh_harmonics=2):
    """Excitation orders of a gearbox as ``(label, factor)``, ``omega = factor * input speed``.

    Each rotor's 1x (its speed ratio), the input's 2x, and each mesh frequency
    ``z1 |ratio|`` with its harmonics up to `mesh_harmonics`.
    """
    cfg = getattr(config, "config", config)
    out = []
    for c in cfg.rotors:
        out.append((f"1x {c}", abs(cfg.speed_ratio(c))))
    out.append((f"2x {cfg.input_rotor}", 2.0 * abs(cfg.speed_ratio(cfg.input_rotor))))
    for m in cfg.meshes:
        z = cfg.gear(m.driving).teeth * abs(cfg.speed_ratio(cfg.rotor(m.driving)))
        for h in range(1, int(mesh_harmonics) + 1):
            out.append((f"{h}x mesh {m.name}" if h > 1 else f"mesh {m.name}", h * z))
    return out


def energy_shares(assembly, shape):
    """Energy shares of one mode shape (real or complex, on all coordinates).

    Returns ``(groups, parts, mesh)``: kinetic-energy shares per coordinate group
    (``{"lateral", "axial", "torsional"}``) and per part (rotor name), computed as
    ``Re(phi^H S M phi) / Re(phi^H M phi)`` with S selecting the coordinates (they sum to
    1), and the strain-energy share of each mesh, ``km |v.phi|^2 / Re(phi^H K phi)``.
    """
    a = assembly
    phi = np.asarray(shape)
    Mphi = a.M @ phi
    total = float(np.real(np.vdot(phi, Mphi)))
    groups = {}
    for g, idx in GROUPS.items():
        cols = [6 * nd.index + i for nd in a.nodes for i in idx]
        groups[g] = float(np.real(np.vdot(phi[cols], Mphi[cols]))) / total
    parts = {}
    for nd in a.nodes:
        cols = slice(6 * nd.index, 6 * nd.index + 6)
        parts[nd.rotor] = parts.get(nd.rotor, 0.0) + float(
            np.real(np.vdot(phi[cols], Mphi[cols]))) / total
    strain = float(np.real(np.vdot(phi, a.K @ phi)))
    mesh = {mv.name: mv.km * abs(np.dot(mv.v, phi)) ** 2 / strain for mv in a.meshes}
    return groups, parts, mesh


@positional_for_now("top")
def mode_label(kind, parts, mesh, *, top=2):
    """``"coupled: input 62 %, output 35 %; mesh 48 %"``: kind, the parts moving most, and
    the largest mesh strain-energy share when it is over 10 %."""
    ranked = sorted(parts.items(), key=lambda kv: -kv[1])[:top]
    text = f"{kind}: " + ", ".join(f"{p} {100 * s:.0f} %" for p, s in ranked if s >= 0.05)
    if mesh:
        name, s = max(mesh.items(), key=lambda kv: kv[1])
        if s > 0.1:
            which = "mesh" if len(mesh) == 1 else f"mesh {name}"
            text += f"; {which} {100 * s:.0f} %"
    return text


def mode_labels(system, count=None):
    """Labels (:func:`mode_label`) of the undamped modes at rest, lowest first."""
    a = _assembly(system)
    md = modes(a)
    n = md.omega.size if count is None else min(count, md.omega.size)
    out = []
    for j in range(n):
        g, p, m = energy_shares(a, md.shapes[:, j])
        out.append(mode_label(md.kind[j], p, m))
    return out


@dataclass
class CriticalSpeed:
    """One crossing of an excitation order with a natural frequency.

    Attributes
    ----------
    order, factor : str, float
        The order's label and ``omega_exc / input speed``.
    mode : int
        Mode number (1 = lowest) at that speed.
    kind, label : str
        Mode kind and its label (:func:`mode_label`).
    speed : float
        Input speed (rad/s); :attr:`rpm` and :attr:`frequency_hz` follow.
    groups, parts, mesh : dict
        Energy shares (:func:`energy_shares`).
    """

    order: str
    factor: float
    mode: int
    kind: str
    label: str
    speed: float
    groups: dict
    parts: dict
    mesh: dict

    @property
    def rpm(self):
        """Input speed (rpm)."""
        return self.speed / RPM

    @property
    def frequency_hz(self):
        """The natural (= excitation) frequency at the crossing (Hz)."""
        return self.factor * self.speed / (2 * math.pi)

    @property
    def mesh_share(self):
        """Largest mesh strain-energy share."""
        return max(self.mesh.values(), default=0.0)


@dataclass
class CriticalSpeeds:
    """The critical-speed table: :class:`CriticalSpeed` rows sorted by speed."""

    rows: list
    speed_range: tuple

    def __len__(self):
        return len(self.rows)

    def __iter__(self):
        return iter(self.rows)

    def of_order(self, order):
        """The rows of one order (its label)."""
        return [r for r in self.rows if r.order == order]

    def first_mesh_dominated(self, order, threshold=0.3):
        """The lowest crossing of `order` with a mode holding at least `threshold` of its
        strain energy in a mesh (None if none in the range)."""
        rows = [r for r in self.of_order(order) if r.mesh_share >= threshold]
        return min(rows, key=lambda r: r.speed) if rows else None

    def columns(self):
        """Columns with units, for :func:`gearmbs.io.save_csv`."""
        parts = sorted({p for r in self.rows for p in r.parts})
        meshes = sorted({m for r in self.rows for m in r.mesh})
        cols = {"order": [r.order for r in self.rows],
                "order_factor": [r.factor for r in self.rows],
                "mode": [r.mode for r in self.rows], "kind": [r.kind for r in self.rows],
                "speed_rpm": [r.rpm for r in self.rows],
                "speed_rad_s": [r.speed for r in self.rows],
                "speed_hz": [r.speed / (2 * math.pi) for r in self.rows],
                "frequency_hz": [r.frequency_hz for r in self.rows]}  # fmt: skip
        for g in GROUPS:
            cols[f"kinetic_{g}"] = [r.groups[g] for r in self.rows]
        for p in parts:
            cols[f"kinetic_{p}"] = [r.parts.get(p, 0.0) for r in self.rows]
        for m in meshes:
            cols[f"strain_mesh_{m}"] = [r.mesh.get(m, 0.0) for r in self.rows]
        return cols

    def to_csv(self, path):
        """Write the table (energy shares as fractions of 1)."""
        from ..io import save_csv

        if not self.rows:
            return save_csv(path, {"speed_rpm": np.zeros(0)},
                            "no critical speed in the speed range")  # fmt: skip
        return _save_mixed(path, self.columns(), f"input speeds {self.speed_range[0] / RPM:.6g} "
                           f"to {self.speed_range[1] / RPM:.6g} rpm; kinetic_*: kinetic-energy "
                           "shares, strain_mesh_*: strain-energy share in the mesh")  # fmt: skip

    def table(self, max_rows=None):
        """Plain-text table: order, mode, speed (rpm, Hz), frequency, kind, parts, mesh share."""
        lines = [f"{'order':18s} {'mode':>4s} {'speed (rpm)':>12s} {'speed (Hz)':>10s} "
                 f"{'f (Hz)':>10s}  mode shape (kinetic-energy shares; mesh strain "
                 "share)"]  # fmt: skip
        rows = self.rows if max_rows is None else self.rows[:max_rows]
        for r in rows:
            lines.append(f"{r.order:18s} {r.mode:4d} {r.rpm:12.1f} {r.speed / (2 * math.pi):10.3f} "
                         f"{r.frequency_hz:10.2f}  {r.label}")  # fmt: skip
        if max_rows is not None and len(self.rows) > max_rows:
            lines.append(f"... {len(self.rows) - max_rows} more in the CSV")
        return "\n".join(lines)


def _save_mixed(path, cols, comment):
    from ..io import atomic_path

    keys = list(cols)
    n = len(cols[keys[0]])
    with atomic_path(path) as tmp:
        with open(tmp, "w") as fh:
            fh.write(f"# {comment}\n")
            fh.write(",".join(keys) + "\n")
            for i in range(n):
                fh.write(",".join(str(cols[k][i]) if isinstance(cols[k][i], str)
                                  else f"{cols[k][i]:.10g}" for k in keys) + "\n")  # fmt: skip
    return path


@positional_for_now("orders", "refine", "campbell_data")
def critical_speeds(system, speeds, *, orders=None, refine=0, campbell_data=None):
    """Critical speeds: where each excitation order crosses a natural frequency.

    Parameters
    ----------
    system : GearboxConfig, dict or Assembly
    speeds : array_like
        Input speeds (rad/s) of the Campbell scan, ascending; crossings are bracketed on
        this grid (sorted frequencies, gyroscopics included) and located by linear
        interpolation (exact for speed-independent modes; the gyroscopic drift between
        grid speeds is the error), then optionally refined.
    orders : sequence of (label, factor), optional
        Default :func:`default_orders`.
    refine : int
        Fixed-point iterations ``speed = omega_j(speed) / factor`` on the exact
        eigenvalues (each one eigen-solve of the state-space system); 0 by default.
    campbell_data : Campbell, optional
        :func:`gearmbs.assembly.campbell` at `speeds`, if already computed.

    Returns
    -------
    CriticalSpeeds
    """
    a = _assembly(system)
    speeds = np.asarray(speeds, float)
    if speeds.ndim != 1 or speeds.size < 2 or np.any(np.diff(speeds) <= 0) or speeds[0] < 0:
        raise GearParameterError("speeds", speeds,
                                 "at least two ascending input speeds >= 0 (rad/s)")
    orders = default_orders(a.config) if orders is None else list(orders)
    cb = campbell(a, speeds) if campbell_data is None else campbell_data
    if cb.frequencies.shape[0] != speeds.size:
        raise GearParameterError("campbell_data", cb.frequencies.shape, f"{speeds.size} speeds")
    Mr, Kr = a.reduced(a.M), a.reduced(a.K)
    R = a.rigid_rotation()
    free = a.free

    def eig(s):
        lam, vec = state_space_modes(Mr, Kr, a.reduced(a.gyroscopic(s)), R)
        full = np.zeros((a.n, vec.shape[1]), complex)
        full[free] = vec
        return lam.imag, full

    rows = []
    for label, factor in orders:
        if factor <= 0:
            raise GearParameterError("orders", (label, factor), "positive order factors")
        g = cb.frequencies - factor * speeds[:, None]
        for j in range(g.shape[1]):
            for i in np.flatnonzero(np.sign(g[:-1, j]) * np.sign(g[1:, j]) < 0):
                s = speeds[i] - g[i, j] * (speeds[i + 1] - speeds[i]) / (g[i + 1, j] - g[i, j])
                for _ in range(int(refine)):
                    w, shapes = eig(s)
                    s = w[j] / factor
                w, shapes = eig(s)
                if j >= shapes.shape[1]:
                    continue
                phi = shapes[:, j]
                groups, parts, mesh = energy_shares(a, phi)
                kinds = [k for k, v in groups.items() if v >= 0.95]
                kind = kinds[0] if kinds else "coupled"
                rows.append(CriticalSpeed(label, float(factor), j + 1, kind,
                                          mode_label(kind, parts, mesh), float(s), groups,
                                          parts, mesh))  # fmt: skip
    rows.sort(key=lambda r: (r.speed, r.order))
    return CriticalSpeeds(rows, (float(speeds[0]), float(speeds[-1])))
