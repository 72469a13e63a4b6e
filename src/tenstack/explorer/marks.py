"""What the stack drawing marks on top of the stack: contacts and short springs.

:func:`tenstack.plotting.plotly.stack_figure` draws the stack; the explorer
adds, from the statics' result (:mod:`tenstack.statics`):

* each contact point (:class:`~tenstack.statics.Contact`: the point in the
  base frame of A, the world frame of the drawing) as a marker whose hover
  names the bodies, what touches what and the contact force;
* each spring shorter than its free length (``short_springs``), drawn dashed
  over its cable line a_j d_j -- it pushes under the paper's linear law
  (eq. 11), it is slack under the tension-only law -- and the spring law in
  the legend.

Plotly is imported when a mark is made (as in :mod:`~tenstack.explorer.views`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from tenstack.explorer.badges import contact_label
from tenstack.kinematics.chain import world_points
from tenstack.model.stack import Stack, segment_names
from tenstack.statics.contacts import Contact

if TYPE_CHECKING:
    import plotly.graph_objects as go

#: The names of the traces added (tests and hovers find them by name).
CONTACTS_TRACE = "contacts"
SHORT_SPRINGS_TRACE = "springs shorter than l0"
#: What a spring shorter than its free length does, per law (model/springs.py).
SHORT_MEANS = {"linear": "pushes (linear law, eq. 11)", "tension-only": "slack (tension-only law)"}


def law_text(stack: Stack) -> str:
    """The spring law(s) of the stack, as the legend and the title say it."""
    laws = list(dict.fromkeys(k.law for k in stack.springs))
    return " / ".join(laws) if len(laws) > 1 else laws[0]


def contact_hover(contact: Contact) -> str:
    """The hover text of one contact: the bodies, what touches what, the force."""
    force = f"{contact.force:.4g}" if np.isfinite(contact.force) else "n/a"
    return f"{contact_label(contact)}<br>{contact.feature}<br>contact force {force}"


def contact_trace(contacts: Sequence[Contact]) -> go.Scatter:
    """One marker per contact point (an empty trace when nothing touches)."""
    import plotly.graph_objects as go

    from tenstack.plotting import style

    return go.Scatter(
        x=[c.point[0] for c in contacts], y=[c.point[1] for c in contacts],
        name=CONTACTS_TRACE, mode="markers", showlegend=bool(contacts),
        marker={"symbol": "x", "size": 11, "color": style.ACCENT,
                "line": {"width": 1.5, "color": style.SPINE_COLOR}},
        hovertext=[contact_hover(c) for c in contacts], hoverinfo="text")


def short_spring_trace(stack: Stack, alphas: ArrayLike,
                       short: Sequence[Sequence[bool]] | np.ndarray) -> go.Scatter:
    """The springs shorter than their free length, dashed along a_j d_j (world frame).

    ``short[j][i]``: the spring of loop j (0 left a1d1, 1 right a2d2) in
    segment i, as :attr:`tenstack.statics.Equilibrium.short_springs`.
    """
    import plotly.graph_objects as go

    from tenstack.plotting import style

    pts = world_points(stack, np.asarray(alphas, dtype=float))
    names = segment_names(stack.n)
    xs: list[float | None] = []
    ys: list[float | None] = []
    hover: list[str] = []
    for j, ends in enumerate((("a1", "d1"), ("a2", "d2"))):
        for i in range(stack.n):
            if not bool(short[j][i]):
                continue
            what = f"spring {names[i]}{j + 1} shorter than l0: " \
                f"{SHORT_MEANS.get(stack.springs[i].law, stack.springs[i].law)}"
            for end in ends:
                xs.append(float(pts[i][end][0]))
                ys.append(float(pts[i][end][1]))
                hover.append(what)
            xs.append(None)
            ys.append(None)
            hover.append("")
    return go.Scatter(x=xs, y=ys, name=f"{SHORT_SPRINGS_TRACE} ({law_text(stack)} springs)",
                      mode="lines", showlegend=True,
                      line={"color": style.ACCENT, "width": 3.5, "dash": "dot"},
                      hovertext=hover, hoverinfo="text")


def mark_stack(fig: go.Figure, stack: Stack, alphas: ArrayLike, contacts: Sequence[Contact],
               short: Sequence[Sequence[bool]] | np.ndarray) -> go.Figure:
    """``fig`` with the contact markers and the short springs added (in place, returned)."""
    fig.add_trace(short_spring_trace(stack, alphas, short))
    fig.add_trace(contact_trace(contacts))
    return fig


__all__ = ["CONTACTS_TRACE", "SHORT_SPRINGS_TRACE", "contact_hover", "contact_trace",
           "law_text", "mark_stack", "short_spring_trace"]
