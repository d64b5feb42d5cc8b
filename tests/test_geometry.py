"""Gear geometry, mesh stiffness and transmission error (issue 10) against closed forms."""

import math

import numpy as np
import pytest

import gearmbs as gm
from gearmbs import geometry as G


@pytest.fixture(scope="module")
def pair():
    g1 = G.SpurGear(teeth=25, module=4e-3, face_width=0.02, bore_diameter=0.04)
    g2 = G.SpurGear(teeth=40, module=4e-3, face_width=0.02, bore_diameter=0.06)
    return G.GearPairGeometry(g1, g2)


@pytest.fixture(scope="module")
def stiffness(pair):
    return pair.mesh_stiffness("potential-energy", torque=100.0)


# -- geometry ---------------------------------------------------------------------------
def test_involute_function_and_its_inverse():
    a = math.radians(20.0)
    assert G.involute(a) == pytest.approx(0.014904383867336446, rel=1e-14)  # tan - a
    for v in (1e-6, 0.0149, 0.1, 0.5):
        assert float(G.involute(G.inverse_involute(v))) == pytest.approx(v, rel=1e-12)


def test_radii_pitch_and_contact_ratio_closed_forms(pair):
    g1, g2 = pair.g1, pair.g2
    m, a = 4e-3, math.radians(20)
    assert g1.pitch_radius == pytest.approx(0.05)
    assert g1.base_radius == pytest.approx(0.05 * math.cos(a))
    assert (g1.tip_radius, g1.root_radius) == pytest.approx((0.054, 0.045))
    assert pair.base_pitch == pytest.approx(math.pi * m * math.cos(a))
    # textbook contact ratio of a standard pair at the reference centre distance
    cr = (math.sqrt(g1.tip_radius**2 - g1.base_radius**2)
          + math.sqrt(g2.tip_radius**2 - g2.base_radius**2) - 0.13 * math.sin(a)) / (
        math.pi * m * math.cos(a))  # fmt: skip
    assert pair.contact_ratio == pytest.approx(cr, rel=1e-13)
    assert pair.centre_distance == pytest.approx(0.13, rel=1e-14)
    assert pair.geometric_backlash == pytest.approx(0.0, abs=1e-15)


def test_tooth_thickness_against_a_traced_involute():
    """The thickness formula against the polar angle of a numerically traced involute flank."""
    g = G.SpurGear(teeth=17, module=5e-3, face_width=0.03, profile_shift=0.3)
    assert g.tooth_thickness == pytest.approx(5e-3 * (math.pi / 2 + 2 * 0.3 * math.tan(math.radians(20))))
    rb = g.base_radius
    # an involute unwound from the base circle, its start set so that it crosses the
    # reference circle at half the reference thickness from the centreline
    t = np.linspace(0, 1.0, 200001)
    x, y = rb * (np.cos(t) + t * np.sin(t)), rb * (np.sin(t) - t * np.cos(t))
    r, polar = np.hypot(x, y), np.arctan2(y, x)
    start = g.tooth_thickness / (2 * g.pitch_radius) + np.interp(g.pitch_radius, r, polar)
    for radius in (rb * 1.001, g.pitch_radius * 1.02, g.tip_radius):
        half = start - np.interp(radius, r, polar)
        assert g.thickness_at(radius) == pytest.approx(2 * radius * half, rel=1e-6)


def test_working_pressure_angle_and_centre_distance_with_profile_shift():
    """KHK's worked example: m 3, z 12/24, x 0.6/0.36: inv a_w 0.034316, a_w 26.0886 deg, a 56.4999 mm."""
    g1 = G.SpurGear(teeth=12, module=3e-3, face_width=0.02, profile_shift=0.6)
    g2 = G.SpurGear(teeth=24, module=3e-3, face_width=0.02, profile_shift=0.36)
    p = G.GearPairGeometry(g1, g2)
    assert float(G.involute(p.working_pressure_angle)) == pytest.approx(0.034316, abs=1e-6)
    assert math.degrees(p.working_pressure_angle) == pytest.approx(26.0886, abs=1e-4)
    assert p.centre_distance * 1e3 == pytest.approx(56.4999, abs=1e-4)
    assert p.geometric_backlash == pytest.approx(0.0, abs=1e-13)


