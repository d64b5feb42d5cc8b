"""Helical gears (issue 16): geometry against ISO 21771 written out here, mesh stiffness
by staggered slices, face-load distribution and the lumped 3-D helical pair."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import gearmbs as gm
from gearmbs import geometry as G

# z1, z2, m_n (m), alpha_n (deg), beta (deg), x1, x2, b (m)
PAIRS = [
    (20, 60, 3e-3, 20.0, 15.0, 0.3, -0.1, 0.030),
    (17, 43, 2.5e-3, 20.0, 20.0, 0.4, 0.2, 0.025),
    (25, 31, 4e-3, 25.0, 10.0, 0.2, -0.2, 0.040),
    (30, 90, 2e-3, 20.0, 30.0, 0.5, 0.1, 0.020),
    (13, 39, 5e-3, 20.0, 25.0, 0.5, 0.0, 0.050),
]


def _iso21771(z1, z2, mn, an_deg, beta_deg, x1, x2, b):
    """The pair's geometry by ISO 21771's formulas, independently of the package."""
    an, beta = math.radians(an_deg), math.radians(beta_deg)
    mt = mn / math.cos(beta)
    at = math.atan(math.tan(an) / math.cos(beta))
    d1, d2 = z1 * mt, z2 * mt
    db1, db2 = d1 * math.cos(at), d2 * math.cos(at)
    beta_b = math.asin(math.sin(beta) * math.cos(an))
    inv = lambda a: math.tan(a) - a  # noqa: E731
    target = inv(at) + 2 * math.tan(an) * (x1 + x2) / (z1 + z2)
    awt = brentq(lambda a: inv(a) - target, 1e-3, 1.5, xtol=1e-15)
    aw = (d1 + d2) / 2 * math.cos(at) / math.cos(awt)
    da1, da2 = d1 + 2 * mn * (1 + x1), d2 + 2 * mn * (1 + x2)
    df1 = d1 - 2 * mn * (1.25 - x1)
    pbt = math.pi * mt * math.cos(at)
    ga = 0.5 * (math.sqrt(da1**2 - db1**2) + math.sqrt(da2**2 - db2**2)) - aw * math.sin(awt)
    eps_a = ga / pbt
    eps_b = b * math.sin(beta) / (math.pi * mn)
    st1 = mt * (math.pi / 2 + 2 * x1 * math.tan(an))
    return dict(
        mt=mt,
        at=at,
        db1=db1,
        db2=db2,
        beta_b=beta_b,
        awt=awt,
        aw=aw,
        da1=da1,
        df1=df1,
        pbt=pbt,
        pbn=math.pi * mn * math.cos(an),
        eps_a=eps_a,
        eps_b=eps_b,
        eps_g=eps_a + eps_b,
        st1=st1,
    )


def _pair(z1, z2, mn, an, beta, x1, x2, b, **kw):
    g1 = G.HelicalGear(z1, mn, an, beta, b, profile_shift=x1, **kw)
    g2 = G.HelicalGear(z2, mn, an, -beta, b, profile_shift=x2, **kw)
    return G.GearPairGeometry(g1, g2)


# -- geometry ---------------------------------------------------------------------------
@pytest.mark.parametrize("case", PAIRS)
def test_geometry_against_iso21771(case):
    ref = _iso21771(*case)
    p = _pair(*case)
    h1 = p.helical[0]
    got = dict(mt=h1.transverse_module, at=h1.transverse_pressure_angle,
               db1=2 * p.g1.base_radius, db2=2 * p.g2.base_radius,
               beta_b=h1.base_helix_angle, awt=p.working_pressure_angle, aw=p.centre_distance,
               da1=2 * p.g1.tip_radius, df1=2 * p.g1.root_radius, pbt=p.base_pitch,
               pbn=p.base_pitch * math.cos(p.base_helix_angle), eps_a=p.transverse_contact_ratio,
               eps_b=p.overlap_ratio, eps_g=p.total_contact_ratio,
               st1=p.g1.tooth_thickness)  # fmt: skip
    for k, v in ref.items():
        assert got[k] == pytest.approx(v, rel=1e-10, abs=0), k
    assert p.geometric_backlash == pytest.approx(0.0, abs=1e-12 * case[2])  # tight mesh
    assert h1.hand == "right" and p.helical[1].hand == "left"


def test_zero_helix_is_the_spur_gear_exactly():
    kw = dict(face_width=0.03, profile_shift=0.2, bore_diameter=0.035, tip_relief=(8e-6, 2e-3))
    h = G.HelicalGear(20, 3e-3, helix_angle=0.0, **kw)
    spur = G.SpurGear(20, 3e-3, **kw)
    assert h.transverse == spur
    hp = G.GearPairGeometry(h, G.HelicalGear(60, 3e-3, face_width=0.03, bore_diameter=0.035))
    sp = G.GearPairGeometry(spur, G.SpurGear(60, 3e-3, face_width=0.03, bore_diameter=0.035))
    assert hp.overlap_ratio == 0.0 and hp.total_contact_ratio == sp.contact_ratio
    for torque in (None, 50.0):
        a, b = (
            hp.mesh_stiffness(torque=torque, samples=32),
            sp.mesh_stiffness(torque=torque, samples=32),
        )
        assert np.array_equal(a.k, b.k) and np.array_equal(a.pairs, b.pairs)
    assert hp.iso6336(100.0)[0]["c_prime"] == sp.iso6336(100.0)[0]["c_prime"]
    assert np.array_equal(
        hp.transmission_error(50.0, samples=32).te, sp.transmission_error(50.0, samples=32).te
    )


def test_bad_helical_input_is_named():
    with pytest.raises(gm.GearParameterError, match="g2.helix_angle.*opposite hand"):
        G.GearPairGeometry(G.HelicalGear(20, 3e-3, helix_angle=15, face_width=0.03),
                           G.HelicalGear(60, 3e-3, helix_angle=15, face_width=0.03))  # fmt: skip
    with pytest.raises(gm.GearParameterError, match="g2.helix_angle"):
        G.GearPairGeometry(G.HelicalGear(20, 3e-3, helix_angle=15, face_width=0.03),
                           G.HelicalGear(60, 3e-3, helix_angle=-12, face_width=0.03))  # fmt: skip
    with pytest.raises(gm.GearParameterError, match="g2"):
        G.GearPairGeometry(G.HelicalGear(20, 3e-3, helix_angle=15, face_width=0.03),
                           G.SpurGear(60, 3e-3, face_width=0.03))  # fmt: skip
    with pytest.warns(gm.GearUnitWarning, match="helix_angle"):
        G.HelicalGear(20, 3e-3, helix_angle=50, face_width=0.03)
    with pytest.raises(gm.GearParameterError, match="helix_angle.*75"):
        G.HelicalGear(20, 3e-3, helix_angle=-80, face_width=0.03)
    with pytest.raises(gm.GearParameterError, match="normal_module"):
        G.HelicalGear(20, 3.0, helix_angle=10, face_width=0.03)
    p = _pair(*PAIRS[0])
    with pytest.raises(gm.GearParameterError, match="slices"):
        p.mesh_stiffness(slices=0)


def test_contact_lines_length_over_the_mesh_cycle():
    """Mean total length b eps_alpha / cos(beta_b) (the plane of action's area over the
    base pitch); at eps_beta = 1 the length is the same at every instant."""
    p = _pair(*PAIRS[0])
    angles = np.arange(2000) * p.mesh_angle / 2000
    L = np.array([p.contact_lines(a)["total"] for a in angles])
    mean = p.face_width * p.contact_ratio / math.cos(p.base_helix_angle)
    assert L.mean() == pytest.approx(mean, rel=1e-6)  # a continuous periodic L: error ~h^2
    lines = p.contact_lines(0.3 * p.mesh_angle)
    z, s = lines["segments"][..., 0], lines["segments"][..., 1]
    assert np.all((z >= 0) & (z <= p.face_width) & (s >= -1e-15) & (s <= p.path_of_contact + 1e-15))
    slope = (s[:, 1] - s[:, 0]) / (z[:, 1] - z[:, 0])
    assert np.allclose(slope, math.tan(p.base_helix_angle), rtol=1e-9)  # right-hand gear 1
    left = _pair(20, 60, 3e-3, 20.0, -15.0, 0.3, -0.1, 0.030)
    seg = left.contact_lines(0.3 * p.mesh_angle)["segments"]
    assert np.allclose((seg[:, 1, 1] - seg[:, 0, 1]) / (seg[:, 1, 0] - seg[:, 0, 0]),
                       -math.tan(p.base_helix_angle), rtol=1e-9)  # fmt: skip
    assert left.contact_lines(0.3 * p.mesh_angle)["total"] == pytest.approx(
        lines["total"], rel=1e-12
    )
    b1 = math.pi * 3e-3 / math.sin(math.radians(15.0))  # eps_beta = 1
    one = _pair(20, 60, 3e-3, 20.0, 15.0, 0.3, -0.1, b1)
    L1 = [one.contact_lines(a)["total"] for a in angles[::50]]
    assert np.allclose(L1, b1 * one.contact_ratio / math.cos(one.base_helix_angle), rtol=1e-12)
    spur = G.GearPairGeometry(
        G.SpurGear(20, 3e-3, face_width=0.03), G.SpurGear(60, 3e-3, face_width=0.03)
    )
    ms = spur.mesh_stiffness(samples=16, method="iso6336")
    for a, n in zip(ms.angle, ms.pairs):
        assert spur.contact_lines(a)["total"] == pytest.approx(n * 0.03, rel=1e-12)


# -- mesh stiffness -----------------------------------------------------------------------
def _dirichlet(h, eps, n):
    """|mean over n midpoint slices of exp(-2 pi i h eps (j + 1/2) / n)|."""
    x = math.pi * h * eps
    return abs(math.sin(x) / (n * math.sin(x / n)))


def test_slices_filter_each_harmonic_by_the_stagger():
    """Each slice is the transverse spur pair shifted by z_j tan(beta_b) along the line of
    action, so harmonic h of k is the spur pair's times the slices' Dirichlet kernel
    (shift theorem). Shifts chosen on the sampling grid make this exact to round-off."""
    beta, n, samples = 15.0, 16, 64
    b = 0.5 * math.pi * 3e-3 / math.sin(math.radians(beta))  # eps_beta = 0.5: 2 samples per slice
    p = _pair(20, 60, 3e-3, 20.0, beta, 0.0, 0.0, b, bore_diameter=0.035)
    assert p.overlap_ratio == pytest.approx(0.5, rel=1e-14)
    hel = p.mesh_stiffness(samples=samples, slices=n, harmonics=6)
    spur = G.GearPairGeometry(*(g.transverse for g in p.helical)).mesh_stiffness(
        samples=samples, harmonics=6
    )
    assert hel.mean == pytest.approx(spur.mean, rel=1e-12)
    for h, ((ah, _), (asp, _)) in enumerate(zip(hel.harmonics, spur.harmonics), start=1):
        assert ah == pytest.approx(asp * _dirichlet(h, 0.5, n), rel=1e-9, abs=1e-9 * spur.mean)
    assert hel.fluctuation < 0.7 * spur.fluctuation


@pytest.mark.parametrize("eps_beta", [1, 2])
def test_integer_overlap_ratio_nearly_removes_the_fluctuation(eps_beta):
    """eps_beta = 1, 2: RMS fluctuation >= 10x smaller than the same gears cut straight
    (helix 0), with the default slices; doubling them keeps it so (eps_beta = 1)."""
    beta = 15.0
    b = eps_beta * math.pi * 3e-3 / math.sin(math.radians(beta))
    hel = _pair(20, 60, 3e-3, 20.0, beta, 0.0, 0.0, b, bore_diameter=0.035)
    spur = _pair(20, 60, 3e-3, 20.0, 0.0, 0.0, 0.0, b, bore_diameter=0.035)
    rms = lambda ms: np.std(ms.k) / ms.mean  # noqa: E731
    ks = spur.mesh_stiffness(samples=96)
    assert hel.default_slices() == 24 * eps_beta
    for n in (hel.default_slices(), 2 * hel.default_slices())[
        : 3 - eps_beta
    ]:  # eps 1: converged too
        kh = hel.mesh_stiffness(samples=96, slices=n)
        assert rms(kh) < rms(ks) / 10, (n, rms(kh), rms(ks))
        # 96 samples put every slice's shift on the sampling grid, so the first harmonic
        # cancels exactly (the Dirichlet kernel's zero at integer eps_beta)
        assert kh.fluctuation < 1e-9 * ks.fluctuation
    # and the fluctuation falls as eps_beta grows below 1 (sinc envelope)
    f = [_pair(20, 60, 3e-3, 20.0, beta, 0, 0, e * b / eps_beta, bore_diameter=0.035)
         .mesh_stiffness(samples=64, slices=24).fluctuation for e in (0.25, 0.5, 0.75)]  # fmt: skip
    assert f[0] > f[1] > f[2]


def test_iso6336_helical_by_hand():
    """z 20/60, m_n 3 mm, alpha_n 20, beta 15 deg, x 0/0, b 30 mm, T1 = 100 N m, steel.
    By hand: beta_b = asin(sin 15 cos 20) = 14.0761 deg; z_n = z / (cos^2 beta_b cos beta)
    = 22.0073, 66.0218; q' = 0.04723 + 0.0070663 + 0.0039065 = 0.0582027;
    c'_th = 17.18132; C_B = 0.975; c' = 17.18132 0.8 0.975 cos 15 = 12.94479 N/(mm um);
    F_t = 100 / 0.0310583 = 3219.75 N, F_t / b = 107.3 N/mm (no low-load correction)."""
    p = _pair(20, 60, 3e-3, 20.0, 15.0, 0.0, 0.0, 0.030)
    d, notes = p.iso6336(100.0)
    assert d["z_n"] == pytest.approx((22.0073, 66.0218), rel=2e-6)
    assert d["q_prime"] == pytest.approx(0.0582027, rel=2e-6)
    assert d["c_prime"] == pytest.approx(12.94479, rel=2e-6)
    assert d["specific_load"] == pytest.approx(107.325, rel=1e-5)
    eps = p.contact_ratio
    assert d["c_gamma_alpha"] == pytest.approx(12.94479 * (0.75 * eps + 0.25), rel=2e-6)
    assert d["c_gamma_beta"] == pytest.approx(0.85 * d["c_gamma_alpha"], rel=1e-12)


# -- face-load distribution -------------------------------------------------------------------
from gearmbs.geometry import load_distribution as FL  # noqa: E402


def test_uniform_load_without_crowning_or_misalignment():
    fl = FL.face_load(6e8, 3000.0, 0.03, slices=25)
    assert np.allclose(fl.load, 3000.0 / 25, rtol=1e-12)
    assert fl.face_load_factor == pytest.approx(1.0, rel=1e-12)
    assert fl.approach == pytest.approx(3000.0 / 6e8, rel=1e-12)  # F / k


def _linear_gap_closed_form(c, s, b, F, z):
    """Uniform foundation c (N/m per m of face), gap s z (z in [0, b]), force F.
    Full contact (delta >= s b): F = c (delta b - s b^2/2), so delta = F/(c b) + s b/2.
    Partial: contact over z < L = delta/s, F = c s L^2 / 2, so L = sqrt(2 F/(c s)).
    Returns the line load w(z) = c max(delta - s z, 0) and K = w(0) / (F/b)."""
    delta = F / (c * b) + s * b / 2
    if delta < s * b:
        delta = s * math.sqrt(2 * F / (c * s))
    w = c * np.maximum(delta - s * z, 0.0)
    return w, c * delta / (F / b)


@pytest.mark.parametrize("slope_um", [5.0, 40.0])  # full and partial contact
def test_misalignment_against_the_linear_gap_closed_form(slope_um):
    k, F, b, n = 6e8, 3000.0, 0.03, 400
    gamma = slope_um * 1e-6 / b  # rad: a gap of slope_um across the face
    fl = FL.face_load(k, F, b, slices=n, misalignment=gamma)
    w, K = _linear_gap_closed_form(k / b, slope_um * 1e-6 / b, b, F, fl.z)
    assert np.sum(fl.load) == pytest.approx(F, rel=1e-12)
    if slope_um == 5.0:  # full contact: the midpoint slices are exact for a linear gap
        assert fl.contact.all()
        assert np.allclose(fl.line_load, w, rtol=1e-10)
        # K is the peak at the face end; the slices' peak sits half a slice inside it
        assert fl.face_load_factor == pytest.approx(K - (K - 1) / n, rel=1e-10)
    else:  # the contact edge falls inside a slice: O(1/n) on the edge, O(1/n^2) elsewhere
        assert not fl.contact.all()
        assert fl.face_load_factor == pytest.approx(K, rel=2 / n)
        inside = w > 0.05 * w.max()
        assert np.allclose(fl.line_load[inside], w[inside], rtol=0, atol=2 / n * w.max())
        assert fl.contact_width == pytest.approx(math.sqrt(2 * F / (k / b * slope_um * 1e-6 / b)),
                                                 abs=b / n)  # fmt: skip
    # ISO 6336-1's simplified K_H_beta with c_gamma_beta = k / b and F_beta_y the gap
    iso = FL.iso_face_load_factor(k / b, slope_um * 1e-6, F, b)
    assert fl.face_load_factor == pytest.approx(iso, rel=2 / n)


def test_crowning_against_the_parabolic_gap_closed_form():
    """Gap C (2z/b - 1)^2 = C u^2: full contact K = 1 + c C b / (3 F); partial contact
    |u| < u0 = (3 F / (2 c b C))^(1/3), K = c C u0^2 b / F."""
    k, F, b, n = 6e8, 3000.0, 0.03, 400
    c = k / b
    for C in (3e-6, 60e-6):
        fl = FL.face_load(k, F, b, slices=n, lead_crowning=C)
        full = F / (c * b) + C / 3 >= C
        K = (
            1 + c * C * b / (3 * F)
            if full
            else c * C * (3 * F / (2 * c * b * C)) ** (2 / 3) * b / F
        )
        assert fl.face_load_factor == pytest.approx(K, rel=1e-4 if full else 3 / n), C
        assert np.allclose(fl.load, fl.load[::-1], rtol=1e-12, atol=1e-12 * F)  # symmetric


def test_face_load_of_a_pair_and_bad_input():
    p = _pair(*PAIRS[0], bore_diameter=0.035)
    fl = FL.pair_face_load(p, 100.0, slices=20, misalignment=2e-4)
    assert fl.force == pytest.approx(100.0 / p.g1.base_radius)
    assert fl.face_load_factor > 1.0
    with pytest.raises(gm.GearParameterError, match="lead_crowning"):
        FL.pair_face_load(p, 100.0, lead_crowning=0.01)  # more than the tooth height
    with pytest.raises(gm.GearParameterError, match="slices"):
        FL.face_load(6e8, 1.0, 0.03, slices=0)
    with pytest.raises(gm.GearParameterError, match="misalignment"):
        FL.face_load(6e8, 1.0, 0.03, misalignment=float("nan"))


# -- the lumped helical pair (12 coordinates) ----------------------------------------------------
from gearmbs.gearbox import helical as H  # noqa: E402

BEARINGS = ({"radial": 3e8, "axial": 2e8, "tilt": 4e5}, {"radial": 5e8, "axial": 1e8, "tilt": 9e5})


def _hand_matrices(pair, k, bearings, masses):
    """M, K of the pair written out by hand (psi = 0: gear 2 at (a_w, 0, 0)).
    The transverse line of action (sin a_w, cos a_w, 0) through the pitch point
    P = (r_w1, 0, 0); the helix adds the axial component -sign(beta1) tan(beta_b); the
    rotations' lever arms r x h with r_1 = (r_w1, 0, 0), r_2 = (-r_w2, 0, 0):
    r_1 x h = (0, -r_w1 h_z, r_w1 h_y), r_2 x h = (0, r_w2 h_z, -r_w2 h_y)."""
    aw = pair.working_pressure_angle
    hx, hy = math.sin(aw), math.cos(aw)
    hz = -np.sign(pair.helix_angle) * math.tan(pair.base_helix_angle)
    rw1, rw2 = pair.g1.base_radius / hy, pair.g2.base_radius / hy
    v = np.array([hx, hy, hz, 0.0, -rw1 * hz, rw1 * hy,
                  -hx, -hy, -hz, 0.0, -rw2 * hz, rw2 * hy])  # fmt: skip
    kb = []
    for b in bearings:
        kb += [b["radial"], b["radial"], b["axial"], b["tilt"], b["tilt"], b.get("torsion", 0.0)]
    M = np.diag([x for m, Id, Ip in masses for x in (m, m, m, Id, Id, Ip)])
    return M, np.diag(kb) + k * np.outer(v, v), v


@pytest.mark.parametrize("beta", [15.0, -25.0])
def test_lumped_helical_pair_modes_against_a_hand_derivation(beta):
    from scipy.linalg import eigh

    p = _pair(20, 60, 3e-3, 20.0, beta, 0.3, -0.1, 0.03)
    masses = ((0.9, 1.1e-4, 4.3e-4), (7.5, 4.1e-3, 8.0e-3))
    model = H.LumpedHelicalPair(p, BEARINGS, mesh_stiffness=5e8, masses=masses)
    M, K, v = _hand_matrices(p, 5e8, BEARINGS, masses)
    assert np.allclose(model.vectors[0], v, rtol=0, atol=1e-14)
    lam = eigh(K, M, eigvals_only=True)
    f, shapes = model.modes()
    ref = np.sqrt(np.clip(lam, 0, None)) / (2 * math.pi)
    assert f[0] == pytest.approx(0.0, abs=1e-6 * f[-1])  # the free rigid rotation
    assert np.allclose(f[1:], ref[1:], rtol=1e-9)
    # the helix couples axial motion and tilt into the mesh: every gear-1 axial bearing mode
    # of the uncoupled gears (sqrt(k_a/m)) is shifted
    assert not np.any(np.isclose(f, math.sqrt(2e8 / 0.9) / (2 * math.pi), rtol=1e-6))


def test_zero_helix_lumped_pair_is_the_planar_lateral_torsional_pair():
    from gearmbs.lateral import lumped_pair_matrices

    p = _pair(20, 60, 3e-3, 20.0, 0.0, 0.3, -0.1, 0.03)
    masses = ((0.9, 1.1e-4, 4.3e-4), (7.5, 4.1e-3, 8.0e-3))
    model = H.LumpedHelicalPair(p, BEARINGS, mesh_stiffness=5e8, masses=masses, centre_angle=0.4)
    K, M = model.stiffness_matrix(), model.mass_matrix()
    planar = [0, 1, 5, 6, 7, 11]
    M6, K6 = lumped_pair_matrices(0.9, 7.5, 4.3e-4, 8.0e-3, p.g1.base_radius, p.g2.base_radius, 5e8,
                                  ((3e8, 0, 0, 3e8), (5e8, 0, 0, 5e8)),
                                  p.working_pressure_angle, 0.4)  # fmt: skip
    assert np.allclose(K[np.ix_(planar, planar)], K6, rtol=1e-12, atol=1e-12 * 5e8)
    assert np.array_equal(np.diag(M)[planar], np.diag(M6))
    other = [2, 3, 4, 8, 9, 10]  # axial and tilt: only their bearings
    assert np.allclose(
        K[np.ix_(other, other)], np.diag([2e8, 4e5, 4e5, 1e8, 9e5, 9e5]), rtol=1e-12, atol=1e-3
    )
    assert np.allclose(K[np.ix_(planar, other)], 0.0, atol=1e-12 * 5e8)


def test_lumped_helical_statics_axial_reactions_and_moment_balance():
    p = _pair(20, 60, 3e-3, 20.0, 15.0, 0.3, -0.1, 0.03)
    model = H.LumpedHelicalPair(p, BEARINGS, mesh_stiffness=5e8)
    T = 120.0
    st = model.statics(T)
    Ft = T / p.g1.pitch_radius  # at the reference circle
    Fa = Ft * math.tan(math.radians(15.0))
    assert st["mesh_force"] == pytest.approx(T / p.g1.base_radius, rel=1e-10)
    # gear 1 (right hand, driving about +z) is thrust +z, so its bearing pushes back -z
    assert st["axial_force"] == pytest.approx([-Fa, Fa], rel=1e-10)
    rw1 = p.g1.base_radius / math.cos(p.working_pressure_angle)
    rw2 = p.g2.base_radius / math.cos(p.working_pressure_angle)
    assert st["tilting_moment"] == pytest.approx([Fa * rw1, Fa * rw2], rel=1e-10)
    # the whole pair in equilibrium: bearing forces and moments, the torque and the hold
    centres = np.array([[0, 0, 0], [p.centre_distance, 0, 0]], dtype=float)
    R = st["bearing_forces"]
    assert np.allclose(R[0, :3] + R[1, :3], 0.0, atol=1e-9 * Ft)
    moment = sum(np.cross(centres[i], R[i, :3]) + R[i, 3:] for i in range(2))
    moment = moment + np.array([0, 0, T + st["reaction_torque"]])
    assert np.allclose(moment, 0.0, atol=1e-9 * T)
    # the mesh turns gear 2 about -z with F rb2: the hold resists with +F rb2
    assert st["reaction_torque"] == pytest.approx(
        T * p.g2.base_radius / p.g1.base_radius, rel=1e-10
    )


def test_slices_add_the_face_tilting_stiffness():
    """n slices at z_j - b/2 keep the mesh's mean vector and add the second moment of the
    slice positions, b^2 (n^2 - 1) / (12 n^2), to the tilt about the plane of action's normal."""
    p = _pair(20, 60, 3e-3, 20.0, 15.0, 0.0, 0.0, 0.03)
    n, k, b = 8, 5e8, 0.03
    one = H.LumpedHelicalPair(p, BEARINGS, mesh_stiffness=k).stiffness_matrix()
    many = H.LumpedHelicalPair(p, BEARINGS, mesh_stiffness=k, slices=n).stiffness_matrix()
    V = H.slice_vectors(p, n)
    assert np.allclose(V.mean(axis=0), H.mesh_vector(p), rtol=0, atol=1e-15)
    aw = p.working_pressure_angle
    t = np.array([math.cos(aw), -math.sin(aw), 0.0])  # e_z x n_t: the plane of action's normal
    for g, sign in ((0, 1.0), (1, -1.0)):  # tilting gear g about t, the other at rest
        q = np.zeros(12)
        q[6 * g + 3 : 6 * g + 6] = t
        extra = q @ (many - one) @ q
        assert extra == pytest.approx(k * b**2 * (n**2 - 1) / (12 * n**2), rel=1e-12)


