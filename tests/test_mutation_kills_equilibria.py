"""Tests that kill equilibria.py mutants the other tests let live (``tools/mutation.sh statics``).

Each states a property of :func:`~tenstack.statics.equilibrium`,
:func:`~tenstack.statics.equilibria` or :func:`~tenstack.statics.kkt_residual`
that a mutant breaks: what a result reports (its energy by eq. 11, its
snap-throughs and singular crossings, its eyelets, its failure), the mirror
symmetry of a symmetric command, and that the KKT check flags each kind of
violation on its own.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tenstack import statics
from tenstack.analysis.energy import energy
from tenstack.kinematics.chain import cable_lengths
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment, drho
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack
from tenstack.statics.contacts import Stop
from tenstack.statics.equilibria import START_BATCH

GOOD = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
#: tests/test_statics.py's snapping stack: three snap-throughs under tension (1.2, 0)
SNAPPY3 = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 3, Springs(free_length_ratio=0.65))
#: two of its segments: equilibria on both sides of a stop at |alpha| = 0.99
SNAPPY2 = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 2, Springs(free_length_ratio=0.65))
#: a clearance so large that the bodies of segment A touch at home: it cannot move
STUCK = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 2, clearance=1.2)


def _energy(stack: Stack, alphas: np.ndarray) -> float:
    """E (eq. 11) summed over the segments, from analysis.energy."""
    return sum(float(energy(s, sp, a)) for s, sp, a in zip(stack.segments, stack.springs, alphas,
                                                           strict=True))


# --------------------------------------------------------------- one equilibrium

def test_an_equilibrium_past_three_snaps_reports_them_its_crossings_and_energy():
    eq = statics.equilibrium(SNAPPY3, tensions=(1.2, 0.0))
    assert eq.success and eq.stable
    assert eq.energy == pytest.approx(_energy(SNAPPY3, eq.alphas), rel=1e-12)
    # the continuation from rest snaps three times, each carrying a segment past its
    # singular angle, as the trajectory over the same path does (tests/test_statics.py)
    assert len(eq.snaps) == 3 and all(s.kind == "snap-through" for s in eq.snaps)
    assert isinstance(eq.crossings, tuple)
    assert sorted(c.name for c in eq.crossings) == ["A", "B", "C"]
    assert all(c.direction == "out" for c in eq.crossings)
    assert all(eq.beyond_singularity)
    d = eq.to_dict()
    assert len(d["snap_throughs"]) == 3


def test_a_frictional_equilibrium_is_virtual_work_with_its_piece_tensions():
    """The cables act by their piece tensions (capstan law): eq. (11)'s E' and the
    rho' of model.segment balance with them, not with the actuator tensions."""
    eq = statics.equilibrium(GOOD, tensions=(0.7, 0.2), cables=Cables(0.25, 0.2))
    rep = eq.friction
    assert eq.success and rep is not None and rep.pieces.shape == (2, 3)
    springs = GOOD.springs[0]
    plain = 0.0
    for i, seg in enumerate(GOOD.segments):
        a = float(eq.alphas[i])
        e1 = float(energy(seg, springs, a, order=1))
        r = [float(drho(*seg.params, a, loop=j + 1)) for j in (0, 1)]
        assert abs(e1 + rep.pieces[0, i] * r[0] + rep.pieces[1, i] * r[1]) < 1e-10
        plain = max(plain, abs(e1 + 0.7 * r[0] + 0.2 * r[1]))
    assert plain > 1e-3   # the frictionless balance does not hold there
    assert statics.kkt_residual(GOOD, eq) <= 1e-9
    assert eq.to_dict()["piece_tensions"]["left"] == pytest.approx(list(rep.pieces[0]))


