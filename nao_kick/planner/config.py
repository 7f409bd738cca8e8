"""Planner configuration: robot geometry and the derived foot velocity / acceleration bounds.

The foot geometry, the sole depth below the ankle and the ball radius default to
:mod:`nao_kick.constants` (read from the robot and scene files).

Derivation of the dynamic bounds (NAO V5 leg, numbers from ``shared/nao_v5/parameters.json``,
copied here once; the file is NOT read at run time)
----------------------------------------------------------------------------------------------

Leg geometry: thigh ``L1 = 0.100 m``, tibia ``L2 = 0.1029 m``, ankle 0.04519 m above the sole point.
At the kick stance the hip joint centre is 0.232 m above the floor, so the hip-to-ankle distance is
``r = 0.232 - 0.04519 = 0.187 m``; by the law of cosines the knee is flexed by
``acos((r^2 - L1^2 - L2^2) / (2 L1 L2)) = 45.7 deg`` (thigh 23.2 deg forward, tibia 22.5 deg back).

Velocity: the joints' speed limits through the leg's Jacobian (:mod:`.leg`), not a per-axis box. At every
sample the motor rates that the foot's velocity asks for at that posture (HipRoll with AnkleRoll, HipPitch,
KneePitch, AnklePitch; the foot kept flat) stay within ``joint_speed_fraction`` of each motor's no-load speed
(``dcmotor`` ``nominal`` in the robot file: 4.53 rad/s roll, 6.96 rad/s pitch). A DC motor's torque falls
linearly to zero at its no-load speed, so a joint planned at the full no-load speed would have no torque left
to hold the swinging leg against gravity (0.61 N m at the hip with the leg swung 30 deg, 14 % of the hip
pitch motor's 4.25 N m stall torque) or to follow the plan's accelerations. The leg-alone model is
conservative, though: in MuJoCo's whole-body kick the pelvis and torso take part of the motion off the kicking
leg's motors, so the hard bound is 1.0. AnklePitch, which keeps the sole flat against the shank's pitch, is
the one a forward swing asks most of (the whole leg's pitch), and over 38 workspace kicks it turned at 0.63 of
the model's rate (median of MuJoCo's peak over the model's; p25 0.52, p75 0.79; ``python -m
studies.joint_rate_share``): its rate is planned at 0.7 of the model's (``joint_rate_share``), on the
conservative side of that median. KneePitch, which the fast side kicks ask most of, turned at 0.48 (p90 0.94)
and is planned at 0.8; HipRoll and HipPitch at the model's (HipPitch's median 0.81 but p90 1.21).
Yet kicks planned up to the bound fall more often over the workspace than kicks within 0.8 of it (fast kicks
across the body), so a kick is planned within ``joint_speed_preferred`` (0.8) wherever it can be with as few
steps, and up to ``joint_speed_fraction`` only where it cannot. Where the knee must stretch (the sole well
ahead of the hip, near the floor) the leg is slow, as on the robot.

Acceleration (simulator torque limits: pitch joints 3.023 N m, roll 3.348 N m).  Lumped swing leg
(thigh 0.38968 kg, tibia 0.30142 kg, ankle-pitch link 0.13416 kg, foot 0.17184 kg: 0.997 kg, CoM
0.125 m from the hip), link inertias from the URDF CoM tensors:

* hip pitch: links 0.0213 kg m^2 + reflected rotor ~0.005 kg m^2 = 0.0263 kg m^2.  Gravity torque of
  the leg swung 30 deg: ``0.997 * 9.81 * 0.125 * sin 30 = 0.61 N m``; available
  ``3.023 - 0.61 = 2.41 N m`` -> ``2.41 / 0.0263 = 92 rad/s^2`` -> ``92 * 0.187 = 17.1 m/s^2`` at
  the foot.  Minus ~12 % for neglected velocity-product terms -> ``a_max[0] = 15 m/s^2``.
* hip roll: links 0.0207 kg m^2 + rotor reflected through the 201.3 gear (x(201.3/130.85)^2 = 2.37
  -> 0.012 kg m^2) = 0.0325 kg m^2; gravity ~0.35 N m; ``(3.348 - 0.35) / 0.0325 * 0.187 = 17.2``
  -> ``a_max[1] = 15 m/s^2``.
* vertical via the knee: tibia+foot about the knee 0.0058 + rotor 0.005 = 0.0108 kg m^2, gravity
  ~0.3 N m -> ``(3.023 - 0.3) / 0.0108 = 252 rad/s^2`` times ``dr/dq = 0.0394 m`` = 9.9 m/s^2 at the
  stance -> ``a_max[2] = 10 m/s^2``.

These joint-level figures (computed with the URDF efforts; the simulator's servos, stall torque x ratio
x 0.5 = 4.25 / 6.54 N m, allow more) ignore balance, which binds first.  Accelerating the swing leg
pushes back on the body: with the leg's CoM moving at ~0.67 of the foot's acceleration ``a`` at
~0.107 m height and its rotation about the hip (0.0213 kg m^2, ``alpha = a / 0.187``), the moment
about the support sole is ``~0.185 a`` N m, which moves the support CoP by ``0.185 a / (m g) =
0.0036 a`` m (m g = 52 N).  The controller keeps the CoP 15 mm inside the sole's flat part, leaving
~0.020 m laterally (86 mm wide sole) and ~0.036 m forward/back of the CoM target, so
``a_y <= 0.020 / 0.0036 = 5.6`` and ``a_x <= 0.036 / 0.0036 = 10`` m/s^2 from the leg alone; the arms
and torso absorb part of the moment.  Defaults: ``a_max = (12, 6, 8) m/s^2``: forward and lateral at
these balance bounds (the forward one raised by the share the arms and torso absorb), vertical below the
joint-level 10 m/s^2, so that the support CoP stays inside the sole (``tests/test_kick.py`` checks the
tracking and the CoP in MuJoCo).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from nao_kick import validate as check
from nao_kick.constants import (
    BALL_RADIUS,
    FOOT_HEIGHT,
    FOOT_X_BACK,
    FOOT_X_TOE,
    FOOT_Y_INNER,
    LEG_NO_LOAD_SPEED,
    SOLE_BELOW_ANKLE,
    THIGH_LENGTH,
    TIBIA_LENGTH,
    TOE_RADIUS,
    TOE_Y_OFFSET,
)

from .errors import InvalidRequest
from .impact import check_knots
from .step_config import StepConfig

#: Default derived bounds (see module docstring).
A_MAX_DEFAULT = (12.0, 6.0, 8.0)
#: AnklePitch's planned share of the leg-alone model's rate in the whole-body kick (see module docstring).
ANKLE_PITCH_SHARE = 0.7
#: KneePitch's planned share of the leg-alone model's rate in the whole-body kick (see module docstring).
KNEE_PITCH_SHARE = 0.8
#: qpsolvers backends the planner accepts (the installed dependencies).
SOLVERS = ("daqp", "proxqp", "osqp")

_OWNER = "PlannerConfig"
#: Vector fields: (length, whether every entry must be > 0).
_VECTORS = {
    "left_sole": (3, False),
    "right_sole": (3, False),
    "hip_left": (3, False),
    "hip_right": (3, False),
    "joint_speed_max": (4, True),
    "joint_rate_share": (4, True),
    "a_max": (3, True),
    "com_offset_left": (2, False),
    "com_offset_right": (2, False),
}
#: Knots of the impact model's gain table (:mod:`.impact`) and their range.
_KNOTS = {
    "gain_angle_knots_deg": (-90.0, 90.0),
    "gain_speed_knots_mps": (0.0, math.inf),
    "direction_angle_knots_deg": (-90.0, 90.0),
}
#: The fields of the impact model (:mod:`.impact`), calibrated together in MuJoCo (``studies.impact_tables``).
IMPACT_MODEL_FIELDS = (
    "ball_speed_gain", "gain_angle_knots_deg", "gain_speed_knots_mps", "gain_factors", "gain_factor_no_window",
    "direction_angle_knots_deg", "direction_offsets_deg",
)  # fmt: skip
#: The largest direction offset of the impact model [deg].
MAX_DIRECTION_OFFSET_DEG = 15.0
_POSITIVE = (
    "dt", "ankle_height", "foot_x_toe", "toe_radius", "toe_height", "foot_inner_half_width", "ball_radius",
    "reach_max", "max_height", "com_height", "thigh_length", "tibia_length", "shift_time", "shift_back_time",
    "lift_time", "ball_speed_gain", "gain_factor_no_window", "lateral_accel_per_speed", "lateral_accel_min",
    "max_foot_spread",
)  # fmt: skip
_NON_NEGATIVE = (
    "dwell_time", "foot_margin", "reach_cut_margin", "min_clearance", "jerk_weight", "qp_margin",
    "joint_speed_margin", "verify_tol", "strike_height", "max_vz_fraction", "strike_window", "follow_through",
)  # fmt: skip


@dataclass(frozen=True)
class PlannerConfig:
    """Geometry, limits and search settings of the kick planner (SI units, kick frame).

    Attributes:
        dt: Control period [s].
        left_sole: Default start position of the left sole point [m], (3,).
        right_sole: Default start position of the right sole point [m], (3,).
        ankle_height: Ankle centre above the sole point [m] (foot kept flat).
        foot_x_back: Rear edge of the foot outline in the foot frame [m].
        foot_x_toe: x of the toe cylinder axis in the foot frame [m].
        toe_y_offset: Outward y offset of the toe cylinder axis [m] (+ for left, - for right foot).
        toe_radius: Radius of the toe half-disc / cylinder [m].
        toe_height: Height of the toe cylinder above the sole [m].
        foot_inner_half_width: Sole point to inner foot edge [m].
        ball_radius: Ball radius [m].
        strike_height: Contact height above the sole at impact [m] (sole z = ball z - this).
        max_kick_angle_deg: Max |angle| of the kick direction from +x [deg] (ball form).
        max_vz_fraction: Max ``|v_z| / |v_xy|`` of the requested impact velocity (ball form).
        foot_margin: Min gap of the feet's plan-view outlines [m] (:mod:`.outline`; results: *Margin between the feet*).
        max_foot_spread: The kicking sole point's greatest outward lateral distance from the support sole point
            during a kick [m] (the stance's is 0.10). A leg swung far out and back moves the whole-body CoM by
            its mass share; beyond about 0.19 m the controller no longer holds the CoM over the support sole
            and fast side kicks tip over after the contact (docs/results.md, *Foot spread of the side kicks*).
        hip_left: Hip joint centre (HipRoll/HipPitch) of the left leg [m], (3,).
        hip_right: Hip joint centre of the right leg [m], (3,).
        hip_shift_y: Lateral shift of the kicking hip toward the support foot during single support [m].
        reach_max: Max hip-to-ankle distance [m] (stretched 0.2029 minus knee-singularity margin).
        reach_cut_margin: The polyhedral reach cuts sit at ``reach_max - reach_cut_margin`` [m].
        min_clearance: Min sole height once lifted [m].
        max_height: Max sole height [m].
        lift_time: Duration of the vertical-only lift-off / touch-down windows [s].
        thigh_length: Hip-to-knee length of the leg [m] (robot file).
        tibia_length: Knee-to-ankle length of the leg [m] (robot file).
        joint_speed_max: No-load speed [rad/s], (4,), of the motors of :data:`~.leg.RATE_JOINTS` (HipRoll with
            AnkleRoll: the slower of the two; HipPitch, KneePitch, AnklePitch), from the robot file.
        joint_rate_share: Share of the leg-alone model's rate (:func:`~.leg.rate_map`: the hip fixed, the foot
            flat) that each motor of :data:`~.leg.RATE_JOINTS` turns at in the whole-body kick [-], (4,): the
            joint-speed rows, their pre-checks and :func:`~.verify.verify` bound this share of the model's
            rate (:func:`~.leg.leg_rate_maps`). See the module docstring.
        joint_speed_fraction: Share of the no-load speed each leg motor may be planned at, in (0, 1] (the
            rest of the torque-speed line is left for gravity and the plan's accelerations).
        joint_speed_preferred: Share of the no-load speed each leg motor is planned at where a kick can be
            made so with as few steps, in (0, 1]; only where none can, up to ``joint_speed_fraction``
            (:func:`~.step_kick.plan_step_kick`, :func:`~.step_kick.plan_stance_kick`).
        joint_speed_margin: Relative tightening of the joint-speed rows in the QP [-] (their Jacobian is
            taken at the previous solution's samples; the exact check at the final samples is untightened).
        a_max: Per-axis foot acceleration bound [m/s^2], (3,).
        lateral_accel_per_speed: A ball request's lateral foot acceleration bound per requested ball speed
            [1/s]: ``min(a_max[1], max(lateral_accel_min, this x speed))``. The roll motors and the support fall
            behind a fast lateral wind-up by about the same foot speed at any kick speed, which a slow kick
            feels the most (docs/results.md, *Speed error: slow kicks*).
        lateral_accel_min: The least lateral bound of a slow ball request [m/s^2] (``a_max[1]`` or more: none).
        jerk_weight: Weight of the squared acceleration differences in the QP cost (acc. weight is 1).
        max_steps: Max number of steps per phase explored by the minimum-time search. 64 (0.64 s) keeps the
            longest kick under about 2 s; over the workspace the longest planned phase takes 50 steps, and
            the search's cost is in proving the infeasible ones (a QP of ``3 max_steps`` variables).
        max_cut_rounds: Max lazy-constraint / reach cutting-plane rounds per number of steps.
        solver: qpsolvers backend name, one of :data:`SOLVERS`. The default ``daqp`` is a dual
            active-set solver for small dense QPs like these (``benchmarks/bench_planner.py`` compares
            the backends).
        com_height: Default CoM height [m] (held constant).
        com_offset_left: CoM target relative to the left (support) sole point [m], (2,); default the
            centre of the FSR support rectangle.
        com_offset_right: Same for the right support foot [m], (2,).
        shift_time: Duration of the CoM shift onto the support foot before lift-off [s].
        shift_back_time: Duration of the CoM shift back after touch-down [s].
        dwell_time: How long the CoM holds over the support foot after the shift, before the unloading and
            lift-off [s] (0 for the standing stance's kicks; a kick after a step takes ``step.dwell_time``).
        approach_steps: Steps [-] at the end of the kick phase (before the contact, or the strike window's
            start) whose horizontal foot acceleration is bounded by ``approach_accel_fraction x a_max`` (0:
            none). The whole-body controller falls behind the plan's foot acceleration where its limits bind
            (the motors' torque-speed lines, the support sole's CoP), so a foot still speeding up at the contact
            meets the ball slower and at another angle than planned; a gentler approach trades that error for
            a longer swing (docs/results.md, *Speed error: the kicks without a strike window*).
        approach_accel_fraction: Share of ``a_max`` (x and y) the approach may use, in (0, 1].
        qp_margin: Tightening of every QP inequality [SI units of the row] against solver tolerance.
        verify_tol: Tolerance of :func:`verify` [SI units].
        strike_window: Distance the foot travels at the constant impact velocity before the planned contact
            [m] (0: none), as whole steps ``ceil(w / (|v| dt))``: a ball found up to this much closer than
            perceived along the kick is still met at the requested velocity. Without it the foot accelerates
            up to the contact (at up to ``a_max``), so an early contact is a slow one.
        ball_speed_gain: Impact model (:mod:`.impact`): the scale of the ball's speed as it leaves the foot per
            planned foot speed at impact [-]. A ball request's velocity is the ball's; the foot is planned to
            strike at ``velocity / gain``, ``gain = ball_speed_gain x`` the factor of ``gain_factors`` at the
            kick's outward angle and speed. The defaults are calibrated for the simulated SPL ball over the
            workspace (``python -m studies.impact_tables``).
        gain_angle_knots_deg: Outward-angle knots of the gain table [deg] (``side * angle``: + towards the
            kicking foot's outer side), strictly increasing within [-90, 90].
        gain_speed_knots_mps: Requested-speed knots of the gain table [m/s] (horizontal ball speed),
            strictly increasing, >= 0.
        gain_factors: The gain's factor [-] (> 0) at each angle knot (rows) and speed knot (columns),
            interpolated bilinearly in between and held constant beyond the end knots.
        gain_factor_no_window: The gain's factor [-] (> 0) for a kick planned without a strike window (where
            the full and the half window are infeasible, or ``strike_window`` is 0): the foot then speeds up
            until the planned contact, meets the ball slower as it lags its plan, and brakes through the
            contact.
        direction_angle_knots_deg: Requested outward-angle knots of the direction offsets [deg], strictly
            increasing within [-90, 90].
        direction_offsets_deg: How much more outward than aimed the ball leaves at each knot [deg] (within
            +-15), interpolated linearly and constant beyond the end knots: a ball request is planned along
            its direction turned by the offset the other way (:func:`~.impact.aim`). Calibrated like the gain
            (``python -m studies.impact_tables``).
        strike_window_required: Whether a plan must have a strike window (the full or the half one): where
            neither is feasible the request is refused (the half window's limit, mostly ``"strike_window"``)
            instead of planned without one. :func:`~.step_kick.plan_step_kick` searches its stances with it first
            (``StepConfig.strike_window_first``).
        follow_through: The same after the contact [m]: a ball up to this much farther than perceived is
            still met at the requested velocity (without it the foot brakes from the contact on).
        step: The step the kick may take first (:mod:`.step`), when the stance cannot make it.

    """

    dt: float = 0.01
    left_sole: tuple[float, float, float] = (0.0, 0.050, 0.0)
    right_sole: tuple[float, float, float] = (0.0, -0.050, 0.0)
    ankle_height: float = SOLE_BELOW_ANKLE
    foot_x_back: float = FOOT_X_BACK
    foot_x_toe: float = FOOT_X_TOE
    toe_y_offset: float = TOE_Y_OFFSET
    toe_radius: float = TOE_RADIUS
    toe_height: float = FOOT_HEIGHT
    foot_inner_half_width: float = FOOT_Y_INNER
    ball_radius: float = BALL_RADIUS
    strike_height: float = 0.030
    max_kick_angle_deg: float = 90.0
    max_vz_fraction: float = 0.25
    foot_margin: float = 0.005
    max_foot_spread: float = 0.185
    hip_left: tuple[float, float, float] = (0.0, 0.050, 0.232)
    hip_right: tuple[float, float, float] = (0.0, -0.050, 0.232)
    hip_shift_y: float = 0.0
    reach_max: float = 0.195
    reach_cut_margin: float = 0.0005
    min_clearance: float = 0.005
    max_height: float = 0.100
    lift_time: float = 0.08
    thigh_length: float = THIGH_LENGTH
    tibia_length: float = TIBIA_LENGTH
    joint_speed_max: tuple[float, float, float, float] = (
        min(LEG_NO_LOAD_SPEED["HipRoll"], LEG_NO_LOAD_SPEED["AnkleRoll"]),
        LEG_NO_LOAD_SPEED["HipPitch"],
        LEG_NO_LOAD_SPEED["KneePitch"],
        LEG_NO_LOAD_SPEED["AnklePitch"],
    )
    joint_rate_share: tuple[float, float, float, float] = (1.0, 1.0, KNEE_PITCH_SHARE, ANKLE_PITCH_SHARE)
    joint_speed_fraction: float = 1.0
    joint_speed_preferred: float = 0.8
    joint_speed_margin: float = 0.02
    a_max: tuple[float, float, float] = A_MAX_DEFAULT
    lateral_accel_per_speed: float = 8.0
    lateral_accel_min: float = 3.0
    jerk_weight: float = 0.05
    max_steps: int = 64
    max_cut_rounds: int = 12
    solver: str = "daqp"
    com_height: float = 0.26
    com_offset_left: tuple[float, float] = (0.020, 0.0034)
    com_offset_right: tuple[float, float] = (0.020, -0.0034)
    shift_time: float = 0.40
    shift_back_time: float = 0.40
    dwell_time: float = 0.0
    approach_steps: int = 0
    approach_accel_fraction: float = 1.0
    qp_margin: float = 1e-7
    verify_tol: float = 1e-6
    strike_window: float = 0.012
    follow_through: float = 0.012
    ball_speed_gain: float = 1.26
    gain_angle_knots_deg: tuple[float, ...] = (-90.0, -60.0, -30.0, 0.0, 30.0, 60.0)
    gain_speed_knots_mps: tuple[float, ...] = (0.3, 1.0)
    gain_factors: tuple[tuple[float, ...], ...] = (
        (0.914, 0.923), (0.924, 0.945), (0.971, 0.971), (1.018, 1.005), (1.018, 0.993), (0.962, 0.908)
    )  # fmt: skip
    gain_factor_no_window: float = 0.923
    direction_angle_knots_deg: tuple[float, ...] = tuple(-82.5 + 15.0 * i for i in range(12))
    direction_offsets_deg: tuple[float, ...] = (0.3, 1.4, 2.3, 3.0, 2.9, 1.6, 0.9, 0.3, -0.3, -0.5, -1.1, -1.2)
    strike_window_required: bool = False
    step: StepConfig = field(default_factory=StepConfig)

    def __post_init__(self) -> None:
        err = InvalidRequest
        for f in fields(self):
            name, value = f.name, getattr(self, f.name)
            if name in _KNOTS:
                n = len(value) if hasattr(value, "__len__") else -1
                value = check.vector(_OWNER, name, value, n, error=err)
                check_knots(_OWNER, name, value, *_KNOTS[name])
            elif name == "step":
                value = check.instance(_OWNER, name, value, StepConfig)
            elif name == "strike_window_required":
                value = check.flag(_OWNER, name, value)
            elif name == "gain_factors":  # after the knots (field order)
                value = self._gain_factors(value)
            elif name == "direction_offsets_deg":  # after its knots
                value = check.vector(_OWNER, name, value, len(self.direction_angle_knots_deg), error=err)
                if max(abs(v) for v in value) > MAX_DIRECTION_OFFSET_DEG:
                    raise err(f"{_OWNER}.{name}: {value} must lie within +-{MAX_DIRECTION_OFFSET_DEG} deg")
            elif name in _VECTORS:
                n, positive = _VECTORS[name]
                value = check.vector(_OWNER, name, value, n, positive=positive, error=err)
            elif name in ("max_steps", "max_cut_rounds"):
                value = check.integer(_OWNER, name, value, lo=1, error=err)
            elif name == "approach_steps":
                value = check.integer(_OWNER, name, value, lo=0, error=err)
            elif name == "solver":
                value = check.choice(_OWNER, name, value, SOLVERS, error=err)
            elif name in _POSITIVE:
                value = check.number(_OWNER, name, value, lo=0.0, lo_open=True, error=err)
            elif name in _NON_NEGATIVE:
                value = check.number(_OWNER, name, value, lo=0.0, error=err)
            elif name == "foot_x_back":
                value = check.number(_OWNER, name, value, hi=0.0, hi_open=True, error=err)
            elif name in ("joint_speed_fraction", "joint_speed_preferred", "approach_accel_fraction"):
                value = check.number(_OWNER, name, value, lo=0.0, lo_open=True, hi=1.0, error=err)
            elif name == "max_kick_angle_deg":
                value = check.number(_OWNER, name, value, lo=0.0, lo_open=True, hi=90.0, error=err)
            else:
                value = check.number(_OWNER, name, value, error=err)
            object.__setattr__(self, name, value)
        if not self.min_clearance < self.max_height:
            raise err(f"{_OWNER}.max_height: {self.max_height} must exceed min_clearance {self.min_clearance}")
        if self.strike_height > self.toe_height:
            raise err(f"{_OWNER}.strike_height: {self.strike_height} must be within the toe height {self.toe_height}")
        if self.reach_cut_margin >= self.reach_max:
            raise err(f"{_OWNER}.reach_cut_margin: {self.reach_cut_margin} must be < reach_max {self.reach_max}")
        if self.reach_max >= self.thigh_length + self.tibia_length:
            raise err(
                f"{_OWNER}.reach_max: {self.reach_max} must be shorter than the stretched leg "
                f"{self.thigh_length + self.tibia_length} (the leg's Jacobian is singular there)"
            )
        if self.strike_window_required and max(self.strike_window, self.follow_through) <= 0.0:
            raise err(f"{_OWNER}.strike_window_required: no strike window or follow-through is configured")
        if self.k_lift < 1:
            raise err(f"{_OWNER}.lift_time: {self.lift_time} must be at least one dt ({self.dt})")

    def _gain_factors(self, value) -> tuple[tuple[float, ...], ...]:
        """``gain_factors`` validated: one row per angle knot, one positive factor per speed knot."""
        rows, n = len(self.gain_angle_knots_deg), len(self.gain_speed_knots_mps)
        label = f"{_OWNER}.gain_factors"
        if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != rows:
            raise InvalidRequest(f"{label}: must be {rows} rows (one per angle knot), got {value!r}")
        return tuple(
            check.vector(_OWNER, f"gain_factors[{i}]", r, n, positive=True, error=InvalidRequest)
            for i, r in enumerate(value)
        )

    @property
    def k_lift(self) -> int:
        """Number of steps of the vertical-only lift-off / touch-down windows."""
        return int(round(self.lift_time / self.dt))

    @property
    def joint_speed_limit(self) -> tuple[float, ...]:
        """Planned rate bound [rad/s] of each motor of :data:`~.leg.RATE_JOINTS`: fraction x no-load speed."""
        return tuple(self.joint_speed_fraction * w for w in self.joint_speed_max)

    @property
    def foot_separation(self) -> float:
        """Minimum centre-to-centre lateral distance of the two sole points [m]."""
        return 2.0 * self.foot_inner_half_width + self.foot_margin
