"""A geared rotor-bearing system described by data: shafts, gears, bearings, meshes.

The description only: frozen dataclasses read from a dict or TOML file, validated with
errors that name the key (unknown keys get a suggestion). It imports neither exudyn nor
numba; :mod:`gearmbs.lateral` assembles its matrices and :mod:`gearmbs.mbs.gearbox`
builds it into exudyn.

Conventions (the README's "Gearboxes" section): SI units, angles in degrees in
the description (radians inside), every shaft along +z, transverse plane (x, y), all
rotation angles about +z. The input rotor turns counter-clockwise; each mesh reverses
the sense. Line of centres of a mesh at ``orientation`` from +x, from the driving to the
driven gear. Harmonic phases are in radians, as in the rest of the package.

TOML layout (more keys may be added, none of these renamed)::

    [[shafts]]    name, length, outer_diameter, inner_diameter, elements, E, G, poisson, density
    [[gears]]     name, shaft, position, teeth, pitch_diameter | module, pressure_angle,
                  mass, polar_inertia, diametral_inertia, face_width, bore_diameter, density,
                  helix_angle, normal_module
                  (mass and inertias optional: a disc of the pitch diameter less the bore)
    [[bearings]]  name, shaft + position | gear, kxx, kyy, kxy, kyx, cxx, cyy, cxy, cyx,
                  clearance, kzz, rigid,
                  ktilt
    [[meshes]]    name, driving, driven, stiffness, stiffness_harmonics, damping_ratio,
                  backlash | full_backlash, error_mean, error, orientation, flanks, phase,
                  centre_distance, gap_damping,
                  slices, lead_crowning, lead_slope, misalignment
                  (stiffness optional: ISO 6336-1 from the gears; damping_ratio optional:
                  DEFAULT_MESH_DAMPING_RATIO)
    [operation]   input, input_torque, input_speed | input_speed_rpm, load, load_torque,
                  drive, controller_stiffness, controller_damping

Values not given are taken from the geometry or from documented defaults, and every one
of them is listed by :meth:`GearboxConfig.describe` (and :attr:`GearboxConfig.sources`).
"""

import dataclasses
import difflib
import math
import numbers
from dataclasses import dataclass, field

from ..errors import GearParameterError, check_keys, warn_unusual
from ..errors import check_number as _num
from ..errors import check_whole
from ..pair.excitation import as_harmonics, series_minimum
from ..deprecation import positional_for_now

#: readers of extra top-level tables, registered by the family that models them
#: (``[[planetary]]`` by :mod:`gearmbs.planetary`): name -> (read(entries), check(config))
TABLE_EXTENSIONS = {}



def _old_name(old, new):
    import warnings

    warnings.warn(f"{old} is now {new}; the old name goes in the next release",
                  DeprecationWarning, stacklevel=3)  # fmt: skip

def register_table(name, read, check):
    """Let :meth:`GearboxConfig.from_dict` read the top-level table `name` with `read`,
    and have `check(config)` validate a description that holds it."""
    TABLE_EXTENSIONS[name] = (read, check)


FLANKS = ("single", "two")
#: density of steel (kg/m^3), the default of gears and shafts
STEEL_DENSITY = 7850.0
#: mesh damping ratio taken when a mesh gives none: the lower part of the 0.03 to 0.17
#: measured for steel spur gears (Ozguven and Houser, J. Sound Vib. 121, 1988), so the
#: resonances are not underestimated
DEFAULT_MESH_DAMPING_RATIO = 0.05
#: pitch-line velocities (m/s) usual for spur gears; beyond, a unit slip is likely
PITCH_LINE_VELOCITY_RANGE = (1e-3, 60.0)
RPM = 2.0 * math.pi / 60.0  # rad/s per rpm
PHASES = ("angle", "time")
DRIVES = ("torque", "speed")


def _set(obj, name, value):
    object.__setattr__(obj, name, value)


def disc_inertia(diameter, bore_diameter, face_width, density=STEEL_DENSITY, rim_thickness=None,
                 web_thickness=None):  # fmt: skip
    """Mass and inertias of a uniform annular disc (a gear blank to its pitch circle).

    ``m = rho pi (d^2 - d_b^2) b / 4``, polar ``I_p = m (d^2 + d_b^2) / 8``, diametral
    (about a diameter through the centre) ``I_d = I_p / 2 + m b^2 / 12``. A webbed blank
    (`rim_thickness` s_R and `web_thickness` b_s given) is a rim of full width from the
    pitch diameter down to ``d_r = d - 2 s_R`` and a centred web of width b_s from there
    to the bore, each annulus by the same formulas.

    Parameters
    ----------
    diameter, bore_diameter, face_width : float
        Outer (pitch) diameter, bore and axial width (m).
    density : float
        kg/m^3 (steel by default).
    rim_thickness, web_thickness : float, optional
        Radial rim thickness and axial web width (m) of a webbed blank.

    Returns
    -------
    (float, float, float)
        kg, kg m^2, kg m^2.

    Examples
    --------
    >>> m, Ip, Id = disc_inertia(0.06, 0.0, 0.03)
    >>> round(m, 5), round(Ip * 1e4, 5)
    (0.66586, 2.99637)
    """
    if rim_thickness is None and web_thickness is None:
        parts = [(diameter, bore_diameter, face_width)]
    else:
        dr = diameter - 2.0 * rim_thickness
        parts = [(diameter, dr, face_width), (dr, bore_diameter, web_thickness)]
    m = Ip = Id = 0.0
    for d, db, b in parts:
        mi = density * math.pi * (d * d - db * db) * b / 4.0
        Ipi = mi * (d * d + db * db) / 8.0
        m, Ip, Id = m + mi, Ip + Ipi, Id + Ipi / 2.0 + mi * b * b / 12.0
    return m, Ip, Id


@dataclass(frozen=True)
class Shaft:
    """A circular shaft along +z, discretised into Timoshenko beam elements.

    Parameters
    ----------
    name : str
    length, outer_diameter : float
        Length and outer diameter (m).
    inner_diameter : float
        Bore (m), 0 for a solid shaft.
    elements : int
        Number of beam elements between the stations that gears and bearings define
        (the mesh is refined to put a node at every gear and bearing position).
    E, G, density : float
        Young's and shear modulus (Pa), density (kg/m^3). ``G`` defaults to
        ``E / (2 (1 + poisson))``.
    poisson : float
        Poisson's ratio (default 0.3), its own key: it sets Cowper's shear coefficient
        only, so a very large ``G`` (a way to switch shear deformation off) leaves the
        coefficient at its value (``E / (2 G) - 1`` would drive it towards 0).
    """

    name: str
    length: float
    outer_diameter: float
    inner_diameter: float = 0.0
    elements: int = 8
    E: float = 2.1e11
    G: float = None
    density: float = 7850.0
    poisson: float = 0.3

    def __post_init__(self):
        key = f"shafts[{self.name}]"
        _set(self, "length", _num(f"{key}.length", self.length, 0.0, strict=True))
        _set(self, "outer_diameter",
             _num(f"{key}.outer_diameter", self.outer_diameter, 0.0, strict=True))  # fmt: skip
        di = _num(f"{key}.inner_diameter", self.inner_diameter, 0.0)
        if di >= self.outer_diameter:
            raise GearParameterError(f"{key}.inner_diameter", di,
                                     f"< outer_diameter = {self.outer_diameter}")  # fmt: skip
        _set(self, "inner_diameter", di)
        if (isinstance(self.elements, bool) or not isinstance(self.elements, numbers.Real)
                or not math.isfinite(self.elements) or int(self.elements) != self.elements):  # fmt: skip
            raise GearParameterError(f"{key}.elements", self.elements, "a positive integer")
        if self.elements < 1:
            raise GearParameterError(f"{key}.elements", self.elements, "a positive integer")
        _set(self, "elements", int(self.elements))
        _set(self, "E", _num(f"{key}.E", self.E, 0.0, strict=True))
        nu = _num(f"{key}.poisson", self.poisson)
        if not -1.0 < nu < 0.5:
            raise GearParameterError(f"{key}.poisson", self.poisson, "in (-1, 0.5)")
        _set(self, "poisson", nu)
        G = self.E / (2 * (1 + nu)) if self.G is None else self.G
        _set(self, "G", _num(f"{key}.G", G, 0.0, strict=True))
        _set(self, "density", _num(f"{key}.density", self.density, 0.0, strict=True))
        warn_unusual(f"{key}.length", self.length, 1e-3, 30.0, "m", "a shaft length")
        warn_unusual(f"{key}.outer_diameter", self.outer_diameter, 1e-3, 5.0, "m",
                     "a shaft diameter")  # fmt: skip


def _slice_keys(mesh, key):
    """Check a mesh's ``slices`` and lead keys (in place); the crowning against the tooth
    height is checked by :class:`GearboxConfig`, which knows the gears."""
    from ..errors import check_count

    if mesh.slices is not None:
        _set(mesh, "slices", check_count(f"{key}.slices", mesh.slices, 1))
    _set(mesh, "lead_crowning", _num(f"{key}.lead_crowning", mesh.lead_crowning, 0.0))
    _set(mesh, "lead_slope", _num(f"{key}.lead_slope", mesh.lead_slope))
    _set(mesh, "misalignment", _num(f"{key}.misalignment", mesh.misalignment))


