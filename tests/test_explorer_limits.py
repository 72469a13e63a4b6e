"""The explorer cannot be abused: Host checked, bodies and work capped, every
malformed callback a message on the page, Ctrl-C stops it (items 5, 15, 16).

Requests go through Dash's own endpoint (Flask's test client), as a page -- or
another program on this machine -- would send them.
"""

from __future__ import annotations

import base64

import pytest

pytest.importorskip("dash")
pytest.importorskip("plotly")

from tenstack.explorer import create_app
from tenstack.explorer.app import MAX_REQUEST_BYTES, host_name
from tenstack.explorer.controls import (
    CONTROL_IDS,
    MAP_RESOLUTIONS,
    MAX_SEGMENTS,
    MapChoice,
    StackCommand,
    parse_upload,
)
from tenstack.io.designfile import DesignFileError
from tenstack.io.textfile import MAX_FILE_BYTES

DESIGN = {"h1": 1.0, "h2": 1.0, "h3": 1.0, "l1": 1.0, "l2": 1.0, "lam": 1.0,
          "plate_mode": "l2", "k1": 1.0, "k2": 1.0, "free_length_ratio": 0.4}
STACK = {"segments": 2, "stack_mode": "tension", "tension_left": 0.1, "tension_right": 0.0,
         "dlength_left": 0.0, "dlength_right": 0.0}
MAP = {"map_x": "l1", "map_y": "h2", "map_resolution": 41}


@pytest.fixture(scope="module")
def app():
    return create_app()


def _callback(app, output: str) -> dict:
    """The callback whose first output is ``output``, else the one reading input ``output``."""
    for c in app._callback_list:
        if c["output"].startswith((".." + output + ".", output + ".")):
            return c
    return next(c for c in app._callback_list
                if any(d["id"] == output for d in c["inputs"]))


def post(app, output: str, values: dict[str, object], *, state: dict[str, object] | None = None,
         host: str = "127.0.0.1:8050"):
    """POST the callback writing ``output`` with named values; the Flask reply."""
    cb = _callback(app, output)
    outs = cb["output"].strip(".").split("...")
    by_id = {CONTROL_IDS.get(k, k): v for k, v in values.items()}
    st = {CONTROL_IDS.get(k, k): v for k, v in (state or {}).items()}
    body = {"output": cb["output"],
            "outputs": [{"id": o.split(".")[0], "property": o.split(".")[1].split("@")[0]}
                        for o in outs],
            "inputs": [dict(d, value=by_id.get(d["id"])) for d in cb["inputs"]],
            "state": [dict(d, value=st.get(d["id"])) for d in cb["state"]],
            "changedPropIds": [f"{cb['inputs'][0]['id']}.{cb['inputs'][0]['property']}"]}
    return app.server.test_client().post("/_dash-update-component", json=body,
                                         headers={"Host": host})


def response(reply) -> dict:
    assert reply.status_code in (200, 204), (reply.status_code, reply.data[:300])
    return reply.get_json()["response"] if reply.status_code == 200 else {}


# ---------------------------------------------------------------- Host and size


@pytest.mark.parametrize("host, code", [
    ("127.0.0.1:8050", 200), ("localhost:8050", 200), ("LOCALHOST", 200),
    ("evil.example:8050", 421), ("127.0.0.1.evil.example", 421), ("", 421),
    ("[::1]:8050", 421),
])
def test_only_local_host_names_are_answered(app, host, code):
    page = app.server.test_client().get("/", headers={"Host": host})
    assert page.status_code == code
    reply = post(app, "mechanism-graph", {**DESIGN, "alpha_deg": 0}, host=host)
    assert reply.status_code == code


def test_host_names_are_read_without_the_port():
    assert host_name("LocalHost:8050") == "localhost"
    assert host_name("127.0.0.1") == "127.0.0.1"
    assert host_name("[::1]:80") == "[::1]"
    assert host_name("a:b:c") == "a:b:c"


def test_a_request_body_over_the_cap_is_413(app):
    big = b"x" * (MAX_REQUEST_BYTES + 1)
    reply = app.server.test_client().post("/_dash-update-component", data=big,
                                          headers={"Host": "127.0.0.1",
                                                   "Content-Type": "application/json"})
    assert reply.status_code == 413


# ---------------------------------------------------------------- capped work


def test_segments_and_map_grid_are_clamped_and_the_page_says_so(app):
    got = response(post(app, "stack-graph", {**DESIGN, **STACK, "segments": 1500}))
    assert f"segments clamped to {MAX_SEGMENTS} (asked for 1,500)" in \
        got["stack-verdict"]["children"]
    got = response(post(app, "map-graph", {**DESIGN, **MAP, "map_resolution": 1500}))
    top = MAP_RESOLUTIONS[-1]
    assert got["map-status"]["children"] == f"map grid clamped to {top} x {top} (asked for 1,500)"
    assert got["map-graph"]["figure"]["data"][0]["z"]["shape"] == f"{top}, {top}"
    assert MapChoice.parse({**MAP, "map_resolution": 10**9}).n == top
    assert StackCommand.parse({**STACK, "segments": 10**7}).segments == MAX_SEGMENTS


# ---------------------------------------------------------------- malformed values

BAD_VALUES = [None, "x", "", "1e400", float("inf"), -1e308, 1e308, True, [1, 2], {"a": 1},
              0, -1]


