"""Read-only public attributes backed by private slots, one line each instead of a property."""

from __future__ import annotations

from typing import Generic, TypeVar, cast, overload

__all__ = ["ReadOnly"]

T = TypeVar("T")


class ReadOnly(Generic[T]):
    """The read-only attribute ``name`` of a class, holding the value of its slot ``_name``.

    Parameters
    ----------
    doc : str
        The attribute's docstring.
    slot : str, optional
        The slot it reads, when not ``"_" + name``.

    Examples
    --------
    >>> class Point:
    ...     __slots__ = ("_x",)
    ...     x: ReadOnly[float] = ReadOnly("The x coordinate.")
    ...
    ...     def __init__(self, x: float) -> None:
    ...         self._x = x
    >>> Point(2.0).x
    2.0
    >>> Point.x.__doc__
    'The x coordinate.'
    """

    def __init__(self, doc: str, slot: str | None = None) -> None:
        self.__doc__ = doc
        self._slot = slot or ""

    def __set_name__(self, owner: type, name: str) -> None:
        self._name = name
        self._slot = self._slot or f"_{name}"

    @overload
    def __get__(self, instance: None, owner: type | None = None) -> ReadOnly[T]: ...

    @overload
    def __get__(self, instance: object, owner: type | None = None) -> T: ...

    def __get__(self, instance: object | None, owner: type | None = None) -> T | ReadOnly[T]:
        if instance is None:  # looked up on the class: the descriptor itself (for the docs)
            return self
        return cast(T, getattr(instance, self._slot))

    def __set__(self, instance: object, value: object) -> None:
        raise AttributeError(f"`{self._name}` is read-only")
