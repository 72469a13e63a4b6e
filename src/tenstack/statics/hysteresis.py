"""Hysteresis of a command cycle with eyelet friction: the loop, its width, the work.

One cable is driven through a closed cycle -- tension control: from 0 up to
``amplitude`` and back; length control: reeled in by ``amplitude`` from its
length at rest and paid out again -- the other cable slack (tension 0, or
paid out to twice its length at rest), and the quasi-static path
(:func:`tenstack.statics.trajectory` with the eyelet friction of ``cables``)
is the loop: tip angle and tip position against the command, the loading
branch above or below the unloading one.

Work (per cable j, base eyelet e = 0, the actuator's tension T_-1, l_e the
length of cable beyond eyelet e, l_0 = L_j the cable's length in the stack).
With the equilibrium of virtual work, dE = -sum_k T_k drho_k + F.dp + M dtheta,
and sum_k T_k drho_k = sum_k T_k (dl_k - dl_{k+1}), so

    -T_-1 dL + F.dp + M dtheta = dE + sum_e (T_{e-1} - T_e) (-dl_e):

the actuator's work plus the load's is the change of spring energy plus the
work dissipated at the eyelets, each term (T_{e-1} - T_e)(-dl_e) >= 0 (a
slipping eyelet passes cable towards its lower-tension side, a sticking one
passes none). Around a closed cycle dE = 0: the actuator's work equals the
dissipated work. Both sides are integrated here independently (trapezoids
over the steps) and ``balance`` is their difference (the quadrature's error,
O(step^2), plus what snap-throughs dissipate dynamically, which the
quasi-static integrals do not see: ``snaps`` says how many occurred).
That part is ``snap_release``, the balance of the steps that hold a
snap-through: at a jump the mechanism moves fast at a fixed command, and
what the fall dissipates (friction while it slides, and whatever damps it)
is the release of energy over the jump; the rest, ``balance -
snap_release``, is the quadrature's error alone and shrinks with the step.
A compliant cable (``Cables(stiffness=EA)``, c = 1/EA, piece k of unstretched
length m_k: rho_k = m_k (1 + c T_k)) has sum_k T_k drho_k = sum_k g(T_k) dm_k + dU
with g(T) = T + c T^2 / 2 and U = sum_k c m_k T_k^2 / 2 its strain energy, so
the same identity holds with g(T) for T, the unstretched lengths M_e beyond
the eyelets for l_e (M_0 the length the actuator pays out) and E + U for E.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.capstan import beyond
from tenstack.statics.control import Mode, control_mode
from tenstack.statics.model import FloatArray, StackModel, evaluate, load_vector, model
from tenstack.statics.results import Trajectory
from tenstack.statics.trajectory import trajectory


@dataclass(frozen=True)
class HysteresisLoop:
    """The loop of one command cycle (module docstring), S rows, loading then unloading.

    ``commands`` (S,) the driven cable's command (tension, or commanded length),
    ``loading`` (S,) True on the way out (row 0 and the turning point included);
    ``tip`` (S, 3) x, y, theta; ``actuator`` (S, 2) the actuators' tensions;
    ``lengths`` (S, 2) the cables' lengths. ``width_angle`` / ``width_position``:
    the largest difference of tip angle / tip position between the two branches
    at the same command; ``actuator_work`` the actuators' work on the stack over
    the cycle, ``load_work`` the tip load's, ``energy_change`` the spring
    energy's, ``dissipated`` (2, n) each eyelet's dissipated work (per cable,
    base first), ``balance`` = actuator_work + load_work - energy_change -
    sum(dissipated); ``snap_release`` the part of it on the steps with a
    snap-through (what the jumps released, module docstring).
    ``trajectory`` is the path itself (eyelet states per row).
    """

    mode: Mode
    cable: str
    commands: FloatArray
    loading: NDArray[np.bool_]
    tip: FloatArray
    actuator: FloatArray
    lengths: FloatArray
    width_angle: float
    width_position: float
    actuator_work: float
    load_work: float
    energy_change: float
    dissipated: FloatArray
    balance: float
    snap_release: float
    snaps: int
    success: bool
    reason: str
    trajectory: Trajectory

    @property
    def total_dissipated(self) -> float:
        return float(self.dissipated.sum())

    def to_dict(self) -> dict[str, object]:
        """The JSON summary (the rows go to :meth:`csv_rows`)."""
        return {"mode": self.mode, "cable": self.cable, "steps": len(self.commands),
                "success": self.success, "reason": self.reason,
                "width_angle": self.width_angle, "width_position": self.width_position,
                "actuator_work": self.actuator_work, "load_work": self.load_work,
                "energy_change": self.energy_change, "dissipated": self.total_dissipated,
                "dissipated_per_eyelet": {"left": [float(v) for v in self.dissipated[0]],
                                          "right": [float(v) for v in self.dissipated[1]]},
                "balance": self.balance, "snap_release": self.snap_release,
                "snap_throughs": self.snaps}

    def csv_rows(self) -> tuple[list[str], list[list[object]]]:
        """Header and rows of the loop's CSV: one row per command."""
        header = ["step", "branch", "command", "x", "y", "theta", "actuator_left",
                  "actuator_right", "length_left", "length_right"]
        rows: list[list[object]] = [
            [i, "loading" if self.loading[i] else "unloading", float(self.commands[i]),
             *map(float, self.tip[i]), *map(float, self.actuator[i]),
             *map(float, self.lengths[i])] for i in range(len(self.commands))]
        return header, rows


