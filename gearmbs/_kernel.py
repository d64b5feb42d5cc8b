"""Compiled fixed-step RK4 kernel for batches of Eq. 13 oscillators.

One trajectory per batch member, members in parallel (numba ``prange``). The
excitation is periodic and the step is an exact fraction of the mesh period,
so k(tau), the right-hand side of Eq. 13 and e(tau) are tabulated once per member
at the 2N stage phases of a period (:func:`gearmbs.sdof.excitation_tables`) and
looked up in the loop.
"""

import numba
import numpy as np

from .backlash import dead_zone_slope, make_dead_zone

_f = numba.njit(cache=True)(make_dead_zone(min, max))
_fslope = numba.njit(cache=True)(dead_zone_slope)

from ._stats import *  # noqa: F401,F403  (STAT_* indices, N_STATS)
from ._stats import (
    STAT_BACKSIDE, STAT_BACKSTEPS, STAT_FMAX, STAT_FMIN, STAT_GAPSTEPS, STAT_LOGSUM,
    STAT_SEPARATIONS, STAT_UMAX, STAT_UMIN, STAT_USQ, STAT_USUM, STAT_XMAX, STAT_XMIN,
    STAT_XSQ, STAT_XSUM,
)  # fmt: skip


def _region(u, b):
    if u > b:
        return 1
    if u < -b:
        return -1
    return 0


_region = numba.njit(cache=True)(_region)


@numba.njit(cache=True, parallel=True, fastmath=False)
def rk4_batch(
    u0,
    du0,
    zeta,
    b,
    h,
    ktab,
    gtab,
    etab,
    n_skip,
    n_rec,
    steps_per_period,
    tangent,
    traj_u,
    traj_du,
    poinc_u,
    poinc_du,
    stats,
    fail_step,
):
    """Integrate ``B`` oscillators; see :func:`gearmbs.sdof.simulate_batch`.

    Recorded window: the ``n_rec + 1`` states from step ``n_skip`` on. ``traj_*`` are
    filled only if their second dimension is non-zero; Poincare samples every
    ``steps_per_period`` steps of the window; ``stats`` per member (``STAT_*``).
    With ``tangent`` the variational equation is integrated alongside and its
    log growth per period accumulated in ``STAT_LOGSUM``.
    """
    B = u0.shape[0]
    N = steps_per_period
    record = traj_u.shape[1] > 0
    for i in numba.prange(B):
        u = u0[i]
        v = du0[i]
        z2 = 2.0 * zeta[i]
        bb = b[i]
        hh = h[i]
        half = 0.5 * hh
        sixth = hh / 6.0
        # tangent vector, unit length
        p = 1.0
        w = 0.0
        umin = np.inf
        umax = -np.inf
        usum = 0.0
        usq = 0.0
        fmax = -np.inf
        fmin = np.inf
        xmin = np.inf
        xmax = -np.inf
        xsum = 0.0
        xsq = 0.0
        seps = 0
        backs = 0
        gapsteps = 0
        backsteps = 0
        logsum = 0.0
        region = _region(u, bb)
        for n in range(n_skip + n_rec + 1):
            j = n - n_skip
            if j >= 0:
                # statistics of the state at tau = n h (phase index m = n mod N)
                m0 = 2 * (n % N)
                r = _region(u, bb)
                if u < umin:
                    umin = u
                if u > umax:
                    umax = u
                usum += u
                usq += u * u
                x = u + etab[i, m0]
                if x < xmin:
                    xmin = x
                if x > xmax:
                    xmax = x
                xsum += x
                xsq += x * x
                force = ktab[i, m0] * _f(u, bb) + z2 * v
                if force > fmax:
                    fmax = force
                if force < fmin:
                    fmin = force
                if j > 0:
                    if r == 0 and region != 0:
                        seps += 1
                    if r == -1 and region != -1:
                        backs += 1
                if r == 0:
                    gapsteps += 1
                elif r == -1:
                    backsteps += 1
                region = r
                if record:
                    traj_u[i, j] = u
                    traj_du[i, j] = v
                if j % N == 0:
                    k = j // N
                    poinc_u[i, k] = u
                    poinc_du[i, k] = v
                    if tangent and j > 0:
                        norm = np.sqrt(p * p + w * w)
                        logsum += np.log(norm)
                        p /= norm
                        w /= norm
            elif tangent and n % N == 0:
                # renormalise during the transient too, without accumulating
                norm = np.sqrt(p * p + w * w)
                p /= norm
                w /= norm
            if n == n_skip + n_rec:
                break
            if not (np.isfinite(u) and np.isfinite(v)):
                fail_step[i] = n
                break
            m = n % N
            k0 = ktab[i, 2 * m]
            g0 = gtab[i, 2 * m]
            k1 = ktab[i, 2 * m + 1]
            g1 = gtab[i, 2 * m + 1]
            mn = 2 * ((m + 1) % N)
            k2 = ktab[i, mn]
            g2 = gtab[i, mn]

            a1 = g0 - z2 * v - k0 * _f(u, bb)
            u2 = u + half * v
            v2 = v + half * a1
            a2 = g1 - z2 * v2 - k1 * _f(u2, bb)
            u3 = u + half * v2
            v3 = v + half * a2
            a3 = g1 - z2 * v3 - k1 * _f(u3, bb)
            u4 = u + hh * v3
            v4 = v + hh * a3
            a4 = g2 - z2 * v4 - k2 * _f(u4, bb)
            if tangent:
                c1 = -z2 * w - k0 * _fslope(u, bb) * p
                p2 = p + half * w
                w2 = w + half * c1
                c2 = -z2 * w2 - k1 * _fslope(u2, bb) * p2
                p3 = p + half * w2
                w3 = w + half * c2
                c3 = -z2 * w3 - k1 * _fslope(u3, bb) * p3
                p4 = p + hh * w3
                w4 = w + hh * c3
                c4 = -z2 * w4 - k2 * _fslope(u4, bb) * p4
                p = p + sixth * (w + 2.0 * w2 + 2.0 * w3 + w4)
                w = w + sixth * (c1 + 2.0 * c2 + 2.0 * c3 + c4)
            u = u + sixth * (v + 2.0 * v2 + 2.0 * v3 + v4)
            v = v + sixth * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        u0[i] = u
        du0[i] = v
        stats[i, STAT_UMIN] = umin
        stats[i, STAT_UMAX] = umax
        stats[i, STAT_USUM] = usum
        stats[i, STAT_USQ] = usq
        stats[i, STAT_FMAX] = fmax
        stats[i, STAT_FMIN] = fmin
        stats[i, STAT_SEPARATIONS] = seps
        stats[i, STAT_BACKSIDE] = backs
        stats[i, STAT_GAPSTEPS] = gapsteps
        stats[i, STAT_BACKSTEPS] = backsteps
        stats[i, STAT_LOGSUM] = logsum
        stats[i, STAT_XMIN] = xmin
        stats[i, STAT_XMAX] = xmax
        stats[i, STAT_XSUM] = xsum
        stats[i, STAT_XSQ] = xsq
