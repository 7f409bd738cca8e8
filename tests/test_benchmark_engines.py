"""The benchmark's conditions (the pushed condition is the randomized one plus a push) and its engines (how
the episodes are split between processes, or run as Ray tasks, does not change them)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from eval import benchmark
from eval.episodes import CONDITIONS, PUSH_FORCE_N, env_config, episode_seed
from nao_kick_env.env import NaoKickEnv


def test_conditions_set_the_model_and_the_pushes():
    nominal, randomized, pushed = (env_config(c, None) for c in ("nominal", "randomized", "pushed"))
    assert CONDITIONS == ("nominal", "randomized", "pushed")
    assert not nominal.randomize and randomized.randomize and pushed.randomize
    assert nominal.push.probability == randomized.push.probability == 0.0
    assert pushed.push.probability == 1.0 and pushed.push.force == PUSH_FORCE_N
    with pytest.raises(ValueError, match="condition"):
        env_config("windy", None)


def test_pushed_episode_is_the_randomized_one_with_a_push():
    """Same request and mismatch for the same seed; the push lands on the torso within its window."""
    envs = {c: NaoKickEnv(env_config(c, None)) for c in ("randomized", "pushed")}
    found = 0
    for i in range(12):
        infos = {}
        for c, env in envs.items():
            try:
                _, infos[c] = env.reset(seed=episode_seed(0, i))
            except Exception as exc:  # a refused request: refused in both
                infos[c] = type(exc).__name__
        assert type(infos["randomized"]) is type(infos["pushed"])
        if isinstance(infos["pushed"], str):
            continue
        found += 1
        assert infos["pushed"]["request"] == infos["randomized"]["request"]
        assert infos["pushed"]["randomization"] == infos["randomized"]["randomization"]
        assert "push" not in infos["randomized"]
        push = infos["pushed"]["push"]
        assert PUSH_FORCE_N[0] <= np.hypot(*push["force_n"][:2]) <= PUSH_FORCE_N[1] and push["force_n"][2] == 0.0
        sim = envs["pushed"].unwrapped.sim
        torso = sim.model.body("torso").id
        env, applied = envs["pushed"], []
        done = False
        while not done:
            _, _, term, trunc, _ = env.step(np.zeros(env.action_space.shape))
            applied.append(np.linalg.norm(sim.data.xfrc_applied[torso, :3]))
            done = term or trunc
        pushing = np.flatnonzero(np.array(applied) > 0)
        # the last substep of a tick decides what xfrc_applied holds after it: the push shows for its ticks
        assert pushing.size and abs(pushing.size * 0.01 - push["duration_s"]) <= 0.011
        assert abs(pushing[0] * 0.01 - push["start_s"]) <= 0.011
        if found == 2:
            break
    assert found >= 1


def _episodes(tmp_path, name: str, *extra: str) -> list[dict]:
    out = tmp_path / name
    argv = ["--episodes", "4", "--seed", "3", "--out", str(out), "--conditions", "nominal", "pushed",
            "--no-progress", *extra]  # fmt: skip
    assert benchmark.main(argv) == 0
    return [{k: v for k, v in e.items() if k != "wall_s"} for e in json.loads((out / "episodes.json").read_text())]


def test_episodes_do_not_depend_on_how_they_are_split(tmp_path):
    """Sequential, two local processes and Ray tasks on a local Ray give the same episodes, bit for bit."""
    sequential = _episodes(tmp_path, "w1", "--workers", "1")
    assert sum(not e.get("refused") for e in sequential) >= 1
    assert _episodes(tmp_path, "w2", "--workers", "2") == sequential
    assert _episodes(tmp_path, "ray", "--workers", "2", "--engine", "ray") == sequential


def test_address_needs_ray(tmp_path):
    with pytest.raises(SystemExit):
        benchmark.main(["--episodes", "1", "--out", str(tmp_path), "--address", "127.0.0.1:6379"])


def test_a_run_is_evaluated_with_the_products_qp_fallback(tmp_path):
    """A run that recorded another fallback backend is evaluated with the product's (the same bits in every
    process); the rest of its controller config stays the run's."""
    import json
    from dataclasses import asdict, replace

    from nao_kick.controller import ControllerConfig
    from nao_kick_env.config import EnvConfig

    env = EnvConfig()
    controller = replace(env.runner.controller, fallback_solver="proxqp", measured_blend=0.4)
    env = replace(env, runner=replace(env.runner, controller=controller))
    (tmp_path / "config.json").write_text(json.dumps({"env": asdict(env)}))
    evaluated = env_config("randomized", str(tmp_path)).runner.controller
    assert evaluated.fallback_solver == ControllerConfig().fallback_solver != "proxqp"
    assert evaluated.measured_blend == 0.4
