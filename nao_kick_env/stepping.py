"""The steps before a kick, in MuJoCo: the support foot steps (or both walk up), then the kick is planned from there.

Where the stance after settling cannot make the kick, :func:`step_first` has the engine plan a step of the
support foot or a walk-up of both (:func:`nao_kick.planner.plan_step_kick`), runs it in the simulation with the
ball in place, each step of a walk planned again from the stance measured before it
(:meth:`nao_kick.kick.KickEngine.start_next_step`), and plans the kick from the stance it then measures
(:meth:`nao_kick.kick.KickEngine.start_after_step`).
The step runs before the kick's tick 0, like the settling: the episode (and a residual policy) starts with
the kick. A fall during the step is the kick's fall.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nao_kick.planner import KickPlan, KickRequest
from nao_kick_env.metrics import fallen

if TYPE_CHECKING:
    from nao_kick_env.runner import KickSimulation


def step_first(sim: KickSimulation, request: KickRequest, targets: np.ndarray | None = None) -> tuple[KickPlan, dict]:
    """Step the support foot (or walk up: both feet) where the kick can be made, then plan the kick from there.

    The targets sent at each tick of the step are kept in ``sim.step_targets``.

    Args:
        sim: The simulation, settled, at phase tick 0.
        request: The ball-form kick request (kick frame).
        targets: Joint targets ``(T, 24)`` [rad] to send instead of the engine's, one per tick of the planned
            steps (an open-loop replay); the engine still runs, so that it plans the kick after them.

    Returns:
        ``(plan, record)``: the kick's plan and the step's record: the step's summary
        (:meth:`~nao_kick.planner.StepKick.to_json_dict` without its planning times) with ``fell``,
        ``ticks``, ``replanned`` (:attr:`~nao_kick.kick.KickEngine.replanned`) and ``landing_error_m``, the
        stepped sole's horizontal distance from its target [m] (of a walk-up's steps, the largest).

    Raises:
        PlannerError: Neither the stance nor a step makes the kick (nothing simulated).
        ValueError: ``targets`` has another number of ticks than the planned steps.

    """
    left, right = sim.sole_position("left"), sim.sole_position("right")
    found = sim.engine.start_step(request, *sim.state(), left, right)
    sim.place_ball(sim.to_world(np.asarray(request.ball) + sim.ball_offset))
    landed = []
    fell, ticks = _run(sim, targets, 0, landed), sim.engine.plan_length
    while sim.engine.start_next_step(*sim.state(), sim.sole_position("left"), sim.sole_position("right")) is not None:
        fell = _run(sim, targets, ticks, landed) or fell
        ticks += sim.engine.plan_length
    if targets is not None and len(targets) != ticks:
        raise ValueError(f"step targets: {len(targets)} ticks given, the planned steps have {ticks}")
    plan = sim.engine.start_after_step(*sim.state(), sim.sole_position("left"), sim.sole_position("right"))
    record = {k: v for k, v in found.to_json_dict().items() if not k.endswith("time_ms")}  # outcomes only
    for step in record.get("walk_steps", []):
        step.pop("solve_time_ms", None)
    record |= {"fell": fell, "ticks": ticks, "replanned": sim.engine.replanned}
    return plan, record | {"landing_error_m": max(landed)}


def _run(sim: KickSimulation, targets: np.ndarray | None, first: int, landed: list) -> bool:
    """Run the engine's current step to its end, sending ``targets[first:]`` where given; whether it fell.

    The stepped sole's horizontal distance from its target then [m] is appended to ``landed``.

    Raises:
        ValueError: ``targets`` ends before the step does.

    """
    ticks = sim.engine.plan_length
    if targets is not None and len(targets) < first + ticks:
        raise ValueError(f"step targets: {len(targets)} ticks given, the planned steps have at least {first + ticks}")
    sim.phase_tick = -ticks - 1  # before the kick's tick 0, as the settling
    fell = False
    for k in range(ticks):
        command = sim.engine.step(*sim.state())
        sent = command if targets is None else np.asarray(targets[first + k], dtype=float)
        sim.apply(sent)
        sim.step_targets.append(sent.copy())
        fell = fell or fallen(sim)
    step = sim.engine.plan
    error = sim.to_kick(sim.sole_position(step.swing_foot)) - step.target_position
    landed.append(float(np.hypot(error[0], error[1])))
    return fell
