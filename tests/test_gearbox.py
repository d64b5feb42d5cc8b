"""Geared rotor-bearing systems: description, shaft elements, lumped pair, exudyn model.

Closed forms: the lumped pair's matrices and secular equation, Timoshenko and
Euler-Bernoulli shafts, the Jeffcott rotor, the whirl of a spinning rigid rotor, the static
bearing reactions; independent methods: the NumPy assembly against exudyn's linearisation,
the standalone compiled solver against exudyn's RK44 and the torsional SDOF solver.
"""

import math

import numpy as np
import pytest

import gearmbs as gm
from gearmbs.gearbox.assembly import assemble, campbell, modes
from gearmbs.gearbox.beam import (pinned_shaft_frequencies, simply_supported_frequencies,
                          timoshenko_element)
from gearmbs.gearbox import GearboxConfig, disc_on_shaft_config, lumped_pair_config
from gearmbs.lateral import lumped_pair_matrices, secular_roots, simulate_lateral

SEED = gm.presets.seed_paper()
ANISO = ({"kxx": 8e8, "kyy": 5e8}, {"kxx": 6e8, "kyy": 4e8})
RIGID = ({"kxx": 0, "kyy": 0, "rigid": True}, {"kxx": 0, "kyy": 0, "rigid": True})
# the notes' seed pair, psi = 0 and 35 deg (Hz), computed there by an independent script
NOTE_HZ = {0: [735.154541, 1131.660988, 1272.468818, 1600.080166, 4390.743915],
           35: [730.079658, 1135.154061, 1270.814843, 1609.433038, 4387.748652]}  # fmt: skip


def two_shaft_config(**mesh):
    m = dict(name="mesh", driving="pinion", driven="wheel", stiffness=4e8,
             stiffness_harmonics=[[8e7, 0.0]], damping_ratio=0.05, backlash=5e-6,
             error=[[5e-6, 0.0]], orientation=30.0)  # fmt: skip
    m.update(mesh)
    return dict(
        shafts=[dict(name="input", length=0.3, outer_diameter=0.04, elements=4),
                dict(name="output", length=0.3, outer_diameter=0.05, inner_diameter=0.02,
                     elements=4)],
        gears=[dict(name="pinion", shaft="input", position=0.15, teeth=25, module=0.004,
                    mass=2.0, polar_inertia=0.0025),
               dict(name="wheel", shaft="output", position=0.15, teeth=40, module=0.004,
                    mass=5.0, polar_inertia=0.016)],
        bearings=[dict(name="b1", shaft="input", position=0.0, kxx=2e8, kyy=1e8, kxy=1e7, kyx=-1e7,
                       cxx=1e3, cyy=1e3),
                  dict(name="b2", shaft="input", position=0.3, kxx=2e8, kyy=2e8, cxx=1e3, cyy=1e3),
                  dict(name="b3", shaft="output", position=0.0, kxx=3e8, kyy=3e8, cxx=1e3, cyy=1e3),
                  dict(name="b4", shaft="output", position=0.3, kxx=3e8, kyy=3e8, cxx=1e3, cyy=1e3)],
        meshes=[m],
        operation=dict(input_speed=300.0, input_torque=100.0))  # fmt: skip


# ---- description -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "change, key",
    [
        (lambda c: c["gears"][0].update(positon=0.1), "did you mean 'position'"),
        (lambda c: c["gears"][0].update(position=0.5), "gears[pinion].position"),
        (lambda c: c["bearings"][0].update(position=-0.1), "bearings[b1].position"),
        (lambda c: c["gears"][1].update(shaft="input"), "meshes[mesh].driven"),
        (lambda c: c["meshes"][0].update(centre_distance=0.2), "meshes[mesh].centre_distance"),
        (lambda c: c["meshes"][0].update(stiffness=-1.0), "meshes[mesh].stiffness"),
        (lambda c: c["gears"][0].update(mass=-2.0), "gears[pinion].mass"),
        (lambda c: c["bearings"][0].update(kxx=-1.0), "bearings[b1].kxx"),
        (lambda c: c["meshes"][0].update(flanks="both"), "meshes[mesh].flanks"),
        (lambda c: c.update(shaft=[]), "did you mean 'shafts'"),
    ],
)
def test_bad_configs_name_the_key(change, key):
    cfg = two_shaft_config()
    change(cfg)
    with pytest.raises(gm.GearParameterError) as err:
        GearboxConfig.from_dict(cfg)
    assert key in str(err.value)


