"""Benchmark: the residual kick against the pure model-based kick on the same held-out targets.

Usage::

    python -m eval.benchmark --episodes N --seed S --out DIR [--policy RUN_DIR | POLICY.onnx] [--workers 2] \
        [--conditions nominal randomized pushed] [--video FILE] [--no-progress] [--engine ray [--address ADDR]]

The conditions: ``nominal`` (the robot file's model), ``randomized`` (a model mismatch in every episode) and
``pushed`` (a mismatch and a push on the torso in every episode, ``eval.episodes.PUSH_FORCE_N``).
``--engine ray`` runs the episodes as Ray tasks, on a local Ray started for the run or, with ``--address``, on
an existing cluster; the figures are the same as with local processes (an episode depends on its seed alone).
``--policy`` is a training run directory or an ONNX policy from ``python -m policies.export`` (its sidecar
beside it gives the environment config). Both controllers kick the same episodes (``eval.episodes``:
held-out reset seeds ``episode_seed(S, i)``).
Writes ``DIR/results.json`` (``{condition: {controller: {metric: value}}}``, a value a number or
``{"mean": x, "ci95": [lo, hi]}``; ``eval.stats``), ``DIR/paired.json`` (paired differences residual -
model-based), ``DIR/episodes.json`` (every episode's figures) and ``DIR/report.md`` with the table and plots
(``eval.report``).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np
from tqdm import tqdm

from eval.episodes import CONDITIONS, CONTROLLERS, TASKS, episode_seed, render_video, worker
from eval.report import format_value, write_report
from eval.stats import paired, summarize
from policies.onnx_policy import missing_policy


def run_on_ray(jobs: list[tuple], workers: int, address: str | None):
    """Run the jobs as Ray tasks; yield each job's episodes as it finishes.

    Without ``address`` a local Ray of ``workers`` CPUs is started for the run (no setup) and stopped after
    it; with one, the jobs go to that cluster, the repository shipped as the tasks' working directory.
    """
    import ray

    if address is None:
        os.environ.setdefault("RAY_worker_niceness", "0")  # the workers at the driver's priority, not +15
        ray.init(num_cpus=max(1, workers), include_dashboard=False, log_to_driver=False)
    else:
        root = str(Path(__file__).resolve().parents[1])
        excludes = [".git", ".venv", "out", "runs", "tests/golden"]
        ray.init(address=address, runtime_env={"working_dir": root, "excludes": excludes}, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1)(worker)
        pending = [task.remote(j) for j in jobs]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])
    finally:
        ray.shutdown()


def run_jobs(jobs: list[tuple], engine: str, workers: int, address: str | None):
    """Yield each job's episodes as it finishes: Ray tasks, local processes (``workers`` > 1), or in turn."""
    if engine == "ray":
        yield from run_on_ray(jobs, workers, address)
    elif workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            for done in as_completed([pool.submit(worker, j) for j in jobs]):
                yield done.result()
    else:
        yield from map(worker, jobs)


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200, help="episodes per condition and controller")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument(
        "--policy",
        type=str,
        default=None,
        help="run directory of a trained residual policy, or its exported .onnx file",
    )
    ap.add_argument("--conditions", nargs="+", choices=CONDITIONS, default=list(CONDITIONS))
    ap.add_argument("--tasks", choices=TASKS, default="workspace",
                    help="requests: the whole workspace, or the natural slice (either foot, +-45 deg)")  # fmt: skip
    ap.add_argument("--step", action=argparse.BooleanOptionalAction, default=True,
                    help="where the stance cannot make the kick, step first (default: on)")  # fmt: skip
    ap.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--video", type=Path, default=None, help="also render one kick to this .mp4 or .gif")
    ap.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar (stderr)")
    ap.add_argument(
        "--engine",
        choices=("processes", "ray"),
        default="processes",
        help="run the episodes in local processes, or as Ray tasks (a local Ray unless --address)",
    )
    ap.add_argument("--address", default=None, help="with --engine ray: the address of an existing Ray cluster")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        ap.error("--episodes must be >= 1")
    if args.address is not None and args.engine != "ray":
        ap.error("--address needs --engine ray")
    if args.video is not None and args.video.suffix.lower() not in (".gif", ".mp4"):
        ap.error(f"--video {args.video}: must name a .gif or .mp4 file")
    if args.policy is not None and (problem := missing_policy(args.policy)) is not None:
        ap.error(f"--policy {args.policy}: {problem}")
    controllers = CONTROLLERS if args.policy else ("model_based",)
    args.out.mkdir(parents=True, exist_ok=True)
    seeds = [episode_seed(args.seed, i) for i in range(args.episodes)]
    # Jobs of up to 25 consecutive episodes of one condition and controller (an episode's figures depend on its
    # seed alone, so how the episodes are split between processes does not change them).
    per_job = max(1, min(25, -(-args.episodes // max(1, args.workers))))
    jobs = [(c, k, args.policy, seeds[i : i + per_job], args.tasks, args.step)
            for c in args.conditions for k in controllers for i in range(0, args.episodes, per_job)]  # fmt: skip
    t0 = time.perf_counter()
    bar = tqdm(total=len(args.conditions) * len(controllers) * args.episodes, unit="episode",
               disable=not args.progress, desc="benchmark")  # fmt: skip
    results_lists = []
    for result in run_jobs(jobs, args.engine, args.workers, args.address):
        results_lists.append(result)
        bar.update(len(result))
    bar.close()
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
    meta = {"episodes": args.episodes, "seed": args.seed, "policy": args.policy, "tasks": args.tasks,
            "steps": args.step, "wall_s": wall, "workers": args.workers}  # fmt: skip
    write_report(args.out, results, paired_res, [e for e in episodes if not e.get("refused")], meta)
    if args.video is not None:
        render_video(args.video, args.policy, seeds[0], args.step)
    for c in args.conditions:
        for k in controllers:
            r = results[c][k]
            print(
                f"{c:>10} {k:>11}: refused {r['refused']}/{r['requests']} {r['refusals']}, "
                f"success {format_value(r['success_rate'])}, falls {format_value(r['fall_rate'])}, "
                f"dir err {format_value(r['direction_error_deg_mean'])} deg, "
                f"speed err {format_value(r['speed_error_pct_mean'])} %"
            )
    print(f"wrote {args.out / 'results.json'}, {args.out / 'report.md'} ({wall:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
