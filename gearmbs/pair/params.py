"""Parameters of the gear pair: physical (SI) and dimensionless (Eq. 13).

Every conversion of the paper lives here once: base radius, equivalent mass
(Eq. 4), normal force and load torque (Eq. 5), mesh damping (Eq. 9),
natural frequency and the dimensionless group of Eq. 13.

Parameters are frozen dataclasses validated on construction; change them with
:func:`dataclasses.replace` (or :meth:`DimensionlessParams.with_value` for the
names sweeps use).
"""

import dataclasses
import math
import re
from dataclasses import dataclass, field

from ..deprecation import positional_for_now
from ..errors import GearParameterError, check_whole, warn_unusual
from .excitation import as_harmonics, series_minimum


def _finite(name, value):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise GearParameterError(name, value, "a real number") from None
    if not math.isfinite(v):
        raise GearParameterError(name, value, "a finite number")
    return v


def _positive(name, value):
    v = _finite(name, value)
    if v <= 0:
        raise GearParameterError(name, value, "> 0")
    return v


def _nonnegative(name, value):
    v = _finite(name, value)
    if v < 0:
        raise GearParameterError(name, value, ">= 0")
    return v


def _check_stiffness(harmonics, mean, name):
    kmin = series_minimum(harmonics, mean)
    if kmin <= 0:
        raise GearParameterError(
            name,
            harmonics,
            f"harmonics that keep k(t) > 0 (their minimum over a mesh period is {kmin:.4g} "
            f"against the mean {mean:.4g}; for one harmonic this means sigma < 1)",
        )


@dataclass(frozen=True)
class Gear:
    """One spur gear (SI units).

    Parameters
    ----------
    z : int
        Tooth number.
    module : float
        Module m (m).
    face_width : float
        Face width (m).
    inertia : float
        Polar moment of inertia about the gear axis (kg m^2).
    pressure_angle : float
        Pressure angle alpha (rad), default 20 degrees.
    """

    z: int
    module: float
    face_width: float
    inertia: float
    pressure_angle: float = math.radians(20.0)

    def __post_init__(self):
        object.__setattr__(self, "z", check_whole("z", self.z, 1, "a positive integer tooth number"))
        object.__setattr__(self, "module", _positive("module", self.module))
        object.__setattr__(self, "face_width", _positive("face_width", self.face_width))
        object.__setattr__(self, "inertia", _positive("inertia", self.inertia))
        alpha = _finite("pressure_angle", self.pressure_angle)
        if not 0 < alpha < math.pi / 2:
            raise GearParameterError("pressure_angle", alpha, "in (0, pi/2) rad")
        object.__setattr__(self, "pressure_angle", alpha)

    @property
    def pitch_radius(self):
        """Pitch radius ``m z / 2`` (m)."""
        return self.module * self.z / 2.0

    @property
    def base_radius(self):
        """Base-circle radius ``r_b = m z cos(alpha) / 2`` (m)."""
        return self.pitch_radius * math.cos(self.pressure_angle)