def test_backlash_from_centre_distance_and_thickness_allowance():
    """Opening the centre distance by da gives normal backlash 2 da sin(a_w) (to first order)."""
    g1 = G.SpurGear(teeth=25, module=4e-3, face_width=0.02)
    g2 = G.SpurGear(teeth=40, module=4e-3, face_width=0.02)
    da = 2e-6
    p = G.GearPairGeometry(g1, g2, centre_distance=0.13 + da)
    assert p.geometric_backlash == pytest.approx(2 * da * math.sin(math.radians(20)), rel=1e-4)
    # a circular thickness allowance t opens t cos(a) of normal backlash
    thin = G.SpurGear(teeth=25, module=4e-3, face_width=0.02, thickness_reduction=30e-6)
    p2 = G.GearPairGeometry(thin, g2)
    assert p2.geometric_backlash == pytest.approx(30e-6 * math.cos(math.radians(20)), rel=1e-9)
    assert p2.tight_centre_distance < 0.13
    with pytest.raises(gm.GearParameterError, match="centre_distance"):
        G.GearPairGeometry(g1, g2, centre_distance=0.13 - 1e-5)
    assert G.GearPairGeometry(g1, g2, backlash=1e-5).backlash == 1e-5


def test_bad_gear_input_is_named():
    with pytest.raises(gm.GearParameterError, match="degrees"):
        G.SpurGear(teeth=25, module=4e-3, pressure_angle=0.349, face_width=0.02)
    with pytest.raises(gm.GearParameterError, match="module"):
        G.SpurGear(teeth=25, module=4.0, face_width=0.02)
    with pytest.raises(gm.GearParameterError, match="face_width"):
        G.SpurGear(teeth=25, module=4e-3)
    with pytest.raises(gm.GearParameterError, match="teeth"):
        G.SpurGear(teeth=2.5, module=4e-3, face_width=0.02)
    with pytest.raises(gm.GearParameterError, match="pointed"):
        G.SpurGear(teeth=8, module=4e-3, face_width=0.02, profile_shift=1.2)
    g = G.SpurGear(teeth=25, module=4e-3, face_width=0.02)
    with pytest.raises(gm.GearParameterError, match="g2.module"):
        G.GearPairGeometry(g, G.SpurGear(teeth=40, module=5e-3, face_width=0.02))
    with pytest.raises(gm.GearParameterError, match="interference"):
        G.GearPairGeometry(G.SpurGear(teeth=9, module=4e-3, face_width=0.02),
                           G.SpurGear(teeth=80, module=4e-3, face_width=0.02))  # fmt: skip


# -- ISO 6336-1 Method B --------------------------------------------------------------------
def test_iso6336_worked_by_hand(pair):
    """z 25/40, x 0/0, steel (ISO's reference E 206 GPa), b 20 mm, T1 100 N m, solid blanks, standard rack."""
    ms = pair.mesh_stiffness("iso6336", torque=100.0)
    d = ms.details
    q = 0.04723 + 0.15551 / 25 + 0.25791 / 40  # Eq. 82 with x = 0: 0.05989815 mm um/N
    assert d["q_prime"] == pytest.approx(0.05989815, rel=1e-12)
    assert d["c_th"] == pytest.approx(1 / q) and d["c_th"] == pytest.approx(16.69500, rel=1e-6)
    assert (d["C_M"], d["C_R"]) == (0.8, 1.0)
    assert d["C_B"] == pytest.approx(0.975)  # [1 + 0.5 (1.2 - 1.25)] [1 - 0.02 (20 - 20)]
    # F_t = 100 / 0.05 = 2000 N, w = 2000 / 20 = 100 N/mm: no low-load correction
    assert d["specific_load"] == pytest.approx(100.0)
    # E / E_st = 1 (steel); c' = 16.695 * 0.8 * 0.975 = 13.02210
    assert d["c_prime"] == pytest.approx(13.02210, rel=1e-5)
    # c_gamma_alpha = c' (0.75 eps + 0.25), eps = 1.662592
    assert d["c_gamma_alpha"] == pytest.approx(13.02210 * (0.75 * 1.662592 + 0.25), rel=1e-5)
    assert ms.mean == pytest.approx(d["c_gamma_alpha"] * 1e9 * 0.02, rel=1e-12)
    low = pair.mesh_stiffness("iso6336", torque=25.0).details  # w = 25 N/mm
    assert low["c_prime"] == pytest.approx(d["c_prime"] * 0.25**0.25, rel=1e-12)
    assert any("100" in n for n in pair.mesh_stiffness("iso6336", torque=25.0).notes)


