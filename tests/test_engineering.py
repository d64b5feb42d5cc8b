"""The engineer's workflow in physical units (issue 19): defaults from geometry, stated."""

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import gearmbs as gm
from gearmbs.gearbox import DEFAULT_MESH_DAMPING_RATIO, GearboxConfig

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "reducer_20_60.toml"


def reducer(**mesh):
    """The issue's reducer: 20/60 teeth, m 3 mm, b 30 mm, shafts 30/40 mm, 3000 rpm, 100 N m."""
    bearing = dict(kxx=2e8, kyy=2e8)
    return dict(
        shafts=[dict(name="input", length=0.2, outer_diameter=0.03),
                dict(name="output", length=0.2, outer_diameter=0.04)],
        gears=[dict(name="pinion", shaft="input", position=0.1, teeth=20, module=3e-3,
                    face_width=0.03),
               dict(name="wheel", shaft="output", position=0.1, teeth=60, module=3e-3,
                    face_width=0.03)],
        bearings=[dict(name=f"b{i}", shaft=s, position=p, **bearing)
                  for i, (s, p) in enumerate([("input", 0.0), ("input", 0.2), ("output", 0.0),
                                              ("output", 0.2)])],
        meshes=[dict(name="mesh", driving="pinion", driven="wheel", **mesh)],
        operation=dict(input_speed_rpm=3000.0, input_torque=100.0))


def test_disc_inertias_against_hand_values_and_quadrature():
    from scipy.integrate import quad

    cfg = GearboxConfig.from_dict(reducer())
    p, w = cfg.gear("pinion"), cfg.gear("wheel")
    # by hand: m = 7850 pi (0.06^2 - 0.03^2) / 4 * 0.03 = 7850 * pi * 6.75e-4 * 0.03
    #          = 0.4993954 kg; Ip = m (0.06^2 + 0.03^2) / 8 = m * 5.625e-4 = 2.809099e-4 kg m^2
    assert p.bore_diameter == 0.03  # the shaft's outer diameter
    assert p.mass == pytest.approx(0.4993954, rel=1e-6)
    assert p.polar_inertia == pytest.approx(2.809099e-4, rel=1e-6)
    # wheel, bore 40 mm: 7850 pi (0.0324 - 0.0016) / 4 * 0.03 = 5.696808 kg
    assert w.mass == pytest.approx(5.696808, rel=1e-6)
    # independently: integrate rho dV r^2 over the annulus, and rho dV (r^2/2 + z^2) for the
    # diametral inertia (x^2 averaged over the angle is r^2 / 2), to quadrature precision
    for g in (p, w):
        r0, r1, b, rho = g.bore_diameter / 2, g.pitch_radius, g.face_width, 7850.0
        Ip = quad(lambda r: rho * b * 2 * math.pi * r**3, r0, r1)[0]
        m = quad(lambda r: rho * b * 2 * math.pi * r, r0, r1)[0]
        Id = Ip / 2 + quad(lambda z: rho * math.pi * (r1**2 - r0**2) * z**2, -b / 2, b / 2)[0]
        assert g.mass == pytest.approx(m, rel=1e-12)
        assert g.polar_inertia == pytest.approx(Ip, rel=1e-12)
        assert g.diametral_inertia == pytest.approx(Id, rel=1e-12)


def test_given_values_win_and_density_is_used():
    d = reducer()
    d["gears"][0].update(mass=1.0, polar_inertia=5e-4)
    d["gears"][1].update(density=2700.0, bore_diameter=0.0)  # a solid aluminium wheel
    cfg = GearboxConfig.from_dict(d)
    assert (cfg.gear("pinion").mass, cfg.gear("pinion").polar_inertia) == (1.0, 5e-4)
    assert cfg.gear("pinion").diametral_inertia == 2.5e-4  # thin disc of the given inertia
    # 2700 pi 0.18^2 / 4 * 0.03 = 2.061199 kg
    assert cfg.gear("wheel").mass == pytest.approx(2.061199, rel=1e-6)
    keys = dict(cfg.sources)
    assert "gears[pinion].mass" not in keys and "gears[wheel].mass" in keys


def test_missing_mass_without_face_width_names_the_key():
    d = reducer()
    del d["gears"][0]["face_width"]
    with pytest.raises(gm.GearParameterError, match=r"gears\[pinion\]\.mass"):
        GearboxConfig.from_dict(d)


