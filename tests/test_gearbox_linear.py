"""Gearbox linear answers against matrices built by hand from the notes' equations.

The lumped lateral-torsional pair (gears on bearing springs, q = [x1, y1, th1, x2, y2,
th2]) is written out here from ``shared/notes/lateral-torsional.md`` without the
package's helpers: drive line ``n = (sin(alpha - psi), cos(alpha - psi))``, coast line
``n_c = R(psi) (sin alpha, -cos alpha)``, ``v = [n, rb1, -n, rb2]``,
``v_c = [n_c, -rb1, -n_c, -rb2]``, ``K = K_b + km w w^T`` with w the loaded flank's line,
solved with ``scipy.linalg.eig`` (the general problem). Against them: ``modes()`` of the
NumPy assembly and of the exudyn model, exudyn's ``linearized()``, the static state and
bearing reactions, the preload as an equilibrium of the nonlinear model, the rigid-mode
count and Poisson's ratio.
"""

import math
import warnings

import numpy as np
import pytest
import scipy.linalg as sla

import gearmbs as gm
from gearmbs.gearbox.assembly import SoftModeWarning, assemble, campbell, modes
from gearmbs.gearbox.beam import simply_supported_frequencies, section, timoshenko_element
from gearmbs.gearbox import GearboxConfig, lumped_pair_config
from gearmbs.lateral import simulate_lateral

SEED = gm.presets.seed_paper()
ALPHA = math.radians(20.0)
RB1 = 0.5 * 2.5e-3 * 62 * math.cos(ALPHA)
RB2 = 0.5 * 2.5e-3 * 42 * math.cos(ALPHA)
CROSS = ({"kxx": 8e8, "kyy": 5e8, "kxy": 5e7, "kyx": -5e7}, {"kxx": 6e8, "kyy": 4e8})


def _lines(psi_deg):
    psi = math.radians(psi_deg)
    n = np.array([math.sin(ALPHA - psi), math.cos(ALPHA - psi)])
    c, s = math.cos(psi), math.sin(psi)
    nc = np.array([c * math.sin(ALPHA) + s * math.cos(ALPHA),
                   s * math.sin(ALPHA) - c * math.cos(ALPHA)])  # fmt: skip
    v = np.array([n[0], n[1], RB1, -n[0], -n[1], RB2])
    vc = np.array([nc[0], nc[1], -RB1, -nc[0], -nc[1], -RB2])
    return n, nc, v, vc


def _hand_pair(cfg, bearings, psi_deg, flank):
    """M, K_b, K of the lumped pair written out from the notes, in contact along the line
    `flank`: ``"n"`` (v) or ``"nc"`` (v_c)."""
    g1, g2 = cfg.gears
    M = np.diag([g1.mass, g1.mass, SEED.gear1.inertia, g2.mass, g2.mass, SEED.gear2.inertia])
    Kb = np.zeros((6, 6))
    for j, b in enumerate(bearings):
        Kb[3 * j:3 * j + 2, 3 * j:3 * j + 2] = [[b["kxx"], b.get("kxy", 0.0)],
                                                [b.get("kyx", 0.0), b["kyy"]]]  # fmt: skip
    _, _, v, vc = _lines(psi_deg)
    w = {"n": v, "nc": vc}[flank]
    return M, Kb, Kb + SEED.km * np.outer(w, w)


def _hand_omega(M, K, rigid=1):
    """Natural frequencies Re sqrt(lambda) of the general problem, rigid roots left out."""
    lam = sla.eig(K, M, right=False)
    lam = lam[np.argsort(np.abs(lam))][rigid:]
    w = np.sqrt(lam.astype(complex)).real
    return np.sort(w)


def _pair(bearings=CROSS, psi=35.0, flanks="two", **operation):
    d = lumped_pair_config(SEED, bearings, orientation=psi, flanks=flanks).to_dict()
    if operation:
        d["operation"] = dict(input_speed=SEED.input_speed, **operation)
    return GearboxConfig.from_dict(d)


# ---- cross-coupled bearings: the general eigenproblem ------------------------------------


