"""The search's infeasibility proof: a phase that must enter the support foot's outline is refused at once."""

from __future__ import annotations

import dataclasses
from functools import partial

import numpy as np
import pytest
from test_planner import MARGIN, outline_points

import nao_kick.planner.search as search
from nao_kick.planner import PhaseSpec, PlannerConfig, lower_bound_steps, search_min_steps
from nao_kick.planner.integrator import integrate

CFG = PlannerConfig()
SUPPORT = np.array([0.0, -0.05, 0.0])  # the right sole; the left foot moves


def _return(y0: float, vy: float) -> PhaseSpec:
    """A return of the left foot from beside the support foot, moving towards it at ``vy`` [m/s], to its start."""
    return PhaseSpec(
        x0=np.array([0.0, y0, 0.02]), v0=np.array([0.0, vy, 0.0]), xf=np.array([0.0, 0.05, 0.0]), vf=np.zeros(3),
        fixed_xy="end", clear_from=0, clear_to_end=CFG.k_lift, ball=None, side=1.0, support=SUPPORT,
        hip=np.array([0.0, 0.05, 0.232]),
    )  # fmt: skip


def _gap(p: np.ndarray) -> float:
    """Outline distance [m] with the left sole at ``p``, from the outlines' points (2 mm apart)."""
    a, b = outline_points(1.0, 0.002) + p[:2], outline_points(-1.0, 0.002) + SUPPORT[:2]
    return float(np.min(np.linalg.norm(a[:, None] - b[None], axis=2)))


def test_a_foot_too_fast_to_brake_before_the_support_foot_is_refused_at_once(monkeypatch):
    """Starting 1.7 cm from the support foot's outline and moving towards it at 0.7 m/s (braking takes 4 cm at
    6 m/s^2): proven infeasible; the QP search, run without the proof, finds no trajectory either; and 40 random
    trajectories within the acceleration bound (bang-bang included) all come within the margin at an early
    sample, measured on the outlines' points."""
    spec = _return(0.043, -0.7)
    assert search.enters_support_foot(spec, CFG)
    counter = [0]
    assert search_min_steps(_return(0.043, -0.7), CFG, counter) is None and counter[0] == 0
    monkeypatch.setattr(search, "enters_support_foot", lambda spec, cfg: False)
    counter = [0]
    assert search_min_steps(_return(0.043, -0.7), CFG, counter) is None and counter[0] > 0
    rng = np.random.default_rng(0)
    n = lower_bound_steps(spec, CFG)
    amax = np.asarray(CFG.a_max)
    for i in range(40):
        acc = rng.uniform(-1, 1, (n, 3)) if i % 2 else rng.choice([-1.0, 1.0], (n, 3))
        pos, _ = integrate(spec.x0, spec.v0, acc * amax, CFG.dt)
        assert min(_gap(p) for p in pos[1:n]) < MARGIN - 2e-3


def test_a_foot_that_must_arrive_from_within_the_margin_is_refused_at_once(monkeypatch):
    """Ending 1.7 cm from the support foot's outline and moving away from it at 0.7 m/s (the time reverse of the
    case above): the foot must have come from within the margin; proven infeasible, and the QP search without
    the proof finds no trajectory either."""
    spec = PhaseSpec(
        x0=np.array([0.0, 0.05, 0.0]), v0=np.zeros(3), xf=np.array([0.0, 0.043, 0.02]), vf=np.array([0.0, 0.7, 0.0]),
        fixed_xy="start", clear_from=CFG.k_lift, clear_to_end=0, ball=None, side=1.0, support=SUPPORT,
        hip=np.array([0.0, 0.05, 0.232]),
    )  # fmt: skip
    assert search.enters_support_foot(spec, CFG)
    monkeypatch.setattr(search, "enters_support_foot", lambda spec, cfg: False)
    counter = [0]
    assert search_min_steps(spec, CFG, counter) is None and counter[0] > 0


@pytest.mark.parametrize(("y0", "vy"), [(0.05, 0.0), (0.05, -0.2), (0.06, -0.5)])
def test_a_foot_that_can_brake_or_is_far_is_not_refused(y0, vy):
    """From the standing stance at rest, or moving towards the support foot slowly enough to stop: no proof, and
    the search finds the return."""
    spec = _return(y0, vy)
    assert not search.enters_support_foot(spec, CFG)
    assert search_min_steps(spec, CFG, [0]) is not None


