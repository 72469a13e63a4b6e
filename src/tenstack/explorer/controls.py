"""The explorer's controls: their ranges, the one slider builder, and their values.

Everything the browser sends passes through here before the library sees
it: :meth:`Controls.parse` (the design, the joint angle, the stack size),
:meth:`StackCommand.parse`, :meth:`MapChoice.parse`, :func:`carried_platform`
and :func:`parse_upload` are the only places that read raw control values,
so a check or a clamp of an input belongs in one of them.

The values are keyed by name, never by position: :data:`CONTROL_IDS` says
which component holds each named value, and the callbacks ask Dash for the
values under those names. Nothing here needs Dash except :func:`slider`.
"""

from __future__ import annotations

import base64
import binascii
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Literal, Self, TypedDict

from tenstack.explorer.ids import ID, ROW, SLIDER
from tenstack.io.designfile import (
    Design,
    DesignFileError,
    loads_toml,
    parse_design,
    stack_from_table,
)
from tenstack.io.textfile import MAX_FILE_BYTES
from tenstack.model.segment import PARAMETERS, Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import MAX_LOAD

if TYPE_CHECKING:
    from dash import html

#: A value as a Dash control sends it (JSON).
Raw = float | int | str | None

#: Slider ranges and steps of the design parameters (also the heat map's axes).
#: They contain the paper's optimisation box (section 5, eq. 13).
RANGES: dict[str, tuple[float, float, float]] = {
    "h1": (0.0, 3.0, 0.01),
    "h2": (0.0, 3.0, 0.01),
    "h3": (0.0, 3.0, 0.01),
    "l1": (0.05, 4.5, 0.01),
    "l2": (0.05, 4.5, 0.01),
    "lambda": (0.05, 1.5, 0.01),
    "k1": (0.0, 5.0, 0.01),
    "k2": (0.0, 5.0, 0.01),
    "free_length_ratio": (0.0, 1.0, 0.01),
    "alpha": (-90.0, 90.0, 0.1),
}
LABELS = {"h1": "h1 (a0b0)", "h2": "h2 (b0c0)", "h3": "h3 (c0d0)", "l1": "l1 (base)",
          "l2": "l2 (platform)", "lambda": "λ = l2/l1", "k1": "k1", "k2": "k2",
          "free_length_ratio": "free length / home length", "alpha": "α [°]"}
#: Slider ranges of the stack's cable commands: tensions, and length changes from home.
STACK_RANGES: dict[str, tuple[float, float, float]] = {
    "tension": (0.0, 5.0, 0.01),
    "dlength": (-2.0, 0.5, 0.01),
}
#: The parameters the alpha_sing map can put on its axes (lambda: l2 = lambda l1).
MAP_AXES = (*PARAMETERS, "lambda")
#: The one pair of map axes that are not independent.
LINKED_AXES = frozenset({"l2", "lambda"})
MAP_RESOLUTION = 81
#: The grids the map offers; a finer one asked for is clamped to the finest
#: (a 321 x 321 map is 100,000 designs and a 2 MB reply).
MAP_RESOLUTIONS = (41, 81, 161, 321)
#: The most segments the stack card computes (each change is a trajectory of
#: equilibria; more is the command line's work).
MAX_SEGMENTS = 5
#: The largest |alpha| the angle control takes (degrees).
MAX_ALPHA_DEG = 180.0
#: The paper's first example (section 3): alpha_sing = pi/4.
DEFAULT_DESIGN = Design(Segment(1.0, 1.0, 1.0, 1.0, 1.0), Springs())


# ---------------------------------------------------------------- sliders


@dataclass(frozen=True)
class SliderSpec:
    """One numeric control: a labelled slider (Dash's own number box included)."""

    label: str
    lo: float
    hi: float
    step: float
    marks: Mapping[float, str]
    on_release: bool = False  # compute on letting go, not while dragging
    hideable: bool = True  # a callback shows or hides its row


def _ends(lo: float, hi: float) -> dict[float, str]:
    return {lo: f"{lo:g}", hi: f"{hi:g}"}


def _design_slider(key: str) -> SliderSpec:
    lo, hi, step = RANGES[key]
    marks = ({v: f"{v:g}°" for v in (-90.0, -45.0, 0.0, 45.0, 90.0)} if key == "alpha"
             else _ends(lo, hi))
    return SliderSpec(LABELS[key], lo, hi, step, marks, on_release=True)


def _command_slider(kind: str, label: str) -> SliderSpec:
    lo, hi, step = STACK_RANGES[kind]
    return SliderSpec(label, lo, hi, step, {lo: f"{lo:g}", 0.0: "0", hi: f"{hi:g}"})


