"""A continuation's work is bounded (issue 14: no command may run unbounded).

Found on the three-segment reach stack with eyelet friction: unloading both
cables from the loading equilibrium at (2, 0.5), the tracked friction state held
only for steps of ~1e-7 of the command step, and the follow crept on for
millions of rounds. That path now completes in about a hundred rounds per row
(tests/test_friction_unloading.py), so the bound is exercised by lowering it
below what the path needs: each follow ends after ``MAX_ROUNDS`` with a typed
failure that says where it stopped.
"""

import numpy as np
import pytest

from tenstack import statics
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics import continuation
from tenstack.statics.failures import Reason


def test_a_follow_that_needs_more_rounds_than_the_bound_ends_with_a_typed_failure(
        monkeypatch: pytest.MonkeyPatch):
    stack = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
    cables = Cables(0.1)
    eq = statics.equilibrium(stack, tensions=(2.0, 0.5), cables=cables)
    assert eq.success
    cmds = np.column_stack([np.linspace(2.0, 1.66, 3), np.linspace(0.5, 0.4, 3)])
    monkeypatch.setattr(continuation, "MAX_ROUNDS", 2)
    tr = statics.trajectory(stack, cmds, "tension", start=eq, cables=cables)
    # row 0 is the start (one round); row 1 crosses eyelet events, located by halving
    assert not tr.success and tr.ok[0] and not tr.ok[1]
    assert tr.failure is not None and tr.failure.reason is Reason.NOT_CONVERGED
    assert "took 2 steps" in tr.failure.message and "s = " in tr.failure.message
    assert tr.reason.startswith("step 1:")
