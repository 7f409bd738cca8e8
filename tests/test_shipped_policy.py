"""The shipped policy (README's demo) loads and runs in the environment its own config builds."""

from __future__ import annotations

import numpy as np
import pytest


def test_shipped_policy_runs_in_the_environment_its_config_builds():
    """The README's demo: the shipped run loads, its env config rebuilds, and it kicks without NaN."""
    from pathlib import Path

    from eval.episodes import env_config, run_episode
    from nao_kick_env.env import NaoKickEnv
    from policies.residual import load_policy

    shipped = Path(__file__).resolve().parents[1] / "policies" / "trained" / "residual_ppo"
    policy = load_policy(shipped)
    env = NaoKickEnv(env_config("randomized", str(shipped)))
    assert policy.obs_mean.shape == env.observation_space.shape
    assert policy.model.observation_space.shape == env.observation_space.shape
    e = next(e for s in range(12345, 12400) if not (e := run_episode(env, policy, seed=s))["refused"])
    assert e["steps"] > 100 and np.isfinite(e["return"]) and 0 < e["mean_sq_action"] <= 1


@pytest.mark.parametrize("name", ["residual_ppo", "residual_ppo_stance"])
def test_shipped_policy_was_trained_with_the_recipe_its_command_names(name):
    """``command.txt`` names a config file of this repository whose settings (with the command's seed) are the
    run's saved ones (loaded as a run directory is: a setting the run's file lacks takes its default)."""
    import dataclasses
    import json
    import shlex
    from pathlib import Path

    from eval.episodes import with_impact_model
    from train.config import TrainConfig

    root = Path(__file__).resolve().parents[1]
    shipped = root / "policies" / "trained" / name
    argv = shlex.split((shipped / "command.txt").read_text())
    overrides = {k.removeprefix("--").replace("-", "_"): int(argv[argv.index(k) + 1])
                 for k in ("--seed", "--total-timesteps") if k in argv}  # fmt: skip
    recipe = TrainConfig.from_file(root / argv[argv.index("--config") + 1], **overrides)
    saved = TrainConfig.from_dict(json.loads((shipped / "config.json").read_text()))
    # the impact model was calibrated again since the training (the benchmark plans with the product's)
    assert dataclasses.replace(saved, env=with_impact_model(saved.env)) == recipe
    assert dataclasses.replace(recipe, seed=recipe.seed + 1) != saved  # the comparison sees a changed setting


def test_the_benchmark_plans_with_the_products_impact_model():
    """The shipped run recorded the impact model it trained with; the benchmark's environment plans with the
    product's, and keeps the run's other settings."""
    import json
    from pathlib import Path

    from eval.episodes import env_config
    from nao_kick.planner import PlannerConfig
    from nao_kick.planner.config import IMPACT_MODEL_FIELDS

    shipped = Path(__file__).resolve().parents[1] / "policies" / "trained" / "residual_ppo"
    recorded = json.loads((shipped / "config.json").read_text())["env"]["runner"]["planner"]
    planner = env_config("nominal", str(shipped)).runner.planner
    assert tuple(recorded["gain_angle_knots_deg"]) != PlannerConfig().gain_angle_knots_deg
    for name in IMPACT_MODEL_FIELDS:
        assert getattr(planner, name) == getattr(PlannerConfig(), name)
    assert planner.joint_speed_fraction == recorded["joint_speed_fraction"]
