"""The condensed QP of one kick phase (a :class:`~.phase_qp.PhaseQP`), built, not solved.

One phase (lift-off -> impact, or impact -> touch-down) with ``N`` steps of the double integrator
(:mod:`.integrator`) is condensed: the decision vector is the per-step acceleration ``[a_x; a_y; a_z]``
(``3N``) minus the components fixed to zero in the vertical-only lift / touch-down window, and every
sampled position / velocity is an affine function of it (``x = c + Mx a``, ``v = cv + Mv a``). The cost
is ``sum |a|^2 + w_j sum |a[k+1] - a[k]|^2``; the constraints hold at every sample ``1 .. N-1`` (sample 0
is the given state, sample ``N`` is pinned by the terminal equalities). The inequality rows come in
families (:data:`FAMILIES`) so that :mod:`.solve` can add them lazily; the reach sphere enters as the
tangent-plane cuts that :mod:`.solve` learns, and the joint-speed rows with the leg's rate map
(:mod:`.leg`) taken at the samples of a previous solution (``PhaseSpec.rate_maps``); those bound each motor's
rate on both sides and are the QP's two-sided rows.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from .config import PlannerConfig
from .errors import PlannerError
from .integrator import integrator_maps
from .outline import separation_offset, support_function
from .phase_qp import PhaseQP

#: Constraint families of a phase QP (rows at samples): floor and height, "clear" = the support foot's
#: outline, "ball" = the ball before the impact, "qd" = the leg motors' speeds.
FAMILIES = ("zmax", "zmin", "clear", "ball", "qd")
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
        ball: The ball's centre [m], (3,), which the foot's outline must not enter before the phase's end, or
            ``None``.
        side: ``+1`` for the left kicking foot, ``-1`` for the right.
        support: The support sole point [m], (3,).
        hip: Hip joint centre [m], (3,).
        cuts: Unit normals of the learned reach cuts (shared across ``N`` in the search).
        rate_maps: Per number of steps ``n``, the leg's rate maps ``(n-1, 4, 3)`` at samples ``1 .. n-1``
            of a previous solution (:func:`.leg.rate_map`): the joint-speed rows' linearisation.
        normals: Per ``(family, n)`` (``"clear"``: the support foot, ``"ball"``), the separating directions
            ``(n-1, 2)`` of that family's rows at samples ``1 .. n-1`` (NaN: no row at that sample), see
            :mod:`.outline`.
        path: Sole positions ``(n' + 1, 3)`` of the latest solution (any ``n'``), or ``None``: where a new
            ``n``'s joint-speed rows are first linearised.
        families: Constraint families included in the QP (lazy constraint generation: the others
            are checked on the sampled solution and added when violated).
        soft_end: The last steps whose horizontal acceleration bound is ``approach_accel_fraction x a_max``
            (``fixed_xy="start"`` only; the kick phase's approach, ``PlannerConfig.approach_steps``).
        spread_max: The moving sole point's greatest outward lateral distance from ``support`` [m]
            (``PlannerConfig.max_foot_spread`` in a kick's phases), or ``None``: no such row (a step's swing).

    """

    x0: np.ndarray
    v0: np.ndarray
    xf: np.ndarray
    vf: np.ndarray
    fixed_xy: str
    clear_from: int
    clear_to_end: int
    ball: np.ndarray | None
    side: float
    support: np.ndarray
    hip: np.ndarray
    cuts: list = field(default_factory=list)
    rate_maps: dict = field(default_factory=dict)
    normals: dict = field(default_factory=dict)
    path: np.ndarray | None = None
    families: set = field(default_factory=lambda: set(INITIAL_FAMILIES))
    soft_end: int = 0
    spread_max: float | None = None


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


def _row_families(mxa):
    """(family, (axis, matrix)) of the static rows, in the order of their right-hand sides in ``build_problem``."""
    return [
        ("zmax", (2, mxa[2])),  # z <= max_height
        ("zmin", (2, -mxa[2])),  # z >= floor / clearance
    ]


