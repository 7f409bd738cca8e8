"""Configuration of the step that the kick may take first, when the stance cannot reach the ball.

A NAO stands with its hips 0.23 m above the floor and its legs 0.195 m long at most from hip to ankle, so a
flat foot reaches only about 6 cm ahead of its hip at the floor (12 cm lifted 3 cm). From the standing
stance most of the workspace is therefore out of reach or needs the kicking foot where the support foot
stands (docs/results.md, *Coverage of the workspace*). Like the in-walk kicks of SPL teams, the kick then
first steps the support foot to where the kick can be made: the support foot is placed, the weight moves
onto it, and the kick starts from that stance.
"""

from __future__ import annotations

from dataclasses import dataclass

from nao_kick import validate as check

from .errors import InvalidRequest

_OWNER = "StepConfig"


@dataclass(frozen=True)
class StepConfig:
    """Where the support foot may step before a kick, and how the step moves (SI units, kick frame).

    Attributes:
        enabled: Whether a kick that the standing stance cannot make may step first (the shortest step of
            the support foot that makes it feasible). A request the stance can make is planned from the stance
            either way; with steps and walk-ups 91 % of the workspace's requests are planned (63 % with one
            step of the support foot at most), 25 % from the stance alone (docs/results.md, *Coverage of the
            workspace*).
        forward_range: Range of the support foot's displacement along x [m] (``(low, high)``).
        outward_range: Range of its lateral displacement away from the kicking foot [m] (negative:
            towards it).
        grid: Spacing of the candidate displacements [m]; they are tried in order of length, the shortest
            step that makes the kick feasible is taken.
        height: Sole height at the step's mid-point [m].
        lower: How much lower the CoM and the hips stand from the step's first weight shift on [m] (knees
            bent further), for the step and the kick after it: it lengthens the legs' horizontal reach
            (0.195 m hip to ankle at most).
        hip_shift_y: How far towards the supporting foot the pelvis stands in single support [m], beyond the
            standing stance's hips (``PlannerConfig.hip_left`` / ``hip_right``), for the step and the kick
            after it: in MuJoCo the pelvis goes over the support foot (docs/results.md, *Coverage of the
            workspace*). The standing stance's kicks are planned with ``PlannerConfig.hip_shift_y`` (0), which
            their kicks in MuJoCo bear out; the wider swings of the kicks after a step do not: with the hips
            too far from the support foot the planner asks the foot for places the leg cannot reach, and the
            robot tips towards the kicking leg (``python -m studies.step_hip_shift``).
        swing_time: The step's nominal swing time [s]: the foot passes its mid-point at 1.5 x the mean speed of
            a step of this duration.
        a_max: Per-axis bound on the stepping foot's acceleration [m/s^2], (3,): below the kick's, so that the
            step moves the support CoP little.
        walk_up: Whether a kick that neither the stance nor a step of the support foot can make may walk up
            first: both feet step by the same displacement (:mod:`.walk`), and the kick starts from the standing
            stance so moved (side kicks and balls far to the side, where the kicking foot's own start is out of
            its hip's reach once the support foot alone has stepped).
        walk_outward_range: Range of a walk-up's lateral displacement, away from the kicking foot [m] (negative:
            towards it); along x it is ``forward_range``.
        walk_hip_shift_y: How far towards the supporting foot the pelvis stands in the kick after a walk-up [m],
            beyond the standing stance's hips (lowered by ``lower`` as after any step): measured in MuJoCo at such a
            kick's lift-off, 6.5 cm; with the standing stance's 0, 38 of 95 walk-up kicks fell on the nominal
            model, 5 of 80 with 5.5 cm (``python -m studies.walk_up --part hips``).
        walk_pairs: The most pairs of steps a walk-up may take (each pair moves the stance by an equal share).
        walk_pairs_first: How many pairs every displacement is tried with before any is tried with more (up to
            ``walk_pairs``): a shorter displacement in more steps does not come before a longer one in fewer,
            and the requests that a walk-up of ``walk_pairs_first`` pairs makes are planned as with that many
            at most. The third pair reaches balls farther to the side, each pair of steps moving the stance
            about 4 cm at most laterally (docs/results.md, *Coverage of the workspace*).
        walk_dwell_time: How long each step of a walk-up holds the CoM over the standing foot before lift-off [s]:
            a step that follows another starts before the CoM has settled, and under the randomized model
            mismatch (its actuation latency above all) 11 of 23 walk-ups fell during the steps without it, 2
            with it (docs/results.md, *Walk-up*; ``python -m studies.walk_up --part dwell``).
        strike_window_first: Whether :func:`~.step_kick.plan_step_kick` searches the stance, the steps and the
            walk-ups for a kick with a strike window before it takes one without
            (``PlannerConfig.strike_window_required``): kicks without the window carry most of the speed error,
            and most of them have one after a step or a walk-up (docs/results.md, *Speed error*).
        dwell_time: How long the kick after a step holds the CoM over its support foot between the weight
            shift and the unloading before lift-off [s] (``PlannerConfig.dwell_time`` of that kick). The
            stance after a step is wider than the standing one, the weight shift longer (8-9 cm against 5),
            and under an actuation latency of 10-20 ms the CoM lags it: without the dwell it is still 3-4 cm
            inside the support sole at lift-off and the robot tips over the sole's inner edge
            (``python -m studies.step_falls``).

    """

    enabled: bool = True
    forward_range: tuple[float, float] = (-0.06, 0.10)
    outward_range: tuple[float, float] = (-0.04, 0.10)
    grid: float = 0.02
    height: float = 0.02
    lower: float = 0.02
    hip_shift_y: float = 0.055
    swing_time: float = 0.30
    a_max: tuple[float, float, float] = (4.0, 4.0, 4.0)
    dwell_time: float = 0.40
    walk_up: bool = True
    walk_outward_range: tuple[float, float] = (-0.12, 0.12)
    walk_hip_shift_y: float = 0.055
    walk_pairs: int = 3
    walk_pairs_first: int = 2
    walk_dwell_time: float = 0.6
    strike_window_first: bool = True

    def __post_init__(self) -> None:
        err = InvalidRequest
        object.__setattr__(self, "enabled", check.flag(_OWNER, "enabled", self.enabled))
        object.__setattr__(self, "walk_up", check.flag(_OWNER, "walk_up", self.walk_up))
        first = check.flag(_OWNER, "strike_window_first", self.strike_window_first)
        object.__setattr__(self, "strike_window_first", first)
        pairs = check.integer(_OWNER, "walk_pairs", self.walk_pairs, lo=1, hi=4, error=err)
        object.__setattr__(self, "walk_pairs", pairs)
        first_pairs = check.integer(_OWNER, "walk_pairs_first", self.walk_pairs_first, lo=1, hi=pairs, error=err)
        object.__setattr__(self, "walk_pairs_first", first_pairs)
        for name in ("forward_range", "outward_range", "walk_outward_range"):
            object.__setattr__(self, name, check.interval(_OWNER, name, getattr(self, name), -0.2, 0.2, error=err))
        lower = check.number(_OWNER, "lower", self.lower, lo=0.0, hi=0.05, error=err)
        object.__setattr__(self, "lower", lower)
        for name in ("hip_shift_y", "walk_hip_shift_y"):
            shift = check.number(_OWNER, name, getattr(self, name), lo=0.0, hi=0.1, error=err)
            object.__setattr__(self, name, shift)
        for name in ("grid", "height", "swing_time"):
            value = check.number(_OWNER, name, getattr(self, name), lo=0.0, lo_open=True, error=err)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "a_max", check.vector(_OWNER, "a_max", self.a_max, 3, positive=True, error=err))
        for name in ("dwell_time", "walk_dwell_time"):
            dwell = check.number(_OWNER, name, getattr(self, name), lo=0.0, hi=2.0, error=err)
            object.__setattr__(self, name, dwell)