def test_loaded_te_with_slices_and_crowning():
    """Unmodified: te = F / k(theta) with the same slices. Lead crowning C on every pair,
    contact across the face: the midpoint slices' mean gap is C (1 - 1/n^2) / 3, so
    te = F / k(theta) + C (1 - 1/n^2) / 3 at every instant."""
    n, T = 10, 200.0
    spur = G.GearPairGeometry(G.SpurGear(20, 3e-3, face_width=0.03, bore_diameter=0.035),
                              G.SpurGear(60, 3e-3, face_width=0.03,
                                         bore_diameter=0.035))  # fmt: skip
    ms = spur.mesh_stiffness(samples=64)
    k = ms.k
    F = T / spur.g1.base_radius
    C = 0.2e-6  # a light crowning: F/k ~ 6 um, so every slice stays in contact
    te = spur.transmission_error(T, samples=64, slices=n, lead_crowning=C)
    assert np.array_equal((te.load_share > 0).sum(axis=1), n * ms.pairs)  # every slice touches
    assert np.allclose(te.te, F / k + C * (1 - 1 / n**2) / 3, rtol=1e-12)
    hel = _pair(*PAIRS[0], bore_diameter=0.035)
    plain = hel.transmission_error(T, samples=64)
    assert np.allclose(plain.te, plain.force / hel.mesh_stiffness(samples=64).k, rtol=1e-12)
    crowned = hel.transmission_error(T, samples=64, lead_crowning=10e-6)
    assert crowned.mean > plain.mean and np.allclose(crowned.load_share.sum(axis=1), 1.0)
    with pytest.raises(gm.GearParameterError, match="lead_crowning"):
        hel.transmission_error(T, samples=16, lead_crowning=0.01)


