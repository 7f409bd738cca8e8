"""Measurements taken from MuJoCo alone (independent of the controller's own numbers)."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from nao_kick.constants import SOLE_OUTLINE

#: Collision geoms of each foot.
FOOT_GEOMS = {"left": ("l_foot", "l_toe"), "right": ("r_foot", "r_toe")}
#: Bodies whose geoms can strike the ball (feet and shins): where the runner resolves the impact.
STRIKER_BODIES = ("l_ankle", "r_ankle", "LTibia", "RTibia")


class ContactReader:
    """Reads foot wrenches, CoPs and ball contacts from a MuJoCo scene.

    Args:
        model: The scene model (robot + floor + ball).

    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.floor = model.geom("floor").id
        self.ball = model.geom("ball").id
        self.foot_geoms = {side: {model.geom(g).id for g in geoms} for side, geoms in FOOT_GEOMS.items()}
        self.sole_site = {"left": model.site("l_sole").id, "right": model.site("r_sole").id}
        #: Geoms that can strike the ball: both feet (sole box and toe) and shins, ``(n,)`` int.
        self.striker_geoms = np.array([
            g for g in range(model.ngeom) if model.body(model.geom_bodyid[g]).name in STRIKER_BODIES
        ])  # fmt: skip
        #: Bounding-sphere radii of each striker geom plus the ball's [m], ``(n,)``.
        self.striker_rbound = model.geom_rbound[self.striker_geoms] + model.geom_rbound[self.ball]
        robot_root = model.body("torso").id
        self.robot_geoms = {g for g in range(model.ngeom) if model.body_rootid[model.geom_bodyid[g]] == robot_root}
        # Sole outline corners in the sole frame (xy; z = 0), counter-clockwise.
        self._outline_xy = {
            side: [(x0, y0), (x1, y0), (x1, y1), (x0, y1)] for side, ((x0, x1), (y0, y1)) in SOLE_OUTLINE.items()
        }
        # Lookup lists by geom id (plain lists: the contact loops below index them per contact).
        foot_of = {g: i for i, ids in enumerate(self.foot_geoms.values(), start=1) for g in ids}
        self._foot_index_list = [foot_of.get(g, 0) for g in range(model.ngeom)]  # 1 left, 2 right, 0 other
        feet = set().union(*self.foot_geoms.values())
        self._is_robot_list = [g in self.robot_geoms for g in range(model.ngeom)]
        self._is_non_foot_robot_list = [g in self.robot_geoms and g not in feet for g in range(model.ngeom)]

    def bounding_gaps(self, data: mujoco.MjData) -> np.ndarray:
        """Distance between the bounding spheres of the ball and of each foot or shin geom [m] (a lower bound)."""
        xpos = data.geom_xpos
        return np.linalg.norm(xpos[self.striker_geoms] - xpos[self.ball], axis=1) - self.striker_rbound

    def ball_near_striker(self, data: mujoco.MjData, margin: float) -> bool:
        """Whether the ball is within ``margin`` [m] of a foot or shin geom (the geom poses in ``data``)."""
        # Bounding spheres at least the margin apart (the common case: all of them) cannot be closer.
        for g in self.striker_geoms[self.bounding_gaps(data) < margin]:
            if mujoco.mj_geomDistance(self.model, data, self.ball, int(g), margin, None) < margin:
                return True
        return False

    def floor_loads(self, data: mujoco.MjData) -> dict[str, tuple[float, np.ndarray]]:
        """Normal force [N] and force-weighted contact point ``(3,)`` [m, world] of each foot on the floor.

        Vectorised over MuJoCo's contact list: with elliptic cones the first constraint row of a contact
        is its normal force (what ``mj_contactForce`` returns as its first entry). The floor is flat,
        so the contact normal is vertical and the CoP is the normal-force-weighted mean of the points.
        """
        out = {side: (0.0, np.zeros(3)) for side in self.foot_geoms}
        if data.ncon == 0:
            return out
        con = data.contact
        # Contacts of each foot with the floor (a plain loop: there are only ~10 contacts).
        rows: tuple[list[int], ...] = ([], [], [])  # by foot index: 0 other, 1 left, 2 right
        floor, foot_index = self.floor, self._foot_index_list
        for i, (a, b) in enumerate(zip(con.geom1.tolist(), con.geom2.tolist(), strict=True)):
            if a == floor:
                rows[foot_index[b]].append(i)
            elif b == floor:
                rows[foot_index[a]].append(i)
        if not (rows[1] or rows[2]):
            return out
        fn = data.efc_force[con.efc_address]
        pos = con.pos
        for side, sel in zip(self.foot_geoms, rows[1:], strict=True):
            if sel:
                f = fn[sel]
                fz = float(f.sum())
                if fz > 1e-6:
                    out[side] = (fz, f @ pos[sel] / fz)
        return out

    def support_cop(
        self, data: mujoco.MjData, sides: tuple[str, ...], loads: dict[str, tuple[float, np.ndarray]] | None = None
    ) -> tuple[float, np.ndarray | None, float]:
        """Centre of pressure of the given feet together, and its margin to their support polygon.

        Args:
            data: Simulation state.
            sides: The supporting feet (one or both).
            loads: :meth:`floor_loads` of this state if already known (computed otherwise).

        Returns:
            ``(f_z [N], cop (2,) [m, world] or None, margin [m])``: the margin is the signed distance of
            the CoP to the edge of the convex hull of the feet's sole outlines (> 0 inside; ``nan``
            without load).

        """
        loads = self.floor_loads(data) if loads is None else loads
        fz_total = sum(loads[s][0] for s in sides)
        if fz_total <= 1e-6:
            return 0.0, None, float("nan")
        cop = (sum(loads[s][0] * loads[s][1] for s in sides) / fz_total)[:2]
        return fz_total, cop, polygon_margin(cop, self._outline_points(data, sides))

    def outline_corners(self, data: mujoco.MjData, sides: tuple[str, ...]) -> np.ndarray:
        """World xy corners ``(4 * len(sides), 2)`` of the sole outlines of the given feet."""
        return np.array(self._outline_points(data, sides))

    def _outline_points(self, data: mujoco.MjData, sides: tuple[str, ...]) -> list[tuple[float, float]]:
        """:meth:`outline_corners` as a list of ``(x, y)`` (plain floats: it feeds :func:`polygon_margin`)."""
        out = []
        for side in sides:
            s = self.sole_site[side]
            px, py, _ = data.site_xpos[s].tolist()
            r00, r01, _, r10, r11, _, _, _, _ = data.site_xmat[s].tolist()
            for cx, cy in self._outline_xy[side]:  # corners lie in the sole plane (z = 0 in the sole frame)
                out.append((px + r00 * cx + r01 * cy, py + r10 * cx + r11 * cy))
        return out

    def robot_touches_ball(self, data: mujoco.MjData) -> bool:
        """Whether any robot geom touches the ball."""
        if data.ncon == 0:
            return False
        return self._touches(data, self.ball, self._is_robot_list)

    def non_foot_floor_contact(self, data: mujoco.MjData) -> bool:
        """Whether anything of the robot but its feet touches the floor (a fall)."""
        if data.ncon == 0:
            return False
        return self._touches(data, self.floor, self._is_non_foot_robot_list)

    @staticmethod
    def _touches(data: mujoco.MjData, geom: int, members: list[bool]) -> bool:
        """Whether ``geom`` is in contact with any geom flagged in ``members`` (a lookup list by geom id)."""
        con = data.contact
        for a, b in zip(con.geom1.tolist(), con.geom2.tolist(), strict=True):
            if (a == geom and members[b]) or (b == geom and members[a]):
                return True
        return False


