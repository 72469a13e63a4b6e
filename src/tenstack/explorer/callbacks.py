"""The explorer's callbacks: control values in, views out.

Each callback asks Dash for its values by name (:data:`CONTROL_IDS`), so
they arrive as keyword arguments; it parses them
(:mod:`tenstack.explorer.controls`), computes the view
(:mod:`tenstack.explorer.views`) and names its outputs. An invalid input is
reported on the page; only the user's values are caught, so a bug does not
look like input. A request is untrusted input (anyone on this machine can
post one): every value is parsed whatever its JSON type, the work a value
can ask for is capped (:data:`~tenstack.explorer.controls.MAX_SEGMENTS`,
:data:`~tenstack.explorer.controls.MAP_RESOLUTIONS`) and the page says what
was clamped.
"""

from __future__ import annotations

from collections.abc import Iterable

import dash
from dash import Input, Output, State

from tenstack.explorer import path
from tenstack.explorer.controls import (
    CONTROL_IDS,
    DESIGN_FIELDS,
    MAP_FIELDS,
    SEGMENT_FIELDS,
    SEGMENT_NUMBERS,
    SPRING_NUMBERS,
    STACK_FIELDS,
    Controls,
    MapChoice,
    Raw,
    SegmentControls,
    StackCommand,
    carried_platform,
    controls_from_design,
    parse_upload,
)
from tenstack.explorer.hysteresis import slider_mu
from tenstack.explorer.ids import BOX, ID, NOTE, ROW, SLIDER, SLIDER_KEYS
from tenstack.explorer.layout import badge_class, verdict_class
from tenstack.explorer.sliders import clamp, number, row_style, typed_value
from tenstack.explorer.views import (
    SegmentView,
    alpha_contact_text,
    alpha_sing_text,
    contact_where_text,
    map_view,
    segment_view,
    stack_view,
    usable_range_text,
)
from tenstack.io.designfile import DesignFileError, dump_design

#: The reply of a callback: a value (or dash.no_update) per named output.
Reply = dict[str, object]


def _inputs(names: Iterable[str]) -> dict[str, Input]:
    return {n: Input(CONTROL_IDS[n], "value") for n in names}


def _states(names: Iterable[str]) -> dict[str, State]:
    return {n: State(CONTROL_IDS[n], "value") for n in names}


def _keep(outputs: dict[str, Output], **changed: object) -> Reply:
    """Every output left as it is, but ``changed``."""
    return {**dict.fromkeys(outputs, dash.no_update), **changed}


def contact_texts(view: SegmentView) -> Reply:
    """The segment card's alpha_contact and usable range (section 3's alpha_sing beside)."""
    if view.contact is None:
        return {"alpha_contact": "", "usable": ""}
    return {"alpha_contact": alpha_contact_text(view.contact),
            "usable": f"{contact_where_text(view.contact)}  ·  "
                      f"{usable_range_text(view.alpha_sing, view.contact, view.clearance)}"}


def _segment(app: dash.Dash) -> None:
    out = {"mechanism": Output(ID.mechanism_graph, "figure"),
           "energy": Output(ID.energy_graph, "figure"),
           "alpha_sing": Output(ID.alpha_sing_value, "children"),
           "alpha_contact": Output(ID.alpha_contact_value, "children"),
           "usable": Output(ID.usable_range_value, "children"),
           "verdict": Output(ID.stability_verdict, "children"),
           "verdict_class": Output(ID.stability_verdict, "className"),
           "readout": Output(ID.segment_readout, "children"),
           "error": Output(ID.design_error, "children")}

    @app.callback(output=out, inputs=_inputs((*DESIGN_FIELDS, "alpha_deg")))
    def segment(**values: Raw) -> Reply:
        try:
            ctl = Controls.parse(values)
            design = ctl.design()
        except ValueError as exc:
            return _keep(out, error=f"invalid design: {exc}")
        view = segment_view(design, ctl.alpha)
        mechanism, energy = view.figures
        return {"mechanism": mechanism, "energy": energy,
                "alpha_sing": alpha_sing_text(view.alpha_sing), "verdict": view.verdict,
                **contact_texts(view),
                "verdict_class": verdict_class(view.stable), "readout": view.readout,
                "error": ""}


