"""The benchmark's episodes: its conditions' environments, its held-out reset seeds and one episode's figures.

Both controllers kick the same episodes: episode ``i`` of a condition is ``env.reset(seed=episode_seed(S, i))``
with ``episode_seed(S, i) = 1_000_000 + 10_000 * S + i``, so the kick target, the ball and (``randomized``)
the model mismatch and the sensor-noise stream are the same for both. Training never resets with these seeds
(its environments are seeded with small integers once and then run on), so the targets are held out.

An episode is a success when the robot stands, the ball was kicked, and its direction is within
``nao_kick.outcome.DIRECTION_TOLERANCE_DEG`` and its speed within ``SPEED_TOLERANCE`` (relative) of the request.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import torch  # noqa: F401
import torch._dynamo  # noqa: F401  (imports triton before any MuJoCo GL context: it crashes after one)

CONDITIONS = ("nominal", "randomized", "pushed")
#: The ``pushed`` condition's pushes (on top of its mismatch): one per episode on the torso, horizontal in a
#: uniform direction, 10-20 N for 0.1 s (1-2 N s), starting 0.05-1.3 s after the kick starts: in the weight
#: shift, the swing or the landing. Sized so that the model-based kick falls in 10-30 % of the kicked
#: episodes (docs/results.md).
PUSH_FORCE_N = (10.0, 20.0)
PUSH_DURATION_S = 0.1
PUSH_START_S = (0.05, 1.3)
CONTROLLERS = ("model_based", "residual")


def episode_seed(seed: int, i: int) -> int:
    """Reset seed of held-out episode ``i`` of benchmark seed ``seed``."""
    return 1_000_000 + 10_000 * seed + i


#: The benchmark's task sets: the whole workspace (the default), or the natural slice (either foot, a natural
#: ball place for it, +-45 deg; ``TaskConfig(placement="natural")``), the task the kick covered before the
#: workspace.
TASKS = ("workspace", "natural")


def task_config(tasks: str = "workspace"):
    """The benchmark's ``TaskConfig`` of a task set (:data:`TASKS`), a refused request raised (``max_retries=0``)."""
    from nao_kick_env.config import TaskConfig

    if tasks == "workspace":
        return TaskConfig(max_retries=0)
    if tasks == "natural":
        return TaskConfig(placement="natural", foot="both", direction_deg=(-45.0, 45.0), ball_x=(0.19, 0.23),
                          max_retries=0)  # fmt: skip
    raise ValueError(f"tasks: {tasks!r} is not one of {TASKS}")


def env_config(condition: str, policy_dir: str | None, tasks: str = "workspace", steps: bool = True):
    """The environment configuration of a benchmark condition.

    The policy run's own env config (its residual bound, corrected joints, rewards: a run directory, or an
    exported ``.onnx`` file with its sidecar, alone evaluates it) with the model set by the condition
    (nominal, a mismatch in every episode, or a mismatch and a push in every episode) and the tasks, steps and
    the QP's fallback backend and the planner's impact model set by the benchmark; the defaults without a policy.

    Args:
        condition: One of :data:`CONDITIONS`.
        policy_dir: Run directory or ``.onnx`` file of the policy (``None``: none).
        tasks: The task set (:data:`TASKS`).
        steps: Whether the support foot steps first where the stance cannot make the kick
            (``StepConfig.enabled``), whatever the run trained with.

    Returns:
        ``EnvConfig``.

    """
    from dataclasses import replace

    from nao_kick.controller import ControllerConfig
    from nao_kick_env.config import EnvConfig, PushConfig, RandomizationConfig

    if condition not in CONDITIONS:
        raise ValueError(f"condition: {condition!r} is not one of {CONDITIONS}")

    base = EnvConfig()
    if policy_dir is not None:
        from policies.residual import policy_env_dict

        env_dict = policy_env_dict(policy_dir)
        if env_dict is not None:
            base = EnvConfig.from_dict(env_dict)
    # The condition decides the model: every randomized episode gets the default mismatch, whatever the run
    # trained on (its fraction of mismatched episodes, its own ranges), and the pushes. The benchmark decides
    # the tasks: the whole workspace, a refused request counted as such (max_retries 0), whatever the run
    # trained on, and whether a kick the stance cannot make steps first. The QP's fallback backend is the
    # product's (it gives the same bits in every process), whatever backend the run recorded, and so is the
    # planner's impact model (a calibration of the simulated ball's contact, not a setting of the training).
    base = with_steps(base, enabled=steps)
    base = with_impact_model(base)
    controller = replace(base.runner.controller, fallback_solver=ControllerConfig().fallback_solver)
    base = replace(base, runner=replace(base.runner, controller=controller))
    push = PushConfig()
    if condition == "pushed":
        push = PushConfig(probability=1.0, force=PUSH_FORCE_N, duration=PUSH_DURATION_S, start=PUSH_START_S)
    return replace(base, randomize=condition != "nominal", randomize_probability=1.0,
                   randomization=RandomizationConfig(), push=push, task=task_config(tasks))  # fmt: skip


