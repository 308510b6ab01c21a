"""One test suite over every implementation of a kernel: compiled, uncompiled, and its NumPy twin.

Each kernel module ``hermite._*_kernels`` has a plain-NumPy twin ``hermite._*_reference`` with
the kernels' signatures. A kernel test module builds its implementations with
:func:`implementations` and exposes them to its tests with :func:`fixture`::

    IMPLEMENTATIONS = twins.implementations([kernels], reference, ["spline_evaluate"])
    implementation = twins.fixture(IMPLEMENTATIONS)

    def test_something(implementation):
        implementation.spline_evaluate(...)

so each test runs three times, on

``kernel``
    the numba kernel as the library calls it;
``py_func``
    the same Python source, uncompiled (``kernel.py_func``; the kernels it calls stay
    compiled). With ``NUMBA_DISABLE_JIT=1`` a kernel is a plain function with no ``py_func``,
    and this is the function itself;
``reference``
    the NumPy twin.

Checks that need ground truth compare every implementation with it; tight agreement with the
reference (where an algorithm is the same in both) is checked against the reference module.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from types import ModuleType, SimpleNamespace
from typing import Any

import numba
import pytest
from numba.core.dispatcher import Dispatcher

__all__ = [
    "JIT_DISABLED",
    "NAMES",
    "check_implementations",
    "fixture",
    "implementations",
    "uncompiled",
]

NAMES = ("kernel", "py_func", "reference")

# With NUMBA_DISABLE_JIT=1 the "kernels" are the plain Python functions.
JIT_DISABLED = bool(numba.config.DISABLE_JIT)


def uncompiled(function: Callable[..., Any]) -> Callable[..., Any]:
    """The Python function behind a numba kernel (the function itself when JIT is disabled)."""
    return getattr(function, "py_func", function)


def implementations(
    kernel_modules: Iterable[ModuleType],
    reference: ModuleType,
    names: Iterable[str],
    reference_adapters: Mapping[str, Callable[..., Any]] | None = None,
) -> dict[str, SimpleNamespace]:
    """The three implementations of the kernels ``names``, by :data:`NAMES`.

    Each name is looked up in the first of ``kernel_modules`` that has it, and in
    ``reference`` unless ``reference_adapters`` gives the reference's function under that name
    (a twin whose function has another interface, wrapped to the kernel's signature).
    """
    modules = list(kernel_modules)
    adapters = dict(reference_adapters or {})
    compiled, python, twin = {}, {}, {}
    for name in names:
        found = next((m for m in modules if hasattr(m, name)), None)
        if found is None:
            raise AttributeError(f"no kernel module has {name!r}")
        compiled[name] = getattr(found, name)
        python[name] = uncompiled(compiled[name])
        twin[name] = adapters[name] if name in adapters else getattr(reference, name)
    return {
        "kernel": SimpleNamespace(name="kernel", **compiled),
        "py_func": SimpleNamespace(name="py_func", **python),
        "reference": SimpleNamespace(name="reference", **twin),
    }


def check_implementations(
    namespaces: Mapping[str, SimpleNamespace], reference: ModuleType, adapted: Iterable[str] = ()
) -> None:
    """Assert that each implementation is what its name says (for a test in each module).

    ``adapted`` names the reference functions given through ``reference_adapters``.
    """
    adapted = set(adapted)
    assert list(namespaces) == list(NAMES)
    names = [key for key in vars(namespaces["kernel"]) if key != "name"]
    assert names
    for key in names:
        compiled = getattr(namespaces["kernel"], key)
        python = getattr(namespaces["py_func"], key)
        twin = getattr(namespaces["reference"], key)
        assert isinstance(compiled, Dispatcher) != JIT_DISABLED, key
        assert not isinstance(python, Dispatcher), key
        assert python is uncompiled(compiled), key
        assert python.__module__ == compiled.__module__ != reference.__name__, key
        assert not isinstance(twin, Dispatcher), key
        assert (twin.__module__ == reference.__name__) != (key in adapted), key


def fixture(namespaces: Mapping[str, SimpleNamespace]) -> Any:
    """A pytest fixture ``implementation`` parametrized over ``namespaces`` (kernel, py_func,
    reference); assign it to a module-level name ``implementation`` in the test module."""

    # With NUMBA_DISABLE_JIT=1 the kernel is its own py_func: run that function once, as "kernel"
    params = [name for name in namespaces if not (JIT_DISABLED and name == "py_func")]

    @pytest.fixture(params=params, name="implementation")
    def implementation(request: pytest.FixtureRequest) -> SimpleNamespace:
        return namespaces[request.param]

    return implementation
