"""Compiled fixed-step RK4 kernel for batches of Eq. 13 oscillators.

The excitation is periodic and the step is an exact fraction of the mesh period, so
k(tau), the right-hand side of Eq. 13 and e(tau) are tabulated once per member at the 2N
stage phases of a period (:func:`gearmbs.sdof.excitation_tables`) and looked up in the
loop.

Members are integrated in groups of :data:`LANES` side by side: one RK4 step of one
trajectory is a chain of dependent operations, so a core integrating one trajectory at a
time waits on that chain; the lanes of a group are independent, and the loop over them
is vectorised by the compiler. Groups run in parallel (numba ``prange``). The step, the
tangent step and the per-sample bookkeeping are scalar functions (:func:`_rk4_step`,
:func:`_tangent_step`, :func:`_observe`) applied lane by lane in the same order as a
one-lane run, so every lane's result is bit for bit that of ``lanes=1``.
"""

import numba
import numpy as np

from .stats import (
    N_STATS, STAT_BACKSIDE, STAT_BACKSTEPS, STAT_FMAX, STAT_FMIN, STAT_GAPSTEPS, STAT_LOGSUM,
    STAT_SEPARATIONS, STAT_UMAX, STAT_UMIN, STAT_USQ, STAT_USUM, STAT_XMAX, STAT_XMIN,
    STAT_XSQ, STAT_XSUM,
)  # fmt: skip
from .backlash import dead_zone_slope, make_dead_zone
from .mesh import make_contact_force, make_net_load

#: trajectories integrated side by side per group (the vector width the compiler uses)
LANES = 16

_f = numba.njit(cache=True, inline="always")(make_dead_zone(min, max))
_fslope = numba.njit(cache=True, inline="always")(dead_zone_slope)
# the package's one mesh force, k f(u - e) + c (u' - e') [g(u - e)], in the variables of
# Eq. 13 (e is in the forcing, so it enters as 0; c = 2 zeta); the step takes the forcing
# less that force (mesh.make_net_load)
_force_free = numba.njit(cache=True, inline="always")(make_contact_force(_f))
_force_gated = numba.njit(cache=True, inline="always")(make_contact_force(_f, _fslope))
_net_free = numba.njit(cache=True, inline="always")(make_net_load(_f))
_net_gated = numba.njit(cache=True, inline="always")(make_net_load(_f, _fslope))


@numba.njit(cache=True, inline="always")
def _region(u, b):
    # +1 drive-side contact, 0 gap, -1 back side (branch-free)
    return (u > b) * 1 - (u < -b) * 1


@numba.njit(cache=True, inline="always")
def _free(x, u, bb):
    # the paper's damper (Eq. 6): active in the gap too
    return x


@numba.njit(cache=True, inline="always")
def _in_contact(x, u, bb):
    # gap_damping=False: the damper acts only in contact
    return x * _fslope(u, bb)


def _make_steps(net, damper):
    """The RK4 step of Eq. 13 from (u, v) and the same step of its variational equation
    along the stage points, for the forcing less the mesh force `net` and its damper law `damper`
    (written once, compiled for both laws so the common one carries no switch). Without
    gap damping the jump of the damper at contact changes is not in the tangent step."""

    def rk4_step(u, v, z2, bb, hh, k0, g0, k1, g1, k2, g2):
        half = 0.5 * hh
        sixth = hh / 6.0
        a1 = net(g0, k0, u, v, z2, bb)
        u2 = u + half * v
        v2 = v + half * a1
        a2 = net(g1, k1, u2, v2, z2, bb)
        u3 = u + half * v2
        v3 = v + half * a2
        a3 = net(g1, k1, u3, v3, z2, bb)
        u4 = u + hh * v3
        v4 = v + hh * a3
        a4 = net(g2, k2, u4, v4, z2, bb)
        un = u + sixth * (v + 2.0 * v2 + 2.0 * v3 + v4)
        vn = v + sixth * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        return un, vn, u2, u3, u4

    def tangent_step(p, w, u, u2, u3, u4, z2, bb, hh, k0, k1, k2):
        half = 0.5 * hh
        sixth = hh / 6.0
        c1 = -damper(z2 * w, u, bb) - k0 * _fslope(u, bb) * p
        p2 = p + half * w
        w2 = w + half * c1
        c2 = -damper(z2 * w2, u2, bb) - k1 * _fslope(u2, bb) * p2
        p3 = p + half * w2
        w3 = w + half * c2
        c3 = -damper(z2 * w3, u3, bb) - k1 * _fslope(u3, bb) * p3
        p4 = p + hh * w3
        w4 = w + hh * c3
        c4 = -damper(z2 * w4, u4, bb) - k2 * _fslope(u4, bb) * p4
        return (p + sixth * (w + 2.0 * w2 + 2.0 * w3 + w4),
                w + sixth * (c1 + 2.0 * c2 + 2.0 * c3 + c4))  # fmt: skip

    # inlined into the cached group integrator; not cached themselves (the two laws'
    # closures share a name)
    jit = numba.njit(inline="always")
    return jit(rk4_step), jit(tangent_step)


