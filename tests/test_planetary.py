"""Planetary stages (issue 15): description, lumped model, load sharing, exudyn, standalone.

Independent answers: the tooth kinematics for the mesh phases, the stiffness matrix from
the contact-point geometry (base-circle tangents) by a numerical Hessian of the potential
energy, the Willis kinematics for the rigid rotations, closed forms of the static loads
(derived in the docstrings), exudyn's own rigid bodies for the Coriolis terms.
"""

import math
from pathlib import Path
import warnings
from collections import Counter

import numpy as np
import pytest

from gearmbs.errors import GearParameterError, GearUnitWarning
from gearmbs.gearbox import GearboxConfig
from gearmbs.planetary import PlanetaryStage
from gearmbs.planetary.dynamics import StageForces, static_solution
from gearmbs.planetary.lumped import lumped_modes, rigid_rotations, stage_matrices

# teeth (z_s, z_p, z_r) that assemble with equally spaced planets for each N used
TEETH = {2: (24, 24, 72), 3: (24, 24, 72), 4: (30, 20, 70), 5: (30, 20, 70)}


def stage_table(N=4, teeth=None, **over):
    zs, zp, zr = teeth or TEETH[N]
    d = dict(name="stage", planets=N, module=3e-3, pressure_angle=20.0,
             sun=dict(teeth=zs, mass=2.0, polar_inertia=4e-3, bearing=dict(k=1e8)),
             ring=dict(teeth=zr, mass=8.0, polar_inertia=0.2, torsional_stiffness=1e9,
                       bearing=dict(k=1e8)),
             carrier=dict(mass=6.0, polar_inertia=0.1, bearing=dict(k=1e8)),
             planet=dict(teeth=zp, mass=1.0, polar_inertia=1.5e-3, bearing=dict(k=1e8)),
             sun_mesh=dict(stiffness=5e8), ring_mesh=dict(stiffness=5e8))  # fmt: skip
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(d.get(k), dict):
            d[k] = {**d[k], **v}
        else:
            d[k] = v
    return d


OP = dict(input="stage.sun", load="stage.carrier", input_torque=200.0, input_speed=100.0)


def config(N=4, op=OP, **over):
    return GearboxConfig.from_dict({"planetary": [stage_table(N, **over)], "operation": op})


def stage(N=4, **over):
    return PlanetaryStage.from_dict(stage_table(N, **over))


# ---- description ------------------------------------------------------------------------


def test_planetary_only_config_is_read_and_round_trips():
    cfg = config()
    assert cfg.planetary[0].member_names == (
        "stage.sun", "stage.ring", "stage.carrier",
        "stage.planet1", "stage.planet2", "stage.planet3", "stage.planet4")  # fmt: skip
    assert GearboxConfig.from_dict(cfg.to_dict()) == cfg
    st = cfg.planetary[0]
    assert st.planet_angles == (0.0, 90.0, 180.0, 270.0)
    assert st.carrier.pitch_radius == pytest.approx(3e-3 * (30 + 20) / 2, rel=1e-15)


@pytest.mark.parametrize("over, key", [
    (dict(ring=dict(teeth=71)), "planetary[stage].ring.teeth"),
    (dict(planet_angles=[0, 40, 180, 270]), "planetary[stage].planet_angles"),
    (dict(sunn={}), "planetary[0].sunn"),
    (dict(sun_mesh=dict(stiffnes=1e8)), "planetary[stage].sun_mesh.stiffnes"),
    (dict(sun_mesh=dict(damping_ratio=-0.1)), "planetary[stage].sun_mesh.damping_ratio"),
    (dict(planet=dict(pin_errors=[[0, 0]])), "planetary[stage].planet.pin_errors"),
    (dict(carrier=dict(bearing=dict(k=1e8, kxx=1e8))), "planetary[stage].carrier.bearing.k"),
])  # fmt: skip
@pytest.mark.filterwarnings("ignore::gearmbs.GearUnitWarning")
def test_bad_stage_input_names_the_key(over, key):
    with pytest.raises(GearParameterError) as exc:
        config(**over)
    assert exc.value.name == key
    assert "\n" not in str(exc.value)


def test_assembly_condition_and_explicit_angles():
    # 24 + 72 = 96 is not divisible by 5: refused for equal spacing, naming `planets`
    with pytest.raises(GearParameterError) as exc:
        stage(5, teeth=(24, 24, 72))
    assert exc.value.name == "planetary[stage].planets" and "planet_angles" in str(exc.value)
    # explicit angles on the 360/96 deg grid assemble: accepted without a warning
    ok = [0.0, 71.25, 142.5, 217.5, 288.75]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        st = stage(5, teeth=(24, 24, 72), planet_angles=ok)
    assert not st.equally_spaced
    # off the grid: a warning naming the angle
    with pytest.warns(GearUnitWarning, match=r"planet_angles\[1\]"):
        stage(5, teeth=(24, 24, 72), planet_angles=[0.0, 72.0, 142.5, 217.5, 288.75])


def test_torque_without_held_member_is_refused():
    with pytest.raises(GearParameterError) as exc:
        config(ring=dict(torsional_stiffness=0.0))
    assert exc.value.name == "planetary[stage].ring.torsional_stiffness"
    # modal analysis of a free stage needs no held member
    assert config(ring=dict(torsional_stiffness=0.0), op={}).planetary[0].held() == ()


# ---- mesh phasing -------------------------------------------------------------------------


