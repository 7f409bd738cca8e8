"""Validation of configuration values: one helper for every frozen config dataclass of the project.

Each check takes the owner (the dataclass's name) and the field's name, and raises an error whose message
starts with ``Owner.field:`` and names the bad value: ``TypeError`` for a value of the wrong kind,
``ValueError`` (or the ``error`` class given, which must subclass it) for one out of range. Nothing is
clamped or coerced silently; the checks return the value converted to its plain Python type.

:func:`config_from_dict` rebuilds a nested config tree from ``dataclasses.asdict`` output (a run's
``config.json``), rejecting unknown keys, so that every validation runs again on load.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from typing import Any


def _label(owner: str, name: str) -> str:
    return f"{owner}.{name}" if owner else name


def number(
    owner: str,
    name: str,
    value: Any,
    *,
    lo: float = -math.inf,
    hi: float = math.inf,
    lo_open: bool = False,
    hi_open: bool = False,
    error: type[ValueError] = ValueError,
) -> float:
    """A finite real number within ``[lo, hi]`` (an open end with ``lo_open`` / ``hi_open``).

    Raises:
        TypeError: Not a real number (``bool`` is refused).
        ValueError: Not finite or out of range (``error``).

    """
    label = _label(owner, name)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"{label}: {value!r} must be a number")
    v = float(value)
    if not math.isfinite(v):
        raise error(f"{label}: {value!r} must be finite")
    below = v <= lo if lo_open else v < lo
    above = v >= hi if hi_open else v > hi
    if below or above:
        left, right = ("(" if lo_open else "["), (")" if hi_open else "]")
        raise error(f"{label}: {value!r} must lie in {left}{lo}, {hi}{right}")
    return v


def integer(
    owner: str,
    name: str,
    value: Any,
    *,
    lo: int | None = None,
    hi: int | None = None,
    error: type[ValueError] = ValueError,
) -> int:
    """An ``int`` (not a ``bool``) within ``[lo, hi]``.

    Raises:
        TypeError: Not an int.
        ValueError: Out of range (``error``).

    """
    label = _label(owner, name)
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{label}: {value!r} must be an int")
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise error(f"{label}: {value!r} must lie in [{lo}, {hi}]")
    return int(value)


def flag(owner: str, name: str, value: Any) -> bool:
    """A ``bool``.

    Raises:
        TypeError: Not a bool.

    """
    if not isinstance(value, bool):
        raise TypeError(f"{_label(owner, name)}: {value!r} must be a bool")
    return value


def choice(owner: str, name: str, value: Any, options: Iterable[Any], error: type[ValueError] = ValueError) -> Any:
    """One of ``options``.

    Raises:
        ValueError: Not one of them (``error``).

    """
    options = tuple(options)
    if value not in options:
        raise error(f"{_label(owner, name)}: {value!r} is not one of {options}")
    return value


def interval(
    owner: str,
    name: str,
    value: Any,
    lo: float = -math.inf,
    hi: float = math.inf,
    error: type[ValueError] = ValueError,
) -> tuple[float, float]:
    """A closed range ``(low, high)`` of finite numbers with ``lo <= low <= high <= hi``.

    Raises:
        TypeError: Not a pair of numbers.
        ValueError: Not finite, empty (``low > high``) or outside ``[lo, hi]`` (``error``).

    """
    label = _label(owner, name)
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{label}: must be a pair (low, high) of numbers, got {value!r}") from exc
    if not (math.isfinite(a) and math.isfinite(b)):
        raise error(f"{label}: must be finite, got {value!r}")
    if a > b:
        raise error(f"{label}: empty range, low {a} > high {b}")
    if a < lo or b > hi:
        raise error(f"{label}: {value!r} must lie within [{lo}, {hi}]")
    return a, b


def vector(
    owner: str,
    name: str,
    value: Any,
    n: int,
    *,
    positive: bool = False,
    error: type[ValueError] = ValueError,
) -> tuple[float, ...]:
    """A tuple of ``n`` finite numbers (each ``> 0`` with ``positive``).

    Raises:
        ValueError: Not ``n`` finite numbers, or not positive (``error``).

    """
    label = _label(owner, name)
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError) as exc:
        raise error(f"{label}: must be {n} numbers, got {value!r}") from exc
    if len(out) != n:
        raise error(f"{label}: must have {n} elements, got {len(out)}")
    if not all(math.isfinite(v) for v in out):
        raise error(f"{label}: must be finite, got {out}")
    if positive and not all(v > 0 for v in out):
        raise error(f"{label}: must be > 0, got {out}")
    return out


def instance(owner: str, name: str, value: Any, cls: type) -> Any:
    """An instance of ``cls`` (a nested config).

    Raises:
        TypeError: Of another type.

    """
    if not isinstance(value, cls):
        raise TypeError(f"{_label(owner, name)}: expected {cls.__name__}, got {type(value).__name__}")
    return value


def config_from_dict(cls: type, data: dict[str, Any]) -> Any:
    """Rebuild a (nested) frozen config dataclass from ``dataclasses.asdict`` output.

    Nested configs are recognised by their ``default_factory`` being a dataclass; JSON lists become tuples.
    Every ``__post_init__`` validation runs again.

    Args:
        cls: The dataclass to build.
        data: Its fields by name (missing fields keep their defaults).

    Raises:
        ValueError: A key that is not a field of ``cls`` (named).

    """
    known = {f.name: f for f in dataclasses.fields(cls)}
    unknown = set(data) - set(known)
    if unknown:
        raise ValueError(f"{cls.__name__}: unknown keys {sorted(unknown)}")
    kwargs = {}
    for name, value in data.items():
        factory = known[name].default_factory
        if dataclasses.is_dataclass(factory) and isinstance(value, dict):
            kwargs[name] = config_from_dict(factory, value)
        elif isinstance(value, list):
            kwargs[name] = tuple(tuple(v) if isinstance(v, list) else v for v in value)
        else:
            kwargs[name] = value
    return cls(**kwargs)