@lru_cache(maxsize=2048)
def _static_rows(n: int, fixed_xy: str, cfg: PlannerConfig, fams: frozenset) -> tuple:
    """Constant (state-independent) part of the inequality matrix of one phase, cached per ``n``.

    Returns:
        ``(g, keep, norms, mxa, mva, nxy)``: unit-normalised rows that are not identically zero, the mask
        of kept rows among all static rows, their norms, the per-axis position and velocity maps restricted
        to the free columns (samples ``1 .. n-1``) and the number of free columns per horizontal axis.

    """
    mx, mv = integrator_maps(n, cfg.dt)
    _, free = _cost(n, cfg.jerk_weight, cfg.k_lift, fixed_xy)
    nf = free.size
    nxy = (nf - n) // 2
    cols = (slice(0, nxy), slice(nxy, 2 * nxy), slice(2 * nxy, nf))
    jxy = free[:nxy]
    mx_r, mv_r = mx[1:n], mv[1:n]
    mxa = (mx_r[:, jxy], mx_r[:, jxy], mx_r)
    mva = (mv_r[:, jxy], mv_r[:, jxy], mv_r)
    m = n - 1
    spec_rows = [r for f, r in _row_families(mxa) if f in fams]
    g = np.zeros((m * len(spec_rows), nf))
    for i, (ax, mat) in enumerate(spec_rows):
        g[i * m : (i + 1) * m, cols[ax]] = mat
    norms = np.sqrt(np.einsum("ij,ij->i", g, g))
    keep = norms >= 1e-12
    g = np.ascontiguousarray(g[keep] / norms[keep, None])
    for arr in (g, keep, norms):
        arr.setflags(write=False)
    return g, keep, norms, mxa, mva, nxy


@lru_cache(maxsize=1024)
def _terminal(n: int, fixed_xy: str, soft_end: int, cfg: PlannerConfig) -> tuple:
    """Terminal-equality rows (unit-normalised), their scales and the acceleration box of a phase.

    The box is ``a_max`` per axis, its horizontal part scaled by ``approach_accel_fraction`` over the last
    ``soft_end`` steps (of a phase whose free horizontal steps end it, ``fixed_xy="start"``).
    """
    mx, mv = integrator_maps(n, cfg.dt)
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
    if soft_end > 0:
        if fixed_xy != "start":
            raise ValueError(f"soft_end needs the phase's free horizontal steps at its end, not fixed_xy={fixed_xy!r}")
        m = min(soft_end, nxy)
        for axis in range(2):
            ub[(axis + 1) * nxy - m : (axis + 1) * nxy] *= cfg.approach_accel_fraction
    return a_eq, scale, -ub, ub


