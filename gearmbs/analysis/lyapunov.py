"""Largest Lyapunov exponent of Eq. 13 from its variational equation."""

from ..pair.sdof import as_dimensionless, simulate_batch


def largest_lyapunov(params, periods=300, transient=300, steps_per_period=256, initial_state=None):
    """Largest Lyapunov exponent per unit tau (Benettin's method on the tangent flow).

    The tangent equation ``w'' + 2 zeta w' + k(tau) f'(u) w = 0`` is integrated with the
    same RK4 steps as Eq. 13 and renormalised every mesh period; f is continuous and
    piecewise linear, so no saltation is needed at ``u = +-b``.

    Returns
    -------
    float
        Exponent per unit tau; ``-zeta`` for a linear damped oscillator, > 0 for chaos,
        about 0 for quasi-periodic motion. The finite-time estimate carries an
        O(1 / (periods * 2 pi / Omega)) bias.
    """
    p, _ = as_dimensionless(params)
    s = simulate_batch(
        [p],
        periods,
        transient,
        steps_per_period,
        initial_state=None if initial_state is None else [initial_state],
        tangent=True,
    )
    return float(s.lyapunov[0])