def test_toml_round_trip(tmp_path):
    cfg = GearboxConfig.from_dict(two_shaft_config())
    lines = []
    d = cfg.to_dict()
    for table in ("shafts", "gears", "bearings", "meshes"):
        for entry in d[table]:
            lines.append(f"[[{table}]]")
            for k, v in entry.items():
                lines.append(f"{k} = {_toml(v)}")
    lines.append("[operation]")
    lines += [f"{k} = {_toml(v)}" for k, v in d["operation"].items()]
    path = tmp_path / "gearbox.toml"
    path.write_text("\n".join(lines))
    assert GearboxConfig.from_toml(path).to_dict() == d


def _toml(v):
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return repr(float(v)) if isinstance(v, float) else repr(v)


def test_senses_alternate_along_a_two_stage_train():
    cfg = two_stage_config()
    c = GearboxConfig.from_dict(cfg)
    assert [c.sense(s) for s in ("s1", "s2", "s3")] == [1, -1, 1]
    assert c.speed("s3") == pytest.approx(400.0 * (20 / 40) * (25 / 50))
    assert c.load_torque == pytest.approx(50.0 * 4.0)


def two_stage_config(excited=False):
    exc = dict(stiffness_harmonics=[[3e7, 0.0]], error=[[2e-6, 0.0]]) if excited else {}
    sh = [dict(name=f"s{i}", length=0.2, outer_diameter=0.04, elements=2) for i in (1, 2, 3)]
    g = [dict(name="g1", shaft="s1", position=0.1, teeth=20, module=0.003, mass=1.0, polar_inertia=1e-3),
         dict(name="g2", shaft="s2", position=0.05, teeth=40, module=0.003, mass=3.0, polar_inertia=8e-3),
         dict(name="g3", shaft="s2", position=0.15, teeth=25, module=0.003, mass=1.5, polar_inertia=2e-3),
         dict(name="g4", shaft="s3", position=0.15, teeth=50, module=0.003, mass=5.0, polar_inertia=2e-2)]  # fmt: skip
    b = [dict(name=f"b{s}{e}", shaft=f"s{s}", position=p, kxx=5e8, kyy=5e8, cxx=500, cyy=500)
         for s in (1, 2, 3) for e, p in ((0, 0.0), (1, 0.2))]  # fmt: skip
    m = [dict(name="m1", driving="g1", driven="g2", stiffness=3e8, damping_ratio=0.05, **exc),
         dict(name="m2", driving="g3", driven="g4", stiffness=4e8, damping_ratio=0.05,
              orientation=90.0, **exc)]  # fmt: skip
    return dict(shafts=sh, gears=g, bearings=b, meshes=m,
                operation=dict(input_speed=400.0, input_torque=50.0))  # fmt: skip


# ---- shaft element -----------------------------------------------------------------------


def _shaft_modes(ne, shear, rotary, L=1.0, do=0.1, di=0.04):
    return pinned_shaft_frequencies(ne, L, do, di, shear=shear, rotary_inertia=rotary)


def test_element_matrices_symmetric_and_gyroscopic_skew():
    M, K, G = timoshenko_element(0.1, 0.05, 0.02)
    assert np.allclose(M, M.T, rtol=0, atol=1e-14 * abs(M).max())
    assert np.allclose(K, K.T, rtol=0, atol=1e-12 * abs(K).max())
    assert np.allclose(G, -G.T, rtol=0, atol=1e-14 * abs(G).max())
    # rigid translation and rotation carry no strain energy; the mass is the shaft's
    L, A = 0.1, math.pi / 4 * (0.05**2 - 0.02**2)
    tx = np.array([1, 0, 0, 0, 0, 0] * 2, float)
    assert np.abs(K @ tx).max() < 1e-6 * abs(K).max()
    assert tx @ M @ tx == pytest.approx(7850 * A * L, rel=1e-12)


def test_cantilever_tip_deflection_is_exact():
    # Timoshenko cantilever: w = P L^3 / (3 E I) + P L / (kappa G A), one element exactly
    from gearmbs.gearbox.beam import cowper_shear_coefficient, section

    L, do, E, G = 0.2, 0.05, 2.1e11, 8.077e10
    _, K, _ = timoshenko_element(L, do, E=E, G=G)
    A, I_, _ = section(do)
    kappa = cowper_shear_coefficient(do, 0.0, E / (2 * G) - 1)
    free = [6, 10]  # ux and ry at the tip
    w = np.linalg.solve(K[np.ix_(free, free)], [1.0, 0.0])[0]
    assert w == pytest.approx(L**3 / (3 * E * I_) + L / (kappa * G * A), rel=1e-12)


def test_euler_bernoulli_shaft_converges_at_fourth_order():
    ref = simply_supported_frequencies(4, 1.0, 0.1, 0.04, shear=False, rotary_inertia=False)
    e8 = _shaft_modes(8, False, False) / ref - 1
    e16 = _shaft_modes(16, False, False) / ref - 1
    assert np.all(np.abs(e16) < 1e-3)
    assert np.log2(e8[0] / e16[0]) == pytest.approx(4.0, abs=0.1)


