"""Export the deployed actor of a training run as ONNX, with the observation normalisation folded in.

Usage::

    python -m policies.export --run RUN_DIR --out policy.onnx

``RUN_DIR`` is what ``train.residual_ppo`` writes (``model.zip``, ``vecnormalize.pkl``, ``config.json``,
``command.txt``). Writes ``policy.onnx`` and its sidecar ``policy.onnx.json`` (:mod:`policies.onnx_policy`
describes both).

The graph is built node by node from the trained weights with ``onnx.helper`` (no tracing exporter): it is
the actor's deterministic path and nothing else, the same operations ``ResidualPolicy.__call__`` runs:

1. drop the trailing observation entries the actor never sees (``PrivilegedCriticPolicy``'s masked block);
2. VecNormalize's ``clip((obs - mean) / sqrt(var + eps), -clip_obs, clip_obs)``, in float64 as VecNormalize
   computes it, then float32;
3. the actor MLP (``Gemm`` + activation per hidden layer) and ``action_net``: the Gaussian's mean;
4. ``action = clip(mean, -1, 1)``; ``residual_rad = action * residual_bound``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from policies.onnx_policy import INPUT, OUTPUTS, sidecar_path

if TYPE_CHECKING:
    from onnx import ModelProto
    from stable_baselines3.common.policies import ActorCriticPolicy

    from nao_kick_env.env import NaoKickEnv

#: One dense layer: weight ``(out, in)``, bias ``(out,)`` (float32), ONNX activation operator or ``None``.
Layer = tuple[np.ndarray, np.ndarray, str | None]
#: VecNormalize's ``(mean (n_obs,), var (n_obs,), clip_obs, epsilon)``.
Normalization = tuple[np.ndarray, np.ndarray, float, float]

#: Opset and IR version of the written model (onnxruntime >= 1.12 reads them).
OPSET = 17
IR_VERSION = 8
#: ONNX operator of each supported activation module of the actor MLP.
ACTIVATIONS = {"Tanh": "Tanh", "ReLU": "Relu", "Sigmoid": "Sigmoid"}


class ExportError(Exception):
    """A run directory cannot be exported: a file is missing, or its actor has an unsupported layer."""


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def actor_layers(policy: ActorCriticPolicy) -> tuple[list[Layer], int]:
    """The actor of an SB3 ``ActorCriticPolicy`` as dense layers, and the observation entries it skips.

    Args:
        policy: ``model.policy`` (``MlpPolicy`` or :class:`~policies.residual.PrivilegedCriticPolicy`).

    Returns:
        ``(layers, n_hidden)``: per layer ``(weight (out, in), bias (out,), ONNX activation or None)``
        (float32; the last is ``action_net``, without activation), and the number of trailing observation
        entries the actor's features extractor zeroes.

    Raises:
        ExportError: A features extractor, layer, activation or action distribution the graph cannot
            reproduce (only a flat or masked observation, ``Linear`` and :data:`ACTIVATIONS`, a diagonal
            Gaussian without squashing).

    """
    from stable_baselines3.common.distributions import DiagGaussianDistribution
    from stable_baselines3.common.torch_layers import FlattenExtractor
    from torch import nn

    from policies.residual import MaskedFeatures

    if not isinstance(policy.action_dist, DiagGaussianDistribution) or policy.squash_output:
        raise ExportError(f"action distribution {type(policy.action_dist).__name__}: only an unsquashed Gaussian")
    extractor = policy.pi_features_extractor
    if isinstance(extractor, MaskedFeatures):
        mask = extractor.mask.detach().cpu().numpy()
        n_hidden = int(np.sum(mask == 0.0))
        if not np.all(mask[: mask.size - n_hidden] == 1.0):
            raise ExportError("the actor's observation mask is not a trailing block")
    elif isinstance(extractor, FlattenExtractor):
        n_hidden = 0
    else:
        raise ExportError(f"features extractor {type(extractor).__name__}: not supported")
    layers: list[Layer] = []
    for module in policy.mlp_extractor.policy_net:
        if isinstance(module, nn.Linear):
            w, b = module.weight.detach().cpu().numpy(), module.bias.detach().cpu().numpy()
            layers.append((w.astype(np.float32), b.astype(np.float32), None))
        elif type(module).__name__ in ACTIVATIONS and layers and layers[-1][2] is None:
            layers[-1] = (*layers[-1][:2], ACTIVATIONS[type(module).__name__])
        else:
            raise ExportError(f"actor layer {module}: only Linear followed by one of {sorted(ACTIVATIONS)}")
    head = policy.action_net
    layers.append((head.weight.detach().cpu().numpy().astype(np.float32),
                   head.bias.detach().cpu().numpy().astype(np.float32), None))  # fmt: skip
    return layers, n_hidden


def build_graph(
    layers: list[Layer],
    n_obs: int,
    n_hidden: int,
    normalization: Normalization | None,
    residual_bound: float,
    doc: str = "",
) -> ModelProto:
    """The actor's ONNX model.

    Args:
        layers: Dense layers (:func:`actor_layers`); the first reads the ``n_obs`` masked entries (its columns
            of the hidden ones are dropped) or the ``n_obs - n_hidden`` seen ones.
        n_obs: Size of the raw observation the graph takes.
        n_hidden: Trailing observation entries the actor does not read (sliced off).
        normalization: ``(mean (n_obs,), var (n_obs,), clip_obs, epsilon)`` of VecNormalize, or ``None``.
        residual_bound: Correction at action 1 [rad].
        doc: The model's ``doc_string``.

    Returns:
        ``onnx.ModelProto``: input ``observation (batch, n_obs)`` float32; outputs ``action`` and
        ``residual_rad`` ``(batch, n_act)`` float32.

    """
    from onnx import TensorProto, checker, helper, numpy_helper

    n_seen = n_obs - n_hidden
    inits, nodes = [], []

    def const(name: str, value: Any) -> str:
        inits.append(numpy_helper.from_array(np.asarray(value), name))
        return name

    x = INPUT
    if n_hidden:
        args = [x, const("seen_start", [0]), const("seen_end", [n_seen]), const("seen_axis", [1])]
        nodes.append(helper.make_node("Slice", args, ["seen"], name="drop_privileged"))
        x = "seen"
    if normalization is not None:
        mean, var, clip_obs, eps = normalization
        std = np.sqrt(np.asarray(var, dtype=np.float64)[:n_seen] + eps)
        nodes += [
            helper.make_node("Cast", [x], ["obs64"], to=TensorProto.DOUBLE),
            helper.make_node("Sub", ["obs64", const("obs_mean", np.asarray(mean, np.float64)[:n_seen])], ["centred"]),
            helper.make_node("Div", ["centred", const("obs_std", std)], ["scaled"]),
            helper.make_node(
                "Clip",
                ["scaled", const("clip_lo", np.float64(-clip_obs)), const("clip_hi", np.float64(clip_obs))],
                ["clipped"],
            ),
            helper.make_node("Cast", ["clipped"], ["normalized"], to=TensorProto.FLOAT),
        ]
        x = "normalized"
    for i, (w, b, act) in enumerate(layers):
        if i == 0 and w.shape[1] == n_obs:
            w = w[:, :n_seen]  # the masked entries' columns multiply zeros
        y = f"dense{i}"
        nodes.append(helper.make_node("Gemm", [x, const(f"w{i}", w), const(f"b{i}", b)], [y], transB=1))
        if act is not None:
            nodes.append(helper.make_node(act, [y], [f"{y}_{act.lower()}"]))
            y = f"{y}_{act.lower()}"
        x = y
    n_act = layers[-1][0].shape[0]
    nodes += [
        helper.make_node("Clip", [x, const("act_lo", np.float32(-1)), const("act_hi", np.float32(1))], [OUTPUTS[0]]),
        helper.make_node("Mul", [OUTPUTS[0], const("residual_bound", np.float32(residual_bound))], [OUTPUTS[1]]),
    ]
    graph = helper.make_graph(
        nodes, "residual_actor",
        [helper.make_tensor_value_info(INPUT, TensorProto.FLOAT, ["batch", n_obs])],
        [helper.make_tensor_value_info(name, TensorProto.FLOAT, ["batch", n_act]) for name in OUTPUTS],
        initializer=inits,
    )  # fmt: skip
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)], producer_name="nao-kick",
                              doc_string=doc)  # fmt: skip
    model.ir_version = IR_VERSION
    checker.check_model(model)
    return model


def _sidecar(
    run_dir: Path, out: Path, env: NaoKickEnv, env_dict: dict, normalization: Normalization | None, n_hidden: int
) -> dict[str, Any]:
    """The sidecar's contents (:data:`policies.onnx_policy.SIDECAR_KEYS`) for the model written to ``out``."""
    from nao_kick_env.action import mirror_signs, residual_joint_names

    cfg = env.config
    layout = {name: [sl.start, sl.stop] for name, sl in env.observation_structure.items()}
    n = env.action_space.shape[0]
    feet = ("left", "right")
    joints = {f: list(residual_joint_names(f if cfg.kick_leg_only else None)) for f in feet}
    signs = {f: mirror_signs(f if cfg.kick_leg_only else None, n).tolist() for f in feet}
    command = run_dir / "command.txt"
    n_obs = env.observation_space.shape[0]
    norm = None
    if normalization is not None:
        formula = "clip((obs - mean) / sqrt(var + epsilon), -clip_obs, clip_obs), folded into the graph"
        norm = {"formula": formula, "clip_obs": normalization[2], "epsilon": normalization[3]}
    return {
        "format": "nao-kick residual actor 1",
        "onnx": {
            "file": out.name,
            "sha256": _sha256(out),
            "opset": OPSET,
            "input": {INPUT: ["batch", n_obs]},
            "outputs": {name: ["batch", n] for name in OUTPUTS},
        },
        "observation": {
            "size": n_obs,
            "layout": layout,
            "ignored_by_actor": [k for k, (a, _) in layout.items() if a >= n_obs - n_hidden] if n_hidden else [],
        },
        "normalization": norm,
        "action": {
            "size": n,
            "low": -1.0,
            "high": 1.0,
            "residual_bound_rad": cfg.residual_bound,
            "kick_leg_only": cfg.kick_leg_only,
            "joints": joints,
            "mirror_signs": signs,
            "servo_correction": "residual_bound_rad * mirror_signs[kick_foot] * smoothed action, added to the "
            "baseline targets of joints[kick_foot] (residual_rad is the output before the signs)",
        },
        "timing": {
            "control_dt_s": cfg.runner.controller.dt,
            "residual_from_lift_off": cfg.residual_from_lift_off,
            "residual_stop_after_impact_s": cfg.residual_stop_after_impact_s,
            "action_smoothing": cfg.action_smoothing,
            "smoothing": "applied = s * previous + (1 - s) * action; outside the window the action is 0",
        },
        "env": env_dict,
        "run": {
            "dir": str(run_dir),
            "command": command.read_text().strip() if command.exists() else None,
            "config_sha256": _sha256(run_dir / "config.json"),
            "model_sha256": _sha256(run_dir / "model.zip"),
        },
    }


