"""Lazy package exports: a package's public names imported from their modules on first access.

So that ``import nao_kick`` or ``import nao_kick_env`` stays light (no Pinocchio, no MuJoCo) until a name that
needs them is used.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import import_module
from typing import Any


def lazy_exports(
    package: str, exports: dict[str, str], namespace: dict[str, Any]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The module-level ``__getattr__`` and ``__dir__`` of a package whose names load on first access.

    Args:
        package: The package's name (for the error message).
        exports: Exported name -> the module that defines it.
        namespace: The package's ``globals()``: a loaded name is cached there; its ``__all__`` is listed.

    """

    def __getattr__(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(module), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted({*namespace, *namespace.get("__all__", ())})

    return __getattr__, __dir__