@pytest.mark.parametrize("held", ["ring", "carrier"])
def test_mesh_phases_follow_the_tooth_kinematics(held):
    """Sun teeth sit at ``chi_k = w_s t + 2 pi k / z_s`` in the carrier frame (w_s the sun's
    speed relative to the carrier); the sun mesh at planet n has advanced by
    ``z_s (w_s t - psi_n) / 2 pi`` tooth pitches (mod 1) when the sun turns in +psi; the
    ring's teeth turn the other way relative to the carrier, its mesh at planet n has
    advanced by ``z_r (|w_r| t + psi_n) / 2 pi`` (mod 1) plus planet 1's ring offset. The
    model's time phase ``(omega_m t - 2 pi s gamma_k) / 2 pi`` must be the same fraction."""
    op = dict(input="stage.sun", load="stage.carrier" if held == "ring" else "stage.ring",
              input_torque=10.0, input_speed=50.0)  # fmt: skip
    over = {} if held == "ring" else dict(ring=dict(torsional_stiffness=0.0),
                                          carrier=dict(torsional_stiffness=1e9))  # fmt: skip
    angles = [0.0, 71.25, 142.5, 217.5, 288.75]
    cfg = config(5, op=op, teeth=(24, 24, 72), planet_angles=angles, **over)
    sf = StageForces(cfg)
    st = sf.stage
    ws = sf.speeds["sun"] - sf.speeds["carrier"]
    wr = sf.speeds["ring"] - sf.speeds["carrier"]
    assert st.sun.teeth * ws == pytest.approx(-st.ring.teeth * wr, rel=1e-14)
    g_rs = st.mesh_phases()["stage.ring-planet1"]
    t = np.linspace(0.0, 0.01, 7)
    N = st.planets
    for n, psi in enumerate(np.radians(angles)):
        sun = st.sun.teeth * (ws * t - psi) / (2 * math.pi)
        ring = st.ring.teeth * (abs(wr) * t + psi) / (2 * math.pi) + g_rs
        for k, want in ((n, sun), (N + n, ring)):
            got = np.array([sf.mesh_phase(ti, k) for ti in t]) / (2 * math.pi)
            diff = (got - want + 0.5) % 1.0 - 0.5
            assert np.abs(diff).max() < 1e-9


@pytest.mark.parametrize("zp, want", [(19, 0.0), (20, 0.5)])
def test_sun_ring_phase_from_planet_flanks(zp, want):
    """Planet teeth of half a pitch (pi / z_p) each, the sun's pitch point at angle pi
    and the ring's at 0 in the planet's frame; the sun loads the flank at the tooth's
    larger angle, the ring the one at its smaller angle. Place a tooth with that flank on
    the sun pitch point and measure, in planet pitches, how far the nearest ring-side
    flank is from the ring pitch point."""
    h = math.pi / (2 * zp)
    centre = math.pi - h
    flanks = centre + 2 * math.pi * np.arange(zp) / zp - h  # ring-side flank of each tooth
    off = (flanks / (2 * math.pi / zp)) % 1.0
    assert np.min(np.abs((off - want + 0.5) % 1.0 - 0.5)) < 1e-12
    zs = 30
    st = stage(4, teeth=(zs, zp, zs + 2 * zp), planet_angles=[0, 90, 180, 270]) if (
        (2 * zs + 2 * zp) % 4 == 0) else stage(2, teeth=(zs, zp, zs + 2 * zp))  # fmt: skip
    assert st.mesh_phases()["stage.ring-planet1"] == want


def test_in_phase_option():
    st = stage(4, phasing="in-phase")
    assert set(st.mesh_phases().values()) == {0.0}
    assert stage(4).mesh_phases()["stage.sun-planet2"] == 0.5  # 30 * 90 / 360 = 7.5


# ---- lumped model -------------------------------------------------------------------------


def _energy_from_geometry(st, q):
    """Potential energy from the contact geometry: each mesh's line of action is the common
    tangent of the two base circles; the deflection is the approach of the two material
    points there along the pushing direction (sun: its surface velocity; ring: likewise);
    pins are isotropic springs between the carrier's pin point and the planet centre;
    supports are springs to ground. Absolute coordinates (X, Y, theta) per member, in the
    order sun, ring, carrier, planets, all at rest at angle 0."""
    def disp(block, point, centre):
        X, Y, th = q[3 * block:3 * block + 3]
        r = point - centre
        return np.array([X - th * r[1], Y + th * r[0]])  # small rotation about the centre

    rbs, rbr, rbp, _ = st.base_radii
    a = st.carrier.pitch_radius
    V = 0.0
    for n, psi in enumerate(st.psi):
        Op = a * np.array([math.cos(psi), math.sin(psi)])
        p = 3 + n
        # sun: tangent point on the sun base circle at angle psi - alpha_s
        e = np.array([math.cos(psi - st.alpha_s), math.sin(psi - st.alpha_s)])
        C = rbs * e
        assert abs(e @ Op - rbs - rbp) < 1e-15  # the line is tangent to the planet too
        t = np.array([-e[1], e[0]])
        d = t @ (disp(0, C, np.zeros(2)) - disp(p, Op - rbp * e, Op))
        V += 0.5 * st.sun_mesh.stiffness * d**2
        # ring: tangent point at angle psi + alpha_r; the planet lies inside the ring circle
        e = np.array([math.cos(psi + st.alpha_r), math.sin(psi + st.alpha_r)])
        assert abs(rbr - e @ Op - rbp) < 1e-15
        t = np.array([-e[1], e[0]])
        d = t @ (disp(1, rbr * e, np.zeros(2)) - disp(p, Op + rbp * e, Op))
        V += 0.5 * st.ring_mesh.stiffness * d**2
        w = disp(2, Op, np.zeros(2)) - q[3 * p:3 * p + 2]
        V += 0.5 * st.planet.bearing.kxx * (w @ w)
    for j, m in enumerate((st.sun, st.ring, st.carrier)):
        X = q[3 * j:3 * j + 2]
        V += 0.5 * X @ np.array(m.bearing.K) @ X + 0.5 * m.torsional_stiffness * q[3 * j + 2] ** 2
    return V


