"""The NAO kick in MuJoCo; importing it registers the Gymnasium environments.

``NaoKick-v0``: the nominal model; ``NaoKickRandomized-v0``: a model mismatch drawn per episode.

The names below are loaded on first use (``import nao_kick_env`` does not load MuJoCo).

Exports:
    KickSimulation, run_kick: the model-based kick ticked at 10 ms in MuJoCo, and a whole kick in one call.
    RunnerConfig, EnvConfig, TaskConfig, RandomizationConfig, PushConfig: the configuration tree.
    NaoKickEnv: the Gymnasium environment of the residual kick.
    StateMap, load_scene: MuJoCo ``qpos``/``qvel`` to Pinocchio ``q``/``v``, and the scene.
    FrameRecorder: offscreen frames written as MP4, GIF or PNG.

"""

from __future__ import annotations

from typing import TYPE_CHECKING

from gymnasium.envs.registration import register, registry

from nao_kick.lazy import lazy_exports

if TYPE_CHECKING:
    from nao_kick_env.config import EnvConfig, PushConfig, RandomizationConfig, RunnerConfig, TaskConfig
    from nao_kick_env.env import NaoKickEnv
    from nao_kick_env.render import FrameRecorder
    from nao_kick_env.runner import KickSimulation, run_kick
    from nao_kick_env.sim import StateMap, load_scene

for _id, _kwargs in (("NaoKick-v0", {}), ("NaoKickRandomized-v0", {"randomize": True})):
    if _id not in registry:
        register(id=_id, entry_point="nao_kick_env.env:NaoKickEnv", kwargs=_kwargs)

#: Exported name -> the module that defines it (imported on first access).
_EXPORTS = {
    "KickSimulation": "nao_kick_env.runner",
    "run_kick": "nao_kick_env.runner",
    "RunnerConfig": "nao_kick_env.config",
    "EnvConfig": "nao_kick_env.config",
    "TaskConfig": "nao_kick_env.config",
    "RandomizationConfig": "nao_kick_env.config",
    "PushConfig": "nao_kick_env.config",
    "NaoKickEnv": "nao_kick_env.env",
    "StateMap": "nao_kick_env.sim",
    "load_scene": "nao_kick_env.sim",
    "FrameRecorder": "nao_kick_env.render",
}

__all__ = [
    "EnvConfig",
    "FrameRecorder",
    "KickSimulation",
    "NaoKickEnv",
    "PushConfig",
    "RandomizationConfig",
    "RunnerConfig",
    "StateMap",
    "TaskConfig",
    "load_scene",
    "run_kick",
]


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
