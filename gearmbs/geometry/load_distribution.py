"""Static load distribution across the face width and the face load factor K_H_beta.

The mesh is cut into ``n`` slices across the face, each a contact spring of its share of
the mesh stiffness with its own initial gap along the (transverse) line of action from lead
crowning, lead slope and misalignment. Each slice touches through the one flank-contact
formula of the dead zone (:func:`gearmbs.backlash.make_flank_contact`,
``max(x - gap, 0)``); the gears approach by the one ``delta`` that balances the force:

    sum_j k_j max(delta - g_j, 0) = F.

Results: the load per slice, the face load factor ``K_H_beta = w_max / w_m`` as ISO 6336-1
defines it (peak over mean load per unit face width) and the approach ``delta`` (the
static transmission error of the slices). :func:`iso_face_load_factor` is ISO 6336-1's
simplified formula for a linear mesh misalignment F_beta_y, to compare with.

Conventions: lengths in m, forces in N; the face coordinate ``z`` runs from 0 to ``b``;
gaps are measured along the line of action, positive where the flanks stand apart.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..pair.backlash import make_flank_contact
from ..errors import GearParameterError
from ..results import Result
from ..deprecation import positional_for_now

_contact = make_flank_contact(np.maximum)


def _number(name, value, low=None, strict=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise GearParameterError(name, value, "a number") from None
    if not math.isfinite(v) or (low is not None and (v <= low if strict else v < low)):
        rng = "" if low is None else f" {'>' if strict else '>='} {low:g}"
        raise GearParameterError(name, value, f"a finite number{rng}")
    return v


def _slices(value):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise GearParameterError("slices", value, "an integer >= 1")
    return int(value)


def contact_approach(k, gap, force):
    """The approach ``delta`` with ``sum_j k_j max(delta - gap_j, 0) = force``, per row.

    Parameters
    ----------
    k : array_like, (..., n)
        Stiffness of each spring (N/m), > 0 where it may touch.
    gap : array_like, (..., n)
        Initial gap of each spring (m); ``inf`` for a spring out of contact.
    force : float or array_like (...)
        Force to carry (N), >= 0.

    Returns
    -------
    ndarray (...): delta (m). With zero force, the smallest gap (first touch).
    """
    k = np.asarray(k, dtype=float)
    gap = np.asarray(gap, dtype=float)
    shape = np.broadcast_shapes(k.shape, gap.shape)
    k2 = np.broadcast_to(k, shape).reshape(-1, shape[-1])
    g2 = np.broadcast_to(gap, shape).reshape(-1, shape[-1])
    f = np.broadcast_to(np.asarray(force, dtype=float), shape[:-1]).reshape(-1)
    out = np.empty(k2.shape[0])
    for r in range(k2.shape[0]):
        order = np.argsort(g2[r], kind="stable")
        g, kk = g2[r][order], k2[r][order]
        if f[r] <= 0.0:
            out[r] = g[0]
            continue
        ksum = gsum = 0.0
        t = math.inf
        for i in range(len(g)):
            if not math.isfinite(g[i]):
                break
            ksum += kk[i]
            gsum += kk[i] * g[i]
            t = (f[r] + gsum) / ksum
            if i + 1 == len(g) or t <= g[i + 1]:
                break
        out[r] = t
    return out.reshape(shape[:-1])


def lead_gap(z, face_width, lead_crowning=0.0, lead_slope=0.0, misalignment=0.0):
    """Initial gap (m) across the face at `z` (m, 0 to b), zero where it is smallest.

    ``C_beta (2 z / b - 1)^2`` (lead crowning, its height at the face ends) plus
    ``(f_H_beta + gamma b) (z / b - 1/2)`` (a lead slope f_H_beta over the face and a
    misalignment gamma, rad, of the axes about the normal to the plane of action: the
    only tilt that opens a gap along the line of action to first order).
    """
    u = np.asarray(z, dtype=float) / face_width
    g = lead_crowning * (2 * u - 1) ** 2 + (lead_slope + misalignment * face_width) * (u - 0.5)
    return g - np.min(g)


@dataclass(frozen=True)
class FaceLoad(Result):
    """Static load distribution across the face.

    Attributes
    ----------
    z : ndarray
        Slice centres across the face (m).
    load : ndarray
        Force on each slice (N), summing to `force`.
    gap : ndarray
        Initial gap of each slice (m).
    approach : float
        Approach of the gears along the line of action (m).
    force, face_width : float
    """

    z: np.ndarray
    load: np.ndarray
    gap: np.ndarray
    approach: float
    force: float
    face_width: float

    @property
    def line_load(self):
        """Load per unit face width of each slice (N/m)."""
        return self.load / (self.face_width / len(self.z))

    @property
    def face_load_factor(self):
        """``K_H_beta = w_max / w_m`` with ``w_m = F / b`` (ISO 6336-1)."""
        return float(np.max(self.line_load) / (self.force / self.face_width))

    @property
    def contact(self):
        """Slices in contact."""
        return self.load > 0.0

    @property
    def contact_width(self):
        """Width of the face in contact (m), to a slice."""
        return float(np.sum(self.contact) * self.face_width / len(self.z))


@positional_for_now("slices", "lead_crowning", "lead_slope", "misalignment", "tooth_height")
def face_load(stiffness, force, face_width, *, slices=40, lead_crowning=0.0, lead_slope=0.0,
              misalignment=0.0, tooth_height=None):  # fmt: skip
    """Load distribution of a mesh of `stiffness` (N/m, whole face) carrying `force` (N).

    The face is cut into `slices` equal slices, each ``stiffness / slices`` with the gap
    :func:`lead_gap` at its centre, touching through the dead zone's flank contact.

    Parameters
    ----------
    stiffness : float
        Mesh stiffness along the line of action (N/m), e.g. ``c_gamma_beta b`` or the
        potential-energy mean.
    force : float
        Force along the line of action (N), > 0.
    face_width : float
        b (m).
    slices : int
        >= 1.
    lead_crowning, lead_slope, misalignment : float
        C_beta (m, >= 0), f_H_beta (m over the face), gamma (rad).
    tooth_height : float, optional
        When given, a crowning above it is refused (it would remove the tooth).

    Returns
    -------
    FaceLoad
    """
    n = _slices(slices)
    k = _number("stiffness", stiffness, 0.0, strict=True)
    F = _number("force", force, 0.0, strict=True)
    b = _number("face_width", face_width, 0.0, strict=True)
    cb = _number("lead_crowning", lead_crowning, 0.0)
    fs = _number("lead_slope", lead_slope)
    gam = _number("misalignment", misalignment)
    if tooth_height is not None and cb > tooth_height:
        raise GearParameterError("lead_crowning", lead_crowning,
                                 f"<= the tooth height {tooth_height:g} m")  # fmt: skip
    z = (np.arange(n) + 0.5) * (b / n)
    gap = lead_gap(z, b, cb, fs, gam)
    kj = np.full(n, k / n)
    delta = float(contact_approach(kj, gap, F))
    load = kj * _contact(delta, gap)
    return FaceLoad(z, load, gap, delta, F, b)


@positional_for_now("slices", "lead_crowning", "lead_slope", "misalignment", "method")
def pair_face_load(pair, torque, *, slices=40, lead_crowning=0.0, lead_slope=0.0, misalignment=0.0,
                   method="potential-energy"):  # fmt: skip
    """:func:`face_load` of a :class:`gearmbs.geometry.GearPairGeometry` under `torque`
    (N m on gear 1): force ``T / rb1`` along the transverse line of action, stiffness the
    mean of ``pair.mesh_stiffness(method)`` (ISO: ``c_gamma_beta b``)."""
    T = _number("torque", torque, 0.0, strict=True)
    if method == "iso6336":
        det, _ = pair.iso6336(T)
        k = det["c_gamma_beta"] * 1e9 * pair.face_width
    else:
        k = pair.mesh_stiffness(method, torque=T).mean
    h = pair.g1.tip_radius - pair.g1.root_radius
    return face_load(k, T / pair.g1.base_radius, pair.face_width, slices=slices, lead_crowning=lead_crowning,
                     lead_slope=lead_slope, misalignment=misalignment, tooth_height=h)  # fmt: skip


def iso_face_load_factor(c_gamma_beta, misalignment_effective, force, face_width):
    """ISO 6336-1's K_H_beta for a linear effective mesh misalignment (SI units).

    ``K = 1 + c_gamma_beta F_beta_y b / (2 F_m)`` while it is <= 2 (contact across the
    whole face), else ``K = sqrt(2 c_gamma_beta F_beta_y b / F_m)``.

    Parameters
    ----------
    c_gamma_beta : float
        Mesh stiffness per unit face width (N/m^2; 1 N/(mm um) = 1e9 N/m^2).
    misalignment_effective : float
        F_beta_y (m), the gap across the whole face after running-in.
    force : float
        F_m (N).
    face_width : float
        b (m).
    """
    x = c_gamma_beta * misalignment_effective * face_width / force
    k = 1.0 + x / 2.0
    return k if k <= 2.0 else math.sqrt(2.0 * x)
