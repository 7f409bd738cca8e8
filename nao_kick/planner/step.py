"""A step of one foot to a new place on the floor, planned like the kick's swing.

The timeline: the CoM shifts onto the standing foot and lowers (``StepConfig.lower``), the stepping foot
lifts (vertical only), swings through a mid-point ``StepConfig.height`` above the floor, touches down
(vertical only) at its target and the CoM shifts to the middle of the new stance, at the lower height. The
swing is the kick's discretised double integrator in two minimum-time phases (lift-off to the mid-point,
mid-point to touch-down) with the kick's constraints: floor and height, the feet's outlines apart, the
ball's outline not entered, reach, the leg motors' speeds, and the step's own acceleration bound
(``StepConfig.a_max``). :func:`check` re-derives all of them from the sampled arrays.

In single support the pelvis stands over the supporting foot, so a hip joint centre moves with the sole
that carries the robot: :func:`stance_hips` translates the configured hips (of the standing stance) by the
supporting sole's displacement from its place in that stance, lowered by ``StepConfig.lower`` and shifted
towards the supporting foot by ``StepConfig.hip_shift_y``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .config import PlannerConfig
from .errors import ConstraintViolation, InfeasibleRequest, InvalidRequest
from .integrator import integrate
from .kick import quintic
from .outline import ball_gap
from .phases import derived_config
from .prechecks import check_clearance_and_reach
from .qp import PhaseSpec
from .search import search_min_steps
from .verify import check_swing

SIDES = ("left", "right")


def stance_hips(
    cfg: PlannerConfig, foot: str, support_sole: np.ndarray, drop: float = 0.0, shift: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Hip joint centres ``(moving leg's, supporting leg's)`` [m] in single support on ``support_sole``.

    Args:
        cfg: Planner configuration (the hips and soles of the standing stance).
        foot: The moving foot, ``"left"`` or ``"right"``.
        support_sole: The supporting sole point [m], (3,), or several, (m, 3): as many hips then.
        drop: How much lower than in the standing stance the pelvis stands [m].
        shift: How far the pelvis stands towards the supporting foot [m], beyond the configured hips.

    """
    other = "right" if foot == "left" else "left"
    move = np.asarray(support_sole, dtype=float) - np.asarray(getattr(cfg, f"{other}_sole"), dtype=float)
    move[..., 2] = -drop
    move[..., 1] -= (1.0 if foot == "left" else -1.0) * shift
    return np.asarray(getattr(cfg, f"hip_{foot}")) + move, np.asarray(getattr(cfg, f"hip_{other}")) + move


def displacement_grid(grid: float, forward: tuple[float, float], lateral: tuple[float, float]) -> np.ndarray:
    """Displacements ``(m, 2)`` [m] on a grid of spacing ``grid`` within the ranges, shortest first, (0, 0) left out.

    Ties in length are ordered by x, then by the lateral component.
    """

    def axis(lo: float, hi: float) -> np.ndarray:
        k0, k1 = int(np.ceil(lo / grid - 1e-9)), int(np.floor(hi / grid + 1e-9))
        return np.arange(k0, k1 + 1) * grid

    pts = np.array([(x, y) for x in axis(*forward) for y in axis(*lateral)])
    pts = pts[np.hypot(pts[:, 0], pts[:, 1]) > 1e-9]
    return pts[np.lexsort((pts[:, 1], pts[:, 0], np.hypot(pts[:, 0], pts[:, 1])))]


