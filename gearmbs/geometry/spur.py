"""Spur- and helical-gear geometry, mesh stiffness and static transmission error from the teeth.

Engineers know a gear by its teeth, module, pressure angle, face width, profile shift
and tip relief; the dynamic models want ``k(t)`` and ``e(t)`` as Fourier series. This
module goes from one to the other:

- :class:`SpurGear` and :class:`GearPairGeometry`: involute geometry (radii, base pitch,
  tooth thickness, working pressure angle and centre distance with profile shifts,
  contact ratio, single- and double-tooth zones, backlash).
- :class:`HelicalGear`: normal module and pressure angle, helix (sign = hand); its
  transverse section is a :class:`SpurGear`; the pair adds the overlap and total contact
  ratios and the contact lines on the plane of action (ISO 21771), and its stiffness and
  TE come from face-width slices staggered by the helix.
- :meth:`GearPairGeometry.mesh_stiffness`: ISO 6336-1 Method B (``c'``, ``c_gamma_alpha``)
  or the potential-energy method (Hertz, bending, shear, axial compression of the
  involute flank on its trochoidal fillet, and the fillet foundation, per tooth pair,
  summed over the pairs in contact).
- :meth:`GearPairGeometry.transmission_error`: the loaded static transmission error
  with load sharing between the pairs in contact and tip relief.

Conventions. Lengths in m, forces in N, torques in N m; pressure angles in degrees
(as gears are specified; :class:`gearmbs.Gear` takes radians). The mesh-cycle angle is
gear 1's rotation from the instant a tooth pair enters contact at the start of the
path of contact (gear 2's tip), over one base pitch ``2 pi / z1``. Harmonics follow the
package's series (:func:`gearmbs.fourier_series`):
``k(theta) = mean + sum_n k_n cos(n z1 theta + phi_n)``, so with ``theta = omega_1 t``
the phase is ``n omega_e t``, as the stiffness and error series take it.

References: ISO 6336-1:2006, clause 9 (Method B); Yang and Lin (1987) and Tian (2004)
for the potential energy of the tooth, Ma et al. (2014) for the fillet cut by the rack; Sainsot, Velex and Duverger (2004) for the
fillet-foundation flexibility; Yang and Sun (1985) for the Hertzian term.
"""

import dataclasses
import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import GearParameterError, GearUnitWarning, check_keys
from ..pair.excitation import fourier_series
from ..errors import check_count as _count
from ..errors import check_number as _number
from ..errors import check_whole
from ..results import Result
from ..deprecation import positional_for_now

#: ISO 6336-1 Table (Eq. 82): constants of the flexibility polynomial q', mm um / N
ISO_Q_CONSTANTS = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188,
                   0.00529, 0.00182)  # fmt: skip
