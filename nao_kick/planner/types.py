"""Request and plan data types of the kick-foot planner."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import InvalidRequest

FOOT_CHOICES = ("left", "right", "auto")


def as_vec(name: str, value: Any, n: int = 3) -> np.ndarray:
    """Convert ``value`` to a finite float array of shape ``(n,)``.

    Raises:
        InvalidRequest: on a wrong shape, a non-numeric value, NaN or inf.

    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidRequest(f"{name} must be numeric with shape ({n},), got {value!r}") from exc
    if arr.shape != (n,):
        raise InvalidRequest(f"{name} must have shape ({n},), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidRequest(f"{name} must be finite (no NaN/inf), got {arr.tolist()}")
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class KickRequest:
    """A kick request in the kick frame (origin on the floor between the soles, x fwd, y left, z up).

    Exactly one of ``ball`` and ``foot_target`` must be given.

    Attributes:
        ball: Ball centre [m], shape (3,), or ``None``.  The planner chooses the strike point and
            the sole target so that the toe hits the ball on the line through its centre along
            the kick direction.
        foot_target: Thesis form [m], shape (3,), or ``None``: displacement of the kicking sole
            point at impact relative to the point ``min_clearance`` (default 5 mm) straight above
            its start, i.e. ``impact = start_sole + (0, 0, min_clearance) + foot_target``; so the
            thesis's z = 0 targets skim the floor at the clearance height instead of scraping it.
        velocity: Desired kick velocity [m/s], shape (3,).  Direction = kick direction, norm = speed.
            Ball form: the ball's velocity as it leaves the foot; the foot strikes at
            ``velocity / gain`` (the impact model, :func:`~.impact.impact_gain`).  foot_target form: the
            kicking foot's velocity at impact.
        foot: ``"left"``, ``"right"`` or ``"auto"`` (ball form: both feet are planned and the feasible one
            kicks, of two the one with the lower peak joint-speed ratio; ``plan.foot_choice`` says why;
            foot_target form and the preference order of the ball form: the foot whose toe is laterally
            closer to the ball; foot_target form: sign of the target y, then of the velocity y,
            right on a tie).
        left_sole: Measured start position of the left sole point [m], (3,), or ``None`` for the
            config default.  Its z is snapped to the floor (|z| <= 1 mm required).
        right_sole: Same for the right sole point.
        com_start: Start CoM [m], (3,), or ``None``: default (0, 0, config.com_height).  Its z is
            held constant through the kick.
        hip_position: Override of the kicking hip joint centre [m], (3,), or ``None``.

    """

    velocity: Any
    ball: Any = None
    foot_target: Any = None
    foot: str = "auto"
    left_sole: Any = None
    right_sole: Any = None
    com_start: Any = None
    hip_position: Any = None

    def __post_init__(self) -> None:
        if (self.ball is None) == (self.foot_target is None):
            raise InvalidRequest("exactly one of ball and foot_target must be given")
        object.__setattr__(self, "velocity", as_vec("velocity", self.velocity))
        for name in ("ball", "foot_target", "left_sole", "right_sole", "com_start", "hip_position"):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, as_vec(name, v))
        if self.foot not in FOOT_CHOICES:
            raise InvalidRequest(f"foot must be one of {FOOT_CHOICES}, got {self.foot!r}")
        for name in ("left_sole", "right_sole"):
            v = getattr(self, name)
            if v is not None and abs(v[2]) > 1e-3:
                raise InvalidRequest(f"{name} z must be on the floor (|z| <= 0.001 m), got {v[2]}")


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    return v