@dataclass(frozen=True)
class DimensionlessParams:
    """The dimensionless oscillator of Eq. 13/14.

    ``u'' + 2 zeta u' + (1 + sum k_n cos(n Omega tau + phi_n)) f(u)
    = F0 + Omega^2 sum j^2 e_j cos(j Omega tau + theta_j)``, with f the dead zone
    of half width `b` (Eq. 14).

    Parameters
    ----------
    zeta : float
        Damping ratio, ``c / (2 m_e omega_0)``, >= 0.
    Omega : float
        Frequency ratio ``omega_e / omega_0``, > 0.
    F0 : float
        Dimensionless mean load ``F_m / (k_m l)`` (the static deflection in units of l).
    b : float
        Half backlash in units of l (``b/l`` of Eq. 14), >= 0.
    stiffness : sequence of (k_n, phi_n)
        Stiffness harmonics relative to k_m (``k_bn = k_n / k_m`` of Eq. 13); with one
        harmonic, ``k_1`` is the fluctuation coefficient sigma of Eqs. 17-18.
    error : sequence of (e_j, theta_j)
        Transmission-error harmonics in units of l (``e_bj = e_j / l``) and phases (rad).
    gap_damping : bool
        True (default, the paper's Eq. 6): the mesh damper acts in the backlash gap too.
        False: it acts only while the teeth touch (``2 zeta u'`` multiplied by the
        contact indicator ``|u| > b``), as many gear models have it.

    Examples
    --------
    >>> p = DimensionlessParams(zeta=0.05, Omega=0.85, F0=0.1, b=1.0, stiffness=[(0.2, 0.0)])
    >>> p.sigma
    0.2
    """

    zeta: float
    Omega: float
    F0: float
    b: float = 0.0
    stiffness: tuple = ()
    error: tuple = ()
    gap_damping: bool = True

    def __post_init__(self):
        if not isinstance(self.gap_damping, bool):
            raise GearParameterError("gap_damping", self.gap_damping, "True or False")
        object.__setattr__(self, "zeta", _nonnegative("zeta", self.zeta))
        object.__setattr__(self, "Omega", _positive("Omega", self.Omega))
        object.__setattr__(self, "F0", _finite("F0", self.F0))
        object.__setattr__(self, "b", _nonnegative("b", self.b))
        stiffness = as_harmonics(self.stiffness, "stiffness")
        _check_stiffness(stiffness, 1.0, "stiffness")
        object.__setattr__(self, "stiffness", stiffness)
        object.__setattr__(self, "error", as_harmonics(self.error, "error"))

    @property
    def sigma(self):
        """Fluctuation coefficient of the mesh stiffness, ``k_1 / k_m`` (Eq. 18)."""
        return self.stiffness[0][0] if self.stiffness else 0.0

    @property
    def period(self):
        """Mesh period in tau, ``2 pi / Omega``."""
        return 2.0 * math.pi / self.Omega

    def with_value(self, name, value):
        """Copy with one parameter changed, by the names sweeps use.

        `name` is a field (``zeta``, ``Omega``, ``F0``, ``b``), ``sigma`` (= ``k_1``),
        ``k_<n>`` (stiffness harmonic n amplitude) or ``e_<j>`` (error harmonic j amplitude).
        Missing harmonics are added with zero amplitude and phase.
        """
        if name in ("zeta", "Omega", "F0", "b"):
            return dataclasses.replace(self, **{name: value})
        if name == "sigma":
            name = "k_1"
        m = re.fullmatch(r"([ke])_([1-9][0-9]*)", name)
        if m is None:
            raise GearParameterError(
                "name", name, "one of zeta, Omega, F0, b, sigma, k_<n>, e_<j> (n, j >= 1)"
            )
        attr = "stiffness" if m.group(1) == "k" else "error"
        index = int(m.group(2)) - 1
        harmonics = list(getattr(self, attr))
        harmonics += [(0.0, 0.0)] * (index + 1 - len(harmonics))
        harmonics[index] = (value, harmonics[index][1])
        return dataclasses.replace(self, **{attr: tuple(harmonics)})

    def value(self, name):
        """The value of a sweep parameter named as in :meth:`with_value`."""
        if name in ("zeta", "Omega", "F0", "b", "sigma"):
            return getattr(self, name)
        m = re.fullmatch(r"([ke])_([1-9][0-9]*)", name)
        if m is None:
            raise GearParameterError(
                "name", name, "one of zeta, Omega, F0, b, sigma, k_<n>, e_<j> (n, j >= 1)"
            )
        harmonics = self.stiffness if m.group(1) == "k" else self.error
        index = int(m.group(2)) - 1
        return harmonics[index][0] if index < len(harmonics) else 0.0

    def describe(self):
        """The set as a readable line (for titles and file headers)."""
        parts = [f"damping ratio {self.zeta:g}", f"frequency ratio {self.Omega:g}",
                 f"mean load F0 = {self.F0:.4g}", f"half backlash b/l = {self.b:.4g}"]  # fmt: skip
        if self.stiffness:
            parts.append("stiffness harmonics " + ", ".join(
                f"k_{n} = {a:.3g}" for n, (a, _) in enumerate(self.stiffness, 1)))  # fmt: skip
        if self.error:
            parts.append("error harmonics " + ", ".join(
                f"e_{j} = {a:.3g}" for j, (a, _) in enumerate(self.error, 1)))  # fmt: skip
        if not self.gap_damping:
            parts.append("no damping in the gap")
        return ", ".join(parts)

    def to_dict(self):
        """Plain dict (lists for harmonics), e.g. for data files."""
        d = dataclasses.asdict(self)
        d["stiffness"] = [list(h) for h in self.stiffness]
        d["error"] = [list(h) for h in self.error]
        return d


