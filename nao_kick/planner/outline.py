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

import functools

import numpy as np

from .config import PlannerConfig

#: Candidate separating directions [rad] scanned to pick a row's normal (every 2.5 deg).
_ANGLES = np.linspace(-np.pi, np.pi, 144, endpoint=False)
_DIRS = np.stack([np.cos(_ANGLES), np.sin(_ANGLES)], axis=1)


def _parts(cfg: PlannerConfig, side: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Rectangle ``((x0, x1), (y0, y1))``, toe-disc centre (2,) and radius of a foot (``side`` +1 left, -1 right)."""
    return _foot_parts(*_geometry(cfg), side)


def _geometry(cfg: PlannerConfig) -> tuple[float, float, float, float, float]:
    """The outline's dimensions [m]: back and toe edge (x), inner half width, toe disc's offset and radius."""
    return cfg.foot_x_back, cfg.foot_x_toe, cfg.foot_inner_half_width, cfg.toe_y_offset, cfg.toe_radius


def _foot_parts(
    back: float, toe: float, inner: float, toe_y: float, radius: float, side: float
) -> tuple[np.ndarray, np.ndarray, float]:
    """:func:`_parts` of the outline's dimensions (:func:`_geometry`)."""
    outer = toe_y + radius
    ys = (-inner, outer) if side > 0 else (-outer, inner)
    rect = np.array([[back, toe], list(ys)])
    return rect, np.array([toe, side * toe_y]), radius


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
    """Distance [m], (m,), from points ``q`` (m, 2) to the rectangle ``[x0, x1] x [y0, y1]`` (0 inside)."""
    dx = np.maximum(np.maximum(x0 - q[:, 0], 0.0), q[:, 0] - x1)
    dy = np.maximum(np.maximum(y0 - q[:, 1], 0.0), q[:, 1] - y1)
    return np.hypot(dx, dy)


def _norm(d: np.ndarray) -> np.ndarray:
    """Row norms [m], (m,), of ``d`` (m, k): :func:`numpy.linalg.norm`'s sum of squares without its dispatch."""
    return np.sqrt(np.add.reduce(d * d, axis=1))


def outline_gap(q: np.ndarray, cfg: PlannerConfig, side: float) -> np.ndarray:
    """Exact distance [m], (m,), between the feet's outlines with the kicking sole at offset ``q`` (m, 2).

    Zero where they touch or overlap.

    Args:
        q: Kicking sole point minus support sole point (plan view) [m], (m, 2).
        cfg: Planner configuration.
        side: ``+1`` for the left kicking foot, ``-1`` for the right.

    """
    q = np.atleast_2d(q)
    lo, hi, shift, rounding, centres, r_a, r_b = _minkowski(*_geometry(cfg), side)
    shifted = q[None, :, :] + shift[:, None, :]  # (3, m, 2): one per rectangle of the sum
    dx = np.maximum(np.maximum(lo[:, 0, None] - shifted[:, :, 0], 0.0), shifted[:, :, 0] - hi[:, 0, None])
    dy = np.maximum(np.maximum(lo[:, 1, None] - shifted[:, :, 1], 0.0), shifted[:, :, 1] - hi[:, 1, None])
    d_rect = np.hypot(dx, dy) - rounding[:, None]
    d_dd = _norm(q - centres) - r_a - r_b
    return np.maximum(np.minimum(np.minimum(np.minimum(d_rect[0], d_rect[1]), d_rect[2]), d_dd), 0.0)


@functools.lru_cache(maxsize=64)
def _minkowski(back: float, toe: float, inner: float, toe_y: float, radius: float, side: float) -> tuple:
    """The Minkowski sum of the support outline and the reflected kicking one, as :func:`outline_gap` reads it.

    Three rectangles (the rectangle (+) the reflected rectangle; the support rectangle (+) the reflected
    kicking disc, shifted by the disc's centre and rounded by its radius; the support disc (+) the reflected
    kicking rectangle, about the disc's centre and rounded by its radius) and the two discs' sum.

    Returns:
        ``(lo (3, 2), hi (3, 2), shift (3, 2), rounding (3,), disc centres' difference (2,), r_a, r_b)``: the
        rectangles' corners [m], the shift added to ``q`` for each [m], each one's rounding radius [m], and the
        support's and the kicking disc's radii [m].

    """
    ra, ca, r_a = _foot_parts(back, toe, inner, toe_y, radius, -side)  # support foot
    rb, cb, r_b = _foot_parts(back, toe, inner, toe_y, radius, side)  # kicking foot, reflected
    lo = np.array([
        [ra[0, 0] - rb[0, 1], ra[1, 0] - rb[1, 1]],  # rectangle (+) reflected rectangle
        [ra[0, 0], ra[1, 0]],  # support rectangle, q shifted by +cb, rounded by r_b
        [-rb[0, 1], -rb[1, 1]],  # reflected kicking rectangle, q shifted by -ca, rounded by r_a
    ])  # fmt: skip
    hi = np.array([
        [ra[0, 1] - rb[0, 0], ra[1, 1] - rb[1, 0]],
        [ra[0, 1], ra[1, 1]],
        [-rb[0, 0], -rb[1, 0]],
    ])  # fmt: skip
    shift = np.stack([np.zeros(2), cb, -ca])
    for a in (lo, hi, shift):
        a.flags.writeable = False
    return lo, hi, shift, np.array([0.0, r_b, r_a]), ca - cb, r_a, r_b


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
    d_disc = np.maximum(_norm(q - centre) - radius, 0.0)
    return np.minimum(d_rect, d_disc) - cfg.ball_radius
