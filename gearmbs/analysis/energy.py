"""Energy balance of Eq. 13 over whole mesh periods.

Multiplying Eq. 13 by u' and integrating over a closed orbit, the kinetic term
vanishes and ``d/dtau [k V(u)] = k' V + k f u'`` with ``V = f^2 / 2`` (f is linear with
slope 1 wherever it is non-zero), so::

    oint 2 zeta u'^2 dtau  =  oint g(tau) u' dtau  +  oint k'(tau) f(u)^2 / 2 dtau
       (damper)               (error forcing)         (parametric work of k(t))
"""

from dataclasses import dataclass

import numpy as np

from ..errors import GearParameterError
from ..pair.backlash import dead_zone, dead_zone_slope
from ..pair.excitation import derivative_harmonics, fourier_series
from ..pair.sdof import forcing
from ..results import Result


@dataclass
class EnergyBalance(Result):
    """Terms of the balance over the analysed window (per unit ``k_m l^2``)."""

    plot_function = "plot_energy_balance"

    dissipated: float
    forcing_work: float
    parametric_work: float
    kinetic_change: float
    potential_change: float

    @property
    def residual(self):
        """Dissipated minus supplied, corrected for the end-state energy change."""
        return (
            self.dissipated
            - self.forcing_work
            - self.parametric_work
            + self.kinetic_change
            + self.potential_change
        )

    @property
    def relative_residual(self):
        scale = max(abs(self.dissipated), abs(self.forcing_work), abs(self.parametric_work))
        return abs(self.residual) / scale


def energy_balance(params, tau=None, u=None, du=None):
    """Evaluate the energy balance of Eq. 13 on a sampled trajectory (or of any result).

    Parameters
    ----------
    params : DimensionlessParams, or a result
        With a result alone: an SDOF or exudyn pair result (``r.params``/``r.tau``/``r.u``/
        ``r.du``), or a gearbox result (:func:`gearbox_energy_balance`).
    tau, u, du : ndarray
        Uniformly sampled trajectory (e.g. ``r.tau, r.u, r.du`` of either solver).

    Returns
    -------
    EnergyBalance
        On a periodic orbit sampled over whole periods the change terms vanish and
        ``relative_residual`` measures the integration and quadrature error.
    """
    from scipy.integrate import simpson

    if tau is None and u is None and du is None:
        result = params
        if hasattr(result, "assembly") and hasattr(result, "delta"):
            return gearbox_energy_balance(result)
        if all(hasattr(result, k) for k in ("tau", "u", "du")):
            p = getattr(result, "params", None)
            if hasattr(p, "dimensionless"):
                p = p.dimensionless()
            return energy_balance(p, result.tau, result.u, result.du)
        raise GearParameterError("params", result, "DimensionlessParams with tau, u, du, or a "
                                 "result of simulate / GearPairModel / GearboxModel")  # fmt: skip
    if tau is None or u is None or du is None:
        raise GearParameterError("tau, u, du", "partly given", "all three arrays, or none "
                                 "with a result as the first argument")  # fmt: skip
    p = params
    f = dead_zone(u, p.b)
    k = fourier_series(p.Omega * tau, p.stiffness, 1.0)
    k_t = fourier_series(p.Omega * tau, derivative_harmonics(p.stiffness, p.Omega))
    g = forcing(p, tau)
    return EnergyBalance(
        dissipated=simpson(2 * p.zeta * du**2, x=tau),
        forcing_work=simpson(g * du, x=tau),
        parametric_work=simpson(k_t * f**2 / 2, x=tau),
        kinetic_change=0.5 * (du[-1] ** 2 - du[0] ** 2),
        potential_change=0.5 * (k[-1] * f[-1] ** 2 - k[0] * f[0] ** 2),
    )


