"""The stack of segments A, B, C, ... and its two cables (paper, sections 2 and 6).

Frames: segment i+1's base frame has its origin at segment i's d0 and is
turned by 2 alpha_j of every segment j below it (the moving plate of a
segment turns by twice its joint angle). The tip is the last segment's d0,
with orientation theta_tip = 2 sum alpha_i.

Cables: the left one runs from A's a1 through the eyelet at the left end of
every plate to the last plate, the right one likewise through a2 and d2. The
eyelets are frictionless, so a cable has one tension and its length is the sum
of its pieces: L_left = sum rho1^(i)(alpha_i), L_right = sum rho2^(i)(alpha_i).

This module is the stack's geometry (a frozen model and plain functions on
arrays of joint angles); equilibria and stability live in
:mod:`tenstack.statics`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.energy import Springs
from tenstack.segment import POINTS, Segment, points, rho

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Stack:
    """A frozen stack model: segments base first, each with its springs.

    Build a regular stack with :meth:`regular`, or give the segments one by
    one. Evaluation state (joint angles, tensions) is never stored here.
    """

    segments: tuple[Segment, ...]
    springs: tuple[Springs, ...]

    def __post_init__(self) -> None:
        segs = tuple(self.segments)
        sprs = tuple(self.springs)
        if not segs:
            raise ValueError("a stack needs at least one segment")
        if len(sprs) == 1 and len(segs) > 1:
            sprs = sprs * len(segs)
        if len(sprs) != len(segs):
            raise ValueError(f"{len(segs)} segments but {len(sprs)} springs")
        for i in range(len(segs) - 1):
            below, above = segs[i], segs[i + 1]
            if not math.isclose(below.l2, above.l1, rel_tol=1e-12):
                raise ValueError(f"segment {i + 1}'s base half-width l1 = {above.l1!r} must equal "
                                 f"segment {i}'s moving plate half-width l2 = {below.l2!r}")
        object.__setattr__(self, "segments", segs)
        object.__setattr__(self, "springs", sprs)

    @classmethod
    def regular(cls, segment: Segment, n: int = 3, springs: Springs | None = None,
                scale: float | None = None) -> Stack:
        """n segments, segment i = ``segment`` scaled by s^i, s = l2/l1 by default.

        With s = l2/l1 each base plate is exactly the moving plate below it (the
        paper: "module C is smaller than module B which is smaller than module A
        if lambda is different from 1"). Every segment gets the same springs;
        a free-length *ratio* then gives each its own free length r x its own
        home length, as the paper prescribes.
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"segments must be a whole number >= 1, got {n!r}")
        s = segment.taper if scale is None else float(scale)
        if not (math.isfinite(s) and s > 0):
            raise ValueError(f"scale must be finite and > 0, got {scale!r}")
        segs = tuple(segment.scaled(s**i) for i in range(int(n)))
        return cls(segs, (springs if springs is not None else Springs(),) * int(n))

    @property
    def n(self) -> int:
        return len(self.segments)

    def free_lengths(self) -> FloatArray:
        """l0 of every segment's springs."""
        return np.array([sp.l0(seg) for seg, sp in zip(self.segments, self.springs, strict=True)])


