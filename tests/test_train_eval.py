"""Smoke runs of training (artifacts, loading, resuming) and of the benchmark, end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest

from train.config import TrainConfig
from train.residual_ppo import train

pytestmark = pytest.mark.slow  # trains, or simulates at fine timesteps


def small(env: dict | None = None, ppo: dict | None = None, **top) -> TrainConfig:
    """A tiny run's config; ``env``, ``ppo`` and top-level entries override the defaults here."""
    data = {
        "env": {"randomize": True, "kick_leg_only": True, "randomization": {"ball_position": 0.0},
                "privileged_observation": True, **(env or {})},
        "ppo": {"n_steps": 128, "batch_size": 64, "n_epochs": 1, **(ppo or {})},
        "total_timesteps": 256, "n_envs": 1, "eval_freq": 10**9, "eval_episodes": 1, "checkpoint_freq": 128,
        "privileged_critic": True, **top,
    }  # fmt: skip
    return TrainConfig.from_dict(data)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    train(small(), out, progress=False, command="pytest smoke")
    return out


def test_training_writes_artifacts_that_load(run_dir):
    from policies.residual import load_policy
    from train.residual_ppo import latest_checkpoint

    for name in ("model.zip", "vecnormalize.pkl", "config.json", "command.txt", "train_time.json"):
        assert (run_dir / name).exists(), name
    cfg = json.loads((run_dir / "config.json").read_text())
    assert cfg["total_timesteps"] == 256 and cfg["env"]["randomize"] is True
    assert latest_checkpoint(run_dir / "checkpoints") is not None
    policy = load_policy(run_dir)
    obs_dim = policy.obs_mean.shape[0]
    a = policy(np.zeros(obs_dim, dtype=np.float32))
    assert a.shape == (5,) and np.all(np.isfinite(a)) and np.all(np.abs(a) <= 1)
    timing = json.loads((run_dir / "train_time.json").read_text())
    assert timing["total_timesteps"] >= 256


def test_resume_continues_from_the_checkpoint(run_dir):
    train(small(total_timesteps=384), run_dir, resume=True, progress=False)
    timing = json.loads((run_dir / "train_time.json").read_text())
    assert len(timing["segments"]) == 2
    assert timing["segments"][1]["resumed_from"] >= 256
    assert timing["total_timesteps"] >= 384


def test_resume_of_a_finished_run_keeps_its_final_policy(run_dir):
    before = (run_dir / "model.zip").read_bytes()
    train(small(total_timesteps=256), run_dir, resume=True, progress=False)  # its checkpoints reach 256
    assert (run_dir / "model.zip").read_bytes() == before
    assert len(json.loads((run_dir / "train_time.json").read_text())["segments"]) >= 1


def test_init_from_fine_tunes_another_run_and_records_its_lineage(run_dir, tmp_path):
    from stable_baselines3 import PPO

    out = tmp_path / "ft"
    cfg = small({"randomize_probability": 0.5}, {"learning_rate": 5e-5}, total_timesteps=128)
    train(cfg, out, progress=False, command="pytest fine-tune", init_from=run_dir)
    assert (out / "parent" / "config.json").read_text() == (run_dir / "config.json").read_text()
    assert (out / "parent" / "source.txt").read_text().strip() == str(run_dir)
    parent, child = PPO.load(str(run_dir / "model.zip")), PPO.load(str(out / "model.zip"))
    assert child.learning_rate == 5e-5 and child.num_timesteps >= 128
    # It started from the parent's weights: one tiny update leaves them close, unlike a fresh initialisation.
    wp = parent.policy.state_dict()["mlp_extractor.policy_net.0.weight"]
    wc = child.policy.state_dict()["mlp_extractor.policy_net.0.weight"]
    assert float((wp - wc).abs().max()) < 0.05
    assert json.loads((out / "config.json").read_text())["env"]["randomize_probability"] == 0.5


def test_fresh_policy_outputs_zero_residual():
    """Training starts from the model-based kick: the initial mean action is exactly zero."""
    import gymnasium as gym
    from stable_baselines3 import PPO

    import nao_kick_env  # noqa: F401
    from policies.residual import policy_kwargs, zero_action_head

    env = gym.make("NaoKick-v0")
    model = PPO("MlpPolicy", env, policy_kwargs=policy_kwargs(), n_steps=64, batch_size=64, device="cpu", seed=0)
    zero_action_head(model)
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert np.array_equal(action, np.zeros_like(action))
    env.close()


def _with_random_head(run):
    """A run's policy with a random (not zero) action head, so that the actor's output depends on its input.

    Returns:
        ``(policy, net, env, block)``: the loaded policy, its SB3 network, the benchmark's randomized
        environment of the run and that environment's ``privileged`` observation slice.

    """
    import torch

    from eval.episodes import env_config
    from nao_kick_env.env import NaoKickEnv
    from policies.residual import load_policy

    policy = load_policy(run)
    net = policy.model.policy
    env = NaoKickEnv(env_config("randomized", str(run)))
    with torch.no_grad():
        net.action_net.weight.normal_(0.0, 0.3, generator=torch.Generator().manual_seed(0))
    return policy, net, env, env.observation_structure["privileged"]


