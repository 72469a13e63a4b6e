"""What the statics report: equilibria, trajectories, workspaces and the events on the way.

Frozen results; ``to_dict`` gives the JSON the CLI writes (its keys are the
contract). ``mode`` is the control mode's name, "tension" or "length".
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.io.jsonio import json_ready
from tenstack.statics.contacts import Constraint, Contact
from tenstack.statics.control import Mode
from tenstack.statics.eyelets import EyeletReport
from tenstack.statics.failures import Failure
from tenstack.statics.model import FloatArray


@dataclass(frozen=True)
class SnapThrough:
    """The tracked equilibrium lost stability (or ceased to exist) and jumped.

    ``s`` is the fraction of the command step where it happened (for a
    trajectory, ``step`` + ``s`` locates it between samples ``step - 1`` and
    ``step``); ``command`` is the command there.
    """

    step: int
    s: float
    command: tuple[float, ...]
    alphas_before: tuple[float, ...]
    alphas_after: tuple[float, ...]
    tip_before: tuple[float, float, float]
    tip_after: tuple[float, float, float]
    #: "snap-through" (a jump) or "bifurcation" (stability passes continuously
    #: to a branch that starts there, jump < SNAP_JUMP rad, see
    #: :mod:`tenstack.statics.continuation`)
    kind: str = "snap-through"

    def to_dict(self) -> dict[str, Any]:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class ContactEvent:
    """Two bodies came into contact (``kind`` "onset") or separated ("release").

    ``step`` and ``s`` locate it like a snap-through's (to the continuation's
    s tolerance, 1e-9); ``bodies``, ``point`` and ``feature`` as in
    :class:`~tenstack.statics.contacts.Contact`. ``alphas``: the pose at the
    event. Along a branch it is the one on the side without the contact (the
    last before an onset, the first after a release), where the contact's gap
    (or the distance to the stop) is zero to that tolerance; at a snap-through,
    where the contact is made or lost in the jump, the pose in contact (where
    the jump lands, or where it starts).
    """

    step: int
    s: float
    kind: Literal["onset", "release"]
    bodies: tuple[str, str]
    point: tuple[float, float]
    feature: str
    alphas: tuple[float, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class SingularCrossing:
    """Segment ``segment`` crossed its singular angle alpha_sing (section 3)."""

    step: int
    s: float
    segment: int
    name: str
    alpha_sing: float
    direction: Literal["out", "in"]

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class Equilibrium:
    """One equilibrium of the stack.

    ``tensions``: cable tensions (the input for tension control, the KKT
    multipliers for length control); ``lengths``: the cable lengths L(alpha);
    ``commanded``: the commanded lengths (length control) or None; ``slack``:
    which cables carry no tension. ``energy`` is the spring energy E (eq. 11
    summed over segments), ``potential`` the total potential Pi including the
    cable and load terms. ``residual`` is max |grad Pi| (KKT stationarity),
    ``min_eigenvalue`` that of the (reduced) Hessian. ``snaps`` lists the
    snap-throughs met on the continuation path from rest.
    """

    alphas: FloatArray
    tensions: FloatArray
    lengths: FloatArray
    tip: FloatArray
    energy: float
    potential: float
    stable: bool
    success: bool
    reason: str
    mode: Mode
    tip_force: tuple[float, float]
    tip_moment: float
    commanded: FloatArray | None = None
    residual: float = float("nan")
    min_eigenvalue: float = float("nan")
    active: tuple[int, ...] = ()
    snaps: tuple[SnapThrough, ...] = ()
    crossings: tuple[SingularCrossing, ...] = ()
    beyond_singularity: tuple[bool, ...] = ()
    #: the kind of failure behind ``reason`` when ``success`` is False (None: no failure)
    failure: Failure | None = None
    #: whether the pose can be taken (no stop crossed, no bodies through each other)
    feasible: bool = False
    #: the active contacts, with their forces (:mod:`tenstack.statics.contacts`)
    contacts: tuple[Contact, ...] = ()
    #: smallest distance between bodies that may not touch, minus c (< 0: through)
    min_clearance: float = float("nan")
    #: per loop (left, right), per segment: the spring is shorter than its free length
    short_springs: tuple[tuple[bool, ...], tuple[bool, ...]] = ((), ())
    #: the active contact constraints and their multipliers (torques of stops,
    #: forces of touches), what :func:`~tenstack.statics.kkt_residual` checks
    constraints: tuple[Constraint, ...] = ()
    multipliers: tuple[float, ...] = ()
    #: eyelet friction: piece tensions, wrap angles and eyelet states (None: frictionless)
    friction: EyeletReport | None = None

    @property
    def slack(self) -> tuple[bool, bool]:
        return (bool(self.tensions[0] <= 0), bool(self.tensions[1] <= 0))

    @property
    def in_contact(self) -> bool:
        return bool(self.contacts)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the CLI contract keys plus the rest."""
        out: dict[str, Any] = {
            "alphas": _list(self.alphas),
            "tensions": _list(self.tensions),
            "lengths": _list(self.lengths),
            "tip": _list(self.tip),
            "energy": json_ready(self.energy),
            "stable": bool(self.stable),
            "potential": json_ready(self.potential),
            "success": bool(self.success),
            "reason": self.reason,
            "mode": self.mode,
            "tip_force": list(self.tip_force),
            "tip_moment": self.tip_moment,
            "residual": json_ready(self.residual),
            "min_eigenvalue": json_ready(self.min_eigenvalue),
            "slack": list(self.slack),
            "beyond_singularity": list(self.beyond_singularity),
            "snap_throughs": [s.to_dict() for s in self.snaps],
            "feasible": bool(self.feasible),
            "contacts": [c.to_dict() for c in self.contacts],
            "min_clearance": json_ready(self.min_clearance),
            "short_springs": {"left": list(self.short_springs[0]),
                              "right": list(self.short_springs[1])},
        }
        if self.commanded is not None:
            out["commanded_lengths"] = _list(self.commanded)
        if self.friction is not None:
            out |= self.friction.to_dict()
        return out


