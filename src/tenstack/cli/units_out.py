"""The units of a design file in the output of the older commands (issue 12, item 4).

A design file with a ``units`` table (:mod:`tenstack.io.units`) makes every
table, CSV header, figure axis and JSON of a command state them; without one
the output is the paper's dimensionless one, byte for byte as before. The
numbers are the file's own (the kernels work in any consistent system), so
nothing is converted here: these only label.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, cast

from tenstack.io.units import Kind, Units

#: The paper's dimensionless units (no ``units`` table).
DIMENSIONLESS = Units()


def units_json(units: Units) -> dict[str, Any]:
    """``{"units": ...}`` (the shape ``stack reach`` gives) when the file declares units,
    else nothing: dimensionless JSON keeps its keys."""
    return {} if units.dimensionless else {"units": units.to_dict()}


#: A curvature's kind (1 / length: an error of 1/R), besides :data:`~tenstack.io.units.Kind`.
PER_LENGTH = "1/length"


def keyed(units: Units, kinds: Mapping[str, Kind | str], key: str) -> str:
    """A summary table's row name with the unit of its quantity, when it has one."""
    kind = kinds.get(key)
    if kind is None or units.dimensionless:
        return key
    if kind == PER_LENGTH:
        return f"{key} [1/{units.symbol('length')}]"
    return units.label(key, cast(Kind, kind))