@pytest.mark.parametrize("N", [2, 3, 5])
def test_stiffness_matrix_against_the_contact_geometry(N):
    """K of the deflection vectors (in the literature's coordinates) against the Hessian
    of the geometric potential energy in absolute coordinates, mapped by q = T x. The
    energy is quadratic: central differences are exact up to round-off (step 1e-3 on
    unit-scaled coordinates: round-off ~ eps V / h^2, 1e-10 of K)."""
    angles = {2: [0, 168.75], 3: [0, 120, 240], 5: [0, 71.25, 142.5, 217.5, 288.75]}[N]
    st = stage(N, teeth=(24, 24, 72), planet_angles=angles,
               carrier=dict(bearing=dict(kxx=2e8, kyy=1e8)))  # fmt: skip
    S = stage_matrices(st)
    sf = StageForces(GearboxConfig.from_dict({"planetary": [stage_table(
        N, teeth=(24, 24, 72), planet_angles=angles,
        carrier=dict(bearing=dict(kxx=2e8, kyy=1e8)))]}))  # fmt: skip
    T = sf.lumped_transform()
    n = S.n
    s = 1.0 / np.sqrt(np.diag(S.K))  # unit-scaled coordinates
    h = 1e-3
    H = np.zeros((n, n))
    for i in range(n):
        for j in range(i, n):
            def V(di, dj):
                x = np.zeros(n)
                x[i] += di * s[i]
                x[j] += dj * s[j]
                return _energy_from_geometry(st, T @ x)

            H[i, j] = H[j, i] = (V(h, h) - V(h, -h) - V(-h, h) + V(-h, -h)) / (4 * h * h)
    Ks = S.K * np.outer(s, s)
    assert np.abs(H - Ks).max() < 1e-9 * np.abs(Ks).max()


def _kinds(m):
    return Counter(m.kind)


@pytest.mark.parametrize("N", [3, 4, 5])
def test_structured_modes(N):
    """Lin & Parker's structure on equally spaced identical planets: 6 rotational modes
    (one rigid: the sun and carrier turning against the held ring), 6 degenerate pairs of
    translational modes, 3 planet modes of multiplicity N - 3 with the central members
    still; rotational modes move every planet alike."""
    st = stage(N)
    m = lumped_modes(st)
    assert len(m.omega) == 3 * (N + 3) - 1
    assert _kinds(m) == Counter({"rotational": 5, "translational": 12} |
                                ({"planet": 3 * (N - 3)} if N > 3 else {}))  # fmt: skip
    w = m.omega
    scale = w.max()
    for kind, mult in (("translational", 2), ("planet", max(N - 3, 1))):
        ws = np.sort(w[[k == kind for k in m.kind]])
        for g in range(0, len(ws), mult):
            assert np.ptp(ws[g:g + mult]) < 1e-10 * scale
    for j, kind in enumerate(m.kind):
        v = m.shapes[:, j]
        amp = np.abs(v).max()
        if kind == "rotational":
            P = v[9:].reshape(N, 3)
            assert np.abs(P - P[0]).max() < 1e-10 * amp
            assert np.abs(v[[0, 1, 3, 4, 6, 7]]).max() < 1e-10 * amp
        elif kind == "planet":
            assert np.abs(v[:9]).max() < 1e-10 * amp
        else:
            assert np.abs(v[[2, 5, 8]]).max() < 1e-10 * amp


def test_unequal_spacing_breaks_the_structure():
    st = stage(4, planet_angles=[0, 86.4, 180, 270])  # on the 3.6 deg grid of z_s + z_r = 100
    assert "coupled" in lumped_modes(st).kind


@pytest.mark.parametrize("held, ratio", [("ring", 1 + 70 / 30), ("carrier", -70 / 30)])
def test_rigid_rotation_is_the_willis_kinematics(held, ratio):
    """With one central member held torsionally the only rigid mode is the gear train
    turning: ring held, theta_s / theta_c = 1 + z_r / z_s; carrier held,
    theta_s / theta_r = -z_r / z_s."""
    over = {"ring": dict(torsional_stiffness=1e9 if held == "ring" else 0.0),
            "carrier": dict(torsional_stiffness=1e9 if held == "carrier" else 0.0)}
    st = stage(4, **over)
    R = rigid_rotations(st)
    assert R.shape[1] == 1
    S = stage_matrices(st)
    assert np.abs(S.K @ R).max() < 1e-12 * np.abs(S.K).max() * np.abs(R).max()
    from gearmbs.planetary.lumped import radii

    rc, rr, rs, _ = radii(st)
    th_s, th_r, th_c = R[8, 0] / rs, R[5, 0] / rr, R[2, 0] / rc
    other = th_c if held == "ring" else th_r
    assert th_s / other == pytest.approx(ratio, rel=1e-12)
    ws, wr, wc, _ = st.speed_ratios("sun", held)
    assert ws / (wc if held == "ring" else wr) == pytest.approx(ratio, rel=1e-14)


