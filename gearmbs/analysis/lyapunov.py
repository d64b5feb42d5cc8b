"""Largest Lyapunov exponent of Eq. 13 (or of any system) from its variational equation."""

from ..deprecation import positional_for_now
from ..errors import GearParameterError
from ..pair.params import DimensionlessParams, GearPairParams
from ..pair.sdof import as_dimensionless, simulate_batch
from ..system import as_system


@positional_for_now("periods", "transient", "steps_per_period", "initial_state")
def largest_lyapunov(params, *, periods=300, transient=300, steps_per_period=256,
                     initial_state=None):  # fmt: skip
    """Largest Lyapunov exponent per unit tau (Benettin's method on the tangent flow).

    The tangent equation ``w'' + 2 zeta w' + k(tau) f'(u) w = 0`` is integrated with the
    same RK4 steps as Eq. 13 and renormalised every mesh period; f is continuous and
    piecewise linear, so no saltation is needed at ``u = +-b``.

    Returns
    -------
    float
        Exponent per unit tau; ``-zeta`` for a linear damped oscillator, > 0 for chaos,
        about 0 for quasi-periodic motion. The finite-time estimate carries an
        O(1 / (periods * 2 pi / Omega)) bias. For a gearbox (or another system) the
        exponent of its whole state per unit tau of its section mesh
        (:class:`gearmbs.gearbox.GearboxSystem`): undamped bearing modes keep it near 0
        however strongly the mesh mode is damped.
    """
    if not isinstance(params, (DimensionlessParams, GearPairParams)):
        if initial_state is not None:
            raise GearParameterError("initial_state", initial_state, "None for a system other "
                                     "than the oscillator")  # fmt: skip
        sys_ = as_system(params, "params")
        name = "Omega"
        sec = sys_.sections(name, [sys_.value(name)], periods=periods, transient=transient,
                            steps_per_period=steps_per_period)  # fmt: skip
        return float(sec.lyapunov[0])
    p, _ = as_dimensionless(params)
    s = simulate_batch(
        [p],
        periods=periods,
        transient=transient,
        steps_per_period=steps_per_period,
        initial_state=None if initial_state is None else [initial_state],
        tangent=True,
    )
    return float(s.lyapunov[0])
