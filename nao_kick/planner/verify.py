"""Verification of a finished plan on its sampled arrays, independent of how it was solved.

:func:`check` re-derives every constraint from the plan's own arrays and configuration (integrator,
rest at start and end, floor and height, lift / touch-down windows, joint-speed and acceleration bounds,
support-foot outline clearance, the shins' capsules, reach, the kicking foot's spread, the ball before the
impact, impact state, strike window, CoM height).
"""

from __future__ import annotations

import numpy as np

from .config import PlannerConfig
from .errors import ConstraintViolation
from .leg import RATE_JOINTS, joint_speeds, shin_gap
from .outline import ball_gap, outline_gap
from .types import KickPlan


def check_swing(
    cfg: PlannerConfig,
    pos: np.ndarray,
    vel: np.ndarray,
    acc: np.ndarray,
    lift_touchdown: tuple[int, int],
    ends: tuple[np.ndarray, np.ndarray, str],
    a_max,
    side: float,
    hip: np.ndarray,
    support: np.ndarray,
    support_hip: np.ndarray,
) -> list[str]:
    """The violated constraints of a swing of one foot while the other stands (a kick's or a step's).

    The double integrator, rest before lift-off and after touch-down, floor and height, the clearance while
    lifted, the vertical-only lift and touch-down windows, the acceleration bound, the leg motors' speeds,
    the feet's outlines, the shins' capsules and the reach, on the sampled arrays.

    Args:
        cfg: Planner configuration (tolerance, bounds, geometry).
        pos: Moving sole point [m], (N, 3).
        vel: Its velocity [m/s], (N, 3).
        acc: Its piecewise-constant acceleration [m/s^2], (N, 3).
        lift_touchdown: Sample indices of lift-off and touch-down.
        ends: ``(start (3,), end (3,), what the end is)``: where the foot rests before lift-off and after
            touch-down [m], and the words of the message at the end (``"at rest at its target"``).
        a_max: Per-axis acceleration bound [m/s^2], (3,).
        side: ``+1`` for the left moving foot, ``-1`` for the right.
        hip: The moving leg's hip joint centre [m], (3,).
        support: The standing sole point [m], (3,).
        support_hip: The standing leg's hip joint centre [m], (3,).

    """
    tol, dt, kl = cfg.verify_tol, cfg.dt, cfg.k_lift
    i_l, i_t = lift_touchdown
    start, end, end_words = ends
    out: list[str] = []
    ex = pos[1:] - (pos[:-1] + vel[:-1] * dt + 0.5 * acc[:-1] * dt * dt)
    ev = vel[1:] - (vel[:-1] + acc[:-1] * dt)
    if np.abs(ex).max() > 1e-9 or np.abs(ev).max() > 1e-9:
        out.append(f"integrator residual {max(np.max(np.abs(ex)), np.abs(ev).max()):.2e}")
    if np.abs(pos[: i_l + 1] - start).max() > tol or np.abs(vel[: i_l + 1]).max() > tol:
        out.append("foot not at rest at its start before lift-off")
    if np.abs(pos[i_t:] - end).max() > tol or np.abs(vel[i_t:]).max() > tol:
        out.append(f"foot not {end_words} after touch-down")
    z = pos[:, 2]
    if z.min() < -tol:
        out.append(f"sole below the floor: min z = {z.min():.6f} m")
    if z.max() > cfg.max_height + tol:
        out.append(f"sole above max_height {cfg.max_height}: max z = {z.max():.6f} m")
    lifted = z[i_l + kl : i_t - kl + 1]
    if lifted.size and lifted.min() < cfg.min_clearance - tol:
        out.append(f"sole below min_clearance {cfg.min_clearance} while lifted: {lifted.min():.6f} m")
    if (np.abs(acc[i_l : i_l + kl, :2]) > tol).any() or (np.abs(acc[i_t - kl : i_t, :2]) > tol).any():
        out.append("horizontal acceleration in the vertical-only lift/touch-down window")
    if (np.abs(acc) > np.asarray(a_max) + 1e-6).any():
        out.append(f"acceleration beyond a_max {a_max}: {np.max(np.abs(acc), axis=0).tolist()}")
    moving = slice(i_l, i_t + 1)
    rates = np.abs(joint_speeds(pos[moving], vel[moving], hip, cfg))
    over = rates - np.asarray(cfg.joint_speed_limit)
    if over.max() > tol:
        j = int(np.argmax(over.max(axis=0)))
        out.append(f"{RATE_JOINTS[j]} at {rates[:, j].max():.4f} rad/s beyond its limit {cfg.joint_speed_limit[j]:.4f}")
    gap = outline_gap(pos[:, :2] - support[None, :2], cfg, side)
    if gap.min() < cfg.foot_margin - tol:
        out.append(f"the feet's outlines {gap.min():.6f} m apart, less than foot_margin {cfg.foot_margin}")
    off = np.array([0.0, 0.0, cfg.ankle_height])
    shins = shin_gap(pos[moving] + off, hip, support + off, support_hip, cfg)
    if shins.min() < 0.0:
        out.append(f"the shins' capsules overlap by {-shins.min():.6f} m")
    reach = np.linalg.norm(pos + off - hip, axis=1)
    if reach.max() > cfg.reach_max + tol:
        out.append(f"hip-to-ankle distance {reach.max():.6f} m beyond reach_max {cfg.reach_max}")
    return out