@dataclass(frozen=True)
class StepPlan:
    """A planned step, sampled at the control period (kick frame).

    The arrays follow :class:`~.types.KickPlan`'s conventions (``acceleration[k]`` acts over
    ``[t[k], t[k+1])``), so the per-tick references of a kick serve a step too.

    Attributes:
        t: Sample times [s], (N,).
        position: Stepping sole point [m], (N, 3).
        velocity: [m/s], (N, 3).
        acceleration: [m/s^2], (N, 3).
        com_position: CoM reference [m], (N, 3) (z constant).
        com_velocity: [m/s], (N, 3).
        com_acceleration: [m/s^2], (N, 3).
        phase: Per sample: 'shift', 'lift', 'step', 'land', 'shift_back'.
        support: Per sample: 'double' or the standing foot.
        swing_foot: The stepping foot.
        support_foot: The standing foot.
        lift_index: Sample of lift-off.
        touchdown_index: Sample where the foot is at its target at rest.
        start_position: Stepping sole start [m], (3,).
        target_position: Stepping sole target [m], (3,).
        support_position: Standing sole [m], (3,).
        hip_position: The stepping leg's hip joint centre [m], (3,).
        support_hip_position: The standing leg's hip joint centre [m], (3,).
        ball: Ball centre [m], (3,), which the foot steps around, or ``None``.
        duration_s: Whole timeline [s].
        solve_time_ms: Planning wall time [ms].
        config: The planner configuration.

    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    com_position: np.ndarray
    com_velocity: np.ndarray
    com_acceleration: np.ndarray
    phase: np.ndarray
    support: np.ndarray
    swing_foot: str
    support_foot: str
    lift_index: int
    touchdown_index: int
    start_position: np.ndarray
    target_position: np.ndarray
    support_position: np.ndarray
    hip_position: np.ndarray
    support_hip_position: np.ndarray
    ball: np.ndarray | None
    duration_s: float
    solve_time_ms: float
    config: Any = field(repr=False)

    def to_json_dict(self) -> dict:
        """A JSON-serialisable summary (no trajectory arrays)."""
        vec = ("start_position", "target_position", "support_position")
        out = {name: getattr(self, name).tolist() for name in vec}
        out |= {"swing_foot": self.swing_foot, "duration_s": self.duration_s, "solve_time_ms": self.solve_time_ms}
        return out


def _phase(cfg: PlannerConfig, spec: PhaseSpec, counter: list, what: str) -> tuple[int, np.ndarray]:
    found = search_min_steps(spec, cfg, counter)
    if found is None:
        raise InfeasibleRequest(
            "step_search",
            f"no {what} of the step within max_steps={cfg.max_steps} satisfies the limits (a_max "
            f"{cfg.a_max} m/s^2, joint speeds, reach {cfg.reach_max} m, the feet's outlines, the ball)",
        )
    return found


def plan_step(
    cfg: PlannerConfig,
    foot: str,
    start: np.ndarray,
    target: np.ndarray,
    support: np.ndarray,
    com_start: np.ndarray,
    ball: np.ndarray | None = None,
    lower: float | None = None,
    dwell: float = 0.0,
) -> StepPlan:
    """Plan a step of ``foot`` from ``start`` to ``target`` while the other foot stands at ``support``.

    The CoM shifts onto the standing foot and ``StepConfig.lower`` down, and after the touch-down over the
    middle of the new stance at that height.

    Args:
        cfg: Planner configuration (its ``step`` settings).
        foot: The stepping foot, ``"left"`` or ``"right"``.
        start: Its sole point now [m], (3,) (on the floor).
        target: Where it lands [m], (3,) (on the floor).
        support: The standing sole point [m], (3,).
        com_start: The CoM now [m], (3,).
        ball: A ball to step around [m], (3,), or ``None``.
        lower: How much the CoM lowers from ``com_start`` [m] (``None``: ``StepConfig.lower``; 0 for a step
            that starts from a stance already lowered by one).
        dwell: How long the CoM holds over the standing foot after the weight shift, before lift-off [s].

    Returns:
        A :class:`StepPlan` that has passed :func:`check`.

    Raises:
        InfeasibleRequest: The target is out of reach or on the other foot or the ball (``reach``,
            ``support_foot_clearance``, ``ball_under_step``), or no swing meets the limits (``step_search``).
        ConstraintViolation: The sampled step breaks a constraint.

    """
    t_start = time.perf_counter()
    sc = cfg.step
    start, target, support = (np.array(p, dtype=float) * (1.0, 1.0, 0.0) for p in (start, target, support))
    side = 1.0 if foot == "left" else -1.0
    hip, support_hip = stance_hips(cfg, foot, support, sc.lower, sc.hip_shift_y)
    off = np.array([0.0, 0.0, cfg.ankle_height])
    for what, pt in (("step start", start), ("step target", target)):
        check_clearance_and_reach(cfg, what, pt, support, side, hip, off, cfg.reach_max - cfg.reach_cut_margin)
    if ball is not None and float(ball_gap((ball[:2] - target[:2])[None, :], cfg, side)[0]) < 0.0:
        raise InfeasibleRequest("ball_under_step", f"the step's target {target[:2].tolist()} m is on the ball")
    step_cfg = derived_config(cfg, a_max=sc.a_max)  # the swing's acceleration bound
    via = 0.5 * (start + target) + np.array([0.0, 0.0, sc.height])
    v_via = 1.5 * (target - start) / sc.swing_time
    common = {"side": side, "support": support, "hip": hip, "ball": ball}
    counter = [0]
    spec_a = PhaseSpec(x0=start, v0=np.zeros(3), xf=via, vf=v_via, fixed_xy="start", clear_from=cfg.k_lift,
                       clear_to_end=0, **common)  # fmt: skip
    n_a, acc_a = _phase(step_cfg, spec_a, counter, "lift-off to mid-point")
    spec_b = PhaseSpec(x0=via, v0=v_via, xf=target, vf=np.zeros(3), fixed_xy="end", clear_from=0,
                       clear_to_end=cfg.k_lift, cuts=list(spec_a.cuts), **common)  # fmt: skip
    n_b, acc_b = _phase(step_cfg, spec_b, counter, "mid-point to touch-down")

    dt = cfg.dt
    ns = max(1, int(round(cfg.shift_time / dt)))
    nb = max(1, int(round(cfg.shift_back_time / dt)))
    i_lift = ns + int(round(dwell / dt))
    i_td = i_lift + n_a + n_b
    n_tot = i_td + nb + 1
    acc = np.zeros((n_tot, 3))
    acc[i_lift : i_lift + n_a], acc[i_lift + n_a : i_td] = acc_a, acc_b
    pos, vel = integrate(start, np.zeros(3), acc[:-1], dt)
    support_foot = "right" if foot == "left" else "left"
    offs = np.asarray(getattr(cfg, f"com_offset_{support_foot}"))
    com0 = np.asarray(com_start, dtype=float)
    drop = sc.lower if lower is None else lower
    if not 0.0 <= drop <= 0.05:
        raise InvalidRequest(f"plan_step: lower must lie within [0, 0.05] m, got {lower!r}")
    if not 0.0 <= dwell <= 2.0:
        raise InvalidRequest(f"plan_step: dwell must lie within [0, 2] s, got {dwell!r}")
    com_on = np.array([support[0] + offs[0], support[1] + offs[1], com0[2] - drop])
    com_end = com0 + 0.5 * (target - start) * (1.0, 1.0, 0.0) - np.array([0.0, 0.0, drop])
    com = [np.empty((n_tot, 3)), np.zeros((n_tot, 3)), np.zeros((n_tot, 3))]
    for arr, seg in zip(com, quintic(com0, com_on, ns, dt), strict=True):
        arr[: ns + 1] = seg
    com[0][ns : i_td + 1] = com_on
    for arr, seg in zip(com, quintic(com_on, com_end, nb, dt), strict=True):
        arr[i_td:] = seg
    k = np.arange(n_tot)
    phase = np.full(n_tot, "step", dtype="<U10")
    phase[k < i_lift] = "shift"
    phase[(k >= i_lift) & (k < i_lift + cfg.k_lift)] = "lift"
    phase[(k >= i_td - cfg.k_lift) & (k <= i_td)] = "land"
    phase[k > i_td] = "shift_back"
    sup = np.full(n_tot, "double", dtype="<U6")
    sup[(k >= i_lift) & (k < i_td)] = support_foot
    t = np.arange(n_tot) * dt
    for arr in (t, pos, vel, acc, *com, phase, sup):
        arr.setflags(write=False)
    plan = StepPlan(
        t=t, position=pos, velocity=vel, acceleration=acc,
        com_position=com[0], com_velocity=com[1], com_acceleration=com[2], phase=phase, support=sup,
        swing_foot=foot, support_foot=support_foot, lift_index=i_lift, touchdown_index=i_td,
        start_position=start, target_position=target, support_position=support,
        hip_position=hip, support_hip_position=support_hip, ball=None if ball is None else np.array(ball, dtype=float),
        duration_s=float(t[-1]), solve_time_ms=0.0, config=cfg,
    )  # fmt: skip
    bad = check(plan)
    if bad:
        raise ConstraintViolation(bad)
    object.__setattr__(plan, "solve_time_ms", (time.perf_counter() - t_start) * 1e3)
    return plan


def check(plan: StepPlan) -> list[str]:
    """The violated constraints of a step (empty when all hold), from its sampled arrays.

    Integrator, rest before lift-off and after touch-down, floor and height, the lift and touch-down
    windows, the step's acceleration bound, the leg motors' speeds, the feet's outlines, the shins'
    capsules, reach, the ball's outline (plan view) and the CoM height from lift-off on.
    """
    cfg: PlannerConfig = plan.config
    pos = plan.position
    side = 1.0 if plan.swing_foot == "left" else -1.0
    out = check_swing(
        cfg, pos, plan.velocity, plan.acceleration, (plan.lift_index, plan.touchdown_index),
        (plan.start_position, plan.target_position, "at rest at its target"), cfg.step.a_max, side,
        plan.hip_position, plan.support_position, plan.support_hip_position,
    )  # fmt: skip
    tol = cfg.verify_tol
    if plan.ball is not None:
        bgap = ball_gap(plan.ball[None, :2] - pos[:, :2], cfg, side)
        if bgap.min() < -tol:
            out.append(f"the foot's outline enters the ball by {-bgap.min():.6f} m")
    if np.ptp(plan.com_position[plan.lift_index :, 2]) > 1e-12:
        out.append("CoM height not constant from lift-off on")
    return out
