"""The TOML design file: one segment, its springs, optionally a stack.

A design file describes one segment, optionally its springs, and optionally
a stack built from it. Every command that takes a design reads this format::

    [segment]
    h1 = 1.0
    h2 = 1.0
    h3 = 1.0
    l1 = 1.0
    l2 = 0.5          # or: lambda = 0.5  (taper ratio, l2 = lambda * l1)

    [springs]         # optional; these are the defaults
    k1 = 1.0
    k2 = 1.0
    free_length_ratio = 0.4   # or: free_length = 0.3 (absolute l0)

    [stack]           # optional; read by the stack commands
    segments = 3

Lengths are in any consistent unit; angles are radians. Unknown tables or
keys are errors, so a typo never passes silently. A design file is a regular
file of at most :data:`tenstack.io.textfile.MAX_FILE_BYTES` (a FIFO or a device would block or never
end); every value is checked for
its type (a number is a TOML integer or float, never a string or a bool),
wherever it is given, ``[segment]`` or ``[[stack.segment]]``.
"""

from __future__ import annotations

import json
import math
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tenstack.io.textfile import read_small_text
from tenstack.io.units import parse_units
from tenstack.model.cables import cables_from_table
from tenstack.model.segment import PARAMETERS, Segment
from tenstack.model.springs import SPRING_PARAMETERS, Springs
from tenstack.model.stack import Stack


class DesignFileError(ValueError):
    """A design file that is missing, unreadable or malformed."""


def loads_toml(text: str, source: str) -> dict[str, Any]:
    """Parse TOML text, every problem a :class:`DesignFileError` naming ``source``.

    tomllib recurses into nested arrays and tables: a file nested thousands of
    levels deep ends in a ``RecursionError``, which is a malformed file too.
    """
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DesignFileError(f"{source}: malformed TOML: {exc}") from None
    except RecursionError:
        raise DesignFileError(f"{source}: malformed TOML: nested too deeply") from None


@dataclass(frozen=True)
class Design:
    """What a design file holds: a segment, its springs, the bodies' clearance
    (``[contact]``), and any further tables."""

    segment: Segment
    springs: Springs = field(default_factory=Springs)
    extra: Mapping[str, Any] = field(default_factory=dict)
    clearance: float = 0.0


_SEGMENT_KEYS = {*PARAMETERS, "lambda"}
_SPRING_KEYS = {*SPRING_PARAMETERS, "law"}
_CONTACT_KEYS = {"clearance"}
#: Tables other modules read (validated there); known so that typos are caught.
#: ``units`` (:mod:`tenstack.io.units`): the file's numbers are in these units.
EXTRA_TABLES = {"stack", "cables", "units"}


