"""Benchmark: the residual kick against the pure model-based kick on the same held-out targets.

Usage::

    python -m eval.benchmark --episodes N --seed S --out DIR [--policy RUN_DIR] [--workers 2] [--video FILE]

Both controllers kick the same episodes: episode ``i`` of a condition is ``env.reset(seed=base + i)``
with ``base = 1_000_000 + 10_000 * S``, so the kick target, the ball and (``randomized``) the model
mismatch and the sensor-noise stream are the same for both. Training never resets with these seeds
(its environments are seeded with small integers once and then run on), so the targets are held out.

Writes ``DIR/results.json`` (``{condition: {controller: {metric: value}}}``, a value a number or
``{"mean": x, "ci95": [lo, hi]}``), ``DIR/paired.json`` (paired differences residual - model-based),
``DIR/episodes.json`` (every episode's figures) and ``DIR/report.md`` with the table and plots.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import torch  # noqa: F401
import torch._dynamo  # noqa: F401  (imports triton before any MuJoCo GL context: it crashes after one)

CONDITIONS = ("nominal", "randomized")
CONTROLLERS = ("model_based", "residual")
DIRECTION_TOL_DEG = 10.0
SPEED_TOL = 0.20
BOOTSTRAP = 2000


def episode_seed(seed: int, i: int) -> int:
    """Reset seed of held-out episode ``i`` of benchmark seed ``seed``."""
    return 1_000_000 + 10_000 * seed + i


# ---------------------------------------------------------------------------------------------- running
def env_config(condition: str, policy_dir: str | None):
    """The environment configuration of a benchmark condition.

    The policy run's own env config (its residual bound, corrected joints, rewards: a run directory alone
    evaluates it) with the model set by the condition (nominal, or a mismatch in every episode); the
    defaults without a policy.
    """
    from dataclasses import replace

    from nao_kick_env.config import EnvConfig, RandomizationConfig

    base = EnvConfig()
    if policy_dir is not None and (Path(policy_dir) / "config.json").exists():
        from policies.residual import load_run_config

        env_dict = load_run_config(policy_dir).get("env")
        if env_dict is not None:
            base = EnvConfig.from_dict(env_dict)
    # The condition decides the model: every randomized episode gets the default mismatch, whatever the run
    # trained on (its fraction of mismatched episodes, its own ranges).
    return replace(base, randomize=condition == "randomized", randomize_probability=1.0,
                   randomization=RandomizationConfig())  # fmt: skip


def _make_env(condition: str, policy_dir: str | None = None):
    from nao_kick_env.env import NaoKickEnv

    return NaoKickEnv(env_config(condition, policy_dir))


def _policy(controller: str, policy_dir: str | None, n_actions: int):
    from policies.residual import ZeroPolicy, load_policy

    if controller == "model_based":
        return ZeroPolicy(n_actions)
    if policy_dir is None:
        raise ValueError("the residual controller needs --policy")
    return load_policy(policy_dir)


def run_episode(env, policy, seed: int) -> dict:
    """Run one episode; return its figures (and the foot trace for plots)."""
    obs, info = env.reset(seed=seed)
    done = False
    ret = 0.0
    residual = []
    while not done:
        action = policy(obs)
        residual.append(float(np.mean(np.square(action))))
        obs, reward, terminated, truncated, info = env.step(action)
        ret += float(reward)
        done = terminated or truncated
    m = info.get("metrics", {})
    sim = env.unwrapped.sim
    req_speed = m.get("requested_speed_mps") or float("nan")
    speed_err = abs(m["ball_speed_mps"] - req_speed) / req_speed * 100 if m.get("ball_touched") else float("nan")
    dir_err = m["direction_error_deg"] if m.get("direction_error_deg") is not None else float("nan")
    fell = bool(m.get("fell", False))
    success = (
        (not fell) and bool(m.get("ball_touched")) and dir_err <= DIRECTION_TOL_DEG and speed_err <= 100 * SPEED_TOL
    )
    return {
        "seed": seed,
        "return": ret,
        "fell": fell,
        "ball_touched": bool(m.get("ball_touched", False)),
        "success": bool(success),
        "direction_error_deg": dir_err,
        "speed_error_pct": speed_err,
        "requested_direction_deg": m.get("requested_direction_deg"),
        "requested_speed_mps": req_speed,
        "ball_direction_deg": m.get("ball_direction_deg"),
        "ball_speed_mps": m.get("ball_speed_mps"),
        "foot_tracking_rmse_m": m.get("foot_tracking_rmse_m", float("nan")),
        "controller_failure": bool(m.get("qp_failures", 0) > 0 or m.get("aborted", False)),
        "kick_foot": m.get("kick_foot"),
        "mean_sq_action": float(np.mean(residual)) if residual else 0.0,
        "steps": len(residual),
        "trace": [(t, p.tolist(), pd.tolist()) for t, p, pd in sim.metrics.foot_trace],
    }


def _worker(job: tuple[str, str, str | None, list[int]]) -> list[dict]:
    condition, controller, policy_dir, seeds = job
    os.environ.setdefault("MUJOCO_GL", "egl")
    import torch

    torch.set_num_threads(1)
    env = _make_env(condition, policy_dir)
    policy = _policy(controller, policy_dir, env.action_space.shape[0])
    out = []
    for s in seeds:
        r = run_episode(env, policy, s)
        r.update(condition=condition, controller=controller)
        out.append(r)
    env.close()
    return out


# ---------------------------------------------------------------------------------------------- statistics
def wilson(k: int, n: int, z: float = 1.959964) -> list[float]:
    """Wilson score 95 % interval of a rate ``k / n``."""
    if n == 0:
        return [float("nan"), float("nan")]
    p = k / n
    den = 1 + z**2 / n
    c = (p + z**2 / (2 * n)) / den
    h = z * math.sqrt(p * (1 - p) / n + z**2 / (4 * n * n)) / den
    return [max(0.0, c - h), min(1.0, c + h)]


def bootstrap_ci(x: np.ndarray, stat, rng: np.random.Generator, n: int = BOOTSTRAP) -> list[float]:
    """Percentile bootstrap 95 % interval of ``stat(x)``."""
    x = np.asarray(x, dtype=float)
    if len(x) < 2:
        return [float("nan"), float("nan")]
    idx = rng.integers(0, len(x), size=(n, len(x)))
    vals = np.array([stat(x[i]) for i in idx])
    return [float(np.percentile(vals, 2.5)), float(np.percentile(vals, 97.5))]


def summarize(eps: list[dict], rng: np.random.Generator) -> dict:
    """The metrics of one (condition, controller) cell."""
    n = len(eps)
    out: dict = {"episodes": n}
    for key, field in (("success_rate", "success"), ("fall_rate", "fell"), ("ball_touched_rate", "ball_touched")):
        k = sum(e[field] for e in eps)
        out[key] = {"mean": k / n if n else float("nan"), "ci95": wilson(k, n)}
    for name, field in (("direction_error_deg", "direction_error_deg"), ("speed_error_pct", "speed_error_pct")):
        x = np.array([e[field] for e in eps], dtype=float)
        x = x[np.isfinite(x)]
        out[f"{name}_mean"] = {"mean": float(np.mean(x)) if len(x) else float("nan"),
                               "ci95": bootstrap_ci(x, np.mean, rng)}  # fmt: skip
        out[f"{name}_p95"] = {"mean": float(np.percentile(x, 95)) if len(x) else float("nan"),
                              "ci95": bootstrap_ci(x, lambda v: np.percentile(v, 95), rng)}  # fmt: skip
    x = np.array([e["foot_tracking_rmse_m"] for e in eps], dtype=float)
    out["foot_tracking_rmse_m"] = {"mean": float(np.mean(x)), "ci95": bootstrap_ci(x, np.mean, rng)}
    out["controller_failures"] = int(sum(e["controller_failure"] for e in eps))
    return out


def paired(base: list[dict], res: list[dict], rng: np.random.Generator) -> dict:
    """Paired differences (residual - model-based) over the same episodes, with bootstrap intervals."""
    by_seed = {e["seed"]: e for e in base}
    pairs = [(by_seed[e["seed"]], e) for e in res if e["seed"] in by_seed]
    out = {"episodes": len(pairs)}
    for field in ("direction_error_deg", "speed_error_pct", "foot_tracking_rmse_m"):
        d = np.array([r[field] - b[field] for b, r in pairs], dtype=float)
        d = d[np.isfinite(d)]
        ci = bootstrap_ci(d, np.mean, rng)
        out[field] = {"mean": float(np.mean(d)) if len(d) else float("nan"), "ci95": ci,
                      "significant": bool(len(d) > 1 and (ci[0] > 0 or ci[1] < 0))}  # fmt: skip
    for field in ("fell", "success"):
        d = np.array([float(r[field]) - float(b[field]) for b, r in pairs])
        ci = bootstrap_ci(d, np.mean, rng)
        out[field] = {"mean": float(np.mean(d)) if len(d) else float("nan"), "ci95": ci,
                      "significant": bool(len(d) > 1 and (ci[0] > 0 or ci[1] < 0))}  # fmt: skip
    return out


# ---------------------------------------------------------------------------------------------- report
def _fmt(v) -> str:
    if isinstance(v, dict):
        lo, hi = v["ci95"]
        return f"{v['mean']:.3g} [{lo:.3g}, {hi:.3g}]"
    return f"{v}"


def write_report(out: Path, results: dict, paired_res: dict, episodes: list[dict], meta: dict) -> None:
    """Write ``report.md`` and its plots."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figs = []
    conds = [c for c in CONDITIONS if c in results]
    ctrls = sorted({e["controller"] for e in episodes}, key=CONTROLLERS.index)
    # Error distributions.
    fig, axes = plt.subplots(len(conds), 2, figsize=(10, 3.2 * len(conds)), squeeze=False)
    for i, c in enumerate(conds):
        for j, field in enumerate(("direction_error_deg", "speed_error_pct")):
            ax = axes[i, j]
            for ctrl in ctrls:
                x = np.array([e[field] for e in episodes if e["condition"] == c and e["controller"] == ctrl], float)
                x = x[np.isfinite(x)]
                if len(x):
                    ax.hist(x, bins=25, alpha=0.5, label=ctrl)
            ax.set_title(f"{c}: {field}")
            ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "error_distributions.png", dpi=90)
    plt.close(fig)
    figs.append(("Error distributions", "error_distributions.png"))
    # Direction accuracy over the target range.
    fig, axes = plt.subplots(1, len(conds), figsize=(5 * len(conds), 4), squeeze=False)
    for i, c in enumerate(conds):
        ax = axes[0, i]
        for ctrl, mk in zip(ctrls, "ox", strict=False):
            mine = [e for e in episodes if e["condition"] == c and e["controller"] == ctrl]
            pts = [(e["requested_direction_deg"], e["ball_direction_deg"]) for e in mine
                   if e["ball_direction_deg"] is not None]  # fmt: skip
            if pts:
                p = np.array(pts)
                ax.plot(p[:, 0], p[:, 1], mk, ms=3, label=ctrl)
        ax.plot([-50, 50], [-50, 50], "k--", lw=0.7)
        ax.set_xlabel("requested direction [deg]")
        ax.set_ylabel("ball direction [deg]")
        ax.set_title(c)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "direction_accuracy.png", dpi=90)
    plt.close(fig)
    figs.append(("Direction accuracy over the target range", "direction_accuracy.png"))
    # Planned vs achieved foot trajectory, first episode of each controller (nominal if present).
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for ctrl in ctrls:
        ep = next((e for e in episodes if e["controller"] == ctrl and e["condition"] == conds[0]), None)
        if ep is None or not ep["trace"]:
            continue
        t = np.array([r[0] for r in ep["trace"]])
        got = np.array([r[1] for r in ep["trace"]])
        want = np.array([r[2] for r in ep["trace"]])
        for k in range(3):
            if ctrl == ctrls[0]:
                axes[k].plot(t, want[:, k], "k-", lw=1.5, label="planned")
            axes[k].plot(t, got[:, k], "--", label=f"achieved ({ctrl})")
            axes[k].set_ylabel("xyz"[k] + " [m]")
    axes[0].legend(fontsize=8)
    axes[0].set_title(f"kick sole point, episode seed {episodes[0]['seed']} ({conds[0]})")
    axes[2].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(out / "foot_trajectory.png", dpi=90)
    plt.close(fig)
    figs.append(("Planned vs achieved foot trajectory", "foot_trajectory.png"))

    metrics = ["episodes", "success_rate", "fall_rate", "ball_touched_rate", "direction_error_deg_mean",
               "direction_error_deg_p95", "speed_error_pct_mean", "speed_error_pct_p95", "foot_tracking_rmse_m",
               "controller_failures"]  # fmt: skip
    lines = ["# Residual kick vs model-based kick", "",
             f"Episodes per condition and controller: {meta['episodes']}; benchmark seed {meta['seed']} "
             f"(reset seeds {episode_seed(meta['seed'], 0)}..{episode_seed(meta['seed'], meta['episodes'] - 1)}, "
             "never used in training). Policy: " + str(meta.get("policy")) + ".",
             "Success: robot standing, ball kicked within 10 deg and 20 % of the requested speed. "
             "Values: mean [95 % CI] (Wilson for rates, percentile bootstrap otherwise).", ""]  # fmt: skip
    for c in conds:
        lines += [f"## {c}", "", "| metric | " + " | ".join(results[c]) + " |",
                  "| --- |" + " --- |" * len(results[c])]  # fmt: skip
        for m in metrics:
            lines.append(f"| {m} | " + " | ".join(_fmt(results[c][k][m]) for k in results[c]) + " |")
        if c in paired_res:
            lines += ["", "Paired differences residual - model-based (same episodes), mean [95 % CI]:", ""]
            for field, v in paired_res[c].items():
                if isinstance(v, dict):
                    flag = " (outside zero)" if v["significant"] else ""
                    lines.append(f"- {field}: {v['mean']:.4g} [{v['ci95'][0]:.4g}, {v['ci95'][1]:.4g}]{flag}")
        lines.append("")
    for title, f in figs:
        lines += [f"## {title}", "", f"![{title}]({f})", ""]
    lines += [f"Wall time: {meta['wall_s']:.0f} s with {meta['workers']} worker(s).", ""]
    (out / "report.md").write_text("\n".join(lines))


