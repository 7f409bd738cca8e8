"""QP construction (inspectable :class:`qpsolvers.Problem`) and checked solving for one kick phase.

One phase (lift-off -> impact, or impact -> touch-down) with ``N`` steps of the discretised double
integrator (thesis eq. 3.1-3.6)::

    x[k+1] = x[k] + v[k] dt + 0.5 a[k] dt^2,    v[k+1] = v[k] + a[k] dt

is condensed: the decision vector is the per-step acceleration ``[a_x; a_y; a_z]`` (``3N``) minus the
components fixed to zero in the vertical-only lift / touch-down window, and every sampled
position / velocity is an affine function of it (``x = c + Mx a``, ``v = cv + Mv a``).  The cost is
``sum |a|^2 + w_j sum |a[k+1] - a[k]|^2``; the constraints hold at every sample ``1 .. N-1``
(sample 0 is the given state, sample ``N`` is pinned by the terminal equalities and checked by
the caller).  The reach sphere is enforced with tangent-plane cuts that are learned by a
cutting-plane loop (solve, check every sample, add cuts at the violating samples, re-solve).  The
other per-sample families (max height, lateral clearance, velocity bounds, ball half-plane) are
generated lazily the same way: the QP starts with the floor rows only, every sample of its solution
is checked against every family, violated families are added for all samples and the QP re-solved.
A relaxation that is infeasible proves the full problem infeasible, and an accepted solution
satisfies all constraints, so the lazy scheme is exact; with the default limits most requests need
one QP per phase (see ``benchmarks/bench_planner.py``).

Minimum time: :func:`search_min_steps` starts at a closed-form lower bound (per-axis bang-bang time
under ``a_max``), gallops upward until feasible and bisects the last gap.  A solver result is only
accepted when ``found`` is true and the primal residuals are below tolerance (:func:`solve_checked`);
a failure is reported as "not feasible for this N", never as a trajectory.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import qpsolvers

from .config import PlannerConfig
from .errors import PlannerError

#: Constraint families of a phase QP (one row per sample each; "half" = ball half-plane).
FAMILIES = ("zmax", "zmin", "sep", "vx", "vy", "vzl", "vzc", "half")
#: Families that the lazy search starts with; the others are added when a solution violates them.
INITIAL_FAMILIES = frozenset({"zmin"})


@dataclass
class PhaseSpec:
    """Boundary conditions and geometry of one phase (kick frame, SI units).

    Attributes:
        x0: Start sole position [m], (3,).
        v0: Start velocity [m/s], (3,).
        xf: End sole position [m], (3,).
        vf: End velocity [m/s], (3,).
        fixed_xy: ``"start"``: the first ``k_lift`` steps have ``a_x = a_y = 0`` (lift-off);
            ``"end"``: the last ``k_lift`` steps do (touch-down).
        clear_from: First sample index with ``z >= min_clearance``.
        clear_to_end: ``z >= min_clearance`` holds up to sample ``N - clear_to_end``.
        halfplane: Unit normal ``d`` (3,) of the ball half-plane ``d . x[k] <= d . xf`` for samples
            before the end, or ``None``.
        sep_sign: ``+1``: ``y >= sep_bound`` (left kick foot); ``-1``: ``y <= sep_bound`` (right).
        sep_bound: Lateral bound of the sole point [m].
        hip: Hip joint centre [m], (3,).
        cuts: Unit normals of the learned reach cuts (shared across ``N`` in the search).
        families: Constraint families included in the QP (lazy constraint generation: the others
            are checked on the sampled solution and added when violated).

    """

    x0: np.ndarray
    v0: np.ndarray
    xf: np.ndarray
    vf: np.ndarray
    fixed_xy: str
    clear_from: int
    clear_to_end: int
    halfplane: np.ndarray | None
    sep_sign: float
    sep_bound: float
    hip: np.ndarray
    cuts: list = field(default_factory=list)
    families: set = field(default_factory=lambda: set(INITIAL_FAMILIES))


@lru_cache(maxsize=512)
def _integrator_maps(n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Return ``Mx, Mv`` of shape ``(n+1, n)``: position/velocity at sample k from the accelerations."""
    k = np.arange(n + 1)[:, None]
    j = np.arange(n)[None, :]
    mask = j < k
    mx = np.where(mask, dt * dt * (k - j - 0.5), 0.0)
    mv = np.where(mask, dt, 0.0)
    mx.setflags(write=False)
    mv.setflags(write=False)
    return mx, mv


