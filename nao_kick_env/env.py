"""Gymnasium environment: residual joint corrections on top of the model-based NAO kick.

Registered as ``NaoKick-v0`` (nominal model) and ``NaoKickRandomized-v0`` (model mismatch per episode) by
``import nao_kick_env``.
"""

from __future__ import annotations

import math
import os
from typing import Any

if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless offscreen rendering (before mujoco is imported)

import gymnasium as gym  # noqa: E402
import mujoco  # noqa: E402
import numpy as np
from gymnasium import spaces

from nao_kick.planner import InfeasibleRequest, KickRequest, PlannerConfig
from nao_kick.robot import COUPLED_JOINTS, LEG_JOINTS
from nao_kick_env.config import EnvConfig, RewardScales, TaskConfig
from nao_kick_env.randomize import ModelRandomizer
from nao_kick_env.runner import SIDES, KickSimulation

#: Phase labels of the observation's one-hot (the plan's phases, then ``hold``: standing after the plan).
PHASES = ("shift", "lift", "swing", "impact", "return", "land", "shift_back", "hold")
#: Names of the reward terms (``info["reward_<term>"]``), the fields of :class:`RewardScales`.
REWARD_TERMS = ("direction", "speed", "tracking", "balance", "fall", "residual")
#: Kick metrics that are wall-clock timings (not reproducible between runs).
TIMING_METRICS = ("qp_time_ms", "wall_time_s", "plan_solve_time_ms")

_G = 9.81


#: Joints of the kicking leg corrected with ``kick_leg_only`` (prefixed ``L``/``R``), and the mirror sign of
#: each for the right leg: roll joints flip, so that +1 means the same motion (outward roll) for either foot.
KICK_LEG_JOINTS = ("HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")
_KICK_LEG_MIRROR = (-1.0, 1.0, 1.0, 1.0, -1.0)


def residual_joint_names(kick_foot: str | None = None) -> tuple[str, ...]:
    """The joints the action corrects: the servo-driven leg joints, or the kicking leg's.

    ``RHipYawPitch`` has no servo of its own (it is coupled to ``LHipYawPitch``), so it is not part of the
    action; its target always takes the ``LHipYawPitch`` value.

    Args:
        kick_foot: ``"left"``/``"right"``: only the kicking leg's :data:`KICK_LEG_JOINTS` (``None``: both legs).

    """
    if kick_foot is not None:
        return tuple(f"{kick_foot[0].upper()}{j}" for j in KICK_LEG_JOINTS)
    return tuple(n for side in SIDES for n in LEG_JOINTS[side] if n != COUPLED_JOINTS[1])


