"""The deployed residual actor as an ONNX file: its sidecar and a callable that runs it with onnxruntime.

``python -m policies.export`` writes ``policy.onnx`` and, beside it, ``policy.onnx.json`` (the sidecar:
observation layout, residual joints, bounds, timing, environment config and the run it came from). This
module needs only numpy and onnxruntime (no torch, no stable-baselines3): it is what a robot-side loop or
the benchmark loads.

The graph (see :mod:`policies.export`):

- input ``observation``: ``(batch, n_obs)`` float32, the raw observation in the layout of
  ``NaoKickEnv.observation_structure`` (sidecar ``observation.layout``); the actor does not read the
  blocks in ``observation.ignored_by_actor`` (any value there gives the same action);
- output ``action``: ``(batch, n_act)`` float32 in ``[-1, 1]``, the deterministic (mean) action clipped,
  exactly what ``NaoKickEnv.step`` takes;
- output ``residual_rad``: ``(batch, n_act)`` float32, ``action * residual_bound`` [rad], the correction of
  each residual joint before the environment's per-foot mirror signs, its smoothing and its timing window.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

#: Input and output names of the exported graph.
INPUT = "observation"
OUTPUTS = ("action", "residual_rad")
#: Top-level keys every sidecar has.
SIDECAR_KEYS = ("format", "onnx", "observation", "normalization", "action", "timing", "env", "run")


def sidecar_path(onnx_path: Path | str) -> Path:
    """The sidecar of an ONNX policy: the same path with ``.json`` appended (``policy.onnx.json``)."""
    return Path(f"{onnx_path}.json")


def is_onnx_policy(path: Path | str | None) -> bool:
    """Whether ``path`` names an ONNX policy file (``*.onnx``) rather than a run directory."""
    return path is not None and str(path).endswith(".onnx")


def missing_policy(path: Path | str) -> str | None:
    """What is missing for ``path`` to be a policy, or ``None`` when nothing is.

    A run directory needs ``model.zip``; an ``.onnx`` file needs its sidecar beside it.
    """
    if is_onnx_policy(path):
        if not (Path(path).is_file() and sidecar_path(path).is_file()):
            return f"no such ONNX file or no sidecar {sidecar_path(path)}"
        return None
    return None if (Path(path) / "model.zip").exists() else "no model.zip there"


def read_sidecar(onnx_path: Path | str) -> dict[str, Any]:
    """The sidecar of an ONNX policy.

    Raises:
        FileNotFoundError: If the sidecar is missing.
        ValueError: If it lacks one of :data:`SIDECAR_KEYS`.

    """
    path = sidecar_path(onnx_path)
    if not path.exists():
        raise FileNotFoundError(f"no sidecar {path} beside the ONNX policy {onnx_path}")
    meta = json.loads(path.read_text())
    missing = [k for k in SIDECAR_KEYS if k not in meta]
    if missing:
        raise ValueError(f"{path}: sidecar lacks {missing}")
    return meta


class OnnxPolicy:
    """An exported residual actor as a deterministic callable, the interface of ``ResidualPolicy``.

    Args:
        path: The ``.onnx`` file (its sidecar beside it).
        threads: onnxruntime intra- and inter-op threads (1: one core, as on the robot's control loop).

    Attributes:
        sidecar: The sidecar's contents.
        n_obs: Observation size.
        n_actions: Action size.

    Raises:
        FileNotFoundError: If the file or its sidecar is missing.

    """

    def __init__(self, path: Path | str, threads: int = 1) -> None:
        import onnxruntime as ort

        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"no ONNX policy at {path}")
        self.path = path
        self.sidecar = read_sidecar(path)
        options = ort.SessionOptions()
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = threads
        self.runtime = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
        self.n_obs = int(self.sidecar["observation"]["size"])
        self.n_actions = int(self.sidecar["action"]["size"])

    def outputs(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        """Both outputs for one observation or a batch.

        Args:
            obs: Raw observation ``(n_obs,)`` or ``(batch, n_obs)``.

        Returns:
            ``{"action": ..., "residual_rad": ...}``, each ``(n_act,)`` or ``(batch, n_act)`` float32
            (action normalised in ``[-1, 1]``; residual in rad, before mirroring).

        Raises:
            ValueError: If the observation has the wrong size.

        """
        x = np.asarray(obs, dtype=np.float32)
        single = x.ndim == 1
        x = x.reshape(1, -1) if single else x
        if x.ndim != 2 or x.shape[1] != self.n_obs:
            raise ValueError(f"obs: expected shape ({self.n_obs},) or (batch, {self.n_obs}), got {np.shape(obs)}")
        out = self.runtime.run(list(OUTPUTS), {INPUT: x})
        return {name: (y[0] if single else y) for name, y in zip(OUTPUTS, out, strict=True)}

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic action ``(n_act,)`` in ``[-1, 1]`` of a raw observation ``(n_obs,)``."""
        x = np.asarray(obs, dtype=np.float32).reshape(1, self.n_obs)
        return self.runtime.run([OUTPUTS[0]], {INPUT: x})[0][0]