#: Every slider of the page, by its key in :data:`tenstack.explorer.ids.SLIDER`.
SLIDERS: Mapping[str, SliderSpec] = MappingProxyType({
    **{k: _design_slider(k) for k in RANGES},
    "segments": SliderSpec("segments", 1, MAX_SEGMENTS, 1,
                       {i: str(i) for i in range(1, MAX_SEGMENTS + 1)}, hideable=False),
    "tension-left": _command_slider("tension", "left cable tension"),
    "tension-right": _command_slider("tension", "right cable tension"),
    "dlength-left": _command_slider("dlength", "left cable: length change from home"),
    "dlength-right": _command_slider("dlength", "right cable: length change from home"),
})


def row_style(shown: bool) -> dict[str, str]:
    """The style of a control's row: shown, or hidden (display: none)."""
    return {} if shown else {"display": "none"}


def clamp(key: str, value: float) -> float:
    """``value`` moved into the range of slider ``key``."""
    spec = SLIDERS[key]
    return min(max(value, spec.lo), spec.hi)


class _RowProps(TypedDict, total=False):
    id: str
    style: dict[str, str]


class _SliderProps(TypedDict, total=False):
    updatemode: Literal["mouseup"]


def slider(key: str, value: float, hidden: bool = False) -> html.Div:
    """The row of slider ``key``: its label and the slider at ``value``.

    Dash 4's slider draws its own number box beside the track, so the row
    has no separate input.
    """
    from dash import dcc, html

    spec = SLIDERS[key]
    # a prop given as None would reach the browser as null: give only the ones used
    extra = _SliderProps(updatemode="mouseup") if spec.on_release else _SliderProps()
    row = _RowProps(id=ROW[key], style=row_style(not hidden)) if spec.hideable else _RowProps()
    return html.Div([
        html.Label(spec.label, htmlFor=SLIDER[key], className="ts-label"),
        dcc.Slider(id=SLIDER[key], min=spec.lo, max=spec.hi, step=spec.step, value=value,
                   marks=dict(spec.marks), **extra),
    ], className="ts-row", **row)


# ---------------------------------------------------------------- values

#: The numbers of the segment design, as :class:`SegmentControls` names them.
SEGMENT_NUMBERS = (*PARAMETERS, "lam")
SPRING_NUMBERS = ("k1", "k2", "free_length_ratio")
#: The values that make the design of one segment (what most callbacks need).
SEGMENT_FIELDS = (*SEGMENT_NUMBERS, "plate_mode")
DESIGN_FIELDS = (*SEGMENT_NUMBERS, *SPRING_NUMBERS, "plate_mode")
STACK_FIELDS = ("segments", "stack_mode", "tension_left", "tension_right", "dlength_left",
                "dlength_right")
MAP_FIELDS = ("map_x", "map_y", "map_resolution")

#: Each named value and the component whose ``value`` holds it.
CONTROL_IDS: Mapping[str, str] = MappingProxyType({
    **{p: SLIDER[p] for p in PARAMETERS},
    "lam": SLIDER["lambda"],
    "plate_mode": ID.plate_mode,
    **{k: SLIDER[k] for k in SPRING_NUMBERS},
    "alpha_deg": SLIDER["alpha"],
    "segments": SLIDER["segments"],
    "stack_mode": ID.stack_mode,
    "tension_left": SLIDER["tension-left"],
    "tension_right": SLIDER["tension-right"],
    "dlength_left": SLIDER["dlength-left"],
    "dlength_right": SLIDER["dlength-right"],
    "map_x": ID.map_x,
    "map_y": ID.map_y,
    "map_resolution": ID.map_resolution,
})


def number(name: str, raw: object) -> float:
    """A value the browser sent as a float: a JSON number or numeric text, finite.

    Anything else (a list, an object, a bool, text, NaN) is a ``ValueError``
    naming the control: a request is untrusted input, not only the page's.
    """
    if isinstance(raw, bool) or not isinstance(raw, int | float | str):
        raise ValueError(f"{name} must be a number, got {raw!r}"[:200])
    try:
        v = float(raw)
    except (ValueError, OverflowError):
        raise ValueError(f"{name} must be a number, got {raw!r}"[:200]) from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {raw!r}"[:200])
    return v


def whole(name: str, raw: object) -> int:
    """A value the browser sent as a whole number (a float must be one exactly)."""
    v = number(name, raw)
    if v != int(v):
        raise ValueError(f"{name} must be a whole number, got {raw!r}"[:200])
    return int(v)


def _numbers(values: Mapping[str, Raw], names: tuple[str, ...]) -> dict[str, float]:
    numbers = {n: number(n, v) for n in names if (v := values.get(n)) is not None}
    if len(numbers) < len(names):  # a number box the user emptied
        raise ValueError("every parameter needs a value")
    return numbers