def export_run(run_dir: Path | str, out: Path | str) -> tuple[Path, Path]:
    """Export a run directory's actor to ``out`` (ONNX) and its sidecar ``out + ".json"``.

    Args:
        run_dir: Training run directory (``model.zip``, ``config.json``; ``vecnormalize.pkl`` if it
            normalised observations).
        out: Path of the ONNX file to write (parent directories are created).

    Returns:
        ``(onnx path, sidecar path)``.

    Raises:
        ExportError: ``model.zip`` or ``config.json`` missing, the model's observation size not the one its
            environment config builds, or an actor the graph cannot reproduce (:func:`actor_layers`).

    """
    from nao_kick_env.config import EnvConfig
    from nao_kick_env.env import NaoKickEnv
    from policies.residual import load_policy, load_run_config

    run_dir, out = Path(run_dir), Path(out)
    for name in ("model.zip", "config.json"):
        if not (run_dir / name).is_file():
            raise ExportError(f"{run_dir}: no {name} (not a run directory of train.residual_ppo)")
    env_dict = load_run_config(run_dir).get("env")
    if env_dict is None:
        raise ExportError(f"{run_dir / 'config.json'}: no 'env' section")
    policy = load_policy(run_dir)
    env = NaoKickEnv(EnvConfig.from_dict(env_dict))
    n_obs = env.observation_space.shape[0]
    if policy.model.observation_space.shape != (n_obs,):
        raise ExportError(f"model observation {policy.model.observation_space.shape} != env's ({n_obs},)")
    layers, n_hidden = actor_layers(policy.model.policy)
    normalization = None
    if policy.obs_mean is not None:
        normalization = (policy.obs_mean, policy.obs_var, policy.clip_obs, policy.epsilon)
    doc = f"residual actor of {run_dir}; see {sidecar_path(out).name}"
    model = build_graph(layers, n_obs, n_hidden, normalization, env.config.residual_bound, doc)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(model.SerializeToString())
    meta = _sidecar(run_dir, out, env, env_dict, normalization, n_hidden)
    env.close()
    side = sidecar_path(out)
    side.write_text(json.dumps(meta, indent=2) + "\n")
    return out, side


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", type=Path, required=True, help="training run directory (model.zip, config.json)")
    ap.add_argument("--out", type=Path, required=True, help="ONNX file to write (sidecar: OUT.json)")
    args = ap.parse_args(argv)
    if args.out.suffix != ".onnx":
        ap.error(f"--out {args.out}: must end in .onnx")
    try:
        onnx_path, side = export_run(args.run, args.out)
    except ExportError as exc:
        ap.error(str(exc))
    print(f"wrote {onnx_path} and {side}", file=sys.stdout)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
