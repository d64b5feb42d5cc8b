"""Helical gears in gearboxes (issue 16, step 5): the description keys, the 3-D mesh and
its face-width slices in the linear assembly, statics and modes.

The statics are checked against rigid-body equilibrium written out here (each shaft a
free body under the mesh force at the pitch point and its bearing reactions), the modes of
a lumped pair against :class:`gearmbs.gearbox.helical.LumpedHelicalPair`, the zero-helix
limit against today's spur path."""

import math
import warnings

import numpy as np
import pytest

from gearmbs.errors import GearParameterError, GearUnitWarning
from gearmbs.gearbox import GearboxConfig
from gearmbs.gearbox.assembly import AxialSupportWarning, assemble, modes
from gearmbs.gearbox.description import mesh_pair_geometry
from gearmbs.gearbox.helical import LumpedHelicalPair, slice_vectors
from gearmbs.geometry import GearPairGeometry, HelicalGear

Z1, Z2, MN, B = 23, 61, 3e-3, 0.04


def _reducer(beta=20.0, psi=30.0, torque=200.0, kzz=(2e8, 2e8), slices=None, speed=100.0,
             **mesh):  # fmt: skip
    """Two FE shafts (bearings at both ends, thrust at z = 0), one helical mesh."""
    if slices is not None:
        mesh["slices"] = slices
    gears = [dict(name="p", shaft="s1", position=0.1, teeth=Z1, normal_module=MN,
                  helix_angle=beta, mass=2.0, polar_inertia=3e-3, face_width=B),
             dict(name="w", shaft="s2", position=0.12, teeth=Z2, normal_module=MN,
                  helix_angle=-beta, mass=12.0, polar_inertia=0.08, face_width=B)]
    return GearboxConfig.from_dict(dict(
        shafts=[dict(name="s1", length=0.3, outer_diameter=0.04),
                dict(name="s2", length=0.28, outer_diameter=0.05)],
        gears=gears,
        bearings=[dict(name="a", shaft="s1", position=0.0, kxx=5e8, kyy=4e8, kzz=kzz[0]),
                  dict(name="b", shaft="s1", position=0.3, kxx=5e8, kyy=5e8),
                  dict(name="c", shaft="s2", position=0.0, kxx=6e8, kyy=5e8, kzz=kzz[1]),
                  dict(name="d", shaft="s2", position=0.28, kxx=5e8, kyy=7e8)],
        meshes=[dict(dict(name="m", driving="p", driven="w", stiffness=4e8, orientation=psi),
                     **mesh)],
        operation=dict(input_speed=speed, input_torque=torque)))  # fmt: skip


def _reactions(a, q):
    """{bearing: (Fx, Fy, Fz)} the bearings put on the shafts at the state q."""
    out = {}
    for b, i in a.bearings:
        u = q[6 * i:6 * i + 3]
        out[b.name] = -np.array([b.kxx * u[0] + b.kxy * u[1], b.kyx * u[0] + b.kyy * u[1],
                                 b.kzz * u[2]])  # fmt: skip
    return out


