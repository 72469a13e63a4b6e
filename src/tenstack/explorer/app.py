"""The explorer's Dash app: the page (:mod:`~tenstack.explorer.layout`) wired
to the views (:mod:`~tenstack.explorer.callbacks`), and the local server.

Threat model: the server listens on 127.0.0.1 only, so only programs on this
machine reach it -- but a web page open in the browser is such a program. A
page on another site may point its own host name at 127.0.0.1 (DNS
rebinding) and post requests: they carry that site's name as ``Host``, so
every request whose Host is not ``127.0.0.1``, ``localhost`` or the bound
address is refused (421). Request bodies are capped (:data:`MAX_REQUEST_BYTES`,
413 beyond), and each callback caps the work a value may ask for.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from tenstack.explorer.controls import DEFAULT_DESIGN, controls_from_design
from tenstack.io.designfile import Design
from tenstack.io.textfile import MAX_FILE_BYTES

if TYPE_CHECKING:
    import dash

#: The largest request body accepted: an uploaded design file (base64, in a
#: JSON request with the page's state) fits with room to spare.
MAX_REQUEST_BYTES = 2 * MAX_FILE_BYTES + (256 << 10)
#: The host names a request may give besides the bound address.
LOCAL_HOSTS = ("127.0.0.1", "localhost")


def create_app(design: Design | None = None, hosts: tuple[str, ...] = LOCAL_HOSTS
               ) -> dash.Dash:
    """The Dash app, initialised with ``design`` (default: the paper's example).

    Only requests whose ``Host`` names one of ``hosts`` (any port) are answered.
    """
    import dash

    from tenstack.explorer import callbacks, layout
    from tenstack.plotting import plotly as pp

    # the package, not this module: Flask looks for the page's assets beside it
    app = dash.Dash("tenstack.explorer", title="tenstack explorer", update_title=None,
                    serve_locally=True)
    app.index_string = app.index_string.replace(
        "{%css%}", "{%css%}<style>" + layout.css() + "</style>")
    app.layout = layout.page(controls_from_design(design or DEFAULT_DESIGN))
    callbacks.register(app)
    _guard(app.server, hosts)
    _ = pp  # the figure builders are imported here so a missing plotly fails early
    return app


def _guard(server: Any, hosts: tuple[str, ...]) -> None:
    """Refuse requests to another host name (421) and bodies over the cap (413)."""
    from flask import request

    allowed = {h.lower() for h in hosts}
    server.config["MAX_CONTENT_LENGTH"] = MAX_REQUEST_BYTES

    def check_host() -> tuple[str, int] | None:
        if host_name(request.host) not in allowed:
            return "tenstack explorer: this server answers only to 127.0.0.1 and localhost\n", 421
        return None

    server.before_request(check_host)


def host_name(host: str) -> str:
    """The name part of a ``Host`` header (``[::1]:8050`` -> ``[::1]``), lower case."""
    h = host.strip().lower()
    if h.startswith("["):
        return h[: h.find("]") + 1] if "]" in h else h
    return h.rsplit(":", 1)[0] if h.count(":") == 1 else h


def make_server(design: Design | None = None, port: int = 8050,
                host: str = "127.0.0.1") -> Any:
    """A threaded WSGI server of the explorer, bound now (port 0: a free one;
    read it back as ``server.server_port``). ``OSError`` if it cannot bind."""
    import socket

    from werkzeug.serving import make_server as werkzeug_server

    # bound here: werkzeug's own bind prints to stderr and exits on a busy port
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))
        sock.listen(128)
        app = create_app(design, hosts=tuple(dict.fromkeys((*LOCAL_HOSTS, host))))
        server = werkzeug_server(host, port, app.server, threaded=True, fd=sock.fileno())
        server.server_port = int(server.socket.getsockname()[1])  # set by bind, not by fd
        return server
    finally:
        sock.close()  # the server holds its own duplicate of the socket


def serve(design: Design | None = None, port: int = 8050, open_browser: bool = True,
          host: str = "127.0.0.1") -> None:
    """Run the explorer until interrupted (Ctrl-C). Local only by default.

    The server is bound before the browser is opened; Ctrl-C closes it and
    returns (requests still being answered run in daemon threads, which do
    not keep the process alive).
    """
    import threading
    import webbrowser

    server = make_server(design, port, host)
    if open_browser:
        url = f"http://{host}:{server.server_port}/"
        threading.Timer(1.0, webbrowser.open, args=(url,)).start()
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