def test_timoshenko_shaft_converges_to_closed_form():
    # shear and rotary inertia: the lowest four modes within 0.3 % at 32 elements and
    # the error falls at least as h^2
    ref = simply_supported_frequencies(4, 1.0, 0.1, 0.04)
    e16 = np.abs(_shaft_modes(16, True, True) / ref - 1)
    e32 = np.abs(_shaft_modes(32, True, True) / ref - 1)
    assert np.all(e32 < 3e-3)
    assert np.all(np.log2(e16 / e32) > 1.9)
    # and shear lowers the frequencies markedly against Euler-Bernoulli (thick shaft)
    eb = simply_supported_frequencies(4, 1.0, 0.1, 0.04, shear=False, rotary_inertia=False)
    assert ref[3] < 0.85 * eb[3]


def _single_shaft(E=2.1e11, density=7850.0, k=None, L=0.6, disc=(10.0, 0.05, 0.025), elements=8):
    return disc_on_shaft_config(L, 0.03, disc=disc, bearing_stiffness=k, elements=elements, E=E, density=density)


def test_jeffcott_rotor():
    # light shaft (4e-4 kg against the 10 kg disc: 2e-5 on w), central disc, pinned ends:
    # w^2 = k_s / m with the Timoshenko stiffness
    from gearmbs.gearbox.beam import cowper_shear_coefficient, section

    L, E, G, m = 0.6, 2.1e11, 2.1e11 / 2.6, 10.0
    cfg = _single_shaft(density=1.0, L=L)
    A, I_, _ = section(0.03)
    kappa = cowper_shear_coefficient(0.03, 0.0, 0.3)
    ks = 1.0 / (L**3 / (48 * E * I_) + L / (4 * kappa * G * A))
    md = modes(assemble(cfg))
    lat = [w for w, kd in zip(md.omega, md.kind) if kd == "lateral"]
    assert lat[0] == pytest.approx(math.sqrt(ks / m), rel=1e-4)
    assert lat[1] == pytest.approx(math.sqrt(ks / m), rel=1e-4)


def test_whirl_of_a_spinning_rigid_rotor_on_bearings():
    # It w^2 -/+ Ip Omega w - 2 k a^2 = 0 for the conical modes; cylindrical w^2 = 2k/m
    k, L, (m, Ip, Id) = 1e6, 0.4, (10.0, 0.2, 0.1)
    a = L / 2
    # a shaft 3e3 times stiffer than the bearings (48 E I / L^3 = 3e9 N/m; the flexibility
    # in series lowers w by up to 5e-4) and 3e-5 of the disc's mass
    cfg = _single_shaft(E=1e14, density=1.0, k=k, L=L, disc=(m, Ip, Id), elements=2)
    asm = assemble(cfg)
    Omega = 300.0
    cb = campbell(asm, [Omega])
    fr, wh = cb.frequencies[0], cb.whirl[0]
    fwd = (Ip * Omega + math.sqrt((Ip * Omega) ** 2 + 8 * Id * k * a * a)) / (2 * Id)
    bwd = (-Ip * Omega + math.sqrt((Ip * Omega) ** 2 + 8 * Id * k * a * a)) / (2 * Id)
    cyl = math.sqrt(2 * k / m)
    exu_cb = gm.mbs.GearboxModel(cfg, mesh="linear").campbell([Omega])
    assert np.allclose(exu_cb.frequencies[0][:4], fr[:4], rtol=1e-8)
    for w, kind in ((bwd, "backward"), (cyl, None), (fwd, "forward")):
        j = int(np.argmin(np.abs(fr - w)))
        assert fr[j] == pytest.approx(w, rel=1e-3)
        if kind:  # (the cylindrical pair is degenerate: its whirl is undefined)
            assert wh[j] == kind
            assert exu_cb.whirl[0][j] == kind


# ---- the lumped pair ---------------------------------------------------------------------


