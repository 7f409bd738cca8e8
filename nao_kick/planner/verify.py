"""Verification of a finished plan on its sampled arrays, independent of how it was solved.

:func:`check` re-derives every constraint from the plan's own arrays and configuration (integrator,
rest at start and end, floor and height, lift / touch-down windows, joint-speed and acceleration bounds,
support-foot outline clearance, the shins' capsules, reach, the ball before the impact, impact state, strike
window, CoM height).
"""

from __future__ import annotations

import numpy as np

from .config import PlannerConfig
from .errors import ConstraintViolation
from .leg import RATE_JOINTS, joint_speeds, shin_gap
from .outline import ball_gap, outline_gap
from .types import KickPlan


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
    # integrator equations
    ex = pos[1:] - (pos[:-1] + vel[:-1] * dt + 0.5 * acc[:-1] * dt * dt)
    ev = vel[1:] - (vel[:-1] + acc[:-1] * dt)
    if np.abs(ex).max() > 1e-9 or np.abs(ev).max() > 1e-9:
        out.append(f"integrator residual {max(np.max(np.abs(ex)), np.abs(ev).max()):.2e}")
    p0 = plan.start_position
    i_l, i_i, i_t = plan.lift_index, plan.impact_index, plan.touchdown_index
    if np.abs(pos[: i_l + 1] - p0).max() > tol or np.abs(vel[: i_l + 1]).max() > tol:
        out.append("foot not at rest at its start before lift-off")
    if np.abs(pos[i_t:] - p0).max() > tol or np.abs(vel[i_t:]).max() > tol:
        out.append("foot not back at rest at its start after touch-down")
    z = pos[:, 2]
    if z.min() < -tol:
        out.append(f"sole below the floor: min z = {z.min():.6f} m")
    if z.max() > cfg.max_height + tol:
        out.append(f"sole above max_height {cfg.max_height}: max z = {z.max():.6f} m")
    kl = cfg.k_lift
    lifted = z[i_l + kl : i_t - kl + 1]
    if lifted.size and lifted.min() < cfg.min_clearance - tol:
        out.append(f"sole below min_clearance {cfg.min_clearance} while lifted: {lifted.min():.6f} m")
    if (np.abs(acc[i_l : i_l + kl, :2]) > tol).any() or (np.abs(acc[i_t - kl : i_t, :2]) > tol).any():
        out.append("horizontal acceleration in the vertical-only lift/touch-down window")
    amax = np.asarray(cfg.a_max)
    if (np.abs(acc) > amax + 1e-6).any():
        out.append(f"acceleration beyond a_max {cfg.a_max}: {np.max(np.abs(acc), axis=0).tolist()}")
    moving = slice(i_l, i_t + 1)
    rates = np.abs(joint_speeds(pos[moving], vel[moving], plan.hip_position, cfg))
    over = rates - np.asarray(cfg.joint_speed_limit)
    if over.max() > tol:
        j = int(np.argmax(over.max(axis=0)))
        out.append(f"{RATE_JOINTS[j]} at {rates[:, j].max():.4f} rad/s beyond its limit {cfg.joint_speed_limit[j]:.4f}")
    side = 1.0 if plan.kick_foot == "left" else -1.0
    gap = outline_gap(pos[:, :2] - plan.support_position[None, :2], cfg, side)
    if gap.min() < cfg.foot_margin - tol:
        out.append(f"the feet's outlines {gap.min():.6f} m apart, less than foot_margin {cfg.foot_margin}")
    off = np.array([0.0, 0.0, cfg.ankle_height])
    # the pelvis translates as one: the support hip moves as the kicking hip does from its configured place
    kick_hip = np.array(cfg.hip_left if plan.kick_foot == "left" else cfg.hip_right, dtype=float)
    support_hip = np.array(cfg.hip_right if plan.kick_foot == "left" else cfg.hip_left, dtype=float)
    support_hip += (plan.hip_position - kick_hip) * (1.0, 1.0, 0.0)
    shins = shin_gap(pos[moving] + off, plan.hip_position, plan.support_position + off, support_hip, cfg)
    if shins.min() < 0.0:
        out.append(f"the shins' capsules overlap by {-shins.min():.6f} m")
    rel = pos + np.array([0.0, 0.0, cfg.ankle_height]) - plan.hip_position
    reach = np.linalg.norm(rel, axis=1)
    if reach.max() > cfg.reach_max + tol:
        out.append(f"hip-to-ankle distance {reach.max():.6f} m beyond reach_max {cfg.reach_max}")
    if plan.ball is not None:
        bgap = ball_gap(plan.ball[None, :2] - pos[:i_i, :2], cfg, side)
        if bgap.min() < -tol:
            out.append(f"the foot's outline enters the ball before the impact by {-bgap.min():.6f} m")
    if np.abs(pos[i_i] - plan.target_position).max() > 1e-6:
        out.append(f"impact position {pos[i_i].tolist()} != target {plan.target_position.tolist()}")
    if np.abs(vel[i_i] - plan.target_velocity).max() > 1e-6:
        out.append(f"impact velocity {vel[i_i].tolist()} != target {plan.target_velocity.tolist()}")
    kp, kq = plan.window_steps
    if min(kp, kq) < 0 or i_i - kp < i_l or i_i + kq > i_t:
        out.append(f"strike window of {kp} + {kq} steps does not fit between lift-off and touch-down")
    elif np.abs(vel[i_i - kp : i_i + kq + 1] - plan.target_velocity).max() > 1e-6:
        out.append(f"velocity not constant over the strike window ({kp} steps before, {kq} after the impact)")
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
