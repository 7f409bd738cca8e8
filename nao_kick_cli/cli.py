"""``nao-kick`` command line interface.

Only lightweight modules are imported at module level; each subcommand imports what it needs inside
its handler.  To add a subcommand: write ``_add_<name>_parser(subparsers)`` that registers the parser
and ``_cmd_<name>(args) -> int``, then add both to ``_PARSERS`` / ``_COMMANDS`` below.
"""

from __future__ import annotations

import argparse
import json
import sys

from nao_kick_cli import to_point, viewer

EXIT_OK = 0
EXIT_INVALID = 2
EXIT_INFEASIBLE = 3

_PLAN_EPILOG = f"""\
Kick frame: origin on the floor midway between the two sole points at the start of the kick,
x forward, y left, z up.  Units: m, m/s.

--ball X Y Z: ball centre; the planner chooses the strike point on the toe and the sole target.
--foot-target DX DY DZ (thesis form): displacement of the kicking sole point at impact relative to
  the point straight above its start at the lift clearance height (min_clearance = 0.005 m), i.e.
  impact = start_sole + (0, 0, 0.005) + (DX, DY, DZ); z = 0 therefore skims the floor at 5 mm.
--velocity VX VY VZ: kick velocity (direction = kick direction, norm = speed); with --ball the ball's
  velocity as it leaves the foot (the foot strikes at velocity / the impact gain), with --foot-target the
  foot's velocity at impact.
--step (the default; --no-step: from the stance only): where the stance cannot make a --ball kick, the
support foot steps first to where it can (the shortest such step; the JSON's "step", null without one), and
the kick starts from the stance it leaves.
{to_point.TO_HELP}
Exit status: 0 feasible, 3 infeasible (with --json a JSON object with feasible=false and reason
is still printed), 2 invalid arguments.
"""


def _vec3(text: str) -> float:
    try:
        v = float(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from exc
    if v != v or v in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return v


def _add_request_args(p: argparse.ArgumentParser, to: bool = False) -> None:
    """The kick request's arguments, shared by ``plan``, ``kick`` (``to``: ``--to`` as well) and ``view``."""
    tgt = p.add_mutually_exclusive_group(required=True)
    tgt.add_argument("--ball", nargs=3, type=_vec3, metavar=("X", "Y", "Z"), help="ball centre [m]")
    tgt.add_argument(
        "--foot-target",
        nargs=3,
        type=_vec3,
        metavar=("DX", "DY", "DZ"),
        help="thesis form: sole displacement at impact [m] (see below)",
    )
    if to:
        to_point.add_velocity_args(p, _vec3)
    else:
        p.add_argument("--velocity", nargs=3, type=_vec3, metavar=("VX", "VY", "VZ"), required=True,
                       help=to_point.VELOCITY_HELP)  # fmt: skip
    p.add_argument("--foot", choices=("left", "right", "auto"), default="auto", help="kicking foot")
    p.add_argument("--step", action=argparse.BooleanOptionalAction, default=True,
                   help="where the stance cannot make a --ball kick, step first (default: on)")  # fmt: skip


def _add_plan_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "plan",
        help="plan a minimum-time kick-foot trajectory",
        description="Plan the kicking foot's trajectory (CoM shift, lift-off, swing, impact, return, "
        "touch-down) at dt = 10 ms.",
        epilog=_PLAN_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _add_request_args(p, to=True)
    p.add_argument("--solver", choices=("daqp", "proxqp", "osqp"), default=None, help="QP backend")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="FILE", default=None, help="save position/velocity plots (PNG)")


