"""The actuator tension a target bend needs, loading and unloading, with eyelet friction.

The target bend is a tip angle theta* (``bend="tip_angle"``, radians, theta =
2 sum alpha) or a radius of curvature R* (``bend="radius"``: the radius of the
least-squares circle through the plate centres, :func:`tenstack.statics.curvature`).
The left cable bends the stack towards theta > 0 (a counter-clockwise bend,
curvature +1/R), the right one towards theta < 0 (curvature -1/R); the driven
cable is given, the other is slack (tension 0). The bend measure is
``sign * theta`` or ``sign * curvature`` (sign +1 for the left cable, -1 for
the right), and the tensions are, per cable (left, right):

* ``frictionless``: the tension of the paper's model (one tension per cable);
* ``loading``: the tension that reaches the target when the cable is pulled in
  monotonically from rest (the equilibrium of :func:`tenstack.statics.equilibrium`
  with the eyelet friction, which is that loading path);
* ``unloading``: the tension that reaches the target on the way back after
  pulling to ``overshoot`` x the loading tension P: the end of the
  quasi-static path P -> T (:func:`tenstack.statics.trajectory`, stick at the
  reversal, then slip towards the actuator), friction holding the bend down
  to this tension.

Each is the root of (bend measure at T) - target by Brent's method to a
relative tension tolerance of 1e-12 (the bend then matches the target to
about 1e-12 x its slope; the path P -> T does not depend on its sub-steps, to
about 1e-12). A bend that jumps past the target (a snap-through on the way)
is a typed failure, not a root. ``loading - unloading`` is the friction band
an actuator must cross to move the stack back; with mu = 0 all three agree.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.optimize import brentq

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.curvature import curvature
from tenstack.statics.equilibria import equilibrium
from tenstack.statics.model import FloatArray, model
from tenstack.statics.trajectory import trajectory

Bend = Literal["tip_angle", "radius"]

#: The tension is doubled at most this many times looking for the target.
MAX_DOUBLINGS = 30
#: A root whose bend misses the target by more than this (relative) is a jump.
JUMP_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Actuation:
    """The tensions for the target bend (module docstring); ``*_tensions`` are (left, right).

    ``target`` is theta* [rad] or R* (the units of the design), ``bend`` says
    which; ``loading_error`` / ``unloading_error`` the bend measure reached at
    the returned tension minus the target's (1/R for a radius).
    """

    target: float
    bend: Bend
    cable: str
    frictionless: float
    loading: float
    unloading: float
    overshoot: float
    loading_error: float
    unloading_error: float
    success: bool
    reason: str

    def _pair(self, t: float) -> tuple[float, float]:
        return (t, 0.0) if self.cable == "left" else (0.0, t)

    @property
    def frictionless_tensions(self) -> tuple[float, float]:
        return self._pair(self.frictionless)

    @property
    def loading_tensions(self) -> tuple[float, float]:
        return self._pair(self.loading)

    @property
    def unloading_tensions(self) -> tuple[float, float]:
        return self._pair(self.unloading)

    def to_dict(self) -> dict[str, object]:
        return {**self.__dict__, "frictionless_tensions": list(self.frictionless_tensions),
                "loading_tensions": list(self.loading_tensions),
                "unloading_tensions": list(self.unloading_tensions)}


def bend_measure(stack: Stack, alphas: FloatArray, bend: Bend, sign: float) -> float:
    """``sign * theta`` or ``sign * curvature`` of the pose (module docstring)."""
    if bend == "tip_angle":
        return sign * 2.0 * float(np.sum(alphas))
    return sign * float(curvature(stack, alphas).curvature)


def _pair(cable: int, t: float) -> tuple[float, float]:
    return (t, 0.0) if cable == 0 else (0.0, t)


def loaded_bend(stack: Stack, cable: int, tension: float, cables: Cables | None,
                bend: Bend = "tip_angle") -> float:
    """The bend measure reached by loading ``cable`` to ``tension`` from rest (NaN: none)."""
    eq = equilibrium(stack, tensions=_pair(cable, tension), cables=cables)
    sign = 1.0 if cable == 0 else -1.0
    return bend_measure(stack, eq.alphas, bend, sign) if eq.success else math.nan


def unloaded_bend(stack: Stack, cable: int, peak: float, tension: float, cables: Cables,
                  bend: Bend = "tip_angle") -> float:
    """The bend measure at ``tension`` after loading to ``peak`` and paying back (NaN: none)."""
    tr = trajectory(stack, np.array([_pair(cable, peak), _pair(cable, tension)]),
                    cables=cables)
    sign = 1.0 if cable == 0 else -1.0
    return bend_measure(stack, tr.alphas[-1], bend, sign) if tr.success else math.nan


def _root(f: Callable[[float], float], lo: float, hi: float, goal: float) -> tuple[float, float]:
    """Brent's root of f(t) = goal on [lo, hi] and the miss f(root) - goal."""
    t = float(brentq(lambda x: f(x) - goal, lo, hi, xtol=1e-12 * hi, rtol=1e-12))
    return t, f(t) - goal


