"""The residual PPO policy: network, near-zero initial output, observation normalisation, loading.

A trained run directory holds ``model.zip`` (stable-baselines3 PPO), ``vecnormalize.pkl`` (the running
observation statistics) and ``config.json``. :func:`load_policy` turns it into a plain callable
``observation (n_obs,) -> action (n_act,)`` for evaluation, without a vectorised environment; given an
exported ``.onnx`` file (``python -m policies.export``) it returns the same callable run by onnxruntime.
"""

from __future__ import annotations

import json
import pickle
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from policies.onnx_policy import OnnxPolicy, is_onnx_policy, read_sidecar


class MaskedFeatures(BaseFeaturesExtractor):
    """The observation with its last ``n_hidden`` entries set to zero (the actor's view of it).

    The features keep the observation's size (SB3 builds actor and critic MLPs on one feature size);
    the hidden entries are multiplied by 0, so neither the actor's output nor its gradient depends on them.

    Args:
        observation_space: The flat observation space, ``(n_obs,)``.
        n_hidden: Trailing entries the actor must not see.

    """

    def __init__(self, observation_space: spaces.Box, n_hidden: int) -> None:
        n_obs = int(np.prod(observation_space.shape))
        super().__init__(observation_space, n_obs)
        if not 0 <= n_hidden < n_obs:
            raise ValueError(f"n_hidden: {n_hidden} must be in [0, {n_obs})")
        mask = torch.ones(n_obs)
        if n_hidden:
            mask[n_obs - n_hidden :] = 0.0
        self.register_buffer("mask", mask)

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        """Masked flat observation ``(batch, n_obs)``."""
        return torch.flatten(observations, start_dim=1) * self.mask


class PrivilegedCriticPolicy(ActorCriticPolicy):
    """Actor-critic whose critic reads the whole observation and whose actor does not see its tail.

    With ``EnvConfig(privileged_observation=True)`` the observation ends in the episode's model mismatch
    (block ``privileged``). The critic's value estimate then does not have to guess the mismatch, which
    removes most of the return's variance that the actor cannot influence (asymmetric actor-critic); the
    actor, the part that is deployed, acts only on what a robot senses.

    Args:
        observation_space: Flat observation space.
        action_space: Action space.
        lr_schedule: Learning-rate schedule (SB3).
        n_privileged: Trailing observation entries hidden from the actor.
        **kwargs: The remaining :class:`~stable_baselines3.common.policies.ActorCriticPolicy` arguments
            (features extractors are not shared).

    """

    def __init__(self, observation_space, action_space, lr_schedule, n_privileged: int = 0, **kwargs) -> None:
        kwargs["share_features_extractor"] = False
        self.n_privileged = int(n_privileged)
        super().__init__(observation_space, action_space, lr_schedule, **kwargs)

    def _build(self, lr_schedule) -> None:
        # Before the networks and the optimiser are built (the masked extractor has no parameters).
        self.features_extractor = MaskedFeatures(self.observation_space, self.n_privileged)
        self.pi_features_extractor = self.features_extractor
        super()._build(lr_schedule)

    def _get_constructor_parameters(self) -> dict:
        return {**super()._get_constructor_parameters(), "n_privileged": self.n_privileged}


def policy_kwargs(net_arch: tuple[int, ...] = (128, 128), log_std_init: float = -2.3) -> dict:
    """``policy_kwargs`` for SB3's ``MlpPolicy``: separate tanh MLPs for actor and critic.

    Args:
        net_arch: Hidden layer sizes of each network. The observation has ~120 entries and the action
            11; two layers of 128 are ample for a correction conditioned on the target and phase.
        log_std_init: Initial log standard deviation of the Gaussian policy: ``exp(-2.3) = 0.10`` of the
            residual bound (5 mrad of noise on every leg joint every tick). A first run with
            ``exp(-1) = 0.37`` made the robot fall more often than the model-based kick and did not
            improve in 120 k steps.

    """
    return {
        "net_arch": {"pi": list(net_arch), "vf": list(net_arch)},
        "activation_fn": nn.Tanh,
        "log_std_init": log_std_init,
        "ortho_init": True,
    }


