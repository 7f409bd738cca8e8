"""Kicking the coverage map's planned requests in MuJoCo, in this process or in several.

``benchmarks/coverage.py --kick`` kicks every planned request with the model-based kick on the nominal model
and adds each outcome to its record (:func:`kick_record`). Each kick starts from the simulation's reset, so
a kick's outcome does not depend on the kicks before it in the same simulation, and ``--workers N``
(:func:`kick_records`) splits them over ``N`` processes with the same records as one.
"""

from __future__ import annotations

import multiprocessing

import numpy as np

from nao_kick.outcome import capped_errors
from nao_kick.planner import PlannerConfig, PlannerError


def _speed(v: list | None) -> float | None:
    """Horizontal speed [m/s] of a velocity ``(3,)`` (``None`` stays ``None``)."""
    return None if v is None else float(np.hypot(v[0], v[1]))


def kick_record(record: dict, sim, request) -> None:
    """Kick a planned record in MuJoCo (``sim``: a reused ``KickSimulation``) and add its outcome to it.

    The simulation plans ``request`` (the record's :class:`~nao_kick.planner.KickRequest`) again from the
    measured stance; a refusal there is kept as ``kick_limit`` and counts as a kick that never touched the
    ball (no fall, no success, the capped errors).
    """
    from nao_kick_env.runner import run_kick

    try:
        result, sim = run_kick(request, sim=sim)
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
