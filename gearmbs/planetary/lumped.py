"""The linear lumped model of a planetary stage in the literature's coordinates.

Carrier frame turning at the carrier speed ``Omega_c``; coordinates, in this order,
``(x_c, y_c, u_c, x_r, y_r, u_r, x_s, y_s, u_s, zeta_1, eta_1, u_1, ...)`` with
``u_j = r_j theta_j`` (base radius for sun and ring, carrier radius ``a`` for the carrier,
the planet's base radius at the sun mesh for the planets) and the planets' radial and
tangential displacements zeta_n, eta_n (Lin & Parker 1999). The deflections
(``docs/planetary.md``) are rows of the matrices of :func:`deflection_vectors`;
the equations of motion

    M q'' + (C + Omega_c G) q' + (K - Omega_c^2 K_Omega) q = f

with the mean mesh stiffnesses in K.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..errors import GearParameterError
from ..deprecation import positional_for_now

BLOCKS = ("carrier", "ring", "sun")


def coordinate_names(stage):
    """Names of the lumped coordinates, e.g. ``"stage.sun.x"``, ``"stage.planet2.zeta"``."""
    out = []
    for r in BLOCKS:
        out += [f"{stage.name}.{r}.{c}" for c in ("x", "y", "u")]
    for n in range(stage.planets):
        out += [f"{stage.name}.planet{n + 1}.{c}" for c in ("zeta", "eta", "u")]
    return out


def radii(stage):
    """``(r_c, r_r, r_s, r_p)``: the radii that make ``u = r theta`` for each block (m)."""
    rbs, rbr, rbp, _ = stage.base_radii
    return stage.carrier.pitch_radius, rbr, rbs, rbp


def deflection_vectors(stage):
    """Rows of the deflections: ``(V_s, V_r, P_r, P_t)``, each (N, 3 (N + 3)).

    ``d_sn = V_s[n] . q`` (sun-planet), ``d_rn = V_r[n] . q`` (ring-planet), pin radial
    ``P_r[n] . q`` and tangential ``P_t[n] . q`` (pin minus planet, carrier frame).
    """
    N = stage.planets
    n_q = 3 * (N + 3)
    Vs, Vr, Pr, Pt = (np.zeros((N, n_q)) for _ in range(4))
    a_s, a_r = stage.alpha_s, stage.alpha_r
    _, _, rbp_s, rbp_r = stage.base_radii
    ring_ratio = rbp_r / rbp_s  # planet rotation at the ring mesh in units of u_n
    for n, psi in enumerate(stage.psi):
        p = 9 + 3 * n
        ps, pr = psi - a_s, psi + a_r
        Vs[n, 6:9] = (-math.sin(ps), math.cos(ps), 1.0)
        Vs[n, p:p + 3] = (-math.sin(a_s), -math.cos(a_s), 1.0)
        Vr[n, 3:6] = (-math.sin(pr), math.cos(pr), 1.0)
        Vr[n, p:p + 3] = (math.sin(a_r), -math.cos(a_r), -ring_ratio)
        Pr[n, 0:2] = (math.cos(psi), math.sin(psi))
        Pr[n, p] = -1.0
        Pt[n, 0:3] = (-math.sin(psi), math.cos(psi), 1.0)
        Pt[n, p + 1] = -1.0
    return Vs, Vr, Pr, Pt


def mesh_damping(stage):
    """``(c_s, c_r)``: ``2 zeta sqrt(k m_e)`` of the sun-planet and ring-planet meshes
    (N s/m), ``m_e`` from the two members' polar inertias about their base radii."""
    rbs, rbr, rbp_s, rbp_r = stage.base_radii
    Ip = stage.planet.polar_inertia
    me_s = 1.0 / (rbs**2 / stage.sun.polar_inertia + rbp_s**2 / Ip)
    me_r = 1.0 / (rbr**2 / stage.ring.polar_inertia + rbp_r**2 / Ip)
    return (2.0 * stage.sun_mesh.damping_ratio * math.sqrt(stage.sun_mesh.stiffness * me_s),
            2.0 * stage.ring_mesh.damping_ratio * math.sqrt(stage.ring_mesh.stiffness * me_r))  # fmt: skip


@dataclass(frozen=True)
class StageMatrices:
    """``M, K, C, G, K_Omega`` of the lumped model (SI, coordinates of
    :func:`coordinate_names`); K holds the mean mesh stiffnesses, C the bearing, pin,
    torsional and mesh damping."""

    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    G: np.ndarray
    K_Omega: np.ndarray
    names: tuple

    @property
    def n(self):
        return self.M.shape[0]


