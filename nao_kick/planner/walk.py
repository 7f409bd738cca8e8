"""A walk-up before a kick: both feet step by the same displacement, then the standing stance's kick.

Where neither the standing stance nor a step of the support foot can make a kick (side kicks, balls far to the
side or far ahead), one foot's step is not enough: once the support foot has stepped out or ahead, the pelvis
stands over it and the kicking foot's own start is out of its hip's reach (docs/results.md, *Coverage of the
workspace*). The robot then moves its whole stance: one foot steps by a displacement, the other by the same
one (a pair of steps, or several pairs for a longer way), and the kick starts from the standing stance so
moved. Its hips are those of a kick after a step
(:func:`kick_hip`: ``StepConfig.lower`` lower, ``StepConfig.walk_hip_shift_y`` towards the support foot): after
the steps the pelvis goes over the support foot as after one (measured in MuJoCo at lift-off: 6.5 cm towards
it); planned with the standing stance's hips instead, two walk-up kicks in five fell (docs/results.md,
*Walk-up*).

:func:`plan_walk_up` tries the displacements of :func:`displacements` in order of length (both feet for
``foot="auto"``); each in one pair of steps (the support foot's step first and, where that one is infeasible,
the kicking foot's), else in more (:func:`walk_steps`), up to ``StepConfig.walk_pairs_first`` pairs. It keeps the
walk-ups whose kick was feasible and whose steps were not; :func:`walk_further` tries those again, in order, with
more pairs (up to ``StepConfig.walk_pairs``), after every other search of the request has failed.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .config import PlannerConfig
from .errors import ConstraintViolation, InfeasibleRequest
from .kick import plan_one_foot
from .stance_check import may_kick
from .step import StepPlan, displacement_grid, plan_step, stance_hips
from .types import KickPlan, KickRequest


def displacements(cfg: PlannerConfig) -> np.ndarray:
    """A walk-up's candidate displacements ``(m, 2)`` [m] (x, away from the kicking foot), shortest first.

    Along x ``StepConfig.forward_range``, laterally ``StepConfig.walk_outward_range``, every ``StepConfig.grid``;
    (0, 0) left out.
    """
    return displacement_grid(cfg.step.grid, cfg.step.forward_range, cfg.step.walk_outward_range)


def kick_hip(cfg: PlannerConfig, foot: str, support_sole: np.ndarray) -> np.ndarray:
    """The kicking hip joint centre [m], (3,), over ``support_sole`` as in a kick after a step (`stance_hips`)."""
    return stance_hips(cfg, foot, support_sole, cfg.step.lower, cfg.step.walk_hip_shift_y)[0]


def two_steps(
    cfg: PlannerConfig, foot: str, soles: dict, moved: dict, com: np.ndarray, ball: np.ndarray, lowered: bool = False
) -> tuple[StepPlan, StepPlan] | None:
    """Two steps that move the stance: the support foot's then the kicking foot's, or the other way round.

    Args:
        cfg: Planner configuration.
        foot: The kicking foot.
        soles: The sole points now, by foot [m], (3,) each.
        moved: Where each lands [m], (3,) each.
        com: The CoM now [m], (3,).
        ball: The ball's centre [m], (3,), which both steps go around.
        lowered: Whether the CoM stands lowered already (by an earlier step), so that it stays at its height.

    Returns:
        The first and the second step, or ``None`` when neither order is feasible.

    """
    support = "right" if foot == "left" else "left"
    dwell = cfg.step.walk_dwell_time
    for first, second in ((support, foot), (foot, support)):
        try:
            a = plan_step(
                cfg, first, soles[first], moved[first], soles[second], com, ball, 0.0 if lowered else None, dwell
            )
            b = plan_step(cfg, second, soles[second], moved[second], moved[first], a.com_position[-1], ball, 0.0, dwell)
        except (InfeasibleRequest, ConstraintViolation):
            continue
        return a, b
    return None


def walk_steps(
    cfg: PlannerConfig,
    foot: str,
    soles: dict,
    move: np.ndarray,
    com: np.ndarray,
    ball: np.ndarray,
    pairs: range | None = None,
) -> tuple[StepPlan, ...] | None:
    """The steps of a walk-up by ``move`` [m], (3,): one pair of steps (:func:`two_steps`), else more.

    With ``k`` pairs (``pairs``; default 1 to ``StepConfig.walk_pairs``) each pair moves the stance by
    ``move / k``, the fewest that are feasible taken: a foot steps at most about 4 cm outward of the stance
    beside the other (the leg's reach from a hip over the standing foot) and less towards it (the outlines),
    so a stance moves further laterally in more steps.

    Returns:
        The steps in order (``2 k``), or ``None`` when none of the walks is feasible.

    """
    for k in range(1, cfg.step.walk_pairs + 1) if pairs is None else pairs:
        steps: list[StepPlan] = []
        now, c = dict(soles), com
        for i in range(1, k + 1):
            nxt = {side: soles[side] + move * (i / k) for side in soles}
            pair = two_steps(cfg, foot, now, nxt, c, ball, lowered=i > 1)
            if pair is None:
                break
            steps += pair
            now, c = nxt, pair[1].com_position[-1]
        else:
            return tuple(steps)
    return None


def plan_walk_up(
    request: KickRequest, cfg: PlannerConfig, kick_cfg: PlannerConfig, feet: tuple[str, ...], kept: list | None = None
) -> tuple[tuple[StepPlan, ...], KickPlan, KickRequest, np.ndarray, int] | None:
    """The shortest walk-up whose kick and steps (at most ``StepConfig.walk_pairs_first`` pairs) are feasible.

    Args:
        request: The ball-form request from the stance now (its soles and CoM set).
        cfg: Planner configuration (``cfg.step``: the displacements and the steps' motion).
        kick_cfg: The configuration the kick after the steps is planned with.
        feet: The kicking feet to try, in order.
        kept: Where to keep, in the order tried, the walk-ups whose kick is feasible and whose steps are not
            (for :func:`walk_further`), or ``None``.

    Returns:
        ``(steps, kick, kick_request, displacement (x, outward) [m], candidates tried)``, or ``None``.

    """
    moves = displacements(cfg)
    soles = {"left": np.asarray(request.left_sole, dtype=float), "right": np.asarray(request.right_sole, dtype=float)}
    com = np.asarray(request.com_start, dtype=float)
    ball = np.asarray(request.ball, dtype=float)
    world = {}
    for foot in feet:
        side = 1.0 if foot == "left" else -1.0
        world[foot] = np.stack([moves[:, 0], -side * moves[:, 1], 0.0 * moves[:, 0]], axis=1)
    support_of = {"left": "right", "right": "left"}
    may = {
        foot: may_kick(cfg, request, foot, soles[foot] + world[foot], soles[support_of[foot]] + world[foot],
                       cfg.step.walk_hip_shift_y)
        for foot in feet
    }  # fmt: skip
    tried = 0
    first = range(1, cfg.step.walk_pairs_first + 1)
    for i in range(len(moves)):
        for foot in feet:
            tried += 1
            if not may[foot][i]:
                continue
            support = "right" if foot == "left" else "left"
            move = world[foot][i]
            moved = {side: soles[side] + move for side in soles}
            kick_request = dataclasses.replace(
                request, foot=foot, left_sole=moved["left"], right_sole=moved["right"],
                com_start=com + move - np.array([0.0, 0.0, cfg.step.lower]),
                hip_position=kick_hip(cfg, foot, moved[support]),
            )  # fmt: skip
            try:
                kick = plan_one_foot(kick_request, kick_cfg)
            except (InfeasibleRequest, ConstraintViolation):
                continue
            steps = walk_steps(cfg, foot, soles, move, com, ball, first)
            if steps is not None:
                return steps, kick, kick_request, moves[i], tried
            if kept is not None:
                kept.append((move, moves[i], kick, kick_request))
    return None


def walk_further(
    request: KickRequest, cfg: PlannerConfig, kept: list
) -> tuple[tuple[StepPlan, ...], KickPlan, KickRequest, np.ndarray] | None:
    """The first of the kept walk-ups (:func:`plan_walk_up`) whose steps are feasible in more pairs.

    Args:
        request: The ball-form request from the stance now (its soles and CoM set).
        cfg: Planner configuration: the pairs from ``StepConfig.walk_pairs_first + 1`` to ``walk_pairs``.
        kept: The walk-ups ``plan_walk_up`` kept, in order.

    Returns:
        ``(steps, kick, kick_request, displacement (x, outward) [m])``, or ``None``.

    """
    more = range(cfg.step.walk_pairs_first + 1, cfg.step.walk_pairs + 1)
    soles = {"left": np.asarray(request.left_sole, dtype=float), "right": np.asarray(request.right_sole, dtype=float)}
    com, ball = np.asarray(request.com_start, dtype=float), np.asarray(request.ball, dtype=float)
    for move, displacement, kick, kick_request in kept if more else ():
        steps = walk_steps(cfg, kick.kick_foot, soles, move, com, ball, more)
        if steps is not None:
            return steps, kick, kick_request, displacement
    return None
