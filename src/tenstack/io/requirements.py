"""The requirement file (issue 12, the paper's last section): what a stack must do.

A :class:`Requirements` says what the designed stack must achieve, bent by
one cable pulling from rest (tension control, the paper's sec. 6):

* ``tip_angle`` [rad]: the tip turns at least this far, theta_tip = 2 sum alpha;
  or instead ``radius_of_curvature``: the stack bends at least this tightly,
  its radius of curvature (:func:`~tenstack.statics.curvature`: the
  least-squares circle through the base centre and every plate centre d0; two
  segments at least, one segment's two centres fit no circle) at most this;
* ``lumen_diameter``: its whole body (every edge of every body,
  :mod:`tenstack.kinematics.bodies`) stays inside a tube of this diameter
  around the bent centreline -- the circular arc tangent to the base axis at
  the base centre through the tip (the colon's bend followed by the head);
* ``tip_load`` (Fx, Fy) held at the bent pose (the tissue's reaction), the
  pose reached with it applied, stable with at least ``min_margin`` (the
  smallest Hessian eigenvalue on the active tangent space, eq. (11)'s energy
  units: force x length) and at least ``min_stiffness`` against a further tip
  force there (1 / the largest tip deflection per unit force, cable tensions
  held: :func:`~tenstack.statics.compliance`);

with the eyelet friction of ``cables`` (:class:`~tenstack.model.cables.Cables`,
a ``[cables]`` table with the design file's keys and validation: ``friction``
mu, one or a list per eyelet base first, and ``entry``; the entry angle is in
the file's angle unit like every angle here, radians in the API): the pose is
then the one reached by loading from rest through the eyelets
(:func:`~tenstack.statics.equilibrium` with ``cables``), the actuator force
the tension at the actuator, before the base eyelet, and the margin that
equilibrium's (with friction: the symmetric part of its Jacobian on the
tangent space of sticking eyelets, taut cables and contacts, Hill's
second-order work, :mod:`tenstack.statics`). The tip stiffness is then
the friction model's incremental one: 1 / the largest tip displacement per
unit further tip force over its directions, each eyelet sticking or slipping
on as the friction rules say for that direction
(:mod:`tenstack.statics.friction_compliance`);

and what may vary (:class:`SearchSpace`): bounds of l1, h1, h2, h3, the taper
lambda = l2 / l1 (:meth:`~tenstack.model.stack.Stack.regular`), the spring
stiffness k (k1 = k2) and free-length ratio, and the number of segments. All
numbers are in the file's units (:mod:`tenstack.io.units`), angles radians.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tenstack.io.designfile import loads_toml
from tenstack.io.textfile import read_small_text
from tenstack.io.units import Kind, Units, parse_units
from tenstack.model.cables import FIRST_PIECE, Cables, cables_from_table

#: The design variables, in the order of a search vector (segments last).
VARIABLES = ("l1", "h1", "h2", "h3", "lambda", "k", "free_length_ratio", "segments")


@dataclass(frozen=True)
class SearchSpace:
    """Closed bounds (lo, hi) of every design variable (lo == hi: fixed)."""

    bounds: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        if len(self.bounds) != len(VARIABLES):
            raise ValueError(f"a search space bounds {len(VARIABLES)} variables")
        for name, (lo, hi) in zip(VARIABLES, self.bounds, strict=True):
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                raise ValueError(f"search.{name} must be finite [lo, hi] with lo <= hi, "
                                 f"got [{lo!r}, {hi!r}]")
        positive = {"l1", "lambda", "k", "free_length_ratio", "segments"}
        for name, (lo, _hi) in zip(VARIABLES, self.bounds, strict=True):
            if (name in positive and lo <= 0) or lo < 0:
                raise ValueError(f"search.{name} must be {'> 0' if name in positive else '>= 0'}"
                                 f", got lower bound {lo!r}")
        lo_n, hi_n = self.bounds[-1]
        if lo_n != int(lo_n) or hi_n != int(hi_n) or not 1 <= lo_n <= hi_n <= 12:
            raise ValueError(f"search.segments must be whole numbers in [1, 12], got "
                             f"[{lo_n!r}, {hi_n!r}]")
        if self.bounds[VARIABLES.index("free_length_ratio")][1] >= 1.0:
            raise ValueError("search.free_length_ratio must stay < 1 (springs in tension)")

    def bound(self, name: str) -> tuple[float, float]:
        return self.bounds[VARIABLES.index(name)]


@dataclass(frozen=True)
class Optimizer:
    """NSGA-II settings: ``population`` x ``generations`` designs, ``seed``; then at
    most ``polish`` evaluations of the local constrained search that polishes the
    smallest-force design (:mod:`tenstack.design.polish`; 0: none)."""

    population: int = 24
    generations: int = 8
    seed: int = 1
    polish: int = 800

    def __post_init__(self) -> None:
        for name, v, lo in (("population", self.population, 4),
                            ("generations", self.generations, 1), ("seed", self.seed, 0),
                            ("polish", self.polish, 0)):
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= 100_000:
                raise ValueError(f"optimizer.{name} must be a whole number in [{lo}, 100000], "
                                 f"got {v!r}")


@dataclass(frozen=True)
class Requirements:
    """What the designed stack must do, and where to look (module doc)."""

    tip_angle: float | None
    lumen_diameter: float
    search: SearchSpace
    tip_load: tuple[float, float] = (0.0, 0.0)
    min_margin: float = 0.0
    min_stiffness: float = 0.0
    optimizer: Optimizer = field(default_factory=Optimizer)
    units: Units = field(default_factory=Units)
    cables: Cables = field(default_factory=Cables)
    radius: float | None = None

    def __post_init__(self) -> None:
        if (self.tip_angle is None) == (self.radius is None):
            raise ValueError("requirements: give tip_angle or radius_of_curvature (one of them)")
        if self.tip_angle is not None and not (math.isfinite(self.tip_angle)
                                               and 0 < self.tip_angle < math.pi):
            raise ValueError(f"requirements.tip_angle must lie in (0, pi) rad, got "
                             f"{self.tip_angle!r}")
        if self.radius is not None:
            if not (math.isfinite(self.radius) and self.radius > 0):
                raise ValueError(f"requirements.radius_of_curvature must be > 0, got "
                                 f"{self.radius!r}")
            if self.search.bound("segments")[0] < 2:
                raise ValueError("search.segments must start at 2 with radius_of_curvature "
                                 "(one segment's two plate centres fit no circle)")
        if not (math.isfinite(self.lumen_diameter) and self.lumen_diameter > 0):
            raise ValueError(f"requirements.lumen_diameter must be > 0, got "
                             f"{self.lumen_diameter!r}")
        if not all(math.isfinite(v) for v in self.tip_load) or len(self.tip_load) != 2:
            raise ValueError(f"requirements.tip_load must be two finite numbers (Fx, Fy), "
                             f"got {self.tip_load!r}")
        if not (math.isfinite(self.min_margin) and self.min_margin >= 0):
            raise ValueError(f"requirements.min_margin must be >= 0, got {self.min_margin!r}")
        if not (math.isfinite(self.min_stiffness) and self.min_stiffness >= 0):
            raise ValueError(f"requirements.min_stiffness must be >= 0, got "
                             f"{self.min_stiffness!r}")
        mus = self.cables.friction
        if isinstance(mus, tuple) and len(mus) > 1 and \
                self.search.bound("segments") != (len(mus), len(mus)):
            lo, hi = self.search.bound("segments")
            raise ValueError(f"cables.friction lists {len(mus)} values (one per eyelet) but "
                             f"search.segments is [{lo:g}, {hi:g}]: fix it to "
                             f"[{len(mus)}, {len(mus)}] or give one mu")

    @property
    def bend(self) -> float:
        """The bend to reach: the tip angle [rad], or the curvature 1 / radius."""
        if self.tip_angle is not None:
            return self.tip_angle
        return 1.0 / self.radius if self.radius is not None else math.nan

    @property
    def friction(self) -> Cables | None:
        """The cables for the statics: None when every eyelet is frictionless."""
        return None if self.cables.frictionless else self.cables


# ------------------------------------------------------------ the requirement file

_TOP = {"units", "requirements", "search", "optimizer", "cables"}
_REQ: dict[str, Kind] = {"tip_angle": "angle", "radius_of_curvature": "length",
                         "lumen_diameter": "length",
                         "min_margin": "energy", "min_stiffness": "stiffness"}
_SEARCH_KIND: dict[str, Kind] = {"l1": "length", "h1": "length", "h2": "length",
                                 "h3": "length", "lambda": "count", "k": "stiffness",
                                 "free_length_ratio": "count", "segments": "count"}


def _table(data: Mapping[str, Any], name: str, source: str, keys: set[str]) -> Mapping[str, Any]:
    t = data.get(name, {})
    if not isinstance(t, Mapping):
        raise ValueError(f"{source}: [{name}] must be a table")
    bad = set(t) - keys
    if bad:
        raise ValueError(f"{source}: unknown key {name}.{sorted(bad)[0]}")
    return t


def parse_requirements(data: Mapping[str, Any], source: str = "requirements") -> Requirements:
    """Validate a parsed requirement file (TOML) and build the :class:`Requirements`."""
    unknown = set(data) - _TOP
    if unknown:
        raise ValueError(f"{source}: unknown table [{sorted(unknown)[0]}]")
    units = parse_units(data.get("units"), source)
    req = _table(data, "requirements", source, {*_REQ, "tip_load"})
    if "lumen_diameter" not in req:
        raise ValueError(f"{source}: missing key requirements.lumen_diameter")
    if ("tip_angle" in req) == ("radius_of_curvature" in req):
        raise ValueError(f"{source}: give requirements.tip_angle or "
                         "requirements.radius_of_curvature (one of them)")
    vals = {k: units.value(f"{source}: requirements.{k}", req[k], kind)
            for k, kind in _REQ.items() if k in req}
    load = req.get("tip_load", [0.0, 0.0])
    if not isinstance(load, list) or len(load) != 2:
        raise ValueError(f"{source}: requirements.tip_load must be [Fx, Fy]")
    tip_load = tuple(units.value(f"{source}: requirements.tip_load", v, "force")
                     for v in load)
    search = _table(data, "search", source, set(VARIABLES))
    bounds = []
    for name in VARIABLES:
        if name not in search:
            raise ValueError(f"{source}: missing key search.{name} (give [lo, hi])")
        pair = search[name]
        if not isinstance(pair, list) or len(pair) != 2:
            raise ValueError(f"{source}: search.{name} must be [lo, hi]")
        kind = _SEARCH_KIND[name]
        bounds.append(tuple(units.value(f"{source}: search.{name}", v, kind) for v in pair))
    opt = _table(data, "optimizer", source, {"population", "generations", "seed",
                                                  "polish"})
    cables = _cables(data.get("cables"), units, source)
    try:
        return Requirements(vals.get("tip_angle"), vals["lumen_diameter"],
                            SearchSpace(tuple(bounds)),  # type: ignore[arg-type]
                            (tip_load[0], tip_load[1]), vals.get("min_margin", 0.0),
                            vals.get("min_stiffness", 0.0),
                            Optimizer(**dict(opt)), units, cables,
                            vals.get("radius_of_curvature"))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{source}: {exc}") from None


def _cables(table: Any, units: Units, source: str) -> Cables:
    """The ``[cables]`` table through the design file's parser, its entry angle first
    converted from the file's angle unit to radians (the design file's)."""
    if table is None:
        return Cables()
    if not isinstance(table, Mapping):
        raise ValueError(f"{source}: [cables] must be a table")
    t = dict(table)
    if "entry" in t and t["entry"] != FIRST_PIECE and not isinstance(t["entry"], bool):
        t["entry"] = units.value(f"{source}: cables.entry", t["entry"], "angle")
    if isinstance(t.get("stiffness"), str):
        t["stiffness"] = units.value(f"{source}: cables.stiffness", t["stiffness"], "force")
    try:
        return cables_from_table(t)
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None


def load_requirements(path: Path) -> Requirements:
    """Read and validate a requirement file (a small regular TOML file)."""
    text = read_small_text(path, "requirement file")
    return parse_requirements(loads_toml(text, str(path)), str(path))