def _map(app: dash.Dash) -> None:
    out = {"figure": Output(ID.map_graph, "figure"), "map_y": Output(ID.map_y, "value"),
           "status": Output(ID.map_status, "children")}

    @app.callback(output=out, inputs=_inputs((*SEGMENT_FIELDS, *MAP_FIELDS)))
    def design_map(**values: Raw) -> Reply:
        try:
            choice = MapChoice.parse(values)
        except ValueError as exc:
            return _keep(out, status=f"invalid map: {exc}")
        try:
            segment = SegmentControls.parse(values).segment()
        except ValueError:
            return _keep(out, map_y=choice.y, status=choice.note)
        try:
            figure = map_view(segment, choice.x, choice.y, choice.n)
        except ValueError as exc:  # a grid point outside Segment's range policy
            return _keep(out, map_y=choice.y, status=f"no map: {exc}")
        return {"figure": figure, "map_y": choice.y, "status": choice.note}


def _plate_mode(app: dash.Dash) -> None:
    out = {"l2_row": Output(ROW["l2"], "style"), "lambda_row": Output(ROW["lambda"], "style"),
           "l2": Output(SLIDER["l2"], "value"), "lam": Output(SLIDER["lambda"], "value"),
           "lam_box": Output(BOX["lambda"], "value", allow_duplicate=True)}

    @app.callback(output=out, inputs=_inputs(("plate_mode",)),
                  state=_states(("l1", "l2", "lam")), prevent_initial_call=True)
    def plate_mode(plate_mode: Raw, l1: Raw, l2: Raw, lam: Raw) -> Reply:
        if plate_mode not in ("l2", "lambda"):
            return _keep(out)
        new_l2, new_lam = carried_platform(plate_mode, l1, l2, lam)
        lam_mode = plate_mode == "lambda"
        # lambda's box gets l2/l1 as if typed: where the slider clamps it, its note says so
        carried = dash.no_update if new_lam is None else number("l2", l2) / number("l1", l1)
        return {"l2_row": row_style(not lam_mode), "lambda_row": row_style(lam_mode),
                "l2": dash.no_update if new_l2 is None else new_l2,
                "lam": dash.no_update if new_lam is None else new_lam, "lam_box": carried}


def _design_file(app: dash.Dash) -> None:
    """Save the design as a TOML file, and load one (:mod:`tenstack.io.designfile`)."""
    saved = {"download": Output(ID.download_design, "data"),
             "status": Output(ID.file_status, "children", allow_duplicate=True)}

    @app.callback(output=saved, inputs={"n_clicks": Input(ID.save_design, "n_clicks")},
                  state=_states((*DESIGN_FIELDS, "segments")), prevent_initial_call=True)
    def save(n_clicks: Raw, **values: Raw) -> Reply:
        try:
            text = dump_design(Controls.parse(values).design())
        except ValueError as exc:
            return _keep(saved, status=f"cannot save: {exc}")
        return {"download": {"content": text, "filename": "design.toml", "type": "text/plain"},
                "status": "saved design.toml"}

    numbers = (*SEGMENT_NUMBERS, *SPRING_NUMBERS)  # the sliders the plate mode also sets
    loaded = {**{n: Output(CONTROL_IDS[n], "value", allow_duplicate=True) for n in numbers},
              "plate_mode": Output(ID.plate_mode, "value"),
              "segments": Output(SLIDER["segments"], "value"),
              "clearance": Output(SLIDER["clearance"], "value"),
              "spring_law": Output(ID.spring_law, "value"),
              "mu": Output(ID.friction_mu, "value"),
              "path_friction": Output(ID.path_friction, "value"),
              "status": Output(ID.file_status, "children", allow_duplicate=True)}

    @app.callback(output=loaded, inputs={"contents": Input(ID.upload_design, "contents")},
                  state={"filename": State(ID.upload_design, "filename")},
                  prevent_initial_call=True)
    def load(contents: object, filename: object) -> Reply:
        if not contents:
            return _keep(loaded)
        name = filename if isinstance(filename, str) and filename else "design.toml"
        try:
            design, mode = parse_upload(contents, name)
        except DesignFileError as exc:
            return _keep(loaded, status=f"not loaded: {exc}")
        c = controls_from_design(design, plate_mode=mode)
        # the file's values as they are (a slider shows one beyond its range at its
        # end), but the segments, which cap the work (MAX_SEGMENTS)
        segments = int(clamp("segments", c.segments))
        notes = [] if segments == c.segments else \
            [f"segments clamped to {segments}: the file asks for {c.segments}"]
        # the file's [cables] friction sets the mu of the loop and of the tip path
        mu, mu_note = slider_mu(c.friction)
        notes += [mu_note] if mu_note else []
        if c.friction is None and "cables" in design.extra:
            notes.append("the μ slider takes one friction, not the file's one per eyelet: "
                         "the tip path's friction is switched off")
        note = f" ({'; '.join(notes)})" if notes else ""
        return {**{n: getattr(c, n) for n in numbers}, "plate_mode": mode,
                "segments": segments, "clearance": c.clearance, "spring_law": c.spring_law,
                "mu": dash.no_update if c.friction is None else mu,
                "path_friction": [path.FRICTION_ON] if c.friction else [],
                "status": f"loaded {name[:100]}{note}"}


