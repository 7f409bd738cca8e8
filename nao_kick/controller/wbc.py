"""The whole-body controller: one QP per tick, joint position targets for NAO's servos."""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import daqp
import numpy as np
import qpsolvers
import scipy.sparse

from nao_kick.controller.config import ControllerConfig
from nao_kick.controller.dynamics import DynamicsEvaluator, DynamicsTerms
from nao_kick.controller.errors import InvalidState, QPFailure
from nao_kick.controller.qp import INF, QPBuilder, TickReference, WbcProblem, index_view
from nao_kick.robot import COUPLED_JOINTS, LEG_JOINTS, SOLE_FRAMES, Robot

#: Backends that take the QP's matrices in CSC form only (qpsolvers converts, and warns, otherwise), and read
#: an infinite bound as none: the builder's finite stand-in (:data:`~.qp.INF`) would be a constraint to them, and
#: clarabel's interior point declares some feasible ticks infeasible on it.
SPARSE_SOLVERS = frozenset({"osqp", "clarabel"})


def _sparse(problem: qpsolvers.Problem) -> qpsolvers.Problem:
    """``problem`` with its matrices ``P``, ``G``, ``A`` in CSC form and its bounds at :data:`~.qp.INF` infinite."""
    lb = np.where(problem.lb <= -INF, -np.inf, problem.lb)
    ub = np.where(problem.ub >= INF, np.inf, problem.ub)
    return qpsolvers.Problem(
        P=scipy.sparse.csc_matrix(problem.P), q=problem.q, G=scipy.sparse.csc_matrix(problem.G), h=problem.h,
        A=scipy.sparse.csc_matrix(problem.A), b=problem.b, lb=lb, ub=ub,
    )  # fmt: skip


def _all_finite(x: np.ndarray) -> bool:
    """Whether every entry of the vector ``x`` is finite.

    A finite sum of squares has finite entries only (no cancellation): one product for the common case; the
    entries are checked one by one only where it overflows or is not finite.
    """
    return math.isfinite(x @ x) or bool(np.isfinite(x).all())


@dataclass(frozen=True)
class Command:
    """The controller's output for one tick.

    Attributes:
        joint_targets: Position targets ``(24,)`` [rad] in ``robot.joint_names`` order (the coupled
            ``RHipYawPitch`` entry equals ``LHipYawPitch``'s; it has no servo of its own).
        torques: Joint torques ``(24,)`` [N m] of the QP solution.
        accelerations: ``q_dd`` ``(n_v,)``.
        wrenches: Support wrenches ``(6,)`` per sole frame (sole axes, at the sole point).
        solve_time_s: Build + solve time of the QP [s] (wall clock).
        terms: The dynamics the QP was built from.
        qp: The QP that was solved.
        solver: The backend whose solution this is (``ControllerConfig.fallback_solver`` where the main one
            found none).

    """

    joint_targets: np.ndarray
    torques: np.ndarray
    accelerations: np.ndarray
    wrenches: dict[str, np.ndarray]
    solve_time_s: float
    terms: DynamicsTerms
    qp: WbcProblem
    solver: str = "daqp"

    def cop(self, frame: str) -> np.ndarray | None:
        """Centre of pressure ``(2,)`` [m] of a support sole in its own axes (``None`` if unloaded)."""
        w = self.wrenches.get(frame)
        if w is None or w[2] <= 1e-6:
            return None
        return np.array([-w[4] / w[2], w[3] / w[2]])


