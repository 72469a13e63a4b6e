"""Units at the file boundary: what a design or requirement file's numbers mean.

A file may say ``units = { length = "mm", force = "N", angle = "deg" }``. The
kernels never see a unit: they work in any consistent system, so the numbers
of a file are used as they are, in its length and force units (stiffness is
then force / length, energies and Hessian eigenvalues force x length, tensions
force), and every table, figure axis and JSON field states them
(:meth:`Units.label`). Two conversions happen here, with pint, and nowhere
else: a value written with its own unit (``lumen_diameter = "3 cm"``) becomes
the file's unit, and angles become radians (the API's and JSON's). Without a
``units`` table every quantity is the paper's dimensionless one.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

Kind = Literal["length", "force", "angle", "stiffness", "energy", "count"]

_KEYS = ("length", "force", "angle")


@functools.cache
def _registry() -> Any:
    import pint  # the file boundary only: the kernels never import it

    return pint.UnitRegistry()


@dataclass(frozen=True)
class Units:
    """The units of a file: ``length`` and ``force`` ("" = dimensionless), ``angle``."""

    length: str = ""
    force: str = ""
    angle: str = "rad"

    def __post_init__(self) -> None:
        if (self.length, self.force, self.angle) == ("", "", "rad"):
            return  # dimensionless, radians: nothing to check (and pint not loaded)
        ureg = _registry()
        for key, dim in (("length", "[length]"), ("force", "[force]"), ("angle", "")):
            name = getattr(self, key)
            if name == "" or (key == "angle" and name == "rad"):
                continue
            try:
                unit = ureg.Unit(name)
            except Exception:  # pint raises several kinds for a bad name
                raise ValueError(f"units.{key}: unknown unit {name!r}") from None
            ok = unit.dimensionality == ureg.Unit("rad").dimensionality if key == "angle" \
                else unit.dimensionality == ureg.get_dimensionality(dim)
            if not ok:
                raise ValueError(f"units.{key}: {name!r} is not a unit of {key}")
        if (self.length == "") != (self.force == ""):
            raise ValueError("units: give both length and force, or neither (dimensionless)")

    @property
    def dimensionless(self) -> bool:
        return self.length == ""

    def symbol(self, kind: Kind) -> str:
        """The unit of a kind of quantity in this file ("" when dimensionless)."""
        if kind == "angle":
            return "rad"
        if kind == "count" or self.dimensionless:
            return ""
        return {"length": self.length, "force": self.force,
                "stiffness": f"{self.force}/{self.length}",
                "energy": f"{self.force}*{self.length}"}[kind]

    def label(self, text: str, kind: Kind) -> str:
        """``text [unit]`` for a table column or a figure axis (``text`` if unitless)."""
        s = self.symbol(kind)
        return f"{text} [{s}]" if s else text

    def suffix(self, kind: Kind) -> str:
        """`` unit`` to follow a printed value (``""`` if unitless)."""
        s = self.symbol(kind)
        return f" {s}" if s else ""

    def to_dict(self) -> dict[str, str]:
        return {"length": self.length or "1", "force": self.force or "1", "angle": "rad",
                "stiffness": self.symbol("stiffness") or "1",
                "energy": self.symbol("energy") or "1"}

    def value(self, where: str, raw: Any, kind: Kind) -> float:
        """A file's number in this file's units (angles in radians): a plain number is in
        them already (an angle in ``angle``); a string "30 mm" is converted with pint."""
        if isinstance(raw, bool):
            raise ValueError(f"{where} must be a number, got {raw!r}")
        if isinstance(raw, (int, float)):
            v = float(raw)
            if kind == "angle" and self.angle != "rad":
                v = float(_registry().Quantity(v, self.angle).to("rad").magnitude)
            if not math.isfinite(v):
                raise ValueError(f"{where} must be finite, got {raw!r}")
            return v
        if not isinstance(raw, str):
            raise ValueError(f"{where} must be a number or a quantity string, got {raw!r}")
        ureg = _registry()
        try:
            q = ureg.Quantity(raw)
        except Exception:
            raise ValueError(f"{where}: cannot read {raw!r} as a quantity") from None
        target = "rad" if kind == "angle" else self.symbol(kind)
        if not target:
            raise ValueError(f"{where}: {raw!r} has a unit but the file declares none "
                             "(add a units table)")
        try:
            v = float(q.to(target.replace("*", " * ")).magnitude)
        except Exception:
            raise ValueError(f"{where}: {raw!r} is not a {kind} ({target})") from None
        if not math.isfinite(v):
            raise ValueError(f"{where} must be finite, got {raw!r}")
        return v


def parse_units(table: Any, source: str) -> Units:
    """The ``units`` table of a file (None/absent: dimensionless)."""
    if table is None:
        return Units()
    if not isinstance(table, Mapping):
        raise ValueError(f"{source}: units must be a table, e.g. "
                         '{ length = "mm", force = "N" }')
    bad = set(table) - set(_KEYS)
    if bad:
        raise ValueError(f"{source}: unknown key units.{sorted(bad)[0]}")
    for k, v in table.items():
        if not isinstance(v, str):
            raise ValueError(f"{source}: units.{k} must be a unit name, got {v!r}")
    try:
        return Units(**dict(table))
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None