def _helix_keys(gear, key):
    """Check a gear's ``helix_angle`` (deg) and ``normal_module`` (m) (in place)."""
    from ..geometry.spur import HELIX_MAX_DEG, HELIX_WARN_DEG

    beta = _num(f"{key}.helix_angle", gear.helix_angle)
    if abs(beta) >= HELIX_MAX_DEG:
        raise GearParameterError(f"{key}.helix_angle", gear.helix_angle,
                                 f"|beta| < {HELIX_MAX_DEG:g} degrees")  # fmt: skip
    warn_unusual(f"{key}.helix_angle", beta, 0.0, HELIX_WARN_DEG, "degrees",
                 "a helix angle (the axial force F_t tan(beta) exceeds the tangential one)")  # fmt: skip
    _set(gear, "helix_angle", beta)
    if gear.normal_module is not None:
        _set(gear, "normal_module", _num(f"{key}.normal_module", gear.normal_module, 0.0,
                                         strict=True))  # fmt: skip
        if gear.module is not None:
            raise GearParameterError(f"{key}.module", gear.module,
                                     "left out when normal_module is given (module is the "
                                     "transverse one)")  # fmt: skip


def _normal_pitch_diameter(gear, key):
    """``d = z m_n / cos(beta)`` (m), checked against a given ``pitch_diameter``."""
    d = gear.teeth * gear.normal_module / math.cos(math.radians(gear.helix_angle))
    if gear.pitch_diameter is not None and not math.isclose(gear.pitch_diameter, d, rel_tol=1e-9):
        raise GearParameterError(f"{key}.pitch_diameter", gear.pitch_diameter,
                                 f"teeth * normal_module / cos(helix_angle) = {d:g} when both "
                                 "are given")  # fmt: skip
    return d


@dataclass(frozen=True)
class GearSpec:
    """A spur or helical gear: a rigid disc on a shaft node, or carried directly by its bearings.

    Parameters
    ----------
    name : str
    teeth : int
    pitch_diameter : float
        Pitch diameter (m); or give ``module`` (m) and it is ``module * teeth``.
    pressure_angle : float
        Degrees (default 20).
    mass, polar_inertia : float, optional
        kg and kg m^2. Default: a uniform disc of the pitch diameter less the bore, of
        width `face_width` and the given `density` (:func:`disc_inertia`).
    diametral_inertia : float, optional
        Inertia about a diameter (kg m^2); default that disc's when the mass comes from
        it, otherwise half the polar one (thin disc).
    density : float
        kg/m^3 of the blank for the disc defaults (steel, 7850, by default).
    rim_thickness, web_thickness : float, optional
        A webbed blank for the disc defaults (m; :func:`disc_inertia`): both or neither.
    shaft, position : str, float
        Carrying shaft and axial position on it (m from its start); ``shaft=None``: the
        gear is carried directly by the bearings that name it.
    face_width : float, optional
        Face width (m); required when a mesh takes its stiffness from geometry.
    profile_shift, tip_relief, bore_diameter : optional
        Tooth geometry for meshes with ``stiffness = "iso6336" | "potential-energy"``
        (see :class:`gearmbs.geometry.SpurGear`); the bore defaults to the carrying
        shaft's outer diameter (also for the disc defaults when read by
        :meth:`GearboxConfig.from_dict`; a gear built directly without one is solid).
    helix_angle : float
        Reference helix angle beta (degrees, + right hand, - left hand; default 0, spur);
        beyond 45 degrees a :class:`gearmbs.GearUnitWarning`, 75 and more refused. Then
        `pressure_angle` is the normal one and `module` the transverse one.
    normal_module : float, optional
        m_n (m), instead of `module`: ``pitch_diameter = teeth m_n / cos(beta)``.
    """

    name: str
    teeth: int
    mass: float = None
    polar_inertia: float = None
    pitch_diameter: float = None
    module: float = None
    pressure_angle: float = 20.0
    diametral_inertia: float = None
    shaft: str = None
    position: float = None
    face_width: float = None
    profile_shift: float = 0.0
    tip_relief: object = None
    bore_diameter: float = None
    density: float = STEEL_DENSITY
    rim_thickness: float = None
    web_thickness: float = None
    helix_angle: float = 0.0
    normal_module: float = None

    def __post_init__(self):
        key = f"gears[{self.name}]"
        _helix_keys(self, key)
        _set(self, "teeth", check_whole(f"{key}.teeth", self.teeth, 1, "a positive integer"))
        if self.pitch_diameter is None and self.module is None and self.normal_module is None:
            raise GearParameterError(f"{key}.pitch_diameter", None,
                                     "a diameter in m (or give `module`)")  # fmt: skip
        if self.normal_module is not None:
            _set(self, "pitch_diameter", _normal_pitch_diameter(self, key))
        if self.module is not None:
            _set(self, "module", _num(f"{key}.module", self.module, 0.0, strict=True))
            d = self.module * self.teeth
            if self.pitch_diameter is not None and not math.isclose(
                self.pitch_diameter, d, rel_tol=1e-9
            ):
                raise GearParameterError(f"{key}.pitch_diameter", self.pitch_diameter,
                                         f"module * teeth = {d:g} when both are given")  # fmt: skip
            _set(self, "pitch_diameter", d)
        _set(self, "pitch_diameter",
             _num(f"{key}.pitch_diameter", self.pitch_diameter, 0.0, strict=True))  # fmt: skip
        a = _num(f"{key}.pressure_angle", self.pressure_angle)
        if not 0.0 < a < 90.0:
            raise GearParameterError(f"{key}.pressure_angle", a, "in (0, 90) degrees")
        _set(self, "pressure_angle", a)
        if self.face_width is not None:
            _set(self, "face_width", _num(f"{key}.face_width", self.face_width, 0.0, strict=True))
        _set(self, "density", _num(f"{key}.density", self.density, 0.0, strict=True))
        disc = None
        if self.mass is None or self.polar_inertia is None:
            disc = self._disc(key)
            for n, v in zip(("mass", "polar_inertia"), disc):
                if getattr(self, n) is None:
                    _set(self, n, v)
        _set(self, "mass", _num(f"{key}.mass", self.mass, 0.0, strict=True))
        _set(self, "polar_inertia",
             _num(f"{key}.polar_inertia", self.polar_inertia, 0.0, strict=True))  # fmt: skip
        di = self.diametral_inertia
        if di is None:
            di = disc[2] if disc is not None else self.polar_inertia / 2.0
        _set(self, "diametral_inertia", _num(f"{key}.diametral_inertia", di, 0.0, strict=True))
        if self.shaft is not None:
            if self.position is None:
                raise GearParameterError(f"{key}.position", None,
                                         f"an axial position (m) on shaft {self.shaft!r}")  # fmt: skip
            _set(self, "position", _num(f"{key}.position", self.position))
        if self.face_width is not None:
            _set(self, "face_width", _num(f"{key}.face_width", self.face_width, 0.0, strict=True))
        if isinstance(self.tip_relief, dict):  # checked here, used when geometry sets k(t)
            check_keys(self.tip_relief, ("amount", "length", "shape"), f"{key}.tip_relief")
            for k in ("amount", "length"):
                if k not in self.tip_relief:
                    raise GearParameterError(f"{key}.tip_relief.{k}", None,
                                             "a value in m (required)")  # fmt: skip
        if self.module is not None:
            warn_unusual(f"{key}.module", self.module, 5e-5, 0.1, "m", "a gear module")
        warn_unusual(f"{key}.pitch_diameter", self.pitch_diameter, 1e-3, 20.0, "m",
                     "a pitch diameter")  # fmt: skip
        if self.face_width is not None:
            warn_unusual(f"{key}.face_width", self.face_width, 5e-4, 2.0, "m", "a face width")
            # a gear weighs about a steel disc of its pitch diameter and face width (hub and
            # web make it 0.3 to 3 times that): far more or less is a unit slip
            disc = 7850.0 * math.pi / 4 * self.pitch_diameter ** 2 * self.face_width
            warn_unusual(f"{key}.mass", self.mass, disc / 30.0, disc * 30.0, "kg",
                         f"this gear (a steel disc of its size weighs {disc:.3g} kg)")  # fmt: skip
        else:
            warn_unusual(f"{key}.mass", self.mass, 1e-4, 1e5, "kg", "a gear mass")

    def _disc(self, key):
        missing = "mass" if self.mass is None else "polar_inertia"
        if self.face_width is None:
            raise GearParameterError(f"{key}.{missing}", None,
                                     "a value, or `face_width` (m) for a disc of the pitch "
                                     "diameter less the bore")  # fmt: skip
        bore = 0.0 if self.bore_diameter is None else _num(f"{key}.bore_diameter",
                                                           self.bore_diameter, 0.0)  # fmt: skip
        if bore >= self.pitch_diameter:
            raise GearParameterError(f"{key}.bore_diameter", bore,
                                     f"< the pitch diameter {self.pitch_diameter:g} m for a "
                                     "disc mass (or give mass and polar_inertia)")  # fmt: skip
        sR, bs = self.rim_thickness, self.web_thickness
        if (sR is None) != (bs is None):
            raise GearParameterError(f"{key}.{'web' if bs is None else 'rim'}_thickness", None,
                                     "a value (m): a webbed blank needs rim_thickness and "
                                     "web_thickness")  # fmt: skip
        if sR is not None:
            sR = _num(f"{key}.rim_thickness", sR, 0.0, strict=True)
            bs = _num(f"{key}.web_thickness", bs, 0.0, strict=True)
            if not self.pitch_diameter - 2 * sR > bore:
                raise GearParameterError(f"{key}.rim_thickness", sR,
                                         f"< (pitch diameter - bore) / 2 = "
                                         f"{(self.pitch_diameter - bore) / 2:g} m")  # fmt: skip
            if bs > self.face_width:
                raise GearParameterError(f"{key}.web_thickness", bs,
                                         f"<= the face width {self.face_width:g} m")  # fmt: skip
        return disc_inertia(self.pitch_diameter, bore, self.face_width, self.density, sR, bs)

    @property
    def pitch_radius(self):
        """m."""
        return self.pitch_diameter / 2.0

    @property
    def base_radius(self):
        """``r cos(alpha_t)`` (m)."""
        return self.pitch_radius * math.cos(math.radians(self.transverse_pressure_angle))

    @property
    def transverse_pressure_angle(self):
        """``alpha_t = atan(tan(alpha_n) / cos(beta))`` (degrees; `pressure_angle` for spur)."""
        if self.helix_angle == 0.0:
            return self.pressure_angle
        return math.degrees(math.atan(math.tan(math.radians(self.pressure_angle))
                                      / math.cos(math.radians(self.helix_angle))))  # fmt: skip

    @property
    def transverse_module(self):
        """``m_t = d / z`` (m)."""
        return self.pitch_diameter / self.teeth

    @property
    def helical_normal_module(self):
        """``m_n = m_t cos(beta)`` (m): `normal_module` if given."""
        if self.normal_module is not None:
            return self.normal_module
        return self.transverse_module * math.cos(math.radians(self.helix_angle))


