"""The coverage map's two figures, drawn from binned shares (``benchmarks/coverage.py`` bins and calls these).

A polar plot of direction x speed (forward up, left to the left, as seen from above) and a top view of the
ball positions with the two soles' outlines, each with one panel per share (planned, kicked without a fall,
successful). A cell without any request is left white; a cell with planned requests but none of them kicked
(``--kick-samples``) is grey.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from nao_kick.constants import BALL_RADIUS, SOLE_OUTLINE  # noqa: E402

#: Colour map of the shares (0 red, 1 green) and the colour of a cell whose share is unknown.
CMAP = matplotlib.colormaps["RdYlGn"].with_extremes(bad="0.75", under="white")
TITLES = {"planned": "planned", "no_fall": "kicked without a fall", "success": "successful"}


def _panels(n: int, polar: bool) -> tuple[plt.Figure, list]:
    kw = {"projection": "polar"} if polar else {}
    size = (4.2 * n + 1.2, 3.6 if polar else 5.0)
    fig, axes = plt.subplots(1, n, figsize=size, subplot_kw=kw, squeeze=False, layout="constrained")
    return fig, list(axes[0])


def _finish(fig: plt.Figure, mesh, axes: list, title: str, path: Path) -> Path:
    fig.suptitle(title)
    fig.colorbar(mesh, ax=axes, shrink=0.8, label="share of the requests in the cell")
    fig.get_layout_engine().set(w_pad=0.05, h_pad=0.05)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def polar_figure(
    direction_edges: np.ndarray, speed_edges: np.ndarray, shares: dict[str, np.ndarray], title: str, path: Path
) -> Path:
    """Draw the shares over direction x speed as polar panels.

    Args:
        direction_edges: Bin edges of the kick direction [deg], (nd + 1,), + to the left.
        speed_edges: Bin edges of the ball speed [m/s], (ns + 1,).
        shares: Share name (a key of :data:`TITLES`) -> (nd, ns) shares in [0, 1], NaN unknown, -1 empty.
        title: Figure title.
        path: PNG to write.

    Returns:
        ``path``.

    """
    fig, axes = _panels(len(shares), polar=True)
    theta, r = np.meshgrid(np.radians(direction_edges), speed_edges, indexing="ij")
    mesh = None
    for ax, (name, share) in zip(axes, shares.items(), strict=True):
        mesh = ax.pcolormesh(theta, r, share, cmap=CMAP, vmin=0.0, vmax=1.0)
        ax.set_theta_zero_location("N")  # forward up; + direction (left) counter-clockwise, to the left
        ax.set_thetamin(float(direction_edges[0]))
        ax.set_thetamax(float(direction_edges[-1]))
        ax.set_rlim(0.0, float(speed_edges[-1]))
        ax.set_title(TITLES.get(name, name), pad=12)
        ax.set_xlabel("direction [deg]; radius: ball speed [m/s]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, lw=0.3)
    return _finish(fig, mesh, axes, title, path)


def top_figure(
    y_edges: np.ndarray,
    x_edges: np.ndarray,
    shares: dict[str, np.ndarray],
    soles: dict[str, tuple[float, float]],
    title: str,
    path: Path,
) -> Path:
    """Draw the shares over the ball position, seen from above (x forward up, y left to the left).

    Args:
        y_edges: Bin edges of the ball centre's y [m], (ny + 1,).
        x_edges: Bin edges of the ball centre's x [m], (nx + 1,).
        shares: Share name -> (ny, nx) shares in [0, 1], NaN unknown, -1 empty.
        soles: Foot -> its sole point ``(x, y)`` [m] in the kick frame; its outline is drawn around it.
        title: Figure title.
        path: PNG to write.

    Returns:
        ``path``.

    """
    fig, axes = _panels(len(shares), polar=False)
    mesh = None
    for ax, (name, share) in zip(axes, shares.items(), strict=True):
        mesh = ax.pcolormesh(y_edges, x_edges, share.T, cmap=CMAP, vmin=0.0, vmax=1.0)
        for foot, (sx, sy) in soles.items():
            (x0, x1), (y0, y1) = SOLE_OUTLINE[foot]
            ax.add_patch(Rectangle((sy + y0, sx + x0), y1 - y0, x1 - x0, fill=False, ec="k", lw=1.2))
            ax.text(sy, sx, foot, ha="center", va="center", fontsize=8)
        centre = (0.5 * (y_edges[0] + y_edges[-1]), 0.5 * (x_edges[0] + x_edges[1]))
        ax.add_patch(Circle(centre, BALL_RADIUS, fill=False, ec="k", ls=":", lw=0.8))
        ax.set_xlim(max(y_edges[-1], 0.11), min(y_edges[0], -0.11))  # y left: to the left
        ax.set_ylim(min(-0.06, x_edges[0]), x_edges[-1] + 0.01)
        ax.set_aspect("equal")
        ax.set_xlabel("ball centre y [m] (left)")
        ax.set_ylabel("ball centre x [m] (forward)")
        ax.set_title(TITLES.get(name, name))
        ax.grid(True, lw=0.3)
    return _finish(fig, mesh, axes, title + " (dotted: a ball of the nearest row)", path)