#: ISO 6336-1: modulus of elasticity of steel the constants refer to (N/mm^2)
ISO_STEEL_E = 206000.0
#: Sainsot et al. (2004): X* = A/theta_f^2 + B h_f^2 + C h_f/theta_f + D/theta_f + E h_f + F
#: for X* = L*, M*, P*, Q* (rows), columns A..F
SAINSOT_COEFFICIENTS = (
    (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
)
#: a solid blank (no bore) is clamped on a shaft seat of this fraction of its root diameter
DEFAULT_SEAT_RATIO = 0.5
#: ISO 6336-1 (C_R): the web-to-face-width and rim-to-module ranges of the fit
ISO_WEB_RANGE = (0.2, 1.2)
ISO_RIM_MIN = 1.0
#: range of rim-to-bore ratio h_f = r_f / r_int over which Sainsot's fit was made
SAINSOT_HF_RANGE = (1.4, 7.0)
#: Timoshenko shear coefficient of a rectangular section, as used for gear teeth
SHEAR_FACTOR = 1.2
#: positions beyond which the pair compliance comes from its Chebyshev interpolant
CHEBYSHEV_MIN_POSITIONS = 1024
CHEBYSHEV_NODES = 64
#: largest interpolation error accepted (relative to the term's largest value)
CHEBYSHEV_TOLERANCE = 1e-11
#: the body boundary the potential-energy stiffness assumes, stated in every result's notes
FOUNDATION_NOTE = ("fillet foundation (Sainsot et al. 2004): each gear's rim is clamped at its "
                   "bore on a rigid shaft; a larger bore stiffens the mesh")  # fmt: skip


def involute(alpha):
    """Involute function ``inv(a) = tan(a) - a`` (a in rad)."""
    return np.tan(alpha) - alpha


def inverse_involute(value):
    """The angle a in [0, pi/2) with ``inv(a) = value`` (Newton from Cheng's start)."""
    v = float(value)
    if not (math.isfinite(v) and v >= 0):
        raise GearParameterError("involute value", value, "a finite number >= 0")
    if v == 0:
        return 0.0
    a = (3.0 * v) ** (1.0 / 3.0) if v < 0.1 else math.atan(v) + 0.5  # inv ~ a^3 / 3
    a = min(a, 1.5)
    for _ in range(60):
        f = math.tan(a) - a - v
        da = f / math.tan(a) ** 2
        a -= da
        if abs(da) < 1e-15:
            break
    return a


def _num(name, value, low=None, strict=False, high=None):
    """The gearbox description's number check, with an upper limit."""
    v = _number(name, value, low, strict)
    if high is not None and v > high:
        raise GearParameterError(name, value, f"<= {high:g}")
    return v


@dataclass(frozen=True)
class TipRelief:
    """Profile modification at the tooth tip.

    Parameters
    ----------
    amount : float
        Material removed at the tip, measured along the line of action (m), C_a.
    length : float
        Roll length over which the relief grows from zero to `amount`, measured along
        the line of action from the tip (m), L_a.
    shape : {"linear", "parabolic"}
        Growth of the relief with the distance into the relieved zone.
    """

    amount: float
    length: float
    shape: str = "linear"

    def __post_init__(self):
        object.__setattr__(self, "amount", _num("tip_relief.amount", self.amount, 0.0))
        object.__setattr__(self, "length", _num("tip_relief.length", self.length, 0.0, strict=True))
        if self.shape not in ("linear", "parabolic"):
            raise GearParameterError("tip_relief.shape", self.shape, "'linear' or 'parabolic'")

    def gap(self, depth):
        """Relief (m) at `depth` (m) into the relieved zone (0 where it starts)."""
        x = np.clip(np.asarray(depth, dtype=float) / self.length, 0.0, None)
        return self.amount * (x if self.shape == "linear" else x * x)


@dataclass(frozen=True)
class SpurGear:
    """An involute spur gear cut with a standard rack (SI units, angles in degrees).

    Parameters
    ----------
    teeth : int
    module : float
        m (m).
    pressure_angle : float
        Reference pressure angle (degrees), default 20.
    face_width : float
        b (m), required.
    profile_shift : float
        Profile shift coefficient x (in modules).
    addendum, dedendum : float
        Addendum and dedendum coefficients of the basic rack (in modules), 1.0 and 1.25.
    tip_relief : TipRelief or (amount, length), optional
        Linear tip relief (m, m along the line of action), or a :class:`TipRelief`.
    bore_diameter : float
        Bore (shaft seat) diameter (m); 0 for a solid blank. The potential-energy
        stiffness takes the gear body as Sainsot et al.'s (2004) rim **clamped at this
        bore on a rigid shaft**: a larger bore (a thinner rim on a rigid shaft) stiffens
        the mesh. A solid blank has no bore: it is held by its shaft, taken as a seat of
        ``DEFAULT_SEAT_RATIO = 0.5`` of the root diameter (:attr:`seat_diameter`, said in
        ``MeshStiffness.notes``); a gearbox gives its gears the shaft's diameter. The fit
        covers ``h_f = r_f / r_int`` in [1.4, 7]; outside it (a small bore) ``h_f`` is
        clamped to the range with a :class:`gearmbs.GearUnitWarning` and a note.
    E, poisson, density : float
        Young's modulus (Pa), Poisson's ratio and density (kg/m^3) of the gear. The
        default E = 206 GPa is ISO 6336-1's steel reference, so ISO's ``E / E_st`` is 1
        for steel and both methods describe the same material.
    thickness_reduction : float
        Circular tooth-thickness allowance at the reference circle (m); it opens backlash.
    cutter_tip_radius : float, optional
        Tip radius of the generating rack (m); default the full radius
        ``(dedendum - addendum) m / (1 - sin(alpha))``, which makes the fillet (a trochoid)
        meet the root circle tangentially.
    rim_thickness, web_thickness : float, optional
        A rim on a web instead of a solid disc (m, both or neither): the rim's radial
        thickness s_R below the root circle and the web's axial thickness b_s. Both
        methods soften the solid-disc mesh by ISO 6336-1's blank factor
        ``C_R = 1 + ln(b_s / b) / (5 exp(s_R / (5 m)))`` (:func:`rim_factor`), fitted for
        ``0.2 <= b_s / b <= 1.2`` and ``s_R >= m`` (clamped there, with a warning).

    Examples
    --------
    >>> g = SpurGear(teeth=25, module=4e-3, face_width=0.02)
    >>> round(g.pitch_radius, 6), round(g.base_pitch * 1e3, 4)
    (0.05, 11.8085)
    """

    teeth: int
    module: float
    pressure_angle: float = 20.0
    face_width: float = None
    profile_shift: float = 0.0
    addendum: float = 1.0
    dedendum: float = 1.25
    tip_relief: object = None
    bore_diameter: float = 0.0
    E: float = ISO_STEEL_E * 1e6
    poisson: float = 0.3
    density: float = 7850.0
    thickness_reduction: float = 0.0
    cutter_tip_radius: float = None
    rim_thickness: float = None
    web_thickness: float = None

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        set_("teeth", check_whole("teeth", self.teeth, 5, "an integer tooth number >= 5"))
        set_("module", _num("module", self.module, 0.0, strict=True))
        if self.module > 0.1:
            raise GearParameterError("module", self.module, "a module in m (<= 0.1 m; 4 mm is 4e-3)")
        a = _num("pressure_angle", self.pressure_angle)
        if not 10.0 <= a <= 35.0:
            hint = " (it is in degrees, not rad)" if 0 < a < 1 else ""
            raise GearParameterError("pressure_angle", a, f"in [10, 35] degrees{hint}")
        set_("pressure_angle", a)
        if self.face_width is None:
            raise GearParameterError("face_width", None, "a face width in m (required)")
        set_("face_width", _num("face_width", self.face_width, 0.0, strict=True))
        set_("profile_shift", _num("profile_shift", self.profile_shift, -1.0, high=2.0))
        set_("addendum", _num("addendum", self.addendum, 0.0, strict=True, high=2.0))
        set_("dedendum", _num("dedendum", self.dedendum, 0.0, strict=True, high=2.5))
        set_("bore_diameter", _num("bore_diameter", self.bore_diameter, 0.0))
        set_("E", _num("E", self.E, 0.0, strict=True))
        set_("poisson", _num("poisson", self.poisson, 0.0, high=0.5 - 1e-9))
        set_("density", _num("density", self.density, 0.0, strict=True))
        set_("thickness_reduction", _num("thickness_reduction", self.thickness_reduction, 0.0))
        full = (self.dedendum - self.addendum) * self.module / (1 - math.sin(self.alpha))
        rho = full if self.cutter_tip_radius is None else _num(
            "cutter_tip_radius", self.cutter_tip_radius, 0.0, high=full)  # fmt: skip
        set_("cutter_tip_radius", rho)
        tr = self.tip_relief
        if tr is not None and not isinstance(tr, TipRelief):
            try:
                tr = TipRelief(*tr)
            except TypeError:
                raise GearParameterError("tip_relief", tr,
                                         "a TipRelief or an (amount, length) pair in m") from None  # fmt: skip
        set_("tip_relief", tr)
        if (self.rim_thickness is None) != (self.web_thickness is None):
            missing = "web_thickness" if self.web_thickness is None else "rim_thickness"
            raise GearParameterError(missing, None, "given with the other (a rim on a web "
                                     "needs both, in m)")  # fmt: skip
        if self.rim_thickness is not None:
            set_("rim_thickness", _num("rim_thickness", self.rim_thickness, 0.0, strict=True))
            set_("web_thickness", _num("web_thickness", self.web_thickness, 0.0, strict=True))
        if self.root_radius <= 0:
            raise GearParameterError("dedendum", self.dedendum,
                                     f"a dedendum leaving a root circle (root radius {self.root_radius:g} m)")  # fmt: skip
        if self.bore_diameter >= 2 * self.root_radius * 0.95:
            raise GearParameterError("bore_diameter", self.bore_diameter,
                                     f"< 95 % of the root diameter {2 * self.root_radius:g} m")  # fmt: skip
        if self.tip_half_angle <= 0:
            raise GearParameterError("profile_shift", self.profile_shift,
                                     "a shift that keeps the tooth tip thicker than zero (the tooth is pointed)")  # fmt: skip
        if self.tooth_thickness <= 0:
            raise GearParameterError("thickness_reduction", self.thickness_reduction,
                                     f"less than the tooth thickness {self.tooth_thickness + self.thickness_reduction:g} m")  # fmt: skip

    # -- radii and pitches --------------------------------------------------------------
    @property
    def alpha(self):
        """Reference pressure angle (rad)."""
        return math.radians(self.pressure_angle)

    @property
    def pitch_radius(self):
        """Reference radius ``m z / 2`` (m)."""
        return self.module * self.teeth / 2.0

    @property
    def base_radius(self):
        """Base radius ``r cos(alpha)`` (m)."""
        return self.pitch_radius * math.cos(self.alpha)

    @property
    def tip_radius(self):
        """Tip radius ``r + m (h_a + x)`` (m), without tip shortening."""
        return self.pitch_radius + self.module * (self.addendum + self.profile_shift)

    @property
    def root_radius(self):
        """Root radius ``r - m (h_f - x)`` (m)."""
        return self.pitch_radius - self.module * (self.dedendum - self.profile_shift)

    @property
    def base_pitch(self):
        """Base pitch ``pi m cos(alpha)`` (m), the distance between teeth on the line of action."""
        return math.pi * self.module * math.cos(self.alpha)

    @property
    def tooth_thickness(self):
        """Circular tooth thickness at the reference circle ``m (pi/2 + 2 x tan a)`` less the allowance (m)."""
        return (self.module * (math.pi / 2 + 2 * self.profile_shift * math.tan(self.alpha))
                - self.thickness_reduction)  # fmt: skip

    @property
    def base_half_angle(self):
        """Half angle of the tooth at the base circle ``s / (2 r) + inv(alpha)`` (rad)."""
        return self.tooth_thickness / (2 * self.pitch_radius) + float(involute(self.alpha))

    def half_angle_at(self, radius):
        """Half angle (rad) subtended by the tooth at `radius` on the involute (>= base radius)."""
        a = np.arccos(self.base_radius / np.asarray(radius, dtype=float))
        return self.base_half_angle - involute(a)

    def thickness_at(self, radius):
        """Circular tooth thickness (m) at `radius` (>= base radius)."""
        return 2.0 * np.asarray(radius, dtype=float) * self.half_angle_at(radius)

    @property
    def tip_half_angle(self):
        """Half angle of the tooth at the tip circle (rad); <= 0 means a pointed tooth."""
        return float(self.half_angle_at(self.tip_radius))

    @property
    def undercut(self):
        """True when the generating rack cuts into the involute below the base circle."""
        return self._flank_depth / math.sin(self.alpha) > self.base_radius * math.tan(self.alpha)

    @property
    def _flank_depth(self):
        # depth below the reference circle where the rack's straight flank ends (its tip round starts)
        return ((self.dedendum - self.profile_shift) * self.module
                - self.cutter_tip_radius * (1 - math.sin(self.alpha)))  # fmt: skip

    @property
    def form_radius(self):
        """Radius where the generated involute flank starts (m): the rack's straight flank
        ends there and its tip round cuts the fillet below (the base radius if undercut)."""
        rb, a = self.base_radius, self.alpha
        g = rb * math.tan(a) - self._flank_depth / math.sin(a)
        return math.hypot(rb, g) if g > 0 else rb

    def fillet(self, gamma):
        """Points of the fillet (a trochoid) cut by the rack's tip round, by its normal angle.

        `gamma` runs from pi/2 (on the root circle) to alpha (where the fillet meets the
        involute). Returns ``(h, y)``: half thickness and distance from the gear centre
        along the tooth centreline (m). The tip round's centre sits ``a`` inside the
        reference circle and ``b`` from the tooth centreline, ``a = (h_f - x) m - rho``,
        ``b = pi m / 4 + (h_f m - rho) tan(alpha) + rho / cos(alpha) - allowance / 2``; the
        gear turns by ``phi = (a / tan(gamma) + b) / r`` while the rack rolls.
        """
        g = np.asarray(gamma, dtype=float)
        m, a_, r = self.module, self.alpha, self.pitch_radius
        rho = self.cutter_tip_radius
        a1 = (self.dedendum - self.profile_shift) * m - rho
        b1 = (math.pi * m / 4 + (self.dedendum * m - rho) * math.tan(a_) + rho / math.cos(a_)
              - self.thickness_reduction / 2)  # fmt: skip
        phi = (a1 / np.tan(g) + b1) / r
        lever = a1 / np.sin(g) + rho
        return r * np.sin(phi) - lever * np.cos(g - phi), r * np.cos(phi) - lever * np.sin(g - phi)

    @property
    def root_half_angle(self):
        """Angle (rad) between the tooth centreline and the fillet's end on the root circle."""
        h, y = self.fillet(math.pi / 2)
        return float(math.atan2(h, y))

    # -- blank ---------------------------------------------------------------------------
    @property
    def seat_diameter(self):
        """Diameter (m) where the body is clamped for the fillet foundation: the bore, or
        ``DEFAULT_SEAT_RATIO`` of the root diameter for a solid blank."""
        if self.bore_diameter > 0:
            return self.bore_diameter
        return DEFAULT_SEAT_RATIO * 2 * self.root_radius

    @property
    def mass(self):
        """Blank mass (kg): a cylinder of the reference diameter less the bore.

        The teeth above the reference circle roughly fill the gaps below it, so the
        reference cylinder is the usual blank estimate (within a few per cent).
        """
        ri = self.bore_diameter / 2
        return self.density * math.pi * (self.pitch_radius**2 - ri**2) * self.face_width

    @property
    def inertia(self):
        """Polar moment of inertia of the blank (kg m^2), ``m (r^2 + r_i^2) / 2``."""
        ri = self.bore_diameter / 2
        return self.mass * (self.pitch_radius**2 + ri**2) / 2

    @property
    def diametral_inertia(self):
        """Inertia about a diameter (kg m^2), ``I_p / 2 + m b^2 / 12``."""
        return self.inertia / 2 + self.mass * self.face_width**2 / 12

    def as_gear(self, inertia=None):
        """The :class:`gearmbs.Gear` of the torsional models (inertia from the blank by default)."""
        from ..pair.params import Gear

        return Gear(z=self.teeth, module=self.module, face_width=self.face_width,
                    inertia=self.inertia if inertia is None else inertia,
                    pressure_angle=self.alpha)  # fmt: skip


#: above this helix angle (degrees) a gear is unusual: a warning, not an error
HELIX_WARN_DEG = 45.0
#: helix angles (degrees) from this on are refused
HELIX_MAX_DEG = 75.0


@dataclass(frozen=True)
class HelicalGear:
    """An involute helical gear cut with a standard rack in the normal section (ISO 21771).

    Parameters
    ----------
    teeth : int
    normal_module : float
        m_n (m).
    pressure_angle : float
        Normal pressure angle alpha_n (degrees), default 20.
    helix_angle : float
        Reference helix angle beta (degrees): positive right hand, negative left hand;
        0 is a spur gear. Beyond 45 degrees a :class:`gearmbs.GearUnitWarning`; 75 and
        more are refused.
    face_width : float
        b (m), required.
    profile_shift, addendum, dedendum : float
        In normal modules (x, h_aP*, h_fP*).
    tip_relief, bore_diameter, E, poisson, density, cutter_tip_radius : optional
        As :class:`SpurGear`; the tip relief is measured along the transverse line of
        action, the cutter tip radius in the normal section.
    thickness_reduction : float
        Normal tooth-thickness allowance at the reference circle (m).

    Notes
    -----
    The transverse section is an involute spur gear (:attr:`transverse`) of module
    ``m_t = m_n / cos(beta)``, pressure angle ``alpha_t = atan(tan(alpha_n) / cos(beta))``,
    shift, addendum and dedendum coefficients ``x cos(beta)``, ... (the same lengths),
    tooth-thickness allowance ``/ cos(beta)`` and cutter tip radius ``/ cos(beta)^2``
    (the curvature of the normal rack's tip round seen in the transverse plane, at its
    lowest point), at most the transverse rack's full round.

    Examples
    --------
    >>> g = HelicalGear(teeth=20, normal_module=3e-3, helix_angle=15.0, face_width=0.03)
    >>> round(g.transverse_module * 1e3, 6), round(g.base_helix_angle_deg, 4)
    (3.105829, 14.0761)
    """

    teeth: int
    normal_module: float
    pressure_angle: float = 20.0
    helix_angle: float = 0.0
    face_width: float = None
    profile_shift: float = 0.0
    addendum: float = 1.0
    dedendum: float = 1.25
    tip_relief: object = None
    bore_diameter: float = 0.0
    E: float = ISO_STEEL_E * 1e6
    poisson: float = 0.3
    density: float = 7850.0
    thickness_reduction: float = 0.0
    cutter_tip_radius: float = None
    rim_thickness: float = None
    web_thickness: float = None

    def __post_init__(self):
        b = _num("helix_angle", self.helix_angle)
        if abs(b) >= HELIX_MAX_DEG:
            hint = " (it is in degrees, not rad)" if 0 < abs(b) < 1.3 else ""
            raise GearParameterError("helix_angle", self.helix_angle,
                                     f"|beta| < {HELIX_MAX_DEG:g} degrees{hint}")  # fmt: skip
        if abs(b) > HELIX_WARN_DEG:
            warnings.warn(f"`helix_angle` = {b!r} degrees is unusual for a helical gear (usually "
                          f"0 to {HELIX_WARN_DEG:g}): the axial force F_t tan(beta) exceeds the "
                          "tangential one", GearUnitWarning, stacklevel=3)  # fmt: skip
        object.__setattr__(self, "helix_angle", b)
        # the transverse section validates every other field, with the normal names
        try:
            spur = self._transverse()
        except GearParameterError as exc:
            name = {"module": "normal_module"}.get(exc.name, exc.name)
            raise GearParameterError(name, getattr(self, name, exc.value), exc.allowed) from None
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        set_("normal_module", _num("normal_module", self.normal_module, 0.0, strict=True))
        set_("pressure_angle", _num("pressure_angle", self.pressure_angle))
        for k in ("profile_shift", "addendum", "dedendum", "thickness_reduction"):
            set_(k, float(getattr(self, k)))
        for k in ("teeth", "face_width", "tip_relief", "bore_diameter", "E", "poisson", "density",
                  "rim_thickness", "web_thickness"):  # fmt: skip
            set_(k, getattr(spur, k))  # validated by the transverse section, the same quantity
        set_("_spur", spur)

    def _transverse(self):
        if self.helix_angle == 0.0:  # exactly the spur gear
            return SpurGear(self.teeth, self.normal_module, self.pressure_angle, self.face_width,
                            self.profile_shift, self.addendum, self.dedendum, self.tip_relief,
                            self.bore_diameter, self.E, self.poisson, self.density,
                            self.thickness_reduction, self.cutter_tip_radius,
                            self.rim_thickness, self.web_thickness)  # fmt: skip
        mn = _num("normal_module", self.normal_module, 0.0, strict=True)
        an = _num("pressure_angle", self.pressure_angle)
        if not 10.0 <= an <= 35.0:
            raise GearParameterError("pressure_angle", an, "in [10, 35] degrees")
        cb = math.cos(math.radians(self.helix_angle))
        at = math.degrees(math.atan(math.tan(math.radians(an)) / cb))
        shift = _num("profile_shift", self.profile_shift, -1.0, high=2.0)
        ha = _num("addendum", self.addendum, 0.0, strict=True, high=2.0)
        hf = _num("dedendum", self.dedendum, 0.0, strict=True, high=2.5)
        red = _num("thickness_reduction", self.thickness_reduction, 0.0)
        rho = self.cutter_tip_radius
        if rho is None:  # the full radius of the normal rack
            rho = (hf - ha) * mn / (1 - math.sin(math.radians(an)))
        rho = _num("cutter_tip_radius", rho, 0.0)
        full_t = (hf * cb - ha * cb) * (mn / cb) / (1 - math.sin(math.radians(at)))  # as SpurGear
        return SpurGear(self.teeth, mn / cb, at, self.face_width, shift * cb, ha * cb, hf * cb,
                        self.tip_relief, self.bore_diameter, self.E, self.poisson, self.density,
                        red / cb, min(rho / cb**2, full_t), self.rim_thickness,
                        self.web_thickness)  # fmt: skip

    @property
    def transverse(self):
        """The transverse section as a :class:`SpurGear` (exactly the spur gear at beta = 0)."""
        return self._spur

    @property
    def beta(self):
        """Helix angle (rad), signed by the hand."""
        return math.radians(self.helix_angle)

    @property
    def hand(self):
        """``"right"``, ``"left"`` or ``"spur"``."""
        return "right" if self.helix_angle > 0 else "left" if self.helix_angle < 0 else "spur"

    @property
    def transverse_module(self):
        """``m_t = m_n / cos(beta)`` (m)."""
        return self._spur.module

    @property
    def normal_pressure_angle(self):
        """alpha_n (rad)."""
        return math.radians(self.pressure_angle)

    @property
    def transverse_pressure_angle(self):
        """``alpha_t = atan(tan(alpha_n) / cos(beta))`` (rad)."""
        return self._spur.alpha

    @property
    def base_helix_angle(self):
        """Base helix angle ``beta_b = atan(tan(beta) cos(alpha_t))`` (rad), signed."""
        return math.atan(math.tan(self.beta) * math.cos(self.transverse_pressure_angle))

    @property
    def base_helix_angle_deg(self):
        return math.degrees(self.base_helix_angle)

    @property
    def lead(self):
        """Lead of the helix ``pi d / tan(beta)`` (m); inf for spur."""
        if self.beta == 0:
            return math.inf
        return 2 * math.pi * self.pitch_radius / math.tan(abs(self.beta))

    def __getattr__(self, name):
        # radii, pitches, thicknesses, blank mass and inertia: those of the transverse section
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self.__dict__["_spur"], name)