def with_impact_model(cfg):
    """``cfg`` (an ``EnvConfig``) with the planner's impact model (``IMPACT_MODEL_FIELDS``) the product's."""
    from dataclasses import replace

    from nao_kick.planner import PlannerConfig
    from nao_kick.planner.config import IMPACT_MODEL_FIELDS

    default = PlannerConfig()
    planner = replace(cfg.runner.planner, **{name: getattr(default, name) for name in IMPACT_MODEL_FIELDS})
    return replace(cfg, runner=replace(cfg.runner, planner=planner))


def with_steps(cfg, enabled: bool = True, **step):
    """``cfg`` (an ``EnvConfig``) with (``enabled``) or without a step first where the stance cannot kick.

    Args:
        cfg: The environment configuration.
        enabled: ``StepConfig.enabled``.
        **step: Other ``StepConfig`` fields to set (e.g. ``lower=0.01``).

    """
    from dataclasses import replace

    planner = cfg.runner.planner
    planner = replace(planner, step=replace(planner.step, enabled=enabled, **step))
    return replace(cfg, runner=replace(cfg.runner, planner=planner))


def make_env(condition: str, policy_dir: str | None = None, tasks: str = "workspace", steps: bool = True):
    """The environment of a benchmark condition (``env_config``)."""
    from nao_kick_env.env import NaoKickEnv

    return NaoKickEnv(env_config(condition, policy_dir, tasks, steps))


def make_policy(controller: str, policy_dir: str | None, n_actions: int):
    """The policy of a controller: zero residual (``model_based``) or the run's policy (``residual``).

    Args:
        controller: ``"model_based"`` or ``"residual"``.
        policy_dir: Run directory or ``.onnx`` file (with its sidecar) of the residual policy.
        n_actions: Action size (of the zero residual).

    Returns:
        Callable observation ``(n_obs,)`` -> action ``(n_actions,)`` in ``[-1, 1]``.

    """
    from policies.residual import ZeroPolicy, load_policy

    if controller == "model_based":
        return ZeroPolicy(n_actions)
    if policy_dir is None:
        raise ValueError("the residual controller needs --policy")
    return load_policy(policy_dir)


def reset_first_planned(env, seed: int, tries: int = 1000) -> tuple:
    """Reset ``env`` with the first seed from ``seed`` on whose request the planner accepts.

    Returns:
        ``(observation, info, seed)``.

    Raises:
        RuntimeError: No seed of ``tries`` gave a planned request.

    """
    from nao_kick.planner import InfeasibleRequest

    for s in range(seed, seed + tries):
        try:
            obs, info = env.reset(seed=s)
            return obs, info, s
        except InfeasibleRequest:
            continue
    raise RuntimeError(f"no request planned for the seeds {seed}..{seed + tries - 1}")


def refusal(seed: int, exc) -> dict:
    """The record of an episode whose request the planner refused: its limit, and no kick."""
    nan = float("nan")
    return {"seed": seed, "refused": True, "limit": exc.limit, "reason": str(exc), "return": 0.0, "fell": False,
            "ball_touched": False, "success": False, "direction_error_deg": nan, "speed_error_pct": nan,
            "requested_direction_deg": None, "requested_speed_mps": None, "ball_direction_deg": None,
            "ball_speed_mps": None, "foot_tracking_rmse_m": nan, "controller_failure": False,
            "max_speed_over_no_load": None, "kick_foot": None, "mean_sq_action": 0.0, "steps": 0,
            "trace": []}  # fmt: skip