@pytest.mark.parametrize("beta,slices", [(20.0, 1), (-12.0, 1), (20.0, 7)])
def test_statics_axial_reactions_and_tilting_moments_balance(beta, slices):
    """Each shaft is a free body: the mesh force ``F (n_t + a e_z)`` at the pitch point
    (``F = T / rb1``, axial part ``F_t tan(beta)`` with ``F_t = T / r1`` at the reference
    circle), the input/load torque about z and the bearings. With two radial bearings and
    one thrust bearing per shaft the reactions follow from statics alone, whatever the
    shaft and bearing stiffnesses: the thrust bearing takes ``F_t tan(beta)``, and the
    tilting moment (axial force times pitch radius) shifts the radial reactions between
    the two bearings. With several slices the shafts' tilt shifts the load along the
    face, whose centre then carries the moment ``e_z x F n_t sum_j zeta_j w_j`` too
    (slice loads w_j at ``zeta_j`` from the mid-planes). Tolerance 1e-9 relative: one
    linear solve of a system whose stiffnesses span about 1e5."""
    T, psi = 200.0, math.radians(30.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", AxialSupportWarning)  # both shafts have thrust bearings
        cfg = _reducer(beta, psi=30.0, torque=T, slices=slices)
        a = assemble(cfg)
    q = a.static_state()
    R = _reactions(a, q)
    # independent load: transverse pressure angle, pitch radii, the drive line of action
    at = math.atan(math.tan(math.radians(20.0)) / math.cos(math.radians(beta)))
    r1 = Z1 * MN / math.cos(math.radians(beta)) / 2
    r2 = r1 * Z2 / Z1
    F = T / (r1 * math.cos(at))
    Fa = (T / r1) * math.tan(math.radians(abs(beta)))
    # thrust on gear 1 along +z for a right-hand driving gear turning +z (gearbox.helical)
    thrust1 = math.copysign(Fa, beta)
    assert R["a"][2] == pytest.approx(-thrust1, rel=1e-9)
    assert R["c"][2] == pytest.approx(-R["a"][2], rel=1e-9)  # action and reaction
    assert np.sum(a.slice_forces(q)) == pytest.approx(F, rel=1e-9)
    n_t = np.array([math.sin(at - psi), math.cos(at - psi), 0.0])
    e = np.array([math.cos(psi), math.sin(psi), 0.0])
    # the mesh force on gear 1 and on gear 2, each at its pitch point
    for shaft, (A, Bn), sign, rP, zg in (("s1", ("a", "b"), -1.0, r1 * e, 0.1),
                                         ("s2", ("c", "d"), 1.0, -r2 * e, 0.12)):  # fmt: skip
        P = sign * (F * n_t - np.array([0.0, 0.0, thrust1]))
        # about the gear centre: the tilting moment is axial force x radius, plus the
        # moment of the transverse load's shift along the face
        zeta = (np.arange(slices) + 0.5) * B / slices - B / 2
        M = np.cross(rP, P) + np.cross([0.0, 0.0, 1.0], sign * n_t) * (zeta @ a.slice_forces(q))
        L = cfg.shaft(shaft).length
        # moments about bearing A (z = 0) in x and y, forces in x and y
        RBx = -(zg * P[0] + M[1]) / L
        RBy = -(zg * P[1] - M[0]) / L
        scale = F
        assert R[Bn][0] == pytest.approx(RBx, abs=1e-9 * scale)
        assert R[Bn][1] == pytest.approx(RBy, abs=1e-9 * scale)
        assert R[A][0] == pytest.approx(-P[0] - RBx, abs=1e-9 * scale)
        assert R[A][1] == pytest.approx(-P[1] - RBy, abs=1e-9 * scale)
        # the tilting moment moves the reactions by far more than the tolerance
        assert math.hypot(M[0], M[1]) / L > 1e-2 * F


@pytest.mark.parametrize("slices,psi", [(1, 0.0), (6, 40.0)])
def test_lumped_helical_pair_modes_via_the_description(slices, psi):
    """Two helical gears carried by bearings with radial, axial (kzz) and tilt (ktilt)
    stiffness: the gearbox assembly's 11 modes (the free rotation taken out) equal
    :class:`LumpedHelicalPair`'s to 1e-9 (both are eigh of the same-sized problem)."""
    beta, km = 18.0, 5e8
    kr, kz, kt = 3e8, 1.5e8, 2e6
    masses = ((1.8, 2.0e-3, 3.1e-3), (9.5, 4.0e-2, 7.5e-2))
    cfg = GearboxConfig.from_dict(dict(
        gears=[dict(name="p", teeth=Z1, normal_module=MN, helix_angle=beta, mass=masses[0][0],
                    diametral_inertia=masses[0][1], polar_inertia=masses[0][2], face_width=B),
               dict(name="w", teeth=Z2, normal_module=MN, helix_angle=-beta, mass=masses[1][0],
                    diametral_inertia=masses[1][1], polar_inertia=masses[1][2], face_width=B)],
        bearings=[dict(name=f"b{g}", gear=g, kxx=kr, kyy=kr, kzz=kz, ktilt=kt) for g in "pw"],
        meshes=[dict(name="m", driving="p", driven="w", stiffness=km, orientation=psi,
                     slices=slices)],
        operation=dict(input_speed=100.0)))  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("error", AxialSupportWarning)
        a = assemble(cfg)
    got = modes(a).frequency_hz
    pair = GearPairGeometry(HelicalGear(Z1, MN, 20.0, beta, B), HelicalGear(Z2, MN, 20.0, -beta, B))
    lp = LumpedHelicalPair(pair, dict(radial=kr, axial=kz, tilt=kt), mesh_stiffness=km,
                           slices=slices, centre_angle=math.radians(psi), masses=masses)  # fmt: skip
    want = lp.modes()[0][1:]  # the free rotation first
    assert lp.modes()[0][0] < 1e-6 * want[0]
    assert len(got) == 11
    np.testing.assert_allclose(got, want, rtol=1e-9)


def test_zero_helix_one_slice_is_todays_spur_mesh():
    """The 3-D path (:func:`slice_vectors` on the pair geometry) at zero helix and one
    slice gives the spur mesh lines of :meth:`GearboxConfig.mesh_lines` to round-off
    (1e-15 m on entries of order 0.1 m), on both flanks and in both running senses; and a
    spur description with the new keys at their defaults assembles bit for bit as without."""
    base = dict(
        shafts=[dict(name="s1", length=0.3, outer_diameter=0.04),
                dict(name="s2", length=0.3, outer_diameter=0.05),
                dict(name="s3", length=0.3, outer_diameter=0.05)],
        gears=[dict(name="p", shaft="s1", position=0.1, teeth=Z1, module=MN, mass=2.0,
                    polar_inertia=3e-3, face_width=B),
               dict(name="w", shaft="s2", position=0.1, teeth=Z2, module=MN, mass=12.0,
                    polar_inertia=0.08, face_width=B),
               dict(name="x", shaft="s3", position=0.1, teeth=31, module=MN, mass=4.0,
                    polar_inertia=0.01, face_width=B)],
        bearings=[dict(name=f"{s}{e}", shaft=s, position=0.3 * e, kxx=5e8, kyy=5e8)
                  for s in ("s1", "s2", "s3") for e in (0, 1)],
        meshes=[dict(name="m1", driving="p", driven="w", stiffness=4e8, orientation=25.0),
                dict(name="m2", driving="w", driven="x", stiffness=4e8, orientation=-70.0)],
        operation=dict(input_speed=100.0, input_torque=100.0))  # fmt: skip
    cfg = GearboxConfig.from_dict(base)
    for m in cfg.meshes:
        v, vc, s = cfg.mesh_lines(m)
        pair = mesh_pair_geometry(cfg, m)
        psi = math.radians(m.orientation)
        np.testing.assert_allclose(slice_vectors(pair, 1, psi, sense=s)[0], v, rtol=0, atol=1e-15)
        np.testing.assert_allclose(slice_vectors(pair, 1, psi, sense=-s)[0], vc, rtol=0,
                                   atol=1e-15)  # fmt: skip
    assert [cfg.sense(cfg.rotor(m.driving)) for m in cfg.meshes] == [1, -1]
    keyed = dict(base)
    keyed["gears"] = [dict(g, helix_angle=0.0) for g in base["gears"]]
    keyed["meshes"] = [dict(m, slices=1, lead_crowning=0.0, misalignment=0.0)
                       for m in base["meshes"]]  # fmt: skip
    keyed["bearings"] = [dict(b, ktilt=0.0) for b in base["bearings"]]
    a0, a1 = assemble(cfg), assemble(GearboxConfig.from_dict(keyed))
    assert np.array_equal(a0.K, a1.K) and np.array_equal(a0.C, a1.C)
    assert np.array_equal(a0.static_state(), a1.static_state())


def test_vanishing_helix_tends_to_the_spur_modes():
    """A helical reducer (one slice) against the same reducer cut straight. The helix
    couples the mesh to axial motion and, through the axial force at the pitch radius, to
    the shafts' bending at first order in tan(beta_b): the frequencies move linearly in
    beta (tenfold from 1e-7 to 1e-6 deg, to 1 %), and at beta = 1e-9 deg (a shift of about
    1e-12) they agree to 1e-11, which is where eigh's round-off on these ~120 modes sits
    (the linear growth shows the check can fail)."""
    f0 = modes(assemble(_reducer(0.0, slices=1))).frequency_hz

    def shift(beta):
        return np.max(np.abs(modes(assemble(_reducer(beta, slices=1))).frequency_hz / f0 - 1))

    assert shift(1e-9) < 1e-11
    assert shift(1e-6) / shift(1e-7) == pytest.approx(10.0, rel=1e-2)


def test_slices_share_the_load_by_the_lead_gap():
    """Gears held in tilt and axially (carried by radial bearings only): every slice
    deflects alike, so with all slices in contact slice j carries
    ``F / n - (k / n) (g_j - mean g)``; a misalignment gamma gives the linear gap
    ``gamma (z_j - b / 2)``. Checked to 1e-9 of the mean slice load."""
    n, gamma, km, T = 8, 2e-5, 5e8, 150.0
    cfg = GearboxConfig.from_dict(dict(
        gears=[dict(name="p", teeth=Z1, normal_module=MN, helix_angle=15.0, mass=2.0,
                    polar_inertia=3e-3, face_width=B),
               dict(name="w", teeth=Z2, normal_module=MN, helix_angle=-15.0, mass=12.0,
                    polar_inertia=0.08, face_width=B)],
        bearings=[dict(name=f"b{g}", gear=g, kxx=3e8, kyy=3e8) for g in "pw"],
        meshes=[dict(name="m", driving="p", driven="w", stiffness=km, slices=n,
                     misalignment=gamma)],
        operation=dict(input_speed=100.0, input_torque=T)))  # fmt: skip
    with pytest.warns(AxialSupportWarning, match="tilting moment"):
        a = assemble(cfg)
    q = a.static_state()
    w = a.slice_forces(q)
    F = T / cfg.gear("p").base_radius
    z = (np.arange(n) + 0.5) * B / n
    want = F / n - (km / n) * gamma * (z - B / 2)
    assert np.all(want > 0)  # every slice in contact: the linear model holds
    np.testing.assert_allclose(w, want, rtol=0, atol=1e-9 * F / n)


def test_helical_keys_and_bad_input_are_named():
    cfg = _reducer(20.0)
    p = cfg.gear("p")
    assert p.pitch_diameter == pytest.approx(Z1 * MN / math.cos(math.radians(20.0)), rel=1e-15)
    assert p.helical_normal_module == MN
    # default slices: the pair geometry's for helical, 1 for spur
    assert cfg.meshes[0].slices == mesh_pair_geometry(cfg, cfg.meshes[0]).default_slices() > 1
    assert _reducer(0.0).meshes[0].slices == 1
    # module as the transverse module gives the same gear
    mt = MN / math.cos(math.radians(20.0))
    c2 = _reducer(20.0).to_dict()
    c2["gears"][0].pop("normal_module")
    c2["gears"][0].pop("pitch_diameter")
    c2["gears"][0]["module"] = mt
    assert GearboxConfig.from_dict(c2).gear("p").base_radius == pytest.approx(p.base_radius,
                                                                               rel=1e-14)  # fmt: skip
    assert GearboxConfig.from_dict(cfg.to_dict()).meshes == cfg.meshes  # round trip
    bad = [
        (dict(beta_w=20.0), "gears[w].helix_angle", "opposite hand"),
        (dict(beta_w=-21.0), "gears[w].helix_angle", "-20"),
        (dict(slices=0), "meshes[m].slices", "integer >= 1"),
        (dict(slices=2.5), "meshes[m].slices", "integer >= 1"),
        (dict(lead_crowning=2.3 * MN), "meshes[m].lead_crowning", "tooth height"),
        (dict(lead_crowning=-1e-6), "meshes[m].lead_crowning", ">= 0"),
        (dict(misalignment=float("nan")), "meshes[m].misalignment", "finite"),
        (dict(beta=80.0), "gears[p].helix_angle", "75"),
        (dict(module=True), "gears[p].module", "normal_module"),
        (dict(mn_w=3.1e-3), "gears[w].normal_module", "normal module of 'p'"),
    ]
    for change, key, text in bad:
        d = _reducer(20.0).to_dict()
        for gg in d["gears"]:
            gg.pop("pitch_diameter")
        for k, v in change.items():
            if k == "beta_w":
                d["gears"][1]["helix_angle"] = v
            elif k == "beta":
                d["gears"][0]["helix_angle"] = v
                d["gears"][1]["helix_angle"] = -v
            elif k == "module":
                d["gears"][0]["module"] = MN
            elif k == "mn_w":
                d["gears"][1]["normal_module"] = v
            else:
                d["meshes"][0][k] = v
        with pytest.raises(GearParameterError, match=text) as err:
            GearboxConfig.from_dict(d)
        assert str(err.value).count("\n") == 0 and key in str(err.value), (key, str(err.value))
    d = _reducer(20.0).to_dict()
    for i, gg in enumerate(d["gears"]):
        gg.pop("pitch_diameter")
        gg["helix_angle"] = 50.0 * (1 - 2 * i)
    with pytest.warns(GearUnitWarning, match="helix_angle"):
        GearboxConfig.from_dict(d)


def test_unsupported_axial_force_warns_and_one_contact_models_refuse_slices():
    """A shaft without a thrust bearing holds its uz: the axial mesh force goes into the
    hold unreported, so the assembly warns, naming the shaft; a spur mesh does not warn.
    The models that evaluate one contact per mesh (the gearbox system of the periodic
    analyses, the harmonic balance, the energy balance) refuse several slices by key."""
    with pytest.warns(AxialSupportWarning, match="'s2'"):
        assemble(_reducer(20.0, kzz=(2e8, 0.0), slices=1))
    with warnings.catch_warnings():
        warnings.simplefilter("error", AxialSupportWarning)
        assemble(_reducer(0.0, kzz=(0.0, 0.0)))
    from gearmbs.gearbox import GearboxSystem

    with pytest.raises(GearParameterError, match=r"meshes\[m\]\.slices"):
        GearboxSystem(_reducer(20.0, slices=4))


@pytest.mark.parametrize("gamma,partial", [(1e-5, False), (2e-3, True)])
def test_contact_statics_against_the_linear_gap_closed_form(gamma, partial):
    """Gears held in tilt (every slice deflects alike) under a misalignment gamma: a
    uniform elastic foundation ``k / b`` per unit width with the linear gap ``gamma z``.
    Full contact (``gamma k b < 2 F``): load per width ``F / b - (k / b) gamma (z - b/2)``;
    partial contact: the triangle ``(k / b) gamma (c - z)`` over ``c = sqrt(2 F b /
    (k gamma))``. The slices sample the line load at their centres, exactly in full
    contact (1e-9) and to the slice width in the contact length (partial). The
    active-set result equals the face-load function of the geometry family to 1e-9."""
    from gearmbs.geometry.load_distribution import face_load

    n, km, T = 200, 5e8, 150.0
    cfg = GearboxConfig.from_dict(dict(
        gears=[dict(name="p", teeth=Z1, normal_module=MN, helix_angle=15.0, mass=2.0,
                    polar_inertia=3e-3, face_width=B),
               dict(name="w", teeth=Z2, normal_module=MN, helix_angle=-15.0, mass=12.0,
                    polar_inertia=0.08, face_width=B)],
        bearings=[dict(name=f"b{g}", gear=g, kxx=3e8, kyy=3e8) for g in "pw"],
        meshes=[dict(name="m", driving="p", driven="w", stiffness=km, slices=n,
                     misalignment=gamma)],
        operation=dict(input_speed=100.0, input_torque=T)))  # fmt: skip
    with pytest.warns(AxialSupportWarning):
        a = assemble(cfg)
    _, fl = a.contact_static_state()
    fl = fl["m"]
    F = T / cfg.gear("p").base_radius
    assert fl.force == pytest.approx(F, rel=1e-12)
    ref = face_load(km, F, B, slices=n, misalignment=gamma)
    np.testing.assert_allclose(fl.load, ref.load, rtol=0, atol=1e-9 * F / n)
    z, k1 = fl.z, km / B
    assert (gamma * km * B >= 2 * F) == partial
    if not partial:
        want = F / B - k1 * gamma * (z - B / 2)
        np.testing.assert_allclose(fl.line_load, want, rtol=0, atol=1e-9 * F / B)
        assert fl.contact_width == pytest.approx(B)
    else:
        c = math.sqrt(2 * F * B / (km * gamma))
        assert abs(fl.contact_width - c) <= B / n
        inside = z < c - B / n
        np.testing.assert_allclose(fl.line_load[inside], (k1 * gamma * (c - z))[inside], rtol=0,
                                   atol=2 * k1 * gamma * B / n)  # fmt: skip
        assert fl.face_load_factor == pytest.approx(k1 * gamma * c / (F / B), rel=2 / (n * c / B))


def test_helical_reducer_exudyn_equals_standalone_with_tooth_separation():
    """A helical mesh (one slice, the 3-D line of action) between FE shafts, driven hard
    enough by its transmission error that the teeth separate and hit their back flanks
    (the one-line mesh force changes sign): exudyn and the standalone solver at equal
    RK4 steps agree to 1e-6 of the DTE range (as the spur gearboxes), the axial motion
    is excited (thrust bearings deflect), and the energy balance closes as for spur
    gearboxes (3e-4, Simpson quadrature of kinked contact histories)."""
    import gearmbs as gm
    from gearmbs.gearbox.solver import simulate_lateral

    cfg = _reducer(20.0, slices=1, speed=400.0, backlash=5e-6, error=[(4e-5, 0.0)],
                   damping_ratio=0.03, stiffness_harmonics=[(8e7, 0.0)], flanks="single")  # fmt: skip
    s = simulate_lateral(cfg, periods=4, transient=2, steps_per_period=256)
    assert s.mesh_force.min() < 0 < s.mesh_force.max()  # through the backlash to the back flank
    e = gm.mbs.GearboxModel(cfg).simulate(periods=4, transient=2, steps_per_period=256)
    assert np.max(np.abs(e.delta - s.delta)) < 1e-6 * np.ptp(s.delta)
    a = s.assembly
    thrust = [i for b, i in a.bearings if b.kzz > 0]
    uz = s.coordinates[:, [6 * i + 2 for i in thrust]]
    assert np.all(np.ptp(uz, axis=0) > 1e-3 * np.ptp(s.delta))
    np.testing.assert_allclose(e.coordinates[:, [6 * i + 2 for i in thrust]], uz, rtol=0,
                               atol=1e-6 * np.ptp(uz))  # fmt: skip
    eb = gm.analysis.gearbox_energy_balance(simulate_lateral(cfg, 10, transient=20, steps_per_period=256))
    assert eb.relative_residual < 3e-4
    assert eb.dissipated > 0 and eb.excitation_work > 0


@pytest.mark.parametrize("flanks", ["single", "two"])
def test_reversed_load_puts_the_lead_gap_on_the_loaded_flank(flanks):
    """A negative input torque loads the coast flanks: the one-line model (along its
    coast line) and the two-flank model give the same slice loads, the closed form of
    :func:`test_slices_share_the_load_by_the_lead_gap` with the sign of the reversed
    force, linear and through the contact statics alike (1e-9)."""
    n, gamma, km, T = 8, 2e-5, 5e8, -150.0
    cfg = GearboxConfig.from_dict(dict(
        gears=[dict(name="p", teeth=Z1, normal_module=MN, helix_angle=15.0, mass=2.0,
                    polar_inertia=3e-3, face_width=B),
               dict(name="w", teeth=Z2, normal_module=MN, helix_angle=-15.0, mass=12.0,
                    polar_inertia=0.08, face_width=B)],
        bearings=[dict(name=f"b{g}", gear=g, kxx=3e8, kyy=3e8) for g in "pw"],
        meshes=[dict(name="m", driving="p", driven="w", stiffness=km, slices=n,
                     misalignment=gamma, flanks=flanks, backlash=1e-6)],
        operation=dict(input_speed=100.0, input_torque=T)))  # fmt: skip
    with pytest.warns(AxialSupportWarning):
        a = assemble(cfg)
    assert a.meshes[0].loaded == "coast"
    F = abs(T) / cfg.gear("p").base_radius
    z = (np.arange(n) + 0.5) * B / n
    want = F / n - (km / n) * gamma * (z - B / 2)
    w = a.slice_forces(a.static_state())
    np.testing.assert_allclose(w, -want, rtol=0, atol=1e-9 * F / n)
    _, fl = a.contact_static_state()
    np.testing.assert_allclose(fl["m"].load, want, rtol=0, atol=1e-9 * F / n)


def test_error_from_geometry_takes_the_slices_and_the_lead_gaps():
    """``error = "geometry"`` on a helical mesh: the loaded static TE of the pair with the
    mesh's slices and lead crowning (:meth:`GearPairGeometry.transmission_error`). Without
    crowning an unmodified pair's error beyond the mesh spring ``F / k`` is zero (1e-12 m);
    crowning C_beta narrows the contact, and its mean error is the geometry family's."""
    kw = dict(stiffness="potential-energy", error="geometry", stiffness_harmonics=4)
    plain = _reducer(20.0, **kw).meshes[0]
    crowned_cfg = _reducer(20.0, lead_crowning=10e-6, **kw)
    crowned = crowned_cfg.meshes[0]
    assert abs(plain.error_mean) < 1e-12
    pair = mesh_pair_geometry(crowned_cfg, crowned)
    te = pair.transmission_error(200.0, slices=crowned.slices, lead_crowning=10e-6)
    mean, h = te.model_error_series(4)
    assert crowned.error_mean == pytest.approx(mean, rel=1e-12) and mean > 1e-7
    assert crowned.error == h


def test_exudyn_modes_of_helical_meshes_equal_the_assembly():
    """The exudyn model's linear modes (its own builders: 3-D mesh matrices over both gear
    nodes, bearings with kzz and ktilt, held coordinates as constraints) against the
    numpy assembly, one slice: on FE shafts, and for gears carried by their bearings (all
    six coordinates free) against :class:`LumpedHelicalPair` too. 1e-7 as for the spur
    gearboxes (exudyn's eigen solver on its own assembled matrices)."""
    import gearmbs as gm

    cfg = _reducer(20.0, slices=1)
    np.testing.assert_allclose(gm.mbs.GearboxModel(cfg, mesh="linear").modes().omega,
                               modes(assemble(cfg)).omega, rtol=1e-7)  # fmt: skip
    beta, km, masses = 18.0, 5e8, ((1.8, 2.0e-3, 3.1e-3), (9.5, 4.0e-2, 7.5e-2))
    lumped = GearboxConfig.from_dict(dict(
        gears=[dict(name="p", teeth=Z1, normal_module=MN, helix_angle=beta, mass=masses[0][0],
                    diametral_inertia=masses[0][1], polar_inertia=masses[0][2], face_width=B),
               dict(name="w", teeth=Z2, normal_module=MN, helix_angle=-beta, mass=masses[1][0],
                    diametral_inertia=masses[1][1], polar_inertia=masses[1][2], face_width=B)],
        bearings=[dict(name=f"b{g}", gear=g, kxx=3e8, kyy=3e8, kzz=1.5e8, ktilt=2e6) for g in "pw"],
        meshes=[dict(name="m", driving="p", driven="w", stiffness=km, slices=1)],
        operation=dict(input_speed=100.0)))  # fmt: skip
    got = gm.mbs.GearboxModel(lumped, mesh="linear").modes().frequency_hz
    pair = GearPairGeometry(HelicalGear(Z1, MN, 20.0, beta, B), HelicalGear(Z2, MN, 20.0, -beta, B))
    lp = LumpedHelicalPair(pair, dict(radial=3e8, axial=1.5e8, tilt=2e6), mesh_stiffness=km,
                           masses=masses)  # fmt: skip
    np.testing.assert_allclose(got, lp.modes()[0][1:], rtol=1e-7)


def _held_pair(beta, slices, **mesh):
    """Two gears on radial bearings only (z and tilts held): every slice deflects alike."""
    return GearboxConfig.from_dict(dict(
        gears=[dict(name="p", teeth=Z1, normal_module=MN, helix_angle=beta, mass=2.0,
                    polar_inertia=3e-3, face_width=B),
               dict(name="w", teeth=Z2, normal_module=MN, helix_angle=-beta, mass=12.0,
                    polar_inertia=0.08, face_width=B)],
        bearings=[dict(name=f"b{g}", gear=g, kxx=3e8, kyy=2e8) for g in "pw"],
        meshes=[dict(dict(name="m", driving="p", driven="w", stiffness=4e8, slices=slices,
                          backlash=5e-6, error=[(4e-5, 0.0)], damping_ratio=0.03,
                          flanks="single"), **mesh)],
        operation=dict(input_speed=400.0, input_torque=200.0)))  # fmt: skip


def test_sliced_meshes_in_the_standalone_solver_equal_one_contact_when_slices_deflect_alike():
    """Held tilts make every slice's deflection the mesh's, so with no lead gaps the
    slices sum to one contact of stiffness ``sum_j k_j(phi)``, through the separation
    (the dead zone is the same for all). Spur: k_j = k / n, the one-slice mesh itself.
    Helical: slice j's k is the section's shifted by ``Delta_j = 2 pi zeta_j tan(beta_b) /
    p_bt`` (ISO 21771 quantities written out here), so the sum has the harmonics
    ``a_h (1/n) sum_j cos(h Delta_j)`` (symmetric slices). Mesh deflections agree to 1e-9
    of their range (round-off over a few thousand RK4 steps)."""
    from gearmbs.gearbox.solver import simulate_lateral

    kh = ((8e7, 0.3), (3e7, -1.0), (1e7, 2.0))
    run = dict(periods=3, transient=2, steps_per_period=256)
    one = simulate_lateral(_held_pair(0.0, 1, stiffness_harmonics=kh), **run)
    four = simulate_lateral(_held_pair(0.0, 4, stiffness_harmonics=kh), **run)
    assert one.mesh_force.min() < 0  # back-flank contact: the teeth separated
    assert np.max(np.abs(four.delta - one.delta)) < 1e-9 * np.ptp(one.delta)
    np.testing.assert_allclose(four.face_load(), np.repeat(one.mesh_force[:, None] / 4, 4, 1),
                               rtol=0, atol=1e-9 * np.ptp(one.mesh_force))  # fmt: skip
    beta, n = 17.0, 6
    at = math.atan(math.tan(math.radians(20.0)) / math.cos(math.radians(beta)))
    tan_bb = math.tan(math.radians(beta)) * math.cos(at)
    pbt = math.pi * MN / math.cos(math.radians(beta)) * math.cos(at)
    zeta = (np.arange(n) + 0.5) * B / n - B / 2
    filt = [np.mean(np.cos(h * 2 * math.pi * zeta * tan_bb / pbt)) for h in (1, 2, 3)]
    assert min(filt) < 0.9  # the stagger does filter these harmonics
    eff = tuple((a * abs(f), ph + (math.pi if f < 0 else 0.0)) for (a, ph), f in zip(kh, filt))
    with pytest.warns(AxialSupportWarning):
        sliced = simulate_lateral(_held_pair(beta, n, stiffness_harmonics=kh), **run)
        lumped = simulate_lateral(_held_pair(beta, 1, stiffness_harmonics=eff), **run)
    assert np.max(np.abs(sliced.delta - lumped.delta)) < 1e-9 * np.ptp(lumped.delta)


@pytest.mark.parametrize("flanks", ["single", "two"])
def test_sliced_helical_reducer_exudyn_equals_standalone(flanks):
    """Four slices with a misalignment (lead gaps) between FE shafts whose own tilt
    changes every slice's deflection, driven into tooth separation: exudyn (its Python
    mesh summing the slices) and the standalone kernel at equal steps agree to 1e-6 of
    the DTE range, the compiled mesh force equals the result's Python evaluation (1e-9),
    the face load sums to the mesh force, exudyn's linear slices give the assembly's
    modes (1e-7), and the energy balance closes as for one contact (3e-4)."""
    import gearmbs as gm
    from gearmbs.gearbox.solver import simulate_lateral_batch

    cfg = _reducer(20.0, slices=4, speed=400.0, backlash=5e-6, error=[(4e-5, 0.0)],
                   misalignment=3e-4, damping_ratio=0.03, flanks=flanks,
                   stiffness_harmonics=[(8e7, 0.0), (2e7, 0.5)])  # fmt: skip
    b = simulate_lateral_batch(cfg, None, periods=4, transient=2, steps_per_period=256, record="state")
    s = b.result(0)
    assert s.mesh_force.min() < 0.2 * s.mesh_force.max()
    np.testing.assert_allclose(b.mesh_force[0, 0], s.mesh_force, rtol=0,
                               atol=1e-9 * np.ptp(s.mesh_force))  # fmt: skip
    fl = s.face_load("m")
    assert fl.shape == (len(s.t), 4)
    np.testing.assert_allclose(fl.sum(axis=1), s.mesh_force, rtol=0, atol=1e-9 * np.ptp(fl))
    np.testing.assert_allclose(fl, b.contact_force[0].T, rtol=0, atol=1e-9 * np.ptp(fl))
    e = gm.mbs.GearboxModel(cfg).simulate(periods=4, transient=2, steps_per_period=256)
    assert np.max(np.abs(e.delta - s.delta)) < 1e-6 * np.ptp(s.delta)
    assert np.max(np.abs(e.face_load() - fl)) < 1e-6 * np.ptp(fl)
    np.testing.assert_allclose(gm.mbs.GearboxModel(cfg, mesh="linear").modes().omega,
                               modes(assemble(cfg)).omega, rtol=1e-7)  # fmt: skip
    if flanks == "single":  # the energy balance closes over the slices as over one contact
        eb = gm.analysis.gearbox_energy_balance(simulate_lateral_batch(cfg, None, periods=10, transient=20, steps_per_period=256,
                                                                       record="state").result(0))  # fmt: skip
        assert eb.relative_residual < 3e-4
        assert eb.dissipated > 0 and eb.excitation_work > 0


def test_slice_phase_shifts_follow_the_contact_stagger():
    """Slice j touches at the roll positions the mid-face meets ``Delta_j / z1`` of gear-1
    rotation later (:meth:`GearPairGeometry.slice_positions`), for both hands."""
    from gearmbs.gearbox.helical import slice_phase_shifts

    for beta in (15.0, -15.0):
        pair = GearPairGeometry(HelicalGear(Z1, MN, 20.0, beta, B),
                                HelicalGear(Z2, MN, 20.0, -beta, B))  # fmt: skip
        n = 5
        shift = slice_phase_shifts(pair, n)
        assert abs(shift[0]) > 0.1
        angle = np.linspace(0.0, pair.mesh_angle, 7, endpoint=False)
        s_n, on_n = pair.slice_positions(angle, n)
        for j in range(n):
            ref, on = pair.slice_positions(angle + shift[j] / Z1, 1)  # the mid-face slice
            a = np.sort(np.where(on_n[:, j], s_n[:, j], np.inf), axis=1)
            r = np.sort(np.where(on[:, 0], ref[:, 0], np.inf), axis=1)
            fin = np.isfinite(a) & np.isfinite(r)
            np.testing.assert_allclose(a[fin], r[fin], rtol=0, atol=1e-12)


def test_stiffness_from_geometry_of_a_sliced_mesh_is_the_section_the_slices_stagger():
    """``stiffness = "potential-energy"`` on a mesh of n slices stores the transverse
    section's stiffness; the slices' contacts, each shifted by its stagger, sum to the
    geometry family's sliced potential-energy stiffness of the whole face: mean to 1e-3,
    each of the first harmonics to 1 % of the section's (two discretisations of the same
    face: the per-slice Chebyshev interpolant against direct evaluation, 256 samples)."""
    from gearmbs.gearbox.assembly import mesh_contacts

    cfg = _reducer(20.0, stiffness="potential-energy", stiffness_harmonics=4)
    m = cfg.meshes[0]
    pair = mesh_pair_geometry(cfg, m)
    whole = pair.mesh_stiffness(harmonics=4, slices=m.slices)
    with warnings.catch_warnings():
        warnings.simplefilter("error", AxialSupportWarning)
        contacts = mesh_contacts(assemble(cfg))
    assert len(contacts) == m.slices == pair.default_slices()
    assert sum(c.km for c in contacts) == pytest.approx(whole.mean, rel=1e-3)
    total = np.zeros(4, complex)
    for c in contacts:
        total += [a * np.exp(1j * ph) for a, ph in c.stiffness_harmonics]
    want = np.array([a * np.exp(1j * ph) for a, ph in whole.harmonics])
    section = np.array([a for a, _ in m.stiffness_harmonics])
    assert np.all(np.abs(total - want) < 1e-2 * section)
    assert np.abs(want[0]) < 0.3 * section[0]  # the stagger smooths it (eps_beta = 1.45)
