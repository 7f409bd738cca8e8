"""Configuration of the whole-body inverse-dynamics controller."""

from __future__ import annotations

from dataclasses import dataclass, fields

from nao_kick import validate as check
from nao_kick.constants import FOOT_X_BACK, FOOT_X_TOE, FOOT_Y_INNER, FOOT_Y_OUTER

#: Balance constraint variants (see :attr:`ControllerConfig.balance`).
BALANCE_MODES = ("cone", "strict", "fixed")
#: qpsolvers backends the controller accepts (the installed dependencies).
SOLVERS = ("daqp", "proxqp", "osqp", "clarabel")

_OWNER = "ControllerConfig"
#: Fields that must be > 0.
_POSITIVE = ("dt", "limit_horizon")
#: Fractions in (0, 1].
_FRACTIONS = ("torque_margin", "velocity_limit_scale", "measured_blend", "measured_blend_support")
#: Shares in [0, 1].
_SHARES = ("damping_compensation", "velocity_lead")


@dataclass(frozen=True)
class ControllerConfig:
    """Gains, weights and limits of the whole-body QP (all SI units).

    Attributes:
        dt: Control period [s] (NAO V5's motion cycle: 10 ms).
        balance: ``"cone"``: each support wrench inside the sole's wrench cone (unilateral normal force,
            CoP inside the sole rectangle shrunk by ``cop_margin``, friction pyramid, bounded yaw moment);
            ``"strict"``: the thesis's balance variant, zero horizontal force and moment at the support
            sole point (CoP exactly at the sole point); ``"fixed"``: the thesis's fixed-base form, the
            support foot is welded to the floor and its wrench is unconstrained.
        sole_x: Sole rectangle along the foot's x axis relative to the sole point [m], ``(lo, hi)``: the
            flat part of the sole (the toe is rounded beyond :data:`nao_kick.constants.FOOT_X_TOE`).
        sole_y_inner: Inner edge of the sole (towards the other foot) [m] (positive distance).
        sole_y_outer: Outer edge of the sole [m].
        cop_margin: Margin of the centre of pressure from the sole edges [m].
        friction: Friction coefficient used for the pyramid (inner approximation of the cone).
        yaw_friction: Bound on ``|m_z| / f_z`` [m].
        min_normal_force: Lower bound on each supporting foot's normal force [N].
        kick_kp: Kick-foot position feedback stiffness [1/s^2].
        kick_kd: Kick-foot velocity feedback [1/s].
        foot_rot_kp: Kick-foot orientation stiffness (keep flat, fixed yaw) [1/s^2].
        foot_rot_kd: Kick-foot angular-velocity feedback [1/s].
        com_kp: Centre-of-mass feedback stiffness [1/s^2].
        com_kd: Centre-of-mass velocity feedback [1/s].
        torso_kp: Torso orientation stiffness [1/s^2].
        torso_kd: Torso angular-velocity feedback [1/s].
        posture_kp: Posture regularisation stiffness [1/s^2].
        posture_kd: Posture regularisation damping [1/s].
        contact_kd: Damping of residual support-foot velocity [1/s] (drift correction).
        w_kick: Weight of the kick-foot position task.
        w_kick_rot: Weight of the kick-foot orientation task.
        w_com: Weight of the CoM task.
        w_torso: Weight of the torso orientation task.
        w_posture: Weight of the posture task (per joint).
        w_qdd: Weight of the minimum joint acceleration term (thesis: min ||q_dd||).
        w_force: Weight of the contact-wrench regularisation.
        limit_horizon: Horizon over which joint position limits are respected [s].
        velocity_limit_scale: Fraction of each motor's no-load speed used as the joint velocity bound.
        torque_margin: Fraction of the servo torque (stall torque and torque-speed line) the QP may use (room for
            servo feedback).
        unload_time: Duration over which the kick foot's normal force is ramped to zero before lift-off
            and back after touch-down [s].
        ankle_stop_margin: Where the kicking ankle's roll range (less this margin [rad] at either end) cannot
            hold the foot flat, its orientation target rolls with the shank by what the ankle cannot take
            (:mod:`~.ankle_stop`; in a kick's swing, not a step's); ``None``: the plan's flat foot at every
            tick.
        torque_feedforward: Whether the joint targets carry the QP torque as feed-forward through the
            servo stiffness (``ctrl = q_next + (tau + kv v_next) / kp``); if false, the targets are the
            integrated accelerations alone (the thesis's output).
        damping_compensation: Fraction of the servo's own damping ``kv q_dot`` that the feed-forward
            cancels (1: all of it, the ideal servo of a delay-free loop; less keeps some of the servo's
            damping, which a loop with actuation latency needs).
        velocity_lead: Fraction of the half-tick lead ``v dt / 2`` of the measured joint velocity in the
            servo targets (1: the mean position over the tick if the joint follows the QP's motion). Through
            the servo stiffness it is a positive velocity feedback (``kp dt / 2``, about half the servo's own
            damping at the ankle); delayed by the actuation latency it can beat the damping.
        measured_blend: Weight ``beta`` in (0, 1] of the measured joint state in the state the servo
            targets of the limbs in the air (arms, head, the swinging leg) are built on; the rest is the
            controller's own reference, the last tick's advanced by its QP accelerations (1: the measured
            state alone). On the measured state alone the servo stiffness closes a loop on the measured
            angle that an actuation latency of whole ticks makes neutral, and the light links ring; too
            small a weight lets the reference drift from the robot. The latency sweep that chose the default
            is ``python -m studies.latency_sweep``.
        measured_blend_support: The same for the legs on the floor (and the shared hip yaw-pitch motor).
            There the servo's pull towards the reference adds torques that the QP's balance constraints do
            not see, so these legs keep more of the measurement than the limbs in the air.
        solver: qpsolvers backend, one of :data:`SOLVERS`.
        fallback_solver: Backend that solves a tick's QP where ``solver`` finds no solution, or ``None``.
            daqp's active set cycles on some degenerate but feasible QPs (exit flag -2), mostly in the
            landing of a kick after a step under model mismatch, where a sole's normal-force ramp is at zero
            and its twelve wrench-cone rows are all active on six variables. Clarabel's interior point
            solves them, and gives the same bits in every process (proxqp's solution varies in its last
            digits from one process to the next). A tick solved so is counted (:attr:`Command.solver`,
            ``KickEngine.qp_fallbacks``).

    """

    dt: float = 0.01
    balance: str = "cone"
    sole_x: tuple[float, float] = (FOOT_X_BACK, FOOT_X_TOE)
    sole_y_inner: float = FOOT_Y_INNER
    sole_y_outer: float = FOOT_Y_OUTER
    cop_margin: float = 0.015
    friction: float = 0.5
    yaw_friction: float = 0.01
    min_normal_force: float = 0.0
    kick_kp: float = 900.0
    kick_kd: float = 60.0
    foot_rot_kp: float = 400.0
    foot_rot_kd: float = 40.0
    com_kp: float = 100.0
    com_kd: float = 20.0
    torso_kp: float = 100.0
    torso_kd: float = 20.0
    posture_kp: float = 25.0
    posture_kd: float = 10.0
    contact_kd: float = 20.0
    w_kick: float = 1000.0
    w_kick_rot: float = 100.0
    w_com: float = 3000.0
    w_torso: float = 10.0
    w_posture: float = 0.1
    w_qdd: float = 1e-3
    w_force: float = 1e-6
    limit_horizon: float = 0.05
    velocity_limit_scale: float = 1.0
    torque_margin: float = 0.9
    unload_time: float = 0.12
    ankle_stop_margin: float | None = 0.02
    torque_feedforward: bool = True
    damping_compensation: float = 0.75
    velocity_lead: float = 1.0
    measured_blend: float = 0.3
    measured_blend_support: float = 0.6
    solver: str = "daqp"
    fallback_solver: str | None = "clarabel"

    def __post_init__(self) -> None:
        for f in fields(self):
            name, value = f.name, getattr(self, f.name)
            if name == "balance":
                value = check.choice(_OWNER, name, value, BALANCE_MODES)
            elif name == "solver":
                value = check.choice(_OWNER, name, value, SOLVERS)
            elif name == "fallback_solver":
                value = None if value is None else check.choice(_OWNER, name, value, SOLVERS)
            elif name == "torque_feedforward":
                value = check.flag(_OWNER, name, value)
            elif name == "ankle_stop_margin":
                value = None if value is None else check.number(_OWNER, name, value, lo=0.0, hi=0.2)
            elif name == "sole_x":
                value = check.interval(_OWNER, name, value)
                if not value[0] < 0 < value[1]:
                    raise ValueError(f"{_OWNER}.sole_x: {value} must bracket the sole point (lo < 0 < hi)")
            elif name in _POSITIVE:
                value = check.number(_OWNER, name, value, lo=0.0, lo_open=True)
            elif name in _FRACTIONS:
                value = check.number(_OWNER, name, value, lo=0.0, lo_open=True, hi=1.0)
            elif name in _SHARES:
                value = check.number(_OWNER, name, value, lo=0.0, hi=1.0)
            elif name == "min_normal_force":
                value = check.number(_OWNER, name, value)
            else:
                value = check.number(_OWNER, name, value, lo=0.0)
            object.__setattr__(self, name, value)
        lo, hi = self.sole_x
        if 2 * self.cop_margin >= min(hi - lo, self.sole_y_inner + self.sole_y_outer):
            raise ValueError(f"{_OWNER}.cop_margin: {self.cop_margin} must leave a non-empty sole")