@pytest.mark.parametrize("psi", [0, 35])
def test_lumped_pair_modes_four_ways(psi):
    cfg = lumped_pair_config(SEED, ANISO, orientation=psi)
    asm = assemble(cfg)
    g1, g2 = cfg.gears
    mv = asm.meshes[0]
    M, K = lumped_pair_matrices(g1.mass, g2.mass, g1.polar_inertia, g2.polar_inertia,
                                g1.base_radius, g2.base_radius, mv.km,
                                ((8e8, 0, 0, 5e8), (6e8, 0, 0, 4e8)), math.radians(20),
                                math.radians(psi))  # fmt: skip
    f = asm.free
    assert np.allclose(asm.K[np.ix_(f, f)], K, rtol=0, atol=1e-9 * abs(K).max())
    assert np.allclose(asm.M[np.ix_(f, f)], M, rtol=0, atol=0)
    w_asm = modes(asm).omega
    roots = np.sqrt(secular_roots(g1.mass, g2.mass, mv.me, mv.km, (8e8, 5e8), (6e8, 4e8),
                                  math.radians(20), math.radians(psi)))  # fmt: skip
    w_exu = gm.mbs.GearboxModel(cfg, mesh="linear").modes().omega
    assert np.allclose(w_asm, roots, rtol=1e-10, atol=0)
    assert np.allclose(w_exu, w_asm, rtol=1e-12, atol=0)
    assert np.allclose(w_asm / (2 * math.pi), NOTE_HZ[psi], rtol=1e-9)


def test_isotropic_bearings_do_not_depend_on_orientation():
    iso = ({"kxx": 6e8, "kyy": 6e8}, {"kxx": 6e8, "kyy": 6e8})
    w = [modes(assemble(lumped_pair_config(SEED, iso, orientation=p))).omega for p in (0, 50)]
    assert np.allclose(w[0], w[1], rtol=1e-10)


def test_rigid_bearing_limit_frequency():
    # stiff bearings: the coupled mesh mode tends to sqrt(km / me) as 1/k
    target = SEED.omega0
    errs = []
    for k in (1e11, 1e12):
        b = ({"kxx": k, "kyy": k}, {"kxx": k, "kyy": k})
        w = modes(assemble(lumped_pair_config(SEED, b))).omega
        errs.append(np.min(np.abs(w / target - 1)))
    assert errs[1] < 1e-2 and errs[0] / errs[1] == pytest.approx(10, rel=0.05)
    w = modes(assemble(lumped_pair_config(SEED, RIGID))).omega
    assert w == pytest.approx([target], rel=1e-12)


def test_static_bearing_reactions_resolve_the_mesh_force():
    # expected direction written out from the notes, not from the code's mesh_geometry:
    # n = (sin(alpha - psi), cos(alpha - psi)), F = T1 / rb1 with rb1 = m z1 cos(alpha) / 2
    cfg = lumped_pair_config(SEED, ANISO, orientation=35)
    asm = assemble(cfg)
    q = asm.static_state()
    alpha, psi = math.radians(20), math.radians(35)
    nx, ny = math.sin(alpha - psi), math.cos(alpha - psi)
    F = SEED.T1 / (0.5 * 2.5e-3 * 62 * math.cos(alpha))
    assert asm.mesh_forces(q)[0] == pytest.approx(F, rel=1e-10)
    for (b, i), sign in zip(asm.bearings, (-1, 1)):
        u = q[[6 * i, 6 * i + 1]]
        # u_i = -/+ (T1 / rb1) K_bi^-1 n, and the housing takes K u
        assert np.allclose(u, sign * F * np.linalg.solve(np.array(b.K), [nx, ny]), rtol=1e-10)


# ---- time response ------------------------------------------------------------------------


def test_standalone_pure_torsion_equals_the_torsional_models():
    # rigid bearings, time phase: Eq. 1 exactly. Against the exudyn torsional model (the
    # same variables) to round-off of the absolute angles; against the SDOF solver, which
    # integrates q = x - e instead of x, to RK4's truncation difference (O(h^4), 8e-7 at
    # 128 steps per period)
    p = gm.presets.seed_paper(Omega=1.3, T1=300.0)
    cfg = lumped_pair_config(p, RIGID, phase="time")
    r = simulate_lateral(cfg, periods=10, transient=20, steps_per_period=128)
    start = _sdof_start(r)
    s = gm.simulate(p, periods=10, transient=20, steps_per_period=128, initial_state=start)
    assert np.max(np.abs(r.u - s.u)) < 2e-6 * np.ptp(s.u)
    t = gm.mbs.GearPairModel(p).simulate(periods=10, transient=20, steps_per_period=128, initial_state=start)
    assert np.max(np.abs(r.u - t.u)) < 1e-9 * np.ptp(s.u)
    two = simulate_lateral(lumped_pair_config(p, RIGID, phase="time", flanks="two"), 10, transient=20, steps_per_period=128)
    assert np.max(np.abs(two.u - r.u)) < 1e-9 * np.ptp(r.u)


def _sdof_start(r):
    return gm.lateral.dimensionless_start(r.assembly)


