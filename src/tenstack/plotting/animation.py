"""Animations (matplotlib) built on the primitives of :mod:`tenstack.plotting.mpl`.

Two animations, both in the one tenstack style (:mod:`tenstack.plotting.style`):

* :func:`segment_animation` -- one segment sweeping its joint angle alpha
  between its singular limits -alpha_sing and +alpha_sing (section 3), with
  the spring energy E(alpha) of eq. (11) drawn beside it and the current point
  moving on the curve (section 4);
* :func:`stack_animation` -- the stack following a command trajectory
  computed by :func:`tenstack.statics.trajectory` (cable tensions or cable
  lengths), the tip path traced, and the commands shown beside it.

An :class:`Animation` is a figure plus a function drawing frame ``i``; it
renders single frames (:meth:`Animation.frame`, for tests and previews) and
writes GIF (Pillow, always available) or MP4 (ffmpeg, only when installed)
through a temporary file and a rename (:meth:`Animation.save`).
"""

from __future__ import annotations

import math
import os
import shutil
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib
import numpy as np
from matplotlib import animation as mpl_animation
from matplotlib.figure import Figure
from numpy.typing import NDArray

from tenstack.analysis.energy import energy, energy_report
from tenstack.analysis.singularity import singularities
from tenstack.io.atomic import atomic_path
from tenstack.kinematics.chain import world_points
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack, segment_names
from tenstack.plotting import mpl, style

if TYPE_CHECKING:
    from tenstack.statics import Trajectory

#: Default frame count: a multiple of 4, so the sweep passes exactly through
#: 0, +alpha_sing, 0 and -alpha_sing.
DEFAULT_FRAMES = 96
DEFAULT_FPS = 24
#: Default frame size in pixels (width, height) and the resolution fonts are set for.
DEFAULT_SIZE = (960, 420)
DPI = 120

FORMATS = (".gif", ".mp4")
#: The most frames an animation may have (7 minutes at 24 fps): each frame is
#: drawn and encoded, and a stack's frame is an equilibrium computed first.
MAX_FRAMES = 10_000


def ffmpeg_available() -> bool:
    """True when matplotlib can find ffmpeg (needed for MP4 only)."""
    return bool(mpl_animation.writers.is_available("ffmpeg")) or shutil.which("ffmpeg") is not None


def _rc() -> Any:
    # The style's "tight" bounding box would let the frame size vary from frame
    # to frame, which movie writers refuse: animations use the fixed canvas.
    return {"savefig.bbox": "standard"}