# -- the tooth as a non-uniform cantilever ----------------------------------------------
def cantilever_compliance(x, weights, half_thickness, x_load, y_load, beta, face_width, E, poisson):
    """Compliances (m/N) of a cantilever tooth under a unit force, by potential energy.

    The tooth is clamped at the smallest `x` and loaded at ``(x_load, y_load)`` (position
    along the centreline, lateral offset) by a unit force at angle `beta` to the normal of
    the centreline, with components ``cos(beta)`` (bending, shear) and ``sin(beta)``
    (compression along the centreline). Sections ``(x, half_thickness)`` with quadrature
    `weights` (the integral of g over the beam is ``sum(weights * g(x))``). Energies:
    bending ``M^2 / (2 E I)``, shear ``1.2 V^2 / (2 G A)``, compression ``N^2 / (2 E A)``
    with ``M = cos(beta) (x_load - x) - sin(beta) y_load`` (Tian 2004).

    Arrays with leading axes (and `x_load`, `y_load`, `beta` broadcasting against them
    with a trailing axis of 1) give one result per load case.

    Returns
    -------
    dict with ``bending``, ``shear``, ``axial`` (m/N): ``1/k = 2 U / F^2``.
    """
    h = np.asarray(half_thickness, dtype=float)
    area = 2.0 * h * face_width
    moment_of_area = (2.0 * h) ** 3 * face_width / 12.0
    c, s = np.cos(beta), np.sin(beta)
    G = E / (2.0 * (1.0 + poisson))
    arm = c * (x_load - np.asarray(x)) - s * y_load
    # the sums run over the last axis: leading axes are independent load cases
    return {
        "bending": np.sum(weights * arm**2 / (E * moment_of_area), axis=-1),
        "shear": np.sum(weights * SHEAR_FACTOR * c**2 / (G * area), axis=-1),
        "axial": np.sum(weights * s**2 / (E * area), axis=-1),
    }


def hertz_compliance(face_width, E1, poisson1, E2, poisson2):
    """Hertzian contact compliance of a line contact (m/N), load independent (Yang and Sun 1985).

    ``1/k_h = (2 / (pi b)) [(1 - nu1^2)/E1 + (1 - nu2^2)/E2]``; for one material
    ``4 (1 - nu^2) / (pi E b)``.
    """
    return 2.0 / (math.pi * face_width) * ((1 - poisson1**2) / E1 + (1 - poisson2**2) / E2)


