"""Configuration of the simulated kick and the Gymnasium environment: runner, task, rewards, mismatch, pushes.

All configuration objects are frozen dataclasses validated in ``__post_init__``; an invalid value raises
``ValueError`` (or ``TypeError`` for a wrong type) whose message starts with the field's name.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

from nao_kick import validate as check
from nao_kick.controller import ControllerConfig
from nao_kick.planner import PlannerConfig
from nao_kick.validate import config_from_dict

#: Feet the task sampler may ask for ("both": left or right with probability 1/2 each; "auto": the planner's
#: choice, :func:`nao_kick.planner.plan_kick`).
FOOT_OPTIONS = ("left", "right", "both", "auto")
#: Where the sampler puts the ball: uniformly over the workspace, or at a natural place for the foot.
PLACEMENTS = ("workspace", "natural")


@dataclass(frozen=True)
class TaskConfig:
    """Ranges of the sampled kick task (kick frame: origin between the soles, x forward, y left).

    ``placement="workspace"`` (the default) draws the request uniformly over the workspace the kick must
    cover: the ball centre ``x ~ U(ball_x)``, ``y ~ U(ball_y)``, the direction ``~ U(direction_deg)``, the ball
    speed ``~ U(speed)``, the foot as ``foot`` says (default ``"auto"``: the planner's choice).

    ``placement="natural"`` draws the foot, the kick direction and the speed, then puts the ball at a natural
    position for that foot and direction: ``x ~ U(ball_x)`` and ``y`` = the foot's sole ``y`` plus a
    lateral offset that grows linearly with the angle (``inward_offset`` at ``+max`` inward angle, where the
    ball must sit inside the foot so the toe meets it on its centre line; ``outward_offset`` at the maximum
    outward angle), plus ``U(ball_y_jitter)``.  Outward kicks are slower: the speed's upper bound falls
    linearly from ``speed[1]`` at 0 deg to ``outward_speed_at_max`` at ``direction_deg`` outward.

    A request the planner refuses is drawn again, up to ``max_retries`` times; with ``max_retries=0`` the
    environment's reset raises the planner's :class:`~nao_kick.planner.InfeasibleRequest` (the benchmark
    counts it as a refusal).

    Attributes:
        placement: ``"workspace"`` or ``"natural"`` (:data:`PLACEMENTS`).
        foot: ``"left"``, ``"right"``, ``"both"`` (each with probability 1/2) or ``"auto"`` (workspace only).
        direction_deg: Range of the kick direction from +x [deg] (+ = to the left), within +-90.
        speed: Range of the requested ball speed as it leaves the foot [m/s].
        ball_x: Range of the ball centre's x [m].
        ball_y: Range of the ball centre's y [m] (workspace placement).
        inward_offset: Lateral ball offset from the sole point towards the other foot at a 45 deg inward
            kick [m] (scaled linearly with the angle / 45 deg).
        outward_offset: Lateral ball offset away from the other foot at a 45 deg outward kick [m].
        ball_y_jitter: Extra lateral ball offset range [m].
        outward_speed_at_max: Speed cap at a 45 deg outward kick [m/s] (natural placement).
        max_retries: Draws again after a refused request (0: the refusal is raised).

    """

    placement: str = "workspace"
    foot: str = "auto"
    direction_deg: tuple[float, float] = (-90.0, 90.0)
    speed: tuple[float, float] = (0.3, 1.0)
    ball_x: tuple[float, float] = (0.17, 0.26)
    ball_y: tuple[float, float] = (-0.10, 0.10)
    inward_offset: float = 0.035
    outward_offset: float = 0.065
    ball_y_jitter: tuple[float, float] = (-0.005, 0.005)
    outward_speed_at_max: float = 0.55
    max_retries: int = 100

    def __post_init__(self) -> None:
        check.choice("TaskConfig", "placement", self.placement, PLACEMENTS)
        check.choice("TaskConfig", "foot", self.foot, FOOT_OPTIONS)
        if self.placement == "natural" and self.foot == "auto":
            raise ValueError("TaskConfig.foot: 'auto' needs placement 'workspace' (a natural place is a foot's)")
        check.interval("TaskConfig", "direction_deg", self.direction_deg, -90.0, 90.0)
        check.interval("TaskConfig", "speed", self.speed, 0.0, 2.0)
        if self.speed[0] <= 0:
            raise ValueError(f"TaskConfig.speed: low {self.speed[0]} must be > 0")
        check.interval("TaskConfig", "ball_x", self.ball_x, 0.0, 0.5)
        check.interval("TaskConfig", "ball_y", self.ball_y, -0.5, 0.5)
        check.interval("TaskConfig", "ball_y_jitter", self.ball_y_jitter, -0.05, 0.05)
        for name in ("inward_offset", "outward_offset", "outward_speed_at_max"):
            check.number("TaskConfig", name, getattr(self, name), lo=0.0)
        check.integer("TaskConfig", "max_retries", self.max_retries, lo=0)


@dataclass(frozen=True)
class RewardScales:
    """Scales of the named reward terms (reward = sum of term x scale; each term is in ``info``).

    The defaults weigh the kick's outcome (ball speed and direction) above following the plan: the planner's
    impact model (a gain calibrated per direction and speed) is right on average only, and a mismatched robot lags
    the plan, so closing the speed gap *requires* leaving the plan near impact; a residual that does so must
    gain return, not lose it to the tracking term (``tests/test_env.py::test_reward_prefers_outcome``).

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
        for name in (f.name for f in fields(self)):
            check.number("RewardScales", name, getattr(self, name), lo=0.0)


@dataclass(frozen=True)
class RandomizationConfig:
    """Model mismatch drawn per episode (the controller keeps its nominal Pinocchio model).

    A relative error ``x`` draws a factor uniformly from ``[1 - x, 1 + x]``, an offset ``x`` from ``[-x, x]``, a
    range ``(lo, hi)`` uniformly from it. Servo quantities are drawn per motor. The nominal values, their
    sources and why each range is as wide as it is are in docs/how-it-works.md (*Servos*).

    Attributes:
        mass: Relative link mass error (inertia scaled alike).
        com: Link CoM offset per axis [m].
        friction: Relative sliding friction error of the floor and of the feet (each drawn).
        stall_torque: Relative stall torque error per motor (datasheet tolerance +-8 %).
        no_load_speed: Relative no-load speed error per motor (datasheet tolerance +-10 %).
        gear_efficiency: Range of the gear efficiency per motor (nominal: the robot file's).
        servo_gains: Relative error of the motor board's position-loop gains ``kp`` and ``kd`` per motor.
        rotor_inertia: Range of the factor on the reflected rotor inertia (``armature``) per motor.
        joint_friction: Range of the factor on the joint's dry friction (``frictionloss``) per motor.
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
    stall_torque: float = 0.08
    no_load_speed: float = 0.10
    gear_efficiency: tuple[float, float] = (0.35, 0.65)
    servo_gains: float = 0.30
    rotor_inertia: tuple[float, float] = (0.5, 2.0)
    joint_friction: tuple[float, float] = (0.0, 3.0)
    latency: tuple[float, float] = (0.0, 0.020)
    joint_angle_noise: float = 0.002
    joint_velocity_noise: float = 0.05
    gyro_noise: float = 0.01
    imu_noise: float = 0.005
    ball_position: float = 0.01

    def __post_init__(self) -> None:
        owner = "RandomizationConfig"
        ranges = {"gear_efficiency": (0.05, 1.0), "rotor_inertia": (0.0, 10.0), "joint_friction": (0.0, 10.0),
                  "latency": (0.0, 0.1)}  # fmt: skip
        relative = ("mass", "friction", "stall_torque", "no_load_speed", "servo_gains")
        for name in (f.name for f in fields(self) if f.name not in ranges):
            check.number(owner, name, getattr(self, name), lo=0.0, hi=1.0, hi_open=name in relative)
        for name, (lo, hi) in ranges.items():
            check.interval(owner, name, getattr(self, name), lo, hi)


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
        check.number("PushConfig", "probability", self.probability, lo=0.0, hi=1.0)
        check.number("PushConfig", "duration", self.duration, lo=0.0)
        check.interval("PushConfig", "force", self.force, 0.0)
        check.interval("PushConfig", "start", self.start, 0.0)


@dataclass(frozen=True)
class RunnerConfig:
    """Configuration of a simulated kick.

    Attributes:
        controller: Whole-body controller configuration.
        planner: Planner configuration.
        settle_time: Standing under the controller before the kick starts [s].
        hold_time: Standing after the plan has ended [s].
        fall_height: A torso below this height [m] counts as a fall.
        fall_tilt_deg: A torso tilted more than this [deg] counts as a fall.
        max_consecutive_failures: Consecutive QP failures after which the kick is aborted (the servos
            then hold the last good targets: the safe stance).
        impact_substeps: MuJoCo steps per timestep while the ball is near the robot's feet or shins
            (1 = off). The ball's contact (``solref`` time constant 5 ms) lasts about three 2 ms timesteps,
            so at the scene's timestep the ball's exit speed depends on where in a timestep the contact
            begins. Subdividing the timesteps around the contact removes that dependence at a cost only
            while the ball is close (``python -m studies.impact_resolution``; figures in docs/results.md).
        impact_margin: Distance between the ball and the nearest foot or shin geom below which a timestep is
            subdivided [m]. Geom positions lag one timestep behind the state, so it must cover two
            timesteps of the fastest approach (2.5 m/s x 4 ms = 1 cm).

    """

    controller: ControllerConfig = field(default_factory=ControllerConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    settle_time: float = 0.2
    hold_time: float = 0.5
    fall_height: float = 0.2
    fall_tilt_deg: float = 45.0
    max_consecutive_failures: int = 3
    impact_substeps: int = 8
    impact_margin: float = 0.01

    def __post_init__(self) -> None:
        owner = "RunnerConfig"
        check.instance(owner, "controller", self.controller, ControllerConfig)
        check.instance(owner, "planner", self.planner, PlannerConfig)
        check.integer(owner, "impact_substeps", self.impact_substeps, lo=1)
        for name in ("settle_time", "hold_time", "fall_height", "fall_tilt_deg", "impact_margin"):
            check.number(owner, name, getattr(self, name), lo=0.0)
        check.integer(owner, "max_consecutive_failures", self.max_consecutive_failures, lo=1)
        if abs(self.controller.dt - self.planner.dt) > 1e-12:
            raise ValueError(f"RunnerConfig.controller: dt {self.controller.dt} != planner.dt {self.planner.dt}")


@dataclass(frozen=True)
class EnvConfig:
    """Configuration of :class:`nao_kick_env.env.NaoKickEnv`.

    Attributes:
        residual_bound: Residual joint correction at action +-1 [rad].
        kick_leg_only: Correct only the kicking leg's five joints (hip roll and pitch, knee, ankle pitch and
            roll; :data:`~nao_kick_env.env.KICK_LEG_JOINTS`), mirrored for the right leg so that an action
            means the same motion for either foot. The support leg and the shared hip yaw-pitch motor stay
            with the controller's balance loop.
        residual_stop_after_impact_s: Ignore the action (take it as 0) from this long after the planned
            impact on [s]: the return and the landing are then the controller's alone (``None``: correct
            the whole episode). Corrections after the strike cannot change the kick, only the balance.
        residual_from_lift_off: Ignore the action (take it as 0) before the kick foot lifts off: during the
            weight shift in double support the kick leg still carries load that the balance QP distributes,
            and a correction there moves the support forces, not the kick.
        action_smoothing: Low-pass filter of the residual: the correction applied at a tick is
            ``s * previous + (1 - s) * action`` (0: none). Under actuation latency a policy that reacts tick
            by tick can feed a servo oscillation of a few ticks' period; with ``s = 0.5`` a 3-tick period
            passes at 0.38 of its amplitude. Outside the residual window the filter is reset (the correction
            is exactly 0).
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
    kick_leg_only: bool = False
    residual_stop_after_impact_s: float | None = None
    residual_from_lift_off: bool = False
    action_smoothing: float = 0.0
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
        owner = "EnvConfig"
        check.number(owner, "residual_bound", self.residual_bound, lo=0.0)
        if self.residual_stop_after_impact_s is not None:
            check.number(owner, "residual_stop_after_impact_s", self.residual_stop_after_impact_s)
        check.number(owner, "randomize_probability", self.randomize_probability, lo=0.0, hi=1.0)
        check.integer(owner, "max_steps", self.max_steps, lo=1)
        check.number(owner, "action_smoothing", self.action_smoothing, lo=0.0, hi=1.0, hi_open=True)
        for name in ("kick_leg_only", "residual_from_lift_off", "randomize", "metrics_every_step",
                     "privileged_observation"):  # fmt: skip
            check.flag(owner, name, getattr(self, name))
        types = {
            "task": TaskConfig, "rewards": RewardScales, "randomization": RandomizationConfig,
            "push": PushConfig, "runner": RunnerConfig,
        }  # fmt: skip
        for name, cls in types.items():
            check.instance(owner, name, getattr(self, name), cls)
