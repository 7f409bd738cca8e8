"""The model-based kick, tick by tick: plan, per-tick references, whole-body QP, servo targets.

:class:`KickEngine` is what a robot's 10 ms motion cycle calls. It holds no simulator: every tick the
caller supplies the measured state (Pinocchio ``q``, ``v``) and gets the joint position targets to send to
the servos. MuJoCo's :class:`~nao_kick_env.runner.KickSimulation` is one such caller.

The failure policy is part of the kick: when the QP fails, the last good targets are held (the robot
keeps its last commanded stance); after ``max_consecutive_failures`` failures in a row the kick is aborted
and the targets stay held for the rest of it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from nao_kick.constants import GRAVITY
from nao_kick.controller import Command, ControllerConfig, ControllerError, TickReference, WholeBodyController
from nao_kick.kick.frame import KickFrame
from nao_kick.kick.references import plan_reference, standing_reference, support_at
from nao_kick.planner import (
    ConstraintViolation,
    InfeasibleRequest,
    KickPlan,
    KickRequest,
    PlannerConfig,
    StepKick,
    StepPlan,
    kick_hip,
    plan_kick,
    plan_stance_kick,
    plan_step,
    plan_step_kick,
    stance_hips,
)
from nao_kick.robot import Robot


class KickEngine:
    """The model-based kicking engine of one robot.

    Use: :meth:`stand` once the robot stands still (it holds the stance; tick ``-settle_ticks``),
    :meth:`step` every tick while it settles, :meth:`start` to plan the kick from the measured state
    (tick 0), then :meth:`step` every tick until :attr:`tick` reaches the plan's end (and beyond: the engine
    then holds the final stance).

    Args:
        robot: The robot model (Pinocchio, from the robot file).
        controller: Whole-body controller configuration.
        planner: Planner configuration.
        max_consecutive_failures: QP failures in a row after which the kick is aborted.

    Attributes:
        controller: The whole-body controller.
        plan: The current plan (kick frame): the kick's, or while the support foot steps before it the
            step's; ``None`` while standing before a kick.
        step_kick: The step and the kick after it while a step runs (:meth:`start_step`), else ``None``.
        replanned: Whether the current kick was planned from the state measured at its start (after a step,
            ``False`` where the kick planned before the step runs, :meth:`start_after_step`).
        frame: The kick frame.
        tick: Plan tick of the next :meth:`step` (negative while settling).
        qp_times: Solve time of every successful QP of the kick [s].
        qp_failures: QP failures during the kick.
        qp_fallbacks: Ticks of the kick solved by ``ControllerConfig.fallback_solver`` (the main solver
            found no solution).
        aborted: Whether the kick was aborted.
        last_error: Message of the last QP failure.
        last_command: The controller's last successful command.

    """

    def __init__(
        self,
        robot: Robot,
        controller: ControllerConfig | None = None,
        planner: PlannerConfig | None = None,
        max_consecutive_failures: int = 3,
    ) -> None:
        self.robot = robot
        self.controller = WholeBodyController(robot, controller)
        self.planner_config = planner or PlannerConfig()
        self.max_consecutive_failures = max_consecutive_failures
        self.dt = self.controller.config.dt
        self._joint_q = np.array([robot.idx_q(n) for n in robot.joint_names])
        self._weight = robot.total_mass * GRAVITY
        self.plan: KickPlan | StepPlan | None = None
        self.step_kick: StepKick | None = None
        self._walked = 0  # steps of the walk-up started (start_next_step)
        self.replanned = True
        self.frame = KickFrame(np.zeros(3), np.eye(3))
        self.tick = 0
        self._posture = np.zeros(len(self._joint_q))
        self._com_stand = np.zeros(3)
        self._last_targets = self._posture
        self._reset_failures()

    def _reset_failures(self) -> None:
        self.qp_times: list[float] = []
        self.qp_failures = 0
        self.qp_fallbacks = 0
        self._consecutive_failures = 0
        self.aborted = False
        self.last_error: str | None = None
        self.last_command: Command | None = None

    def stand(self, q: np.ndarray, v: np.ndarray, frame: KickFrame, settle_ticks: int = 0) -> None:
        """Take the measured standing state as the posture to hold, before a kick.

        Args:
            q: Measured configuration ``(n_q,)``.
            v: Measured velocity ``(n_v,)``.
            frame: The kick frame of the coming kick (world from kick).
            settle_ticks: Ticks of standing before :meth:`start` (the tick counter starts at ``-settle_ticks``).

        """
        self.controller.reset()
        self._posture = q[self._joint_q]
        self.frame = frame
        self._com_stand = self.controller.evaluate(q, v).com.copy()
        self.plan = None
        self.step_kick = None
        self.tick = -settle_ticks
        self._reset_failures()
        self._last_targets = self._posture.copy()

    def start(
        self, request: KickRequest, q: np.ndarray, v: np.ndarray, left_sole: np.ndarray, right_sole: np.ndarray
    ) -> KickPlan:
        """Plan the kick from the measured state; the next :meth:`step` is the plan's tick 0.

        The plan keeps the leg motors within ``joint_speed_preferred`` where it can
        (:func:`~nao_kick.planner.plan_stance_kick`).

        Args:
            request: The kick request (kick frame); its start soles and CoM are replaced by the measured ones.
            q: Measured configuration ``(n_q,)``.
            v: Measured velocity ``(n_v,)``.
            left_sole: Measured left sole point ``(3,)`` [m, world].
            right_sole: Measured right sole point ``(3,)`` [m, world].

        Returns:
            The plan (kick frame).

        Raises:
            PlannerError: The request is infeasible or invalid (the engine keeps standing then).

        """
        return self._begin(plan_stance_kick(self._measured(request, q, v, left_sole, right_sole), self.planner_config))

    def _begin(self, plan: KickPlan) -> KickPlan:
        """Make ``plan`` the kick to run from the next tick on."""
        self.plan = plan
        self.step_kick = None
        self.replanned = True
        self.tick = 0
        self._reset_failures()
        return plan

    def _stance(
        self, q: np.ndarray, v: np.ndarray, left_sole: np.ndarray, right_sole: np.ndarray
    ) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """The measured soles (on the floor) by foot and the CoM, in the kick frame [m], (3,) each."""
        soles = {"left": self.frame.to_kick(left_sole), "right": self.frame.to_kick(right_sole)}
        com = self.frame.to_kick(self.controller.evaluate(q, v).com)
        for side in soles:
            soles[side][2] = 0.0
        return soles, com

    def _measured(
        self, request: KickRequest, q: np.ndarray, v: np.ndarray, left_sole: np.ndarray, right_sole: np.ndarray
    ) -> KickRequest:
        """``request`` with the measured soles (on the floor) and CoM, in the kick frame."""
        soles, com = self._stance(q, v, left_sole, right_sole)
        return KickRequest(
            velocity=request.velocity, ball=request.ball, foot_target=request.foot_target, foot=request.foot,
            left_sole=soles["left"], right_sole=soles["right"], com_start=com, hip_position=request.hip_position,
        )  # fmt: skip

    def start_step(
        self, request: KickRequest, q: np.ndarray, v: np.ndarray, left_sole: np.ndarray, right_sole: np.ndarray
    ) -> StepKick:
        """Plan a step of the support foot and the kick after it, for a kick the stance now cannot make.

        The next :meth:`step` is the step plan's tick 0; once it has run (:attr:`plan_length` ticks),
        :meth:`start_after_step` plans the kick from the stance then measured.

        Args:
            request: The kick request (kick frame); its start soles and CoM are replaced by the measured ones.
            q: Measured configuration ``(n_q,)``.
            v: Measured velocity ``(n_v,)``.
            left_sole: Measured left sole point ``(3,)`` [m, world].
            right_sole: Measured right sole point ``(3,)`` [m, world].

        Returns:
            The step and the kick planned from the stance it leaves.

        Raises:
            PlannerError: Neither the stance nor a step makes the kick (the engine keeps standing then);
                :class:`InfeasibleRequest` with ``limit="step_not_needed"`` when the stance can make it.

        """
        found = plan_step_kick(self._measured(request, q, v, left_sole, right_sole), self.planner_config)
        if isinstance(found, KickPlan):
            raise InfeasibleRequest("step_not_needed", "the stance now can make the kick: call start()")
        self.plan = found.step
        self.step_kick = found
        self._walked = 0
        self.tick = 0
        self._reset_failures()
        return found

    def start_next_step(
        self, q: np.ndarray, v: np.ndarray, left_sole: np.ndarray, right_sole: np.ndarray
    ) -> StepPlan | None:
        """Plan the next step of a walk-up (:attr:`StepKick.walk`) from the stance measured after the last one.

        The step goes to its planned target from where its foot stands, around the other foot where it was
        measured; where that is infeasible the step planned before runs as planned. The next :meth:`step` is
        its tick 0.

        Returns:
            The step that runs, or ``None`` when no step of the walk is left (or there is no walk).

        Raises:
            RuntimeError: No step was planned.

        """
        found = self.step_kick
        if found is None:
            raise RuntimeError("start_next_step: no step was planned (call start_step first)")
        if self._walked >= len(found.walk):
            return None
        planned = found.walk[self._walked]
        self._walked += 1
        soles, com = self._stance(q, v, left_sole, right_sole)
        try:
            cfg = dataclasses.replace(self.planner_config, joint_speed_fraction=found.kick.config.joint_speed_fraction)
            step = plan_step(
                cfg, planned.swing_foot, soles[planned.swing_foot], planned.target_position,
                soles[planned.support_foot], com, planned.ball, lower=0.0, dwell=cfg.step.walk_dwell_time,
            )  # fmt: skip
        except (InfeasibleRequest, ConstraintViolation):
            step = planned
        self.plan = step
        self.tick = 0
        self._reset_failures()
        return step

    def start_after_step(self, q: np.ndarray, v: np.ndarray, left_sole: np.ndarray, right_sole: np.ndarray) -> KickPlan:
        """Plan the kick of :meth:`start_step` from the stance measured after the step; then as :meth:`start`.

        The posture held is that of the new stance, the kicking hip that of the new support sole
        (:func:`~nao_kick.planner.stance_hips`). Where the measured stance
        (the foot landed a few mm off its target) makes the kick just infeasible, the kick planned before the
        step is run as planned; :attr:`replanned` says which.

        Raises:
            RuntimeError: No step was planned.

        """
        found = self.step_kick
        if found is None:
            raise RuntimeError("start_after_step: no step was planned (call start_step first)")
        self.step_kick = None
        foot = found.kick.kick_foot
        support = self.frame.to_kick(left_sole if foot == "right" else right_sole)
        step = self.planner_config.step
        if not found.walk:
            hip = stance_hips(self.planner_config, foot, support, step.lower, step.hip_shift_y)[0]
        else:  # a walk-up: the standing stance moved
            hip = kick_hip(self.planner_config, foot, support)
        self.stand(q, v, self.frame)
        request = dataclasses.replace(found.request, foot=foot, hip_position=hip)
        try:
            measured = self._measured(request, q, v, left_sole, right_sole)
            plan = self._begin(plan_kick(measured, found.kick.config))  # within the joint speeds it was found
        except InfeasibleRequest:
            self.plan, self.tick, plan = found.kick, 0, found.kick
            self.replanned = False
        return plan

    @property
    def held_targets(self) -> np.ndarray:
        """The last good joint targets ``(24,)`` [rad]: what a QP failure (or an aborted kick) holds."""
        return self._last_targets.copy()

    @property
    def plan_length(self) -> int:
        """Number of plan samples (0 before a plan exists)."""
        return 0 if self.plan is None else len(self.plan.t)

    def support_at(self, k: int) -> str:
        """Support state (``"double"``, ``"left"``, ``"right"``) at plan tick ``k``."""
        return support_at(self.plan, k)

    def reference(self, k: int) -> TickReference:
        """The controller's task references at plan tick ``k`` (world frame)."""
        plan = self.plan
        if plan is None or k < 0 or k >= len(plan.t):
            com = self._com_stand if plan is None else self.frame.to_world(plan.com_position[-1])
            return standing_reference(com, self._posture, self.frame)
        unload = self.controller.config.unload_time
        return plan_reference(plan, k, self.frame, self._posture, unload, self.dt, self._weight)

    def step(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The joint position targets ``(24,)`` [rad] of this tick (``robot.joint_names`` order); advances the tick.

        On a QP failure the last good targets are held and the failure counted; after
        ``max_consecutive_failures`` in a row the kick is aborted and the targets stay held.

        Args:
            q: Measured configuration ``(n_q,)``.
            v: Measured velocity ``(n_v,)``.

        """
        k = self.tick
        self.tick += 1
        if self.aborted:
            return self._last_targets.copy()
        try:
            cmd = self.controller.step(q, v, self.reference(k))
        except ControllerError as exc:
            self.qp_failures += 1
            self._consecutive_failures += 1
            self.last_error = str(exc)
            if self._consecutive_failures >= self.max_consecutive_failures:
                self.aborted = True
            return self._last_targets.copy()
        self._consecutive_failures = 0
        self.qp_fallbacks += cmd.solver != self.controller.config.solver
        self.qp_times.append(cmd.solve_time_s)
        self.last_command = cmd
        self._last_targets = cmd.joint_targets.copy()
        return cmd.joint_targets