def test_exudyn_lumped_pair_matches_the_standalone_solver():
    # periodic impacting responses (validation/gearbox.py: Lyapunov exponents <= 0),
    # anisotropic bearings, both flank models and phase choices; one-sided and back-side
    for (Omega, flanks, phase) in ((0.7, "single", "angle"), (1.6, "two", "time")):
        p = gm.presets.seed_paper(Omega=Omega, T1=150.0)
        cfg = lumped_pair_config(p, ANISO, orientation=35, flanks=flanks, phase=phase)
        e = gm.mbs.GearboxModel(cfg).simulate(periods=6, transient=20, steps_per_period=128)
        s = simulate_lateral(cfg, periods=6, transient=20, steps_per_period=128)
        amp = np.ptp(s.delta)
        assert np.max(np.abs(e.delta - s.delta)) < 1e-6 * amp
        assert np.max(np.abs(e.mesh_force - s.mesh_force)) < 1e-6 * np.ptp(s.mesh_force)
        for name in s.bearing_forces:
            fb = s.bearing_forces[name]
            assert np.max(np.abs(e.bearing_forces[name] - fb)) < 1e-6 * np.ptp(fb)
        # the response leaves contact: the test exercises the dead zone
        assert np.min(s.q) < p.b


def test_exudyn_rigid_bearings_equal_the_torsional_model():
    p = gm.presets.seed_paper(Omega=1.3, T1=300.0)
    cfg = lumped_pair_config(p, RIGID, phase="time")
    e = gm.mbs.GearboxModel(cfg).simulate(periods=5, transient=5, steps_per_period=128)
    s = gm.mbs.GearPairModel(p).simulate(periods=5, transient=5, steps_per_period=128, initial_state=_sdof_start(e))
    assert np.max(np.abs(e.u - s.u)) < 1e-9 * np.ptp(s.u)
    # gear 2 turns clockwise about +z
    assert np.all(e.omega["gear2"] < 0) and np.all(e.omega["gear1"] > 0)


def test_two_flanks_differ_from_one_with_lateral_motion_and_backside_contact():
    # an impacting lateral case reaches the back flank: the one-line model pulls the
    # centres together there, the two-line model pushes them apart. The mesh force on
    # gear 1 from gear 1's own equation of motion (m1 u1'' + K_b1 u1, no bearing damping;
    # u1'' by central differences of the recorded velocity: 0.5 % measured, 2 % allowed),
    # at deep back contact (|F| > 0.3 of its peak), against the lines written out for
    # psi = 0: one line -F n with F < 0, x part +|F| sin(alpha) (towards gear 2); the
    # coast line -F_c n_c, n_c = (sin(alpha), -cos(alpha)), x part -F_c sin(alpha);
    # both give +|F| cos(alpha) along y
    p = gm.presets.seed_paper(Omega=0.85, T1=5.0)
    alpha = math.radians(20)
    for flanks, radial in (("single", 1.0), ("two", -1.0)):
        cfg = lumped_pair_config(p, ANISO, phase="time", flanks=flanks)
        r = simulate_lateral(cfg, 20, transient=100, steps_per_period=128)
        F = r.mesh_force
        assert np.min(r.q) < -p.b  # back-side contact happens
        acc = np.gradient(r.velocities[:, [0, 1]], r.t, axis=0)
        f1 = cfg.gears[0].mass * acc + r.gear_displacements["gear1"] @ np.array(cfg.bearings[0].K).T
        back = F < -0.3 * np.abs(F.min())
        assert back.sum() > 50
        mag = np.abs(F[back])
        assert np.allclose(f1[back, 0] / (mag * math.sin(alpha)), radial, rtol=0, atol=2e-2)
        assert np.allclose(f1[back, 1] / (mag * math.cos(alpha)), 1.0, rtol=0, atol=2e-2)


def test_angle_phase_equals_time_phase_to_the_order_of_the_speed_ripple():
    # constant mean speed (speed-controlled input): the angle phase differs from omega_e t
    # by the speed ripple only, and the DTE by that order (measured about 0.2 of it)
    p = gm.presets.seed_paper(Omega=1.3, T1=300.0)
    runs = {}
    for ph in ("angle", "time"):
        d = lumped_pair_config(p, ANISO, phase=ph).to_dict()
        d["operation"].update(drive="speed")
        runs[ph] = simulate_lateral(d, 10, transient=50, steps_per_period=128)
    a, t = runs["angle"], runs["time"]
    dphi = p.gear1.z * np.max(np.abs(a.theta["gear1"] - a.theta_ref[0] - p.input_speed * a.t))
    diff = np.max(np.abs(a.delta - t.delta)) / np.ptp(t.delta)
    assert 0 < diff < dphi < 1e-2


