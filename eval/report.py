"""The benchmark's report: ``report.md`` with its plots, and the headline tables of a finished run.

Usage::

    python -m eval.report DIR

prints the headline tables (markdown) of the benchmark run in ``DIR`` (its ``results.json`` and, where
present, ``paired.json``): per condition and controller the success and fall rates, direction and speed
error, foot tracking and controller failures, then the paired differences residual - model-based.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from eval.episodes import CONDITIONS, CONTROLLERS, episode_seed
from nao_kick.outcome import DIRECTION_TOLERANCE_DEG, SPEED_TOLERANCE

#: Controller names as the tables print them.
LABELS = {"model_based": "model-based", "residual": "residual"}
#: The metrics of a (condition, controller) cell in ``report.md``, in order.
REPORT_METRICS = ("episodes", "success_rate", "fall_rate", "ball_touched_rate", "direction_error_deg_mean",
                  "direction_error_deg_p95", "speed_error_pct_mean", "speed_error_pct_p95", "foot_tracking_rmse_m",
                  "controller_failures")  # fmt: skip
#: Paired differences in the headline table: (field of ``paired.json``, column, scale, decimals).
PAIRED_COLUMNS = (("speed_error_pct", "speed error [%]", 1.0, 2),
                  ("direction_error_deg", "direction error [deg]", 1.0, 2),
                  ("foot_tracking_rmse_m", "foot tracking rmse [mm]", 1e3, 3),
                  ("success", "success", 1.0, 3), ("fell", "falls", 1.0, 3))  # fmt: skip


def format_value(v) -> str:
    """A metric as ``report.md`` writes it: ``mean [lo, hi]`` (3 significant digits), or the value."""
    if isinstance(v, dict):
        lo, hi = v["ci95"]
        return f"{v['mean']:.3g} [{lo:.3g}, {hi:.3g}]"
    return f"{v}"


def _interval(v: dict, decimals: int, scale: float = 1.0, signed: bool = False, bold: bool = False) -> str:
    """``mean [lo, hi]`` with fixed decimals; the mean in bold if ``bold``."""
    f = f"{'+' if signed else ''}.{decimals}f"
    mean = f"{v['mean'] * scale:{f}}"
    lo, hi = (c * scale for c in v["ci95"])
    return f"{f'**{mean}**' if bold else mean} [{lo:{f}}, {hi:{f}}]"


def _row(cells) -> str:
    return "| " + " | ".join(cells) + " |"


def headline_table(results: dict, paired: dict | None = None) -> str:
    """The headline markdown tables of a benchmark run.

    Args:
        results: ``results.json``: ``{condition: {controller: {metric: value}}}``.
        paired: ``paired.json``: ``{condition: {field: {"mean", "ci95", "significant"}}}`` (optional).

    Returns:
        A table with one row per condition and controller: the requests the planner refused (of all), and over
        the kicked ones the success and fall rates, mean direction and
        speed error (mean [95 % CI]), mean foot tracking rmse [mm] and controller failures; with ``paired``
        (where not empty) a blank line and a second table of the paired differences residual - model-based,
        the mean in bold where the interval excludes zero. Ends with a newline.

    """
    head = ("condition", "controller", "refused", "success", "falls", "direction error [deg]", "speed error [%]",
            "foot tracking rmse [mm]", "controller failures")  # fmt: skip
    lines = [_row(head), _row(["---"] * len(head))]
    for condition, cells in results.items():
        for controller, r in cells.items():
            refused = f"{r.get('refused', 0)} / {r.get('requests', r['episodes'])}"
            lines.append(_row([condition, LABELS.get(controller, controller), refused, _interval(r["success_rate"], 3),
                               _interval(r["fall_rate"], 3), _interval(r["direction_error_deg_mean"], 2),
                               _interval(r["speed_error_pct_mean"], 2),
                               f"{r['foot_tracking_rmse_m']['mean'] * 1e3:.2f}",
                               str(r["controller_failures"])]))  # fmt: skip
    if paired:
        head = ("condition: residual - model-based", "episodes", *(col for _, col, _, _ in PAIRED_COLUMNS))
        lines += ["", _row(head), _row(["---"] * len(head))]
        for condition, d in paired.items():
            lines.append(_row([condition, str(d["episodes"]),
                               *(_interval(d[f], n, scale, signed=True, bold=d[f]["significant"])
                                 for f, _, scale, n in PAIRED_COLUMNS)]))  # fmt: skip
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------------- plots
def _plot_error_distributions(plt, out: Path, episodes: list[dict], conds: list[str], ctrls: list[str]) -> None:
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


def _plot_direction_accuracy(plt, out: Path, episodes: list[dict], conds: list[str], ctrls: list[str]) -> None:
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


def _plot_foot_trajectory(plt, out: Path, episodes: list[dict], conds: list[str], ctrls: list[str]) -> None:
    """Planned vs achieved foot trajectory, first episode of each controller in the first condition."""
    if not episodes:
        return  # every request refused: no kick to draw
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


# ---------------------------------------------------------------------------------------------- report.md
def write_report(out: Path, results: dict, paired_res: dict, episodes: list[dict], meta: dict) -> None:
    """Write ``report.md`` and its plots.

    Args:
        out: Output directory.
        results: Metrics per condition and controller (``results.json``).
        paired_res: Paired differences per condition (``paired.json``).
        episodes: Every episode's figures, with their foot traces.
        meta: ``episodes``, ``seed``, ``policy``, ``wall_s`` and ``workers`` of the run.

    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    conds = [c for c in CONDITIONS if c in results]
    ctrls = sorted({e["controller"] for e in episodes}, key=CONTROLLERS.index)
    _plot_error_distributions(plt, out, episodes, conds, ctrls)
    _plot_direction_accuracy(plt, out, episodes, conds, ctrls)
    _plot_foot_trajectory(plt, out, episodes, conds, ctrls)
    figs = [("Error distributions", "error_distributions.png"),
            ("Direction accuracy over the target range", "direction_accuracy.png"),
            ("Planned vs achieved foot trajectory", "foot_trajectory.png")]  # fmt: skip
    lines = ["# Residual kick vs model-based kick", "",
             f"Episodes per condition and controller: {meta['episodes']}; benchmark seed {meta['seed']} "
             f"(reset seeds {episode_seed(meta['seed'], 0)}..{episode_seed(meta['seed'], meta['episodes'] - 1)}, "
             "never used in training). Policy: " + str(meta.get("policy")) + ".",
             f"Success: robot standing, ball kicked within {DIRECTION_TOLERANCE_DEG:g} deg and "
             f"{100 * SPEED_TOLERANCE:g} % of "
             "the requested speed. Values: mean [95 % CI] (Wilson for rates, percentile bootstrap otherwise).",
             ""]  # fmt: skip
    for c in conds:
        lines += [f"## {c}", "", "| metric | " + " | ".join(results[c]) + " |",
                  "| --- |" + " --- |" * len(results[c])]  # fmt: skip
        for m in REPORT_METRICS:
            lines.append(f"| {m} | " + " | ".join(format_value(results[c][k][m]) for k in results[c]) + " |")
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


def main(argv: list[str] | None = None) -> int:
    """Command line entry point: print the headline tables of a benchmark output directory."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", type=Path, help="an eval.benchmark output directory (with results.json)")
    args = ap.parse_args(argv)
    results = json.loads((args.dir / "results.json").read_text())
    paired_path = args.dir / "paired.json"
    paired = json.loads(paired_path.read_text()) if paired_path.exists() else None
    print(headline_table(results, paired), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
