"""The explorer's ids, its named control values and their wiring, without a browser.

The callbacks are called through Dash's own HTTP endpoint (Flask's test
client), as the page calls them.
"""

from __future__ import annotations

import json
from dataclasses import fields

import pytest

pytest.importorskip("dash")
pytest.importorskip("plotly")

from tenstack.explorer import controls as ctl
from tenstack.explorer import create_app, ids
from tenstack.explorer.controls import (
    CONTROL_IDS,
    SLIDERS,
    Controls,
    MapChoice,
    SegmentControls,
    StackCommand,
    carried_platform,
    clamp,
)
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs

#: The page's ids as the browser (and the browser tests) know them: a change is a bug.
PAGE_IDS = {
    *(f"{k}-slider" for k in ("h1", "h2", "h3", "l1", "l2", "lambda", "k1", "k2",
                              "free_length_ratio", "clearance", "alpha", "segments",
                              "tension-left", "tension-right", "dlength-left",
                              "dlength-right")),
    *(f"{k}-row" for k in ("h1", "h2", "h3", "l1", "l2", "lambda", "k1", "k2",
                           "free_length_ratio", "clearance", "alpha", "tension-left",
                           "tension-right", "dlength-left", "dlength-right")),
    *(f"{k}-{part}" for k in ("h1", "h2", "h3", "l1", "l2", "lambda", "k1", "k2",
                              "free_length_ratio", "clearance", "alpha", "segments",
                              "tension-left", "tension-right", "dlength-left",
                              "dlength-right") for part in ("box", "note")),
    "plate-mode", "spring-law", "upload-design", "save-design", "download-design",
    "file-status", "alpha-sing-value", "alpha-contact-value", "usable-range-value",
    "stability-verdict", "segment-readout", "design-error",
    "mechanism-graph", "energy-graph", "map-x", "map-y", "map-resolution", "map-graph",
    "map-status",
    "stack-card", "stack-mode", "stack-verdict", "stack-readout", "stack-graph",
    "friction-mu", "hysteresis-graph", "hysteresis-readout",
    "path-text", "path-friction", "path-follow", "path-status", "path-eyelets",
    "path-graph",
}

PAPER_VALUES: dict[str, float | int | str | None] = {
    "h1": 1.0, "h2": 1.0, "h3": 1.0, "l1": 1.0, "l2": 1.0, "lam": 1.0, "plate_mode": "l2",
    "k1": 1.0, "k2": 1.0, "free_length_ratio": 0.4, "clearance": 0.0, "spring_law": "linear"}


def _layout_ids(node: object) -> list[str]:
    if isinstance(node, dict):
        props = node.get("props")
        found = [props["id"]] if isinstance(props, dict) and "id" in props else []
        return found + [i for v in node.values() for i in _layout_ids(v)]
    if isinstance(node, list):
        return [i for v in node for i in _layout_ids(v)]
    return []


def test_the_ids_are_the_pages_and_the_layout_has_each_once():
    assert ids.all_ids() == PAGE_IDS
    app = create_app()
    found = _layout_ids(json.loads(json.dumps(app.layout.to_plotly_json(), default=lambda o:
                                              o.to_plotly_json())))
    assert sorted(found) == sorted(PAGE_IDS)  # no id outside ids.py, none twice


def test_every_callback_reads_and_writes_ids_of_the_page():
    app = create_app()
    used = set()
    for cb in app._callback_list:
        used |= {d["id"] for d in cb["inputs"] + cb["state"]}
        used |= {o.split(".")[0] for o in cb["output"].strip(".").split("...")}
    assert used <= ids.all_ids()
    assert set(CONTROL_IDS.values()) <= used


def test_every_control_value_has_its_component_and_every_slider_its_spec():
    assert {f.name for f in fields(Controls)} <= set(CONTROL_IDS)
    assert set(SLIDERS) == set(ids.SLIDER_KEYS)
    assert {k for k, s in SLIDERS.items() if s.hideable} == set(ids.ROW_KEYS)
    assert ctl.MAP_AXES == ("h1", "h2", "h3", "l1", "l2", "lambda")


def test_the_slider_builder_gives_rows_ids_only_where_hidden_or_shown():
    row = ctl.slider("l2", 0.7, hidden=True).to_plotly_json()["props"]
    assert row["id"] == "l2-row" and row["style"] == {"display": "none"}
    track = row["children"][1].to_plotly_json()["props"]
    assert track["id"] == "l2-slider" and track["value"] == 0.7
    assert track["updatemode"] == "mouseup" and track["marks"] == {0.05: "0.05", 4.5: "4.5"}
    seg = ctl.slider("segments", 3).to_plotly_json()["props"]
    assert "id" not in seg and "style" not in seg
    cmd = ctl.slider("tension-left", 0.0).to_plotly_json()["props"]
    assert cmd["id"] == "tension-left-row" and cmd["style"] == {}
    assert "updatemode" not in cmd["children"][1].to_plotly_json()["props"]


def test_controls_parse_named_values():
    c = Controls.parse({**PAPER_VALUES, "l1": 2, "lam": 0.25, "plate_mode": "lambda",
                        "alpha_deg": 10, "segments": 2, "unrelated": "x"})
    assert c.design().segment == Segment(1.0, 1.0, 1.0, 2.0, 0.5)
    assert c.design().springs == Springs(1.0, 1.0, free_length_ratio=0.4)
    assert c.alpha_deg == 10.0 and c.segments == 2
    assert isinstance(c.l1, float)
    c = Controls.parse(PAPER_VALUES)  # no angle, no stack size: 0 and 3
    assert c.alpha_deg == 0.0 and c.segments == 3
    for name in ("h2", "free_length_ratio"):
        with pytest.raises(ValueError, match="every parameter needs a value"):
            Controls.parse({**PAPER_VALUES, name: None})
    # the map needs only the segment: the springs may be missing
    seg = SegmentControls.parse({**PAPER_VALUES, "k1": None, "l2": 0.5})
    assert seg.segment() == Segment(1.0, 1.0, 1.0, 1.0, 0.5)
    with pytest.raises(ValueError, match="l1"):
        SegmentControls.parse({**PAPER_VALUES, "l1": 0}).segment()