def test_free_stage_has_two_rigid_rotations():
    st = stage(4, ring=dict(torsional_stiffness=0.0))
    assert rigid_rotations(st).shape[1] == 2
    assert len(lumped_modes(st).omega) == 3 * 7 - 2


# ---- static load sharing ------------------------------------------------------------------


def _pin_error_coefficient(st):
    """dF_sn / de_tn of one planet with the central members fixed (k_s = k_r = k, equal
    pressure angles): the moment balance gives d_s = d_r, the radial balance zeta = 0,
    so u_n = 0, d = -eta cos(alpha), and the tangential balance
    2 k cos(alpha) d = -k_p (e - eta): B = -k k_p cos(alpha) / (k_p + 2 k cos^2 alpha)."""
    k, kp, c = st.sun_mesh.stiffness, st.planet.bearing.kxx, math.cos(st.alpha_s)
    return -k * kp * c / (kp + 2 * k * c * c)


def test_equal_sharing_without_pin_errors():
    cfg = config(4, sun_mesh=dict(backlash=2e-5), ring_mesh=dict(backlash=2e-5))
    sol = static_solution(cfg, carrier_speed=0.0)
    st = cfg.planetary[0]
    F = 200.0 / (4 * st.base_radii[0])  # T_s = N F r_bs
    assert np.allclose(sol.sharing.sun_forces, F, rtol=1e-10)
    assert np.allclose(sol.sharing.ring_forces, F, rtol=1e-10)  # free planet: equal
    assert sol.sharing.K_gamma == pytest.approx(1.0, abs=1e-12)
    # each pin carries the two mesh forces' tangential components: 2 F cos(alpha)
    assert np.allclose(-sol.sharing.pin_forces[:, 1], 2 * F * math.cos(st.alpha_s), rtol=1e-10)
    # torque balance: T_c = -(T_s + T_r), T_r = N F r_br
    T_r = 4 * F * st.base_radii[1]
    sf = StageForces(cfg)
    assert sf.torques[2] == pytest.approx(-(200.0 + T_r), rel=1e-12)


@pytest.mark.parametrize("N", [3, 4])
def test_pin_error_with_fixed_sun_follows_the_closed_form(N):
    """Central members held in translation: F_n = F_mean + B (e_tn - mean e_t) exactly
    (sun, ring and carrier rotations are set by the totals only; see
    :func:`_pin_error_coefficient`). Bearings of 1e15 N/m leave translations of
    ~1e-12 m, 1e-6 of the shift."""
    e = [10e-6] + [0.0] * (N - 1)
    rigid = dict(bearing=dict(k=1e15))
    cfg = config(N, sun=rigid, ring=rigid, carrier=rigid,
                 planet=dict(pin_errors=[[v, 0.0] for v in e]))  # fmt: skip
    st = cfg.planetary[0]
    sol = static_solution(cfg, carrier_speed=0.0)
    F0 = 200.0 / (N * st.base_radii[0])
    B = _pin_error_coefficient(st)
    e = np.array(e)
    want = F0 + B * (e - e.mean())
    assert np.all(want > 0)  # all in contact: the closed form holds
    assert np.allclose(sol.sharing.sun_forces, want, rtol=1e-5)
    assert sol.sharing.K_gamma > 1.05
    # a floating sun (no bearing stiffness): its translation t_sn . X_s acts on planet n's
    # load like a sun rotation, and the sun's force balance sum F_n t_sn = 0 fixes it.
    # Three planets: any mean-free pin error is absorbed, equal sharing. Four planets:
    # t_s1 = -t_s3 and t_s2 = -t_s4 are orthogonal pairs, so opposite planets share their
    # pair's load equally and the other pair is untouched.
    floating = config(N, sun=dict(bearing=dict(k=0.0)), ring=rigid, carrier=rigid,
                      planet=dict(pin_errors=[[v, 0.0] for v in e]))  # fmt: skip
    sf = static_solution(floating, carrier_speed=0.0).sharing
    if N == 3:
        assert np.allclose(sf.sun_forces, F0, rtol=1e-9)
        assert sf.K_gamma == pytest.approx(1.0, abs=1e-9)
    else:
        pair = F0 + B * (np.array([e[0] + e[2], e[1] + e[3]] * 2) / 2 - e.mean())
        assert np.allclose(sf.sun_forces, pair, rtol=1e-5)
        assert sf.sun_forces.min() > sol.sharing.sun_forces.min() * 1.1


def test_pin_error_can_unload_a_planet():
    """A pin error larger than the static deflection takes planet 1 out of contact: its
    mesh forces are zero (the dead zone), the others carry the torque."""
    rigid = dict(bearing=dict(k=1e15))
    cfg = config(4, sun=rigid, ring=rigid, carrier=rigid,
                 planet=dict(pin_errors=[[500e-6, 0], [0, 0], [0, 0], [0, 0]]),
                 sun_mesh=dict(backlash=1e-3), ring_mesh=dict(backlash=1e-3))  # fmt: skip
    sol = static_solution(cfg, carrier_speed=0.0)
    st = cfg.planetary[0]
    assert sol.sharing.sun_forces[0] == 0.0 and sol.sharing.ring_forces[0] == 0.0
    # 1e-7: the round-off of the residual with 1e15 N/m supports (~1e-5 N)
    assert sol.sharing.sun_forces.sum() * st.base_radii[0] == pytest.approx(200.0, rel=1e-7)


