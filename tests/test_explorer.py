"""The explorer: its pure parts, and end to end in a real headless chromium.

The browser tests start the Dash server on 127.0.0.1 (a free port) in a
thread, drive Debian's chromium through chromedriver, move sliders, type into
the number boxes, upload and download design files, and check that what the
page shows is what the library computes for that design.
"""

from __future__ import annotations

import base64
import json
import math
import shutil
import socket
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("dash")
pytest.importorskip("plotly")

from tenstack.analysis.energy import energy, energy_report
from tenstack.analysis.singularity import singularities
from tenstack.batch.alpha_sing import alpha_sing
from tenstack.explorer import (
    Controls,
    alpha_sing_map,
    alpha_sing_text,
    controls_from_design,
    create_app,
    map_view,
    parse_upload,
    segment_view,
    stack_view,
)
from tenstack.io.designfile import Design, DesignFileError, dump_design, load_design
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs

PAPER = Segment(1.0, 1.0, 1.0, 1.0, 1.0)


# ---------------------------------------------------------------- pure parts


def _controls(**kw: float | str) -> Controls:
    base = dict(h1=1.0, h2=1.0, h3=1.0, l1=1.0, l2=1.0, lam=1.0, plate_mode="l2", k1=1.0,
                k2=1.0, free_length_ratio=0.4, alpha_deg=0.0, segments=3)
    base.update(kw)
    return Controls(**base)  # type: ignore[arg-type]


def test_controls_make_the_design_with_l2_or_lambda():
    d = _controls(l1=2.0, l2=0.7, lam=0.25).design()
    assert d.segment.l2 == 0.7
    d = _controls(l1=2.0, l2=0.7, lam=0.25, plate_mode="lambda").design()
    assert d.segment.l2 == pytest.approx(0.5)
    assert d.springs == Springs(1.0, 1.0, free_length_ratio=0.4)
    with pytest.raises(ValueError, match="l1"):
        _controls(l1=0.0).design()


def test_controls_round_trip_through_a_design():
    design = Design(Segment(0.2, 1.3, 0.4, 2.0, 0.6), Springs(2.0, 0.5, free_length_ratio=0.3))
    c = controls_from_design(design)
    assert c.design().segment == design.segment
    assert c.design().springs == design.springs
    # an absolute free length is shown as its ratio and gives the same l0
    abs_design = Design(design.segment, Springs(1.0, 1.0, free_length=0.9))
    c = controls_from_design(abs_design)
    assert c.design().springs.l0(design.segment) == pytest.approx(0.9)


def test_segment_view_shows_what_the_library_computes():
    seg = Segment(1.0, 1.0, 1.0, 1.0, 0.5)  # the paper's unstable example (Fig. 3 right)
    design = Design(seg, Springs())
    view = segment_view(design, math.radians(10))
    report = energy_report(seg, Springs())
    assert view.alpha_sing == singularities(seg).alpha_sing == report.alpha_sing
    assert not view.stable and "unstable" in view.verdict
    mech, en = view.figures
    limits = next(t for t in en.data if t.name == "singular limits")
    assert max(x for x in limits.x if x is not None) == pytest.approx(
        math.degrees(report.alpha_sing), abs=1e-12)
    cur = next(t for t in en.data if t.name == "current")
    assert cur.y[0] == pytest.approx(float(energy(seg, Springs(), math.radians(10))))
    spine = next(t for t in mech.data if t.name == "spine")
    pts = seg.points(math.radians(10))
    np.testing.assert_allclose(np.c_[spine.x, spine.y], [pts[k] for k in ("a0", "b0", "c0", "d0")])
    stable = segment_view(Design(Segment(0.0, 1.0, 0.0, 1.0, 1.0)), 0.0)  # Fig. 3 left
    assert stable.stable