def test_default_mesh_stiffness_is_iso6336_by_hand():
    cfg = GearboxConfig.from_dict(reducer())
    m = cfg.meshes[0]
    # ISO 6336-1 Method B by hand, x1 = x2 = 0:
    # q' = 0.04723 + 0.15551/20 + 0.25791/60 = 0.059304 mm um/N, c_th = 1/q' = 16.86227
    # c' = c_th C_M C_R C_B (E/206000) = 16.86227 * 0.8 * 1 * 0.975 * 1 = 13.15257
    #   (the gears' default E is ISO 6336's steel reference, 206 GPa)
    #   (F_t/b = (100/0.03)/30 = 111 N/mm >= 100: no low-load reduction)
    # eps_alpha = (sqrt(33^2 - rb1^2) + sqrt(93^2 - rb2^2) - 120 sin 20) / (pi 3 cos 20)
    rb1, rb2 = 30 * math.cos(math.radians(20)), 90 * math.cos(math.radians(20))
    eps = (math.sqrt(33**2 - rb1**2) + math.sqrt(93**2 - rb2**2)
           - 120 * math.sin(math.radians(20))) / (math.pi * 3 * math.cos(math.radians(20)))
    assert eps == pytest.approx(1.670776, abs=1e-6)
    c_ga = 16.86227 * 0.8 * 0.975 * (0.75 * eps + 0.25)  # N/(mm um)
    assert m.stiffness == pytest.approx(c_ga * 30 * 1e6, rel=1e-6)  # b = 30 mm, N/m
    assert m.damping_ratio == DEFAULT_MESH_DAMPING_RATIO
    assert "meshes[mesh].stiffness" in dict(cfg.sources)


def test_speed_in_rpm_full_backlash_and_their_conflicts():
    cfg = GearboxConfig.from_dict(reducer(full_backlash=20e-6, stiffness=5e8))
    assert cfg.operation.input_speed == pytest.approx(3000 * 2 * math.pi / 60, rel=1e-15)
    assert cfg.mesh_frequency("mesh") / (2 * math.pi) == pytest.approx(1000.0, rel=1e-12)
    assert cfg.meshes[0].backlash == pytest.approx(10e-6, rel=1e-15)
    d = reducer(full_backlash=20e-6, backlash=20e-6, stiffness=5e8)
    with pytest.raises(gm.GearParameterError, match=r"meshes\[mesh\]\.backlash"):
        GearboxConfig.from_dict(d)
    d = reducer(stiffness=5e8)
    d["operation"]["input_speed"] = 3000.0
    with pytest.raises(gm.GearParameterError, match="operation.input_speed"):
        GearboxConfig.from_dict(d)


def test_rpm_typed_as_rad_s_warns_with_the_usual_range():
    d = reducer(stiffness=5e8)
    d["operation"] = dict(input_speed=3000.0, input_torque=100.0)  # meant as rpm
    slip = r"pitch-line velocity.*= 90.0 m/s.*input_speed_rpm"
    with pytest.warns(gm.GearUnitWarning, match=slip):
        GearboxConfig.from_dict(d)
    with warnings.catch_warnings():
        warnings.simplefilter("error", gm.GearUnitWarning)
        GearboxConfig.from_dict(reducer(stiffness=5e8))  # 3000 rpm: 9.4 m/s, no warning


def test_describe_lists_every_default_and_says_when_nothing_excites():
    cfg = GearboxConfig.from_dict(reducer())
    text = cfg.describe()
    for key, _ in cfg.sources:
        assert key in text
    for key in ("gears[pinion].mass", "gears[wheel].polar_inertia", "meshes[mesh].stiffness",
                "meshes[mesh].damping_ratio", "operation.input_speed"):
        assert key in dict(cfg.sources)
    assert "3000 rpm" in text and "1000 Hz" in text
    assert "no excitation at all" in text
    excited = GearboxConfig.from_dict(reducer(error=[[3e-6, 0.0]]))
    assert "no excitation" not in excited.describe()


def test_example_reducer_reads_with_no_masses_or_stiffness():
    text = EXAMPLE.read_text()
    for key in ("mass", "inertia", "stiffness", "damping_ratio"):
        assert f"\n{key}" not in text
    cfg = GearboxConfig.from_toml(EXAMPLE)
    assert len(cfg.sources) >= 10


