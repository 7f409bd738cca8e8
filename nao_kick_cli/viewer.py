"""``nao-kick view``: the kick in MuJoCo's interactive viewer, in real time, with the planned foot path.

The viewer needs a display; on a machine without one the command says so and points to a video
(``nao-kick kick ... --video kick.mp4``). Only light modules are imported at module level (the CLI imports
this one to register the subcommand); MuJoCo, the environment and the policy are imported when it runs.

What is drawn on top of the scene (``viewer.user_scn``), in world coordinates:

* the planned kick-sole path: a green line through the plan's ``position`` samples with a small sphere
  on every fifth, and a red sphere at the impact sample;
* the achieved kick-sole path: a blue trail of the measured sole point, one sphere per tick of the plan.

The sole point lies inside the foot, so the robot is drawn see-through (the viewer's "Transparent" flag).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

EXIT_OK = 0
EXIT_FELL = 1
EXIT_INVALID = 2
EXIT_INFEASIBLE = 3

#: Colours (RGBA) of the drawn paths.
PLANNED_RGBA = np.array([0.1, 0.8, 0.2, 0.9], dtype=np.float32)
IMPACT_RGBA = np.array([0.9, 0.1, 0.1, 1.0], dtype=np.float32)
ACHIEVED_RGBA = np.array([0.1, 0.3, 0.9, 0.8], dtype=np.float32)

_EPILOG = """\
Plays the kick of `nao-kick kick` (same request, same simulation) in MuJoCo's interactive viewer at real
time (one 10 ms control tick per 10 ms of wall time when the machine keeps up), with the planned
kick-sole path drawn in green (red: impact) and the achieved one in blue, the robot see-through.
With --policy the residual policy of a trained run directory corrects the kick (the benchmark's
nominal environment of that run).
The window stays open after the kick until it is closed.

Needs a display (DISPLAY or WAYLAND_DISPLAY). Without one, render a video instead:
  nao-kick kick --ball X Y Z --velocity VX VY VZ --video kick.mp4

Exit status: 0 kicked without falling, 1 fell, 3 infeasible request, 2 invalid arguments or no display.
"""


def add_parser(subparsers: Any, add_request_args: Callable[[argparse.ArgumentParser], None]) -> None:
    """Register the ``view`` subcommand.

    Args:
        subparsers: The ``nao-kick`` parser's subparsers.
        add_request_args: Adds the kick request's arguments (``--ball``/``--foot-target``, ``--velocity``,
            ``--foot``), shared with ``plan`` and ``kick``.

    """
    p = subparsers.add_parser(
        "view",
        help="watch the kick in MuJoCo's interactive viewer (needs a display)",
        description="Simulate the kick and play it in real time in MuJoCo's viewer, with the planned foot path.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_request_args(p)
    p.add_argument("--policy", metavar="RUN_DIR", default=None, help="trained residual policy (run directory)")


def video_hint(args: argparse.Namespace) -> str:
    """The ``nao-kick kick`` command that renders the same kick to ``kick.mp4`` instead."""
    target = "--ball" if args.ball is not None else "--foot-target"
    point = args.ball if args.ball is not None else args.foot_target
    words = ["nao-kick kick", target, *(f"{v:g}" for v in point), "--velocity", *(f"{v:g}" for v in args.velocity)]
    if args.foot != "auto":
        words += ["--foot", args.foot]
    return " ".join([*words, "--video", "kick.mp4"])


def add_sphere(scene: Any, center: np.ndarray, radius: float, rgba: np.ndarray) -> bool:
    """Append a sphere to ``scene`` (a ``mujoco.MjvScene``); ``False`` when the scene is full.

    Args:
        scene: The scene (e.g. ``viewer.user_scn``).
        center: Centre ``(3,)`` [m, world].
        radius: Radius [m].
        rgba: Colour ``(4,)``.

    """
    import mujoco

    if scene.ngeom >= scene.maxgeom:
        return False
    mujoco.mjv_initGeom(
        scene.geoms[scene.ngeom], mujoco.mjtGeom.mjGEOM_SPHERE, np.array([radius, 0.0, 0.0]),
        np.asarray(center, dtype=float), np.eye(3).ravel(), rgba,
    )  # fmt: skip
    scene.ngeom += 1
    return True


def add_line(scene: Any, points: np.ndarray, rgba: np.ndarray, width: float = 3.0) -> int:
    """Append a line strip through ``points`` ``(n, 3)`` [m, world]; returns the segments drawn.

    Args:
        scene: The scene (e.g. ``viewer.user_scn``).
        points: Vertices ``(n, 3)`` [m, world].
        rgba: Colour ``(4,)``.
        width: Line width [px].

    """
    import mujoco

    drawn = 0
    for a, b in zip(points[:-1], points[1:], strict=True):
        if scene.ngeom >= scene.maxgeom:
            break
        geom = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_LINE, np.zeros(3), np.zeros(3), np.eye(3).ravel(), rgba)
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_LINE, width, np.asarray(a, float), np.asarray(b, float))
        scene.ngeom += 1
        drawn += 1
    return drawn


def draw_plan(scene: Any, sim: Any) -> int:
    """Replace ``scene``'s geoms by the planned kick-sole path of ``sim``'s plan; returns the geoms drawn.

    Args:
        scene: The scene (e.g. ``viewer.user_scn``).
        sim: A :class:`~nao_kick_env.runner.KickSimulation` after ``reset`` (its plan and kick frame).

    """
    scene.ngeom = 0
    planned = sim.to_world(sim.plan.position)  # (n, 3) [m, world]
    add_line(scene, planned, PLANNED_RGBA)
    for p in planned[::5]:
        add_sphere(scene, p, 0.004, PLANNED_RGBA)
    add_sphere(scene, planned[sim.plan.impact_index], 0.008, IMPACT_RGBA)
    return scene.ngeom


def _model_based(sim: Any) -> Callable[[], bool]:
    def step() -> bool:
        sim.apply(sim.baseline())
        return sim.done

    return step


def _residual(env: Any, policy: Callable[[np.ndarray], np.ndarray], obs: np.ndarray) -> Callable[[], bool]:
    state = {"obs": obs}

    def step() -> bool:
        state["obs"], _, terminated, truncated, _ = env.step(policy(state["obs"]))
        return terminated or truncated

    return step


def runner_config(step: bool) -> Any:
    """The model-based kick's ``RunnerConfig`` of ``--step`` / ``--no-step`` (the default one with steps)."""
    from nao_kick.planner import PlannerConfig, StepConfig
    from nao_kick_env.config import RunnerConfig

    return RunnerConfig(planner=PlannerConfig(step=StepConfig(enabled=step)))


