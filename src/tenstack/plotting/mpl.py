"""matplotlib backend: drawing primitives and figures in the tenstack style.

Imported lazily (``from tenstack.plotting import mpl``). Figures are plain
:class:`matplotlib.figure.Figure` objects on an Agg canvas, never pyplot's
global figures, so no backend is selected and nothing outside the figure
changes. Every drawing function takes an ``Axes`` and draws on it, so the
paper figures (:mod:`tenstack.paper.figures`), the animations and user
scripts compose the same pieces.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import NDArray

from tenstack.analysis.energy import energy
from tenstack.analysis.singularity import singularities
from tenstack.io.atomic import atomic_write
from tenstack.io.units import Kind, Units
from tenstack.kinematics.chain import world_points
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack, segment_names
from tenstack.plotting import style

if TYPE_CHECKING:
    from tenstack.statics import Trajectory, Workspace
    from tenstack.statics.hysteresis import HysteresisLoop

FloatArray = NDArray[np.float64]

#: Metadata written into every saved figure, per format, so that saving the
#: same figure again writes the same bytes. A PDF carries a creation date
#: (today's, by default): it is fixed at the Unix epoch. A PNG carries no date
#: (only matplotlib's "Software" key, fixed per matplotlib version).
METADATA: Mapping[str, Mapping[str, object]] = {
    "pdf": {"CreationDate": datetime.fromtimestamp(0, UTC)},
    "png": {},
}


def new_figure(width: float = style.PAGE_WIDTH, height: float | None = None,
               ncols: int = 1, nrows: int = 1, **kw: Any) -> tuple[Figure, Any]:
    """A figure in the tenstack style, on its own Agg canvas (not pyplot's).

    ``kw`` goes to :meth:`Figure.subplots` (e.g. ``gridspec_kw``).
    """
    height = width * 0.45 if height is None else height
    with style.use():
        fig = Figure(figsize=(width, height))
        FigureCanvasAgg(fig)
        axes = fig.subplots(nrows, ncols, **kw)
    return fig, axes


def render(fig: Figure, formats: Sequence[str] = ("png", "pdf")) -> dict[str, bytes]:
    """The figure as the bytes of each format, with :data:`METADATA` (nothing written)."""
    out = {}
    with style.use():
        for fmt in formats:
            buf = io.BytesIO()
            fig.savefig(buf, format=fmt, metadata=dict(METADATA.get(fmt, {})))
            out[fmt] = buf.getvalue()
    return out


def save(fig: Figure, stem: str | os.PathLike[str],
         formats: Sequence[str] = ("png", "pdf")) -> list[Path]:
    """Write ``stem.png``, ``stem.pdf``, ... atomically, with :data:`METADATA`.

    Returns the paths.
    """
    return [atomic_write(f"{os.fspath(stem)}.{fmt}", data)
            for fmt, data in render(fig, formats).items()]


def draw_segment(ax: Axes, pts: Mapping[str, FloatArray], color: str = style.SEGMENT_COLORS[0],
                 name: str | None = None, labels: bool = False, alpha: float = 1.0,
                 cables: bool = True) -> None:
    """One segment from its (world) points: plates, spine, cables/springs.

    ``labels`` writes the point names of the paper (A0, A1, ... D2), with
    ``name`` used as a subscript-free prefix where several segments are drawn.
    """
    p = {k: np.asarray(v, dtype=float) for k, v in pts.items()}
    kw: dict[str, Any] = {"alpha": alpha, "solid_capstyle": "round"}
    ax.plot(*np.array([p["a1"], p["a2"]]).T, color=style.PLATE_COLOR,
            lw=style.LINE_WIDTH * 1.8, **kw)
    ax.plot(*np.array([p["d1"], p["d2"]]).T, color=color, lw=style.LINE_WIDTH * 1.8, **kw)
    ax.plot(*np.array([p["a0"], p["b0"], p["c0"], p["d0"]]).T, color=style.SPINE_COLOR,
            lw=style.LINE_WIDTH, marker="o", ms=style.MARKER_SIZE * 0.8,
            mfc="white", **kw)
    if cables:
        for (u, v), c in zip((("a1", "d1"), ("a2", "d2")), style.CABLE_COLORS, strict=True):
            ax.plot(*np.array([p[u], p[v]]).T, color=c, lw=style.THIN, ls="-", **kw)
    if labels:
        for k, xy in p.items():
            if k == "a0" and np.allclose(p["a0"], p["b0"]):
                continue
            text = k.upper() if name is None else f"{k.upper()}{name}"
            ax.annotate(text, (float(xy[0]), float(xy[1])), xytext=(3, 3),
                        textcoords="offset points",
                        fontsize=style.FONT_SIZE - 2, color=style.SPINE_COLOR, alpha=alpha)


def draw_stack(ax: Axes, stack: Stack, alphas: Sequence[float] | FloatArray,
               labels: bool = False, alpha: float = 1.0, names: bool = True) -> None:
    """The whole stack at joint angles ``alphas`` (one per segment)."""
    pts = world_points(stack, np.asarray(alphas, dtype=float))
    seg_names = segment_names(stack.n)
    for i, p in enumerate(pts):
        draw_segment(ax, p, style.SEGMENT_COLORS[i % len(style.SEGMENT_COLORS)],
                     name=seg_names[i] if stack.n > 1 else None, labels=labels, alpha=alpha)
        if names and not labels:
            mid = 0.5 * (p["a0"] + p["d0"])
            ax.annotate(seg_names[i], (float(mid[0]), float(mid[1])), xytext=(6, 0),
                        textcoords="offset points",
                        fontsize=style.FONT_SIZE, fontweight="bold",
                        color=style.SEGMENT_COLORS[i % len(style.SEGMENT_COLORS)], alpha=alpha)
    ax.set_aspect("equal")


def energy_curve(ax: Axes, segment: Segment, springs: Springs, samples: int = 801,
                 margin: float = 0.15, alpha_sing: float | None = None,
                 label: str | None = None) -> tuple[FloatArray, FloatArray]:
    """E(alpha) (eq. 11) over [-(1+margin) a_s, (1+margin) a_s], singular limits dashed.

    Returns the sampled (alpha, E) so callers can mark points on the curve.
    """
    a_s = singularities(segment).alpha_sing if alpha_sing is None else alpha_sing
    span = (1 + margin) * (a_s if a_s > 0 else math.pi / 2)
    x = np.linspace(-span, span, samples)
    e = energy(segment, springs, x)
    ax.plot(x, e, color=style.SEGMENT_COLORS[0], label=label)
    mark_singular_limits(ax, a_s)
    ax.set_xlabel(r"$\alpha$ [rad]")
    ax.set_ylabel(rf"$E$ [{style.ENERGY_UNIT_TEX}]")
    return x, e


def mark_singular_limits(ax: Axes, alpha_sing: float, vertical: bool = True) -> None:
    """Dashed lines at +-alpha_sing."""
    for s in (-1, 1):
        if vertical:
            ax.axvline(s * alpha_sing, color=style.SINGULAR_COLOR, ls=style.SINGULAR_DASH,
                       lw=style.THIN)
        else:
            ax.axhline(s * alpha_sing, color=style.SINGULAR_COLOR, ls=style.SINGULAR_DASH,
                       lw=style.THIN)


def fit_limits(ax: Axes, xy: Iterable[FloatArray], pad: float = 0.08) -> None:
    """Equal-aspect limits that hold every point in ``xy`` with a margin."""
    pts = np.concatenate([np.asarray(v, dtype=float).reshape(-1, 2) for v in xy])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = float(max(hi - lo)) or 1.0
    mid = 0.5 * (lo + hi)
    half = 0.5 * span * (1 + 2 * pad)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_aspect("equal")


def same_scale(axes: Sequence[Axes], groups: Sequence[Sequence[FloatArray]],
               pad: float = 0.08) -> None:
    """Centre each panel on its own points, with one common scale for all.

    The several-panel sibling of :func:`fit_limits`: ``groups[i]`` are the
    points shown in ``axes[i]``.
    """
    boxes = []
    for pts in groups:
        xy = np.concatenate([np.asarray(v, dtype=float).reshape(-1, 2) for v in pts])
        boxes.append((xy.min(axis=0), xy.max(axis=0)))
    span = max(float(max(hi - lo)) for lo, hi in boxes) or 1.0
    half = 0.5 * span * (1 + 2 * pad)
    for ax, (lo, hi) in zip(axes, boxes, strict=True):
        mid = 0.5 * (lo + hi)
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_aspect("equal")


def label_points(ax: Axes, pts: Mapping[str, FloatArray], fan: bool = True) -> None:
    """The paper's point names; points that coincide share one label ("A1 = D1").

    ``fan`` pushes labels away from the centre of the drawing (folded poses);
    otherwise every label sits up and to the right of its point.
    """
    groups: list[tuple[FloatArray, list[str]]] = []
    for k, xy in pts.items():
        v = np.asarray(xy, dtype=float)
        for g in groups:
            if np.allclose(g[0], v, atol=1e-9):
                g[1].append(k.upper())
                break
        else:
            groups.append((v, [k.upper()]))
    # push each label away from the centre of the drawing, so labels of
    # neighbouring points fan out instead of piling up
    centre = np.mean([g[0] for g in groups], axis=0)
    scale = max(float(np.max(np.ptp([g[0] for g in groups], axis=0))), 1e-12)
    for xy, names in groups:
        d = (xy - centre) / scale
        n = float(np.hypot(*d))
        u = d / n if fan and n > 0.05 else np.array([0.7, 0.7])
        ax.annotate(" = ".join(names), (float(xy[0]), float(xy[1])),
                    xytext=(7 * float(u[0]), 7 * float(u[1])), textcoords="offset points",
                    ha="left" if u[0] > 0.3 else ("right" if u[0] < -0.3 else "center"),
                    va="bottom" if u[1] > 0.3 else ("top" if u[1] < -0.3 else "center"),
                    fontsize=style.FONT_SIZE - 2, color=style.SPINE_COLOR)


def draw_spring(ax: Axes, p: FloatArray, q: FloatArray, width: float, offset: float = 0.0,
                color: str = style.SPINE_COLOR, coils: int = 7, alpha: float = 1.0) -> None:
    """A spring from ``p`` to ``q`` as a zigzag of ``coils`` turns and ``width``,
    straight for the first and last fifth, drawn ``offset`` to the left of the
    line p -> q (beside a cable on the same line, so both stay visible)."""
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    d = q - p
    length = float(np.hypot(*d))
    if length == 0.0:
        return
    u = d / length
    n = np.array([-u[1], u[0]])
    t = np.concatenate([[0.0, 0.2], np.linspace(0.2, 0.8, 2 * coils + 1)[1:-1], [0.8, 1.0]])
    side = np.zeros_like(t)
    side[2:-2] = np.where(np.arange(len(t) - 4) % 2 == 0, 0.5, -0.5) * width
    xy = p + np.outer(t * length, u) + np.outer(side + offset, n)
    ax.plot(xy[:, 0], xy[:, 1], color=color, lw=style.THIN * 0.9, alpha=alpha,
            solid_joinstyle="miter")


def scale_bar(ax: Axes, origin: Sequence[float], length: float, label: str) -> None:
    """A horizontal scale bar of ``length`` (data units) from ``origin``, labelled below."""
    x, y = float(origin[0]), float(origin[1])
    ax.plot([x, x + length], [y, y], color=style.SPINE_COLOR, lw=style.LINE_WIDTH,
            solid_capstyle="butt")
    for end in (x, x + length):
        ax.plot([end, end], [y - 0.02 * length, y + 0.02 * length], color=style.SPINE_COLOR,
                lw=style.THIN)
    ax.annotate(label, (x + length / 2, y), xytext=(0, -4), textcoords="offset points",
                ha="center", va="top", fontsize=style.FONT_SIZE - 2, color=style.SPINE_COLOR)


def frame_arrows(ax: Axes, origin: Sequence[float], length: float,
                 names: tuple[str, str] = ("$x_0$", "$y_0$")) -> None:
    """A right-handed frame's x and y axes as arrows of ``length`` from ``origin``."""
    o = np.asarray(origin, dtype=float)
    for k, (vec, name) in enumerate(zip(((1.0, 0.0), (0.0, 1.0)), names, strict=True)):
        tip = o + length * np.asarray(vec)
        ax.annotate("", (float(tip[0]), float(tip[1])), (float(o[0]), float(o[1])),
                    arrowprops={"arrowstyle": "-|>", "color": style.SPINE_COLOR,
                               "lw": style.THIN, "shrinkA": 0, "shrinkB": 0})
        ax.annotate(name, (float(tip[0]), float(tip[1])), xytext=(3, 0) if k == 0 else (0, 3),
                    textcoords="offset points", ha="left" if k == 0 else "center",
                    va="center" if k == 0 else "bottom", fontsize=style.FONT_SIZE - 2,
                    color=style.SPINE_COLOR)


def pareto_figure(front: Mapping[str, FloatArray]) -> Figure:
    """The Pareto front of (alpha_sing up, E_t down): each non-dominated design,
    coloured by its l1 when l1 varies along the front."""
    a = np.asarray(front["alpha_sing"], dtype=float)
    e = np.asarray(front["total_energy"], dtype=float)
    fig, ax = new_figure(style.COLUMN_WIDTH * 1.4, style.COLUMN_WIDTH)
    with style.use():
        ax.step(a, e, where="post", color=style.SINGULAR_COLOR, lw=style.THIN, zorder=1)
        l1 = front.get("l1")
        if l1 is not None and np.ptp(l1) > 0:
            sc = ax.scatter(a, e, c=l1, cmap=style.COLORMAP, s=14, zorder=2)
            fig.colorbar(sc, ax=ax, label="$l_1$")
        else:
            ax.scatter(a, e, color=style.SEGMENT_COLORS[0], s=14, zorder=2)
        ax.set_xlabel(r"$\alpha_{sing}$ [rad]")
        ax.set_ylabel(f"$E_t$ [{style.ENERGY_UNIT_TEX} rad]")
        ax.set_title(f"Pareto front: {a.size} designs", fontsize=style.FONT_SIZE)
        fig.tight_layout()
    return fig


def axes_off(ax: Axes) -> None:
    """No grid, ticks or spines: a drawing, not a plot."""
    ax.grid(False)
    ax.set_xticks([])
    ax.set_yticks([])
    for side in ("left", "bottom", "top", "right"):
        ax.spines[side].set_visible(False)


# ------------------------------------------------- stack statics (issue 4)

def _stack_poses(ax: Axes, stack: Stack, alphas: FloatArray, count: int) -> list[FloatArray]:
    """Draw up to ``count`` poses, evenly spaced, faded to full; returns their points."""
    good = np.flatnonzero(np.all(np.isfinite(alphas), axis=1))
    if not len(good):
        return []
    picks = good[np.unique(np.linspace(0, len(good) - 1, min(count, len(good))).round()
                           .astype(int))]
    xy = []
    for k, i in enumerate(picks):
        fade = 0.25 + 0.75 * (k + 1) / len(picks)
        draw_stack(ax, stack, alphas[i], alpha=fade, names=k == len(picks) - 1)
        xy += [v for p in world_points(stack, alphas[i]) for v in p.values()]
    return xy


def trajectory_figure(stack: Stack, traj: Trajectory, poses: int = 6,
                      units: Units | None = None) -> Figure:
    """A trajectory of equilibria (:func:`tenstack.statics.trajectory`).

    Left: the stack at evenly spaced steps and the tip path, snap-throughs as
    arrows. Middle: joint angles per step with each segment's +-alpha_sing
    dashed. Right: cable tensions (and cable lengths for length control).
    ``units``: a design file's, stated on the axes (None: dimensionless).
    """
    u = units or Units()
    fig, axes = new_figure(style.PAGE_WIDTH, style.PAGE_WIDTH * 0.36, ncols=3,
                           gridspec_kw={"width_ratios": [1.1, 1, 1]})
    with style.use():
        ax = axes[0]
        xy = _stack_poses(ax, stack, traj.alphas, poses)
        tips = traj.tips[:, :2]
        ax.plot(tips[:, 0], tips[:, 1], color=style.PATH_COLOR, lw=style.THIN, label="tip path")
        for s in traj.snaps:
            ax.annotate("", xy=s.tip_after[:2], xytext=s.tip_before[:2],
                        arrowprops={"arrowstyle": "->", "color": style.UNSTABLE_COLOR,
                                    "lw": style.THIN})
        if xy:
            fit_limits(ax, [*xy, tips[np.all(np.isfinite(tips), axis=1)]])
        ax.set_title("poses and tip path")
        ax.set_xlabel(u.label("x", "length"))
        ax.set_ylabel(u.label("y", "length"))
        steps = np.arange(len(traj.commands))
        ax = axes[1]
        alpha_sing = [singularities(seg).alpha_sing for seg in stack.segments]
        for i, name in enumerate(segment_names(stack.n)):
            c = style.segment_color(i)
            ax.plot(steps, traj.alphas[:, i], color=c, label=rf"$\alpha_{name}$")
            for sgn in (-1, 1):
                ax.axhline(sgn * alpha_sing[i], color=c, ls=style.SINGULAR_DASH, lw=style.THIN,
                           alpha=0.6)
        for s in traj.snaps:
            ax.axvline(s.step - 1 + s.s, color=style.UNSTABLE_COLOR, lw=style.THIN, ls=":")
        for e in traj.events:  # contact onsets solid, releases dash-dotted
            ax.axvline(e.step - 1 + e.s, color=style.PATH_COLOR, lw=style.THIN,
                       ls="-" if e.kind == "onset" else "-.", alpha=0.5)
        unstable = ~traj.stable & traj.ok
        if unstable.any():
            ax.plot(steps[unstable], traj.alphas[unstable, 0], "x", color=style.UNSTABLE_COLOR)
        ax.set_xlabel("step")
        ax.set_ylabel(r"$\alpha$ [rad]")
        ax.set_title(r"joint angles ($\pm\alpha_{sing}$ dashed)")
        ax.legend(frameon=False, loc="best")
        ax = axes[2]
        for j, (name, c) in enumerate(zip(("left", "right"), style.CABLE_COLORS, strict=True)):
            ax.plot(steps, traj.tensions[:, j], color=c, label=f"tension {name}")
            if traj.mode == "length":
                ax.plot(steps, traj.lengths[:, j], color=c, ls="--", lw=style.THIN,
                        label=f"length {name}")
        for s in traj.snaps:
            ax.axvline(s.step - 1 + s.s, color=style.UNSTABLE_COLOR, lw=style.THIN, ls=":")
        ax.set_xlabel("step")
        if not u.dimensionless:
            ax.set_ylabel(u.label("tension", "force") + ("" if traj.mode == "tension" else
                                                         ", " + u.label("length", "length")))
        ax.set_title("cables" + (" (tension control)" if traj.mode == "tension"
                                 else " (length control)"))
        ax.legend(frameon=False, loc="best")
        fig.tight_layout()
    return fig


def workspace_figure(stack: Stack, ws: Workspace, units: Units | None = None) -> Figure:
    """A workspace (:func:`tenstack.statics.workspace`).

    Left: tip positions at stable equilibria coloured by the tip orientation
    theta, the stack at home and at the grid corners. Right: theta over the
    command grid (white: no stable equilibrium). ``units`` as trajectory_figure.
    """
    u = units or Units()
    fig, axes = new_figure(style.PAGE_WIDTH, style.PAGE_WIDTH * 0.42, ncols=2)
    with style.use():
        ax = axes[0]
        ok = ws.stable
        tips = ws.tips[ok]
        n1, n2 = ok.shape
        corners = [(0, 0), (n1 - 1, 0), (0, n2 - 1), (n1 - 1, n2 - 1)]
        xy: list[FloatArray] = []
        home = np.zeros(stack.n)
        draw_stack(ax, stack, home, alpha=0.3, names=False)
        xy += [v for p in world_points(stack, home) for v in p.values()]
        for i, j in corners:
            if ok[i, j]:
                draw_stack(ax, stack, ws.alphas[i, j], alpha=0.45, names=False)
                xy += [v for p in world_points(stack, ws.alphas[i, j]) for v in p.values()]
        if len(tips):
            sc = ax.scatter(tips[:, 0], tips[:, 1], c=tips[:, 2], s=3, cmap=style.COLORMAP,
                            zorder=3, linewidths=0)
            fig.colorbar(sc, ax=ax, label=r"tip orientation $\theta$ [rad]", shrink=0.8)
            xy.append(tips[:, :2])
        fit_limits(ax, xy)
        ax.set_title(f"tip workspace ({int(ok.sum())} stable of {ok.size})")
        ax.set_xlabel(u.label("x", "length"))
        ax.set_ylabel(u.label("y", "length"))
        ax = axes[1]
        g1, g2 = ws.grid
        theta = np.where(ok, ws.tips[..., 2], np.nan)
        im = ax.pcolormesh(g2, g1, theta, cmap=style.COLORMAP, shading="nearest")
        fig.colorbar(im, ax=ax, label=r"$\theta$ [rad]", shrink=0.8)
        what = "tension" if ws.mode == "tension" else "commanded length"
        kind: Kind = "force" if ws.mode == "tension" else "length"
        ax.set_xlabel(u.label(f"right {what}", kind))
        ax.set_ylabel(u.label(f"left {what}", kind))
        ax.set_title("tip orientation over the commands")
        ax.grid(False)
        fig.tight_layout()
    return fig


def hysteresis_figure(loop: HysteresisLoop, units: Units | None = None) -> Figure:
    """The hysteresis loop of a command cycle (:func:`tenstack.statics.hysteresis.hysteresis`):
    tip angle and tip position against the command, loading solid, unloading dashed
    (``units`` as trajectory_figure)."""
    u = units or Units()
    fig, axes = new_figure(style.PAGE_WIDTH, style.PAGE_WIDTH * 0.36, ncols=2)
    label = "tension" if loop.mode == "tension" else "commanded length"
    kind: Kind = "force" if loop.mode == "tension" else "length"
    turn = np.arange(len(loop.loading)) == int(loop.loading.sum()) - 1
    up, down = loop.loading, ~loop.loading | turn  # the turning point on both branches
    with style.use():
        for ax, y, name in ((axes[0], loop.tip[:, 2], r"tip angle $\theta$ [rad]"),
                            (axes[1], loop.tip[:, 0], u.label("tip x", "length"))):
            ax.plot(loop.commands[up], y[up], color=style.CABLE_COLORS[0], label="loading")
            ax.plot(loop.commands[down], y[down], color=style.CABLE_COLORS[1], ls="--",
                    label="unloading")
            ax.set_xlabel(u.label(f"{loop.cable} cable {label}", kind))
            ax.set_ylabel(name)
        energy = u.suffix("energy")
        length = u.suffix("length")
        axes[0].set_title(f"width {loop.width_angle:.4g} rad, dissipated "
                          f"{loop.total_dissipated:.4g}{energy}")
        axes[1].set_title(f"tip position (width {loop.width_position:.4g}{length})")
        axes[0].legend(frameon=False, loc="best")
    return fig


def friction_fit_figure(tensions: FloatArray, columns: Sequence[str], measured: FloatArray,
                        predicted: FloatArray, mu: float, units: Units | None = None) -> Figure:
    """Measured bends (points) and the fitted model (lines) against the larger tension
    (``units`` as trajectory_figure)."""
    u = units or Units()
    fig, ax = new_figure(style.PAGE_WIDTH * 0.5, style.PAGE_WIDTH * 0.36)
    t = tensions.max(axis=1)
    order = np.argsort(t, kind="stable")
    with style.use():
        for c, name in enumerate(columns):
            color = style.segment_color(c)
            ax.plot(t, measured[:, c], "o", ms=3, color=color, label=f"{name} measured")
            ax.plot(t[order], predicted[order, c], color=color, lw=style.THIN,
                    label=f"model, mu = {mu:.4g}")
        ax.set_xlabel(u.label("actuator tension", "force"))
        ax.set_ylabel("bend [rad]")
        ax.legend(frameon=False, loc="best")
    return fig
