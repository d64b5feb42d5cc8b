"""The mesh force of Eq. 1, written once for every number type.

``F = k(t) f(x - e(t)) + c (x' - e'(t))`` from the package's single definitions of k(t),
e(t) (:func:`gearmbs.excitation.fourier_series`) and the dead zone
(:mod:`gearmbs.backlash`), with the cosine and dead zone passed in: NumPy for results,
``math`` for exudyn's Python user function, ``exudyn.symbolic`` for its symbolic one.
In the variables of Eq. 13 (``km = 1``, ``c = 2 zeta``, ``omega_e = Omega``, no error
harmonics, x = u) the same expression is the dimensionless mesh force.
"""

import numpy as np

from .excitation import derivative_harmonics, fourier_series


def step_python(x):
    """1.0 for x >= 0, else 0.0 (floats; numba compiles it too)."""
    return 1.0 if x >= 0 else 0.0


def step_numpy(x):
    """1.0 where x >= 0, else 0.0 (arrays)."""
    return (np.asarray(x) >= 0) * 1.0


def mesh_force_expression(
    t, x, x_t, km, c, b, omega_e, stiffness, error_mean, error, cos, dead_zone, error_rate=None,
    contact=None,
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
    contact : callable, optional
        Contact indicator ``(q, b) -> 1 | 0`` that switches the damper off in the gap
        (``gap_damping=False``); None keeps it on everywhere, as the paper's Eq. 6.
    """
    if error_rate is None:
        error_rate = derivative_harmonics(error, omega_e)
    return mesh_force_at_phase(omega_e * t, x, x_t, km, c, b, stiffness, error_mean, error,
                               error_rate, cos, dead_zone, contact=contact)  # fmt: skip


def mesh_force_at_phase(phase, x, x_t, km, c, b, stiffness, error_mean, error, error_slope, cos,
                        dead_zone, phase_rate=None, contact=None):  # fmt: skip
    """The mesh force at a given mesh phase: k, e, e' from the series, then :func:`contact_force`.

    ``phase`` is ``omega_e t`` (time phase) or ``z1 theta1`` (angle phase). `error_slope`
    holds the harmonics of de/dt (time phase, `phase_rate` None) or of de/dphase, which
    are multiplied by `phase_rate` (dphase/dt).
    """
    k, e, e_t = mesh_excitation(phase, km, stiffness, error_mean, error, error_slope, cos,
                                phase_rate)  # fmt: skip
    return make_contact_force(dead_zone, contact)(k, e, e_t, x, x_t, c, b)


def mesh_excitation(phase, km, stiffness, error_mean, error, error_slope, cos, phase_rate=None):
    """``(k, e, e_t)`` at a mesh phase: the stiffness and error series and the error rate.

    `error_slope` as in :func:`mesh_force_at_phase` (de/dt harmonics, or de/dphase
    harmonics times `phase_rate`).
    """
    k = fourier_series(phase, stiffness, km, cos)
    e = fourier_series(phase, error, error_mean, cos)
    e_t = fourier_series(phase, error_slope, 0.0, cos)
    if phase_rate is not None:
        e_t = phase_rate * e_t
    return k, e, e_t


def make_contact_force(dead_zone, contact=None):
    """Return ``F(k, e, e_t, x, x_t, c, b) = k f(x - e) + c (x_t - e_t) [g(x - e)]``.

    The one combination of stiffness, dead zone, error and damping (Eq. 1 and Eq. 6); the
    compiled lateral-torsional kernel compiles this same function with numba. With a
    contact indicator `contact` (``g = 1`` in contact, 0 in the gap;
    :func:`gearmbs.backlash.dead_zone_slope`) the damper acts only while the teeth touch
    (``gap_damping=False``); without, it acts in the gap too, as the paper's Eq. 6.
    """
    if contact is None:

        def contact_force(k, e, e_t, x, x_t, c, b):
            return k * dead_zone(x - e, b) + c * (x_t - e_t)

    else:

        def contact_force(k, e, e_t, x, x_t, c, b):
            q = x - e
            return k * dead_zone(q, b) + c * (x_t - e_t) * contact(q, b)

    return contact_force


def make_net_load(dead_zone, contact=None):
    """Return ``A(g, k, x, x_t, c, b) = g - c x_t [g(x)] - k f(x)``: a load less the mesh force.

    The mesh force of :func:`make_contact_force` with the error folded into the load
    (``e = e_t = 0``), subtracted term by term in the order the compiled oscillator kernel
    and the event-located solver have always used, so their results stay the same to the
    bit: the right-hand side of Eq. 13 is ``g(tau) - 2 zeta u' - k(tau) f(u)``.
    """
    if contact is None:

        def net_load(g, k, x, x_t, c, b):
            return g - c * x_t - k * dead_zone(x, b)

    else:

        def net_load(g, k, x, x_t, c, b):
            return g - c * x_t * contact(x, b) - k * dead_zone(x, b)

    return net_load


def make_two_flank_forces(flank_contact, step, contact=None):
    """Return the drive- and coast-flank forces of a two-flank mesh, ``(F_d, F_c)``.

    ``q_d = delta - e`` and ``q_c = delta_c + e`` are the deflections of the two lines of
    action (in pure torsion ``q_c = -q_d``); ``F_d = k g(q_d) + w c q_d'``,
    ``F_c = k g(q_c) + (1 - w) c q_c'`` with g the flank contact and ``w = 1`` on the drive
    side of the gap (``step(q_d - q_c)``, 1 for a non-negative argument), so the damping
    acts as in the one-line model (the paper's damper, active in the gap too) and
    ``F_d - F_c`` equals the one-line force in pure torsion. With a contact indicator
    `contact` (``gap_damping=False``) ``w`` is the drive flank's contact and ``1 - w``
    becomes the coast flank's: each flank damps only while it touches.
    """

    if contact is None:

        def two_flank_forces(k, e, e_t, qd, qd_t, qc, qc_t, c, b):
            q1 = qd - e
            q2 = qc + e
            w = step(q1 - q2)
            fd = k * flank_contact(q1, b) + w * c * (qd_t - e_t)
            fc = k * flank_contact(q2, b) + (1.0 - w) * c * (qc_t + e_t)
            return fd, fc

    else:

        def two_flank_forces(k, e, e_t, qd, qd_t, qc, qc_t, c, b):
            q1 = qd - e
            q2 = qc + e
            fd = k * flank_contact(q1, b) + step(q1 - b) * contact(q1, b) * c * (qd_t - e_t)
            fc = k * flank_contact(q2, b) + step(q2 - b) * contact(q2, b) * c * (qc_t + e_t)
            return fd, fc

    return two_flank_forces