@dataclass(frozen=True)
class GearPairParams:
    """Physical parameters of a spur gear pair (SI units), Eqs. 1-10.

    Parameters
    ----------
    gear1, gear2 : Gear
        Driving (pinion, torque `T1`) and driven gear.
    km : float
        Mean mesh stiffness k_m (N/m), Eq. 7.
    zeta : float
        Mesh damping ratio; the damping coefficient follows from Eq. 9 as
        ``c = 2 zeta sqrt(k_m m_e)`` (see :attr:`c`).
    b : float
        Half backlash along the line of action (m); the total backlash is 2b (Eq. 10).
    T1 : float
        Input torque on gear 1 (N m); the load torque is ``T2 = T1 rb2 / rb1`` (Eq. 5).
    omega_e : float
        Mesh frequency (rad/s), ``z1`` times the input speed in rad/s.
    stiffness : sequence of (k_j, phi_j)
        Stiffness harmonics (N/m, rad), Eq. 7 in amplitude-phase form.
    error_mean : float
        Mean static transmission error e_m (m), Eq. 8. It shifts x but not q.
    error : sequence of (e_j, theta_j)
        Static transmission error harmonics (m, rad), Eq. 8.
    l : float
        Characteristic length (m), default 1 micrometre (Eq. 11).
    gap_damping : bool
        Mesh damper active in the backlash gap (True, the paper) or only in contact.
    """

    gear1: Gear
    gear2: Gear
    km: float
    zeta: float
    b: float
    T1: float
    omega_e: float
    stiffness: tuple = ()
    error_mean: float = 0.0
    error: tuple = ()
    l: float = field(default=1e-6)
    gap_damping: bool = True

    def __post_init__(self):
        if not isinstance(self.gap_damping, bool):
            raise GearParameterError("gap_damping", self.gap_damping, "True or False")
        for name in ("gear1", "gear2"):
            if not isinstance(getattr(self, name), Gear):
                raise GearParameterError(name, getattr(self, name), "a gearmbs.Gear")
        object.__setattr__(self, "km", _positive("km", self.km))
        object.__setattr__(self, "zeta", _nonnegative("zeta", self.zeta))
        object.__setattr__(self, "b", _nonnegative("b", self.b))
        object.__setattr__(self, "T1", _finite("T1", self.T1))
        object.__setattr__(self, "omega_e", _positive("omega_e", self.omega_e))
        stiffness = as_harmonics(self.stiffness, "stiffness")
        _check_stiffness(stiffness, self.km, "stiffness")
        object.__setattr__(self, "stiffness", stiffness)
        object.__setattr__(self, "error_mean", _finite("error_mean", self.error_mean))
        object.__setattr__(self, "error", as_harmonics(self.error, "error"))
        object.__setattr__(self, "l", _positive("l", self.l))
        # likely unit slips (values in mm or um where SI is expected)
        warn_unusual("km", self.km, 1e6, 1e11, "N/m", "a mean mesh stiffness")
        warn_unusual("b", self.b, 1e-7, 1e-3, "m", "a half backlash")
        for a, _ in self.error:
            warn_unusual("error amplitude", a, 1e-8, 1e-3, "m", "a transmission-error harmonic")
        warn_unusual("error_mean", self.error_mean, 1e-8, 1e-3, "m", "a mean transmission error")

    @property
    def rb1(self):
        """Base radius of gear 1 (m)."""
        return self.gear1.base_radius

    @property
    def rb2(self):
        """Base radius of gear 2 (m)."""
        return self.gear2.base_radius

    @property
    def me(self):
        """Equivalent mass ``I1 I2 / (I1 rb2^2 + I2 rb1^2)`` (kg), Eq. 4."""
        I1, I2 = self.gear1.inertia, self.gear2.inertia
        return I1 * I2 / (I1 * self.rb2**2 + I2 * self.rb1**2)

    @property
    def Fm(self):
        """Mean normal mesh force ``T1 / rb1`` (N), Eq. 5."""
        return self.T1 / self.rb1

    @property
    def T2(self):
        """Load torque on gear 2, ``Fm rb2`` (N m), Eq. 5."""
        return self.Fm * self.rb2

    @property
    def omega0(self):
        """Natural frequency of the mesh mode ``sqrt(k_m / m_e)`` (rad/s)."""
        return math.sqrt(self.km / self.me)

    @property
    def c(self):
        """Mesh damping coefficient (N s/m), Eq. 9.

        ``c = 2 zeta sqrt(k_m m_e)``. Eq. 9 as printed has ``rb1^2 I1 + rb2^2 I2`` in
        the denominator and rb1^2 rb2^2 in the numerator, which is not a force per
        velocity; the form used here is the one consistent with the paper's own
        definition ``zeta = c / (2 m_e omega_0)`` under Eq. 13.
        """
        return 2.0 * self.zeta * math.sqrt(self.km * self.me)

    @property
    def input_speed(self):
        """Speed of gear 1 (rad/s), ``omega_e / z1``."""
        return self.omega_e / self.gear1.z

    @property
    def Omega(self):
        """Frequency ratio ``omega_e / omega_0``."""
        return self.omega_e / self.omega0

    def with_frequency_ratio(self, Omega):
        """Copy whose mesh frequency gives the frequency ratio `Omega`."""
        return dataclasses.replace(self, omega_e=_positive("Omega", Omega) * self.omega0)

    def with_input_speed(self, input_speed):
        """Copy with the input (gear 1) speed `input_speed` in rad/s (as :attr:`input_speed`).

        Earlier releases took rpm here; that is :meth:`with_input_speed_rpm` now.
        """
        speed = _positive("input_speed", input_speed)
        return dataclasses.replace(self, omega_e=speed * self.gear1.z)

    def with_input_speed_rpm(self, input_speed_rpm):
        """Copy with the input (gear 1) speed in revolutions per minute."""
        rpm = _positive("input_speed_rpm", input_speed_rpm)
        return dataclasses.replace(self, omega_e=rpm * 2.0 * math.pi / 60.0 * self.gear1.z)

    @classmethod
    @positional_for_now("Omega", "input_speed", "method", "harmonics", "error", "b", "inertia",
                        "l", "samples", "gap_damping")
    def from_geometry(cls, pair, torque, zeta, *, Omega=None, input_speed=None,
                      input_speed_rpm=None, method="potential-energy", harmonics=10,
                      error=True, b=None, inertia=None, l=1e-6, samples=256,
                      gap_damping=True):  # fmt: skip
        """Parameters of a gear pair known by its teeth (:mod:`gearmbs.geometry`).

        The mean stiffness and its harmonics come from
        :meth:`~gearmbs.geometry.GearPairGeometry.mesh_stiffness` under `torque`; the
        error, when `error` is true, is the loaded static transmission error turned into
        the error the models take (``te - F / k``, zero for unmodified profiles, see
        :class:`~gearmbs.geometry.TransmissionError`); the half backlash is half the
        pair's normal backlash unless `b` is given.

        Parameters
        ----------
        pair : gearmbs.geometry.GearPairGeometry
        torque : float
            Input torque on gear 1 (N m), > 0.
        zeta : float
            Mesh damping ratio.
        Omega, input_speed, input_speed_rpm : float
            Frequency ratio, or the input speed in rad/s, or in rpm (exactly one of them).
            (Earlier releases read `input_speed` in rpm here.)
        method : {"potential-energy", "iso6336"}
        harmonics : int
            Stiffness and error harmonics kept.
        b : float, optional
            Half backlash (m).
        inertia : (float, float), optional
            Polar inertias (kg m^2); default the blanks' (:attr:`SpurGear.inertia`).
        """
        # the pair is used through its methods, so the pair family does not import geometry
        if not all(callable(getattr(pair, m, None))
                   for m in ("mesh_stiffness", "transmission_error")):  # fmt: skip
            raise GearParameterError("pair", pair, "a gearmbs.geometry.GearPairGeometry")
        torque = _positive("torque", torque)
        given = [k for k, v in (("Omega", Omega), ("input_speed", input_speed),
                                ("input_speed_rpm", input_speed_rpm)) if v is not None]  # fmt: skip
        if len(given) != 1:
            raise GearParameterError("Omega", Omega, "given, or else `input_speed` (rad/s) or "
                                     f"`input_speed_rpm` (exactly one; given: {given})")  # fmt: skip
        ms = pair.mesh_stiffness(method, torque=torque, samples=samples, harmonics=harmonics)
        error_mean, error_h = 0.0, ()
        if error:
            te = pair.transmission_error(torque, samples=samples)
            error_mean, error_h = te.model_error_series(harmonics)
        I1, I2 = (None, None) if inertia is None else inertia
        params = cls(
            gear1=pair.g1.as_gear(I1),
            gear2=pair.g2.as_gear(I2),
            km=ms.mean,
            zeta=zeta,
            b=pair.backlash / 2 if b is None else b,
            T1=torque,
            omega_e=1.0,
            stiffness=ms.harmonics,
            error_mean=error_mean,
            error=error_h,
            l=l,
            gap_damping=gap_damping,
        )
        if Omega is not None:
            return params.with_frequency_ratio(Omega)
        if input_speed is not None:
            return params.with_input_speed(input_speed)
        return params.with_input_speed_rpm(input_speed_rpm)

    def dimensionless(self):
        """The dimensionless group of Eq. 13 (tau = omega_0 t, q = l u)."""
        km, l = self.km, self.l
        return DimensionlessParams(
            zeta=self.zeta,
            Omega=self.Omega,
            F0=self.Fm / (km * l),  # = Fm / (m_e l omega_0^2)
            b=self.b / l,
            stiffness=tuple((k / km, ph) for k, ph in self.stiffness),
            error=tuple((e / l, ph) for e, ph in self.error),
            gap_damping=self.gap_damping,
        )

    def to_dict(self):
        """Plain nested dict of the parameters, for data files."""
        return dataclasses.asdict(self)