def test_alpha_sing_map_is_the_batch_kernel_on_the_grid():
    seg = Segment(0.5, 1.0, 0.5, 2.0, 1.0)
    xs, ys, z = alpha_sing_map(seg, "l1", "h2", n=9)
    assert z.shape == (9, 9)
    j, i = 3, 7
    assert z[j, i] == pytest.approx(float(alpha_sing(0.5, ys[j], 0.5, xs[i], 1.0)))
    # lambda as an axis links l2 = lambda l1 (section 5)
    xs, ys, z = alpha_sing_map(seg, "lambda", "h1", n=5)
    assert z[2, 4] == pytest.approx(float(alpha_sing(ys[2], 1.0, 0.5, 2.0, xs[4] * 2.0)))
    for bad in (("l2", "lambda"), ("h1", "h1"), ("h1", "k1")):
        with pytest.raises(ValueError):
            alpha_sing_map(seg, *bad)
    fig = map_view(seg, "h1", "h3", n=5)
    assert fig.data[1].x[0] == 0.5 and fig.data[1].y[0] == 0.5  # the current design


def test_parse_upload_reads_the_design_file_format():
    design = Design(Segment(0.3, 1.2, 0.3, 1.5, 0.75), Springs(1.0, 2.0, free_length_ratio=0.5))
    text = dump_design(design)
    url = "data:application/octet-stream;base64," + base64.b64encode(text.encode()).decode()
    got, mode = parse_upload(url, "d.toml")
    assert got.segment == design.segment and got.springs == design.springs and mode == "l2"
    lam = "[segment]\nh1 = 0\nh2 = 1\nh3 = 0\nl1 = 2\nlambda = 0.5\n"
    got, mode = parse_upload("data:;base64," + base64.b64encode(lam.encode()).decode())
    assert mode == "lambda" and got.segment.l2 == 1.0
    with pytest.raises(DesignFileError, match="unknown key"):
        bad = "[segment]\nh1 = 0\nh2 = 1\nh3 = 0\nl1 = 2\nl3 = 1\n"
        parse_upload("data:;base64," + base64.b64encode(bad.encode()).decode())
    with pytest.raises(DesignFileError):
        parse_upload("data:;base64,@@@")


def test_app_has_the_stable_ids():
    app = create_app()
    layout = str(app.layout)
    for key in ("alpha-sing-value", "stability-verdict", "mechanism-graph", "energy-graph",
                "map-graph", "h1-slider", "lambda-slider", "k1-slider", "alpha-slider",
                "upload-design", "save-design", "download-design", "segments-slider"):
        assert f"'{key}'" in layout or f'"{key}"' in layout, key


# ---------------------------------------------------------------- browser

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver") or (
    "/usr/bin/chromedriver" if Path("/usr/bin/chromedriver").exists() else None)
needs_browser = pytest.mark.skipif(
    CHROMIUM is None or CHROMEDRIVER is None,
    reason="needs Debian's chromium and chromedriver (apt-get install chromium chromium-driver)")


@pytest.fixture(scope="module")
def server():
    from tenstack.explorer.app import make_server

    # compile the numba kernels before the browser waits for the first answers
    design = Design(PAPER, Springs())
    segment_view(design, 0.1)
    map_view(PAPER, "l1", "h2", n=5)
    stack_view(design, 3, "tension", (0.1, 0.0))
    # port 0: the server binds a free port itself and keeps it (no bind-close-rebind race)
    srv = make_server(None, 0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{srv.server_port}/"
    srv.shutdown()
    thread.join(timeout=10)


@pytest.fixture(scope="module")
def downloads():
    with tempfile.TemporaryDirectory(prefix="tenstack-dl-") as d:
        yield Path(d)


@pytest.fixture(scope="module")
def browser(downloads):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--no-first-run", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--window-size=1500,1600"):
        opts.add_argument(arg)
    profile = tempfile.mkdtemp(prefix="tenstack-chromium-")
    opts.add_argument(f"--user-data-dir={profile}")
    opts.binary_location = CHROMIUM
    opts.add_experimental_option("prefs", {"download.default_directory": str(downloads),
                                           "download.prompt_for_download": False})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    driver.set_page_load_timeout(30)
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)


def _wait(driver, predicate, timeout: float = 60.0):
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(driver, timeout, poll_frequency=0.1).until(lambda d: predicate(d))