def test_gear_pair_tables_take_the_helix():
    cfg = {"gear1": {"teeth": 20, "normal_module": 3e-3, "helix_angle": 15.0, "face_width": 0.03},
           "gear2": {"teeth": 60, "module": 3e-3 / math.cos(math.radians(15.0)),
                     "helix_angle": -15.0,
                     "face_width": 0.03}}  # fmt: skip
    pair, _ = G.pair_from_dict(cfg)
    assert pair.helical[1].normal_module == pytest.approx(3e-3, rel=1e-14)
    assert pair.overlap_ratio == pytest.approx(
        0.03 * math.sin(math.radians(15)) / (math.pi * 3e-3), rel=1e-12
    )
    bad = {"gear1": dict(cfg["gear1"], module=3e-3), "gear2": cfg["gear2"]}
    with pytest.raises(gm.GearParameterError, match="gear1.module"):
        G.pair_from_dict(bad)
    with pytest.raises(gm.GearParameterError, match="gear2.helix_angle"):
        G.pair_from_dict({"gear1": cfg["gear1"], "gear2": dict(cfg["gear2"], helix_angle=15.0)})


def test_readme_helical_example():
    import re
    from pathlib import Path

    blocks = re.findall(
        r"```python\n(.*?)```", (Path(__file__).parents[1] / "README.md").read_text(), re.S
    )
    code = next(b for b in blocks if "HelicalGear" in b)
    ns = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert ns["st"]["axial_force"][1] == pytest.approx(
        100.0 / ns["h1"].pitch_radius * math.tan(math.radians(15))
    )
    assert ns["fl"].face_load_factor > 1 and ns["freqs"][0] == pytest.approx(0.0, abs=1e-3)


