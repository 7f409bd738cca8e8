"""The whole-body inverse-dynamics QP of one control tick (thesis eq. 3.38-3.44, completed).

Decision variables ``x = [q_dd (n_v), w_1 (6), ..., w_k (6)]``: generalised accelerations and the
wrench ``w = [f; m]`` of each support sole, expressed at the sole point in the sole's own axes. Joint
torques are not variables: they follow from the equations of motion,

    tau = M q_dd + h - sum_c J_c^T w_c        (rows of the 24 joints),

and the six floating-base rows of the same equation are equality constraints (the robot is actuated
only through its joints). Constraints: support soles do not accelerate; the coupled hip yaw-pitch joints
accelerate together; per-motor torque limits; joint position (over a horizon) and velocity limits as
bounds on ``q_dd``; each support wrench inside the sole's wrench cone (or the thesis's strict or
fixed-base variants); the kick foot's normal force ramped to zero before lift-off.
Objective: weighted least squares of the tasks (kick-foot acceleration with PD feedback, CoM, torso
orientation, posture) plus the thesis's ``min ||q_dd||^2``.

The QP is built here (an inspectable :class:`qpsolvers.Problem`) and solved in :mod:`.wbc`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
import qpsolvers

from nao_kick.controller.config import ControllerConfig
from nao_kick.controller.dynamics import DynamicsTerms
from nao_kick.robot import COUPLED_JOINTS, Robot

INF = 1e9  # bound used for "unbounded" (finite for every backend)
#: Feedback on the hip yaw-pitch coupling error ``e = q_R - q_L``: ``e_dd = -HIP_COUPLING_KP e - HIP_COUPLING_KD
#: e_dot`` ([1/s^2], [1/s]), critically damped at 20 rad/s, so that a residual error decays within a few ticks.
HIP_COUPLING_KP = 400.0
HIP_COUPLING_KD = 40.0


@dataclass(frozen=True)
class TickReference:
    """What the tasks ask for at one tick, all in world coordinates.

    Attributes:
        support: Sole frames in contact (``("l_sole", "r_sole")``, ``("r_sole",)``, ...).
        kick_frame: Sole frame of the swinging foot, or ``None`` in double support.
        kick_position: Desired kick sole position ``(3,)`` [m].
        kick_velocity: ``(3,)`` [m/s].
        kick_acceleration: ``(3,)`` [m/s^2] (the planner's, used as feed-forward).
        kick_rotation: Desired kick sole orientation ``(3, 3)``.
        com_position: Desired centre of mass ``(3,)`` [m].
        com_velocity: ``(3,)`` [m/s].
        com_acceleration: ``(3,)`` [m/s^2].
        torso_rotation: Desired torso orientation ``(3, 3)``.
        posture: Joint posture reference ``(24,)`` [rad] in ``robot.joint_names`` order.
        normal_force_max: Upper bound on the normal force of each support sole [N] (``inf``: none);
            used to unload a foot before it lifts off.

    """

    support: tuple[str, ...]
    kick_frame: str | None
    kick_position: np.ndarray
    kick_velocity: np.ndarray
    kick_acceleration: np.ndarray
    kick_rotation: np.ndarray
    com_position: np.ndarray
    com_velocity: np.ndarray
    com_acceleration: np.ndarray
    torso_rotation: np.ndarray
    posture: np.ndarray
    normal_force_max: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class WbcProblem:
    """One tick's QP and how to read its solution.

    Attributes:
        problem: ``min 1/2 x^T P x + q^T x  s.t.  G x <= h, A x = b, lb <= x <= ub``.
        nv: Number of generalised accelerations.
        support: Support sole frames, in the order of their wrenches in ``x``.
        torque_map: ``(T, t0)`` with joint torques ``tau (24,) = T @ x + t0`` in ``robot.joint_names`` order.
        motor_map: ``(S, s0)`` with motor torques ``(23,) = S @ x + s0`` (the coupled pair summed).
        motor_limit: Motor torque bounds used ``(23,)`` [N m].
        tasks: Named tasks on the accelerations ``name -> (J (k, n_v), b (k,))`` (the QP minimises the
            weighted ``|J q_dd - b|^2``); :attr:`task_rows` widens them to all of ``x`` for diagnostics.

    """

    problem: qpsolvers.Problem
    nv: int
    support: tuple[str, ...]
    torque_map: tuple[np.ndarray, np.ndarray]
    motor_map: tuple[np.ndarray, np.ndarray]
    motor_limit: np.ndarray
    tasks: dict[str, tuple[np.ndarray, np.ndarray]]

    @property
    def n_variables(self) -> int:
        """Number of decision variables."""
        return self.nv + 6 * len(self.support)

    @property
    def task_rows(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Named task residuals ``name -> (A (k, n_variables), b (k,))`` with residual ``A x - b`` (diagnostics)."""
        rows = {}
        for name, (j, b) in self.tasks.items():
            a = np.zeros((j.shape[0], self.n_variables))
            a[:, : self.nv] = j
            rows[name] = (a, b)
        return rows

    def accelerations(self, x: np.ndarray) -> np.ndarray:
        """``q_dd`` ``(n_v,)`` of a solution."""
        return x[: self.nv]

    def wrenches(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """Support wrenches ``(6,)`` (sole axes, at the sole point) of a solution."""
        return {c: x[self.nv + 6 * i : self.nv + 6 * i + 6] for i, c in enumerate(self.support)}

    def torques(self, x: np.ndarray) -> np.ndarray:
        """Joint torques ``(24,)`` [N m] of a solution."""
        t, t0 = self.torque_map
        return t @ x + t0


def _rotation_error(desired: np.ndarray, actual: np.ndarray) -> np.ndarray:
    """Rotation vector ``(3,)`` (world axes) taking ``actual`` to ``desired``."""
    return pin.log3(desired @ actual.T)


def _wrench_cone(cfg: ControllerConfig, side: str, fz_max: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``(G, h)`` with ``G w <= h`` for one sole wrench ``w = [fx fy fz mx my mz]``."""
    mu = cfg.friction / np.sqrt(2.0)  # pyramid inside the friction cone
    x0, x1 = cfg.sole_x[0] + cfg.cop_margin, cfg.sole_x[1] - cfg.cop_margin
    if side == "left":
        y0, y1 = -cfg.sole_y_inner + cfg.cop_margin, cfg.sole_y_outer - cfg.cop_margin
    else:
        y0, y1 = -cfg.sole_y_outer + cfg.cop_margin, cfg.sole_y_inner - cfg.cop_margin
    rows = [
        ([0, 0, -1, 0, 0, 0], -cfg.min_normal_force),
        ([1, 0, -mu, 0, 0, 0], 0.0),
        ([-1, 0, -mu, 0, 0, 0], 0.0),
        ([0, 1, -mu, 0, 0, 0], 0.0),
        ([0, -1, -mu, 0, 0, 0], 0.0),
        # CoP x = -my / fz in [x0, x1]
        ([0, 0, -x1, 0, -1, 0], 0.0),
        ([0, 0, x0, 0, 1, 0], 0.0),
        # CoP y = mx / fz in [y0, y1]
        ([0, 0, -y1, 1, 0, 0], 0.0),
        ([0, 0, y0, -1, 0, 0], 0.0),
        ([0, 0, -cfg.yaw_friction, 0, 0, 1], 0.0),
        ([0, 0, -cfg.yaw_friction, 0, 0, -1], 0.0),
    ]
    if np.isfinite(fz_max):
        rows.append(([0, 0, 1, 0, 0, 0], fz_max))
    g = np.array([r for r, _ in rows], dtype=float)
    h = np.array([b for _, b in rows], dtype=float)
    return g, h


class QPBuilder:
    """Builds :class:`WbcProblem` from :class:`DynamicsTerms` and a :class:`TickReference`.

    Args:
        robot: The robot (limits, joint names).
        config: Controller configuration.

    """

    def __init__(self, robot: Robot, config: ControllerConfig) -> None:
        self.robot = robot
        self.cfg = config
        nv = robot.nv
        self._joint_v = np.array([robot.idx_v(n) for n in robot.joint_names])
        self._q_idx = np.array([robot.idx_q(n) for n in robot.joint_names])
        names = list(robot.joint_names)
        il, ir = names.index(COUPLED_JOINTS[0]), names.index(COUPLED_JOINTS[1])
        motors = [n for n in names if n != COUPLED_JOINTS[1]]
        sel = np.zeros((len(motors), len(names)))
        for k, n in enumerate(motors):
            sel[k, names.index(n)] = 1.0
        sel[motors.index(COUPLED_JOINTS[0]), ir] = 1.0  # one motor drives both: u = tau_L + tau_R
        self._motor_select = sel
        self.motor_names = tuple(motors)
        self._motor_limit = np.array([robot.servos[n].torque_limit for n in motors]) * config.torque_margin
        # Torque-speed line of each motor: the bound falls by tau_s / w_0 per rad/s of the motor's joint.
        self._motor_slope = self._motor_limit / np.array([robot.servos[n].no_load_speed for n in motors])
        self._motor_v = np.array([robot.idx_v(n) for n in motors])
        self._coupling = np.zeros(nv)
        self._coupling[robot.idx_v(COUPLED_JOINTS[1])] = 1.0
        self._coupling[robot.idx_v(COUPLED_JOINTS[0])] = -1.0
        self._il, self._ir = il, ir
        self._v_limit = robot.v_limit * config.velocity_limit_scale
        # Wrench cone rows per sole, without and with the unloading bound f_z <= fz_max (last row).
        self._cones = {side: _wrench_cone(config, side, np.inf) for side in ("left", "right")}
        self._cones_capped = {side: _wrench_cone(config, side, 0.0) for side in ("left", "right")}
        self._iq_coupled = (robot.idx_q(COUPLED_JOINTS[1]), robot.idx_q(COUPLED_JOINTS[0]))
        self._diag_qdd = np.arange(nv)
        self._posture_rows = np.zeros((nv - 6, nv))  # the posture task selects the joint accelerations
        self._posture_rows[np.arange(nv - 6), self._joint_v] = 1.0

    def acceleration_bounds(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint acceleration bounds ``(24,), (24,)`` [rad/s^2] that respect position and velocity limits.

        Position limits hold over ``limit_horizon`` under constant acceleration; velocity limits hold at
        the end of the tick. Where the state already breaks a limit the two bounds can cross; then both
        become the bound that pulls back towards the admissible set.
        """
        h, dt = self.cfg.limit_horizon, self.cfg.dt
        qj, vj = q[self._q_idx], v[self._joint_v]
        lo = np.maximum(2 * (self.robot.q_lower - qj - vj * h) / h**2, (-self._v_limit - vj) / dt)
        hi = np.minimum(2 * (self.robot.q_upper - qj - vj * h) / h**2, (self._v_limit - vj) / dt)
        crossed = lo > hi
        if np.any(crossed):
            mid = np.where(qj > 0.5 * (self.robot.q_lower + self.robot.q_upper), hi, lo)
            lo = np.where(crossed, mid, lo)
            hi = np.where(crossed, mid, hi)
        return lo, hi

    def build(self, terms: DynamicsTerms, ref: TickReference) -> WbcProblem:
        """Assemble the QP of one tick.

        Args:
            terms: Dynamics at the measured state.
            ref: Task references for this tick.

        Returns:
            The problem and its read-out maps.

        """
        cfg, robot = self.cfg, self.robot
        nv = robot.nv
        nc = len(ref.support)
        n = nv + 6 * nc
        q, v = terms.q, terms.v
        m, hvec = terms.mass_matrix, terms.nonlinear

        # Equations of motion: M q_dd + h = S^T tau + sum J_c^T w_c.
        jc = [terms.frames[c].jacobian_local for c in ref.support]
        eom = np.zeros((nv, n))
        eom[:, :nv] = m
        for i, j in enumerate(jc):
            eom[:, nv + 6 * i : nv + 6 * i + 6] = -j.T
        # Joint rows, in robot.joint_names order.
        tau_map = eom[self._joint_v]
        tau0 = hvec[self._joint_v]

        a_eq = [eom[:6]]
        b_eq = [-hvec[:6]]
        # Support soles do not accelerate (damping of residual velocity against drift).
        for i, c in enumerate(ref.support):
            row = np.zeros((6, n))
            row[:, :nv] = jc[i]
            vel_local = jc[i] @ v
            a_eq.append(row)
            b_eq.append(-terms.frames[c].drift_local - cfg.contact_kd * vel_local)
        # Coupled hip yaw-pitch: q_dd_R - q_dd_L = -kp e - kd e_dot.
        row = np.zeros((1, n))
        row[0, :nv] = self._coupling
        e = q[self._iq_coupled[0]] - q[self._iq_coupled[1]]
        ed = self._coupling @ v
        a_eq.append(row)
        b_eq.append(np.array([-HIP_COUPLING_KP * e - HIP_COUPLING_KD * ed]))

        g_in, h_in = [], []
        # Motor torque limits: the stall torque, and the torque-speed line at the velocity of now and of the
        # end of the tick (w + q_dd dt, linear in q_dd).
        s_map = self._motor_select @ tau_map
        s0 = self._motor_select @ tau0
        w = v[self._motor_v]
        line_up = self._motor_limit - self._motor_slope * w  # the line at w: the most torque along w
        line_down = self._motor_limit + self._motor_slope * w  # the most torque against w (of -tau)
        line = np.zeros((len(w), n))
        line[np.arange(len(w)), self._motor_v] = self._motor_slope * cfg.dt
        g_in += [s_map, -s_map, s_map + line, -s_map - line]
        h_in += [
            np.minimum(self._motor_limit, line_up) - s0, np.minimum(self._motor_limit, line_down) + s0,
            line_up - s0, line_down + s0,
        ]  # fmt: skip
        # Support wrenches.
        for i, c in enumerate(ref.support):
            side = "left" if c.startswith("l") else "right"
            sl = slice(nv + 6 * i, nv + 6 * i + 6)
            if cfg.balance == "fixed":
                continue
            fz_max = ref.normal_force_max.get(c, math.inf)
            if math.isfinite(fz_max):  # unloading before lift-off: f_z <= fz_max
                gw, hw = self._cones_capped[side]
                hw = hw.copy()
                hw[-1] = fz_max
            else:
                gw, hw = self._cones[side]
            rows = np.zeros((gw.shape[0], n))
            rows[:, sl] = gw
            g_in.append(rows)
            h_in.append(hw)
            if cfg.balance == "strict":
                row = np.zeros((4, n))
                row[[0, 1, 2, 3], [sl.start, sl.start + 1, sl.start + 3, sl.start + 4]] = 1.0
                a_eq.append(row)
                b_eq.append(np.zeros(4))

        # Tasks (weighted least squares) on q_dd: name -> (J (k, n_v), b (k,), weight).
        tasks: dict[str, tuple[np.ndarray, np.ndarray, float]] = {}
        if ref.kick_frame is not None:
            ft = terms.frames[ref.kick_frame]
            a_des = (
                ref.kick_acceleration
                + cfg.kick_kp * (ref.kick_position - ft.placement.translation)
                + cfg.kick_kd * (ref.kick_velocity - ft.velocity_world[:3])
            )
            tasks["kick"] = (ft.jacobian_world[:3], a_des - ft.drift_world[:3], cfg.w_kick)
            alpha = cfg.foot_rot_kp * _rotation_error(ref.kick_rotation, ft.placement.rotation) - (
                cfg.foot_rot_kd * ft.velocity_world[3:]
            )
            tasks["kick_rot"] = (ft.jacobian_world[3:], alpha - ft.drift_world[3:], cfg.w_kick_rot)
        c_des = (
            ref.com_acceleration
            + cfg.com_kp * (ref.com_position - terms.com)
            + cfg.com_kd * (ref.com_velocity - terms.com_velocity)
        )
        tasks["com"] = (terms.com_jacobian, c_des - terms.com_drift, cfg.w_com)
        tt = terms.frames["torso"]
        alpha = cfg.torso_kp * _rotation_error(ref.torso_rotation, tt.placement.rotation) - (
            cfg.torso_kd * tt.velocity_world[3:]
        )
        tasks["torso"] = (tt.jacobian_world[3:], alpha - tt.drift_world[3:], cfg.w_torso)
        # The posture task selects the joint rows of q_dd: it adds to the diagonal only.
        post = cfg.posture_kp * (ref.posture - q[self._q_idx]) - cfg.posture_kd * v[self._joint_v]

        p = np.zeros((n, n))
        lin = np.zeros(n)
        pv = p[:nv, :nv]  # view
        for a, b, w in tasks.values():
            wa = w * a
            pv += wa.T @ a
            lin[:nv] -= wa.T @ b
        p[self._joint_v, self._joint_v] += cfg.w_posture
        lin[self._joint_v] -= cfg.w_posture * post
        dq = self._diag_qdd
        p[dq, dq] += cfg.w_qdd
        df = np.arange(nv, n)
        p[df, df] += cfg.w_force
        task_list = {name: (a, b) for name, (a, b, _) in tasks.items()}
        task_list["posture"] = (self._posture_rows, post)
        lo, hi = self.acceleration_bounds(q, v)
        lb = np.full(n, -INF)
        ub = np.full(n, INF)
        lb[self._joint_v] = lo
        ub[self._joint_v] = hi
        problem = qpsolvers.Problem(
            P=p,
            q=lin,
            G=np.vstack(g_in),
            h=np.concatenate(h_in),
            A=np.vstack(a_eq),
            b=np.concatenate(b_eq),
            lb=lb,
            ub=ub,
        )
        return WbcProblem(
            problem=problem,
            nv=nv,
            support=tuple(ref.support),
            torque_map=(tau_map, tau0),
            motor_map=(s_map, s0),
            motor_limit=self._motor_limit,
            tasks=task_list,
        )