def test_iso6336_validity_limits_reported():
    g1 = G.SpurGear(teeth=60, module=4e-3, face_width=0.02, profile_shift=-0.25)
    g2 = G.SpurGear(teeth=90, module=4e-3, face_width=0.02, profile_shift=-0.3)
    notes = G.GearPairGeometry(g1, g2).mesh_stiffness("iso6336").notes
    assert any("-0.5 <= x1 + x2" in n for n in notes)


# -- potential energy -----------------------------------------------------------------------
def test_energy_terms_of_a_rectangular_cantilever():
    """Uniform tooth of length d, thickness 2h: bending, shear and compression closed forms."""
    E, nu, b, d, h, beta = 2.1e11, 0.3, 0.02, 9e-3, 3e-3, 0.3
    gx, gw = np.polynomial.legendre.leggauss(8)
    x, w = (gx + 1) / 2 * d, gw * d / 2
    c = G.cantilever_compliance(x, w, np.full(8, h), d, h, beta, b, E, nu)
    I, A, Gs = b * (2 * h) ** 3 / 12, 2 * h * b, E / (2 * (1 + nu))
    cb, sb = math.cos(beta), math.sin(beta)
    # int_0^d (cb (d - x) - sb h)^2 dx / (E I)
    bending = (cb**2 * d**3 / 3 - cb * sb * h * d**2 + sb**2 * h**2 * d) / (E * I)
    assert c["bending"] == pytest.approx(bending, rel=1e-13)
    assert c["shear"] == pytest.approx(1.2 * cb**2 * d / (Gs * A), rel=1e-13)
    assert c["axial"] == pytest.approx(sb**2 * d / (E * A), rel=1e-13)
    # beta = 0: the textbook cantilever d^3 / (3 E I)
    c0 = G.cantilever_compliance(x, w, np.full(8, h), d, h, 0.0, b, E, nu)
    assert c0["bending"] == pytest.approx(d**3 / (3 * E * I), rel=1e-13)
    # Hertz (Yang and Sun): 4 (1 - nu^2) / (pi E b)
    assert G.hertz_compliance(b, E, nu, E, nu) == pytest.approx(4 * (1 - nu**2) / (math.pi * E * b))


def test_foundation_term_by_hand():
    g = G.SpurGear(teeth=25, module=4e-3, face_width=0.02, bore_diameter=0.04)
    theta_f, h_f = 0.07, g.root_radius / 0.02
    hroot = theta_f * g.root_radius
    L = -5.574e-5 / theta_f**2 - 1.9986e-3 * h_f**2 - 2.3015e-4 * h_f / theta_f + 4.7702e-3 / theta_f + 0.0271 * h_f + 6.8045
    M = 60.111e-5 / theta_f**2 + 28.100e-3 * h_f**2 - 83.431e-4 * h_f / theta_f - 9.9256e-3 / theta_f + 0.1624 * h_f + 0.9086
    P = -50.952e-5 / theta_f**2 + 185.50e-3 * h_f**2 + 0.0538e-4 * h_f / theta_f + 53.300e-3 / theta_f + 0.2895 * h_f + 0.9236
    Q = -6.2042e-5 / theta_f**2 + 9.0889e-3 * h_f**2 - 4.0964e-4 * h_f / theta_f + 7.8297e-3 / theta_f - 0.1472 * h_f + 0.6904
    beta, u = 0.25, 5e-3
    S = 2 * hroot
    expect = math.cos(beta) ** 2 / (g.E * 0.02) * (L * (u / S) ** 2 + M * u / S + P * (1 + Q * math.tan(beta) ** 2))
    assert G.fillet_foundation_compliance(g, beta, u, hroot) == pytest.approx(expect, rel=1e-13)


