"""The springs of a segment (paper, section 4): stiffnesses and free length.

Two springs of stiffness k1, k2 act along a1d1 and a2d2 with free length l0, by
default 40 % of the home length (the paper's choice).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tenstack.model.segment import MAX_LENGTH, Segment, real_number

#: The paper's free-length ratio: l0 = 40 % of the home length.
PAPER_FREE_LENGTH_RATIO = 0.4

#: Names of the spring parameters, as :class:`Springs`, a design file's
#: ``[springs]`` table and the command line's options spell them.
SPRING_PARAMETERS = ("k1", "k2", "free_length_ratio", "free_length")

#: The spring laws: ``linear`` is eq. (11) as the paper writes it (the spring
#: pushes when shorter than its free length); ``tension-only`` is an extension
#: spring on a cord, slack (no force, no energy) below its free length.
SPRING_LAWS = ("linear", "tension-only")

#: The largest stiffness accepted: the energy k (rho - l0)^2 / 2 of eq. (11)
#: and its second derivatives stay far from overflow with lengths up to
#: :data:`tenstack.model.segment.MAX_LENGTH`.
MAX_STIFFNESS = 1e100


@dataclass(frozen=True)
class Springs:
    """Spring stiffnesses and free length, validated when made.

    Give ``free_length`` (l0 directly) or ``free_length_ratio`` r, with
    l0 = r * home length; r defaults to the paper's 0.4 and must lie in [0, 1]
    (a tension spring no longer than the cable at home). ``law`` is one of
    :data:`SPRING_LAWS` (default: the paper's ``linear``). Stiffnesses lie in
    [0, :data:`MAX_STIFFNESS`], a free length in [0, MAX_LENGTH]; every value
    is a real number (not text, not a bool).
    """

    k1: float = 1.0
    k2: float = 1.0
    free_length_ratio: float | None = PAPER_FREE_LENGTH_RATIO
    free_length: float | None = None
    law: str = "linear"

    def __post_init__(self) -> None:
        if not isinstance(self.law, str) or self.law not in SPRING_LAWS:
            raise ValueError(f"spring law must be {' or '.join(SPRING_LAWS)}, got {self.law!r}")
        for name in SPRING_PARAMETERS[:2]:
            v = _number(name, getattr(self, name))
            if not 0 <= v <= MAX_STIFFNESS:
                raise ValueError(f"{name} must lie in [0, {MAX_STIFFNESS:g}], got {v!r}")
            object.__setattr__(self, name, v)
        if self.free_length is not None:
            v = _number("free_length", self.free_length)
            if not 0 <= v <= MAX_LENGTH:
                raise ValueError(f"free_length must lie in [0, {MAX_LENGTH:g}], got {v!r}")
            object.__setattr__(self, "free_length", v)
            object.__setattr__(self, "free_length_ratio", None)
        elif self.free_length_ratio is not None:
            r = _number("free_length_ratio", self.free_length_ratio)
            if not 0 <= r <= 1:
                raise ValueError(f"free_length_ratio must lie in [0, 1], got {r!r}")
            object.__setattr__(self, "free_length_ratio", r)
        else:
            raise ValueError("give free_length or free_length_ratio")

    def replaced(self, k1: float | None = None, k2: float | None = None,
                 free_length_ratio: float | None = None,
                 free_length: float | None = None, law: str | None = None) -> Springs:
        """These springs with the values given replaced (None keeps a value).

        A free length given replaces the ratio, a ratio given replaces the
        free length; giving both is a ``ValueError``.
        """
        if free_length is not None and free_length_ratio is not None:
            raise ValueError("give free_length or free_length_ratio, not both")
        k1 = self.k1 if k1 is None else k1
        k2 = self.k2 if k2 is None else k2
        law = self.law if law is None else law
        if free_length is not None:
            return Springs(k1, k2, free_length=free_length, law=law)
        if free_length_ratio is not None:
            return Springs(k1, k2, free_length_ratio=free_length_ratio, law=law)
        return Springs(k1, k2, self.free_length_ratio, self.free_length, law)

    def l0(self, segment: Segment) -> float:
        """The free length for this segment."""
        if self.free_length is not None:
            return self.free_length
        assert self.free_length_ratio is not None
        return self.free_length_ratio * segment.home_length


def _number(name: str, value: object) -> float:
    v = real_number(name, value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v
