"""Typed errors raised by the kick-foot planner."""

from __future__ import annotations


class PlannerError(Exception):
    """Base class of every error raised by :mod:`nao_kick.planner`."""


class InvalidRequest(PlannerError, ValueError):
    """The request or configuration is malformed (NaN/inf, wrong shape, bad enum, both/neither target)."""


class InfeasibleRequest(PlannerError):
    """The request is well formed but violates a spatial or dynamic limit.

    Attributes:
        limit: Machine-readable name of the violated limit (e.g. ``"v_max_x"``, ``"reach"``,
            ``"ball_behind_foot"``, ``"min_time_search"``).
        value: The offending value (float) or ``None``.
        bound: The bound that was violated (float) or ``None``.

    """

    def __init__(self, limit: str, message: str, value: float | None = None, bound: float | None = None):
        super().__init__(f"[{limit}] {message}")
        self.limit = limit
        self.value = value
        self.bound = bound


class ConstraintViolation(PlannerError):
    """A sampled trajectory breaks at least one constraint (raised by :func:`verify`).

    Attributes:
        violations: Human-readable description of every violated check.

    """

    def __init__(self, violations: list[str]):
        super().__init__("trajectory violates constraints: " + "; ".join(violations))
        self.violations = list(violations)