def _walk_up_steps(record: dict | None) -> int:
    """The number of steps of a walk-up before the kick (0: none, or one step of the support foot)."""
    walk = [] if record is None else record.get("walk_steps", [])
    return 1 + len(walk) if walk else 0


def run_episode(env, policy, seed: int) -> dict:
    """Run one episode; return its figures (and the foot trace for plots), or its refusal (:func:`refusal`)."""
    from nao_kick.planner import InfeasibleRequest

    try:
        obs, info = env.reset(seed=seed)
    except InfeasibleRequest as exc:
        return refusal(seed, exc)
    done = False
    ret = 0.0
    residual = []
    while not done:
        action = policy(obs)
        residual.append(float(np.mean(np.square(action))))
        obs, reward, terminated, truncated, info = env.step(action)
        ret += float(reward)
        done = terminated or truncated
    m = info.get("metrics", {})
    sim = env.unwrapped.sim
    outcome = sim.metrics.outcome(sim)  # the same outcome as the metrics' (nao_kick.outcome)
    req_speed = outcome.requested_speed
    speed_err = 100 * outcome.speed_error if outcome.speed_error is not None else float("nan")
    dir_err = outcome.direction_error_deg if outcome.direction_error_deg is not None else float("nan")
    fell = outcome.fell
    success = outcome.success()
    return {
        "seed": seed,
        "refused": False,
        "limit": None,
        "return": ret,
        "fell": fell,
        "ball_touched": bool(m.get("ball_touched", False)),
        "success": bool(success),
        "direction_error_deg": dir_err,
        "speed_error_pct": speed_err,
        "requested_direction_deg": m.get("requested_direction_deg"),
        "requested_speed_mps": req_speed,
        "ball_direction_deg": m.get("ball_direction_deg"),
        "ball_speed_mps": m.get("ball_speed_mps"),
        "foot_tracking_rmse_m": m.get("foot_tracking_rmse_m", float("nan")),
        "controller_failure": bool(m.get("qp_failures", 0) > 0 or m.get("aborted", False)),
        "max_speed_over_no_load": m.get("max_speed_over_no_load"),
        "kick_foot": m.get("kick_foot"),
        "stepped": sim.step_record is not None,
        "walk_up_steps": _walk_up_steps(sim.step_record),
        "mean_sq_action": float(np.mean(residual)) if residual else 0.0,
        "steps": len(residual),
        "trace": [(t, p.tolist(), pd.tolist()) for t, p, pd in sim.metrics.foot_trace],
    }


def worker(job: tuple) -> list[dict]:
    """Run one process's share of the benchmark: ``(condition, controller, policy_dir, seeds[, tasks[, steps]])``.

    Returns:
        The episodes' figures (``run_episode``), each tagged with its condition and controller.

    """
    condition, controller, policy_dir, seeds, *rest = job
    os.environ.setdefault("MUJOCO_GL", "egl")
    import torch

    torch.set_num_threads(1)
    env = make_env(condition, policy_dir, *rest)
    policy = make_policy(controller, policy_dir, env.action_space.shape[0])
    out = []
    for s in seeds:
        r = run_episode(env, policy, s)
        r.update(condition=condition, controller=controller)
        out.append(r)
    env.close()
    return out


def render_video(path: Path, policy_dir: str | None, seed: int, steps: bool = True) -> None:
    """Render one held-out kick (residual policy if given, else model-based) to a video (``.mp4`` or ``.gif``).

    The kick is that of the first episode seed from ``seed`` on whose request the planner accepts.
    """
    from nao_kick_env.render import FrameRecorder

    env = make_env("nominal", policy_dir, steps=steps)
    controller = "residual" if policy_dir else "model_based"
    policy = make_policy(controller, policy_dir, env.action_space.shape[0])
    sim = env.unwrapped.sim
    sim.recorder = FrameRecorder(sim.model)  # before the reset: a step before the kick is filmed too
    obs, _, _ = reset_first_planned(env, seed)
    done = False
    while not done:
        obs, _, term, trunc, _ = env.step(policy(obs))
        done = term or trunc
    sim.recorder.save(path)
    sim.recorder.close()
    sim.recorder = None
    env.close()