def test_privileged_critic_hides_the_mismatch_from_the_actor(run_dir):
    """The actor ignores the ``privileged`` block (also with a non-zero head); the critic reads it."""
    import torch

    from eval.episodes import reset_first_planned
    from policies.residual import PrivilegedCriticPolicy

    policy, net, env, block = _with_random_head(run_dir)
    assert isinstance(net, PrivilegedCriticPolicy)
    assert net.n_privileged == block.stop - block.start and block.stop == env.observation_space.shape[0]
    obs, _, _ = reset_first_planned(env, 2)
    for _ in range(40):  # into the kick (zero residual: the random head would throw the robot over)
        obs, *_ = env.step(np.zeros(env.action_space.shape))
    other = obs.copy()
    other[block] += 3.0
    sensed = obs.copy()
    sensed[env.observation_structure["foot_error"]] += 0.05
    a = net.predict(policy.normalize(obs), deterministic=True)[0]
    assert np.array_equal(a, net.predict(policy.normalize(other), deterministic=True)[0])
    assert not np.allclose(a, net.predict(policy.normalize(sensed), deterministic=True)[0])

    def value(o):
        with torch.no_grad():
            return float(net.predict_values(torch.as_tensor(policy.normalize(o))[None]))

    assert value(obs) != value(other)


def test_privileged_actor_oracle_reads_the_mismatch(tmp_path):
    """The diagnostic oracle (``privileged_actor``): a plain actor whose action depends on the mismatch."""
    from stable_baselines3.common.policies import ActorCriticPolicy

    from eval.episodes import reset_first_planned
    from policies.residual import PrivilegedCriticPolicy

    out = tmp_path / "oracle"
    train(small(total_timesteps=128, privileged_actor=True), out, progress=False)
    policy, net, env, block = _with_random_head(out)
    assert isinstance(net, ActorCriticPolicy) and not isinstance(net, PrivilegedCriticPolicy)
    assert block.stop == env.observation_space.shape[0] == net.observation_space.shape[0]
    obs, _, _ = reset_first_planned(env, 2)
    other = obs.copy()
    other[block] += 3.0
    a = net.predict(policy.normalize(obs), deterministic=True)[0]
    assert not np.allclose(a, net.predict(policy.normalize(other), deterministic=True)[0])


def test_training_on_decisions_only(tmp_path):
    """``skip_inactive_ticks``: the training episodes are the kick's decisions (about 30, not about 190)."""
    import csv

    from policies.residual import load_policy

    out = tmp_path / "decisions"
    cfg = small(
        {"residual_from_lift_off": True, "residual_stop_after_impact_s": 0.05},
        {"n_steps": 64},
        total_timesteps=128,
        skip_inactive_ticks=True,
    )
    train(cfg, out, progress=False)
    with (out / "monitor_0.monitor.csv").open() as fh:
        next(fh)  # the monitor's JSON header
        lengths = [int(row["l"]) for row in csv.DictReader(fh)]
    assert lengths and all(20 <= n <= 55 for n in lengths)  # lift-off to 0.05 s after the impact: 0.2-0.55 s
    policy = load_policy(out)
    assert policy(np.zeros(policy.obs_mean.shape[0], dtype=np.float32)).shape == (5,)


def test_benchmark_evaluates_with_the_default_mismatch_whatever_the_run_trained_on(run_dir):
    from eval.episodes import env_config
    from nao_kick_env.config import RandomizationConfig

    trained = json.loads((run_dir / "config.json").read_text())["env"]
    assert trained["randomization"]["ball_position"] == 0.0 and trained["randomize_probability"] == 1.0
    rnd = env_config("randomized", str(run_dir))
    assert rnd.randomization == RandomizationConfig() and rnd.randomize and rnd.randomize_probability == 1.0
    assert rnd.kick_leg_only and rnd.privileged_observation  # the run's own env settings are kept
    assert not env_config("nominal", str(run_dir)).randomize


def test_train_config_rejects_bad_values(tmp_path):
    with pytest.raises(ValueError, match="batch_size"):
        small(ppo={"n_steps": 100, "batch_size": 64})
    with pytest.raises(ValueError, match="ball_postion"):
        small({"randomization": {"ball_postion": 0.0}})
    with pytest.raises(ValueError, match="privileged_observation"):
        small({"privileged_observation": False})
    with pytest.raises(TypeError, match="TrainConfig.n_envs"):
        small(n_envs=1.5)
    bad = tmp_path / "c.json"
    bad.write_text(json.dumps({"learning_rat": 1e-3}))
    with pytest.raises(ValueError, match="learning_rat"):
        TrainConfig.from_file(bad)


def test_benchmark_end_to_end(run_dir, tmp_path):
    from eval.benchmark import main

    out = tmp_path / "bench"
    assert main(["--episodes", "6", "--seed", "3", "--out", str(out), "--policy", str(run_dir),
                 "--workers", "1", "--conditions", "nominal", "randomized"]) == 0  # fmt: skip
    results = json.loads((out / "results.json").read_text())
    assert set(results) == {"nominal", "randomized"}
    for cond in results.values():
        assert set(cond) == {"model_based", "residual"}
        for metrics in cond.values():
            for key in (
                "episodes",
                "success_rate",
                "fall_rate",
                "direction_error_deg_mean",
                "direction_error_deg_p95",
                "speed_error_pct_mean",
                "speed_error_pct_p95",
                "foot_tracking_rmse_m",
                "controller_failures",
            ):
                assert key in metrics, key
            assert metrics["requests"] == 6 and metrics["episodes"] + metrics["refused"] == 6
            assert sum(metrics["refusals"].values()) == metrics["refused"]
    report = (out / "report.md").read_text()
    assert "| success_rate |" in report
    for png in ("error_distributions.png", "direction_accuracy.png", "foot_trajectory.png"):
        assert (out / png).stat().st_size > 1000
    # Same held-out episodes for both controllers.
    eps = json.loads((out / "episodes.json").read_text())
    seeds = {
        (e["condition"], e["controller"]): sorted(
            x["seed"] for x in eps if x["condition"] == e["condition"] and x["controller"] == e["controller"]
        )
        for e in eps
    }
    assert seeds[("nominal", "model_based")] == seeds[("nominal", "residual")]
