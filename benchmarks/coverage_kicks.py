"""Kicking the coverage map's planned requests in MuJoCo, in this process or in several.

``benchmarks/coverage.py --kick`` kicks every planned request with the model-based kick on the nominal model
and adds each outcome to its record (:func:`kick_record`). Each kick starts from the simulation's reset, so
a kick's outcome does not depend on the kicks before it in the same simulation, and ``--workers N``
(:func:`kick_records`) splits them over ``N`` processes with the same records as one. Each kick also records
how close the feet came (:class:`FeetGap`), which :func:`feet_gap` sums up for the report.
"""

from __future__ import annotations

import multiprocessing

import numpy as np

from nao_kick.outcome import capped_errors
from nao_kick.planner import PlannerConfig, PlannerError


def _speed(v: list | None) -> float | None:
    """Horizontal speed [m/s] of a velocity ``(3,)`` (``None`` stays ``None``)."""
    return None if v is None else float(np.hypot(v[0], v[1]))


#: Farther apart than this the feet's distance is not resolved [m] (``mj_geomDistance``'s ``distmax``).
FEET_GAP_MAX = 0.05


class FeetGap:
    """The closest MuJoCo's collision shapes of the two feet (the sole box and the toe cylinder each, the
    simulation's ``contacts.foot_geoms``) come during a kick [m], at every timestep.

    What the planner's ``foot_margin`` between the feet's plan-view outlines leaves once the servos track the
    plan (a foot lifted passes farther than its outline says). Called as the metrics' ``on_timestep``, which
    it calls first; at most :data:`FEET_GAP_MAX`.
    """

    def __init__(self, sim) -> None:
        import mujoco

        self._distance = mujoco.mj_geomDistance
        feet = sim.contacts.foot_geoms
        self._pairs = [(a, b) for a in sorted(feet["left"]) for b in sorted(feet["right"])]
        self.on_timestep = sim.metrics.on_timestep
        self.closest = FEET_GAP_MAX

    def __call__(self, sim) -> None:
        self.on_timestep(sim)
        for a, b in self._pairs:
            self.closest = min(self.closest, self._distance(sim.model, sim.data, a, b, FEET_GAP_MAX, None))


def _run(sim, request) -> tuple[dict, float]:
    """The kick of ``request`` in ``sim`` (a step or walk-up first where it needs one): its result and how close
    the feet came during the kick itself (:class:`FeetGap`) [m]."""
    sim.reset(request)
    meter = FeetGap(sim)
    sim.metrics.on_timestep = meter
    try:
        while not sim.done:
            sim.apply(sim.baseline())
    finally:
        sim.metrics.on_timestep = meter.on_timestep
    return sim.result(), meter.closest


def kick_record(record: dict, sim, request) -> None:
    """Kick a planned record in MuJoCo (``sim``: a reused ``KickSimulation``) and add its outcome to it.

    The simulation plans ``request`` (the record's :class:`~nao_kick.planner.KickRequest`) again from the
    measured stance; a refusal there is kept as ``kick_limit`` and counts as a kick that never touched the
    ball (no fall, no success, the capped errors). ``feet_gap_m`` is how close the feet's collision shapes came
    during the kick (:class:`FeetGap`), ``planned_feet_gap_m`` the closest their outlines come in the plan.
    """
    try:
        result, feet_gap = _run(sim, request)
    except PlannerError as exc:
        record |= {"kicked": True, "kick_limit": getattr(exc, "limit", "verification"), "fell": False}
        record |= {"ball_touched": False, "direction_error_deg": 90.0, "speed_error_pct": 100.0, "success": False}
        return
    outcome = sim.metrics.outcome(sim)
    direction, speed = capped_errors(outcome)
    record |= {
        "kicked": True,
        "fell": bool(outcome.fell),
        "ball_touched": bool(outcome.touched),
        "ball_speed_mps": outcome.ball_speed,
        "ball_direction_deg": outcome.ball_direction_deg,
        "direction_error_deg": direction,
        "speed_error_pct": 100.0 * speed,
        "success": bool(outcome.success()),
        "kick_foot": result["kick_foot"],
        "foot_speed_mps": _speed(result.get("impact_velocity")),
        "planned_foot_speed_mps": _speed(result.get("planned_impact_velocity")),
        "window_steps": list(sim.plan.window_steps),
        "step": result["step"],
        "feet_gap_m": float(feet_gap),
        "planned_feet_gap_m": float(sim.plan.min_foot_gap_m),
    }


def _kick_all(job: tuple[PlannerConfig, list[tuple[dict, object]]]) -> list[dict]:
    """Kick ``(record, request)`` pairs in one simulation; the records with their outcomes."""
    from nao_kick_env.config import RunnerConfig
    from nao_kick_env.runner import KickSimulation

    config, pairs = job
    sim = KickSimulation(RunnerConfig(planner=config))
    for record, request in pairs:
        kick_record(record, sim, request)
    return [record for record, _ in pairs]


def kick_records(records: list[dict], requests: list, config: PlannerConfig, workers: int = 1) -> list[dict]:
    """Kick every record with its request, in ``workers`` processes (1: this one); the kicked records.

    Args:
        records: The planned records to kick, in order.
        requests: Their :class:`~nao_kick.planner.KickRequest` s.
        config: The planner's configuration the simulation plans with.
        workers: Processes to kick in (``spawn``: each builds its own simulation).

    Returns:
        The records, in order, each with its outcome (new dicts where ``workers > 1``).

    """
    pairs = list(zip(records, requests, strict=True))
    if workers <= 1 or len(pairs) < 2:
        return _kick_all((config, pairs))
    jobs = [(config, pairs[w::workers]) for w in range(workers)]
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        done = pool.map(_kick_all, jobs)
    out: list[dict] = [{}] * len(pairs)
    for w, part in enumerate(done):
        out[w::workers] = part
    return out


#: Kicks planned to pass the support foot within this [mm] are the feet margin's cases in the report.
FEET_NEAR_MM = 10.0


def feet_gap(kicked: list[dict]) -> dict | None:
    """How close the feet came in MuJoCo (collision shapes) against the plans (outlines) [mm], over the kicks.

    ``closest`` and ``touched`` (kicks whose feet met) over every kick; ``near``: the same and the most a kick
    came nearer than its plan, over the kicks planned to pass within :data:`FEET_NEAR_MM` (the margin's cases).
    """
    pairs = np.array([(r["feet_gap_m"], r["planned_feet_gap_m"]) for r in kicked if "feet_gap_m" in r]) * 1e3
    if not len(pairs):
        return None
    near = pairs[pairs[:, 1] < FEET_NEAR_MM]
    out = {"kicks": len(pairs), "closest": pairs[:, 0].min(), "touched": int((pairs[:, 0] <= 0.0).sum())}
    if len(near):
        out["near"] = {"kicks": len(near), "closest": near[:, 0].min(), "nearer": (near[:, 1] - near[:, 0]).max()}
    return out


def feet_text(g: dict | None) -> str:
    """The report's line of :func:`feet_gap` (``-`` where nothing was kicked)."""
    if g is None:
        return "-"
    text = f"closest {g['closest']:.2f} mm in MuJoCo, touching in {g['touched']} of {g['kicks']} kicks"
    if "near" in g:
        n = g["near"]
        text += (
            f"; the {n['kicks']} planned within {FEET_NEAR_MM:g} mm: closest {n['closest']:.2f} mm, at most "
            f"{n['nearer']:.2f} mm nearer than planned"
        )
    return text