@dataclass
class GearboxEnergyBalance(Result):
    """Power terms of a gearbox run integrated over the window (J).

    ``supplied``: work of the input and load torques (and the speed controller, if any,
    is part of the input) ; ``dissipated``: bearing and mesh dampers;
    ``excitation_work``: work of the moving transmission error on the mesh,
    ``-oint k f(q) e' dt``; ``parametric_work``: ``oint k' f(q)^2 / 2 dt`` of the varying
    stiffness; ``energy_change``: kinetic plus potential energy at the end minus start.
    """

    plot_function = "plot_energy_balance"

    supplied: float
    dissipated: float
    excitation_work: float
    parametric_work: float
    energy_change: float

    @property
    def residual(self):
        return (self.supplied + self.excitation_work + self.parametric_work - self.dissipated
                - self.energy_change)  # fmt: skip

    @property
    def relative_residual(self):
        return abs(self.residual) / max(abs(self.dissipated), 1e-300)


def gearbox_energy_balance(result):
    """Energy balance of a one-flank gearbox run (:class:`gearmbs.lateral.GearboxResult`).

    From the equations of motion ``M q'' + C q' + K q = f - sum F v`` with
    ``F = k f(delta - e) + c (delta' - e')`` and ``V_mesh = k f^2 / 2``::

        d/dt (T + V) = f.q' - q'^T C_lin q' - c (delta' - e') delta' - k f e' + k' f^2 / 2

    (``C_lin`` without the mesh dampers; gyroscopic terms do no work), summed over every
    contact (a mesh, or each of its face-width slices). On a periodic orbit
    the energy change vanishes and the residual measures integration and quadrature error.
    Torque drives only (no speed controller, no bearing clearance).
    """
    from ..gearbox.assembly import mesh_contacts
    from ..gearbox.solver import GearboxResult  # noqa: F401  (type of `result`)

    from scipy.integrate import simpson

    res = result
    a = res.assembly
    cfg = a.config
    if cfg.operation.drive != "torque" or any(m.flanks != "single" for m in cfg.meshes):
        raise ValueError("gearbox_energy_balance: torque drive and single-flank meshes only")
    if any(b.clearance > 0 for b, _ in a.bearings):
        raise ValueError("gearbox_energy_balance: bearings without clearance only")
    t, Q, V = res.t, res.coordinates, res.velocities
    supplied = simpson(V @ a.f, x=t)
    Clin = a.C.copy()
    Klin = a.K.copy()
    for mv in a.meshes:
        if mv.slices == 1:
            Clin -= mv.c * np.outer(mv.v, mv.v)
            Klin -= mv.km * np.outer(mv.v, mv.v)
        else:  # the assembly's (k / n) sum_j w_j w_j^T
            Clin -= (mv.c / mv.slices) * (mv.lines.T @ mv.lines)
            Klin -= (mv.km / mv.slices) * (mv.lines.T @ mv.lines)
    dissipated = simpson(np.einsum("ij,jk,ik->i", V, Clin, V), x=t)
    exc = par = 0.0
    Vm = np.zeros_like(t)
    phases = res._phases()
    # every contact: each mesh, or each of its face-width slices
    for c in mesh_contacts(a):
        (ph, rate), m = phases[c.mesh], cfg.meshes[c.mesh]
        kk = fourier_series(ph, c.stiffness_harmonics, c.km)
        k_t = rate * fourier_series(ph, derivative_harmonics(c.stiffness_harmonics, 1.0))
        e = fourier_series(ph, m.error, c.error_mean)
        e_t = rate * fourier_series(ph, derivative_harmonics(m.error, 1.0))
        d, dd = Q @ c.v, V @ c.v
        f = dead_zone(d - e, c.backlash)
        gate = 1.0 if m.gap_damping else dead_zone_slope(d - e, c.backlash)
        dissipated += simpson(c.c * (dd - e_t) * dd * gate, x=t)
        exc -= simpson(kk * f * e_t, x=t)
        par += simpson(k_t * f**2 / 2, x=t)
        Vm += kk * f**2 / 2
    kin = 0.5 * np.einsum("ij,jk,ik->i", V, a.M, V)
    pot = 0.5 * np.einsum("ij,jk,ik->i", Q, Klin, Q) + Vm
    return GearboxEnergyBalance(supplied, dissipated, exc, par,
                                (kin[-1] + pot[-1]) - (kin[0] + pot[0]))  # fmt: skip