def fillet_foundation_compliance(gear, beta, u_f, half_thickness_root, notes=None):
    """Fillet-foundation compliance (m/N) of Sainsot et al. (2004).

    Boundary assumption: the rim is clamped at the bore (radius ``r_int``) on a rigid
    shaft; outside the fit's ``h_f = r_f / r_int`` in [1.4, 7] (a solid blank, a small
    bore) ``h_f`` is clamped to the range, with a :class:`gearmbs.GearUnitWarning`.

    ``1/k_f = cos^2(beta) / (E b) [L* (u_f/S_f)^2 + M* (u_f/S_f) + P* (1 + Q* tan^2 beta)]``
    with ``S_f`` the root thickness, ``u_f`` the distance from the root circle to where
    the force line crosses the tooth centreline, and ``L*, M*, P*, Q*`` the fitted
    polynomials in the root half angle ``theta_f`` and ``h_f = r_f / r_int``.
    """
    rf = gear.root_radius
    S_f = 2.0 * half_thickness_root
    theta_f = half_thickness_root / rf
    r_int = gear.seat_diameter / 2
    lo, hi = SAINSOT_HF_RANGE
    h_f = rf / r_int
    if gear.bore_diameter == 0 and notes is not None:
        notes.append(f"fillet foundation of the z = {gear.teeth} gear: a solid blank, clamped on "
                     f"an assumed shaft seat of {DEFAULT_SEAT_RATIO:g} x the root diameter "
                     f"({gear.seat_diameter:.4g} m); give bore_diameter = the shaft's")  # fmt: skip
    if not lo <= h_f <= hi:
        clipped = min(max(h_f, lo), hi)
        msg = (f"fillet foundation of the z = {gear.teeth} gear: h_f = r_f/r_int = {h_f:.3g} is "
               f"outside Sainsot's fit range {lo}..{hi} (rim clamped at the bore on a rigid "
               f"shaft); h_f = {clipped:g} used, an extrapolation")  # fmt: skip
        if notes is not None:
            notes.append(msg)
        warnings.warn(msg, GearUnitWarning, stacklevel=3)
        h_f = clipped
    vals = [A / theta_f**2 + B * h_f**2 + C * h_f / theta_f + D / theta_f + Ecoef * h_f + F
            for A, B, C, D, Ecoef, F in SAINSOT_COEFFICIENTS]  # fmt: skip
    L, M, P, Q = vals
    ratio = np.asarray(u_f) / S_f
    return (np.cos(beta) ** 2 / (gear.E * gear.face_width)
            * (L * ratio**2 + M * ratio + P * (1.0 + Q * np.tan(beta) ** 2)))  # fmt: skip


def rim_factor(gear, notes=None):
    """ISO 6336-1's blank factor C_R of `gear`: 1 for a solid disc, else
    ``1 + ln(b_s / b) / (5 exp(s_R / (5 m_n)))`` with ``b_s / b`` clamped to [0.2, 1.2] and
    ``s_R / m_n >= 1`` (a :class:`gearmbs.GearUnitWarning` where clamped: the fit is
    extrapolated). ``m_n`` is the normal module (the transverse one for spur gears)."""
    if gear.rim_thickness is None:
        return 1.0
    b = gear.face_width
    mn = getattr(gear, "normal_module", gear.module)
    bs, sR = gear.web_thickness / b, gear.rim_thickness / mn
    lo, hi = ISO_WEB_RANGE
    if not (lo <= bs <= hi and sR >= ISO_RIM_MIN):
        msg = (f"rim factor C_R of the z = {gear.teeth} gear: b_s/b = {bs:.3g}, s_R/m_n = {sR:.3g} "
               f"outside ISO 6336-1's fit ({lo} <= b_s/b <= {hi}, s_R/m_n >= {ISO_RIM_MIN:g}); "
               "clamped there, an extrapolation")  # fmt: skip
        warnings.warn(msg, GearUnitWarning, stacklevel=3)
        if notes is not None:
            notes.append(msg)
    bs, sR = min(max(bs, lo), hi), max(sR, ISO_RIM_MIN)
    return 1.0 + math.log(bs) / (5.0 * math.exp(sR / 5.0))


def pair_rim_factor(g1, g2, notes=None):
    """The pair's blank factor: ``1 / C_R = 1 + sum_i (1 / C_R,i - 1)`` (ISO's C_R when one
    gear has a rim on a web; both webbed add their compliances)."""
    return 1.0 / (1.0 + sum(1.0 / rim_factor(g, notes) - 1.0 for g in (g1, g2)))


ROOTS = ("trochoid", "straight", "base-circle")


def tooth_compliance(gear, roll, points=40, notes=None, root="trochoid"):
    """Compliance terms (m/N) of one tooth of `gear` loaded at roll angle `roll` (rad).

    The roll angle is the tangent of the pressure angle at the contact point (its roll
    length divided by the base radius). The tooth is a cantilever of the involute flank
    on a root part, by `root`:

    - ``"trochoid"`` (default): the fillet the rack's tip round cuts
      (:meth:`SpurGear.fillet`), from the root circle up to the involute's start
      (Ma et al. 2014); Sainsot's root angle is the fillet's on the root circle.
    - ``"straight"``: the base-circle thickness extended straight down to the root circle.
    - ``"base-circle"``: clamped on the base circle, nothing below it (Yang and Lin 1987,
      Tian 2004); Sainsot's root angle is the base half angle.

    Each part is integrated with `points` Gauss-Legendre points.

    Returns
    -------
    dict with ``bending``, ``shear``, ``axial``, ``foundation`` (m/N).
    """
    if root not in ROOTS:
        raise GearParameterError("root", root, f"one of {ROOTS}")
    scalar = np.ndim(roll) == 0
    roll = np.atleast_1d(np.asarray(roll, dtype=float))[:, None]  # (n, 1): one row per load
    rb, psi_b = gear.base_radius, gear.base_half_angle
    b, E, nu = gear.face_width, gear.E, gear.poisson
    rf = gear.root_radius
    # the contact point: radius, angle from the centreline, position and half thickness
    r_c = rb * np.hypot(1.0, roll)
    ang_c = psi_b - (roll - np.arctan(roll))
    x_c, y_c = r_c * np.cos(ang_c), r_c * np.sin(ang_c)
    beta = roll - psi_b  # force line against the normal of the centreline
    gx, gw = np.polynomial.legendre.leggauss(points)
    xs, ws, hs = [], [], []  # parts below the flank (the same for every load), then the flank
    roll_start = 0.0
    if root == "trochoid":
        if gear.undercut and notes is not None:
            notes.append(f"z = {gear.teeth}: the rack undercuts the involute; the fillet is "
                         "joined to the flank at the base circle")  # fmt: skip
        lo, hi = gear.alpha, math.pi / 2
        gam = lo + (hi - lo) * (gx + 1) / 2
        h_f, y_f = gear.fillet(gam)
        d = 1e-7
        dy = (gear.fillet(gam + d)[1] - gear.fillet(gam - d)[1]) / (2 * d)
        xs.append(y_f)
        ws.append(gw * (hi - lo) / 2 * np.abs(dy))
        hs.append(h_f)
        roll_start = math.sqrt(max((gear.form_radius / rb) ** 2 - 1.0, 0.0))
        h_root = rf * gear.root_half_angle
    elif root == "straight" and rf < rb:  # the base thickness down to the root circle
        h_b = rb * math.sin(psi_b)
        x0, x1 = math.sqrt(max(rf**2 - h_b**2, 0.0)), rb * math.cos(psi_b)
        xs.append(x0 + (x1 - x0) * (gx + 1) / 2)
        ws.append(gw * (x1 - x0) / 2)
        hs.append(np.full(points, h_b))
        h_root = h_b
    elif rf < rb:  # clamped on the base circle
        h_root = rb * math.sin(psi_b)
    else:  # the flank starts on the root circle
        roll_start = math.sqrt((rf / rb) ** 2 - 1.0)
        h_root = rf * math.sin(psi_b - (roll_start - math.atan(roll_start)))
    n = roll.shape[0]
    xs = [np.broadcast_to(v, (n, points)) for v in xs]
    ws = [np.broadcast_to(v, (n, points)) for v in ws]
    hs = [np.broadcast_to(v, (n, points)) for v in hs]
    span = np.clip(roll - roll_start, 0.0, None)  # the flank from its start to the contact
    t = roll_start + span * (gx + 1) / 2
    r = rb * np.sqrt(1 + t * t)
    ang = psi_b - (t - np.arctan(t))
    dr = rb * t / np.sqrt(1 + t * t)
    dang = -t * t / (1 + t * t)
    dx = dr * np.cos(ang) - r * np.sin(ang) * dang  # dx/dt along the centreline
    xs.append(r * np.cos(ang))
    ws.append(gw * span / 2 * dx)
    hs.append(r * np.sin(ang))
    x, w, h = (np.concatenate(v, axis=1) for v in (xs, ws, hs))
    terms = cantilever_compliance(x, w, h, x_c, y_c, beta, b, E, nu)
    # where the force line crosses the centreline, measured from the root circle
    u_f = (x_c - y_c * np.tan(beta)) - rf
    terms["foundation"] = fillet_foundation_compliance(gear, beta, u_f, h_root, notes)[:, 0]
    if scalar:
        return {k: float(np.ravel(v)[0]) for k, v in terms.items()}
    return terms


