"""The two cables and their eyelets: friction per eyelet and the entry direction.

A cable enters the base eyelet of segment A from below, runs a1 -> d1 (left)
or a2 -> d2 (right) in every segment, passes the eyelet at every intermediate
plate end and is fixed at the last plate. So each cable of an n-segment stack
passes n eyelets, base first: eyelet 0 at A's a_j, eyelet e >= 1 at the end
d_j of plate e - 1 (= a_j of segment e). The paper's eyelets are frictionless;
with friction coefficient mu >= 0 the tensions on the two sides of an eyelet
obey the capstan law T_high <= T_low e^(mu phi), with phi the wrap angle
(:mod:`tenstack.statics.capstan`).

``friction`` is one mu for every eyelet or a list of n, base first (the same
for both cables: the mechanism is symmetric about its spine). ``entry`` is the
direction the cable comes from into the base eyelet: an angle [rad] from the
base plate's normal (+y of the base frame, the default 0), positive towards
the spine (mirrored for the right cable), or ``"first-piece"``: along the
first piece at home (no wrap at the base eyelet at home). ``stiffness`` is the
cable's axial stiffness EA [force] (a compliant cable: a piece of unstretched
length m carrying T is rho = m (1 + T/EA) long); absent, the cable is
inextensible (the paper's model). Design file::

    [cables]
    friction = 0.15          # or a list per eyelet: [0.2, 0.1, 0.1]
    entry = 0.0              # or "first-piece"
    stiffness = 1e4          # EA; absent: inextensible
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

#: The keys of a design file's ``[cables]`` table.
CABLE_KEYS = ("friction", "entry", "stiffness")

#: ``entry`` along the first piece at home instead of an angle.
FIRST_PIECE: Literal["first-piece"] = "first-piece"

Entry = float | Literal["first-piece"]


@dataclass(frozen=True)
class Cables:
    """Friction coefficients of the eyelets and the base entry direction, validated.

    ``friction`` is one mu >= 0 or a tuple of them per eyelet (base first);
    ``entry`` an angle [rad] in (-pi/2, pi/2) from the base plate's normal,
    positive towards the spine, or :data:`FIRST_PIECE`; ``stiffness`` the axial
    stiffness EA > 0 of both cables, or None: inextensible. The default (mu = 0,
    inextensible) is the paper's frictionless model.
    """

    friction: float | tuple[float, ...] = 0.0
    entry: Entry = 0.0
    stiffness: float | None = None

    def __post_init__(self) -> None:
        raw = self.friction
        if isinstance(raw, (list, tuple)):
            if not raw:
                raise ValueError("friction must be one number or a list of numbers, got []")
            mus: float | tuple[float, ...] = tuple(_mu(v) for v in raw)
        else:
            mus = _mu(raw)
        object.__setattr__(self, "friction", mus)
        if self.entry != FIRST_PIECE:
            if isinstance(self.entry, bool) or not isinstance(self.entry, (int, float)):
                raise ValueError(f"entry must be an angle [rad] or {FIRST_PIECE!r}, "
                                 f"got {self.entry!r}")
            beta = float(self.entry)
            if not (math.isfinite(beta) and abs(beta) < math.pi / 2):
                raise ValueError(f"entry angle must lie in (-pi/2, pi/2), got {self.entry!r}")
            object.__setattr__(self, "entry", beta)
        if self.stiffness is not None:
            ea = self.stiffness
            if isinstance(ea, bool) or not isinstance(ea, (int, float)) or not (
                    math.isfinite(ea) and ea > 0):
                raise ValueError(f"cable stiffness EA must be a finite number > 0, got {ea!r}")
            object.__setattr__(self, "stiffness", float(ea))

    @property
    def frictionless(self) -> bool:
        """Every eyelet frictionless (the paper's model: one tension per cable)."""
        f = self.friction
        return all(v == 0 for v in f) if isinstance(f, tuple) else f == 0

    def per_eyelet(self, n: int) -> tuple[float, ...]:
        """mu of each of the n eyelets of a cable of an n-segment stack, base first."""
        f = self.friction
        if not isinstance(f, tuple):
            return (f,) * n
        if len(f) == 1:
            return f * n
        if len(f) != n:
            raise ValueError(f"friction lists {len(f)} values but a cable of this {n}-segment "
                             f"stack passes {n} eyelets (the base, then every plate but the "
                             "last)")
        return f

    def to_table(self) -> dict[str, Any]:
        """The ``[cables]`` table of a design file (what :func:`cables_from_table` reads)."""
        f = self.friction
        out: dict[str, Any] = {"friction": list(f) if isinstance(f, tuple) else f,
                               "entry": self.entry}
        if self.stiffness is not None:
            out["stiffness"] = self.stiffness
        return out


def _mu(value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"friction coefficient must be a number, got {value!r}")
    mu = float(value)
    if not (math.isfinite(mu) and mu >= 0):
        raise ValueError(f"friction coefficient must be finite and >= 0, got {value!r}")
    return mu


def cables_from_table(table: Mapping[str, Any] | None) -> Cables:
    """The cables a design file's ``[cables]`` table describes (default: frictionless)."""
    if table is None:
        return Cables()
    if not isinstance(table, Mapping):
        raise ValueError("[cables] must be a table")
    bad = set(table) - set(CABLE_KEYS)
    if bad:
        raise ValueError(f"unknown key cables.{sorted(bad)[0]}")
    friction = table.get("friction", 0.0)
    if isinstance(friction, list):
        friction = tuple(friction)
    return Cables(friction, table.get("entry", 0.0), table.get("stiffness"))
