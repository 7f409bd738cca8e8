"""What a simulated kick is measured by: tracking, slip, tilt, centre of pressure, falls, the ball's exit.

Everything here is read from MuJoCo (contact forces, site poses, the ball's state), not from the
controller's own numbers, so that the controller is judged by an independent measurement.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

import numpy as np

from nao_kick.outcome import KickOutcome, requested_direction_deg
from nao_kick_env.measure import tilt_deg

if TYPE_CHECKING:
    from nao_kick_env.runner import KickSimulation


def fallen(sim: KickSimulation) -> bool:
    """Whether the robot is down: torso below ``fall_height`` or tilted past ``fall_tilt_deg``, or off its feet."""
    cfg = sim.config
    torso_height, torso_rot = sim.torso_pose()
    return bool(
        torso_height < cfg.fall_height
        or tilt_deg(torso_rot) > cfg.fall_tilt_deg
        or sim.contacts.non_foot_floor_contact(sim.data)
    )


class KickMetrics:
    """Per-tick and per-timestep measurements of one kick, and the kick's result.

    Attributes:
        fell: Whether the robot fell (torso low or tilted, or a non-foot floor contact).
        track_err: Kick sole distance to the plan at each single-support tick [m].
        max_slip: Largest horizontal drift of the support sole from its start [m].
        max_support_tilt: Largest tilt of the support sole [deg].
        min_cop_margin: Smallest distance of the CoP inside the support polygon [m] (``-inf``: airborne).
        cop_trace: ``(t [s], support, x [m], y [m], margin [m])`` per tick (world).
        foot_trace: ``(t [s], sole (3,) [m], planned sole (3,) [m])`` per plan tick (kick frame).
        ball_touched: Whether the robot touched the ball.
        ball_out_velocity: Ball velocity ``(3,)`` [m/s, world] when the contact ended, or ``None``.
        impact_foot_velocity: Kick sole velocity ``(3,)`` [m/s, world] at the first contact, or ``None``.
        impact_time: Simulation time of the first contact [s], or ``None``.
        max_speed_ratio: Largest joint speed over its motor's no-load speed, over the kick's ticks.
        max_speed_joint: The joint where it was reached.
        joint_trace: ``(t [s], joint velocities (24,) [rad/s], servo torques (n_u,) [N m])`` per tick, joints in
            ``nao_kick.robot.JOINT_NAMES`` order, servos in MuJoCo's actuator order.

    """

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        """Forget every measurement (a new kick starts)."""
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
        self.max_speed_ratio = 0.0
        self.max_speed_joint: str | None = None
        self.joint_trace: list[tuple[float, np.ndarray, np.ndarray]] = []
        self.wall_start = time.perf_counter()

    def on_tick(self, sim: KickSimulation, start_soles: dict[str, np.ndarray]) -> None:
        """Measure the state at the start of a tick against plan sample ``sim.phase_tick``.

        Args:
            sim: The simulation (its plan, state and contacts).
            start_soles: Sole points at the start of the kick ``{side: (3,)}`` [m, world] (for the slip).

        """
        plan, k = sim.plan, sim.phase_tick
        if plan is None or k < 0:
            return
        d, frame = sim.data, sim.frame
        support = sim.support_at(k)
        if k < sim.plan_length:
            p = sim.sole_position(plan.kick_foot)
            desired = frame.to_world(plan.position[k])
            self.foot_trace.append((k * sim.dt, frame.to_kick(p), plan.position[k].copy()))
            if support != "double":
                self.track_err.append(math.dist(p, desired))
        qd = d.qvel[sim.smap.mj_qvel]
        ratio = np.abs(qd) / sim.no_load_speeds
        j = int(np.argmax(ratio))
        if ratio[j] > self.max_speed_ratio:
            self.max_speed_ratio, self.max_speed_joint = float(ratio[j]), sim.smap.names[j]
        self.joint_trace.append((k * sim.dt, qd.copy(), d.actuator_force.copy()))
        side = plan.support_foot
        slip = math.dist(sim.sole_position(side)[:2], start_soles[side][:2])
        self.max_slip = max(self.max_slip, float(slip))
        self.max_support_tilt = max(self.max_support_tilt, tilt_deg(sim.sole_rotation(side)))
        _, cop, margin = sim.support_cop()
        if cop is not None:
            self.cop_trace.append((k * sim.dt, support, float(cop[0]), float(cop[1]), margin))
            self.min_cop_margin = min(self.min_cop_margin, margin)
        else:
            self.min_cop_margin = -np.inf  # the support is carrying nothing: the robot is airborne
        if fallen(sim):
            self.fell = True

    def on_timestep(self, sim: KickSimulation) -> None:
        """Watch the ball's contact after each MuJoCo step: first touch, and its velocity when it leaves."""
        plan = sim.plan
        if plan is None or sim.phase_tick < 0 or plan.ball is None or self.ball_out_velocity is not None:
            return
        touching = sim.contacts.robot_touches_ball(sim.data)
        if touching and not self._touching:
            self.ball_touched = True
            if self.impact_time is None:
                self.impact_time = sim.data.time
                self.impact_foot_velocity = sim.sole_velocity(plan.kick_foot)
        if self._touching and not touching:
            self.ball_out_velocity = sim.ball_velocity()
        self._touching = touching

    def outcome(self, sim: KickSimulation, at_exit: bool = False) -> KickOutcome | None:
        """The kick's outcome (kick frame) against the plan's request; ``None`` before a plan.

        Args:
            sim: The simulation.
            at_exit: Only the ball's velocity as it left the foot counts (a ball still in contact is not yet
                kicked); otherwise a ball still in contact at the end counts with its velocity now.

        """
        plan = sim.plan
        if plan is None:
            return None
        ball_v = self.ball_out_velocity
        if ball_v is None and self.ball_touched and not at_exit:
            ball_v = sim.ball_velocity()  # still in contact at the end: its velocity now
        ball_k = None if ball_v is None else sim.frame.vector_to_kick(ball_v)
        req_dir = requested_direction_deg(plan.kick_velocity)
        return KickOutcome(ball_k, plan.kick_velocity, req_dir, bool(self.fell))

    def result(self, sim: KickSimulation) -> dict:
        """The kick's measured figures (the fields of ``nao-kick kick --json``)."""
        plan, engine = sim.plan, sim.engine
        frame = sim.frame
        out: dict = {"fell": bool(self.fell), "ball_touched": bool(self.ball_touched)}
        outcome = self.outcome(sim)
        if outcome is not None and outcome.touched:
            out["ball_velocity"] = outcome.ball_velocity.tolist()
            out["ball_speed_mps"] = outcome.ball_speed
            out["ball_direction_deg"] = outcome.ball_direction_deg
        else:
            out["ball_velocity"] = None
            out["ball_speed_mps"] = 0.0
            out["ball_direction_deg"] = None
        out["requested_direction_deg"] = None if outcome is None else outcome.requested_direction_deg
        out["requested_speed_mps"] = None if outcome is None else outcome.requested_speed
        out["direction_error_deg"] = None if outcome is None else outcome.direction_error_deg
        ifv = self.impact_foot_velocity
        out["impact_velocity"] = None if ifv is None else frame.vector_to_kick(ifv).tolist()
        out["planned_impact_velocity"] = None if plan is None else plan.impact_velocity.tolist()
        err = np.array(self.track_err) if self.track_err else np.zeros(1)
        out["foot_tracking_rmse_m"] = float(np.sqrt(np.mean(err**2)))
        out["foot_tracking_max_m"] = float(err.max())
        out["support_slip_m"] = float(self.max_slip)
        out["support_tilt_deg"] = float(self.max_support_tilt)
        out["min_cop_margin_m"] = float(self.min_cop_margin) if np.isfinite(self.min_cop_margin) else None
        times = np.array(engine.qp_times) * 1e3 if engine.qp_times else np.zeros(1)
        out["qp_time_ms"] = {
            "median": float(np.median(times)),
            "p99": float(np.percentile(times, 99)),
            "max": float(times.max()),
        }
        out["max_speed_over_no_load"] = float(self.max_speed_ratio)
        out["max_speed_joint"] = self.max_speed_joint
        out["qp_failures"] = int(engine.qp_failures)
        out["qp_fallbacks"] = int(engine.qp_fallbacks)
        out["aborted"] = bool(engine.aborted)
        out["last_error"] = engine.last_error
        out["sim_time_s"] = float(sim.phase_tick * sim.dt)
        out["wall_time_s"] = float(time.perf_counter() - self.wall_start)
        out["kick_foot"] = None if plan is None else plan.kick_foot
        out["plan_impact_time_s"] = None if plan is None else plan.impact_time_s
        out["plan_duration_s"] = None if plan is None else plan.duration_s
        out["plan_solve_time_ms"] = None if plan is None else plan.solve_time_ms
        out["step"] = sim.step_record
        return out
