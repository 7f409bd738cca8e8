"""Gymnasium environment: residual joint corrections on top of the model-based NAO kick.

Registered as ``NaoKick-v0`` (nominal model) and ``NaoKickRandomized-v0`` (model mismatch per episode) by
``import nao_kick_env``.
"""

from __future__ import annotations

import math
import os
from dataclasses import replace
from typing import Any

if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless offscreen rendering (before mujoco is imported)

import gymnasium as gym  # noqa: E402
import numpy as np
from gymnasium import spaces

from nao_kick.planner import InfeasibleRequest
from nao_kick.robot import COUPLED_JOINTS
from nao_kick_env import mismatch as mm
from nao_kick_env.action import KICK_LEG_JOINTS, corrected_targets, mirror_signs, residual_joint_names
from nao_kick_env.config import EnvConfig
from nao_kick_env.observation import PHASES, Observer, phase_name, privileged_block
from nao_kick_env.render import SceneView
from nao_kick_env.rewards import REWARD_TERMS, ball_terms, scale, tick_terms
from nao_kick_env.runner import KickSimulation
from nao_kick_env.tasks import sample_request

#: Kick metrics that are wall-clock timings (not reproducible between runs).
TIMING_METRICS = ("qp_time_ms", "wall_time_s", "plan_solve_time_ms")