def test_energy_balance_of_a_lateral_run():
    p = gm.presets.seed_paper(Omega=1.3, T1=300.0)
    cfg = lumped_pair_config(p, ({"kxx": 8e8, "kyy": 5e8, "cxx": 2e3, "cyy": 2e3}, ANISO[1]))
    eb = gm.analysis.gearbox_energy_balance(simulate_lateral(cfg, 10, transient=100, steps_per_period=128))
    # quadrature (Simpson on kinked contact histories) bounds the residual
    assert eb.relative_residual < 3e-4
    assert eb.dissipated > 0 and eb.excitation_work > 0


def test_flexible_two_shaft_gearbox_exudyn_matches_assembly_and_standalone():
    cfg = two_shaft_config()
    m = gm.mbs.GearboxModel(cfg)
    asm = m.assembly
    w_asm = modes(asm).omega
    w_exu = m.modes().omega
    assert np.allclose(w_exu, w_asm, rtol=1e-7)
    kinds = set(modes(asm).kind)
    assert {"lateral", "torsional", "axial"} <= kinds
    e = m.simulate(periods=3, transient=2, steps_per_period=128)
    s = simulate_lateral(cfg, periods=3, transient=2, steps_per_period=128)
    assert np.max(np.abs(e.delta - s.delta)) < 1e-6 * np.ptp(s.delta)
    rb = gm.mbs.GearboxModel(cfg, gear_model="rigid-body").simulate(periods=3, transient=2, steps_per_period=128)
    assert np.max(np.abs(rb.delta - s.delta)) < 1e-6 * np.ptp(s.delta)


def test_two_stage_gearbox_runs_and_balances_statically():
    cfg = two_stage_config()
    asm = assemble(cfg)
    q = asm.static_state()
    F = asm.mesh_forces(q)
    c = GearboxConfig.from_dict(cfg)
    assert F[0] == pytest.approx(50.0 / c.gear("g1").base_radius, rel=1e-9)
    assert F[1] == pytest.approx(F[0] * c.gear("g2").base_radius / c.gear("g3").base_radius,
                                 rel=1e-9)  # fmt: skip
    # starting from the preload there is no jolt: without excitation nothing moves
    s = simulate_lateral(cfg, periods=2, transient=1, steps_per_period=128)
    assert np.all(np.abs(s.mesh_force - F[:, None]) < 1e-9 * F[:, None])
    cfg = two_stage_config(excited=True)
    e = gm.mbs.GearboxModel(cfg).simulate(periods=2, transient=1, steps_per_period=128)
    s = simulate_lateral(cfg, periods=2, transient=1, steps_per_period=128)
    assert np.all(np.ptp(s.delta, axis=1) > 1e-7)
    assert np.max(np.abs(e.delta - s.delta)) < 1e-6 * np.ptp(s.delta, axis=1).min()


def test_speed_controller_holds_the_input_speed():
    p = gm.presets.seed_paper(Omega=1.3, T1=300.0)
    cfg = lumped_pair_config(p, ANISO).to_dict()
    cfg["operation"].update(drive="speed")
    e = gm.mbs.GearboxModel(cfg).simulate(periods=20, transient=10, steps_per_period=128)
    s = simulate_lateral(cfg, periods=20, transient=10, steps_per_period=128)
    assert np.max(np.abs(e.delta - s.delta)) < 1e-6 * np.ptp(s.delta)
    # the mean speed is the prescribed one; the ripple is small
    assert np.mean(s.omega["gear1"]) == pytest.approx(p.input_speed, rel=1e-3)


def test_bearing_clearance_is_a_radial_dead_zone():
    p = gm.presets.seed_paper(Omega=1.3, T1=300.0)
    cfg = lumped_pair_config(p, ({"kxx": 8e8, "kyy": 8e8, "clearance": 2e-6}, ANISO[1]))
    e = gm.mbs.GearboxModel(cfg).simulate(periods=4, transient=2, steps_per_period=128)
    s = simulate_lateral(cfg, periods=4, transient=2, steps_per_period=128)
    assert np.max(np.abs(e.delta - s.delta)) < 1e-6 * np.ptp(s.delta)
    u = s.gear_displacements["gear1"]
    r = np.hypot(u[:, 0], u[:, 1])
    F = s.bearing_forces["bearing1"]
    assert np.allclose(np.hypot(F[:, 0], F[:, 1]), 8e8 * np.maximum(r - 2e-6, 0), rtol=1e-9)