@lru_cache(maxsize=512)
def _cost(n: int, jerk_weight: float, k_lift: int, fixed_xy: str) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(P, free)``: the reduced Hessian and the indices of the free accelerations."""
    d = np.diff(np.eye(n), axis=0)
    blk = np.eye(n) + jerk_weight * d.T @ d
    free_xy = np.arange(k_lift, n) if fixed_xy == "start" else np.arange(0, max(n - k_lift, 0))
    free = np.concatenate([free_xy, n + free_xy, 2 * n + np.arange(n)])
    p_full = np.zeros((3 * n, 3 * n))
    for i in range(3):
        p_full[i * n : (i + 1) * n, i * n : (i + 1) * n] = blk
    p = np.ascontiguousarray(p_full[np.ix_(free, free)])
    p.setflags(write=False)
    free.setflags(write=False)
    return p, free


def _row_families(mxa, mva, sep_sign, s):
    """(family, (axis, matrix)) of the static rows, in a fixed order (see ``_static_rhs``)."""
    return [
        ("zmax", (2, mxa[2])),  # z <= max_height
        ("zmin", (2, -mxa[2])),  # z >= floor / clearance
        ("sep", (1, -sep_sign * mxa[1])),  # lateral support-foot clearance
        ("vx", (0, mva[0])),
        ("vx", (0, -mva[0])),
        ("vy", (1, mva[1])),
        ("vy", (1, -mva[1])),
        ("vzl", (2, mva[2] - s * mxa[2])),
        ("vzl", (2, -mva[2] - s * mxa[2])),
        ("vzc", (2, mva[2])),
        ("vzc", (2, -mva[2])),
    ]


@lru_cache(maxsize=2048)
def _static_rows(n: int, fixed_xy: str, sep_sign: float, cfg: PlannerConfig, fams: frozenset) -> tuple:
    """Constant (state-independent) part of the inequality matrix of one phase, cached per ``n``.

    Returns:
        ``(g, keep, norms, mxa, nxy)``: unit-normalised rows that are not identically zero, the mask
        of kept rows among all static rows, their norms, the per-axis position maps restricted to the
        free columns (samples ``1 .. n-1``) and the number of free columns per horizontal axis.

    """
    mx, mv = _integrator_maps(n, cfg.dt)
    _, free = _cost(n, cfg.jerk_weight, cfg.k_lift, fixed_xy)
    nf = free.size
    nxy = (nf - n) // 2
    cols = (slice(0, nxy), slice(nxy, 2 * nxy), slice(2 * nxy, nf))
    jxy = free[:nxy]
    mx_r, mv_r = mx[1:n], mv[1:n]
    mxa = (mx_r[:, jxy], mx_r[:, jxy], mx_r)
    mva = (mv_r[:, jxy], mv_r[:, jxy], mv_r)
    m = n - 1
    s = cfg.v_z_slope
    spec_rows = [r for f, r in _row_families(mxa, mva, sep_sign, s) if f in fams]
    g = np.zeros((m * len(spec_rows), nf))
    for i, (ax, mat) in enumerate(spec_rows):
        g[i * m : (i + 1) * m, cols[ax]] = mat
    norms = np.sqrt(np.einsum("ij,ij->i", g, g))
    keep = norms >= 1e-12
    g = np.ascontiguousarray(g[keep] / norms[keep, None])
    for arr in (g, keep, norms):
        arr.setflags(write=False)
    return g, keep, norms, mxa, nxy


@lru_cache(maxsize=1024)
def _terminal(n: int, fixed_xy: str, cfg: PlannerConfig) -> tuple:
    """Terminal-equality rows (unit-normalised), their scales and the acceleration box of a phase."""
    mx, mv = _integrator_maps(n, cfg.dt)
    _, free = _cost(n, cfg.jerk_weight, cfg.k_lift, fixed_xy)
    nf = free.size
    nxy = (nf - n) // 2
    jxy = free[:nxy]
    cols = (slice(0, nxy), slice(nxy, 2 * nxy), slice(2 * nxy, nf))
    a_eq = np.zeros((6, nf))
    scale = np.empty(6)
    for ax in range(3):
        jx = mx[n] if ax == 2 else mx[n, jxy]
        jv = mv[n] if ax == 2 else mv[n, jxy]
        scale[ax], scale[3 + ax] = np.linalg.norm(jx), np.linalg.norm(jv)
        a_eq[ax, cols[ax]] = jx / scale[ax]
        a_eq[3 + ax, cols[ax]] = jv / scale[3 + ax]
    ub = np.concatenate([np.full(nxy, cfg.a_max[0]), np.full(nxy, cfg.a_max[1]), np.full(n, cfg.a_max[2])])
    return a_eq, scale, -ub, ub


def build_problem(
    spec: PhaseSpec, n: int, cfg: PlannerConfig, families: frozenset | None = None
) -> tuple[qpsolvers.Problem, np.ndarray]:
    """Build the condensed QP of one phase with ``n`` steps.

    Rows (every sample ``k = 1 .. n-1``): ``z <= max_height``; ``z >= 0`` (``>= min_clearance`` in the
    lifted interval); lateral support-foot clearance; ``|v_x| <= v_max[0]``, ``|v_y| <= v_max[1]``;
    ``|v_z| <= v_z0 + v_z_slope z`` and ``|v_z| <= v_max[2]``; the ball half-plane (kick phase, ball
    form); the learned reach cuts ``n_i . (x + ankle_offset - hip) <= reach_max - reach_cut_margin``.
    Equalities: terminal position and velocity.  Box: ``|a| <= a_max`` per axis.  All rows are
    unit-normalised and tightened by ``qp_margin``.

    Args:
        spec: Phase boundary conditions and geometry.
        n: Number of steps (``n * dt`` seconds).
        cfg: Planner configuration.
        families: Constraint families to include (default: all of :data:`FAMILIES`).

    Returns:
        ``(problem, free)``: the :class:`qpsolvers.Problem` (variables = free accelerations
        [m/s^2]) and the indices of the free variables in the full ``[a_x; a_y; a_z]`` vector of
        length ``3n``.

    Raises:
        PlannerError: if ``n`` is too small to hold the vertical-only window.

    """
    k_lift = cfg.k_lift
    if n <= k_lift:
        raise PlannerError(f"phase needs more than k_lift={k_lift} steps, got n={n}")
    dt = cfg.dt
    p, free = _cost(n, cfg.jerk_weight, k_lift, spec.fixed_xy)
    fams = frozenset(FAMILIES) if families is None else frozenset(families)
    g_st, keep, norms, mxa, nxy = _static_rows(n, spec.fixed_xy, float(spec.sep_sign), cfg, fams)
    nf = free.size
    m = n - 1
    ks = np.arange(1, n) * dt
    c = spec.x0[None, :] + ks[:, None] * spec.v0[None, :]  # (n-1, 3) free-motion positions
    v0 = spec.v0
    vmax = cfg.v_max
    eps = cfg.qp_margin
    cz = c[:, 2]
    one = np.ones(m)
    parts = []
    if "zmax" in fams:
        parts.append(cfg.max_height - cz)
    if "zmin" in fams:
        kidx = np.arange(1, n)
        zlow = np.where((kidx >= spec.clear_from) & (kidx <= n - spec.clear_to_end), cfg.min_clearance, 0.0)
        parts.append(cz - zlow)
    if "sep" in fams:
        parts.append(spec.sep_sign * (c[:, 1] - spec.sep_bound))
    if "vx" in fams:
        parts += [(vmax[0] - v0[0]) * one, (vmax[0] + v0[0]) * one]
    if "vy" in fams:
        parts += [(vmax[1] - v0[1]) * one, (vmax[1] + v0[1]) * one]
    if "vzl" in fams:
        vz_lin = cfg.v_z0 + cfg.v_z_slope * cz
        parts += [vz_lin - v0[2], vz_lin + v0[2]]
    if "vzc" in fams:
        parts += [(vmax[2] - v0[2]) * one, (vmax[2] + v0[2]) * one]
    h_all = (np.concatenate(parts) if len(parts) > 1 else parts[0]) - eps
    if np.any(h_all[~keep] < -1e-9):
        # a constraint on a sample that the free variables cannot move is violated
        h_st = np.concatenate([h_all[keep] / norms[keep], [-1.0]])
        g_st = np.vstack([g_st, np.zeros((1, nf))])
    else:
        h_st = h_all[keep] / norms[keep]
    gs = [g_st]
    hs = [h_st]
    dyn = []
    if spec.halfplane is not None and "half" in fams:
        d = spec.halfplane
        dyn.append((d, float(d @ spec.xf) - c[:, :2] @ d[:2] - eps))
    if spec.cuts:
        rel = c + np.array([0.0, 0.0, cfg.ankle_height]) - spec.hip[None, :]
        r_cut = cfg.reach_max - cfg.reach_cut_margin
        for nv in spec.cuts:
            dyn.append((nv, r_cut - rel @ nv - eps))
    if dyn:
        g = np.empty((m * len(dyn), nf))
        h = np.empty(m * len(dyn))
        for i, (nv, hv) in enumerate(dyn):
            blk = g[i * m : (i + 1) * m]
            blk[:, :nxy] = nv[0] * mxa[0]
            blk[:, nxy : 2 * nxy] = nv[1] * mxa[1]
            blk[:, 2 * nxy :] = nv[2] * mxa[2]
            h[i * m : (i + 1) * m] = hv
        rn = np.sqrt(np.einsum("ij,ij->i", g, g))
        ok = rn >= 1e-12
        if np.any(h[~ok] < -1e-9):
            ok[np.flatnonzero(~ok)[0]] = True
            rn[~ok] = 1.0
        g = g[ok] / np.maximum(rn[ok], 1e-300)[:, None]
        h = h[ok] / np.maximum(rn[ok], 1e-300)
        gs.append(g)
        hs.append(h)
    g = np.vstack(gs)
    h = np.concatenate(hs)

    # terminal equalities: x[n] = xf, v[n] = vf (unit-normalised rows)
    a_eq, scale, lb, ub = _terminal(n, spec.fixed_xy, cfg)
    b_eq = np.concatenate([spec.xf - spec.x0 - n * dt * spec.v0, spec.vf - spec.v0]) / scale
    problem = qpsolvers.Problem(P=p.copy(), q=np.zeros(nf), G=g, h=h, A=a_eq.copy(), b=b_eq, lb=lb.copy(), ub=ub.copy())
    return problem, free


def solve_checked(problem: qpsolvers.Problem, solver: str, tol: float = 1e-7) -> np.ndarray | None:
    """Solve ``problem`` with ``solver`` and check the result.

    Args:
        problem: QP from :func:`build_problem`.
        solver: qpsolvers backend name.
        tol: Max accepted primal residual (rows are unit-normalised, so it is in SI units).

    Returns:
        The solution vector, or ``None`` when the solver reports ``found = False`` or the solution
        does not satisfy the constraints to ``tol`` (never silently accepted).

    """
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
        # OSQP warns on non-solved statuses; the status is checked below via found / residuals
        warnings.simplefilter("ignore")
        sol = qpsolvers.solve_problem(problem, solver=solver, **kwargs)
    if not sol.found or sol.x is None or not np.all(np.isfinite(sol.x)):
        return None
    x = sol.x
    if solver == "osqp":
        problem = sol.problem if getattr(sol, "problem", None) is not None else problem
    res = 0.0
    if problem.G is not None and problem.G.shape[0]:
        res = max(res, float(np.max(problem.G @ x - problem.h)))
    if problem.A is not None:
        res = max(res, float(np.max(np.abs(problem.A @ x - problem.b))))
    res = max(res, float(np.max(x - problem.ub)), float(np.max(problem.lb - x)))
    if res > tol:
        return None
    return x


def expand(x: np.ndarray, free: np.ndarray, n: int) -> np.ndarray:
    """Return the full ``(n, 3)`` acceleration array from the reduced solution ``x``."""
    full = np.zeros(3 * n)
    full[free] = x
    return full.reshape(3, n).T.copy()


def integrate(x0: np.ndarray, v0: np.ndarray, acc: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Integrate the discretised double integrator exactly.

    Args:
        x0: Start position, (3,).
        v0: Start velocity, (3,).
        acc: Accelerations, (n, 3).
        dt: Step [s].

    Returns:
        ``(pos, vel)`` of shape ``(n+1, 3)``.

    """
    n = acc.shape[0]
    vel = np.empty((n + 1, 3))
    pos = np.empty((n + 1, 3))
    vel[0], pos[0] = v0, x0
    np.cumsum(acc * dt, axis=0, out=vel[1:])
    vel[1:] += v0
    np.cumsum(vel[:-1] * dt + 0.5 * dt * dt * acc, axis=0, out=pos[1:])
    pos[1:] += x0
    return pos, vel


