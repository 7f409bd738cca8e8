"""The kicking foot's orientation target where its ankle's roll range cannot keep it flat.

The plan keeps the kicking foot flat. When the weight shifts onto the support foot the pelvis moves over it, and
the kicking leg's shank rolls outward by about as much as the kicking ankle's roll range allows (NAO V5: 0.398
rad outward): a foot that then swings out from under its hip can stay flat only by rolling the ankle past its
stop. Asked for the flat foot all the same, the QP trades the foot's position against its orientation through
the hip roll, and the foot falls behind its path (docs/results.md, *Speed error: the kicks without a strike
window*). The target here is the flat foot where the ankle can make it, else the foot rolled with the shank by
what the ankle cannot take, so that the orientation task no longer pulls against the position task. A kick's
swing asks for it (``TickReference.roll_at_ankle_stop``); a step's foot keeps the flat target, to land flat.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin


def ankle_stop_target(target: np.ndarray, actual: np.ndarray, ankle: float, lower: float, upper: float) -> np.ndarray:
    """The foot orientation target ``(3, 3)`` (world) that the ankle's roll range ``[lower, upper]`` allows.

    The foot's roll about the target's x axis (its length) is split into the shank's and the ankle's:
    ``foot = shank + ankle``. The returned target is ``target`` rolled about its own x axis by
    ``shank + clip(-shank, lower, upper)``: ``target`` itself (the same object) where the ankle can hold the
    foot at it, else the nearest roll the ankle's range leaves.

    Args:
        target: The plan's foot orientation ``(3, 3)`` (world axes).
        actual: The foot's measured orientation ``(3, 3)``.
        ankle: The ankle roll joint's angle [rad].
        lower: Lowest ankle roll the target may ask [rad].
        upper: Highest [rad].

    """
    roll = -float(pin.log3(target @ actual.T) @ target[:, 0])  # the foot's roll past the target [rad]
    shank = roll - ankle
    if lower <= -shank <= upper:
        return target
    want = shank + min(max(-shank, lower), upper)
    c, s = math.cos(want), math.sin(want)
    return target @ np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