def test_energy_integrals_converge_in_the_points(pair):
    s = pair.path_of_contact * 0.37
    ref = pair.pair_compliance(s, points=200)
    for n, tol in ((10, 1e-5), (20, 1e-9)):
        c = pair.pair_compliance(s, points=n)
        for k in ref:
            assert c[k] == pytest.approx(ref[k], rel=tol), (n, k)


def test_mesh_stiffness_magnitude_zones_and_iso_ratio(pair, stiffness):
    ms = stiffness
    per_width = ms.mean / 0.02 / 1e9  # N/(mm um)
    # published potential-energy means of standard steel spur pairs: 12-25 N/(mm um)
    assert 12 < per_width < 25
    iso = pair.mesh_stiffness("iso6336", torque=100.0)
    assert 0.7 < ms.mean / iso.mean < 1.3, ms.mean / iso.mean
    # the double-contact share of the cycle is eps - 1 (to the sampling step)
    double = sum(e - s for s, e, n in ms.zones if n == 2) / pair.mesh_angle
    assert double == pytest.approx(pair.contact_ratio - 1, abs=1.5 / len(ms.angle))
    assert set(ms.pairs) == {1, 2}
    assert ms.max > 1.5 * ms.min  # the single-contact drop
    # all harmonics rebuild k; ten of them leave exactly the power of the rest (Parseval)
    full = pair.mesh_stiffness(torque=100.0, samples=255, harmonics=127)
    assert np.allclose(full.evaluate(full.angle), full.k, rtol=1e-9)
    rest = np.sum([a**2 / 2 for a, _ in full.harmonics[10:]])
    rebuilt = full.evaluate(full.angle, harmonics=10)
    assert np.mean((rebuilt - full.k) ** 2) == pytest.approx(rest, rel=1e-9)
    assert rest < 0.1 * np.var(full.k)  # the step of a square-ish wave: ~1/n harmonics


def test_pair_stiffness_is_symmetric_for_equal_gears():
    g = G.SpurGear(teeth=30, module=3e-3, face_width=0.02, bore_diameter=0.04)
    p = G.GearPairGeometry(g, g)
    s = np.linspace(0, p.path_of_contact, 7)
    k = [1 / sum(p.pair_compliance(x).values()) for x in s]
    assert np.allclose(k, k[::-1], rtol=1e-12)


# -- transmission error ---------------------------------------------------------------------
def test_loaded_te_of_unmodified_profiles_is_F_over_k(pair, stiffness):
    te = pair.transmission_error(100.0)
    assert np.allclose(te.te, te.force / stiffness.k, rtol=1e-12)
    assert np.allclose(te.load_share.sum(axis=1), 1.0)
    assert np.allclose(te.model_error, 0.0, atol=1e-12 * te.mean)
    assert te.force == pytest.approx(100.0 / pair.g1.base_radius)


def test_zero_load_te_is_the_tip_relief():
    """A long linear relief on gear 1 reaches into single contact: there TE = relief."""
    Ca, La = 8e-6, 10e-3
    g1 = G.SpurGear(teeth=25, module=4e-3, face_width=0.02, tip_relief=(Ca, La), bore_diameter=0.04)
    g2 = G.SpurGear(teeth=40, module=4e-3, face_width=0.02, bore_diameter=0.06)
    p = G.GearPairGeometry(g1, g2)
    te = p.transmission_error(0.0, samples=400)
    s = te.angle * g1.base_radius  # position of the pair that entered at angle 0
    single = (s > p.path_of_contact - p.base_pitch) & (s < p.base_pitch)
    expect = Ca * np.clip((s - (p.path_of_contact - La)) / La, 0, None)
    assert np.allclose(te.te[single], expect[single], atol=1e-18)
    assert te.te[single].max() > 0  # the relief does reach into single contact
    # under a high load the relieved pairs carry load and the loaded TE exceeds F/k_tangent
    hi = p.transmission_error(400.0)
    assert np.all(hi.te >= hi.force / hi.k_tangent - 1e-15)
    assert np.allclose(hi.load_share.sum(axis=1), 1.0)