def _number(where: str, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DesignFileError(f"{where}: {key} must be a number, got {value!r}")
    if isinstance(value, int) and abs(value) > 1 << 1023:
        raise DesignFileError(f"{where}: {key} is too large to be a number, got {value!r}")
    return float(value)


def _count(where: str, key: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise DesignFileError(f"{where}: {key} must be a whole number, got {value!r}")
    return value


def parse_design(data: Mapping[str, Any], source: str = "design") -> Design:
    """Validate a parsed TOML mapping and build the :class:`Design`."""
    unknown = set(data) - {"segment", "springs", "contact"} - EXTRA_TABLES
    if unknown:
        raise DesignFileError(f"{source}: unknown table [{sorted(unknown)[0]}]")
    seg = data.get("segment")
    if not isinstance(seg, Mapping):
        raise DesignFileError(f"{source}: missing table [segment]")
    bad = set(seg) - _SEGMENT_KEYS
    if bad:
        raise DesignFileError(f"{source}: unknown key segment.{sorted(bad)[0]}")
    values = {k: _number(f"{source} [segment]", k, v) for k, v in seg.items()}
    if "l2" in values and "lambda" in values:
        raise DesignFileError(f"{source}: give segment.l2 or segment.lambda, not both")
    if "lambda" in values:
        lam = values.pop("lambda")
        if not (math.isfinite(lam) and 0 < lam):
            raise DesignFileError(f"{source}: lambda must be finite and > 0, got {lam!r}")
        if "l1" in values:
            l2 = lam * values["l1"]
            if not math.isfinite(l2):
                raise DesignFileError(f"{source}: l2 = lambda * l1 = {lam!r} * "
                                      f"{values['l1']!r} is not a finite number")
            values["l2"] = l2
    for k in PARAMETERS:
        if k not in values:
            raise DesignFileError(f"{source}: missing key segment.{k}")
    contact = data.get("contact", {})
    if not isinstance(contact, Mapping):
        raise DesignFileError(f"{source}: [contact] must be a table")
    bad = set(contact) - _CONTACT_KEYS
    if bad:
        raise DesignFileError(f"{source}: unknown key contact.{sorted(bad)[0]}")
    clearance = _number(f"{source} [contact]", "clearance", contact.get("clearance", 0.0))
    if not (math.isfinite(clearance) and clearance >= 0):
        raise DesignFileError(f"{source}: contact.clearance must be finite and >= 0, "
                              f"got {clearance!r}")
    try:
        segment = Segment(**values)
        springs = Springs(**_springs_args(data.get("springs", {}), source))
    except DesignFileError:
        raise
    except ValueError as exc:
        raise DesignFileError(f"{source}: {exc}") from None
    if "units" in data:
        try:
            parse_units(data["units"], source)
        except ValueError as exc:
            raise DesignFileError(str(exc)) from None
    extra = {k: data[k] for k in sorted(EXTRA_TABLES) if k in data}
    try:  # [cables]: eyelet friction and the entry direction (tenstack.model.cables)
        table = extra.get("cables")
        if isinstance(table, Mapping) and isinstance(table.get("stiffness"), str):
            # a quantity ("2 kN"): in the file's force unit, as every force of the file
            ea = parse_units(data.get("units"), source).value(
                "cables.stiffness", table["stiffness"], "force")
            extra["cables"] = table = {**table, "stiffness": ea}
        cables_from_table(table)
    except ValueError as exc:
        raise DesignFileError(f"{source}: {exc}") from None
    return Design(segment, springs, extra, clearance)


def _springs_args(table: Any, source: str) -> dict[str, Any]:
    if not isinstance(table, Mapping):
        raise DesignFileError(f"{source}: [springs] must be a table")
    bad = set(table) - _SPRING_KEYS
    if bad:
        raise DesignFileError(f"{source}: unknown key springs.{sorted(bad)[0]}")
    if "free_length" in table and "free_length_ratio" in table:
        raise DesignFileError(f"{source}: give springs.free_length or "
                              "springs.free_length_ratio, not both")
    law = table.get("law", "linear")
    if not isinstance(law, str):
        raise DesignFileError(f"{source} [springs]: law must be a string, got {law!r}")
    return {**{k: _number(f"{source} [springs]", k, v) for k, v in table.items()
               if k != "law"}, "law": law}


def load_design(path: str | os.PathLike[str]) -> Design:
    """Read a design file; every problem raises :class:`DesignFileError`."""
    p = Path(path)
    try:
        text = read_small_text(p, "design file")
    except ValueError as exc:
        raise DesignFileError(str(exc)) from None
    return parse_design(loads_toml(text, str(p)), str(p))


def dump_design(design: Design) -> str:
    """The design as TOML text; :func:`load_design` reads it back unchanged."""
    s, k = design.segment, design.springs
    lines = ["[segment]"] + [f"{n} = {getattr(s, n)!r}" for n in PARAMETERS]
    lines += ["", "[springs]", f"k1 = {k.k1!r}", f"k2 = {k.k2!r}"]
    if k.free_length is not None:
        lines.append(f"free_length = {k.free_length!r}")
    else:
        lines.append(f"free_length_ratio = {k.free_length_ratio!r}")
    if k.law != "linear":
        lines.append(f"law = {_toml_value(k.law)}")
    if design.clearance != 0:
        lines += ["", "[contact]", f"clearance = {design.clearance!r}"]
    for table, values in design.extra.items():
        lines += _toml_table(table, values)
    return "\n".join(lines) + "\n"


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)  # repr round-trips a float exactly and is valid TOML
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} to a design file")


