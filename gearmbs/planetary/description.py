"""A planetary stage described by data: sun, ring, carrier, N planets and two meshes.

Frozen dataclasses read from a ``[[planetary]]`` table (SI units, angles in degrees),
validated with errors naming the key. Only the description: :mod:`gearmbs.planetary.lumped`
builds the linear model of the literature, :mod:`gearmbs.mbs.planetary` the exudyn model.

Conventions (``docs/planetary.md``; Lin & Parker 1999): transverse plane (x, y), rotations about +z,
planet n at ``psi_n`` on the carrier from +x (counter-clockwise), carrier radius
``a = r_s + r_p`` (pitch radii), ``r_r = r_s + 2 r_p`` (no profile shift). Mesh phases
are time phases: the stiffness and error series of mesh k run in
``omega_m t - 2 pi gamma_k`` with ``omega_m = z_s |Omega_s - Omega_c|`` and the phases
``gamma_k`` of :meth:`PlanetaryStage.mesh_phases`; a series' phase 0 is a tooth pair in
contact at the pitch point of planet 1's mesh at ``t = 0``.

TOML layout (more keys may be added, none of these renamed)::

    [[planetary]]  name, planets, planet_angles, module, pressure_angle,
                   sun_pressure_angle, ring_pressure_angle, phasing
    [planetary.sun]      teeth, pitch_diameter, mass, polar_inertia, torsional_stiffness,
                         torsional_damping, bearing
    [planetary.ring]     same keys (teeth = internal teeth)
    [planetary.carrier]  mass, polar_inertia, torsional_stiffness, torsional_damping, bearing
    [planetary.planet]   teeth, pitch_diameter, mass, polar_inertia, bearing, pin_errors
    [planetary.sun_mesh] stiffness, stiffness_harmonics, damping_ratio, backlash, error_mean,
                         error, flanks, gap_damping
    [planetary.ring_mesh] same
    bearing = { k | kxx, kyy, kxy, kyx, c | cxx, cyy, cxy, cyx }
"""

import dataclasses
import math
import warnings
from dataclasses import dataclass

from ..errors import GearParameterError, GearUnitWarning, check_keys, warn_unusual
from ..errors import check_number as _num
from ..errors import check_whole as _int
from ..gearbox.description import MeshSpec

PHASINGS = ("geometry", "in-phase")
CENTRAL = ("sun", "ring", "carrier")


def _set(obj, name, value):
    object.__setattr__(obj, name, value)


@dataclass(frozen=True)
class StageBearing:
    """A linear support: stiffness ``[[kxx, kxy], [kyx, kyy]]`` (N/m) and damping (N s/m).

    For a central member it acts between the member and ground; for the planets it is the
    pin bearing, acting in the carrier frame (radial, tangential). Build from a table with
    :meth:`from_table` (``k`` and ``c`` set the isotropic values).
    """

    kxx: float = 0.0
    kyy: float = 0.0
    kxy: float = 0.0
    kyx: float = 0.0
    cxx: float = 0.0
    cyy: float = 0.0
    cxy: float = 0.0
    cyx: float = 0.0

    KEYS = ("k", "c", "kxx", "kyy", "kxy", "kyx", "cxx", "cyy", "cxy", "cyx", "shaft",
            "position")  # fmt: skip

    @classmethod
    def from_table(cls, table, where):
        """Read ``{k = ...}`` or ``{kxx = ..., kyy = ..., ...}``; `where` names the key."""
        check_keys(table, cls.KEYS, where)
        if "shaft" in table or "position" in table:
            raise GearParameterError(f"{where}.shaft", table.get("shaft"),
                                     "not yet supported for planetary stages: give the "
                                     "member its own bearing (k or kxx, kyy, ...)")  # fmt: skip
        t = dict(table)
        for iso, (a, b) in (("k", ("kxx", "kyy")), ("c", ("cxx", "cyy"))):
            if iso in t:
                if a in t or b in t:
                    raise GearParameterError(f"{where}.{iso}", t[iso],
                                             f"either `{iso}` or `{a}`/`{b}`, not both")  # fmt: skip
                v = t.pop(iso)
                t[a] = t[b] = v
        out = {}
        for n, v in t.items():
            out[n] = _num(f"{where}.{n}", v, 0.0 if n in ("kxx", "kyy", "cxx", "cyy") else None)
        return cls(**out)

    @property
    def K(self):
        return ((self.kxx, self.kxy), (self.kyx, self.kyy))

    @property
    def C(self):
        return ((self.cxx, self.cxy), (self.cyx, self.cyy))

    @property
    def isotropic(self):
        """True if stiffness and damping are ``k I`` and ``c I``."""
        return (self.kxx == self.kyy and self.kxy == self.kyx == 0.0
                and self.cxx == self.cyy and self.cxy == self.cyx == 0.0)  # fmt: skip