def _element(driver, css: str):
    """The element once it exists (Dash renders some components asynchronously)."""
    return _wait(driver, lambda d: next(iter(d.find_elements("css selector", css)), None))


def _text(driver, element_id: str) -> str:
    return driver.find_element("id", element_id).text


SLIDERS = 17  # design 6, springs 3, clearance, alpha, segments, stack commands 4, friction mu


def _open(driver, url: str) -> str:
    """Load the page; wait until the first answers arrived and every slider is drawn.

    Dash loads the slider and graph code asynchronously, so the text can be
    there before the thumbs are.
    """
    driver.get(url)
    _wait(driver, lambda d: len(d.find_elements("css selector", "[role=slider]")) == SLIDERS)
    _wait(driver, lambda d: _trace(d, "energy-graph", "E") and _trace(d, "stack-graph", "tip"))
    return _wait(driver, lambda d: _text(d, "alpha-sing-value") or False)


def _trace(driver, graph: str, name: str) -> dict:
    """A trace of a plotly graph as plotly.js holds it (decoded arrays)."""
    script = ("const gd = document.querySelector(arguments[0] + ' .js-plotly-plot');"
              "if (!gd || !gd._fullData) return null;"
              "const t = gd._fullData.find(t => t.name === arguments[1]);"
              "if (!t) return null;"
              "const z = t.z ? Array.from(t.z, r => Array.from(r)) : null;"
              "return {x: Array.from(t.x), y: Array.from(t.y), z: z};")
    return driver.execute_script(script, f"#{graph}", name)


def _set_number(driver, slider_id: str, value: str) -> None:
    """Type a value into a slider's number box (the page's own, ``<key>-box``) and leave it."""
    from selenium.webdriver.common.keys import Keys

    box = driver.find_element("id", slider_id.removesuffix("-slider") + "-box")
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys(value)
    box.send_keys(Keys.TAB)


def _slider_values(driver) -> dict[str, float]:
    out = {}
    for el in driver.find_elements("css selector", ".dash-slider-container"):
        thumb = el.find_elements("css selector", "[role=slider]")
        if thumb:
            out[el.get_attribute("id")] = float(thumb[0].get_attribute("aria-valuenow"))
    return out


@pytest.mark.browser
@needs_browser
def test_browser_slider_changes_alpha_sing_and_plots(server, browser):
    from selenium.webdriver.common.keys import Keys

    first = _open(browser, server)
    assert first == alpha_sing_text(singularities(PAPER).alpha_sing)  # 45 deg, section 3
    # move the h1 slider with the keyboard: End sends it to its maximum (3)
    thumb = browser.find_element("css selector", "#h1-slider [role=slider]")
    thumb.send_keys(Keys.END)
    shown = _wait(browser, lambda d: (t := _text(d, "alpha-sing-value")) != first and t)
    seg = Segment(3.0, 1.0, 1.0, 1.0, 1.0)
    expected = singularities(seg).alpha_sing
    assert shown == alpha_sing_text(expected)
    # the E(alpha) plot moved its singular limits there, and the drawing is the new design
    _wait(browser, lambda d: (t := _trace(d, "energy-graph", "singular limits"))
          and abs(max(v for v in t["x"] if v is not None) - math.degrees(expected)) < 1e-9)
    spine = _wait(browser, lambda d: (t := _trace(d, "mechanism-graph", "spine"))
                  and abs(t["y"][1] - 3.0) < 1e-12 and t)
    pts = seg.points(0.0)
    np.testing.assert_allclose(np.c_[spine["x"], spine["y"]],
                               [pts[k] for k in ("a0", "b0", "c0", "d0")], atol=1e-12)
    curve = _trace(browser, "energy-graph", "E")
    np.testing.assert_allclose(curve["y"], energy(seg, Springs(), np.radians(curve["x"])),
                               rtol=1e-9)


