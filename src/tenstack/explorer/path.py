"""The explorer's tip-path card: enter or click a tip path, follow it, play the result.

The path is x, y rows in a text box (one point a line); clicking the card's
graph appends the clicked point. "Follow" runs
:func:`tenstack.statics.follow.follow_path` on the page's stack (its design,
segment count and control mode) and plays the result: the stack at every path
point as the frames of an animation, the asked path and the tip's, the points
missed marked, and the events (the path leaving the reachable set, a
snap-through, contacts) listed. The work is capped: at most
:data:`MAX_PATH_POINTS` points, a seed grid of :data:`SEED_GRID` x
:data:`SEED_GRID`.

With eyelet friction -- the card's friction switch on (a design file whose
``[cables]`` give friction turns it on, one without turns it off), at the
friction panel's mu (:mod:`tenstack.explorer.hysteresis`, which that file's
friction sets) -- the path is one drive through the eyelets,
their stick and slip carried from row to row (the ``cables`` of
:func:`~tenstack.statics.follow.follow_path`, as ``tenstack stack follow
--friction`` follows it), and the card lists every row's eyelet states and the
stick/slip changes on the way to it (the CSV's ``eyelets_left``,
``eyelets_right`` and ``eyelet_events``). Switched off, or at mu = 0, the
follow is the frictionless one, the card as without friction (and as fast: a
follow through the eyelets can take several times longer).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import dash
import numpy as np
from dash import Input, Output, State, dcc, html
from numpy.typing import NDArray

from tenstack.explorer.controls import (
    CONTROL_IDS,
    DESIGN_FIELDS,
    STACK_FIELDS,
    Controls,
    Raw,
    StackCommand,
)
from tenstack.explorer.hysteresis import parse_mu
from tenstack.explorer.ids import ID

if TYPE_CHECKING:
    import plotly.graph_objects as go

    from tenstack.io.designfile import Design
    from tenstack.statics import Mode
    from tenstack.statics.follow import PathFollow

#: The most path points one follow takes (each is a Newton solve on the page's request).
MAX_PATH_POINTS = 60
#: Seed grid of the first point's reach (:func:`tenstack.statics.reach_grid.reach_grid`).
SEED_GRID = 8
#: The friction switch's value when on.
FRICTION_ON = "friction"
#: The text box's start: an arc the unit-ish stack can follow.
START_TEXT = "-0.5, 3.2\n-1.0, 2.9\n-1.5, 2.4\n-1.8, 1.8"


def parse_path(text: Raw) -> NDArray[np.float64]:
    """The points of the text box: "x, y" (or "x y") a line, '#' comments skipped."""
    if not isinstance(text, str):
        raise ValueError("the tip path must be text: x, y a line")
    rows = []
    for k, line in enumerate(text.splitlines()):
        cells = line.split("#")[0].replace(",", " ").replace(";", " ").split()
        if not cells:
            continue
        try:
            x, y = (float(c) for c in cells)
        except ValueError:
            raise ValueError(f"tip path line {k + 1}: expected two numbers x, y") from None
        if not (np.isfinite(x) and np.isfinite(y)):
            raise ValueError(f"tip path line {k + 1}: the numbers must be finite")
        rows.append((x, y))
        if len(rows) > MAX_PATH_POINTS:
            raise ValueError(f"a tip path takes at most {MAX_PATH_POINTS} points here")
    if not rows:
        raise ValueError("the tip path is empty: enter x, y a line, or click the graph")
    return np.array(rows)


@dataclass(frozen=True)
class PathView:
    """The card's figure (an animation over the path points) and its status line."""

    figure: go.Figure
    status: str
    success: bool
    #: with friction, a line per row: its eyelet states, left / right (base first, '|'
    #: between eyelets), and the eyelet events on the way to it; empty without friction
    eyelets: tuple[str, ...] = ()


def path_view(design: Design, segments: int, mode: str, points: NDArray[np.float64],
              mu: float = 0.0) -> PathView:
    """Follow ``points`` with the page's stack, its eyelets' friction ``mu`` (0: the
    paper's frictionless eyelets), and animate the result."""
    import plotly.graph_objects as go

    from tenstack.model.cables import Cables
    from tenstack.model.stack import Stack
    from tenstack.plotting import plotly as pp
    from tenstack.statics.follow import follow_path
    from tenstack.statics.reach_grid import reach_grid

    stack = Stack.regular(design.segment, int(segments), design.springs)
    md: Mode = "tension" if mode == "tension" else "length"
    res = follow_path(stack, points, md, grid=reach_grid(stack, md, points=SEED_GRID),
                      cables=Cables(mu) if mu > 0 else None)
    good = [k for k in range(len(points)) if np.all(np.isfinite(res.alphas[k]))]
    first = res.alphas[good[0]] if good else np.zeros(stack.n)
    fig = pp.stack_figure(stack, first, tip_path=res.tips[good, :2] if good else None,
                          title=f"Tip path ({md} control)")
    fig.add_trace(go.Scatter(x=points[:, 0], y=points[:, 1], mode="markers", name="asked path",
                             marker={"color": "grey", "size": 6}))
    moving = [i for i, t in enumerate(fig.data) if t.name and not str(t.name).startswith(
        "home") and t.name not in ("tip path", "asked path")]
    frames = []
    for k in good:
        one = pp.stack_figure(stack, res.alphas[k])
        picked = [t for t in one.data if t.name and not str(t.name).startswith("home")]
        frames.append(go.Frame(data=picked, traces=moving[:len(picked)], name=str(k)))
    fig.frames = frames
    fig.update_layout(updatemenus=[{
        "type": "buttons", "showactive": False, "x": 0.0, "y": 1.12,
        "buttons": [{"label": "play", "method": "animate",
                     "args": [None, {"frame": {"duration": 250, "redraw": True},
                                     "fromcurrent": True}]}]}],
        sliders=[{"steps": [{"label": str(k), "method": "animate",
                             "args": [[str(k)], {"mode": "immediate"}]} for k in good],
                  "currentvalue": {"prefix": "path point "}}])
    # the eyelet events are the rows' lines (the status would repeat "eyelet" per event)
    events = "; ".join(f"row {e.row}: {e.kind}" for e in res.events if e.kind != "eyelet")
    status = (f"{int(res.on_path.sum())} of {len(points)} points on the path "
              f"(largest distance {res.max_distance:.3g})" + (f"; {events}" if events else ""))
    if mu > 0:
        status += f"; eyelet friction μ = {mu:.3g}"
    return PathView(fig, status, res.success, eyelet_lines(res))


