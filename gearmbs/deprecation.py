"""Old call forms kept for one release, each with a DeprecationWarning that names the new one."""

import functools
import inspect
import warnings


def positional_for_now(*names):
    """Accept `names`, now keyword-only, positionally for one more release (with a warning).

    ``f(p, 100, 300)`` on ``def f(p, *, periods, transient)`` decorated with
    ``@positional_for_now("periods", "transient")`` runs as ``f(p, periods=100,
    transient=300)`` and warns; :func:`inspect.signature` shows the keyword-only form.
    """

    def decorate(func):
        params = inspect.signature(func).parameters.values()
        n_pos = sum(p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) for p in params)

        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            if len(args) > n_pos:
                extra = args[n_pos:]
                if len(extra) > len(names):
                    raise TypeError(f"{func.__name__}() takes {n_pos} positional arguments "
                                    f"but {len(args)} were given")  # fmt: skip
                for name, value in zip(names, extra):
                    if name in kwargs:
                        raise TypeError(f"{func.__name__}() got multiple values for {name!r}")
                    kwargs[name] = value
                warnings.warn(f"{func.__name__}(): pass {', '.join(names[:len(extra)])} by "
                              "keyword; positional use goes in the next release",
                              DeprecationWarning, stacklevel=2)  # fmt: skip
                args = args[:n_pos]
            return func(*args, **kwargs)

        return wrapper

    return decorate


def renamed(**old_to_new):
    """Accept old keyword names (``initial=`` for ``initial_state=``) with a warning."""

    def decorate(func):
        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            for old, new in old_to_new.items():
                if old in kwargs:
                    if new in kwargs:
                        raise TypeError(f"{func.__name__}() got both {old!r} and {new!r}")
                    warnings.warn(f"{func.__name__}(): {old}= is now {new}=; the old name goes "
                                  "in the next release", DeprecationWarning, stacklevel=2)  # fmt: skip
                    kwargs[new] = kwargs.pop(old)
            return func(*args, **kwargs)

        wrapper.renamed = dict(old_to_new)
        return wrapper

    return decorate