@dataclass(frozen=True)
class KickPlan:
    """A planned kick, sampled at the control period over the whole kick timeline.

    Timeline: CoM shift onto the support foot (foot at rest), lift-off (vertical only), swing
    (incl. wind-up), impact, deceleration/return, touch-down (vertical only) at the start pose with
    zero velocity, CoM shift back.  Sample ``k`` is at ``t[k] = k * dt``; ``acceleration[k]`` is the
    constant acceleration over ``[t[k], t[k+1])`` (last sample 0), so the samples satisfy the
    discretised double integrator exactly.

    Attributes:
        t: Sample times [s], (N,).
        position: Kicking sole point [m], (N, 3).
        velocity: Its velocity [m/s], (N, 3).
        acceleration: Its piecewise-constant acceleration [m/s^2], (N, 3).
        com_position: CoM reference [m], (N, 3) (z constant).
        com_velocity: [m/s], (N, 3).
        com_acceleration: [m/s^2], (N, 3).
        phase: Phase label per sample, (N,): 'shift', 'lift', 'swing', 'impact', 'return', 'land',
            'shift_back'.
        support: Support state per sample, (N,): 'double', 'left' or 'right'.
        kick_foot: 'left' or 'right'.
        support_foot: The other foot.
        lift_index: Sample index of lift-off (start of single support).
        impact_index: Sample index of the impact.
        touchdown_index: Sample index where the foot is back at its start at rest.
        impact_time_s: Time from lift-off to impact [s] (= (impact_index - lift_index) * dt).
        return_time_s: Time from impact to touch-down [s].
        window_steps: Steps at the constant impact velocity ``(before, after)`` the impact
            (``PlannerConfig.strike_window`` and ``follow_through``; 0: none).
        duration_s: Whole timeline [s] (= t[-1]).
        solve_time_ms: Wall time of the whole planning call incl. the minimum-time search [ms].
        impact_position: Planned sole position at impact [m], (3,).
        impact_velocity: Planned foot velocity at impact [m/s], (3,).
        target_position: Requested sole position at impact [m], (3,).
        target_velocity: Planned foot velocity at impact [m/s], (3,) (the request's velocity through the
            impact model in the ball form).
        kick_velocity: The requested kick velocity [m/s], (3,) (ball form: the ball's; foot_target form:
            equal to ``target_velocity``).
        strike_point: Ball contact point at impact [m], (3,), or ``None`` (foot_target form).
        kick_direction: Horizontal unit direction the foot strikes along, (3,), or ``None`` (zero horizontal
            velocity): a ball's requested direction turned by the impact model's direction offset
            (:func:`~.impact.aim`).
        ball: Ball centre [m], (3,), or ``None``.
        start_position: Kicking sole start [m], (3,).
        support_position: Support sole [m], (3,).
        hip_position: Kicking hip joint centre used for the reach constraint [m], (3,).
        min_floor_clearance_m: Min sole height over the lifted interval (after the lift window,
            before the touch-down window) [m].
        min_foot_separation_m: Min centre-to-centre lateral distance of the two sole points over the
            timeline [m]; the inner-edge gap is this minus ``2 * foot_inner_half_width``.
        min_foot_gap_m: Min distance between the feet's plan-view outlines [m] (:mod:`.outline`).
        max_reach_m: Max hip-to-ankle distance over the samples [m].
        max_acceleration_mps2: Max per-axis |acceleration| of the foot [m/s^2].
        max_speed_mps: Max foot speed (norm) [m/s].
        max_joint_speed_ratio: Max over the samples and the leg motors of the planned rate (the leg-alone
            model's times the motor's ``PlannerConfig.joint_rate_share``) over the motor's no-load speed [-].
        solver: qpsolvers backend used.
        qp_solves: Number of QPs solved (search + cutting planes).
        config: The :class:`PlannerConfig` used.
        surface: The strike surface (:data:`~.geometry.SURFACES`) for a ball, ``None`` for a foot target.
        foot_choice: Why this foot kicks: ``"requested"``, or for ``foot="auto"`` the comparison of the
            feet (a refused foot with its limit, or both feasible with their joint-speed ratios).
        impact_gain: The impact model's gain (:func:`~.impact.impact_gain`) for a ball: the requested ball
            velocity over the planned foot velocity at impact [-]; ``None`` for a foot target.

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
    kick_foot: str
    support_foot: str
    lift_index: int
    impact_index: int
    touchdown_index: int
    impact_time_s: float
    return_time_s: float
    window_steps: tuple[int, int]
    duration_s: float
    solve_time_ms: float
    impact_position: np.ndarray
    impact_velocity: np.ndarray
    target_position: np.ndarray
    target_velocity: np.ndarray
    kick_velocity: np.ndarray
    strike_point: np.ndarray | None
    kick_direction: np.ndarray | None
    ball: np.ndarray | None
    start_position: np.ndarray
    support_position: np.ndarray
    hip_position: np.ndarray
    min_floor_clearance_m: float
    min_foot_separation_m: float
    min_foot_gap_m: float
    max_reach_m: float
    max_acceleration_mps2: float
    max_speed_mps: float
    max_joint_speed_ratio: float
    solver: str
    qp_solves: int
    config: Any = field(repr=False)
    surface: str | None = None
    foot_choice: str = "requested"
    impact_gain: float | None = None

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return float(self.config.dt)

    @property
    def swing_foot(self) -> str:
        """The foot that moves (the kicking foot), as :attr:`~.step.StepPlan.swing_foot` names a step's."""
        return self.kick_foot

    def to_json_dict(self) -> dict:
        """Return a JSON-serialisable dict (lists of floats) of the plan, without the config."""
        out: dict = {"feasible": True, "reason": None, "dt_s": self.dt}
        for name in self.__dataclass_fields__:
            if name == "config":
                continue
            out[name] = _jsonable(getattr(self, name))
        out["trajectory"] = {
            "t": out.pop("t"),
            "position": out.pop("position"),
            "velocity": out.pop("velocity"),
            "acceleration": out.pop("acceleration"),
            "com_position": out.pop("com_position"),
            "com_velocity": out.pop("com_velocity"),
            "com_acceleration": out.pop("com_acceleration"),
            "phase": out.pop("phase"),
            "support": out.pop("support"),
        }
        return out