def sample_request(rng: np.random.Generator, task: TaskConfig, planner: PlannerConfig) -> KickRequest:
    """Draw a kick request from the task ranges (foot, direction, speed, then a natural ball position).

    Args:
        rng: Random generator (the environment's ``np_random``).
        task: Sampling ranges.
        planner: Planner configuration (default sole positions, toe offset, ball radius).

    Returns:
        The request (ball form, kick frame).

    """
    foot = task.foot if task.foot != "both" else ("left", "right")[int(rng.integers(2))]
    out = 1.0 if foot == "left" else -1.0  # sign of the outward lateral direction
    theta = float(rng.uniform(*task.direction_deg))
    inward = -out * theta / 45.0  # > 0: kick towards the other foot, 1 at 45 deg
    sole_y = (planner.left_sole if foot == "left" else planner.right_sole)[1]
    y = sole_y + out * planner.toe_y_offset
    lo, hi = task.speed
    if inward >= 0:
        y -= out * task.inward_offset * inward
    else:
        y += out * task.outward_offset * (-inward)
        hi = max(lo, min(hi, hi - (hi - task.outward_speed_at_max) * (-inward)))
    speed = float(rng.uniform(lo, hi))
    x = float(rng.uniform(*task.ball_x))
    y += float(rng.uniform(*task.ball_y_jitter))
    rad = math.radians(theta)
    return KickRequest(
        ball=(x, y, planner.ball_radius),
        velocity=(speed * math.cos(rad), speed * math.sin(rad), 0.0),
        foot=foot,
    )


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

    ``Box(-1, 1, (n,), float32)`` with ``n = 11`` (or 21 with ``include_arms``): normalised residual
    joint-position corrections, scaled by ``residual_bound`` [rad] and added to the baseline targets of
    :attr:`residual_joints` (in that order): ``LHipYawPitch, LHipRoll, LHipPitch, LKneePitch, LAnklePitch,
    LAnkleRoll, RHipRoll, RHipPitch, RKneePitch, RAnklePitch, RAnkleRoll`` (then ``L/R ShoulderPitch,
    ShoulderRoll, ElbowYaw, ElbowRoll, WristYaw``). ``RHipYawPitch`` has no servo; it follows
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

    ``Box(-inf, inf, (84 + (2 + h) n,), float32)`` (106 by default; ``h = command_history``): what a real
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
    | 84+2n:84+(2+h)n | ``command_history`` (with ``command_history = h``): the targets sent to the residual
      joints 1..h ticks ago (baseline + correction) minus their angles now, newest first, mirrored like
      the action (the first tick's command before the first tick) | rad |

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

    ``reward = sum of scale x term`` over the :class:`RewardScales` terms, each in ``info["reward_<term>"]``
    (already scaled):

    - ``direction`` (once, when the ball leaves the foot): ``-direction * min(err_deg, 90) / 10``;
    - ``speed`` (once, then): ``-speed * min(|v_ball - v_req| / v_req, 1)``; a ball never kicked counts as
      90 deg and 100 % error at the episode's end;
    - ``tracking`` (per tick in single support): ``-tracking * |p_sole - p_plan| / 0.01 m``;
    - ``balance`` (per tick): ``balance * clip(CoP margin / 0.02 m, -1, 1)``: the signed distance of the
      measured CoP to the edge of the supporting soles' outline hull (-1 when nothing carries the robot);
    - ``fall`` (once): ``-fall``;
    - ``residual`` (per tick): ``-residual * mean(action^2)``.

    ## Starting State

    The ``stand`` keyframe, settled for ``runner.settle_time`` (0.2 s) under the controller; then a kick is
    sampled (foot, direction in +-45 deg, speed 0.3-1.0 m/s, a natural ball position for them, see
    :class:`TaskConfig`) and planned from the measured state. Infeasible draws are resampled (bounded by
    ``task.max_retries``; ``info["sample_retries"]``). With ``randomize``, a model mismatch is drawn first
    (link masses and CoMs, friction, servo strength and stiffness, latency, sensor noise, ball position).

    ## Episode End

    - Terminated: the kick is over and the robot stands again (plan + ``runner.hold_time``), or the robot
      fell (torso low or tilted, or a non-foot floor contact; ``info["fell"]``). When the controller fails
      ``runner.max_consecutive_failures`` times in a row the kick is aborted (``info["aborted"]``): the last
      good targets are held, the action is ignored, and the episode runs on to its normal end, so that a
      fall after the abort still counts (and giving up never escapes the fall penalty).
    - Truncated: ``max_steps`` control ticks.

    The last step's info carries the kick metrics (``info["metrics"]``: the fields of
    :meth:`KickSimulation.result`); with ``metrics_every_step`` every step's does.

    ## Arguments

    ``gymnasium.make("NaoKick-v0", config=EnvConfig(...), render_mode="rgb_array")``; ``config`` is an
    :class:`~nao_kick_env.config.EnvConfig` (residual bound, arms, truncation, randomisation, pushes,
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
            from dataclasses import replace

            config = replace(config, randomize=randomize)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: unknown {render_mode!r}, expected one of {self.metadata['render_modes']}")
        if camera not in ("side", "front"):
            raise ValueError(f"camera: unknown {camera!r}, expected 'side' or 'front'")
        self.config = config
        self.render_mode = render_mode
        self.camera = camera
        self.sim = KickSimulation(config.runner)
        sim = self.sim
        self._names = list(sim.robot.joint_names)
        self._act_names = [sim.model.actuator(i).name for i in range(sim.model.nu)]
        self._select_residual_joints("left" if config.kick_leg_only else None)
        names = self._names
        self._il, self._ir = names.index(COUPLED_JOINTS[0]), names.index(COUPLED_JOINTS[1])
        self._q_lo, self._q_hi = sim.robot.q_lower.copy(), sim.robot.q_upper.copy()
        self._mg = sim.robot.total_mass * _G
        self._quat_adr = sim.model.sensor_adr[sim.model.sensor("imu_quat").id]
        self._gyro_adr = sim.model.sensor_adr[sim.model.sensor("imu_gyro").id]
        self.randomizer = ModelRandomizer(sim.model, config.randomization)
        self._nominal_mass = float(sim.model.body_mass[self.randomizer.robot_bodies].sum())
        n = len(self.residual_joints)
        self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        sizes = [
            ("joint_pos", 24), ("joint_vel", 24), ("gravity", 3), ("gyro", 3), ("left_foot", 3),
            ("right_foot", 3), ("phase", len(PHASES)), ("time", 1), ("time_to_impact", 1),
            ("target_velocity", 3), ("ball", 3),
            ("baseline_command", n), ("kick_foot", 2), ("foot_error", 6), ("previous_action", n),
        ]  # fmt: skip
        if config.privileged_observation:
            sizes.append(("privileged", 6 + 2 * n))
        self.observation_structure: dict[str, slice] = {}
        i = 0
        for name, size in sizes:
            self.observation_structure[name] = slice(i, i + size)
            i += size
        self.observation_space = spaces.Box(-np.inf, np.inf, (i,), np.float32)
        self._sole_site = sim.contacts.sole_site
        self._renderer: mujoco.Renderer | None = None
        self._viewer = None
        self._baseline = np.zeros(len(names))
        self._prev_action = np.zeros(n)
        self._ball_offset = np.zeros(3)
        self._privileged = self._nominal_privileged()
        self._noise = False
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
        mismatch = cfg.randomize and (cfg.randomize_probability >= 1.0 or rng.uniform() < cfg.randomize_probability)
        if mismatch:
            draw = self.randomizer.sample(rng, sim.model.opt.timestep)
            sim.latency_substeps = draw.latency_substeps
            self._ball_offset = draw.ball_offset
            self._noise = True
            info["randomization"] = {
                "latency_s": draw.latency_substeps * sim.model.opt.timestep,
                "ball_offset_m": draw.ball_offset.tolist(),
                "friction_scale": list(draw.friction_scale),
            }
        else:
            draw = None
            self.randomizer.restore()
            sim.latency_substeps = 0
            self._ball_offset = np.zeros(3)
            self._noise = False
        sim.push = None
        given = options.get("request")
        retries = 0
        while True:
            request = given if given is not None else sample_request(rng, cfg.task, cfg.runner.planner)
            ball_actual = None if not mismatch else np.asarray(request.ball) + self._ball_offset
            try:
                sim.reset(request, ball_actual=ball_actual)
                break
            except InfeasibleRequest as exc:
                if given is not None:
                    raise ValueError(f"options['request']: infeasible: {exc}") from exc
                if retries >= cfg.task.max_retries:
                    raise RuntimeError(
                        f"task sampler: no feasible request after {retries + 1} draws (last: {exc})"
                    ) from exc
                retries += 1
        self.request = request
        if cfg.kick_leg_only:
            self._select_residual_joints(sim.plan.kick_foot)
        if draw is None:
            self._privileged = self._nominal_privileged()
        else:
            mass = float(sim.model.body_mass[self.randomizer.robot_bodies].sum()) / self._nominal_mass
            self._privileged = np.concatenate([
                [draw.latency_substeps * sim.model.opt.timestep], draw.ball_offset[:2], draw.friction_scale, [mass],
                draw.servo_strength[self._res_act], draw.servo_stiffness[self._res_act],
            ])  # fmt: skip
        p = cfg.push
        if p.probability > 0 and rng.uniform() < p.probability:
            ang = rng.uniform(-np.pi, np.pi)
            mag = rng.uniform(*p.force)
            sim.push = (float(rng.uniform(*p.start)), p.duration, np.array([mag * np.cos(ang), mag * np.sin(ang), 0]))
            info["push"] = {"start_s": sim.push[0], "duration_s": p.duration, "force_n": sim.push[2].tolist()}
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
        if not self._residual_active():
            a = np.zeros_like(a)
        elif self.config.action_smoothing:
            a = self.config.action_smoothing * self._prev_action + (1.0 - self.config.action_smoothing) * a
        base = self._baseline
        targets = base.copy()
        targets[self._res_idx] += self.config.residual_bound * self._res_sign * a
        targets[self._ir] = targets[self._il]
        targets = np.minimum(np.maximum(targets, np.minimum(self._q_lo, base)), np.maximum(self._q_hi, base))
        sim.apply(targets)
        self._steps += 1
        self._prev_action = a

        terms = self._reward_terms(a)
        finished = sim.done
        if not finished:
            self._baseline = sim.baseline()  # the next tick's command (part of the observation)
        terminated = bool(finished)
        truncated = bool(not terminated and self._steps >= self.config.max_steps)
        if (terminated or truncated) and not self._ball_rewarded:
            terms["direction"], terms["speed"] = self._ball_terms()
        self._ended = terminated or truncated
        scales = self.config.rewards
        info = self._step_info()
        reward = 0.0
        for name in REWARD_TERMS:
            value = getattr(scales, name) * terms[name]
            info[f"reward_{name}"] = value
            reward += value
        if self.config.metrics_every_step or terminated or truncated:
            info["metrics"] = sim.result()
        if self.render_mode == "human":
            self.render()
        return self._observation(), float(reward), terminated, truncated, info

    def _step_info(self) -> dict[str, Any]:
        sim = self.sim
        return {
            "phase": self._phase_name(),
            "phase_tick": int(sim.phase_tick),
            "fell": bool(sim.fell),
            "aborted": bool(sim.aborted),
            "qp_failures": int(sim.qp_failures),
            "ball_touched": bool(sim.ball_touched),
        }

    # ------------------------------------------------------------------ reward
    def _ball_terms(self) -> tuple[float, float]:
        """Unscaled ``(direction, speed)`` terms from the ball's velocity as it left the foot."""
        self._ball_rewarded = True
        v = self.sim.ball_out_velocity
        plan = self.sim.plan
        if v is None:
            return -9.0, -1.0
        vk = self.sim._rot.T @ v
        vt = plan.kick_velocity
        err = (math.degrees(math.atan2(vk[1], vk[0]) - math.atan2(vt[1], vt[0])) + 180.0) % 360.0 - 180.0
        req = float(np.linalg.norm(vt[:2]))
        speed_err = abs(float(np.linalg.norm(vk[:2])) - req) / max(req, 1e-6)
        return -min(abs(err), 90.0) / 10.0, -min(speed_err, 1.0)

    @property
    def residual_active(self) -> bool:
        """Whether the next :meth:`step`'s action reaches the servos (otherwise it is taken as 0)."""
        return self._residual_active()

    def _residual_active(self) -> bool:
        """Whether this tick's action reaches the servos (otherwise it is taken as 0)."""
        sim, cfg = self.sim, self.config
        if sim.aborted:
            return False  # the kick was given up: the held stance is not corrected either
        if cfg.residual_from_lift_off and sim.phase_tick < sim.plan.lift_index:
            return False  # double support: the kick foot still carries weight the balance QP shares out
        stop = cfg.residual_stop_after_impact_s
        # After the stop the strike is over: the return and the landing are the controller's alone.
        return stop is None or (sim.phase_tick - sim.plan.impact_index) * sim.dt <= stop

    def _reward_terms(self, a: np.ndarray) -> dict[str, float]:
        """Unscaled reward terms of the tick just simulated (state after the action)."""
        sim = self.sim
        terms = {name: 0.0 for name in REWARD_TERMS}
        if not self._ball_rewarded and sim.ball_out_velocity is not None:
            terms["direction"], terms["speed"] = self._ball_terms()
        k = sim.phase_tick
        support = sim.support_at(k)
        if support != "double" and k < sim.plan_length:
            err = math.dist(sim.sole_position(sim.plan.kick_foot), sim.to_world(sim.plan.position[k]))
            terms["tracking"] = -err / 0.01
        _, cop, margin = sim.support_cop()  # shared with the runner's CoP metric (same state and support)
        terms["balance"] = -1.0 if cop is None else min(max(margin / 0.02, -1.0), 1.0)
        terms["fall"] = -1.0 if sim.fell else 0.0
        terms["residual"] = -float(a @ a) / a.size if a.size else 0.0
        return terms

    def _select_residual_joints(self, kick_foot: str | None) -> None:
        """Set the corrected joints (all legs, or the kicking leg's), their indices and mirror signs."""
        self.residual_joints = residual_joint_names(kick_foot)
        self._res_idx = np.array([self._names.index(n) for n in self.residual_joints])
        self._res_act = np.array([self._act_names.index(n) for n in self.residual_joints])  # by name
        sign = _KICK_LEG_MIRROR if kick_foot == "right" else (1.0,) * len(self.residual_joints)
        self._res_sign = np.array(sign)

    # ------------------------------------------------------------------ observation
    def _nominal_privileged(self) -> np.ndarray:
        """The ``privileged`` block of the nominal model: no latency, no offset, every factor 1."""
        n = len(self.residual_joints)
        return np.concatenate([np.zeros(3), np.ones(3 + 2 * n)])

    def _phase_name(self) -> str:
        k, sim = self.sim.phase_tick, self.sim
        return str(sim.plan.phase[k]) if 0 <= k < sim.plan_length else "hold"

    def _observation(self) -> np.ndarray:
        sim, d, s = self.sim, self.sim.data, self.observation_structure
        rnd = self.config.randomization
        obs = np.zeros(self.observation_space.shape, np.float64)
        q = d.qpos[sim.smap.mj_qpos]
        qd = d.qvel[sim.smap.mj_qvel]
        quat = d.sensordata[self._quat_adr : self._quat_adr + 4]
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, quat)
        gravity = -rot[6:9]  # R^T (0, 0, -1): the world's -z in the IMU frame
        gyro = d.sensordata[self._gyro_adr : self._gyro_adr + 3].copy()
        if self._noise:
            rng = self.np_random
            q = q + rng.normal(0.0, rnd.joint_angle_noise, q.shape)
            qd = qd + rng.normal(0.0, rnd.joint_velocity_noise, qd.shape)
            gravity = gravity + rng.normal(0.0, rnd.imu_noise, 3)
            gravity /= np.linalg.norm(gravity)
            gyro = gyro + rng.normal(0.0, rnd.gyro_noise, 3)
        obs[s["joint_pos"]] = q
        obs[s["joint_vel"]] = qd
        obs[s["gravity"]] = gravity
        obs[s["gyro"]] = gyro
        loads = sim.floor_loads()  # cached per state: shared with the reward and the runner's metrics
        for side in SIDES:
            fz, p = loads[side]
            if fz > 1e-6:
                site = self._sole_site[side]
                cop = d.site_xmat[site].reshape(3, 3).T @ (p - d.site_xpos[site])
                obs[s[f"{side}_foot"]] = (fz / self._mg, cop[0], cop[1])
        obs[s["phase"].start + PHASES.index(self._phase_name())] = 1.0
        obs[s["time"]] = sim.phase_tick * sim.dt
        plan = sim.plan
        obs[s["time_to_impact"]] = (plan.impact_index - sim.phase_tick) * sim.dt
        obs[s["target_velocity"]] = plan.kick_velocity
        ball_perceived = sim.to_kick(sim.ball_position()) - self._ball_offset
        obs[s["ball"]] = ball_perceived - sim.to_kick(sim.sole_position(plan.kick_foot))
        obs[s["baseline_command"]] = self._res_sign * (self._baseline[self._res_idx] - q[self._res_idx])
        obs[s["kick_foot"].start + SIDES.index(plan.kick_foot)] = 1.0
        k = sim.phase_tick
        if 0 <= k < sim.plan_length:
            foot = plan.kick_foot
            e = obs[s["foot_error"]]  # a view: written in place
            e[:3] = sim.to_kick(sim.sole_position(foot)) - plan.position[k]
            e[3:] = sim._rot.T @ sim.sole_velocity(foot) - plan.velocity[k]
        obs[s["previous_action"]] = self._prev_action
        if "privileged" in s:
            obs[s["privileged"]] = self._privileged
        return obs.astype(np.float32)

    # ------------------------------------------------------------------ render
    def render(self) -> np.ndarray | None:
        """Render the scene.

        Returns:
            ``(480, 640, 3)`` uint8 for ``"rgb_array"``; ``None`` for ``"human"`` (and without a mode).

        Raises:
            RuntimeError: ``"human"`` without a display (``DISPLAY``/``WAYLAND_DISPLAY`` unset).

        """
        if self.render_mode == "rgb_array":
            if self._renderer is None:
                self._renderer = mujoco.Renderer(self.sim.model, 480, 640)
            self._renderer.update_scene(self.sim.data, camera=self.camera)
            return self._renderer.render().copy()
        if self.render_mode == "human":
            if self._viewer is None:
                if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
                    raise RuntimeError(
                        "render_mode 'human' needs a display (DISPLAY or WAYLAND_DISPLAY is unset); "
                        "use render_mode='rgb_array' on headless machines"
                    )
                from mujoco import viewer

                self._viewer = viewer.launch_passive(self.sim.model, self.sim.data)
            self._viewer.sync()
        return None

    def close(self) -> None:
        """Free the renderer and the viewer."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None


__all__ = ["NaoKickEnv", "PHASES", "REWARD_TERMS", "TIMING_METRICS", "RewardScales", "residual_joint_names",
           "sample_request"]  # fmt: skip