def _stiff(tilt1=1e16):
    rigid = {"radial": 1e16, "axial": 1e16, "tilt": 1e16}
    return (dict(rigid, tilt=tilt1), rigid)


@pytest.mark.parametrize("gamma", [1e-4, 2e-3])  # full and partial contact
def test_lumped_contact_statics_on_rigid_bearings_is_the_face_load(gamma):
    p = _pair(20, 60, 3e-3, 20.0, 15.0, 0.3, -0.1, 0.03)
    n, k, T = 30, 5e8, 150.0
    model = H.LumpedHelicalPair(p, _stiff(), mesh_stiffness=k, slices=n)
    st = model.contact_statics(T, misalignment=gamma, lead_crowning=3e-6)
    ref = FL.face_load(
        k, T / p.g1.base_radius, 0.03, slices=n, misalignment=gamma, lead_crowning=3e-6
    )
    assert st["face_load"].force == pytest.approx(T / p.g1.base_radius, rel=1e-12)
    # bearings 1e16 against a mesh of 5e8: the gears move by ~1e-8 of the mesh deflection
    assert np.allclose(st["face_load"].load, ref.load, rtol=0, atol=1e-6 * ref.load.max())
    assert (gamma == 2e-3) == (not st["face_load"].contact.all())


def test_a_compliant_tilt_relieves_the_misalignment():
    """Spur pair, gear 1 on a tilt spring k_t: in full contact the loads tilt it by
    phi = s k_s / (k_t + k_s) with k_s = k b^2 (n^2 - 1) / (12 n^2) (the slices' tilting
    stiffness), so the gap slope left is s k_t / (k_t + k_s): the face load of that slope."""
    p = _pair(20, 60, 3e-3, 20.0, 0.0, 0.0, 0.0, 0.03)
    n, k, T, b, gamma = 20, 5e8, 150.0, 0.03, 1e-4
    ks = k * b**2 * (n**2 - 1) / (12 * n**2)
    F = T / p.g1.base_radius
    for kt in (0.3 * ks, 3 * ks):
        model = H.LumpedHelicalPair(p, _stiff(tilt1=kt), mesh_stiffness=k, slices=n)
        fl = model.contact_statics(T, misalignment=gamma)["face_load"]
        ref = FL.face_load(k, F, b, slices=n, misalignment=gamma * kt / (kt + ks))
        assert fl.contact.all()
        assert np.allclose(fl.load, ref.load, rtol=1e-6)
        assert (
            1
            < fl.face_load_factor
            < FL.face_load(k, F, b, slices=n, misalignment=gamma).face_load_factor
        )
    free = H.LumpedHelicalPair(p, _stiff(tilt1=1e-6 * ks), mesh_stiffness=k, slices=n)
    assert free.contact_statics(T, misalignment=gamma)[
        "face_load"
    ].face_load_factor == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("beta", [15.0, -25.0])
