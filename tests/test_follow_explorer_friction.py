"""The explorer's tip-path card through eyelets with friction (issue 12): the friction
panel's mu (a loaded design file's ``[cables]`` friction sets it) makes the card's follow
the friction follow, and the card lists the eyelet states and events as the CLI's CSV."""

from __future__ import annotations

import base64
import json

import numpy as np
import pytest

pytest.importorskip("dash")
pytest.importorskip("plotly")

from tenstack.explorer import controls_from_design, create_app
from tenstack.explorer.controls import CONTROL_IDS, design_friction
from tenstack.explorer.hysteresis import MU_MAX, MU_START, slider_mu
from tenstack.explorer.ids import ID
from tenstack.explorer.layout import page
from tenstack.explorer.path import FRICTION_ON, eyelet_lines, path_view, switched_on
from tenstack.io.designfile import Design, loads_toml, parse_design
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack
from tenstack.statics import follow as follow_mod
from tenstack.statics import trajectory
from tenstack.statics.follow import follow_path

DESIGN = Design(Segment(0.2, 1.0, 0.2, 1.0, 0.8), Springs())
#: the page's values (every control the card reads), by name
CONTROLS = {"h1": 0.2, "h2": 1.0, "h3": 0.2, "l1": 1.0, "l2": 0.8, "lam": 0.8,
            "plate_mode": "l2", "k1": 1.0, "k2": 1.0, "free_length_ratio": 0.4,
            "clearance": 0.0, "spring_law": "linear", "segments": 2, "stack_mode": "tension",
            "tension_left": 0.0, "tension_right": 0.0, "dlength_left": 0.0,
            "dlength_right": 0.0}
SEG = "[segment]\nh1 = 0.2\nh2 = 1.0\nh3 = 0.2\nl1 = 1.0\nl2 = 0.8\n"


@pytest.fixture
def followed(monkeypatch):
    """The card's follow_path calls: (the cables given, the result), in order."""
    calls = []

    def spy(*args, **kwargs):
        res = follow_path(*args, **kwargs)
        calls.append((kwargs.get("cables"), res))
        return res

    monkeypatch.setattr(follow_mod, "follow_path", spy)
    return calls


def test_path_view_with_friction_is_the_friction_follow_and_lists_the_eyelets(followed):
    """The path a friction ramp drew is followed through the eyelets (follow_path with
    cables, as `stack follow --friction`); every row's eyelet states and stick/slip
    changes are listed as the CLI's CSV cells read them."""
    mu, n = 0.1, 2
    ramp = np.linspace([0.3, 0.0], [1.5, 0.3], 4)
    drawn = trajectory(Stack.regular(DESIGN.segment, n, DESIGN.springs), ramp,
                       cables=Cables(mu))
    view = path_view(DESIGN, n, "tension", drawn.tips[:, :2], mu=mu)
    [(cables, res)] = followed
    assert cables == Cables(mu) and len(res.friction) == 4
    assert view.success and res.success, view.status
    assert np.allclose(res.commands, ramp, atol=1e-6)  # the friction ramp, not another
    tip = next(t for t in view.figure.data if t.name == "tip path")
    assert np.array_equal(np.asarray(tip.y), res.tips[:, 1])
    assert view.status.endswith(f"eyelet friction μ = {mu:.3g}")
    assert "eyelet" not in view.status.split(";")[0]  # the eyelet events are the lines'
    assert view.eyelets == eyelet_lines(res) and len(view.eyelets) == 4
    # row 0 is loaded from rest: the left eyelets leave slack, the right cable stays slack
    assert view.eyelets[0] == ("row 0: left slip-in|slip-in, right slack|slack; left base "
                               "slack->slip-in; left A plate slack->slip-in")
    assert view.eyelets[1].startswith("row 1: left slip-in|slip-in, right slip-out|slip-out;")
    assert view.eyelets[3] == "row 3: left slip-in|slip-in, right slip-out|slip-out"


def _design(text: str) -> Design:
    return parse_design(loads_toml(SEG + text, "d.toml"), "d.toml")


