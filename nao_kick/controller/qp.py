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

The QP is built here (a :class:`~.problem.WbcProblem`, inspectable as a :class:`qpsolvers.Problem`) and solved in
:mod:`.wbc`.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from nao_kick.controller.ankle_stop import ankle_stop_target
from nao_kick.controller.config import ControllerConfig
from nao_kick.controller.dynamics import DynamicsTerms
from nao_kick.controller.problem import RowLayout, TickReference, WbcProblem
from nao_kick.robot import COUPLED_JOINTS, SOLE_FRAMES, Robot

INF = 1e9  # bound used for "unbounded" (finite for every backend)
_ZERO = np.zeros(1)  # the last entry of a tick's source vector: the constant rows' entries gather it
#: Feedback on the hip yaw-pitch coupling error ``e = q_R - q_L``: ``e_dd = -HIP_COUPLING_KP e - HIP_COUPLING_KD
#: e_dot`` ([1/s^2], [1/s]), critically damped at 20 rad/s, so that a residual error decays within a few ticks.
HIP_COUPLING_KP = 400.0
HIP_COUPLING_KD = 40.0


def index_view(index: np.ndarray) -> slice | np.ndarray:
    """``index`` as a slice where its entries are consecutive (a view instead of a gather), else as it is."""
    if index.size and np.array_equal(index, np.arange(index[0], index[0] + index.size)):
        return slice(int(index[0]), int(index[0]) + index.size)
    return index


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
        # The joints' entries of v and q (slices where contiguous, as in the robot file: views, no gathers).
        self._joint_v = index_view(np.array([robot.idx_v(n) for n in robot.joint_names]))
        self._q_idx = index_view(np.array([robot.idx_q(n) for n in robot.joint_names]))
        names = list(robot.joint_names)
        il, ir = names.index(COUPLED_JOINTS[0]), names.index(COUPLED_JOINTS[1])
        motors = [n for n in names if n != COUPLED_JOINTS[1]]
        self._motor_joint = np.array([names.index(n) for n in motors])  # each motor's joint (tau row)
        # One motor drives both hip yaw-pitch joints: its torque is u = tau_L + tau_R.
        self._shared_motor = motors.index(COUPLED_JOINTS[0])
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
        self._neg_v_limit = -self._v_limit
        self._q_limits = np.stack([robot.q_lower, robot.q_upper])
        self._v_limits = np.stack([self._neg_v_limit, self._v_limit])
        self._ir_v = robot.idx_v(COUPLED_JOINTS[1])
        self._nv = nv
        # Wrench cone rows per sole, without and with the unloading bound f_z <= fz_max (last row).
        self._cones = {side: _wrench_cone(config, side, np.inf) for side in ("left", "right")}
        self._cones_capped = {side: _wrench_cone(config, side, 0.0) for side in ("left", "right")}
        self._iq_coupled = (robot.idx_q(COUPLED_JOINTS[1]), robot.idx_q(COUPLED_JOINTS[0]))
        self._posture_rows = np.zeros((nv - 6, nv))  # the posture task selects the joint accelerations
        self._posture_rows[np.arange(nv - 6), np.arange(nv)[self._joint_v]] = 1.0
        self._joint_diag = index_view(np.arange(nv)[self._joint_v])
        self._layouts: dict[tuple, RowLayout] = {}
        # The tasks of the cost in their order, without and with a swinging foot, and their weights (k, 1, 1).
        c = config
        self._task_names = {False: ("com", "torso"), True: ("kick", "kick_rot", "com", "torso")}
        # Per kicking sole: its ankle roll's entry of q and the range the foot's orientation target may ask of it.
        self._ankle_stop = None
        if config.ankle_stop_margin is not None:
            m, self._ankle_stop = config.ankle_stop_margin, {}
            for side, frame in SOLE_FRAMES.items():
                joint = f"{side[0].upper()}AnkleRoll"
                j = names.index(joint)
                self._ankle_stop[frame] = (robot.idx_q(joint), robot.q_lower[j] + m, robot.q_upper[j] - m)
        self._task_weights = {
            False: np.array([c.w_com, c.w_torso])[:, None, None],
            True: np.array([c.w_kick, c.w_kick_rot, c.w_com, c.w_torso])[:, None, None],
        }

    def acceleration_bounds(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint acceleration bounds ``(24,), (24,)`` [rad/s^2] that respect position and velocity limits.

        Position limits hold over ``limit_horizon`` under constant acceleration; velocity limits hold at
        the end of the tick. Where the state already breaks a limit the two bounds can cross; then both
        become the bound that pulls back towards the admissible set.
        """
        h, h2, dt = self.cfg.limit_horizon, self.cfg.limit_horizon**2, self.cfg.dt
        qj, vj = q[self._q_idx], v[self._joint_v]
        position = 2 * (self._q_limits - qj - vj * h) / h2  # rows: lower, upper
        velocity = (self._v_limits - vj) / dt
        lo = np.maximum(position[0], velocity[0])
        hi = np.minimum(position[1], velocity[1])
        crossed = lo > hi
        if crossed.any():
            mid = np.where(qj > 0.5 * (self.robot.q_lower + self.robot.q_upper), hi, lo)
            lo = np.where(crossed, mid, lo)
            hi = np.where(crossed, mid, hi)
        return lo, hi

    def _layout(self, support: tuple[str, ...], capped: tuple[bool, ...]) -> RowLayout:
        """The row layout of a support state (cached): constant rows and bounds written once.

        Inequality rows: the motor limits (stall torque and torque-speed line, each bounded on both sides),
        then each support sole's wrench cone (bounded above). Equality rows: the floating base's equations of
        motion, each support sole's zero acceleration, the hip coupling, and in ``strict`` balance the zero
        horizontal wrench of each sole.
        """
        key = (support, capped)
        layout = self._layouts.get(key)
        if layout is not None:
            return layout
        cfg, nv, nm = self.cfg, self.robot.nv, len(self.motor_names)
        nc = len(support)
        n = nv + 6 * nc
        cones = []
        if cfg.balance != "fixed":
            for c, cap in zip(support, capped, strict=True):
                side = "left" if c.startswith("l") else "right"
                cones.append((self._cones_capped if cap else self._cones)[side])
        n_ineq = 2 * nm + sum(g.shape[0] for g, _ in cones)
        n_strict = 4 * nc if cfg.balance == "strict" else 0
        n_eq = 6 + 6 * nc + 1 + n_strict
        rows = np.zeros((n_ineq + n_eq, n))
        upper = np.zeros(n + n_ineq + n_eq)
        lower = np.full(n + n_ineq + n_eq, -1e30)
        r = 2 * nm
        cap_bounds = []  # where each capped sole's f_z <= fz_max bound sits in ``upper`` (its cone's last row)
        for i, (gw, hw) in enumerate(cones):
            rows[r : r + gw.shape[0], nv + 6 * i : nv + 6 * i + 6] = gw
            upper[n + r : n + r + gw.shape[0]] = hw
            r += gw.shape[0]
            if capped[i]:
                cap_bounds.append((support[i], n + r - 1))
        eq = n_ineq + 6 + 6 * nc
        rows[eq, :nv] = self._coupling
        for i in range(n_strict // 4):
            start = nv + 6 * i
            rows[eq + 1 + 4 * i + np.arange(4), [start, start + 1, start + 3, start + 4]] = 1.0
        sense = np.zeros(n + n_ineq + n_eq, dtype=np.intc)
        sense[n + n_ineq :] = 5  # equality rows (daqp's convention)
        # Where each entry of the rows comes from in the tick's source vector [M (n_v^2), J_c, -J_c, 0].
        nj = 6 * nc
        jac = nv * nv + np.arange(nj * nv).reshape(nj, nv)
        motion = np.hstack([np.arange(nv * nv).reshape(nv, nv), (jac + nj * nv).T])  # [M, -J_c^T]
        source = np.full(rows.shape, nv * nv + 2 * nj * nv)
        source[:nm] = source[nm : 2 * nm] = motion[self._motor_v]
        source[n_ineq : n_ineq + 6] = motion[:6]
        source[n_ineq + 6 : n_ineq + 6 + nj, :nv] = jac
        shared = np.concatenate([self._shared_motor * n + np.arange(n), (nm + self._shared_motor) * n + np.arange(n)])
        constant = rows.copy()
        constant[nm + np.arange(nm), self._motor_v] += self._motor_slope * cfg.dt  # the line's fall over a tick
        # P's diagonal terms: the posture task's (on the joints' accelerations), then the regularisation's.
        posture_diagonal = np.zeros(n)
        posture_diagonal[self._joint_diag] = cfg.w_posture
        regular_diagonal = np.r_[np.full(nv, cfg.w_qdd), np.full(n - nv, cfg.w_force)]
        layout = RowLayout(
            n, n_ineq, 2 * nm, n_eq, rows, lower, upper, sense, tuple(cap_bounds),
            source=source, shared_rows=shared, shared_source=np.tile(motion[self._ir_v], 2), constant=constant,
            torque_source=motion[self._joint_v], cost_diagonal=(posture_diagonal, regular_diagonal),
        )  # fmt: skip
        self._layouts[key] = layout
        return layout

    def kick_rotation_target(self, terms: DynamicsTerms, ref: TickReference) -> np.ndarray:
        """The swinging foot's orientation target ``(3, 3)`` (world) of a tick.

        ``ref.kick_rotation``, or where the ankle's roll range cannot hold the foot there, the target at the
        ankle's stop (:mod:`.ankle_stop`).
        """
        if self._ankle_stop is None or not ref.roll_at_ankle_stop:
            return ref.kick_rotation
        iq, lo, hi = self._ankle_stop[ref.kick_frame]
        foot = terms.frames[ref.kick_frame].placement.rotation
        return ankle_stop_target(ref.kick_rotation, foot, terms.q[iq], lo, hi)

    def build(self, terms: DynamicsTerms, ref: TickReference) -> WbcProblem:
        """Assemble the QP of one tick.

        The constraint rows are written into a copy of the support state's cached :class:`RowLayout`
        (only the blocks that change with the state).

        Args:
            terms: Dynamics at the measured state.
            ref: Task references for this tick.

        Returns:
            The problem and its read-out maps.

        """
        cfg = self.cfg
        nv = self._nv
        support = tuple(ref.support)
        nc = len(support)
        q, v = terms.q, terms.v
        m, hvec = terms.mass_matrix, terms.nonlinear
        caps = (
            tuple(math.isfinite(ref.normal_force_max.get(c, math.inf)) for c in support)
            if ref.normal_force_max
            else (False,) * nc
        )
        lay = self._layout(support, caps)
        n, ni = lay.n, lay.n_ineq
        upper, lower = lay.upper.copy(), lay.lower.copy()

        # The constraint rows are entries of [M, -J_c^T] (equations of motion M q_dd + h = S^T tau + J_c^T w,
        # whose joint rows give the torques) and of J_c (support soles do not accelerate), gathered at once
        # from one vector by the layout's indices, plus the layout's constant rows.
        jc = np.concatenate([terms.frames[c].jacobian_local for c in support])  # (6 nc, n_v)
        source = np.concatenate((m.ravel(), jc.ravel(), (-jc).ravel(), _ZERO))
        rows = source[lay.source]
        rows.reshape(-1)[lay.shared_rows] += source[lay.shared_source]  # the shared hip motor: the pair's sum
        rows += lay.constant
        tau_map = source[lay.torque_source]
        tau0 = hvec[self._joint_v]
        b_eq = upper[n + ni :]
        b_eq[:6] = -hvec[:6]
        # Support soles do not accelerate (damping of residual velocity against drift), sole by sole.
        drift = np.concatenate([terms.frames[c].drift_local for c in support])
        sole_v = (jc.reshape(nc, 6, nv) @ v).reshape(-1)
        b_eq[6 : 6 + 6 * nc] = -drift - cfg.contact_kd * sole_v
        # Coupled hip yaw-pitch: q_dd_R - q_dd_L = -kp e - kd e_dot (its row is in the layout).
        e = q[self._iq_coupled[0]] - q[self._iq_coupled[1]]
        ed = self._coupling @ v
        b_eq[6 + 6 * nc] = -HIP_COUPLING_KP * e - HIP_COUPLING_KD * ed

        # Motor torque limits: the stall torque, and the torque-speed line at the velocity of now and of the
        # end of the tick (w + q_dd dt, linear in q_dd).
        nm = len(self.motor_names)
        s_map = rows[:nm]  # a motor's torque is its joint's, the shared hip motor's the sum of the pair's
        s0 = tau0[self._motor_joint]
        s0[self._shared_motor] += tau0[self._ir]
        w = v[self._motor_v]
        line_up = self._motor_limit - self._motor_slope * w  # the line at w: the most torque along w
        line_down = self._motor_limit + self._motor_slope * w  # the most torque against w (of -tau)
        upper[n : n + nm] = np.minimum(self._motor_limit, line_up) - s0
        lower[n : n + nm] = -(np.minimum(self._motor_limit, line_down) + s0)
        upper[n + nm : n + 2 * nm] = line_up - s0
        lower[n + nm : n + 2 * nm] = -(line_down + s0)
        # Support wrenches: the cones are in the layout; an unloading foot's cap is the bound f_z <= fz_max.
        for c, i in lay.cap_bounds:
            upper[i] = ref.normal_force_max[c]

        # Tasks (weighted least squares) on q_dd, three rows each: J (k, 3, n_v), b (k, 3), weights (k,).
        names = self._task_names[ref.kick_frame is not None]
        jac = np.empty((len(names), 3, nv))
        rhs = np.empty((len(names), 3))
        if ref.kick_frame is not None:
            ft = terms.frames[ref.kick_frame]
            jac[:2] = ft.jacobian_world.reshape(2, 3, nv)  # kick position, kick orientation
            rhs[0] = (
                ref.kick_acceleration
                + cfg.kick_kp * (ref.kick_position - ft.placement.translation)
                + cfg.kick_kd * (ref.kick_velocity - ft.velocity_world[:3])
            ) - ft.drift_world[:3]
            target = self.kick_rotation_target(terms, ref)
            alpha = cfg.foot_rot_kp * _rotation_error(target, ft.placement.rotation) - (
                cfg.foot_rot_kd * ft.velocity_world[3:]
            )
            rhs[1] = alpha - ft.drift_world[3:]
        c_des = (
            ref.com_acceleration
            + cfg.com_kp * (ref.com_position - terms.com)
            + cfg.com_kd * (ref.com_velocity - terms.com_velocity)
        )
        jac[-2] = terms.com_jacobian
        rhs[-2] = c_des - terms.com_drift
        tt = terms.frames["torso"]
        alpha = cfg.torso_kp * _rotation_error(ref.torso_rotation, tt.placement.rotation) - (
            cfg.torso_kd * tt.velocity_world[3:]
        )
        jac[-1] = tt.jacobian_world[3:]
        rhs[-1] = alpha - tt.drift_world[3:]
        # The posture task selects the joint rows of q_dd: it adds to the diagonal only.
        post = cfg.posture_kp * (ref.posture - q[self._q_idx]) - cfg.posture_kd * v[self._joint_v]

        p = np.zeros((n, n))
        lin = np.zeros(n)
        weighted_t = (self._task_weights[ref.kick_frame is not None] * jac).transpose(0, 2, 1)  # (k, n_v, 3)
        np.sum(weighted_t @ jac, axis=0, out=p[:nv, :nv])  # the tasks' sum of w J^T J, in the tasks' order
        lin[:nv] = -np.sum(weighted_t @ rhs[:, :, None], axis=0)[:, 0]
        diag = p.reshape(-1)[:: n + 1]  # a view of P's diagonal
        diag += lay.cost_diagonal[0]  # w_posture on the joints' accelerations
        lin[self._joint_v] -= cfg.w_posture * post
        diag += lay.cost_diagonal[1]  # w_qdd on q_dd, w_force on the wrenches
        lo, hi = self.acceleration_bounds(q, v)
        lower[:n] = -INF
        upper[:n] = INF
        lower[self._joint_v] = lo
        upper[self._joint_v] = hi
        return WbcProblem(
            cost=(p, lin),
            constraints=(rows, lower, upper, lay.sense),
            n_ineq=ni,
            n_two_sided=lay.n_two_sided,
            nv=nv,
            support=support,
            torque_map=(tau_map, tau0),
            motor_map=(s_map, s0),
            motor_limit=self._motor_limit,
            task_names=names,
            task_jacobians=jac,
            task_targets=rhs,
            posture=(self._posture_rows, post),
        )
