"""Regenerate the README's pictures: docs/img/explorer.png and two animations.

    python docs/make_visuals.py

Needs the ``explore`` extra, and Debian's chromium + chromedriver for the
screenshot (skipped with a message otherwise). Everything is drawn by the
library (tenstack.plotting.animation, tenstack.explorer).
"""

from __future__ import annotations

import shutil
import socket
import sys
import tempfile
import threading
import time
from pathlib import Path

from tenstack.cli import main
from tenstack.io.designfile import Design
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs

OUT = Path(__file__).resolve().parent / "img"
TAPERED = Design(Segment(0.5, 1.4, 0.5, 2.0, 1.0), Springs())


def animations() -> None:
    small = ["--size", "720", "316"]
    paper = ["--h1", "0", "--h2", "1", "--h3", "0", "--l1", "1", "--l2", "1"]
    main(["animate", "segment", *paper, "--frames", "48", "--fps", "16", *small,
          "--out", str(OUT / "segment.gif")])
    tapered = ["--h1", "0.5", "--h2", "1.4", "--h3", "0.5", "--l1", "2", "--l2", "1"]
    main(["animate", "stack", *tapered, "--tensions-path", "1.2,0;0,1.2;0,0", "--frames", "60",
          "--fps", "16", *small, "--out", str(OUT / "stack.gif")])


def screenshot() -> None:
    chromium, driver_path = shutil.which("chromium"), shutil.which("chromedriver")
    if chromium is None or driver_path is None:
        print("no chromium/chromedriver: explorer screenshot skipped", file=sys.stderr)
        return
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.keys import Keys
    from werkzeug.serving import make_server

    from tenstack.explorer import create_app

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    srv = make_server("127.0.0.1", port, create_app(TAPERED).server, threaded=True)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    opts = webdriver.ChromeOptions()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--no-first-run", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--window-size=1440,1480",
                f"--user-data-dir={tempfile.mkdtemp(prefix='tenstack-shot-')}"):
        opts.add_argument(arg)
    opts.binary_location = chromium
    d = webdriver.Chrome(service=Service(driver_path), options=opts)
    try:
        d.get(f"http://127.0.0.1:{port}/")
        time.sleep(3)
        for box_id, value in (("alpha-box", "25"), ("tension-left-box", "1.2")):
            box = d.find_element("id", box_id)  # the page's own number box of the slider
            box.send_keys(Keys.CONTROL, "a")
            box.send_keys(value)
            box.send_keys(Keys.TAB)
        time.sleep(3)
        d.save_screenshot(str(OUT / "explorer.png"))
    finally:
        d.quit()
        srv.shutdown()


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    animations()
    screenshot()
