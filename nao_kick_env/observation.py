"""What the residual policy observes: what a real NAO senses, plus the kick it is asked for.

:class:`Observer` lays the observation vector out once (``structure``: name to slice) and fills it from
the simulation each tick. The layout is documented on :class:`~nao_kick_env.env.NaoKickEnv`.
"""

from __future__ import annotations

import mujoco
import numpy as np

from nao_kick.constants import GRAVITY
from nao_kick_env.config import RandomizationConfig
from nao_kick_env.mismatch import Mismatch
from nao_kick_env.runner import SIDES, KickSimulation

#: Phase labels of the observation's one-hot (the plan's phases, then ``hold``: standing after the plan).
PHASES = ("shift", "lift", "swing", "impact", "return", "land", "shift_back", "hold")


def phase_name(sim: KickSimulation) -> str:
    """The plan phase at the simulation's current tick (``"hold"`` after the plan)."""
    k = sim.phase_tick
    return str(sim.plan.phase[k]) if 0 <= k < sim.plan_length else "hold"


def privileged_block(mismatch: Mismatch | None, mass_ratio: float, actuators: np.ndarray) -> np.ndarray:
    """The ``privileged`` block: the episode's mismatch as a training critic may read it.

    Args:
        mismatch: The episode's draw (``None``: nominal: no latency, no offset, every factor 1).
        mass_ratio: Simulated robot mass over nominal.
        actuators: Actuator indices of the residual joints ``(n,)``.

    Returns:
        ``(6 + 2 n,)``: latency [s], ball offset x, y [m], floor and foot friction factors, mass ratio, then
        the servo strength and stiffness factors of the residual joints.

    """
    if mismatch is None:
        return np.concatenate([np.zeros(3), np.ones(3 + 2 * len(actuators))])
    return np.concatenate([
        [mismatch.latency_s], mismatch.ball_offset[:2], mismatch.friction_scale, [mass_ratio],
        mismatch.servo_strength[actuators], mismatch.servo_stiffness[actuators],
    ])  # fmt: skip


class Observer:
    """Builds the observation vector of one simulation.

    Args:
        sim: The simulation.
        n_residual: Number of residual joints ``n``.
        privileged: Append the ``privileged`` block (``6 + 2 n`` entries).

    Attributes:
        structure: Name of each block to its slice of the observation.
        size: Length of the observation.

    """

    def __init__(self, sim: KickSimulation, n_residual: int, privileged: bool) -> None:
        n = n_residual
        sizes = [
            ("joint_pos", 24), ("joint_vel", 24), ("gravity", 3), ("gyro", 3), ("left_foot", 3),
            ("right_foot", 3), ("phase", len(PHASES)), ("time", 1), ("time_to_impact", 1),
            ("target_velocity", 3), ("ball", 3),
            ("baseline_command", n), ("kick_foot", 2), ("foot_error", 6), ("previous_action", n),
        ]  # fmt: skip
        if privileged:
            sizes.append(("privileged", 6 + 2 * n))
        self.structure: dict[str, slice] = {}
        i = 0
        for name, size in sizes:
            self.structure[name] = slice(i, i + size)
            i += size
        self.size = i
        m = sim.model
        self._quat_adr = m.sensor_adr[m.sensor("imu_quat").id]
        self._gyro_adr = m.sensor_adr[m.sensor("imu_gyro").id]
        self._sole_site = sim.contacts.sole_site
        self._weight = sim.robot.total_mass * GRAVITY

    def __call__(
        self,
        sim: KickSimulation,
        *,
        baseline: np.ndarray,
        residual_index: np.ndarray,
        residual_sign: np.ndarray,
        previous_action: np.ndarray,
        noise: RandomizationConfig | None,
        rng: np.random.Generator,
        privileged: np.ndarray,
    ) -> np.ndarray:
        """The observation ``(size,)`` float32 of the simulation's current state.

        Args:
            sim: The simulation.
            baseline: The engine's targets for the next tick ``(24,)`` [rad].
            residual_index: Joint indices of the residual joints ``(n,)``.
            residual_sign: Mirror sign of each residual joint ``(n,)``.
            previous_action: The last action applied ``(n,)``.
            noise: Sensor noise standard deviations, or ``None`` (no noise).
            rng: Generator of the sensor noise.
            privileged: The ``privileged`` block (used when the layout has one).

        """
        d, s = sim.data, self.structure
        obs = np.zeros(self.size, np.float64)
        q = d.qpos[sim.smap.mj_qpos]
        qd = d.qvel[sim.smap.mj_qvel]
        quat = d.sensordata[self._quat_adr : self._quat_adr + 4]
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, quat)
        gravity = -rot[6:9]  # R^T (0, 0, -1): the world's -z in the IMU frame
        gyro = d.sensordata[self._gyro_adr : self._gyro_adr + 3].copy()
        if noise is not None:
            q = q + rng.normal(0.0, noise.joint_angle_noise, q.shape)
            qd = qd + rng.normal(0.0, noise.joint_velocity_noise, qd.shape)
            gravity = gravity + rng.normal(0.0, noise.imu_noise, 3)
            gravity /= np.linalg.norm(gravity)
            gyro = gyro + rng.normal(0.0, noise.gyro_noise, 3)
        obs[s["joint_pos"]] = q
        obs[s["joint_vel"]] = qd
        obs[s["gravity"]] = gravity
        obs[s["gyro"]] = gyro
        loads = sim.floor_loads()  # cached per state: shared with the reward and the metrics
        for side in SIDES:
            fz, p = loads[side]
            if fz > 1e-6:
                site = self._sole_site[side]
                cop = d.site_xmat[site].reshape(3, 3).T @ (p - d.site_xpos[site])
                obs[s[f"{side}_foot"]] = (fz / self._weight, cop[0], cop[1])
        obs[s["phase"].start + PHASES.index(phase_name(sim))] = 1.0
        obs[s["time"]] = sim.phase_tick * sim.dt
        plan = sim.plan
        obs[s["time_to_impact"]] = (plan.impact_index - sim.phase_tick) * sim.dt
        obs[s["target_velocity"]] = plan.kick_velocity
        ball_perceived = sim.to_kick(sim.ball_position()) - sim.ball_offset
        obs[s["ball"]] = ball_perceived - sim.to_kick(sim.sole_position(plan.kick_foot))
        obs[s["baseline_command"]] = residual_sign * (baseline[residual_index] - q[residual_index])
        obs[s["kick_foot"].start + SIDES.index(plan.kick_foot)] = 1.0
        k = sim.phase_tick
        if 0 <= k < sim.plan_length:
            foot = plan.kick_foot
            e = obs[s["foot_error"]]  # a view: written in place
            e[:3] = sim.to_kick(sim.sole_position(foot)) - plan.position[k]
            e[3:] = sim.frame.vector_to_kick(sim.sole_velocity(foot)) - plan.velocity[k]
        obs[s["previous_action"]] = previous_action
        if "privileged" in s:
            obs[s["privileged"]] = privileged
        return obs.astype(np.float32)
