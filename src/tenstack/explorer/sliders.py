"""The explorer's sliders: their ranges, the one slider builder, and typed values.

Every numeric control of the page is a slider with the page's own number box
(:func:`slider`). A value typed into the box is read by :func:`typed_value`:
taken as typed within the slider's range, clamped to it otherwise -- and the
page says so. :func:`number` and :func:`whole` read a raw value from the
browser (untrusted JSON) for every other check (:mod:`tenstack.explorer.controls`).
Nothing here needs Dash except :func:`slider`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Literal, TypedDict

from tenstack.explorer.ids import BOX, NOTE, ROW, SLIDER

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
    "clearance": (0.0, 0.5, 0.005),
}
LABELS = {"h1": "h1 (a0b0)", "h2": "h2 (b0c0)", "h3": "h3 (c0d0)", "l1": "l1 (base)",
          "l2": "l2 (platform)", "lambda": "λ = l2/l1", "k1": "k1", "k2": "k2",
          "free_length_ratio": "free length / home length", "alpha": "α [°]",
          "clearance": "clearance c (bodies not joined)"}
#: Slider ranges of the stack's cable commands: tensions, and length changes from home.
STACK_RANGES: dict[str, tuple[float, float, float]] = {
    "tension": (0.0, 5.0, 0.01),
    "dlength": (-2.0, 0.5, 0.01),
}
#: The most segments the stack card computes (each change is a trajectory of
#: equilibria; more is the command line's work).
MAX_SEGMENTS = 5


# ---------------------------------------------------------------- sliders


@dataclass(frozen=True)
class SliderSpec:
    """One numeric control: a labelled slider with its number box."""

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


def slider(key: str, value: float, hidden: bool = False, note: str = "") -> html.Div:
    """The row of slider ``key``: its label, the slider at ``value``, its number box
    and the note saying what was done with a typed value (:func:`typed_value`;
    ``note``: what the page says at the start).

    The number box is the page's own, not Dash's (``allow_direct_input=False``):
    Dash's box moves a typed value into the slider's range and onto its steps
    in the browser, without a word; this one sends what was typed to the server.
    """
    from dash import dcc, html

    spec = SLIDERS[key]
    # a prop given as None would reach the browser as null: give only the ones used
    extra = _SliderProps(updatemode="mouseup") if spec.on_release else _SliderProps()
    row = _RowProps(id=ROW[key], style=row_style(not hidden)) if spec.hideable else _RowProps()
    return html.Div([
        html.Label(spec.label, htmlFor=BOX[key], className="ts-label"),
        dcc.Slider(id=SLIDER[key], min=spec.lo, max=spec.hi, step=spec.step, value=value,
                   marks=dict(spec.marks), allow_direct_input=False, **extra),
        dcc.Input(id=BOX[key], type="number", value=value, debounce=True, step="any",
                  className="ts-box"),
        html.Div(note, id=NOTE[key], className="ts-note"),
    ], className="ts-row", **row)


def _short_name(key: str) -> str:
    return {"lambda": "λ", "alpha": "α", "free_length_ratio": "free length ratio"}.get(
        key, key.replace("-", " "))


def typed_value(key: str, raw: object) -> tuple[float | None, str]:
    """What a value typed into slider ``key``'s box sets: (value, note for the page).

    A number within the slider's range is taken as typed (not rounded to the
    slider's steps); one outside is clamped to the range and the note says so
    (e.g. "h2 = -1 is outside [0, 3]: set to 0"); the number of segments must
    be whole. Anything else sets nothing (None) and the note says why.
    """
    spec = SLIDERS[key]
    name = _short_name(key)
    if raw is None or raw == "":
        return None, f"{name}: type a number"
    try:
        n = float(whole(name, raw)) if key == "segments" else number(name, raw)
    except ValueError as exc:
        return None, str(exc)
    v = int(clamp(key, n)) if key == "segments" else clamp(key, n)
    if v != n:
        return v, f"{name} = {n:g} is outside [{spec.lo:g}, {spec.hi:g}]: set to {v:g}"
    return v, ""


# ---------------------------------------------------------------- raw values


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
