"""Compiled fixed-step RK4 for batches of lateral-torsional gear systems.

The state is the free coordinates of an :class:`gearmbs.assembly.Assembly` (lumped pair:
x1, y1, theta1, x2, y2, theta2). Linear parts are dense matrices; the meshes and bearing
clearances are evaluated with the package's single formulas (the contact force of
:mod:`gearmbs.mesh` and the dead zones of :mod:`gearmbs.backlash`, compiled here). k, e
and their phase derivatives come from periodic tables of the one Fourier series
(:func:`gearmbs.excitation.fourier_series`), read by cubic Hermite interpolation (error
about 1e-10 of the amplitude at the default 2048 points per mesh cycle), so the mesh phase
may come from time or from the gear angle.
"""

import math

import numba
import numpy as np

from .backlash import make_dead_zone, make_flank_contact
from .mesh import make_contact_force, make_two_flank_forces, step_python

_dead = numba.njit(cache=True)(make_dead_zone(min, max))
_flank = numba.njit(cache=True)(make_flank_contact(max))
_contact = numba.njit(cache=True)(make_contact_force(_dead))
_step = numba.njit(cache=True)(step_python)
_two = numba.njit(cache=True)(make_two_flank_forces(_flank, _step))

TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, inline="always")
def _excitation(m, phase, rate, km, ktab, kdtab, etab, edtab, eddtab):
    """k, e and e_t of mesh m at `phase` by periodic cubic Hermite interpolation of the
    tables over [0, 2 pi) (values and phase derivatives), sharing one cell lookup."""
    T = ktab.shape[1]
    s = phase * (T / TWO_PI)
    fl = math.floor(s)
    u = s - fl
    i0 = int(fl) % T
    i1 = i0 + 1 if i0 + 1 < T else 0
    hc = TWO_PI / T
    u2 = u * u
    u3 = u2 * u
    h00 = 2 * u3 - 3 * u2 + 1
    h10 = (u3 - 2 * u2 + u) * hc
    h01 = -2 * u3 + 3 * u2
    h11 = (u3 - u2) * hc
    k = km[m] + h00 * ktab[m, i0] + h10 * kdtab[m, i0] + h01 * ktab[m, i1] + h11 * kdtab[m, i1]
    e = h00 * etab[m, i0] + h10 * edtab[m, i0] + h01 * etab[m, i1] + h11 * edtab[m, i1]
    e_t = rate * (h00 * edtab[m, i0] + h10 * eddtab[m, i0] + h01 * edtab[m, i1]
                  + h11 * eddtab[m, i1])  # fmt: skip
    return k, e, e_t


@numba.njit(cache=True, parallel=True)
def rk4_lateral_batch(q0, v0, h, n_skip, n_rec, N, Minv, rowptr, cols, vals, f, V, Vc, km, cm,
                      bm, two, angle, pdof, psign, teeth, theta_ref, omega_e, ktab, kdtab, etab,
                      edtab, eddtab, brg_idx, brg_K, brg_C, brg_c, ctrl, rec_idx, traj,
                      delta_rec, force_rec, poinc, lyap_d0, P, lyap, fail, MV, MVc):  # fmt: skip
    """Integrate B systems; see :func:`gearmbs.lateral.simulate_lateral_batch`.

    The linear part arrives premultiplied by the inverse mass matrix: ``[M^-1 K, M^-1 D]``
    acting on ``[q, v]`` as a sparse matrix in CSR form (`rowptr`, `cols` in 0..2n, and
    per-member `vals`, since the gyroscopic part depends on the speed), ``f`` is
    ``M^-1 f``, and ``MV``, ``MVc`` hold ``M^-1 v`` of each mesh line. One RK4 step is a loop over its four stages around the one acceleration
    evaluation (written once, inline: a call per stage with this many array arguments
    costs more than the arithmetic).

    Records from step `n_skip` on, `n_rec` steps: the coordinates `rec_idx` (and their
    rates) into ``traj`` (B, n_rec + 1, 2 len(rec_idx)), each mesh's deflection and force
    into ``delta_rec``/``force_rec`` (B, meshes, n_rec + 1) if their last dimension is
    non-zero, and the full state once per mesh period into ``poinc``. With
    ``lyap_d0 > 0`` a companion trajectory started `lyap_d0` away (along the first mesh
    deflection) gives the largest Lyapunov exponent per unit time (Benettin's method,
    renormalised every period) in ``lyap``; the separation is measured after the
    projector `P` removes its rigid-body (free rotation) part, which neither grows nor
    decays.
    """
    for i in numba.prange(q0.shape[0]):
        _integrate_member(i, q0, v0, h, n_skip, n_rec, N, Minv, rowptr, cols, vals, f, V, Vc, km, cm, bm, two, angle, pdof, psign, teeth, theta_ref, omega_e, ktab, kdtab, etab, edtab, eddtab, brg_idx, brg_K, brg_C, brg_c, ctrl, rec_idx, traj, delta_rec, force_rec, poinc, lyap_d0, P, lyap, fail, MV, MVc)  # fmt: skip


