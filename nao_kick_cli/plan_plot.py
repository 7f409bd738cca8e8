"""The plot of ``nao-kick plan --plot``: the kicking sole's planned position and velocity over the kick."""

from __future__ import annotations


def plot_plan(plan, path: str) -> None:
    """Save the planned sole position and velocity against time (PNG) to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 2, figsize=(10, 7), sharex=True)
    for i, name in enumerate("xyz"):
        axes[i, 0].plot(plan.t, plan.position[:, i])
        axes[i, 0].set_ylabel(f"{name} [m]")
        axes[i, 1].plot(plan.t, plan.velocity[:, i])
        axes[i, 1].set_ylabel(f"v{name} [m/s]")
        for ax in axes[i]:
            ax.axvline(plan.t[plan.impact_index], color="r", lw=0.8, ls="--")
            ax.grid(True, lw=0.3)
    axes[0, 0].set_title(f"desired sole position ({plan.kick_foot} foot)")
    axes[0, 1].set_title("desired sole velocity")
    axes[2, 0].set_xlabel("t [s]")
    axes[2, 1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