@dataclass(frozen=True)
class BearingSpec:
    """A linear bearing to ground, with an optional radial clearance (a dead zone).

    Stiffness ``[[kxx, kxy], [kyx, kyy]]`` (N/m) and damping likewise (N s/m) act on the
    rotor's (x, y) at the bearing; with ``clearance > 0`` (m, radial) they act on the
    deflection beyond the clearance circle only. ``kzz`` (N/m, default 0) holds the shaft
    axially (a thrust bearing); shafts with no ``kzz`` anywhere are held axially at their
    first bearing. ``rigid = true`` holds (x, y) there instead (the rigid-bearing limit;
    the stiffness keys are then ignored). ``ktilt`` (N m/rad, default 0) resists the
    tilts rx and ry (a bearing pair or a tapered-roller set). A gear carried directly by
    its bearings has its z held unless one of them has ``kzz``, and its tilts held unless
    one has ``ktilt``. Located by ``shaft`` + ``position`` or by
    ``gear`` (a gear carried directly by its bearings, or a gear on a shaft: the bearing
    then sits on the shaft at the gear).
    """

    name: str
    kxx: float
    kyy: float
    kxy: float = 0.0
    kyx: float = 0.0
    cxx: float = 0.0
    cyy: float = 0.0
    cxy: float = 0.0
    cyx: float = 0.0
    clearance: float = 0.0
    kzz: float = 0.0
    rigid: bool = False
    shaft: str = None
    position: float = None
    gear: str = None
    ktilt: float = 0.0

    def __post_init__(self):
        key = f"bearings[{self.name}]"
        for n in ("kxx", "kyy", "cxx", "cyy", "clearance", "kzz"):
            _set(self, n, _num(f"{key}.{n}", getattr(self, n), 0.0))
        _set(self, "ktilt", _num(f"{key}.ktilt", self.ktilt, 0.0))
        for n in ("kxy", "kyx", "cxy", "cyx"):
            _set(self, n, _num(f"{key}.{n}", getattr(self, n)))
        if not isinstance(self.rigid, bool):
            raise GearParameterError(f"{key}.rigid", self.rigid, "true or false")
        if (self.shaft is None) == (self.gear is None):
            raise GearParameterError(f"{key}.shaft", self.shaft,
                                     "exactly one of `shaft` (with `position`) or `gear`")  # fmt: skip
        if self.shaft is not None:
            if self.position is None:
                raise GearParameterError(f"{key}.position", None,
                                         f"an axial position (m) on shaft {self.shaft!r}")  # fmt: skip
            _set(self, "position", _num(f"{key}.position", self.position))
        if not self.rigid:
            for n in ("kxx", "kyy"):
                warn_unusual(f"{key}.{n}", getattr(self, n), 1e4, 1e15, "N/m",
                             "a bearing stiffness")  # fmt: skip

    @property
    def K(self):
        """2x2 stiffness (N/m), rows (x, y)."""
        return ((self.kxx, self.kxy), (self.kyx, self.kyy))

    @property
    def C(self):
        """2x2 damping (N s/m)."""
        return ((self.cxx, self.cxy), (self.cyx, self.cyy))


@dataclass(frozen=True)
class MeshSpec:
    """A spur mesh between a driving and a driven gear.

    Parameters
    ----------
    driving, driven : str
        Gear names.
    stiffness : float
        Mean mesh stiffness km (N/m). Read by :meth:`GearboxConfig.from_dict`, it may be
        left out (ISO 6336-1 Method B from the gears) or be ``"iso6336"`` or
        ``"potential-energy"``.
    stiffness_harmonics : sequence of (k_n, phi_n)
        N/m, rad: ``k = km + sum k_n cos(n phi_m + phi_n)``.
    damping_ratio : float
        zeta of the mesh mode, ``c = 2 zeta sqrt(km me)`` (Eq. 9 as the torsional pair);
        default :data:`DEFAULT_MESH_DAMPING_RATIO` (0.05).
    backlash : float
        **Half** backlash along the line of action (m): the teeth are free over
        ``|delta - e| < backlash``.
    full_backlash : float, optional
        The full (total) backlash along the line of action (m), ``2 * backlash``; give
        either key (both only if they agree). It is taken into `backlash` and reads None
        afterwards.
    error_mean, error : float, sequence of (e_j, theta_j)
        Static transmission error (m; m, rad), Eq. 8.
    orientation : float
        Line of centres from +x (degrees), driving to driven gear.
    flanks : {"two", "single"}
        ``"two"`` (default): drive and coast lines of action, each with its own contact
        (back-side impacts push the centres apart, as they do). ``"single"``: one line of
        action with the symmetric dead zone (the torsional model's Eq. 10 along one
        line; exact in pure torsion, but back-side contact acts along the loaded line,
        so with lateral motion its radial force points the wrong way). Under a reversed
        load (negative torque, or the input on the driven gear) the one line is the
        coast line (:class:`gearmbs.assembly.MeshVectors`).
    phase : {"angle", "time"}
        Mesh phase from the driving gear's rotation (``z1 |theta1|``) or ``omega_e t``.
    centre_distance : float, optional
        Checked against the pitch radii (m).
    gap_damping : bool
        Mesh damper active in the backlash gap too (true, the paper's Eq. 6) or only
        while a flank touches.
    slices : int, optional
        Face-width slices, contact springs of ``stiffness / slices`` each across the face
        (:func:`gearmbs.gearbox.helical.slice_vectors`); default 1 for spur gears and
        :meth:`gearmbs.geometry.GearPairGeometry.default_slices` for helical ones. With
        several slices `stiffness_harmonics` describe the transverse section: slice j's
        stiffness is ``k(phi + Delta_j) / n``, shifted by its stagger
        (:func:`gearmbs.gearbox.helical.slice_phase_shifts`), so their sum is the helical
        mesh's smoother stiffness.
    lead_crowning, lead_slope, misalignment : float
        C_beta (m, at the face ends, at most the tooth height 2.25 m_n), lead slope
        f_H_beta (m over the face) and misalignment (rad, about the normal to the plane
        of action): the slices' initial gaps on the loaded flank
        (:func:`gearmbs.geometry.load_distribution.lead_gap`).
    """

    name: str
    driving: str
    driven: str
    stiffness: float = None
    stiffness_harmonics: tuple = ()
    damping_ratio: float = DEFAULT_MESH_DAMPING_RATIO
    backlash: float = None
    error_mean: float = 0.0
    error: tuple = ()
    orientation: float = 0.0
    flanks: str = "two"
    phase: str = "angle"
    centre_distance: float = None
    gap_damping: bool = True
    full_backlash: float = None
    slices: int = None
    lead_crowning: float = 0.0
    lead_slope: float = 0.0
    misalignment: float = 0.0

    def __post_init__(self):
        key = f"meshes[{self.name}]"
        _slice_keys(self, key)
        if self.stiffness is None:
            raise GearParameterError(f"{key}.stiffness", None,
                                     "a number (N/m); GearboxConfig.from_dict takes ISO 6336 "
                                     "from the gears when it is left out")  # fmt: skip
        if isinstance(self.stiffness, str):
            raise GearParameterError(f"{key}.stiffness", self.stiffness,
                                     "a number (N/m), or 'iso6336' / 'potential-energy' in a "
                                     "configuration read by GearboxConfig.from_dict")  # fmt: skip
        if not isinstance(self.gap_damping, bool):
            raise GearParameterError(f"{key}.gap_damping", self.gap_damping, "true or false")
        _set(self, "stiffness", _num(f"{key}.stiffness", self.stiffness, 0.0, strict=True))
        h = as_harmonics(self.stiffness_harmonics, f"{key}.stiffness_harmonics")
        kmin = series_minimum(h, self.stiffness)
        if kmin <= 0:
            raise GearParameterError(f"{key}.stiffness_harmonics", h,
                                     f"harmonics keeping k > 0 (minimum {kmin:.4g} N/m)")  # fmt: skip
        _set(self, "stiffness_harmonics", h)
        _set(self, "damping_ratio", _num(f"{key}.damping_ratio", self.damping_ratio, 0.0))
        if self.full_backlash is not None:
            full = _num(f"{key}.full_backlash", self.full_backlash, 0.0)
            if self.backlash is not None and not math.isclose(
                float(self.backlash), full / 2.0, rel_tol=1e-9, abs_tol=1e-15
            ):
                raise GearParameterError(f"{key}.backlash", self.backlash,
                                         f"the half of full_backlash = {full:g} m when both "
                                         "are given (give one)")  # fmt: skip
            _set(self, "backlash", full / 2.0)
        _set(self, "backlash", _num(f"{key}.backlash",
                                    0.0 if self.backlash is None else self.backlash, 0.0))  # fmt: skip
        _set(self, "full_backlash", None)  # taken into `backlash` (replace() stays consistent)
        _set(self, "error_mean", _num(f"{key}.error_mean", self.error_mean))
        _set(self, "error", as_harmonics(self.error, f"{key}.error"))
        _set(self, "orientation", _num(f"{key}.orientation", self.orientation))
        if self.flanks not in FLANKS:
            raise GearParameterError(f"{key}.flanks", self.flanks, f"one of {FLANKS}")
        if self.phase not in PHASES:
            raise GearParameterError(f"{key}.phase", self.phase, f"one of {PHASES}")
        if self.driving == self.driven:
            raise GearParameterError(f"{key}.driven", self.driven, "a gear other than `driving`")
        warn_unusual(f"{key}.stiffness", self.stiffness, 1e6, 1e11, "N/m", "a mean mesh stiffness")
        warn_unusual(f"{key}.backlash", self.backlash, 1e-7, 1e-3, "m", "a half backlash")
        warn_unusual(f"{key}.error_mean", self.error_mean, 1e-8, 1e-3, "m",
                     "a mean transmission error")  # fmt: skip
        warn_unusual(f"{key}.backlash", self.backlash, 1e-7, 1e-3, "m",
                     "a half backlash (`full_backlash` takes the total)")  # fmt: skip
        for a, _ in self.error:
            warn_unusual(f"{key}.error", a, 1e-8, 1e-3, "m", "a transmission-error harmonic")