_rk4_step, _tangent_step = _make_steps(_net_free, _free)
_rk4_step_contact, _tangent_step_contact = _make_steps(_net_gated, _in_contact)


@numba.njit(cache=True, parallel=True)
def rk4_batch(u0, du0, zeta, b, h, ktab, gtab, etab, n_skip, n_rec, steps_per_period, tangent,
              traj_u, traj_du, poinc_u, poinc_du, stats, fail_step, ubound, side, gapd,
              lanes=LANES):  # fmt: skip
    """Integrate ``B`` oscillators; see :func:`gearmbs.sdof.simulate_batch`.

    Recorded window: the ``n_rec + 1`` states from step ``n_skip`` on. ``traj_*`` are
    filled only if their second dimension is non-zero; Poincare samples every
    ``steps_per_period`` steps of the window; ``stats`` per member (``STAT_*``).
    With ``tangent`` the variational equation is integrated alongside and its
    log growth per period accumulated in ``STAT_LOGSUM``. `lanes` members are integrated
    side by side (1: one at a time; the results are the same to the bit). ``fail_step``
    gets the first period-start step at which a member's state is non-finite or
    ``|u| > ubound`` (outside any physical range), else -1. Contact regions count
    relative to the loaded flank ``side`` (+1: u > b carries the load, -1: u < -b), so
    ``STAT_BACKSIDE`` counts impacts on the unloaded flank.
    """
    B = u0.shape[0]
    groups = (B + lanes - 1) // lanes
    for g in numba.prange(groups):
        _integrate_group(g * lanes, min(lanes, B - g * lanes), lanes, u0, du0, zeta, b, h,
                         ktab, gtab, etab, n_skip, n_rec, steps_per_period, tangent, traj_u,
                         traj_du, poinc_u, poinc_du, stats, fail_step, ubound, side,
                         gapd)  # fmt: skip


