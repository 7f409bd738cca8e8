"""The model-based kick, tick by tick: plan, per-tick references, whole-body QP, servo targets.

:class:`KickEngine` is what a robot's 10 ms motion cycle calls. It holds no simulator: every tick the
caller supplies the measured state (Pinocchio ``q``, ``v``) and gets the joint position targets to send to
the servos. MuJoCo's :class:`~nao_kick_env.runner.KickSimulation` is one such caller.

The failure policy is part of the kick: when the QP fails, the last good targets are held (the robot
keeps its last commanded stance); after ``max_consecutive_failures`` failures in a row the kick is aborted
and the targets stay held for the rest of it.
"""

from __future__ import annotations

import numpy as np

from nao_kick.constants import GRAVITY
from nao_kick.controller import Command, ControllerConfig, ControllerError, TickReference, WholeBodyController
from nao_kick.kick.frame import KickFrame
from nao_kick.kick.references import plan_reference, standing_reference, support_at
from nao_kick.planner import KickPlan, KickRequest, PlannerConfig, plan_kick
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
        plan: The current kick plan (kick frame), ``None`` while standing before a kick.
        frame: The kick frame.
        tick: Plan tick of the next :meth:`step` (negative while settling).
        qp_times: Solve time of every successful QP of the kick [s].
        qp_failures: QP failures during the kick.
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
        self.plan: KickPlan | None = None
        self.frame = KickFrame(np.zeros(3), np.eye(3))
        self.tick = 0
        self._posture = np.zeros(len(self._joint_q))
        self._com_stand = np.zeros(3)
        self._last_targets = self._posture
        self._reset_failures()

    def _reset_failures(self) -> None:
        self.qp_times: list[float] = []
        self.qp_failures = 0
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
        self.tick = -settle_ticks
        self._reset_failures()
        self._last_targets = self._posture.copy()

    def start(
        self, request: KickRequest, q: np.ndarray, v: np.ndarray, left_sole: np.ndarray, right_sole: np.ndarray
    ) -> KickPlan:
        """Plan the kick from the measured state; the next :meth:`step` is the plan's tick 0.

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
        soles = {"left": self.frame.to_kick(left_sole), "right": self.frame.to_kick(right_sole)}
        com = self.frame.to_kick(self.controller.evaluate(q, v).com)
        for side in soles:
            soles[side][2] = 0.0
        measured = KickRequest(
            velocity=request.velocity, ball=request.ball, foot_target=request.foot_target, foot=request.foot,
            left_sole=soles["left"], right_sole=soles["right"], com_start=com, hip_position=request.hip_position,
        )  # fmt: skip
        plan = plan_kick(measured, self.planner_config)
        self.plan = plan
        self.tick = 0
        self._reset_failures()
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
        self.qp_times.append(cmd.solve_time_s)
        self.last_command = cmd
        self._last_targets = cmd.joint_targets.copy()
        return cmd.joint_targets