@dataclass(frozen=True)
class Operation:
    """How the gearbox is driven and loaded.

    Parameters
    ----------
    input, load : str, optional
        Gear (or shaft, with ``input_position``/``load_position`` in m) where the input
        and load torques act; default the first mesh's driving gear and the last mesh's
        driven gear.
    input_torque : float, optional
        N m, in the input's running sense. Default: the torque that balances
        `load_torque` through the tooth ratios, or 0 if neither is given.
    input_speed : float
        Nominal input speed (rad/s, >= 0; 0: at rest, enough for modes, while a time
        simulation needs a speed); the mesh frequencies follow from it. The whole
        ``[operation]`` table may be left out for modal analysis.
    input_speed_rpm : float, optional
        The same in rpm (``input_speed = input_speed_rpm * 2 pi / 60``); give either. It
        is taken into `input_speed` and reads None afterwards.
    load_torque : float, optional
        N m opposing the load's rotation; default the torque that balances the input
        through the tooth ratios.
    drive : {"torque", "speed"}, optional
        Input torque, or a prescribed input speed held by a stiff speed controller
        ``T = input_torque + kc (Omega t - theta) + cc (Omega - omega)`` (a torsional
        spring-damper to a reference turning at `input_speed`; explicit RK4 cannot
        prescribe a coordinate; `input_torque` is its feed-forward). Default ``"speed"``
        when only a load torque is given (nothing else would hold the speed), otherwise
        ``"torque"``.
    controller_stiffness, controller_damping : float, optional
        kc (N m/rad) and cc (N m s/rad); default: a controller mode 0.3 times the lowest
        mesh frequency estimate and critically damped about the input inertia.
    """

    input_speed: float = None
    input_torque: float = None
    load_torque: float = None
    input: str = None
    input_position: float = None
    load: str = None
    load_position: float = None
    drive: str = None
    controller_stiffness: float = None
    controller_damping: float = None
    input_speed_rpm: float = None

    def __post_init__(self):
        if self.input_speed_rpm is not None:
            rpm = _num("operation.input_speed_rpm", self.input_speed_rpm, 0.0)
            if self.input_speed is not None and not math.isclose(
                float(self.input_speed), rpm * RPM, rel_tol=1e-9, abs_tol=1e-12
            ):
                raise GearParameterError("operation.input_speed", self.input_speed,
                                         f"input_speed_rpm * 2 pi / 60 = {rpm * RPM:.6g} rad/s "
                                         "when both are given (give one)")  # fmt: skip
            _set(self, "input_speed", rpm * RPM)
        _set(self, "input_speed", _num("operation.input_speed",
                                       0.0 if self.input_speed is None else self.input_speed, 0.0))  # fmt: skip
        _set(self, "input_speed_rpm", None)  # taken into `input_speed`
        warn_unusual("operation.input_speed", self.input_speed, 0.1, 2e4, "rad/s",
                     "an input speed (2e4 rad/s is 190 000 rpm)")  # fmt: skip
        if self.input_torque is not None:
            _set(self, "input_torque", _num("operation.input_torque", self.input_torque))
        if self.drive is None:
            only_load = self.input_torque is None and self.load_torque is not None
            _set(self, "drive", "speed" if only_load else "torque")
        if self.load_torque is not None:
            _set(self, "load_torque", _num("operation.load_torque", self.load_torque))
        if self.drive not in DRIVES:
            raise GearParameterError("operation.drive", self.drive, f"one of {DRIVES}")
        for n in ("controller_stiffness", "controller_damping"):
            if getattr(self, n) is not None:
                _set(self, n, _num(f"operation.{n}", getattr(self, n), 0.0))


_TABLES = {
    "shafts": Shaft,
    "gears": GearSpec,
    "bearings": BearingSpec,
    "meshes": MeshSpec,
}
_ALIASES = {"z": "teeth", "center_distance": "centre_distance"}


GEOMETRY_METHODS = ("iso6336", "potential-energy")


def _geometry_placeholder(entry, index, from_geometry):
    """A mesh entry whose stiffness (or error) comes from geometry: note it, put a placeholder."""
    if not isinstance(entry, dict):
        return entry
    k, e = entry.get("stiffness"), entry.get("error")
    if not isinstance(k, str) and not isinstance(e, str):
        return entry
    where = f"meshes[{index}]"
    if isinstance(k, str) and k not in GEOMETRY_METHODS:
        raise GearParameterError(f"{where}.stiffness", k, f"a number (N/m) or one of {GEOMETRY_METHODS}")
    if isinstance(e, str) and e != "geometry":
        raise GearParameterError(f"{where}.error", e, "(amplitude, phase) pairs or 'geometry'")
    if isinstance(e, str) and not isinstance(k, str):
        raise GearParameterError(f"{where}.error", e,
                                 "'geometry' only with stiffness = 'iso6336' or 'potential-energy'")  # fmt: skip
    nh = entry.get("stiffness_harmonics", 10) if isinstance(k, str) else None
    if isinstance(k, str) and (isinstance(nh, bool) or not isinstance(nh, int) or nh < 0):
        raise GearParameterError(f"{where}.stiffness_harmonics", nh,
                                 "the number of harmonics kept (an integer >= 0) when the "
                                 "stiffness comes from geometry")  # fmt: skip
    from_geometry[index] = (k, nh, e == "geometry")
    entry = dict(entry)
    entry["stiffness"], entry["stiffness_harmonics"] = 1e8, ()
    if isinstance(e, str):
        entry["error"] = ()
    return entry


def _check_helical_mesh(key, mesh, g1, g2):
    """Opposite hands of an external mesh, and crowning within the tooth height."""
    b1, b2 = g1.helix_angle, g2.helix_angle
    if b1 * b2 > 0:
        raise GearParameterError(f"gears[{g2.name}].helix_angle", b2,
                                 f"the opposite hand of {g1.name!r} ({b1:g} deg) in the external "
                                 f"mesh {mesh.name!r}: {-b1:g}")  # fmt: skip
    if b1 != -b2:
        raise GearParameterError(f"gears[{g2.name}].helix_angle", b2,
                                 f"-{g1.name}.helix_angle = {-b1:g} deg (mesh {mesh.name!r})")  # fmt: skip
    m1, m2 = g1.helical_normal_module, g2.helical_normal_module
    if b1 != 0.0 and not math.isclose(m1, m2, rel_tol=1e-9):
        raise GearParameterError(f"gears[{g2.name}].normal_module", m2,
                                 f"the normal module of {g1.name!r}, {m1:g} m (mesh {mesh.name!r})")  # fmt: skip
    h = 2.25 * m1
    if mesh.lead_crowning > h:
        raise GearParameterError(f"{key}.lead_crowning", mesh.lead_crowning,
                                 f"<= the tooth height 2.25 m_n = {h:g} m")  # fmt: skip


def is_helical(cfg, mesh):
    """True if the gears of `mesh` are helical (``helix_angle != 0``)."""
    return cfg.gear(mesh.driving).helix_angle != 0.0


def _with_slices(cfg, mesh):
    # default slices: 1 for spur, from the face width and overlap ratio for helical
    if mesh.slices is not None:
        return mesh
    n = mesh_pair_geometry(cfg, mesh).default_slices() if is_helical(cfg, mesh) else 1
    return dataclasses.replace(mesh, slices=n)