@numba.njit(cache=True)
def _integrate_group(i0, used, L, u0, du0, zeta, b, h, ktab, gtab, etab, n_skip, n_rec, N,
                     tangent, traj_u, traj_du, poinc_u, poinc_du, stats, fail_step, ubound,
                     side, gapd):  # fmt: skip
    """Members ``i0 .. i0 + used - 1`` in `L` lanes (a short last group repeats its last
    member in the spare lanes, which are integrated and not stored)."""
    record = traj_u.shape[1] > 0
    # lane-major copies: lane l of member min(i0 + l, i0 + used - 1)
    M = 2 * N
    kt = np.empty((M, L))
    gt = np.empty((M, L))
    et = np.empty((M, L))
    u = np.empty(L)
    v = np.empty(L)
    z2 = np.empty(L)
    bb = np.empty(L)
    hh = np.empty(L)
    ub = np.empty(L)
    sd = np.empty(L, np.int64)
    # one damper law per group (simulate_batch groups the sets by it)
    gated = gapd[i0] == 0.0
    for l in range(L):
        i = i0 + min(l, used - 1)
        ub[l] = ubound[i]
        sd[l] = side[i]
        for m in range(M):
            kt[m, l] = ktab[i, m]
            gt[m, l] = gtab[i, m]
            et[m, l] = etab[i, m]
        u[l] = u0[i]
        v[l] = du0[i]
        z2[l] = 2.0 * zeta[i]
        bb[l] = b[i]
        hh[l] = h[i]
    # tangent vector, unit length
    p = np.ones(L)
    w = np.zeros(L)
    st = np.zeros((N_STATS, L))
    for l in range(L):
        st[STAT_UMIN, l] = np.inf
        st[STAT_UMAX, l] = -np.inf
        st[STAT_FMAX, l] = -np.inf
        st[STAT_FMIN, l] = np.inf
        st[STAT_XMIN, l] = np.inf
        st[STAT_XMAX, l] = -np.inf
    region = np.empty(L, np.int64)
    for l in range(L):
        region[l] = sd[l] * _region(u[l], bb[l])
    failed = np.full(L, -1, np.int64)
    un = np.empty(L)
    vn = np.empty(L)
    s2 = np.empty(L)
    s3 = np.empty(L)
    s4 = np.empty(L)
    for n in range(n_skip + n_rec + 1):
        j = n - n_skip
        m0 = 2 * (n % N)
        if j >= 0:
            for l in range(L):
                _observe(st, region, l, u[l], v[l], bb[l], z2[l], kt[m0, l], et[m0, l], j, sd[l],
                         gated)  # fmt: skip
            if record:
                for l in range(used):
                    traj_u[i0 + l, j] = u[l]
                    traj_du[i0 + l, j] = v[l]
            if j % N == 0:
                k = j // N
                for l in range(used):
                    poinc_u[i0 + l, k] = u[l]
                    poinc_du[i0 + l, k] = v[l]
                if tangent:
                    for l in range(L):
                        norm = np.sqrt(p[l] * p[l] + w[l] * w[l])
                        if j > 0:
                            st[STAT_LOGSUM, l] += np.log(norm)
                        p[l] /= norm
                        w[l] /= norm
        elif tangent and n % N == 0:
            # renormalise during the transient too, without accumulating
            for l in range(L):
                norm = np.sqrt(p[l] * p[l] + w[l] * w[l])
                p[l] /= norm
                w[l] /= norm
        if n == n_skip + n_rec:
            break
        if n % N == 0:
            # non-finite states propagate; looking once per mesh period is enough to
            # report the period in which a member diverged
            for l in range(L):
                bad = not (np.isfinite(u[l]) and np.isfinite(v[l]) and abs(u[l]) <= ub[l])
                failed[l] = n if (bad and failed[l] < 0) else failed[l]
        m = n % N
        mn = 2 * ((m + 1) % N)
        if tangent and gated:
            for l in range(L):
                un[l], vn[l], s2[l], s3[l], s4[l] = _rk4_step_contact(
                    u[l], v[l], z2[l], bb[l], hh[l], kt[2 * m, l], gt[2 * m, l],
                    kt[2 * m + 1, l], gt[2 * m + 1, l], kt[mn, l], gt[mn, l])  # fmt: skip
            for l in range(L):
                p[l], w[l] = _tangent_step_contact(
                    p[l], w[l], u[l], s2[l], s3[l], s4[l], z2[l], bb[l], hh[l],
                    kt[2 * m, l], kt[2 * m + 1, l], kt[mn, l])  # fmt: skip
            for l in range(L):
                u[l] = un[l]
                v[l] = vn[l]
        elif tangent:
            for l in range(L):
                un[l], vn[l], s2[l], s3[l], s4[l] = _rk4_step(
                    u[l], v[l], z2[l], bb[l], hh[l], kt[2 * m, l], gt[2 * m, l],
                    kt[2 * m + 1, l], gt[2 * m + 1, l], kt[mn, l], gt[mn, l])  # fmt: skip
            for l in range(L):
                p[l], w[l] = _tangent_step(
                    p[l], w[l], u[l], s2[l], s3[l], s4[l], z2[l], bb[l], hh[l],
                    kt[2 * m, l], kt[2 * m + 1, l], kt[mn, l])  # fmt: skip
            for l in range(L):
                u[l] = un[l]
                v[l] = vn[l]
        elif gated:
            for l in range(L):
                u[l], v[l], _, _, _ = _rk4_step_contact(
                    u[l], v[l], z2[l], bb[l], hh[l], kt[2 * m, l], gt[2 * m, l],
                    kt[2 * m + 1, l], gt[2 * m + 1, l], kt[mn, l], gt[mn, l])  # fmt: skip
        else:
            for l in range(L):
                u[l], v[l], _, _, _ = _rk4_step(
                    u[l], v[l], z2[l], bb[l], hh[l], kt[2 * m, l], gt[2 * m, l],
                    kt[2 * m + 1, l], gt[2 * m + 1, l], kt[mn, l], gt[mn, l])  # fmt: skip
    for l in range(used):
        i = i0 + l
        u0[i] = u[l]
        du0[i] = v[l]
        for s in range(N_STATS):
            stats[i, s] = st[s, l]
        fail_step[i] = failed[l]