def _segment_count(raw: object) -> tuple[int, str]:
    """(segments, note): at least 1; more than MAX_SEGMENTS is clamped, and the note says so."""
    n = whole("segments", raw)
    if n < 1:
        raise ValueError(f"segments must be at least 1, got {n}")
    if n > MAX_SEGMENTS:
        return MAX_SEGMENTS, f"segments clamped to {MAX_SEGMENTS} (asked for {n:,})"
    return n, ""


@dataclass(frozen=True)
class SegmentControls:
    """The controls of the segment design (display units)."""

    h1: float
    h2: float
    h3: float
    l1: float
    l2: float
    lam: float
    plate_mode: str  # "l2" or "lambda": which of the two the user sets

    @classmethod
    def parse(cls, values: Mapping[str, Raw]) -> Self:
        """The named values the browser sent; a missing number raises ValueError."""
        return cls(**_numbers(values, SEGMENT_NUMBERS), plate_mode=str(values.get("plate_mode")))

    def segment(self) -> Segment:
        """The segment; the platform is l2, or lambda l1 (section 5). May raise ValueError."""
        l2 = self.lam * self.l1 if self.plate_mode == "lambda" else self.l2
        return Segment(self.h1, self.h2, self.h3, self.l1, l2)


@dataclass(frozen=True)
class Controls(SegmentControls):
    """The values of the explorer's controls (the app state), display units."""

    k1: float
    k2: float
    free_length_ratio: float
    alpha_deg: float
    segments: int = 3

    @classmethod
    def parse(cls, values: Mapping[str, Raw]) -> Self:
        """The named values the browser sent (the angle 0 and 3 segments if absent)."""
        numbers = _numbers(values, SEGMENT_NUMBERS + SPRING_NUMBERS)
        alpha = values.get("alpha_deg")
        alpha_deg = 0.0 if alpha is None else number("α", alpha)
        if abs(alpha_deg) > MAX_ALPHA_DEG:
            raise ValueError(f"α must lie in [-{MAX_ALPHA_DEG:g}°, {MAX_ALPHA_DEG:g}°], got "
                             f"{alpha_deg:g}°")
        seg = values.get("segments")
        segments = 3 if seg is None else _segment_count(seg)[0]
        return cls(**numbers, plate_mode=str(values.get("plate_mode")), alpha_deg=alpha_deg,
                   segments=segments)

    def design(self) -> Design:
        """The design these controls describe; invalid values raise ValueError."""
        springs = Springs(self.k1, self.k2, free_length_ratio=self.free_length_ratio)
        return Design(self.segment(), springs, {"stack": {"segments": int(self.segments)}})

    @property
    def alpha(self) -> float:
        return math.radians(self.alpha_deg)


def controls_from_design(design: Design, alpha_deg: float = 0.0,
                         plate_mode: str = "l2") -> Controls:
    """Controls showing ``design`` (its free length is shown as a ratio)."""
    s, k = design.segment, design.springs
    ratio = k.free_length_ratio
    if ratio is None:  # an absolute free length: show it as the equivalent ratio
        ratio = k.l0(s) / s.home_length
    table = design.extra.get("stack", {})
    listed = table.get("segment") if isinstance(table, Mapping) else None
    count = len(listed) if isinstance(listed, list) else \
        table.get("segments", 3) if isinstance(table, Mapping) else 3
    segments = count if isinstance(count, int) and not isinstance(count, bool) else 3
    return Controls(h1=s.h1, h2=s.h2, h3=s.h3, l1=s.l1, l2=s.l2, lam=s.taper,
                    plate_mode=plate_mode, k1=k.k1, k2=k.k2, free_length_ratio=float(ratio),
                    alpha_deg=alpha_deg, segments=segments)


@dataclass(frozen=True)
class StackCommand:
    """The stack's controls: its size and one cable command (section 4 statics)."""

    segments: int
    mode: str  # "tension" or "length"
    command: tuple[float, float]  # tensions, or length changes from home
    note: str = ""  # what was clamped, for the page to say

    @classmethod
    def parse(cls, values: Mapping[str, Raw]) -> Self:
        """The stack's values; segments beyond MAX_SEGMENTS are clamped (``note``)."""
        mode = values.get("stack_mode")
        if mode not in ("tension", "length"):
            raise ValueError(f"stack mode must be 'tension' or 'length', got {mode!r}"[:200])
        side = ("tension_left", "tension_right") if mode == "tension" else (
            "dlength_left", "dlength_right")
        first, second = (values.get(s) for s in side)
        segments = values.get("segments")
        if first is None or second is None or segments is None:
            raise ValueError("every command needs a value")
        command = (number("left command", first), number("right command", second))
        if any(abs(c) > MAX_LOAD for c in command):
            raise ValueError(f"a cable command must lie within +-{MAX_LOAD:g}, got "
                             f"{command[0]:g}, {command[1]:g}")
        n, note = _segment_count(segments)
        return cls(n, str(mode), command, note)


