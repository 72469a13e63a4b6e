"""Figures of the inverse commands: a followed tip path (``stack follow``) and a
synthesised design bent in its lumen (``design``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from tenstack.model.stack import Stack
from tenstack.plotting import style
from tenstack.plotting.mpl import _stack_poses, fit_limits, new_figure

if TYPE_CHECKING:
    from tenstack.statics.follow import PathFollow


def follow_figure(stack: Stack, res: PathFollow, poses: int = 6, unit: str = "") -> Figure:
    """Left: the asked path, the tip's path and the stack at evenly spaced rows, missed
    points and events marked. Right: the commands per path point, and the distance to
    the path (log scale)."""
    fig, axes = new_figure(style.PAGE_WIDTH, style.PAGE_WIDTH * 0.4, ncols=2)
    lu = f" [{unit}]" if unit else ""
    with style.use():
        ax = axes[0]
        xy = _stack_poses(ax, stack, res.alphas, poses)
        ax.plot(res.path[:, 0], res.path[:, 1], "o", ms=2.5, color="0.5", label="asked path")
        ok = np.all(np.isfinite(res.tips), axis=1)
        ax.plot(res.tips[ok, 0], res.tips[ok, 1], color=style.PATH_COLOR, lw=style.THIN,
                label="tip")
        off = ok & ~res.on_path
        if off.any():
            ax.plot(res.tips[off, 0], res.tips[off, 1], "x", color=style.UNSTABLE_COLOR,
                    label="off the path")
        fit_limits(ax, [*xy, res.path, res.tips[ok, :2]])
        ax.set_xlabel(f"x{lu}")
        ax.set_ylabel(f"y{lu}")
        ax.set_title("tip path")
        ax.legend(frameon=False, loc="best")
        ax = axes[1]
        rows = np.arange(len(res.path))
        what = "tension" if res.mode == "tension" else "commanded length"
        for j, (name, c) in enumerate(zip(("left", "right"), style.CABLE_COLORS, strict=True)):
            ax.plot(rows, res.commands[:, j], color=c, label=f"{what} {name}")
        for e in res.events:
            ax.axvline(e.row, color=style.UNSTABLE_COLOR if e.kind in
                       ("unreachable", "snap-through", "no equilibrium") else style.PATH_COLOR,
                       lw=style.THIN, ls=":")
        ax.set_xlabel("path point")
        ax.set_title(f"commands ({res.mode} control)")
        ax.legend(frameon=False, loc="upper left")
        twin = ax.twinx()
        d = np.where(np.isfinite(res.distance), np.maximum(res.distance, 1e-17), np.nan)
        twin.semilogy(rows, d, color="0.4", lw=style.THIN, ls="--")
        twin.set_ylabel(f"distance to the path{lu}")
        fig.tight_layout()
    return fig
