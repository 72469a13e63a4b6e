"""Eyelet events located where they happen: a path's end does not depend on its sampling."""

import numpy as np
import pytest

from tenstack import statics
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack


@pytest.mark.parametrize("seg, mu, tensions", [
    (Segment(0.2, 1.0, 0.2, 1.0, 0.8), 0.5, (1.5, 0.2)),
    (Segment(0.6, 0.25, 0.7, 1.0, 0.5), 0.5, (0.5, 0.1)),
])
def test_a_stick_on_loading_starts_where_the_sliding_turns(seg, mu, tensions):
    # loading, the last eyelet's cable slides in, then turns and would slide out: it
    # sticks where its sliding rate is zero, wherever the samples of the path fall
    # (it used to stick at the end of the first step whose net motion went out:
    # alpha off by up to 5e-3 between a cold equilibrium and a fine path)
    stack = Stack.regular(seg, 3)
    cab = Cables(mu)
    eq = statics.equilibrium(stack, tensions=tensions, cables=cab)
    assert eq.success and "stick" in eq.friction.states[0]
    for rows in (2, 37, 300):
        s = np.linspace(0.0, 1.0, rows)[:, None]
        tr = statics.trajectory(stack, s * np.array(tensions), cables=cab)
        assert tr.success and np.abs(tr.alphas[-1] - eq.alphas).max() < 1e-9


def test_a_cable_going_taut_under_friction_is_a_typed_failure():
    # length control: the right cable, paid out, goes taut as the stack bends into
    # an S; friction leaves it no consistent eyelet state (return_mapping docstring)
    stack = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
    lengths = (3.1506810921903528, 3.5506810921903527)
    assert statics.equilibrium(stack, lengths=lengths).success  # frictionless: both taut
    eq = statics.equilibrium(stack, lengths=lengths, cables=Cables(0.1))
    assert not eq.success and "a cable going taut under friction" in eq.reason
    assert "\n" not in eq.reason


def test_reeling_both_inextensible_cables_in_under_friction_says_why_it_fails():
    """Both cables reeled in from rest (lengths 3.4, 3.45; 3.4507 at rest): the return
    mapping makes eyelets stick one contradiction at a time until five sticking eyelets
    and winches hold three joints. The failure says that (it said "singular Jacobian");
    frictionless the same command has its equilibrium."""
    stack = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
    assert statics.equilibrium(stack, lengths=(3.4, 3.45)).success
    eq = statics.equilibrium(stack, lengths=(3.4, 3.45), cables=Cables(0.2))
    assert not eq.success and "\n" not in eq.reason
    assert eq.reason.endswith(
        "no consistent eyelet state: the states tried contradict themselves and the last, "
        "5 sticking eyelets, winches and contacts on 3 joints, over-constrains the stack "
        "(its tensions statically indeterminate; compliant cables, a cable stiffness EA, "
        "make them determinate)")


def test_every_eyelet_event_starts_from_the_state_last_logged():
    """An eyelet's history is a chain: each event's ``before`` is the ``after`` of its
    previous one. The latching head loaded past its fold falls; its landing was settled
    from trial states, so an eyelet stuck before and after logged "slip-in -> stick"
    with no slip before it, and the friction Jacobian of a follow gave up there
    (issue 12's way back)."""
    latch = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 3)
    up = np.linspace(0.1, 0.25, 16)
    path = np.column_stack([np.concatenate([up, up[::-1]]),
                            np.concatenate([np.zeros(16), np.linspace(0.0, 0.1, 16)])])
    tr = statics.trajectory(latch, path, cables=Cables(0.3))
    assert tr.success
    events = tr.friction[-1].events
    assert len(events) > 6
    last = {(e.cable, e.eyelet): "slack" for e in events}  # from rest: every cable slack
    for e in events:
        assert e.before == last[(e.cable, e.eyelet)], e.label
        last[(e.cable, e.eyelet)] = e.after
    final = tr.friction[-1].states
    for (cable, eyelet), state in last.items():
        assert final[("left", "right").index(cable)][eyelet] == state
