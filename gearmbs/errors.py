"""Exceptions raised by gearmbs.

Input errors subclass :class:`ValueError` so that callers who already catch
``ValueError`` keep working; numerical failures subclass :class:`RuntimeError`
and carry the likely reasons and the fix to try.
"""


import math
import numbers


class GearParameterError(ValueError):
    """A parameter is outside its allowed range.

    The message names the argument, the value received and what is allowed.
    """

    def __init__(self, name, value, allowed):
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"`{name}` = {value!r} is not allowed: {allowed}.")


class DivergenceError(RuntimeError):
    """The integrated state left any physical range (non-finite, or unboundedly large).

    Attributes
    ----------
    params : object
        The parameter set whose trajectory diverged.
    tau : float
        Dimensionless time of the first non-finite state.
    """

    def __init__(self, params, tau, *, hint=None):
        self.params = params
        self.tau = tau
        reasons = (
            "possible reasons: the time step is too large for the stiffness "
            "(raise `steps_per_period`), the trivial solution is parametrically "
            "unstable with too little damping, or a parameter is far outside "
            "its physical range"
        )
        msg = (f"the response diverged (non-finite, or beyond any physical range) by "
               f"tau = {tau:.6g} for {params!r}; {reasons}")  # fmt: skip
        if hint:
            msg += f"; {hint}"
        super().__init__(msg)


class GearUnitWarning(UserWarning):
    """A value far outside the usual range for spur gears (a likely unit slip).

    Not an error: silence it with
    ``warnings.filterwarnings("ignore", category=gearmbs.GearUnitWarning)``.
    """


def warn_unusual(name, value, low, high, unit, what):
    """Warn (:class:`GearUnitWarning`) when `value` lies outside ``[low, high]``."""
    import warnings

    if value != 0 and not (low <= abs(value) <= high):
        warnings.warn(
            f"`{name}` = {value!r} {unit} is unusual for {what} (usually {low:g} to {high:g} "
            f"{unit}); check the units (SI). Silence with warnings.filterwarnings('ignore', "
            "category=gearmbs.GearUnitWarning).",
            GearUnitWarning,
            stacklevel=4,
        )


def check_keys(table, known, where):
    """Refuse a key of `table` not in `known`, naming it and suggesting the closest known key."""
    import difflib

    if not isinstance(table, dict):
        raise GearParameterError(where, table, "a table of keys")
    for k in table:
        if k not in known:
            near = difflib.get_close_matches(k, known, n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise GearParameterError(f"{where}.{k}" if where else k, table[k],
                                     f"a known key ({', '.join(known)}){hint}")  # fmt: skip


def check_count(name, value, minimum):
    """``value`` as an int if it is an integer >= ``minimum`` (not a bool, not 8.5), else raise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise GearParameterError(name, value, f"an integer >= {minimum}")
    return int(value)


def check_whole(name, value, minimum, allowed=None):
    """``value`` as an int if it is a whole number >= ``minimum`` (20 or 20.0, not 20.5 or
    True: tooth counts read from TOML or JSON), else raise with `allowed` (default "an
    integer >= minimum")."""
    if (isinstance(value, bool) or not isinstance(value, numbers.Real)
            or not math.isfinite(value) or not float(value).is_integer()
            or value < minimum):  # fmt: skip
        raise GearParameterError(name, value, allowed or f"an integer >= {minimum}")
    return int(value)


def check_number(key, value, minimum=None, strict=False):
    """``value`` as a finite float (>= ``minimum``, or > it if ``strict``), else raise."""
    if isinstance(value, (bool, str, bytes)):  # "0.3" is a slip in the file, not a number
        raise GearParameterError(key, value, "a number")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise GearParameterError(key, value, "a number") from None
    if not math.isfinite(v):
        raise GearParameterError(key, value, "a finite number")
    if minimum is not None and (v <= minimum if strict else v < minimum):
        raise GearParameterError(key, value, f"{'>' if strict else '>='} {minimum:g}")
    return v
