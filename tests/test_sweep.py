"""The training sweep on Ray Tune: each trial a complete run directory, the table and plot written, the grid
parsed and validated before any trial starts."""

from __future__ import annotations

import json

import pytest

from train import sweep
from train.config import TrainConfig


def _tiny_recipe(tmp_path):
    base = json.loads(sweep.DEFAULT_CONFIG.read_text())
    base["ppo"] |= {"n_steps": 64, "batch_size": 32, "n_epochs": 1}
    base |= {"total_timesteps": 64, "n_envs": 1, "eval_freq": 64, "eval_episodes": 1, "checkpoint_freq": 64}
    path = tmp_path / "recipe.json"
    path.write_text(json.dumps(base))
    return path


def test_grid_and_trial_configs():
    assert sweep.parse_grid(["ppo.learning_rate=0.0003,0.0001", "action_smoothing=0.5"]) == {
        "ppo.learning_rate": [0.0003, 0.0001], "action_smoothing": [0.5]}  # fmt: skip
    with pytest.raises(ValueError, match="KEY=V1"):
        sweep.parse_grid(["ppo.learning_rate"])
    base = json.loads(sweep.DEFAULT_CONFIG.read_text())
    cfg = sweep.trial_config(base, 4, {"ppo.learning_rate": 1e-4})
    assert cfg["seed"] == 4 and cfg["ppo"]["learning_rate"] == 1e-4 and base["ppo"]["learning_rate"] == 3e-4
    assert TrainConfig.from_dict(cfg).ppo.learning_rate == 1e-4
    with pytest.raises(ValueError, match="no such field"):
        sweep.trial_config(base, 0, {"ppo.learning_rat": 1e-4})
    assert sweep.trial_name(1, {"ppo.learning_rate": 1e-4}) == "seed1-ppo.learning_rate=0.0001"


@pytest.mark.slow
def test_two_trial_sweep_on_a_local_ray(tmp_path):
    out = tmp_path / "sweep"
    assert sweep.main(["--out", str(out), "--config", str(_tiny_recipe(tmp_path)), "--seeds", "0", "1",
                       "--cpus-per-trial", "1"]) == 0  # fmt: skip
    trials = json.loads((out / "sweep.json").read_text())
    assert sorted(t["name"] for t in trials) == ["seed0", "seed1"]
    for t in trials:
        run = out / t["name"]
        cfg = json.loads((run / "config.json").read_text())
        assert cfg["seed"] == t["seed"] and cfg["total_timesteps"] == 64
        for name in ("model.zip", "vecnormalize.pkl", "train_time.json", "command.txt"):
            assert (run / name).is_file(), name
        assert list((run / "checkpoints").glob("ckpt_*_steps.zip"))
        assert "train.residual_ppo" in (run / "command.txt").read_text()
        assert t["total_timesteps"] >= 64 and len(t["eval_reward"]) == len(t["timesteps"]) >= 1
    assert (out / "sweep.png").stat().st_size > 0
    table = (out / "sweep.md").read_text()
    assert "| seed0 | 0 |" in table and "| seed1 | 1 |" in table
