"""The tip compliance with eyelet friction (statics.friction_compliance): the stick/slip
response to a further tip force, checked against load increments solved by the full
friction statics (the return mapping, statics.return_mapping.settle)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tenstack.design.candidate import stack_for
from tenstack.model.cables import Cables
from tenstack.statics import compliance, equilibrium, model
from tenstack.statics.command import Command
from tenstack.statics.control import TensionControl
from tenstack.statics.equilibria import state_of
from tenstack.statics.friction import friction_mode
from tenstack.statics.friction_compliance import friction_compliance

#: The colon head designed with mu = 0.1 (l1, h1, h2, h3, lambda, k, ratio, segments).
X = (9.76364, 4.47391, 3.93188, 1.5527, 0.750721, 0.683278, 0.443156, 3)
TAU, LOAD, CABLES = 3.85, (0.0, -0.5), Cables(0.1, 0.0)


@pytest.fixture(scope="module")
def pose():
    stack = stack_for(X)
    eq = equilibrium(stack, tensions=(TAU, 0.0), tip_force=LOAD, cables=CABLES)
    assert eq.success and eq.stable and eq.friction is not None
    assert "slip-in" in eq.friction.states[0]  # friction is in play
    m = model(stack)
    mode = friction_mode(TensionControl(), stack, CABLES)
    u0 = Command(np.array([TAU, 0.0]), np.array(LOAD), 0.0)
    fs = mode.resume(m, state_of(m, eq), eq.friction, u0)
    return stack, eq, m, mode, fs, friction_compliance(stack, eq, CABLES)


def _increment(pose, u, h):
    """d(x, y, theta) / h for the tip force increment h u, solved from the pose."""
    _, _, m, mode, fs, _ = pose
    st = mode.solve(m, fs, fs.a, Command(np.array([TAU, 0.0]), np.array(LOAD) + h * u, 0.0))
    return (st.ev.tip - fs.ev.tip) / h


def _fd(pose, u):
    """Richardson of two forward steps: the O(h) term of the curved path cancels (the
    solver's tolerance, about 1e-11 in the tip, bounds how small h can be: its noise
    in the quotient is ~1e-11 / h, the O(h^2) term's at h = 5e-4 about as small)."""
    h = 5e-4
    return 2.0 * _increment(pose, u, h / 2) - _increment(pose, u, h)


def test_every_direction_matches_a_load_increment_of_the_friction_statics(pose):
    fc = pose[-1]
    assert fc.success and len(fc.branches) == 2 ** 3  # three slipping eyelets
    sizes = []
    for ang in np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False):
        u = np.array([math.cos(ang), math.sin(ang)])
        fd = _fd(pose, u)
        np.testing.assert_allclose(fc.deflection(tuple(u)), fd, rtol=0,
                                   atol=1e-6 * float(np.linalg.norm(fd)) + 1e-9)
        sizes.append(float(np.linalg.norm(fd[:2])))
    # the worst direction's displacement bounds every sampled one, and is one
    assert max(sizes) <= fc.worst * (1 + 1e-6)
    fd = _fd(pose, np.array(fc.direction))
    assert float(np.linalg.norm(fd[:2])) == pytest.approx(fc.worst, rel=1e-6)


def test_direction_matters_and_differs_from_the_frictionless_compliance(pose):
    stack, eq, *_, fc = pose
    back = np.linalg.norm(fc.deflection(tuple(-np.array(fc.direction)))[:2])
    assert back < 0.5 * fc.worst  # not a linear map: sticking eyelets stiffen one way
    plain = float(np.linalg.norm(compliance(stack, eq).compliance[:2, :2], 2))
    assert abs(plain - fc.worst) > 1e-3 * plain


def test_frictionless_eyelets_give_the_compliance_of_the_paper_model():
    stack = stack_for(X)
    free = Cables(0.0, 0.0)
    eq = equilibrium(stack, tensions=(TAU, 0.0), tip_force=LOAD, cables=free)
    fc = friction_compliance(stack, eq, free)
    c = compliance(stack, eq).compliance[:2, :2]
    assert len(fc.branches) == 1
    assert fc.worst == pytest.approx(float(np.linalg.norm(c, 2)), rel=1e-12)
