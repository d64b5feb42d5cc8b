"""Published parameter sets, each a function returning a fresh object.

Unknown names passed to :func:`get` raise an error listing the valid ones.
"""

import dataclasses
import math

from .errors import GearParameterError
from .pair.params import Gear, GearPairParams
from .deprecation import positional_for_now

#: Table 1 of the paper: static transmission error harmonics (m, rad), j = 1..3
SEED_PAPER_ERROR = ((3.45e-6, 0.0), (0.26e-6, math.pi), (0.45e-6, 0.0))
#: Table 1, order 0: mean static transmission error (m)
SEED_PAPER_ERROR_MEAN = 20e-6


def seed_paper(Omega=0.85, sigma=0.2, **overrides):
    """The gear pair of the seed article (Tables 1 and 2), with documented choices.

    "Nonlinear Vibration Study on the Gear System based on the Non-dimensional
    Differential Equation of Dynamic Model" (the repository's seed article).

    Taken from the paper:

    - Table 2: z1 = 62, z2 = 42, module 2.5 mm, addendum coefficient 1, face width
      85 mm, moments of inertia 37257 and 82103. The inertia column has no units;
      they are read as kg mm^2 (0.037257 and 0.082103 kg m^2): a solid steel disc of
      gear 1's pitch diameter and face width has 0.0378 kg m^2, within 2 %. Gear 2's
      value exceeds its solid disc (about 0.008 kg m^2); kept as printed (it may include
      a shaft or a flywheel).
    - Table 1: mean error 20 um; harmonics 3.45 um (0 rad), 0.26 um (pi), 0.45 um (0).
    - l = 1 um, the paper's "unit length".

    Chosen here (the paper does not state them; each can be overridden by keyword):

    - pressure angle 20 degrees (standard, ISO 53).
    - ``km = 1.7e9`` N/m: ISO 6336-1's typical mean mesh stiffness
      c_gamma_alpha = 20 N/(mm um) times the 85 mm face width.
    - ``zeta = 0.05``: within the 0.02-0.1 range usual for spur-gear mesh damping.
    - ``b = 5e-6`` m half backlash (10 um total along the line of action).
    - ``T1 = 62`` N m input torque (Fm = 851 N), giving F0 = 0.50: with zeta = 0.05 and
      b = 5 um this is the set under which the most claims of the paper hold, found by
      the grid search of ``validation/search_parameters.py`` (see
      ``validation/REPRODUCTION.md``).
    - mesh frequency from the frequency ratio `Omega` (default 0.85, the paper's value
      for Figs. 5 and 6), i.e. about 2240 rpm at the input.
    - one stiffness harmonic of fluctuation coefficient `sigma` (Eq. 17, default 0.2).

    Parameters
    ----------
    Omega : float
        Frequency ratio omega_e / omega_0.
    sigma : float
        Stiffness fluctuation coefficient k_1 / k_m.
    **overrides
        Any :class:`GearPairParams` field (``km``, ``zeta``, ``b``, ``T1``, ``error``, ...).

    Returns
    -------
    GearPairParams
    """
    gear1 = Gear(z=62, module=2.5e-3, face_width=85e-3, inertia=37257e-6)
    gear2 = Gear(z=42, module=2.5e-3, face_width=85e-3, inertia=82103e-6)
    km = overrides.pop("km", 1.7e9)
    base = GearPairParams(
        gear1=gear1,
        gear2=gear2,
        km=km,
        zeta=0.05,
        b=5e-6,
        T1=62.0,
        omega_e=1.0,
        stiffness=((sigma * km, 0.0),) if sigma else (),
        error_mean=SEED_PAPER_ERROR_MEAN,
        error=SEED_PAPER_ERROR,
        l=1e-6,
    )
    unknown = set(overrides) - {f.name for f in dataclasses.fields(GearPairParams)}
    if unknown:
        raise GearParameterError(
            "overrides",
            sorted(unknown),
            f"fields of GearPairParams: {[f.name for f in dataclasses.fields(GearPairParams)]}",
        )
    params = dataclasses.replace(base, **overrides)
    return params.with_frequency_ratio(Omega) if "omega_e" not in overrides else params


@positional_for_now("harmonics", "bore_diameter")
def seed_paper_geometry(Omega=0.85, method="potential-energy", *, harmonics=10, bore_diameter=0.0,
                        **overrides):  # fmt: skip
    """The seed article's gear pair with its mesh stiffness computed from Table 2's geometry.

    Same gears, inertias (Table 2), load, damping, backlash and Table 1 error as
    :func:`seed_paper`, but ``km`` and the stiffness harmonics come from
    :meth:`gearmbs.geometry.GearPairGeometry.mesh_stiffness` (z 62/42, m 2.5 mm, h_a 1,
    b 85 mm; 20 degrees, no profile shift, dedendum 1.25, solid blanks unless
    `bore_diameter` is given) instead of the typical ISO value 1.7e9 N/m with one
    harmonic of fluctuation sigma. Compared with :func:`seed_paper` in
    ``validation/REPRODUCTION.md``.
    """
    from .geometry.spur import seed_paper_geometry as pair_of

    base = seed_paper(Omega=Omega)
    pair = pair_of(bore_diameter=bore_diameter)
    geo = GearPairParams.from_geometry(pair, base.T1, base.zeta, Omega=1.0, method=method,
                                       harmonics=harmonics, error=False, b=base.b,
                                       inertia=(base.gear1.inertia, base.gear2.inertia))  # fmt: skip
    params = dataclasses.replace(base, km=geo.km, stiffness=geo.stiffness, **overrides)
    return params.with_frequency_ratio(Omega) if "omega_e" not in overrides else params


PRESETS = {"seed_paper": seed_paper, "seed_paper_geometry": seed_paper_geometry}


def get(name, **kwargs):
    """Return the preset called `name` (see :data:`PRESETS`)."""
    if name not in PRESETS:
        raise GearParameterError("name", name, f"one of {sorted(PRESETS)}")
    return PRESETS[name](**kwargs)