def mesh_pair_geometry(cfg, mesh):
    """The :class:`gearmbs.geometry.GearPairGeometry` of a mesh of `cfg` (gears need face widths):
    of :class:`gearmbs.geometry.HelicalGear` s if the gears are helical."""
    from ..geometry.spur import GearPairGeometry, SpurGear, gear_from_dict

    gears = []
    for role in ("driving", "driven"):
        g = cfg.gear(getattr(mesh, role))
        key = f"gears[{g.name}]"
        if g.face_width is None:
            raise GearParameterError(f"{key}.face_width", None,
                                     "a face width (m): helical and sliced meshes and mesh "
                                     "stiffness from geometry need it")  # fmt: skip
        bore = g.bore_diameter
        if bore is None:
            bore = cfg.shaft(g.shaft).outer_diameter if g.shaft is not None else 0.0
        tr = g.tip_relief
        if isinstance(tr, dict):
            from ..geometry.spur import TipRelief

            tr = TipRelief(**tr)
        if is_helical(cfg, mesh):
            table = dict(teeth=g.teeth, normal_module=g.helical_normal_module,
                         pressure_angle=g.pressure_angle, helix_angle=g.helix_angle,
                         face_width=g.face_width, profile_shift=g.profile_shift,
                         bore_diameter=bore)  # fmt: skip
            if tr is not None:
                table["tip_relief"] = tr
            gears.append(gear_from_dict(table, key))
            continue
        try:
            gears.append(SpurGear(teeth=g.teeth, module=g.pitch_diameter / g.teeth,
                                  pressure_angle=g.pressure_angle, face_width=g.face_width,
                                  profile_shift=g.profile_shift, tip_relief=tr,
                                  bore_diameter=bore))  # fmt: skip
        except GearParameterError as exc:
            raise GearParameterError(f"{key}.{exc.name}", exc.value, exc.allowed) from None
    try:
        return GearPairGeometry(*gears, centre_distance=mesh.centre_distance)
    except GearParameterError as exc:  # name the description's gears
        name = exc.name
        for short, role in (("g1", "driving"), ("g2", "driven")):
            if name.startswith(short + "."):
                name = f"gears[{getattr(mesh, role)}]" + name[len(short):]
        raise GearParameterError(name, exc.value, exc.allowed) from None


def _resolve_geometry(cfg, from_geometry):
    """Replace the placeholders by the stiffness (and error) from the gears' geometry.

    Each mesh is loaded by the torque its driving gear carries: the input torque scaled
    by the speed ratio (no losses). The loaded error takes the mesh's slices and lead
    gaps (crowning, lead slope, misalignment); a mesh of several slices gets the
    stiffness of its transverse section (one slice at mid-face), which each slice takes
    shifted by its stagger (see :class:`MeshSpec`).
    """
    meshes = list(cfg.meshes)
    T_in = abs(cfg.input_torque)
    w_in = abs(cfg.speed_ratio(cfg.input_rotor))
    for i, (method, nh, error) in from_geometry.items():
        m = meshes[i]
        pair = mesh_pair_geometry(cfg, m)
        torque = T_in * w_in / abs(cfg.speed_ratio(cfg.rotor(m.driving)))
        # several slices: the transverse section's stiffness, each slice shifted by its stagger
        section = {"slices": 1} if (m.slices or 1) > 1 else {}
        ms = pair.mesh_stiffness(method, torque=torque or None, harmonics=nh, **section)
        changes = {"stiffness": ms.mean, "stiffness_harmonics": ms.harmonics}
        if error:
            if torque <= 0:
                raise GearParameterError(f"meshes[{m.name}].error", "geometry",
                                         "a loaded mesh (give [operation] input_torque or load_torque)")  # fmt: skip
            te = pair.transmission_error(torque, slices=m.slices, lead_crowning=m.lead_crowning,
                                         lead_slope=m.lead_slope, misalignment=m.misalignment)  # fmt: skip
            mean, h = te.model_error_series(nh)
            changes.update(error_mean=mean, error=h)
        meshes[i] = dataclasses.replace(m, **changes)
    return dataclasses.replace(cfg, meshes=tuple(meshes))


def _gear_defaults(entry, index, shafts, sources):
    """Note the gear values the disc will supply; its bore defaults to the shaft's diameter."""
    if not isinstance(entry, dict):
        return entry
    entry = {_ALIASES.get(k, k): v for k, v in entry.items()}
    name = entry.get("name", f"gear{index + 1}")
    key = f"gears[{name}]"
    if "pressure_angle" not in entry:
        sources.append((f"{key}.pressure_angle", "default: 20 deg"))
    missing = [n for n in ("mass", "polar_inertia") if n not in entry]
    if not missing:
        if "diametral_inertia" not in entry:
            sources.append((f"{key}.diametral_inertia", "default: half the polar inertia (thin disc)"))
        return entry
    if "diametral_inertia" not in entry:
        missing.append("diametral_inertia")
    rho = entry.get("density", STEEL_DENSITY)
    if "bore_diameter" not in entry:
        sh = shafts.get(entry.get("shaft"))
        entry["bore_diameter"] = sh.outer_diameter if sh is not None else 0.0
        where = (f"the outer diameter of shaft {sh.name!r}" if sh is not None
                 else "0, a solid blank")  # fmt: skip
        sources.append((f"{key}.bore_diameter", f"default: {where}"))
    if "density" not in entry:
        sources.append((f"{key}.density", "default: steel"))
    blank = "webbed disc (rim and web)" if "rim_thickness" in entry else "disc"
    for n in missing:
        sources.append((f"{key}.{n}", f"geometry: {blank} of the pitch diameter less the bore, "
                                      f"face width, density {rho:g} kg/m^3"))  # fmt: skip
    return entry


def _mesh_defaults(entry, index, sources):
    """Note the mesh values that come from geometry or defaults."""
    if not isinstance(entry, dict):
        return entry
    entry = dict(entry)
    key = f"meshes[{entry.get('name', f'mesh{index + 1}')}]"
    if "stiffness" not in entry:
        entry["stiffness"] = "iso6336"
        entry.setdefault("stiffness_harmonics", 0)
        sources.append((f"{key}.stiffness", "geometry: ISO 6336-1 Method B c_gamma_alpha b "
                                            "(stiffness not given)"))  # fmt: skip
    elif isinstance(entry["stiffness"], str):
        sources.append((f"{key}.stiffness", f"geometry: {entry['stiffness']}"))
    if "damping_ratio" not in entry:
        sources.append((f"{key}.damping_ratio",
                        f"default: DEFAULT_MESH_DAMPING_RATIO = {DEFAULT_MESH_DAMPING_RATIO:g}"))  # fmt: skip
    if "full_backlash" in entry:
        sources.append((f"{key}.backlash", "half of full_backlash"))
    elif "backlash" not in entry:
        sources.append((f"{key}.backlash", "default: 0 (no backlash)"))
    return entry


def _build(cls, table, entry, index):
    where = f"{table}[{index}]"
    if not isinstance(entry, dict):
        raise GearParameterError(where, entry, "a table of keys")
    entry = {_ALIASES.get(k, k): v for k, v in entry.items()}
    names = [f.name for f in dataclasses.fields(cls)]
    check_keys(entry, names, where)
    if "name" in names and "name" not in entry:
        entry["name"] = f"{table[:-1]}{index + 1}"
    required = [
        f.name for f in dataclasses.fields(cls)
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    ]  # fmt: skip
    for r in required:
        if r not in entry:
            raise GearParameterError(f"{where}.{r}", None, "a value (required key)")
    for k in ("stiffness_harmonics", "error"):
        if k in entry and cls is MeshSpec:
            entry[k] = as_harmonics(entry[k], f"meshes[{entry['name']}].{k}")
    return cls(**entry)