def test_cross_coupled_modes_solve_the_general_problem():
    # kxy = -kyx = 5e7: the symmetric solver read one triangle, 2.3-3.9 % off; the general
    # problem on the hand-built matrices is the answer (round-off 1e-12 of these roots)
    cfg = _pair()
    M, _, K = _hand_pair(cfg, CROSS, 35.0, "n")
    ref = _hand_omega(M, K)
    md = modes(assemble(cfg))
    assert not md.is_complex and md.rigid == 1
    assert np.allclose(md.omega, ref, rtol=1e-10, atol=0)
    exu = gm.mbs.GearboxModel(cfg, mesh="linear").modes()
    assert np.allclose(exu.omega, ref, rtol=1e-9, atol=0)
    # the coupling matters at this size: the symmetrised lower triangle is percent off
    low = np.tril(K) + np.tril(K, -1).T
    assert np.max(np.abs(_hand_omega(M, low) / ref - 1)) > 0.01


def test_strong_circulatory_coupling_gives_complex_modes_and_says_so():
    # kxy = -kyx = 3e8 on isotropic 6e8 bearings: two pairs of eigenvalues of (K, M)
    # are complex conjugate (the hand-built problem says so, and how many)
    b = ({"kxx": 6e8, "kyy": 6e8, "kxy": 3e8, "kyx": -3e8},) * 2
    cfg = _pair(b, psi=0.0)
    M, _, K = _hand_pair(cfg, b, 0.0, "n")
    lam = sla.eig(K, M, right=False)
    lam = lam[np.argsort(np.abs(lam))][1:]
    n_complex = int(np.sum(np.abs(lam.imag) > 1e-6 * np.abs(lam)))
    assert n_complex == 4
    md = modes(assemble(cfg))
    assert md.is_complex and "complex" in md.note
    # conjugates share their real part: match each root to its nearest, no ordering
    got = md.eigenvalues
    assert len(got) == len(lam)
    dist = np.abs(got[:, None] - lam[None, :]) / np.abs(lam)[None, :]
    assert dist.min(axis=0).max() < 1e-10 and dist.min(axis=1).max() < 1e-10
    assert np.allclose(md.omega, np.sort(np.sqrt(lam).real), rtol=1e-10)
    # complex shapes, mass-normalised: phi^H M phi = 1 on the free coordinates
    a = assemble(cfg)
    phi = md.shapes[a.free]
    assert np.allclose(np.real(np.einsum("ij,ik,kj->j", phi.conj(), a.reduced(a.M), phi)), 1.0)


# ---- reversed load: the coast flank carries it -------------------------------------------


# reversed load, and the line that carries it. A negative input torque turns the
# torque on gear 1 clockwise: the mesh pushes it back along n_c. With the input on gear 2
# the train runs the other way (the input turns counter-clockwise by convention) and the
# load on gear 1 turns counter-clockwise: the mesh pushes it along n, the notes' drive
# line, which is the coast line of the code's convention (its lines follow the senses)
REVERSED = {
    "negative torque": (dict(input_torque=-SEED.T1), "nc"),
    "input on the driven gear": (dict(input="gear2", load="gear1", load_torque=SEED.T1,
                                      input_torque=SEED.T1 * 42 / 62), "n"),
}  # fmt: skip


@pytest.mark.parametrize("flanks", ["two", "single"])
@pytest.mark.parametrize("case", list(REVERSED))
def test_reversed_load_modes_and_linearisation_use_the_coast_line(case, flanks):
    # K = K_b + km w w^T along the loaded line: 5-17 % away from the other line's answer
    operation, line = REVERSED[case]
    cfg = _pair(flanks=flanks, **operation)
    a = assemble(cfg)
    assert [mv.loaded for mv in a.meshes] == ["coast"]
    M, _, Kc = _hand_pair(cfg, CROSS, 35.0, line)
    ref = _hand_omega(M, Kc)
    assert np.allclose(modes(a).omega, ref, rtol=1e-10, atol=0)
    other = _hand_omega(*_hand_pair(cfg, CROSS, 35.0, {"n": "nc", "nc": "n"}[line])[::2])
    assert np.max(np.abs(other / ref - 1)) > 0.05
    if flanks == "two":
        model = gm.mbs.GearboxModel(cfg, mesh="linear")
        assert np.allclose(model.modes().omega, ref, rtol=1e-9, atol=0)
        _, K, _ = model.linearized()
        assert np.allclose(K, Kc, rtol=0, atol=1e-9 * np.abs(Kc).max())