def polygon_margin(point: np.ndarray, corners: np.ndarray | list[tuple[float, float]]) -> float:
    """Signed distance [m] of a 2-D point to the boundary of the convex hull of ``corners`` ``(k, 2)`` (> 0 inside).

    Andrew's monotone chain in plain Python: for the 4-8 sole corners of one tick this is much faster
    than scipy's Qhull or vectorised numpy (``tests/test_env.py`` checks it against Qhull).
    """
    if isinstance(corners, np.ndarray):
        corners = corners.tolist()
    pts = sorted(map(tuple, corners))
    px, py = (float(v) for v in point)

    def half(seq: list) -> list:
        out: list = []
        for p in seq:
            while (
                len(out) >= 2
                and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1]) - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0]))
                <= 0
            ):
                out.pop()
            out.append(p)
        return out

    hull = half(pts)[:-1] + half(pts[::-1])[:-1]  # counter-clockwise
    best = math.inf
    for (ax, ay), (bx, by) in zip(hull, hull[1:] + hull[:1], strict=True):
        ex, ey = bx - ax, by - ay
        best = min(best, (ex * (py - ay) - ey * (px - ax)) / math.hypot(ex, ey))  # > 0 left of the edge
    return best


def tilt_deg(rotation: np.ndarray) -> float:
    """Angle [deg] between a frame's z axis and the world's vertical."""
    return math.degrees(math.acos(min(max(float(rotation[2, 2]), -1.0), 1.0)))