def test_mesh_direction_is_the_flank_normal_at_the_pitch_point(beta):
    """At the pitch point P = (r_w1, 0, 0) gear 1's tooth trace runs along
    (0, sin(beta_w), cos(beta_w)) (right hand: further round in +theta at larger z) and its
    transverse profile along (cos(a_w), -sin(a_w), 0), normal to the transverse line of
    action; their cross product is the flank normal, which the mesh force must follow."""
    p = _pair(20, 60, 3e-3, 20.0, beta, 0.3, -0.1, 0.03)
    aw = p.working_pressure_angle
    rw1 = p.g1.base_radius / math.cos(aw)
    beta_w = math.atan(math.tan(math.radians(beta)) * rw1 / p.g1.pitch_radius)
    trace = np.array([0.0, math.sin(beta_w), math.cos(beta_w)])
    profile = np.array([math.cos(aw), -math.sin(aw), 0.0])
    normal = np.cross(trace, profile)
    h = H.mesh_vector(p)[:3]
    assert np.allclose(h, normal / math.hypot(normal[0], normal[1]), rtol=0, atol=1e-12)
    # and the contact lines on the plane of action rise with the same hand
    seg = p.contact_lines(0.2 * p.mesh_angle)["segments"][0]
    assert np.sign(seg[1, 1] - seg[0, 1]) == np.sign(beta)


