"""The condensed QP of one phase as it is solved: one-sided and two-sided rows, equalities and a box.

:func:`~.qp.build_problem` poses it; :func:`~.solve.solve_checked` solves it. The joint-speed rows bound a
motor's rate on both sides, ``lower <= B x <= upper``: daqp takes such a row once, with both bounds
(its constraint layout: the box, then the rows, then the equalities), where a one-sided form needs the
row and its negation. :meth:`PhaseQP.problem` is the one-sided :class:`qpsolvers.Problem` of the same QP
for any other backend (and for inspection): ``G = [rows; -rows[k:]]``, ``h = [upper; -lower]``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import qpsolvers


@dataclass(frozen=True, eq=False)
class PhaseQP:
    """A phase's QP with two-sided rows.

    ``min 1/2 x^T P x + q^T x`` s.t. ``rows[:k] x <= upper[:k]``, ``lower <= rows[k:] x <= upper[k:]``,
    ``A x = b``, ``lb <= x <= ub``; ``k = rows.shape[0] - lower.size``.

    Attributes:
        P: Hessian, (n_x, n_x).
        q: Linear cost, (n_x,).
        rows: Inequality rows, the one-sided first, then the two-sided, (k + n_two, n_x).
        upper: Their upper bounds, (k + n_two,).
        lower: The two-sided rows' lower bounds, (n_two,).
        A: Equality rows, (n_eq, n_x).
        b: Their right-hand sides, (n_eq,).
        lb: Lower bounds of ``x``, (n_x,).
        ub: Upper bounds of ``x``, (n_x,).

    """

    P: np.ndarray
    q: np.ndarray
    rows: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    A: np.ndarray
    b: np.ndarray
    lb: np.ndarray
    ub: np.ndarray

    @property
    def one_sided(self) -> int:
        """How many of :attr:`rows` bound one side only (the first ones)."""
        return self.rows.shape[0] - self.lower.size

    @cached_property
    def problem(self) -> qpsolvers.Problem:
        """The same QP with one-sided inequalities only, ``G x <= h``, as :mod:`qpsolvers` poses it."""
        k = self.one_sided
        return qpsolvers.Problem(
            P=self.P,
            q=self.q,
            G=np.vstack([self.rows, -self.rows[k:]]),
            h=np.concatenate([self.upper, -self.lower]),
            A=self.A,
            b=self.b,
            lb=self.lb,
            ub=self.ub,
        )

    @property
    def G(self) -> np.ndarray:  # noqa: N802 (qpsolvers' name)
        """The one-sided inequality rows of :attr:`problem`, (k + 2 n_two, n_x)."""
        return self.problem.G

    @property
    def h(self) -> np.ndarray:
        """Their right-hand sides, (k + 2 n_two,)."""
        return self.problem.h

    def residual(self, x: np.ndarray) -> float:
        """The largest violation of any constraint at ``x`` [the rows' units], 0 or less when it holds."""
        k = self.one_sided
        res = float(np.max(x - self.ub, initial=-np.inf))
        res = max(res, float(np.max(self.lb - x, initial=-np.inf)))
        if self.rows.shape[0]:
            ax = self.rows @ x
            res = max(res, float(np.max(ax - self.upper)))
            if self.lower.size:
                res = max(res, float(np.max(self.lower - ax[k:])))
        if self.A.shape[0]:
            res = max(res, float(np.max(np.abs(self.A @ x - self.b))))
        return res
