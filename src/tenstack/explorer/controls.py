"""The explorer's controls: their values, named, checked and turned into a design.

Everything the browser sends passes through here (or, for a value typed into
a slider's box, :func:`tenstack.explorer.sliders.typed_value`) before the
library sees it: :meth:`Controls.parse` (the design, the joint angle, the
stack size), :meth:`StackCommand.parse`, :meth:`MapChoice.parse`,
:func:`carried_platform` and :func:`parse_upload` are the only places that
read raw control values, so a check or a clamp of an input belongs in one of
them.

The values are keyed by name, never by position: :data:`CONTROL_IDS` says
which component holds each named value, and the callbacks ask Dash for the
values under those names. The sliders (ranges, the builder) are
:mod:`tenstack.explorer.sliders`', whose names are also importable from here.
Nothing here needs Dash.
"""

from __future__ import annotations

import base64
import binascii
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Self

from tenstack.explorer.ids import ID, SLIDER
from tenstack.explorer.sliders import LABELS as LABELS
from tenstack.explorer.sliders import MAX_SEGMENTS as MAX_SEGMENTS
from tenstack.explorer.sliders import RANGES as RANGES
from tenstack.explorer.sliders import SLIDERS as SLIDERS
from tenstack.explorer.sliders import STACK_RANGES as STACK_RANGES
from tenstack.explorer.sliders import Raw as Raw
from tenstack.explorer.sliders import SliderSpec as SliderSpec
from tenstack.explorer.sliders import clamp as clamp
from tenstack.explorer.sliders import number as number
from tenstack.explorer.sliders import row_style as row_style
from tenstack.explorer.sliders import slider as slider
from tenstack.explorer.sliders import typed_value as typed_value
from tenstack.explorer.sliders import whole as whole
from tenstack.io.designfile import (
    Design,
    DesignFileError,
    loads_toml,
    parse_design,
    stack_from_table,
)
from tenstack.io.textfile import MAX_FILE_BYTES
from tenstack.model.cables import cables_from_table
from tenstack.model.segment import PARAMETERS, Segment
from tenstack.model.springs import SPRING_LAWS, Springs
from tenstack.model.stack import MAX_LOAD, Stack

#: The parameters the alpha_sing map can put on its axes (lambda: l2 = lambda l1).
MAP_AXES = (*PARAMETERS, "lambda")
#: The one pair of map axes that are not independent.
LINKED_AXES = frozenset({"l2", "lambda"})
MAP_RESOLUTION = 81
#: The grids the map offers; a finer one asked for is clamped to the finest
#: (a 321 x 321 map is 100,000 designs and a 2 MB reply).
MAP_RESOLUTIONS = (41, 81, 161, 321)
#: The largest |alpha| the angle control takes (degrees).
MAX_ALPHA_DEG = 180.0
#: The paper's first example (section 3): alpha_sing = pi/4.
DEFAULT_DESIGN = Design(Segment(1.0, 1.0, 1.0, 1.0, 1.0), Springs())


# ---------------------------------------------------------------- values

#: The numbers of the segment design, as :class:`SegmentControls` names them.
SEGMENT_NUMBERS = (*PARAMETERS, "lam")
SPRING_NUMBERS = ("k1", "k2", "free_length_ratio")
#: The contact and spring-law controls (``[contact] clearance``, ``[springs] law``).
CONTACT_FIELDS = ("clearance", "spring_law")
#: The values that make the design of one segment (what most callbacks need).
SEGMENT_FIELDS = (*SEGMENT_NUMBERS, "plate_mode")
DESIGN_FIELDS = (*SEGMENT_NUMBERS, *SPRING_NUMBERS, "plate_mode", *CONTACT_FIELDS)
STACK_FIELDS = ("segments", "stack_mode", "tension_left", "tension_right", "dlength_left",
                "dlength_right")
MAP_FIELDS = ("map_x", "map_y", "map_resolution")

#: Each named value and the component whose ``value`` holds it.
CONTROL_IDS: Mapping[str, str] = MappingProxyType({
    **{p: SLIDER[p] for p in PARAMETERS},
    "lam": SLIDER["lambda"],
    "plate_mode": ID.plate_mode,
    **{k: SLIDER[k] for k in SPRING_NUMBERS},
    "clearance": SLIDER["clearance"],
    "spring_law": ID.spring_law,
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
    "friction": ID.friction_mu,
})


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
    clearance: float = 0.0
    spring_law: str = "linear"
    #: the eyelet friction of a design file's ``[cables]`` (:func:`design_friction`);
    #: None: the file says none (the friction panel keeps its own mu)
    friction: float | None = None

    @classmethod
    def parse(cls, values: Mapping[str, Raw]) -> Self:
        """The named values the browser sent (the angle 0, 3 segments, clearance 0 and
        the linear law if absent; an emptied clearance box is an error)."""
        numbers = _numbers(values, SEGMENT_NUMBERS + SPRING_NUMBERS)
        if "clearance" in values:
            numbers.update(_numbers(values, ("clearance",)))
        law = values.get("spring_law", "linear")
        if law not in SPRING_LAWS:
            raise ValueError(f"spring law must be {' or '.join(SPRING_LAWS)}, got {law!r}"[:200])
        assert isinstance(law, str)
        alpha = values.get("alpha_deg")
        alpha_deg = 0.0 if alpha is None else number("α", alpha)
        if abs(alpha_deg) > MAX_ALPHA_DEG:
            raise ValueError(f"α must lie in [-{MAX_ALPHA_DEG:g}°, {MAX_ALPHA_DEG:g}°], got "
                             f"{alpha_deg:g}°")
        seg = values.get("segments")
        segments = 3 if seg is None else _segment_count(seg)[0]
        return cls(**numbers, plate_mode=str(values.get("plate_mode")), alpha_deg=alpha_deg,
                   segments=segments, spring_law=law)

    def design(self) -> Design:
        """The design these controls describe; invalid values raise ValueError (the
        clearance checked as a stack checks it: the command line's check)."""
        segment = self.segment()
        springs = Springs(self.k1, self.k2, free_length_ratio=self.free_length_ratio,
                          law=self.spring_law)
        Stack((segment,), (springs,), self.clearance)
        return Design(segment, springs, {"stack": {"segments": int(self.segments)}},
                      self.clearance)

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
                    alpha_deg=alpha_deg, segments=segments, clearance=design.clearance,
                    spring_law=k.law, friction=design_friction(design))


def design_friction(design: Design) -> float | None:
    """The one eyelet friction coefficient of the design's ``[cables]`` table (0 if the
    table gives none; a list of equal values is one), or None: no table, or a list of
    differing values (the friction panel takes one mu)."""
    if "cables" not in design.extra:
        return None
    mu = cables_from_table(design.extra["cables"]).friction
    if isinstance(mu, tuple):
        return mu[0] if len(set(mu)) == 1 else None
    return mu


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