def build_problem(
    spec: PhaseSpec, n: int, cfg: PlannerConfig, families: frozenset | None = None
) -> tuple[PhaseQP, np.ndarray]:
    """Build the condensed QP of one phase with ``n`` steps.

    Rows (every sample ``k = 1 .. n-1``): ``z <= max_height``; ``z >= 0`` (``>= min_clearance`` in the
    lifted interval); the support foot's outline, ``n_k . (x[k] - support) >= offset(n_k) + foot_margin``
    and the ball's, ``n_k . (ball - x[k]) >= h_K(n_k) + ball_radius`` (kick phase, ball form), with the
    directions of ``spec.normals``; the joint
    speeds ``|B[k] v[k]| <= (1 - joint_speed_margin) joint_speed_limit`` with the rate maps of
    ``spec.rate_maps[n]``; the learned reach cuts
    ``n_i . (x + ankle_offset - hip) <= reach_max - reach_cut_margin``; the foot's spread
    ``side (y[k] - support_y) <= spread_max`` (where ``spec.spread_max`` is set).
    Equalities: terminal position and velocity.  Box: ``|a| <= a_max`` per axis.  All rows are
    unit-normalised and tightened by ``qp_margin``.

    Args:
        spec: Phase boundary conditions and geometry.
        n: Number of steps (``n * dt`` seconds).
        cfg: Planner configuration.
        families: Constraint families to include (default: all of :data:`FAMILIES`).

    Returns:
        ``(problem, free)``: the :class:`~.phase_qp.PhaseQP` (variables = free accelerations [m/s^2]; the
        joint-speed rows two-sided, ``problem.problem`` the one-sided :class:`qpsolvers.Problem`) and the
        indices of the free variables in the full ``[a_x; a_y; a_z]`` vector of length ``3n``.

    Raises:
        PlannerError: if ``n`` is too small to hold the vertical-only window.

    """
    k_lift = cfg.k_lift
    if n <= k_lift:
        raise PlannerError(f"phase needs more than k_lift={k_lift} steps, got n={n}")
    dt = cfg.dt
    p, free = _cost(n, cfg.jerk_weight, k_lift, spec.fixed_xy)
    fams = frozenset(FAMILIES) if families is None else frozenset(families)
    g_st, keep, norms, mxa, mva, nxy = _static_rows(n, spec.fixed_xy, cfg, fams)
    nf = free.size
    m = n - 1
    ks = np.arange(1, n) * dt
    c = spec.x0[None, :] + ks[:, None] * spec.v0[None, :]  # (n-1, 3) free-motion positions
    v0 = spec.v0
    eps = cfg.qp_margin
    cz = c[:, 2]
    parts = []
    if "zmax" in fams:
        parts.append(cfg.max_height - cz)
    if "zmin" in fams:
        kidx = np.arange(1, n)
        zlow = np.where((kidx >= spec.clear_from) & (kidx <= n - spec.clear_to_end), cfg.min_clearance, 0.0)
        parts.append(cz - zlow)
    h_all = (np.concatenate(parts) if parts else np.zeros(0)) - eps
    if np.any(h_all[~keep] < -1e-9):
        # a constraint on a sample that the free variables cannot move is violated
        h_st = np.concatenate([h_all[keep] / norms[keep], [-1.0]])
        g_st = np.vstack([g_st, np.zeros((1, nf))])
    else:
        h_st = h_all[keep] / norms[keep]
    gs = [g_st]
    hs = [h_st]
    dyn = []
    if spec.cuts:
        rel = c + np.array([0.0, 0.0, cfg.ankle_height]) - spec.hip[None, :]
        r_cut = cfg.reach_max - cfg.reach_cut_margin
        for nv in spec.cuts:
            dyn.append((nv, r_cut - rel @ nv - eps))
    if spec.spread_max is not None:
        out = np.array([0.0, spec.side, 0.0])
        dyn.append((out, spec.spread_max - (c - spec.support[None, :]) @ out - eps))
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
    for fam in ("clear", "ball"):
        if fam in fams and (fam, n) in spec.normals:
            g_cl, h_cl = _separation_rows(spec, fam, spec.normals[(fam, n)], c, mxa, nxy, cfg, eps)
            gs.append(g_cl)
            hs.append(h_cl)
    lower = np.zeros(0)
    if "qd" in fams and n in spec.rate_maps:
        qd = _joint_speed_rows(spec.rate_maps[n], mva, v0, cfg, eps)
        if qd is None:  # infeasible as posed: the row 0 <= -1, as _unit_rows poses it
            gs.append(np.zeros((1, nf)))
            hs.append(np.array([-1.0]))
        else:  # each rate once, between its two bounds
            gs.append(qd[0])
            hs.append(qd[1])
            lower = qd[2]
    g = np.vstack(gs)
    h = np.concatenate(hs)

    # terminal equalities: x[n] = xf, v[n] = vf (unit-normalised rows)
    a_eq, scale, lb, ub = _terminal(n, spec.fixed_xy, spec.soft_end, cfg)
    b_eq = np.concatenate([spec.xf - spec.x0 - n * dt * spec.v0, spec.vf - spec.v0]) / scale
    problem = PhaseQP(
        P=p.copy(), q=np.zeros(nf), rows=g, upper=h, lower=lower, A=a_eq.copy(), b=b_eq, lb=lb.copy(), ub=ub.copy()
    )
    return problem, free