@numba.njit(cache=True, inline="always")
def _observe(st, region, l, u, v, bb, z2, k, e, j, side, gated):
    """Statistics of lane l at a recorded sample (state at tau = n h, phase index m0);
    contact regions relative to the loaded flank `side`."""
    r = side * _region(u, bb)
    st[STAT_UMIN, l] = min(st[STAT_UMIN, l], u)
    st[STAT_UMAX, l] = max(st[STAT_UMAX, l], u)
    st[STAT_USUM, l] += u
    st[STAT_USQ, l] += u * u
    # the dynamic transmission error x = u + e (its mean e_m left out)
    x = u + e
    st[STAT_XMIN, l] = min(st[STAT_XMIN, l], x)
    st[STAT_XMAX, l] = max(st[STAT_XMAX, l], x)
    st[STAT_XSUM, l] += x
    st[STAT_XSQ, l] += x * x
    force = (_force_gated(k, 0.0, 0.0, u, v, z2, bb) if gated
             else _force_free(k, 0.0, 0.0, u, v, z2, bb))  # fmt: skip
    st[STAT_FMAX, l] = max(st[STAT_FMAX, l], force)
    st[STAT_FMIN, l] = min(st[STAT_FMIN, l], force)
    if j > 0:
        st[STAT_SEPARATIONS, l] += (r == 0) * (region[l] != 0)
        st[STAT_BACKSIDE, l] += (r == -1) * (region[l] != -1)
    st[STAT_GAPSTEPS, l] += r == 0
    st[STAT_BACKSTEPS, l] += r == -1
    region[l] = r


@numba.njit(cache=True)
def monodromy(u0, du0, zeta, b, h, ktab, gtab, steps, N, gated):
    """Integrate Eq. 13 and its variational equation over `steps` RK4 steps from (u0, du0).

    The same step functions as the batch kernel (and its Lyapunov exponent), with the
    tables of one member (:func:`gearmbs.sdof.excitation_tables`, N steps per mesh
    period, starting at phase 0). Returns the end state and the 2x2 monodromy matrix
    ``[[du/du0, du/ddu0], [ddu/du0, ddu/ddu0]]``.
    """
    u, v = u0, du0
    p1, w1, p2, w2 = 1.0, 0.0, 0.0, 1.0
    z2 = 2.0 * zeta
    for n in range(steps):
        m = n % N
        mn = 2 * ((m + 1) % N)
        k0, g0, k1, g1, k2, g2 = ktab[2 * m], gtab[2 * m], ktab[2 * m + 1], gtab[2 * m + 1], ktab[mn], gtab[mn]
        if gated:
            un, vn, s2, s3, s4 = _rk4_step_contact(u, v, z2, b, h, k0, g0, k1, g1, k2, g2)
            p1, w1 = _tangent_step_contact(p1, w1, u, s2, s3, s4, z2, b, h, k0, k1, k2)
            p2, w2 = _tangent_step_contact(p2, w2, u, s2, s3, s4, z2, b, h, k0, k1, k2)
        else:
            un, vn, s2, s3, s4 = _rk4_step(u, v, z2, b, h, k0, g0, k1, g1, k2, g2)
            p1, w1 = _tangent_step(p1, w1, u, s2, s3, s4, z2, b, h, k0, k1, k2)
            p2, w2 = _tangent_step(p2, w2, u, s2, s3, s4, z2, b, h, k0, k1, k2)
        u, v = un, vn
    M = np.empty((2, 2))
    M[0, 0], M[0, 1], M[1, 0], M[1, 1] = p1, p2, w1, w2
    return u, v, M
