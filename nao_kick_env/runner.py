"""The kick runner: planner + whole-body controller + MuJoCo, one kick, ticked at 10 ms.

Stand, shift the weight, kick the ball, return, stand. Everything it reports is measured in MuJoCo:
the ball's velocity just after it leaves the foot, the kick foot's tracking error against the plan, the
support foot's slip and tilt, and the centre of pressure from MuJoCo's contact forces.

:class:`KickSimulation` is stepwise (``reset`` / ``baseline`` / ``apply``) so that the Gymnasium
environment can add residual corrections between the baseline and the servos; :func:`run_kick` runs a
whole kick with the pure model-based controller.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import mujoco
import numpy as np

from nao_kick.controller import ControllerError, TickReference, WholeBodyController
from nao_kick.planner import KickPlan, KickRequest, plan_kick
from nao_kick.robot import SCENE_PATH, SOLE_FRAMES, Robot, load_robot
from nao_kick_env.config import RunnerConfig
from nao_kick_env.measure import ContactReader, tilt_deg
from nao_kick_env.sim import StateMap

SIDES = ("left", "right")


def _smoothstep(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10 - 15 * s + 6 * s * s)


class KickSimulation:
    """One simulated kick, advanced tick by tick.

    Args:
        config: Runner configuration.
        scene: Scene file (includes the one robot file).
        robot: Pinocchio robot (loaded from the robot file if not given).

    """

    def __init__(self, config: RunnerConfig | None = None, scene: Path | str = SCENE_PATH, robot: Robot | None = None):
        self.config = config or RunnerConfig()
        self.model = mujoco.MjModel.from_xml_path(str(scene))
        self.data = mujoco.MjData(self.model)
        self.robot = robot or load_robot()
        self.controller = WholeBodyController(self.robot, self.config.controller)
        self.smap = StateMap.build(self.model, self.robot)
        self.contacts = ContactReader(self.model)
        self.dt = self.config.controller.dt
        self.set_timestep(float(self.model.opt.timestep))
        names = list(self.robot.joint_names)
        self.actuator_joint_index = np.array([names.index(self.model.actuator(i).name) for i in range(self.model.nu)])
        self._ball_jnt = self.model.joint("ball")
        self._striker_geoms = self.contacts.striker_geoms
        self._striker_rbound = self.model.geom_rbound[self._striker_geoms] + self.model.geom_rbound[self.contacts.ball]
        #: MuJoCo steps taken at the fine timestep (impact resolution), for benchmarks.
        self.fine_steps = 0
        self._torso = self.model.body("torso").id
        self._sole_site = {s: self.model.site(SOLE_FRAMES[s]).id for s in SIDES}
        self._key = self.model.key("stand").id
        self.plan: KickPlan | None = None
        self.recorder = None
        #: Actuation latency [substeps of the MuJoCo timestep]: new targets reach the servos this many
        #: substeps after they are sent (model mismatch; 0 = none).
        self.latency_substeps = 0
        #: Optional push on the torso: ``(start [s after kick start], duration [s], force (3,) [N, world])``.
        self.push: tuple[float, float, np.ndarray] | None = None
        self._pending: list[np.ndarray] = []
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

    # ------------------------------------------------------------------ state
    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Measured Pinocchio state ``(q (n_q,), v (n_v,))``."""
        return self.smap.to_pinocchio(self.data.qpos, self.data.qvel)

    def to_world(self, p_kick: np.ndarray) -> np.ndarray:
        """Kick-frame points ``(..., 3)`` to world coordinates."""
        return np.asarray(p_kick) @ self._rot.T + self._origin

    def to_kick(self, p_world: np.ndarray) -> np.ndarray:
        """World points ``(..., 3)`` to kick-frame coordinates."""
        return (np.asarray(p_world) - self._origin) @ self._rot

    # ------------------------------------------------------------------ reset
    def reset(self, request: KickRequest, ball_actual: np.ndarray | None = None) -> KickPlan:
        """Stand in ``stand``, settle under the controller, plan the kick from the measured state.

        Args:
            request: The kick request in the kick frame; its start soles and CoM are replaced by the
                measured ones.
            ball_actual: Where the ball really is (kick frame) if not where the request says (a ball
                position error of the robot's perception); default: ``request.ball``.

        Returns:
            The plan (kick frame).

        Raises:
            PlannerError: The request is infeasible or invalid (nothing is simulated then).

        """
        m, d = self.model, self.data
        mujoco.mj_resetDataKeyframe(m, d, self._key)
        mujoco.mj_forward(m, d)
        self._state_version += 1
        self._pending = []
        self.controller.reset()
        q, _ = self.state()
        self._posture = q[[self.robot.idx_q(n) for n in self.robot.joint_names]]
        soles = {s: d.site_xpos[self._sole_site[s]].copy() for s in SIDES}
        origin = 0.5 * (soles["left"] + soles["right"])
        origin[2] = 0.0
        yaw = np.arctan2(*(d.site_xmat[self._sole_site["left"]].reshape(3, 3)[[1, 0], 0]))
        c, s = np.cos(yaw), np.sin(yaw)
        self._origin = origin
        self._rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        # Park the ball away while settling.
        self._set_ball(np.array([5.0, 3.0, 0.05]))
        terms = self.controller.evaluate(*self.state())
        self._com_stand = terms.com.copy()
        self.tick = 0
        self.phase_tick = -int(round(self.config.settle_time / self.dt))
        self._reset_metrics()
        self.plan = None
        for _ in range(-self.phase_tick):
            self.apply(self.baseline())
        soles_now = {s: self.to_kick(d.site_xpos[self._sole_site[s]]) for s in SIDES}
        com_now = self.to_kick(self.controller.evaluate(*self.state()).com)
        for sd in SIDES:
            soles_now[sd][2] = 0.0
        kw = {
            "velocity": request.velocity,
            "ball": request.ball,
            "foot_target": request.foot_target,
            "foot": request.foot,
            "left_sole": soles_now["left"],
            "right_sole": soles_now["right"],
            "com_start": com_now,
            "hip_position": request.hip_position,
        }
        plan = plan_kick(KickRequest(**kw), self.config.planner)
        self.plan = plan
        self.request = request
        if plan.ball is not None:
            self._set_ball(self.to_world(plan.ball if ball_actual is None else np.asarray(ball_actual, float)))
        self.phase_tick = 0
        self._reset_metrics()
        self._start_soles = {sd: d.site_xpos[self._sole_site[sd]].copy() for sd in SIDES}
        self._state_version += 1  # a new plan: new support states
        return plan

    def _set_ball(self, p: np.ndarray) -> None:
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

        See :meth:`ContactReader.floor_loads`; the runner's metrics and the environment share one evaluation.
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

    def sole_velocity(self, side: str) -> np.ndarray:
        """Linear velocity ``(3,)`` [m/s] of the sole point, world."""
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self._sole_site[side], vel, 0)
        return vel[3:].copy()

    # ------------------------------------------------------------------ references
    @property
    def plan_length(self) -> int:
        """Number of plan samples (0 before a plan exists)."""
        return 0 if self.plan is None else len(self.plan.t)

    @property
    def episode_ticks(self) -> int:
        """Ticks of the whole kick: the plan followed by ``hold_time`` of standing."""
        return self.plan_length + int(round(self.config.hold_time / self.dt))

    def support_at(self, k: int) -> str:
        """Support state (``"double"``, ``"left"``, ``"right"``) at plan tick ``k``."""
        if self.plan is None or k < 0 or k >= self.plan_length:
            return "double"
        return str(self.plan.support[k])

    def reference(self, k: int) -> TickReference:
        """The controller's task references at plan tick ``k`` (world frame)."""
        eye = self._rot
        zero = np.zeros(3)
        mg = self.robot.total_mass * 9.81
        plan = self.plan
        if plan is None or k < 0 or k >= self.plan_length:
            com = self._com_stand if plan is None else self.to_world(plan.com_position[-1])
            return TickReference(
                support=(SOLE_FRAMES["left"], SOLE_FRAMES["right"]), kick_frame=None,
                kick_position=zero, kick_velocity=zero, kick_acceleration=zero, kick_rotation=eye,
                com_position=com, com_velocity=zero, com_acceleration=zero,
                torso_rotation=eye, posture=self._posture,
            )  # fmt: skip
        rot = self._rot
        support = str(plan.support[k])
        kick_frame = SOLE_FRAMES[plan.kick_foot]
        # Unload the kick foot before lift-off and reload it after touch-down.
        fz_max = {}
        if support == "double":
            unload = self.config.controller.unload_time
            to_lift = (plan.lift_index - k) * self.dt
            since_td = (k - plan.touchdown_index) * self.dt
            ramp = 1.0
            if 0 <= to_lift < unload:
                ramp = to_lift / unload
            elif 0 <= since_td < unload:
                ramp = since_td / unload
            if ramp < 1.0:
                fz_max[kick_frame] = mg * ramp
            frames = (SOLE_FRAMES["left"], SOLE_FRAMES["right"])
            return TickReference(
                support=frames, kick_frame=None,
                kick_position=zero, kick_velocity=zero, kick_acceleration=zero, kick_rotation=eye,
                com_position=self.to_world(plan.com_position[k]), com_velocity=rot @ plan.com_velocity[k],
                com_acceleration=rot @ plan.com_acceleration[k], torso_rotation=eye, posture=self._posture,
                normal_force_max=fz_max,
            )  # fmt: skip
        return TickReference(
            support=(SOLE_FRAMES[support],), kick_frame=kick_frame,
            kick_position=self.to_world(plan.position[k]), kick_velocity=rot @ plan.velocity[k],
            kick_acceleration=rot @ plan.acceleration[k], kick_rotation=eye,
            com_position=self.to_world(plan.com_position[k]), com_velocity=rot @ plan.com_velocity[k],
            com_acceleration=rot @ plan.com_acceleration[k], torso_rotation=eye, posture=self._posture,
        )  # fmt: skip

    # ------------------------------------------------------------------ stepping
    def baseline(self) -> np.ndarray:
        """The model-based controller's joint targets ``(24,)`` for the current tick.

        On a QP failure the last good targets are held (the safe stance) and the failure is counted;
        after ``max_consecutive_failures`` in a row the kick is aborted and the targets stay held.
        """
        if self.aborted:
            return self._last_targets.copy()
        q, v = self.state()
        ref = self.reference(self.phase_tick)
        try:
            cmd = self.controller.step(q, v, ref)
        except ControllerError as exc:
            self.qp_failures += 1
            self._consecutive_failures += 1
            self.last_error = str(exc)
            if self._consecutive_failures >= self.config.max_consecutive_failures:
                self.aborted = True
            return self._last_targets.copy()
        self._consecutive_failures = 0
        self.qp_times.append(cmd.solve_time_s)
        self.last_command = cmd
        self._last_targets = cmd.joint_targets.copy()
        return cmd.joint_targets

    def apply(self, targets: np.ndarray) -> None:
        """Send joint targets ``(24,)`` [rad] (by joint name order) to the servos and advance one tick.

        Raises:
            ValueError: Targets of the wrong shape or not finite.

        """
        targets = np.asarray(targets, dtype=float)
        if targets.shape != (len(self.robot.joint_names),) or not np.isfinite(targets).all():
            raise ValueError(f"joint targets must be finite with shape (24,), got {targets.shape}")
        self._measure_tick()
        ctrl = targets[self.actuator_joint_index]
        torso_force = self.data.xfrc_applied[self._torso]
        for i in range(self.substeps):
            # Latency: the targets sent now reach the servos latency_substeps substeps later.
            self._pending.append(ctrl)
            if len(self._pending) > self.latency_substeps:
                self.data.ctrl[:] = self._pending.pop(0)
            if self.push is not None and self.phase_tick >= 0:
                t = (self.phase_tick * self.substeps + i) * self.model.opt.timestep
                start, duration, force = self.push
                torso_force[:3] = force if start <= t < start + duration else 0.0
            self._physics_step()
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

    def _ball_near_striker(self) -> bool:
        """Whether the ball is within ``impact_margin`` of a foot or shin geom (geom poses of the last step)."""
        margin = self.config.impact_margin
        ball = self.contacts.ball
        xpos = self.data.geom_xpos
        gap = np.linalg.norm(xpos[self._striker_geoms] - xpos[ball], axis=1) - self._striker_rbound
        # Bounding spheres at least the margin apart (the common case: all of them) cannot be closer.
        for g in self._striker_geoms[gap < margin]:
            if mujoco.mj_geomDistance(self.model, self.data, ball, int(g), margin, None) < margin:
                return True
        return False

    def _physics_step(self) -> None:
        """Advance one MuJoCo timestep, in ``impact_substeps`` equal steps while the ball is near the feet."""
        k = self.config.impact_substeps
        if k == 1 or not self._ball_near_striker():
            mujoco.mj_step(self.model, self.data)
            self._measure_substep()
            return
        self.model.opt.timestep = self._timestep / k
        try:
            for _ in range(k):
                mujoco.mj_step(self.model, self.data)
                self._measure_substep()
        finally:
            self.model.opt.timestep = self._timestep
        self.fine_steps += k

    @property
    def done(self) -> bool:
        """Whether the kick is over (plan and hold time elapsed) or the robot fell."""
        return self.fell or self.phase_tick >= self.episode_ticks

    # ------------------------------------------------------------------ metrics
    def _reset_metrics(self) -> None:
        self.qp_times: list[float] = []
        self.qp_failures = 0
        self._consecutive_failures = 0
        self.aborted = False
        self.last_error: str | None = None
        self.fell = False
        self.track_err: list[float] = []
        self.max_slip = 0.0
        self.max_support_tilt = 0.0
        self.min_cop_margin = np.inf
        self.cop_trace: list[tuple[float, str, float, float, float]] = []
        self.foot_trace: list[tuple[float, np.ndarray, np.ndarray]] = []
        self.ball_touched = False
        self._touching = False
        self.ball_out_velocity: np.ndarray | None = None
        self.impact_foot_velocity: np.ndarray | None = None
        self.impact_time: float | None = None
        self.wall_start = time.perf_counter()
        if not hasattr(self, "_last_targets") or self.plan is None:
            q, _ = self.state()
            self._last_targets = q[[self.robot.idx_q(n) for n in self.robot.joint_names]]
        self.last_command = None

    def _measure_tick(self) -> None:
        """Metrics at the start of a tick (state at ``t_k`` against plan sample ``k``)."""
        if self.plan is None or self.phase_tick < 0:
            return
        d, k = self.data, self.phase_tick
        support = self.support_at(k)
        if k < self.plan_length:
            kick = self.plan.kick_foot
            p = self.sole_position(kick)
            desired = self.to_world(self.plan.position[k])
            self.foot_trace.append((k * self.dt, self.to_kick(p), self.plan.position[k].copy()))
            if support != "double":
                self.track_err.append(math.dist(p, desired))
        side = self.plan.support_foot
        slip = math.dist(self.sole_position(side)[:2], self._start_soles[side][:2])
        self.max_slip = max(self.max_slip, float(slip))
        rot = d.site_xmat[self._sole_site[side]].reshape(3, 3)
        self.max_support_tilt = max(self.max_support_tilt, tilt_deg(rot))
        fz, cop, margin = self.support_cop()
        if cop is not None:
            self.cop_trace.append((k * self.dt, support, float(cop[0]), float(cop[1]), margin))
            self.min_cop_margin = min(self.min_cop_margin, margin)
        else:
            self.min_cop_margin = -np.inf  # the support is carrying nothing: the robot is airborne
        torso_rot = d.xmat[self._torso].reshape(3, 3)
        if (
            d.xpos[self._torso][2] < self.config.fall_height
            or tilt_deg(torso_rot) > self.config.fall_tilt_deg
            or self.contacts.non_foot_floor_contact(d)
        ):
            self.fell = True

    def _measure_substep(self) -> None:
        if self.plan is None or self.phase_tick < 0 or self.plan.ball is None or self.ball_out_velocity is not None:
            return
        touching = self.contacts.robot_touches_ball(self.data)
        if touching and not self._touching:
            self.ball_touched = True
            if self.impact_time is None:
                self.impact_time = self.data.time
                self.impact_foot_velocity = self.sole_velocity(self.plan.kick_foot)
        if self._touching and not touching:
            self.ball_out_velocity = self.ball_velocity()
        self._touching = touching

    def result(self) -> dict:
        """The kick's measured figures (the fields of ``nao-kick kick --json``)."""
        plan = self.plan
        rot = self._rot
        out: dict = {"fell": bool(self.fell), "ball_touched": bool(self.ball_touched)}
        ball_v = self.ball_out_velocity
        if ball_v is None and self.ball_touched:
            ball_v = self.ball_velocity()
        req_dir = None
        if plan is not None and plan.kick_direction is not None:
            req_dir = float(np.degrees(np.arctan2(plan.kick_direction[1], plan.kick_direction[0])))
        elif plan is not None:
            vt = plan.kick_velocity
            req_dir = float(np.degrees(np.arctan2(vt[1], vt[0])))
        if ball_v is not None:
            bk = rot.T @ ball_v
            out["ball_velocity"] = bk.tolist()
            out["ball_speed_mps"] = float(np.linalg.norm(bk[:2]))
            out["ball_direction_deg"] = float(np.degrees(np.arctan2(bk[1], bk[0])))
        else:
            out["ball_velocity"] = None
            out["ball_speed_mps"] = 0.0
            out["ball_direction_deg"] = None
        out["requested_direction_deg"] = req_dir
        out["requested_speed_mps"] = None if plan is None else float(np.linalg.norm(plan.kick_velocity))
        if out["ball_direction_deg"] is not None and req_dir is not None:
            err = (out["ball_direction_deg"] - req_dir + 180.0) % 360.0 - 180.0
            out["direction_error_deg"] = float(abs(err))
        else:
            out["direction_error_deg"] = None
        ifv = self.impact_foot_velocity
        out["impact_velocity"] = None if ifv is None else (rot.T @ ifv).tolist()
        out["planned_impact_velocity"] = None if plan is None else plan.impact_velocity.tolist()
        err = np.array(self.track_err) if self.track_err else np.zeros(1)
        out["foot_tracking_rmse_m"] = float(np.sqrt(np.mean(err**2)))
        out["foot_tracking_max_m"] = float(err.max())
        out["support_slip_m"] = float(self.max_slip)
        out["support_tilt_deg"] = float(self.max_support_tilt)
        out["min_cop_margin_m"] = float(self.min_cop_margin) if np.isfinite(self.min_cop_margin) else None
        times = np.array(self.qp_times) * 1e3 if self.qp_times else np.zeros(1)
        out["qp_time_ms"] = {
            "median": float(np.median(times)),
            "p99": float(np.percentile(times, 99)),
            "max": float(times.max()),
        }
        out["qp_failures"] = int(self.qp_failures)
        out["aborted"] = bool(self.aborted)
        out["last_error"] = self.last_error
        out["sim_time_s"] = float(self.phase_tick * self.dt)
        out["wall_time_s"] = float(time.perf_counter() - self.wall_start)
        out["kick_foot"] = None if plan is None else plan.kick_foot
        out["plan_impact_time_s"] = None if plan is None else plan.impact_time_s
        out["plan_duration_s"] = None if plan is None else plan.duration_s
        out["plan_solve_time_ms"] = None if plan is None else plan.solve_time_ms
        return out


def run_kick(
    request: KickRequest,
    config: RunnerConfig | None = None,
    *,
    video: Path | str | None = None,
    sim: KickSimulation | None = None,
) -> tuple[dict, KickSimulation]:
    """Run one whole kick with the pure model-based controller.

    Args:
        request: Kick request (kick frame).
        config: Runner configuration (ignored when ``sim`` is given).
        video: Optional GIF path for a rendered video (headless).
        sim: A simulation to reuse.

    Returns:
        ``(result, sim)``: the measured figures and the simulation (for traces and plots).

    """
    sim = sim or KickSimulation(config)
    sim.reset(request)
    if video is not None:
        from nao_kick_env.render import FrameRecorder

        sim.recorder = FrameRecorder(sim.model)
    while not sim.done:
        sim.apply(sim.baseline())
    result = sim.result()
    if sim.recorder is not None:
        sim.recorder.save(video)
        sim.recorder.close()
        sim.recorder = None
    return result, sim
