"""Old spellings that keep working for one release, with a DeprecationWarning naming the new.

Every deprecation is listed in ``CHANGELOG.md`` with the release that removes it.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Callable
from typing import Any, Final, TypeVar, cast

from hermite._validation import SPLINE_OUT_OF_RANGE, SplineOutOfRange, check_choice, check_flag

__all__ = [
    "DEFAULT_OUT_OF_RANGE",
    "REMOVED_IN",
    "keyword_only_options",
    "resolve_out_of_range",
    "warn_renamed",
]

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
        n_positional = function.__code__.co_argcount  # self and the data arguments
        where = function.__qualname__.removesuffix(".__init__")  # a class, or a function

        @functools.wraps(function)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            if len(args) > n_positional:
                extra = args[n_positional:]
                if len(extra) > len(names):
                    options = "`, `".join(names)
                    raise TypeError(
                        f"{where}() got {len(extra)} options by position, more than its "
                        f"{len(names)} (`{options}`): pass them by keyword"
                    )
                given = names[: len(extra)]
                for name in given:
                    if name in kwargs:
                        raise TypeError(f"{where}() got `{name}` by position and by keyword")
                spelled = ", ".join(f"{name}=..." for name in given)
                warn_renamed(f"passing {', '.join(given)} to {where} by position", spelled)
                kwargs.update(zip(given, extra, strict=True))
                args = args[:n_positional]
            return function(*args, **kwargs)

        return cast(_Function, wrapper)

    return decorate


class _Default(str):
    """``"error"`` as the default: told by identity from a given ``"error"`` (until 0.3)."""


DEFAULT_OUT_OF_RANGE: Final = cast(SplineOutOfRange, _Default("error"))


def resolve_out_of_range(
    out_of_range: object, extrapolate: object, where: str, stacklevel: int
) -> SplineOutOfRange:
    """The ``out_of_range`` option, or what the deprecated ``extrapolate`` stands for.

    ``extrapolate`` is None when not given; ``where`` names the call in the messages.
    """
    if extrapolate is None:
        choice = check_choice(out_of_range, "out_of_range", SPLINE_OUT_OF_RANGE)
        return SPLINE_OUT_OF_RANGE[SPLINE_OUT_OF_RANGE.index(choice)]  # a plain str, typed
    if out_of_range is not DEFAULT_OUT_OF_RANGE:
        raise TypeError(
            f"{where}() got `out_of_range` and the deprecated `extrapolate`: give "
            "`out_of_range` only"
        )
    flag = check_flag(extrapolate, "extrapolate")
    mode: SplineOutOfRange = "extrapolate" if flag else "error"
    warn_renamed(f"{where}(extrapolate={flag})", f"{where}(out_of_range={mode!r})", stacklevel)
    return mode