def stack_from_table(segment: Segment, springs: Springs, table: Mapping[str, Any] | None,
                     n: int | None = None) -> Stack:
    """The stack a design file describes: its ``[stack]`` table over its segment.

    Keys: ``segments`` (count, default 3), ``scale`` (default l2/l1). ``n``
    (from the command line) overrides ``segments``. Segments can instead be
    given one by one, base first, as ``[[stack.segment]]`` tables with the
    keys of ``[segment]`` (h1, h2, h3, l1, l2) and optionally of ``[springs]``
    (k1, k2, free_length_ratio or free_length; default: the design's
    springs); each base half-width l1 must equal the l2 below it::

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
    table = dict(table or {})
    unknown = set(table) - {"segments", "scale", "segment"}
    if unknown:
        raise ValueError(f"unknown key stack.{sorted(unknown)[0]}")
    if "segment" in table:
        return _listed_stack(springs, table, n)
    count = table.get("segments", 3) if n is None else n
    return Stack.regular(segment, count, springs, table.get("scale"))


def _listed_stack(springs: Springs, table: Mapping[str, Any], n: int | None) -> Stack:
    items = table["segment"]
    if not isinstance(items, list) or not items or not all(isinstance(t, Mapping)
                                                           for t in items):
        raise ValueError("stack.segment must be a list of tables ([[stack.segment]])")
    if "scale" in table:
        raise ValueError("give stack.scale or [[stack.segment]] tables, not both")
    for name, count in (("stack.segments", table.get("segments")), ("--segments", n)):
        if count is not None and count != len(items):
            raise ValueError(f"{name} = {count!r} but {len(items)} [[stack.segment]] tables")
    geometry = ("h1", "h2", "h3", "l1", "l2")
    spring_keys = ("k1", "k2", "free_length_ratio", "free_length")
    segs, sprs = [], []
    for i, t in enumerate(items):
        bad = set(t) - set(geometry) - set(spring_keys)
        if bad:
            raise ValueError(f"unknown key stack.segment[{i}].{sorted(bad)[0]}")
        missing = [k for k in geometry if k not in t]
        if missing:
            raise ValueError(f"missing key stack.segment[{i}].{missing[0]}")
        segs.append(Segment(*(t[k] for k in geometry)))
        if "free_length" in t and "free_length_ratio" in t:
            raise ValueError(f"stack.segment[{i}]: give free_length or free_length_ratio")
        k1, k2 = t.get("k1", springs.k1), t.get("k2", springs.k2)
        if "free_length" in t:
            sprs.append(Springs(k1, k2, free_length=t["free_length"]))
        elif "free_length_ratio" in t:
            sprs.append(Springs(k1, k2, free_length_ratio=t["free_length_ratio"]))
        else:
            sprs.append(Springs(k1, k2, springs.free_length_ratio, springs.free_length))
    return Stack(tuple(segs), tuple(sprs))


def _angles(stack: Stack, alphas: ArrayLike) -> FloatArray:
    a = np.asarray(alphas, dtype=float)
    if a.shape[-1:] != (stack.n,):
        raise ValueError(f"expected {stack.n} joint angles (last axis), got shape {a.shape}")
    return a


def base_frames(stack: Stack, alphas: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Origin (..., n, 2) and orientation (..., n) of every segment's base frame."""
    a = _angles(stack, alphas)
    theta = np.concatenate([np.zeros((*a.shape[:-1], 1)), 2 * np.cumsum(a, axis=-1)[..., :-1]],
                           axis=-1)
    origins = np.zeros((*a.shape, 2))
    for i, seg in enumerate(stack.segments[:-1]):
        d0 = points(*seg.params, a[..., i])["d0"]
        origins[..., i + 1, :] = origins[..., i, :] + _rotate(d0, theta[..., i])
    return origins, theta


def _rotate(v: FloatArray, theta: ArrayLike) -> FloatArray:
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def world_points(stack: Stack, alphas: ArrayLike) -> list[dict[str, FloatArray]]:
    """Every named point (a0 ... d2) of every segment in the base frame of A.

    ``alphas`` has shape (..., n); each dict maps a point name to (..., 2).
    """
    a = _angles(stack, alphas)
    origins, theta = base_frames(stack, a)
    out = []
    for i, seg in enumerate(stack.segments):
        local = points(*seg.params, a[..., i])
        out.append({k: origins[..., i, :] + _rotate(local[k], theta[..., i]) for k in POINTS})
    return out


def tip_pose(stack: Stack, alphas: ArrayLike) -> FloatArray:
    """(x, y, theta) of the tip: the last segment's d0, theta_tip = 2 sum alpha."""
    a = _angles(stack, alphas)
    tip = world_points(stack, a)[-1]["d0"]
    return np.concatenate([tip, 2 * np.sum(a, axis=-1, keepdims=True)], axis=-1)


def plate_centres(stack: Stack, alphas: ArrayLike) -> FloatArray:
    """Centres of the base plate and every moving plate, shape (..., n+1, 2)."""
    pts = world_points(stack, alphas)
    return np.stack([pts[0]["a0"]] + [p["d0"] for p in pts], axis=-2)


def cable_lengths(stack: Stack, alphas: ArrayLike) -> FloatArray:
    """(L_left, L_right) = (sum rho1^(i), sum rho2^(i)), shape (..., 2)."""
    a = _angles(stack, alphas)
    left = sum(rho(*seg.params, a[..., i], 1) for i, seg in enumerate(stack.segments))
    right = sum(rho(*seg.params, a[..., i], 2) for i, seg in enumerate(stack.segments))
    return np.stack(np.broadcast_arrays(left, right), axis=-1)


def segment_names(n: int) -> Sequence[str]:
    """A, B, C, ... as in the paper's Fig. 1."""
    return [chr(ord("A") + i) if i < 26 else f"S{i}" for i in range(n)]