@dataclass(frozen=True)
class GearboxConfig:
    """A validated gearbox description (see the module docstring for the keys).

    Build with :meth:`from_dict` or :meth:`from_toml`; :meth:`to_dict` gives the dict
    back. Derived quantities used by every model live here: the rotor of each gear,
    the running sense and nominal speed of each rotor, the drive-side line of action
    and the equivalent mass of each mesh. :attr:`sources` lists ``(key, where from)`` for
    every value :meth:`from_dict` took from the geometry or a default (:meth:`describe`
    prints them with their values).
    """

    shafts: tuple
    gears: tuple
    bearings: tuple
    meshes: tuple
    operation: Operation
    _sense: dict = field(default=None, repr=False, compare=False)
    planetary: tuple = ()
    sources: tuple = field(default=(), repr=False, compare=False)

    @classmethod
    def from_dict(cls, config):
        """Validate a dict laid out as the TOML file (SI units, angles in degrees)."""
        if isinstance(config, GearboxConfig):
            return config
        if not isinstance(config, dict):
            raise GearParameterError("config", type(config).__name__, "a dict or GearboxConfig")
        known = list(_TABLES) + ["operation", "planetary"]
        for k in config:
            if k not in known:
                near = difflib.get_close_matches(k, known, n=1)
                hint = f"; did you mean {near[0]!r}?" if near else ""
                raise GearParameterError(k, "...", f"one of the tables {known}{hint}")
        tables = {}
        from_geometry = {}
        sources = []
        for t, c in _TABLES.items():
            entries = config.get(t, [])
            if not isinstance(entries, (list, tuple)):
                raise GearParameterError(t, entries, "an array of tables ([[...]] in TOML)")
            if t == "shafts":
                for i, e in enumerate(entries):
                    if isinstance(e, dict):
                        left = [k for k in ("E", "density") if k not in e]
                        if left:
                            sources.append((f"shafts[{e.get('name', f'shaft{i + 1}')}]."
                                            + "/".join(left), "default: steel (E 210 GPa, "
                                            "G = E / 2.6, 7850 kg/m^3)"))  # fmt: skip
            if t == "gears":
                shafts = {s.name: s for s in tables["shafts"]}
                entries = [_gear_defaults(e, i, shafts, sources) for i, e in enumerate(entries)]
            if t == "meshes":
                entries = [_mesh_defaults(e, i, sources) for i, e in enumerate(entries)]
                entries = [_geometry_placeholder(e, i, from_geometry) for i, e in enumerate(entries)]
            tables[t] = tuple(_build(c, t, e, i) for i, e in enumerate(entries))
        op_entry = config.get("operation", {})
        if isinstance(op_entry, dict) and "input_speed_rpm" in op_entry:
            sources.append(("operation.input_speed", "from input_speed_rpm"))
        op = _build(Operation, "operation", op_entry, 0)
        for name, (read, _) in TABLE_EXTENSIONS.items():
            if name in config:
                tables[name] = read(config[name])
        cfg = cls(**tables, operation=op, sources=tuple(sources))
        return _resolve_geometry(cfg, from_geometry) if from_geometry else cfg

    @classmethod
    def from_toml(cls, path):
        """Read and validate a TOML file."""
        try:
            import tomllib
        except ModuleNotFoundError:  # Python 3.10
            import tomli as tomllib
        with open(path, "rb") as fh:
            return cls.from_dict(tomllib.load(fh))

    def to_dict(self):
        """The description as a plain dict (TOML layout)."""
        def clean(obj):
            return {k: v for k, v in dataclasses.asdict(obj).items() if v is not None}

        return {
            "shafts": [clean(s) for s in self.shafts],
            "gears": [clean(g) for g in self.gears],
            "bearings": [clean(b) for b in self.bearings],
            "meshes": [clean(m) for m in self.meshes],
            "operation": clean(self.operation),
            **({"planetary": [st.to_dict() for st in self.planetary]} if self.planetary else {}),
        }

    def __post_init__(self):
        if self.planetary:
            if "planetary" not in TABLE_EXTENSIONS:
                raise GearParameterError("planetary", "given", "gearmbs.planetary imported")
            TABLE_EXTENSIONS["planetary"][1](self)
            return
        if not self.gears and not self.shafts:
            raise GearParameterError("gears", [], "at least one gear or shaft")
        for t in ("shafts", "gears", "bearings", "meshes"):
            names = [o.name for o in getattr(self, t)]
            dup = sorted({n for n in names if names.count(n) > 1})
            if dup:
                raise GearParameterError(f"{t}.name", dup[0], "a name used once")
        shafts = {s.name: s for s in self.shafts}
        gears = {g.name: g for g in self.gears}
        for g in self.gears:
            if g.shaft is None:
                continue
            if g.shaft not in shafts:
                raise GearParameterError(f"gears[{g.name}].shaft", g.shaft,
                                         f"one of the shafts {sorted(shafts)}")  # fmt: skip
            L = shafts[g.shaft].length
            if not 0.0 <= g.position <= L:
                raise GearParameterError(f"gears[{g.name}].position", g.position,
                                         f"on shaft {g.shaft!r}, in [0, {L:g}] m")  # fmt: skip
        # a bearing named by a gear that sits on a shaft is a bearing of that shaft there
        object.__setattr__(self, "bearings", tuple(
            dataclasses.replace(b, gear=None, shaft=gears[b.gear].shaft,
                                position=gears[b.gear].position)
            if b.gear in gears and gears[b.gear].shaft is not None else b
            for b in self.bearings))  # fmt: skip
        for b in self.bearings:
            key = f"bearings[{b.name}]"
            if b.gear is not None:
                if b.gear not in gears:
                    raise GearParameterError(f"{key}.gear", b.gear, f"one of the gears {sorted(gears)}")
            else:
                if b.shaft not in shafts:
                    raise GearParameterError(f"{key}.shaft", b.shaft,
                                             f"one of the shafts {sorted(shafts)}")  # fmt: skip
                L = shafts[b.shaft].length
                if not 0.0 <= b.position <= L:
                    raise GearParameterError(f"{key}.position", b.position,
                                             f"on shaft {b.shaft!r}, in [0, {L:g}] m")  # fmt: skip
        for g in self.gears:
            if g.shaft is None and not any(b.gear == g.name for b in self.bearings):
                raise GearParameterError(f"gears[{g.name}].shaft", None,
                                         "a shaft, or at least one bearing naming this gear")  # fmt: skip
        for s in self.shafts:
            if not any(b.shaft == s.name for b in self.bearings):
                raise GearParameterError(f"shafts[{s.name}]", s.name,
                                         "a shaft carried by at least one bearing")  # fmt: skip
        for m in self.meshes:
            key = f"meshes[{m.name}]"
            for role in ("driving", "driven"):
                if getattr(m, role) not in gears:
                    raise GearParameterError(f"{key}.{role}", getattr(m, role),
                                             f"one of the gears {sorted(gears)}")  # fmt: skip
            g1, g2 = gears[m.driving], gears[m.driven]
            if g1.shaft is not None and g1.shaft == g2.shaft:
                raise GearParameterError(f"{key}.driven", m.driven,
                                         f"a gear on another shaft than {m.driving!r} "
                                         f"(both are on {g1.shaft!r})")  # fmt: skip
            if not math.isclose(g1.pressure_angle, g2.pressure_angle, rel_tol=1e-12):
                raise GearParameterError(f"{key}.driven", m.driven,
                                         f"a gear with the pressure angle of {m.driving!r} "
                                         f"({g1.pressure_angle} deg)")  # fmt: skip
            for n in self.meshes[:self.meshes.index(m)]:  # one partner per direction of a gear
                for g in {m.driving, m.driven} & {n.driving, n.driven}:
                    here = m.orientation + (0.0 if g == m.driving else 180.0)
                    there = n.orientation + (0.0 if g == n.driving else 180.0)
                    if abs((here - there + 180.0) % 360.0 - 180.0) < 1e-6:
                        raise GearParameterError(f"{key}.orientation", m.orientation,
                                                 f"a direction from gear {g!r} other than that "
                                                 f"of mesh {n.name!r} (both partners would sit "
                                                 "at the same place)")  # fmt: skip
            a = g1.pitch_radius + g2.pitch_radius
            if m.centre_distance is not None and not math.isclose(
                m.centre_distance, a, rel_tol=1e-6
            ):
                raise GearParameterError(f"{key}.centre_distance", m.centre_distance,
                                         f"the sum of the pitch radii, {a:.6g} m "
                                         "(profile-shifted pairs are not modelled)")  # fmt: skip
            _check_helical_mesh(key, m, g1, g2)
        object.__setattr__(self, "meshes", tuple(_with_slices(self, m) for m in self.meshes))
        for i, g in enumerate(self.gears):
            other = next((h for h in self.gears[:i] if g.shaft is not None and h.shaft == g.shaft
                          and abs(h.position - g.position) <= 1e-9 * shafts[g.shaft].length),
                         None)  # fmt: skip
            if other is not None:
                raise GearParameterError(f"gears[{g.name}].position", g.position,
                                         f"a place on shaft {g.shaft!r} not taken by gear "
                                         f"{other.name!r}")  # fmt: skip
        self._rotors_and_senses()
        lo, hi = PITCH_LINE_VELOCITY_RANGE
        for m in self.meshes:
            warn_unusual(f"meshes[{m.name}] pitch-line velocity from operation.input_speed = "
                         f"{self.operation.input_speed:g} rad/s", self.pitch_line_velocity(m),
                         lo, hi, "m/s", "a spur gear (input_speed is in rad/s; give "
                         "input_speed_rpm for rpm)")  # fmt: skip
        op = self.operation
        for role in ("input", "load"):
            name = getattr(op, role)
            if name is not None and name not in gears and name not in shafts:
                raise GearParameterError(f"operation.{role}", name,
                                         f"a gear or shaft name ({sorted(gears) + sorted(shafts)})")  # fmt: skip
            if name in shafts:
                pos = getattr(op, f"{role}_position")
                L = shafts[name].length
                if pos is None or not 0.0 <= pos <= L:
                    raise GearParameterError(f"operation.{role}_position", pos,
                                             f"a position on shaft {name!r} in [0, {L:g}] m")  # fmt: skip

    # ---- derived quantities ------------------------------------------------------------

    def gear(self, name):
        """The :class:`GearSpec` called `name`."""
        for g in self.gears:
            if g.name == name:
                return g
        raise GearParameterError("gear", name, f"one of {[g.name for g in self.gears]}")

    def shaft(self, name):
        """The :class:`Shaft` called `name`."""
        for s in self.shafts:
            if s.name == name:
                return s
        raise GearParameterError("shaft", name, f"one of {[s.name for s in self.shafts]}")

    # earlier names of the rotor helpers ("carrier" is a planetary carrier now)
    def carrier(self, gear_name):
        """Deprecated name of :meth:`rotor`."""
        _old_name("GearboxConfig.carrier()", "GearboxConfig.rotor()")
        return self.rotor(gear_name)

    @property
    def carriers(self):
        """Deprecated name of :attr:`rotors`."""
        _old_name("GearboxConfig.carriers", "GearboxConfig.rotors")
        return self.rotors

    @property
    def input_carrier(self):
        """Deprecated name of :attr:`input_rotor`."""
        _old_name("GearboxConfig.input_carrier", "GearboxConfig.input_rotor")
        return self.input_rotor

    @property
    def load_carrier(self):
        """Deprecated name of :attr:`load_rotor`."""
        _old_name("GearboxConfig.load_carrier", "GearboxConfig.load_rotor")
        return self.load_rotor

    def rotor(self, gear_name):
        """The rotor of a gear: its shaft's name, or the gear's own name."""
        g = self.gear(gear_name)
        return g.shaft if g.shaft is not None else g.name

    @property
    def rotors(self):
        """Rotor names (a shaft, or a gear carried by its own bearings): shafts first."""
        return tuple(s.name for s in self.shafts) + tuple(
            g.name for g in self.gears if g.shaft is None
        )

    def _rotors_and_senses(self):
        # running sense +1 (counter-clockwise) / -1 and speed ratio of each rotor
        if self._sense is not None:
            return self._sense
        rotors = self.rotors
        start = self.input_rotor if self.meshes else rotors[0]
        sense = {start: (1, 1.0)}
        frontier = [start]
        while frontier:
            c = frontier.pop()
            s, ratio = sense[c]
            for m in self.meshes:
                a, b = self.rotor(m.driving), self.rotor(m.driven)
                za, zb = self.gear(m.driving).teeth, self.gear(m.driven).teeth
                for this, other, zt, zo in ((a, b, za, zb), (b, a, zb, za)):
                    if this != c:
                        continue
                    new = (-s, ratio * zt / zo)
                    if other in sense:
                        if sense[other][0] != new[0] or not math.isclose(sense[other][1], new[1]):
                            raise GearParameterError(f"meshes[{m.name}]", m.name,
                                                     "a gear train without a closed loop of "
                                                     "inconsistent ratios or senses")  # fmt: skip
                    else:
                        sense[other] = new
                        frontier.append(other)
        missing = [c for c in rotors if c not in sense]
        if missing:
            raise GearParameterError("meshes", missing[0],
                                     f"every shaft or gear connected to the input by meshes "
                                     f"({missing[0]!r} is not)")  # fmt: skip
        object.__setattr__(self, "_sense", sense)
        return sense

    @property
    def input_rotor(self):
        op = self.operation
        if op.input is not None:
            return op.input if op.input in self.rotors else self.rotor(op.input)
        return self.rotor(self.meshes[0].driving) if self.meshes else self.rotors[0]

    def sense(self, rotor):
        """+1 if `rotor` turns counter-clockwise about +z in operation, -1 otherwise."""
        return self._rotors_and_senses()[rotor][0]

    def speed(self, rotor):
        """Nominal signed angular speed of a rotor about +z (rad/s)."""
        return self.speed_ratio(rotor) * self.operation.input_speed

    def speed_ratio(self, rotor):
        """Signed speed of a rotor about +z per unit input speed."""
        s, ratio = self._rotors_and_senses()[rotor]
        return s * ratio

    def mesh_geometry(self, mesh):
        """Drive-side line of action and signs of one mesh.

        Returns ``(n, s, rb1, rb2)``: the unit vector n (x, y) from driving to driven
        gear along which the driving flank pushes, the driving gear's running sense s, and
        the base radii, such that the drive-flank deflection is
        ``delta = n.(u1 - u2) + s (rb1 theta1 + rb2 theta2)``. For ``s = +1`` this is
        ``n = (sin(alpha - psi), cos(alpha - psi))`` of the notes; ``s = -1`` mirrors it
        about the line of centres.
        """
        m = mesh if isinstance(mesh, MeshSpec) else self.mesh(mesh)
        g1, g2 = self.gear(m.driving), self.gear(m.driven)
        s = self.sense(self.rotor(m.driving))
        alpha = math.radians(g1.transverse_pressure_angle)
        psi = math.radians(m.orientation)
        lx, ly = math.sin(alpha), s * math.cos(alpha)
        n = (math.cos(psi) * lx - math.sin(psi) * ly, math.sin(psi) * lx + math.cos(psi) * ly)
        return n, s, g1.base_radius, g2.base_radius

    def mesh_lines(self, mesh, loaded="drive"):
        """Drive and coast line-of-action vectors of a mesh over the two gears' coordinates.

        Returns ``(v, vc, s)``: two 12-vectors over (x, y, z, rx, ry, rz) of the driving
        gear's node, then the driven gear's, with ``delta = v.q`` the drive-flank and
        ``delta_c = vc.q`` the coast-flank deflection, and s the driving gear's running
        sense. The coast line is the other common tangent of the base circles, the drive
        line mirrored about the line of centres. The one-line model (``flanks =
        "single"``) follows the loaded flank: under a reversed load (`loaded` ``"coast"``)
        its line is the coast line, ``v = -vc``. Helical gears: the 3-D line of action at
        the mid-planes (:func:`gearmbs.gearbox.helical.mesh_vector`, coast flank with the
        other sense), with its axial and tilt entries; the mean of :meth:`mesh_slices`.
        """
        m = mesh if isinstance(mesh, MeshSpec) else self.mesh(mesh)
        if is_helical(self, m):  # the 3-D line of action at the mid-planes
            V, Vc, s, _ = self.mesh_slices(m, loaded, slices=1)
            return list(V[0]), list(Vc[0]), s
        (nx, ny), s, rb1, rb2 = self.mesh_geometry(m)
        psi = math.radians(m.orientation)
        ex, ey = math.cos(psi), math.sin(psi)
        dot = nx * ex + ny * ey
        ncx, ncy = 2 * dot * ex - nx, 2 * dot * ey - ny
        v = [nx, ny, 0.0, 0.0, 0.0, s * rb1, -nx, -ny, 0.0, 0.0, 0.0, s * rb2]
        vc = [ncx, ncy, 0.0, 0.0, 0.0, -s * rb1, -ncx, -ncy, 0.0, 0.0, 0.0, -s * rb2]
        if loaded == "coast" and m.flanks != "two":
            v, vc = [-x for x in vc], [-x for x in v]
        return v, vc, s

    @positional_for_now("slices")
    def mesh_slices(self, mesh, loaded="drive", *, slices=None):
        """Drive and coast vectors of a mesh's face-width slices, and their lead gaps.

        Returns ``(V, Vc, s, gap)``: ``(n, 12)`` arrays over the two gears' coordinates
        (as :meth:`mesh_lines`) with slice j's deflections ``V[j].q`` and ``Vc[j].q``
        (:func:`gearmbs.gearbox.helical.slice_vectors`, the coast flank with the other
        sense), the driving gear's running sense, and the ``(n,)`` initial gaps of the
        loaded flank's slices from the mesh's lead crowning, lead slope and misalignment
        (:func:`gearmbs.geometry.load_distribution.lead_gap`); the mesh force is shared
        ``k / n`` per slice. A spur mesh of one slice is :meth:`mesh_lines` itself, gap 0.
        `slices` overrides the mesh's.
        """
        import numpy as np

        from ..geometry.load_distribution import lead_gap
        from .helical import slice_vectors

        m = mesh if isinstance(mesh, MeshSpec) else self.mesh(mesh)
        n = (m.slices or 1) if slices is None else slices
        if n == 1 and not is_helical(self, m):
            v, vc, s = self.mesh_lines(m, loaded)
            return np.array([v]), np.array([vc]), s, np.zeros(1)
        pair = mesh_pair_geometry(self, m)
        s = self.sense(self.rotor(m.driving))
        psi = math.radians(m.orientation)
        V = slice_vectors(pair, n, psi, sense=s)
        Vc = slice_vectors(pair, n, psi, sense=-s)
        if loaded == "coast" and m.flanks != "two":
            V, Vc = -Vc, -V
        b = pair.face_width
        gap = lead_gap((np.arange(n) + 0.5) * (b / n), b, m.lead_crowning, m.lead_slope,
                       m.misalignment)  # fmt: skip
        return V, Vc, s, gap

    def mesh(self, name):
        """The :class:`MeshSpec` called `name`."""
        for m in self.meshes:
            if m.name == name:
                return m
        raise GearParameterError("mesh", name, f"one of {[m.name for m in self.meshes]}")

    def mesh_frequency(self, mesh):
        """Nominal mesh frequency ``z1 |Omega_1|`` (rad/s)."""
        m = mesh if isinstance(mesh, MeshSpec) else self.mesh(mesh)
        return self.gear(m.driving).teeth * abs(self.speed(self.rotor(m.driving)))

    def equivalent_mass(self, mesh):
        """``me = (rb1^2/I1 + rb2^2/I2)^-1`` of the two gears' polar inertias (kg), Eq. 4."""
        m = mesh if isinstance(mesh, MeshSpec) else self.mesh(mesh)
        g1, g2 = self.gear(m.driving), self.gear(m.driven)
        return 1.0 / (g1.base_radius**2 / g1.polar_inertia + g2.base_radius**2 / g2.polar_inertia)

    def mesh_damping(self, mesh):
        """``c = 2 zeta sqrt(km me)`` (N s/m), as :attr:`GearPairParams.c`."""
        m = mesh if isinstance(mesh, MeshSpec) else self.mesh(mesh)
        return 2.0 * m.damping_ratio * math.sqrt(m.stiffness * self.equivalent_mass(m))

    @property
    def _ratio(self):
        # |input speed / load speed|: the torque ratio of the train
        return abs(self.speed_ratio(self.input_rotor) / self.speed_ratio(self.load_rotor))

    @property
    def load_torque(self):
        """Load torque (N m): given, or the one balancing the input through the meshes."""
        op = self.operation
        if op.load_torque is not None:
            return op.load_torque
        return 0.0 if op.input_torque is None else op.input_torque * self._ratio

    @property
    def input_torque(self):
        """Input torque (N m): given, or the one balancing the load through the meshes
        (with a speed drive: the controller's feed-forward)."""
        op = self.operation
        if op.input_torque is not None:
            return op.input_torque
        return 0.0 if op.load_torque is None else op.load_torque / self._ratio

    @property
    def load_rotor(self):
        op = self.operation
        if op.load is not None:
            return op.load if op.load in self.rotors else self.rotor(op.load)
        return self.rotor(self.meshes[-1].driven) if self.meshes else self.rotors[-1]

    def pitch_line_velocity(self, mesh):
        """Nominal pitch-line velocity ``r1 |Omega_1|`` of a mesh (m/s)."""
        m = mesh if isinstance(mesh, MeshSpec) else self.mesh(mesh)
        return self.gear(m.driving).pitch_radius * abs(self.speed(self.rotor(m.driving)))

    def static_mesh_force(self, mesh):
        """Nominal static mesh force along the line of action, ``T1 / rb1`` (N), with T1 the
        torque the driving gear carries (the input torque through the speed ratios, no
        losses)."""
        m = mesh if isinstance(mesh, MeshSpec) else self.mesh(mesh)
        w_in = abs(self.speed_ratio(self.input_rotor))
        torque = abs(self.input_torque) * w_in / abs(self.speed_ratio(self.rotor(m.driving)))
        return torque / self.gear(m.driving).base_radius

    def excited(self, mesh):
        """Whether a mesh has any excitation: stiffness or transmission-error harmonics."""
        m = mesh if isinstance(mesh, MeshSpec) else self.mesh(mesh)
        return any(abs(a) > 1e-12 * m.stiffness for a, _ in m.stiffness_harmonics) or any(
            a != 0.0 for a, _ in m.error)

    def describe(self):
        """The run's description in physical units, every value from geometry or a default
        marked (plain text, one fact a line).

        Lists the operating point (rad/s, rpm, Hz; torques), each gear (diameters, mass,
        inertias), each mesh (stiffness, damping ratio and coefficient, equivalent mass,
        the rigid-bearing mesh mode, half and full backlash, mesh frequency, pitch-line
        velocity, static force, excitation) and then :attr:`sources`. A gearbox whose
        meshes have no excitation at all says so.
        """
        src = dict(self.sources)

        def mark(key):
            return f"   [{src[key].split(':')[0]}]" if key in src else ""

        op = self.operation
        w = op.input_speed
        lines = ["operating point:",
                 f"  input speed {w:.6g} rad/s = {w / RPM:.6g} rpm = {w / (2 * math.pi):.6g} Hz"
                 f" (rotor {self.input_rotor!r}){mark('operation.input_speed')}",
                 f"  input torque {self.input_torque:.6g} N m, load torque {self.load_torque:.6g} "
                 f"N m, drive {op.drive!r}"]  # fmt: skip
        lines.append("gears:")
        for g in self.gears:
            k = f"gears[{g.name}]"
            bore = "" if g.bore_diameter is None else f", bore {g.bore_diameter * 1e3:.5g} mm"
            fw = "" if g.face_width is None else f", face width {g.face_width * 1e3:.5g} mm"
            lines.append(f"  {g.name}: {g.teeth} teeth, pitch diameter {g.pitch_diameter * 1e3:.5g}"
                         f" mm{fw}{bore}{mark(k + '.bore_diameter')}")  # fmt: skip
            for n, unit in (("mass", "kg"), ("polar_inertia", "kg m^2"),
                            ("diametral_inertia", "kg m^2")):  # fmt: skip
                lines.append(f"    {n} {getattr(g, n):.6g} {unit}{mark(f'{k}.{n}')}")
        lines.append("meshes:")
        quiet = []
        for m in self.meshes:
            k = f"meshes[{m.name}]"
            me = self.equivalent_mass(m)
            wm = self.mesh_frequency(m)
            f0 = math.sqrt(m.stiffness / me) / (2 * math.pi)
            b = self.gear(m.driving).face_width or self.gear(m.driven).face_width
            spec = f" = {m.stiffness / b / 1e9:.4g} N/(mm um)" if b else ""
            lines += [f"  {m.name}: {m.driving} drives {m.driven}",
                      f"    stiffness {m.stiffness:.6g} N/m{spec}{mark(k + '.stiffness')}",
                      f"    damping ratio {m.damping_ratio:.4g}, damping {self.mesh_damping(m):.5g}"
                      f" N s/m{mark(k + '.damping_ratio')}",
                      f"    equivalent mass {me:.6g} kg, mesh mode on rigid bearings "
                      f"sqrt(km/me) / 2 pi = {f0:.6g} Hz",
                      f"    backlash {m.backlash * 1e6:.4g} um half, {2 * m.backlash * 1e6:.4g} um "
                      f"full (along the line of action){mark(k + '.backlash')}",
                      f"    mesh frequency {wm:.6g} rad/s = {wm / (2 * math.pi):.6g} Hz, "
                      f"pitch-line velocity {self.pitch_line_velocity(m):.4g} m/s, static force "
                      f"{self.static_mesh_force(m):.6g} N"]  # fmt: skip
            if self.excited(m):
                ns = sum(1 for a, _ in m.stiffness_harmonics if abs(a) > 1e-12 * m.stiffness)
                lines.append(f"    excitation: {ns} stiffness harmonics, {len(m.error)} "
                             f"transmission-error harmonics")  # fmt: skip
            else:
                quiet.append(m.name)
                lines.append("    excitation: none (constant stiffness, no transmission error)")
        if self.meshes and len(quiet) == len(self.meshes):
            lines.append("NOTE: no excitation at all: no mesh has stiffness or transmission-error "
                         "harmonics, so the response is the static deflection (give "
                         "`stiffness_harmonics`, `error`, or stiffness = 'potential-energy' with "
                         "error = 'geometry')")  # fmt: skip
        if self.sources:
            lines.append("values from geometry or defaults:")
            lines += [f"  {key}: {why}" for key, why in self.sources]
        return "\n".join(lines)


