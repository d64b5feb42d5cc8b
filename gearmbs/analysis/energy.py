"""Energy balance of Eq. 13 over whole mesh periods.

Multiplying Eq. 13 by u' and integrating over a closed orbit, the kinetic term
vanishes and ``d/dtau [k V(u)] = k' V + k f u'`` with ``V = f^2 / 2`` (f is linear with
slope 1 wherever it is non-zero), so::

    oint 2 zeta u'^2 dtau  =  oint g(tau) u' dtau  +  oint k'(tau) f(u)^2 / 2 dtau
       (damper)               (error forcing)         (parametric work of k(t))
"""

from dataclasses import dataclass

from scipy.integrate import simpson

from ..backlash import dead_zone
from ..excitation import derivative_harmonics, fourier_series
from ..sdof import forcing


@dataclass
class EnergyBalance:
    """Terms of the balance over the analysed window (per unit ``k_m l^2``)."""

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


def energy_balance(params, tau, u, du):
    """Evaluate the energy balance of Eq. 13 on a sampled trajectory.

    Parameters
    ----------
    params : DimensionlessParams
    tau, u, du : ndarray
        Uniformly sampled trajectory (e.g. ``r.tau, r.u, r.du`` of either solver).

    Returns
    -------
    EnergyBalance
        On a periodic orbit sampled over whole periods the change terms vanish and
        ``relative_residual`` measures the integration and quadrature error.
    """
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