def _toml_table(name: str, values: Mapping[str, Any]) -> list[str]:
    """``[name]`` with its keys, then every list of tables as ``[[name.key]]``."""
    def is_tables(v: Any) -> bool:
        return isinstance(v, list) and bool(v) and all(isinstance(x, Mapping) for x in v)

    lines = ["", f"[{name}]"]
    lines += [f"{k} = {_toml_value(v)}" for k, v in values.items() if not is_tables(v)]
    for k, v in values.items():
        if is_tables(v):
            for item in v:
                lines += ["", f"[[{name}.{k}]]"]
                lines += [f"{kk} = {_toml_value(vv)}" for kk, vv in item.items()]
    return lines


def stack_from_table(segment: Segment, springs: Springs, table: Mapping[str, Any] | None,
                     n: int | None = None, clearance: float = 0.0) -> Stack:
    """The stack a design file describes: its ``[stack]`` table over its segment.

    Keys: ``segments`` (count, default 3), ``scale`` (default l2/l1). ``n``
    (from the command line) overrides ``segments``. Segments can instead be
    given one by one, base first, as ``[[stack.segment]]`` tables with the
    keys of ``[segment]`` (h1, h2, h3, l1, l2) and optionally of ``[springs]``
    (k1, k2, free_length_ratio or free_length, law; default: the design's
    springs); each base half-width l1 must equal the l2 below it. ``clearance``
    is the design's ``[contact]`` clearance::

        [[stack.segment]]
        h1 = 0.2
        h2 = 1.0
        h3 = 0.2
        l1 = 1.0
        l2 = 0.8
        k1 = 2.0

        [[stack.segment]]
        h1 = 0.1
        h2 = 0.8
        h3 = 0.1
        l1 = 0.8
        l2 = 0.6
    """
    if table is not None and not isinstance(table, Mapping):
        raise ValueError("[stack] must be a table")
    table = dict(table or {})
    unknown = set(table) - {"segments", "scale", "segment"}
    if unknown:
        raise ValueError(f"unknown key stack.{sorted(unknown)[0]}")
    if "segments" in table:
        _count("[stack]", "segments", table["segments"])
    if "scale" in table:
        _number("[stack]", "scale", table["scale"])
    if "segment" in table:
        return _listed_stack(springs, table, n, clearance)
    count = table.get("segments", 3) if n is None else n
    return Stack.regular(segment, count, springs, table.get("scale"), clearance)


def _listed_stack(springs: Springs, table: Mapping[str, Any], n: int | None,
                  clearance: float) -> Stack:
    items = table["segment"]
    if not isinstance(items, list) or not items or not all(isinstance(t, Mapping)
                                                           for t in items):
        raise ValueError("stack.segment must be a list of tables ([[stack.segment]])")
    if "scale" in table:
        raise ValueError("give stack.scale or [[stack.segment]] tables, not both")
    for name, count in (("stack.segments", table.get("segments")), ("--segments", n)):
        if count is not None and count != len(items):
            raise ValueError(f"{name} = {count!r} but {len(items)} [[stack.segment]] tables")
    segs, sprs = [], []
    for i, t in enumerate(items):
        bad = set(t) - set(PARAMETERS) - _SPRING_KEYS
        if bad:
            raise ValueError(f"unknown key stack.segment[{i}].{sorted(bad)[0]}")
        missing = [k for k in PARAMETERS if k not in t]
        if missing:
            raise ValueError(f"missing key stack.segment[{i}].{missing[0]}")
        where = f"stack.segment[{i}]"
        # the same types as [segment] and [springs]: "0.2" or true is not a length
        values = {k: _number(where, k, t[k]) for k in t if k != "law"}
        if "law" in t and not isinstance(t["law"], str):
            raise DesignFileError(f"{where}: law must be a string, got {t['law']!r}")
        try:
            segs.append(Segment(*(values[k] for k in PARAMETERS)))
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
        if "free_length" in t and "free_length_ratio" in t:
            raise ValueError(f"{where}: give free_length or free_length_ratio")
        spring_values: dict[str, Any] = {k: values[k] if k != "law" else t[k]
                                         for k in _SPRING_KEYS if k in t}
        try:
            sprs.append(springs.replaced(**spring_values))
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
    return Stack(tuple(segs), tuple(sprs), clearance)
