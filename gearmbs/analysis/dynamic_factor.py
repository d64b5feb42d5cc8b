"""Dynamic factor: ISO 6336-1 K_v (Method B) and the computed one across speed.

ISO 6336-1:2006/2019, 6.5 (Method B): the resonance speed of the pinion
``n_E1 = 30000 / (pi z1) sqrt(c_gamma_alpha / m_red)`` (rpm; c_gamma_alpha in N/(mm um),
m_red the reduced mass per unit face width in kg/mm), the resonance ratio ``N = n1 / n_E1``
(which is the frequency ratio Omega = omega_mesh / sqrt(k_m / m_e) of the seed article when
``k_m = c_gamma_alpha b``), and K_v in four ranges:

- sub-critical ``N <= N_S``: ``K_v = N K + 1``, ``K = C_v1 B_p + C_v2 B_f + C_v3 B_k``;
- main resonance ``N_S < N <= 1.15``: ``K_v = C_v1 B_p + C_v2 B_f + C_v4 B_k + 1``;
- intermediate ``1.15 < N < 1.5``: linear between K_v(1.15) and K_v(1.5);
- super-critical ``N >= 1.5``: ``K_v = C_v5 B_p + C_v6 B_f + C_v7``;

with ``N_S = 0.5 + 0.35 sqrt(w / 100)`` for a specific load ``w = F_t K_A / b < 100 N/mm``
(else 0.85), ``B_p = c' f_pb,eff / w``, ``B_f = c' f_falpha,eff / w``,
``B_k = |1 - c' C_a / w|`` and C_v1..C_v7 of ISO's Table 8 (spur and helical).

The computed dynamic factor of a run is the largest mesh force over the static one,
``max F / (T1 / r_b1)`` (:func:`speed_sweep`), the quantity K_v estimates.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import GearParameterError
from ..deprecation import positional_for_now, renamed

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm
RANGES = ("sub-critical", "main resonance", "intermediate", "super-critical")


def iso_coefficients(contact_ratio):
    """C_v1 .. C_v7 of ISO 6336-1 Table 8 for a total contact ratio eps_gamma > 1."""
    e = float(contact_ratio)
    if not e > 1.0:
        raise GearParameterError("contact_ratio", e, "> 1 (ISO 6336-1 Method B)")
    if e <= 2.0:
        c = [0.32, 0.34, 0.23, 0.90, 0.47, 0.47]
    else:
        c = [0.32, 0.57 / (e - 0.3), 0.096 / (e - 1.56), (0.57 - 0.05 * e) / (e - 1.44), 0.47,
             0.12 / (e - 1.74)]  # fmt: skip
    c.append(0.75 if e <= 1.5 else
             0.125 * math.sin(math.pi * (e - 2.0)) + 0.875 if e <= 2.5 else 1.0)  # fmt: skip
    return tuple(c)


def iso_resonance_speed(z1, c_gamma_alpha, m_red):
    """``n_E1 = 30000 / (pi z1) sqrt(c_gamma_alpha / m_red)`` (rpm of the pinion).

    `c_gamma_alpha` in N/(mm um), `m_red` in kg/mm (reduced mass per unit face width).
    """
    return 30000.0 / (math.pi * z1) * math.sqrt(c_gamma_alpha / m_red)


@dataclass
class IsoKv:
    """ISO 6336-1 Method B dynamic factor over resonance ratios.

    Attributes
    ----------
    N, Kv : ndarray
        Resonance ratio and K_v.
    range : list of str
        :data:`RANGES` entry of each N.
    N_S : float
        Lower limit of the main resonance range.
    B_p, B_f, B_k : float
    coefficients : tuple
        C_v1 .. C_v7.
    n_E1 : float, optional
        Resonance speed of the pinion (rpm), when known.
    """

    N: np.ndarray
    Kv: np.ndarray
    range: list
    N_S: float
    B_p: float
    B_f: float
    B_k: float
    coefficients: tuple
    n_E1: float = None
    details: dict = field(default_factory=dict)


@positional_for_now("C_a")
def iso_kv(N, c_prime, specific_load, contact_ratio, f_pb_eff, f_f_eff, *, C_a=0.0):
    """K_v of ISO 6336-1 Method B at resonance ratios `N`.

    Parameters
    ----------
    N : array_like
        Resonance ratios ``n1 / n_E1`` (>= 0).
    c_prime : float
        Single-pair tooth stiffness c' (N/(mm um)).
    specific_load : float
        ``F_t K_A / b`` (N/mm).
    contact_ratio : float
        Total contact ratio eps_gamma (eps_alpha for spur gears).
    f_pb_eff, f_f_eff : float
        Effective base-pitch and profile-form deviations after running-in (um).
    C_a : float
        Tip relief (um).

    Returns
    -------
    IsoKv
    """
    N = np.atleast_1d(np.asarray(N, float))
    if np.any(~np.isfinite(N)) or np.any(N < 0):
        raise GearParameterError("N", N, "finite resonance ratios >= 0")
    for name, v in (("c_prime", c_prime), ("specific_load", specific_load)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise GearParameterError(name, v, "a positive number")
    for name, v in (("f_pb_eff", f_pb_eff), ("f_f_eff", f_f_eff), ("C_a", C_a)):
        if not (math.isfinite(v) and v >= 0):
            raise GearParameterError(name, v, "a deviation >= 0 in um")
    cv = iso_coefficients(contact_ratio)
    w = float(specific_load)
    NS = 0.5 + 0.35 * math.sqrt(w / 100.0) if w < 100.0 else 0.85
    Bp, Bf, Bk = c_prime * f_pb_eff / w, c_prime * f_f_eff / w, abs(1.0 - c_prime * C_a / w)
    K = cv[0] * Bp + cv[1] * Bf + cv[2] * Bk
    main = cv[0] * Bp + cv[1] * Bf + cv[3] * Bk + 1.0
    sup = cv[4] * Bp + cv[5] * Bf + cv[6]
    inter = sup + (main - sup) * (1.5 - N) / 0.35
    Kv = np.where(N <= NS, N * K + 1.0, np.where(N <= 1.15, main, np.where(N < 1.5, inter, sup)))
    rng = [RANGES[0] if n <= NS else RANGES[1] if n <= 1.15 else RANGES[2] if n < 1.5 else RANGES[3]
           for n in N]  # fmt: skip
    return IsoKv(N, Kv, rng, NS, Bp, Bf, Bk, cv)


@positional_for_now("mesh", "f_pb_eff", "f_f_eff", "C_a", "application_factor")
@renamed(rpm="speeds_rpm")
def iso_kv_for_mesh(config, speeds_rpm, *, mesh=None, f_pb_eff=None, f_f_eff=None, C_a=0.0,
                    application_factor=1.0):  # fmt: skip
    """ISO 6336-1 K_v of a gearbox mesh at input speeds `rpm`.

    c', c_gamma_alpha and the contact ratio come from the gears' geometry
    (:meth:`gearmbs.geometry.GearPairGeometry.iso6336` at the mesh's torque), the reduced
    mass per unit face width from the gears' polar inertias, ``m_red = m_e / b``. Default
    deviations: ``f_pb_eff = f_f_eff`` = the amplitude of the mesh's first transmission-error
    harmonic (um), the excitation the model is given.

    Returns
    -------
    IsoKv
        With ``n_E1`` (rpm of the driving gear) and ``details`` (c', c_gamma_alpha, m_red,
        specific load, speed ratio).
    """
    from ..gearbox.description import GearboxConfig, mesh_pair_geometry

    cfg = GearboxConfig.from_dict(config)
    m = cfg.meshes[0] if mesh is None else cfg.mesh(mesh)
    g1, g2 = cfg.gear(m.driving), cfg.gear(m.driven)
    pair = mesh_pair_geometry(cfg, m)
    Ft = cfg.static_mesh_force(m) * math.cos(math.radians(g1.pressure_angle))  # at the pitch circle
    torque = Ft * g1.pitch_radius
    det, _ = pair.iso6336(torque, application_factor)
    b_mm = min(g1.face_width, g2.face_width) * 1e3
    m_red = cfg.equivalent_mass(m) / b_mm
    nE1 = iso_resonance_speed(g1.teeth, det["c_gamma_alpha"], m_red)
    if f_pb_eff is None or f_f_eff is None:
        e1 = abs(m.error[0][0]) * 1e6 if m.error else 0.0
        f_pb_eff = e1 if f_pb_eff is None else f_pb_eff
        f_f_eff = e1 if f_f_eff is None else f_f_eff
    ratio = abs(cfg.speed_ratio(cfg.rotor(m.driving)) / cfg.speed_ratio(cfg.input_rotor))
    n1 = np.atleast_1d(np.asarray(speeds_rpm, float)) * ratio
    w = Ft * application_factor / b_mm
    out = iso_kv(n1 / nE1, det["c_prime"], w, det["contact_ratio"], f_pb_eff, f_f_eff, C_a=C_a)
    out.n_E1 = nE1
    out.details = {"c_prime": det["c_prime"], "c_gamma_alpha": det["c_gamma_alpha"],
                   "m_red_kg_per_mm": m_red, "specific_load_N_per_mm": w,
                   "f_pb_eff_um": f_pb_eff, "f_f_eff_um": f_f_eff, "C_a_um": C_a,
                   "driving_speed_per_input": ratio,
                   "n_E1_input_rpm": nE1 / ratio}  # fmt: skip
    return out


def linear_mesh_config(config):
    """The gearbox with every mesh linear: no backlash, one flank (``F = k (delta - e) + c
    (delta' - e')`` whatever its sign; the stiffness harmonics stay)."""
    import dataclasses

    from ..gearbox.description import GearboxConfig

    cfg = GearboxConfig.from_dict(config)
    meshes = tuple(dataclasses.replace(m, backlash=0.0, flanks="single") for m in cfg.meshes)
    return dataclasses.replace(cfg, meshes=meshes)


@dataclass
class SpeedSweep:
    """Steady responses of a gearbox across input speed, in engineering units.

    Arrays are per speed (first mesh unless `mesh` says otherwise): ``dte_ptp`` and
    ``dte_rms`` (m, of the dynamic transmission error ``delta``), ``dynamic_factor``
    (max mesh force / static), ``max_force`` (N), ``contact_loss`` (fraction of the time
    the drive flank is unloaded, ``F <= 0``), ``bearing_force`` ({bearing: max radial force,
    N}) and ``bearing_force_amplitude`` ({bearing: half the peak-to-peak of the radial
    force, N}).
    """

    rpm: np.ndarray
    mesh_frequency_hz: np.ndarray
    static_force: float
    dte_ptp: np.ndarray
    dte_rms: np.ndarray
    dynamic_factor: np.ndarray
    max_force: np.ndarray
    contact_loss: np.ndarray
    bearing_force: dict
    bearing_force_amplitude: dict
    label: str = "nonlinear"

    @property
    def speed(self):
        """Input speed (rad/s)."""
        return self.rpm * RPM

    def columns(self, suffix=""):
        """Columns with their units in the names (for CSV)."""
        cols = {f"dte_peak_to_peak_um{suffix}": self.dte_ptp * 1e6,
                f"dte_rms_um{suffix}": self.dte_rms * 1e6,
                f"dynamic_factor{suffix}": self.dynamic_factor,
                f"max_mesh_force_N{suffix}": self.max_force,
                f"contact_loss_fraction{suffix}": self.contact_loss}  # fmt: skip
        for b in self.bearing_force:
            cols[f"bearing_{b}_max_N{suffix}"] = self.bearing_force[b]
            cols[f"bearing_{b}_amplitude_N{suffix}"] = self.bearing_force_amplitude[b]
        return cols


@positional_for_now("periods", "transient", "steps_per_period", "mesh", "label", "chunk")
@renamed(rpm="speeds_rpm")
def speed_sweep(config, speeds_rpm, *, periods=20, transient=200, steps_per_period=None, mesh=0,
                label="nonlinear", chunk=8):  # fmt: skip
    """Steady response at each input speed by the compiled standalone solver.

    Parameters
    ----------
    config : dict or GearboxConfig
    speeds_rpm : array_like
        Input speeds (rpm).
    periods, transient : int
        Recorded and discarded periods of the first mesh at each speed (each speed starts
        from the static state; the transient must outlast the free decay, about
        ``1 / (2 pi zeta)`` periods per e-fold).
    steps_per_period : int, optional
        RK4 steps per mesh period; default: 1.25 times what the stiffest mode needs for a
        stable step at the lowest speed of each chunk, and at least 64.
    chunk : int
        Speeds integrated at a time (the full states are kept for the bearing forces).

    Returns
    -------
    SpeedSweep
    """
    from ..gearbox.assembly import assemble
    from ..gearbox.description import GearboxConfig
    from ..gearbox.solver import max_frequency, mesh_frequency_at, simulate_lateral_batch

    cfg = GearboxConfig.from_dict(config)
    speeds_rpm = np.atleast_1d(np.asarray(speeds_rpm, float))
    if speeds_rpm.ndim != 1 or np.any(~np.isfinite(speeds_rpm)) or np.any(speeds_rpm <= 0):
        raise GearParameterError("speeds_rpm", speeds_rpm, "positive finite input speeds (rpm)")
    m = cfg.meshes[mesh]
    F0 = cfg.static_mesh_force(m)
    if F0 <= 0:
        raise GearParameterError("operation.input_torque", cfg.input_torque,
                                 "a loaded mesh (the dynamic factor is relative to the static "
                                 "force)")  # fmt: skip
    out = {k: [] for k in ("ptp", "rms", "fmax", "loss")}
    bmax, bamp = {}, {}  # bearings with forces (rigid ones have none)
    a = assemble(cfg)
    w_max = max_frequency(a) if steps_per_period is None else None
    for i in range(0, speeds_rpm.size, int(chunk)):
        part = speeds_rpm[i:i + chunk] * RPM
        N = steps_per_period
        if N is None:
            T = 2 * math.pi / mesh_frequency_at(cfg, cfg.meshes[0], part.min())
            N = max(64, math.ceil(1.25 * T * w_max / 2.5))
        batch = simulate_lateral_batch(a, part, periods=periods, transient=transient,
                                       steps_per_period=N, record="state")  # fmt: skip
        for k in range(batch.speeds.size):
            res = batch.result(k)
            d = batch.delta[k, mesh]
            F = batch.mesh_force[k, mesh]
            out["ptp"].append(d.max() - d.min())
            out["rms"].append(d.std())
            out["fmax"].append(F.max())
            out["loss"].append(float(np.mean(F <= 0.0)))
            for b, f in res.bearing_forces.items():
                r = np.hypot(f[:, 0], f[:, 1])
                bmax.setdefault(b, []).append(r.max())
                bamp.setdefault(b, []).append((r.max() - r.min()) / 2)
    fmax = np.array(out["fmax"])
    ratio = cfg.gear(m.driving).teeth * abs(cfg.speed_ratio(cfg.rotor(m.driving)))
    return SpeedSweep(speeds_rpm, ratio * speeds_rpm / 60.0, F0, np.array(out["ptp"]), np.array(out["rms"]),
                      fmax / F0, fmax, np.array(out["loss"]),
                      {b: np.array(v) for b, v in bmax.items()},
                      {b: np.array(v) for b, v in bamp.items()}, label)  # fmt: skip