@dataclass
class Animation:
    """A figure and a function that draws frame ``i`` on it (0 <= i < frames)."""

    figure: Figure
    frames: int
    fps: int
    draw: Callable[[int], None]

    def frame(self, i: int) -> NDArray[np.uint8]:
        """Frame ``i`` rendered to an RGB array of shape (height, width, 3)."""
        if not 0 <= i < self.frames:
            raise ValueError(f"frame must lie in [0, {self.frames}), got {i!r}")
        with style.use(), matplotlib.rc_context(_rc()):
            self.draw(i)
            self.figure.canvas.draw()
            rgba = np.asarray(self.figure.canvas.buffer_rgba())  # type: ignore[attr-defined]
        return np.array(rgba[..., :3])

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write a GIF or MP4 (by suffix) atomically: render to a temp file, rename.

        MP4 needs ffmpeg; without it a ``ValueError`` says so and nothing is written.
        """
        p = Path(path)
        suffix = p.suffix.lower()
        writer: mpl_animation.AbstractMovieWriter
        if suffix == ".gif":
            writer = mpl_animation.PillowWriter(fps=self.fps)
        elif suffix == ".mp4":
            if not ffmpeg_available():
                raise ValueError("writing MP4 needs ffmpeg, which was not found; write a .gif")
            # yuv420p + even sizes: the MP4 plays in browsers and common players
            writer = mpl_animation.FFMpegWriter(fps=self.fps, codec="libx264",
                                                extra_args=["-pix_fmt", "yuv420p"])
        else:
            raise ValueError(f"animation file must end in .gif or .mp4, got {p.name!r}")
        # the writers pick the format by the file's ending: the temporary file keeps it
        with atomic_path(p, suffix=suffix) as tmp, style.use(), \
                matplotlib.rc_context(_rc()), writer.saving(self.figure, tmp, dpi=self.figure.dpi):
            for i in range(self.frames):
                self.draw(i)
                writer.grab_frame()
        return p

    def close(self) -> None:
        """Release the figure (matplotlib keeps figures alive otherwise)."""
        import matplotlib.pyplot as plt

        plt.close(self.figure)


def check_frames(frames: object, name: str = "frames") -> int:
    """A frame count in [2, :data:`MAX_FRAMES`], or ``ValueError`` naming ``name``."""
    if isinstance(frames, bool) or not isinstance(frames, int | np.integer) \
            or not 2 <= frames <= MAX_FRAMES:
        raise ValueError(f"{name} must be a whole number in [2, {MAX_FRAMES:,}], got {frames!r}")
    return int(frames)


def _check(frames: int, fps: int, size: Sequence[int]) -> tuple[int, int, tuple[int, int]]:
    check_frames(frames)
    if isinstance(fps, bool) or not isinstance(fps, (int, np.integer)) or not 1 <= fps <= 120:
        raise ValueError(f"fps must be a whole number in [1, 120], got {fps!r}")
    if len(size) != 2 or any(not (16 <= int(v) <= 4096) for v in size):
        raise ValueError(f"size must be two pixel counts in [16, 4096], got {tuple(size)!r}")
    # even pixel counts: H.264 needs them, and GIFs do not mind
    w, h = (int(v) + int(v) % 2 for v in size)
    return int(frames), int(fps), (w, h)


def sweep(alpha_sing: float, frames: int, reach: float = 1.0) -> NDArray[np.float64]:
    """The joint angles of the sweep: a triangle wave 0 -> +a -> 0 -> -a -> 0.

    ``a = reach * alpha_sing``; constant speed, so successive frames always
    differ, and the loop closes (the frame after the last is the first).
    """
    u = np.arange(frames) / frames
    tri = (2 / math.pi) * np.arcsin(np.sin(2 * math.pi * u))
    return np.asarray(reach * alpha_sing * tri)


def _margins(fig: Figure, w: int, h: int) -> None:
    """Fixed margins in pixels (room for the tick labels and titles at any size).

    A layout engine would move the axes as the per-frame texts change.
    """
    fig.subplots_adjust(left=12 / w, right=1 - 12 / w, bottom=min(0.4, 58 / h),
                        top=max(0.6, 1 - 40 / h), wspace=0.25)


def _radian_ticks(ax: Any, alpha_sing: float) -> None:
    """An axis of alpha in radians, ticks spaced to the range shown (radians, as
    everywhere else in tenstack)."""
    from matplotlib.ticker import MultipleLocator

    step = 0.5 if alpha_sing > 1.0 else 0.25 if alpha_sing > 0.4 else 0.1
    ax.xaxis.set_major_locator(MultipleLocator(step))
    ax.set_xlabel(r"$\alpha$ [rad]")


_BEYOND = r"  beyond $\alpha_\mathrm{sing}$"


class _Scratch:
    """Artists drawn for one frame, removed before the next (the rest stays)."""

    def __init__(self) -> None:
        self._artists: list[Any] = []

    def clear(self) -> None:
        for a in self._artists:
            a.remove()
        self._artists = []

    def collect(self, ax: Any, draw: Callable[[], None]) -> None:
        before = set(ax.lines) | set(ax.texts) | set(ax.collections)
        draw()
        after = list(ax.lines) + list(ax.texts) + list(ax.collections)
        self._artists += [a for a in after if a not in before]


def segment_animation(segment: Segment, springs: Springs | None = None, *,
                      frames: int = DEFAULT_FRAMES, fps: int = DEFAULT_FPS,
                      size: Sequence[int] = DEFAULT_SIZE, reach: float = 1.0) -> Animation:
    """One segment sweeping alpha in [-alpha_sing, +alpha_sing] beside E(alpha).

    Left: the segment to scale (section 2, eqs. 2-5) with its home pose
    ghosted. Right: E(alpha) of eq. (11) with the singular limits +-alpha_sing
    (section 3) dashed and the current point moving on the curve. ``reach``
    scales the amplitude (1 = up to the singular limits themselves).
    """
    frames, fps, (w, h) = _check(frames, fps, size)
    if not (math.isfinite(reach) and 0 < reach <= 1):
        raise ValueError(f"reach must lie in (0, 1], got {reach!r}")
    springs = Springs() if springs is None else springs
    report = energy_report(segment, springs)
    a_s = report.alpha_sing
    if a_s <= 0:
        raise ValueError("alpha_sing = 0: the home pose is singular, the segment has no "
                         "travel to sweep")
    alphas = sweep(a_s, frames, reach)
    all_pts = segment.points(np.concatenate([alphas, [0.0]]))
    e_now = energy(segment, springs, alphas)

    with style.use():
        fig, (ax_m, ax_e) = mpl.new_figure(w / DPI, h / DPI, ncols=2,
                                            gridspec_kw={"width_ratios": [1, 1.25]})
        fig.set_dpi(DPI)
        _margins(fig, w, h)
        mpl.draw_segment(ax_m, segment.points(0.0), color=style.HOME_COLOR, alpha=0.35,
                         cables=False)
        mpl.fit_limits(ax_m, all_pts.values())
        ax_m.set_xticks([])
        ax_m.set_yticks([])
        ax_m.grid(False)
        for side in ("left", "bottom"):
            ax_m.spines[side].set_visible(False)
        mpl.energy_curve(ax_e, segment, springs, alpha_sing=a_s)
        _radian_ticks(ax_e, a_s)
        verdict = ("stable to ±" + r"$\alpha_\mathrm{sing}$" if report.stable_up_to_singularity
                   else f"home {report.home}" if report.home != "stable"
                   else "not stable to the limits")
        ax_e.set_title(rf"$\alpha_\mathrm{{sing}}$ = {a_s:.4f} rad,  " + verdict, loc="left")
        (marker,) = ax_e.plot([], [], "o", color=style.ACCENT, ms=style.MARKER_SIZE * 2,
                              zorder=5)
        cursor = ax_e.axvline(0.0, color=style.ACCENT, lw=style.THIN, alpha=0.5)
        title = ax_m.set_title("", loc="left", fontsize=style.FONT_SIZE - 1)
    scratch = _Scratch()
    rho1, rho2 = segment.rho(alphas, 1), segment.rho(alphas, 2)

    def draw(i: int) -> None:
        scratch.clear()
        a = float(alphas[i])
        scratch.collect(ax_m, lambda: mpl.draw_segment(ax_m, segment.points(a), labels=True))
        marker.set_data([a], [float(e_now[i])])
        cursor.set_xdata([a, a])
        title.set_text(rf"$\alpha$ = {a:+.3f} rad  $\rho_1$ = {rho1[i]:.3f}  "
                       rf"$\rho_2$ = {rho2[i]:.3f}")

    return Animation(fig, frames, fps, draw)


def stack_animation(stack: Stack, traj: Trajectory, *, show: str | None = None,
                    fps: int = DEFAULT_FPS, size: Sequence[int] = DEFAULT_SIZE,
                    title: str | None = None) -> Animation:
    """The stack following a command trajectory, one frame per trajectory row.

    ``traj`` comes from :func:`tenstack.statics.trajectory` (quasi-static
    equilibria of the two-cable stack, section 6 of the paper's outlook).
    Left: the stack to scale (frames of :mod:`tenstack.kinematics.chain`) with the home
    pose ghosted and the tip path traced so far. Right: the cable tensions
    (``show="tension"``) or cable lengths (``show="length"``; default: what
    the trajectory commands) along the path, a cursor at the current row,
    snap-throughs marked, unstable rows shaded. Rows without an equilibrium
    keep the last pose and say so.
    """
    rows = len(traj.commands)
    frames, fps, (w, h) = _check(max(rows, 2), fps, size)
    show = traj.mode if show is None else show
    if show not in ("tension", "length"):
        raise ValueError(f"show must be 'tension' or 'length', got {show!r}")
    if not np.any(traj.ok):
        raise ValueError(f"no equilibrium along the command path: {traj.reason}")
    ok = np.asarray(traj.ok, dtype=bool)
    # rows without an equilibrium keep the last pose reached (or the first one)
    last = np.maximum.accumulate(np.where(ok, np.arange(rows), -1))
    last = np.where(last < 0, int(np.argmax(ok)), last)
    alphas = np.asarray(traj.alphas)[last]
    tips = np.asarray(traj.tips)[:, :2]
    values = np.asarray(traj.tensions if show == "tension" else traj.lengths, dtype=float)
    x = np.arange(rows)
    all_pts = [v for p in world_points(stack, alphas[ok]) for v in p.values()]
    all_pts += [v for p in world_points(stack, np.zeros(stack.n)) for v in p.values()]

    with style.use():
        fig, (ax_m, ax_c) = mpl.new_figure(w / DPI, h / DPI, ncols=2,
                                            gridspec_kw={"width_ratios": [1, 1.25]})
        fig.set_dpi(DPI)
        _margins(fig, w, h)
        ghost = world_points(stack, np.zeros(stack.n))
        for p in ghost:
            mpl.draw_segment(ax_m, p, color=style.HOME_COLOR, alpha=0.3, cables=False)
        mpl.fit_limits(ax_m, all_pts)
        ax_m.set_xticks([])
        ax_m.set_yticks([])
        ax_m.grid(False)
        for side in ("left", "bottom"):
            ax_m.spines[side].set_visible(False)
        (path,) = ax_m.plot([], [], color=style.PATH_COLOR, lw=style.LINE_WIDTH, zorder=4)
        (tip,) = ax_m.plot([], [], "o", color=style.PATH_COLOR, ms=style.MARKER_SIZE * 1.6,
                           zorder=5)
        label = "tension" if show == "tension" else "cable length"
        for j, name in enumerate(("left", "right")):
            ax_c.plot(x, values[:, j], color=style.CABLE_COLORS[j], label=f"{name} {label}")
        for i in np.flatnonzero(ok & ~np.asarray(traj.stable, dtype=bool)):
            ax_c.axvspan(i - 0.5, i + 0.5, color=style.UNSTABLE_COLOR, alpha=style.BAND_ALPHA,
                         lw=0)
        for snap in traj.snaps:
            ax_c.axvline(snap.step - 1 + snap.s, color=style.ACCENT, ls=style.SINGULAR_DASH,
                         lw=style.THIN)
        ax_c.set_xlim(-0.5, rows - 0.5)
        ax_c.set_xlabel("step along the command path")
        ax_c.set_ylabel(label)
        ax_c.legend(loc="best", frameon=False)
        ax_c.set_title(title or (f"{traj.mode} control"
                                 + (f", {len(traj.snaps)} snap-through(s)" if traj.snaps
                                    else "")), loc="left")
        cursor = ax_c.axvline(0.0, color=style.SPINE_COLOR, lw=style.THIN, alpha=0.5)
        (marks,) = ax_c.plot([], [], "o", color=style.SPINE_COLOR, ms=style.MARKER_SIZE * 1.4,
                             zorder=5)
        # one line per segment inside the drawing: it never runs into the other panel
        caption = ax_m.text(0.0, 1.0, "", transform=ax_m.transAxes, ha="left", va="top",
                            fontsize=style.FONT_SIZE - 1.5, color=style.SPINE_COLOR,
                            linespacing=1.25, zorder=6)
        status = ax_m.set_title("", loc="left", fontsize=style.FONT_SIZE - 1)
    scratch = _Scratch()
    names = segment_names(stack.n)
    limits = [singularities(seg).alpha_sing for seg in stack.segments]  # section 3

    def draw(i: int) -> None:
        i = min(i, rows - 1)
        scratch.clear()
        scratch.collect(ax_m, lambda: mpl.draw_stack(ax_m, stack, alphas[i]))
        done = ok[: i + 1]
        path.set_data(tips[: i + 1][done, 0], tips[: i + 1][done, 1])
        j = last[i]
        tip.set_data([tips[j, 0]], [tips[j, 1]])
        cursor.set_xdata([i, i])
        marks.set_data([i, i], values[i] if ok[i] else [np.nan, np.nan])
        caption.set_text("\n".join(
            f"α{n} {a:+.3f}" + (_BEYOND if abs(a) > lim else "")
            for n, a, lim in zip(names, alphas[i], limits, strict=True)))
        if not ok[i]:
            status.set_text("no equilibrium for this command")
        else:
            status.set_text(("stable" if traj.stable[i] else "unstable")
                            + " equilibrium, α in rad")

    return Animation(fig, frames, fps, draw)


__all__ = [
    "DEFAULT_FPS",
    "DEFAULT_FRAMES",
    "DEFAULT_SIZE",
    "MAX_FRAMES",
    "Animation",
    "check_frames",
    "ffmpeg_available",
    "segment_animation",
    "stack_animation",
    "sweep",
]