def prepare(request: Any, policy_dir: str | None, step: bool = True) -> tuple[Any, Callable[[], bool]]:
    """Set up the kick: the simulation after its reset (robot settled, plan made) and its tick function.

    Args:
        request: The kick request (:class:`~nao_kick.planner.KickRequest`, kick frame).
        policy_dir: Run directory of a trained residual policy, or ``None`` for the model-based kick.
        step: Whether the support foot steps first where the stance cannot make the kick.

    Returns:
        ``(sim, step)``: the :class:`~nao_kick_env.runner.KickSimulation`, and a function that advances
        one 10 ms tick and returns whether the kick is over.

    Raises:
        PlannerError: The request is infeasible or invalid (model-based kick).
        ValueError: The request is infeasible (residual kick: the environment's reset).

    """
    if policy_dir is None:
        from nao_kick_env.runner import KickSimulation

        sim = KickSimulation(runner_config(step))
        sim.reset(request)
        return sim, _model_based(sim)
    # The residual kick is the benchmark's: its environment config and the run's policy (imports torch
    # before any MuJoCo GL context exists).
    from eval.episodes import env_config
    from nao_kick_env.env import NaoKickEnv
    from policies.residual import load_policy

    policy = load_policy(policy_dir)
    env = NaoKickEnv(env_config("nominal", policy_dir, steps=step))
    obs, _ = env.reset(options={"request": request})
    return env.sim, _residual(env, policy, obs)


def play(viewer: Any, sim: Any, step: Callable[[], bool], realtime: bool = True, linger: bool = True) -> None:
    """Play the kick in a passive viewer: one tick, one ``sync``, sleep to real time.

    Args:
        viewer: The handle of ``mujoco.viewer.launch_passive`` (``sync``, ``is_running``, ``lock``, ``opt``,
            ``user_scn``).
        sim: The simulation after its reset (what the viewer shows).
        step: Advances one tick; returns whether the kick is over.
        realtime: Sleep so that a tick of ``sim.dt`` takes as long on the wall clock.
        linger: After the kick, keep the window open (syncing) until it is closed.

    """
    import mujoco

    with viewer.lock():
        # The sole point runs inside the foot: the robot is drawn see-through (the viewer's
        # "Transparent" toggle) so that the paths show.
        viewer.opt.flags[mujoco.mjtVisFlag.mjVIS_TRANSPARENT] = 1
        draw_plan(viewer.user_scn, sim)
    viewer.sync()
    t0 = time.perf_counter()
    ticks, done = 0, False
    while viewer.is_running() and not done:
        done = step()
        ticks += 1
        with viewer.lock():
            if 0 <= sim.phase_tick <= sim.plan_length:
                add_sphere(viewer.user_scn, sim.sole_position(sim.plan.kick_foot), 0.003, ACHIEVED_RGBA)
        viewer.sync()
        ahead = t0 + ticks * sim.dt - time.perf_counter()
        if realtime and ahead > 0:
            time.sleep(ahead)
    while linger and viewer.is_running():
        viewer.sync()
        time.sleep(0.05)


def run(args: argparse.Namespace) -> int:
    """Run ``nao-kick view``; returns the exit status (see the epilog)."""
    from nao_kick_env.render import has_display

    if not has_display():
        print(
            "nao-kick view: no display (DISPLAY and WAYLAND_DISPLAY are unset); the interactive viewer needs "
            f"one. Render the kick to a video instead:\n  {video_hint(args)}",
            file=sys.stderr,
        )
        return EXIT_INVALID
    if args.policy is not None:
        from policies.onnx_policy import missing_policy

        if (problem := missing_policy(args.policy)) is not None:
            print(f"nao-kick view: --policy {args.policy}: {problem}", file=sys.stderr)
            return EXIT_INVALID
    from nao_kick.planner import InvalidRequest, KickRequest, PlannerError

    try:
        request = KickRequest(ball=args.ball, foot_target=args.foot_target, velocity=args.velocity, foot=args.foot)
        sim, step = prepare(request, args.policy, args.step)
    except InvalidRequest as exc:
        print(f"nao-kick view: invalid request: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except (PlannerError, ValueError) as exc:
        print(f"infeasible: {exc}")
        return EXIT_INFEASIBLE
    from mujoco import viewer

    with viewer.launch_passive(sim.model, sim.data) as handle:
        play(handle, sim, step)
    result = sim.result()
    print(f"fell: {result['fell']}  ball speed: {result['ball_speed_mps']} m/s  direction error: "
          f"{result['direction_error_deg']} deg")  # fmt: skip
    return EXIT_FELL if result["fell"] else EXIT_OK
