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

from ..pair.backlash import dead_zone_slope, make_dead_zone, make_flank_contact, make_radial_dead_zone
from ..pair.mesh import make_contact_force, make_two_flank_forces, step_python

_dead = numba.njit(cache=True, inline="always")(make_dead_zone(min, max))
_radial = numba.njit(cache=True, inline="always")(make_radial_dead_zone(math.sqrt, max))
_flank = numba.njit(cache=True)(make_flank_contact(max))
_in_contact = numba.njit(cache=True, inline="always")(dead_zone_slope)
_contact = numba.njit(cache=True, inline="always")(make_contact_force(_dead))
_contact_gated = numba.njit(cache=True, inline="always")(make_contact_force(_dead, _in_contact))
_step = numba.njit(cache=True)(step_python)
_two = numba.njit(cache=True)(make_two_flank_forces(_flank, _step))
_two_gated = numba.njit(cache=True)(make_two_flank_forces(_flank, _step, _in_contact))


@numba.njit(cache=True, inline="always")
def _one_line(gap, k, e, e_t, d, dd, c, b):
    # gap: the damper acts in the gap too (the paper), else only in contact
    return _contact(k, e, e_t, d, dd, c, b) if gap else _contact_gated(k, e, e_t, d, dd, c, b)


@numba.njit(cache=True, inline="always")
def _two_lines(gap, k, e, e_t, d, dd, dc, ddc, c, b):
    if gap:
        return _two(k, e, e_t, d, dd, dc, ddc, c, b)
    return _two_gated(k, e, e_t, d, dd, dc, ddc, c, b)


TWO_PI = 2.0 * math.pi
#: members integrated side by side per group (the loop over them is vectorised)
LANES = 16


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
                      delta_rec, force_rec, poinc, lyap_d0, P, lyap, fail, MV, MVc, staged,
                      stab, gapm, lanes=LANES):  # fmt: skip
    """Integrate B systems; see :func:`gearmbs.lateral.simulate_lateral_batch`.

    The linear part arrives premultiplied by the inverse mass matrix: ``[M^-1 K, M^-1 D]``
    acting on ``[q, v]`` as a sparse matrix in CSR form (`rowptr`, `cols` in 0..2n, and
    per-member `vals`, since the gyroscopic part depends on the speed), ``f`` is
    ``M^-1 f``, and ``MV``, ``MVc`` hold ``M^-1 v`` of each mesh line.

    Members are integrated in groups of `lanes` side by side (as the SDOF kernel does):
    every operation of a step is a loop over the lanes of the group, in the order a
    one-lane run takes, so results do not depend on `lanes`. One RK4 step is a loop over
    its four stages around the one acceleration evaluation (written once, inline).

    Records from step `n_skip` on, `n_rec` steps: the coordinates `rec_idx` (and their
    rates) into ``traj`` (B, n_rec + 1, 2 len(rec_idx)), each mesh's deflection and force
    into ``delta_rec``/``force_rec`` (B, meshes, n_rec + 1) if their last dimension is
    non-zero, and the full state once per mesh period into ``poinc``. With
    ``lyap_d0 > 0`` a companion trajectory started `lyap_d0` away (along the first mesh
    deflection) gives the largest Lyapunov exponent per unit time (Benettin's method,
    renormalised every period) in ``lyap``; the separation is measured after the
    projector `P` removes its rigid-body (free rotation) part, which neither grows nor
    decays. ``fail`` gets the first period-start step with a non-finite state (or -1).
    """
    B = q0.shape[0]
    groups = (B + lanes - 1) // lanes
    for g in numba.prange(groups):
        _integrate_group(g * lanes, min(lanes, B - g * lanes), lanes, q0, v0, h, n_skip, n_rec,
                         N, Minv, rowptr, cols, vals, f, V, Vc, km, cm, bm, two, angle, pdof,
                         psign, teeth, theta_ref, omega_e, ktab, kdtab, etab, edtab, eddtab,
                         brg_idx, brg_K, brg_C, brg_c, ctrl, rec_idx, traj, delta_rec,
                         force_rec, poinc, lyap_d0, P, lyap, fail, MV, MVc, staged,
                         stab, gapm)  # fmt: skip