def test_a_compliant_cable_is_held_at_its_unstretched_commanded_length():
    s_bend = np.array([3.1506810921903528, 3.5506810921903527])  # test_friction_compliance
    eq = statics.equilibrium(GOOD, lengths=s_bend, cables=Cables(0.1, stiffness=100.0))
    assert eq.success and eq.friction is not None and eq.friction.unstretched is not None
    np.testing.assert_allclose(eq.friction.unstretched, s_bend, atol=1e-12)
    assert np.all(cable_lengths(GOOD, eq.alphas) > s_bend + 1e-4)   # stretched
    assert statics.kkt_residual(GOOD, eq) <= 1e-9


def test_a_stable_pose_that_needs_the_models_damping_says_so():
    # tests/test_friction_stability.py: near the fold of the latching stack, Hill's
    # criterion fails but the model's uniform damping returns a release
    latch = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 3)
    eq = statics.equilibrium(latch, tensions=(0.172806, 0.0), cables=Cables(0.3))
    assert eq.success and eq.stable
    assert eq.reason == "equilibrium stable under the model's damping (Hill's criterion not met)"


@pytest.mark.parametrize("command", [{"tensions": (0.3, 0.1)}, {"lengths": (2.0, 2.1)}])
def test_no_rest_pose_is_a_failure_with_no_pose_values(command):
    eq = statics.equilibrium(STUCK, **command)
    assert eq.success is False and eq.stable is False
    assert eq.failure is not None and eq.failure.reason == statics.Reason.DEGENERATE
    assert eq.reason == eq.failure.message == (
        "no rest pose: segment A cannot move: its bodies touch at home (b0 on c0, "
        "alpha_contact = 0)")
    assert eq.alphas.shape == (2,) and eq.alphas.dtype == float and np.isnan(eq.alphas).all()
    assert eq.lengths.shape == (2,) and np.isnan(eq.lengths).all()
    assert eq.tip.shape == (3,) and np.isnan(eq.tip).all()
    assert math.isnan(eq.energy) and math.isnan(eq.potential) and not eq.snaps
    if "tensions" in command:   # the commanded tensions are known without a solve
        assert eq.mode == "tension" and eq.commanded is None
        np.testing.assert_array_equal(eq.tensions, (0.3, 0.1))
    else:
        assert eq.mode == "length" and np.isnan(eq.tensions).all()
        np.testing.assert_array_equal(eq.commanded, (2.0, 2.1))
    # and no start finds a feasible equilibrium either
    es = statics.equilibria(STUCK, **command, starts=4)
    assert len(es) == 0 and es.last_new == 0 and es.starts == 4
    assert es.reason == "4 starts; the last new equilibrium at start 0"


def test_released_where_no_pose_holds_the_lengths_is_a_failure_with_no_pose_values():
    # 0.5 is far shorter than the cables at any pose: no equilibrium from any start
    eq = statics.equilibrium(GOOD, lengths=(0.5, 0.5), start=(0.0, 0.0, 0.0))
    assert eq.success is False and eq.failure is not None and eq.reason == eq.failure.message
    assert eq.mode == "length" and np.isnan(eq.alphas).all() and eq.alphas.shape == (3,)
    np.testing.assert_array_equal(eq.commanded, (0.5, 0.5))
    assert np.isnan(eq.tensions).all() and np.isnan(eq.tip).all()


def test_a_failed_continuation_lists_the_snaps_before_it():
    # reeling both cables in from the symmetric home, the mechanism leaves it at once
    # (a bifurcation: the symmetric branch turns unstable) and then stalls
    eq = statics.equilibrium(GOOD, lengths=(0.5, 0.5))
    assert not eq.success and statics.Reason.UNREACHABLE in eq.failure.reasons
    assert len(eq.snaps) == 1 and eq.snaps[0].kind == "bifurcation"
    assert eq.snaps[0].alphas_before == (0.0, 0.0, 0.0)
    assert np.isfinite(eq.alphas).all()   # where the continuation stopped
    assert eq.to_dict()["snap_throughs"][0]["kind"] == "bifurcation"