def zero_action_head(model) -> None:
    """Zero the last layer of the actor so that the policy's mean action is exactly 0 at the start.

    Training then starts from the pure model-based kick (action 0 reproduces it exactly); the gradient
    still reaches the zeroed layer through its inputs.
    """
    with torch.no_grad():
        model.policy.action_net.weight.zero_()
        model.policy.action_net.bias.zero_()


@dataclass
class ZeroPolicy:
    """The pure model-based kick as a policy: always the zero residual.

    Args:
        n_actions: Action size.

    """

    n_actions: int

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Zero action ``(n_actions,)``."""
        return np.zeros(self.n_actions, dtype=np.float32)


class ResidualPolicy:
    """A trained residual policy as a deterministic callable.

    Args:
        model: The SB3 PPO model.
        obs_mean: Observation running mean ``(n_obs,)`` (``None``: no normalisation).
        obs_var: Observation running variance ``(n_obs,)``.
        clip_obs: Clip of the normalised observation.
        epsilon: Variance floor of the normalisation.

    """

    def __init__(self, model, obs_mean: np.ndarray | None, obs_var: np.ndarray | None,
                 clip_obs: float = 10.0, epsilon: float = 1e-8) -> None:  # fmt: skip
        self.model = model
        self.obs_mean = obs_mean
        self.obs_var = obs_var
        self.clip_obs = clip_obs
        self.epsilon = epsilon

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """Normalised observation (as VecNormalize does at evaluation)."""
        if self.obs_mean is None:
            return np.asarray(obs, dtype=np.float32)
        z = (np.asarray(obs, dtype=np.float64) - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic action ``(n_act,)`` in ``[-1, 1]``."""
        action, _ = self.model.predict(self.normalize(obs), deterministic=True)
        return np.clip(np.asarray(action, dtype=np.float32), -1.0, 1.0)


def load_policy(
    run_dir: Path | str, checkpoint: str = "model.zip", stats: str = "vecnormalize.pkl"
) -> ResidualPolicy | OnnxPolicy:
    """Load a trained residual policy from a run directory or an exported ONNX file.

    Args:
        run_dir: Directory with ``model.zip`` and ``vecnormalize.pkl`` (as written by ``train.residual_ppo``),
            or an ``.onnx`` file with its sidecar beside it (``python -m policies.export``).
        checkpoint: Model file inside ``run_dir`` (e.g. ``checkpoints/ckpt_200000_steps.zip``).
        stats: Its observation statistics inside ``run_dir`` (e.g. ``checkpoints/ckpt_vecnormalize_200000_steps.pkl``).

    Returns:
        The policy: observation ``(n_obs,)`` to deterministic action ``(n_act,)`` in ``[-1, 1]``.

    Raises:
        FileNotFoundError: If the model file (or the ONNX file's sidecar) is missing.
        ValueError: ``checkpoint`` or ``stats`` given with an ONNX file.

    """
    if is_onnx_policy(run_dir):
        if (checkpoint, stats) != ("model.zip", "vecnormalize.pkl"):
            raise ValueError("checkpoint and stats name files of a run directory, not of an ONNX policy")
        return OnnxPolicy(run_dir)
    from stable_baselines3 import PPO

    run_dir = Path(run_dir)
    path = run_dir / checkpoint
    if not path.exists():
        raise FileNotFoundError(f"no trained policy at {path}")
    model = PPO.load(str(path), device="cpu")
    stats_path = run_dir / stats
    mean = var = None
    clip, eps = 10.0, 1e-8
    if stats_path.exists():
        with stats_path.open("rb") as fh:
            vn = pickle.load(fh)
        mean, var = vn.obs_rms.mean.copy(), vn.obs_rms.var.copy()
        clip, eps = float(vn.clip_obs), float(vn.epsilon)
    return ResidualPolicy(model, mean, var, clip, eps)


def load_run_config(run_dir: Path | str) -> dict:
    """The full config a run saved beside its artifacts (``config.json``)."""
    return json.loads((Path(run_dir) / "config.json").read_text())


def policy_env_dict(policy: Path | str) -> dict | None:
    """The environment config (``dataclasses.asdict`` form) a policy was trained in, or ``None`` if unknown.

    Args:
        policy: A run directory (its ``config.json``'s ``env``) or an ``.onnx`` file (its sidecar's ``env``).

    """
    if is_onnx_policy(policy):
        return read_sidecar(policy)["env"]
    if (Path(policy) / "config.json").exists():
        return load_run_config(policy).get("env")
    return None