def test_tip_relief_changes_loaded_stiffness_with_torque():
    rel = G.TipRelief(10e-6, 3e-3)
    g1 = G.SpurGear(teeth=25, module=4e-3, face_width=0.02, tip_relief=rel, bore_diameter=0.04)
    g2 = G.SpurGear(teeth=40, module=4e-3, face_width=0.02, tip_relief=rel, bore_diameter=0.06)
    p = G.GearPairGeometry(g1, g2)
    light, heavy = p.mesh_stiffness(torque=5.0), p.mesh_stiffness(torque=500.0)
    assert light.mean < heavy.mean  # at light load the relieved pairs do not touch
    unrelieved = G.GearPairGeometry(G.SpurGear(teeth=25, module=4e-3, face_width=0.02, bore_diameter=0.04),
                                    G.SpurGear(teeth=40, module=4e-3, face_width=0.02, bore_diameter=0.06))  # fmt: skip
    assert heavy.mean == pytest.approx(unrelieved.mesh_stiffness().mean, rel=1e-12)


# -- into the solvers -------------------------------------------------------------------------
def test_from_geometry_feeds_the_sdof_solver(pair, stiffness):
    p = gm.GearPairParams.from_geometry(pair, 100.0, 0.05, Omega=0.8, b=5e-6)
    assert p.km == pytest.approx(stiffness.mean)
    assert p.stiffness == stiffness.harmonics
    assert p.error == () and p.error_mean == 0.0
    assert p.gear1.inertia == pytest.approx(pair.g1.inertia)
    d = p.dimensionless()
    r = gm.simulate(d, periods=20, transient=50)
    assert np.all(np.isfinite(r.u))
    # the static deflection of the mean mesh: F0 = Fm / (km l)
    assert d.F0 == pytest.approx(100.0 / pair.g1.base_radius / (stiffness.mean * 1e-6))
    with pytest.raises(gm.GearParameterError, match="Omega"):
        gm.GearPairParams.from_geometry(pair, 100.0, 0.05)


def test_from_geometry_error_from_tip_relief():
    rel = (10e-6, 4e-3)
    g1 = G.SpurGear(teeth=25, module=4e-3, face_width=0.02, tip_relief=rel, bore_diameter=0.04)
    g2 = G.SpurGear(teeth=40, module=4e-3, face_width=0.02, tip_relief=rel, bore_diameter=0.06)
    pair = G.GearPairGeometry(g1, g2)
    p = gm.GearPairParams.from_geometry(pair, 150.0, 0.05, input_speed_rpm=1000.0)
    assert p.error  # relief makes an error the models see
    te = pair.transmission_error(150.0)
    mean, h = te.model_error_series(10)
    assert p.error_mean == pytest.approx(mean) and p.error == h
    assert p.input_speed == pytest.approx(1000 * 2 * math.pi / 60)


# -- gearbox configuration and command line ---------------------------------------------------
def _gearbox_dict():
    import tomllib
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "examples" / "gearbox_two_shafts.toml"
    return tomllib.loads(path.read_text())


def test_gearbox_mesh_stiffness_from_geometry():
    from gearmbs.gearbox import GearboxConfig, mesh_pair_geometry

    d = _gearbox_dict()
    d["meshes"][0].update(stiffness="potential-energy", stiffness_harmonics=6, error="geometry")
    cfg = GearboxConfig.from_dict(d)
    mesh = cfg.meshes[0]
    pair = mesh_pair_geometry(cfg, mesh)
    # the bore defaults to the carrying shaft's diameter; the load is the input torque
    assert pair.g1.bore_diameter == 0.040 and pair.g2.bore_diameter == 0.050
    ms = pair.mesh_stiffness(torque=cfg.input_torque, harmonics=6)
    assert mesh.stiffness == pytest.approx(ms.mean) and mesh.stiffness_harmonics == ms.harmonics
    assert mesh.error == () and mesh.error_mean == 0.0  # unmodified profiles: no error
    d["meshes"][0]["stiffness"] = "iso6336"
    iso = GearboxConfig.from_dict(d).meshes[0]
    assert iso.stiffness == pytest.approx(pair.mesh_stiffness("iso6336", torque=100.0).mean)
    d["meshes"][0]["stiffness"] = "potential_energy"
    with pytest.raises(gm.GearParameterError, match="potential-energy"):
        GearboxConfig.from_dict(d)
    d["meshes"][0]["stiffness"] = "iso6336"
    del d["gears"][0]["face_width"]
    with pytest.raises(gm.GearParameterError, match=r"gears\[pinion\].face_width"):
        GearboxConfig.from_dict(d)


