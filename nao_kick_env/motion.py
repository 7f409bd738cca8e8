"""Exported kick motions: the servo targets a simulated kick sent, one per 10 ms control tick.

A :class:`KickMotion` holds what :meth:`~nao_kick_env.runner.KickSimulation.apply` sent at each tick of one
kick, from the standing stance on: the step of the support foot where the kick needed one
(:attr:`~nao_kick_env.runner.KickSimulation.step_targets`, the first :attr:`KickMotion.step_ticks` rows), then
the kick (:attr:`~nao_kick_env.runner.KickSimulation.sent_targets`); for the 23 motors NAOqi drives
(:data:`MOTOR_JOINTS`: ``RHipYawPitch`` has no motor of its own, it follows ``LHipYawPitch``). Joint names
are NAOqi's, angles in rad, times in s.

Two file formats, chosen by the suffix (:func:`write_motion`, :func:`read_motion`):

- ``.json``: the arguments of NAOqi's ``ALMotion.angleInterpolation(names, angleLists, timeLists,
  isAbsolute)``: ``{"names": [23], "angleLists": [23][T], "timeLists": [23][T], "isAbsolute": true}`` plus
  the metadata ``request``, ``frame``, ``dt``, ``source``, ``ticks`` and ``step_ticks``, so that
  ``motion.angleInterpolation(d["names"], d["angleLists"], d["timeLists"], d["isAbsolute"])`` plays it.
- ``.csv``: header ``time_s,<23 joint names>``, one row per tick.

Tick ``k``'s target is sent at ``k * dt`` and held for one tick; it is listed at time ``(k + 1) * dt``, the
end of its tick (``angleInterpolation`` wants times > 0: the angle is reached at that time). Floats are
written with full precision (``repr``), so that reading a file back gives the targets bit for bit and an
open-loop :func:`replay` of them on the nominal model repeats the simulated kick exactly.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from nao_kick.robot import COUPLED_JOINTS, JOINT_NAMES

if TYPE_CHECKING:
    from nao_kick.planner import KickRequest
    from nao_kick_env.runner import KickSimulation

#: The joints with a motor, in :data:`~nao_kick.robot.JOINT_NAMES` order (all but the slaved ``RHipYawPitch``).
MOTOR_JOINTS: tuple[str, ...] = tuple(n for n in JOINT_NAMES if n != COUPLED_JOINTS[1])
#: The file suffixes :func:`write_motion` knows.
SUFFIXES = (".json", ".csv")
#: The frame the request of an exported motion is given in.
FRAME = (
    "kick frame: origin on the floor midway between the two sole points at the start of the kick, "
    "x forward, y left, z up; m, m/s"
)


@dataclass(frozen=True)
class KickMotion:
    """One kick's servo targets per control tick.

    Attributes:
        angles: Targets ``(T, 23)`` [rad], one row per tick, columns in :attr:`names` order.
        dt: Control period [s].
        request: The kick request (kick frame; ``ball``/``foot_target``, ``velocity``, ``foot``) and the
            planned ``kick_foot``.
        source: The controller that sent the targets (``"model_based"``, or ``"residual:<run dir>"``).
        names: Joint names ``(23,)`` (NAOqi's).
        step_ticks: How many of the first rows are the support foot's step before the kick (0: none).

    """

    angles: np.ndarray
    dt: float
    request: dict = field(default_factory=dict)
    source: str = "model_based"
    names: tuple[str, ...] = MOTOR_JOINTS
    step_ticks: int = 0

    @property
    def times(self) -> np.ndarray:
        """Times ``(T,)`` [s] at which each row's angles are reached: ``(k + 1) * dt`` for tick ``k``."""
        return np.round(self.dt * np.arange(1, len(self.angles) + 1), 9)

    @classmethod
    def from_simulation(cls, sim: KickSimulation, request: KickRequest, source: str = "model_based") -> KickMotion:
        """The targets the simulation's servos received during its last kick, the step before it included.

        These are :attr:`KickSimulation.step_targets` and :attr:`KickSimulation.sent_targets` clamped to each
        actuator's ``ctrlrange`` (the joint's range), as MuJoCo clamps them before the servo acts: a target may
        lie beyond the joint's range when it carries the QP's torque as feed-forward, and a NAO's motion API
        clamps it the same way.

        Args:
            sim: The simulation after the kick.
            request: The request it kicked (kick frame).
            source: The controller that sent the targets.

        """
        names = list(sim.robot.joint_names)
        cols = [names.index(n) for n in MOTOR_JOINTS]
        sent = np.array([*sim.step_targets, *sim.sent_targets], dtype=float).reshape(-1, len(names))
        model = sim.model
        for col, name in enumerate(names):
            if name in MOTOR_JOINTS:
                lo, hi = model.actuator_ctrlrange[model.actuator(name).id]
                sent[:, col] = np.clip(sent[:, col], lo, hi)
        req = {key: None if (v := getattr(request, key)) is None else np.asarray(v, dtype=float).tolist()
               for key in ("ball", "foot_target", "velocity")}  # fmt: skip
        req.update(foot=request.foot, kick_foot=None if sim.plan is None else sim.plan.kick_foot)
        return cls(sent[:, cols], float(sim.dt), req, source, step_ticks=len(sim.step_targets))

    def targets(self, joint_names: Sequence[str] = JOINT_NAMES) -> np.ndarray:
        """All joints' targets ``(T, len(joint_names))`` [rad] in ``joint_names`` order (the slaved one = its master).

        Args:
            joint_names: The order of the columns (``KickSimulation.apply``'s: ``robot.joint_names``).

        """
        out = np.empty((len(self.angles), len(joint_names)))
        for j, name in enumerate(joint_names):
            src = COUPLED_JOINTS[0] if name == COUPLED_JOINTS[1] else name
            out[:, j] = self.angles[:, self.names.index(src)]
        return out

    def to_json_dict(self) -> dict:
        """The ``angleInterpolation`` arguments and the metadata (see the module docstring)."""
        times = [float(t) for t in self.times]
        return {
            "names": list(self.names),
            "angleLists": [[float(a) for a in self.angles[:, j]] for j in range(len(self.names))],
            "timeLists": [list(times) for _ in self.names],
            "isAbsolute": True,
            "request": self.request,
            "frame": FRAME,
            "dt": self.dt,
            "ticks": len(self.angles),
            "step_ticks": self.step_ticks,
            "source": self.source,
        }

    def to_csv(self) -> str:
        """Header ``time_s,<names>``, then one row per tick (full-precision floats)."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(["time_s", *self.names])
        for t, row in zip(self.times, self.angles, strict=True):
            writer.writerow([repr(float(t)), *(repr(float(a)) for a in row)])
        return buf.getvalue()


def check_suffix(path: Path | str) -> str:
    """The motion file's format (``".json"`` or ``".csv"``) from its suffix.

    Raises:
        ValueError: Any other suffix.

    """
    suffix = Path(path).suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"motion file {str(path)!r}: suffix must be .json or .csv, got {suffix or 'none'!r}")
    return suffix


def write_motion(motion: KickMotion, path: Path | str) -> None:
    """Write a motion as JSON or CSV, by the suffix of ``path``.

    Raises:
        ValueError: ``path`` has neither suffix (nothing is written).

    """
    text = json.dumps(motion.to_json_dict()) if check_suffix(path) == ".json" else motion.to_csv()
    Path(path).write_text(text)


def read_motion(path: Path | str) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Read a motion file back.

    Returns:
        ``(names (23,), times (T,) [s], angles (T, 23) [rad])``; from JSON, the first joint's time list.

    Raises:
        ValueError: Unknown suffix, or a JSON file whose joints have time lists of different lengths.

    """
    text = Path(path).read_text()
    if check_suffix(path) == ".json":
        d = json.loads(text)
        if len({len(a) for a in d["angleLists"]} | {len(t) for t in d["timeLists"]}) > 1:
            raise ValueError(f"{path}: angle and time lists of different lengths")
        return list(d["names"]), np.array(d["timeLists"][0], dtype=float), np.array(d["angleLists"], dtype=float).T
    rows = list(csv.reader(io.StringIO(text)))
    data = np.array(rows[1:], dtype=float).reshape(-1, len(rows[0]))
    return rows[0][1:], data[:, 0], data[:, 1:]


def replay(sim: KickSimulation, request: KickRequest, targets: np.ndarray, step_ticks: int = 0) -> dict:
    """Replay joint targets open loop: the same targets tick by tick, no controller.

    The simulation is reset as for a closed-loop kick (stand, settle under the engine, plan from the measured
    state, place the ball; any mismatch already put into ``sim`` stays); the first ``step_ticks`` targets are
    sent during the support foot's step where the kick needs one (the engine plans the kick after it from the
    stance it measures: that plan scores the kick, it sends nothing); then ``targets[k]`` is sent at the kick's
    tick ``k`` whatever the robot does, until they run out or the robot falls.

    Args:
        sim: The simulation (nominal, or with a mismatch applied by :func:`nao_kick_env.mismatch.apply`).
        request: The kick request (kick frame): it places the ball and defines the kick's outcome.
        targets: Joint targets ``(T, 24)`` [rad] in ``JOINT_NAMES`` order (e.g. :meth:`KickMotion.targets`).
        step_ticks: How many of the first targets are the step's (:attr:`KickMotion.step_ticks`).

    Returns:
        The kick's measured figures (:meth:`KickSimulation.result`).

    Raises:
        ValueError: The motion has a step and the request needs none here, or the other way round, or the
            step's length differs from the one planned.

    """
    targets = np.asarray(targets, dtype=float)
    sim.reset(request, step_targets=targets[:step_ticks] if step_ticks else None)
    if bool(step_ticks) != bool(sim.step_targets):
        raise ValueError(
            f"the motion has {step_ticks} step ticks, but here the kick "
            + ("needs a step first" if sim.step_targets else "is made from the standing stance")
        )
    for target in targets[step_ticks:]:
        if sim.fell:
            break
        sim.apply(target)
    return sim.result()
