"""The fastest forward kick the model-based kick makes without falling: a sweep over the requested ball speed.

Usage::

    python -m studies.max_forward_kick

Kicks the ball in front of the right foot straight forward at 0.5, 0.6, ... 2.0 m/s (nominal model, one kick
each) and prints per speed the fall, the ball's speed and its direction error, until the robot falls, the QP
fails or the planner refuses the request; then the largest speed kicked without a fall or QP failure.
"""

from __future__ import annotations

import argparse

import numpy as np

from nao_kick.planner import KickRequest, PlannerError
from nao_kick_env.runner import KickSimulation, run_kick


def max_speed_sweep() -> float:
    """Largest forward impact speed (0.1 m/s steps) kicked without a fall."""
    best = 0.0
    sim = KickSimulation()
    for speed in np.arange(0.5, 2.01, 0.1):
        try:
            res, _ = run_kick(KickRequest(ball=(0.2, -0.055, 0.05), velocity=(float(speed), 0, 0)), sim=sim)
        except PlannerError as exc:
            print(f"  {speed:.1f} m/s: planner refuses ({exc.__class__.__name__})")
            break
        ok = not res["fell"] and res["qp_failures"] == 0
        print(
            f"  {speed:.1f} m/s: fell={res['fell']} ball {res['ball_speed_mps']:.2f} m/s "
            f"dir err {res['direction_error_deg']:.1f} deg"
        )
        if not ok:
            break
        best = float(speed)
    return best


def main() -> None:
    """Print the sweep."""
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    print("forward-kick speed sweep (ball in front of the right foot):")
    print(f"max impact speed without falling: {max_speed_sweep():.1f} m/s")


if __name__ == "__main__":
    main()