def stage_matrices(stage):
    """Assemble :class:`StageMatrices` from the deflection vectors (one place)."""
    N = stage.planets
    n_q = 3 * (N + 3)
    Vs, Vr, Pr, Pt = deflection_vectors(stage)
    rc, rr, rs, rp = radii(stage)
    M = np.zeros((n_q, n_q))
    K = np.zeros((n_q, n_q))
    C = np.zeros((n_q, n_q))
    G = np.zeros((n_q, n_q))
    KO = np.zeros((n_q, n_q))
    blocks = [(stage.carrier, rc), (stage.ring, rr), (stage.sun, rs)] + [(stage.planet, rp)] * N
    for j, (m, r) in enumerate(blocks):
        i = 3 * j
        M[i, i] = M[i + 1, i + 1] = m.mass
        M[i + 2, i + 2] = m.polar_inertia / r**2
        G[i, i + 1], G[i + 1, i] = -2.0 * m.mass, 2.0 * m.mass
        KO[i, i] = KO[i + 1, i + 1] = m.mass
        if j < 3:
            K[i:i + 2, i:i + 2] += np.array(m.bearing.K)
            C[i:i + 2, i:i + 2] += np.array(m.bearing.C)
            K[i + 2, i + 2] += m.torsional_stiffness / r**2
            C[i + 2, i + 2] += m.torsional_damping / r**2
    kp, cp = stage.planet.bearing.kxx, stage.planet.bearing.cxx
    ks, kr = stage.sun_mesh.stiffness, stage.ring_mesh.stiffness
    cs, cr = mesh_damping(stage)
    for n in range(N):
        K += ks * np.outer(Vs[n], Vs[n]) + kr * np.outer(Vr[n], Vr[n])
        C += cs * np.outer(Vs[n], Vs[n]) + cr * np.outer(Vr[n], Vr[n])
        K += kp * (np.outer(Pr[n], Pr[n]) + np.outer(Pt[n], Pt[n]))
        C += cp * (np.outer(Pr[n], Pr[n]) + np.outer(Pt[n], Pt[n]))
    return StageMatrices(M, K, C, G, KO, tuple(coordinate_names(stage)))


def rigid_rotations(stage):
    """Columns spanning the rigid rotations the supports leave free (null space of K
    among pure rotations): the whole stage turning, and the gear train turning with the
    carrier still; fewer when members are held torsionally."""
    N = stage.planets
    n_q = 3 * (N + 3)
    rc, rr, rs, rp = radii(stage)
    _, _, rbp_s, rbp_r = stage.base_radii
    whole = np.zeros(n_q)
    whole[[0 + 2, 3 + 2, 6 + 2]] = rc, rr, rs  # u = r theta with theta = 1
    for n in range(N):
        whole[9 + 3 * n + 1] = rc  # planets move with the frame: eta = a theta
        whole[9 + 3 * n + 2] = rp
    train = np.zeros(n_q)
    train[6 + 2], train[3 + 2] = 1.0, -1.0
    for n in range(N):
        train[9 + 3 * n + 2] = -1.0
    cols = [whole, train]
    K = stage_matrices(stage).K
    R = np.array(cols).T
    # keep the combinations that the supports leave free
    _, s, vt = np.linalg.svd(K @ R)
    free = vt[s < 1e-12 * max(1.0, np.abs(K).max())] if len(s) else vt
    return R @ free.T if free.size else np.zeros((n_q, 0))


@dataclass
class PlanetaryModes:
    """Natural modes of a stage (rigid modes left out).

    Attributes
    ----------
    omega : ndarray
        rad/s, ascending.
    shapes : ndarray
        Columns over the lumped coordinates (mass-normalised).
    kind : list of str
        ``"rotational"`` (central members rotate only, planets alike), ``"translational"``
        (central members translate only), ``"planet"`` (central members still) or
        ``"coupled"`` (none of these: unequal spacing, mistuned planets).
    fractions : ndarray
        Kinetic-energy fractions (columns: central rotation, central translation, planets).
    """

    omega: np.ndarray
    shapes: np.ndarray
    kind: list
    fractions: np.ndarray

    @property
    def frequency_hz(self):
        return self.omega / (2 * math.pi)

    def table(self):
        """Plain-text table: index, Hz, kind, energy fractions."""
        lines = ["mode  f (Hz)        kind           central rot  central trans  planets"]
        for i, (f, k, fr) in enumerate(zip(self.frequency_hz, self.kind, self.fractions), 1):
            lines.append(f"{i:4d}  {f:12.4f}  {k:13s}  {fr[0]:.3e}    {fr[1]:.3e}      {fr[2]:.3e}")
        return "\n".join(lines)


KIND_TOL = 1e-9


def mode_kinds(M, shapes, tol=KIND_TOL):
    """Kinds and kinetic-energy fractions of mode shapes over the lumped coordinates."""
    rot = np.array([2, 5, 8])
    trans = np.array([0, 1, 3, 4, 6, 7])
    d = np.diag(M)
    kinds, fr = [], []
    for j in range(shapes.shape[1]):
        e = d * np.abs(shapes[:, j]) ** 2
        tot = e.sum()
        f = np.array([e[rot].sum(), e[trans].sum(), e[9:].sum()]) / tot
        fr.append(f)
        if f[0] + f[1] < tol:
            kinds.append("planet")
        elif f[1] < tol:
            kinds.append("rotational")
        elif f[0] < tol:
            kinds.append("translational")
        else:
            kinds.append("coupled")
    return kinds, np.array(fr)


