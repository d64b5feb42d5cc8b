import dataclasses
import math

import pytest

import gearmbs as gm
from gearmbs import DimensionlessParams, Gear, GearParameterError, GearPairParams


def pair(**kw):
    g1 = Gear(z=20, module=2e-3, face_width=20e-3, inertia=1e-3)
    g2 = Gear(z=40, module=2e-3, face_width=20e-3, inertia=4e-3)
    base = dict(
        gear1=g1,
        gear2=g2,
        km=2e8,
        zeta=0.05,
        b=10e-6,
        T1=50.0,
        omega_e=3000.0,
        stiffness=((0.3 * 2e8, 0.1),),
        error=((2e-6, 0.0),),
    )
    base.update(kw)
    return GearPairParams(**base)


def test_base_radius():
    g = Gear(z=20, module=2e-3, face_width=0.02, inertia=1e-3)
    assert g.base_radius == pytest.approx(2e-3 * 20 * math.cos(math.radians(20)) / 2, rel=1e-15)


def test_equivalent_mass_eq4_and_reduction_of_eq1():
    p = pair()
    rb1, rb2, I1, I2 = p.rb1, p.rb2, 1e-3, 4e-3
    assert p.me == pytest.approx(I1 * I2 / (I1 * rb2**2 + I2 * rb1**2), rel=1e-14)
    # x'' of Eq. 1 for a unit mesh force and no torque must equal -1 / me
    assert -(rb1**2 / I1 + rb2**2 / I2) == pytest.approx(-1 / p.me, rel=1e-14)


def test_forces_and_dimensionless_group():
    p = pair()
    assert p.Fm == pytest.approx(50.0 / p.rb1)
    assert p.T2 / p.rb2 == pytest.approx(p.T1 / p.rb1)  # Eq. 5
    assert p.omega0 == pytest.approx(math.sqrt(p.km / p.me))
    d = p.dimensionless()
    assert d.zeta == pytest.approx(p.c / (2 * p.me * p.omega0))  # definition under Eq. 13
    assert d.Omega == pytest.approx(3000.0 / p.omega0)
    assert d.F0 == pytest.approx(p.Fm / (p.me * p.l * p.omega0**2))
    assert d.b == pytest.approx(10.0)
    assert d.stiffness[0] == pytest.approx((0.3, 0.1))
    assert d.error[0] == pytest.approx((2.0, 0.0))


def test_with_frequency_ratio_and_speed():
    p = pair()
    assert p.with_frequency_ratio(1.7).Omega == pytest.approx(1.7)
    q = p.with_input_speed_rpm(1500)
    assert q.omega_e == pytest.approx(1500 * 2 * math.pi / 60 * 20)
    # rad/s without a suffix, as the input_speed property reads it back
    assert p.with_input_speed(157.0).input_speed == pytest.approx(157.0, rel=1e-15)


def test_seed_paper_preset():
    p = gm.presets.seed_paper()
    assert (p.gear1.z, p.gear2.z) == (62, 42)
    assert p.gear1.inertia == pytest.approx(0.037257)
    assert p.error[0][0] == pytest.approx(3.45e-6)
    assert p.error[1][1] == pytest.approx(math.pi)
    assert p.Omega == pytest.approx(0.85)
    assert p.dimensionless().sigma == pytest.approx(0.2)
    assert gm.presets.seed_paper(zeta=0.02).zeta == 0.02
    assert gm.presets.seed_paper() is not gm.presets.seed_paper()
    with pytest.raises(GearParameterError, match="zetaa"):
        gm.presets.seed_paper(zetaa=0.1)
    with pytest.raises(GearParameterError, match="seed_paper"):
        gm.presets.get("nope")