@pytest.mark.parametrize("bad", BAD_VALUES, ids=repr)
def test_no_malformed_value_is_a_server_error(app, bad):
    """Every callback, every value of any JSON type: a reply, never HTTP 500."""
    for name in (*DESIGN, "alpha_deg"):
        response(post(app, "mechanism-graph", {**DESIGN, "alpha_deg": 0, name: bad}))
    for name in (*DESIGN, *STACK):
        response(post(app, "stack-graph", {**DESIGN, **STACK, name: bad}))
    for name in ("h2", "plate_mode", *MAP):
        response(post(app, "map-graph", {**DESIGN, **MAP, name: bad}))
    response(post(app, "l2-row", {"plate_mode": "lambda"},
                  state={"l1": bad, "l2": 1.0, "lam": 0.5}))
    response(post(app, "tension-left-row", {"stack_mode": bad}))
    response(post(app, "upload-design", {"upload-design": bad},
                  state={"upload-design": "d.toml"}))


@pytest.mark.parametrize("values, message", [
    ({"h2": 1e308}, "h2 = 1e+308 is the largest length"),
    ({"h2": "x"}, "h2 must be a number"),
    ({"h2": [1]}, "h2 must be a number"),
    ({"alpha_deg": 1e9}, "α must lie in"),
])
def test_a_malformed_design_is_a_message_on_the_page(app, values, message):
    got = response(post(app, "mechanism-graph", {**DESIGN, "alpha_deg": 0, **values}))
    assert message in got["design-error"]["children"]


@pytest.mark.parametrize("segments, message", [(0, "segments must be at least 1"),
                                                (-1, "segments must be at least 1"),
                                                ("x", "segments must be a number"),
                                                (2.5, "segments must be a whole number")])
def test_bad_segment_counts_are_a_message(app, segments, message):
    got = response(post(app, "stack-graph", {**DESIGN, **STACK, "segments": segments}))
    assert message in got["stack-verdict"]["children"]


def _upload(text: str) -> str:
    return "data:text/plain;base64," + base64.b64encode(text.encode()).decode()


SEG = "[segment]\nh1 = 1\nh2 = 1\nh3 = 1\nl1 = 1\nl2 = 1\n"


@pytest.mark.parametrize("contents, message", [
    (_upload("a = " + "[" * 3000 + "]" * 3000), "nested too deeply"),
    (_upload(SEG + "[stack]\nsegments = \"x\"\n"), "[stack]: segments must be a whole number"),
    (_upload(SEG + "[stack]\nscale = 1e200\n"), "scale 1e+200"),
    (_upload("[segment]\nh1 = 1e308\nh2 = 1\nh3 = 1\nl1 = 1\nl2 = 1\n"), "largest length"),
    (42, "not a readable design file"),
    ([1, 2], "not a readable design file"),
    ("no comma", "not a readable text file"),
    (_upload("#" * (MAX_FILE_BYTES + 10)), "bytes; a design file has at most"),
    ("data:;base64," + "A" * (3 * MAX_FILE_BYTES), "not a readable design file"),
], ids=lambda v: repr(v)[:40])
def test_bad_uploads_are_a_status_line(app, contents, message):
    with pytest.raises(DesignFileError, match=message.replace("[", r"\[").replace("+", r"\+")):
        parse_upload(contents, "d.toml")
    reply = post(app, "upload-design", {"upload-design": contents},
                 state={"upload-design": "d.toml"})
    if len(str(contents)) > MAX_REQUEST_BYTES:
        assert reply.status_code == 413  # refused before it is read
        return
    assert response(reply)["file-status"]["children"].startswith("not loaded: ")


def test_an_upload_of_a_long_stack_is_loaded_with_its_segments_clamped(app):
    got = response(post(app, "upload-design", {"upload-design": _upload(
        SEG + "[stack]\nsegments = 9\n")}, state={"upload-design": "d.toml"}))
    assert got["segments-slider"]["value"] == MAX_SEGMENTS
    assert "segments clamped to 5: the file asks for 9" in got["file-status"]["children"]


# ---------------------------------------------------------------- Ctrl-C


def test_ctrl_c_stops_the_server_while_a_callback_computes(tmp_path):
    import json
    import signal
    import subprocess
    import sys
    import threading
    import time
    import urllib.request

    proc = subprocess.Popen([sys.executable, "-m", "tenstack", "explore", "--no-browser",
                             "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        assert proc.stdout is not None
        port = int(proc.stdout.readline().split("http://127.0.0.1:")[1].split("/")[0])
        app = create_app()
        cb = _callback(app, "stack-graph")
        values = {CONTROL_IDS[k]: v for k, v in {**DESIGN, **STACK, "segments": 5,
                                                  "tension_left": 3.0}.items()}
        body = json.dumps({"output": cb["output"], "outputs": [
            {"id": o.split(".")[0], "property": o.split(".")[1].split("@")[0]}
            for o in cb["output"].strip(".").split("...")],
            "inputs": [dict(d, value=values.get(d["id"])) for d in cb["inputs"]],
            "state": [], "changedPropIds": ["segments-slider.value"]}).encode()

        def busy() -> None:
            req = urllib.request.Request(f"http://127.0.0.1:{port}/_dash-update-component",
                                         data=body, headers={"Content-Type": "application/json"})
            try:
                urllib.request.urlopen(req, timeout=60).read()
            except OSError:
                pass

        threading.Thread(target=busy, daemon=True).start()
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 0
        assert "Traceback" not in proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