def cycle_commands(stack: Stack, mode: Mode, cable: str, amplitude: float,
                   steps: int) -> FloatArray:
    """The (2 steps - 1, 2) commands of the cycle: ``steps`` out, then back the same way."""
    if cable not in ("left", "right"):
        raise ValueError(f"cable must be 'left' or 'right', got {cable!r}")
    if steps < 2:
        raise ValueError(f"steps must be >= 2, got {steps}")
    if not (np.isfinite(amplitude) and amplitude > 0):
        raise ValueError(f"amplitude must be finite and > 0, got {amplitude!r}")
    j = 0 if cable == "left" else 1
    s = np.linspace(0.0, 1.0, steps)
    if control_mode(mode).name == "tension":
        out = np.zeros((steps, 2))
        out[:, j] = amplitude * s
    else:
        m = model(stack)
        rest = evaluate(m, np.zeros(m.n), np.zeros(2), np.zeros(3)).lengths
        if amplitude >= rest[j]:
            raise ValueError(f"amplitude {amplitude!r} must be below the cable's length at "
                             f"rest ({rest[j]:.6g})")
        # the other cable paid out to twice its length at rest: slack all the way
        out = np.tile(2.0 * rest, (steps, 1))
        out[:, j] = rest[j] - amplitude * s
    return np.concatenate([out, out[-2::-1]])


def _compliant(m: StackModel, ea: float, tr: Trajectory, pieces: FloatArray,
               ell: FloatArray) -> tuple[FloatArray, FloatArray]:
    """A compliant cable's side of the work (module docstring): ``ell`` (S, 2, n) made
    the unstretched lengths beyond the eyelets (in place); returns E + U, the strain
    energy added, and the unstretched lengths paid out (S, 2)."""
    strain = np.zeros(len(tr.energy))
    for i in np.flatnonzero(tr.ok):
        rho = evaluate(m, tr.alphas[i], np.zeros(2), np.zeros(3)).rho
        unstretched = rho / (1.0 + pieces[i] / ea)
        ell[i] = beyond(unstretched)
        strain[i] = float(np.sum(0.5 * unstretched * pieces[i] ** 2 / ea))
    return tr.energy + strain, np.where(tr.ok[:, None], ell[:, :, 0], np.nan)


def hysteresis(stack: Stack, cables: Cables, mode: Mode = "tension", cable: str = "left",
               amplitude: float = 1.0, steps: int = 101, tip_force: ArrayLike = (0.0, 0.0),
               tip_moment: float = 0.0) -> HysteresisLoop:
    """The hysteresis loop of one command cycle of ``cable`` (module docstring)."""
    cmds = cycle_commands(stack, mode, cable, amplitude, steps)
    tr = trajectory(stack, cmds, mode, tip_force, tip_moment, cables=cables)
    j = 0 if cable == "left" else 1
    S = len(cmds)
    m = model(stack)
    load = load_vector(tip_force, tip_moment)
    actuator = np.zeros((S, 2))
    pieces = np.zeros((S, 2, m.n))
    ell = np.zeros((S, 2, m.n))
    for i in range(S):
        rep = tr.friction[i] if tr.friction else None
        if rep is not None:
            actuator[i], pieces[i] = rep.actuator, rep.pieces
        else:  # frictionless (or no equilibrium): one tension per cable
            actuator[i] = tr.tensions[i]
            pieces[i] = np.repeat(np.asarray(tr.tensions[i])[:, None], m.n, axis=1)
        if tr.ok[i]:
            ell[i] = beyond(evaluate(m, tr.alphas[i], np.zeros(2), load).rho)
    energy, lengths = tr.energy, tr.lengths
    if cables.stiffness is not None:
        energy, lengths = _compliant(m, cables.stiffness, tr, pieces, ell)
        actuator = actuator + 0.5 * actuator**2 / cables.stiffness   # g(T), in place of T
        pieces = pieces + 0.5 * pieces**2 / cables.stiffness
    upper = np.concatenate([actuator[:, :, None], pieces[:, :, :-1]], axis=2)
    drop = upper - pieces                       # T_{e-1} - T_e, (S, 2, n)
    per_eyelet = 0.5 * (drop[1:] + drop[:-1]) * -(ell[1:] - ell[:-1])  # (S - 1, 2, n)
    dissipated = np.sum(per_eyelet, axis=0)
    dL = np.diff(lengths, axis=0)
    step_work = np.sum(-0.5 * (actuator[1:] + actuator[:-1]) * dL, axis=1)
    work = float(np.sum(step_work))
    dp = np.diff(tr.tips, axis=0)
    step_load = dp[:, :2] @ load[:2] + load[2] * dp[:, 2]
    load_work = float(np.sum(step_load))
    de = float(energy[-1] - energy[0])
    # each step's balance; a step with a snap-through (snap.step i: from row i - 1 to i)
    # also holds what the jump released
    step_balance = step_work + step_load - np.diff(energy) - per_eyelet.sum(axis=(1, 2))
    jumps = sorted({s.step for s in tr.snaps})
    released = float(np.sum(step_balance[[i - 1 for i in jumps]])) if jumps else 0.0
    half = steps - 1
    up, down = tr.tips[:half + 1], tr.tips[half:][::-1]
    width_angle = float(np.nanmax(np.abs(up[:, 2] - down[:, 2])))
    width_position = float(np.nanmax(np.hypot(up[:, 0] - down[:, 0], up[:, 1] - down[:, 1])))
    loading = np.arange(S) <= half
    return HysteresisLoop(control_mode(mode).name, cable, cmds[:, j].copy(), loading,
                          tr.tips.copy(), actuator, tr.lengths.copy(), width_angle,
                          width_position, work, load_work, de, dissipated,
                          work + load_work - de - float(dissipated.sum()), released,
                          len(tr.snaps), tr.success, tr.reason, tr)