def test_load_per_slice_over_the_mesh_cycle():
    """eps_beta = 1, 24 slices, 96 samples: each slice's contact is the next one's shifted
    by 4 samples, so the cycle-mean load is the same on every slice (K_H_beta = 1); a
    misalignment loads one face end, as the face-load model of the mean stiffness does."""
    b = math.pi * 3e-3 / math.sin(math.radians(15.0))
    p = _pair(20, 60, 3e-3, 20.0, 15.0, 0.0, 0.0, b, bore_diameter=0.035)
    T = 150.0
    te = p.transmission_error(T, samples=96, slices=24)
    assert te.slice_load.shape == (96, 24)
    assert np.allclose(te.slice_load.sum(axis=1), te.force, rtol=1e-12)
    assert te.face_load_factor == pytest.approx(1.0, abs=1e-12)
    mis = p.transmission_error(T, samples=96, slices=24, misalignment=1e-4)
    ref = FL.face_load(
        p.mesh_stiffness(samples=96, slices=24).mean, mis.force, b, slices=24, misalignment=1e-4
    )
    # the stiffness varying over the cycle moves K only at second order (measured 5e-4)
    assert mis.face_load_factor == pytest.approx(ref.face_load_factor, rel=0.01)
    assert np.argmax(mis.slice_load.mean(axis=0)) == np.argmax(ref.load) == 0


