"""Commands to look at a design: ``animate segment``, ``animate stack``, ``explore``.

Command paths of ``animate stack`` (the cable commands the stack follows):

* waypoints, ``"T1,T2;T1,T2;..."``: the path starts at the home command and
  runs in straight lines through every waypoint, sampled at ``--frames``
  points spread evenly along its length. Home is tensions (0, 0); for
  ``--lengths-path`` the waypoints are *changes* of the cable lengths from
  their home lengths (negative = cable pulled in), e.g. ``"-0.3,0;0,-0.3;0,0"``.
* a CSV file (``*.csv``) in the labelled format of :mod:`tenstack.io.paths`:
  one command per row, used as given (one frame per row). Header
  ``T_left,T_right`` for tensions; ``L_left,L_right`` (absolute lengths) or
  ``dL_left,dL_right`` (changes from home) for lengths.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from tenstack.cli import app
from tenstack.cli.common import (
    Segments,
    SpringFlags,
    require,
    springs_for,
    stack_of,
    with_design,
    with_springs,
)
from tenstack.io.designfile import Design
from tenstack.io.paths import Mode, command_path

animate_app = typer.Typer(help="Animations (GIF always, MP4 when ffmpeg is installed).",
                          no_args_is_help=True)
app.add_typer(animate_app, name="animate")

FramesOpt = Annotated[int | None, typer.Option("--frames", help="number of frames")]
FpsOpt = Annotated[int, typer.Option("--fps", help="frames per second")]
SizeOpt = Annotated[tuple[int, int] | None,
                    typer.Option("--size", help="frame size in pixels: W H (default 960 420)")]
OutOpt = Annotated[Path, typer.Option("--out", help="output file, .gif or .mp4")]

def _size(size: tuple[int, int] | None) -> tuple[int, int]:
    from tenstack.plotting.animation import DEFAULT_SIZE

    return DEFAULT_SIZE if size is None else (int(size[0]), int(size[1]))


def _check_out(out: Path) -> None:
    from tenstack.plotting.animation import ffmpeg_available

    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"--out must end in .gif or .mp4, got {out.name!r}")
    if suffix == ".mp4" and not ffmpeg_available():
        raise ValueError("writing MP4 needs ffmpeg, which was not found; use --out FILE.gif")


@animate_app.command("segment")
@with_springs
@with_design
def animate_segment(
    out: OutOpt = Path("segment.gif"),
    frames: FramesOpt = None,
    fps: FpsOpt = 24,
    size: SizeOpt = None,
    *, design_: Design, springs_: SpringFlags,
) -> None:
    """One segment sweeping alpha between its singular limits, E(alpha) beside it."""
    from tenstack.plotting.animation import DEFAULT_FRAMES, check_frames, segment_animation

    _check_out(out)
    n = check_frames(DEFAULT_FRAMES if frames is None else frames, "--frames")
    anim = segment_animation(design_.segment, springs_for(design_, springs_),
                             frames=n, fps=fps, size=_size(size))
    try:
        anim.save(out)
    finally:
        anim.close()
    typer.echo(f"wrote {out} ({anim.frames} frames, {anim.fps} fps)")


@animate_app.command("stack")
@with_springs
@with_design
def animate_stack(
    tensions_path: Annotated[str | None, typer.Option(
        "--tensions-path", help="cable tensions: waypoints 'T1,T2;T1,T2' from (0,0), or a CSV")
    ] = None,
    lengths_path: Annotated[str | None, typer.Option(
        "--lengths-path", help="cable lengths: waypoints of changes from home 'dL1,dL2;...', "
                               "or a CSV")] = None,
    segments: Segments = None,
    show: Annotated[str | None, typer.Option(
        "--show", help="plot 'tension' or 'length' beside the stack (default: the command)")
    ] = None,
    out: OutOpt = Path("stack.gif"),
    frames: FramesOpt = None,
    fps: FpsOpt = 24,
    size: SizeOpt = None,
    *, design_: Design, springs_: SpringFlags,
) -> None:
    """The stack following a cable command path (tension or length control)."""
    from tenstack import statics
    from tenstack.kinematics.chain import cable_lengths
    from tenstack.plotting.animation import check_frames, stack_animation

    if (tensions_path is None) == (lengths_path is None):
        raise typer.BadParameter("give exactly one of --tensions-path, --lengths-path")
    if show not in (None, "tension", "length"):
        raise typer.BadParameter(f"--show must be 'tension' or 'length', got {show!r}")
    _check_out(out)
    if frames is not None:
        check_frames(frames, "--frames")
    mode: Mode = "tension" if tensions_path is not None else "length"
    stack = stack_of(design_, springs_, segments)
    home = cable_lengths(stack, np.zeros(stack.n))
    spec = tensions_path if tensions_path is not None else lengths_path
    assert spec is not None
    commands = command_path(spec, mode, home, frames)
    check_frames(len(commands), f"the frames of {spec}")  # before any equilibrium is sought
    traj = statics.trajectory(stack, commands, mode=mode)
    anim = stack_animation(stack, traj, show=show, fps=fps, size=_size(size))
    try:
        anim.save(out)
    finally:
        anim.close()
    if not traj.success:  # the file shows it; say it too (stderr keeps stdout clean)
        print(f"tenstack: warning: {traj.reason}", file=sys.stderr)
    typer.echo(f"wrote {out} ({anim.frames} frames, {anim.fps} fps, "
               f"{len(traj.snaps)} snap-through(s))")


@app.command("explore")
def explore_cmd(
    port: Annotated[int, typer.Option("--port", help="port on 127.0.0.1 (0: a free one; the "
                                      "URL printed says which)")] = 8050,
    design: Annotated[Path | None, typer.Option("--design",
                                                help="TOML design file to start from")] = None,
    no_browser: Annotated[bool, typer.Option("--no-browser",
                                             help="do not open a web browser")] = False,
) -> None:
    """Interactive explorer in the browser (Dash + Plotly, local only)."""
    from tenstack.io.designfile import load_design

    if not 0 <= port <= 65535:
        raise typer.BadParameter(f"--port must lie in [0, 65535], got {port}")
    start = load_design(design) if design is not None else None
    require("dash", "plotly")
    import threading
    import webbrowser

    from tenstack.explorer.app import make_server

    try:  # bound here, once: a busy port is one line, and no other process can take it
        server = make_server(start, port)
    except OSError as exc:
        raise ValueError(f"cannot serve on 127.0.0.1:{port}: {exc.strerror}") from None
    url = f"http://127.0.0.1:{server.server_port}/"
    # one calm line instead of a web framework's development-server warning
    typer.echo(f"tenstack explorer on {url}  (a local server for this machine only; "
               "Ctrl-C stops it)")
    if not no_browser:
        threading.Timer(1.0, webbrowser.open, args=(url,)).start()
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        typer.echo("tenstack explorer stopped")
    finally:
        server.server_close()
