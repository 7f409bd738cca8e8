"""The model mismatch of an episode: drawn once (:func:`draw`), applied in one place (:func:`apply`).

The controller always keeps its nominal Pinocchio model; the mismatch changes only the simulated world:
link masses and CoMs, friction, the motors (stall torque, no-load speed, gear efficiency, position-loop
gains, rotor inertia, joint friction), actuation latency, where the ball really is
(the robot's perception error), sensor noise on what the policy observes, and pushes on the torso.

:func:`draw` is a pure function of the generator and the ranges; :func:`apply` restores the nominal MuJoCo
model bit for bit and then writes one draw into it and into the simulation. Every draw comes from the
generator passed in (the environment's ``np_random``).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from nao_kick.constants import GEAR_EFFICIENCY
from nao_kick.robot import COUPLED_JOINTS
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
        servo_strength: Stall torque factor per motor ``(n_u,)`` (MuJoCo actuator order): the datasheet
            tolerance times the drawn gear efficiency over the nominal one.
        no_load_scale: No-load speed factor per motor ``(n_u,)``.
        servo_stiffness: Position-loop gain factor (``kp`` and ``kd``) per motor ``(n_u,)``.
        rotor_inertia_scale: Reflected rotor inertia factor per motor ``(n_u,)``.
        joint_friction_scale: Dry joint friction factor per motor ``(n_u,)``.
        noise: The sensor noise standard deviations (the ``RandomizationConfig`` that drew this).

    """

    latency_substeps: int
    latency_s: float
    ball_offset: np.ndarray
    mass_scale: np.ndarray
    com_offset: np.ndarray
    friction_scale: tuple[float, float]
    servo_strength: np.ndarray
    no_load_scale: np.ndarray
    servo_stiffness: np.ndarray
    rotor_inertia_scale: np.ndarray
    joint_friction_scale: np.ndarray
    noise: RandomizationConfig


def draw(
    rng: np.random.Generator, cfg: RandomizationConfig, n_bodies: int, n_actuators: int, timestep: float
) -> Mismatch:
    """Draw a model mismatch from the ranges of ``cfg`` (see :class:`RandomizationConfig`).

    Args:
        rng: The generator (the only source of randomness).
        cfg: The ranges.
        n_bodies: Number of robot bodies.
        n_actuators: Number of motors.
        timestep: MuJoCo timestep [s] (the latency is a whole number of timesteps).

    """
    mass = rng.uniform(1 - cfg.mass, 1 + cfg.mass, n_bodies)
    com = rng.uniform(-cfg.com, cfg.com, (n_bodies, 3))
    f_floor, f_feet = rng.uniform(1 - cfg.friction, 1 + cfg.friction, 2)
    stall = rng.uniform(1 - cfg.stall_torque, 1 + cfg.stall_torque, n_actuators)
    efficiency = rng.uniform(*cfg.gear_efficiency, n_actuators) / GEAR_EFFICIENCY
    no_load = rng.uniform(1 - cfg.no_load_speed, 1 + cfg.no_load_speed, n_actuators)
    gains = rng.uniform(1 - cfg.servo_gains, 1 + cfg.servo_gains, n_actuators)
    rotor = rng.uniform(*cfg.rotor_inertia, n_actuators)
    friction = rng.uniform(*cfg.joint_friction, n_actuators)
    lo, hi = cfg.latency
    latency = int(rng.integers(int(round(lo / timestep)), int(round(hi / timestep)) + 1))
    offset = np.zeros(3)
    offset[:2] = rng.uniform(-cfg.ball_position, cfg.ball_position, 2)
    return Mismatch(
        latency, latency * timestep, offset, mass, com, (float(f_floor), float(f_feet)), stall * efficiency,
        no_load, gains, rotor, friction, cfg,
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

    FIELDS = ("body_mass", "body_inertia", "body_ipos", "geom_friction", "actuator_gainprm", "dof_armature",
              "dof_frictionloss")  # fmt: skip

    def __init__(self, model: mujoco.MjModel) -> None:
        self.values = {name: getattr(model, name).copy() for name in self.FIELDS}
        torso = model.body("torso").id
        #: The robot's bodies ``(n_bodies,)`` (every body under the torso).
        self.robot_bodies = np.array([b for b in range(model.nbody) if b and model.body_rootid[b] == torso])
        self.floor_geom = model.geom("floor").id
        self.foot_geoms = np.array([model.geom(g).id for gs in FOOT_GEOMS.values() for g in gs])
        #: The robot's nominal mass [kg].
        self.robot_mass = float(model.body_mass[self.robot_bodies].sum())
        #: The joint dofs each motor drives (the hip yaw-pitch motor: both coupled joints).
        coupled = {model.joint(COUPLED_JOINTS[0]).dofadr[0]: model.joint(COUPLED_JOINTS[1]).dofadr[0]}
        self.motor_dofs = []
        for a in range(model.nu):
            dof = int(model.jnt_dofadr[model.actuator_trnid[a, 0]])
            self.motor_dofs.append([dof] + ([int(coupled[dof])] if dof in coupled else []))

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
    set_push(sim, push)
    if mismatch is None:
        sim.latency = 0.0
        sim.ball_offset = np.zeros(3)
        return
    bodies = nominal.robot_bodies
    m.body_mass[bodies] *= mismatch.mass_scale
    m.body_inertia[bodies] *= mismatch.mass_scale[:, None]
    m.body_ipos[bodies] += mismatch.com_offset
    f_floor, f_feet = mismatch.friction_scale
    m.geom_friction[nominal.floor_geom, 0] *= f_floor
    m.geom_friction[nominal.foot_geoms, 0] *= f_feet
    # dcmotor gain parameters: [R, K, ., ., kp, ki, kd, Vmax]. K = V / w_0 and R = K V / tau_s, so a no-load
    # speed factor n and a stall torque factor s give K / n and R / (n s); the position loop scales kp, kd.
    n, strength, gains = mismatch.no_load_scale, mismatch.servo_strength, mismatch.servo_stiffness
    m.actuator_gainprm[:, 0] /= n * strength
    m.actuator_gainprm[:, 1] /= n
    m.actuator_gainprm[:, 4] *= gains
    m.actuator_gainprm[:, 6] *= gains
    for a, dofs in enumerate(nominal.motor_dofs):
        m.dof_armature[dofs] *= mismatch.rotor_inertia_scale[a]
        m.dof_frictionloss[dofs] *= mismatch.joint_friction_scale[a]
    sim.latency = mismatch.latency_s
    sim.ball_offset = mismatch.ball_offset


def set_push(sim: KickSimulation, push: Push | None) -> None:
    """Give the simulation its push on the torso (or none) for the kick to come."""
    sim.push = None if push is None else (push.start, push.duration, push.force)


def robot_mass_ratio(sim: KickSimulation, nominal: NominalModel) -> float:
    """The simulated robot's mass over its nominal mass."""
    return float(sim.model.body_mass[nominal.robot_bodies].sum()) / nominal.robot_mass