@pytest.mark.parametrize("case", [PAIRS[0], PAIRS[4]])
def test_many_slice_positions_from_the_interpolant_equal_direct_evaluation(case, monkeypatch):
    """Beyond CHEBYSHEV_MIN_POSITIONS the pair compliance comes from a 64-node Chebyshev
    interpolant over the path of contact: equal to direct evaluation to ~1e-14; with a
    tolerance nothing meets, the direct evaluation is used (exactly equal)."""
    fast = _pair(*case, bore_diameter=0.035).mesh_stiffness(samples=64, slices=24)
    monkeypatch.setattr(G, "CHEBYSHEV_MIN_POSITIONS", 10**9)
    direct = _pair(*case, bore_diameter=0.035).mesh_stiffness(samples=64, slices=24)
    assert np.allclose(fast.k, direct.k, rtol=1e-12, atol=0)
    monkeypatch.setattr(G, "CHEBYSHEV_MIN_POSITIONS", 16)
    monkeypatch.setattr(G, "CHEBYSHEV_TOLERANCE", -1.0)
    fallback = _pair(*case, bore_diameter=0.035).mesh_stiffness(samples=64, slices=24)
    assert np.array_equal(fallback.k, direct.k)


@pytest.mark.parametrize("beta", [15.0, -25.0])
def test_the_other_running_sense_loads_the_other_flank(beta):
    """sense = -1: the line of action mirrored about the line of centres (the gearbox's
    convention), the rotations entering as -(rb1 rz1 + rb2 rz2), and the flank normal of
    the other flank from its tooth trace and profile, whose axial lean is reversed."""
    p = _pair(20, 60, 3e-3, 20.0, beta, 0.3, -0.1, 0.03)
    aw, psi = p.working_pressure_angle, 0.7
    v = H.mesh_vector(p, centre_angle=psi, sense=-1)
    lx, ly = math.sin(aw), -math.cos(aw)  # GearboxConfig.mesh_geometry with s = -1
    n = (math.cos(psi) * lx - math.sin(psi) * ly, math.sin(psi) * lx + math.cos(psi) * ly)
    assert np.allclose(v[[0, 1, 5, 6, 7, 11]],
                       [n[0], n[1], -p.g1.base_radius, -n[0], -n[1], -p.g2.base_radius],
                       rtol=0, atol=1e-15)  # fmt: skip
    rw1 = p.g1.base_radius / math.cos(aw)
    beta_w = math.atan(math.tan(math.radians(beta)) * rw1 / p.g1.pitch_radius)
    trace = np.array([0.0, math.sin(beta_w), math.cos(beta_w)])  # at psi = 0
    profile = np.array([math.cos(aw), math.sin(aw), 0.0])  # normal to (sin aw, -cos aw)
    normal = -np.cross(trace, profile)  # oriented along the mirrored line of action
    h = H.mesh_vector(p, sense=-1)[:3]
    assert np.allclose(h, normal / math.hypot(normal[0], normal[1]), rtol=0, atol=1e-12)
    assert np.sign(h[2]) == np.sign(beta)  # right hand, sense -1: gear 1 thrust -z
    with pytest.raises(gm.GearParameterError, match="sense"):
        H.mesh_vector(p, sense=0)


def test_a_helical_pair_feeds_the_torsional_models():
    """Everything is along the transverse line of action, as x = rb1 theta1 + rb2 theta2."""
    import warnings

    p = _pair(*PAIRS[0], bore_diameter=0.035)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the tight mesh's round-off is no backlash
        params = gm.GearPairParams.from_geometry(p, torque=100.0, zeta=0.05, Omega=0.9)
    assert p.geometric_backlash == 0.0
    assert params.km == pytest.approx(p.mesh_stiffness(torque=100.0).mean, rel=1e-12)
    assert params.rb1 == pytest.approx(p.g1.base_radius, rel=1e-12)
