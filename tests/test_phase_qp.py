"""The phase QP's two-sided joint-speed rows: the same QP as its one-sided form, solved alike."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import qpsolvers

from nao_kick.planner import KickRequest, PlannerConfig, phase_specs
from nao_kick.planner.leg import leg_rate_maps
from nao_kick.planner.phase_qp import PhaseQP
from nao_kick.planner.qp import FAMILIES, build_problem
from nao_kick.planner.solve import solve_checked


def _fast_kick_phase() -> tuple:
    """The kick phase of a 1 m/s forward kick with every family, its joint speeds linearised on the line."""
    cfg = PlannerConfig()
    req = KickRequest(ball=(0.2, -0.055, 0.05), velocity=(1.0, 0.0, 0.0), foot="right")
    spec, _ = phase_specs(req, cfg)
    n = 30
    line = spec.x0[None, :] + np.linspace(0.0, 1.0, n + 1)[1:n, None] * (spec.xf - spec.x0)[None, :]
    spec.families = set(FAMILIES) - {"ball", "clear"}
    spec.rate_maps[n] = leg_rate_maps(line, spec.hip, cfg)
    return spec, n, cfg


def test_two_sided_rows_are_the_one_sided_pairs():
    spec, n, cfg = _fast_kick_phase()
    qp, _ = build_problem(spec, n, cfg)
    k = qp.one_sided
    assert qp.lower.size == 4 * (n - 1)  # four motors' rates at every sample, both sides each
    one = qp.problem
    np.testing.assert_array_equal(one.G, np.vstack([qp.rows, -qp.rows[k:]]))
    np.testing.assert_array_equal(one.h, np.concatenate([qp.upper, -qp.lower]))
    assert np.all(qp.lower < qp.upper[k:])


@pytest.mark.parametrize("solver", ["proxqp", "osqp"])
def test_daqp_two_sided_solves_the_one_sided_problem(solver):
    """daqp on the two-sided rows, qpsolvers' daqp on the one-sided rows, and another backend agree.

    Once as built, once with two motors' rates at one sample pushed against their lower and upper bounds.
    """
    spec, n, cfg = _fast_kick_phase()
    built, _ = build_problem(spec, n, cfg)
    k = built.one_sided
    free = solve_checked(built, "daqp")
    assert free is not None
    rate = built.rows[k:] @ free
    lower, upper = built.lower.copy(), built.upper.copy()
    lower[40], upper[k + 41] = rate[40] + 0.5, rate[41] - 0.5  # binding: the solution must move
    pushed = dataclasses.replace(built, lower=lower, upper=upper)
    for qp in (built, pushed):
        x = solve_checked(qp, "daqp")
        assert x is not None
        one = qpsolvers.solve_problem(qp.problem, solver="daqp")
        assert one.found
        np.testing.assert_allclose(x, one.x, rtol=0.0, atol=1e-10)
        other = solve_checked(qp, solver)
        assert other is not None
        np.testing.assert_allclose(x, other, rtol=0.0, atol=1e-4)
    moved = pushed.rows[k:] @ x
    assert moved[40] == pytest.approx(lower[40], abs=1e-9) and moved[41] == pytest.approx(upper[k + 41], abs=1e-9)


def test_residual_reads_both_bounds_of_a_two_sided_row():
    qp = PhaseQP(
        P=np.eye(2), q=np.zeros(2), rows=np.eye(2), upper=np.array([1.0, 1.0]), lower=np.array([-0.5]),
        A=np.zeros((0, 2)), b=np.zeros(0), lb=np.full(2, -3.0), ub=np.full(2, 3.0),
    )  # fmt: skip
    assert qp.residual(np.array([0.0, 0.0])) <= 0.0
    assert qp.residual(np.array([0.0, -2.0])) == pytest.approx(1.5)  # the second row's lower bound
    assert qp.residual(np.array([-2.0, 0.0])) <= 0.0  # the first row is one-sided
    assert qp.residual(np.array([2.0, 0.0])) == pytest.approx(1.0)
    assert qp.residual(np.array([0.0, 3.5])) == pytest.approx(2.5)
    assert solve_checked(qp, "daqp") is not None
    infeasible = PhaseQP(
        P=np.eye(2), q=np.zeros(2), rows=np.eye(2), upper=np.array([1.0, -1.0]), lower=np.array([0.0]),
        A=np.zeros((0, 2)), b=np.zeros(0), lb=np.full(2, -3.0), ub=np.full(2, 3.0),
    )  # fmt: skip
    assert solve_checked(infeasible, "daqp") is None
    assert solve_checked(infeasible, "proxqp") is None