@numba.njit(cache=True)
def _integrate_member(i, q0, v0, h, n_skip, n_rec, N, Minv, rowptr, cols, vals, f, V, Vc, km, cm, bm, two, angle, pdof, psign, teeth, theta_ref, omega_e, ktab, kdtab, etab, edtab, eddtab, brg_idx, brg_K, brg_C, brg_c, ctrl, rec_idx, traj, delta_rec, force_rec, poinc, lyap_d0, P, lyap, fail, MV, MVc):  # fmt: skip
    """Member i of :func:`rk4_lateral_batch` (a function of its own: the compiler
    optimises a plain loop nest better than the body of a parallel loop)."""
    B = q0.shape[0]
    n = q0.shape[1]
    nm = V.shape[0]
    nb = brg_idx.shape[0]
    rec = traj.shape[1] > 0
    recd = delta_rec.shape[2] > 0
    use_l = lyap_d0 > 0.0
    n_tr = 2 if use_l else 1
    hh = h[i]
    vi = vals[i]
    fi = f[i]
    # states: row 0 the trajectory, row 1 the Lyapunov companion
    Q = np.empty((2, n))
    W = np.empty((2, n))
    Q[0] = q0[i]
    W[0] = v0[i]
    Q[1] = q0[i]
    W[1] = v0[i]
    if use_l:
        nrm = 0.0
        for a in range(n):
            nrm += V[0, a] * V[0, a]
        for a in range(n):
            Q[1, a] += lyap_d0 * V[0, a] / nrm
    ys = np.empty(2 * n)  # stage state [q, v]
    kq = np.empty((4, n))
    kv = np.empty((4, n))
    forces = np.empty(nm)
    dq = np.empty(n)
    dv = np.empty(n)
    kc = ctrl[i, 0]
    cc = ctrl[i, 1]
    use_c = kc != 0.0 or cc != 0.0
    cdof = int(ctrl[i, 4])
    logsum = 0.0
    for step in range(n_skip + n_rec + 1):
        t = step * hh
        j = step - n_skip
        if use_l and step % N == 0 and step > 0:
            for a in range(n):
                sq = 0.0
                sv = 0.0
                for b in range(n):
                    sq += P[a, b] * (Q[1, b] - Q[0, b])
                    sv += P[a, b] * (W[1, b] - W[0, b])
                dq[a] = sq
                dv[a] = sv
            dist = 0.0
            for a in range(n):
                dist += dq[a] * dq[a]
            dist = math.sqrt(dist)
            if j > 0:
                logsum += math.log(dist / lyap_d0)
            for a in range(n):
                Q[1, a] = Q[0, a] + dq[a] * lyap_d0 / dist
                W[1, a] = W[0, a] + dv[a] * lyap_d0 / dist
        ok = True
        for a in range(n):
            if not (math.isfinite(Q[0, a]) and math.isfinite(W[0, a])):
                ok = False
        if not ok:
            fail[i] = step
            break
        last = step == n_skip + n_rec
        for tr in range(n_tr):
            if tr == 1 and last:
                break
            for stage in range(4):
                if stage == 0:
                    ts = t
                    for a in range(n):
                        ys[a] = Q[tr, a]
                        ys[n + a] = W[tr, a]
                else:
                    c = hh if stage == 3 else 0.5 * hh
                    ts = t + c
                    for a in range(n):
                        ys[a] = Q[tr, a] + c * kq[stage - 1, a]
                        ys[n + a] = W[tr, a] + c * kv[stage - 1, a]
                qs = ys[:n]
                vs = ys[n:]
                # ---- acceleration at (ts, qs, vs): the one evaluation ----
                for a in range(n):
                    acc = fi[a]
                    for p_ in range(rowptr[a], rowptr[a + 1]):
                        acc -= vi[p_] * ys[cols[p_]]
                    kv[stage, a] = acc
                    kq[stage, a] = vs[a]
                for m in range(nm):
                    if angle[m]:
                        phase = teeth[m] * psign[m] * (qs[pdof[m]] - theta_ref[i, m])
                        rate = teeth[m] * psign[m] * vs[pdof[m]]
                    else:
                        phase = omega_e[i, m] * ts
                        rate = omega_e[i, m]
                    k, e, e_t = _excitation(m, phase, rate, km, ktab, kdtab, etab, edtab,
                                            eddtab)  # fmt: skip
                    d = 0.0
                    dd = 0.0
                    for a in range(n):
                        d += V[m, a] * qs[a]
                        dd += V[m, a] * vs[a]
                    if two[m]:
                        dc = 0.0
                        ddc = 0.0
                        for a in range(n):
                            dc += Vc[m, a] * qs[a]
                            ddc += Vc[m, a] * vs[a]
                        fd, fc = _two(k, e, e_t, d, dd, dc, ddc, cm[m], bm[m])
                        for a in range(n):
                            kv[stage, a] -= fd * MV[m, a] + fc * MVc[m, a]
                        forces[m] = fd - fc
                    else:
                        F = _contact(k, e, e_t, d, dd, cm[m], bm[m])
                        for a in range(n):
                            kv[stage, a] -= F * MV[m, a]
                        forces[m] = F
                for jb in range(nb):
                    ix = brg_idx[jb, 0]
                    iy = brg_idx[jb, 1]
                    x = qs[ix]
                    y = qs[iy]
                    r = math.sqrt(x * x + y * y)
                    sc = max(r - brg_c[jb], 0.0) / r if r > brg_c[jb] else 0.0
                    fx = (brg_K[jb, 0, 0] * sc * x + brg_K[jb, 0, 1] * sc * y
                          + brg_C[jb, 0, 0] * vs[ix] + brg_C[jb, 0, 1] * vs[iy])  # fmt: skip
                    fy = (brg_K[jb, 1, 0] * sc * x + brg_K[jb, 1, 1] * sc * y
                          + brg_C[jb, 1, 0] * vs[ix] + brg_C[jb, 1, 1] * vs[iy])  # fmt: skip
                    for a in range(n):
                        kv[stage, a] -= Minv[a, ix] * fx + Minv[a, iy] * fy
                if use_c:
                    T = kc * (ctrl[i, 2] * ts + ctrl[i, 3] - qs[cdof]) + cc * (ctrl[i, 2] - vs[cdof])
                    for a in range(n):
                        kv[stage, a] += Minv[a, cdof] * T
                # ---- end of the acceleration ----
                if stage == 0 and tr == 0 and j >= 0:
                    if rec:
                        for r_ in range(rec_idx.shape[0]):
                            traj[i, j, r_] = Q[0, rec_idx[r_]]
                            traj[i, j, rec_idx.shape[0] + r_] = W[0, rec_idx[r_]]
                    if recd:
                        for m in range(nm):
                            d = 0.0
                            for a in range(n):
                                d += V[m, a] * Q[0, a]
                            delta_rec[i, m, j] = d
                            force_rec[i, m, j] = forces[m]
                    if j % N == 0:
                        kk = j // N
                        for a in range(n):
                            poinc[i, kk, a] = Q[0, a]
                            poinc[i, kk, n + a] = W[0, a]
                if last:
                    break
            if last:
                break
            for a in range(n):
                Q[tr, a] += hh / 6.0 * (kq[0, a] + 2.0 * kq[1, a] + 2.0 * kq[2, a] + kq[3, a])
                W[tr, a] += hh / 6.0 * (kv[0, a] + 2.0 * kv[1, a] + 2.0 * kv[2, a] + kv[3, a])
    q0[i] = Q[0]
    v0[i] = W[0]
    if use_l:
        lyap[i] = logsum / (n_rec * hh)
