"""Figures of the inverse commands: a followed tip path (``stack follow``) and a
synthesised design bent in its lumen (``design``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from tenstack.model.stack import Stack
from tenstack.plotting import style
from tenstack.plotting.mpl import _stack_poses, fit_limits, new_figure

if TYPE_CHECKING:
    from tenstack.design.synthesis import Synthesis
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


def design_figure(stack: Stack, syn: Synthesis) -> Figure:
    """Left: every design judged (grey: misses a requirement) and the Pareto front
    (actuator force against compliance, coloured by stability margin), the chosen one
    ringed. Right: the chosen design bent to the required angle inside its lumen."""
    units = syn.requirements.units
    fig, axes = new_figure(style.PAGE_WIDTH, style.PAGE_WIDTH * 0.42, ncols=2)
    with style.use():
        ax = axes[0]
        miss = [c for c in syn.evaluated if not c.meets and np.isfinite(c.tension)]
        if miss:
            ax.scatter([c.tension for c in miss], [c.compliance for c in miss], s=6,
                       color="0.8", label="misses a requirement")
        if syn.front:
            sc = ax.scatter([c.tension for c in syn.front], [c.compliance for c in syn.front],
                            s=14, c=[c.margin for c in syn.front], cmap="viridis",
                            label="Pareto front")
            fig.colorbar(sc, ax=ax, label=units.label("stability margin", "energy"))
        if syn.best is not None:
            ax.scatter([syn.best.tension], [syn.best.compliance], s=80, facecolors="none",
                       edgecolors=style.UNSTABLE_COLOR,
                       label="chosen (polished)" if syn.polished is syn.best else "chosen")
        ax.set_xlabel(units.label("actuator tension", "force"))
        ax.set_ylabel(units.label("tip compliance", "length") + " per " + (
            units.symbol("force") or "unit force"))
        ax.set_title("designs")
        ax.legend(frameon=False, loc="best")
        ax = axes[1]
        best = syn.best or syn.nearest
        if best is not None and best.alphas:
            alphas = np.array(best.alphas)
            _stack_poses(ax, stack, alphas[None, :], 1)
            _lumen(ax, stack, alphas, syn.requirements.lumen_diameter)
            ax.set_title(f"bent to {np.degrees(best.angle):.1f} deg in its lumen"
                         if syn.requirements.radius is None else
                         f"bent to radius {best.radius:.4g} {units.symbol('length')} "
                         "in its lumen".replace("  ", " "))
        ax.set_xlabel(units.label("x", "length"))
        ax.set_ylabel(units.label("y", "length"))
        ax.set_aspect("equal")
        fig.tight_layout()
    return fig


def _lumen(ax: Axes, stack: Stack, alphas: np.ndarray, diameter: float) -> None:
    """The lumen's walls and centreline (:func:`~tenstack.design.bending.lumen_excess`)."""
    from tenstack.kinematics.chain import world_points

    tip = world_points(stack, alphas)[-1]["d0"]
    px, py = float(tip[0]), float(tip[1])
    r = 0.5 * diameter
    if abs(px) < 1e-12:
        for x in (-r, 0.0, r):
            ax.plot([x, x], [0, py], color="0.5", lw=style.THIN, ls="--" if x == 0 else "-")
        return
    cx = (px * px + py * py) / (2 * px)
    R = abs(cx)
    start = 0.0 if cx < 0 else np.pi
    end = np.arctan2(py, px - cx)
    if cx > 0 and end < 0:
        end += 2 * np.pi
    t = np.linspace(start, end, 200)
    for rr, ls in ((R - r, "-"), (R, "--"), (R + r, "-")):
        ax.plot(cx + rr * np.cos(t), rr * np.sin(t), color="0.5", lw=style.THIN, ls=ls)
