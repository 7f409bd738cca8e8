"""Train a recipe over several seeds (and a small hyperparameter grid) as Ray Tune trials.

Usage::

    python -m train.sweep --out runs/sweep --seeds 0 1 2 [--grid ppo.learning_rate=0.0003,0.0001] \
        [--config train/configs/residual_ppo.json] [--total-timesteps N] [--cpus-per-trial 2] [--address ADDR]

Every trial is one :func:`train.residual_ppo.train` run into ``OUT/<trial>/`` (``seed0``,
``seed1-ppo.learning_rate=0.0001``, ...), as complete as a run trained alone: ``config.json``,
``command.txt`` (the single-run command that reproduces it), ``train_time.json``, checkpoints, the final
policy; a trial whose directory holds checkpoints continues from the newest (``--resume`` of the single run),
so running the sweep again finishes what an interrupted one left (a finished trial is kept as it is).
Without ``--address`` a local Ray is started for the sweep (no setup); with one, the trials run on that
cluster (the run directories on a storage every node sees).

Writes ``OUT/sweep.json`` (each trial's parameters, final evaluation reward, wall time), ``OUT/sweep.md``
(the table) and ``OUT/sweep.png`` (evaluation reward against timesteps, per trial). Ray Tune prints the
trials' progress as they run.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import shlex
import sys
from pathlib import Path
from typing import Any

import numpy as np

from train.config import TrainConfig

DEFAULT_CONFIG = Path("train/configs/residual_ppo.json")


def parse_grid(items: list[str]) -> dict[str, list[Any]]:
    """``["ppo.learning_rate=0.0003,0.0001"]`` -> ``{"ppo.learning_rate": [0.0003, 0.0001]}`` (JSON values).

    Raises:
        ValueError: An item without ``=`` or without values.

    """
    grid: dict[str, list[Any]] = {}
    for item in items:
        key, sep, values = item.partition("=")
        if not sep or not key or not values:
            raise ValueError(f"--grid {item!r}: expected KEY=V1,V2,...")
        grid[key] = [json.loads(v) for v in values.split(",")]
    return grid


def trial_config(base: dict[str, Any], seed: int, params: dict[str, Any]) -> dict[str, Any]:
    """The recipe ``base`` with the trial's seed and its grid values (dotted keys reach nested fields)."""
    data = json.loads(json.dumps(base))
    data["seed"] = seed
    for key, value in params.items():
        node = data
        *path, last = key.split(".")
        for part in path:
            node = node[part]
        if last not in node:
            raise ValueError(f"--grid {key}: no such field in the recipe")
        node[last] = value
    TrainConfig.from_dict(data)  # validated before any trial starts
    return data


def trial_name(seed: int, params: dict[str, Any]) -> str:
    """Directory name of a trial: ``seed1`` or ``seed1-ppo.learning_rate=0.0001``."""
    return "-".join([f"seed{seed}", *(f"{k}={v}" for k, v in sorted(params.items()))])


def run_trial(spec: dict[str, Any]) -> dict[str, Any]:
    """Train one trial into its run directory (resuming from its checkpoints) and summarise it."""
    from train.residual_ppo import train

    out = Path(spec["out"])
    out.mkdir(parents=True, exist_ok=True)
    cfg_path = out / "recipe.json"
    cfg_path.write_text(json.dumps(spec["config"], indent=2))
    command = shlex.join([sys.executable, "-m", "train.residual_ppo", "--config", str(cfg_path), "--out", str(out),
                          "--no-progress"])  # fmt: skip
    # resume=True: a fresh trial starts, an interrupted one continues, a finished one is kept as it is
    train(TrainConfig.from_file(cfg_path), out, resume=True, progress=False, command=command)
    return summarize_run(out) | {"name": spec["name"], "seed": spec["seed"], "params": spec["params"]}


def summarize_run(run: Path) -> dict[str, Any]:
    """The final evaluation reward, its curve and the wall time of a run directory."""
    ev = np.load(run / "eval" / "evaluations.npz")
    rewards = ev["results"].mean(axis=1)
    timing = json.loads((run / "train_time.json").read_text())
    return {
        "run": str(run),
        "timesteps": ev["timesteps"].tolist(),
        "eval_reward": rewards.tolist(),
        "final_eval_reward": float(rewards[-1]),
        "wall_s": timing["total_wall_s"],
        "total_timesteps": timing["total_timesteps"],
    }


