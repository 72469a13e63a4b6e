"""Quasi-static continuation: the stable equilibrium followed along a command path.

Along a straight path u(s) = u0 + s (u1 - u0), s in [0, 1]: a tangent
predictor (implicit function theorem; a slack cable the step would stretch
turns taut on the way), a warm-started Newton corrector and step halving.
Where the tracked equilibrium stops existing or loses stability the step is
bisected to locate the point (a *snap-through*), and the mechanism is moved to
the local minimum it falls into (descent from the last stable pose); where it
runs into a certified stall (:mod:`~tenstack.statics.stall`) the path ends
there. Contact onsets and releases are located by the same halving. The path
starts at the rest pose (:func:`rest_pose`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from tenstack.model.stack import segment_names
from tenstack.statics.command import Command
from tenstack.statics.contact_newton import feasible_here
from tenstack.statics.contacts import contact_reports
from tenstack.statics.control import TENSION, ControlMode
from tenstack.statics.failures import Failure, Reason
from tenstack.statics.model import FloatArray, StackModel, evaluate, in_range
from tenstack.statics.results import ContactEvent, SingularCrossing, SnapThrough
from tenstack.statics.solvers import Solved, State, newton_tension
from tenstack.statics.stability import is_stable
from tenstack.statics.stall import Stall, locate_stall, refit_multipliers, stall_predictor

#: Largest predicted joint move of one step [rad]: the step in s is cut to it.
MAX_PREDICTOR_MOVE = 0.15
#: Largest Newton correction from the prediction [rad]; a larger one means the
#: corrector jumped to another branch, so the step is halved instead.
MAX_CORRECTION = 0.05
#: Bisection resolution in s: a loss of stability is located to this.
S_TOL = 1e-9
#: Newton iterations of the corrector (a warm start converges in a few).
CORRECTOR_MAXIT = 12
#: Steps in s at or below which a corrector that did not converge is retried by descent.
FALLBACK_STEP = 1e-2
#: Descent retries of one follow.
MAX_FALLBACKS = 3
#: Past a loss of stability the path resumes this many S_TOL beyond it.
STEP_PAST = 4
#: The kick [rad] off a fold along the tangent (which turns into the soft mode there).
FOLD_KICK = 1e-3
#: A jump [rad] below this lands where the tracking failed: no other branch.
MIN_JUMP = 1e-6
#: Jumps of one follow beyond which the path chatters between branches.
MAX_JUMPS = 20
#: A jump [rad] above this is a snap-through, below it a bifurcation.
SNAP_JUMP = 1e-3
#: The first step in s after a jump.
RESTART_STEP = 1e-3
#: The unloaded equilibrium found from home is home itself within this [rad].
HOME_NEAR = 0.5
#: Predictor-corrector rounds one follow may take. A straight command path
#: takes tens (hundreds with snaps and contact events); a branch whose steps
#: stay stuck far below 1 without a fold or an event to locate (a friction
#: state that holds only for tiny steps) would creep on for millions: it ends
#: here with a typed failure instead, its work bounded.
MAX_ROUNDS = 5000

_LEFT_RANGE = Failure(Reason.LEFT_RANGE, "left the joint range |alpha| < pi")


@dataclass(frozen=True)
class FollowResult:
    """Where a follow ended.

    ``state`` is the equilibrium at u1 (``s_stop`` None) or the last stable one,
    at ``s_stop``: a loss of stability (``failure`` None, a follow asked to stop
    there) or a ``failure`` (a cable piece reaching zero length, no equilibrium).
    """

    state: State
    s_stop: float | None
    failure: Failure | None = None


@dataclass(frozen=True)
class _Path:
    """The straight command path u(s) = u0 + s du, du = u1 - u0."""

    u0: Command
    u1: Command
    du: Command

    def at(self, s: float) -> Command:
        return self.u0 + s * self.du


@dataclass
class _Walk:
    """The continuation so far: ``st`` at ``s`` with tangent ``tan``, next trial step ``h``;
    descent ``fallbacks`` spent (the last at s = ``tried``) and ``jumps`` made; the
    ``stall`` the branch runs into, if one was found (looked for at s = ``probed``)."""

    st: State
    s: float
    tan: FloatArray
    h: float = 1.0
    tried: float = -1.0
    fallbacks: int = 0
    jumps: int = 0
    stall: Stall | None = None
    probed: float = -1.0


@dataclass
class Tracker:
    """Follows the stable equilibrium along straight command paths, collecting events.

    ``snaps``, ``crossings`` and contact ``events`` accumulate over every
    :meth:`follow` of this tracker. A step that changes the set of active
    contacts is halved until it is shorter than ``s_tol``: contact onset and
    release are located like a loss of stability, and the branch stops at a
    contact instead of passing through it. Where a rejected step ran into a
    certified stall (:mod:`~tenstack.statics.stall`: the commanded lengths leave
    the reach of every nearby pose), the last steps aim at it and the path ends
    there, the lengths unreachable, without a descent.
    """

    m: StackModel
    mode: ControlMode
    max_da: float = MAX_PREDICTOR_MOVE
    max_corr: float = MAX_CORRECTION
    s_tol: float = S_TOL
    max_rounds: int | None = None  # None: MAX_ROUNDS
    snaps: list[SnapThrough] = field(default_factory=list)
    crossings: list[SingularCrossing] = field(default_factory=list)
    events: list[ContactEvent] = field(default_factory=list)

    def follow(self, st: State, u0: Command, u1: Command, step: int = 0,
               stop_at_snap: bool = False) -> FollowResult:
        """From ``st`` (the equilibrium at u0) to u1; or to the first loss of
        stability if ``stop_at_snap``. Snap-throughs are located and jumped."""
        path = _Path(u0, u1, u1 - u0)
        w = _Walk(st, 0.0, self._tangent(st, path, 0.0))
        rounds, bound = 0, MAX_ROUNDS if self.max_rounds is None else self.max_rounds
        while w.s < 1.0:
            rounds += 1
            if rounds > bound:
                return FollowResult(w.st, w.s, Failure(
                    Reason.NOT_CONVERGED,
                    f"the continuation took {bound} steps and reached only s = "
                    f"{w.s:.9g} of the command step (last step {w.h:.3g}): the tracked "
                    "equilibrium holds only for tiny steps here"))
            if w.stall is not None and w.stall.s - w.s <= self.s_tol:
                return self._stalled(w)
            pred, u = self._predict(w, path)
            warm = w.st if w.stall is None else refit_multipliers(self.m, w.st, pred, u.load)
            new = self.mode.solve(self.m, warm, pred, u, maxit=CORRECTOR_MAXIT)
            if isinstance(new, State) and not in_range(new.a):
                new = _LEFT_RANGE
            if isinstance(new, State) and self._on_branch(w, pred, new):
                if new.touching != w.st.touching and w.h > self.s_tol:
                    w.h *= 0.5  # locate the contact onset or release
                    continue
                self._advance(w, new, path, step)
                w.h *= 2.0
                continue
            if self._stall_ahead(w, path):
                assert w.stall is not None
                if w.h > w.stall.s - w.s - 0.5 * self.s_tol:
                    continue  # the step ran into the stall: the next one aims just short of it
            elif isinstance(new, Failure) and self._fall_back(w, pred, u, new, path, step):
                continue
            w.h *= 0.5
            if w.h > self.s_tol:
                continue
            end = self._branch_end(w, path, new, step, stop_at_snap)
            if end is not None:
                return end
        return FollowResult(w.st, None)

    def along(self, st: State, waypoints: Sequence[Command]) -> FollowResult:
        """Follow the polyline through ``waypoints`` (the first is ``st``'s command)."""
        res = FollowResult(st, None)
        for u0, u1 in itertools.pairwise(waypoints):
            res = self.follow(res.state, u0, u1)
            if res.failure is not None:
                break
        return res

    def _tangent(self, st: State, path: _Path, s: float) -> FloatArray:
        return self.mode.tangent(self.m, st, path.du, path.at(s))

    def _predict(self, w: _Walk, path: _Path) -> tuple[FloatArray, Command]:
        """The predicted pose and the command of the next step (the step cut to max_da).

        Towards a stall the branch goes like a square root of s* - s, which the
        tangent (growing without bound) cannot follow: the prediction is that
        square root, its move at most the distance to the stall's pose (< max_da).
        """
        w.h = min(w.h, 1.0 - w.s)
        if w.stall is not None:
            w.h = min(w.h, w.stall.s - w.s - 0.5 * self.s_tol)  # just short of the stall
            pred = stall_predictor(w.stall, w.st.a, w.s, w.s + w.h)
        else:
            move = float(np.abs(w.tan).max()) * w.h
            if move > self.max_da:
                w.h = self.max_da / float(np.abs(w.tan).max())
            pred = self._taut_predictor(w, path)
        return pred, path.u1 if w.s + w.h >= 1.0 else path.at(w.s + w.h)

    def _taut_predictor(self, w: _Walk, path: _Path) -> FloatArray:
        """a + h t, or, where the step stretches a slack cable to its commanded length
        at s + h_j (to first order), a + h_j t + (h - h_j) t_j with t_j the tangent
        of the branch with that cable taut too: the active set predicted."""
        pred = w.st.a + w.h * w.tan
        c = self.mode.commanded(path.at(w.s).cables)
        if c is None or len(w.st.active) == 2:
            return pred  # no cable lengths commanded, or no slack cable
        dc = self.mode.commanded(path.du.cables)
        assert dc is not None
        ev = w.st.ev
        first, cut = None, w.h
        for j in (0, 1):
            rate = float(ev.drho[j] @ w.tan) - float(dc[j])
            if j not in w.st.active and rate > 0 and c[j] - ev.lengths[j] < cut * rate:
                first, cut = j, max(float(c[j] - ev.lengths[j]) / rate, 0.0)
        if first is None:
            return pred
        st = w.st
        taut = State(st.a, st.lam, tuple(sorted((*st.active, first))), st.ev, st.contacts,
                     st.mu, st.cev)
        return np.asarray(st.a + cut * w.tan + (w.h - cut) * self._tangent(taut, path, w.s))

    def _stall_ahead(self, w: _Walk, path: _Path) -> bool:
        """Whether the branch runs into a certified stall (looked for once per state).

        Only a path that reels in a taut cable can stall (``active`` lists the taut
        cables of length control; in tension control it is empty).
        """
        if not self.mode.can_stall:
            return False
        if w.stall is None and w.probed != w.s:
            w.probed = w.s
            found = locate_stall(self.m, w.st, w.s, path.u0.cables, path.du.cables,
                                 self.max_da)
            w.stall = found if found is not None and found.s >= w.s - self.s_tol else None
        return w.stall is not None

    def _stalled(self, w: _Walk) -> FollowResult:
        """The path ends at a stall: the lengths beyond cannot be reached (the motors stall)."""
        cause = self.mode.stall(w.st, Failure(
            Reason.UNREACHABLE, "the commanded lengths cannot be reached: no pose near this "
            "one holds them (the taut cables are at their shortest here)"))
        return FollowResult(w.st, w.s, cause.caused(
            Reason.NO_EQUILIBRIUM, f"no equilibrium beyond s = {w.s:.9g}: {cause.message}"))

    def _on_branch(self, w: _Walk, pred: FloatArray, new: State) -> bool:
        """Whether the corrected ``new`` continues the tracked stable branch."""
        return (float(np.abs(new.a - pred).max()) <= self.max_corr
                and float(np.abs(new.a - w.st.a).max()) <= 2 * self.max_da
                and is_stable(self.m, new))

    def _advance(self, w: _Walk, new: State, path: _Path, step: int) -> None:
        """Take ``new`` as the equilibrium at s + h."""
        self._crossing(w.st.a, new.a, step, w.s, w.h)
        self._contact_events(w.st, new, step, w.s + w.h)
        if new.active != w.st.active or new.touching != w.st.touching:
            w.stall = None  # the stall of other active constraints
        w.s = 1.0 if w.s + w.h >= 1.0 else w.s + w.h
        w.st = new
        w.tan = self._tangent(new, path, w.s)

    def _fall_back(self, w: _Walk, pred: FloatArray, u: Command, failure: Failure,
                   path: _Path, step: int) -> bool:
        """Newton failed to converge (not: converged to an unstable point): try a descent.

        A degenerate start -- both cables just taut at home, their gradients
        parallel, alpha growing like sqrt(s) -- does that; a descent finds the
        equilibrium, kept only if it is the nearby one with the same contacts
        (a descent that lands on a contact jumped: the halving then locates the
        onset, or the end of the branch, to s_tol). Returns whether it was.
        """
        if failure.reason is Reason.ZERO_LENGTH or w.h > FALLBACK_STEP or w.s == w.tried \
                or w.fallbacks >= MAX_FALLBACKS:
            return False
        w.tried = w.s
        w.fallbacks += 1
        near = self.mode.fall(self.m, w.st, w.st.a, u, hint=w.tan)
        if isinstance(near, State) and near.touching == w.st.touching and float(
                np.abs(near.a - w.st.a).max()) <= self.max_corr + float(
                np.abs(pred - w.st.a).max()) and is_stable(self.m, near):
            self._advance(w, near, path, step)
            return True
        return False

    def _branch_end(self, w: _Walk, path: _Path, last: Solved, step: int,
                    stop_at_snap: bool) -> FollowResult | None:
        """The step cannot shrink further: the tracked branch ends at s.

        A stop (a failure, or the loss of stability where ``stop_at_snap``) is
        returned; otherwise the mechanism falls to the minimum beyond (a
        snap-through, recorded) and the walk goes on from there (None).
        """
        s_star = w.s
        if isinstance(last, Failure) and last.reason is Reason.ZERO_LENGTH:
            return FollowResult(w.st, s_star,
                                last.within(suffix=f" (reached at s = {s_star:.9g} of the step)"))
        if stop_at_snap:
            return FollowResult(w.st, s_star)
        s_next = min(1.0, w.s + STEP_PAST * self.s_tol)
        u = path.at(s_next)
        # leave the fold along the tangent (which turns into the soft mode there)
        tn = float(np.linalg.norm(w.tan))
        kick = FOLD_KICK * w.tan / tn if tn > 0 and math.isfinite(tn) else 0.0 * w.tan
        if not feasible_here(self.m, w.st.a + kick, w.st.contacts):
            kick = 0.0 * kick  # a kick into a body: fall from the pose itself
        jumped = self.mode.fall(self.m, w.st, w.st.a + kick, u, hint=w.tan)
        if isinstance(jumped, Failure):
            cause = self.mode.stall(w.st, jumped)
            return FollowResult(w.st, s_star, cause.caused(
                Reason.NO_EQUILIBRIUM, f"no equilibrium beyond s = {s_star:.9g}: {cause.message}"))
        jump = float(np.abs(jumped.a - w.st.a).max())
        w.jumps += 1
        if jump < MIN_JUMP or w.jumps > MAX_JUMPS:
            # the descent lands where the tracking failed: no stable branch to
            # follow (a degenerate command), do not creep on by s_tol steps
            chatter = w.jumps > MAX_JUMPS
            return FollowResult(w.st, s_star, Failure(
                Reason.CHATTERING if chatter else Reason.DEGENERATE,
                f"no stable equilibrium to follow beyond s = {s_star:.9g} "
                f"({'chattering' if chatter else 'degenerate'})"))
        self.snaps.append(SnapThrough(
            step, s_star, path.at(s_star).values(),
            tuple(float(v) for v in w.st.a), tuple(float(v) for v in jumped.a),
            tup3(w.st.ev.tip), tup3(jumped.ev.tip),
            "snap-through" if jump > SNAP_JUMP else "bifurcation"))
        self._crossing(w.st.a, jumped.a, step, w.s, s_next - w.s)
        self._contact_events(w.st, jumped, step, s_star, jump=True)
        w.st, w.s, w.h, w.stall = jumped, s_next, RESTART_STEP, None
        w.tan = self._tangent(jumped, path, w.s)
        return None

    def _contact_events(self, old: State, new: State, step: int, s: float,
                        jump: bool = False) -> None:
        """Contact onsets (in ``new``, not in ``old``) and releases (the other way),
        with the pose of :class:`ContactEvent` (``jump``: made or lost in a snap)."""
        if old.touching == new.touching:
            return
        s = min(s, 1.0)
        for st, free, kind in ((new, old, "onset"), (old, new, "release")):
            pose = tuple(float(v) for v in (st if jump else free).a)
            reports = contact_reports(self.m, st.contacts, st.mu, st.a)
            for c, rep in zip(st.contacts, reports, strict=True):
                if c.key not in free.touching:
                    self.events.append(ContactEvent(step, s, "onset" if kind == "onset"
                                                    else "release", rep.bodies, rep.point,
                                                    rep.feature, pose))

    def _crossing(self, a_old: FloatArray, a_new: FloatArray, step: int, s: float,
                  h: float) -> None:
        m = self.m
        before = np.abs(a_old) - m.alpha_sing
        after = np.abs(a_new) - m.alpha_sing
        for i in np.flatnonzero(np.sign(before) != np.sign(after)):
            frac = float(before[i] / (before[i] - after[i])) if before[i] != after[i] else 0.0
            self.crossings.append(SingularCrossing(
                step, s + frac * h, int(i), segment_names(m.n)[int(i)], float(m.alpha_sing[i]),
                "out" if after[i] > 0 else "in"))


def tup3(v: FloatArray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def rest_pose(mode: ControlMode, m: StackModel, target: Command) -> Solved:
    """The pose at zero command nearest home (what the mechanism does unloaded).

    Home when it is a stable equilibrium (k1 = k2 everywhere); otherwise the
    minimum reached from home, leaving a symmetric unstable home on the side
    the target command pushes to. Found under tension control (zero tension).
    """
    if float(m.stops.min()) <= 0:
        i = int(np.argmin(m.stops))
        return Failure(Reason.DEGENERATE, f"segment {segment_names(m.n)[i]} cannot move: its "
                       f"bodies touch at home ({m.stop_info[i].feature}, alpha_contact = 0)")
    a0 = np.zeros(m.n)
    st = newton_tension(m, a0, np.zeros(2), np.zeros(3))
    if isinstance(st, State) and is_stable(m, st) and float(np.abs(st.a).max()) < HOME_NEAR:
        return st
    # the push of the target command at home: -d/ds grad Pi
    ev = evaluate(m, a0, np.zeros(2), np.zeros(3))
    push = -TENSION.grad_rate(ev, target.with_cables(mode.pull(ev, target.cables)))
    return TENSION.relax(m, a0, Command.zero(), hint=push if np.any(push != 0) else None)


def path_from_rest(mode: ControlMode, rest: State, u: Command) -> list[Command]:
    """The default command path from rest to ``u``: the rest command, then the waypoints."""
    u0 = mode.start_command(rest)
    return [u0, *mode.waypoints(u0, u)]
