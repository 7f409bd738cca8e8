"""``--to TX TY`` of ``nao-kick plan`` and ``nao-kick kick``: kick the ball so that it comes to rest at a point.

The launch velocity comes from the ball's rolling model on the turf (:mod:`nao_kick.rolling`); ``kick`` lets
MuJoCo roll the kicked ball to rest (:func:`nao_kick_env.roll.roll_to_rest`) and reports where it stopped.
Distances of the errors are relative to the target's distance from the ball.
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

TO_HELP = (
    "--to TX TY (with --ball, instead of --velocity): the point where the ball should come to rest [m]; the\n"
    "  launch velocity comes from the ball's rolling model on the turf (sliding until it rolls, then the\n"
    "  rolling deceleration, 0.350 m/s^2); kick rolls the ball to rest in MuJoCo and reports where it stopped.\n"
)

VELOCITY_HELP = "kick velocity [m/s] (--ball: the ball's; --foot-target: the foot's at impact)"


def add_velocity_args(p: argparse.ArgumentParser, vec: Any) -> None:
    """``--velocity`` or ``--to``, one of them required."""
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument(
        "--velocity",
        nargs=3,
        type=vec,
        metavar=("VX", "VY", "VZ"),
        help=VELOCITY_HELP,
    )
    group.add_argument(
        "--to", nargs=2, type=vec, metavar=("TX", "TY"), help="rest point of the ball [m] (needs --ball)"
    )


def velocity(args: argparse.Namespace) -> Any:
    """The request's kick velocity: ``--velocity``, or the launch velocity for ``--to``.

    Raises:
        InvalidRequest: ``--to`` without ``--ball``, or a target the model cannot reach (at or behind the ball).

    """
    from nao_kick.planner import InvalidRequest
    from nao_kick.rolling import launch_velocity

    if getattr(args, "to", None) is None:
        return args.velocity
    if args.ball is None:
        raise InvalidRequest("--to needs --ball (the rest point is relative to the ball's start)")
    return launch_velocity(args.ball, args.to)


def plan_fields(ball: Any, target: Any, kick_velocity: Any) -> dict:
    """``target_point``, ``target_distance_m`` and ``predicted_rest_point`` (the model, for the planned kick)."""
    from nao_kick.rolling import rest_point

    ball, target = np.asarray(ball, dtype=float), np.asarray(target, dtype=float)
    return {
        "target_point": target.tolist(),
        "target_distance_m": float(np.linalg.norm(target - ball[:2])),
        "predicted_rest_point": rest_point(ball, kick_velocity).tolist(),
    }


def kick_fields(sim: Any, ball: Any, target: Any, kick_velocity: Any, result: dict) -> dict:
    """:func:`plan_fields` plus where MuJoCo rolled the kicked ball to, and its error.

    Args:
        sim: The simulation after the kick (its state advances: the ball rolls to rest).
        ball: Ball centre at the start ``(3,)`` [m, kick frame].
        target: Rest target ``(2,)`` [m, kick frame].
        kick_velocity: The planned request's ball velocity ``(3,)`` [m/s].
        result: The kick's result (its ``ball_velocity``: the ball's velocity as it left the foot).

    Returns:
        The fields: ``simulated_rest_point`` [m], ``rest_status`` (``rest``, ``left_field``, ``rolling``),
        ``roll_time_s`` (after the kick's end), ``rest_error_m`` and ``rest_error_relative`` (to the target
        distance), and ``exit_predicted_rest_point``: the model for the ball's measured exit velocity.

    """
    from nao_kick.rolling import rest_point
    from nao_kick_env.roll import roll_to_rest

    out = plan_fields(ball, target, kick_velocity)
    rest = roll_to_rest(sim)
    err = float(np.linalg.norm(rest.point - np.asarray(target, dtype=float)))
    exit_v = result.get("ball_velocity")
    out.update(
        simulated_rest_point=rest.point.tolist(),
        rest_status=rest.status,
        roll_time_s=rest.roll_time_s,
        rest_error_m=err,
        rest_error_relative=err / out["target_distance_m"],
        exit_predicted_rest_point=None if exit_v is None else rest_point(ball, exit_v).tolist(),
    )
    return out