def test_released_through_the_bodies_it_settles_where_the_cables_allow():
    # a start beyond the stops (bodies through each other): no descent from there or
    # near it reaches the lengths without passing through a body; from home it does
    start = (1.42138792, 2.29306077, -2.32941007)
    assert not statics.feasibility(statics.model(SNAPPY3), np.array(start)).feasible
    eq = statics.equilibrium(SNAPPY3, lengths=(3.0, 3.0), start=start)
    assert eq.success and eq.stable and eq.feasible
    assert statics.kkt_residual(SNAPPY3, eq) <= 1e-9
    np.testing.assert_allclose(eq.alphas, statics.equilibrium(SNAPPY3, lengths=(3.0, 3.0)).alphas,
                               atol=1e-9)


# ------------------------------------------------------------ every equilibrium

def _mirror_of(e, es):
    return [f for f in es if np.abs(f.alphas + e.alphas).max() < 1e-9]


def test_length_control_equilibria_come_in_mirror_pairs_with_the_cables_swapped():
    rest = statics.equilibrium(SNAPPY2, tensions=(0.0, 0.0)).lengths
    es = statics.equilibria(SNAPPY2, lengths=rest - 0.05, starts=32)
    assert es.mirrored and len(es) >= 6
    assert any(e.constraints for e in es) and any(len(e.active) == 1 for e in es)
    for e in es:
        assert statics.kkt_residual(SNAPPY2, e) <= 1e-9
        (f,) = _mirror_of(e, es)
        # alpha -> -alpha swaps the cables: their tensions and which of them is taut
        np.testing.assert_allclose(f.tensions, e.tensions[::-1], atol=1e-9)
        assert f.active == tuple(sorted(1 - j for j in e.active))
        assert len(f.constraints) == len(e.constraints) and f.stable == e.stable


def test_infeasible_equilibria_are_found_on_request_and_listed_last():
    es = statics.equilibria(SNAPPY2, tensions=(0.4, 0.4), starts=32, include_infeasible=True)
    feasible = [e.feasible for e in es]
    assert any(feasible) and not all(feasible)
    assert feasible == sorted(feasible, reverse=True)
    m = statics.model(SNAPPY2)
    for e in es:
        assert statics.kkt_residual(SNAPPY2, e) <= 1e-9
        # beyond a stop the bodies pass through each other
        assert e.feasible == bool(np.all(np.abs(e.alphas) <= m.stops + 1e-12))
    assert len(statics.equilibria(SNAPPY2, tensions=(0.4, 0.4), starts=32)) == sum(feasible)


def test_a_vertical_tip_force_keeps_a_command_mirror_symmetric_a_sideways_one_does_not():
    down = statics.equilibria(SNAPPY2, tensions=(0.4, 0.4), tip_force=(0.0, -0.05), starts=16)
    assert down.mirrored and all(len(_mirror_of(e, down)) == 1 for e in down)
    side = statics.equilibria(SNAPPY2, tensions=(0.4, 0.4), tip_force=(0.05, 0.0), starts=16)
    assert not side.mirrored
    for es, force in ((down, (0.0, -0.05)), (side, (0.05, 0.0))):
        assert all(e.tip_force == force and statics.kkt_residual(SNAPPY2, e) <= 1e-9 for e in es)


def test_equilibria_under_a_tip_moment_include_the_tracked_one():
    cmd = {"tensions": (0.4, 0.3), "tip_moment": 0.05}
    es = statics.equilibria(SNAPPY2, **cmd, starts=8)
    tracked = statics.equilibrium(SNAPPY2, **cmd)
    assert tracked.success
    assert any(np.abs(e.alphas - tracked.alphas).max() < 1e-9 for e in es)
    assert all(e.tip_moment == 0.05 and statics.kkt_residual(SNAPPY2, e) <= 1e-9 for e in es)