@pytest.mark.parametrize("flanks", ["two", "single"])
@pytest.mark.parametrize("case", list(REVERSED))
def test_reversed_load_static_reactions_and_preload_on_the_coast_flank(case, flanks):
    # the contact force F = T1 / rb1 acts as -F w_n on gear 1 and +F w_n on gear 2 (w_n
    # the loaded line's unit vector): u1 = -F K_b1^-1 w_n, u2 = +F K_b2^-1 w_n; the loaded
    # flank touches beyond the backlash by F / km (q_c = delta_c + e, the notes) and the
    # other flank is open: an equilibrium of the nonlinear model, no start jolt
    operation, line = REVERSED[case]
    cfg = _pair(flanks=flanks, **operation)
    a = assemble(cfg)
    q = a.static_state()[a.free]
    n, nc, v, vc = _lines(35.0)
    wn, w, w_open = (nc, vc, v) if line == "nc" else (n, v, vc)
    F = SEED.T1 / RB1
    for j, sign in ((0, -1.0), (1, 1.0)):
        Kb = np.array(cfg.bearings[j].K)
        assert np.allclose(q[3 * j:3 * j + 2], sign * F * np.linalg.solve(Kb, wn),
                           rtol=1e-9, atol=0)  # fmt: skip
    m = cfg.meshes[0]
    assert w @ q + m.error_mean - m.backlash == pytest.approx(F / SEED.km, rel=1e-9)
    assert w_open @ q - m.error_mean < m.backlash
    assert a.mesh_forces(a.static_state())[0] == pytest.approx(-F, rel=1e-9)


def test_the_reversed_preload_is_an_equilibrium_of_the_nonlinear_run():
    # no stiffness or error harmonics, input on the driven gear: started from the
    # preload the pair turns at constant speed and the coast deflection stays put
    # (to the round-off of the growing angles, far below 1e-9 of F_c / km); a preload
    # inside the backlash (the drive-line answer) would start in free flight
    d = _pair(**REVERSED["input on the driven gear"][0]).to_dict()
    d["meshes"][0].update(stiffness_harmonics=[], error=[], phase="time")
    d["operation"]["input_speed"] = 300.0
    cfg = GearboxConfig.from_dict(d)
    r = simulate_lateral(cfg, periods=4, transient=0, steps_per_period=64)
    _, _, v, _ = _lines(35.0)
    free = assemble(cfg).free
    dc = r.coordinates[:, free] @ v
    scale = SEED.T1 / RB1 / SEED.km
    assert np.ptp(dc) < 1e-9 * scale
    assert dc[0] + SEED.error_mean - SEED.b == pytest.approx(scale, rel=1e-9)


def test_static_bearing_reactions_on_the_drive_line():
    # the drive line written out (not the code's mesh_geometry): u1 = -F K_b1^-1 n,
    # u2 = +F K_b2^-1 n, F = T1 / rb1; the radial part of n points from gear 1 to gear 2
    # (sin alpha > 0), so the bearings push the gears apart
    cfg = _pair(CROSS, 35.0)
    a = assemble(cfg)
    q = a.static_state()[a.free]
    n, _, _, _ = _lines(35.0)
    F = SEED.T1 / RB1
    assert F == pytest.approx(SEED.Fm, rel=1e-12)
    for j, sign in ((0, -1.0), (1, 1.0)):
        Kb = np.array(cfg.bearings[j].K)
        u = q[3 * j:3 * j + 2]
        assert np.allclose(u, sign * F * np.linalg.solve(Kb, n), rtol=1e-9, atol=0)
        # the housing's reaction K u, along the line of centres (35 deg): -/+ F sin alpha
        e = np.array([math.cos(math.radians(35)), math.sin(math.radians(35))])
        assert (Kb @ u) @ e == pytest.approx(sign * F * math.sin(ALPHA), rel=1e-9)


# ---- rigid modes from the kinematics, soft modes, Poisson's ratio --------------------------


def _shaft(bearings, G=8.077e10, elements=8, gear=True):
    L = 0.5
    return dict(shafts=[dict(name="s", length=L, outer_diameter=0.04, elements=elements, G=G)],
                gears=[dict(name="d", shaft="s", position=0.3, teeth=40, module=0.003, mass=3.0,
                            polar_inertia=0.01, diametral_inertia=0.005)] if gear else [],
                bearings=[dict(name=f"b{i}", shaft="s", position=p, **k)
                          for i, (p, k) in enumerate(bearings)])  # fmt: skip