# ---- counting rule of the mesh harmonics ----------------------------------------------------


def _harmonic_response(st, l, omega_m):
    """Steady response of the lumped linear model to the l-th harmonic of the
    transmission error (1 um on every mesh, each at its phase): mesh k's error
    ``e cos(l (omega_m t - 2 pi gamma_k))`` acts as ``k_k e v_k``."""
    from gearmbs.planetary.lumped import deflection_vectors

    S = stage_matrices(st)
    Vs, Vr, _, _ = deflection_vectors(st)
    V = np.vstack([Vs, Vr])
    km = [st.sun_mesh.stiffness] * st.planets + [st.ring_mesh.stiffness] * st.planets
    g = np.array(list(st.mesh_phases().values()))
    f = (np.array(km)[:, None] * V * 1e-6 * np.exp(-2j * math.pi * l * g)[:, None]).sum(0)
    w = l * omega_m
    x = np.linalg.solve(S.K - w**2 * S.M + 1j * w * S.C, f)
    return S, x


@pytest.mark.parametrize("l, kind", [(1, "translational"), (2, "planet"), (4, "rotational")])
def test_counting_rule_forced_response(l, kind):
    """Four equally spaced planets, z_s = 31: harmonic l excites rotational modes only if
    l z_s / N is an integer (l = 4), translational only if (l z_s +- 1) / N is (l = 1:
    32 / 4), planet modes otherwise (l = 2). The central members' bearing forces (x, y)
    vanish except for translational excitation, their torsional reactions except for
    rotational excitation; planet modes leave every central member still."""
    st = stage(4, teeth=(31, 19, 69), sun_mesh=dict(damping_ratio=0.05),
               ring_mesh=dict(damping_ratio=0.05))  # fmt: skip
    S, x = _harmonic_response(st, l, omega_m=3000.0)
    scale = np.abs(x).max()
    trans = np.abs(x[[0, 1, 3, 4, 6, 7]]).max() / scale
    rot = np.abs(x[[2, 5, 8]]).max() / scale
    zero = 1e-12  # round-off of the solve relative to the response
    if kind == "rotational":
        assert trans < zero and rot > 1e-3
    elif kind == "translational":
        assert rot < zero and trans > 1e-3
    else:
        assert trans < zero and rot < zero
    # the in-phase option puts every harmonic on the rotational modes
    S, x = _harmonic_response(stage(4, teeth=(31, 19, 69), phasing="in-phase"), l, 3000.0)
    assert np.abs(x[[0, 1, 3, 4, 6, 7]]).max() < zero * np.abs(x).max()


# ---- exudyn and the standalone solver -------------------------------------------------------


def test_exudyn_modes_and_campbell_against_the_lumped_model():
    """exudyn's linearisation (planets as bodies on the turning carrier, Coriolis from its
    rigid-body dynamics, brought to the carrier frame by q = R(W t) T x) against the
    hand-written gyroscopic model M, W G, K - W^2 K_Omega. The tolerance 1e-6 covers the
    numerical differentiation of the user functions (relative step 1e-5, 5e-9 measured)."""
    import gearmbs as gm
    from gearmbs.planetary.lumped import lumped_campbell

    cfg = config(3)
    m = gm.mbs.GearboxModel(cfg)
    st = cfg.planetary[0]
    me, ml = m.modes(), lumped_modes(st)
    assert np.allclose(me.omega, ml.omega, rtol=1e-6, atol=0)
    assert me.kind == ml.kind
    W = [0.0, 150.0, 400.0]
    ce, cl = m.campbell(W), lumped_campbell(st, W)
    assert np.allclose(ce.frequencies, cl.frequencies, rtol=1e-6, atol=0)
    # the carrier speed matters here far beyond the tolerance
    assert np.abs(cl.frequencies[2] / cl.frequencies[0] - 1).max() > 1e-2
    assert m.mesh_phases() == st.mesh_phases()


def _nonlinear_case(**op):
    # light load, large stiffness variation and backlash, started undeflected: impacts and
    # tooth separation in the first mesh periods; planet 1's pin error (40 um forward, see
    # the closed form above: about -1400 N on 120 N per planet) puts its meshes on the
    # back side
    mesh = dict(stiffness_harmonics=[[2.0e8, 0.0]], backlash=5e-6, damping_ratio=0.02)
    return config(4, ring=dict(torsional_stiffness=1e8), sun_mesh=mesh, ring_mesh=mesh,
                  planet=dict(pin_errors=[[40e-6, 0], [0, 0], [0, 1e-6], [0, 0]]),
                  op=dict(OP, input_torque=20.0, input_speed=200.0, **op))  # fmt: skip