def eyelet_lines(res: PathFollow) -> tuple[str, ...]:
    """A line per followed row with friction: "row k: left S|S|S, right S|S|S; events"
    (the cells of ``tenstack stack follow --friction``'s CSV); () without friction."""
    lines = []
    for k, report in enumerate(res.friction):
        if report is None:
            continue
        changes = "; ".join(e.label for e in res.eyelet_events[k])
        lines.append(f"row {k}: left {'|'.join(report.states[0])}, right "
                     f"{'|'.join(report.states[1])}" + (f"; {changes}" if changes else ""))
    return tuple(lines)


def path_card(friction: bool = False) -> html.Div:
    """The card: the text box, the friction switch (on: ``friction``), the follow
    button, the status, the eyelet lines and the graph."""
    from tenstack.explorer.layout import GRAPH_CONFIG

    return html.Div([
        html.H3("Tip path: follow it (tenstack.statics.follow)", className="ts-card-title"),
        dcc.Textarea(id=ID.path_text, value=START_TEXT, style={"width": "100%",
                                                               "height": "80px"}),
        dcc.Checklist(id=ID.path_friction, value=[FRICTION_ON] if friction else [],
                      options=[{"label": " through eyelets with the friction panel's μ",
                                "value": FRICTION_ON}]),
        html.Div([html.Button("Follow", id=ID.path_follow, n_clicks=0, className="ts-button"),
                  html.Span("click the graph to add a point", className="ts-status")]),
        html.Div(id=ID.path_status, className="ts-status"),
        html.Pre(id=ID.path_eyelets, className="ts-readout"),
        dcc.Graph(id=ID.path_graph, config=GRAPH_CONFIG, style={"height": "420px"}),
    ], className="ts-card")


def register(app: dash.Dash) -> None:
    """Wire the card: a click appends a point; Follow runs and plays the path."""

    @app.callback(Output(ID.path_text, "value"), Input(ID.path_graph, "clickData"),
                  State(ID.path_text, "value"), prevent_initial_call=True)
    def add_point(click: Raw, text: Raw) -> object:
        point = _clicked(click)
        if point is None:
            return dash.no_update
        base = text if isinstance(text, str) else ""
        return (base.rstrip("\n") + "\n" if base.strip() else "") + \
            f"{point[0]:.6g}, {point[1]:.6g}"

    states = {n: State(CONTROL_IDS[n], "value") for n in (*DESIGN_FIELDS, *STACK_FIELDS)}

    @app.callback(output={"figure": Output(ID.path_graph, "figure"),
                          "status": Output(ID.path_status, "children"),
                          "eyelets": Output(ID.path_eyelets, "children")},
                  inputs={"n_clicks": Input(ID.path_follow, "n_clicks")},
                  state={"text": State(ID.path_text, "value"),
                         "switch": State(ID.path_friction, "value"),
                         "mu": State(ID.friction_mu, "value"), **states},
                  prevent_initial_call=True)
    def follow(n_clicks: Raw, text: Raw, switch: Raw, mu: Raw,
               **values: Raw) -> dict[str, object]:
        try:
            points = parse_path(text)
            command = StackCommand.parse(values)
            design = Controls.parse(values).design()
            friction = parse_mu(mu) if switched_on(switch) else 0.0
        except ValueError as exc:
            return {"figure": dash.no_update, "status": f"invalid: {exc}",
                    "eyelets": dash.no_update}
        view = path_view(design, command.segments, command.mode, points, friction)
        return {"figure": view.figure, "status": view.status,
                "eyelets": "\n".join(view.eyelets)}


def switched_on(value: Raw) -> bool:
    """Whether the friction switch's value (a checklist's list; any JSON may arrive)
    is on."""
    return isinstance(value, list) and FRICTION_ON in value


def _clicked(click: Raw) -> tuple[float, float] | None:
    """The (x, y) of a plotly click event, or None if it holds none."""
    if not isinstance(click, Mapping):
        return None
    pts: Any = click.get("points")
    if not isinstance(pts, list) or not pts or not isinstance(pts[0], Mapping):
        return None
    x, y = pts[0].get("x"), pts[0].get("y")
    if isinstance(x, bool) or isinstance(y, bool) or not isinstance(x, (int, float)) \
            or not isinstance(y, (int, float)) or not (np.isfinite(x) and np.isfinite(y)):
        return None
    return (float(x), float(y))