@pytest.mark.browser
@needs_browser
def test_browser_number_boxes_set_design_and_alpha(server, browser):
    first = _open(browser, server)
    _set_number(browser, "l1-slider", "2.5")
    shown = _wait(browser, lambda d: (t := _text(d, "alpha-sing-value")) != first and t)
    seg = Segment(1.0, 1.0, 1.0, 2.5, 1.0)
    assert shown == alpha_sing_text(singularities(seg).alpha_sing)
    _set_number(browser, "alpha-slider", "20")
    cur = _wait(browser, lambda d: (t := _trace(d, "energy-graph", "current"))
                and abs(t["x"][0] - 20.0) < 1e-9 and t)
    assert cur["y"][0] == pytest.approx(float(energy(seg, Springs(), math.radians(20))),
                                        rel=1e-12)
    report = energy_report(seg, Springs())
    verdict = _text(browser, "stability-verdict")
    assert ("stable from the home pose" in verdict) == report.stable_up_to_singularity
    # the map marks the current design
    mark = _wait(browser, lambda d: (t := _trace(d, "map-graph", "current design"))
                 and abs(t["x"][0] - 2.5) < 1e-12 and t)
    assert mark["y"][0] == 1.0  # default axes: x = l1, y = h2


@pytest.mark.browser
@needs_browser
def test_browser_a_typed_value_out_of_range_is_clamped_and_said(server, browser):
    from selenium.webdriver.common.keys import Keys

    first = _open(browser, server)
    _set_number(browser, "h2-slider", "-1")
    note = _wait(browser, lambda d: _text(d, "h2-note") or False)
    assert note == "h2 = -1 is outside [0, 3]: set to 0"
    _wait(browser, lambda d: _slider_values(d)["h2-slider"] == 0.0)
    # the design drawn is h2 = 0: c0 on b0 (its alpha_sing is the same 45 deg)
    _wait(browser, lambda d: (t := _trace(d, "mechanism-graph", "spine"))
          and abs(t["y"][2] - 1.0) < 1e-12)
    assert _text(browser, "alpha-sing-value") == first == alpha_sing_text(
        singularities(Segment(1.0, 0.0, 1.0, 1.0, 1.0)).alpha_sing)
    assert browser.find_element("id", "h2-box").get_attribute("value") == "-1"
    # moving the slider puts its value in the box and clears the note
    browser.find_element("css selector", "#h2-slider [role=slider]").send_keys(Keys.END)
    _wait(browser, lambda d: d.find_element("id", "h2-box").get_attribute("value") == "3")
    _wait(browser, lambda d: _text(d, "h2-note") == "")


@pytest.mark.browser
@needs_browser
def test_browser_loads_and_saves_design_files(server, browser, downloads, tmp_path):
    first = _open(browser, server)
    design = Design(Segment(0.0, 1.5, 0.0, 2.0, 1.0), Springs(2.0, 2.0, free_length_ratio=0.3))
    path = tmp_path / "upload.toml"
    path.write_text(dump_design(design), encoding="utf-8")
    _element(browser, "#upload-design input[type=file]").send_keys(str(path))
    shown = _wait(browser, lambda d: (t := _text(d, "alpha-sing-value")) != first and t)
    assert shown == alpha_sing_text(singularities(design.segment).alpha_sing)
    values = _slider_values(browser)
    assert values["h2-slider"] == 1.5 and values["l1-slider"] == 2.0
    assert values["k1-slider"] == 2.0 and values["free_length_ratio-slider"] == 0.3
    assert "loaded upload.toml" in _text(browser, "file-status")
    # save: the browser downloads a design file that reads back as the same design
    browser.find_element("id", "save-design").click()
    target = downloads / "design.toml"
    _wait(browser, lambda d: target.exists() and target.stat().st_size > 0)
    time.sleep(0.2)  # chromium renames the .crdownload when done; the file is complete now
    back = load_design(target)
    assert back.segment == design.segment and back.springs == design.springs
    # a broken file is refused with a message and changes nothing
    bad = tmp_path / "bad.toml"
    bad.write_text("[segment]\nh1 = 1\n", encoding="utf-8")
    _element(browser, "#upload-design input[type=file]").send_keys(str(bad))
    _wait(browser, lambda d: "not loaded" in _text(d, "file-status"))
    assert "missing key segment.h2" in _text(browser, "file-status")
    assert _text(browser, "alpha-sing-value") == shown


