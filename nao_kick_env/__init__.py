"""MuJoCo side of the NAO kick; importing it registers the Gymnasium environments.

``NaoKick-v0``: the nominal model; ``NaoKickRandomized-v0``: a model mismatch drawn per episode.
"""

from gymnasium.envs.registration import register, registry

for _id, _kwargs in (("NaoKick-v0", {}), ("NaoKickRandomized-v0", {"randomize": True})):
    if _id not in registry:
        register(id=_id, entry_point="nao_kick_env.env:NaoKickEnv", kwargs=_kwargs)