# ---- ISO 6336-1 K_v and the computed dynamic factor -----------------------------------


def test_iso_kv_method_b_against_a_hand_worked_case():
    from gearmbs.analysis.dynamic_factor import iso_kv, iso_resonance_speed

    # c' = 14 N/(mm um), F_t K_A / b = 200 N/mm (so N_S = 0.85), eps_gamma = 1.6,
    # f_pb,eff = 10 um, f_f,eff = 8 um, no tip relief. By hand:
    # B_p = 14*10/200 = 0.7, B_f = 14*8/200 = 0.56, B_k = 1
    # K = 0.32*0.7 + 0.34*0.56 + 0.23 = 0.6444;  main = 0.224 + 0.1904 + 0.90 + 1 = 2.3144
    # C_v7 = 0.125 sin(pi (1.6 - 2)) + 0.875 = 0.7561179; super = 0.47 (0.7 + 0.56) + C_v7
    #      = 1.3483179; at N = 1.3: 1.3483179 + (2.3144 - 1.3483179) (1.5 - 1.3) / 0.35
    #      = 1.9003648
    kv = iso_kv([0.5, 1.0, 1.3, 2.0], 14.0, 200.0, 1.6, 10.0, 8.0)
    assert kv.N_S == 0.85
    assert kv.range == ["sub-critical", "main resonance", "intermediate", "super-critical"]
    assert kv.Kv == pytest.approx([1.3222, 2.3144, 1.9003648, 1.3483179], abs=1e-7)
    # low load: N_S = 0.5 + 0.35 sqrt(50/100) = 0.7474874, so N = 0.8 is in the main resonance
    low = iso_kv([0.8], 14.0, 50.0, 1.6, 10.0, 8.0)
    assert low.N_S == pytest.approx(0.7474874, abs=1e-7) and low.range == ["main resonance"]
    # n_E1 = 30000 / (20 pi) sqrt(20 / 0.01) = 477.46483 * 44.721360 = 21352.87 rpm
    assert iso_resonance_speed(20, 20.0, 0.01) == pytest.approx(21352.87, abs=0.01)
    with pytest.raises(gm.GearParameterError, match="contact_ratio"):
        iso_kv([1.0], 14.0, 200.0, 0.9, 10.0, 8.0)


def rigid_pair():
    """The reducer's gears on rigid bearings: the torsional mesh mode alone, linear."""
    return dict(
        gears=[dict(name="pinion", teeth=20, module=3e-3, face_width=0.03, bore_diameter=0.02),
               dict(name="wheel", teeth=60, module=3e-3, face_width=0.03, bore_diameter=0.04)],
        bearings=[dict(name="b1", gear="pinion", rigid=True, kxx=0, kyy=0),
                  dict(name="b2", gear="wheel", rigid=True, kxx=0, kyy=0)],
        meshes=[dict(name="mesh", driving="pinion", driven="wheel", error=[[2e-6, 0.0]],
                     phase="time")],
        operation=dict(input_speed_rpm=3000.0, input_torque=100.0))


def test_linear_dynamic_factor_peaks_at_iso_main_resonance():
    from gearmbs.analysis.dynamic_factor import iso_kv_for_mesh, speed_sweep

    cfg = GearboxConfig.from_dict(rigid_pair())
    kv = iso_kv_for_mesh(cfg, [3000.0])
    nE1 = kv.details["n_E1_input_rpm"]
    N = np.linspace(0.7, 1.3, 31)
    sw = speed_sweep(cfg, N * nE1, periods=10, transient=150, steps_per_period=64)
    # closed form of the linear pair: me q'' + c q' + k q = -me e'' with q = delta - e and
    # e = e1 cos(w t); the dynamic force k q + c q' has amplitude
    # k e1 |1 + 2 i zeta r| r^2 / |1 - r^2 + 2 i zeta r|, r = w / sqrt(k/me) = N (k = c_ga b)
    m = cfg.meshes[0]
    z = m.damping_ratio
    amp = m.stiffness * 2e-6 * np.abs(1 + 2j * z * N) * N**2 / np.abs(1 - N**2 + 2j * z * N)
    expected = 1 + amp / cfg.static_mesh_force(m)
    # sampled at 64 points a period the maximum is low by at most amp (1 - cos(pi/64)) = 1.2e-3 amp
    assert np.all(np.abs(sw.dynamic_factor - expected) <= 2e-3 * amp)
    fine = np.linspace(0.7, 1.3, 60001)
    curve = np.abs(1 + 2j * z * fine) * fine**2 / np.abs(1 - fine**2 + 2j * z * fine)
    peak = fine[np.argmax(curve)]
    assert abs(peak - 1.0) < 0.01
    assert abs(N[np.argmax(sw.dynamic_factor)] - peak) <= (N[1] - N[0]) / 2
    assert iso_kv_for_mesh(cfg, [N[np.argmax(sw.dynamic_factor)] * nE1]).range == ["main resonance"]


