"""The exported ONNX actor acts as the torch policy does, its sidecar describes it, and the benchmark loads it."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "policies" / "trained" / "residual_ppo"


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    from policies.export import export_run

    return export_run(SHIPPED, tmp_path_factory.mktemp("onnx") / "policy.onnx")


@pytest.fixture(scope="module")
def torch_policy():
    from policies.residual import load_policy

    return load_policy(SHIPPED)


@pytest.fixture(scope="module")
def recorded(torch_policy):
    """About 50 observations from nominal and randomized episodes that the torch policy steps."""
    from eval.episodes import make_env, reset_first_planned

    obs_list = []
    for condition, seed in (("nominal", 3), ("randomized", 40), ("randomized", 80)):
        env = make_env(condition, str(SHIPPED))
        obs, _, _ = reset_first_planned(env, seed, tries=40)
        done, k = False, 0
        while not done:
            if k % 11 == 0:
                obs_list.append(obs)
            obs, _, term, trunc, _ = env.step(torch_policy(obs))
            done, k = term or trunc, k + 1
        env.close()
    return np.array(obs_list, dtype=np.float32)


def test_onnx_actions_equal_the_torch_policy_on_recorded_observations(exported, torch_policy, recorded):
    from policies.onnx_policy import OnnxPolicy

    policy = OnnxPolicy(exported[0])
    assert len(recorded) >= 40
    torch_actions = np.array([torch_policy(o) for o in recorded])
    onnx_actions = np.array([policy(o) for o in recorded])
    assert onnx_actions.dtype == np.float32 and onnx_actions.shape == torch_actions.shape
    assert np.abs(torch_actions).max() > 0.05  # the recorded ticks include the residual's window
    np.testing.assert_allclose(onnx_actions, torch_actions, rtol=0, atol=1e-5)
    batch = policy.outputs(recorded)
    np.testing.assert_allclose(batch["action"], onnx_actions, rtol=0, atol=1e-6)
    bound = policy.sidecar["action"]["residual_bound_rad"]
    np.testing.assert_allclose(batch["residual_rad"], batch["action"] * np.float32(bound), rtol=1e-6, atol=0)


def test_onnx_clips_as_the_torch_policy_and_ignores_the_privileged_block(exported, torch_policy, recorded):
    """Far-off observations (the normalisation's clip) and any values in the privileged block."""
    from policies.onnx_policy import OnnxPolicy

    policy = OnnxPolicy(exported[0])
    rng = np.random.default_rng(0)
    far = recorded[:20] + rng.normal(0, 1, recorded[:20].shape).astype(np.float32) * 50 * np.sqrt(
        torch_policy.obs_var
    ).astype(np.float32)
    assert np.any(np.abs(torch_policy.normalize(far[0])) == torch_policy.clip_obs)
    torch_actions = np.array([torch_policy(o) for o in far])
    np.testing.assert_allclose(np.array([policy(o) for o in far]), torch_actions, rtol=0, atol=1e-5)
    start, stop = policy.sidecar["observation"]["layout"]["privileged"]
    assert policy.sidecar["observation"]["ignored_by_actor"] == ["privileged"]
    scrambled = recorded.copy()
    scrambled[:, start:stop] = rng.normal(0, 100, (len(recorded), stop - start))
    np.testing.assert_array_equal(policy.outputs(scrambled)["action"], policy.outputs(recorded)["action"])


def test_graph_is_the_clipped_normalisation_the_mlp_and_the_clipped_action():
    """A small random actor with large weights (the action clip acts) against the formula in numpy."""
    import onnxruntime as ort

    from policies.export import build_graph

    rng = np.random.default_rng(1)
    n_obs, n_hidden, n_seen = 6, 2, 4
    w0, b0 = rng.normal(0, 2, (8, n_obs)).astype(np.float32), rng.normal(0, 1, 8).astype(np.float32)
    w1, b1 = rng.normal(0, 3, (3, 8)).astype(np.float32), rng.normal(0, 1, 3).astype(np.float32)
    mean, var = rng.normal(0, 1, n_obs), rng.uniform(0.1, 2, n_obs)
    model = build_graph([(w0, b0, "Tanh"), (w1, b1, None)], n_obs, n_hidden, (mean, var, 1.5, 1e-8), 0.05)
    runtime = ort.InferenceSession(model.SerializeToString(), providers=["CPUExecutionProvider"])
    x = rng.normal(0, 3, (64, n_obs)).astype(np.float32)
    action, residual = runtime.run(["action", "residual_rad"], {"observation": x})
    z = np.clip((x[:, :n_seen] - mean[:n_seen]) / np.sqrt(var[:n_seen] + 1e-8), -1.5, 1.5).astype(np.float32)
    expected = np.clip(np.tanh(z @ w0[:, :n_seen].T + b0) @ w1.T + b1, -1, 1)
    assert np.any(np.abs(expected) == 1.0) and np.any(np.abs(z) == 1.5)
    np.testing.assert_allclose(action, expected, rtol=0, atol=1e-5)
    np.testing.assert_allclose(residual, action * np.float32(0.05), rtol=1e-6, atol=0)


def test_sidecar_documents_layout_joints_bounds_timing_and_run(exported):
    from eval.episodes import make_env
    from policies.onnx_policy import SIDECAR_KEYS, read_sidecar

    onnx_path, side = exported
    assert side == Path(f"{onnx_path}.json")
    meta = read_sidecar(onnx_path)
    assert set(SIDECAR_KEYS) <= set(meta)
    env = make_env("nominal", str(SHIPPED))
    cfg = env.config
    assert meta["observation"]["size"] == env.observation_space.shape[0]
    assert meta["observation"]["layout"] == {k: [s.start, s.stop] for k, s in env.observation_structure.items()}
    action = meta["action"]
    assert action["size"] == env.action_space.shape[0] and (action["low"], action["high"]) == (-1.0, 1.0)
    assert action["residual_bound_rad"] == cfg.residual_bound and action["kick_leg_only"] is True
    assert action["joints"]["left"] == ["LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll"]
    assert action["joints"]["right"] == ["RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll"]
    assert action["mirror_signs"] == {"left": [1.0] * 5, "right": [-1.0, 1.0, 1.0, 1.0, -1.0]}
    timing = meta["timing"]
    assert timing["control_dt_s"] == 0.01
    assert timing["residual_from_lift_off"] == cfg.residual_from_lift_off
    assert timing["residual_stop_after_impact_s"] == cfg.residual_stop_after_impact_s
    assert timing["action_smoothing"] == cfg.action_smoothing
    assert meta["normalization"]["clip_obs"] == 10.0
    saved = json.loads((SHIPPED / "config.json").read_text())
    assert meta["env"] == saved["env"]
    assert meta["run"]["command"] == (SHIPPED / "command.txt").read_text().strip()
    assert meta["run"]["config_sha256"] == hashlib.sha256((SHIPPED / "config.json").read_bytes()).hexdigest()
    assert meta["onnx"]["sha256"] == hashlib.sha256(onnx_path.read_bytes()).hexdigest()
    env.close()


def test_benchmark_loads_the_onnx_file_with_the_runs_environment(exported):
    from eval.episodes import env_config, make_policy
    from policies.onnx_policy import OnnxPolicy
    from policies.residual import load_policy

    onnx_path = str(exported[0])
    for condition in ("nominal", "randomized"):
        assert env_config(condition, onnx_path) == env_config(condition, str(SHIPPED))
    assert isinstance(make_policy("residual", onnx_path, 5), OnnxPolicy)
    assert isinstance(load_policy(onnx_path), OnnxPolicy)


def test_export_of_a_directory_without_a_model_is_a_clear_error(tmp_path, capsys):
    from eval import benchmark
    from policies import export
    from policies.residual import load_policy

    with pytest.raises(export.ExportError, match="no model.zip"):
        export.export_run(tmp_path, tmp_path / "policy.onnx")
    with pytest.raises(SystemExit) as exc:
        export.main(["--run", str(tmp_path), "--out", str(tmp_path / "policy.onnx")])
    assert exc.value.code == 2 and "no model.zip" in capsys.readouterr().err
    assert not (tmp_path / "policy.onnx").exists()
    with pytest.raises(FileNotFoundError):
        load_policy(tmp_path / "missing.onnx")
    with pytest.raises(SystemExit):
        benchmark.main(["--episodes", "1", "--out", str(tmp_path / "b"), "--policy", str(tmp_path / "missing.onnx")])


@pytest.mark.slow
def test_kick_cli_runs_the_onnx_file_as_the_run_directory(exported, capsys):
    """``nao-kick kick --policy policy.onnx`` kicks as ``--policy RUN_DIR`` does (actions within 1e-5)."""
    from nao_kick_cli.cli import main

    args = ["kick", "--ball", "0.2", "-0.055", "0.05", "--velocity", "1.0", "0", "0", "--foot", "right", "--json"]
    out = {}
    for name, policy in (("onnx", str(exported[0])), ("run", str(SHIPPED))):
        assert main([*args, "--policy", policy]) == 0
        out[name] = json.loads(capsys.readouterr().out)
    assert out["onnx"]["ball_speed_mps"] == pytest.approx(out["run"]["ball_speed_mps"], abs=1e-4)
    assert out["onnx"]["fell"] is out["run"]["fell"] is False