@dataclass(frozen=True)
class StageMember:
    """A central member (sun, ring, carrier) or the (identical) planets of a stage.

    Parameters
    ----------
    role : {"sun", "ring", "carrier", "planet"}
    teeth : int
        External teeth (sun, planet) or internal teeth (ring); None for the carrier.
    pitch_radius : float
        Pitch radius (m); for the carrier the planet-centre radius ``r_s + r_p``.
    mass, polar_inertia : float
        kg, kg m^2.
    torsional_stiffness, torsional_damping : float
        To ground (N m/rad, N m s/rad); 0 = free. Unused for the planets.
    bearing : StageBearing
        Support to ground (central members) or pin bearing (planets).
    """

    role: str
    teeth: int
    pitch_radius: float
    mass: float
    polar_inertia: float
    torsional_stiffness: float = 0.0
    torsional_damping: float = 0.0
    bearing: StageBearing = StageBearing()


@dataclass(frozen=True)
class PlanetaryStage:
    """A validated planetary stage (build with :meth:`from_dict`).

    Attributes
    ----------
    name : str
    planets : int
    planet_angles : tuple of float
        psi_n (degrees).
    sun, ring, carrier, planet : StageMember
    sun_pressure_angle, ring_pressure_angle : float
        Operating pressure angles (degrees).
    phasing : {"geometry", "in-phase"}
    sun_mesh, ring_mesh : gearmbs.gearbox.MeshSpec
        Mesh properties shared by all sun-planet and all ring-planet meshes.
    pin_errors : tuple of (float, float)
        Per planet, the pin position error (tangential, radial) in m, carrier frame.
    """

    name: str
    planets: int
    planet_angles: tuple
    sun: StageMember
    ring: StageMember
    carrier: StageMember
    planet: StageMember
    sun_pressure_angle: float
    ring_pressure_angle: float
    phasing: str
    sun_mesh: MeshSpec
    ring_mesh: MeshSpec
    pin_errors: tuple

    KEYS = ("name", "planets", "planet_angles", "module", "pressure_angle",
            "sun_pressure_angle", "ring_pressure_angle", "phasing", "sun", "ring", "carrier",
            "planet", "sun_mesh", "ring_mesh")  # fmt: skip
    GEAR_KEYS = ("teeth", "pitch_diameter", "mass", "polar_inertia", "torsional_stiffness",
                 "torsional_damping", "bearing")  # fmt: skip
    CARRIER_KEYS = ("mass", "polar_inertia", "torsional_stiffness", "torsional_damping",
                    "bearing")  # fmt: skip
    PLANET_KEYS = ("teeth", "pitch_diameter", "mass", "polar_inertia", "bearing", "pin_errors")
    MESH_KEYS = ("stiffness", "stiffness_harmonics", "damping_ratio", "backlash", "error_mean",
                 "error", "flanks", "gap_damping")  # fmt: skip

    # ---- reading -------------------------------------------------------------------------

    @classmethod
    def from_dict(cls, table, index=0):
        """Validate one ``[[planetary]]`` table (SI units, degrees)."""
        if isinstance(table, PlanetaryStage):
            return table
        where = f"planetary[{index}]"
        check_keys(table, cls.KEYS, where)
        name = table.get("name", f"stage{index + 1}" if index else "stage")
        if not isinstance(name, str) or not name or "." in name:
            raise GearParameterError(f"{where}.name", name, "a non-empty name without '.'")
        where = f"planetary[{name}]"
        for t in ("sun", "ring", "carrier", "planet", "sun_mesh", "ring_mesh"):
            if t not in table:
                raise GearParameterError(f"{where}.{t}", None, "a table (required)")
        N = _int(f"{where}.planets", table.get("planets"), 2)
        module = table.get("module")
        if module is not None:
            module = _num(f"{where}.module", module, 0.0, strict=True)
        alpha = _num(f"{where}.pressure_angle", table.get("pressure_angle", 20.0))
        a_s = _num(f"{where}.sun_pressure_angle", table.get("sun_pressure_angle", alpha))
        a_r = _num(f"{where}.ring_pressure_angle", table.get("ring_pressure_angle", alpha))
        for key, v in (("pressure_angle", alpha), ("sun_pressure_angle", a_s),
                       ("ring_pressure_angle", a_r)):  # fmt: skip
            if not 0.0 < v < 90.0:
                raise GearParameterError(f"{where}.{key}", v, "in (0, 90) degrees")
        phasing = table.get("phasing", "geometry")
        if phasing not in PHASINGS:
            raise GearParameterError(f"{where}.phasing", phasing, f"one of {PHASINGS}")

        gears = {}
        for role, keys in (("sun", cls.GEAR_KEYS), ("ring", cls.GEAR_KEYS),
                           ("planet", cls.PLANET_KEYS)):  # fmt: skip
            t = table[role]
            w = f"{where}.{role}"
            check_keys(t, keys, w)
            for r in ("teeth", "mass", "polar_inertia"):
                if r not in t:
                    raise GearParameterError(f"{w}.{r}", None, "a value (required key)")
            z = _int(f"{w}.teeth", t["teeth"], 3)
            if "pitch_diameter" in t:
                d = _num(f"{w}.pitch_diameter", t["pitch_diameter"], 0.0, strict=True)
                if module is not None and not math.isclose(d, module * z, rel_tol=1e-9):
                    raise GearParameterError(f"{w}.pitch_diameter", d,
                                             f"module * teeth = {module * z:g} when both are given")  # fmt: skip
            elif module is not None:
                d = module * z
            else:
                raise GearParameterError(f"{w}.pitch_diameter", None,
                                         f"a diameter in m (or give `{where}.module`)")  # fmt: skip
            gears[role] = (z, d / 2.0, t)
        zs, rs, _ = gears["sun"]
        zr, rr, _ = gears["ring"]
        zp, rp, _ = gears["planet"]
        if module is not None and zr != zs + 2 * zp:
            raise GearParameterError(f"{where}.ring.teeth", zr,
                                     f"sun + 2 planet teeth = {zs + 2 * zp} (profile-shifted "
                                     "stages are not modelled)")  # fmt: skip
        if not math.isclose(rr, rs + 2 * rp, rel_tol=1e-9):
            raise GearParameterError(f"{where}.ring.pitch_diameter", 2 * rr,
                                     f"sun + 2 planet pitch diameters = {2 * (rs + 2 * rp):g} m "
                                     "(profile-shifted stages are not modelled)")  # fmt: skip
        for role in ("sun", "ring", "planet"):
            z, r, _ = gears[role]
            if not math.isclose(r / z, rs / zs, rel_tol=1e-9):
                raise GearParameterError(f"{where}.{role}.pitch_diameter", 2 * r,
                                         f"the sun's module ({2 * rs / zs:g} m) times the teeth")  # fmt: skip
        a = rs + rp

        angles = table.get("planet_angles")
        if angles is None:
            if (zs + zr) % N:
                raise GearParameterError(f"{where}.planets", N,
                                         f"a number that divides z_s + z_r = {zs + zr} for "
                                         "equally spaced planets (or give `planet_angles` "
                                         "that the teeth allow)")  # fmt: skip
            angles = tuple(360.0 * n / N for n in range(N))
        else:
            if not isinstance(angles, (list, tuple)) or len(angles) != N:
                raise GearParameterError(f"{where}.planet_angles", angles,
                                         f"{N} angles in degrees, one per planet")  # fmt: skip
            angles = tuple(_num(f"{where}.planet_angles[{n}]", v) for n, v in enumerate(angles))
            for n, psi in enumerate(angles):
                turns = (zs + zr) * psi / 360.0
                if abs(turns - round(turns)) > 1e-6:
                    warnings.warn(f"`{where}.planet_angles[{n}]` = {psi!r} deg: (z_s + z_r) "
                                  f"psi / 360 = {turns:.6g} is not an integer, so the teeth "
                                  "cannot be assembled there without a tooth modification; "
                                  "the mesh phases assume they are", GearUnitWarning,
                                  stacklevel=3)  # fmt: skip
        tip = rp + 2.0 * rs / zs  # planet tip radius (addendum = module = 2 r_s / z_s)
        order = sorted(range(N), key=lambda n: angles[n] % 360.0)
        for i, n in enumerate(order):
            m = order[(i + 1) % N]
            gap = (angles[m] - angles[n]) % 360.0 or (360.0 if N == 1 else 0.0)
            dist = 2.0 * a * math.sin(math.radians(gap) / 2.0)
            if dist <= 2.0 * tip:
                raise GearParameterError(f"{where}.planet_angles", list(angles),
                                         f"planets that do not overlap: planets {n + 1} and "
                                         f"{m + 1} are {dist:.4g} m apart, their tip circles "
                                         f"need > {2 * tip:.4g} m")  # fmt: skip

        members = {}
        for role in ("sun", "ring", "planet"):
            z, r, t = gears[role]
            members[role] = cls._member(role, z, r, t, f"{where}.{role}")
        members["carrier"] = cls._member("carrier", None, a, table["carrier"], f"{where}.carrier")

        pt = table["planet"]
        errs = pt.get("pin_errors", [(0.0, 0.0)] * N)
        if not isinstance(errs, (list, tuple)) or len(errs) != N:
            raise GearParameterError(f"{where}.planet.pin_errors", errs,
                                     f"{N} (tangential, radial) pairs in m, one per planet")  # fmt: skip
        pins = []
        for n, e in enumerate(errs):
            if not isinstance(e, (list, tuple)) or len(e) != 2:
                raise GearParameterError(f"{where}.planet.pin_errors[{n}]", e,
                                         "a (tangential, radial) pair in m")  # fmt: skip
            pins.append(tuple(_num(f"{where}.planet.pin_errors[{n}]", v) for v in e))
            for v in pins[-1]:
                warn_unusual(f"{where}.planet.pin_errors[{n}]", v, 1e-7, 1e-3, "m",
                             "a planet pin position error")  # fmt: skip

        meshes = {}
        for key, other in (("sun_mesh", "sun"), ("ring_mesh", "ring")):
            t = table[key]
            w = f"{where}.{key}"
            check_keys(t, cls.MESH_KEYS, w)
            if "stiffness" not in t:
                raise GearParameterError(f"{w}.stiffness", None, "a mean mesh stiffness (N/m)")
            if t.get("flanks", "single") != "single":
                raise GearParameterError(f"{w}.flanks", t["flanks"],
                                         "'single' (one line of action with the symmetric dead "
                                         "zone; two-flank stage meshes are not modelled yet)")  # fmt: skip
            entry = {k: (tuple(tuple(h) for h in v) if k in ("stiffness_harmonics", "error")
                         else v) for k, v in t.items()}  # fmt: skip
            entry.setdefault("flanks", "single")  # the gearbox default is two flanks
            try:
                meshes[key] = MeshSpec(name=f"{name}.{other}-planet", driving=f"{name}.{other}",
                                       driven=f"{name}.planet", phase="time", **entry)  # fmt: skip
            except GearParameterError as exc:
                sub = exc.name.rsplit("].", 1)[-1]
                raise GearParameterError(f"{w}.{sub}", exc.value, exc.allowed) from None
        return cls(name=name, planets=N, planet_angles=angles, sun=members["sun"],
                   ring=members["ring"], carrier=members["carrier"], planet=members["planet"],
                   sun_pressure_angle=a_s, ring_pressure_angle=a_r, phasing=phasing,
                   sun_mesh=meshes["sun_mesh"], ring_mesh=meshes["ring_mesh"],
                   pin_errors=tuple(pins))  # fmt: skip

    @staticmethod
    def _member(role, z, r, t, where):
        if role == "carrier":
            check_keys(t, PlanetaryStage.CARRIER_KEYS, where)
        for req in ("mass", "polar_inertia"):
            if req not in t:
                raise GearParameterError(f"{where}.{req}", None, "a value (required key)")
        mass = _num(f"{where}.mass", t["mass"], 0.0, strict=True)
        inertia = _num(f"{where}.polar_inertia", t["polar_inertia"], 0.0, strict=True)
        kt = _num(f"{where}.torsional_stiffness", t.get("torsional_stiffness", 0.0), 0.0)
        ct = _num(f"{where}.torsional_damping", t.get("torsional_damping", 0.0), 0.0)
        if "bearing" not in t:
            raise GearParameterError(f"{where}.bearing", None,
                                     "a bearing table ({ k = ... } in N/m, or kxx, kyy, ...)")  # fmt: skip
        b = StageBearing.from_table(t["bearing"], f"{where}.bearing")
        if role == "planet" and not b.isotropic:
            raise GearParameterError(f"{where}.bearing", t["bearing"],
                                     "an isotropic pin bearing (k, c): the planets' pins are "
                                     "modelled as isotropic")  # fmt: skip
        if role == "planet" and b.kxx <= 0:
            raise GearParameterError(f"{where}.bearing.k", b.kxx, "> 0 (the pin carries the planet)")
        return StageMember(role, z, r, mass, inertia, kt, ct, b)

    # ---- derived quantities --------------------------------------------------------------

    @property
    def member_names(self):
        """``("stage.sun", "stage.ring", "stage.carrier", "stage.planet1", ...)``."""
        return tuple(f"{self.name}.{r}" for r in CENTRAL) + tuple(
            f"{self.name}.planet{n + 1}" for n in range(self.planets))

    @property
    def mesh_names(self):
        """Sun-planet meshes first, then ring-planet meshes."""
        return tuple(f"{self.name}.sun-planet{n + 1}" for n in range(self.planets)) + tuple(
            f"{self.name}.ring-planet{n + 1}" for n in range(self.planets))

    @property
    def psi(self):
        """Planet angles (rad)."""
        return tuple(math.radians(p) for p in self.planet_angles)

    @property
    def alpha_s(self):
        return math.radians(self.sun_pressure_angle)

    @property
    def alpha_r(self):
        return math.radians(self.ring_pressure_angle)

    @property
    def base_radii(self):
        """(sun, ring, planet at the sun mesh, planet at the ring mesh) base radii (m)."""
        return (self.sun.pitch_radius * math.cos(self.alpha_s),
                self.ring.pitch_radius * math.cos(self.alpha_r),
                self.planet.pitch_radius * math.cos(self.alpha_s),
                self.planet.pitch_radius * math.cos(self.alpha_r))  # fmt: skip

    @property
    def equally_spaced(self):
        N = self.planets
        return all(abs((p - 360.0 * n / N + 180.0) % 360.0 - 180.0) < 1e-9
                   for n, p in enumerate(self.planet_angles))  # fmt: skip

    def mesh_phases(self):
        """Mesh name -> phase ``gamma`` as a fraction of a mesh period, in [0, 1).

        Mesh k lags sun-planet mesh 1 by ``gamma_k`` periods (its series run in
        ``omega_m t - 2 pi gamma_k``), for the sun turning counter-clockwise relative to
        the carrier (the sign flips otherwise, :meth:`phase_sign`):
        ``gamma_sn = z_s psi_n / 2 pi``, ``gamma_rn = gamma_rs - z_r psi_n / 2 pi``
        (mod 1). ``gamma_rs`` is the ring mesh of planet 1 against its sun mesh: with
        tooth and space of half a pitch each, the sun contacts one flank of the planet's
        teeth and the ring the other, diametrically opposite; the two pitch points are
        ``(z_p - 1) / 2`` planet pitches apart, so ``gamma_rs = 0`` for odd and ``1/2`` for
        even z_p. ``phasing = "in-phase"``: all 0.
        """
        names = self.mesh_names
        if self.phasing == "in-phase":
            return {n: 0.0 for n in names}
        N = self.planets
        zs, zr, zp = self.sun.teeth, self.ring.teeth, self.planet.teeth
        grs = 0.0 if zp % 2 else 0.5
        # in degrees: exact fractions for the usual angles
        out = {names[n]: (zs * psi / 360.0) % 1.0 for n, psi in enumerate(self.planet_angles)}
        out.update({names[N + n]: (grs - zr * psi / 360.0) % 1.0
                    for n, psi in enumerate(self.planet_angles)})  # fmt: skip
        return {k: (0.0 if abs(v - 1.0) < 1e-12 else v) for k, v in out.items()}

    def held(self):
        """Central members with a torsional spring to ground (``torsional_stiffness > 0``)."""
        return tuple(r for r in CENTRAL if getattr(self, r).torsional_stiffness > 0)

    def speed_ratios(self, input_role, held_role):
        """Speeds of (sun, ring, carrier, planet) per unit input speed, `held_role` at rest.

        Willis: ``(Omega_s - Omega_c) / (Omega_r - Omega_c) = -z_r / z_s``; the planet's
        absolute speed ``Omega_c - (Omega_s - Omega_c) z_s / z_p``.
        """
        zs, zr, zp = self.sun.teeth, self.ring.teeth, self.planet.teeth
        # unknowns (s, r, c): zs s + zr r - (zs + zr) c = 0, held = 0, input = 1
        import numpy as np

        A = np.zeros((3, 3))
        A[0] = (zs, zr, -(zs + zr))
        A[1, CENTRAL.index(held_role)] = 1.0
        A[2, CENTRAL.index(input_role)] = 1.0
        ws, wr, wc = np.linalg.solve(A, [0.0, 0.0, 1.0])
        return ws, wr, wc, wc - (ws - wc) * zs / zp

    def to_dict(self):
        """The stage as a ``[[planetary]]`` table."""
        def member(m, keys):
            d = {"mass": m.mass, "polar_inertia": m.polar_inertia,
                 "bearing": dataclasses.asdict(m.bearing)}  # fmt: skip
            if m.teeth is not None:
                d.update(teeth=m.teeth, pitch_diameter=2 * m.pitch_radius)
            if "torsional_stiffness" in keys:
                d.update(torsional_stiffness=m.torsional_stiffness,
                         torsional_damping=m.torsional_damping)  # fmt: skip
            return d

        def mesh(ms):
            return {k: getattr(ms, k) for k in self.MESH_KEYS}

        planet = member(self.planet, self.PLANET_KEYS)
        planet["pin_errors"] = [list(e) for e in self.pin_errors]
        return {"name": self.name, "planets": self.planets,
                "planet_angles": list(self.planet_angles),
                "sun_pressure_angle": self.sun_pressure_angle,
                "ring_pressure_angle": self.ring_pressure_angle, "phasing": self.phasing,
                "sun": member(self.sun, self.GEAR_KEYS), "ring": member(self.ring, self.GEAR_KEYS),
                "carrier": member(self.carrier, self.CARRIER_KEYS), "planet": planet,
                "sun_mesh": mesh(self.sun_mesh), "ring_mesh": mesh(self.ring_mesh)}  # fmt: skip


