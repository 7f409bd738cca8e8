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
from pathlib import Path

import numpy as np

from train.config import TrainConfig


def _make_env(cfg: TrainConfig, rank: int, log_dir: Path | None):
    def thunk():
        import gymnasium as gym
        from stable_baselines3.common.monitor import Monitor

        import nao_kick_env  # noqa: F401  (registers the environments)

        env = gym.make("NaoKick-v0", config=cfg.env)
        if cfg.skip_inactive_ticks:
            from nao_kick_env.wrappers import ActiveTicksOnly

            env = ActiveTicksOnly(env)
        return Monitor(env, str(log_dir / f"monitor_{rank}") if log_dir else None,
                       info_keywords=())  # fmt: skip

    return thunk


def latest_checkpoint(ckpt_dir: Path) -> tuple[Path, Path, int] | None:
    """The newest checkpoint in ``ckpt_dir`` that has its statistics: ``(model, statistics, steps)``, or ``None``."""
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
    timing_file = out / "train_time.json"
    if resume and (out / "model.zip").exists() and timing_file.exists():
        trained_steps = json.loads(timing_file.read_text())["total_timesteps"]
        if trained_steps >= cfg.total_timesteps:  # resuming would save a checkpoint over the final policy
            print(f"{out} is already trained ({trained_steps} steps): its final policy is kept")
            return out
    torch.set_num_threads(1)
    set_random_seed(cfg.seed)
    (out / "config.json").write_text(json.dumps(dataclasses.asdict(cfg), indent=2))
    if command is None:  # the command line as `python -m train.residual_ppo ...`
        command = shlex.join([sys.executable, "-m", "train.residual_ppo", *sys.argv[1:]])
    (out / "command.txt").write_text(command + "\n")

    fns = [_make_env(cfg, i, out) for i in range(cfg.n_envs)]
    venv = SubprocVecEnv(fns, start_method="forkserver") if cfg.n_envs > 1 else DummyVecEnv(fns)
    venv.seed(cfg.seed)
    eval_env = DummyVecEnv([_make_env(cfg, 10_000, None)])
    eval_env.seed(cfg.seed + 10_000)

    latest = latest_checkpoint(ckpt_dir) if resume else None
    ppo = cfg.ppo
    ppo_kwargs = dict(
        n_steps=ppo.n_steps, batch_size=ppo.batch_size, n_epochs=ppo.n_epochs, learning_rate=ppo.learning_rate,
        gamma=ppo.gamma, gae_lambda=ppo.gae_lambda, clip_range=ppo.clip_range, ent_coef=ppo.ent_coef,
        vf_coef=ppo.vf_coef, max_grad_norm=ppo.max_grad_norm, target_kl=ppo.target_kl,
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
                         custom_objects={**ppo_kwargs, "lr_schedule": lambda _: ppo.learning_rate,
                                         "clip_range": lambda _: ppo.clip_range})  # fmt: skip
        model.set_random_seed(cfg.seed)
        print(f"fine-tuning from {init_from}")
    else:
        done_steps = 0
        venv = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=ppo.gamma)
        pkw = policy_kwargs(ppo.net_arch, ppo.log_std_init)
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
