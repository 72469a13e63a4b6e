"""Command paths: the cable commands (T_left, T_right) or (L_left, L_right) a stack follows.

A path is an (S, 2) array of commands, built from two ends, from waypoints, or
read from a file. The two file formats differ, and both are accepted where
they always were:

* **plain** (:func:`read_plain_commands`; ``tenstack stack trajectory --path``):
  one command a line, two numbers separated by ``,`` or ``;`` (further cells
  are ignored). Blank lines and lines starting with ``#`` are skipped; a first
  line that is not two numbers is a header. The numbers are used as given, in
  the unit of the command's ``--mode`` (tensions, or absolute cable lengths).
* **labelled** (:func:`read_labelled_commands`; ``tenstack animate stack``
  with a path ending in ``.csv``): a header names the columns and so says what
  they are -- ``T_left,T_right`` tensions, ``L_left,L_right`` absolute cable
  lengths, ``dL_left,dL_right`` changes of the cable lengths from their home
  lengths -- then at least two rows of exactly two finite numbers.

Waypoints (:func:`parse_waypoints`) are ``"a,b;c,d;..."``; :func:`ramp` runs
through them in straight lines, evenly by length.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.io.textfile import read_small_text

FloatArray = NDArray[np.float64]
Mode = Literal["tension", "length"]

#: Header of a labelled command file (lower case) -> (mode, relative to home).
LABELLED_COLUMNS: dict[tuple[str, str], tuple[Mode, bool]] = {
    ("t_left", "t_right"): ("tension", False),
    ("l_left", "l_right"): ("length", False),
    ("dl_left", "dl_right"): ("length", True),
}


def straight(start: ArrayLike, end: ArrayLike, steps: int) -> FloatArray:
    """``steps`` commands evenly from ``start`` to ``end`` (both included)."""
    s = np.linspace(0.0, 1.0, steps)[:, None]
    return np.asarray(np.asarray(start) + s * (np.asarray(end) - np.asarray(start)))


def there_and_back(commands: FloatArray) -> FloatArray:
    """The path, then back along it to its first command (shows hysteresis)."""
    return np.concatenate([commands, commands[-2::-1]])


def read_plain_commands(path: Path) -> FloatArray:
    """The commands of a plain command file (see the module docstring)."""
    try:
        text = read_small_text(path, "command path file")
    except ValueError as exc:
        raise ValueError(f"cannot read command path: {exc}") from None
    rows = []
    for k, line in enumerate(text.splitlines()):
        cells = [c.strip() for c in line.replace(";", ",").split(",") if c.strip()]
        if not cells or cells[0].startswith("#"):
            continue
        try:
            pair = [float(cells[0]), float(cells[1])]
        except (ValueError, IndexError):
            if k == 0:
                continue  # a header line
            raise ValueError(f"{path}: line {k + 1}: expected two numbers") from None
        if not all(math.isfinite(v) for v in pair):
            raise ValueError(f"{path}: line {k + 1}: need two finite numbers, got "
                             f"{line.strip()!r}")
        rows.append(pair)
    if not rows:
        raise ValueError(f"{path}: no commands")
    return np.array(rows)


@dataclass(frozen=True)
class LabelledCommands:
    """A labelled command file: its commands and what they are."""

    mode: Mode
    #: True for changes of the cable lengths from home (``dL_left,dL_right``).
    relative: bool
    commands: FloatArray


def read_labelled_commands(path: Path) -> LabelledCommands:
    """The commands of a labelled command file (see the module docstring)."""
    text = read_small_text(path, "command path file")
    try:
        reader = csv.reader(io.StringIO(text, newline=""))
        header = tuple(h.strip().lower() for h in next(reader, []))
        body = [r for r in reader if any(c.strip() for c in r)]
    except csv.Error as exc:
        raise ValueError(f"{path}: not a CSV file: {exc}") from None
    if header not in LABELLED_COLUMNS:
        raise ValueError(f"{path}: header must be one of "
                         + ", ".join(",".join(c) for c in LABELLED_COLUMNS)
                         + f"; got {header!r}")
    mode, relative = LABELLED_COLUMNS[header]
    rows = []
    for n, r in enumerate(body, start=2):
        try:
            pair = [float(v) for v in r]
        except ValueError:
            raise ValueError(f"{path}:{n}: not numbers: {','.join(r)!r}") from None
        if len(pair) != 2 or not all(math.isfinite(v) for v in pair):
            raise ValueError(f"{path}:{n}: need two finite numbers, got {','.join(r)!r}")
        rows.append(pair)
    if len(rows) < 2:
        raise ValueError(f"{path}: need at least 2 command rows, got {len(rows)}")
    return LabelledCommands(mode, relative, np.array(rows))


def parse_waypoints(spec: str) -> FloatArray:
    """``"a,b;c,d"`` -> [[a, b], [c, d]]; every problem is a one-line ValueError."""
    rows = []
    for k, part in enumerate(p for p in spec.replace(" ", "").split(";") if p):
        items = part.split(",")
        if len(items) != 2:
            raise ValueError(f"command path: waypoint {k + 1} {part!r} must be two numbers "
                             "'a,b' (waypoints are separated by ';')")
        try:
            pair = [float(v) for v in items]
        except ValueError:
            raise ValueError(f"command path: waypoint {k + 1} {part!r} is not two numbers") \
                from None
        if not all(math.isfinite(v) for v in pair):
            raise ValueError(f"command path: waypoint {k + 1} {part!r} must be finite")
        rows.append(pair)
    if not rows:
        raise ValueError("command path: give at least one waypoint 'a,b'")
    return np.array(rows)


def ramp(start: FloatArray, waypoints: FloatArray, frames: int) -> FloatArray:
    """``frames`` commands along the polyline start -> waypoints, evenly by length.

    The first command is ``start`` and the last the final waypoint.
    """
    pts = np.vstack([start, waypoints])
    seg = np.hypot(*np.diff(pts, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    if cum[-1] == 0:
        return np.repeat(start[None, :], frames, axis=0)
    s = np.linspace(0.0, cum[-1], frames)
    return np.stack([np.interp(s, cum, pts[:, j]) for j in range(2)], axis=1)


def command_path(spec: str, mode: Mode, home_lengths: FloatArray,
                 frames: int | None) -> FloatArray:
    """The (S, 2) commands of ``tenstack animate stack``'s ``--tensions-path`` or
    ``--lengths-path`` ``spec``: a labelled file (``*.csv``, one frame a row), or
    waypoints sampled at ``frames`` points (default 96). Tension waypoints start at
    (0, 0); length waypoints are changes from ``home_lengths`` and start there.
    """
    if spec.lower().endswith(".csv"):
        got = read_labelled_commands(Path(spec))
        if got.mode != mode:
            raise ValueError(f"{spec}: its columns are {got.mode}s, but the option asks for "
                             f"{mode}s")
        rows = got.commands
        if frames is not None and frames != len(rows):
            raise ValueError(f"--frames {frames} does not apply to a CSV path "
                             f"(it has {len(rows)} rows, one frame each)")
        return rows + home_lengths if got.relative else rows
    n = 96 if frames is None else frames
    if n < 2:
        raise ValueError(f"--frames must be >= 2, got {n}")
    way = parse_waypoints(spec)
    if mode == "tension":
        return ramp(np.zeros(2), way, n)
    return ramp(home_lengths, home_lengths + way, n)


__all__ = ["LABELLED_COLUMNS", "LabelledCommands", "command_path", "parse_waypoints",
           "ramp", "read_labelled_commands", "read_plain_commands", "straight",
           "there_and_back"]