def violated_families(spec: PhaseSpec, n: int, cfg: PlannerConfig, pos: np.ndarray, vel: np.ndarray) -> set:
    """Return the constraint families violated by the sampled phase ``pos, vel`` ((n+1, 3) each).

    The check uses the exact (untightened) bounds at samples ``1 .. n-1``.
    """
    p, v = pos[1:n], vel[1:n]
    z = p[:, 2]
    kidx = np.arange(1, n)
    zlow = np.where((kidx >= spec.clear_from) & (kidx <= n - spec.clear_to_end), cfg.min_clearance, 0.0)
    bad = set()
    if (z > cfg.max_height).any():
        bad.add("zmax")
    if (z < zlow).any():
        bad.add("zmin")
    if (spec.sep_sign * (p[:, 1] - spec.sep_bound) < 0).any():
        bad.add("sep")
    av = np.abs(v)
    if (av[:, 0] > cfg.v_max[0]).any():
        bad.add("vx")
    if (av[:, 1] > cfg.v_max[1]).any():
        bad.add("vy")
    if (av[:, 2] > cfg.v_z0 + cfg.v_z_slope * z).any():
        bad.add("vzl")
    if (av[:, 2] > cfg.v_max[2]).any():
        bad.add("vzc")
    if spec.halfplane is not None and (p @ spec.halfplane > spec.halfplane @ spec.xf).any():
        bad.add("half")
    return bad