def test_stack_view_is_the_statics_equilibrium():
    from tenstack import statics
    from tenstack.kinematics.chain import cable_lengths
    from tenstack.model.stack import Stack

    design = Design(Segment(0.5, 1.0, 0.5, 2.0, 1.0), Springs())
    view = stack_view(design, 3, "tension", (1.0, 0.0))
    stack = Stack.regular(design.segment, 3, design.springs)
    eq = statics.equilibrium(stack, tensions=(1.0, 0.0))
    assert eq.success and view.stable == eq.stable
    np.testing.assert_allclose(view.tip, eq.tip, atol=1e-9)
    tip = next(t for t in view.figure.data if t.name == "tip")
    assert (tip.x[0], tip.y[0]) == pytest.approx(tuple(eq.tip[:2]), abs=1e-9)
    home = stack_view(design, 2, "length", (0.0, 0.0))
    assert home.alphas == pytest.approx((0.0, 0.0), abs=1e-12)
    assert "home" in home.readout
    assert cable_lengths(Stack.regular(design.segment, 2), np.zeros(2))[0] == pytest.approx(
        float(home.readout.split("cable lengths ")[1].split(",")[0]), abs=1e-4)
    with pytest.raises(ValueError, match="mode"):
        stack_view(design, 3, "angle", (0.0, 0.0))
    # degenerate designs are reported on the page, not raised into the server
    limp = stack_view(Design(design.segment, Springs(0.0, 0.0)), 3, "tension", (1.0, 0.0))
    assert not limp.stable and "no springs" in limp.verdict
    flat = stack_view(Design(Segment(0.0, 0.0, 0.0, 1.0, 1.0)), 2, "tension", (0.5, 0.0))
    assert not flat.stable and flat.tip is None


@pytest.mark.browser
@needs_browser
def test_browser_stack_tension_slider_moves_the_stack(server, browser):
    from tenstack import statics
    from tenstack.model.stack import Stack

    _open(browser, server)
    before = _wait(browser, lambda d: _trace(d, "stack-graph", "tip"))
    _set_number(browser, "tension-left-slider", "0.1")
    tip = _wait(browser, lambda d: (t := _trace(d, "stack-graph", "tip"))
                and t["x"] != before["x"] and t)
    eq = statics.equilibrium(Stack.regular(PAPER, 3, Springs()), tensions=(0.1, 0.0))
    assert eq.success
    assert (tip["x"][0], tip["y"][0]) == pytest.approx(tuple(eq.tip[:2]), abs=1e-8)
    verdict = _text(browser, "stack-verdict")
    assert verdict.startswith("stable" if eq.stable else "unstable")


@pytest.mark.browser
@needs_browser
def test_browser_taper_mode_and_map_axes(server, browser):
    from tenstack.explorer import MAP_RESOLUTION, RANGES

    first = _open(browser, server)
    # give the platform as the taper lambda = l2/l1 (section 5) instead of l2
    browser.find_element("css selector", "#plate-mode input[value=lambda]").click()
    _wait(browser, lambda d: d.find_element("id", "lambda-row").is_displayed())
    _set_number(browser, "lambda-slider", "0.5")
    shown = _wait(browser, lambda d: (t := _text(d, "alpha-sing-value")) != first and t)
    seg = Segment(1.0, 1.0, 1.0, 1.0, 0.5)
    assert shown == alpha_sing_text(singularities(seg).alpha_sing)
    assert "unstable" in _text(browser, "stability-verdict")  # Fig. 3 (right) of the paper
    # put lambda on the map's x axis: the heat map is the batch kernel over it
    _element(browser, "#map-x").click()
    option = _wait(browser, lambda d: next((o for o in d.find_elements(
        "css selector", "[role=option]") if o.text.strip() == "lambda"), None))
    option.click()
    lo, hi, _ = RANGES["lambda"]
    heat = _wait(browser, lambda d: (t := _trace(d, "map-graph", "alpha_sing"))
                 and abs(t["x"][-1] - hi) < 1e-12 and t)
    xs = np.linspace(lo, hi, MAP_RESOLUTION)
    np.testing.assert_allclose(heat["x"], xs, rtol=0, atol=1e-12)
    j, i = 40, 60
    h2 = heat["y"][j]
    expected = math.degrees(float(alpha_sing(1.0, h2, 1.0, 1.0, xs[i] * 1.0)))
    assert heat["z"][j][i] == pytest.approx(expected, abs=1e-9)
    mark = _trace(browser, "map-graph", "current design")
    assert mark["x"][0] == pytest.approx(0.5) and mark["y"][0] == pytest.approx(1.0)


