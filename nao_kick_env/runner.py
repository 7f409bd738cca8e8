"""The kick in MuJoCo: the model-based kicking engine driving the simulated NAO, ticked at 10 ms.

Stand, shift the weight, kick the ball, return, stand. :class:`KickSimulation` owns the physics only: it
steps MuJoCo (whose ``dcmotor`` actuators delay the servo targets by the actuation latency, reading them
from their history), applies pushes, subdivides the timesteps around the ball's impact, and feeds the
measured state to the MuJoCo-free :class:`~nao_kick.kick.KickEngine`; :class:`~nao_kick_env.metrics.KickMetrics`
measures the kick.

It is stepwise (``reset`` / ``baseline`` / ``apply``) so that the Gymnasium environment can add residual
corrections between the engine's targets and the servos; :func:`run_kick` runs a whole kick with the pure
model-based engine.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from nao_kick.kick import KickEngine, KickFrame
from nao_kick.planner import InfeasibleRequest, KickPlan, KickRequest
from nao_kick.robot import SCENE_PATH, SOLE_FRAMES, Robot, load_robot
from nao_kick_env.config import RunnerConfig
from nao_kick_env.measure import ContactReader
from nao_kick_env.metrics import KickMetrics
from nao_kick_env.sim import StateMap
from nao_kick_env.stepping import step_first

SIDES = ("left", "right")
#: Where the ball waits while the robot settles [m, world].
_BALL_PARKED = np.array([5.0, 3.0, 0.05])
#: Bound on how fast the ball and a foot or shin can close on each other [m/s] (the ball leaves a kick below
#: 3 m/s, a swinging or falling foot stays below 5 m/s): a ball farther than ``impact_margin`` plus one tick
#: of this at a tick's start cannot come within the margin during that tick.
MAX_CLOSING_SPEED = 10.0


class KickSimulation:
    """One simulated kick, advanced tick by tick.

    Args:
        config: Runner configuration.
        scene: Scene file (includes the one robot file).
        robot: Pinocchio robot (loaded from the robot file if not given).

    Attributes:
        engine: The model-based kicking engine.
        metrics: The kick's measurements.
        push: Push on the torso ``(start [s after kick start], duration [s], force (3,) [N, world])``, or ``None``.
        ball_offset: Where the ball really is relative to where the engine plans it ``(3,)`` [m, kick frame].
        fine_steps: MuJoCo steps taken at the subdivided timestep (impact resolution), for benchmarks.
        step_record: The step taken before the current kick (:func:`~nao_kick_env.stepping.step_first`), or
            ``None``.
        recorder: A frame recorder for videos (``None``: off); set before :meth:`reset`, it films a step
            before the kick too (never the settling).
        sent_targets: The joint targets ``(24,)`` [rad, joint name order] that :meth:`apply` sent at each tick
            of the current kick (from plan tick 0 on; the settling before it is not kept), as sent: with any
            residual correction the caller added. ``sent_targets[k]`` is tick ``k``'s, sent at ``k * dt``.
        step_targets: The targets ``(24,)`` sent at each tick of the step before the current kick (or none).

    """

    def __init__(self, config: RunnerConfig | None = None, scene: Path | str = SCENE_PATH, robot: Robot | None = None):
        self.config = config or RunnerConfig()
        self.model = mujoco.MjModel.from_xml_path(str(scene))
        self.data = mujoco.MjData(self.model)
        self.robot = robot or load_robot()
        cfg = self.config
        self.engine = KickEngine(self.robot, cfg.controller, cfg.planner, cfg.max_consecutive_failures)
        self.metrics = KickMetrics()
        self.smap = StateMap.build(self.model, self.robot)
        #: Each joint's motor no-load speed ``(24,)`` [rad/s], in ``smap.names`` order.
        self.no_load_speeds = np.array([self.robot.servo_of(n).no_load_speed for n in self.smap.names])
        self.contacts = ContactReader(self.model)
        self.dt = cfg.controller.dt
        self.set_timestep(float(self.model.opt.timestep))
        names = list(self.robot.joint_names)
        self.actuator_joint_index = np.array([names.index(self.model.actuator(i).name) for i in range(self.model.nu)])
        self._ball_jnt = self.model.joint("ball")
        self.fine_steps = 0
        self._torso = self.model.body("torso").id
        self._sole_site = {s: self.model.site(SOLE_FRAMES[s]).id for s in SIDES}
        self._key = self.model.key("stand").id
        self.recorder = None
        self.push: tuple[float, float, np.ndarray] | None = None
        self.ball_offset = np.zeros(3)
        self.step_record: dict | None = None
        self.phase_tick = 0
        self.tick = 0
        self.sent_targets: list[np.ndarray] = []
        self.step_targets: list[np.ndarray] = []
        self._start_soles: dict[str, np.ndarray] = {}
        #: Counts state changes (reset, ball placement, ticks): the key of the per-state caches below.
        self._state_version = 0
        self._loads_cache: tuple[int, dict] | None = None
        self._cop_cache: tuple[tuple[int, int], tuple[float, np.ndarray | None, float]] | None = None

    def set_timestep(self, timestep: float) -> None:
        """Simulate at ``timestep`` [s] (the scene's by default): ``dt / timestep`` MuJoCo steps per tick.

        Raises:
            ValueError: The control period is not a whole multiple of ``timestep``.

        """
        substeps = int(round(self.dt / timestep))
        if substeps < 1 or abs(substeps * timestep - self.dt) > 1e-9:
            raise ValueError(f"control period {self.dt} is not a multiple of the timestep {timestep}")
        self.model.opt.timestep = self._timestep = timestep
        self.substeps = substeps

    @property
    def latency(self) -> float:
        """Actuation latency [s]: the servos act on the targets sent this long ago (MuJoCo's actuator delay)."""
        return float(self.model.actuator_delay[0])

    @latency.setter
    def latency(self, seconds: float) -> None:
        horizon = float(self.model.actuator_history[0, 0]) * self._timestep / self.config.impact_substeps
        if not 0.0 <= seconds <= horizon:
            raise ValueError(f"latency: {seconds} s must lie in [0, {horizon}] (the actuators' target history)")
        self.model.actuator_delay[:] = seconds

    @property
    def plan(self) -> KickPlan | None:
        """The engine's current plan (kick frame)."""
        return self.engine.plan

    @property
    def frame(self) -> KickFrame:
        """The kick frame of the current kick."""
        return self.engine.frame

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Measured Pinocchio state ``(q (n_q,), v (n_v,))``."""
        return self.smap.to_pinocchio(self.data.qpos, self.data.qvel)

    def to_world(self, p_kick: np.ndarray) -> np.ndarray:
        """Kick-frame points ``(..., 3)`` to world coordinates."""
        return self.frame.to_world(p_kick)

    def to_kick(self, p_world: np.ndarray) -> np.ndarray:
        """World points ``(..., 3)`` to kick-frame coordinates."""
        return self.frame.to_kick(p_world)

    def reset(self, request: KickRequest, step_targets: np.ndarray | None = None) -> KickPlan:
        """Stand in ``stand``, settle under the engine, plan the kick from the measured state.

        Where that stance cannot make a ball kick and ``planner.step.enabled``, the support foot steps first
        (:func:`~nao_kick_env.stepping.step_first`; :attr:`step_record` says how) and the kick is planned
        from where it landed.

        Args:
            request: The kick request in the kick frame; its start soles and CoM are replaced by the
                measured ones. The ball is put at the plan's ball plus :attr:`ball_offset`.
            step_targets: Joint targets ``(T, 24)`` [rad] sent during the step instead of the engine's (an
                open-loop replay, :func:`~nao_kick_env.motion.replay`).

        Returns:
            The plan (kick frame).

        Raises:
            PlannerError: The request is infeasible or invalid (nothing is simulated then).

        """
        m, d = self.model, self.data
        mujoco.mj_resetDataKeyframe(m, d, self._key)
        for a in range(m.nu):  # before the reset the servos held the keyframe's targets
            n = int(m.actuator_history[a, 0])
            mujoco.mj_initCtrlHistory(m, d, a, None, np.full((n, 1), d.ctrl[a]))
        mujoco.mj_forward(m, d)
        self._state_version += 1
        frame = KickFrame.from_soles(
            d.site_xpos[self._sole_site["left"]], d.site_xpos[self._sole_site["right"]],
            d.site_xmat[self._sole_site["left"]],
        )  # fmt: skip
        self.place_ball(_BALL_PARKED)  # out of the way while settling
        settle = int(round(self.config.settle_time / self.dt))
        self.engine.stand(*self.state(), frame, settle)
        self.tick = 0
        self.phase_tick = -settle
        self.metrics.reset()
        recorder, self.recorder = self.recorder, None  # a video starts after the settling (with a step)
        for _ in range(settle):
            self.apply(self.baseline())
        self.recorder = recorder
        self.step_record = None
        self.step_targets = []
        try:
            plan = self.engine.start(request, *self.state(), self.sole_position("left"), self.sole_position("right"))
            if plan.ball is not None:
                self.place_ball(self.to_world(np.asarray(plan.ball) + self.ball_offset))
        except InfeasibleRequest:
            if not self.engine.planner_config.step.enabled or request.ball is None:
                raise
            plan, self.step_record = step_first(self, request, step_targets)
        self.request = request
        self.phase_tick = 0
        self.metrics.reset()
        self.metrics.fell = self.step_record is not None and self.step_record["fell"]
        self.sent_targets = []
        self._start_soles = {sd: self.sole_position(sd) for sd in SIDES}
        self._state_version += 1  # a new plan: new support states
        return plan

    def place_ball(self, p: np.ndarray) -> None:
        """Put the ball at rest at ``p`` ``(3,)`` [m, world]."""
        a, dv = self._ball_jnt.qposadr[0], self._ball_jnt.dofadr[0]
        self.data.qpos[a : a + 3] = p
        self.data.qpos[a + 3 : a + 7] = (1, 0, 0, 0)
        self.data.qvel[dv : dv + 6] = 0
        mujoco.mj_forward(self.model, self.data)
        self._state_version += 1

    def ball_position(self) -> np.ndarray:
        """Ball centre ``(3,)`` [m], world."""
        a = self._ball_jnt.qposadr[0]
        return self.data.qpos[a : a + 3].copy()

    def ball_velocity(self) -> np.ndarray:
        """Ball linear velocity ``(3,)`` [m/s], world."""
        dv = self._ball_jnt.dofadr[0]
        return self.data.qvel[dv : dv + 3].copy()

    def floor_loads(self) -> dict[str, tuple[float, np.ndarray]]:
        """Per foot: floor normal force [N] and CoP ``(3,)`` [m, world] of the current state (cached per state).

        See :meth:`ContactReader.floor_loads`; the metrics, the reward and the observation share one evaluation.
        """
        if self._loads_cache is None or self._loads_cache[0] != self._state_version:
            self._loads_cache = (self._state_version, self.contacts.floor_loads(self.data))
        return self._loads_cache[1]

    def support_cop(self) -> tuple[float, np.ndarray | None, float]:
        """CoP of the feet that support the robot at the current tick, and its margin (cached per state).

        Returns:
            ``(f_z [N], cop (2,) [m, world] or None, margin [m])`` of :meth:`ContactReader.support_cop` for the
            feet of :meth:`support_at` ``(phase_tick)``: the margin to the edge of their sole outlines' hull.

        """
        key = (self._state_version, self.phase_tick)
        if self._cop_cache is None or self._cop_cache[0] != key:
            support = self.support_at(self.phase_tick)
            feet = SIDES if support == "double" else (support,)
            self._cop_cache = (key, self.contacts.support_cop(self.data, feet, self.floor_loads()))
        return self._cop_cache[1]

    def sole_position(self, side: str) -> np.ndarray:
        """Sole point ``(3,)`` [m], world."""
        return self.data.site_xpos[self._sole_site[side]].copy()

    def sole_rotation(self, side: str) -> np.ndarray:
        """Sole orientation ``(3, 3)`` (world from sole)."""
        return self.data.site_xmat[self._sole_site[side]].reshape(3, 3)

    def sole_velocity(self, side: str) -> np.ndarray:
        """Linear velocity ``(3,)`` [m/s] of the sole point, world."""
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self._sole_site[side], vel, 0)
        return vel[3:].copy()

    def torso_pose(self) -> tuple[float, np.ndarray]:
        """Torso height [m] and orientation ``(3, 3)`` (world from torso)."""
        return float(self.data.xpos[self._torso][2]), self.data.xmat[self._torso].reshape(3, 3)

    @property
    def plan_length(self) -> int:
        """Number of plan samples (0 before a plan exists)."""
        return self.engine.plan_length

    @property
    def episode_ticks(self) -> int:
        """Ticks of the whole kick: the plan followed by ``hold_time`` of standing."""
        return self.plan_length + int(round(self.config.hold_time / self.dt))

    def support_at(self, k: int) -> str:
        """Support state (``"double"``, ``"left"``, ``"right"``) at plan tick ``k``."""
        return self.engine.support_at(k)

    def baseline(self) -> np.ndarray:
        """The model-based engine's joint targets ``(24,)`` for the current tick (see :meth:`KickEngine.step`).

        Called once per tick, before :meth:`apply`: the engine advances its own tick with each call.

        Raises:
            RuntimeError: Called a second time for the same tick.

        """
        if self.engine.tick != self.phase_tick:
            raise RuntimeError(f"baseline: already called for tick {self.phase_tick} (engine at {self.engine.tick})")
        return self.engine.step(*self.state())

    def apply(self, targets: np.ndarray) -> None:
        """Send joint targets ``(24,)`` [rad] (by joint name order) to the servos and advance one tick.

        From plan tick 0 on, the targets are kept in :attr:`sent_targets`.

        Raises:
            ValueError: Targets of the wrong shape or not finite.

        """
        targets = np.asarray(targets, dtype=float)
        if targets.shape != (len(self.robot.joint_names),) or not np.isfinite(targets).all():
            raise ValueError(f"joint targets must be finite with shape (24,), got {targets.shape}")
        self.metrics.on_tick(self, self._start_soles)
        if self.phase_tick >= 0:
            self.sent_targets.append(targets.copy())
        ctrl = targets[self.actuator_joint_index]
        torso_force = self.data.xfrc_applied[self._torso]
        self.data.ctrl[:] = ctrl  # the actuators read it from their history, ``latency`` later
        reach = self.config.impact_margin + MAX_CLOSING_SPEED * self.dt
        maybe_near = self.contacts.bounding_gaps(self.data).min() < reach
        for i in range(self.substeps):
            if self.push is not None and self.phase_tick >= 0:
                t = (self.phase_tick * self.substeps + i) * self.model.opt.timestep
                start, duration, force = self.push
                torso_force[:3] = force if start <= t < start + duration else 0.0
            self._physics_step(maybe_near)
        # mj_step leaves the poses and body velocities of the state before its integration (one timestep
        # old, or one fine step old after an impact subdivision): bring them to the current state so that
        # what is read now (sole pose and velocity, the observation) is of one instant. The dynamics are
        # untouched (mj_step recomputes all of it); contact forces stay those of the last step.
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_comVel(self.model, self.data)
        self._state_version += 1
        if self.recorder is not None and self.tick % 4 == 0:
            self.recorder.render(self.data)
        self.tick += 1
        self.phase_tick += 1

    def _physics_step(self, maybe_near: bool = True) -> None:
        """Advance one MuJoCo timestep, in ``impact_substeps`` equal steps while the ball is near the feet.

        ``maybe_near`` is ``False`` where the ball was too far at the tick's start to come near within it.
        """
        k = self.config.impact_substeps
        if k == 1 or not maybe_near or not self.contacts.ball_near_striker(self.data, self.config.impact_margin):
            mujoco.mj_step(self.model, self.data)
            self.metrics.on_timestep(self)
            return
        self.model.opt.timestep = self._timestep / k
        try:
            for _ in range(k):
                mujoco.mj_step(self.model, self.data)
                self.metrics.on_timestep(self)
        finally:
            self.model.opt.timestep = self._timestep
        self.fine_steps += k

    @property
    def fell(self) -> bool:
        """Whether the robot fell during the kick."""
        return self.metrics.fell

    @property
    def done(self) -> bool:
        """Whether the kick is over (plan and hold time elapsed) or the robot fell."""
        return self.metrics.fell or self.phase_tick >= self.episode_ticks

    def result(self) -> dict:
        """The kick's measured figures (the fields of ``nao-kick kick --json``)."""
        return self.metrics.result(self)


def run_kick(
    request: KickRequest,
    config: RunnerConfig | None = None,
    *,
    video: Path | str | None = None,
    sim: KickSimulation | None = None,
) -> tuple[dict, KickSimulation]:
    """Run one whole kick with the pure model-based engine.

    Args:
        request: Kick request (kick frame).
        config: Runner configuration (ignored when ``sim`` is given).
        video: Optional path of a rendered video, ``.mp4`` or ``.gif`` (headless).
        sim: A simulation to reuse.

    Returns:
        ``(result, sim)``: the measured figures and the simulation (for traces and plots).

    """
    sim = sim or KickSimulation(config)
    if video is not None:
        from nao_kick_env.render import FrameRecorder

        sim.recorder = FrameRecorder(sim.model)  # before the reset: a step before the kick is filmed too
    sim.reset(request)
    while not sim.done:
        sim.apply(sim.baseline())
    result = sim.result()
    if sim.recorder is not None:
        sim.recorder.save(video)
        sim.recorder.close()
        sim.recorder = None
    return result, sim
