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


@numba.njit(cache=True)
def _hermite(tab, dtab, phase):
    """Periodic cubic Hermite interpolation of a table over [0, 2 pi) and its slope table."""
    T = tab.shape[0]
    s = phase / TWO_PI * T
    fl = math.floor(s)
    u = s - fl
    i0 = int(fl) % T
    i1 = (i0 + 1) % T
    hc = TWO_PI / T
    u2 = u * u
    u3 = u2 * u
    return ((2 * u3 - 3 * u2 + 1) * tab[i0] + (u3 - 2 * u2 + u) * hc * dtab[i0]
            + (-2 * u3 + 3 * u2) * tab[i1] + (u3 - u2) * hc * dtab[i1])  # fmt: skip


@numba.njit(cache=True)
def _accel(t, q, v, acc, i, Minv, K, D, f, V, Vc, km, cm, bm, two, angle, pdof, psign, teeth,
           theta_ref, omega_e, ktab, kdtab, etab, edtab, eddtab, brg_idx, brg_K, brg_C, brg_c,
           ctrl, forces, MV, MVc):  # fmt: skip
    """Accelerations of member i at (t, q, v); mesh forces written to `forces`.

    The linear part arrives premultiplied by the inverse mass matrix (``K``, ``D``, ``f``
    are ``M^-1 K``, ``M^-1 D``, ``M^-1 f``; ``MV`` and ``MVc`` hold ``M^-1 v`` of each
    mesh line), so each stage costs two matrix-vector products.
    """
    n = q.shape[0]
    for a in range(n):
        s = f[i, a]
        for b in range(n):
            s -= K[a, b] * q[b] + D[i, a, b] * v[b]
        acc[a] = s
    for m in range(V.shape[0]):
        if angle[m]:
            phase = teeth[m] * psign[m] * (q[pdof[m]] - theta_ref[i, m])
            rate = teeth[m] * psign[m] * v[pdof[m]]
        else:
            phase = omega_e[i, m] * t
            rate = omega_e[i, m]
        phase = phase % TWO_PI
        k = km[m] + _hermite(ktab[m], kdtab[m], phase)
        e = _hermite(etab[m], edtab[m], phase)
        e_t = rate * _hermite(edtab[m], eddtab[m], phase)
        d = 0.0
        dd = 0.0
        for a in range(n):
            d += V[m, a] * q[a]
            dd += V[m, a] * v[a]
        if two[m]:
            dc = 0.0
            ddc = 0.0
            for a in range(n):
                dc += Vc[m, a] * q[a]
                ddc += Vc[m, a] * v[a]
            fd, fc = _two(k, e, e_t, d, dd, dc, ddc, cm[m], bm[m])
            for a in range(n):
                acc[a] -= fd * MV[m, a] + fc * MVc[m, a]
            forces[m] = fd - fc
        else:
            F = _contact(k, e, e_t, d, dd, cm[m], bm[m])
            for a in range(n):
                acc[a] -= F * MV[m, a]
            forces[m] = F
    for j in range(brg_idx.shape[0]):
        ix = brg_idx[j, 0]
        iy = brg_idx[j, 1]
        x = q[ix]
        y = q[iy]
        r = math.sqrt(x * x + y * y)
        sc = max(r - brg_c[j], 0.0) / r if r > brg_c[j] else 0.0
        fx = brg_K[j, 0, 0] * sc * x + brg_K[j, 0, 1] * sc * y + brg_C[j, 0, 0] * v[ix] + brg_C[j, 0, 1] * v[iy]
        fy = brg_K[j, 1, 0] * sc * x + brg_K[j, 1, 1] * sc * y + brg_C[j, 1, 0] * v[ix] + brg_C[j, 1, 1] * v[iy]
        for a in range(n):
            acc[a] -= Minv[a, ix] * fx + Minv[a, iy] * fy
    if ctrl[i, 0] != 0.0 or ctrl[i, 1] != 0.0:
        dof = int(ctrl[i, 4])
        T = ctrl[i, 0] * (ctrl[i, 2] * t + ctrl[i, 3] - q[dof]) + ctrl[i, 1] * (ctrl[i, 2] - v[dof])
        for a in range(n):
            acc[a] += Minv[a, dof] * T


