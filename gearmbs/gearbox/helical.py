"""The helical mesh in 3-D: mesh vectors, face-width slices and the lumped helical pair.

A helical mesh pushes along the 3-D line of action: its transverse component is the
spur mesh's (along ``n_t``, tangent to both base circles), its axial component is
``F tan(beta_b)`` with ``F`` the transverse force. Written with the vector
``h = n_t + sigma tan(beta_b) e_z`` the mesh deflection of two rigid gears is

    delta = h . (u1 - u2) + (r_P1 x h) . theta1 - (r_P2 x h) . theta2

(``u`` the centre's translation, ``theta`` the small rotation vector, ``r_Pi`` the contact
point from gear i's centre) and the mesh acts with ``-F h`` on gear 1 and ``+F h`` on
gear 2 at the contact point, ``F = k delta`` (``k`` the transverse mesh stiffness). So
the axial force ``F tan(beta_b) = F_t tan(beta)`` (``F_t`` at the reference circle) loads the
axial bearings and, acting at the working pitch radius, tilts the gears. At
``beta = 0`` this is the planar lateral-torsional mesh of :mod:`gearmbs.lateral`.

Coordinates per gear: ``(x, y, z, rx, ry, rz)``, gear axes along +z, gear 1's centre at
the origin and gear 2's at ``a_w (cos psi, sin psi, 0)``; both rotations ``rz`` are about
+z (the torsional models' ``x = rb1 theta1 + rb2 theta2``).

Hand (``sigma``): the tooth line of a right-hand gear rises with +z in its direction of
positive rotation, so its flank normal at the pitch point is ``(0, 1, -tan(beta))`` in the
pitch-point frame; with gear 1 turning +z under a positive torque and right hand
(``helix_angle > 0``), its thrust is +z: ``sigma = -sign(beta_1)``.
"""

import math

import numpy as np

from ..pair.backlash import make_flank_contact
from ..errors import GearParameterError, check_keys
from ..deprecation import positional_for_now

_contact = make_flank_contact(np.maximum)

#: coordinates of one gear of the lumped helical pair
COORDINATES = ("x", "y", "z", "rx", "ry", "rz")
#: keys of one gear's bearing table: N/m (radial: x and y), N/m, N m/rad (rx and ry), N m/rad
BEARING_KEYS = ("radial", "axial", "tilt", "torsion")


def _sense(sense):
    if sense not in (1, -1):
        raise GearParameterError("sense", sense, "+1 (gear 1 driving about +z) or -1")
    return sense


def _frame(pair, centre_angle, sense=1):
    psi = float(centre_angle)
    aw = pair.working_pressure_angle
    c = np.array([math.cos(psi), math.sin(psi), 0.0])
    # sense -1: the other common tangent, the mirror about the line of centres
    lx, ly = math.sin(aw), _sense(sense) * math.cos(aw)
    n_t = np.array(
        [math.cos(psi) * lx - math.sin(psi) * ly, math.sin(psi) * lx + math.cos(psi) * ly, 0.0]
    )
    rw1 = pair.g1.base_radius / math.cos(aw)
    rw2 = pair.g2.base_radius / math.cos(aw)
    return c, n_t, rw1, rw2


def line_of_action(pair, centre_angle=0.0, sense=1):
    """The mesh direction ``h = n_t + sigma tan(beta_b) e_z`` (unit transverse part),
    ``sigma = -sense sign(beta_1)``: the other flank (``sense = -1``) leans the other way."""
    _, n_t, _, _ = _frame(pair, centre_angle, sense)
    hand = (pair.helix_angle > 0) - (pair.helix_angle < 0)
    return n_t + np.array([0.0, 0.0, -sense * hand * math.tan(pair.base_helix_angle)])


def mesh_vector(pair, centre_angle=0.0, axial_offset=0.0, sense=1):
    """The 12-vector ``v`` with ``delta = v . q`` of the lumped pair's coordinates.

    Parameters
    ----------
    pair : gearmbs.geometry.GearPairGeometry
    centre_angle : float
        psi (rad): direction of gear 2's centre from gear 1's.
    axial_offset : float
        Axial position (m) of the contact point from the gears' mid-planes (a slice's).
    sense : {1, -1}
        Gear 1's running sense about +z (the flank in contact): -1 mirrors the line of
        action about the line of centres, as :meth:`gearmbs.gearbox.GearboxConfig.mesh_geometry`
        does, so the rotations enter as ``sense (rb1 rz1 + rb2 rz2)``.
    """
    c, _, rw1, rw2 = _frame(pair, centre_angle, sense)
    h = line_of_action(pair, centre_angle, sense)
    ez = np.array([0.0, 0.0, 1.0])
    r1 = rw1 * c + axial_offset * ez
    r2 = -rw2 * c + axial_offset * ez
    return np.concatenate([h, np.cross(r1, h), -h, -np.cross(r2, h)])