def _kick(x: float, vx: float) -> PhaseSpec:
    """A kick phase of the left foot from rest at its start to ``(x, 0.05, 0.03)`` m moving forward at ``vx``."""
    return PhaseSpec(
        x0=np.array([0.0, 0.05, 0.0]), v0=np.zeros(3), xf=np.array([x, 0.05, 0.03]), vf=np.array([vx, 0.0, 0.0]),
        fixed_xy="start", clear_from=CFG.k_lift, clear_to_end=0, ball=None, side=1.0, support=SUPPORT,
        hip=np.array([0.0, 0.05, 0.232]),
    )  # fmt: skip


def _feasible(make, cfg: PlannerConfig = CFG) -> list[bool]:
    """Whether each ``n`` from the lower bound to ``max_steps`` is feasible, each solved alone on a fresh spec."""
    lb = lower_bound_steps(make(), cfg)
    return [search.solve_phase(make(), n, cfg, [0]) is not None for n in range(lb, cfg.max_steps + 1)]


def _counting_trials(monkeypatch) -> list[int]:
    """Count the search's calls of ``solve_phase`` (one per number of steps tried)."""
    trials = [0]
    solve = search.solve_phase

    def counted(*args):
        trials[0] += 1
        return solve(*args)

    monkeypatch.setattr(search, "solve_phase", counted)
    return trials


def test_a_phase_the_longest_horizon_cannot_make_is_refused_after_three_trials(monkeypatch):
    """Reaching 1.5 m/s 6 cm ahead of the start: no number of steps up to ``max_steps`` is feasible, each solved
    alone, and no proof applies; the search tries the lower bound, one step more and ``max_steps``, and refuses
    (the gallop alone tries seven)."""
    make = partial(_kick, 0.06, 1.5)
    assert not any(_feasible(make)) and not search.enters_support_foot(make(), CFG)
    trials = _counting_trials(monkeypatch)
    assert search_min_steps(make(), CFG, [0]) is None
    assert trials[0] == 3
    monkeypatch.setattr(search, "_feasible_at_max_steps", lambda spec, cfg, counter: True)
    trials[0] = 0
    assert search_min_steps(make(), CFG, [0]) is None
    assert trials[0] == 7


def test_the_longest_horizons_trial_leaves_the_search_as_it_was(monkeypatch):
    """0.9 m/s 8 cm ahead, the search started 5 steps below its bound so that its first two trials fail: it tries
    ``max_steps`` (feasible) on a copy of the spec's learned rows, gallops on and finds the first feasible step
    count, bit for bit the trajectory and learned rows of the search without that trial. (Planned with the
    leg-alone rate model, every ``joint_rate_share`` 1, where this case's lower bound is infeasible.)"""
    cfg = dataclasses.replace(CFG, joint_rate_share=(1.0, 1.0, 1.0, 1.0))
    make = partial(_kick, 0.08, 0.9)
    feasible = _feasible(make, cfg)
    assert not feasible[0] and all(feasible[1:])
    bound = lower_bound_steps(make(), cfg)
    monkeypatch.setattr(search, "lower_bound_steps", lambda spec, cfg: bound - 5)
    trials = _counting_trials(monkeypatch)
    spec = make()
    n, acc = search_min_steps(spec, cfg, [0])
    assert n == bound + 1
    with_trial = trials[0]
    monkeypatch.setattr(search, "_feasible_at_max_steps", lambda spec, cfg, counter: True)
    alone = make()
    trials[0] = 0
    n_alone, acc_alone = search_min_steps(alone, cfg, [0])
    assert with_trial == trials[0] + 1
    assert n_alone == n and np.array_equal(acc_alone, acc)
    assert len(spec.cuts) == len(alone.cuts)
    assert all(np.array_equal(a, b) for a, b in zip(spec.cuts, alone.cuts, strict=True))
    assert spec.families == alone.families and spec.rate_maps.keys() == alone.rate_maps.keys()
    assert np.array_equal(spec.path, alone.path)