# ---- critical speeds -------------------------------------------------------------------

SEED_COUPLED_HZ = [735.154541, 1131.660988, 1272.468818, 1600.080166, 4390.743915]


def test_critical_speeds_of_the_seed_pair_against_the_secular_equation():
    from gearmbs.analysis.critical_speeds import critical_speeds
    from gearmbs.gearbox import lumped_pair_config

    cfg = lumped_pair_config(gm.presets.seed_paper(), ({"kxx": 8e8, "kyy": 5e8},
                                                      {"kxx": 6e8, "kyy": 4e8}))
    z1 = cfg.gear("gear1").teeth
    top = 1.1 * SEED_COUPLED_HZ[-1] * 2 * math.pi / z1
    cs = critical_speeds(cfg, np.linspace(0.0, top, 12), orders=[("mesh", float(z1))])
    # gears on their bearings carry no gyroscopic term: the frequencies do not move with speed
    # and each crossing is at f / z1 exactly (the secular-equation roots of the notes, 1e-9)
    assert [r.rpm for r in cs] == pytest.approx([60 * f / z1 for f in SEED_COUPLED_HZ], rel=1e-8)
    assert [r.mode for r in cs] == [1, 2, 3, 4, 5]
    for r in cs:
        assert sum(r.groups.values()) == pytest.approx(1.0, abs=1e-12)
        assert sum(r.parts.values()) == pytest.approx(1.0, abs=1e-12)
        assert 0.0 <= r.mesh["mesh"] <= 1.0 + 1e-12
    # the top mode is the mesh mode: most of its strain energy is in the mesh
    assert cs.first_mesh_dominated("mesh", 0.5).mode == 5
    assert "mesh" in cs.rows[-1].label


def test_rigid_bearing_critical_speed_is_omega0_over_z1():
    from gearmbs.analysis.critical_speeds import critical_speeds

    cfg = GearboxConfig.from_dict(rigid_pair())
    m = cfg.meshes[0]
    w0 = math.sqrt(m.stiffness / cfg.equivalent_mass(m))
    cs = critical_speeds(cfg, np.linspace(0.0, 2 * w0 / 20, 5))
    (row,) = cs.of_order("mesh mesh")
    assert row.speed == pytest.approx(w0 / 20, rel=1e-12)
    assert row.mesh["mesh"] == pytest.approx(1.0, rel=1e-12)  # the only spring is the mesh
    assert row.kind == "torsional"
    assert len(cs.of_order("2x mesh mesh")) == 1 and cs.of_order("2x mesh mesh")[0].speed == (
        pytest.approx(w0 / 40, rel=1e-12))


# ---- run-up and waterfall --------------------------------------------------------------


def test_runup_waterfall_peaks_at_the_critical_speed_and_slow_ramps_approach_steady():
    from gearmbs.analysis.critical_speeds import critical_speeds
    from gearmbs.gearbox.runup import run_up

    cfg = GearboxConfig.from_dict(rigid_pair())
    m = cfg.meshes[0]
    crit = critical_speeds(cfg, np.linspace(1000, 30000, 4) * 2 * math.pi / 60)
    row = crit.first_mesh_dominated("mesh mesh")
    z = m.damping_ratio
    errors = []
    for duration in (0.05, 0.1):  # 10000 rpm in 50 ms and in 100 ms
        wf = run_up(cfg, 15000, 25000, duration, steps_per_period=16).waterfall()
        amp = wf.order(20.0, "mesh_force")
        k = int(np.argmax(amp))
        # the order map's peak sits at the table's critical speed within one window's span
        assert abs(wf.rpm[k] - row.rpm) <= wf.resolution_rpm
        # steady amplitude of the dynamic mesh force (linear closed form, as above)
        N = wf.rpm / row.rpm
        steady = m.stiffness * 2e-6 * np.abs(1 + 2j * z * N) * N**2 / np.abs(1 - N**2 + 2j * z * N)
        off = np.abs(N - 1) > 0.15  # quasi-static away from the resonance band (2 zeta = 0.1)
        assert np.all(np.abs(amp[off] / steady[off] - 1) < 0.01)
        errors.append(abs(amp[k] / steady.max() - 1))
    # passing the resonance twice as slowly brings the peak closer to the steady one
    assert errors[1] < errors[0] < 0.05


