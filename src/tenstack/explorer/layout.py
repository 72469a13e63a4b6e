"""The explorer page: its cards, their controls and graphs, and its style sheet.

The page shows the controls at their :class:`~tenstack.explorer.controls.Controls`
start values; every id comes from :mod:`tenstack.explorer.ids`, every slider
from :func:`tenstack.explorer.sliders.slider`. The colours and the font are
:mod:`tenstack.plotting.style`'s, like the figures'.
"""

from __future__ import annotations

from typing import Any

from dash import dcc, html

from tenstack.explorer.badges import BadgeKind
from tenstack.explorer.controls import (
    MAP_AXES,
    MAP_RESOLUTION,
    MAP_RESOLUTIONS,
    Controls,
)
from tenstack.explorer.ids import ID
from tenstack.explorer.sliders import clamp, slider

#: The plotly toolbar of every graph.
GRAPH_CONFIG = dcc.Graph.Config(displaylogo=False, responsive=True)

_CSS = """
:root { --Dash-Fill-Interactive-Strong: {accent}; --Dash-Fill-Primary-Active: {accent};
        --Dash-Fill-Primary-Hover: {accent}; }
body { margin: 0; background: #f4f5f7; font-family: '{font}', Verdana, sans-serif;
       color: {ink}; font-size: 13px; }
.ts-header { padding: 10px 18px; background: white; border-bottom: 1px solid #ddd;
             display: flex; align-items: baseline; gap: 16px; }
.ts-header h1 { font-size: 18px; margin: 0; color: {accent}; }
.ts-main { display: grid; grid-template-columns: 340px 1fr; gap: 12px; padding: 12px; }
.ts-side { display: flex; flex-direction: column; gap: 12px; }
.ts-grid { display: grid; grid-template-columns: 1fr 1fr; gap: 12px; }
.ts-card { background: white; border: 1px solid #e0e0e0; border-radius: 6px;
           padding: 8px 12px; }
.ts-card-title { font-size: 13px; margin: 2px 0 6px; text-transform: uppercase;
                 letter-spacing: .04em; color: #666; }
.ts-row { margin-bottom: 4px; display: grid; grid-template-columns: 1fr 72px;
          column-gap: 6px; align-items: center; }
.ts-row > .ts-label, .ts-row > .ts-note { grid-column: 1 / -1; }
.ts-box { width: 68px; font-size: 12px; padding: 2px 3px; }
.ts-note { font-size: 11px; color: {unstable}; }
.ts-note:empty { display: none; }
.ts-label { font-size: 12px; color: #444; }
.ts-value { font-size: 20px; font-weight: bold; color: {accent}; }
.ts-verdict { padding: 4px 8px; border-radius: 4px; color: white; display: inline-block; }
.ts-stable { background: {stable}; }
.ts-unstable { background: {unstable}; }
.ts-contact { background: {contact}; }
.ts-infeasible { background: #616161; }
.ts-readout { font-size: 12px; color: #333; margin-top: 4px; }
.ts-status { font-size: 12px; color: #555; margin-top: 4px; }
.ts-error { color: {unstable}; }
.ts-upload { border: 1px dashed #aaa; border-radius: 4px; padding: 6px; text-align: center;
             cursor: pointer; font-size: 12px; }
.ts-button { padding: 5px 10px; margin-right: 6px; cursor: pointer; }
"""


def css() -> str:
    """The page's style sheet, in the colours and font of :mod:`tenstack.plotting.style`."""
    from tenstack.plotting import style

    return (_CSS.replace("{font}", style.FONT_FAMILY).replace("{ink}", style.SPINE_COLOR)
            .replace("{accent}", style.SEGMENT_COLORS[0])
            .replace("{stable}", style.STABLE_COLOR).replace("{unstable}", style.UNSTABLE_COLOR)
            .replace("{contact}", CONTACT_COLOR))