class WholeBodyController:
    """Balanced whole-body inverse dynamics for the NAO V5 (numpy + pinocchio + qpsolvers).

    Args:
        robot: Pinocchio robot from the one robot file.
        config: Gains, weights, limits, solver.

    """

    def __init__(self, robot: Robot, config: ControllerConfig | None = None) -> None:
        self.robot = robot
        self.config = config or ControllerConfig()
        self.evaluate = DynamicsEvaluator(robot, (*SOLE_FRAMES.values(), "torso"))
        self.builder = QPBuilder(robot, self.config)
        names = robot.joint_names
        self._jq = index_view(np.array([robot.idx_q(n) for n in names]))
        self._jv = index_view(np.array([robot.idx_v(n) for n in names]))
        self._kp = np.array([robot.servos[COUPLED_JOINTS[0] if n == COUPLED_JOINTS[1] else n].kp for n in names])
        self._kv = np.array([robot.servos[COUPLED_JOINTS[0] if n == COUPLED_JOINTS[1] else n].kv for n in names])
        self._kv_compensated = self.config.damping_compensation * self._kv
        self._il = names.index(COUPLED_JOINTS[0])
        self._ir = names.index(COUPLED_JOINTS[1])
        self._reference: tuple[np.ndarray, np.ndarray] | None = None
        self._nq, self._nv = robot.nq, robot.nv
        # Weight of the measurement per joint in the servo reference, keyed by the swinging sole's frame
        # (None: double support): measured_blend for the limbs in the air, measured_blend_support for the
        # legs on the floor (with the shared hip motor).
        on_floor = {side: np.isin(names, LEG_JOINTS[side] + COUPLED_JOINTS) for side in LEG_JOINTS}
        air, support = self.config.measured_blend, self.config.measured_blend_support
        self._measured_weight = {
            None: np.where(on_floor["left"] | on_floor["right"], support, air),
            SOLE_FRAMES["left"]: np.where(on_floor["right"], support, air),
            SOLE_FRAMES["right"]: np.where(on_floor["left"], support, air),
        }

    def reset(self) -> None:
        """Forget the servo reference: the next tick's targets are built on the measured joint state."""
        self._reference = None

    def check_state(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Validate a measured state (shapes ``(n_q,)``, ``(n_v,)``, finite); return float copies."""
        q = np.array(q, dtype=float)
        v = np.array(v, dtype=float)
        if q.shape != (self._nq,) or v.shape != (self._nv,):
            raise InvalidState(f"state shapes {q.shape}, {v.shape}; expected ({self._nq},), ({self._nv},)")
        if not (_all_finite(q) and _all_finite(v)):
            raise InvalidState("state contains NaN or inf")
        return q, v

    def solve(self, wbc: WbcProblem) -> tuple[np.ndarray, str]:
        """Solve a built QP with ``config.solver``, else with ``config.fallback_solver``.

        Returns:
            The solution ``(n,)`` and the backend that found it.

        Raises:
            QPFailure: Neither backend found a finite solution (the main one's failure is reported).

        """
        try:
            return self.solve_with(wbc, self.config.solver), self.config.solver
        except QPFailure as failure:
            fallback = self.config.fallback_solver
            if fallback is None or fallback == self.config.solver:
                raise
            try:
                return self.solve_with(wbc, fallback), fallback
            except QPFailure:
                raise failure from None

    @staticmethod
    def solve_with(wbc: WbcProblem, solver: str) -> np.ndarray:
        """Solve a built QP with one backend; raise :class:`QPFailure` unless a finite solution was found.

        daqp takes the problem's dense layout as it is; any other backend goes through qpsolvers with
        :attr:`WbcProblem.problem`, its matrices in CSC form for the backends that take no other
        (:data:`SPARSE_SOLVERS`). What a backend warns of is not printed but named in the failure.
        """
        try:
            if solver == "daqp":  # every tick: nothing around the call
                (p, c), (rows, lower, upper, sense) = wbc.cost, wbc.constraints
                x, _, exitflag, _ = daqp.solve(p, c, rows, upper, lower, sense)
                found = exitflag > 0
            else:
                problem = wbc.problem
                if solver in SPARSE_SOLVERS:
                    problem = _sparse(problem)
                with warnings.catch_warnings(record=True) as said:
                    warnings.simplefilter("always")
                    solution = qpsolvers.solve_problem(problem, solver=solver)
                x, found = solution.x, solution.found
        except Exception as exc:  # a backend error is a failure of this tick, reported as such
            raise QPFailure(solver, f"{type(exc).__name__}: {exc}") from exc
        if not found or x is None:
            status = f"exit flag {exitflag}" if solver == "daqp" else "; ".join(str(w.message) for w in said)
            raise QPFailure(solver, f"no solution found (infeasible or not converged; {status or 'no status'})")
        x = np.asarray(x)
        if not np.isfinite(x).all():
            raise QPFailure(solver, "non-finite solution")
        return x

    def step(self, q: np.ndarray, v: np.ndarray, ref: TickReference) -> Command:
        """Compute one tick's command.

        Args:
            q: Measured configuration ``(n_q,)``.
            v: Measured velocity ``(n_v,)``.
            ref: Task references of this tick (world frame).

        Returns:
            The command.

        Raises:
            InvalidState: Bad measured state.
            QPFailure: The QP could not be solved (the caller falls back to a safe stance).

        """
        t0 = time.perf_counter()
        q, v = self.check_state(q, v)
        try:
            tracked = ("torso",) if ref.kick_frame is None else (ref.kick_frame, "torso")
            terms = self.evaluate(q, v, local=ref.support, world=tracked)
            wbc = self.builder.build(terms, ref)
            x, solver = self.solve(wbc)
            qdd = wbc.accelerations(x)
            tau = wbc.torques(x)
            qj, vj = self.servo_reference(q, v, ref.kick_frame)
            aj = qdd[self._jv]
            targets = self.joint_targets(qj, vj, aj, tau)
        except Exception:
            self._reference = None  # after a failed tick the next one starts from the measurement
            raise
        dt = self.config.dt
        self._reference = (qj + vj * dt + aj * dt**2 / 2, vj + aj * dt)
        elapsed = time.perf_counter() - t0
        return Command(targets, tau, qdd, wbc.wrenches(x), elapsed, terms, wbc, solver)

    def servo_reference(self, q: np.ndarray, v: np.ndarray, kick_frame: str | None) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles ``(24,)`` [rad] and velocities ``(24,)`` [rad/s] the servo targets are built on.

        ``beta * measured + (1 - beta) * integrated``, the integrated reference being the last tick's
        reference advanced by its QP accelerations over one tick (the motion the controller commanded), with
        ``beta = ControllerConfig.measured_blend`` for the limbs in the air (arms, head and, in single
        support, the swinging leg but the shared hip yaw-pitch motor) and
        ``ControllerConfig.measured_blend_support`` for the legs on the floor.

        The measured state alone closes a loop through the servo stiffness that an actuation latency of
        whole ticks makes neutral: a servo that settles within a tick repeats the angle of ``d`` ticks ago,
        and any positive velocity feedback tips it into ringing with a period of ``d + 1`` ticks. The light
        foot, forearm and hand settle within a tick and ring first. On the legs on the floor the servo's
        pull to a reference adds torques the QP's balance constraints never saw, so they keep more of the
        measurement. Before the first tick and after a failed one the reference is the measurement.

        Args:
            q: Measured configuration ``(n_q,)``.
            v: Measured velocity ``(n_v,)``.
            kick_frame: The swinging sole's frame, or ``None`` (double support).

        """
        qj, vj = q[self._jq], v[self._jv]
        if self._reference is None or self.config.measured_blend == self.config.measured_blend_support == 1.0:
            return qj, vj
        q_ref, v_ref = self._reference
        w = self._measured_weight[kick_frame]
        return w * qj + (1 - w) * q_ref, w * vj + (1 - w) * v_ref

    def joint_targets(self, qj: np.ndarray, vj: np.ndarray, aj: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Servo position targets ``(24,)`` from the tick's joint accelerations and torques.

        Without feed-forward (the thesis's output) the target is the joint angle reached by integrating
        ``q_dd`` over the tick. With feed-forward, the target is chosen so that the servo's PD law
        ``u = kp (target - q) - kv q_dot`` applies on average over the tick the QP torque, if the joint
        follows the reference motion ``q(t) = q + v t + q_dd t^2 / 2``:
        ``target = q + v dt/2 + q_dd dt^2/6 + (tau + kv (v + q_dd dt/2)) / kp``. The lead ``v dt/2`` is
        scaled by ``velocity_lead``: built on the measured velocity it is, through the servo stiffness, a
        positive velocity feedback that the actuation latency delays.
        The coupled joint's servo drives both hip yaw-pitch joints with ``tau_L + tau_R``.

        Args:
            qj: Joint angles ``(24,)`` [rad] of the servo reference (:meth:`servo_reference`), in
                ``robot.joint_names`` order.
            vj: Joint velocities ``(24,)`` [rad/s] of the reference.
            aj: Joint accelerations ``(24,)`` [rad/s^2] of the QP solution.
            tau: Joint torques ``(24,)`` [N m] of the QP solution.

        Returns:
            The targets ``(24,)`` [rad].

        Raises:
            QPFailure: Non-finite targets.

        """
        dt = self.config.dt
        if not self.config.torque_feedforward:
            target = qj + vj * dt + 0.5 * aj * dt**2
        else:
            motor_tau = tau.copy()
            motor_tau[self._il] = tau[self._il] + tau[self._ir]
            kv = self._kv_compensated
            lead = self.config.velocity_lead * vj * dt / 2
            target = qj + lead + aj * dt**2 / 6 + (motor_tau + kv * (vj + aj * dt / 2)) / self._kp
        target[self._ir] = target[self._il]
        if not _all_finite(target):
            raise QPFailure(self.config.solver, "non-finite joint targets")
        return target