# ---- figures: nothing clipped, no legend over data ---------------------------------------


class _Orbit:
    """A stand-in result whose Poincare points fill the whole phase plane."""

    def __init__(self, seed):
        rng = np.random.default_rng(seed)
        self.tau = np.linspace(0, 200, 4001)
        self.u = np.cos(self.tau)
        self.du = -np.sin(self.tau)
        self._p = rng.uniform(-1, 1, (2, 400))
        self.steps_per_period = 20

    def poincare(self):
        return self._p[0], self._p[1]


def test_figures_keep_text_inside_and_legends_off_the_data():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gearmbs import plotting as P
    from gearmbs.gearbox.assembly import Campbell
    from gearmbs.analysis.dynamic_factor import SpeedSweep, iso_kv
    from gearmbs.gearbox.runup import Waterfall

    figs = {}
    # Fig. 7 style: the Poincare points cover every part of each panel, so a legend in a
    # panel would hide some of them
    figs["phase portraits"] = P.plot_phase_portraits(
        [_Orbit(k) for k in range(6)], [f"Omega = {w}: a long label, chaotic" for w in range(6)],
        title="Fig. 7: phase portraits at six frequency ratios\n(two lines of parameters)")
    class _Bif:
        name, direction = "Omega", "up"
        values = np.linspace(0.5, 3.5, 20)
        points = [np.linspace(-1, 1, 5)] * 20

    fig, axes = plt.subplots(3, 1, figsize=(9, 10), layout="constrained")
    for ax in axes:
        P.plot_bifurcation(_Bif(), ax=ax, title="Poincare points over the frequency ratio, up "
                           "sweep (zeta = 0.05, F0 = 0.1, b = 1, sigma = 0.2, e = 3.45 / 0.26 / "
                           "0.45 at phases 0, pi, 0, a sentence that is long)")
    figs["bifurcation"] = fig
    s = np.linspace(0, 600, 13)
    f = np.tile(np.linspace(500, 6000, 12) * 2 * np.pi, (13, 1)) + s[:, None]
    cb = Campbell(s, f, np.zeros_like(f), np.full(f.shape, "forward"))
    figs["campbell"] = P.plot_campbell(cb, orders=[("1x input", 1.0), ("mesh mesh", 20.0)],
                                       labels=[f"coupled: input {k} %, output 12 %; mesh 30 %"
                                               for k in range(12)])[0]
    rpm = np.linspace(1000, 6000, 11)
    one = np.linspace(1, 2, 11)
    sw = SpeedSweep(rpm, rpm / 3, 3000.0, one * 1e-6, one * 3e-7, one, one * 3000, one * 0,
                    {"input-drive-end": one * 100}, {"input-drive-end": one * 10})
    kv = iso_kv(rpm / 4000, 14.0, 200.0, 1.6, 5.0, 5.0)
    kv.details = {"n_E1_input_rpm": 4000.0}
    figs["speed sweep"] = P.plot_speed_sweep([sw, sw], iso=kv)[0]
    wf = Waterfall(rpm, np.linspace(0, 5000, 101), {"dte": np.ones((11, 101))}, {"dte": "um"},
                   500.0, meta={"window": 200})
    figs["waterfall"] = P.plot_waterfall(wf, orders=[("mesh", 20.0), ("2x mesh", 40.0)],
                                         critical=[2000.0, 9000.0])[0]
    for name, fig in figs.items():
        assert P.layout_problems(fig) == [], name
        plt.close(fig)