def _stack(app: dash.Dash) -> None:
    rows = {"tension_left": Output(ROW["tension-left"], "style"),
            "tension_right": Output(ROW["tension-right"], "style"),
            "dlength_left": Output(ROW["dlength-left"], "style"),
            "dlength_right": Output(ROW["dlength-right"], "style")}

    @app.callback(output=rows, inputs=_inputs(("stack_mode",)))
    def stack_mode(stack_mode: Raw) -> Reply:
        shown = "tension" if stack_mode == "tension" else "dlength"
        return {k: row_style(k.startswith(shown)) for k in rows}

    out = {"figure": Output(ID.stack_graph, "figure"),
           "verdict": Output(ID.stack_verdict, "children"),
           "verdict_class": Output(ID.stack_verdict, "className"),
           "readout": Output(ID.stack_readout, "children")}

    @app.callback(output=out, inputs=_inputs((*DESIGN_FIELDS, *STACK_FIELDS)))
    def stack(**values: Raw) -> Reply:
        try:
            command = StackCommand.parse(values)
            design = Controls.parse(values).design()
        except ValueError as exc:
            return _keep(out, verdict=f"invalid: {exc}", verdict_class=verdict_class(False))
        view = stack_view(design, command.segments, command.mode, command.command)
        verdict = f"{view.verdict} ({command.note})" if command.note else view.verdict
        return {"figure": view.figure, "verdict": verdict,
                "verdict_class": badge_class(view.kind), "readout": view.readout}


def _number_box(app: dash.Dash, key: str) -> None:
    """Slider ``key`` and its number box show one value; a typed value the slider
    cannot take is clamped and its note says so (:func:`typed_value`).

    A box showing what it was typed as (-1 beside a slider at 0, the note
    saying why) is left as it is; a slider moved otherwise (dragged, a file
    loaded) puts its value in the box, which clears the note.
    """
    typed = {"slider": Output(SLIDER[key], "value", allow_duplicate=True),
             "note": Output(NOTE[key], "children")}

    @app.callback(output=typed, inputs={"box": Input(BOX[key], "value")},
                  state={"slider": State(SLIDER[key], "value")}, prevent_initial_call=True)
    def box_typed(box: Raw, slider: Raw) -> Reply:
        value, note = typed_value(key, box)
        if value is None:
            return _keep(typed, note=note)
        return {"slider": dash.no_update if value == slider else value, "note": note}

    moved = {"box": Output(BOX[key], "value")}

    @app.callback(output=moved, inputs={"slider": Input(SLIDER[key], "value")},
                  state={"box": State(BOX[key], "value")}, prevent_initial_call=True)
    def slider_moved(slider: Raw, box: Raw) -> Reply:
        if typed_value(key, box)[0] == slider:
            return _keep(moved)
        return {"box": slider}


def _hysteresis(app: dash.Dash) -> None:
    """The friction panel: mu and the design in, the loop out (explorer.hysteresis)."""
    out = {"figure": Output(ID.hysteresis_graph, "figure"),
           "readout": Output(ID.hysteresis_readout, "children")}

    @app.callback(output=out, inputs={**_inputs((*DESIGN_FIELDS, "segments")),
                                      "mu": Input(ID.friction_mu, "value")})
    def loop(mu: Raw, **values: Raw) -> Reply:
        from tenstack.explorer.hysteresis import hysteresis_view, parse_mu

        try:
            ctl = Controls.parse(values)
            view = hysteresis_view(ctl.design(), ctl.segments, parse_mu(mu))
        except ValueError as exc:
            return _keep(out, readout=f"invalid: {exc}")
        return {"figure": view.figure, "readout": view.readout}


def register(app: dash.Dash) -> None:
    """Wire every control of the page (:mod:`tenstack.explorer.layout`) to its views."""
    for wire in (_segment, _map, _plate_mode, _design_file, _stack, _hysteresis):
        wire(app)
    for key in SLIDER_KEYS:
        _number_box(app, key)
    path.register(app)
