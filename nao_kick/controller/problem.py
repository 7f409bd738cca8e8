"""What one tick's whole-body QP is: the task references it is built from and the problem with its read-out.

:class:`TickReference` is the tick's input (world frame); :class:`WbcProblem` the QP in daqp's dense layout
(also posed as a :class:`qpsolvers.Problem`) with the maps from a solution to torques, motor torques and
task residuals. :mod:`.qp` builds it, :mod:`.wbc` solves it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import qpsolvers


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
        roll_at_ankle_stop: Whether the swinging foot's orientation target may roll with the shank where its
            ankle's roll range cannot hold it at ``kick_rotation`` (``ControllerConfig.ankle_stop_margin``):
            a kick's swing; a step's foot must land flat.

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
    roll_at_ankle_stop: bool = True


@dataclass(frozen=True)
class RowLayout:
    """The rows of one support state's QP that do not change from tick to tick (built once per support state).

    Attributes:
        n: Number of variables.
        n_ineq: Number of inequality rows (the first ``n_two_sided`` bounded on both sides).
        n_two_sided: Number of two-sided inequality rows.
        n_eq: Number of equality rows.
        rows: Constraint matrix ``(n_ineq + n_eq, n)`` with its constant rows written.
        lower: Lower bounds ``(n + n_ineq + n_eq,)`` with the constant entries written.
        upper: Upper bounds, the same.
        sense: daqp's row types ``(n + n_ineq + n_eq,)`` (0 inequality, 5 equality).
        cap_bounds: ``(sole frame, index into upper)`` of each unloading sole's normal-force cap.
        source: Index ``(n_ineq + n_eq, n)`` of each entry of the rows in a tick's source vector
            ``[M (n_v^2), J_c (6 n_c n_v), -J_c, 0]`` (the constant entries gather the 0).
        shared_rows: Flat indices of the shared hip motor's two rows, to which ``shared_source`` adds.
        shared_source: Index of the coupled joint's row of ``[M, -J_c^T]`` in the source, once per row.
        constant: The rows' constant part ``(n_ineq + n_eq, n)``: ``rows`` plus the torque-speed lines' fall.
        torque_source: Index ``(24, n)`` of the joint torque map ``[M, -J_c^T]`` (joint rows) in the source.
        cost_diagonal: What P's diagonal ``(n,)`` adds, in this order: the posture task's ``w_posture`` on the
            joints' accelerations, then ``w_qdd`` on ``q_dd`` and ``w_force`` on the wrenches.

    """

    n: int
    n_ineq: int
    n_two_sided: int
    n_eq: int
    rows: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    sense: np.ndarray
    cap_bounds: tuple[tuple[str, int], ...]
    source: np.ndarray
    shared_rows: np.ndarray
    shared_source: np.ndarray
    constant: np.ndarray
    torque_source: np.ndarray
    cost_diagonal: tuple[np.ndarray, np.ndarray]


@dataclass(frozen=True)
class WbcProblem:
    """One tick's QP and how to read its solution.

    The QP is ``min 1/2 x^T P x + c^T x`` subject to ``lower <= [x; C x] <= upper``, in the dense layout that
    daqp takes as it is: the first ``n`` entries of ``lower`` / ``upper`` bound ``x``, then come ``n_ineq``
    inequality rows of ``C`` (the first ``n_two_sided`` bounded on both sides, the others ``C x <= upper``
    with ``lower`` at ``-1e30``) and the equality rows (``C x = upper``, ``sense`` 5). :attr:`problem` poses
    the same QP as a :class:`qpsolvers.Problem` (``G x <= h, A x = b, lb <= x <= ub``, a two-sided row as
    ``+`` and ``-`` rows) for any other backend.

    Attributes:
        cost: ``(P (n, n), c (n,))``.
        constraints: ``(C (n_ineq + n_eq, n), lower (n + n_ineq + n_eq,), upper (same), sense (same,) int)``.
        n_ineq: Number of inequality rows of ``C``.
        n_two_sided: How many of them (the first) are bounded on both sides.
        nv: Number of generalised accelerations.
        support: Support sole frames, in the order of their wrenches in ``x``.
        torque_map: ``(T, t0)`` with joint torques ``tau (24,) = T @ x + t0`` in ``robot.joint_names`` order.
        motor_map: ``(S, s0)`` with motor torques ``(23,) = S @ x + s0`` (the coupled pair summed).
        motor_limit: Motor torque bounds used ``(23,)`` [N m].
        task_names: The three-row tasks of the cost, in the order of ``task_jacobians``.
        task_jacobians: ``(k, 3, n_v)``: each task's ``J``; the QP minimises the weighted ``|J q_dd - b|^2``.
        task_targets: ``(k, 3)``: each task's ``b``.
        posture: The posture task ``(J (24, n_v), b (24,))`` (it selects the joint accelerations).

    """

    cost: tuple[np.ndarray, np.ndarray]
    constraints: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    n_ineq: int
    n_two_sided: int
    nv: int
    support: tuple[str, ...]
    torque_map: tuple[np.ndarray, np.ndarray]
    motor_map: tuple[np.ndarray, np.ndarray]
    motor_limit: np.ndarray
    task_names: tuple[str, ...]
    task_jacobians: np.ndarray
    task_targets: np.ndarray
    posture: tuple[np.ndarray, np.ndarray]

    @cached_property
    def tasks(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Named tasks on the accelerations ``name -> (J (k, n_v), b (k,))``, the posture's last."""
        rows = dict(zip(self.task_names, zip(self.task_jacobians, self.task_targets, strict=True), strict=True))
        rows["posture"] = self.posture
        return rows

    @cached_property
    def problem(self) -> qpsolvers.Problem:
        """The same QP as a :class:`qpsolvers.Problem` (one-sided rows: ``C x <= upper``, ``-C x <= -lower``)."""
        (p, c), (rows, lower, upper, _) = self.cost, self.constraints
        n, ni, nt = self.n_variables, self.n_ineq, self.n_two_sided
        g, h = [], []
        for k in range(0, nt, nt // 2):  # the stall-torque rows, then the torque-speed rows
            both = slice(k, k + nt // 2)
            g += [rows[both], -rows[both]]
            h += [upper[n:][both], -lower[n:][both]]
        g.append(rows[nt:ni])
        h.append(upper[n + nt : n + ni])
        return qpsolvers.Problem(
            P=p, q=c, G=np.vstack(g), h=np.concatenate(h), A=rows[ni:], b=upper[n + ni :], lb=lower[:n], ub=upper[:n]
        )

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
