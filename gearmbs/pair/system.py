"""The dimensionless oscillator of Eq. 13 as a :class:`gearmbs.system.System`."""

import numpy as np

from ..system import Sections, register
from .params import DimensionlessParams, GearPairParams
from .sdof import simulate_batch


class OscillatorSystem:
    """Eq. 13 for one parameter set; runs over a parameter are one compiled batch."""

    kind = "oscillator"
    state_size = 2

    def __init__(self, params):
        self.params = params.dimensionless() if isinstance(params, GearPairParams) else params
        self.physical = params if isinstance(params, GearPairParams) else None

    def value(self, name):
        """Current value of a sweep parameter (names of :meth:`DimensionlessParams.with_value`)."""
        p = self.params
        series = {"sigma": (p.stiffness, 1), "k": (p.stiffness, None), "e": (p.error, None)}
        head, _, index = name.partition("_")
        if name in series or (head in ("k", "e") and index.isdigit()):
            harmonics, n = series.get(name, (None, None))
            harmonics = p.stiffness if head == "k" or name == "sigma" else p.error
            n = n or int(index)
            return harmonics[n - 1][0] if len(harmonics) >= n else 0.0
        if name in ("zeta", "Omega", "F0", "b"):
            return getattr(p, name)
        raise AttributeError(f"{name!r} is not a parameter of the oscillator")

    def at(self, name, values):
        """The parameter sets of a sweep of `name` over `values`."""
        return [self.params.with_value(name, float(v)) for v in values]

    def sections(self, name, values, *, periods, transient, steps_per_period,
                 initial_states=None):  # fmt: skip
        plist = self.at(name, values)
        s = simulate_batch(plist, periods=periods, transient=transient,
                           steps_per_period=steps_per_period,
                           initial_state=initial_states, tangent=True,
                           on_divergence="mark")  # fmt: skip
        return Sections(name, np.asarray(values, float), s.poincare_u, s.poincare_du,
                        np.asarray(s.lyapunov), s.separations, s.backside_impacts, s.diverged,
                        s.divergence_tau, np.column_stack([s.final_u, s.final_du]),
                        np.array([p.period for p in plist]), s.u_mean, s.u_rms,
                        s.u_max - s.u_min)  # fmt: skip

    def describe(self):
        return self.params.describe()


register(lambda obj: isinstance(obj, (DimensionlessParams, GearPairParams)), OscillatorSystem)
