"""Measurements taken from MuJoCo alone (independent of the controller's own numbers)."""

from __future__ import annotations

import mujoco
import numpy as np

#: Collision geoms of each foot.
FOOT_GEOMS = {"left": ("l_foot", "l_toe"), "right": ("r_foot", "r_toe")}
#: Full sole outline relative to the sole point, foot axes [m]: x range, y range per side.
SOLE_OUTLINE = {"left": ((-0.048, 0.114), (-0.038, 0.048)), "right": ((-0.048, 0.114), (-0.048, 0.038))}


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
        robot_root = model.body("torso").id
        self.robot_geoms = {
            g for g in range(model.ngeom) if model.body_rootid[model.geom_bodyid[g]] == robot_root
        }
        self._f6 = np.zeros(6)

    def _force_world(self, data: mujoco.MjData, i: int) -> np.ndarray:
        """Force ``(3,)`` that contact ``i`` applies on its ``geom2`` (world axes)."""
        mujoco.mj_contactForce(self.model, data, i, self._f6)
        return data.contact[i].frame.reshape(3, 3).T @ self._f6[:3]

    def foot_floor(self, data: mujoco.MjData, side: str) -> tuple[float, np.ndarray | None]:
        """Normal force [N] and centre of pressure ``(2,)`` [m, sole axes] of one foot on the floor.

        The CoP is the force-weighted mean of the contact points (the floor is flat, contact forces
        are applied at the contact points), expressed relative to the sole point in the foot's axes.
        """
        fz_total = 0.0
        moment = np.zeros(3)
        geoms = self.foot_geoms[side]
        for i in range(data.ncon):
            c = data.contact[i]
            if {c.geom1, c.geom2} & geoms and self.floor in (c.geom1, c.geom2):
                f = self._force_world(data, i)
                if c.geom1 != self.floor:  # force on the floor -> force on the foot
                    f = -f
                fz_total += f[2]
                moment += f[2] * np.asarray(c.pos)
        if fz_total <= 1e-6:
            return 0.0, None
        p = moment / fz_total
        s = self.sole_site[side]
        local = data.site_xmat[s].reshape(3, 3).T @ (p - data.site_xpos[s])
        return fz_total, local[:2]

    def support_cop(self, data: mujoco.MjData, sides: tuple[str, ...]) -> tuple[float, np.ndarray | None, float]:
        """Centre of pressure of the given feet together, and its margin to their support polygon.

        Args:
            data: Simulation state.
            sides: The supporting feet (one or both).

        Returns:
            ``(f_z [N], cop (2,) [m, world] or None, margin [m])``: the margin is the signed distance of
            the CoP to the edge of the convex hull of the feet's sole outlines (> 0 inside; ``nan``
            without load).

        """
        fz_total = 0.0
        moment = np.zeros(3)
        geoms = set().union(*(self.foot_geoms[s] for s in sides))
        for i in range(data.ncon):
            c = data.contact[i]
            if {c.geom1, c.geom2} & geoms and self.floor in (c.geom1, c.geom2):
                f = self._force_world(data, i)
                if c.geom1 != self.floor:
                    f = -f
                fz_total += f[2]
                moment += f[2] * np.asarray(c.pos)
        if fz_total <= 1e-6:
            return 0.0, None, float("nan")
        cop = (moment / fz_total)[:2]
        return fz_total, cop, polygon_margin(cop, self.outline_corners(data, sides))

    def outline_corners(self, data: mujoco.MjData, sides: tuple[str, ...]) -> np.ndarray:
        """World xy corners ``(4 * len(sides), 2)`` of the sole outlines of the given feet."""
        pts = []
        for side in sides:
            (x0, x1), (y0, y1) = SOLE_OUTLINE[side]
            s = self.sole_site[side]
            rot = data.site_xmat[s].reshape(3, 3)
            for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)):
                pts.append((data.site_xpos[s] + rot @ np.array([x, y, 0.0]))[:2])
        return np.array(pts)

    def cop_margin(self, side: str, cop: np.ndarray) -> float:
        """Signed distance [m] of a CoP (sole axes) to the edge of the sole outline (> 0 inside)."""
        (x0, x1), (y0, y1) = SOLE_OUTLINE[side]
        return float(min(cop[0] - x0, x1 - cop[0], cop[1] - y0, y1 - cop[1]))

    def ball_touches(self, data: mujoco.MjData, side: str) -> bool:
        """Whether the ball touches the given foot."""
        geoms = self.foot_geoms[side]
        for i in range(data.ncon):
            c = data.contact[i]
            if self.ball in (c.geom1, c.geom2) and {c.geom1, c.geom2} & geoms:
                return True
        return False

    def robot_touches_ball(self, data: mujoco.MjData) -> bool:
        """Whether any robot geom touches the ball."""
        for i in range(data.ncon):
            c = data.contact[i]
            if self.ball in (c.geom1, c.geom2) and (c.geom1 in self.robot_geoms or c.geom2 in self.robot_geoms):
                return True
        return False

    def non_foot_floor_contact(self, data: mujoco.MjData) -> bool:
        """Whether anything of the robot but its feet touches the floor (a fall)."""
        feet = self.foot_geoms["left"] | self.foot_geoms["right"]
        for i in range(data.ncon):
            c = data.contact[i]
            if self.floor in (c.geom1, c.geom2):
                other = c.geom2 if c.geom1 == self.floor else c.geom1
                if other in self.robot_geoms and other not in feet:
                    return True
        return False


def polygon_margin(point: np.ndarray, corners: np.ndarray) -> float:
    """Signed distance [m] of a 2-D point to the boundary of the convex hull of ``corners`` (> 0 inside)."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(corners)
    # equations: n . x + c <= 0 inside, with unit outward normals n.
    return float(np.min(-(hull.equations[:, :2] @ point + hull.equations[:, 2])))


def tilt_deg(rotation: np.ndarray) -> float:
    """Angle [deg] between a frame's z axis and the world's vertical."""
    return float(np.degrees(np.arccos(np.clip(rotation[2, 2], -1.0, 1.0))))
