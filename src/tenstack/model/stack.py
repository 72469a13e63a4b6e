"""The stack of segments A, B, C, ... and its two cables (paper, sections 2 and 6).

Frames: segment i+1's base frame has its origin at segment i's d0 and is
turned by 2 alpha_j of every segment j below it (the moving plate of a
segment turns by twice its joint angle). The tip is the last segment's d0,
with orientation theta_tip = 2 sum alpha_i.

Cables: the left one runs from A's a1 through the eyelet at the left end of
every plate to the last plate, the right one likewise through a2 and d2. The
eyelets are frictionless, so a cable has one tension and its length is the sum
of its pieces: L_left = sum rho1^(i)(alpha_i), L_right = sum rho2^(i)(alpha_i).

This module is the frozen model; the frames, the tip pose and the cable
lengths for given joint angles are :mod:`tenstack.kinematics.chain`, the
equilibria and their stability :mod:`tenstack.statics`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tenstack.model.segment import MAX_LENGTH, MIN_LENGTH, Segment, real_number
from tenstack.model.springs import Springs

FloatArray = NDArray[np.float64]

#: The most segments a stack may have (the paper's stapler has three): every
#: analysis of the stack works on all its joint angles at once, so the work
#: and memory grow with the count (as its square for the Hessians); beyond
#: this a stack is not a mechanism anyone builds.
MAX_SEGMENTS = 100
#: The largest magnitude of a load or a command on a stack (a tip force or
#: moment, a cable tension or length): far beyond any mechanism, and far
#: enough from the float limit that force x length and stiffness x length^2
#: stay finite for lengths up to MAX_LENGTH.
MAX_LOAD = 1e100


def check_segment_count(n: object, name: str = "segments") -> int:
    """``n`` as a segment count in [1, MAX_SEGMENTS], or ``ValueError`` naming ``name``."""
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 1 <= n <= MAX_SEGMENTS:
        raise ValueError(f"{name} must be a whole number in [1, {MAX_SEGMENTS}], got {n!r}")
    return int(n)


@dataclass(frozen=True)
class Stack:
    """A frozen stack model: segments base first, each with its springs.

    Build a regular stack with :meth:`regular`, or give the segments one by
    one. ``clearance`` c >= 0 is the distance bodies that are not joined keep
    (plate and link thickness; 0: bodies are lines, only passing through each
    other is excluded; see :mod:`tenstack.kinematics.bodies`), at most
    MAX_LENGTH. A stack has 1 to :data:`MAX_SEGMENTS` segments. Evaluation
    state (joint angles, tensions) is never stored here.
    """

    segments: tuple[Segment, ...]
    springs: tuple[Springs, ...]
    clearance: float = 0.0

    def __post_init__(self) -> None:
        c = real_number("clearance", self.clearance)
        if not 0 <= c <= MAX_LENGTH:
            raise ValueError(f"clearance must lie in [0, {MAX_LENGTH:g}], got "
                             f"{self.clearance!r}")
        object.__setattr__(self, "clearance", c)
        segs = tuple(self.segments)
        sprs = tuple(self.springs)
        if not segs:
            raise ValueError("a stack needs at least one segment")
        check_segment_count(len(segs), "the number of segments")
        for what, items, kind in (("segment", segs, Segment), ("springs", sprs, Springs)):
            for i, item in enumerate(items):
                if not isinstance(item, kind):
                    raise ValueError(f"{what} {i} must be a {kind.__name__}, got {item!r}")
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
                scale: float | None = None, clearance: float = 0.0) -> Stack:
        """n segments, segment i = ``segment`` scaled by s^i, s = l2/l1 by default.

        With s = l2/l1 each base plate is exactly the moving plate below it (the
        paper: "module C is smaller than module B which is smaller than module A
        if lambda is different from 1"). Every segment gets the same springs;
        a free-length *ratio* then gives each its own free length r x its own
        home length, as the paper prescribes. Every segment must stay within
        the range policy of :class:`Segment` (its largest length in [1e-50,
        1e50]): a scale and a count that leave it are refused before any
        segment is built.
        """
        n = check_segment_count(n)
        s = segment.taper if scale is None else real_number("scale", scale)
        if not (math.isfinite(s) and s > 0):
            raise ValueError(f"scale must be finite and > 0, got {scale!r}")
        # the last segment's size, in logarithms: s**(n-1) itself may overflow
        top = math.log10(segment.largest) + (n - 1) * math.log10(s)
        if not math.log10(MIN_LENGTH) <= top <= math.log10(MAX_LENGTH):
            raise ValueError(f"scale {s!r} over {n} segments makes the last one's largest "
                             f"length 1e{top:+.0f}, outside [{MIN_LENGTH:g}, {MAX_LENGTH:g}]")
        segs = tuple(segment.scaled(s**i) for i in range(n))
        return cls(segs, (springs if springs is not None else Springs(),) * n, clearance)

    @property
    def n(self) -> int:
        return len(self.segments)

    def free_lengths(self) -> FloatArray:
        """l0 of every segment's springs."""
        return np.array([sp.l0(seg) for seg, sp in zip(self.segments, self.springs, strict=True)])


def segment_names(n: int) -> Sequence[str]:
    """A, B, C, ... as in the paper's Fig. 1."""
    return [chr(ord("A") + i) if i < 26 else f"S{i}" for i in range(n)]
