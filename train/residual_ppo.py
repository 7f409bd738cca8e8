"""Train the residual PPO kick (stable-baselines3) on the NaoKick environment.

Usage::

    python -m train.residual_ppo --config train/configs/residual_ppo.json --out runs/residual_ppo \
        [--total-timesteps N] [--seed S] [--n-envs K] [--resume] [--init-from RUN] [--no-progress]

The run directory gets ``config.json`` (the full configuration, environment included), ``command.txt``,
``model.zip`` and ``vecnormalize.pkl`` (the final policy and its observation statistics),
``checkpoints/`` (periodic, for ``--resume``), ``eval/`` (periodic evaluation), ``tb/`` (TensorBoard) and
``train_time.json`` (wall-clock cost). ``--resume`` continues from the newest checkpoint of ``--out``.
``--init-from RUN`` fine-tunes: it starts from another run's final policy and observation statistics with
this config's environment and PPO settings, and copies that run's config and cost into ``parent/`` so the
run directory alone tells the whole lineage.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import shlex
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ENV_IDS = ("NaoKick-v0", "NaoKickRandomized-v0")


@dataclass(frozen=True)
class TrainConfig:
    """Hyperparameters and environment options of a residual PPO run (see ``train/configs``).

    Attributes:
        env_id: Registered environment id.
        randomize: Model mismatch per episode (the gap the residual is meant to close).
        randomize_probability: Fraction of the training episodes with a mismatch (the rest nominal).
        randomization: Overrides of :class:`~nao_kick_env.config.RandomizationConfig` fields for
            training (e.g. ``{"ball_position": 0.0}``: the ball offset is invisible to the actor and only adds
            noise to its return). The benchmark always evaluates with the default mismatch.
        residual_bound: Residual joint correction at action 1 [rad].
        kick_leg_only: Correct only the kicking leg (5 joints, mirrored for the right leg; see ``EnvConfig``).
        residual_stop_after_impact_s: Ignore the action from this long after the planned impact on [s]
            (``None``: the whole episode; see ``EnvConfig``).
        residual_from_lift_off: Ignore the action before the kick foot lifts off (see ``EnvConfig``).
        action_smoothing: Low-pass filter of the residual (see ``EnvConfig``).
        privileged_critic: Asymmetric actor-critic: the environment appends the episode's model mismatch to
            the observation and :class:`~policies.residual.PrivilegedCriticPolicy` lets only the critic read
            it (the actor, the deployed part, never sees it).
        privileged_actor: Diagnostic oracle, not a deployable policy: the actor reads the episode's model
            mismatch too (the privileged block, unmasked). It asks whether knowing the mismatch would help
            the residual; the benchmark of such a run is never the product's figure.
        skip_inactive_ticks: Train on the decisions only (:class:`~nao_kick_env.wrappers.ActiveTicksOnly`):
            the ticks where the residual is ignored are stepped through with a zero action and their rewards
            added to the next decision's. Steps (``total_timesteps``, ``n_steps``, the frequencies) then
            count decisions, about 30 per episode instead of about 190 ticks.
        total_timesteps: Environment steps (control ticks, all environments together; decisions with
            ``skip_inactive_ticks``).
        n_envs: Parallel environments (subprocesses; one per core).
        seed: Seed of the environments, the policy initialisation and PPO's sampling.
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
        eval_freq: Evaluate every this many steps (all environments together).
        eval_episodes: Episodes per periodic evaluation.
        checkpoint_freq: Checkpoint every this many steps (all environments together).

    """

    env_id: str = "NaoKickRandomized-v0"
    randomize: bool = True
    randomize_probability: float = 1.0
    randomization: dict = field(default_factory=dict)
    residual_bound: float = 0.05
    kick_leg_only: bool = False
    residual_stop_after_impact_s: float | None = None
    residual_from_lift_off: bool = False
    action_smoothing: float = 0.0
    privileged_critic: bool = False
    privileged_actor: bool = False
    skip_inactive_ticks: bool = False
    total_timesteps: int = 800_000
    n_envs: int = 2
    seed: int = 0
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
    net_arch: tuple[int, ...] = field(default=(128, 128))
    log_std_init: float = -2.3
    eval_freq: int = 80_000
    eval_episodes: int = 8
    checkpoint_freq: int = 80_000

    def __post_init__(self) -> None:
        if self.env_id not in ENV_IDS:
            raise ValueError(f"env_id: {self.env_id!r} is not one of {ENV_IDS}")
        object.__setattr__(self, "net_arch", tuple(int(n) for n in self.net_arch))
        for name in ("total_timesteps", "n_envs", "n_steps", "batch_size", "n_epochs", "eval_freq",
                     "eval_episodes", "checkpoint_freq"):  # fmt: skip
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name}: {getattr(self, name)} must be >= 1")
        if (self.n_steps * self.n_envs) % self.batch_size:
            total = self.n_steps * self.n_envs
            raise ValueError(f"batch_size: {self.batch_size} must divide n_steps * n_envs = {total}")
        object.__setattr__(self, "randomization", dict(self.randomization))
        try:
            self.randomization_config()
        except (TypeError, ValueError) as exc:
            raise ValueError(f"randomization: {exc}") from exc
        try:
            env_config(self)  # the environment's own validation (residual window, smoothing, ...)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"environment settings: {exc}") from exc
        if not self.residual_bound > 0:
            raise ValueError(f"residual_bound: {self.residual_bound} must be > 0")
        if not 0 < self.gamma <= 1 or not 0 < self.gae_lambda <= 1:
            raise ValueError("gamma and gae_lambda must be in (0, 1]")
        if not self.learning_rate > 0:
            raise ValueError(f"learning_rate: {self.learning_rate} must be > 0")
        if not self.net_arch or min(self.net_arch) < 1:
            raise ValueError(f"net_arch: {self.net_arch} must be non-empty positive sizes")

    def randomization_config(self):
        """The training mismatch: :class:`~nao_kick_env.config.RandomizationConfig` with ``randomization``."""
        from nao_kick_env.config import RandomizationConfig, config_from_dict

        return config_from_dict(RandomizationConfig, self.randomization)

    @classmethod
    def from_file(cls, path: Path | str, **overrides) -> TrainConfig:
        """Read a JSON config; unknown keys are an error naming them."""
        data = json.loads(Path(path).read_text())
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"{path}: unknown config keys {sorted(unknown)}")
        data.update({k: v for k, v in overrides.items() if v is not None})
        return cls(**data)


def env_config(cfg: TrainConfig):
    """The :class:`~nao_kick_env.config.EnvConfig` of a run."""
    from nao_kick_env.config import EnvConfig

    return EnvConfig(randomize=cfg.randomize, randomize_probability=cfg.randomize_probability,
                     randomization=cfg.randomization_config(),
                     residual_bound=cfg.residual_bound, kick_leg_only=cfg.kick_leg_only,
                     residual_stop_after_impact_s=cfg.residual_stop_after_impact_s,
                     residual_from_lift_off=cfg.residual_from_lift_off,
                     action_smoothing=cfg.action_smoothing,
                     privileged_observation=cfg.privileged_critic or cfg.privileged_actor)  # fmt: skip


def _make_env(cfg: TrainConfig, env_cfg, rank: int, log_dir: Path | None):
    def thunk():
        import gymnasium as gym
        from stable_baselines3.common.monitor import Monitor

        import nao_kick_env  # noqa: F401  (registers the environments)

        env = gym.make(cfg.env_id, config=env_cfg)
        if cfg.skip_inactive_ticks:
            from nao_kick_env.wrappers import ActiveTicksOnly

            env = ActiveTicksOnly(env)
        return Monitor(env, str(log_dir / f"monitor_{rank}") if log_dir else None,
                       info_keywords=())  # fmt: skip

    return thunk


def _latest_checkpoint(ckpt_dir: Path) -> tuple[Path, Path, int] | None:
    best = None
    for path in ckpt_dir.glob("ckpt_*_steps.zip"):
        m = re.match(r"ckpt_(\d+)_steps\.zip", path.name)
        if m and (best is None or int(m.group(1)) > best[2]):
            stats = ckpt_dir / f"ckpt_vecnormalize_{m.group(1)}_steps.pkl"
            if stats.exists():
                best = (path, stats, int(m.group(1)))
    return best


def _record_parent(run: Path, parent: Path) -> None:
    """Check that ``run`` holds a final policy, and copy its config, command and cost into ``parent``."""
    import shutil

    for name in ("model.zip", "vecnormalize.pkl"):
        if not (run / name).exists():
            raise FileNotFoundError(f"--init-from {run}: no {name} there")
    parent.mkdir(exist_ok=True)
    for name in ("config.json", "command.txt", "train_time.json"):
        if (run / name).exists():
            shutil.copy(run / name, parent / name)
    (parent / "source.txt").write_text(f"{run}\n")


def train(cfg: TrainConfig, out: Path, *, resume: bool = False, progress: bool = True,
          command: str | None = None, init_from: Path | None = None) -> Path:  # fmt: skip
    """Train a residual PPO policy into the run directory ``out``.

    Args:
        cfg: Run configuration.
        out: Run directory.
        resume: Continue from the newest checkpoint in ``out/checkpoints``.
        progress: Show a progress bar.
        command: The command line to record (default: this process's).
        init_from: Run directory whose final policy (``model.zip``) and statistics (``vecnormalize.pkl``)
            start this run (fine-tuning); ignored when resuming from a checkpoint of ``out``.

    Returns:
        The run directory.

    """
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    from policies.residual import PrivilegedCriticPolicy, policy_kwargs, zero_action_head

    out = Path(out)
    ckpt_dir = out / "checkpoints"
    out.mkdir(parents=True, exist_ok=True)
    ckpt_dir.mkdir(exist_ok=True)
    torch.set_num_threads(1)
    set_random_seed(cfg.seed)
    ecfg = env_config(cfg)
    full = {"train": dataclasses.asdict(cfg), "env": dataclasses.asdict(ecfg)}
    (out / "config.json").write_text(json.dumps(full, indent=2, default=str))
    if command is None:  # the command line as `python -m train.residual_ppo ...`
        command = shlex.join([sys.executable, "-m", "train.residual_ppo", *sys.argv[1:]])
    (out / "command.txt").write_text(command + "\n")

    fns = [_make_env(cfg, ecfg, i, out) for i in range(cfg.n_envs)]
    venv = SubprocVecEnv(fns, start_method="forkserver") if cfg.n_envs > 1 else DummyVecEnv(fns)
    venv.seed(cfg.seed)
    eval_env = DummyVecEnv([_make_env(cfg, ecfg, 10_000, None)])
    eval_env.seed(cfg.seed + 10_000)

    latest = _latest_checkpoint(ckpt_dir) if resume else None
    ppo_kwargs = dict(
        n_steps=cfg.n_steps, batch_size=cfg.batch_size, n_epochs=cfg.n_epochs, learning_rate=cfg.learning_rate,
        gamma=cfg.gamma, gae_lambda=cfg.gae_lambda, clip_range=cfg.clip_range, ent_coef=cfg.ent_coef,
        vf_coef=cfg.vf_coef, max_grad_norm=cfg.max_grad_norm, target_kl=cfg.target_kl,
    )  # fmt: skip
    if latest is not None:
        model_path, stats_path, done_steps = latest
        venv = VecNormalize.load(str(stats_path), venv)
        model = PPO.load(str(model_path), env=venv, device="cpu")
        print(f"resuming from {model_path.name} ({done_steps} steps done)")
    elif init_from is not None:
        init_from = Path(init_from)
        _record_parent(init_from, out / "parent")
        done_steps = 0
        venv = VecNormalize.load(str(init_from / "vecnormalize.pkl"), venv)
        venv.training, venv.norm_reward = True, True
        # This run's PPO settings replace the parent's (the schedule is rebuilt from learning_rate).
        model = PPO.load(str(init_from / "model.zip"), env=venv, device="cpu", tensorboard_log=str(out / "tb"),
                         custom_objects={**ppo_kwargs, "lr_schedule": lambda _: cfg.learning_rate,
                                         "clip_range": lambda _: cfg.clip_range})  # fmt: skip
        model.set_random_seed(cfg.seed)
        print(f"fine-tuning from {init_from}")
    else:
        done_steps = 0
        venv = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=cfg.gamma)
        pkw = policy_kwargs(cfg.net_arch, cfg.log_std_init)
        policy = "MlpPolicy"
        if cfg.privileged_critic and not cfg.privileged_actor:
            block = venv.get_attr("observation_structure", indices=[0])[0]["privileged"]
            if block.stop != venv.observation_space.shape[0]:  # the actor's mask hides the observation's tail
                raise RuntimeError(f"the privileged block {block} is not the observation's tail")
            policy, pkw = PrivilegedCriticPolicy, {**pkw, "n_privileged": block.stop - block.start}
        model = PPO(
            policy, venv, **ppo_kwargs, policy_kwargs=pkw, tensorboard_log=str(out / "tb"), seed=cfg.seed,
            device="cpu", verbose=0,
        )  # fmt: skip
        zero_action_head(model)
    eval_env = VecNormalize(eval_env, norm_obs=True, norm_reward=False, clip_obs=10.0, training=False)
    per_env = max(1, cfg.checkpoint_freq // cfg.n_envs)
    callbacks = CallbackList([
        CheckpointCallback(per_env, str(ckpt_dir), name_prefix="ckpt", save_vecnormalize=True),
        EvalCallback(eval_env, n_eval_episodes=cfg.eval_episodes, eval_freq=max(1, cfg.eval_freq // cfg.n_envs),
                     log_path=str(out / "eval"), best_model_save_path=str(out / "eval"), deterministic=True,
                     verbose=0),
    ])  # fmt: skip
    remaining = max(0, cfg.total_timesteps - done_steps)
    t0 = time.perf_counter()
    if remaining:
        model.learn(remaining, callback=callbacks, progress_bar=progress, reset_num_timesteps=latest is None,
                    tb_log_name="ppo")  # fmt: skip
    wall = time.perf_counter() - t0
    trained = int(model.num_timesteps) - done_steps  # whole rollouts: can exceed `remaining`
    model.save(str(out / "model.zip"))
    venv.save(str(out / "vecnormalize.pkl"))
    timing_file = out / "train_time.json"
    history = json.loads(timing_file.read_text()) if timing_file.exists() else {"segments": []}
    history["segments"].append({"steps": trained, "wall_s": round(wall, 1), "resumed_from": done_steps})
    history["total_wall_s"] = round(sum(s["wall_s"] for s in history["segments"]), 1)
    history["total_timesteps"] = int(model.num_timesteps)
    history["steps_per_s"] = round(trained / wall, 1) if wall > 0 and trained else None
    timing_file.write_text(json.dumps(history, indent=2))
    venv.close()
    eval_env.close()
    print(f"trained {trained} steps in {wall:.0f} s -> {out}")
    return out


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", type=Path, default=Path("train/configs/residual_ppo.json"))
    ap.add_argument("--out", type=Path, required=True, help="run directory")
    ap.add_argument("--total-timesteps", type=int, default=None)
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--n-envs", type=int, default=None)
    ap.add_argument("--eval-freq", type=int, default=None)
    ap.add_argument("--checkpoint-freq", type=int, default=None)
    ap.add_argument("--resume", action="store_true", help="continue from the newest checkpoint in --out")
    ap.add_argument("--init-from", type=Path, default=None,
                    help="fine-tune: start from this run directory's final policy and statistics")  # fmt: skip
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    cfg = TrainConfig.from_file(args.config, total_timesteps=args.total_timesteps, seed=args.seed,
                                n_envs=args.n_envs, eval_freq=args.eval_freq,
                                checkpoint_freq=args.checkpoint_freq)  # fmt: skip
    np.set_printoptions(precision=4)
    train(cfg, args.out, resume=args.resume, progress=not args.no_progress, init_from=args.init_from)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
