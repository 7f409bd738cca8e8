"""A kick that steps first: where the standing stance cannot make a kick, the support foot steps to where it can.

:func:`plan_step_kick` tries the support foot's displacements of :class:`~.step_config.StepConfig` in order of
length (both feet as the kicking foot for ``foot="auto"``, in :func:`~.geometry.choose_foot`'s order at each
length) and takes the first whose kick, planned from the stance after the step, and whose step are both
feasible. The kick's hip is that of the new stance (:func:`~.step.stance_hips`). A robot's loop plans the
kick once more from the stance it measures after the step (:meth:`nao_kick.kick.KickEngine.start_after_step`).
Where no such step makes the kick, both feet walk up (:mod:`.walk`) where ``StepConfig.walk_up`` allows it.
Fewer steps come first: the stance, one step and the walk-up are each tried within the preferred joint speeds
and then within the full ones before the next (``PlannerConfig.joint_speed_preferred``); the whole search runs
for a kick with a strike window first, then for any (``StepConfig.strike_window_first``). A slow request that
none of it makes within its lateral acceleration bound (``PlannerConfig.lateral_accel_per_speed``) is searched
once more without that bound (:func:`without_lateral_bound`).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from functools import partial

import numpy as np

from .config import PlannerConfig
from .errors import ConstraintViolation, InfeasibleRequest
from .geometry import choose_foot
from .kick import plan_kick, plan_one_foot
from .phases import DEFAULT_CONFIG, derived_config, lateral_bound
from .stance_check import may_kick
from .step import StepPlan, displacement_grid, plan_step, stance_hips
from .types import KickPlan, KickRequest
from .walk import plan_walk_up, walk_further


@dataclass(frozen=True)
class StepKick:
    """A step of the support foot and the kick planned from the stance it leaves.

    Attributes:
        step: The support foot's step (``step.swing_foot`` is the kick's support foot).
        kick: The kick planned from the stance after the step, as planned (the robot plans it again from
            the stance it measures).
        request: The kick's request from that stance (feet, soles, hip, CoM).
        offset: The support foot's displacement [m], (2,): along x and outward (away from the kicking foot).
        direct_refusal: Why the standing stance could not make the kick.
        candidates: Stances tried before one was feasible.
        solve_time_ms: Planning wall time of the whole search [ms].
        walk: The steps after ``step`` of a walk-up (:mod:`.walk`: both feet step by ``offset``, in pairs), or
            ``()`` for a step of the support foot alone.

    """

    step: StepPlan
    kick: KickPlan
    request: KickRequest
    offset: np.ndarray
    direct_refusal: str
    candidates: int
    solve_time_ms: float
    walk: tuple[StepPlan, ...] = ()

    @property
    def steps(self) -> int:
        """How many steps the robot takes before the kick: 1 for a step of the support foot, more for a walk-up."""
        return 1 + len(self.walk)

    def to_json_dict(self) -> dict:
        """A JSON-serialisable summary of the step (the kick's plan has its own)."""
        out = self.step.to_json_dict()
        out |= {"offset_m": self.offset.tolist(), "direct_refusal": self.direct_refusal}
        if self.walk:
            out["walk_steps"] = [step.to_json_dict() for step in self.walk]
        return out | {"candidates": self.candidates, "search_time_ms": self.solve_time_ms}


def offsets(cfg: PlannerConfig) -> np.ndarray:
    """The support foot's candidate displacements ``(m, 2)`` [m] (x, outward), shortest first, (0, 0) left out."""
    return displacement_grid(cfg.step.grid, cfg.step.forward_range, cfg.step.outward_range)


def after_step(config: PlannerConfig) -> PlannerConfig:
    """The planner configuration of a kick after a step: its CoM dwells over the support foot before lift-off.

    ``dwell_time`` is ``config.step.dwell_time``; everything else is ``config``'s.
    """
    return derived_config(config, dwell_time=config.step.dwell_time)


def preferred(config: PlannerConfig) -> PlannerConfig | None:
    """``config`` with the leg motors bounded by ``joint_speed_preferred`` (``None`` where that is no tighter)."""
    if not isinstance(config, PlannerConfig) or config.joint_speed_preferred >= config.joint_speed_fraction:
        return None
    return derived_config(config, joint_speed_fraction=config.joint_speed_preferred)


def speeds(config: PlannerConfig) -> tuple[PlannerConfig, ...]:
    """The joint speeds a search tries in order: within ``joint_speed_preferred`` where tighter, then ``config``'s."""
    tighter = preferred(config)
    return (config,) if tighter is None else (tighter, config)


def without_lateral_bound(config: PlannerConfig, request: KickRequest) -> PlannerConfig | None:
    """``config`` without the slow kick's lateral acceleration bound, where it bounds ``request`` (else ``None``).

    The bound (:func:`~.phases.lateral_bound`) makes a slow kick meet the ball as planned; a slow side kick whose
    wind-up needs more lateral acceleration than the bound is planned with ``a_max[1]`` rather than refused.
    """
    if request.ball is None or lateral_bound(config, np.asarray(request.velocity, dtype=float)) is config:
        return None
    return dataclasses.replace(config, lateral_accel_min=config.a_max[1])


def plan_stance_kick(request: KickRequest, config: PlannerConfig | None = None) -> KickPlan:
    """:func:`~.kick.plan_kick` from the standing stance, within ``joint_speed_preferred`` where it can be.

    A slow request infeasible within its lateral acceleration bound is planned without it
    (:func:`without_lateral_bound`).

    Raises:
        As :func:`~.kick.plan_kick` within ``joint_speed_fraction`` (and without the lateral bound).

    """
    return _unbounded_if_refused(partial(_preferring, plan_kick), request, DEFAULT_CONFIG if config is None else config)


def _unbounded_if_refused(plan, request: KickRequest, cfg: PlannerConfig):
    """``plan(request, cfg)``; where that refuses a slow request within its lateral bound, ``plan`` without it.

    Where neither is feasible, the refusal without the bound is raised (that within it where it has none).
    """
    try:
        return plan(request, cfg)
    except InfeasibleRequest:
        full = without_lateral_bound(cfg, request)
        if full is None:
            raise
    return plan(request, full)


def _preferring(plan, request: KickRequest, config: PlannerConfig | None):
    """``plan(request, cfg)`` within the preferred joint speeds where feasible, else within ``config``'s.

    Where neither is feasible, the refusal within ``config``'s joint speeds is raised.
    """
    cfg = DEFAULT_CONFIG if config is None else config
    tighter = preferred(cfg)
    if tighter is not None:
        try:
            return plan(request, tighter)
        except InfeasibleRequest:
            pass
    return plan(request, cfg)


def window_first(config: PlannerConfig) -> PlannerConfig | None:
    """``config`` requiring a strike window, where the step search tries that first (``None`` where it does not).

    ``StepConfig.strike_window_first`` asks for it; a configuration that requires the window already, or has
    none configured, has nothing to try first.
    """
    if not config.step.strike_window_first or config.strike_window_required:
        return None
    if max(config.strike_window, config.follow_through) <= 0.0:
        return None
    return derived_config(config, strike_window_required=True)


def plan_step_kick(request: KickRequest, config: PlannerConfig | None = None) -> KickPlan | StepKick:
    """Plan the kick from the standing stance, else after a step of the support foot, else after a walk-up.

    The walk-up (:mod:`.walk`, ``config.step.walk_up``) moves both feet where no step of the support foot alone
    makes the kick. Each of the three is tried with every leg motor within ``joint_speed_preferred`` of its
    no-load speed first (a DC motor keeps the rest of its torque-speed line for gravity and the plan's
    accelerations: such kicks fall less, docs/results.md *Speed margin of the leg motors*), then within
    ``joint_speed_fraction``, before the next: fewer steps come before the margin. With
    ``config.step.strike_window_first`` the whole search runs first for a kick with a strike window
    (:func:`window_first`), then for any: a kick without a window meets the ball slower and less precisely
    than planned, a step or a walk-up that leaves room for the window does not (docs/results.md, *Speed
    error*). Where none of it makes the kick, the walk-ups whose kick was feasible are tried in more pairs of
    steps (``StepConfig.walk_pairs``), in the same order: the requests the rest makes are planned as without
    them. A slow request that none of it makes within its lateral acceleration bound is searched once more
    without it (:func:`without_lateral_bound`). The plan's ``config`` says which joint speeds and lateral bound
    it keeps and whether it requires the window.

    Args:
        request: A ball-form kick request (its soles and CoM: the stance now).
        config: Planner configuration (``None``: the default); ``config.step`` says where the foot may step.

    Returns:
        The :class:`KickPlan` when the standing stance can make the kick, else a :class:`StepKick`.

    Raises:
        InvalidRequest: A malformed request or configuration.
        InfeasibleRequest: Neither the stance nor any allowed step or walk-up makes the kick feasible; ``limit``
            is the stance's refusal within ``config`` (the window not required; without the lateral bound where
            it had one), the message says that no step helped.

    """
    t_start = time.perf_counter()
    cfg = DEFAULT_CONFIG if config is None else config
    if not cfg.step.enabled or request.ball is None:
        return plan_stance_kick(request, cfg)
    return _unbounded_if_refused(partial(_search, t_start=t_start), request, cfg)


def _search(request: KickRequest, cfg: PlannerConfig, t_start: float) -> KickPlan | StepKick:
    """:func:`plan_step_kick`'s search within ``cfg``'s lateral bound (``t_start``: when planning began [s])."""
    first = window_first(cfg)
    search, refusal = None, None
    passes = (cfg,) if first is None else (first, cfg)
    for c in passes:
        try:
            return _preferring(plan_kick, request, c)
        except InfeasibleRequest as exc:
            refusal = exc
        search = search or _StepSearch(request, cfg)
        found = search.first(c)
        if found is not None:
            return _step_kick(found, search, refusal, t_start)
    for c in passes if cfg.step.walk_up else ():  # the walk-ups with a feasible kick, in more steps
        found = search.further(c)
        if found is not None:
            return _step_kick(found, search, refusal, t_start)
    walk = "" if not cfg.step.walk_up else f", nor a walk-up of both feet (outward {cfg.step.walk_outward_range} m)"
    raise InfeasibleRequest(
        refusal.limit,
        f"{refusal}; and no step of the support foot (x {cfg.step.forward_range} m, outward "
        f"{cfg.step.outward_range} m, every {cfg.step.grid} m: {len(search.steps) * len(search.feet)} stances)"
        f"{walk} makes the kick feasible",
        refusal.value,
        refusal.bound,
    ) from refusal


def _step_kick(found: tuple, search: _StepSearch, refusal: InfeasibleRequest, t_start: float) -> StepKick:
    """The :class:`StepKick` of a step or walk-up ``found`` by ``search`` (``refusal``: the stance's)."""
    step, kick, kick_request, offset, walk, why = found
    object.__setattr__(kick, "foot_choice", why)
    return StepKick(
        step=step, kick=kick, request=kick_request, offset=offset, direct_refusal=str(refusal),
        candidates=search.tried, walk=walk, solve_time_ms=(time.perf_counter() - t_start) * 1e3,
    )  # fmt: skip


class _StepSearch:
    """The stances after a step and the walk-ups of one request, each searched within given joint speeds.

    The candidate stances and their pre-checks do not depend on the joint speeds: they are computed once.

    Args:
        request: The ball-form request from the standing stance.
        cfg: The planner configuration (its ``step`` says where the feet may step).

    """

    def __init__(self, request: KickRequest, cfg: PlannerConfig) -> None:
        self.soles = {
            "left": np.array(request.left_sole if request.left_sole is not None else cfg.left_sole, dtype=float),
            "right": np.array(request.right_sole if request.right_sole is not None else cfg.right_sole, dtype=float),
        }
        self.com0 = np.array(
            request.com_start if request.com_start is not None else (0.0, 0.0, cfg.com_height), dtype=float
        )
        self.request = dataclasses.replace(
            request, left_sole=self.soles["left"], right_sole=self.soles["right"], com_start=self.com0
        )
        first = choose_foot(request, cfg, self.soles["left"], self.soles["right"])
        self.feet = (first, "right" if first == "left" else "left") if request.foot == "auto" else (request.foot,)
        self.steps = offsets(cfg)
        self.tried = 0
        self.kept: dict[PlannerConfig, list] = {}  # per configuration, the walk-ups plan_walk_up kept
        self.stances, self.may = {}, {}
        for foot in self.feet:
            side = 1.0 if foot == "left" else -1.0
            support = "right" if foot == "left" else "left"
            move = np.stack([self.steps[:, 0], -side * self.steps[:, 1], 0.0 * self.steps[:, 0]], 1)
            self.stances[foot] = self.soles[support] + move
            self.may[foot] = may_kick(cfg, request, foot, self.soles[foot], self.stances[foot], cfg.step.hip_shift_y)

    def first(self, cfg: PlannerConfig) -> tuple | None:
        """The first of one step and a walk-up (each within the preferred joint speeds, then ``cfg``'s) feasible.

        Returns:
            As :meth:`one_step`, or ``None`` where neither makes the kick within ``cfg``.

        """
        stages = [(self.one_step, c) for c in speeds(cfg)]
        if cfg.step.walk_up:
            stages += [(self.walk_up, c) for c in speeds(cfg)]
        for stage, c in stages:
            found = stage(c)
            if found is not None:
                return found
        return None

    def one_step(self, cfg: PlannerConfig) -> tuple | None:
        """The shortest step of the support foot whose kick and step are both feasible within ``cfg``.

        Returns:
            ``(step, kick, kick_request, offset, walk, why)``, or ``None`` where no step makes the kick.

        """
        soles, kick_cfg = self.soles, after_step(cfg)
        lowered = np.array([0.0, 0.0, cfg.step.lower])
        ball = np.asarray(self.request.ball)
        for i, (dx, out) in enumerate(self.steps):
            for foot in self.feet:
                self.tried += 1
                if not self.may[foot][i]:
                    continue
                support = "right" if foot == "left" else "left"
                s1 = self.stances[foot][i]
                stance = {foot: soles[foot], support: s1}
                com1 = self.com0 + 0.5 * (s1 - soles[support]) * (1.0, 1.0, 0.0) - lowered
                kick_request = dataclasses.replace(
                    self.request, foot=foot, left_sole=stance["left"], right_sole=stance["right"], com_start=com1,
                    hip_position=stance_hips(cfg, foot, s1, cfg.step.lower, cfg.step.hip_shift_y)[0],
                )  # fmt: skip
                try:
                    kick = plan_one_foot(kick_request, kick_cfg)
                    step = plan_step(cfg, support, soles[support], s1, soles[foot], self.com0, ball)
                except (InfeasibleRequest, ConstraintViolation):
                    continue
                why = f"{foot}: after a step of the {support} foot, the shortest that makes a kick feasible"
                why += " with a strike window" if cfg.strike_window_required else ""
                return step, kick, kick_request, np.array([dx, out]), (), why
        return None

    def walk_up(self, cfg: PlannerConfig) -> tuple | None:
        """The shortest walk-up of both feet whose kick and steps are feasible within ``cfg`` (as :meth:`one_step`).

        Its steps are at most ``StepConfig.walk_pairs_first`` pairs; the walk-ups with a feasible kick are kept
        for :meth:`further`.
        """
        found = plan_walk_up(self.request, cfg, after_step(cfg), self.feet, self.kept.setdefault(cfg, []))
        if found is None:
            return None
        steps, kick, kick_request, move, more = found
        self.tried += more
        return self._walked(cfg, steps, kick, kick_request, move, "the shortest that makes it")

    def further(self, cfg: PlannerConfig) -> tuple | None:
        """The first kept walk-up (within the preferred joint speeds, then ``cfg``'s) feasible in more steps."""
        for c in speeds(cfg):
            found = walk_further(self.request, c, self.kept.get(c, ()))
            if found is not None:
                why = f"the first with a feasible kick that makes it in more than {c.step.walk_pairs_first} pairs"
                return self._walked(c, *found, why)
        return None

    @staticmethod
    def _walked(cfg: PlannerConfig, steps: tuple, kick: KickPlan, kick_request: KickRequest, move, why: str) -> tuple:
        """:meth:`one_step`'s tuple of a walk-up, its ``why`` saying which walk-up it is."""
        first_step, *walk = steps
        why = f"{kick.kick_foot}: after a walk-up of both feet ({len(walk) + 1} steps), {why}"
        why += " with a strike window" if cfg.strike_window_required else ""
        return first_step, kick, kick_request, move, tuple(walk), why