def test_an_equilibrium_on_the_bound_is_inside_it():
    tracked = statics.equilibrium(SNAPPY2, tensions=(0.5, 0.1))
    bound = float(np.abs(tracked.alphas).max())
    es = statics.equilibria(SNAPPY2, tensions=(0.5, 0.1), bound=bound, starts=1)
    assert any(np.abs(e.alphas - tracked.alphas).max() < 1e-12 for e in es)


def test_the_search_is_reproducible_from_its_seed():
    # twelve starts find a varying share of the equilibria of this command: without
    # the seed, which ones and when the last was found change from run to run
    def run():
        es = statics.equilibria(SNAPPY2, tensions=(0.4, 0.4), starts=12, seed=7)
        return es.last_new, [tuple(e.alphas) for e in es]

    first = run()
    assert run() == first and run() == first


def test_a_find_at_three_quarters_of_the_budget_is_not_in_its_last_quarter():
    # seed 4: the third of four starts finds the last new equilibrium; the last quarter
    # of the budget is the fourth start alone
    es = statics.equilibria(SNAPPY2, tensions=(0.4, 0.4), starts=4, seed=4)
    assert es.last_new == 3 and es.starts == 4
    assert not es.budget_reached
    assert es.reason == "4 starts; the last new equilibrium at start 3"


def test_more_starts_than_one_batch_are_counted_exactly():
    # one segment: the fold of the starts into alpha_A >= 0 reads the only angle
    one = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 1, Springs(free_length_ratio=0.65))
    es = statics.equilibria(one, tensions=(0.3, 0.3), starts=START_BATCH + 1)
    assert es.starts == START_BATCH + 1 and es.mirrored
    assert all(len(_mirror_of(e, es)) == 1 for e in es)
    assert all(statics.kkt_residual(one, e) <= 1e-9 for e in es)


# ------------------------------------------------------------ the KKT check

def _at_a_stop():
    """An equilibrium of SNAPPY2 held by a stop (mu > 0), and a free one."""
    es = statics.equilibria(SNAPPY2, tensions=(0.4, 0.4), starts=32)
    held = next(e for e in es if e.constraints)
    free = next(e for e in es if not e.constraints)
    assert held.multipliers[0] > 1e-3
    assert statics.kkt_residual(SNAPPY2, held) <= 1e-9
    assert statics.kkt_residual(SNAPPY2, free) <= 1e-9
    return held, free


def test_kkt_residual_flags_each_violation_alone():
    held, free = _at_a_stop()
    mu = held.multipliers[0]
    # the stop's torque off by half: the forces do not balance (|g| = 0, mu > 0)
    off = dataclasses.replace(held, multipliers=(1.5 * mu,))
    assert statics.kkt_residual(SNAPPY2, off) > 0.1 * mu
    # the same stop twice, one pushing 2 mu, one pulling -mu: balanced, but a contact
    # never pulls
    pull = dataclasses.replace(held, constraints=2 * held.constraints, multipliers=(2 * mu, -mu))
    assert statics.kkt_residual(SNAPPY2, pull) == pytest.approx(mu, rel=1e-6)
    # a stop reported active where the segment is clear of it (mu = 0: no force)
    gap = float(statics.model(SNAPPY2).stops[0] - free.alphas[0])
    assert gap > 0.1
    open_ = dataclasses.replace(free, constraints=(Stop(0, 1),), multipliers=(0.0,))
    assert statics.kkt_residual(SNAPPY2, open_) == pytest.approx(gap, rel=1e-12)


def test_kkt_residual_flags_a_taut_cable_longer_than_commanded():
    eq = statics.equilibrium(GOOD, lengths=(3.3, 3.5))
    assert eq.success and eq.active and statics.kkt_residual(GOOD, eq) <= 1e-9
    short = dataclasses.replace(eq, commanded=eq.commanded - 0.01)
    assert statics.kkt_residual(GOOD, short) == pytest.approx(0.01, rel=1e-6)
