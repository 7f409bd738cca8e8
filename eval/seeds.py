"""The residual's gain across training seeds: each seed's paired differences and their mean over seeds.

Usage::

    python -m eval.seeds --policies RUN_A RUN_B RUN_C --episodes 400 --seed 0 --out DIR [--workers 2] \
        [--conditions nominal randomized pushed] [--engine ray [--address ADDR]] [--no-step]

Runs ``eval.benchmark`` for every policy (one training seed of a recipe each) on the same held-out episodes
(``--seed``: the test set), into ``DIR/<policy's name>/``, unless that directory already holds the results
of this test set for it. Then, per condition and metric, each seed's paired difference residual − model-based
(mean and bootstrap interval over the episodes, ``eval.stats.paired``) and their mean over the seeds with a
95 % Student-t interval over the seeds (the spread between training runs; with three seeds the t factor is
4.30). Writes ``DIR/seeds.json``, ``DIR/seeds.md`` (the table) and ``DIR/seeds.png`` (each seed's difference
with its interval, per condition and metric).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from eval import benchmark
from eval.episodes import CONDITIONS

#: The paired metrics reported (``eval.stats.paired``), with their units.
METRICS = {"fell": "falls [share]", "speed_error_pct": "speed error [%]",
           "direction_error_deg": "direction error [deg]", "success": "success [share]"}  # fmt: skip
#: Two-sided 95 % Student-t quantiles by degrees of freedom.
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228}


def across_seeds(values: list[float]) -> dict:
    """Mean over seeds and its 95 % t interval (``nan`` bounds for fewer than two seeds)."""
    x = np.asarray(values, dtype=float)
    mean = float(x.mean())
    if len(x) < 2:
        return {"mean": mean, "ci95": [float("nan"), float("nan")], "seeds": len(x)}
    half = T95.get(len(x) - 1, 1.96) * float(x.std(ddof=1)) / np.sqrt(len(x))
    return {"mean": mean, "ci95": [mean - half, mean + half], "seeds": len(x)}


def aggregate(paired_by_seed: dict[str, dict]) -> dict:
    """``{condition: {metric: {"per_seed": {name: paired}, "across": across_seeds}}}``."""
    out: dict = {}
    conditions = [c for c in CONDITIONS if all(c in p for p in paired_by_seed.values())]
    for c in conditions:
        out[c] = {}
        for m in METRICS:
            per = {name: p[c][m] for name, p in paired_by_seed.items()}
            out[c][m] = {"per_seed": per, "across": across_seeds([v["mean"] for v in per.values()])}
    return out


def table(agg: dict) -> str:
    """Markdown: a row per condition and metric, a column per seed and the mean over seeds."""
    names = list(next(iter(next(iter(agg.values())).values()))["per_seed"])
    head = ["condition", "metric", *names, "mean over seeds [95 % t]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for c, metrics in agg.items():
        for m, v in metrics.items():
            cells = []
            for name in names:
                p = v["per_seed"][name]
                star = "**" if p.get("significant") else ""
                cells.append(f"{star}{p['mean']:+.3f}{star} [{p['ci95'][0]:+.3f}, {p['ci95'][1]:+.3f}]")
            a = v["across"]
            cells.append(f"{a['mean']:+.3f} [{a['ci95'][0]:+.3f}, {a['ci95'][1]:+.3f}]")
            lines.append("| " + " | ".join([c, METRICS[m], *cells]) + " |")
    return "\n".join(lines) + "\n"


def plot(agg: dict, path: Path) -> None:
    """Each seed's paired difference with its interval, one panel per metric, conditions along x."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    conds = list(agg)
    names = list(agg[conds[0]]["fell"]["per_seed"])
    fig, axes = plt.subplots(1, len(METRICS), figsize=(4 * len(METRICS), 3.5))
    for ax, m in zip(axes, METRICS, strict=True):
        for j, name in enumerate(names):
            xs = np.arange(len(conds)) + (j - (len(names) - 1) / 2) * 0.15
            mean = [agg[c][m]["per_seed"][name]["mean"] for c in conds]
            lo = [agg[c][m]["per_seed"][name]["ci95"][0] for c in conds]
            hi = [agg[c][m]["per_seed"][name]["ci95"][1] for c in conds]
            ax.errorbar(xs, mean, yerr=[np.subtract(mean, lo), np.subtract(hi, mean)], fmt="o", capsize=3,
                        label=name)  # fmt: skip
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xticks(range(len(conds)), conds)
        ax.set_title(f"residual − model-based: {METRICS[m]}", fontsize=9)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policies", nargs="+", required=True, help="run directories, one per training seed")
    ap.add_argument("--episodes", type=int, default=400)
    ap.add_argument("--seed", type=int, default=0, help="the test set (benchmark seed)")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--conditions", nargs="+", choices=CONDITIONS, default=list(CONDITIONS))
    ap.add_argument("--engine", choices=("processes", "ray"), default="processes")
    ap.add_argument("--address", default=None)
    ap.add_argument("--step", action=argparse.BooleanOptionalAction, default=True,
                    help="where the stance cannot make the kick, step first (default: on)")  # fmt: skip
    args = ap.parse_args(argv)
    names = [Path(p).name for p in args.policies]
    if len(set(names)) != len(names):
        ap.error(f"--policies: the run directories' names must differ, got {names}")
    paired_by_seed = {}
    for policy, name in zip(args.policies, names, strict=True):
        out = args.out / name
        meta = out / "meta.json"
        want = {"policy": str(policy), "episodes": args.episodes, "seed": args.seed, "conditions": args.conditions,
                "steps": args.step}  # fmt: skip
        if not (meta.exists() and json.loads(meta.read_text()) == want):
            extra = ["--address", args.address] if args.address else []
            code = benchmark.main(["--episodes", str(args.episodes), "--seed", str(args.seed), "--out", str(out),
                                   "--policy", str(policy), "--workers", str(args.workers), "--conditions",
                                   *args.conditions, "--engine", args.engine, "--step" if args.step else "--no-step",
                                   *extra])  # fmt: skip
            if code:
                return code
            meta.write_text(json.dumps(want))
        paired_by_seed[name] = json.loads((out / "paired.json").read_text())
    agg = aggregate(paired_by_seed)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "seeds.json").write_text(json.dumps(agg, indent=2))
    (args.out / "seeds.md").write_text(table(agg))
    plot(agg, args.out / "seeds.png")
    print(table(agg))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