def slice_vectors(pair, slices, centre_angle=0.0, sense=1):
    """Mesh vectors of `slices` equal face-width slices, ``(n, 12)``: slice j touches at
    ``z_j - b/2`` from the mid-planes, ``z_j = (j + 1/2) b / n``."""
    n = int(slices)
    if n < 1 or n != slices:
        raise GearParameterError("slices", slices, "an integer >= 1")
    b = pair.face_width
    z = (np.arange(n) + 0.5) * (b / n) - b / 2
    return np.array([mesh_vector(pair, centre_angle, zj, sense) for zj in z])


def slice_phase_shifts(pair, slices):
    """Mesh-phase lead (rad) of each face-width slice's stiffness, ``(n,)``.

    Slice j (at ``zeta_j = z_j - b/2`` from the mid-planes) meets the same roll position as
    the mid-face ``zeta_j tan(beta_b) / rb1`` of gear-1 rotation earlier (the stagger of
    :meth:`gearmbs.geometry.GearPairGeometry.slice_positions`), so in the mesh phase
    ``z1 theta1`` its stiffness is ``k_ref(phi + Delta_j)`` with
    ``Delta_j = 2 pi sign zeta_j tan(beta_b) / p_bt``: zero for spur gears.
    """
    n = int(slices)
    if n < 1 or n != slices:
        raise GearParameterError("slices", slices, "an integer >= 1")
    b = pair.face_width
    zeta = (np.arange(n) + 0.5) * (b / n) - b / 2
    lead = 2 * math.pi * pair.stagger_sign * math.tan(pair.base_helix_angle) / pair.base_pitch
    return lead * zeta


def slice_harmonics(harmonics, shift, scale):
    """Harmonics ``(a_h, phi_h)`` of ``scale k(phi + shift)``: ``(scale a_h, phi_h + h shift)``."""
    return tuple((scale * a, ph + h * shift) for h, (a, ph) in enumerate(harmonics, start=1))


