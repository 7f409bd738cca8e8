"""Model mismatch for the kick environment: perturbs the MuJoCo model (never the controller's model).

:class:`ModelRandomizer` keeps a copy of the nominal values of every field it touches; :meth:`restore`
writes them back bit for bit, and :meth:`sample` always restores first, so that episodes are independent.
All draws come from the generator passed in (the environment's ``np_random``).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from nao_kick_env.config import RandomizationConfig
from nao_kick_env.measure import FOOT_GEOMS


@dataclass(frozen=True)
class Draw:
    """One episode's model mismatch.

    Attributes:
        latency_substeps: Actuation latency [MuJoCo substeps of 2 ms].
        ball_offset: Physical ball displacement from the planned ball [m], (3,) kick frame (z = 0).
        mass_scale: Per robot body mass factor, (n_bodies,).
        friction_scale: ``(floor, feet)`` sliding friction factors.
        servo_strength: Torque limit factor per actuator, (n_u,) (MuJoCo actuator order).
        servo_stiffness: Stiffness ``kp`` factor per actuator, (n_u,).

    """

    latency_substeps: int
    ball_offset: np.ndarray
    mass_scale: np.ndarray
    friction_scale: tuple[float, float]
    servo_strength: np.ndarray
    servo_stiffness: np.ndarray


class ModelRandomizer:
    """Draws and applies a model mismatch to a MuJoCo model in place.

    Args:
        model: The scene model (modified in place by :meth:`sample`).
        config: Ranges of the mismatch.

    """

    _FIELDS = ("body_mass", "body_inertia", "body_ipos", "geom_friction", "actuator_forcerange",
               "actuator_gainprm", "actuator_biasprm")  # fmt: skip

    def __init__(self, model: mujoco.MjModel, config: RandomizationConfig) -> None:
        self.model = model
        self.config = config
        self._nominal = {name: getattr(model, name).copy() for name in self._FIELDS}
        torso = model.body("torso").id
        self.robot_bodies = np.array([b for b in range(model.nbody) if b and model.body_rootid[b] == torso])
        self.floor_geom = model.geom("floor").id
        self.foot_geoms = np.array([model.geom(g).id for gs in FOOT_GEOMS.values() for g in gs])

    def restore(self) -> None:
        """Write the nominal values back (bit-identical)."""
        for name, value in self._nominal.items():
            getattr(self.model, name)[:] = value

    def sample(self, rng: np.random.Generator, timestep: float) -> Draw:
        """Restore the nominal model, then draw and apply a new mismatch.

        Args:
            rng: The environment's generator (the only source of randomness).
            timestep: MuJoCo timestep [s] (for the latency in substeps).

        Returns:
            The draw (the latency and the ball offset are applied by the caller).

        """
        self.restore()
        c, m = self.config, self.model
        nb = len(self.robot_bodies)
        mass = rng.uniform(1 - c.mass, 1 + c.mass, nb)
        m.body_mass[self.robot_bodies] *= mass
        m.body_inertia[self.robot_bodies] *= mass[:, None]
        m.body_ipos[self.robot_bodies] += rng.uniform(-c.com, c.com, (nb, 3))
        f_floor, f_feet = rng.uniform(1 - c.friction, 1 + c.friction, 2)
        m.geom_friction[self.floor_geom, 0] *= f_floor
        m.geom_friction[self.foot_geoms, 0] *= f_feet
        strength = rng.uniform(1 - c.servo_strength, 1 + c.servo_strength, m.nu)
        m.actuator_forcerange[:] *= strength[:, None]
        kp = rng.uniform(1 - c.servo_stiffness, 1 + c.servo_stiffness, m.nu)
        # Position servo: force = kp * ctrl - kp * q - kv * qdot (gainprm[:,0] = kp, biasprm[:,1] = -kp).
        m.actuator_gainprm[:, 0] *= kp
        m.actuator_biasprm[:, 1] *= kp
        lo, hi = c.latency
        latency = int(rng.integers(int(round(lo / timestep)), int(round(hi / timestep)) + 1))
        offset = np.zeros(3)
        offset[:2] = rng.uniform(-c.ball_position, c.ball_position, 2)
        return Draw(latency, offset, mass, (float(f_floor), float(f_feet)), strength, kp)