def _cmd_plan(args: argparse.Namespace) -> int:
    from nao_kick.planner import (
        InfeasibleRequest,
        InvalidRequest,
        KickRequest,
        PlannerConfig,
        PlannerError,
        StepConfig,
        StepKick,
        plan_step_kick,
    )

    try:
        cfg = PlannerConfig(solver=args.solver or PlannerConfig.solver, step=StepConfig(enabled=args.step))
        req = KickRequest(
            ball=args.ball, foot_target=args.foot_target, velocity=to_point.velocity(args), foot=args.foot
        )
        found = plan_step_kick(req, cfg)
    except InvalidRequest as exc:
        if args.json:
            print(json.dumps({"feasible": False, "reason": str(exc), "error": "invalid"}))
        print(f"nao-kick plan: invalid request: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except InfeasibleRequest as exc:
        if args.json:
            print(json.dumps({"feasible": False, "reason": str(exc), "limit": exc.limit}))
        else:
            print(f"infeasible: {exc}")
        return EXIT_INFEASIBLE
    except PlannerError as exc:  # e.g. ConstraintViolation: no valid trajectory, never printed as one
        if args.json:
            print(json.dumps({"feasible": False, "reason": str(exc), "limit": "verification"}))
        else:
            print(f"infeasible: {exc}")
        return EXIT_INFEASIBLE
    plan, step = (found.kick, found) if isinstance(found, StepKick) else (found, None)
    if args.plot:
        from nao_kick_cli.plan_plot import plot_plan

        plot_plan(plan, args.plot)
    extra = {} if args.to is None else to_point.plan_fields(args.ball, args.to, plan.kick_velocity)
    if args.json:
        print(json.dumps({**plan.to_json_dict(), "step": None if step is None else step.to_json_dict(), **extra}))
    else:
        if step is not None and step.walk:
            took = step.step.duration_s + sum(s.duration_s for s in step.walk)
            feet = ", ".join(s.swing_foot for s in (step.step, *step.walk))
            print(f"first a walk-up of {step.steps} steps ({feet}) by {step.offset.round(3).tolist()} m "
                  f"(forward, outward of the support foot), {took:.2f} s; "
                  f"the stance alone: {step.direct_refusal}")  # fmt: skip
        elif step is not None:
            print(f"first a step of the {step.step.swing_foot} foot by {step.offset.round(3).tolist()} m (forward, "
                  f"outward), {step.step.duration_s:.2f} s; the stance alone: {step.direct_refusal}")  # fmt: skip
        if extra:
            print(f"target {extra['target_point']} m: predicted rest {extra['predicted_rest_point']} m")
        print(
            f"kick foot: {plan.kick_foot} ({plan.foot_choice}), surface: {plan.surface}  impact after lift-off: "
            f"{plan.impact_time_s:.2f} s  return: {plan.return_time_s:.2f} s  duration: {plan.duration_s:.2f} s"
        )
        print(
            f"impact position: {[round(float(v), 4) for v in plan.impact_position]} m  "
            f"velocity: {[round(float(v), 4) for v in plan.impact_velocity]} m/s"
        )
        print(
            f"min floor clearance {plan.min_floor_clearance_m:.4f} m, min gap to the support foot "
            f"{plan.min_foot_gap_m:.4f} m, max reach {plan.max_reach_m:.4f} m, max |a| "
            f"{plan.max_acceleration_mps2:.2f} m/s^2, solve {plan.solve_time_ms:.2f} ms ({plan.solver})"
        )
    return EXIT_OK


EXIT_FELL = 1

_KICK_EPILOG = _PLAN_EPILOG.replace(
    "Exit status: 0 feasible, 3 infeasible (with --json a JSON object with feasible=false and reason\n"
    "is still printed), 2 invalid arguments.",
    "Simulates the kick in MuJoCo: stand, shift the weight, kick, return, stand (planner + balanced\n"
    "whole-body QP at 10 ms). Every figure is measured in MuJoCo. The nominal simulation is\n"
    "deterministic; --seed is recorded in the output.\n\n"
    "--policy RUN_DIR adds a trained residual policy to the engine's targets (the Gymnasium environment,\n"
    "nominal model, the run's own env config). --export-motion FILE writes the servo targets sent at each\n"
    "10 ms tick from the standing stance on, a step of the support foot first where the kick needs one\n"
    "(23 motors, NAOqi names, rad, s): .json in the arguments of ALMotion.angleInterpolation (with\n"
    "step_ticks, the step's number of ticks), .csv one row per tick.\n\n"
    "Exit status: 0 kicked without falling, 1 fell, 3 infeasible request, 2 invalid arguments.",
)


def _add_kick_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "kick",
        help="simulate the model-based kick in MuJoCo",
        description="Plan and execute a balanced kick of the NAO V5 in MuJoCo and report what happened.",
        epilog=_KICK_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _add_request_args(p, to=True)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument(
        "--plot",
        metavar="FILE",
        default=None,
        help="PNG: planned vs achieved foot trajectory and the CoP inside the sole",
    )
    p.add_argument("--plot-joints", metavar="FILE", default=None,
                   help="PNG: each kicking-leg joint's velocity and torque against its motor's limits")  # fmt: skip
    p.add_argument("--video", metavar="FILE", default=None, help="rendered video (.mp4 or .gif, headless)")
    p.add_argument("--seed", type=int, default=0, help="recorded in the output (the simulation is deterministic)")
    p.add_argument(
        "--policy",
        metavar="RUN_DIR",
        default=None,
        help="add a trained residual policy (run directory, or an exported .onnx file)",
    )
    p.add_argument(
        "--export-motion",
        metavar="FILE",
        default=None,
        help="write the servo targets per tick: .json (ALMotion.angleInterpolation arguments) or .csv",
    )


def _plot_kick(sim, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from nao_kick.constants import SOLE_OUTLINE

    t = np.array([e[0] for e in sim.metrics.foot_trace])
    got = np.array([e[1] for e in sim.metrics.foot_trace])
    want = np.array([e[2] for e in sim.metrics.foot_trace])
    fig = plt.figure(figsize=(12, 7))
    for i, name in enumerate("xyz"):
        ax = fig.add_subplot(3, 2, 2 * i + 1)
        ax.plot(t, want[:, i], label="planned")
        ax.plot(t, got[:, i], "--", label="achieved (MuJoCo)")
        ax.set_ylabel(f"{name} [m]")
        ax.axvline(sim.plan.t[sim.plan.impact_index], color="r", lw=0.8, ls=":")
        ax.grid(True, lw=0.3)
        if i == 0:
            ax.set_title(f"kick sole point ({sim.plan.kick_foot} foot), kick frame")
            ax.legend(fontsize=8)
    ax.set_xlabel("t [s]")
    ax = fig.add_subplot(1, 2, 2)
    side = sim.plan.support_foot
    (x0, x1), (y0, y1) = SOLE_OUTLINE[side]
    sole = sim.to_kick(sim.sole_position(side))
    ax.plot(
        sole[0] + np.array([x0, x1, x1, x0, x0]),
        sole[1] + np.array([y0, y0, y1, y1, y0]),
        "k-",
        label=f"{side} sole outline",
    )
    for support, style in (("double", "b."), (side, "r.")):
        pts = np.array([sim.to_kick(np.array([e[2], e[3], 0.0]))[:2] for e in sim.metrics.cop_trace if e[1] == support])
        if len(pts):
            label = "CoP, double support" if support == "double" else "CoP, single support"
            ax.plot(pts[:, 0], pts[:, 1], style, ms=3, label=label)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("centre of pressure from MuJoCo contact forces")
    ax.legend(fontsize=8)
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _residual_kick(request, run_dir: str, seed: int, video: str | None, step: bool):
    """The kick with the residual policy of ``run_dir`` on top: ``(result, sim)`` as ``run_kick``'s."""
    from eval.episodes import env_config  # (imports torch before any MuJoCo GL context)
    from nao_kick.planner import PlannerError
    from nao_kick_env.env import NaoKickEnv
    from policies.residual import load_policy

    policy = load_policy(run_dir)
    env = NaoKickEnv(env_config("nominal", run_dir, steps=step))
    sim = env.sim
    if video is not None:
        from nao_kick_env.render import FrameRecorder

        sim.recorder = FrameRecorder(sim.model)  # before the reset: a step before the kick is filmed too
    try:
        obs, _ = env.reset(seed=seed, options={"request": request})
    except ValueError as exc:  # an infeasible given request comes wrapped
        if isinstance(exc.__cause__, PlannerError) and not isinstance(exc, PlannerError):
            raise exc.__cause__ from None
        raise
    done, info = False, {}
    while not done:
        obs, _, terminated, truncated, info = env.step(policy(obs))
        done = terminated or truncated
    if sim.recorder is not None:
        sim.recorder.save(video)
        sim.recorder.close()
        sim.recorder = None
    env.close()
    return info["metrics"], sim


def _cmd_kick(args: argparse.Namespace) -> int:
    from nao_kick.planner import InfeasibleRequest, InvalidRequest, KickRequest, PlannerError

    if args.video is not None and not args.video.lower().endswith((".gif", ".mp4")):
        print(f"nao-kick kick: --video {args.video}: must name a .gif or .mp4 file", file=sys.stderr)
        return EXIT_INVALID
    from nao_kick_env import motion
    from nao_kick_env.runner import run_kick

    if args.export_motion is not None:
        try:
            motion.check_suffix(args.export_motion)
        except ValueError as exc:
            print(f"nao-kick kick: --export-motion: {exc}", file=sys.stderr)
            return EXIT_INVALID
    if args.policy is not None:
        from policies.onnx_policy import missing_policy

        if problem := missing_policy(args.policy):
            print(f"nao-kick kick: --policy {args.policy}: {problem}", file=sys.stderr)
            return EXIT_INVALID
    try:
        req = KickRequest(
            ball=args.ball, foot_target=args.foot_target, velocity=to_point.velocity(args), foot=args.foot
        )
        if args.policy is None:
            result, sim = run_kick(req, viewer.runner_config(args.step), video=args.video)
        else:
            result, sim = _residual_kick(req, args.policy, args.seed, args.video, args.step)
    except InvalidRequest as exc:
        if args.json:
            print(json.dumps({"feasible": False, "reason": str(exc), "error": "invalid"}))
        print(f"nao-kick kick: invalid request: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except (InfeasibleRequest, PlannerError) as exc:
        if args.json:
            print(json.dumps({"feasible": False, "reason": str(exc), "limit": getattr(exc, "limit", None)}))
        else:
            print(f"infeasible: {exc}")
        return EXIT_INFEASIBLE
    result = {"feasible": True, "reason": None, "seed": args.seed, **result}
    if args.policy is not None:
        result["policy"] = args.policy
    if args.export_motion is not None:
        source = "model_based" if args.policy is None else f"residual:{args.policy}"
        motion.write_motion(motion.KickMotion.from_simulation(sim, req, source), args.export_motion)
    if args.plot:
        _plot_kick(sim, args.plot)
    if args.plot_joints:
        from nao_kick_env.joint_plot import plot_joints

        plot_joints(sim, args.plot_joints)
    if args.to is not None:  # last: the ball rolls on to rest
        result.update(to_point.kick_fields(sim, args.ball, args.to, req.velocity, result))
    if args.json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key}: {value}")
    return EXIT_FELL if result["fell"] else EXIT_OK


# ---------------------------------------------------------------------------------------------
# Subcommand registry.
# ---------------------------------------------------------------------------------------------
_PARSERS = [_add_plan_parser, _add_kick_parser, lambda sub: viewer.add_parser(sub, _add_request_args)]
_COMMANDS = {"plan": _cmd_plan, "kick": _cmd_kick, "view": viewer.run}


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level ``nao-kick`` argument parser."""
    parser = argparse.ArgumentParser(prog="nao-kick", description="NAO V5 parametrised kick tools")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add in _PARSERS:
        add(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the CLI.

    Args:
        argv: Arguments without the program name (default ``sys.argv[1:]``).

    Returns:
        Exit status: 0 ok/feasible, 2 invalid arguments, 3 infeasible.

    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse error (2) or --help (0)
        return int(exc.code) if isinstance(exc.code, int) else EXIT_INVALID
    return _COMMANDS[args.command](args)


if __name__ == "__main__":
    raise SystemExit(main())