def test_stack_command_and_map_choice_parse_named_values():
    values = {"segments": 2, "stack_mode": "length", "tension_left": None,
              "tension_right": None, "dlength_left": -0.1, "dlength_right": 0}
    assert StackCommand.parse(values) == StackCommand(2, "length", (-0.1, 0.0))
    with pytest.raises(ValueError, match="every command needs a value"):
        StackCommand.parse({**values, "stack_mode": "tension"})
    with pytest.raises(ValueError, match="every command needs a value"):
        StackCommand.parse({**values, "segments": None})
    assert MapChoice.parse({"map_x": "l1", "map_y": "h2", "map_resolution": 41}) == \
        MapChoice("l1", "h2", 41)
    assert MapChoice.parse({"map_x": "h1", "map_y": "h1", "map_resolution": None}) == \
        MapChoice("h1", "h2", ctl.MAP_RESOLUTION)
    assert MapChoice.parse({"map_x": "l2", "map_y": "lambda"}).y == "h1"


def test_the_platform_carries_over_when_the_plate_mode_changes():
    assert carried_platform("lambda", 2.0, 0.7, 1.0) == (None, pytest.approx(0.35))
    assert carried_platform("lambda", 0.1, 4.0, 1.0) == (None, 1.5)  # clamped to the slider
    assert carried_platform("lambda", None, 4.0, 1.0) == (None, None)
    assert carried_platform("l2", 2.0, 0.7, 0.25) == (0.5, None)
    assert carried_platform("l2", 2.0, 0.5, 0.25) == (None, None)  # already l2 = lambda l1
    assert carried_platform("l2", 2.0, 0.5, None) == (None, None)
    assert clamp("segments", 9) == 5 and clamp("segments", 0) == 1 and clamp("k1", 2.5) == 2.5


def _post(app, output: str, inputs: dict[str, object]):
    """Call the callback writing ``output`` as the page does; its reply."""
    cb = next(c for c in app._callback_list if c["output"].startswith(".." + output))
    outs = cb["output"].strip(".").split("...")
    body = {"output": cb["output"],
            "outputs": [{"id": o.split(".")[0], "property": o.split(".")[1].split("@")[0]}
                        for o in outs],
            "inputs": [dict(d, value=inputs[d["id"]]) for d in cb["inputs"]],
            "state": [],
            "changedPropIds": [f"{cb['inputs'][0]['id']}.{cb['inputs'][0]['property']}"]}
    reply = app.server.test_client().post("/_dash-update-component", json=body)
    assert reply.status_code == 200
    return reply.get_json()["response"]


DESIGN_IDS = {CONTROL_IDS[k]: v for k, v in PAPER_VALUES.items()}


def test_callbacks_report_an_emptied_box_and_compute_otherwise():
    app = create_app()
    got = _post(app, "mechanism-graph", {**DESIGN_IDS, "h2-slider": None, "alpha-slider": 0})
    assert got == {"design-error": {"children": "invalid design: every parameter needs a value"}}
    got = _post(app, "mechanism-graph", {**DESIGN_IDS, "alpha-slider": 0})
    assert got["alpha-sing-value"]["children"].startswith("45.0000°")
    assert got["stability-verdict"]["className"] == "ts-verdict ts-stable"
    assert got["design-error"]["children"] == ""
    stack = {**DESIGN_IDS, "segments-slider": 3, "stack-mode": "tension",
             "tension-left-slider": None, "tension-right-slider": 0.0,
             "dlength-left-slider": 0.0, "dlength-right-slider": 0.0}
    got = _post(app, "stack-graph", stack)
    assert got == {"stack-verdict": {"children": "invalid: every command needs a value",
                                     "className": "ts-verdict ts-unstable"}}
    got = _post(app, "tension-left-row", {"stack-mode": "length"})
    assert got["tension-left-row"]["style"] == {"display": "none"}
    assert got["dlength-right-row"]["style"] == {}


def test_the_callbacks_show_alpha_contact_and_the_contact_badge():
    app = create_app()
    got = _post(app, "mechanism-graph", {**DESIGN_IDS, "alpha-slider": 0})
    assert got["alpha-contact-value"]["children"].startswith("65.7048° (1.146765 rad)")
    assert got["usable-range-value"]["children"].startswith(
        "at α_contact base plate and moving plate touch: a1 on d1  ·  usable range = "
        "min(α_sing, α_contact) = 45.0000°")
    got = _post(app, "mechanism-graph", {**DESIGN_IDS, "alpha-slider": 0, "clearance-slider": 0.1,
                                         "spring-law": "tension-only"})
    assert "clearance c = 0.1" in got["usable-range-value"]["children"]
    assert "tension-only springs" in got["segment-readout"]["children"]
    stack = {**DESIGN_IDS, "segments-slider": 3, "stack-mode": "tension",
             "tension-left-slider": 0.5, "tension-right-slider": 0.0,
             "dlength-left-slider": 0.0, "dlength-right-slider": 0.0}
    got = _post(app, "stack-graph", stack)
    assert got["stack-verdict"]["children"].startswith("stable in contact: ")
    assert got["stack-verdict"]["className"] == "ts-verdict ts-contact"
    names = [t.get("name") for t in got["stack-graph"]["figure"]["data"]]
    assert "contacts" in names and "springs shorter than l0 (linear springs)" in names
