"""The model-based kick as one piece a robot's motion cycle can call (numpy, pinocchio, qpsolvers only)."""

from nao_kick.kick.engine import KickEngine
from nao_kick.kick.frame import KickFrame
from nao_kick.kick.references import plan_reference, standing_reference, support_at, unload_ramp

__all__ = ["KickEngine", "KickFrame", "plan_reference", "standing_reference", "support_at", "unload_ramp"]
