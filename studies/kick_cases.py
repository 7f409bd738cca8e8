"""The measured outcome of the thesis's six cases and of the fast and angled ball kicks (``eval.cases``).

Usage::

    python -m studies.kick_cases

Kicks every case once with the model-based kick (nominal model) and prints per case: fall, foot tracking
error (max and rmse) [mm], support foot slip [mm], the smallest CoP margin [mm], and for the ball kicks the
ball's speed [m/s] and direction error [deg].
"""

from __future__ import annotations

from eval.cases import BALL_CASES, THESIS_CASES
from nao_kick.planner import KickRequest
from nao_kick_env.runner import KickSimulation, run_kick


def main() -> None:
    """Print the table."""
    sim = KickSimulation()
    print(
        "| case | fell | foot tracking max [mm] | rmse [mm] | support slip [mm] | min CoP margin [mm] | "
        "ball speed [m/s] | direction error [deg] |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    rows = [(f"{f} foot_target {t} v {v}", KickRequest(foot_target=t, velocity=v, foot=f)) for f, t, v in THESIS_CASES]
    rows += [(f"{f} ball {b} v {tuple(round(x, 3) for x in v)}", KickRequest(ball=b, velocity=v, foot=f))
             for f, b, v in BALL_CASES]  # fmt: skip
    for name, req in rows:
        r, _ = run_kick(req, sim=sim)
        ball = f"{r['ball_speed_mps']:.2f}" if r["ball_touched"] else "-"
        err = f"{r['direction_error_deg']:.1f}" if r["direction_error_deg"] is not None and r["ball_touched"] else "-"
        track = f"{r['foot_tracking_max_m'] * 1e3:.2f} | {r['foot_tracking_rmse_m'] * 1e3:.2f}"
        print(
            f"| {name} | {r['fell']} | {track} | "
            f"{r['support_slip_m'] * 1e3:.2f} | {r['min_cop_margin_m'] * 1e3:.1f} | {ball} | {err} |"
        )


if __name__ == "__main__":
    main()