def test_exudyn_against_the_standalone_solver_at_equal_steps(tmp_path):
    """Both classical RK4 at the same step with the same forces: they differ by the
    round-off of the codes, amplified through the impacts (measured on the mesh forces over
    12 periods of separation and back-side contact: 2e-10 against the NumPy solver, 1e-8
    against the compiled one, whose tables round the phases differently; 1e-7 allowed)."""
    import gearmbs as gm
    from gearmbs.planetary.dynamics import simulate_stage

    cfg = _nonlinear_case()
    kw = dict(periods=12, transient=0, steps_per_period=48)
    m = gm.mbs.GearboxModel(cfg, preload=False)
    r1 = m.simulate(**kw)
    r2 = simulate_stage(cfg, preload=False, **kw)
    F1, F2 = (np.array(list(r.mesh_force.values())) for r in (r1, r2))
    assert np.abs(F1 - F2).max() < 1e-7 * np.abs(F2).max()  # compiled kernel
    F3 = np.array(list(simulate_stage(cfg, preload=False, method="numpy", **kw).mesh_force.values()))
    assert np.abs(F1 - F3).max() < 1e-7 * np.abs(F3).max()  # the Python forces
    st = cfg.planetary[0]
    d = np.array(list(r2.delta.values()))
    b = st.sun_mesh.backlash
    assert (np.abs(d) < b).any(axis=1).sum() >= 4  # separation on several meshes
    assert (d < -b).any()  # back-side contact
    assert set(r1.theta) == set(st.member_names) and set(r1.bearing_forces) == set(st.member_names)
    assert "stage.sun-planet2" in r1.mesh_force
    from gearmbs.io import load_npz

    r1.to_npz(tmp_path / "run.npz")
    arrays, meta = load_npz(tmp_path / "run.npz")
    assert np.array_equal(arrays["mesh_force"], F1) and meta["mesh_names"] == list(r1.mesh_names)


def test_rotational_harmonic_keeps_the_central_members_centred():
    """Equally spaced planets and a harmonic with l z_s / N integer (z_s = 30, N = 5:
    every harmonic): the stage is invariant under a turn by 2 pi / N with the planets
    relabelled, so from the symmetric static start the central members never translate,
    in the nonlinear model with the turning carrier too; the bearing forces stay at
    round-off of the mesh forces."""
    from gearmbs.planetary.dynamics import simulate_stage

    mesh = dict(stiffness_harmonics=[[1.0e8, 0.3]], error=[[2e-6, 0.0]], damping_ratio=0.02)
    cfg = config(5, ring=dict(torsional_stiffness=1e8), sun_mesh=mesh, ring_mesh=mesh,
                 op=dict(OP, input_speed=200.0))  # fmt: skip
    r = simulate_stage(cfg, periods=6, transient=0, steps_per_period=48)
    F = np.abs(np.array(list(r.mesh_force.values()))).max()
    for name in ("stage.sun", "stage.ring", "stage.carrier"):
        assert np.abs(r.bearing_forces[name]).max() < 1e-9 * F
    F_all = np.array(list(r.mesh_force.values()))
    assert np.ptp(F_all[:5], axis=0).max() < 1e-9 * F  # every planet alike


def _energy_drift(cfg, steps_per_period, periods):
    import gearmbs as gm
    from gearmbs.pair.backlash import dead_zone

    b = gm.lateral.simulate_lateral_batch(cfg, None, periods=periods, transient=0,
                                          steps_per_period=steps_per_period, preload=False)  # fmt: skip
    r = b.result(0)
    st = cfg.planetary[0]
    q, v = r.coordinates, r.velocities
    m = np.array([x for mm in [st.sun, st.ring, st.carrier] + [st.planet] * 4
                  for x in (mm.mass, mm.mass, mm.polar_inertia)])  # fmt: skip
    kinetic = 0.5 * (v**2 * m).sum(1)
    d = np.array(list(r.delta.values()))
    bl = st.sun_mesh.backlash
    elastic = 0.5 * 5e8 * (dead_zone(d, bl) ** 2).sum(0)
    elastic += 0.5 * 1e8 * (r.pin_deflections**2).sum((1, 2))
    for j, mm in enumerate((st.sun, st.ring, st.carrier)):
        elastic += 0.5 * 1e8 * (q[:, 3 * j:3 * j + 2] ** 2).sum(1)
        elastic += 0.5 * mm.torsional_stiffness * q[:, 3 * j + 2] ** 2
    work = q[:, [2, 5, 8]] @ r.forces.torques
    E = kinetic + elastic - work
    assert bl == 0 or (np.abs(d) < bl).any()  # impacts happen
    assert b.mesh_force.shape == (1, 8, periods * steps_per_period + 1)
    return np.abs(E - E[0]).max() / elastic.max()


def test_energy_balance_on_the_turning_carrier():
    """Undamped stage with constant mesh stiffness, a pin error and the carrier turning:
    kinetic + elastic - work of the torques is constant. The elastic energies are the
    test's own: k f(d)^2 / 2 per mesh (f the dead zone), k_p |w|^2 / 2 per pin, X^T K X / 2
    and k_t theta^2 / 2 per support. What remains is RK4's error: without backlash it falls
    at the step's fourth power or faster (5.0 measured: 1.1e-4, 3.6e-6, 1.1e-7 at 96, 192,
    384 steps), which a wrong carrier-angle term in the forces would not allow. With
    backlash impacts the kinks cost accuracy (4.4e-4 measured at 192 steps). Run through
    ``simulate_lateral_batch``, which dispatches stages to the standalone solver."""
    def cfg(bl, pe):
        mesh = dict(backlash=bl, damping_ratio=0.0)  # undamped (the default is 0.05)
        return config(4, ring=dict(torsional_stiffness=1e8), sun_mesh=mesh, ring_mesh=mesh,
                      planet=dict(pin_errors=[[pe, 0], [0, 0], [0, 0], [0, 0]]),
                      op=dict(OP, input_torque=50.0, input_speed=300.0))  # fmt: skip

    coarse, fine = _energy_drift(cfg(0.0, 20e-6), 96, 3), _energy_drift(cfg(0.0, 20e-6), 192, 3)
    assert fine < 1e-5
    assert coarse / fine > 2**4
    assert _energy_drift(cfg(5e-6, 0.0), 192, 3) < 1e-3


