"""Configuration of a residual PPO run: the environment it trains on, PPO's settings, and the run itself.

One tree: :class:`TrainConfig` holds the :class:`~nao_kick_env.config.EnvConfig` of its environment (which
holds the runner's, the controller's and the planner's) and a :class:`PPOConfig`. A run directory's
``config.json`` is ``dataclasses.asdict`` of it, read back by :meth:`TrainConfig.from_dict`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nao_kick import validate as check
from nao_kick_env.config import EnvConfig


@dataclass(frozen=True)
class PPOConfig:
    """stable-baselines3 PPO settings.

    Attributes:
        n_steps: Rollout length per environment and update.
        batch_size: Minibatch size.
        n_epochs: Optimisation epochs per update.
        learning_rate: Adam step size.
        gamma: Discount.
        gae_lambda: GAE lambda.
        clip_range: PPO clip range.
        ent_coef: Entropy bonus.
        vf_coef: Value loss weight.
        max_grad_norm: Gradient clip.
        target_kl: Early stop of an update's epochs at this KL (``None``: off).
        net_arch: Hidden layers of actor and critic.
        log_std_init: Initial log std of the Gaussian policy.

    """

    n_steps: int = 1024
    batch_size: int = 256
    n_epochs: int = 5
    learning_rate: float = 1e-4
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    target_kl: float | None = 0.02
    net_arch: tuple[int, ...] = (128, 128)
    log_std_init: float = -2.3

    def __post_init__(self) -> None:
        owner = "PPOConfig"
        for name in ("n_steps", "batch_size", "n_epochs"):
            check.integer(owner, name, getattr(self, name), lo=1)
        check.number(owner, "learning_rate", self.learning_rate, lo=0.0, lo_open=True)
        for name in ("gamma", "gae_lambda"):
            check.number(owner, name, getattr(self, name), lo=0.0, hi=1.0, lo_open=True)
        for name in ("clip_range", "max_grad_norm"):
            check.number(owner, name, getattr(self, name), lo=0.0, lo_open=True)
        for name in ("ent_coef", "vf_coef"):
            check.number(owner, name, getattr(self, name), lo=0.0)
        if self.target_kl is not None:
            check.number(owner, "target_kl", self.target_kl, lo=0.0, lo_open=True)
        check.number(owner, "log_std_init", self.log_std_init)
        if not isinstance(self.net_arch, tuple) or not self.net_arch:
            raise TypeError(f"{owner}.net_arch: {self.net_arch!r} must be a non-empty tuple of layer sizes")
        for size in self.net_arch:
            check.integer(owner, "net_arch", size, lo=1)


@dataclass(frozen=True)
class TrainConfig:
    """A residual PPO run (see ``train/configs``).

    Attributes:
        env: The training environment (its mismatch: ``env.randomize``, ``env.randomize_probability``,
            ``env.randomization``; the residual's joints, bound, window and smoothing). The benchmark always
            evaluates with the default mismatch, whatever the run trained on.
        ppo: PPO's settings.
        privileged_critic: Asymmetric actor-critic: the environment appends the episode's model mismatch to
            the observation (``env.privileged_observation`` must be on) and
            :class:`~policies.residual.PrivilegedCriticPolicy` lets only the critic read it (the actor, the
            deployed part, never sees it).
        privileged_actor: Diagnostic oracle, not a deployable policy: the actor reads the episode's model
            mismatch too (the privileged block, unmasked). It asks whether knowing the mismatch would help
            the residual; the benchmark of such a run is never the product's figure.
        skip_inactive_ticks: Train on the decisions only (:class:`~nao_kick_env.wrappers.ActiveTicksOnly`):
            the ticks where the residual is ignored are stepped through with a zero action and their rewards
            added to the next decision's. Steps (``total_timesteps``, ``ppo.n_steps``, the frequencies) then
            count decisions instead of control ticks.
        total_timesteps: Environment steps (all environments together).
        n_envs: Parallel environments (subprocesses; one per core).
        seed: Seed of the environments, the policy initialisation and PPO's sampling.
        eval_freq: Evaluate every this many steps (all environments together).
        eval_episodes: Episodes per periodic evaluation.
        checkpoint_freq: Checkpoint every this many steps (all environments together).

    """

    env: EnvConfig = field(default_factory=EnvConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    privileged_critic: bool = False
    privileged_actor: bool = False
    skip_inactive_ticks: bool = False
    total_timesteps: int = 800_000
    n_envs: int = 2
    seed: int = 0
    eval_freq: int = 80_000
    eval_episodes: int = 8
    checkpoint_freq: int = 80_000

    def __post_init__(self) -> None:
        owner = "TrainConfig"
        check.instance(owner, "env", self.env, EnvConfig)
        check.instance(owner, "ppo", self.ppo, PPOConfig)
        for name in ("privileged_critic", "privileged_actor", "skip_inactive_ticks"):
            check.flag(owner, name, getattr(self, name))
        for name in ("total_timesteps", "n_envs", "eval_freq", "eval_episodes", "checkpoint_freq"):
            check.integer(owner, name, getattr(self, name), lo=1)
        check.integer(owner, "seed", self.seed, lo=0)
        total = self.ppo.n_steps * self.n_envs
        if total % self.ppo.batch_size:
            raise ValueError(f"{owner}.ppo: batch_size {self.ppo.batch_size} must divide n_steps * n_envs = {total}")
        privileged = self.privileged_critic or self.privileged_actor
        if self.env.privileged_observation != privileged:
            raise ValueError(
                f"{owner}.env: privileged_observation {self.env.privileged_observation} must be {privileged} "
                "(on exactly when privileged_critic or privileged_actor is)"
            )

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TrainConfig:
        """The configuration ``dataclasses.asdict(config)`` was made from (unknown keys are an error naming them)."""
        return check.config_from_dict(cls, data)

    @classmethod
    def from_file(cls, path: Path | str, **overrides: Any) -> TrainConfig:
        """Read a JSON config; top-level ``overrides`` that are not ``None`` replace its values.

        Raises:
            ValueError: An unknown key (named, with the file).

        """
        data = json.loads(Path(path).read_text())
        data.update({k: v for k, v in overrides.items() if v is not None})
        try:
            return cls.from_dict(data)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from exc
