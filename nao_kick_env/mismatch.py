"""The model mismatch of an episode: drawn once (:func:`draw`), applied in one place (:func:`apply`).

The controller always keeps its nominal Pinocchio model; the mismatch changes only the simulated world:
link masses and CoMs, friction, servo strength and stiffness, actuation latency, where the ball really is
(the robot's perception error), sensor noise on what the policy observes, and pushes on the torso.

:func:`draw` is a pure function of the generator and the ranges; :func:`apply` restores the nominal MuJoCo
model bit for bit and then writes one draw into it and into the simulation. Every draw comes from the
generator passed in (the environment's ``np_random``).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from nao_kick_env.config import PushConfig, RandomizationConfig
from nao_kick_env.measure import FOOT_GEOMS
from nao_kick_env.runner import KickSimulation


@dataclass(frozen=True)
class Push:
    """A horizontal push on the torso.

    Attributes:
        start: Start after the kick starts [s].
        duration: Duration [s].
        force: Force ``(3,)`` [N, world].

    """

    start: float
    duration: float
    force: np.ndarray


@dataclass(frozen=True)
class Mismatch:
    """One episode's model mismatch.

    Attributes:
        latency_substeps: Actuation latency [MuJoCo timesteps].
        latency_s: The same [s].
        ball_offset: Physical ball displacement from the planned ball ``(3,)`` [m, kick frame] (z = 0).
        mass_scale: Per robot body mass (and inertia) factor ``(n_bodies,)``.
        com_offset: Per robot body CoM offset ``(n_bodies, 3)`` [m].
        friction_scale: ``(floor, feet)`` sliding friction factors.
        servo_strength: Torque limit factor per actuator ``(n_u,)`` (MuJoCo actuator order).
        servo_stiffness: Stiffness ``kp`` factor per actuator ``(n_u,)``.
        noise: The sensor noise standard deviations (the ``RandomizationConfig`` that drew this).

    """

    latency_substeps: int
    latency_s: float
    ball_offset: np.ndarray
    mass_scale: np.ndarray
    com_offset: np.ndarray
    friction_scale: tuple[float, float]
    servo_strength: np.ndarray
    servo_stiffness: np.ndarray
    noise: RandomizationConfig


def draw(
    rng: np.random.Generator, cfg: RandomizationConfig, n_bodies: int, n_actuators: int, timestep: float
) -> Mismatch:
    """Draw a model mismatch; every factor from ``[1 - x, 1 + x]``, every offset from ``[-x, x]``.

    Args:
        rng: The generator (the only source of randomness).
        cfg: The ranges.
        n_bodies: Number of robot bodies.
        n_actuators: Number of actuators.
        timestep: MuJoCo timestep [s] (the latency is a whole number of timesteps).

    """
    mass = rng.uniform(1 - cfg.mass, 1 + cfg.mass, n_bodies)
    com = rng.uniform(-cfg.com, cfg.com, (n_bodies, 3))
    f_floor, f_feet = rng.uniform(1 - cfg.friction, 1 + cfg.friction, 2)
    strength = rng.uniform(1 - cfg.servo_strength, 1 + cfg.servo_strength, n_actuators)
    kp = rng.uniform(1 - cfg.servo_stiffness, 1 + cfg.servo_stiffness, n_actuators)
    lo, hi = cfg.latency
    latency = int(rng.integers(int(round(lo / timestep)), int(round(hi / timestep)) + 1))
    offset = np.zeros(3)
    offset[:2] = rng.uniform(-cfg.ball_position, cfg.ball_position, 2)
    return Mismatch(
        latency, latency * timestep, offset, mass, com, (float(f_floor), float(f_feet)), strength, kp, cfg
    )  # fmt: skip


def draw_push(rng: np.random.Generator, cfg: PushConfig) -> Push | None:
    """Draw whether the episode gets a push (probability ``cfg.probability``) and, if so, its timing and force."""
    if not (cfg.probability > 0 and rng.uniform() < cfg.probability):
        return None
    angle = rng.uniform(-np.pi, np.pi)
    magnitude = rng.uniform(*cfg.force)
    start = float(rng.uniform(*cfg.start))
    return Push(start, cfg.duration, np.array([magnitude * np.cos(angle), magnitude * np.sin(angle), 0]))


class NominalModel:
    """The nominal values of every MuJoCo model field a mismatch changes, and where the robot is in the model.

    Args:
        model: The scene model (its current values are taken as nominal).

    """

    FIELDS = ("body_mass", "body_inertia", "body_ipos", "geom_friction", "actuator_forcerange",
              "actuator_gainprm", "actuator_biasprm")  # fmt: skip

    def __init__(self, model: mujoco.MjModel) -> None:
        self.values = {name: getattr(model, name).copy() for name in self.FIELDS}
        torso = model.body("torso").id
        #: The robot's bodies ``(n_bodies,)`` (every body under the torso).
        self.robot_bodies = np.array([b for b in range(model.nbody) if b and model.body_rootid[b] == torso])
        self.floor_geom = model.geom("floor").id
        self.foot_geoms = np.array([model.geom(g).id for gs in FOOT_GEOMS.values() for g in gs])
        #: The robot's nominal mass [kg].
        self.robot_mass = float(model.body_mass[self.robot_bodies].sum())

    def restore(self, model: mujoco.MjModel) -> None:
        """Write the nominal values back (bit for bit)."""
        for name, value in self.values.items():
            getattr(model, name)[:] = value


def apply(sim: KickSimulation, nominal: NominalModel, mismatch: Mismatch | None, push: Push | None = None) -> None:
    """Put a mismatch (or the nominal model, ``None``) and a push (or none) into a simulation.

    The MuJoCo model is restored to ``nominal`` first, so that episodes are independent. The latency, the
    ball offset and the push go to the simulation; the sensor noise is the observation's to add.

    Args:
        sim: The simulation (its model is changed in place).
        nominal: The nominal model values.
        mismatch: The draw, or ``None`` for the nominal model.
        push: The push, or ``None``.

    """
    m = sim.model
    nominal.restore(m)
    sim.push = None if push is None else (push.start, push.duration, push.force)
    if mismatch is None:
        sim.latency_substeps = 0
        sim.ball_offset = np.zeros(3)
        return
    bodies = nominal.robot_bodies
    m.body_mass[bodies] *= mismatch.mass_scale
    m.body_inertia[bodies] *= mismatch.mass_scale[:, None]
    m.body_ipos[bodies] += mismatch.com_offset
    f_floor, f_feet = mismatch.friction_scale
    m.geom_friction[nominal.floor_geom, 0] *= f_floor
    m.geom_friction[nominal.foot_geoms, 0] *= f_feet
    m.actuator_forcerange[:] *= mismatch.servo_strength[:, None]
    # Position servo: force = kp * ctrl - kp * q - kv * qdot (gainprm[:,0] = kp, biasprm[:,1] = -kp).
    m.actuator_gainprm[:, 0] *= mismatch.servo_stiffness
    m.actuator_biasprm[:, 1] *= mismatch.servo_stiffness
    sim.latency_substeps = mismatch.latency_substeps
    sim.ball_offset = mismatch.ball_offset


def robot_mass_ratio(sim: KickSimulation, nominal: NominalModel) -> float:
    """The simulated robot's mass over its nominal mass."""
    return float(sim.model.body_mass[nominal.robot_bodies].sum()) / nominal.robot_mass