def test_compiled_solver_equals_the_python_forces():
    """The numba kernel against the step-by-step NumPy RK4 over the Python forces (the
    ones exudyn calls), smooth response with a pin error on five planets: equal to the
    round-off of the absolute angles (the deflections are differences of r_b theta ~ 0.5 m
    terms: eps * 0.5 m / 1 um ~ 1e-10 of the force; 5e-11 measured)."""
    from gearmbs.planetary.dynamics import simulate_stage

    mesh = dict(stiffness_harmonics=[[1.0e8, 0.3]], error=[[2e-6, 0.0]], damping_ratio=0.02)
    cfg = config(5, ring=dict(torsional_stiffness=1e8), sun_mesh=mesh, ring_mesh=mesh,
                 op=dict(OP, input_speed=200.0),
                 planet=dict(pin_errors=[[5e-6, 0]] + [[0, 0]] * 4))  # fmt: skip
    kw = dict(periods=6, transient=0, steps_per_period=48)
    r1, r2 = simulate_stage(cfg, method="compiled", **kw), simulate_stage(cfg, method="numpy", **kw)
    F1, F2 = (np.array(list(r.mesh_force.values())) for r in (r1, r2))
    assert np.abs(F1 - F2).max() < 1e-9 * np.abs(F2).max()
    with pytest.raises(GearParameterError):
        simulate_stage(cfg, method="fortran", **kw)


def test_cli_modes_and_clear_errors_elsewhere(tmp_path):
    """``gearmbs gearbox STAGE.toml modes`` writes the mode table of the stage; the linear
    assembly of parallel-axis gearboxes refuses a stage with a one-line error."""
    import gearmbs as gm
    from gearmbs.cli import main

    toml = Path(__file__).resolve().parents[1] / "examples" / "planetary_stage.toml"
    assert main(["gearbox", str(toml), "modes", "--out", str(tmp_path / "m")]) == 0
    text = (tmp_path / "m" / "modes.txt").read_text()
    assert "rotational" in text and "translational" in text and "planet" in text
    cfg = GearboxConfig.from_toml(toml)
    with pytest.raises(GearParameterError) as exc:
        gm.gearbox.assembly.assemble(cfg)
    assert exc.value.name == "config.planetary"


def test_two_unequally_spaced_planets_on_anisotropic_bearings_in_exudyn():
    """No symmetry left (two planets at 0 and 168.75 deg, carrier bearing kxx != kyy): exudyn's
    linearisation still equals the lumped model (1e-6, as above), and the structure is
    gone (coupled modes, no degenerate pairs)."""
    import gearmbs as gm

    cfg = config(2, teeth=(24, 24, 72), planet_angles=[0, 168.75],
                 carrier=dict(bearing=dict(kxx=2e8, kyy=1e8)), op={})  # fmt: skip
    me, ml = gm.mbs.GearboxModel(cfg).modes(), lumped_modes(cfg.planetary[0])
    assert np.allclose(me.omega, ml.omega, rtol=1e-6, atol=0)
    assert ml.kind.count("coupled") > len(ml.kind) // 2
    assert np.min(np.diff(ml.omega) / ml.omega[1:]) > 1e-6


def test_dynamic_load_shares_follow_the_static_ones():
    """Pin error on planet 1, constant mesh stiffness, damped: after the transient the
    response is the steady state on the turning carrier, whose time-averaged planet loads
    equal the static solution at that carrier speed (centrifugal terms included) up to the
    second-order geometry of the absolute model (turning pin loads, ~ static deflection /
    carrier radius = 3e-5; 1e-3 allowed)."""
    from gearmbs.planetary.dynamics import simulate_stage

    mesh = dict(damping_ratio=0.05)
    cfg = config(4, ring=dict(torsional_stiffness=1e8), sun_mesh=mesh, ring_mesh=mesh,
                 sun=dict(bearing=dict(k=1e8, c=2e3)), carrier=dict(bearing=dict(k=1e8, c=2e3)),
                 planet=dict(pin_errors=[[10e-6, 0]] + [[0, 0]] * 3, bearing=dict(k=1e8, c=2e3)),
                 op=dict(OP, input_speed=200.0))  # fmt: skip
    r = simulate_stage(cfg, periods=20, transient=200, steps_per_period=48)
    static = static_solution(cfg).sharing
    assert static.K_gamma > 1.05
    assert np.allclose(r.load_sharing.shares, static.shares, rtol=0, atol=1e-3)
    assert r.load_sharing.K_gamma == pytest.approx(static.K_gamma, rel=1e-3)
    # the pins' mean forces (spring and damper, carrier frame; centrifugal radial part
    # m_p W^2 a included) likewise
    pins = np.array([r.bearing_forces[f"stage.planet{n}"].mean(0) for n in range(1, 5)])
    assert np.abs(pins - static.pin_forces).max() < 1e-3 * np.abs(static.pin_forces).max()
    W, a = StageForces(cfg).speeds["carrier"], cfg.planetary[0].carrier.pitch_radius
    assert np.allclose(static.pin_forces[:, 0], -1.0 * W**2 * a, rtol=1e-3)


# ---- harmonic balance -------------------------------------------------------------------------


