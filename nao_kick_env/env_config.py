"""Configuration of the Gymnasium kick environment: task sampling, rewards, model mismatch, pushes.

All configuration objects are frozen dataclasses validated in ``__post_init__``; an invalid value raises
``ValueError`` (or ``TypeError`` for a wrong type) whose message starts with the field's name.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, fields
from typing import Any

from nao_kick_env.runner import RunnerConfig

#: Feet the task sampler may choose.
FOOT_OPTIONS = ("left", "right", "both")


def _range(owner: str, name: str, value: tuple[float, float], lo: float = -math.inf, hi: float = math.inf) -> None:
    """Validate a closed range ``(low, high)`` with ``lo <= low <= high <= hi`` (an empty range is an error)."""
    label = f"{owner}.{name}"
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{label}: must be a pair (low, high) of numbers, got {value!r}") from exc
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"{label}: must be finite, got {value!r}")
    if a > b:
        raise ValueError(f"{label}: empty range, low {a} > high {b}")
    if a < lo or b > hi:
        raise ValueError(f"{label}: {value!r} must lie within [{lo}, {hi}]")


def config_from_dict(cls: type, data: dict[str, Any]) -> Any:
    """Rebuild a (nested) frozen config dataclass from ``dataclasses.asdict`` output (e.g. a run's ``config.json``).

    Nested configs are recognised by their ``default_factory`` being a dataclass; JSON lists become tuples.
    Every ``__post_init__`` validation runs again.

    Args:
        cls: The dataclass to build.
        data: Its fields by name (missing fields keep their defaults).

    Raises:
        ValueError: A key that is not a field of ``cls`` (named).

    """
    known = {f.name: f for f in fields(cls)}
    unknown = set(data) - set(known)
    if unknown:
        raise ValueError(f"{cls.__name__}: unknown keys {sorted(unknown)}")
    kwargs = {}
    for name, value in data.items():
        factory = known[name].default_factory
        if dataclasses.is_dataclass(factory) and isinstance(value, dict):
            kwargs[name] = config_from_dict(factory, value)
        elif isinstance(value, list):
            kwargs[name] = tuple(tuple(v) if isinstance(v, list) else v for v in value)
        else:
            kwargs[name] = value
    return cls(**kwargs)


def _nonneg(owner: str, obj: object, names: tuple[str, ...]) -> None:
    for name in names:
        v = getattr(obj, name)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
            raise ValueError(f"{owner}.{name}: {v!r} must be a finite number >= 0")


@dataclass(frozen=True)
class TaskConfig:
    """Ranges of the sampled kick task (kick frame: origin between the soles, x forward, y left).

    The sampler draws the foot, the kick direction and the speed, then puts the ball at a natural
    position for that foot and direction: ``x ~ U(ball_x)`` and ``y`` = the foot's sole ``y`` plus a
    lateral offset that grows linearly with the angle (``inward_offset`` at ``+max`` inward angle, where the
    ball must sit inside the foot so the toe meets it on its centre line; ``outward_offset`` at the maximum
    outward angle), plus ``U(ball_y_jitter)``.  Outward kicks are slower: the speed's upper bound falls
    linearly from ``speed[1]`` at 0 deg to ``outward_speed_at_max`` at ``direction_deg`` outward.

    Attributes:
        foot: ``"left"``, ``"right"`` or ``"both"`` (each with probability 1/2).
        direction_deg: Range of the kick direction from +x [deg] (+ = to the left).
        speed: Range of the requested foot speed at impact [m/s].
        ball_x: Range of the ball centre's x [m].
        inward_offset: Lateral ball offset from the sole point towards the other foot at a 45 deg inward
            kick [m] (scaled linearly with the angle / 45 deg).
        outward_offset: Lateral ball offset away from the other foot at a 45 deg outward kick [m].
        ball_y_jitter: Extra lateral ball offset range [m].
        outward_speed_at_max: Speed cap at a 45 deg outward kick [m/s].
        max_retries: Resampling attempts when the planner reports an infeasible request.

    """

    foot: str = "both"
    direction_deg: tuple[float, float] = (-45.0, 45.0)
    speed: tuple[float, float] = (0.3, 1.0)
    ball_x: tuple[float, float] = (0.19, 0.23)
    inward_offset: float = 0.035
    outward_offset: float = 0.065
    ball_y_jitter: tuple[float, float] = (-0.005, 0.005)
    outward_speed_at_max: float = 0.55
    max_retries: int = 20

    def __post_init__(self) -> None:
        if self.foot not in FOOT_OPTIONS:
            raise ValueError(f"TaskConfig.foot: unknown option {self.foot!r}, expected one of {FOOT_OPTIONS}")
        _range("TaskConfig", "direction_deg", self.direction_deg, -60.0, 60.0)
        _range("TaskConfig", "speed", self.speed, 0.0, 2.0)
        if self.speed[0] <= 0:
            raise ValueError(f"TaskConfig.speed: low {self.speed[0]} must be > 0")
        _range("TaskConfig", "ball_x", self.ball_x, 0.0, 0.5)
        _range("TaskConfig", "ball_y_jitter", self.ball_y_jitter, -0.05, 0.05)
        _nonneg("TaskConfig", self, ("inward_offset", "outward_offset", "outward_speed_at_max"))
        if isinstance(self.max_retries, bool) or not isinstance(self.max_retries, int) or self.max_retries < 0:
            raise ValueError(f"TaskConfig.max_retries: {self.max_retries!r} must be an int >= 0")


@dataclass(frozen=True)
class RewardScales:
    """Scales of the named reward terms (reward = sum of term x scale; each term is in ``info``).

    The defaults weigh the kick's outcome (ball speed and direction) above following the plan: the planner's
    impact model (one calibrated ``ball_speed_gain``) is right on average only, the ball leaves at about
    0.9-1.2 x the requested speed (10-90 %, nominal), and a mismatched robot lags the plan, so closing the
    speed gap *requires* leaving the plan near impact. With the first defaults (speed 1, direction 1, tracking
    0.1) a residual that cut a 0.4 m/s kick's speed error from 33 % to 8 % lost return (tracking -0.8 vs speed
    +0.25); with these it gains (``tests/test_env.py::test_reward_prefers_outcome``).

    Attributes:
        direction: Once, when the ball leaves the foot: ``-direction * min(err_deg, 90) / 10`` (a ball never
            kicked: 90 deg, charged at the episode's end).
        speed: Once, then: ``-speed * min(|v_ball - v_req| / v_req, 1)`` (never kicked: 1).
        tracking: Per tick in single support: ``-tracking * |p_sole - p_plan| / 0.01 m``.
        balance: Per tick: ``balance * clip(cop_margin / 0.02 m, -1, 1)`` (-1 when nothing carries the
            robot).
        fall: Once, on a fall: ``-fall``.
        residual: Per tick: ``-residual * mean(action^2)``.

    """

    direction: float = 2.0
    speed: float = 5.0
    tracking: float = 0.02
    balance: float = 0.02
    fall: float = 10.0
    residual: float = 0.05

    def __post_init__(self) -> None:
        _nonneg("RewardScales", self, tuple(f.name for f in fields(self)))


@dataclass(frozen=True)
class RandomizationConfig:
    """Model mismatch drawn per episode (the controller keeps its nominal Pinocchio model).

    Every factor is drawn uniformly from ``[1 - x, 1 + x]`` and offsets from ``[-x, x]``.

    Attributes:
        mass: Relative link mass error (inertia scaled alike).
        com: Link CoM offset per axis [m].
        friction: Relative sliding friction error of the floor and of the feet (each drawn).
        servo_strength: Relative torque limit (``actuator_forcerange``) error per servo.
        servo_stiffness: Relative servo stiffness ``kp`` error per servo.
        latency: Range of the actuation latency [s]; rounded to the 2 ms MuJoCo timestep.
        joint_angle_noise: Standard deviation of the measured joint angles [rad] (observation).
        joint_velocity_noise: Standard deviation of the measured joint rates [rad/s] (observation).
        gyro_noise: Standard deviation of the gyro [rad/s] (observation).
        imu_noise: Standard deviation of the measured gravity direction (unit vector components).
        ball_position: Physical ball displacement per horizontal axis from where the controller plans [m].

    """

    mass: float = 0.10
    com: float = 0.005
    friction: float = 0.20
    servo_strength: float = 0.20
    servo_stiffness: float = 0.20
    latency: tuple[float, float] = (0.0, 0.020)
    joint_angle_noise: float = 0.002
    joint_velocity_noise: float = 0.05
    gyro_noise: float = 0.01
    imu_noise: float = 0.005
    ball_position: float = 0.01

    def __post_init__(self) -> None:
        names = tuple(f.name for f in fields(self) if f.name != "latency")
        _nonneg("RandomizationConfig", self, names)
        for name in ("mass", "friction", "servo_strength", "servo_stiffness"):
            if getattr(self, name) >= 1.0:
                raise ValueError(f"RandomizationConfig.{name}: {getattr(self, name)} must be < 1")
        _range("RandomizationConfig", "latency", self.latency, 0.0, 0.1)


@dataclass(frozen=True)
class PushConfig:
    """Optional horizontal pushes on the torso during the kick (robustness evaluation).

    Attributes:
        probability: Probability of a push per episode (0 = off).
        force: Range of the push force magnitude [N] (horizontal, direction uniform).
        duration: Push duration [s].
        start: Range of the push start after the kick starts [s].

    """

    probability: float = 0.0
    force: tuple[float, float] = (5.0, 15.0)
    duration: float = 0.1
    start: tuple[float, float] = (0.2, 1.0)

    def __post_init__(self) -> None:
        _nonneg("PushConfig", self, ("probability", "duration"))
        if self.probability > 1:
            raise ValueError(f"PushConfig.probability: {self.probability} must be <= 1")
        _range("PushConfig", "force", self.force, 0.0)
        _range("PushConfig", "start", self.start, 0.0)


@dataclass(frozen=True)
class EnvConfig:
    """Configuration of :class:`nao_kick_env.env.NaoKickEnv`.

    Attributes:
        residual_bound: Residual joint correction at action +-1 [rad].
        include_arms: Also correct the 10 arm joints (default: the 11 servo-driven leg joints only).
        kick_leg_only: Correct only the kicking leg's five joints (hip roll and pitch, knee, ankle pitch and
            roll; :data:`~nao_kick_env.env.KICK_LEG_JOINTS`), mirrored for the right leg so that an action
            means the same motion for either foot. The support leg and the shared hip yaw-pitch motor stay
            with the controller's balance loop (not with ``include_arms``).
        residual_stop_after_impact_s: Ignore the action (take it as 0) from this long after the planned
            impact on [s]: the return and the landing are then the controller's alone (``None``: correct
            the whole episode). Corrections after the strike cannot change the kick, only the balance.
        residual_from_lift_off: Ignore the action (take it as 0) before the kick foot lifts off: during the
            weight shift in double support the kick leg still carries load that the balance QP distributes,
            and a correction there moves the support forces, not the kick.
        action_smoothing: Low-pass filter of the residual: the correction applied at a tick is
            ``s * previous + (1 - s) * action`` (0: none). With the servo targets on the measured state
            alone (``ControllerConfig.measured_blend`` 1) the kick leg rang under actuation latency (period
            3 ticks at 20 ms), and a policy that reacted tick by tick fed the ringing; with ``s = 0.5`` a
            3-tick period passes at 0.38 of its amplitude. Outside the residual window the filter is reset
            (the correction is exactly 0).
        command_history: Past servo commands in the observation (block ``command_history``): for each of
            the last ``command_history`` ticks, the targets then sent to the residual joints (baseline plus
            correction) minus their angles now [rad]. Under actuation latency the joints answer the commands
            of one or two ticks ago, so these blocks show how late the servos are (0: no block).
        max_steps: Truncation limit [control ticks of 10 ms].
        randomize: Draw a model mismatch per episode (see ``randomization``).
        randomize_probability: With ``randomize``, the probability that an episode gets a mismatch (the rest
            run the nominal model); 1 = every episode (``NaoKickRandomized-v0``). Training mixes to keep a
            clean learning signal: the mismatch alone makes the outcome of a kick vary more than a residual
            can change it.
        metrics_every_step: Attach the kick metrics (``sim.result()``) to every step's info, not only the
            last one.
        privileged_observation: Append the episode's model mismatch to the observation (block
            ``privileged``: latency, ball offset, friction, mass and servo factors). Only a training critic
            may read it: :class:`policies.residual.PrivilegedCriticPolicy` hides it from the actor, so the
            deployed policy uses what a robot senses while the critic's value estimate need not guess the
            mismatch (asymmetric actor-critic).
        task: Task sampling ranges.
        rewards: Reward scales.
        randomization: Model mismatch ranges (used when ``randomize``).
        push: External pushes (off by default).
        runner: Simulation / controller / planner configuration.

    """

    residual_bound: float = 0.05
    include_arms: bool = False
    kick_leg_only: bool = False
    residual_stop_after_impact_s: float | None = None
    residual_from_lift_off: bool = False
    action_smoothing: float = 0.0
    command_history: int = 0
    max_steps: int = 400
    randomize: bool = False
    randomize_probability: float = 1.0
    metrics_every_step: bool = False
    privileged_observation: bool = False
    task: TaskConfig = field(default_factory=TaskConfig)
    rewards: RewardScales = field(default_factory=RewardScales)
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)
    push: PushConfig = field(default_factory=PushConfig)
    runner: RunnerConfig = field(default_factory=RunnerConfig)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> EnvConfig:
        """The configuration ``dataclasses.asdict(config)`` was made from (see :func:`config_from_dict`)."""
        return config_from_dict(cls, data)

    def __post_init__(self) -> None:
        b = self.residual_bound
        if isinstance(b, bool) or not isinstance(b, (int, float)) or not math.isfinite(b) or b < 0:
            raise ValueError(f"EnvConfig.residual_bound: {b!r} must be a finite number >= 0")
        t = self.residual_stop_after_impact_s
        if t is not None and (isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t)):
            raise ValueError(f"EnvConfig.residual_stop_after_impact_s: {t!r} must be a finite number or None")
        p = self.randomize_probability
        if isinstance(p, bool) or not isinstance(p, (int, float)) or not 0.0 <= p <= 1.0:
            raise ValueError(f"EnvConfig.randomize_probability: {p!r} must be a number in [0, 1]")
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, int) or self.max_steps < 1:
            raise ValueError(f"EnvConfig.max_steps: {self.max_steps!r} must be an int >= 1")
        sm = self.action_smoothing
        if isinstance(sm, bool) or not isinstance(sm, (int, float)) or not 0.0 <= sm < 1.0:
            raise ValueError(f"EnvConfig.action_smoothing: {sm!r} must be a number in [0, 1)")
        h = self.command_history
        if isinstance(h, bool) or not isinstance(h, int) or not 0 <= h <= 10:
            raise ValueError(f"EnvConfig.command_history: {h!r} must be an int in [0, 10] [ticks]")
        flags = ("include_arms", "kick_leg_only", "residual_from_lift_off", "randomize", "metrics_every_step",
                 "privileged_observation")  # fmt: skip
        for name in flags:
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"EnvConfig.{name}: {getattr(self, name)!r} must be a bool")
        if self.kick_leg_only and self.include_arms:
            raise ValueError("EnvConfig.kick_leg_only: cannot be combined with include_arms")
        types = {
            "task": TaskConfig, "rewards": RewardScales, "randomization": RandomizationConfig,
            "push": PushConfig, "runner": RunnerConfig,
        }  # fmt: skip
        for name, cls in types.items():
            if not isinstance(getattr(self, name), cls):
                raise TypeError(f"EnvConfig.{name}: expected {cls.__name__}, got {type(getattr(self, name)).__name__}")
