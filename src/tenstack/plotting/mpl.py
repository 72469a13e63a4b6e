"""matplotlib backend: drawing primitives and figures in the tenstack style.

Imported lazily (``from tenstack.plotting import mpl``); it selects the
non-interactive Agg backend unless one was chosen already. Every function
takes an ``Axes`` and draws on it, so the paper figures, the animations and
user scripts compose the same pieces.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

if "MPLBACKEND" not in os.environ:  # headless by default: this is a batch tool
    matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from tenstack.energy import Springs, energy
from tenstack.formats import atomic_write
from tenstack.plotting import style
from tenstack.segment import Segment
from tenstack.singularity import singularities
from tenstack.stack import Stack, segment_names, world_points

FloatArray = Any


def new_figure(width: float = style.PAGE_WIDTH, height: float | None = None,
               ncols: int = 1, nrows: int = 1, **kw: Any) -> tuple[Figure, Any]:
    """A figure in the tenstack style (call inside ``style.use()`` for rc settings)."""
    height = width * 0.45 if height is None else height
    with style.use():
        fig, axes = plt.subplots(nrows, ncols, figsize=(width, height), **kw)
    return fig, axes


def save(fig: Figure, stem: str | os.PathLike[str],
         formats: Sequence[str] = ("png", "pdf")) -> list[Path]:
    """Write ``stem.png``, ``stem.pdf``, ... atomically; returns the paths."""
    paths = []
    with style.use():
        for fmt in formats:
            buf = io.BytesIO()
            fig.savefig(buf, format=fmt)
            paths.append(atomic_write(f"{os.fspath(stem)}.{fmt}", buf.getvalue()))
    return paths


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
    """E(alpha) (eq. 9) over [-(1+margin) a_s, (1+margin) a_s], singular limits dashed.

    Returns the sampled (alpha, E) so callers can mark points on the curve.
    """
    a_s = singularities(segment).alpha_sing if alpha_sing is None else alpha_sing
    span = (1 + margin) * (a_s if a_s > 0 else math.pi / 2)
    x = np.linspace(-span, span, samples)
    e = energy(segment, springs, x)
    ax.plot(x, e, color=style.SEGMENT_COLORS[0], label=label)
    mark_singular_limits(ax, a_s)
    ax.set_xlabel(r"$\alpha$ [rad]")
    ax.set_ylabel(r"$E$")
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
