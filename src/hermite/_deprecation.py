"""Old spellings that keep working for one release, with a DeprecationWarning naming the new.

Every deprecation is listed in ``CHANGELOG.md`` with the release that removes it.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Callable
from typing import Any, TypeVar, cast

__all__ = ["REMOVED_IN", "keyword_only_options", "warn_renamed"]

REMOVED_IN = "0.3"  # the release that drops the spellings deprecated in 0.2

_Function = TypeVar("_Function", bound=Callable[..., Any])


def warn_renamed(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn that ``old`` is deprecated in favour of ``new`` (both as the user would write them)."""
    warnings.warn(
        f"{old} is deprecated and will be removed in hermite {REMOVED_IN}; use {new}",
        DeprecationWarning,
        stacklevel=stacklevel,
    )


def keyword_only_options(*names: str) -> Callable[[_Function], _Function]:
    """Let the keyword-only options ``names`` still be passed by position, with a warning.

    ``names`` are the options in the order the old positional signature had them; they follow
    the function's positional parameters.
    """

    def decorate(function: _Function) -> _Function:
        code = function.__code__
        n_positional = code.co_argcount  # self and the data arguments

        @functools.wraps(function)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            if len(args) > n_positional:
                extra = args[n_positional:]
                if len(extra) > len(names):
                    raise TypeError(
                        f"{function.__qualname__} takes at most {n_positional + len(names)} "
                        f"positional arguments, got {len(args)}"
                    )
                given = names[: len(extra)]
                for name in given:
                    if name in kwargs:
                        raise TypeError(f"{function.__qualname__} got `{name}` twice")
                spelled = ", ".join(f"{name}=..." for name in given)
                warn_renamed(
                    f"passing {', '.join(given)} to {function.__qualname__.split('.')[0]} "
                    "by position",
                    f"keywords ({spelled})",
                )
                kwargs.update(zip(given, extra, strict=True))
                args = args[:n_positional]
            return function(*args, **kwargs)

        return cast(_Function, wrapper)

    return decorate
