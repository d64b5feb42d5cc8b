"""The mesh force of Eq. 1, written once for every number type.

``F = k(t) f(x - e(t)) + c (x' - e'(t))`` from the package's single definitions of k(t),
e(t) (:func:`gearmbs.excitation.fourier_series`) and the dead zone
(:mod:`gearmbs.backlash`), with the cosine and dead zone passed in: NumPy for results,
``math`` for exudyn's Python user function, ``exudyn.symbolic`` for its symbolic one.
In the variables of Eq. 13 (``km = 1``, ``c = 2 zeta``, ``omega_e = Omega``, no error
harmonics, x = u) the same expression is the dimensionless mesh force.
"""

from .excitation import derivative_harmonics, fourier_series


def mesh_force_expression(
    t, x, x_t, km, c, b, omega_e, stiffness, error_mean, error, cos, dead_zone, error_rate=None
):
    """Mesh force of Eq. 1, ``k(t) f(x - e(t)) + c (x' - e'(t))``, for any number type.

    Parameters
    ----------
    t, x, x_t : number
        Time (s), dynamic transmission error x (m) and its rate (m/s).
    km, c, b, omega_e : number
        Mean stiffness (N/m), damping (N s/m), half backlash (m), mesh frequency (rad/s).
    stiffness, error : sequence of (amplitude, phase)
        Harmonics of k(t) (N/m) and e(t) (m).
    error_mean : number
        Mean of e(t) (m).
    cos, dead_zone : callable
        Cosine and dead zone for the number type.
    error_rate : sequence of (amplitude, phase), optional
        Harmonics of e'(t), ``derivative_harmonics(error, omega_e)``; pass them
        precomputed to keep that work out of every call (and powers out of a symbolic
        expression tree).
    """
    phase = omega_e * t
    if error_rate is None:
        error_rate = derivative_harmonics(error, omega_e)
    k = fourier_series(phase, stiffness, km, cos)
    e = fourier_series(phase, error, error_mean, cos)
    e_t = fourier_series(phase, error_rate, 0.0, cos)
    return k * dead_zone(x - e, b) + c * (x_t - e_t)