def render_video(path: Path, policy_dir: str | None, seed: int) -> None:
    """Render one held-out kick (residual policy if given, else model-based) to an animated GIF."""
    from nao_kick_env.render import FrameRecorder

    env = _make_env("nominal", policy_dir)
    controller = "residual" if policy_dir else "model_based"
    policy = _policy(controller, policy_dir, env.action_space.shape[0])
    sim = env.unwrapped.sim
    obs, _ = env.reset(seed=seed)
    sim.recorder = FrameRecorder(sim.model)
    done = False
    while not done:
        obs, _, term, trunc, _ = env.step(policy(obs))
        done = term or trunc
    sim.recorder.save(path)
    sim.recorder.close()
    sim.recorder = None
    env.close()


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200, help="episodes per condition and controller")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--policy", type=str, default=None, help="run directory of a trained residual policy")
    ap.add_argument("--conditions", nargs="+", choices=CONDITIONS, default=list(CONDITIONS))
    ap.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--video", type=Path, default=None, help="also render one kick to this .gif")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        ap.error("--episodes must be >= 1")
    if args.policy is not None and not (Path(args.policy) / "model.zip").exists():
        ap.error(f"--policy {args.policy}: no model.zip there")
    controllers = CONTROLLERS if args.policy else ("model_based",)
    args.out.mkdir(parents=True, exist_ok=True)
    seeds = [episode_seed(args.seed, i) for i in range(args.episodes)]
    chunks = max(1, args.workers)
    jobs = [(c, k, args.policy, seeds[j::chunks]) for c in args.conditions for k in controllers for j in range(chunks)]
    t0 = time.perf_counter()
    if args.workers > 1:
        with ProcessPoolExecutor(args.workers) as pool:
            results_lists = list(pool.map(_worker, jobs))
    else:
        results_lists = [_worker(j) for j in jobs]
    episodes = sorted((e for r in results_lists for e in r), key=lambda e: (e["condition"], e["controller"], e["seed"]))
    wall = time.perf_counter() - t0
    rng = np.random.default_rng(args.seed)
    results: dict = {}
    paired_res: dict = {}
    for c in args.conditions:
        results[c] = {}
        for k in controllers:
            results[c][k] = summarize([e for e in episodes if e["condition"] == c and e["controller"] == k], rng)
        if len(controllers) == 2:
            paired_res[c] = paired(
                [e for e in episodes if e["condition"] == c and e["controller"] == "model_based"],
                [e for e in episodes if e["condition"] == c and e["controller"] == "residual"],
                rng,
            )
    (args.out / "results.json").write_text(json.dumps(results, indent=2))
    (args.out / "paired.json").write_text(json.dumps(paired_res, indent=2))
    slim = [{k: v for k, v in e.items() if k != "trace"} for e in episodes]
    (args.out / "episodes.json").write_text(json.dumps(slim, indent=1))
    meta = {"episodes": args.episodes, "seed": args.seed, "policy": args.policy, "wall_s": wall,
            "workers": args.workers}  # fmt: skip
    write_report(args.out, results, paired_res, episodes, meta)
    if args.video is not None:
        render_video(args.video, args.policy, seeds[0])
    for c in args.conditions:
        for k in controllers:
            r = results[c][k]
            print(
                f"{c:>10} {k:>11}: success {_fmt(r['success_rate'])}, falls {_fmt(r['fall_rate'])}, "
                f"dir err {_fmt(r['direction_error_deg_mean'])} deg, speed err {_fmt(r['speed_error_pct_mean'])} %"
            )
    print(f"wrote {args.out / 'results.json'}, {args.out / 'report.md'} ({wall:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