def _list(v: ArrayLike) -> list[float | None]:
    """JSON has no NaN: a missing value is null."""
    return [json_ready(float(x)) for x in np.asarray(v, dtype=float).reshape(-1)]


@dataclass(frozen=True)
class Trajectory:
    """The path of equilibria along a command path (one row per command).

    ``commands`` (S, 2) tensions or commanded lengths; ``alphas`` (S, n);
    ``tips`` (S, 3); ``tensions``, ``lengths`` (S, 2); ``energy`` (S,);
    ``stable``/``ok`` (S,) flags; ``radius`` (S,) of the best-fit circle.
    ``snaps``: where the tracked equilibrium lost stability and jumped (step
    i means between commands i-1 and i, ``s`` the fraction); ``crossings``:
    where a segment's |alpha| crossed its alpha_sing. ``feasible``,
    ``min_clearance`` (S,) and ``contacts`` (per step) as in
    :class:`Equilibrium`; ``events``: contact onsets and releases;
    ``short_springs`` (S, 2, n).
    """

    mode: Mode
    commands: FloatArray
    alphas: FloatArray
    tips: FloatArray
    tensions: FloatArray
    lengths: FloatArray
    energy: FloatArray
    stable: NDArray[np.bool_]
    ok: NDArray[np.bool_]
    radius: FloatArray
    snaps: tuple[SnapThrough, ...]
    crossings: tuple[SingularCrossing, ...]
    tip_force: tuple[float, float]
    tip_moment: float
    success: bool
    reason: str
    #: the first failure on the path (None: every command reached)
    failure: Failure | None = None
    feasible: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, bool))
    min_clearance: FloatArray = field(default_factory=lambda: np.zeros(0))
    contacts: tuple[tuple[Contact, ...], ...] = ()
    events: tuple[ContactEvent, ...] = ()
    short_springs: NDArray[np.bool_] = field(default_factory=lambda: np.zeros((0, 2, 0), bool))
    #: per step, the active contact constraints and their multipliers (to continue from)
    constraints: tuple[tuple[Constraint, ...], ...] = ()
    multipliers: tuple[tuple[float, ...], ...] = ()
    #: per step, eyelet friction's report (piece tensions, wrap angles, eyelet
    #: states; None where no equilibrium); empty when frictionless
    friction: tuple[EyeletReport | None, ...] = ()

    @property
    def in_contact(self) -> NDArray[np.bool_]:
        return np.array([bool(c) for c in self.contacts], bool)


@dataclass(frozen=True)
class Workspace:
    """Tip poses at the tracked stable equilibria over a command grid.

    ``grid`` = (values of command 1, values of command 2); arrays are indexed
    [i, j] for (command1[i], command2[j]). Path: command 1 is ramped from rest
    with command 2 at its slack end, then every row i drives command 2 from its
    slack end (the lowest tension, the longest cable: a path from rest to every
    grid point as the mechanism would be driven, :mod:`tenstack.statics.workspace`);
    a row stops at its first failure. ``ok`` marks grid points with an equilibrium,
    ``stable`` those with a stable one (the tracked equilibrium is stable
    unless the grid point is itself a loss of stability) at a feasible pose;
    ``feasible``, ``in_contact`` and ``min_clearance`` per grid point.
    """

    mode: Mode
    grid: tuple[FloatArray, FloatArray]
    alphas: FloatArray
    tips: FloatArray
    tensions: FloatArray
    lengths: FloatArray
    energy: FloatArray
    stable: NDArray[np.bool_]
    ok: NDArray[np.bool_]
    radius: FloatArray
    snaps: int
    tip_force: tuple[float, float]
    tip_moment: float
    feasible: NDArray[np.bool_] = field(default_factory=lambda: np.zeros((0, 0), bool))
    in_contact: NDArray[np.bool_] = field(default_factory=lambda: np.zeros((0, 0), bool))
    min_clearance: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))

    @classmethod
    def unfilled(cls, mode: Mode, grid: tuple[FloatArray, FloatArray], n: int,
                 load: FloatArray) -> Workspace:
        """Nothing found yet over ``grid`` (NaN, False) for a stack of n segments under
        ``load`` = (Fx, Fy, M): a workspace builder fills the arrays in place and
        finishes with :meth:`filled`."""
        shape = (len(grid[0]), len(grid[1]))

        def nan(*tail: int) -> FloatArray:
            return np.full((*shape, *tail), np.nan)

        def no() -> NDArray[np.bool_]:
            return np.zeros(shape, bool)

        return cls(mode, grid, nan(n), nan(3), nan(2), nan(2), nan(), no(), no(), nan(), 0,
                   (float(load[0]), float(load[1])), float(load[2]), no(), no(), nan())

    def filled(self, snaps: int) -> Workspace:
        """The finished workspace: ``stable`` only where an equilibrium was found at a
        feasible pose, the snap-throughs counted."""
        return replace(self, stable=self.stable & self.ok & self.feasible, snaps=snaps)