def verdict_class(stable: bool) -> str:
    """The class of a verdict badge: green when stable, red otherwise."""
    return "ts-verdict " + ("ts-stable" if stable else "ts-unstable")


#: A stable equilibrium in contact: a darker green than a free one's.
CONTACT_COLOR = "#00695c"


def badge_class(kind: BadgeKind) -> str:
    """The class of a :class:`~tenstack.explorer.badges.Badge`: green when stable
    (teal in contact), red when unstable, grey without a feasible equilibrium."""
    return "ts-verdict ts-" + kind


def _card(title: str, *children: Any, **kw: Any) -> html.Div:
    return html.Div([html.H3(title, className="ts-card-title"), *children],
                    className="ts-card", **kw)


def _design_card(start: Controls) -> html.Div:
    lam_mode = start.plate_mode == "lambda"
    return _card(
        "Segment design",
        slider("h1", start.h1), slider("h2", start.h2), slider("h3", start.h3),
        slider("l1", start.l1),
        dcc.RadioItems(id=ID.plate_mode, value=start.plate_mode, inline=True,
                       options=[{"label": " set l2 ", "value": "l2"},
                                {"label": " set λ = l2/l1", "value": "lambda"}]),
        slider("l2", start.l2, hidden=lam_mode),
        slider("lambda", round(start.lam, 6), hidden=not lam_mode),
    )


def _springs_card(start: Controls) -> html.Div:
    return _card(
        "Springs (section 4)",
        slider("k1", start.k1), slider("k2", start.k2),
        slider("free_length_ratio", start.free_length_ratio),
        html.Label("spring law", htmlFor=ID.spring_law, className="ts-label"),
        dcc.RadioItems(id=ID.spring_law, value=start.spring_law, inline=True,
                       options=[{"label": " linear (eq. 11) ", "value": "linear"},
                                {"label": " tension-only (slack below l0)",
                                 "value": "tension-only"}]),
    )


def _contact_card(start: Controls) -> html.Div:
    return _card(
        "Contact (not in the paper)",
        slider("clearance", start.clearance),
        html.Div("bodies may not pass through each other; those not joined keep c apart "
                 "(plate and link thickness)", className="ts-status"),
    )


def _file_card() -> html.Div:
    return _card(
        "Design file (TOML)",
        dcc.Upload(id=ID.upload_design, accept=".toml,text/plain",
                   children=html.Div("Load: drop or click to choose a .toml design file"),
                   className="ts-upload", multiple=False),
        html.Div([html.Button("Save design (.toml)", id=ID.save_design, n_clicks=0,
                              className="ts-button")], style={"marginTop": "6px"}),
        dcc.Download(id=ID.download_design),
        html.Div(id=ID.file_status, className="ts-status"),
    )


def _result_card() -> html.Div:
    return _card(
        "Singularity and stability (sections 3-4)",
        html.Div([
            html.Div(["α_sing = ", html.Span(id=ID.alpha_sing_value, className="ts-value")]),
            html.Div(["α_contact = ", html.Span(id=ID.alpha_contact_value,
                                                className="ts-value")]),
            html.Span(id=ID.stability_verdict, className="ts-verdict"),
        ], style={"display": "flex", "gap": "24px", "alignItems": "center",
                  "flexWrap": "wrap"}),
        html.Div(id=ID.usable_range_value, className="ts-readout"),
        html.Div(id=ID.segment_readout, className="ts-readout"),
        html.Div(id=ID.design_error, className="ts-status ts-error"),
    )


def _segment_card(start: Controls) -> html.Div:
    return _card(
        "One segment: actuation",
        slider("alpha", start.alpha_deg),
        html.Div(className="ts-grid", children=[
            dcc.Graph(id=ID.mechanism_graph, config=GRAPH_CONFIG, style={"height": "360px"}),
            dcc.Graph(id=ID.energy_graph, config=GRAPH_CONFIG, style={"height": "360px"}),
        ]),
    )