def test_lyapunov_exponent_equals_the_sdof_one_in_pure_torsion():
    # rigid bearings: the lateral solver's exponent (1/s) is the SDOF one (per tau) times
    # omega0, for a stable (linear, b = 0) and an impacting orbit; finite-time estimates
    # over 200 periods from different methods (companion trajectory vs tangent flow)
    for kw in (dict(b=0.0), dict()):
        p = gm.presets.seed_paper(Omega=0.85, **kw)
        cfg = lumped_pair_config(p, RIGID, phase="time")
        b = gm.lateral.simulate_lateral_batch(cfg, None, periods=200, transient=300, steps_per_period=128, record="none",
                                              lyapunov=True)  # fmt: skip
        lam = gm.largest_lyapunov(p.dimensionless(), periods=200, transient=300,
                                  steps_per_period=128) * p.omega0  # fmt: skip
        assert b.lyapunov[0] == pytest.approx(lam, rel=0.05, abs=0.02 * p.omega0 / 200)


# ---- command line and example file ----------------------------------------------------------

EXAMPLE = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples" / "gearbox_two_shafts.toml"


def test_cli_gearbox_modes_campbell_simulate(tmp_path, capsys):
    from gearmbs.cli import main

    # one folder per command: a folder holding another run's files is refused
    assert main(["gearbox", str(EXAMPLE), "modes", "--out", str(tmp_path / "m")]) == 0
    table = (tmp_path / "m" / "modes.txt").read_text()
    assert "torsional" in table and "lateral" in table
    data = np.genfromtxt(tmp_path / "m" / "modes.csv", delimiter=",", names=True, skip_header=1)
    w = modes(assemble(GearboxConfig.from_toml(EXAMPLE))).omega
    assert np.allclose(data["omega_rad_s"], w, rtol=1e-7)
    assert main(["gearbox", str(EXAMPLE), "campbell", "--num", "3", "--out", str(tmp_path / "c")]) == 0
    assert (tmp_path / "c" / "campbell.png").exists()
    assert main(["gearbox", str(EXAMPLE), "simulate", "--periods", "2", "--transient", "1",
                 "--out", str(tmp_path / "s")]) == 0  # fmt: skip
    arrays, meta = gm.io.load_npz(tmp_path / "s" / "gearbox.npz")
    assert arrays["delta"].shape[1] == 2 * 256 + 1
    assert meta["gearbox"]["meshes"][0]["flanks"] == "two"
    # an unstable step is refused with the limit named
    assert main(["gearbox", str(EXAMPLE), "simulate", "--steps-per-period", "64",
                 "--out", str(tmp_path / "u")]) == 2  # fmt: skip
    assert "steps_per_period" in capsys.readouterr().err


def test_cli_reports_a_bad_toml_key(tmp_path, capsys):
    from gearmbs.cli import main

    bad = tmp_path / "bad.toml"
    bad.write_text(EXAMPLE.read_text().replace("position = 0.15", "position = 0.45", 1))
    assert main(["gearbox", str(bad), "modes", "--out", str(tmp_path / "out")]) == 2
    assert "gears[pinion].position" in capsys.readouterr().err


def test_builders_in_a_system_the_caller_owns():
    # the lumped pair built by hand from the public builders runs like GearboxModel
    import exudyn as exu
    from exudyn.itemInterface import (CoordinateConstraint, LoadCoordinate, MarkerNodeCoordinate,
                                      NodePointGround, ObjectGround, SensorNode)

    p = gm.presets.seed_paper(Omega=1.3, T1=300.0)
    cfg = lumped_pair_config(p, ANISO, phase="time")
    a = assemble(cfg)
    q0 = a.static_state()
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    g = mbs.AddNode(NodePointGround())
    mbs.AddObject(ObjectGround())
    gm_ = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=g, coordinate=0))
    bodies = []
    for k, (gear, bearing) in enumerate(zip(cfg.gears, cfg.bearings)):
        w = cfg.speed(gear.name)
        body = gm.mbs.add_gear_body(mbs, gear, position=(0.1 * k, 0, 0), spin=w,
                                    initial_state=q0[6 * k:6 * k + 6])  # fmt: skip
        gm.mbs.add_bearing(mbs, body.node, bearing)
        for c in (2, 3, 4):
            mk = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=body.node, coordinate=c))
            mbs.AddObject(CoordinateConstraint(markerNumbers=[gm_, mk]))
        bodies.append(body)
    gm.mbs.add_lateral_mesh(mbs, bodies[0].node, bodies[1].node, cfg, "mesh",
                            held=[2, 3, 4, 8, 9, 10])  # fmt: skip
    for k, torque in ((0, p.T1), (1, p.T2)):
        mk = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=bodies[k].node, coordinate=5))
        mbs.AddLoad(LoadCoordinate(markerNumber=mk, load=torque))
    sens = [mbs.AddSensor(SensorNode(nodeNumber=b.node, storeInternal=True,
                                     outputVariableType=exu.OutputVariableType.Coordinates))
            for b in bodies]  # fmt: skip
    mbs.Assemble()
    N, periods = 128, 4
    T = 2 * math.pi / cfg.mesh_frequency(cfg.meshes[0])
    ss = exu.SimulationSettings()
    ss.timeIntegration.numberOfSteps = periods * N
    ss.timeIntegration.endTime = periods * T
    ss.timeIntegration.verboseMode = 0
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 0.5 * T / N
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
    Q = np.hstack([mbs.GetSensorStoredData(s_)[:, 1:] for s_ in sens])
    ref = gm.mbs.GearboxModel(cfg).simulate(periods=periods, transient=0, steps_per_period=N)
    assert np.max(np.abs(Q @ a.meshes[0].v - ref.delta)) < 1e-9 * np.ptp(ref.delta)


