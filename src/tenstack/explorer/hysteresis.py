"""The explorer's eyelet-friction panel (issue 11): a mu slider and the hysteresis loop.

Pure, like :mod:`tenstack.explorer.views`: a design, a number of segments
and a friction coefficient in, the loop figure and its readout out. The left
cable is driven through the tension cycle 0 -> T_max -> 0
(:func:`tenstack.statics.hysteresis.hysteresis`), T_max = k L_home(A) / 2
(half the default range of ``tenstack stack workspace``), in
:data:`LOOP_STEPS` steps each way. The panel's card and callback are in
:mod:`tenstack.explorer.layout` and :mod:`tenstack.explorer.callbacks`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from tenstack.io.designfile import Design

if TYPE_CHECKING:
    import plotly.graph_objects as go

#: The mu slider: 0 .. MU_MAX in steps of MU_STEP (0: the paper's frictionless eyelets).
MU_MAX, MU_STEP = 0.5, 0.01
#: The slider's start where the design file gives no friction (a loop worth looking at).
MU_START = 0.1
#: Commands of the cycle each way.
LOOP_STEPS = 41


@dataclass(frozen=True)
class HysteresisView:
    """The loop figure, its readout and whether the cycle was followed to the end."""

    figure: go.Figure
    readout: str
    ok: bool


def parse_mu(value: object) -> float:
    """The slider's mu, checked (any JSON type may arrive): 0 <= mu <= MU_MAX."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ValueError(f"friction must be a number, got {value!r}")
    try:
        mu = float(value)
    except ValueError:
        raise ValueError(f"friction must be a number, got {value!r}") from None
    if not 0.0 <= mu <= MU_MAX:
        raise ValueError(f"friction must lie in [0, {MU_MAX}], got {value!r}")
    return mu


def slider_mu(friction: float | None) -> tuple[float, str]:
    """(the slider's value, a note) for a design's friction (None: it gives none, the
    slider starts at :data:`MU_START`); one beyond :data:`MU_MAX` is clamped, and the
    note says so."""
    if friction is None:
        return MU_START, ""
    if friction > MU_MAX:
        return MU_MAX, f"friction μ clamped to {MU_MAX:g}: the design asks for {friction:g}"
    return friction, ""


def hysteresis_view(design: Design, segments: int, mu: float) -> HysteresisView:
    """The hysteresis loop of the left cable's tension cycle at friction ``mu``."""
    import plotly.graph_objects as go

    from tenstack.model.cables import Cables
    from tenstack.model.stack import Stack
    from tenstack.plotting import plotly as pp
    from tenstack.plotting import style
    from tenstack.statics import model
    from tenstack.statics.hysteresis import hysteresis

    stack = Stack.regular(design.segment, int(segments), design.springs)
    m = model(stack)
    top = 0.5 * float(m.stiffness * m.home_lengths[0])
    loop = hysteresis(stack, Cables(mu), "tension", "left", top, LOOP_STEPS)
    up = loop.loading
    down = ~up
    down[int(up.sum()) - 1] = True  # the turning point on both branches
    fig = go.Figure(layout=pp.layout(
        title={"text": "Hysteresis: tip angle over a tension cycle"}, showlegend=True,
        xaxis={"title": {"text": "left cable tension"}},
        yaxis={"title": {"text": "tip angle θ [rad]"}}))
    fig.add_scatter(x=loop.commands[up], y=loop.tip[up, 2], name="loading",
                    line={"color": style.CABLE_COLORS[0]})
    fig.add_scatter(x=loop.commands[down], y=loop.tip[down, 2], name="unloading",
                    line={"color": style.CABLE_COLORS[1], "dash": "dash"})
    readout = (f"μ = {mu:.3g}: loop width {loop.width_angle:.4g} rad (tip angle), "
               f"{loop.width_position:.4g} (tip position); work dissipated per cycle "
               f"{loop.total_dissipated:.4g} (actuator's work {loop.actuator_work:.4g})")
    if not loop.success:
        readout += f"; the cycle stopped: {loop.reason}"
    return HysteresisView(fig, readout, loop.success)
