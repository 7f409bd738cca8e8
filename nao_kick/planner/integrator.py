"""The discretised double integrator of the kick foot (thesis eq. 3.1-3.6).

Per axis::

    x[k+1] = x[k] + v[k] dt + 0.5 a[k] dt^2,    v[k+1] = v[k] + a[k] dt

:func:`integrate` steps it exactly; :func:`integrator_maps` is its condensed form, every sample as a
linear function of the accelerations (the QP's decision variables).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=512)
def integrator_maps(n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Return ``Mx, Mv`` of shape ``(n+1, n)``: position/velocity at sample k from the accelerations."""
    k = np.arange(n + 1)[:, None]
    j = np.arange(n)[None, :]
    mask = j < k
    mx = np.where(mask, dt * dt * (k - j - 0.5), 0.0)
    mv = np.where(mask, dt, 0.0)
    mx.setflags(write=False)
    mv.setflags(write=False)
    return mx, mv


def integrate(x0: np.ndarray, v0: np.ndarray, acc: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Integrate the discretised double integrator exactly.

    Args:
        x0: Start position, (3,).
        v0: Start velocity, (3,).
        acc: Accelerations, (n, 3).
        dt: Step [s].

    Returns:
        ``(pos, vel)`` of shape ``(n+1, 3)``.

    """
    n = acc.shape[0]
    vel = np.empty((n + 1, 3))
    pos = np.empty((n + 1, 3))
    vel[0], pos[0] = v0, x0
    np.cumsum(acc * dt, axis=0, out=vel[1:])
    vel[1:] += v0
    np.cumsum(vel[:-1] * dt + 0.5 * dt * dt * acc, axis=0, out=pos[1:])
    pos[1:] += x0
    return pos, vel