def test_with_value_names():
    d = DimensionlessParams(zeta=0.05, Omega=1.0, F0=0.1, b=1.0, error=[(1.0, 0.5)])
    assert d.with_value("sigma", 0.3).stiffness == ((0.3, 0.0),)
    assert d.with_value("e_1", 2.0).error == ((2.0, 0.5),)
    assert d.with_value("e_3", 2.0).error[2] == (2.0, 0.0)
    assert d.with_value("Omega", 2.0).Omega == 2.0
    assert d.value("e_1") == 1.0 and d.value("k_2") == 0.0
    with pytest.raises(GearParameterError, match="`name`"):
        d.with_value("omega", 1.0)


@pytest.mark.parametrize(
    "field, value, fragment",
    [
        ("inertia", 0.0, "> 0"),
        ("inertia", -1.0, "> 0"),
        ("z", 0, "positive integer"),
        ("z", 2.5, "positive integer"),
        ("module", float("nan"), "finite"),
        ("face_width", float("inf"), "finite"),
        ("pressure_angle", 2.0, "pi/2"),
    ],
)
def test_gear_validation(field, value, fragment):
    kw = dict(z=20, module=2e-3, face_width=0.02, inertia=1e-3)
    kw[field] = value
    with pytest.raises(GearParameterError, match=fragment) as exc:
        Gear(**kw)
    assert field in str(exc.value) and repr(value)[:3] in str(exc.value)


@pytest.mark.parametrize(
    "field, value, fragment",
    [
        ("km", 0.0, "> 0"),
        ("zeta", -0.1, ">= 0"),
        ("b", -1e-6, ">= 0"),
        ("omega_e", 0.0, "> 0"),
        ("T1", float("nan"), "finite"),
        ("l", -1.0, "> 0"),
        ("stiffness", ((2.1e8, 0.0),), "k\\(t\\) > 0"),
        ("gear1", "steel", "Gear"),
    ],
)
def test_pair_validation(field, value, fragment):
    with pytest.raises(GearParameterError, match=fragment) as exc:
        pair(**{field: value})
    assert f"`{field}`" in str(exc.value)


@pytest.mark.parametrize(
    "field, value, fragment",
    [
        ("zeta", -0.01, ">= 0"),
        ("Omega", 0.0, "> 0"),
        ("Omega", float("nan"), "finite"),
        ("b", -1.0, ">= 0"),
        ("F0", float("inf"), "finite"),
        ("stiffness", [(1.0, 0.0)], "sigma < 1"),
        ("stiffness", [(0.6, 0.0), (0.6, 3.1416)], "k\\(t\\) > 0"),
        ("error", [(1.0, float("nan"))], "finite"),
    ],
)
def test_dimensionless_validation(field, value, fragment):
    kw = dict(zeta=0.05, Omega=1.0, F0=0.1)
    kw[field] = value
    with pytest.raises(GearParameterError, match=fragment) as exc:
        DimensionlessParams(**kw)
    assert field in str(exc.value)


def test_errors_are_value_errors_and_frozen():
    with pytest.raises(ValueError):
        DimensionlessParams(zeta=0.05, Omega=-1.0, F0=0.1)
    d = DimensionlessParams(zeta=0.05, Omega=1.0, F0=0.1)
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.zeta = 0.1


def test_a_tooth_number_given_as_text_is_named():
    with pytest.raises(gm.GearParameterError, match="`z` = '62'"):
        gm.Gear(z="62", module=2.5e-3, face_width=0.085, inertia=0.03)


def test_unit_slips_warn_with_the_value_and_the_usual_range():
    import warnings

    with pytest.warns(gm.GearUnitWarning, match=r"`b` = 5.0 m .*usually 1e-07 to 0.001 m"):
        gm.presets.seed_paper(b=5.0)
    with pytest.warns(gm.GearUnitWarning, match="`km` = 1.7 N/m"):
        gm.presets.seed_paper(km=1.7, sigma=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gm.presets.seed_paper()  # the preset itself is in range
        warnings.filterwarnings("ignore", category=gm.GearUnitWarning)
        gm.presets.seed_paper(b=5.0)  # silenceable