def test_the_design_files_friction_sets_the_mu_slider():
    def mu_of(table: str) -> float | None:
        return design_friction(_design(table))

    assert mu_of("") is None  # no [cables]: the slider keeps its own mu
    assert mu_of("[cables]\nentry = 0.1\n") == 0.0  # a table without friction: frictionless
    assert mu_of("[cables]\nfriction = 0.2\n") == 0.2
    assert mu_of("[cables]\nfriction = [0.3, 0.3]\n") == 0.3
    assert mu_of("[cables]\nfriction = [0.3, 0.1]\n") is None
    assert slider_mu(None) == (MU_START, "")
    assert slider_mu(0.2) == (0.2, "")
    assert slider_mu(0.9) == (MU_MAX, f"friction μ clamped to {MU_MAX:g}: the design asks "
                              "for 0.9")
    for table, mu, switch in (("[cables]\nfriction = 0.25\n", 0.25, [FRICTION_ON]),
                              ("", MU_START, [])):
        start = controls_from_design(_design(table))
        layout = json.loads(json.dumps(page(start).to_plotly_json(),
                                       default=lambda o: o.to_plotly_json()))
        assert _props(layout, ID.friction_mu)["value"] == mu
        assert _props(layout, ID.path_friction)["value"] == switch


def test_the_friction_switch_is_read_defensively():
    assert switched_on([FRICTION_ON])
    for off in ([], None, FRICTION_ON, ["other"], {"friction": 1}, 1):
        assert not switched_on(off)


def _post(app, callback: dict, inputs: list, state: list) -> dict:
    """POST ``callback`` with these inputs and states; the reply's outputs by id."""
    body = {"output": callback["output"],
            "outputs": [{"id": o.split(".")[0], "property": o.split(".")[1].split("@")[0]}
                        for o in callback["output"].strip(".").split("...")],
            "inputs": [dict(d, value=v) for d, v in zip(callback["inputs"], inputs,
                                                        strict=True)],
            "state": [dict(d, value=v) for d, v in zip(callback["state"], state,
                                                       strict=True)],
            "changedPropIds": [f"{callback['inputs'][0]['id']}."
                               f"{callback['inputs'][0]['property']}"]}
    reply = app.server.test_client().post("/_dash-update-component", json=body,
                                          headers={"Host": "127.0.0.1"})
    return reply.get_json()["response"]


def test_the_card_reads_the_switch_and_the_mu_slider_and_an_upload_sets_them():
    app = create_app()
    card = next(c for c in app._callback_list if c["output"].startswith(".." + ID.path_graph))
    names = [d["id"] for d in card["state"]]
    assert ID.friction_mu in names and ID.path_friction in names
    assert ID.path_eyelets in card["output"]
    # switched on, the slider's mu is read (and checked) before anything is followed
    values = {CONTROL_IDS[k]: v for k, v in CONTROLS.items()}
    state = [{**values, ID.path_text: "1, 2", ID.path_friction: [FRICTION_ON],
              ID.friction_mu: "x"}.get(d["id"]) for d in card["state"]]
    got = _post(app, card, [1], state)
    assert got[ID.path_status]["children"] == "invalid: friction must be a number, got 'x'"
    upload = next(c for c in app._callback_list
                  if any(d["id"] == ID.upload_design for d in c["inputs"]))

    def load(text: str) -> dict:
        return _post(app, upload, ["data:text/plain;base64," +
                                   base64.b64encode(text.encode()).decode()], ["d.toml"])

    got = load(SEG + "[cables]\nfriction = 0.7\n")
    assert got[ID.friction_mu]["value"] == MU_MAX
    assert got[ID.path_friction]["value"] == [FRICTION_ON]
    assert "friction μ clamped to 0.5: the design asks for 0.7" in \
        got[ID.file_status]["children"]
    got = load(SEG)  # no [cables]: frictionless eyelets, the slider left where it is
    assert got[ID.path_friction]["value"] == [] and ID.friction_mu not in got
    got = load(SEG + "[cables]\nfriction = [0.3, 0.1, 0.2]\n")
    assert got[ID.path_friction]["value"] == [] and ID.friction_mu not in got
    assert "not the file's one per eyelet" in got[ID.file_status]["children"]


def _props(node: object, key: str) -> dict | None:
    """The props of the component ``key`` in a layout's JSON (None: not there)."""
    if isinstance(node, dict):
        props = node.get("props")
        if isinstance(props, dict) and props.get("id") == key:
            return props
        node = list(node.values())
    if isinstance(node, list):
        return next((p for p in (_props(v, key) for v in node) if p is not None), None)
    return None