def test_rigid_modes_are_the_ones_the_kinematics_predict():
    # one bearing (x, y held at z = 0, axial held there): spin and two tilts about the
    # bearing are free, 3 rigid modes; two bearings: the spin only; the lumped pair: the
    # train's rotation only
    k = dict(kxx=1e8, kyy=1e8)
    for bearings, count in (([(0.0, k)], 3), ([(0.0, k), (0.5, k)], 1)):
        a = assemble(_shaft(bearings))
        with warnings.catch_warnings():
            warnings.simplefilter("error", SoftModeWarning)
            md = modes(a)
        assert a.rigid_modes().shape[1] == count and md.rigid == count
        assert len(md.omega) == len(a.free) - count and np.all(md.omega > 1.0)
        # the remaining roots are the nonzero roots of the whole problem (its rigid roots
        # are round-off, eps lambda_max, about 1e-4 here against lambda_1 = 1e5)
        lam = np.sort(sla.eigvalsh(a.reduced(a.K), a.reduced(a.M)))
        assert np.all(np.abs(lam[:count]) < 1e-6 * lam[count])
        assert np.allclose(md.omega, np.sqrt(lam[count:]), rtol=1e-7, atol=0)
    assert assemble(_pair()).rigid_modes().shape[1] == 1
    # geared: the input shaft on one bearing keeps its tilts (rx, ry) and both spins, and
    # the mesh holds one combination of the four: 3 rigid modes, also under a reversed
    # load (its flank found although K is singular)
    d = _pair().to_dict()
    two = dict(shafts=[dict(name="in", length=0.3, outer_diameter=0.04, elements=3),
                       dict(name="out", length=0.3, outer_diameter=0.05, elements=3)],
               gears=[dict(d["gears"][0], shaft="in", position=0.15),
                      dict(d["gears"][1], shaft="out", position=0.15)],
               bearings=[dict(name="a", shaft="in", position=0.0, **k),
                         dict(name="b", shaft="out", position=0.0, **k),
                         dict(name="c", shaft="out", position=0.3, **k)],
               meshes=d["meshes"], operation=dict(input_torque=-100.0))  # fmt: skip
    a = assemble(two)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SoftModeWarning)
        md = modes(a)
    assert md.rigid == 3 and len(md.omega) == len(a.free) - 3
    assert a.meshes[0].loaded == "coast"


def test_a_very_large_G_keeps_the_bending_modes_and_warns():
    # G = 1e20 switches shear off: the first bending mode is 1e-14 of the torsional
    # eigenvalues (a threshold at 1e-13 dropped it). Kept, with a SoftModeWarning, and
    # equal to the shear-free (Rayleigh) closed form of the pinned shaft within the
    # round-off bound eps lambda_max / lambda (1e-2 on lambda, 5e-3 on omega)
    L, do = 1.0, 0.05
    pin = dict(shaft="s", rigid=True, kxx=0, kyy=0)
    cfg = dict(shafts=[dict(name="s", length=L, outer_diameter=do, elements=16, G=1e20)],
               bearings=[dict(name="a", position=0.0, **pin), dict(name="b", position=L, **pin)])
    with pytest.warns(SoftModeWarning, match="round-off"):
        md = modes(assemble(cfg))
    lat = np.array([w for w, kd in zip(md.omega, md.kind) if kd == "lateral"])
    ref = simply_supported_frequencies(2, L, do, shear=False, rotary_inertia=True)
    assert lat[0] == pytest.approx(ref[0], rel=5e-3)
    assert lat[1] == pytest.approx(ref[0], rel=5e-3)
    assert lat[2] == pytest.approx(ref[1], rel=5e-3)


