"""Design spaces: parameter axes and links (paper, section 5).

A design space is a regular grid over a few *axes* (each a bounded interval
at some resolution, or one fixed value) plus *links* that define the remaining
design parameters from them. The paper's set-up (section 5, eq. 13) is the
default, :func:`paper_space`::

    axes   h1 in [0, 1], h2 in [0, 2], l1 in (0, 4.5), lambda in [1/20, 1]
    links  h3 = h1,  l2 = lambda * l1

Designs are numbered 0 .. size-1 in C order over the axes (the last axis
varies fastest); :mod:`tenstack.design.chunks` walks them in that order in
chunks. :func:`parse_axis` and :func:`build_space` read the text syntax of
axes and links (the command line's ``--axis`` and ``--link``). Everything is
plain numpy; nothing is evaluated here.

Open bounds (the paper's 0 < l1 < 4.5) are honoured by dropping the end point:
an axis with ``open_lower`` and ``open_upper`` and ``num`` points takes the
``num`` interior points of ``linspace(lower, upper, num + 2)``.

Limits, checked when a space is made (so nothing is written or computed for
a space that cannot be done): an axis has at most :data:`MAX_AXIS_POINTS`
points, a space at most :data:`MAX_DESIGNS` designs (sizes are Python
integers: they never wrap), and every design of the space is valid -- each
parameter's least and largest value over the grid is found exactly (see
:meth:`DesignSpace.parameter_bounds`) and checked by
:func:`tenstack.model.segment.check_design`'s rule.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from tenstack.model.segment import (
    MAX_LENGTH,
    MIN_LENGTH,
    MIN_LENGTH_RATIO,
    PARAMETERS,
    check_design,
)

FloatArray = NDArray[np.float64]

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")

#: The most points one axis may have (its values are held in memory: 80 MB).
MAX_AXIS_POINTS = 10**7
#: The most designs a space may have: 10^12 take a day on one machine's
#: kernels (about 1.7e7 designs/s) and 9 TB of sweep files; flat design indices
#: are int64 (their limit is 9.2e18).
MAX_DESIGNS = 10**12


@dataclass(frozen=True)
class Axis:
    """One axis of a grid: ``num`` points over [lower, upper] (or one fixed value).

    ``open_lower``/``open_upper`` exclude that end point (see the module
    docstring). A fixed axis has ``lower == upper`` and ``num == 1``.
    """

    name: str
    lower: float
    upper: float
    num: int = 1
    open_lower: bool = False
    open_upper: bool = False

    def __post_init__(self) -> None:
        if not _NAME.match(self.name):
            raise ValueError(f"axis name must be an identifier, got {self.name!r}")
        lo, hi = float(self.lower), float(self.upper)
        if not (np.isfinite(lo) and np.isfinite(hi)):
            raise ValueError(f"axis {self.name}: bounds must be finite, got [{lo}, {hi}]")
        if lo > hi:
            raise ValueError(f"axis {self.name}: lower bound {lo} > upper bound {hi}")
        if isinstance(self.num, bool) or not isinstance(self.num, int | np.integer) \
                or not 1 <= self.num <= MAX_AXIS_POINTS:
            raise ValueError(f"axis {self.name}: resolution must be a whole number in "
                             f"[1, {MAX_AXIS_POINTS:,}], got {self.num!r}")
        if lo == hi and (self.num != 1 or self.open_lower or self.open_upper):
            raise ValueError(f"axis {self.name}: a fixed value needs resolution 1 and "
                             "closed bounds")
        if lo < hi and self.num == 1 and not (self.open_lower or self.open_upper):
            raise ValueError(f"axis {self.name}: resolution 1 over [{lo}, {hi}] is "
                             "ambiguous; give a fixed value or more points")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        object.__setattr__(self, "num", int(self.num))

    @classmethod
    def fixed(cls, name: str, value: float) -> Axis:
        """An axis holding one value."""
        return cls(name, value, value, 1)

    @property
    def is_fixed(self) -> bool:
        return self.lower == self.upper

    def values(self) -> FloatArray:
        """The grid points, increasing."""
        if self.is_fixed:
            return np.array([self.lower])
        extra = int(self.open_lower) + int(self.open_upper)
        v = np.linspace(self.lower, self.upper, self.num + extra)
        return v[int(self.open_lower): v.size - int(self.open_upper)]

    def describe(self) -> str:
        if self.is_fixed:
            return f"{self.name} = {self.lower:g}"
        lb = "(" if self.open_lower else "["
        ub = ")" if self.open_upper else "]"
        return f"{self.name} in {lb}{self.lower:g}, {self.upper:g}{ub} x {self.num}"


@dataclass(frozen=True)
class Link:
    """``target = source`` or ``target = factor * source`` (names of axes or parameters).

    Parsed from text by :meth:`parse`: ``"h3=h1"``, ``"l2=lambda*l1"``.
    """

    target: str
    source: str
    factor: str | None = None

    @classmethod
    def parse(cls, text: str) -> Link:
        m = re.fullmatch(r"\s*(\w+)\s*=\s*(?:(\w+)\s*\*\s*)?(\w+)\s*", text)
        if not m:
            raise ValueError(f"link must read 'target=source' or 'target=factor*source', "
                             f"got {text!r}")
        target, factor, source = m.group(1), m.group(2), m.group(3)
        return cls(target, source, factor)

    def __str__(self) -> str:
        return f"{self.target}={self.factor}*{self.source}" if self.factor else \
            f"{self.target}={self.source}"


@dataclass(frozen=True)
class DesignSpace:
    """A grid of designs: axes (iteration order, last fastest) and links.

    Each design parameter h1, h2, h3, l1, l2 is defined exactly once, by an axis
    of that name or by a link; other axes (such as ``lambda``) only feed links.
    """

    axes: tuple[Axis, ...]
    links: tuple[Link, ...] = field(default=())

    def __post_init__(self) -> None:
        object.__setattr__(self, "axes", tuple(self.axes))
        object.__setattr__(self, "links", tuple(
            Link.parse(x) if isinstance(x, str) else x for x in self.links))
        names = [a.name for a in self.axes]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate axis in {names}")
        defined = set(names)
        for link in self._ordered_links():
            for need in (link.source, link.factor):
                if need is not None and need not in defined:
                    raise ValueError(f"link {link}: {need} is not an axis or defined parameter")
            if link.target in defined:
                raise ValueError(f"link {link}: {link.target} is defined twice")
            defined.add(link.target)
        missing = [p for p in PARAMETERS if p not in defined]
        if missing:
            raise ValueError(f"design space does not define {', '.join(missing)}")
        unused = defined - set(PARAMETERS) - {x for ln in self.links
                                              for x in (ln.source, ln.factor) if x}
        if unused:
            raise ValueError(f"axis {sorted(unused)[0]} is not a design parameter and "
                             "feeds no link")
        if self.size > MAX_DESIGNS:
            dims = " x ".join(f"{n:,}" for n in self.shape)
            raise ValueError(f"the design space has {self.size:,} designs ({dims}); at most "
                             f"{MAX_DESIGNS:,} can be searched or swept")
        self._check_designs()

    def _check_designs(self) -> None:
        """Every design of the space valid, or ``ValueError`` naming the parameter.

        Valid by :func:`check_design`'s rule (exactly, from the bounds) and
        within :class:`~tenstack.model.segment.Segment`'s range policy, which
        the certified route applies to every design it is handed. The range is
        checked on the bounds: exact when the parameters depend on different
        axes (the paper's space), on the safe side otherwise.
        """
        bounds = self.parameter_bounds()
        lo = [bounds[p][0] for p in PARAMETERS]
        hi = [bounds[p][1] for p in PARAMETERS]
        try:
            check_design(*lo)
            check_design(*hi)
        except ValueError as exc:
            raise ValueError(f"the design space holds invalid designs: {exc}") from None
        top_name = max(PARAMETERS, key=lambda p: bounds[p][1])
        top = bounds[top_name][1]
        if top > MAX_LENGTH:
            raise ValueError(f"the design space holds invalid designs: {top_name} reaches "
                             f"{top:g}, beyond the largest length {MAX_LENGTH:g}")
        if max(lo) < MIN_LENGTH:
            raise ValueError(f"the design space holds invalid designs: every length can be "
                             f"below {MIN_LENGTH:g} at once")
        for name in PARAMETERS:
            tiny = bounds[name][2]
            if tiny < MIN_LENGTH_RATIO * top:
                raise ValueError(f"the design space holds invalid designs: {name} can be "
                                 f"{tiny:g} while {top_name} reaches {top:g}; every nonzero "
                                 f"length must be at least {MIN_LENGTH_RATIO:g} x the largest "
                                 "of its design")

    def _ordered_links(self) -> list[Link]:
        # Links may be given in any order; resolve them in dependency order
        # (stable: among links that are ready, the given order is kept).
        known = {a.name for a in self.axes}
        todo, done = list(self.links), []
        while todo:
            for i, ln in enumerate(todo):
                if ln.source in known and (ln.factor is None or ln.factor in known):
                    done.append(todo.pop(i))
                    known.add(ln.target)
                    break
            else:
                return done + todo  # unresolved: __post_init__ names the culprit
        return done

    @property
    def names(self) -> tuple[str, ...]:
        """Axis names, in iteration order."""
        return tuple(a.name for a in self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.num for a in self.axes)

    @property
    def size(self) -> int:
        """The number of designs, a Python integer (it never wraps)."""
        return math.prod(self.shape)

    def parameter_bounds(self) -> dict[str, tuple[float, float, float]]:
        """Each design parameter's least and largest value over the grid, and its
        smallest nonzero magnitude (inf if it is always 0), exactly.

        A parameter is a product of axes (links multiply). Along one axis,
        with the others held, a product is c x^k: its extremes over the axis's
        points lie at an end or, for an even power, at the point nearest 0,
        and its smallest nonzero magnitude at the nonzero points nearest 0. So
        all three lie among the products of those few candidates per axis (at
        most 5), evaluated as :meth:`evaluate` does.
        """
        cands = []
        for a in self.axes:
            v = a.values()
            keep = {0, v.size - 1}
            i = int(np.searchsorted(v, 0.0))
            keep |= {j for j in (i - 1, i, i + 1) if 0 <= j < v.size}
            cands.append(v[sorted(keep)])
        grids = np.meshgrid(*cands, indexing="ij")
        with np.errstate(over="ignore", invalid="ignore"):
            params = self.evaluate({a.name: g.ravel() for a, g in zip(self.axes, grids,
                                                                     strict=True)})
        out = {}
        for p, v in params.items():
            bad = ~np.isfinite(v)
            if bad.any():
                out[p] = (float(v[bad][0]), float(v[bad][0]), math.inf)
                continue
            nonzero = np.abs(v[v != 0])
            out[p] = (float(v.min()), float(v.max()),
                      float(nonzero.min()) if nonzero.size else math.inf)
        return out

    def axis(self, name: str) -> Axis:
        for a in self.axes:
            if a.name == name:
                return a
        raise KeyError(name)

    def with_axis(self, axis: Axis) -> DesignSpace:
        """The same space with the axis of that name replaced."""
        if axis.name not in self.names:
            raise ValueError(f"no axis {axis.name!r} in {self.names}")
        return DesignSpace(tuple(axis if a.name == axis.name else a for a in self.axes),
                           self.links)

    def evaluate(self, axis_values: Mapping[str, FloatArray]) -> dict[str, FloatArray]:
        """Design parameters (h1, h2, h3, l1, l2) from axis values (arrays, same shape)."""
        env: dict[str, FloatArray] = {n: np.asarray(axis_values[n], dtype=np.float64)
                                      for n in self.names}
        for ln in self._ordered_links():
            src = env[ln.source]
            env[ln.target] = src * env[ln.factor] if ln.factor else src.copy()
        return {p: env[p] for p in PARAMETERS}

    def describe(self) -> str:
        parts = [a.describe() for a in self.axes] + [str(ln) for ln in self.links]
        return "; ".join(parts)

    def to_dict(self) -> dict[str, object]:
        """A JSON-ready description (radians/lengths as given)."""
        return {
            "axes": [{"name": a.name, "lower": a.lower, "upper": a.upper, "num": a.num,
                      "open_lower": a.open_lower, "open_upper": a.open_upper}
                     for a in self.axes],
            "links": [str(ln) for ln in self.links],
            "size": self.size,
        }


#: The paper's bounds (section 5, eq. 13): name -> (lower, upper, open_lower, open_upper).
PAPER_BOUNDS: dict[str, tuple[float, float, bool, bool]] = {
    "h1": (0.0, 1.0, False, False),
    "h2": (0.0, 2.0, False, False),
    "l1": (0.0, 4.5, True, True),
    "lambda": (1 / 20, 1.0, False, False),
}
#: The paper's links (section 5): h3 = h1, l2 = lambda l1.
PAPER_LINKS = ("h3=h1", "l2=lambda*l1")


def paper_space(num: int | Mapping[str, int] = 21) -> DesignSpace:
    """The paper's design space (section 5) at ``num`` points per axis.

    ``num`` may be a mapping axis name -> points to set each axis apart.
    """
    def n(name: str) -> int:
        return num[name] if isinstance(num, Mapping) else num

    axes = tuple(Axis(name, lo, hi, n(name), ol, ou)
                 for name, (lo, hi, ol, ou) in PAPER_BOUNDS.items())
    return DesignSpace(axes, tuple(Link.parse(s) for s in PAPER_LINKS))


# ----------------------------------------------------------------- text


_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?:/\d+)?"


def _number(text: str, what: str) -> float:
    if "/" in text:
        a, b = text.split("/")
        if float(b) == 0:
            raise ValueError(f"{what}: {text!r} divides by zero")
        value = float(a) / float(b)
    else:
        value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"{what}: {text!r} is not a finite number")
    return value


def parse_axis(text: str, default_points: int) -> Axis:
    """An axis from the ``--axis`` syntax: ``NAME=VALUE`` (fixed), ``NAME=LO:HI[:N]``
    (closed) or ``NAME=(LO,HI][:N]`` (brackets give open or closed ends); N
    defaults to ``default_points``, and a bound may be a fraction ``1/20``.
    Every problem is a ``ValueError`` whose message names the option."""
    m = re.fullmatch(r"\s*(\w+)\s*=\s*(.+?)\s*", text)
    if not m:
        raise ValueError(f"--axis must read NAME=VALUE, NAME=LO:HI[:N] or NAME=(LO,HI)[:N], "
                         f"got {text!r}")
    name, spec = m.group(1), m.group(2)
    iv = re.fullmatch(rf"([\[(])\s*({_NUM})\s*,\s*({_NUM})\s*([\])])(?::(\d+))?", spec)
    if iv:
        try:
            lo, hi = _number(iv.group(2), name), _number(iv.group(3), name)
            n = int(iv.group(5)) if iv.group(5) else default_points
            return Axis(name, lo, hi, n, iv.group(1) == "(", iv.group(4) == ")")
        except ValueError as exc:
            raise ValueError(f"--axis {text!r}: {exc}") from None
    parts = spec.split(":")
    try:
        if len(parts) == 1:
            return Axis.fixed(name, _number(parts[0], name))
        if len(parts) in (2, 3):
            n = int(parts[2]) if len(parts) == 3 else default_points
            return Axis(name, _number(parts[0], name), _number(parts[1], name), n)
    except ValueError as exc:
        raise ValueError(f"--axis {text!r}: {exc}") from None
    raise ValueError(f"--axis must read NAME=VALUE, NAME=LO:HI[:N] or NAME=(LO,HI)[:N], "
                     f"got {text!r}")


def build_space(points: int, axes: Sequence[str], links: Sequence[str] | None) -> DesignSpace:
    """The paper's space at ``points`` per axis with ``--axis`` and ``--link`` texts applied.

    An axis replaces the paper's axis of that name or adds one; ``links`` None
    keeps the paper's links (without those defining a parameter given as an
    axis), ``["none"]`` drops them all, anything else replaces them. The
    paper's ``lambda`` axis is left out when no link uses it; an axis given
    in ``axes`` that is neither a design parameter nor used by a link is an
    error (a typo, or a link left out, must not pass silently).
    """
    if isinstance(points, bool) or points < 1:
        raise ValueError(f"--points must be >= 1, got {points}")
    if points > MAX_AXIS_POINTS:
        raise ValueError(f"--points must be at most {MAX_AXIS_POINTS:,}, got {points:,}")
    base = paper_space(points)
    current = {a.name: a for a in base.axes}
    order = list(current)
    given = []
    for text in axes:
        ax = parse_axis(text, points)
        if ax.name not in current:
            order.append(ax.name)
        current[ax.name] = ax
        given.append(ax.name)
    if links is None:
        link_list = [Link.parse(s) for s in PAPER_LINKS]
    elif [x.strip().lower() for x in links] == ["none"]:
        link_list = []
    else:
        link_list = [Link.parse(s) for s in links]
    # a link that defines a parameter given as an axis is dropped only when the user
    # kept the paper's links: '--axis h3=0.2' then simply frees h3 from h3 = h1
    if links is None:
        link_list = [ln for ln in link_list if ln.target not in current]
    used = {x for ln in link_list for x in (ln.source, ln.factor) if x}
    for n in given:
        if n not in PARAMETERS and n not in used:
            raise ValueError(f"--axis {n}: {n} is not a design parameter "
                             f"({', '.join(PARAMETERS)}) and no --link uses it")
    names = [n for n in order if n in PARAMETERS or n in used]
    return DesignSpace(tuple(current[n] for n in names), tuple(link_list))


__all__ = [
    "PAPER_BOUNDS",
    "PAPER_LINKS",
    "Axis",
    "DesignSpace",
    "Link",
    "build_space",
    "paper_space",
    "parse_axis",
]