# -- results ----------------------------------------------------------------------------
def _harmonics_of(values, n):
    """``(a_j, phi_j)`` of samples over one period: ``values ~ mean + sum a_j cos(j x + phi_j)``."""
    c = np.fft.rfft(values) / len(values)
    n = min(n, (len(values) - 1) // 2)  # below Nyquist, where 2|c_j| is the amplitude
    return tuple((float(2 * abs(c[j])), float(np.angle(c[j]))) for j in range(1, n + 1))


def _zones_of(pairs, angle):
    zones, start = [], 0
    for i in range(1, len(pairs) + 1):
        if i == len(pairs) or pairs[i] != pairs[start]:
            end = angle[i] if i < len(pairs) else 2 * angle[-1] - angle[-2]
            zones.append((float(angle[start]), float(end), int(pairs[start])))
            start = i
    return tuple(zones)


@dataclass(frozen=True)
class MeshStiffness(Result):
    """Mesh stiffness over one base pitch of gear 1's rotation.

    Attributes
    ----------
    method : str
    angle : ndarray
        Gear 1's rotation over one base pitch, ``[0, 2 pi / z1)`` (rad).
    k : ndarray
        Mesh stiffness along the line of action (N/m) at `angle`.
    mean, min, max : float
        N/m.
    harmonics : tuple of (k_n, phi_n)
        As :func:`gearmbs.fourier_series` takes them, with phase ``n z1 theta``.
    pairs : ndarray of int
        Tooth pairs in contact at `angle`.
    zones : tuple of (start, end, pairs)
        Single- and double-contact intervals of `angle` (rad).
    components : dict of ndarray
        Potential-energy method: compliance of each term summed over the two teeth of the
        pair entering at angle 0, per pair along its passage (m/N); ISO: empty.
    details : dict
        Intermediate values (ISO: q', c'_th, C_M, C_R, C_B, c', c_gamma_alpha, ...).
    notes : tuple of str
        Validity limits met or exceeded, simplifications used.
    """

    method: str
    angle: np.ndarray
    k: np.ndarray
    harmonics: tuple
    pairs: np.ndarray
    zones: tuple
    teeth: int
    torque: float = None
    components: dict = field(default_factory=dict)
    details: dict = field(default_factory=dict)
    notes: tuple = ()

    @property
    def mean(self):
        return float(np.mean(self.k))

    @property
    def min(self):
        return float(np.min(self.k))

    @property
    def max(self):
        return float(np.max(self.k))

    @property
    def fluctuation(self):
        """First-harmonic amplitude over the mean, the sigma of Eq. 17-18."""
        return self.harmonics[0][0] / self.mean if self.harmonics else 0.0

    def series(self, harmonics=None):
        """``(mean, harmonics)`` keeping the first `harmonics` terms (all by default)."""
        h = self.harmonics if harmonics is None else self.harmonics[:harmonics]
        return self.mean, h

    def evaluate(self, angle, harmonics=None):
        """The Fourier series at gear 1's rotation `angle` (rad)."""
        mean, h = self.series(harmonics)
        return fourier_series(self.teeth * np.asarray(angle, dtype=float), h, mean)

    def to_dict(self):
        return {"method": self.method, "mean": self.mean, "min": self.min, "max": self.max,
                "torque": self.torque, "harmonics": [list(h) for h in self.harmonics],
                "zones": [list(z) for z in self.zones], "details": self.details,
                "notes": list(self.notes)}  # fmt: skip

    def to_csv(self, path):
        from ..io import save_csv

        cols = {"angle_rad": self.angle, "k_N_per_m": self.k, "pairs": self.pairs}
        return save_csv(path, cols, f"gearmbs mesh stiffness ({self.method}); mean {self.mean:.6g} N/m")

    def to_npz(self, path):
        from ..io import save_npz

        return save_npz(path, {"angle": self.angle, "k": self.k, "pairs": self.pairs},
                        **self.to_dict())  # fmt: skip

    def plot(self, harmonics=12):
        from ..plotting import plot_mesh_stiffness

        return plot_mesh_stiffness(self, harmonics=harmonics)


@dataclass(frozen=True)
class TransmissionError(Result):
    """Loaded static transmission error over one base pitch of gear 1's rotation.

    Attributes
    ----------
    angle : ndarray
        Gear 1's rotation (rad), as :attr:`MeshStiffness.angle`.
    te : ndarray
        Static transmission error along the line of action (m): the approach of the gear
        bodies, positive in the loaded direction.
    load_share : ndarray, shape (n, pairs)
        Share of the normal force carried by each pair (pair 0 entered at angle 0,
        pair i entered i base pitches earlier).
    k_tangent : ndarray
        Stiffness of the pairs in contact (N/m): ``dF / d te``.
    force : float
        Normal force along the line of action (N).
    model_error : ndarray
        The error ``e`` for the dynamic models: ``te - F / k_tangent``, so that the
        static solution of ``k (x - e) = F`` is the loaded transmission error.
    slices : int
        Face-width slices; ``load_share`` has ``slices`` blocks of pair columns.
    face_width : float
        b (m), for the load per unit width.
    """

    angle: np.ndarray
    te: np.ndarray
    load_share: np.ndarray
    k_tangent: np.ndarray
    force: float
    torque: float
    model_error: np.ndarray
    teeth: int
    base_radius: float
    slices: int = 1
    face_width: float = None

    @property
    def mean(self):
        return float(np.mean(self.te))

    @property
    def slice_load(self):
        """Force on each face-width slice over the mesh cycle (N), shape (n, slices)."""
        share = self.load_share.reshape(len(self.angle), self.slices, -1).sum(axis=2)
        return share * self.force

    @property
    def face_load_factor(self):
        """K_H_beta of the mesh cycle's mean load across the face: its largest load per
        unit width over the mean ``F / b`` (1 for an aligned, uncrowned mesh)."""
        return float(np.max(np.mean(self.slice_load, axis=0)) * self.slices / self.force)

    @property
    def peak_to_peak(self):
        return float(np.ptp(self.te))

    @property
    def angular(self):
        """Angular transmission error on gear 1 (rad): ``te / rb1``."""
        return self.te / self.base_radius

    def harmonics(self, n=10):
        """``(e_j, theta_j)`` of the fluctuating loaded TE (m, rad) as the error series takes them."""
        return _harmonics_of(self.te, n)

    def model_error_series(self, n=10):
        """``(mean, harmonics)`` of :attr:`model_error`: the error to give the dynamic models.

        Terms below 1e-9 of the mean TE are round-off (an unmodified profile leaves
        ``te - F/k`` at ~1e-21 m) and are dropped: such a mesh has no error at all.
        """
        floor = 1e-9 * abs(self.mean)
        mean = float(np.mean(self.model_error))
        h = tuple(x for x in _harmonics_of(self.model_error, n) if x[0] > floor)
        return (mean if abs(mean) > floor else 0.0), h

    def to_csv(self, path):
        from ..io import save_csv

        cols = {"angle_rad": self.angle, "te_m": self.te, "k_tangent_N_per_m": self.k_tangent,
                "model_error_m": self.model_error}  # fmt: skip
        for i in range(self.load_share.shape[1]):
            cols[f"load_share_pair{i}"] = self.load_share[:, i]
        return save_csv(path, cols, f"gearmbs loaded static TE; torque {self.torque:g} N m")

    def plot(self):
        from ..plotting import plot_transmission_error

        return plot_transmission_error(self)


# -- the pair ----------------------------------------------------------------------------
class GearPairGeometry:
    """Two external spur gears in mesh.

    Parameters
    ----------
    g1, g2 : SpurGear
        Driving gear (pinion) and driven gear; same module and pressure angle.
    centre_distance : float, optional
        Operating centre distance (m). Default: the tight-mesh (zero-backlash) centre
        distance of the profile shifts.
    backlash : float, optional
        Normal backlash along the line of action (m), overriding the one that follows
        from tooth thicknesses and centre distance (:attr:`geometric_backlash`).

    Examples
    --------
    >>> g1 = SpurGear(teeth=25, module=4e-3, face_width=0.02)
    >>> g2 = SpurGear(teeth=40, module=4e-3, face_width=0.02)
    >>> round(GearPairGeometry(g1, g2).contact_ratio, 4)
    1.6626
    """

    def __init__(self, g1, g2, centre_distance=None, backlash=None):
        self.helical = None
        if isinstance(g1, HelicalGear) or isinstance(g2, HelicalGear):
            self.helical = _helical_pair(g1, g2)
            g1, g2 = g1.transverse, g2.transverse
        for name, g in (("g1", g1), ("g2", g2)):
            if not isinstance(g, SpurGear):
                raise GearParameterError(name, g, "a gearmbs.geometry.SpurGear or HelicalGear")
        if not math.isclose(g1.module, g2.module, rel_tol=1e-12):
            raise GearParameterError("g2.module", g2.module, f"equal to g1.module = {g1.module:g} m")
        if not math.isclose(g1.pressure_angle, g2.pressure_angle, rel_tol=1e-12):
            raise GearParameterError("g2.pressure_angle", g2.pressure_angle,
                                     f"equal to g1.pressure_angle = {g1.pressure_angle:g} deg")  # fmt: skip
        self.g1, self.g2 = g1, g2
        m, alpha = g1.module, g1.alpha
        z1, z2 = g1.teeth, g2.teeth
        self.reference_centre_distance = m * (z1 + z2) / 2
        # tight mesh (zero backlash): s_w1 + s_w2 = p_w on the working pitch circles, i.e.
        # inv(a_w) = (z1 psi_b1 + z2 psi_b2 - pi) / (z1 + z2); for nominal thicknesses this
        # is inv(a) + 2 tan(a) (x1 + x2) / (z1 + z2)
        inv_tight = (z1 * g1.base_half_angle + z2 * g2.base_half_angle - math.pi) / (z1 + z2)
        self.tight_centre_distance = self._distance(max(inv_tight, 0.0))
        if centre_distance is None:  # nominal: the tight mesh of the unthinned teeth
            centre_distance = self._distance(float(involute(alpha)) + 2 * math.tan(alpha) * (
                g1.profile_shift + g2.profile_shift) / (z1 + z2))  # fmt: skip
        tight = self.tight_centre_distance
        a_w = _num("centre_distance", centre_distance, 0.0, strict=True)
        cos_w = self.reference_centre_distance * math.cos(alpha) / a_w
        if not cos_w < 1.0:
            raise GearParameterError("centre_distance", a_w,
                                     f"> the base-radius sum {g1.base_radius + g2.base_radius:g} m")  # fmt: skip
        self.centre_distance = a_w
        self.working_pressure_angle = math.acos(cos_w)  # rad
        inv_aw = float(involute(self.working_pressure_angle))
        # backlash from the thicknesses on the working pitch circles
        rw1 = g1.base_radius / cos_w
        sw1 = 2 * rw1 * (g1.base_half_angle - inv_aw)
        rw2 = g2.base_radius / cos_w
        sw2 = 2 * rw2 * (g2.base_half_angle - inv_aw)
        jt = 2 * math.pi * rw1 / z1 - sw1 - sw2
        jn = jt * cos_w
        if jn < -1e-12 * m:
            raise GearParameterError("centre_distance", a_w,
                                     f">= the tight-mesh centre distance {tight:.9g} m (the teeth "
                                     f"would interpenetrate by {-jn:.3g} m along the line of action)")  # fmt: skip
        # a tight mesh leaves round-off (helical: ~1e-18 m), not backlash
        self.geometric_backlash = jn if jn > 1e-12 * m else 0.0
        self.backlash = (self.geometric_backlash if backlash is None
                         else _num("backlash", backlash, 0.0))  # fmt: skip
        # path of contact on the line of action, from T1 (gear 1's tangency point)
        self.line_of_action = a_w * math.sin(self.working_pressure_angle)
        rho_a1 = math.sqrt(g1.tip_radius**2 - g1.base_radius**2)
        rho_a2 = math.sqrt(g2.tip_radius**2 - g2.base_radius**2)
        self.start_of_contact = self.line_of_action - rho_a2  # A, from T1
        self.end_of_contact = rho_a1  # E, from T1
        for g, name, rho in ((g1, "g1", self.start_of_contact),
                             (g2, "g2", self.line_of_action - self.end_of_contact)):  # fmt: skip
            rho_form = math.sqrt(max(g.form_radius**2 - g.base_radius**2, 0.0))
            if rho < rho_form - 1e-12:
                raise GearParameterError(f"{name}.teeth", g.teeth,
                                         "a geometry without involute interference: the mating tip "
                                         f"reaches below {name}'s usable flank (roll length "
                                         f"{rho:.4g} m < {rho_form:.4g} m); add profile shift")  # fmt: skip
        self.path_of_contact = self.end_of_contact - self.start_of_contact
        self.base_pitch = g1.base_pitch
        if self.path_of_contact < self.base_pitch:
            raise GearParameterError("g1.addendum", g1.addendum,
                                     f"a contact ratio >= 1 (it is {self.contact_ratio:.4g})")  # fmt: skip

    def _distance(self, inv_w):
        """Centre distance (m) at the working pressure angle whose involute is `inv_w`."""
        return (self.reference_centre_distance * math.cos(self.g1.alpha)
                / math.cos(inverse_involute(inv_w)))  # fmt: skip

    def __repr__(self):
        return (f"GearPairGeometry(z={self.g1.teeth}/{self.g2.teeth}, m={self.g1.module:g}, "
                f"eps_alpha={self.contact_ratio:.4f}, a_w={self.centre_distance:.6g})")  # fmt: skip

    @property
    def contact_ratio(self):
        """Transverse contact ratio ``eps_alpha = g_alpha / p_b``."""
        return self.path_of_contact / self.base_pitch

    transverse_contact_ratio = contact_ratio

    @property
    def helix_angle(self):
        """Gear 1's reference helix angle beta (rad, signed by its hand; 0 for spur)."""
        return self.helical[0].beta if self.helical else 0.0

    @property
    def base_helix_angle(self):
        """|beta_b| (rad), ``tan(beta_b) = tan(beta) cos(alpha_t)``."""
        return abs(self.helical[0].base_helix_angle) if self.helical else 0.0

    @property
    def normal_module(self):
        return self.helical[0].normal_module if self.helical else self.g1.module

    @property
    def face_width(self):
        """The common face width ``min(b1, b2)`` (m), the width of the contact."""
        return min(self.g1.face_width, self.g2.face_width)

    @property
    def overlap_ratio(self):
        """``eps_beta = b sin|beta| / (pi m_n)`` (0 for spur)."""
        return self.face_width * math.sin(abs(self.helix_angle)) / (math.pi * self.normal_module)

    @property
    def total_contact_ratio(self):
        """``eps_gamma = eps_alpha + eps_beta``."""
        return self.contact_ratio + self.overlap_ratio

    @property
    def stagger_sign(self):
        """+1 when gear 1 is right hand, -1 left hand, 0 spur: the sign of ``ds/dz`` of
        the contact lines (:meth:`contact_lines`)."""
        return (self.helix_angle > 0) - (self.helix_angle < 0)

    @property
    def stagger(self):
        """Shift of the contact along the transverse line of action across the face,
        ``b tan(beta_b) = eps_beta p_bt`` (m)."""
        return self.face_width * math.tan(self.base_helix_angle)

    def contact_lines(self, angle):
        """The contact lines on the plane of action at gear 1's rotation `angle` (rad).

        The plane of action is ``z`` in [0, b] across the face by ``s`` in [0, g_alpha]
        along the transverse path of contact (from its start, gear 2's tip). Tooth pair i
        touches along ``s = angle rb1 + i p_bt + h z tan(beta_b)``, a line inclined at the
        base helix angle, ``h = +1`` when gear 1 is right hand (its tooth at larger z is
        further round in its positive rotation, so further along the path), -1 left hand;
        a spur pair's lines run straight across the face.

        Returns
        -------
        dict with ``segments`` (ndarray (n, 2, 2): the end points ``(z, s)`` of each line in
        m), ``lengths`` (m, each ``dz / cos(beta_b)``) and ``total`` (m). Over one mesh
        cycle the mean total is ``b eps_alpha / cos(beta_b)``.
        """
        a = _num("angle", angle)
        b, g, pb = self.face_width, self.path_of_contact, self.base_pitch
        t = self.stagger_sign * math.tan(self.base_helix_angle)
        s0 = a * self.g1.base_radius
        lo = math.floor((-abs(t) * b - s0) / pb) - 1
        hi = math.ceil((g + abs(t) * b - s0) / pb) + 1
        segs = []
        for i in range(lo, hi + 1):
            c = s0 + i * pb  # s at z = 0
            if t == 0.0:
                if 0.0 <= c <= g:
                    segs.append(((0.0, c), (b, c)))
                continue
            z1, z2 = sorted((-c / t, (g - c) / t))  # 0 <= c + z t <= g
            za, zb = max(0.0, z1), min(b, z2)
            if zb > za:
                segs.append(((za, c + za * t), (zb, c + zb * t)))
        seg = np.array(segs, dtype=float).reshape(-1, 2, 2)
        lengths = (seg[:, 1, 0] - seg[:, 0, 0]) / math.cos(self.base_helix_angle)
        return {"segments": seg, "lengths": lengths, "total": float(np.sum(lengths))}

    @property
    def speed_ratio(self):
        return self.g2.teeth / self.g1.teeth

    @property
    def mesh_angle(self):
        """Gear 1's rotation over one base pitch, ``2 pi / z1`` (rad)."""
        return 2 * math.pi / self.g1.teeth

    def contact_positions(self):
        """Single- and double-contact zones along the path of contact.

        Returns ``((0, g - pb), (g - pb, pb), (pb, g))`` in m from the start of contact
        as (start, end) of: double contact, single contact, double contact; ``g`` is the
        length of the path of contact.
        """
        g, pb = self.path_of_contact, self.base_pitch
        return {"double_start": (0.0, g - pb), "single": (g - pb, pb), "double_end": (pb, g)}

    @property
    def double_contact_fraction(self):
        """Share of the mesh cycle with two pairs in contact (``eps_alpha - 1`` for 1 < eps < 2)."""
        return min(self.contact_ratio - 1.0, 1.0)

    # -- one pair along its passage ------------------------------------------------------
    def _rolls(self, s):
        """Roll angles on gear 1 and gear 2 of contact at `s` (m from the start of contact)."""
        g = self.start_of_contact + np.asarray(s, dtype=float)
        return g / self.g1.base_radius, (self.line_of_action - g) / self.g2.base_radius

    def pair_compliance(self, s, points=40, notes=None, root="trochoid"):
        """Compliance terms (m/N) of one tooth pair in contact at `s` (m from the start of contact)."""
        t1, t2 = self._rolls(s)
        c1 = tooth_compliance(self.g1, t1, points, notes, root)
        c2 = tooth_compliance(self.g2, t2, points, notes, root)
        out = {k: c1[k] + c2[k] for k in c1}
        out["hertz"] = hertz_compliance(self.g1.face_width if self.g1.face_width <= self.g2.face_width
                                        else self.g2.face_width, self.g1.E, self.g1.poisson,
                                        self.g2.E, self.g2.poisson)  # fmt: skip
        return out

    def relief_gap(self, s):
        """Initial separation (m) of a pair at `s` from the tip reliefs of both gears."""
        s = np.asarray(s, dtype=float)
        gap = np.zeros_like(s)
        if self.g1.tip_relief is not None:  # gear 1's tip is at the end of contact
            r = self.g1.tip_relief
            gap = gap + r.gap(s - (self.path_of_contact - r.length))
        if self.g2.tip_relief is not None:  # gear 2's tip is at the start of contact
            r = self.g2.tip_relief
            gap = gap + r.gap(r.length - s)
        return gap

    def _grid(self, samples, slices=1):
        angle = np.arange(samples) * (self.mesh_angle / samples)
        s0 = angle * self.g1.base_radius
        npairs = int(math.ceil(self.contact_ratio)) + 1
        if slices == 1 and self.base_helix_angle == 0.0:
            s = s0[:, None] + self.base_pitch * np.arange(npairs)[None, :]
            active = s <= self.path_of_contact * (1 + 1e-12)
            return angle, s, active
        s, active = self.slice_positions(angle, slices)
        return angle, s.reshape(samples, -1), active.reshape(samples, -1)

    def slice_positions(self, angle, slices):
        """Where each face-width slice's tooth pairs touch on the path of contact.

        Slice j is centred at ``z_j = (j + 1/2) b / n``; its pairs touch at
        ``s = angle rb1 + h z_j tan(beta_b) + i p_bt`` (m from the start of contact, see
        :meth:`contact_lines`). Returns ``(s, active)`` of shape ``angle.shape + (n,
        pairs)``: pair i of slice j, and whether it lies on the path of contact.
        """
        n = _count("slices", slices, 1)
        a = np.asarray(angle, dtype=float)
        pb, g = self.base_pitch, self.path_of_contact
        z = (np.arange(n) + 0.5) * (self.face_width / n)
        t = self.stagger_sign * math.tan(self.base_helix_angle)
        lead = a[..., None] * self.g1.base_radius + z * t
        base = lead - pb * np.floor(lead / pb + 1e-9)  # in [-1e-9 pb, pb): pair 0 entered last
        s = base[..., None] + pb * np.arange(int(math.ceil(self.contact_ratio)) + 1)
        active = (s >= -1e-9 * pb) & (s <= g * (1 + 1e-12))
        return np.clip(s, 0.0, g), active

    def default_slices(self):
        """Face-width slices by default: 1 for spur; for helical 24 per unit of overlap
        ratio (at least 24). The mean does not depend on them; at an integer overlap ratio
        the RMS fluctuation the slicing leaves is about 1/27 of the same gears cut straight
        (validation report; < 1/10 tested)."""
        if self.base_helix_angle == 0.0:
            return 1
        return int(24 * max(1, math.ceil(self.overlap_ratio)))

    def _compliance_on_path(self, s, points, notes, root):
        """:meth:`pair_compliance` at positions `s`; for many positions (face-width slices)
        from its Chebyshev interpolant over the path of contact (each term is smooth there:
        64 nodes reproduce it to ~1e-14), checked against direct evaluation between the
        nodes, with direct evaluation wherever the check fails."""
        if s.size <= CHEBYSHEV_MIN_POSITIONS:
            return self.pair_compliance(s, points, notes, root)
        g = self.path_of_contact
        n = CHEBYSHEV_NODES
        x = np.cos(np.pi * (np.arange(n) + 0.5) / n)
        check = np.cos(np.pi * np.arange(1, n, 7) / n)  # between the nodes
        both = self.pair_compliance(np.concatenate([(x + 1) * g / 2, (check + 1) * g / 2]),
                                    points, notes, root)  # fmt: skip
        u = 2 * np.asarray(s, dtype=float) / g - 1
        out = {}
        for name, v in both.items():
            if np.ndim(v) == 0:  # the Hertzian term does not depend on the position
                out[name] = v
                continue
            fit = np.polynomial.chebyshev.chebfit(x, v[:n], n - 1)
            got = np.polynomial.chebyshev.chebval(check, fit)
            if np.max(np.abs(got - v[n:])) > CHEBYSHEV_TOLERANCE * np.max(np.abs(v)):
                return self.pair_compliance(s, points, None, root)
            out[name] = np.polynomial.chebyshev.chebval(u, fit)
        return out

    def _pair_stiffness(self, s, active, points, notes, root="trochoid"):
        """Pair stiffness and compliance terms on the grid (cached: the gears are frozen)."""
        key = (s.shape, float(s[0, 0]), float(s[-1, -1]), points, root)
        cache = self.__dict__.setdefault("_stiffness_cache", {})
        if key not in cache:
            k = np.zeros_like(s)
            comps, found = {}, []
            idx = np.nonzero(active)
            c = self._compliance_on_path(s[idx], points, found, root)
            # a rim on a web: ISO's blank factor on the solid-disc stiffness
            k[idx] = pair_rim_factor(*(self.helical or (self.g1, self.g2)), found) / sum(c.values())
            for name, v in c.items():
                comps[name] = np.full(s.shape, np.nan)
                comps[name][idx] = v
            cache[key] = (k, comps, tuple(dict.fromkeys(found)))
        k, comps, found = cache[key]
        if notes is not None:
            notes.extend(found)
        return k.copy(), {n: v.copy() for n, v in comps.items()}

    @positional_for_now("samples", "harmonics", "points", "shape", "application_factor", "root",
                        "slices")
    def mesh_stiffness(self, method="potential-energy", torque=None, *, samples=256, harmonics=10,
                       points=40, shape="constant", application_factor=1.0, root="trochoid",
                       slices=None):  # fmt: skip
        """Mesh stiffness over one base pitch of gear 1, along the transverse line of action.

        Parameters
        ----------
        method : {"potential-energy", "iso6336"}
        torque : float, optional
            Torque on gear 1 (N m). Potential energy: with tip relief, only the pairs
            that touch under this load count (tangent stiffness); without relief the
            stiffness does not depend on load. No torque (or 0) gives the zero-load
            limit: the pairs with the smallest relief gap at each instant. ISO: the
            low-load correction of c'.
        samples : int
            Points over the mesh cycle.
        harmonics : int
            Harmonics kept in :attr:`MeshStiffness.harmonics`.
        points : int
            Gauss points per tooth part in the energy integrals (potential energy).
        root : {"trochoid", "straight", "base-circle"}
            Potential energy only: the tooth below its involute (:func:`tooth_compliance`).
        shape : {"constant", "rectangular"}
            ISO only: a constant ``c_gamma_alpha b``, or a rectangular wave with the ISO
            mean and double the single-contact level in the double-contact zones.
        application_factor : float
            ISO only: K_A in the specific load ``F_t K_A / b``.
        slices : int, optional
            Potential energy: the face width cut into `slices` transverse spur slices of
            width b/n, each carrying 1/n of the pair stiffness at its own contact
            position, staggered by the helix (:meth:`slice_positions`); default
            :meth:`default_slices` (1 for spur). ``pairs`` then counts the tooth pairs
            in contact averaged over the slices.
        """
        samples = _count("samples", samples, 8)
        harmonics = _count("harmonics", harmonics, 0)
        points = _count("points", points, 2)
        slices = self.default_slices() if slices is None else _count("slices", slices, 1)
        if torque is not None:
            torque = _num("torque", torque, 0.0)
        angle, s, active = self._grid(samples, slices)
        pairs = active.sum(axis=1) if slices == 1 else active.sum(axis=1) / slices
        if method == "potential-energy":
            notes = [FOUNDATION_NOTE]
            kp, comps = self._pair_stiffness(s, active, points, notes, root)
            kp = kp / slices
            if torque is not None and torque > 0:
                te = self._loaded(s, active, kp, torque / self.g1.base_radius)
                touching = active & (te[:, None] > self.relief_gap(s) * (1 + 1e-12))
            else:  # the zero-load limit: the pairs with the smallest relief gap touch first
                gap = np.where(active, self.relief_gap(s), np.inf)
                first = np.min(gap, axis=1, keepdims=True)
                touching = active & (gap <= first + 1e-12 * self.base_pitch)
            k = np.sum(np.where(touching, kp, 0.0), axis=1)
            pairs = touching.sum(axis=1) / slices if slices > 1 else touching.sum(axis=1)
            return MeshStiffness("potential-energy", angle, k, _harmonics_of(k, harmonics), pairs,
                                 _zones_of(pairs, angle), self.g1.teeth, torque,
                                 components={n: v for n, v in comps.items()},
                                 notes=tuple(dict.fromkeys(notes)))  # fmt: skip
        if method == "iso6336":
            det, notes = self.iso6336(torque, application_factor)
            mean = det["c_gamma_alpha"] * 1e9 * min(self.g1.face_width, self.g2.face_width)
            if shape == "constant":
                k = np.full(samples, mean)
            elif shape == "rectangular":
                level = pairs.astype(float)
                k = mean * level / np.mean(level)
            else:
                raise GearParameterError("shape", shape, "'constant' or 'rectangular'")
            return MeshStiffness("iso6336", angle, k, _harmonics_of(k, harmonics), pairs,
                                 _zones_of(pairs, angle), self.g1.teeth, torque, details=det,
                                 notes=tuple(notes))  # fmt: skip
        raise GearParameterError("method", method, "'potential-energy' or 'iso6336'")

    @positional_for_now("solid_blank", "rim_thickness", "web_thickness")
    def iso6336(self, torque=None, application_factor=1.0, *, solid_blank=None, rim_thickness=None,
                web_thickness=None):  # fmt: skip
        """ISO 6336-1 Method B single stiffness c' and mesh stiffness c_gamma_alpha (N/(mm um)).

        Helical gears: q' (Eq. 82) with the virtual tooth numbers
        ``z_n = z / (cos^2(beta_b) cos(beta))`` and the normal profile shifts, C_B with
        the normal pressure angle and the normal rack's dedendum,
        ``c' = c'_th C_M C_R C_B cos(beta)`` and ``c_gamma_beta = 0.85 c_gamma_alpha``;
        for spur gears all of them reduce to the spur formulas.

        Blank: by default C_R from the gears' ``rim_thickness`` and ``web_thickness``
        (:func:`pair_rim_factor`, 1 for solid discs); ``solid_blank=True`` forces 1,
        ``solid_blank=False`` takes the pair-level `rim_thickness` and `web_thickness` (m).

        Returns ``(details, notes)``: every intermediate value and the validity notes.
        """
        g1, g2 = self.g1, self.g2
        C = ISO_Q_CONSTANTS
        z1, z2, x1, x2 = g1.teeth, g2.teeth, g1.profile_shift, g2.profile_shift
        alpha_n, hfp = g1.pressure_angle, (g1.dedendum + g2.dedendum) / 2
        cos_beta = 1.0
        if self.helical and self.helix_angle != 0.0:
            h1, h2 = self.helical
            cos_beta = math.cos(self.helix_angle)
            zn = 1.0 / (math.cos(self.base_helix_angle) ** 2 * cos_beta)
            z1, z2 = z1 * zn, z2 * zn
            x1, x2 = h1.profile_shift, h2.profile_shift
            alpha_n, hfp = h1.pressure_angle, (h1.dedendum + h2.dedendum) / 2
        q = (C[0] + C[1] / z1 + C[2] / z2 + C[3] * x1 + C[4] * x1 / z1 + C[5] * x2
             + C[6] * x2 / z2 + C[7] * x1**2 + C[8] * x2**2)  # fmt: skip
        notes = []
        if not x1 >= x2:
            notes.append(f"ISO 6336-1 Eq. 82 assumes x1 >= x2 (here {x1:g} < {x2:g})")
        if not -0.5 <= x1 + x2 <= 2.0:
            notes.append(f"ISO 6336-1 Eq. 82 holds for -0.5 <= x1 + x2 <= 2.0 (here {x1 + x2:g})")
        c_th = 1.0 / q
        C_M = 0.8
        if solid_blank is None:
            C_R = pair_rim_factor(*(self.helical or (g1, g2)), notes)
        elif solid_blank:
            C_R = 1.0
        else:
            b = min(g1.face_width, g2.face_width)
            bs = min(max(web_thickness / b, 0.2), 1.2)
            sR = max(rim_thickness / g1.module, 1.0)
            C_R = 1.0 + math.log(bs) / (5.0 * math.exp(sR / 5.0))
        C_B = (1.0 + 0.5 * (1.2 - hfp)) * (1.0 - 0.02 * (20.0 - alpha_n))
        c_prime = c_th * C_M * C_R * C_B * cos_beta
        b_mm = min(g1.face_width, g2.face_width) * 1e3
        w = None
        if torque is not None and torque > 0:
            Ft = torque / g1.pitch_radius  # nominal tangential force at the reference circle
            w = Ft * application_factor / b_mm
            if w < 100.0:
                c_prime *= (w / 100.0) ** 0.25
                notes.append(f"specific load F_t K_A / b = {w:.4g} N/mm < 100: c' reduced by "
                             f"(w/100)^0.25 = {(w / 100.0) ** 0.25:.4f}")  # fmt: skip
        E = 2 * g1.E * g2.E / (g1.E + g2.E) / 1e6  # N/mm^2
        c_prime *= E / ISO_STEEL_E
        eps = self.contact_ratio
        c_ga = c_prime * (0.75 * eps + 0.25)
        if eps < 1.2:
            notes.append(f"contact ratio {eps:.3f} < 1.2: c_gamma_alpha may be up to 10 % high")
        if g1.tip_relief is not None or g2.tip_relief is not None:
            notes.append("ISO 6336-1 Method B ignores the tip relief")
        details = {"q_prime": q, "c_th": c_th, "C_M": C_M, "C_R": C_R, "C_B": C_B,
                   "cos_beta": cos_beta, "E_ratio": E / ISO_STEEL_E, "specific_load": w,
                   "c_prime": c_prime, "contact_ratio": eps, "c_gamma_alpha": c_ga,
                   "z_n": (z1, z2), "c_gamma_beta": 0.85 * c_ga,
                   "units": "N/(mm um) for c_th, c_prime, c_gamma_alpha; mm um/N for q_prime"}  # fmt: skip
        return details, notes

    # -- loaded contact --------------------------------------------------------------------
    def _loaded(self, s, active, kp, force):
        """Approach te (m) with sum_i kp_i max(te - gap_i, 0) = force, per row."""
        from .load_distribution import contact_approach

        return contact_approach(kp, np.where(active, self.relief_gap(s), np.inf), force)

    @positional_for_now("points", "root", "slices", "lead_crowning", "lead_slope", "misalignment")
    def transmission_error(self, torque, samples=256, *, points=40, root="trochoid", slices=None,
                           lead_crowning=0.0, lead_slope=0.0, misalignment=0.0):  # fmt: skip
        """Loaded static transmission error under `torque` on gear 1 (N m).

        The pairs in contact share the normal force ``F = T1 / rb1`` as springs of the
        potential-energy pair stiffness, each pair closing its tip-relief gap first:
        ``sum_i k_i max(te - gap_i, 0) = F``. With unmodified profiles ``te = F / k``.

        With `slices` (default :meth:`default_slices`) each face-width slice's pairs are
        springs of 1/n of the pair stiffness at their staggered positions, their gap the
        tip relief plus the lead gap of `lead_crowning` (C_beta, m), `lead_slope` (m over
        the face) and `misalignment` (rad; :func:`gearmbs.geometry.load_distribution.lead_gap`).
        ``load_share`` then has one column per slice and pair (slice-major).
        """
        from .load_distribution import lead_gap

        torque = _num("torque", torque, 0.0)
        slices = self.default_slices() if slices is None else _count("slices", slices, 1)
        angle, s, active = self._grid(samples, slices)
        kp, _ = self._pair_stiffness(s, active, points, None, root)
        kp = kp / slices
        gap = self.relief_gap(s)
        if lead_crowning or lead_slope or misalignment:
            h = self.g1.tip_radius - self.g1.root_radius
            if _num("lead_crowning", lead_crowning, 0.0) > h:
                raise GearParameterError("lead_crowning", lead_crowning,
                                         f"<= the tooth height {h:g} m")  # fmt: skip
            b = self.face_width
            z = (np.arange(slices) + 0.5) * (b / slices)
            lg = lead_gap(z, b, lead_crowning, _num("lead_slope", lead_slope),
                          _num("misalignment", misalignment))  # fmt: skip
            gap = gap + np.repeat(lg, s.shape[1] // slices)[None, :]
        F = torque / self.g1.base_radius
        from .load_distribution import contact_approach

        te = contact_approach(kp, np.where(active, gap, np.inf), F)
        share_force = np.where(active, kp * np.clip(te[:, None] - gap, 0.0, None), 0.0)
        touching = active & (te[:, None] - gap >= -1e-15)
        k_t = np.sum(np.where(touching, kp, 0.0), axis=1)
        share = share_force / F if F > 0 else touching / touching.sum(axis=1, keepdims=True)
        result = TransmissionError(angle, te, share, k_t, F, torque, te - F / k_t, self.g1.teeth,
                                   self.g1.base_radius, slices, self.face_width)  # fmt: skip
        return result


def _helical_pair(g1, g2):
    """Check two gears for an external helical mesh; returns ``(g1, g2)``."""
    for name, g in (("g1", g1), ("g2", g2)):
        if not isinstance(g, HelicalGear):
            raise GearParameterError(name, g, "a HelicalGear like the other gear (a spur gear is "
                                     "HelicalGear(..., helix_angle=0))")  # fmt: skip
    if not math.isclose(g1.normal_module, g2.normal_module, rel_tol=1e-12):
        raise GearParameterError("g2.normal_module", g2.normal_module,
                                 f"equal to g1.normal_module = {g1.normal_module:g} m")  # fmt: skip
    if g1.helix_angle != 0 and g1.helix_angle * g2.helix_angle > 0:
        raise GearParameterError("g2.helix_angle", g2.helix_angle,
                                 f"the opposite hand of g1 ({g1.helix_angle:g} deg, "
                                 f"{g1.hand} hand): "
                                 f"an external helical mesh needs -{g1.helix_angle:g}")  # fmt: skip
    if not math.isclose(g1.helix_angle, -g2.helix_angle, rel_tol=1e-12, abs_tol=0.0):
        raise GearParameterError("g2.helix_angle", g2.helix_angle,
                                 f"-g1.helix_angle = {-g1.helix_angle:g} deg")  # fmt: skip
    return g1, g2


def seed_paper_geometry(face_width=85e-3, bore_diameter=0.0):
    """The gears of the seed article's Table 2 as geometry (z 62/42, m 2.5 mm, h_a 1).

    Pressure angle 20 degrees, no profile shift and the standard dedendum 1.25 are the
    usual choices the table does not state.
    """
    g1 = SpurGear(teeth=62, module=2.5e-3, face_width=face_width, bore_diameter=bore_diameter)
    g2 = SpurGear(teeth=42, module=2.5e-3, face_width=face_width, bore_diameter=bore_diameter)
    return GearPairGeometry(g1, g2)


#: keys of a gear table in a gear-pair TOML file (the SpurGear fields, and the helix)
GEAR_KEYS = tuple(f.name for f in dataclasses.fields(SpurGear)) + ("helix_angle", "normal_module")
#: top-level keys of a gear-pair TOML file
PAIR_KEYS = ("gear1", "gear2", "centre_distance", "backlash", "torque", "method", "samples",
             "harmonics")  # fmt: skip


def gear_from_dict(table, where="gear"):
    """A :class:`SpurGear` from a table; ``tip_relief``: ``{amount, length, shape}`` or a pair.

    With ``helix_angle`` (degrees, + right hand) or ``normal_module`` it is a
    :class:`HelicalGear`: ``normal_module``, or ``module`` as the transverse module
    (``m_n = m_t cos(beta)``), not both.
    """
    check_keys(table, GEAR_KEYS, where)
    t = dict(table)
    tr = t.get("tip_relief")
    if isinstance(tr, dict):
        check_keys(tr, ("amount", "length", "shape"), f"{where}.tip_relief")
        for k in ("amount", "length"):
            if k not in tr:
                raise GearParameterError(f"{where}.tip_relief.{k}", None, "a value in m (required)")
        t["tip_relief"] = TipRelief(**tr)
    try:
        if "helix_angle" in t or "normal_module" in t:
            beta = _num("helix_angle", t.pop("helix_angle", 0.0))
            if "normal_module" in t and "module" in t:
                raise GearParameterError("module", t["module"], "left out when normal_module "
                                         "is given (module is the transverse one)")  # fmt: skip
            if "module" in t:
                mt = _num("module", t.pop("module"), 0.0, strict=True)
                t["normal_module"] = mt * math.cos(math.radians(beta))
            return HelicalGear(helix_angle=beta, **t)
        return SpurGear(**t)
    except GearParameterError as exc:
        raise GearParameterError(f"{where}.{exc.name}", exc.value, exc.allowed) from None
    except TypeError:
        need = "teeth, module (or normal_module) and face_width at least"
        raise GearParameterError(where, table, need) from None


def pair_from_dict(config):
    """``(GearPairGeometry, options)`` from a dict laid out as the gear-pair TOML file.

    Layout: tables ``[gear1]`` and ``[gear2]`` with :class:`SpurGear` keys (pressure
    angle in degrees, lengths in m); optional top-level ``centre_distance``,
    ``backlash``, ``torque`` (N m on gear 1), ``method``, ``samples``, ``harmonics``.
    """
    check_keys(config, PAIR_KEYS, "")
    for k in ("gear1", "gear2"):
        if k not in config:
            raise GearParameterError(k, None, f"a [{k}] table (teeth, module, face_width, ...)")
    g1 = gear_from_dict(config["gear1"], "gear1")
    g2 = gear_from_dict(config["gear2"], "gear2")
    try:
        pair = GearPairGeometry(g1, g2, centre_distance=config.get("centre_distance"),
                                backlash=config.get("backlash"))  # fmt: skip
    except GearParameterError as exc:  # name the tables of the file
        name = exc.name
        for short, table in (("g1", "gear1"), ("g2", "gear2")):
            if name.startswith(short):
                name = table + name[len(short):]
        raise GearParameterError(name, exc.value, exc.allowed) from None
    options = {k: config[k] for k in ("torque", "method", "samples", "harmonics") if k in config}
    return pair, options
