"""Compiled fixed-step RK4 of the nonlinear planetary stage (absolute coordinates).

The same forces as :meth:`gearmbs.planetary.dynamics.StageForces.planet` (the tests hold
the two to round-off), with the package's contact force (:func:`gearmbs.mesh.make_contact_force`
over the dead zone of :mod:`gearmbs.backlash`) compiled here; k, e and de/dt of every mesh
come from tables of the one Fourier series evaluated at the exact phases of the RK4 stages
(a mesh period is a whole number of steps, so the tables are periodic in the step).
"""

import math

import numba
import numpy as np

from ..pair.backlash import dead_zone_slope, make_dead_zone
from ..pair.mesh import make_contact_force

_dead = numba.njit(cache=True, inline="always")(make_dead_zone(min, max))
_in_contact = numba.njit(cache=True, inline="always")(dead_zone_slope)
_contact = numba.njit(cache=True, inline="always")(make_contact_force(_dead))
_contact_gated = numba.njit(cache=True, inline="always")(make_contact_force(_dead, _in_contact))


@numba.njit(cache=True)
def stage_forces(s, q, v, out, N, a, psi, alpha, rb, rbp, kc, bl, gap, tab, pin_e, kp, cp,
                 K9, C9, torques):  # fmt: skip
    """Generalized forces into `out` at RK4 stage index `s` (into the tables).

    alpha = (-alpha_s, alpha_r), rb = (r_bs, r_br), rbp = (r_bp_s, -r_bp_r), kc = (c_s, c_r),
    bl = (b_s, b_r), gap = (gap damping s, r); tab[k, 0..2, s] = k - km... see the caller.
    """
    n = q.shape[0]
    for i in range(n):
        out[i] = 0.0
    for i in range(9):
        acc = 0.0
        for j in range(9):
            acc += K9[i, j] * q[j] + C9[i, j] * v[j]
        out[i] = -acc
    out[2] += torques[0]
    out[5] += torques[1]
    out[8] += torques[2]
    phi = q[8]
    dphi = v[8]
    for p in range(N):
        o = 9 + 3 * p
        b0 = phi + psi[p]
        erx, ery = math.cos(b0), math.sin(b0)
        etx, ety = -ery, erx
        wx = q[o] + a * math.cos(psi[p]) - a * erx
        wy = q[o + 1] + a * math.sin(psi[p]) - a * ery
        wdx = v[o] - a * dphi * etx
        wdy = v[o + 1] - a * dphi * ety
        for mesh in range(2):
            off = 3 * mesh
            beta = b0 + alpha[mesh]
            nx, ny = math.cos(beta), math.sin(beta)
            tx, ty = -ny, nx
            rx, ry = q[off] - wx, q[off + 1] - wy
            rdx, rdy = v[off] - wdx, v[off + 1] - wdy
            r1, r2 = rb[mesh], rbp[mesh]
            d = tx * rx + ty * ry + r1 * (q[off + 2] - phi) + r2 * (q[o + 2] - phi)
            dd = (-dphi * (nx * rx + ny * ry) + tx * rdx + ty * rdy + r1 * (v[off + 2] - dphi)
                  + r2 * (v[o + 2] - dphi))  # fmt: skip
            k = mesh * N + p
            kk, e, e_t = tab[k, 0, s], tab[k, 1, s], tab[k, 2, s]
            if gap[mesh]:
                F = _contact(kk, e, e_t, d, dd, kc[mesh], bl[mesh])
            else:
                F = _contact_gated(kk, e, e_t, d, dd, kc[mesh], bl[mesh])
            gphi = -(nx * rx + ny * ry) + a * (tx * etx + ty * ety) - r1 - r2
            out[off] -= F * tx
            out[off + 1] -= F * ty
            out[off + 2] -= F * r1
            out[o] += F * tx
            out[o + 1] += F * ty
            out[o + 2] -= F * r2
            out[8] -= F * gphi
        Et, Er = pin_e[p, 0], pin_e[p, 1]
        Wx = q[6] - wx + Er * erx + Et * etx
        Wy = q[7] - wy + Er * ery + Et * ety
        px, py = (a + Er) * etx - Et * erx, (a + Er) * ety - Et * ery
        Wdx = v[6] + dphi * px - v[o]
        Wdy = v[7] + dphi * py - v[o + 1]
        dr = erx * Wx + ery * Wy
        dt = etx * Wx + ety * Wy
        ddr = erx * Wdx + ery * Wdy + dphi * (etx * Wx + ety * Wy)
        ddt = etx * Wdx + ety * Wdy - dphi * (erx * Wx + ery * Wy)
        fr = kp * dr + cp * ddr
        ft = kp * dt + cp * ddt
        gr = (etx * Wx + ety * Wy) + erx * px + ery * py
        gt = -(erx * Wx + ery * Wy) + etx * px + ety * py
        Fx, Fy = fr * erx + ft * etx, fr * ery + ft * ety
        out[6] -= Fx
        out[7] -= Fy
        out[8] -= fr * gr + ft * gt
        out[o] += Fx
        out[o + 1] += Fy