@numba.njit(cache=True)
def _integrate_group(i0, used, L, q0, v0, h, n_skip, n_rec, N, Minv, rowptr, cols, vals, f, V,
                     Vc, km, cm, bm, two, angle, pdof, psign, teeth, theta_ref, omega_e, ktab,
                     kdtab, etab, edtab, eddtab, brg_idx, brg_K, brg_C, brg_c, ctrl, rec_idx,
                     traj, delta_rec, force_rec, poinc, lyap_d0, P, lyap, fail, MV, MVc, staged,
                     stab, gapm):  # fmt: skip
    """Members ``i0 .. i0 + used - 1`` in `L` lanes (spare lanes repeat the last member)."""
    n = q0.shape[1]
    nm = V.shape[0]
    nb = brg_idx.shape[0]
    nnz = cols.shape[0]
    rec = traj.shape[1] > 0
    recd = delta_rec.shape[2] > 0
    use_l = lyap_d0 > 0.0
    n_tr = 2 if use_l else 1
    # lane-major copies of the member data
    hh = np.empty(L)
    vi = np.empty((nnz, L))
    fi = np.empty((n, L))
    th = np.empty((nm, L))
    we = np.empty((nm, L))
    ct = np.empty((5, L))
    # states: [0] the trajectory, [1] the Lyapunov companion
    Q = np.empty((2, n, L))
    W = np.empty((2, n, L))
    for l in range(L):
        i = i0 + min(l, used - 1)
        hh[l] = h[i]
        for p_ in range(nnz):
            vi[p_, l] = vals[i, p_]
        for a in range(n):
            fi[a, l] = f[i, a]
            Q[0, a, l] = q0[i, a]
            W[0, a, l] = v0[i, a]
            Q[1, a, l] = q0[i, a]
            W[1, a, l] = v0[i, a]
        for m in range(nm):
            th[m, l] = theta_ref[i, m]
            we[m, l] = omega_e[i, m]
        for c in range(5):
            ct[c, l] = ctrl[i, c]
    if use_l:
        nrm = 0.0
        for a in range(n):
            nrm += V[0, a] * V[0, a]
        for a in range(n):
            for l in range(L):
                Q[1, a, l] += lyap_d0 * V[0, a] / nrm
    use_c = False
    for l in range(L):
        use_c = use_c or ct[0, l] != 0.0 or ct[1, l] != 0.0
    cdof = int(ct[4, 0])
    ys = np.empty((2 * n, L))  # stage state [q, v]
    kq = np.empty((4, n, L))
    kv = np.empty((4, n, L))
    forces = np.empty((nm, L))
    d = np.empty(L)
    dd = np.empty(L)
    dc = np.empty(L)
    ddc = np.empty(L)
    F1 = np.empty(L)
    F2 = np.empty(L)
    ts = np.empty(L)
    dq = np.empty((n, L))
    dv = np.empty((n, L))
    dist = np.empty(L)
    logsum = np.zeros(L)
    failed = np.full(L, -1, np.int64)
    for step in range(n_skip + n_rec + 1):
        j = step - n_skip
        if use_l and step % N == 0 and step > 0:
            for a in range(n):
                for l in range(L):
                    dq[a, l] = 0.0
                    dv[a, l] = 0.0
                for b in range(n):
                    for l in range(L):
                        dq[a, l] += P[a, b] * (Q[1, b, l] - Q[0, b, l])
                        dv[a, l] += P[a, b] * (W[1, b, l] - W[0, b, l])
            for l in range(L):
                dist[l] = 0.0
            for a in range(n):
                for l in range(L):
                    dist[l] += dq[a, l] * dq[a, l]
            for l in range(L):
                dist[l] = math.sqrt(dist[l])
                if j > 0:
                    logsum[l] += math.log(dist[l] / lyap_d0)
            for a in range(n):
                for l in range(L):
                    Q[1, a, l] = Q[0, a, l] + dq[a, l] * lyap_d0 / dist[l]
                    W[1, a, l] = W[0, a, l] + dv[a, l] * lyap_d0 / dist[l]
        if step % N == 0:
            for l in range(L):
                ok = True
                for a in range(n):
                    ok = ok and math.isfinite(Q[0, a, l]) and math.isfinite(W[0, a, l])
                failed[l] = step if (not ok and failed[l] < 0) else failed[l]
        last = step == n_skip + n_rec
        for tr in range(n_tr):
            if tr == 1 and last:
                break
            for stage in range(4):
                if stage == 0:
                    for l in range(L):
                        ts[l] = step * hh[l]
                    for a in range(n):
                        for l in range(L):
                            ys[a, l] = Q[tr, a, l]
                            ys[n + a, l] = W[tr, a, l]
                else:
                    for l in range(L):
                        c = hh[l] if stage == 3 else 0.5 * hh[l]
                        ts[l] = step * hh[l] + c
                    for a in range(n):
                        for l in range(L):
                            c = hh[l] if stage == 3 else 0.5 * hh[l]
                            ys[a, l] = Q[tr, a, l] + c * kq[stage - 1, a, l]
                            ys[n + a, l] = W[tr, a, l] + c * kv[stage - 1, a, l]
                # ---- acceleration at (ts, ys): the one evaluation ----
                for a in range(n):
                    for l in range(L):
                        kv[stage, a, l] = fi[a, l]
                        kq[stage, a, l] = ys[n + a, l]
                    for p_ in range(rowptr[a], rowptr[a + 1]):
                        col = cols[p_]
                        for l in range(L):
                            kv[stage, a, l] -= vi[p_, l] * ys[col, l]
                for m in range(nm):
                    for l in range(L):
                        d[l] = 0.0
                        dd[l] = 0.0
                        dc[l] = 0.0
                        ddc[l] = 0.0
                    for a in range(n):
                        for l in range(L):
                            d[l] += V[m, a] * ys[a, l]
                            dd[l] += V[m, a] * ys[n + a, l]
                    if two[m]:
                        for a in range(n):
                            for l in range(L):
                                dc[l] += Vc[m, a] * ys[a, l]
                                ddc[l] += Vc[m, a] * ys[n + a, l]
                    # time phase at the first mesh's frequency: the stage phases are the
                    # same 2N points for every member, tabulated exactly (as the SDOF kernel);
                    # the lane loops hold no branch, so they vectorise (the dead zone becomes
                    # a select instead of a mispredicted jump)
                    ms = step % N
                    si = 2 * ms if stage == 0 else (2 * ms + 1 if stage < 3 else 2 * ((ms + 1) % N))
                    if staged[m]:
                        ks = km[m] + stab[m, 0, si]
                        es = stab[m, 1, si]
                        ss = stab[m, 2, si]
                        if two[m]:
                            for l in range(L):
                                F1[l], F2[l] = _two_lines(gapm[m], ks, es, we[m, l] * ss, d[l],
                                                          dd[l], dc[l], ddc[l], cm[m], bm[m])  # fmt: skip
                        else:
                            for l in range(L):
                                F1[l] = _one_line(gapm[m], ks, es, we[m, l] * ss, d[l], dd[l],
                                                  cm[m], bm[m])  # fmt: skip
                    else:
                        for l in range(L):
                            if angle[m]:
                                phase = teeth[m] * psign[m] * (ys[pdof[m], l] - th[m, l])
                                rate = teeth[m] * psign[m] * ys[n + pdof[m], l]
                            else:
                                phase = we[m, l] * ts[l]
                                rate = we[m, l]
                            k, e, e_t = _excitation(m, phase, rate, km, ktab, kdtab, etab, edtab,
                                                    eddtab)  # fmt: skip
                            if two[m]:
                                F1[l], F2[l] = _two_lines(gapm[m], k, e, e_t, d[l], dd[l], dc[l],
                                                          ddc[l], cm[m], bm[m])  # fmt: skip
                            else:
                                F1[l] = _one_line(gapm[m], k, e, e_t, d[l], dd[l], cm[m], bm[m])
                    for l in range(L):
                        forces[m, l] = F1[l] - F2[l] if two[m] else F1[l]
                    for a in range(n):
                        if two[m]:
                            for l in range(L):
                                kv[stage, a, l] -= F1[l] * MV[m, a] + F2[l] * MVc[m, a]
                        else:
                            for l in range(L):
                                kv[stage, a, l] -= F1[l] * MV[m, a]
                for jb in range(nb):
                    ix = brg_idx[jb, 0]
                    iy = brg_idx[jb, 1]
                    for l in range(L):
                        x = ys[ix, l]
                        y = ys[iy, l]
                        sc = _radial(x, y, brg_c[jb])
                        F1[l] = (brg_K[jb, 0, 0] * sc * x + brg_K[jb, 0, 1] * sc * y
                                 + brg_C[jb, 0, 0] * ys[n + ix, l] + brg_C[jb, 0, 1] * ys[n + iy, l])  # fmt: skip
                        F2[l] = (brg_K[jb, 1, 0] * sc * x + brg_K[jb, 1, 1] * sc * y
                                 + brg_C[jb, 1, 0] * ys[n + ix, l] + brg_C[jb, 1, 1] * ys[n + iy, l])  # fmt: skip
                    for a in range(n):
                        for l in range(L):
                            kv[stage, a, l] -= Minv[a, ix] * F1[l] + Minv[a, iy] * F2[l]
                if use_c:
                    for l in range(L):
                        F1[l] = (ct[0, l] * (ct[2, l] * ts[l] + ct[3, l] - ys[cdof, l])
                                 + ct[1, l] * (ct[2, l] - ys[n + cdof, l]))  # fmt: skip
                    for a in range(n):
                        for l in range(L):
                            kv[stage, a, l] += Minv[a, cdof] * F1[l]
                # ---- end of the acceleration ----
                if stage == 0 and tr == 0 and j >= 0:
                    for l in range(used):
                        i = i0 + l
                        if rec:
                            for r_ in range(rec_idx.shape[0]):
                                traj[i, j, r_] = Q[0, rec_idx[r_], l]
                                traj[i, j, rec_idx.shape[0] + r_] = W[0, rec_idx[r_], l]
                        if recd:
                            for m in range(nm):
                                s_ = 0.0
                                for a in range(n):
                                    s_ += V[m, a] * Q[0, a, l]
                                delta_rec[i, m, j] = s_
                                force_rec[i, m, j] = forces[m, l]
                        if j % N == 0:
                            kk = j // N
                            for a in range(n):
                                poinc[i, kk, a] = Q[0, a, l]
                                poinc[i, kk, n + a] = W[0, a, l]
                if last:
                    break
            if last:
                break
            for a in range(n):
                for l in range(L):
                    Q[tr, a, l] += hh[l] / 6.0 * (kq[0, a, l] + 2.0 * kq[1, a, l]
                                                  + 2.0 * kq[2, a, l] + kq[3, a, l])  # fmt: skip
                    W[tr, a, l] += hh[l] / 6.0 * (kv[0, a, l] + 2.0 * kv[1, a, l]
                                                  + 2.0 * kv[2, a, l] + kv[3, a, l])  # fmt: skip
    for l in range(used):
        i = i0 + l
        for a in range(n):
            q0[i, a] = Q[0, a, l]
            v0[i, a] = W[0, a, l]
        fail[i] = failed[l]
        if use_l:
            lyap[i] = logsum[l] / (n_rec * hh[l])