@positional_for_now("orientation", "flanks", "phase", "masses")
def lumped_pair_config(params, bearings, *, orientation=0.0, flanks="single", phase="time",
                       masses=None):  # fmt: skip
    """A :class:`GearboxConfig` of the torsional pair `params` with its gears on bearings.

    Parameters
    ----------
    params : GearPairParams
        The pair (inertias, base radii, mesh, torque, mesh frequency).
    bearings : (dict, dict)
        Keys of :class:`BearingSpec` for gear 1 and gear 2 (kxx, kyy, ...).
    orientation : float
        Line of centres (degrees).
    flanks : {"single", "two"}
        Default ``"single"`` here, unlike a gearbox description: this is the paper's
        torsional pair put on bearings, compared with the torsional models and the
        harmonic balance (which takes one line); the two agree in pure torsion.
    masses : (float, float), optional
        Gear masses (kg); default solid steel discs of pitch diameter and face width.
    """
    gears = []
    for i, g in enumerate((params.gear1, params.gear2), start=1):
        m = masses[i - 1] if masses is not None else (
            7850.0 * math.pi * g.pitch_radius**2 * g.face_width)  # fmt: skip
        gears.append(dict(name=f"gear{i}", teeth=g.z, module=g.module, mass=m,
                          pressure_angle=math.degrees(g.pressure_angle),
                          polar_inertia=g.inertia, face_width=g.face_width))  # fmt: skip
    return GearboxConfig.from_dict(dict(
        gears=gears,
        bearings=[dict(name=f"bearing{i}", gear=f"gear{i}", **bearings[i - 1]) for i in (1, 2)],
        meshes=[dict(name="mesh", driving="gear1", driven="gear2", stiffness=params.km,
                     stiffness_harmonics=params.stiffness, damping_ratio=params.zeta,
                     backlash=params.b, error_mean=params.error_mean, error=params.error,
                     orientation=orientation, flanks=flanks, phase=phase,
                     gap_damping=params.gap_damping)],
        operation=dict(input_speed=params.input_speed, input_torque=params.T1),
    ))  # fmt: skip