def solve_phase(spec: PhaseSpec, n: int, cfg: PlannerConfig, counter: list[int]) -> np.ndarray | None:
    """Solve one phase with ``n`` steps by lazy constraint generation.

    Solve the QP with the families in ``spec.families`` and the learned reach cuts, check every
    sample of the result against every constraint, add the violated families and tangent reach cuts
    at the violating samples, and re-solve.  A relaxation that is infeasible proves the full problem
    infeasible; an accepted solution satisfies every constraint at every sample, so the result is
    exact (up to the reach cut margin).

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
    for _ in range(cfg.max_cut_rounds):
        problem, free = build_problem(spec, n, cfg, frozenset(spec.families))
        counter[0] += 1
        x = solve_checked(problem, cfg.solver)
        if x is None:
            return None
        acc = np.clip(expand(x, free, n), -amax, amax)
        pos, vel = integrate(spec.x0, spec.v0, acc, cfg.dt)
        bad_fam = violated_families(spec, n, cfg, pos, vel)
        rel = pos[1:n] + off - spec.hip
        dist = np.sqrt(np.einsum("ij,ij->i", rel, rel))
        bad = np.flatnonzero(dist > accept)
        if bad.size == 0 and not bad_fam:
            return acc
        spec.families |= bad_fam
        if bad.size:
            # cut at the worst sample of every run of consecutive violating samples
            runs = np.split(bad, np.flatnonzero(np.diff(bad) > 1) + 1)
            for run in runs:
                kk = run[np.argmax(dist[run])]
                spec.cuts.append(rel[kk] / dist[kk])
    return None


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


def search_min_steps(spec: PhaseSpec, cfg: PlannerConfig, counter: list[int]) -> tuple[int, np.ndarray] | None:
    """Minimum-time search over the number of steps.

    Starts at the closed-form lower bound, gallops (+1, +2, +4, ...) until a feasible ``n`` is
    found, then bisects between the last infeasible and the first feasible ``n``.

    Returns:
        ``(n, acc)`` for the smallest feasible ``n`` found, or ``None`` if no ``n <= max_steps`` is
        feasible.

    """
    lo = lower_bound_steps(spec, cfg) - 1  # known (assumed) infeasible
    n = lo + 1
    step = 1
    best = None
    while n <= cfg.max_steps:
        acc = solve_phase(spec, n, cfg, counter)
        if acc is not None:
            best = (n, acc)
            break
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