def _hb_case(N=4):
    mesh = dict(stiffness_harmonics=[[1.0e8, 0.3]], error=[[2e-6, 0.0]], damping_ratio=0.05)
    brg = dict(bearing=dict(k=1e8, c=2e3))
    return config(N, ring=dict(torsional_stiffness=1e8, torsional_damping=20.0,
                               bearing=dict(k=1e8, c=2e3)),
                  sun=brg, carrier=brg, sun_mesh=mesh, ring_mesh=mesh,
                  planet=dict(pin_errors=[[5e-6, 0]] + [[0, 0]] * (N - 1),
                              bearing=dict(k=1e8, c=2e3)),
                  op=dict(OP, input_speed=200.0))  # fmt: skip


def test_harmonic_balance_orbit_solves_the_time_equations():
    """All eight meshes at the one mesh frequency with their phases, a pin error, the
    carrier turning (gyroscopic and centripetal terms). Started on the HB orbit, RK4 of the
    same carrier-frame equations stays on it to its own step error: the deviation after
    three periods falls at about h^4 (measured 16x per halving) and is small; the orbit is
    stable (Floquet multipliers inside the unit circle)."""
    from gearmbs.planetary.harmonic import lumped_time_response, stage_orbit

    cfg = _hb_case()
    orbit = stage_orbit(cfg, harmonics=10)
    assert orbit.residual < 1e-10
    y0, v0 = orbit.state(np.array([0.0]))
    errs = []
    for spp in (48, 96):
        t, y, _ = lumped_time_response(cfg, 3, steps_per_period=spp, y0=(y0[0], v0[0]))
        yh, _ = orbit.state(t)
        errs.append(np.abs(y - yh).max() / np.abs(yh - yh.mean(0)).max())
    assert errs[1] < 1e-4 and errs[0] / errs[1] > 10
    assert orbit.stable and np.abs(orbit.multipliers).max() < 0.95


def test_frequency_response_hb_dispatches_stages():
    """``gm.frequency_response_hb(config, "Omega", a, b)`` follows the stage's orbits (one
    mesh frequency for all meshes); each point is the orbit :func:`stage_orbit` finds at
    that input speed (to Newton's tolerance)."""
    import dataclasses

    import gearmbs as gm
    from gearmbs.planetary.harmonic import stage_orbit

    cfg = _hb_case(3)
    br = gm.frequency_response_hb(cfg, "Omega", 0.30, 0.32, harmonics=4, step=0.02)
    assert len(br.values) == 2 and br.stable.all()
    op = dataclasses.replace(cfg.operation, input_speed=float(br.input_speed[1]))
    direct = stage_orbit(dataclasses.replace(cfg, operation=op), harmonics=4)
    c = br.orbits[1].coefficients
    assert np.abs(direct.coefficients - c).max() < 1e-8 * np.abs(c).max()
    assert br.peak_to_peak.shape == (6, 2)


def test_carrier_input_sun_output_loads_the_coast_side():
    """Wind-turbine arrangement (carrier input, ring held, sun output): the planets drive
    the sun, the sun meshes are loaded negatively, and the shares and K_gamma follow the
    load's sense (closed form: F = -T_sun / (N r_bs) per planet, T_sun = T_c z_s / (z_s + z_r)).
    exudyn and the compiled solver agree at equal steps."""
    import gearmbs as gm
    from gearmbs.planetary.dynamics import simulate_stage

    op = dict(input="stage.carrier", load="stage.sun", input_torque=300.0, input_speed=50.0)
    cfg = config(4, op=op, ring=dict(torsional_stiffness=1e8),
                 planet=dict(pin_errors=[[5e-6, 0]] + [[0, 0]] * 3))  # fmt: skip
    st = cfg.planetary[0]
    sf = StageForces(cfg)
    assert sf.torques[0] == pytest.approx(-300.0 * 30 / 100, rel=1e-12)
    sol = static_solution(cfg, carrier_speed=0.0)
    F = sol.sharing.sun_forces
    assert F.sum() == pytest.approx(-90.0 / st.base_radii[0], rel=1e-10)
    assert sol.sharing.K_gamma > 1.0 and sol.sharing.shares.sum() == pytest.approx(1.0)
    kw = dict(periods=3, transient=2, steps_per_period=48)
    r1 = gm.mbs.GearboxModel(cfg).simulate(**kw)
    r2 = simulate_stage(cfg, **kw)
    F1, F2 = (np.array(list(r.mesh_force.values())) for r in (r1, r2))
    assert np.abs(F1 - F2).max() < 1e-8 * np.abs(F2).max()
    assert r2.K_gamma_peak >= 1.0


def test_planet_overlap_threshold():
    """Two planets at 0 and theta overlap when their centre distance 2 a sin(theta / 2)
    is below the tip diameter d_p + 2 m (a = 75 mm, d_p + 2 m = 66 mm: theta < 52.2 deg).
    On the 3.6 deg assembly grid of z_s + z_r = 100: 50.4 deg is refused, 54 deg accepted."""
    a, tip = 3e-3 * 50 / 2, 3e-3 * (20 + 2)
    assert 2 * a * math.sin(math.radians(50.4) / 2) < tip < 2 * a * math.sin(math.radians(54.0) / 2)
    with pytest.raises(GearParameterError) as exc:
        stage(2, teeth=(30, 20, 70), planet_angles=[0.0, 50.4])
    assert exc.value.name == "planetary[stage].planet_angles"
    assert stage(2, teeth=(30, 20, 70), planet_angles=[0.0, 54.0]).planets == 2
