"""Minimum-time search over the number of steps of one phase.

:func:`search_min_steps` starts at a closed-form lower bound (per-axis bang-bang time under ``a_max``),
gallops upward until a number of steps is feasible and bisects the last gap. Each trial is
:func:`~.solve.solve_phase`, which reports "not feasible for this N" and never an unchecked trajectory.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .config import PlannerConfig
from .outline import outline_gap
from .qp import PhaseSpec
from .solve import solve_phase

#: The four corners of a box of half-sizes ``(hx, hy)``, as multipliers.
_CORNERS = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]])


def min_time_1d(x0: float, v0: float, xf: float, vf: float, amax: float) -> float:
    """Minimum time of a double integrator from ``(x0, v0)`` to ``(xf, vf)`` with ``|a| <= amax``.

    Bang-bang (continuous time, no velocity bound) -- a lower bound on the discrete problem, since
    piecewise-constant accelerations are a subset of the continuous controls.
    """
    dx = xf - x0
    best = math.inf
    for sgn in (1.0, -1.0):
        vp2 = sgn * amax * dx + 0.5 * (v0 * v0 + vf * vf)
        if vp2 < 0:
            continue
        vp = sgn * math.sqrt(vp2)
        t1 = (vp - v0) / (sgn * amax)
        t2 = (vp - vf) / (sgn * amax)
        if t1 >= -1e-12 and t2 >= -1e-12:
            best = min(best, max(t1, 0.0) + max(t2, 0.0))
    return best if math.isfinite(best) else 0.0


def lower_bound_steps(spec: PhaseSpec, cfg: PlannerConfig) -> int:
    """Closed-form lower bound on the number of steps of a phase (per-axis bang-bang)."""
    t = 0.0
    for ax in range(3):
        ta = min_time_1d(spec.x0[ax], spec.v0[ax], spec.xf[ax], spec.vf[ax], cfg.a_max[ax])
        if ax < 2:
            ta += cfg.k_lift * cfg.dt
        t = max(t, ta)
    return max(cfg.k_lift + 1, int(math.ceil(t / cfg.dt - 1e-9)))


def enters_support_foot(spec: PhaseSpec, cfg: PlannerConfig) -> bool:
    """Whether every trajectory of the phase brings the foot's outline within ``foot_margin`` of the support foot's.

    A proof of infeasibility for every number of steps the search tries: at sample ``k`` (``1 <= k`` below the
    closed-form lower bound, so present in every trial) the sole is within ``v0 t_k +- a_max t_k^2 / 2`` per
    horizontal axis of its start (the double integrator with ``|a| <= a_max``), a box, and ``k`` samples before
    the end within ``-vf t_k +- a_max t_k^2 / 2`` of its end; where all four corners of a box are within the
    margin of the support foot's outline, so is the whole box (the set of such points is convex), and no
    trajectory meets the clearance at that sample. It catches a phase that starts close to the support foot
    and moving towards it too fast to brake (a return after a kick across the body), or that must arrive at
    its end from within the margin.
    """
    k = np.arange(1, lower_bound_steps(spec, cfg))
    if k.size == 0:
        return False
    t = k * cfg.dt
    after_start = spec.x0[:2] + spec.v0[:2] * t[:, None]
    before_end = spec.xf[:2] - spec.vf[:2] * t[:, None]
    centre = np.concatenate([after_start, before_end]) - spec.support[:2]
    half = np.tile(0.5 * np.asarray(cfg.a_max[:2]) * t[:, None] ** 2, (2, 1))
    corners = (centre[:, None, :] + half[:, None, :] * _CORNERS[None]).reshape(-1, 2)
    gap = outline_gap(corners, cfg, spec.side).reshape(-1, 4)
    return bool(np.any(np.all(gap < cfg.foot_margin - 1e-6, axis=1)))


def search_min_steps(spec: PhaseSpec, cfg: PlannerConfig, counter: list[int]) -> tuple[int, np.ndarray] | None:
    """Minimum-time search over the number of steps.

    Starts at the closed-form lower bound, gallops (+1, +2, +4, ...) until a feasible ``n`` is
    found, then bisects between the last infeasible and the first feasible ``n``. Where the lower bound and
    one step more are not feasible, ``max_steps`` is tried next on a copy of the spec's learned rows
    (:func:`_feasible_at_max_steps`): the gallop refuses only after ``max_steps`` has failed too, so a phase that the
    longest horizon cannot make is refused without the trials in between (three QP trials, not six or seven);
    otherwise the gallop goes on from the spec as it was, with the trials and the answer it gives alone
    (``tests/test_search_proof.py``). The answer differs only where a shorter horizon is feasible and the
    longest is not, which a phase that may wait at its start does not have; over 1300 uniform workspace draws
    every plan and refusal is the same (docs/results.md, *Planner*).

    Returns:
        ``(n, acc)`` for the smallest feasible ``n`` found, or ``None`` if no ``n <= max_steps`` is
        feasible (at once where :func:`enters_support_foot` proves it).

    """
    if enters_support_foot(spec, cfg):
        return None
    lo = lower_bound_steps(spec, cfg) - 1  # known (assumed) infeasible
    n = lo + 1
    step = 1
    best = None
    while n <= cfg.max_steps:
        acc = solve_phase(spec, n, cfg, counter)
        if acc is not None:
            best = (n, acc)
            break
        if step == 2 and n < cfg.max_steps and not _feasible_at_max_steps(spec, cfg, counter):
            return None  # the lower bound and one step more failed, and so does the longest horizon
        lo = n
        n = n + step
        step *= 2
        if n > cfg.max_steps and lo < cfg.max_steps:
            n = cfg.max_steps
    if best is None:
        return None
    hi = best[0]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        acc = solve_phase(spec, mid, cfg, counter)
        if acc is not None:
            hi, best = mid, (mid, acc)
        else:
            lo = mid
    return best


def _feasible_at_max_steps(spec: PhaseSpec, cfg: PlannerConfig, counter: list[int]) -> bool:
    """Whether the phase is feasible with ``max_steps`` steps, solved on a copy of ``spec``'s learned rows."""
    trial = dataclasses.replace(
        spec, cuts=list(spec.cuts), rate_maps=dict(spec.rate_maps), normals=dict(spec.normals),
        families=set(spec.families),
    )  # fmt: skip
    return solve_phase(trial, cfg.max_steps, cfg, counter) is not None