def _separation_rows(
    spec: PhaseSpec,
    family: str,
    normals: np.ndarray,
    c: np.ndarray,
    mxa: tuple,
    nxy: int,
    cfg: PlannerConfig,
    eps: float,
) -> tuple:
    """Separating-direction rows at the samples with a normal (:mod:`.outline`).

    ``"clear"``: ``n_k . (x[k] - support) >= h_S(n_k) + h_K(-n_k) + foot_margin`` (``n_k`` from the support
    foot towards the kicking foot); ``"ball"``: ``n_k . (ball - x[k]) >= h_K(n_k) + ball_radius`` (``n_k``
    from the kicking foot towards the ball).

    Args:
        spec: The phase (side, support sole, ball).
        family: ``"clear"`` or ``"ball"``.
        normals: Separating directions ``(m, 2)`` per sample ``1 .. n-1``, NaN where there is no row.
        c: Free-motion positions ``(m, 3)``.
        mxa: Per-axis position maps restricted to the free columns.
        nxy: Number of free columns per horizontal axis.
        cfg: Planner configuration.
        eps: Tightening of every row.

    """
    rows = np.flatnonzero(np.isfinite(normals[:, 0]))
    nk = normals[rows]
    if family == "clear":
        sign, point = 1.0, spec.support
        offset = separation_offset(nk, cfg, spec.side) + cfg.foot_margin
    else:
        sign, point = -1.0, spec.ball
        offset = support_function(nk, cfg, spec.side) + cfg.ball_radius
    g = np.zeros((rows.size, mxa[0].shape[1] + mxa[1].shape[1] + mxa[2].shape[1]))
    g[:, :nxy] = -sign * nk[:, :1] * mxa[0][rows]
    g[:, nxy : 2 * nxy] = -sign * nk[:, 1:] * mxa[1][rows]
    h = sign * np.einsum("ij,ij->i", nk, c[rows, :2] - point[None, :2]) - offset
    return _unit_rows(g, h, eps)


def _joint_speed_rows(
    rate: np.ndarray, mva: tuple, v0: np.ndarray, cfg: PlannerConfig, eps: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Two-sided rows ``|B[k, j] (v0 + Mv[k] a)| <= (1 - margin) limit_j`` of the joint speeds, unit-normalised.

    Args:
        rate: Rate maps ``(m, 4, 3)`` at samples ``1 .. n-1`` (:func:`.leg.rate_map`).
        mva: Per-axis velocity maps restricted to the free columns, each ``(m, columns)``.
        v0: The phase's start velocity [m/s], (3,) (the free-motion velocity at every sample).
        cfg: Planner configuration.
        eps: Tightening of each bound.

    Returns:
        ``(rows, upper, lower)``: ``lower <= rows a <= upper``, each bound tightened by ``eps``, the rows
        without variables dropped; ``None`` where such a row's motor is beyond its limit already (a sample the
        free variables cannot move breaks it: the QP is infeasible).

    """
    m = rate.shape[0]
    g1 = np.concatenate([rate[:, :, ax, None] * mva[ax][:, None, :] for ax in range(3)], axis=2)
    g1 = g1.reshape(m * 4, -1)
    lim = (1.0 - cfg.joint_speed_margin) * np.asarray(cfg.joint_speed_limit)
    free_rate = (rate @ v0).reshape(-1)  # (m * 4,)
    lim_rows = np.tile(lim, m)
    above, below = lim_rows - free_rate, lim_rows + free_rate  # the room up to each bound
    rows, (above, below), violated = _normalised(g1, above, below)
    if violated:
        return None
    return rows, above - eps, -(below - eps)


def _unit_rows(g: np.ndarray, h: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``g x <= h`` unit-normalised and tightened by ``eps``; rows without variables are dropped.

    A dropped row that is violated (``h < 0``: a sample the free variables cannot move breaks it) is replaced
    by ``0 <= -1``, so that the QP is infeasible rather than silently relaxed.
    """
    rows, (h,), violated = _normalised(g, h)
    if violated:
        return np.vstack([rows, np.zeros((1, g.shape[1]))]), np.concatenate([h, [-1.0]])
    return rows, h - eps


def _normalised(g: np.ndarray, *rooms: np.ndarray) -> tuple[np.ndarray, list[np.ndarray], bool]:
    """The rows of ``g`` with variables, unit-normalised, each bound of ``rooms`` scaled with its row.

    Returns:
        The rows, the bounds (each ``(rows,)``), and whether a dropped row (no variables) has a bound below
        zero: a sample the free variables cannot move breaks it.

    """
    rn = np.sqrt(np.einsum("ij,ij->i", g, g))
    ok = rn >= 1e-12
    violated = any(np.any(h[~ok] < -1e-9) for h in rooms)
    return g[ok] / rn[ok, None], [h[ok] / rn[ok] for h in rooms], violated


def expand(x: np.ndarray, free: np.ndarray, n: int) -> np.ndarray:
    """Return the full ``(n, 3)`` acceleration array from the reduced solution ``x``."""
    full = np.zeros(3 * n)
    full[free] = x
    return full.reshape(3, n).T.copy()