@numba.njit(cache=True, parallel=True)
def rk4_lateral_batch(q0, v0, h, n_skip, n_rec, N, Minv, K, D, f, V, Vc, km, cm, bm, two,
                      angle, pdof, psign, teeth, theta_ref, omega_e, ktab, kdtab, etab, edtab,
                      eddtab, brg_idx, brg_K, brg_C, brg_c, ctrl, rec_idx, traj, delta_rec,
                      force_rec, poinc, lyap_d0, P, lyap, fail, MV, MVc):  # fmt: skip
    """Integrate B systems; see :func:`gearmbs.lateral.simulate_lateral_batch`.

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
    B = q0.shape[0]
    n = q0.shape[1]
    nm = V.shape[0]
    rec = traj.shape[1] > 0
    recd = delta_rec.shape[2] > 0
    for i in numba.prange(B):
        q = q0[i].copy()
        v = v0[i].copy()
        hh = h[i]
        k1q = np.empty(n)
        k1v = np.empty(n)
        k2v = np.empty(n)
        k3v = np.empty(n)
        k4v = np.empty(n)
        qs = np.empty(n)
        vs = np.empty(n)
        v2 = np.empty(n)
        v3 = np.empty(n)
        v4 = np.empty(n)
        forces = np.empty(nm)
        use_l = lyap_d0 > 0.0
        n_tr = 2 if use_l else 1
        # companion state for the Lyapunov exponent
        ql = q.copy()
        vl = v.copy()
        if use_l:
            nrm = 0.0
            for a in range(n):
                nrm += V[0, a] * V[0, a]
            for a in range(n):
                ql[a] += lyap_d0 * V[0, a] / nrm
        logsum = 0.0
        for step in range(n_skip + n_rec + 1):
            t = step * hh
            j = step - n_skip
            if j >= 0:
                if rec or recd:
                    _accel(t, q, v, k1v, i, Minv, K, D, f, V, Vc, km, cm, bm, two, angle, pdof,
                           psign, teeth, theta_ref, omega_e, ktab, kdtab, etab, edtab, eddtab,
                           brg_idx, brg_K, brg_C, brg_c, ctrl, forces, MV, MVc)  # fmt: skip
                if rec:
                    for r in range(rec_idx.shape[0]):
                        traj[i, j, r] = q[rec_idx[r]]
                        traj[i, j, rec_idx.shape[0] + r] = v[rec_idx[r]]
                if recd:
                    for m in range(nm):
                        d = 0.0
                        for a in range(n):
                            d += V[m, a] * q[a]
                        delta_rec[i, m, j] = d
                        force_rec[i, m, j] = forces[m]
                if j % N == 0:
                    kk = j // N
                    for a in range(n):
                        poinc[i, kk, a] = q[a]
                        poinc[i, kk, n + a] = v[a]
            if use_l and step % N == 0 and step > 0:
                dq = np.empty(n)
                dv = np.empty(n)
                for a in range(n):
                    sq = 0.0
                    sv = 0.0
                    for b in range(n):
                        sq += P[a, b] * (ql[b] - q[b])
                        sv += P[a, b] * (vl[b] - v[b])
                    dq[a] = sq
                    dv[a] = sv
                dist = 0.0
                for a in range(n):
                    dist += dq[a] * dq[a]
                dist = math.sqrt(dist)
                if j > 0:
                    logsum += math.log(dist / lyap_d0)
                for a in range(n):
                    ql[a] = q[a] + dq[a] * lyap_d0 / dist
                    vl[a] = v[a] + dv[a] * lyap_d0 / dist
            if step == n_skip + n_rec:
                break
            ok = True
            for a in range(n):
                if not (math.isfinite(q[a]) and math.isfinite(v[a])):
                    ok = False
            if not ok:
                fail[i] = step
                break
            for tr in range(n_tr):
                qq = q if tr == 0 else ql
                vv = v if tr == 0 else vl
                _accel(t, qq, vv, k1v, i, Minv, K, D, f, V, Vc, km, cm, bm, two, angle, pdof,
                       psign, teeth, theta_ref, omega_e, ktab, kdtab, etab, edtab, eddtab,
                       brg_idx, brg_K, brg_C, brg_c, ctrl, forces, MV, MVc)  # fmt: skip
                for a in range(n):
                    k1q[a] = vv[a]
                    qs[a] = qq[a] + 0.5 * hh * vv[a]
                    vs[a] = vv[a] + 0.5 * hh * k1v[a]
                    v2[a] = vs[a]
                _accel(t + 0.5 * hh, qs, vs, k2v, i, Minv, K, D, f, V, Vc, km, cm, bm, two,
                       angle, pdof, psign, teeth, theta_ref, omega_e, ktab, kdtab, etab, edtab,
                       eddtab, brg_idx, brg_K, brg_C, brg_c, ctrl, forces, MV, MVc)  # fmt: skip
                for a in range(n):
                    qs[a] = qq[a] + 0.5 * hh * v2[a]
                    vs[a] = vv[a] + 0.5 * hh * k2v[a]
                    v3[a] = vs[a]
                _accel(t + 0.5 * hh, qs, vs, k3v, i, Minv, K, D, f, V, Vc, km, cm, bm, two,
                       angle, pdof, psign, teeth, theta_ref, omega_e, ktab, kdtab, etab, edtab,
                       eddtab, brg_idx, brg_K, brg_C, brg_c, ctrl, forces, MV, MVc)  # fmt: skip
                for a in range(n):
                    qs[a] = qq[a] + hh * v3[a]
                    vs[a] = vv[a] + hh * k3v[a]
                    v4[a] = vs[a]
                _accel(t + hh, qs, vs, k4v, i, Minv, K, D, f, V, Vc, km, cm, bm, two, angle,
                       pdof, psign, teeth, theta_ref, omega_e, ktab, kdtab, etab, edtab, eddtab,
                       brg_idx, brg_K, brg_C, brg_c, ctrl, forces, MV, MVc)  # fmt: skip
                for a in range(n):
                    qq[a] += hh / 6.0 * (k1q[a] + 2.0 * v2[a] + 2.0 * v3[a] + v4[a])
                    vv[a] += hh / 6.0 * (k1v[a] + 2.0 * k2v[a] + 2.0 * k3v[a] + k4v[a])
        q0[i] = q
        v0[i] = v
        if use_l:
            lyap[i] = logsum / (n_rec * hh)
