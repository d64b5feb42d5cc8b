"""The gear-mesh connector: Eq. 1's mesh force through exudyn's user-function interface.

``F = k(t) f(x - e(t)) + c (x' - e'(t))`` with ``x = rb1 theta1 - rb2 theta2``, realised
as an ``ObjectConnectorCoordinateSpringDamperExt`` between the two rotation
coordinates with ``factor0 = rb2`` (marker of gear 2) and ``factor1 = rb1`` (gear 1):
its displacement is x and it applies ``-rb1 F`` to gear 1 and ``+rb2 F`` to gear 2.

The force is written once, in :func:`mesh_force_expression`, from the package's
single definitions of k(t), e(t) (:func:`gearmbs.excitation.fourier_series`) and the
dead zone (:func:`gearmbs.backlash.make_dead_zone`), with the arithmetic primitives
passed in: ``math`` for the Python user function, ``exudyn.symbolic`` for the
symbolic one, recorded into an expression tree evaluated in C++. The parameter values
are recorded into that tree as constants (faster to evaluate than named variables);
:meth:`MeshConnector.update` records it anew, which takes well under a millisecond.
"""

import math
from dataclasses import dataclass, field

import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import ObjectConnectorCoordinateSpringDamperExt

from ..pair.backlash import contact_indicator_symbolic, dead_zone_slope, make_dead_zone
from ..errors import GearParameterError
from ..pair.excitation import derivative_harmonics
from ..pair.mesh import mesh_force_expression
from ..deprecation import positional_for_now

esym = exu.symbolic

USER_FUNCTIONS = ("symbolic", "python", "none")

_dead_zone_math = make_dead_zone(min, max)
_dead_zone_symbolic = make_dead_zone(esym.min, esym.max)
_contact_symbolic = contact_indicator_symbolic(esym)


@dataclass
class MeshConnector:
    """Handle of a gear mesh added to an exudyn ``MainSystem`` by :func:`add_mesh`.

    Attributes
    ----------
    object_index : exudyn ObjectIndex
        The ``ObjectConnectorCoordinateSpringDamperExt``.
    user_function : str
        ``"symbolic"``, ``"python"`` or ``"none"``.
    params : GearPairParams
        The values currently in effect; change with :meth:`update`.
    """

    mbs: object
    object_index: object
    user_function: str
    params: object
    _symbolic: object = field(default=None, repr=False)
    _error_rate: tuple = field(default=(), repr=False)

    def __post_init__(self):
        self._install()

    def update(self, params):
        """Put new parameter values into the existing connector.

        Stiffness and damping are object parameters; the rest is re-recorded into the
        symbolic expression (or read by the Python function at its next call). The base
        radii must be those the connector was built with (they are its factors).
        """
        if params.rb1 != self.params.rb1 or params.rb2 != self.params.rb2:
            raise GearParameterError(
                "params",
                f"base radii ({params.rb1}, {params.rb2})",
                f"the base radii the connector was built with ({self.params.rb1}, "
                f"{self.params.rb2}); build a new model instead",
            )
        self.params = params
        self.mbs.SetObjectParameter(self.object_index, "stiffness", params.km)
        self.mbs.SetObjectParameter(self.object_index, "damping", params.c)
        self._install()

    def _install(self):
        p = self.params
        self._error_rate = derivative_harmonics(p.error, p.omega_e)
        if self.user_function == "none":
            return
        if self.user_function == "python":
            # reads the handle's current values at every call, so update() needs no re-install
            function = _user_function(lambda: (self.params, self._error_rate), math.cos,
                                      _dead_zone_math, dead_zone_slope)  # fmt: skip
        else:
            # recorded once: the floats of p become constants of the expression tree
            rate = self._error_rate
            recorded = _user_function(lambda: (p, rate), esym.cos, _dead_zone_symbolic,
                                      _contact_symbolic)  # fmt: skip
            function = CreateSymbolicUserFunction(self.mbs, recorded, "springForceUserFunction",
                                                  self.object_index)  # fmt: skip
            self._symbolic = function  # exudyn evaluates it for as long as the system lives
        self.mbs.SetObjectParameter(self.object_index, "springForceUserFunction", function)


def _user_function(values, cos, dead_zone, contact):
    """exudyn's 14-argument spring-force user function around :func:`mesh_force_expression`.

    ``values()`` returns ``(params, error_rate)``; `contact` is the contact indicator used
    when ``params.gap_damping`` is False.
    """

    def mesh_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset,
                   velocityOffset, dynamicFrictionForce, staticFrictionOffsetForce,
                   exponentialDecayStatic, viscousFrictionFactor,
                   frictionProportionalZone):  # fmt: skip
        p, rate = values()
        return mesh_force_expression(t, displacement, velocity, stiffness, damping, p.b,
                                     p.omega_e, p.stiffness, p.error_mean, p.error, cos,
                                     dead_zone, rate,
                                     None if p.gap_damping else contact)  # fmt: skip

    return mesh_force


@positional_for_now("user_function", "driven_sense")
def add_mesh(mbs, marker_gear1, marker_gear2, params, *, user_function="symbolic", driven_sense=1):
    """Add the nonlinear gear mesh of Eq. 1 between two rotation coordinates.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        A system the caller owns; gear rotors may be any nodes whose marked
        coordinate is the unwrapped rotation angle about the gear axis.
    marker_gear1, marker_gear2 : exudyn MarkerIndex
        ``MarkerNodeCoordinate`` of gear 1's and gear 2's rotation (rad).
    params : GearPairParams
        Mesh stiffness, damping, backlash, excitation and base radii.
    user_function : {"symbolic", "python", "none"}
        Symbolic (C++-evaluated, fast) or plain Python user function (both honour
        ``params.gap_damping``); ``"none"`` leaves
        exudyn's built-in *linear* spring-damper (constant k_m and c, no backlash, no
        error excitation): a linear reference and the benchmarks' speed baseline.
    driven_sense : {1, -1}
        1 if gear 2's marked coordinate is its angle in its own running sense (Eq. 1);
        -1 if it is the physical angle about the same axis as gear 1's (gear 2 then turns
        negatively, as on real parallel shafts).

    Returns
    -------
    MeshConnector
        Keep it referenced while the system lives (it owns the symbolic expression).
    """
    if driven_sense not in (1, -1):
        raise GearParameterError("driven_sense", driven_sense, "+1 or -1")
    if user_function not in USER_FUNCTIONS:
        raise GearParameterError("user_function", user_function, f"one of {USER_FUNCTIONS}")
    obj = mbs.AddObject(
        ObjectConnectorCoordinateSpringDamperExt(
            markerNumbers=[marker_gear2, marker_gear1],
            factor0=driven_sense * params.rb2,
            factor1=params.rb1,
            stiffness=params.km,
            damping=params.c,
        )
    )
    return MeshConnector(mbs, obj, user_function, params)
