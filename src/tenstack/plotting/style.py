"""The one plotting style of tenstack: colours, line widths, fonts, sizes.

Every figure -- paper reproduction, animations, the explorer -- takes its look
from here, so a change here changes them all. Backend-neutral data plus a
matplotlib rc context; the plotly backend reads the same constants.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

#: Colour of each segment of a stack, base first (A, B, C, ...).
SEGMENT_COLORS = ("#1f4e79", "#2e7d32", "#b35900", "#6a1b9a", "#00838f")
#: Loop 1 (left cable/spring a1d1) and loop 2 (right, a2d2).
CABLE_COLORS = ("#c62828", "#1565c0")
SPINE_COLOR = "#222222"
PLATE_COLOR = "#555555"
SINGULAR_COLOR = "#9e9e9e"
HOME_COLOR = "#bdbdbd"
ACCENT = "#e65100"
#: The paper's Fig. 4: l1 in black, l2 in blue.
L1_COLOR = "#000000"
L2_COLOR = "#1565c0"
BAND_ALPHA = 0.18

#: The unit of every spring energy shown: E = k (rho - l0)^2 / 2 (eq. 11), with k
#: a stiffness (force per length) and l a length, so E is in k l^2.
ENERGY_UNIT = "k·l²"
ENERGY_UNIT_TEX = r"$k\,l^2$"

LINE_WIDTH = 1.6
THIN = 0.9
MARKER_SIZE = 4.0
FONT_FAMILY = "DejaVu Sans"
FONT_SIZE = 9.0

#: Figure widths in inches: one column and full page of a two-column paper.
COLUMN_WIDTH = 3.5
PAGE_WIDTH = 7.2
DPI = 200

#: Line style of singular limits (matplotlib dash spec; the plotly backend maps it).
SINGULAR_DASH = (0, (4, 2))

#: Colour map of design-space maps (alpha_sing heat maps): a perceptually
#: uniform one, readable in grey; matplotlib name and its plotly equivalent.
COLORMAP = "viridis"
PLOTLY_COLORSCALE = "Viridis"
#: Verdict colours (stable / unstable) for badges and markers.
STABLE_COLOR = "#2e7d32"
UNSTABLE_COLOR = "#c62828"
#: Colour of a traced path (the stack's tip) and of the current point on a curve.
PATH_COLOR = ACCENT


def rc() -> dict[str, Any]:
    """matplotlib rcParams of the tenstack style."""
    return {
        "font.family": FONT_FAMILY,
        "font.size": FONT_SIZE,
        "axes.titlesize": FONT_SIZE + 1,
        "axes.labelsize": FONT_SIZE,
        "legend.fontsize": FONT_SIZE - 1,
        "xtick.labelsize": FONT_SIZE - 1,
        "ytick.labelsize": FONT_SIZE - 1,
        "lines.linewidth": LINE_WIDTH,
        "lines.markersize": MARKER_SIZE,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "axes.grid": True,
        "grid.alpha": 0.25,
        "figure.dpi": 100,
        "savefig.dpi": DPI,
        "savefig.bbox": "tight",
        "pdf.fonttype": 42,  # embed TrueType: editable text in the PDF
        "svg.fonttype": "none",
        "axes.prop_cycle": _cycler(),
    }


def _cycler() -> Any:
    from cycler import cycler

    return cycler(color=list(SEGMENT_COLORS))


@contextmanager
def use() -> Iterator[None]:
    """Context in which matplotlib draws in the tenstack style."""
    import matplotlib

    with matplotlib.rc_context(rc()):  # type: ignore[arg-type]
        yield


def segment_color(i: int) -> str:
    return SEGMENT_COLORS[i % len(SEGMENT_COLORS)]
