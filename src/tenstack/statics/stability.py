"""Stability of an equilibrium: the one test, with its one tolerance.

An equilibrium is stable where the Hessian of Pi (tension control) or of the
Lagrangian reduced to the motions the taut cables allow (length control) is
positive definite. The test is its smallest eigenvalue against
:func:`tolerance`; every verdict of the package (reported equilibria, the
rows of a trajectory or a workspace, the continuation, the rest pose) comes
from :func:`stability`, so near the stability limit they cannot disagree.

A non-gradient system (eyelet friction: :meth:`State.jacobian` is not None)
has two criteria. Hill's -- the symmetric part of the Jacobian J positive
definite on the active constraints' tangent space -- is sufficient for every
damping of the motion D alpha' = -r (:mod:`tenstack.statics.eyelets`); a pose
that meets it is :data:`STABLE`. Where it fails, the pose can still be stable
under the model's own damping, uniform viscous damping of the joint angles
(D = c I, the motion alpha' = -P r(alpha) / c, P the projection onto the
tangent space): the linearised motion there is z' = -Z^T J Z z / c, so the
pose is stable where every eigenvalue of the reduced, non-symmetric Z^T J Z
has a real part above :func:`tolerance` (:data:`DAMPED`: a released
perturbation returns, but some other damping would make it run away). Only
where an eigenvalue's real part is at or below it (a divergence, or a
flutter) is the pose :data:`UNSTABLE`. A gradient system's J is its
symmetric Hessian: both criteria are the one test there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tenstack.statics.model import FloatArray, StackModel
from tenstack.statics.solvers import State

#: Relative tolerance of the stability test: eigenvalues at or below this
#: fraction of the Hessian's natural scale (k size^2 + |tau| size) count as zero.
STABILITY_RTOL = 1e-12


#: The labels of :attr:`Stability.label` (module docstring).
STABLE = "stable"
DAMPED = "stable under the model's damping (Hill's criterion not met)"
UNSTABLE = "unstable"


@dataclass(frozen=True)
class Stability:
    """The verdict and the smallest eigenvalue of the (reduced) Hessian it rests on;
    ``hill``: whether Hill's criterion holds (module docstring), ``min_real`` the
    smallest real part of the reduced Jacobian's eigenvalues where it was needed
    (Hill's criterion failed on a non-gradient system; NaN otherwise)."""

    stable: bool
    min_eigenvalue: float
    hill: bool = True
    min_real: float = float("nan")

    @property
    def label(self) -> str:
        """:data:`STABLE`, :data:`DAMPED` or :data:`UNSTABLE`."""
        return UNSTABLE if not self.stable else STABLE if self.hill else DAMPED


def tolerance(m: StackModel, tensions: FloatArray) -> float:
    """The eigenvalue at and below which an equilibrium counts as unstable."""
    return STABILITY_RTOL * (m.stiffness * m.size**2 + float(np.abs(tensions).sum()) * m.size)


def null_space(rows: FloatArray) -> FloatArray:
    """An orthonormal basis Z (n, n - k) of the motions that keep the active constraints
    (taut cables' lengths, contacts) to first order; ``rows`` (k, n) their gradients."""
    q, _r = np.linalg.qr(rows.T, mode="complete")
    return np.asarray(q[:, len(rows):])


def _on_tangent_space(st: State, M: FloatArray) -> FloatArray:
    """Z^T M Z, Z a basis of the motions the active constraints allow (M itself when
    there are none)."""
    rows = st.rows()
    if not len(rows):
        return np.asarray(M)
    Z = null_space(rows)
    return np.asarray(Z.T @ M @ Z)


def reduced_hessian(st: State) -> FloatArray:
    """Z^T H Z: the Hessian of the Lagrangian on the motions the active constraints allow
    (taut cables and contacts alike: a contact locks a direction like a taut cable).
    H is the state's own matrix: a friction state's is the symmetric part of its
    Jacobian, not the Hessian of Pi with its piece tensions frozen (ev.hess)."""
    return _on_tangent_space(st, st.hessian())


def reduced_jacobian(st: State) -> FloatArray | None:
    """Z^T J Z of a non-gradient system (None for a gradient one): its linearised motion
    under uniform damping on the motions the active constraints allow."""
    J = st.jacobian()
    return None if J is None else _on_tangent_space(st, J)


def stability(m: StackModel, st: State) -> Stability:
    """Stable where the smallest reduced-Hessian eigenvalue exceeds :func:`tolerance`
    (Hill's criterion) or, for a non-gradient system, where every eigenvalue of the
    reduced Jacobian has a real part above it (module docstring).

    A stack with no free motion left (0 dof) is rigid: stable, eigenvalue inf.
    """
    h = reduced_hessian(st)
    if h.size == 0:
        return Stability(True, float("inf"))
    w = float(np.linalg.eigvalsh(h)[0])
    tol = tolerance(m, st.lam)
    if w > tol:
        return Stability(True, w)
    jr = reduced_jacobian(st)
    if jr is None:
        return Stability(False, w)
    re = float(np.linalg.eigvals(jr).real.min())
    return Stability(re > tol, w, hill=False, min_real=re)


def smallest_real_part(st: State) -> float:
    """The smallest real part of the eigenvalues of the reduced Jacobian Z^T J Z (the
    rate of the slowest return under the model's uniform damping, per unit damping:
    module docstring), whether or not Hill's criterion needed it; NaN for a gradient
    system or a stack with no free motion left."""
    jr = reduced_jacobian(st)
    if jr is None or jr.size == 0:
        return float("nan")
    return float(np.linalg.eigvals(jr).real.min())


def is_stable(m: StackModel, st: State) -> bool:
    """:func:`stability`'s verdict."""
    return stability(m, st).stable


def softest_mode(st: State) -> FloatArray:
    """The direction in alpha of the smallest reduced-Hessian eigenvalue."""
    _w, v = np.linalg.eigh(reduced_hessian(st))
    vec = np.asarray(v[:, 0])
    rows = st.rows()
    if len(rows):
        vec = null_space(rows) @ vec
    return vec
