"""Rich displays in Jupyter: a segment, a stack and an equilibrium show themselves.

Load once per notebook::

    %load_ext tenstack

Then a :class:`~tenstack.model.segment.Segment` displays as a drawing at home
and at ±alpha_sing/2 with its singular angle, a :class:`~tenstack.model.stack.Stack`
as a drawing of its home pose, and an :class:`~tenstack.statics.Equilibrium`
as a table of its numbers (an equilibrium does not know its stack: draw it
with :func:`pose`, ``pose(stack, eq)``).

Why an IPython extension and not ``_repr_svg_`` methods on the objects: the
objects live in ``model`` and ``statics``, the drawings in ``plotting``, a
later layer; a method reaching forward would break the one-way imports that
``tests/test_architecture.py`` enforces. Registering formatters from here keeps
the arrows one way, costs a plain ``import tenstack`` nothing (matplotlib loads
only with the extension) and leaves the objects' behaviour outside Jupyter as
it is. Library code changes no process-wide state: only the IPython shell the
extension is loaded into learns the formatters (``%unload_ext`` removes them).
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tenstack.analysis.singularity import singularities
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack, segment_names
from tenstack.statics import Equilibrium

#: Size of a drawing, inches (at 96 dpi in SVG, about 380 x 300 px).
SIZE = (4.0, 3.2)


def _svg(draw: Any) -> str:
    from tenstack.plotting import mpl

    fig, ax = mpl.new_figure(*SIZE)
    draw(ax)
    mpl.axes_off(ax)
    fig.tight_layout()
    return mpl.render(fig, ("svg",))["svg"].decode("utf-8")


def segment_svg(segment: Segment) -> str:
    """The segment at home (solid) and at ±alpha_sing/2 (faint), titled with
    alpha_sing (eq. 9)."""
    from tenstack.plotting import mpl

    a_s = singularities(segment).alpha_sing
    stack = Stack.regular(segment, n=1)

    def draw(ax: Any) -> None:
        for a, alpha in ((-a_s / 2, 0.35), (a_s / 2, 0.35), (0.0, 1.0)):
            mpl.draw_stack(ax, stack, [a], alpha=alpha, names=False)
        ax.set_title(f"alpha_sing = {a_s:.6g} rad", fontsize=9)

    return _svg(draw)


def stack_svg(stack: Stack, alphas: Sequence[float] | None = None) -> str:
    """The stack at ``alphas`` (default: home), segments named A, B, C, ..."""
    from tenstack.plotting import mpl

    a = np.zeros(stack.n) if alphas is None else np.asarray(alphas, dtype=float)

    def draw(ax: Any) -> None:
        mpl.draw_stack(ax, stack, a)
        ax.set_title(f"{stack.n} segments" + ("" if alphas is None else ", alphas "
                                               + ", ".join(f"{x:.3g}" for x in a)),
                     fontsize=9)

    return _svg(draw)


def equilibrium_html(eq: Equilibrium) -> str:
    """The numbers of an equilibrium as an HTML table (radians)."""
    names = segment_names(len(eq.alphas))
    rows = [("success", str(eq.success)), ("reason", eq.reason), ("stable", str(eq.stable)),
            ("mode", eq.mode),
            *((f"alpha {n} [rad]", f"{a:.10g}") for n, a in zip(names, eq.alphas, strict=True)),
            ("tensions (left, right)", ", ".join(f"{t:.10g}" for t in eq.tensions)),
            ("cable lengths (left, right)", ", ".join(f"{x:.10g}" for x in eq.lengths)),
            ("tip x, y, theta", ", ".join(f"{x:.10g}" for x in eq.tip)),
            ("spring energy E", f"{eq.energy:.10g}"), ("feasible", str(eq.feasible))]
    body = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
                   f"<td style='text-align:right'>{html.escape(v)}</td></tr>" for k, v in rows)
    return f"<table><caption>Equilibrium ({html.escape(eq.mode)} control)</caption>{body}</table>"


@dataclass(frozen=True)
class Pose:
    """A stack at joint angles: displays as a drawing in Jupyter."""

    stack: Stack
    alphas: tuple[float, ...]

    def _repr_svg_(self) -> str:
        return stack_svg(self.stack, self.alphas)


def pose(stack: Stack, eq: Equilibrium | Sequence[float]) -> Pose:
    """The stack drawn at an equilibrium's angles (or at given angles)."""
    alphas = eq.alphas if isinstance(eq, Equilibrium) else eq
    return Pose(stack, tuple(float(a) for a in alphas))


#: (MIME type, class, formatter) registered by the extension.
_FORMATTERS: tuple[tuple[str, type, Any], ...] = (
    ("image/svg+xml", Segment, segment_svg),
    ("image/svg+xml", Stack, stack_svg),
    ("text/html", Equilibrium, equilibrium_html),
)


def load_ipython_extension(ipython: Any) -> None:
    """``%load_ext tenstack``: register the displays in this IPython shell."""
    formatters = ipython.display_formatter.formatters
    for mime, cls, func in _FORMATTERS:
        formatters[mime].for_type(cls, func)


def unload_ipython_extension(ipython: Any) -> None:
    """``%unload_ext tenstack``: remove them again."""
    formatters = ipython.display_formatter.formatters
    for mime, cls, _ in _FORMATTERS:
        formatters[mime].pop(cls, None)


__all__ = ["Pose", "equilibrium_html", "load_ipython_extension", "pose", "segment_svg",
           "stack_svg", "unload_ipython_extension"]
