"""Clearance between the kicking foot's and the support foot's plan-view outlines.

Each foot's outline is the sole rectangle ``x in [foot_x_back, foot_x_toe]``, ``y in [-inner, outer]``
(mirrored for the right foot) united with the toe disc of radius ``toe_radius`` centred on the rectangle's
front edge; the disc spans the sole's width, so the outline is convex (a "D"). Both feet stay flat with no
yaw, so the kicking foot's outline is the same shape translated by its sole point. Two convex shapes are
apart by at least ``margin`` exactly when some horizontal unit direction ``n`` separates them:

``n . (p - s) >= h_S(n) + h_K(-n) + margin``,

with ``p``, ``s`` the kicking and support sole points and ``h`` each outline's support function about its
sole point. For a chosen ``n`` this is one linear row of the plan's QP (:mod:`.qp`); :mod:`.solve` picks
``n`` at every sample from the previous solution (the most separating direction there). The distance
itself, for checks, is that from ``q = p - s`` to the Minkowski sum of the support outline and the
reflected kicking outline: the union of a rectangle, two rounded rectangles and a disc.
"""

from __future__ import annotations

import numpy as np

from .config import PlannerConfig

#: Candidate separating directions [rad] scanned to pick a row's normal (every 2.5 deg).
_ANGLES = np.linspace(-np.pi, np.pi, 144, endpoint=False)
_DIRS = np.stack([np.cos(_ANGLES), np.sin(_ANGLES)], axis=1)


def _parts(cfg: PlannerConfig, side: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Rectangle ``((x0, x1), (y0, y1))``, toe-disc centre (2,) and radius of a foot (``side`` +1 left, -1 right)."""
    inner, outer = cfg.foot_inner_half_width, cfg.toe_y_offset + cfg.toe_radius
    ys = (-inner, outer) if side > 0 else (-outer, inner)
    rect = np.array([[cfg.foot_x_back, cfg.foot_x_toe], list(ys)])
    return rect, np.array([cfg.foot_x_toe, side * cfg.toe_y_offset]), cfg.toe_radius


def support_function(n: np.ndarray, cfg: PlannerConfig, side: float) -> np.ndarray:
    """``max_{x in outline} n . x`` [m] for unit directions ``n`` (m, 2), outline about its sole point."""
    rect, centre, radius = _parts(cfg, side)
    hx = np.maximum(n[:, 0] * rect[0, 0], n[:, 0] * rect[0, 1])
    hy = np.maximum(n[:, 1] * rect[1, 0], n[:, 1] * rect[1, 1])
    return np.maximum(hx + hy, n @ centre + radius)


def separation_offset(n: np.ndarray, cfg: PlannerConfig, side: float) -> np.ndarray:
    """``h_S(n) + h_K(-n)`` [m], (m,): how far along ``n`` the kicking sole point must be from the support's.

    Args:
        n: Unit directions from the support foot towards the kicking foot, (m, 2).
        cfg: Planner configuration (outline dimensions).
        side: ``+1`` for the left kicking foot, ``-1`` for the right.

    """
    return support_function(n, cfg, -side) + support_function(-n, cfg, side)


def best_normals(q: np.ndarray, cfg: PlannerConfig, side: float) -> tuple[np.ndarray, np.ndarray]:
    """The most separating of the scanned directions for kicking-foot offsets ``q = p - s`` (m, 2).

    Returns:
        ``(normals (m, 2), separation (m,))``: per offset the direction with the largest
        ``n . q - h_S(n) - h_K(-n)`` [m] (the gap along it; negative: overlapping along every direction).

    """
    return _most_separating(q @ _DIRS.T - separation_offset(_DIRS, cfg, side)[None, :])


def _most_separating(sep: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row of ``sep`` ((m, scanned directions) [m]) the direction with the largest value, and that value."""
    best = np.argmax(sep, axis=1)
    return _DIRS[best], sep[np.arange(sep.shape[0]), best]


def _rect_distance(q: np.ndarray, x0: float, x1: float, y0: float, y1: float) -> np.ndarray:
    dx = np.maximum.reduce([x0 - q[:, 0], np.zeros(len(q)), q[:, 0] - x1])
    dy = np.maximum.reduce([y0 - q[:, 1], np.zeros(len(q)), q[:, 1] - y1])
    return np.hypot(dx, dy)


def outline_gap(q: np.ndarray, cfg: PlannerConfig, side: float) -> np.ndarray:
    """Exact distance [m], (m,), between the feet's outlines with the kicking sole at offset ``q`` (m, 2).

    Zero where they touch or overlap.

    Args:
        q: Kicking sole point minus support sole point (plan view) [m], (m, 2).
        cfg: Planner configuration.
        side: ``+1`` for the left kicking foot, ``-1`` for the right.

    """
    q = np.atleast_2d(q)
    ra, ca, r_a = _parts(cfg, -side)  # support foot
    rb, cb, r_b = _parts(cfg, side)  # kicking foot, reflected below
    # rectangle (+) reflected rectangle: x in [ax0 - bx1, ax1 - bx0], likewise y
    d_rr = _rect_distance(q, ra[0, 0] - rb[0, 1], ra[0, 1] - rb[0, 0], ra[1, 0] - rb[1, 1], ra[1, 1] - rb[1, 0])
    # support rectangle (+) reflected kicking disc: the rectangle shifted by -cb, rounded by r_b
    d_rd = _rect_distance(q + cb, ra[0, 0], ra[0, 1], ra[1, 0], ra[1, 1]) - r_b
    # support disc (+) reflected kicking rectangle: a rectangle about ca, rounded by r_a
    d_dr = _rect_distance(q - ca, -rb[0, 1], -rb[0, 0], -rb[1, 1], -rb[1, 0]) - r_a
    d_dd = np.linalg.norm(q - (ca - cb), axis=1) - r_a - r_b
    return np.maximum(np.minimum.reduce([d_rr, d_rd, d_dr, d_dd]), 0.0)


def ball_normals(q: np.ndarray, cfg: PlannerConfig, side: float) -> tuple[np.ndarray, np.ndarray]:
    """The most separating scanned directions from the kicking foot to the ball, ``q = ball - p`` (m, 2).

    Returns:
        ``(normals (m, 2), gap (m,))``: per offset the direction with the largest
        ``n . q - h_K(n) - ball_radius`` [m], and that value (negative: overlapping along every direction).

    """
    return _most_separating(q @ _DIRS.T - support_function(_DIRS, cfg, side)[None, :] - cfg.ball_radius)


def ball_gap(q: np.ndarray, cfg: PlannerConfig, side: float) -> np.ndarray:
    """Exact plan-view distance [m], (m,), from the kicking foot's outline to the ball (0 when touching).

    Negative where they overlap (by how much the ball's centre is inside the outline grown by its radius,
    exact outside the outline, a lower bound inside it).

    Args:
        q: Ball centre minus the kicking sole point [m], (m, 2).
        cfg: Planner configuration.
        side: ``+1`` for the left kicking foot, ``-1`` for the right.

    """
    q = np.atleast_2d(q)
    rect, centre, radius = _parts(cfg, side)
    d_rect = _rect_distance(q, rect[0, 0], rect[0, 1], rect[1, 0], rect[1, 1])
    d_disc = np.maximum(np.linalg.norm(q - centre, axis=1) - radius, 0.0)
    return np.minimum(d_rect, d_disc) - cfg.ball_radius