def check(plan: KickPlan) -> list[str]:
    """Return the list of violated constraints of ``plan`` (empty when all hold).

    Every check is done on the final sampled arrays with tolerance ``config.verify_tol``.
    """
    cfg: PlannerConfig = plan.config
    tol = cfg.verify_tol
    dt = cfg.dt
    out: list[str] = []
    pos, vel, acc = plan.position, plan.velocity, plan.acceleration
    n = pos.shape[0]
    for name, arr in (("position", pos), ("velocity", vel), ("acceleration", acc), ("com_position", plan.com_position)):
        if arr.shape != (n, 3) or not np.all(np.isfinite(arr)):
            out.append(f"{name} has shape {arr.shape} or non-finite values")
    if out:
        return out
    if plan.t.shape != (n,) or np.abs(np.diff(plan.t) - dt).max() > 1e-9:
        out.append("t is not sampled at dt")
    i_l, i_i, i_t = plan.lift_index, plan.impact_index, plan.touchdown_index
    side = 1.0 if plan.kick_foot == "left" else -1.0
    # the pelvis translates as one: the support hip moves as the kicking hip does from its configured place
    kick_hip = np.array(cfg.hip_left if plan.kick_foot == "left" else cfg.hip_right, dtype=float)
    support_hip = np.array(cfg.hip_right if plan.kick_foot == "left" else cfg.hip_left, dtype=float)
    support_hip += (plan.hip_position - kick_hip) * (1.0, 1.0, 0.0)
    out += check_swing(
        cfg, pos, vel, acc, (i_l, i_t), (plan.start_position, plan.start_position, "back at rest at its start"),
        cfg.a_max, side, plan.hip_position, plan.support_position, support_hip,
    )  # fmt: skip
    spread = side * (pos[i_l : i_t + 1, 1] - plan.support_position[1])
    if spread.max() > cfg.max_foot_spread + tol:
        out.append(f"the kicking sole {spread.max():.6f} m out from the support sole, beyond max_foot_spread")
    if plan.ball is not None:
        bgap = ball_gap(plan.ball[None, :2] - pos[:i_i, :2], cfg, side)
        if bgap.min() < -tol:
            out.append(f"the foot's outline enters the ball before the impact by {-bgap.min():.6f} m")
    if np.abs(pos[i_i] - plan.target_position).max() > 1e-6:
        out.append(f"impact position {pos[i_i].tolist()} != target {plan.target_position.tolist()}")
    if np.abs(vel[i_i] - plan.target_velocity).max() > 1e-6:
        out.append(f"impact velocity {vel[i_i].tolist()} != target {plan.target_velocity.tolist()}")
    kp, kq = plan.window_steps
    window_fits = min(kp, kq) >= 0 and i_l <= i_i - kp and i_i + kq <= i_t
    if not window_fits:
        out.append(f"strike window of {kp} + {kq} steps does not fit between lift-off and touch-down")
    elif np.abs(vel[i_i - kp : i_i + kq + 1] - plan.target_velocity).max() > 1e-6:
        out.append(f"velocity not constant over the strike window ({kp} steps before, {kq} after the impact)")
    if cfg.approach_steps > 0 and window_fits:
        approach = acc[max(i_i - kp - cfg.approach_steps, i_l + cfg.k_lift) : i_i - kp, :2]
        bound = cfg.approach_accel_fraction * np.asarray(cfg.a_max[:2])
        if approach.size and (np.abs(approach) > bound + 1e-6).any():
            out.append(f"approach acceleration beyond {bound.tolist()}: {np.abs(approach).max(axis=0).tolist()}")
    if np.ptp(plan.com_position[:, 2]) > 1e-12:
        out.append("CoM height not constant")
    return out


def verify(plan: KickPlan) -> None:
    """Verify every constraint on the final sampled trajectory.

    Raises:
        ConstraintViolation: listing every violated check.

    """
    bad = check(plan)
    if bad:
        raise ConstraintViolation(bad)