def write_outputs(out: Path, trials: list[dict[str, Any]]) -> None:
    """``sweep.json``, the table ``sweep.md`` and the plot ``sweep.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trials = sorted(trials, key=lambda t: t["name"])
    (out / "sweep.json").write_text(json.dumps(trials, indent=2))
    keys = sorted({k for t in trials for k in t["params"]})
    head = ["trial", "seed", *keys, "final eval reward", "timesteps", "wall [s]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for t in trials:
        row = [t["name"], str(t["seed"]), *(str(t["params"].get(k, "")) for k in keys),
               f"{t['final_eval_reward']:.3f}", str(t["total_timesteps"]), f"{t['wall_s']:.0f}"]  # fmt: skip
        lines.append("| " + " | ".join(row) + " |")
    (out / "sweep.md").write_text("\n".join(lines) + "\n")
    fig, ax = plt.subplots(figsize=(7, 4))
    for t in trials:
        ax.plot(t["timesteps"], t["eval_reward"], marker="o", label=t["name"])
    ax.set_xlabel("timesteps")
    ax.set_ylabel("evaluation reward (mean over its episodes)")
    ax.set_title("training runs of the sweep")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "sweep.png", dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True, help="sweep directory (one run directory per trial)")
    ap.add_argument("--config", type=Path, default=DEFAULT_CONFIG, help="the recipe")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--grid", nargs="*", default=[], metavar="KEY=V1,V2", help="recipe fields to sweep")
    ap.add_argument("--total-timesteps", type=int, default=None)
    ap.add_argument("--cpus-per-trial", type=float, default=None, help="default: the recipe's n_envs")
    ap.add_argument("--address", default=None, help="an existing Ray cluster (default: a local Ray)")
    args = ap.parse_args(argv)
    try:
        grid = parse_grid(args.grid)
        base = json.loads(args.config.read_text())
        if args.total_timesteps is not None:
            base["total_timesteps"] = args.total_timesteps
        combos = [dict(zip(grid, values, strict=True)) for values in itertools.product(*grid.values())]
        specs = []
        for seed in args.seeds:
            for params in combos:
                name = trial_name(seed, params)
                specs.append({"name": name, "seed": seed, "params": params, "out": str((args.out / name).resolve()),
                              "config": trial_config(base, seed, params)})  # fmt: skip
    except (ValueError, KeyError, OSError) as exc:
        ap.error(str(exc))
    args.out.mkdir(parents=True, exist_ok=True)
    cpus = args.cpus_per_trial if args.cpus_per_trial is not None else float(base.get("n_envs", 1))
    trials = run_on_tune(specs, cpus, args.address, args.out.resolve())
    write_outputs(args.out, trials)
    print((args.out / "sweep.md").read_text())
    return 0


def run_on_tune(specs: list[dict[str, Any]], cpus: float, address: str | None, storage: Path) -> list[dict]:
    """Run the trials with Ray Tune (one per spec); the trials' summaries."""
    import ray
    from ray import tune

    os.environ.setdefault("RAY_worker_niceness", "0")  # a local Ray's workers at the driver's priority, not +15
    ray.init(address=address, include_dashboard=False, log_to_driver=False)
    try:
        by_name = {s["name"]: s for s in specs}

        def trainable(config: dict) -> dict:
            return run_trial(by_name[config["name"]])

        tuner = tune.Tuner(
            tune.with_resources(trainable, {"cpu": cpus}),
            param_space={"name": tune.grid_search(list(by_name))},
            run_config=tune.RunConfig(name="tune", storage_path=str(storage / "ray"), verbose=1),
        )
        results = tuner.fit()
        errors = [r.error for r in results if r.error is not None]
        if errors:
            raise RuntimeError(f"{len(errors)} trial(s) failed; the first: {errors[0]}")
        keys = ("name", "seed", "run", "timesteps", "eval_reward", "final_eval_reward", "wall_s", "total_timesteps")
        return [{k: r.metrics[k] for k in keys} | {"params": by_name[r.metrics["name"]]["params"]} for r in results]
    finally:
        ray.shutdown()


if __name__ == "__main__":
    raise SystemExit(main())