def test_cli_mesh_stiffness(tmp_path, capsys):
    import json
    from pathlib import Path

    from gearmbs.cli import main

    cfg = Path(__file__).resolve().parents[1] / "examples" / "gear_pair.toml"
    assert main(["mesh-stiffness", str(cfg), "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "mesh_stiffness.json").read_text())
    assert set(summary["stiffness"]) == {"potential-energy", "iso6336"}
    for f in ("mesh_stiffness.png", "transmission_error.png", "transmission_error.csv",
              "mesh_stiffness_potential-energy.csv"):  # fmt: skip
        assert (tmp_path / f).stat().st_size > 0
    data = np.loadtxt(tmp_path / "mesh_stiffness_potential-energy.csv", delimiter=",", skiprows=2)
    assert data.shape[1] == 3 and np.mean(data[:, 1]) == pytest.approx(
        summary["stiffness"]["potential-energy"]["mean"], rel=1e-9)  # fmt: skip
    bad = tmp_path / "bad.toml"
    bad.write_text("[gear1]\nteeth = 25\nmodule = 4e-3\nface_widht = 0.02\n[gear2]\nteeth = 40\n")
    assert main(["mesh-stiffness", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "face_width" in capsys.readouterr().err


def test_against_another_codes_published_stiffness():
    """ROSS's GearElementTVMS docstring: 62/62 teeth, m 2 mm, b 20 mm, bore 35 mm, steel
    (E 211 GPa, G 81.2 GPa): largest mesh stiffness 4.2979e8 N/m. Both model the fillet as
    the rack's trochoid with Sainsot's foundation; ROSS takes the root angle from a rack
    formula and measures the foundation lever to the contact point, here it is the
    fillet's angle on the root circle and Sainsot's lever to the centreline (measured +4.4 %).
    The straight root extension is softer (-5.6 %)."""
    E, Gs = 211e9, 81.2e9
    g = G.SpurGear(teeth=62, module=2e-3, face_width=0.02, bore_diameter=0.035, E=E,
                   poisson=E / (2 * Gs) - 1)  # fmt: skip
    pair = G.GearPairGeometry(g, g)
    assert pair.mesh_stiffness(samples=512).max == pytest.approx(4.2979e8, rel=0.06)
    assert pair.mesh_stiffness(samples=512, root="straight").max == pytest.approx(4.2979e8, rel=0.08)


def test_the_fillet_is_the_trochoid_that_joins_root_circle_and_involute():
    """Independent geometry: the fillet starts on the root circle and ends on the involute
    (same radius and polar angle), for plain and shifted gears."""
    for z, x in ((25, 0.0), (40, 0.3), (62, 0.0), (20, 0.2)):
        g = G.SpurGear(teeth=z, module=4e-3, face_width=0.02, profile_shift=x)
        h, y = g.fillet(math.pi / 2)
        assert math.hypot(h, y) == pytest.approx(g.root_radius, rel=1e-13)
        h, y = g.fillet(g.alpha)
        r = math.hypot(h, y)
        assert r == pytest.approx(g.form_radius, rel=1e-12)
        assert math.atan2(h, y) == pytest.approx(float(g.half_angle_at(r)), rel=1e-10)
    # the three root models: the fillet widens toward the root, so it is the stiffest
    g1 = G.SpurGear(teeth=25, module=4e-3, face_width=0.02, bore_diameter=0.04)
    g2 = G.SpurGear(teeth=40, module=4e-3, face_width=0.02, bore_diameter=0.06)
    p = G.GearPairGeometry(g1, g2)
    k = {r: p.mesh_stiffness(root=r).mean for r in G.ROOTS}
    assert k["trochoid"] > k["base-circle"] > k["straight"]
    with pytest.raises(gm.GearParameterError, match="root"):
        p.mesh_stiffness(root="fillet")


def test_geometry_parameters_run_in_the_exudyn_pair_like_the_sdof_solver():
    """Ten stiffness harmonics and a relief error from geometry, through the symbolic connector."""
    from gearmbs.mbs import GearPairModel

    rel = (10e-6, 4e-3)
    g1 = G.SpurGear(teeth=25, module=4e-3, face_width=0.02, tip_relief=rel, bore_diameter=0.04)
    g2 = G.SpurGear(teeth=40, module=4e-3, face_width=0.02, tip_relief=rel, bore_diameter=0.06)
    ph = gm.GearPairParams.from_geometry(G.GearPairGeometry(g1, g2), 150.0, 0.05, Omega=0.7, b=5e-6)
    assert len(ph.stiffness) == 10 and ph.error
    m = GearPairModel(ph, user_function="symbolic").simulate(periods=4, transient=10, steps_per_period=256)
    s = gm.simulate(ph.dimensionless(), 4, 10, 256)
    assert np.max(np.abs(m.u - s.u)) < 1e-6 * np.ptp(s.u)


def test_vectorised_tooth_compliance_equals_one_load_at_a_time(pair):
    s = np.linspace(0.0, pair.path_of_contact, 9)
    many = pair.pair_compliance(s)
    for i, si in enumerate(s):
        one = pair.pair_compliance(float(si))
        for k in one:
            assert np.ravel(np.broadcast_to(many[k], s.shape))[i] == pytest.approx(one[k], rel=1e-13)


# -- issue 18, geometry ---------------------------------------------------------------------
def test_tip_relief_without_torque_is_the_zero_load_limit():
    """No torque must give the limit of a vanishing torque: at each instant the pairs
    with the smallest relief gap touch (before: k = 0 wherever every pair was relieved)."""
    rel = G.TipRelief(10e-6, 3e-3)
    p = G.GearPairGeometry(G.SpurGear(20, 3e-3, face_width=0.03, tip_relief=rel, bore_diameter=0.035),
                           G.SpurGear(60, 3e-3, face_width=0.03, tip_relief=rel, bore_diameter=0.035))  # fmt: skip
    none, tiny = p.mesh_stiffness(samples=64), p.mesh_stiffness(samples=64, torque=1e-6)
    # 1e-6 N m closes 1e-13 m of gap: no relief gap of this pair differs from the
    # smallest by so little except at exact ties, which both count
    assert np.allclose(none.k, tiny.k, rtol=1e-12)
    assert none.min > 0.5 * none.mean  # always one pair at least
    # by hand: the pairs whose relief gap is the smallest of those in contact
    angle, s, active = p._grid(64)
    gap = np.where(active, p.relief_gap(s), np.inf)
    for r in (0, 17, 40):
        first = [x for x, a, g in zip(s[r], active[r], gap[r]) if a and g == gap[r].min()]
        k = sum(1 / sum(p.pair_compliance(x).values()) for x in first)
        assert none.k[r] == pytest.approx(k, rel=1e-9)


def test_default_E_is_iso_steel_reference():
    """ISO's E/E_st is 1 for the default (steel) gears; the energy stiffness scales with E."""
    pair = G.GearPairGeometry(G.SpurGear(20, 3e-3, face_width=0.03, bore_diameter=0.035),
                              G.SpurGear(60, 3e-3, face_width=0.03, bore_diameter=0.035))  # fmt: skip
    det, _ = pair.iso6336()
    assert det["E_ratio"] == 1.0
    assert pair.g1.E == G.ISO_STEEL_E * 1e6
    stiffer = G.GearPairGeometry(*(dataclasses_replace(g, E=2.1e11) for g in (pair.g1, pair.g2)))
    ratio = stiffer.mesh_stiffness(samples=32).mean / pair.mesh_stiffness(samples=32).mean
    assert ratio == pytest.approx(2.1e11 / 206e9, rel=1e-12)  # every term is 1/E


def dataclasses_replace(obj, **kw):
    import dataclasses

    return dataclasses.replace(obj, **kw)


def test_bore_boundary_assumption_is_stated_and_extrapolation_warns():
    import warnings

    inside = G.GearPairGeometry(G.SpurGear(20, 3e-3, face_width=0.03, bore_diameter=0.035),
                                G.SpurGear(60, 3e-3, face_width=0.03, bore_diameter=0.035))  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # r_f / r_int = 1.5 and 4.9: inside the fit, no warning
        ms = inside.mesh_stiffness(samples=16)
    assert any("clamped at its bore on a rigid shaft" in n for n in ms.notes)
    small = G.GearPairGeometry(G.SpurGear(20, 3e-3, face_width=0.03, bore_diameter=0.005),
                               G.SpurGear(60, 3e-3, face_width=0.03, bore_diameter=0.005))  # fmt: skip
    with pytest.warns(gm.GearUnitWarning) as rec:
        ms = small.mesh_stiffness(samples=16)
    msgs = [str(w.message) for w in rec]
    for z, hf in ((20, "10.5"), (60, "34.5")):  # r_f / 2.5 mm for both gears
        assert any(f"z = {z} gear: h_f = r_f/r_int = {hf} " in m and "extrapolation" in m for m in msgs)
    assert any("extrapolation" in n for n in ms.notes)


def test_solid_blank_is_clamped_on_the_default_shaft_seat():
    """A solid blank (no bore) has no rim to clamp: it is the gear on a shaft seat of half
    its root diameter, stated in the notes; before, the fit was extrapolated to h_f = 7."""
    solid = G.GearPairGeometry(G.SpurGear(20, 3e-3, face_width=0.03), G.SpurGear(60, 3e-3, face_width=0.03))
    seat = G.GearPairGeometry(*(G.SpurGear(z, 3e-3, face_width=0.03, bore_diameter=G.DEFAULT_SEAT_RATIO
                                           * 2 * G.SpurGear(z, 3e-3, face_width=0.03).root_radius)
                                for z in (20, 60)))  # fmt: skip
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # h_f = 2: inside Sainsot's fit
        ms = solid.mesh_stiffness(samples=32)
    assert np.array_equal(ms.k, seat.mesh_stiffness(samples=32).k)
    assert any("solid blank, clamped on an assumed shaft seat" in n for n in ms.notes)
    assert solid.g1.mass == pytest.approx(7850 * math.pi * 0.03**2 * 0.03)  # the blank stays solid
    iso = solid.mesh_stiffness("iso6336", samples=32)
    assert 0.8 < ms.mean / iso.mean < 1.3  # ISO's c' is for solid discs


def test_thin_rim_on_a_web_softens_the_mesh():
    """ISO's C_R on the solid-disc stiffness, in both methods; thinner rim, softer mesh;
    clamped with a warning outside ISO's fit."""
    b, m = 0.03, 3e-3

    def pair(rim, web=0.01):
        return G.GearPairGeometry(G.SpurGear(20, m, face_width=b, bore_diameter=0.035),
                                  G.SpurGear(60, m, face_width=b, bore_diameter=0.035,
                                             rim_thickness=rim, web_thickness=web))  # fmt: skip

    solid = G.GearPairGeometry(G.SpurGear(20, m, face_width=b, bore_diameter=0.035),
                               G.SpurGear(60, m, face_width=b, bore_diameter=0.035))  # fmt: skip
    k0 = solid.mesh_stiffness(samples=32).mean
    ks = []
    for rim in (12e-3, 6e-3, 3e-3):
        p = pair(rim)
        CR = 1 + math.log(0.01 / b) / (5 * math.exp(rim / m / 5))  # ISO 6336-1, by hand
        assert p.iso6336()[0]["C_R"] == pytest.approx(CR, rel=1e-12)
        ks.append(p.mesh_stiffness(samples=32).mean)
        assert ks[-1] == pytest.approx(CR * k0, rel=1e-12)
    assert ks[0] > ks[1] > ks[2]
    with pytest.warns(gm.GearUnitWarning, match="C_R.*extrapolation"):
        assert pair(1.5e-3).iso6336()[0]["C_R"] == pytest.approx(pair(3e-3).iso6336()[0]["C_R"], rel=1e-12)
    with pytest.raises(gm.GearParameterError, match="web_thickness"):
        G.SpurGear(60, m, face_width=b, rim_thickness=5e-3)