def _map_card() -> html.Div:
    return _card(
        "Design space: α_sing map (others held)",
        html.Div([
            html.Label("x ", className="ts-label"),
            dcc.Dropdown(id=ID.map_x, value="l1", clearable=False, options=list(MAP_AXES),
                         style={"width": "110px", "display": "inline-block"}),
            html.Label("  y ", className="ts-label"),
            dcc.Dropdown(id=ID.map_y, value="h2", clearable=False, options=list(MAP_AXES),
                         style={"width": "110px", "display": "inline-block"}),
            html.Label("  grid ", className="ts-label"),
            dcc.Dropdown(id=ID.map_resolution, value=MAP_RESOLUTION, clearable=False,
                         options=[{"label": f"{n}×{n}", "value": n} for n in MAP_RESOLUTIONS],
                         style={"width": "120px", "display": "inline-block"}),
        ], style={"display": "flex", "alignItems": "center", "gap": "6px"}),
        dcc.Graph(id=ID.map_graph, config=GRAPH_CONFIG, style={"height": "380px"}),
        html.Div(id=ID.map_status, className="ts-status"),
    )


def _segments_slider(start: Controls) -> html.Div:
    """The segments the page starts with (capped, MAX_SEGMENTS; the note says so)."""
    n = int(clamp("segments", start.segments))
    return slider("segments", n, note="" if n == start.segments else
                  f"segments clamped to {n}: the design asks for {start.segments}")


def _stack_card(start: Controls) -> html.Div:
    controls = html.Div([
        _segments_slider(start),
        dcc.RadioItems(id=ID.stack_mode, value="tension", inline=True,
                       options=[{"label": " tension control ", "value": "tension"},
                                {"label": " length control", "value": "length"}]),
        slider("tension-left", 0.0), slider("tension-right", 0.0),
        slider("dlength-left", 0.0, hidden=True), slider("dlength-right", 0.0, hidden=True),
        html.Span(id=ID.stack_verdict, className="ts-verdict"),
        html.Div(id=ID.stack_readout, className="ts-readout"),
    ])
    return _card("Stack: two-cable actuation (tenstack.statics)", controls,
                 dcc.Graph(id=ID.stack_graph, config=GRAPH_CONFIG, style={"height": "400px"}),
                 id=ID.stack_card)


def _hysteresis_card(start: Controls) -> html.Div:
    """Eyelet friction: the mu slider (at the design's ``[cables]`` friction, if it gives
    one) and the loop (:mod:`tenstack.explorer.hysteresis`)."""
    from tenstack.explorer.hysteresis import MU_MAX, MU_STEP, slider_mu

    mu, note = slider_mu(start.friction)
    return _card("Eyelet friction: hysteresis of a tension cycle",
                 html.Label("friction μ (the tip path's too, switched on there)",
                            className="ts-label"),
                 dcc.Slider(id=ID.friction_mu, min=0.0, max=MU_MAX, step=MU_STEP, value=mu,
                            marks=None, tooltip={"placement": "bottom"}),
                 html.Div(note, className="ts-status"),
                 dcc.Graph(id=ID.hysteresis_graph, config=GRAPH_CONFIG,
                           style={"height": "360px"}),
                 html.Div(id=ID.hysteresis_readout, className="ts-readout"))


def page(start: Controls) -> html.Div:
    """The whole page, its controls at ``start``."""
    from tenstack.explorer.path import path_card  # the path card imports this module
    return html.Div([
        html.Div([html.H1("tenstack explorer"),
                  html.Span("stacked planar tensegrity mechanism · every number is computed "
                            "by the tenstack library on this machine")], className="ts-header"),
        html.Div(className="ts-main", children=[
            html.Div([_design_card(start), _springs_card(start), _contact_card(start),
                      _file_card()],
                     className="ts-side"),
            html.Div([_result_card(), _segment_card(start),
                      html.Div([_map_card(), _stack_card(start)], className="ts-grid"),
                      _hysteresis_card(start), path_card(bool(start.friction))],
                     className="ts-side"),
        ]),
    ])
