"""A continuation's work is bounded (issue 14: no command may run unbounded).

Found on the three-segment reach stack with eyelet friction: unloading both
cables from the loading equilibrium at (2, 0.5), the tracked friction state held
only for steps of ~1e-6 of the command step, and the follow crept on for
millions of rounds. Each follow now ends after ``MAX_ROUNDS`` with a typed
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


def test_a_follow_that_creeps_ends_with_a_typed_failure(monkeypatch: pytest.MonkeyPatch):
    stack = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
    cables = Cables(0.1)
    eq = statics.equilibrium(stack, tensions=(2.0, 0.5), cables=cables)
    assert eq.success
    monkeypatch.setattr(continuation, "MAX_ROUNDS", 40)
    cmds = np.column_stack([np.linspace(2.0, 1.66, 3), np.linspace(0.5, 0.4, 3)])
    tr = statics.trajectory(stack, cmds, "tension", start=eq, cables=cables)
    # the creeping branch is stopped by the bound and says where (when the
    # friction continuation learns to take this path, replace this case by
    # another that creeps: the bound must stay tested)
    assert not tr.success
    assert tr.failure is not None and tr.failure.reason is Reason.NOT_CONVERGED
    assert "took 40 steps" in tr.failure.message and "s = " in tr.failure.message
