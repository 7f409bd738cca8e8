"""Checked solving of a phase QP, and the lazy constraint generation around it.

:func:`solve_checked` accepts a solver result only when the solver reports one and its primal residuals
are below tolerance. :func:`solve_phase` starts from the families in the spec (the floor rows), checks every
sample of each solution against every family and the reach sphere, adds the violated families and
tangent-plane reach cuts at the violating samples, and solves again. The joint-speed rows depend on the
leg's posture: they are taken at the samples of the last solution and re-taken whenever the joint speeds
computed exactly at the new samples exceed their limit; so are the separating directions of the rows that
keep the foot's outline off the support foot and the ball (:mod:`.outline`). A relaxation that is
infeasible proves the full problem infeasible for the convex families (floor, height, reach); the
linearised rows (joint speeds, outlines) may reject a feasible ``n``, which only makes the search's answer
longer. An accepted solution satisfies every constraint at every sample.
"""

from __future__ import annotations

import warnings

import daqp
import numpy as np
import qpsolvers

from .config import PlannerConfig
from .integrator import integrate
from .leg import leg_rate_maps
from .outline import ball_gap, ball_normals, best_normals, outline_gap
from .phase_qp import PhaseQP
from .qp import PhaseSpec, build_problem, expand


def solve_checked(problem: PhaseQP, solver: str, tol: float = 1e-7) -> np.ndarray | None:
    """Solve ``problem`` with ``solver`` and check the result.

    daqp takes the problem as it is, its joint-speed rows two-sided (:mod:`.phase_qp`); any other backend
    solves the one-sided :attr:`PhaseQP.problem` through qpsolvers.

    Args:
        problem: QP from :func:`build_problem`.
        solver: qpsolvers backend name.
        tol: Max accepted primal residual (rows are unit-normalised, so it is in SI units).

    Returns:
        The solution vector, or ``None`` when the solver reports no solution or the solution does not
        satisfy the constraints to ``tol`` (never silently accepted).

    """
    if solver == "daqp":
        x = _daqp(problem)
    else:
        x = _qpsolvers(problem.problem, solver)
    if x is None or not np.all(np.isfinite(x)) or problem.residual(x) > tol:
        return None
    return x


def _daqp(problem: PhaseQP) -> np.ndarray | None:
    """Solve with daqp in its own layout: the box, the one-sided rows, the two-sided ones, the equalities."""
    n_x, k = problem.P.shape[0], problem.one_sided
    rows = np.vstack([problem.rows, problem.A])
    upper = np.concatenate([problem.ub, problem.upper, problem.b])
    lower = np.concatenate([problem.lb, np.full(k, -1e30), problem.lower, problem.b])
    sense = np.zeros(upper.size, dtype=np.intc)
    sense[n_x + problem.rows.shape[0] :] = 5  # equalities (daqp's convention)
    x, _, exitflag, _ = daqp.solve(problem.P, problem.q, rows, upper, lower, sense)
    return x if exitflag > 0 else None


def _qpsolvers(problem: qpsolvers.Problem, solver: str) -> np.ndarray | None:
    """Any other qpsolvers backend on the one-sided problem (osqp with tight tolerances and sparse matrices)."""
    kwargs = {}
    if solver == "osqp":
        import scipy.sparse as sp

        kwargs = {"eps_abs": 1e-9, "eps_rel": 1e-9, "polishing": True, "max_iter": 20000}
        problem = qpsolvers.Problem(
            P=sp.csc_matrix(problem.P),
            q=problem.q,
            G=sp.csc_matrix(problem.G),
            h=problem.h,
            A=sp.csc_matrix(problem.A),
            b=problem.b,
            lb=problem.lb,
            ub=problem.ub,
        )
    elif solver == "proxqp":
        kwargs = {"eps_abs": 1e-9}
    with warnings.catch_warnings():
        # OSQP warns on non-solved statuses; the status is checked by the caller via found / residuals
        warnings.simplefilter("ignore")
        sol = qpsolvers.solve_problem(problem, solver=solver, **kwargs)
    return sol.x if sol.found else None


def violated_families(spec: PhaseSpec, n: int, cfg: PlannerConfig, pos: np.ndarray, vel: np.ndarray) -> set:
    """Return the constraint families violated by the sampled phase ``pos, vel`` ((n+1, 3) each).

    The check uses the exact (untightened) bounds at samples ``1 .. n-1``.
    """
    p = pos[1:n]
    z = p[:, 2]
    kidx = np.arange(1, n)
    zlow = np.where((kidx >= spec.clear_from) & (kidx <= n - spec.clear_to_end), cfg.min_clearance, 0.0)
    bad = set()
    if (z > cfg.max_height).any():
        bad.add("zmax")
    if (z < zlow).any():
        bad.add("zmin")
    if (outline_gap(p[:, :2] - spec.support[None, :2], cfg, spec.side) < cfg.foot_margin - 1e-9).any():
        bad.add("clear")
    if spec.ball is not None and (ball_gap(spec.ball[None, :2] - p[:, :2], cfg, spec.side) < -1e-9).any():
        bad.add("ball")
    return bad