def m_orthogonal_complement(M, R):
    """Orthonormal basis of the M-orthogonal complement of the columns of R."""
    n = M.shape[0]
    if R.shape[1] == 0:
        return np.eye(n)
    q, _ = np.linalg.qr(M @ R, mode="complete")
    return q[:, R.shape[1]:]


def lumped_modes(stage, matrices=None):
    """Undamped modes at zero carrier speed (:class:`PlanetaryModes`)."""
    import scipy.linalg

    S = stage_matrices(stage) if matrices is None else matrices
    R = rigid_rotations(stage)
    Z = m_orthogonal_complement(S.M, R)
    Mz, Kz = Z.T @ S.M @ Z, Z.T @ S.K @ Z
    if np.allclose(Kz, Kz.T, rtol=0, atol=1e-13 * np.abs(Kz).max()):
        lam, v = scipy.linalg.eigh(0.5 * (Kz + Kz.T), 0.5 * (Mz + Mz.T))
    else:
        lam, v = scipy.linalg.eig(Kz, Mz)
        if np.abs(lam.imag).max() > 1e-9 * np.abs(lam).max():
            raise GearParameterError("bearing", "kxy/kyx",
                                     "cross-coupling that keeps the undamped modes real; use "
                                     "campbell() for the complex modes")  # fmt: skip
        lam, v = lam.real, v.real
        order = np.argsort(lam)
        lam, v = lam[order], v[:, order]
    shapes = Z @ v
    shapes /= np.sqrt(np.einsum("ij,ij->j", shapes, S.M @ shapes))
    kinds, fr = mode_kinds(S.M, shapes)
    return PlanetaryModes(np.sqrt(np.maximum(lam, 0.0)), shapes, kinds, fr)


@dataclass
class PlanetaryCampbell:
    """Complex modes against carrier speed.

    Attributes
    ----------
    speeds : ndarray
        Carrier speeds (rad/s).
    frequencies : ndarray
        (speeds, modes) imaginary parts of the eigenvalues (rad/s), ascending per row.
    damping_ratios : ndarray
        ``-Re(lambda) / |lambda|``.
    kind : list of list of str
        Per speed, the kinds of the (real parts of the) mode shapes.
    """

    speeds: np.ndarray
    frequencies: np.ndarray
    damping_ratios: np.ndarray
    kind: list


def gyroscopic_modes(M, K, D, R):
    """Eigenvalues (positive imaginary part, ascending) and displacement shapes of
    ``M q'' + D q' + K q = 0`` in the M-orthogonal complement of the columns of R,
    with a general (non-symmetric) eigensolver."""
    Z = m_orthogonal_complement(M, R)
    Mz, Kz, Dz = (Z.T @ X @ Z for X in (M, K, D))
    m = Mz.shape[0]
    A = np.block([[np.zeros((m, m)), np.eye(m)],
                  [-np.linalg.solve(Mz, Kz), -np.linalg.solve(Mz, Dz)]])  # fmt: skip
    lam, vec = np.linalg.eig(A)
    keep = (lam.imag > 0) & (np.abs(lam) ** 2 > 1e-13 * np.abs(lam).max() ** 2)
    lam, vec = lam[keep], Z @ vec[:m, keep]
    order = np.argsort(lam.imag)
    return lam[order], vec[:, order]


@positional_for_now("damped")
def lumped_campbell(stage, speeds, *, damped=False):
    """Modes at carrier speeds `speeds` (rad/s) from ``M, Omega_c G, K - Omega_c^2 K_Omega``.

    The central members' bearings must be isotropic (in the carrier frame an anisotropic
    ground bearing is time-varying).
    """
    for r in BLOCKS:
        if not getattr(stage, r).bearing.isotropic:
            raise GearParameterError(f"planetary[{stage.name}].{r}.bearing",
                                     dataclasses_dict(getattr(stage, r).bearing),
                                     "isotropic (k, c) for modes at carrier speed")  # fmt: skip
    S = stage_matrices(stage)
    R = rigid_rotations(stage)
    speeds = np.atleast_1d(np.asarray(speeds, float))
    rows = []
    for W in speeds:
        D = W * S.G + (S.C if damped else 0.0)
        lam, vec = gyroscopic_modes(S.M, S.K - W**2 * S.K_Omega, D, R)
        kinds, _ = mode_kinds(S.M, vec, tol=1e-6)
        rows.append((lam.imag, -lam.real / np.abs(lam), kinds))
    w = min(len(r[0]) for r in rows)
    return PlanetaryCampbell(speeds, np.array([r[0][:w] for r in rows]),
                             np.array([r[1][:w] for r in rows]), [r[2][:w] for r in rows])  # fmt: skip


def dataclasses_dict(obj):
    import dataclasses

    return dataclasses.asdict(obj)