@numba.njit(cache=True)
def rk4_stage(q0, v0, h, steps, first, spp, inv_m, N, a, psi, alpha, rb, rbp, kc, bl, gap, tab,
              pin_e, kp, cp, K9, C9, torques, Q, V):  # fmt: skip
    """Classical RK4 at step h; records (q, v) from step `first` on into Q, V. Returns the
    first step with a non-finite state, or -1."""
    n = q0.shape[0]
    q = q0.copy()
    v = v0.copy()
    a1 = np.empty(n)
    a2 = np.empty(n)
    a3 = np.empty(n)
    a4 = np.empty(n)
    tq = np.empty(n)
    tv = np.empty(n)
    for i in range(steps + 1):
        if i >= first:
            for j in range(n):
                Q[i - first, j] = q[j]
                V[i - first, j] = v[j]
        if i == steps:
            break
        s0 = 2 * (i % spp)
        s1 = s0 + 1
        s2 = (s0 + 2) % (2 * spp)
        stage_forces(s0, q, v, a1, N, a, psi, alpha, rb, rbp, kc, bl, gap, tab, pin_e, kp, cp,
                     K9, C9, torques)  # fmt: skip
        for j in range(n):
            a1[j] *= inv_m[j]
            tq[j] = q[j] + 0.5 * h * v[j]
            tv[j] = v[j] + 0.5 * h * a1[j]
        stage_forces(s1, tq, tv, a2, N, a, psi, alpha, rb, rbp, kc, bl, gap, tab, pin_e, kp, cp,
                     K9, C9, torques)  # fmt: skip
        for j in range(n):
            a2[j] *= inv_m[j]
            tq[j] = q[j] + 0.5 * h * (v[j] + 0.5 * h * a1[j])
            tv[j] = v[j] + 0.5 * h * a2[j]
        stage_forces(s1, tq, tv, a3, N, a, psi, alpha, rb, rbp, kc, bl, gap, tab, pin_e, kp, cp,
                     K9, C9, torques)  # fmt: skip
        for j in range(n):
            a3[j] *= inv_m[j]
            tq[j] = q[j] + h * (v[j] + 0.5 * h * a2[j])
            tv[j] = v[j] + h * a3[j]
        stage_forces(s2, tq, tv, a4, N, a, psi, alpha, rb, rbp, kc, bl, gap, tab, pin_e, kp, cp,
                     K9, C9, torques)  # fmt: skip
        bad = False
        for j in range(n):
            a4[j] *= inv_m[j]
            q[j] = q[j] + h * (v[j] + h / 6.0 * (a1[j] + a2[j] + a3[j]))
            v[j] = v[j] + h / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j])
            if not math.isfinite(v[j]):
                bad = True
        if bad:
            return i + 1
    return -1