#: Samples closer than this to the support foot's clearance [m] get a row when the rows are re-taken.
CLEAR_BAND = 0.02


def _update_normals(spec: PhaseSpec, family: str, n: int, pos: np.ndarray, cfg: PlannerConfig) -> None:
    """Re-take a separation family's directions at samples ``pos`` ((n-1, 3)) near its obstacle."""
    if family == "clear":
        q = pos[:, :2] - spec.support[None, :2]
        normals, _ = best_normals(q, cfg, spec.side)
        near = outline_gap(q, cfg, spec.side) < cfg.foot_margin + CLEAR_BAND
    else:
        q = spec.ball[None, :2] - pos[:, :2]
        normals, _ = ball_normals(q, cfg, spec.side)
        near = ball_gap(q, cfg, spec.side) < CLEAR_BAND
    prev = spec.normals.get((family, n))
    if prev is not None:
        near |= np.isfinite(prev[:, 0])
    new = np.full((q.shape[0], 2), np.nan)
    new[near] = normals[near]
    spec.normals[(family, n)] = new


def _resampled(pos: np.ndarray, n: int) -> np.ndarray:
    """Positions ``(n + 1, 3)`` along the path ``pos`` ((n' + 1, 3)) at the same fractions of its duration."""
    src = np.linspace(0.0, 1.0, pos.shape[0])
    dst = np.linspace(0.0, 1.0, n + 1)
    return np.stack([np.interp(dst, src, pos[:, ax]) for ax in range(3)], axis=1)


def solve_phase(spec: PhaseSpec, n: int, cfg: PlannerConfig, counter: list[int]) -> np.ndarray | None:
    """Solve one phase with ``n`` steps by lazy constraint generation.

    Solve the QP with the families in ``spec.families`` and the learned reach cuts, check every
    sample of the result against every constraint, add the violated families and tangent reach cuts
    at the violating samples, re-take the joint-speed rows and the separating directions of the outline
    rows at the violating solution's samples, and re-solve. For the convex families a relaxation that is
    infeasible proves the full problem infeasible; the linearised rows (joint speeds, outlines) may reject
    an ``n`` that a better linearisation would accept. An accepted solution satisfies every constraint at
    every sample (the reach up to the cut margin).

    Args:
        spec: Phase spec; learned cuts / families are added to ``spec.cuts`` / ``spec.families``.
        n: Number of steps.
        cfg: Configuration.
        counter: One-element list incremented per QP solve.

    Returns:
        The ``(n, 3)`` accelerations whose samples satisfy every constraint (reach exactly, up to
        ``reach_max``), or ``None`` if infeasible / not converged within ``max_cut_rounds``.

    """
    off = np.array([0.0, 0.0, cfg.ankle_height])
    accept = cfg.reach_max - 0.5 * cfg.reach_cut_margin
    amax = np.asarray(cfg.a_max)
    limit = np.asarray(cfg.joint_speed_limit)
    if spec.path is not None and ({"qd", "clear", "ball"} & spec.families):
        guess = _resampled(spec.path, n)[1:n]  # the latest solution's samples at this n's fractions of its time
        if "qd" in spec.families and n not in spec.rate_maps:
            spec.rate_maps[n] = leg_rate_maps(guess, spec.hip, cfg)
        for fam in ("clear", "ball"):
            if fam in spec.families and (fam, n) not in spec.normals:
                _update_normals(spec, fam, n, guess, cfg)
    for _ in range(cfg.max_cut_rounds):
        problem, free = build_problem(spec, n, cfg, frozenset(spec.families))
        counter[0] += 1
        x = solve_checked(problem, cfg.solver)
        if x is None:
            return None
        acc = np.clip(expand(x, free, n), -amax, amax)
        pos, vel = integrate(spec.x0, spec.v0, acc, cfg.dt)
        bad_fam = violated_families(spec, n, cfg, pos, vel)
        rates = leg_rate_maps(pos[1:n], spec.hip, cfg)
        if (np.abs(np.einsum("kij,kj->ki", rates, vel[1:n])) > limit).any():
            bad_fam.add("qd")
            spec.rate_maps[n] = rates  # linearise the joint speeds at this solution's samples
            spec.path = pos
        for fam in ("clear", "ball"):
            if fam in bad_fam:
                _update_normals(spec, fam, n, pos[1:n], cfg)
                spec.path = pos
        rel = pos[1:n] + off - spec.hip
        dist = np.sqrt(np.einsum("ij,ij->i", rel, rel))
        bad = np.flatnonzero(dist > accept)
        if bad.size == 0 and not bad_fam:
            spec.path = pos
            return acc
        spec.families |= bad_fam
        if bad.size:
            # cut at the worst sample of every run of consecutive violating samples
            runs = np.split(bad, np.flatnonzero(np.diff(bad) > 1) + 1)
            for run in runs:
                kk = run[np.argmax(dist[run])]
                spec.cuts.append(rel[kk] / dist[kk])
    return None