def _find_props(node, component_id):
    """The props of the component with ``component_id`` in a Dash layout (JSON)."""
    if isinstance(node, dict):
        props = node.get("props", {})
        if isinstance(props, dict) and props.get("id") == component_id:
            return props
        children = list(node.values())
    elif isinstance(node, list):
        children = node
    else:
        return None
    for child in children:
        found = _find_props(child, component_id)
        if found is not None:
            return found
    return None


def test_cli_explore_serves_on_localhost(tmp_path):
    """``tenstack explore --no-browser`` serves the page on 127.0.0.1 until stopped."""
    import subprocess
    import sys
    import urllib.request

    design = tmp_path / "d.toml"
    design.write_text(dump_design(Design(Segment(0.0, 1.0, 0.0, 1.0, 1.0))), encoding="utf-8")
    # --port 0: the server binds a free port and prints it (no bind-close-rebind race)
    proc = subprocess.Popen([sys.executable, "-m", "tenstack", "explore", "--no-browser",
                             "--port", "0", "--design", str(design)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        first = proc.stdout.readline()
        port = int(first.split("http://127.0.0.1:")[1].split("/")[0])
        deadline = time.monotonic() + 60
        page = None
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2) as r:
                    page = r.read().decode()
                break
            except OSError:
                time.sleep(0.2)
        assert page is not None and "tenstack explorer" in page, proc.stderr.read()
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/_dash-layout", timeout=5) as r:
            layout = json.loads(r.read().decode())
        # the design file given on the command line is what the page starts from
        props = _find_props(layout, "h1-slider")
        assert props is not None and props["value"] == 0.0
        assert _find_props(layout, "h2-slider")["value"] == 1.0
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    # one calm line, no development-server banner, no access log of the requests
    assert "a local server for this machine only; Ctrl-C stops it" in first
    assert proc.stdout.read() == "" and proc.stderr.read() == ""


def test_the_server_prints_nothing_and_leaves_logging_alone(capfd):
    """No Flask/werkzeug banner or access lines, and no logging configured on the way."""
    import logging
    import urllib.request

    from tenstack.explorer.app import make_server

    werkzeug_log = logging.getLogger("werkzeug")
    before = (werkzeug_log.level, list(werkzeug_log.handlers), list(logging.root.handlers))
    srv = make_server(None, 0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        for path in ("", "_dash-layout", "no-such-page"):
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{srv.server_port}/{path}",
                                            timeout=10) as r:
                    assert r.status == 200
            except urllib.error.HTTPError as exc:
                assert exc.code == 404 and path == "no-such-page"
    finally:
        srv.shutdown()
        thread.join(timeout=10)
        srv.server_close()
    out, err = capfd.readouterr()
    assert out == "" and err == ""
    assert (werkzeug_log.level, list(werkzeug_log.handlers), list(logging.root.handlers)) \
        == before


@pytest.mark.parametrize("args, message", [
    (["explore", "--no-browser", "--design", "missing.toml"], "not found"),
    (["explore", "--no-browser", "--port", "65536"], "--port"),
])
def test_cli_explore_errors_are_one_line(tmp_path, monkeypatch, capsys, args, message):
    from tenstack.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_cli_explore_refuses_a_busy_port(capsys):
    from tenstack.cli import main

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        assert main(["explore", "--no-browser", "--port", str(s.getsockname()[1])]) == 2
    err = capsys.readouterr().err
    assert "cannot serve on 127.0.0.1" in err and err.count("\n") == 1