def test_layout_check_finds_a_covering_legend_and_a_clipped_title():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gearmbs.plotting import layout_problems

    fig, ax = plt.subplots(figsize=(3, 2))
    x = np.random.default_rng(0).uniform(0, 1, (2, 300))
    ax.plot(x[0], x[1], ".", label="Poincare points")
    ax.legend(loc="upper right")
    ax.set_title("a title much too long for a figure three inches wide, it runs off the edge")
    problems = layout_problems(fig)
    assert any("covers" in p for p in problems) and any("clipped" in p for p in problems)
    plt.close(fig)


# ---- the command line -------------------------------------------------------------------

RIGID_PAIR_TOML = """
[[gears]]
name = "pinion"
teeth = 20
module = 0.003
face_width = 0.03
bore_diameter = 0.02
[[gears]]
name = "wheel"
teeth = 60
module = 0.003
face_width = 0.03
bore_diameter = 0.04
[[bearings]]
name = "b1"
gear = "pinion"
rigid = true
kxx = 0
kyy = 0
[[bearings]]
name = "b2"
gear = "wheel"
rigid = true
kxx = 0
kyy = 0
[[meshes]]
name = "mesh"
driving = "pinion"
driven = "wheel"
error = [[2.0e-6, 0.0]]
phase = "time"
[operation]
input_speed_rpm = 3000.0
input_torque = 100.0
"""


def test_cli_modes_compact_and_sweep_in_engineering_units(tmp_path, capsys):
    from gearmbs.cli import main

    assert main(["gearbox", str(EXAMPLE), "modes", "--out", str(tmp_path / "m")]) == 0
    text = capsys.readouterr().out
    first = text.splitlines()[:2]
    assert first[0] == "operating point:" and "3000 rpm" in first[1]
    assert "[geometry]" in text and "[default]" in text
    assert "more modes up to" in text and "  13 " not in text  # 12 rows by default
    assert (tmp_path / "m" / "description.txt").read_text().startswith("operating point:")
    cfg = tmp_path / "pair.toml"
    cfg.write_text(RIGID_PAIR_TOML)
    out = tmp_path / "s"
    assert main(["gearbox", str(cfg), "sweep", "--rpm", "15000:25000:5", "--periods", "5",
                 "--transient", "150", "--steps-per-period", "64", "--out", str(out),
                 "--report"]) == 0
    lines = (out / "sweep.csv").read_text().splitlines()
    header = [ln for ln in lines if not ln.startswith("#")][0]
    for col in ("speed_rpm", "speed_rad_s", "mesh_frequency_hz", "dte_peak_to_peak_um",
                "dynamic_factor", "dynamic_factor_linear", "iso_Kv", "contact_loss_fraction"):
        assert col in header.split(",")
    report = (out / "report.md").read_text()
    assert "![sweep.png](sweep.png)" in report and "values from geometry or defaults" in report
    assert gm.io.check_manifest(out) == []


def test_disc_inertia_docstring_example_runs():
    import doctest

    from gearmbs.gearbox import description as gearbox

    fails, tried = doctest.testmod(gearbox, optionflags=doctest.NORMALIZE_WHITESPACE)[:2]
    assert tried > 0 and fails == 0


def test_webbed_blank_inertias_by_quadrature():
    from scipy.integrate import quad

    d = reducer()
    d["gears"][1].update(rim_thickness=0.02, web_thickness=0.01)  # wheel: rim down to 140 mm
    w = GearboxConfig.from_dict(d).gear("wheel")
    rho, b, bs = 7850.0, 0.03, 0.01

    def width(r):
        return b if r >= 0.07 else bs

    m = quad(lambda r: rho * width(r) * 2 * math.pi * r, 0.02, 0.09, points=[0.07])[0]
    Ip = quad(lambda r: rho * width(r) * 2 * math.pi * r**3, 0.02, 0.09, points=[0.07])[0]
    Iz2 = quad(lambda r: rho * 2 * math.pi * r * width(r) ** 3 / 12, 0.02, 0.09, points=[0.07])[0]
    assert (w.mass, w.polar_inertia, w.diametral_inertia) == pytest.approx(
        (m, Ip, Ip / 2 + Iz2), rel=1e-10)
    assert w.mass < GearboxConfig.from_dict(reducer()).gear("wheel").mass
    d["gears"][1].pop("web_thickness")
    with pytest.raises(gm.GearParameterError, match=r"gears\[wheel\]\.web_thickness"):
        GearboxConfig.from_dict(d)
