"""Typed errors of the whole-body controller."""

from __future__ import annotations


class ControllerError(RuntimeError):
    """Base class of controller failures."""


class QPFailure(ControllerError):
    """The tick's QP has no solution the solver could find (infeasible or solver failure).

    Attributes:
        solver: The qpsolvers backend.
        reason: What went wrong.

    """

    def __init__(self, solver: str, reason: str) -> None:
        super().__init__(f"whole-body QP failed ({solver}): {reason}")
        self.solver = solver
        self.reason = reason


class InvalidState(ControllerError, ValueError):
    """The measured state has the wrong shape or is not finite."""