@positional_for_now("disc", "bearing_stiffness", "elements", "E", "density", "input_speed")
def disc_on_shaft_config(length=0.6, outer_diameter=0.03, *, disc=(10.0, 0.05, 0.025),
                         bearing_stiffness=None, elements=8, E=2.1e11, density=7850.0,
                         input_speed=100.0):  # fmt: skip
    """A :class:`GearboxConfig` of one disc at mid-span of a shaft on two end bearings.

    The Jeffcott rotor (light shaft) and the spinning rigid rotor (stiff shaft) of the
    classical rotordynamics checks. ``disc = (mass, polar, diametral inertia)``;
    ``bearing_stiffness=None`` pins the ends (rigid bearings), a number gives isotropic
    bearings of that stiffness (N/m).
    """
    k = bearing_stiffness
    bearing = dict(rigid=True, kxx=0, kyy=0) if k is None else dict(kxx=k, kyy=k)
    m, Ip, Id = disc
    return GearboxConfig.from_dict(dict(
        shafts=[dict(name="s", length=length, outer_diameter=outer_diameter, elements=elements,
                     E=E, density=density)],
        gears=[dict(name="disc", shaft="s", position=length / 2, teeth=30, module=0.003,
                    mass=m, polar_inertia=Ip, diametral_inertia=Id)],
        bearings=[dict(name="a", shaft="s", position=0.0, **bearing),
                  dict(name="b", shaft="s", position=length, **bearing)],
        operation=dict(input_speed=input_speed)))  # fmt: skip