def loading_tension(stack: Stack, cable: int, target: float, cables: Cables | None,
                    bend: Bend = "tip_angle") -> float:
    """The tension that reaches the bend measure ``target`` loading from rest (NaN: none)."""
    return _loading(stack, cable, target, cables, bend)[0]


def _loading(stack: Stack, cable: int, goal: float, cables: Cables | None,
             bend: Bend) -> tuple[float, float]:
    m = model(stack)
    hi = float(m.stiffness * m.size) * 0.1
    lo = 0.0
    for _ in range(MAX_DOUBLINGS):
        b = loaded_bend(stack, cable, hi, cables, bend)
        if not math.isfinite(b):
            return math.nan, math.nan
        if b >= goal:
            break
        lo, hi = hi, 2.0 * hi
    else:
        return math.nan, math.nan
    return _root(lambda t: loaded_bend(stack, cable, t, cables, bend), lo, hi, goal)


def _jumped(miss: float, goal: float) -> bool:
    return not abs(miss) <= JUMP_TOLERANCE * abs(goal)


def actuation(stack: Stack, cables: Cables, target: float, cable: str = "left",
              overshoot: float = 1.5, bend: Bend = "tip_angle") -> Actuation:
    """The actuator tensions for the target bend (module docstring)."""
    if cable not in ("left", "right"):
        raise ValueError(f"cable must be 'left' or 'right', got {cable!r}")
    if bend not in ("tip_angle", "radius"):
        raise ValueError(f"bend must be 'tip_angle' or 'radius', got {bend!r}")
    if not (math.isfinite(target) and target != 0):
        raise ValueError(f"the target bend must be finite and nonzero, got {target!r}")
    if bend == "radius" and target < 0:
        raise ValueError(f"the target radius must be > 0 (the cable gives the side), "
                         f"got {target!r}")
    if bend == "tip_angle" and (target > 0) != (cable == "left"):
        raise ValueError("the left cable bends towards theta > 0, the right one towards "
                         f"theta < 0: target {target!r} with the {cable} cable")
    if not (math.isfinite(overshoot) and overshoot > 1):
        raise ValueError(f"overshoot must be > 1, got {overshoot!r}")
    j = 0 if cable == "left" else 1
    goal = abs(target) if bend == "tip_angle" else 1.0 / target
    nan = math.nan

    def result(free: float, load: float, unload: float, e_load: float, e_unload: float,
               reason: str = "ok") -> Actuation:
        return Actuation(target, bend, cable, free, load, unload, overshoot, e_load, e_unload,
                         reason == "ok", reason)

    free, e_free = _loading(stack, j, goal, None, bend)
    load, e_load = _loading(stack, j, goal, cables, bend)
    if not math.isfinite(load):
        return result(free, nan, nan, nan, nan, "no tension on the loading path reaches "
                      "the target")
    if _jumped(e_load, goal) or _jumped(e_free, goal):
        return result(free, load, nan, e_load, nan, "the bend jumps past the target on the "
                      "loading path (a snap-through)")
    peak = overshoot * load
    up = unloaded_bend(stack, j, peak, peak, cables, bend)
    if not (math.isfinite(up) and up >= goal):
        return result(free, load, nan, e_load, nan, "the loading path fails or the bend "
                      "does not exceed the target at the overshoot")

    def f(t: float) -> float:
        return unloaded_bend(stack, j, peak, t, cables, bend)

    if not f(0.0) < goal:
        return result(free, load, nan, e_load, nan, "friction holds the bend beyond the "
                      "target down to zero tension")
    try:
        unload, e_unload = _root(f, 0.0, peak, goal)
    except ValueError:  # NaN on the way: the unloading path fails
        return result(free, load, nan, e_load, nan, "the unloading path fails")
    if _jumped(e_unload, goal):
        return result(free, load, unload, e_load, e_unload, "the bend jumps past the target "
                      "on the unloading path (a snap-through)")
    return result(free, load, unload, e_load, e_unload)