class LumpedHelicalPair:
    """Two rigid helical gears on bearing springs with a 3-D mesh: 12 coordinates.

    Parameters
    ----------
    pair : gearmbs.geometry.GearPairGeometry
        Spur or helical (a spur pair's axial and tilting motions decouple).
    bearings : dict or (dict, dict)
        Per gear (or one for both) ``radial`` (N/m in x and y), ``axial`` (N/m),
        ``tilt`` (N m/rad about x and y) and ``torsion`` (N m/rad about z, default 0).
    mesh_stiffness : float, optional
        Transverse mesh stiffness (N/m); default the potential-energy mean of `pair`.
    slices : int
        Face-width slices sharing the mesh stiffness (1: at the mid-planes); more slices
        add the face's tilting stiffness ``k b^2 (n^2 - 1) / (12 n^2)``.
    centre_angle : float
        psi (rad), direction of gear 2's centre.
    masses : ((m1, Id1, Ip1), (m2, Id2, Ip2)), optional
        kg, kg m^2 (diametral), kg m^2 (polar); default the blanks'.
    """

    def __init__(self, pair, bearings, mesh_stiffness=None, slices=1, centre_angle=0.0,
                 masses=None):  # fmt: skip
        self.pair = pair
        if isinstance(bearings, dict):
            bearings = (bearings, bearings)
        if len(bearings) != 2:
            raise GearParameterError("bearings", bearings, "a table or two (gear 1, gear 2)")
        self.bearings = []
        for i, b in enumerate(bearings):
            check_keys(b, BEARING_KEYS, f"bearings[{i}]")
            vals = []
            for key in BEARING_KEYS:
                v = b.get(key, 0.0 if key == "torsion" else None)
                if v is None:
                    raise GearParameterError(f"bearings[{i}].{key}", None, "a stiffness >= 0")
                v = float(v)
                if not (math.isfinite(v) and v >= 0):
                    raise GearParameterError(f"bearings[{i}].{key}", b.get(key), "a stiffness >= 0")
                vals.append(v)
            self.bearings.append(dict(zip(BEARING_KEYS, vals)))
        k = pair.mesh_stiffness().mean if mesh_stiffness is None else float(mesh_stiffness)
        if not (math.isfinite(k) and k > 0):
            raise GearParameterError("mesh_stiffness", mesh_stiffness, "a stiffness > 0 (N/m)")
        self.mesh_stiffness = k
        self.vectors = slice_vectors(pair, slices, centre_angle)
        if masses is None:
            masses = tuple((g.mass, g.diametral_inertia, g.inertia) for g in (pair.g1, pair.g2))
        self.masses = tuple(tuple(float(x) for x in m) for m in masses)

    def mass_matrix(self):
        d = []
        for m, Id, Ip in self.masses:
            d += [m, m, m, Id, Id, Ip]
        return np.diag(d)

    def bearing_matrix(self):
        d = []
        for b in self.bearings:
            d += [b["radial"], b["radial"], b["axial"], b["tilt"], b["tilt"], b["torsion"]]
        return np.diag(d)

    def stiffness_matrix(self):
        """``K = K_bearings + (k / n) sum_j v_j v_j^T``."""
        V = self.vectors
        return self.bearing_matrix() + (self.mesh_stiffness / len(V)) * V.T @ V

    def modes(self):
        """Natural frequencies (Hz, ascending; a free rigid rotation gives 0) and the
        mass-normalised mode shapes (columns)."""
        from scipy.linalg import eigh

        lam, shapes = eigh(self.stiffness_matrix(), self.mass_matrix())
        return np.sqrt(np.clip(lam, 0.0, None)) / (2 * math.pi), shapes

    def statics(self, torque):
        """Static response to `torque` (N m) on gear 1 about +z, gear 2 held in rotation
        (unless its bearing has a torsional stiffness).

        Returns
        -------
        dict: ``q`` (12), ``mesh_force`` (transverse, N), ``bearing_forces`` (2, 6: the
        bearings' forces and moments on each gear), ``reaction_torque`` (N m on gear 2 from
        its hold), ``axial_force`` (2: bearing reactions along z, N) and
        ``tilting_moment`` (2: bearing moments about x and y, magnitude, N m).
        """
        T = float(torque)
        K = self.stiffness_matrix()
        f = np.zeros(12)
        f[5] = T
        free = np.ones(12, dtype=bool)
        if self.bearings[1]["torsion"] == 0.0:
            free[11] = False
        q = np.zeros(12)
        q[free] = np.linalg.solve(K[np.ix_(free, free)], f[free])
        residual = K @ q - f  # what the hold supplies: on gear 2's rz only
        Rb = -(self.bearing_matrix() @ q).reshape(2, 6)
        delta = self.vectors @ q
        F = self.mesh_stiffness / len(self.vectors) * float(np.sum(delta))
        return {"q": q, "mesh_force": F, "bearing_forces": Rb,
                "reaction_torque": float(residual[11]), "axial_force": Rb[:, 2].copy(),
                "tilting_moment": np.hypot(Rb[:, 3], Rb[:, 4])}  # fmt: skip

    @positional_for_now("lead_slope", "misalignment", "max_iterations")
    def contact_statics(self, torque, lead_crowning=0.0, *, lead_slope=0.0, misalignment=0.0,
                        max_iterations=200):  # fmt: skip
        """Static response with each slice touching through the dead zone's flank contact.

        Slice j carries ``(k / n) max(v_j . q - g_j, 0)``, its gap ``g_j`` from lead
        crowning, lead slope and misalignment (:func:`gearmbs.geometry.load_distribution.lead_gap`); the
        gears' own tilt and translation on their bearings change every slice's deflection,
        so the load distribution follows the shafts' deflection. Solved by active-set
        (semi-smooth) Newton: the equations are those of a strictly convex energy, and
        each iteration solves the linear system of the slices in contact.

        Returns
        -------
        dict: ``q``, ``face_load`` (:class:`gearmbs.geometry.load_distribution.FaceLoad`; its ``approach``
        is the mean slice deflection), ``bearing_forces`` (2, 6), ``iterations``.
        """
        from ..geometry.load_distribution import FaceLoad, lead_gap

        V = self.vectors
        n = len(V)
        b = self.pair.face_width
        z = (np.arange(n) + 0.5) * (b / n)
        h = self.pair.g1.tip_radius - self.pair.g1.root_radius
        cb = float(lead_crowning)
        if not (math.isfinite(cb) and 0.0 <= cb <= h):
            raise GearParameterError(
                "lead_crowning", lead_crowning, f"in [0, {h:g}] m (the tooth height)"
            )
        for name, v in (("lead_slope", lead_slope), ("misalignment", misalignment)):
            if not math.isfinite(float(v)):
                raise GearParameterError(name, v, "a finite number")
        gap = lead_gap(z, b, cb, float(lead_slope), float(misalignment))
        kj = self.mesh_stiffness / n
        f = np.zeros(12)
        f[5] = float(torque)
        free = np.ones(12, dtype=bool)
        if self.bearings[1]["torsion"] == 0.0:
            free[11] = False
        Kb = self.bearing_matrix()
        active = np.ones(n, dtype=bool)
        q = np.zeros(12)
        for it in range(1, max_iterations + 1):
            Va = V[active]
            K = Kb + kj * Va.T @ Va
            rhs = f + kj * Va.T @ gap[active]
            q = np.zeros(12)
            q[free] = np.linalg.solve(K[np.ix_(free, free)], rhs[free])
            now = V @ q - gap > 0.0
            if np.array_equal(now, active):
                break
            active = now
        else:
            raise RuntimeError(
                f"contact_statics: the slices in contact did not settle in {max_iterations} "
                "iterations; possible reasons: a gap far larger than the deflections, a "
                "torque near zero; try more slices or a smaller misalignment"
            )
        delta = V @ q
        load = kj * _contact(delta, gap)
        fl = FaceLoad(z, load, gap, float(np.mean(delta)), float(np.sum(load)), b)
        return {
            "q": q,
            "face_load": fl,
            "bearing_forces": -(Kb @ q).reshape(2, 6),
            "iterations": it,
        }