def test_poisson_is_its_own_key_and_a_large_G_means_no_shear():
    # cantilever tip: w = P L^3 / (3 E I) + P L / (kappa G A); with G = 1e20 the shear
    # part is 1e-10 of the bending part (nu = E / (2 G) - 1 gave kappa -> 0 and 0.4 %)
    L, do, E = 0.2, 0.05, 2.1e11
    _, I_, _ = section(do)
    shaft = GearboxConfig.from_dict(_shaft([(0.0, dict(kxx=1e8, kyy=1e8))], G=1e20)).shafts[0]
    assert shaft.poisson == 0.3
    _, K, _ = timoshenko_element(L, do, E=E, G=shaft.G, poisson=shaft.poisson)
    w = np.linalg.solve(K[np.ix_([6, 10], [6, 10])], [1.0, 0.0])[0]
    assert w == pytest.approx(L**3 / (3 * E * I_), rel=1e-9)
    # G follows from E and poisson when not given
    d = _shaft([(0.0, dict(kxx=1e8, kyy=1e8))])
    d["shafts"][0].pop("G")
    d["shafts"][0]["poisson"] = 0.25
    assert GearboxConfig.from_dict(d).shafts[0].G == pytest.approx(E / 2.5, rel=1e-15)
    d["shafts"][0]["poisson"] = 0.7
    with pytest.raises(gm.GearParameterError, match=r"shafts\[s\]\.poisson"):
        GearboxConfig.from_dict(d)


def test_two_flanks_are_the_default_of_a_gearbox_mesh():
    d = lumped_pair_config(SEED, CROSS).to_dict()
    d["meshes"][0].pop("flanks")
    assert GearboxConfig.from_dict(d).meshes[0].flanks == "two"


def test_campbell_keeps_soft_modes_and_leaves_out_only_predicted_rigid_ones():
    # at rest the Campbell roots are the real modes: the G = 1e20 bending pair stays (a
    # 1e-13 cut on |lambda|^2 dropped it, silently) and warns; a shaft tilting on one
    # bearing has 2 rigid modes beyond the spin (4 zero roots at rest), left out exactly
    L, do = 1.0, 0.05
    pin = dict(shaft="s", rigid=True, kxx=0, kyy=0)
    cfg = dict(shafts=[dict(name="s", length=L, outer_diameter=do, elements=16, G=1e20)],
               bearings=[dict(name="a", position=0.0, **pin), dict(name="b", position=L, **pin)])
    with pytest.warns(SoftModeWarning):
        cb = campbell(assemble(cfg), [0.0])
    ref = simply_supported_frequencies(1, L, do, shear=False, rotary_inertia=True)[0]
    assert cb.frequencies[0][0] == pytest.approx(ref, rel=5e-3)
    assert cb.frequencies[0][1] == pytest.approx(ref, rel=5e-3)
    a = assemble(_shaft([(0.0, dict(kxx=1e8, kyy=1e8))]))
    with warnings.catch_warnings():
        warnings.simplefilter("error", SoftModeWarning)
        md = modes(a)
        cb = campbell(a, [0.0])
    assert cb.frequencies.shape[1] == len(md.omega) == len(a.free) - 3
    assert np.allclose(cb.frequencies[0], md.omega, rtol=1e-8)


@pytest.mark.parametrize("flanks", ["two", "single"])
def test_reversed_load_nonlinear_runs_exudyn_equal_the_standalone_solver(flanks):
    # negative torque, cross-coupled bearings, excitation on: the exudyn Python mesh and
    # the compiled kernel take the same loaded line (the one-line model's coast line) and
    # start from the same preload; same RK4 steps, so they agree to round-off (1e-6 of
    # the peak-to-peak allowed, as the forward-load comparison in test_gearbox.py). A
    # periodic response (largest Lyapunov exponent -5 1/s, two flanks; -21, one line)
    # that leaves contact: the dead zone is exercised
    p = gm.presets.seed_paper(Omega=0.7, T1=-150.0)
    cfg = lumped_pair_config(p, CROSS, orientation=35, flanks=flanks)
    assert assemble(cfg).meshes[0].loaded == "coast"
    e = gm.mbs.GearboxModel(cfg).simulate(periods=4, transient=10, steps_per_period=128)
    s = simulate_lateral(cfg, periods=4, transient=10, steps_per_period=128)
    assert np.max(np.abs(e.delta - s.delta)) < 1e-6 * np.ptp(s.delta)
    assert np.max(np.abs(e.mesh_force - s.mesh_force)) < 1e-6 * np.ptp(s.mesh_force)
    assert np.mean(s.mesh_force) < 0 and np.max(s.q) > -p.b