def test_lateral_lanes_give_the_one_lane_results_to_the_bit():
    p = gm.presets.seed_paper()
    cfg = lumped_pair_config(p, ({"kxx": 8e8, "kyy": 8e8, "clearance": 1e-6}, ANISO[1]),
                             phase="angle", flanks="two")  # fmt: skip
    speeds = np.linspace(0.6, 2.0, 19) * p.omega0 / p.gear1.z
    kw = dict(periods=5, transient=10, steps_per_period=64, record="delta", lyapunov=True)
    ref = gm.lateral.simulate_lateral_batch(cfg, speeds, lanes=1, **kw)
    for lanes in (16, 7):
        b = gm.lateral.simulate_lateral_batch(cfg, speeds, lanes=lanes, **kw)
        for name in ("delta", "mesh_force", "poincare_state", "lyapunov"):
            assert np.array_equal(getattr(b, name), getattr(ref, name)), name


def test_a_load_torque_alone_means_a_prescribed_input_speed():
    d = two_stage_config()
    d["operation"] = dict(input_speed=400.0, load_torque=200.0)
    c = GearboxConfig.from_dict(d)
    assert c.operation.drive == "speed"
    assert c.input_torque == pytest.approx(200.0 / 4.0)
    s = simulate_lateral(c, periods=2, transient=1, steps_per_period=128)
    F = assemble(c).mesh_forces(assemble(c).static_state())
    assert F[1] == pytest.approx(200.0 / c.gear("g4").base_radius, rel=1e-9)
    assert np.mean(s.omega["g1"]) == pytest.approx(400.0, rel=1e-6)


def test_shaft_only_modes_without_gears_or_operation_and_very_stiff_bearings():
    # a simply supported shaft built through the contract: bearings 1e13 N/m at the ends,
    # no gears, no [operation]; the rigid rotation is taken out exactly, not by a
    # threshold that stiff bearings would confuse with the soft bending modes
    L, do = 1.0, 0.05
    cfg = dict(shafts=[dict(name="s", length=L, outer_diameter=do, elements=32)],
               bearings=[dict(shaft="s", position=0.0, kxx=1e13, kyy=1e13),
                         dict(shaft="s", position=L, kxx=1e13, kyy=1e13)])  # fmt: skip
    md = modes(assemble(cfg))
    lat = np.array([w for w, k in zip(md.omega, md.kind) if k == "lateral"])
    ref = simply_supported_frequencies(3, L, do)
    assert np.allclose(lat[:6:2], ref, rtol=1e-3)
    assert np.allclose(lat[1:6:2], ref, rtol=1e-3)
    exu_w = gm.mbs.GearboxModel(cfg, mesh="linear").modes().omega
    assert np.allclose(exu_w[:6], md.omega[:6], rtol=1e-9)


def test_a_bearing_named_by_a_shaft_gear_sits_on_the_shaft_there():
    cfg = two_shaft_config()
    cfg["bearings"].append(dict(name="extra", gear="pinion", kxx=1e8, kyy=1e8))
    by_gear = GearboxConfig.from_dict(cfg)
    cfg["bearings"][-1] = dict(name="extra", shaft="input", position=0.15, kxx=1e8, kyy=1e8)
    by_position = GearboxConfig.from_dict(cfg)
    assert np.allclose(modes(assemble(by_gear)).omega, modes(assemble(by_position)).omega,
                       rtol=1e-12)  # fmt: skip


def test_tooth_and_element_counts_given_as_text_are_named():
    cfg = two_shaft_config()
    cfg["gears"][0]["teeth"] = "25"
    with pytest.raises(gm.GearParameterError, match=r"gears\[pinion\].teeth"):
        GearboxConfig.from_dict(cfg)
    cfg = two_shaft_config()
    cfg["shafts"][0]["elements"] = "8"
    with pytest.raises(gm.GearParameterError, match=r"shafts\[input\].elements"):
        GearboxConfig.from_dict(cfg)