def check_operation(stage, operation):
    """Validate ``[operation]`` against a stage: input and load are its central members,
    a torque needs a held member (one of the three, neither input nor load); returns the
    ``(input, load, held)`` roles (held None when nothing is held)."""
    names = {f"{stage.name}.{r}": r for r in CENTRAL}
    roles = {}
    defaults = {"input": f"{stage.name}.sun", "load": f"{stage.name}.carrier"}
    for role in ("input", "load"):
        v = getattr(operation, role) or defaults[role]
        if v not in names:
            raise GearParameterError(f"operation.{role}", v,
                                     f"a central member of stage {stage.name!r} ({sorted(names)})")  # fmt: skip
        roles[role] = names[v]
    if roles["input"] == roles["load"]:
        raise GearParameterError("operation.load", getattr(operation, "load"),
                                 "a member other than the input")  # fmt: skip
    third = next(r for r in CENTRAL if r not in roles.values())
    held = stage.held()
    torque = any(v not in (None, 0.0) for v in (operation.input_torque, operation.load_torque))
    if (torque or operation.input_speed > 0) and third not in held:
        raise GearParameterError(f"planetary[{stage.name}].{third}.torsional_stiffness",
                                 getattr(stage, third).torsional_stiffness,
                                 f"> 0: with input {roles['input']!r} and load {roles['load']!r} "
                                 f"the {third} must be held to carry the reaction torque")  # fmt: skip
    return roles["input"], roles["load"], third if third in held else None
