"""The actuator tension a target bend needs, loading and unloading, with eyelet friction.

For a target tip angle theta* (radians, theta = 2 sum alpha; the left cable
bends towards theta > 0, the right one towards theta < 0) and one driven
cable (the other slack):

* ``frictionless``: the tension of the paper's model (one tension per cable);
* ``loading``: the tension that reaches theta* when the cable is pulled in
  monotonically from rest (the equilibrium of :func:`tenstack.statics.equilibrium`
  with the eyelet friction), found by Brent's method on theta(T) - theta*;
* ``unloading``: the tension at which theta* is passed on the way back after
  pulling to ``overshoot`` x the loading tension (the unloading branch of the
  hysteresis loop, :mod:`tenstack.statics.hysteresis`, interpolated linearly
  between its ``steps``): friction holds the bend down to this tension.

``loading - unloading`` is the friction band an actuator must cross to move
the stack back; with mu = 0 all three agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.equilibria import equilibrium
from tenstack.statics.hysteresis import hysteresis
from tenstack.statics.model import model

#: The tension is doubled at most this many times looking for the target.
MAX_DOUBLINGS = 30


@dataclass(frozen=True)
class Actuation:
    """The tensions of the driven ``cable`` for the target tip angle (module docstring)."""

    target: float
    cable: str
    frictionless: float
    loading: float
    unloading: float
    overshoot: float
    success: bool
    reason: str

    def to_dict(self) -> dict[str, object]:
        return dict(self.__dict__)


def _tip_angle(stack: Stack, cable: int, tension: float, cables: Cables | None) -> float:
    t = (tension, 0.0) if cable == 0 else (0.0, tension)
    eq = equilibrium(stack, tensions=t, cables=cables)
    return float(eq.tip[2]) if eq.success else math.nan


def loading_tension(stack: Stack, cable: int, target: float, cables: Cables | None) -> float:
    """The tension that reaches ``target`` when loading from rest (NaN: none reaches it)."""
    sign = 1.0 if cable == 0 else -1.0
    m = model(stack)
    hi = float(m.stiffness * m.size) * 0.1
    lo = 0.0
    for _ in range(MAX_DOUBLINGS):
        th = _tip_angle(stack, cable, hi, cables)
        if not math.isfinite(th):
            return math.nan
        if sign * th >= abs(target):
            break
        lo, hi = hi, 2.0 * hi
    else:
        return math.nan
    return float(brentq(lambda t: sign * _tip_angle(stack, cable, t, cables) - abs(target),
                        lo, hi, xtol=1e-12 * hi, rtol=1e-12))


def actuation(stack: Stack, cables: Cables, target: float, cable: str = "left",
              overshoot: float = 1.5, steps: int = 201) -> Actuation:
    """The actuator tensions for the target tip angle (module docstring)."""
    if cable not in ("left", "right"):
        raise ValueError(f"cable must be 'left' or 'right', got {cable!r}")
    if not (math.isfinite(target) and target != 0):
        raise ValueError(f"the target tip angle must be finite and nonzero, got {target!r}")
    if (target > 0) != (cable == "left"):
        raise ValueError("the left cable bends towards theta > 0, the right one towards "
                         f"theta < 0: target {target!r} with the {cable} cable")
    if not (math.isfinite(overshoot) and overshoot > 1):
        raise ValueError(f"overshoot must be > 1, got {overshoot!r}")
    j = 0 if cable == "left" else 1
    free = loading_tension(stack, j, target, None)
    load = loading_tension(stack, j, target, cables)
    if not math.isfinite(load):
        return Actuation(target, cable, free, math.nan, math.nan, overshoot, False,
                         "no tension on the loading path reaches the target")
    loop = hysteresis(stack, cables, "tension", cable, overshoot * load, steps)
    down = ~loop.loading
    th = abs(loop.tip[down, 2])
    cmd = loop.commands[down]
    cross = np.nonzero((th[:-1] >= abs(target)) & (th[1:] < abs(target)))[0]
    if not loop.success or not len(cross):
        return Actuation(target, cable, free, load, math.nan, overshoot, False,
                         f"the unloading branch does not pass the target ({loop.reason})")
    k = int(cross[0])
    w = (th[k] - abs(target)) / (th[k] - th[k + 1])
    unload = float(cmd[k] + w * (cmd[k + 1] - cmd[k]))
    return Actuation(target, cable, free, load, unload, overshoot, True, "ok")