class NaoKickEnv(gym.Env):
    """NAO V5 kick with a residual policy on top of the model-based kicking engine.

    ## Description

    The robot stands on the SPL turf with a ball in front of one foot and is asked for a kick: the ball's
    velocity (speed and direction). The model-based engine (minimum-time kick-foot
    planner + whole-body inverse-dynamics QP on the nominal Pinocchio model) computes joint position
    targets every 10 ms; the agent adds bounded corrections to the leg joints' targets. The corrections are
    meant to close the gap between the controller's nominal model and the simulated robot (see
    ``NaoKickRandomized-v0``). **An all-zero action reproduces the pure model-based kick exactly.**

    ## Action Space

    ``Box(-1, 1, (n,), float32)`` with ``n = 11``: normalised residual
    joint-position corrections, scaled by ``residual_bound`` [rad] and added to the baseline targets of
    :attr:`residual_joints` (in that order): ``LHipYawPitch, LHipRoll, LHipPitch, LKneePitch, LAnklePitch,
    LAnkleRoll, RHipRoll, RHipPitch, RKneePitch, RAnklePitch, RAnkleRoll``. ``RHipYawPitch`` has no servo; it follows
    ``LHipYawPitch``. Actions outside [-1, 1] are clipped; a corrected target is clipped to the joint
    limits (never further out than the baseline's own target). With ``residual_stop_after_impact_s`` the
    action is ignored (taken as 0, also in ``previous_action`` and the residual penalty) from that long
    after the planned impact on; with ``residual_from_lift_off`` also before the kick foot lifts off.
    With ``action_smoothing = s`` the correction applied is ``s * previous + (1 - s) * action`` (and that is
    what ``previous_action`` and the residual penalty see).
    With ``kick_leg_only``, ``n = 5``: the
    kicking leg's ``HipRoll, HipPitch, KneePitch, AnklePitch, AnkleRoll`` (:attr:`residual_joints` names
    them for the episode), the roll corrections mirrored for the right leg (+1 rolls either leg outward).

    ## Observation Space

    ``Box(-inf, inf, (84 + 2 n,), float32)`` (106 by default): what a real
    NAO senses plus the task;
    :attr:`observation_structure` maps each name to its slice (``n`` = number of residual joints):

    | slice | name | unit |
    |---|---|---|
    | 0:24 | ``joint_pos``: joint angles (``JOINT_NAMES`` order) | rad |
    | 24:48 | ``joint_vel``: joint rates | rad/s |
    | 48:51 | ``gravity``: gravity direction in the IMU (torso) frame, unit vector | - |
    | 51:54 | ``gyro``: IMU angular velocity | rad/s |
    | 54:57 | ``left_foot``: left sole normal force / (m g), CoP x, y in the sole frame (0 unloaded) | -, m, m |
    | 57:60 | ``right_foot``: the same for the right sole | -, m, m |
    | 60:68 | ``phase``: one-hot of ``shift, lift, swing, impact, return, land, shift_back, hold`` | - |
    | 68:69 | ``time``: time since the kick started | s |
    | 69:70 | ``time_to_impact``: planned impact time minus the time (negative after it) | s |
    | 70:73 | ``target_velocity``: requested kick (ball) velocity (kick frame) | m/s |
    | 73:76 | ``ball``: perceived ball centre relative to the kicking sole (kick frame) | m |
    | 76:76+n | ``baseline_command``: baseline targets of the residual joints minus their angles (mirrored
      like the action with ``kick_leg_only``) | rad |
    | 76+n:78+n | ``kick_foot``: one-hot (left, right) | - |
    | 78+n:84+n | ``foot_error``: kick sole position and velocity minus the plan's at this tick (kick frame; 0
      after the plan) | m, m/s |
    | 84+n:84+2n | ``previous_action``: the last action (clipped, smoothed; 0 after reset) | - |

    With ``privileged_observation`` a block ``privileged`` (``6 + 2 n`` entries) follows: the episode's
    mismatch (latency [s], ball offset x, y [m], floor and foot friction factors, robot mass factor, then the
    servo strength and stiffness factors of the residual joints; 0 offsets and factors 1 when nominal). No
    robot senses these: they are for a training critic only (the actor of
    :class:`policies.residual.PrivilegedCriticPolicy` never sees them).

    The kick frame has its origin on the floor between the soles at the start, x forward, y left. With
    randomisation the joint angles, rates, gyro and gravity direction carry Gaussian noise, and the
    perceived ball is where the controller believes it is (the physical ball is displaced). ``foot_error``
    is what the joint encoders tell through the kinematics (the support sole stands flat on the floor); it
    shows the lag that latency and weak or soft servos build up before the impact.

    ## Rewards

    ``reward = sum of scale x term`` over the :class:`RewardScales` terms (``direction``, ``speed``,
    ``tracking``, ``balance``, ``fall``, ``residual``; defined in :mod:`nao_kick_env.rewards`), each scaled
    term in ``info["reward_<term>"]``.

    ## Starting State

    The ``stand`` keyframe, settled for ``runner.settle_time`` (0.2 s) under the controller; then a kick is
    sampled (foot, direction in +-45 deg, speed 0.3-1.0 m/s, a natural ball position for them, see
    :class:`TaskConfig`) and planned from the measured state. Infeasible draws are resampled (bounded by
    ``task.max_retries``; ``info["sample_retries"]``; with ``max_retries=0`` the reset raises the planner's
    ``InfeasibleRequest``). With ``randomize``, a model mismatch is drawn first
    (link masses and CoMs, friction, servo strength and stiffness, latency, sensor noise, ball position;
    :mod:`nao_kick_env.mismatch`), and a push if ``push.probability`` > 0.

    ## Episode End

    - Terminated: the kick is over and the robot stands again (plan + ``runner.hold_time``), or the robot
      fell (torso low or tilted, or a non-foot floor contact; ``info["fell"]``). When the controller fails
      ``runner.max_consecutive_failures`` times in a row the kick is aborted (``info["aborted"]``): the last
      good targets are held, the action is ignored, and the episode runs on to its normal end, so that a
      fall after the abort still counts (and giving up never escapes the fall penalty).
    - Truncated: ``max_steps`` control ticks.

    The last step's info carries the kick metrics (``info["metrics"]``: the fields of
    :meth:`~nao_kick_env.runner.KickSimulation.result`); with ``metrics_every_step`` every step's does.

    ## Arguments

    ``gymnasium.make("NaoKick-v0", config=EnvConfig(...), render_mode="rgb_array")``; ``config`` is an
    :class:`~nao_kick_env.config.EnvConfig` (residual bound, truncation, randomisation, pushes,
    task ranges, reward scales, runner); ``randomize=True`` is a shortcut for ``EnvConfig(randomize=True)``.
    ``render_mode``: ``"rgb_array"`` (headless, (480, 640, 3) uint8, camera ``side``) or ``"human"``
    (MuJoCo's passive viewer; needs a display).

    Args:
        config: Environment configuration.
        render_mode: ``None``, ``"rgb_array"`` or ``"human"``.
        randomize: Override of ``config.randomize`` (``None``: keep).
        camera: Camera of the scene used for rendering (``"side"`` or ``"front"``).

    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 100}

    def __init__(
        self,
        config: EnvConfig | None = None,
        render_mode: str | None = None,
        randomize: bool | None = None,
        camera: str = "side",
    ) -> None:
        config = config or EnvConfig()
        if not isinstance(config, EnvConfig):
            raise TypeError(f"config: expected EnvConfig, got {type(config).__name__}")
        if randomize is not None:
            config = replace(config, randomize=randomize)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: unknown {render_mode!r}, expected one of {self.metadata['render_modes']}")
        if camera not in ("side", "front"):
            raise ValueError(f"camera: unknown {camera!r}, expected 'side' or 'front'")
        self.config = config
        self.render_mode = render_mode
        self.camera = camera
        self.sim = sim = KickSimulation(config.runner)
        self._names = list(sim.robot.joint_names)
        self._act_names = [sim.model.actuator(i).name for i in range(sim.model.nu)]
        self._select_residual_joints("left" if config.kick_leg_only else None)
        self._coupled = (self._names.index(COUPLED_JOINTS[0]), self._names.index(COUPLED_JOINTS[1]))
        self._q_limits = (sim.robot.q_lower.copy(), sim.robot.q_upper.copy())
        self.nominal = mm.NominalModel(sim.model)
        n = len(self.residual_joints)
        self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self._observer = Observer(sim, n, config.privileged_observation)
        self.observation_structure: dict[str, slice] = self._observer.structure
        self.observation_space = spaces.Box(-np.inf, np.inf, (self._observer.size,), np.float32)
        self._view = SceneView(sim.model, sim.data, camera)
        self._baseline = np.zeros(len(self._names))
        self._prev_action = np.zeros(n)
        self.mismatch: mm.Mismatch | None = None
        self._privileged = privileged_block(None, 1.0, self._res_act)
        self._steps = 0
        self._ended = False
        self._ball_rewarded = False

    # ------------------------------------------------------------------ reset
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Start a new kick episode.

        Args:
            seed: Seed of ``np_random`` (the only source of randomness).
            options: Optional ``{"request": KickRequest}`` to kick a given request instead of a sampled one
                (randomisation still applies; no resampling).

        Returns:
            ``(observation, info)``; info has ``request`` (ball, velocity, foot), ``sample_retries`` and, with
            randomisation, ``randomization`` (the draw's latency, ball offset, friction factors).

        Raises:
            ValueError: Unknown option keys or an infeasible given request.

        """
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"request"}
        if unknown:
            raise ValueError(f"options: unknown keys {sorted(unknown)}, expected 'request'")
        cfg, sim, rng = self.config, self.sim, self.np_random
        info: dict[str, Any] = {}
        # (no draw for p = 1: the random stream of NaoKickRandomized-v0 stays as it always was)
        on = cfg.randomize and (cfg.randomize_probability >= 1.0 or rng.uniform() < cfg.randomize_probability)
        n_bodies, nu, timestep = len(self.nominal.robot_bodies), sim.model.nu, sim.model.opt.timestep
        self.mismatch = mm.draw(rng, cfg.randomization, n_bodies, nu, timestep) if on else None
        mm.apply(sim, self.nominal, self.mismatch)
        if self.mismatch is not None:
            info["randomization"] = {
                "latency_s": self.mismatch.latency_s,
                "ball_offset_m": self.mismatch.ball_offset.tolist(),
                "friction_scale": list(self.mismatch.friction_scale),
            }
        given = options.get("request")
        retries = 0
        while True:
            request = given if given is not None else sample_request(rng, cfg.task, cfg.runner.planner)
            try:
                sim.reset(request)
                break
            except InfeasibleRequest as exc:
                if given is not None:
                    raise ValueError(f"options['request']: infeasible: {exc}") from exc
                if cfg.task.max_retries == 0:
                    raise  # a refusal to count (the benchmark), not to draw again
                if retries >= cfg.task.max_retries:
                    raise RuntimeError(
                        f"task sampler: no feasible request after {retries + 1} draws (last: {exc})"
                    ) from exc
                retries += 1
        self.request = request
        # Drawn after the request: with pushes, the same requests and mismatch as without (no push, no draw).
        push = mm.draw_push(rng, cfg.push)
        mm.set_push(sim, push)
        if push is not None:
            info["push"] = {"start_s": push.start, "duration_s": push.duration, "force_n": push.force.tolist()}
        if cfg.kick_leg_only:
            self._select_residual_joints(sim.plan.kick_foot)
        mass = 1.0 if self.mismatch is None else mm.robot_mass_ratio(sim, self.nominal)
        self._privileged = privileged_block(self.mismatch, mass, self._res_act)
        self._steps = 0
        self._ended = False
        self._ball_rewarded = False
        self._prev_action = np.zeros(self.action_space.shape[0])
        self._baseline = sim.baseline()
        info.update(
            request={"ball": np.asarray(request.ball).tolist(), "velocity": np.asarray(request.velocity).tolist(),
                     "foot": sim.plan.kick_foot},
            sample_retries=retries,
        )  # fmt: skip
        info.update(self._step_info())
        if self.render_mode == "human":
            self.render()
        return self._observation(), info

    # ------------------------------------------------------------------ step
    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Apply one residual correction and advance one 10 ms control tick.

        Args:
            action: Normalised corrections ``(n,)`` in [-1, 1] (clipped).

        Returns:
            ``(observation, reward, terminated, truncated, info)``.

        Raises:
            ValueError: ``action`` has the wrong shape or is not finite.
            RuntimeError: ``step`` after the episode ended without ``reset``.

        """
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"action: must be numeric with shape {self.action_space.shape}, got {action!r}") from exc
        if a.shape != self.action_space.shape:
            raise ValueError(f"action: expected shape {self.action_space.shape}, got {a.shape}")
        if not np.isfinite(a).all():
            raise ValueError(f"action: must be finite (no NaN/inf), got {a.tolist()}")
        sim = self.sim
        if sim.plan is None:
            raise RuntimeError("step before reset")
        if self._ended:
            raise RuntimeError("step after the episode ended (terminated or truncated): call reset first")
        a = np.minimum(np.maximum(a, -1.0), 1.0)
        if not self.residual_active:
            a = np.zeros_like(a)
        elif self.config.action_smoothing:
            a = self.config.action_smoothing * self._prev_action + (1.0 - self.config.action_smoothing) * a
        correction = self.config.residual_bound * self._res_sign * a
        sim.apply(corrected_targets(self._baseline, self._res_idx, correction, self._coupled, self._q_limits))
        self._steps += 1
        self._prev_action = a

        terms = self._tick_terms(a)
        finished = sim.done
        if not finished:
            self._baseline = sim.baseline()  # the next tick's command (part of the observation)
        terminated = bool(finished)
        truncated = bool(not terminated and self._steps >= self.config.max_steps)
        if (terminated or truncated) and not self._ball_rewarded:
            terms["direction"], terms["speed"] = self._ball_terms()
        self._ended = terminated or truncated
        info = self._step_info()
        reward, scaled = scale(terms, self.config.rewards)
        info.update(scaled)
        if self.config.metrics_every_step or terminated or truncated:
            info["metrics"] = sim.result()
        if self.render_mode == "human":
            self.render()
        return self._observation(), float(reward), terminated, truncated, info

    def _step_info(self) -> dict[str, Any]:
        sim = self.sim
        return {
            "phase": phase_name(sim),
            "phase_tick": int(sim.phase_tick),
            "fell": bool(sim.fell),
            "aborted": bool(sim.engine.aborted),
            "qp_failures": int(sim.engine.qp_failures),
            "ball_touched": bool(sim.metrics.ball_touched),
        }

    # ------------------------------------------------------------------ reward
    def _ball_terms(self) -> tuple[float, float]:
        """Unscaled ``(direction, speed)`` terms from the ball's velocity as it left the foot."""
        self._ball_rewarded = True
        return ball_terms(self.sim.metrics.outcome(self.sim, at_exit=True))

    def _tick_terms(self, a: np.ndarray) -> dict[str, float]:
        """Unscaled reward terms of the tick just simulated (state after the action)."""
        sim = self.sim
        k = sim.phase_tick
        tracking = None
        if sim.support_at(k) != "double" and k < sim.plan_length:
            tracking = math.dist(sim.sole_position(sim.plan.kick_foot), sim.to_world(sim.plan.position[k]))
        _, cop, margin = sim.support_cop()  # shared with the metrics (same state and support)
        terms = tick_terms(tracking, None if cop is None else margin, sim.fell, a)
        if not self._ball_rewarded and sim.metrics.ball_out_velocity is not None:
            terms["direction"], terms["speed"] = self._ball_terms()
        return terms

    @property
    def residual_active(self) -> bool:
        """Whether the next :meth:`step`'s action reaches the servos (otherwise it is taken as 0)."""
        sim, cfg = self.sim, self.config
        if sim.engine.aborted:
            return False  # the kick was given up: the held stance is not corrected either
        if cfg.residual_from_lift_off and sim.phase_tick < sim.plan.lift_index:
            return False  # double support: the kick foot still carries weight the balance QP shares out
        stop = cfg.residual_stop_after_impact_s
        # After the stop the strike is over: the return and the landing are the controller's alone.
        return stop is None or (sim.phase_tick - sim.plan.impact_index) * sim.dt <= stop

    def _select_residual_joints(self, kick_foot: str | None) -> None:
        """Set the corrected joints (all legs, or the kicking leg's), their indices and mirror signs."""
        self.residual_joints = residual_joint_names(kick_foot)
        self._res_idx = np.array([self._names.index(n) for n in self.residual_joints])
        self._res_act = np.array([self._act_names.index(n) for n in self.residual_joints])  # by name
        self._res_sign = mirror_signs(kick_foot, len(self.residual_joints))

    # ------------------------------------------------------------------ observation
    def _observation(self) -> np.ndarray:
        return self._observer(
            self.sim, baseline=self._baseline, residual_index=self._res_idx, residual_sign=self._res_sign,
            previous_action=self._prev_action, noise=None if self.mismatch is None else self.mismatch.noise,
            rng=self.np_random, privileged=self._privileged,
        )  # fmt: skip

    # ------------------------------------------------------------------ render
    def render(self) -> np.ndarray | None:
        """Render the scene.

        Returns:
            ``(480, 640, 3)`` uint8 for ``"rgb_array"``; ``None`` for ``"human"`` (and without a mode).

        Raises:
            RuntimeError: ``"human"`` without a display (``DISPLAY``/``WAYLAND_DISPLAY`` unset).

        """
        if self.render_mode == "rgb_array":
            return self._view.rgb()
        if self.render_mode == "human":
            self._view.show()
        return None

    def close(self) -> None:
        """Free the renderer and the viewer."""
        self._view.close()


__all__ = ["KICK_LEG_JOINTS", "PHASES", "REWARD_TERMS", "TIMING_METRICS", "NaoKickEnv", "residual_joint_names"]
