"""The results of the design searches of :mod:`tenstack.design.optimize` (section 5).

Typed, frozen, with their JSON form (``to_dict``); angles in radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tenstack.design.space import DesignSpace
from tenstack.io.jsonio import json_ready

FloatArray = NDArray[np.float64]

#: The default tie-breaking rule: largest l1, then largest h2, then smallest h1,
#: then the first in grid order. Largest l1 is the widest segment that still
#: reaches the optimum -- the edge of the optimal band of Fig. 4.
DEFAULT_TIE_BREAK: tuple[tuple[str, str], ...] = (("l1", "max"), ("h2", "max"), ("h1", "min"))

#: Tolerance (rad) of the optimal set of alpha_sing: the batch kernel is exact to
#: 1e-9, and near the optimum alpha_sing = pi/2 - O(sqrt(distance)) (a double
#: root), so 1e-6 rad admits only designs within ~1e-12 of the optimal region.
DEFAULT_TOL = 1e-6


@dataclass(frozen=True)
class GridResult:
    """Outcome of :func:`grid_search`. Angles in radians.

    ``best`` is the representative optimum (design parameters and raw axis
    values) chosen by ``tie_break``; ``ranges`` maps every parameter and axis
    to (min, max) over the optimal set of ``optimal_count`` designs, whose
    values are in ``optimal`` (at most ``keep`` rows, grid order; see
    ``optimal_truncated``). For ``"pareto"``, ``optimal`` is the front,
    sorted by alpha_sing.
    """

    success: bool
    reason: str
    objective: str
    space: DesignSpace
    evaluated: int
    best_value: float = math.nan
    best: dict[str, float] = field(default_factory=dict)
    tolerance: float = DEFAULT_TOL
    optimal_count: int = 0
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)
    optimal: dict[str, FloatArray] = field(default_factory=dict)
    optimal_truncated: bool = False
    tie_break: tuple[tuple[str, str], ...] = DEFAULT_TIE_BREAK
    target: float | None = None
    clearance: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (the optimal set itself is left to CSV); ``clearance``
        appears for the ``usable_range`` objective only."""
        extra = {"clearance": self.clearance} if self.objective == "usable_range" else {}
        return {
            "success": self.success, "reason": self.reason, "objective": self.objective,
            "space": self.space.to_dict(), "evaluated": self.evaluated,
            "best_value": json_ready(self.best_value), "best": self.best,
            "tolerance": self.tolerance, "optimal_count": self.optimal_count,
            "ranges": {k: list(v) for k, v in self.ranges.items()},
            "optimal_truncated": self.optimal_truncated,
            "tie_break": [f"{d} {n}" for n, d in self.tie_break],
            "target": self.target, **extra,
        }


@dataclass(frozen=True)
class GlobalResult:
    """Outcome of :func:`global_search` (differential evolution)."""

    success: bool
    reason: str
    objective: str
    value: float
    best: dict[str, float]
    evaluations: int
    seed: int
    clearance: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        extra = {"clearance": self.clearance} if self.objective == "usable_range" else {}
        return {"success": self.success, "reason": self.reason, "objective": self.objective,
                "value": json_ready(self.value), "best": self.best,
                "evaluations": self.evaluations, "seed": self.seed, **extra}


__all__ = ["DEFAULT_TIE_BREAK", "DEFAULT_TOL", "GlobalResult", "GridResult"]