@dataclass(frozen=True)
class MapChoice:
    """The map's two axes and its grid size."""

    x: str
    y: str
    n: int
    note: str = ""  # what was clamped, for the page to say

    @classmethod
    def parse(cls, values: Mapping[str, Raw]) -> Self:
        """y moves to the first axis that pairs with x when the two clash; a grid
        finer than the finest of :data:`MAP_RESOLUTIONS` is clamped to it (``note``)."""
        x, y = values.get("map_x"), values.get("map_y")
        for name, v in (("map x", x), ("map y", y)):
            if v not in MAP_AXES:
                raise ValueError(f"{name} must be one of {', '.join(MAP_AXES)}, got {v!r}"[:200])
        assert isinstance(x, str) and isinstance(y, str)
        if y == x or {x, y} == LINKED_AXES:
            y = next(a for a in MAP_AXES if a != x and {x, a} != LINKED_AXES)
        raw = values.get("map_resolution")
        n = MAP_RESOLUTION if raw is None else whole("map grid", raw)
        if n < 2:
            raise ValueError(f"map grid must be at least 2 points, got {n}")
        note = ""
        if n > MAP_RESOLUTIONS[-1]:
            n, note = MAP_RESOLUTIONS[-1], f"map grid clamped to {MAP_RESOLUTIONS[-1]} x " \
                f"{MAP_RESOLUTIONS[-1]} (asked for {n:,})"
        return cls(x, y, n, note)


def carried_platform(plate_mode: Raw, l1: Raw, l2: Raw, lam: Raw
                     ) -> tuple[float | None, float | None]:
    """(l2, lambda) to set when the user switches to setting ``plate_mode``.

    The current platform is carried over to the control now shown (lambda
    clamped to its slider); None leaves a control as it is, and so does a
    value that is not a usable number.
    """
    try:
        for name, v in (("l1", l1), ("l2", l2), ("lambda", lam)):
            if v is not None:
                number(name, v)
    except ValueError:
        return None, None
    if plate_mode == "lambda":
        return None, clamp("lambda", float(l2) / float(l1)) if l1 and l2 else None
    if not (l1 and lam):
        return None, None
    if isinstance(lam, int) and isinstance(l1, int):
        # whole numbers arrive as JSON integers, and their product has always
        # been sent back even when it equals l2 (kept as it was, for now)
        return lam * l1, None
    value = float(lam) * float(l1)
    if l2 and math.isclose(value, float(l2), rel_tol=1e-12):
        return None, None  # already consistent: keep l2 exactly (a loaded file's)
    return value, None


def parse_upload(contents: object, filename: object = "design.toml") -> tuple[Design, str]:
    """A dcc.Upload payload (data URL) -> (Design, plate mode) or DesignFileError.

    The plate mode is "lambda" when the file gives the taper instead of l2.
    Everything is checked as a design file is (a request is untrusted input):
    the payload is text of at most a design file's size, the TOML is parsed
    with :func:`tenstack.io.designfile.loads_toml` and its ``[stack]`` table is
    built once to check it.
    """
    name = filename if isinstance(filename, str) and filename else "design.toml"
    name = name[:100]
    if not isinstance(contents, str) or len(contents) > 2 * MAX_FILE_BYTES:
        raise DesignFileError(f"{name}: not a readable design file")
    try:
        _header, b64 = contents.split(",", 1)
        raw = base64.b64decode(b64, validate=True)
        if len(raw) > MAX_FILE_BYTES:
            raise DesignFileError(f"{name}: {len(raw):,} bytes; a design file has at most "
                                  f"{MAX_FILE_BYTES:,}")
        text = raw.decode("utf-8")
    except (ValueError, binascii.Error, UnicodeDecodeError) as exc:
        if isinstance(exc, DesignFileError):
            raise
        raise DesignFileError(f"{name}: not a readable text file") from None
    data = loads_toml(text, name)
    design = parse_design(data, name)
    if "stack" in design.extra:
        try:
            stack_from_table(design.segment, design.springs, design.extra["stack"])
        except ValueError as exc:
            raise DesignFileError(f"{name}: {exc}") from None
    seg = data.get("segment", {})
    mode = "lambda" if isinstance(seg, Mapping) and "lambda" in seg else "l2"
    return design, mode
