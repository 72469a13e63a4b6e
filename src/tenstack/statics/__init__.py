"""Equilibria, stability and loads of the stack driven by two cables (paper, sec. 4 and 6).

The paper's last section asks "to control the three modules with only two
cables going from the base to the third segment and to know the stability of
the mechanism against external forces". This package does it on the segment
model of :mod:`tenstack.model.segment` and :mod:`tenstack.analysis.energy` and the frame
chain of :mod:`tenstack.model.stack`.

Model
-----
* Joint angles alpha = (alpha_A, alpha_B, ...), one per segment (eq. 1).
* Spring energy E(alpha) = sum_i E_i(alpha_i), E_i of eq. (11) with each
  segment's own k1, k2 and free length.
* Cable lengths L_j(alpha) = sum_i rho_j^(i)(alpha_i), j = left (loop 1),
  right (loop 2); frictionless eyelets, so one tension per cable.
* Tip p_tip(alpha) = last d0, theta_tip = 2 sum alpha; a tip force F and
  moment M have the potential -F.p_tip - M theta_tip.

**Tension control** (cable tensions tau >= 0 given): equilibria are the
stationary points of

    Pi(alpha) = E(alpha) + tau . L(alpha) - F . p_tip(alpha) - M theta_tip(alpha),

stable where the Hessian of Pi is positive definite.

**Length control** (commanded cable lengths c given): cables are inextensible
but may go slack, so an equilibrium is a local minimum of E - F.p - M theta
subject to L_j(alpha) <= c_j. The KKT multipliers are the cable tensions
(>= 0, zero for a slack cable); stability is positive definiteness of the
Hessian of the Lagrangian reduced to the tangent space of the active
constraints.

**Contact** (:mod:`~tenstack.statics.contacts`): the bodies may not pass
through each other. Contacts are unilateral constraints like slack cables:
per segment the certified stop |alpha_i| <= alpha_contact_i, between the
bodies of different segments smooth vertex-edge / vertex-vertex constraints
found along the way. Equilibria satisfy the KKT conditions with contact forces
>= 0 (``contacts`` of a result, with bodies, point and force), stability is
judged on the tangent space of the active cables and contacts, and every
result says whether its pose is ``feasible`` and its ``min_clearance``. A
cable piece of zero length is a contact (its eyelets meet): its rho' is taken
one-sided, from the feasible side (:func:`~tenstack.statics.model.piece`).

**Spring law** (``Springs.law``, per segment): ``linear`` (eq. 11, the
paper's) or ``tension-only``: f = k max(rho - l0, 0), energy
k max(rho - l0, 0)^2 / 2, the Hessian's k rho'^2 only where taut; at the kink
rho = l0 the spring counts as slack (the smaller one-sided Hessian, so a
stability verdict there is the conservative one). Results list the springs
shorter than their free length (``short_springs``).

**Eyelet friction** (:mod:`~tenstack.statics.friction`, ``cables=Cables(mu)``):
each cable passes n eyelets (the base, then every plate but the last); across
a slipping eyelet the piece tensions obey the capstan law T_e = T_{e-1}
e^(-+mu phi_e) (phi the wrap angle, :mod:`~tenstack.statics.capstan`), a
sticking eyelet holds the cable length beyond it while the ratio stays in the
cone. Equilibrium by virtual work with the piece tensions; the Jacobian is not
symmetric (the capstan factors depend on alpha), and stability is the
symmetric part of it positive definite on the tangent space of the active
constraints (sticking eyelets' lengths, taut cables, contacts): Hill's
positive second-order work, a perturbation released under the same eyelet
states returns for every damping (:mod:`~tenstack.statics.eyelets`); where
that fails, a pose whose reduced Jacobian's eigenvalues all have positive real
parts is stable under the model's uniform damping and stays on the path,
labelled so (:mod:`~tenstack.statics.stability`). Paths
are path dependent (hysteresis, :mod:`~tenstack.statics.hysteresis`); mu = 0
runs the frictionless code unchanged.

Derivatives are analytic. Per cable piece (segment i, loop j) with
g = rho^2 the degree-2 trigonometric polynomial of :mod:`tenstack.model.segment`,
rho' = g'/(2 rho) and rho'' = (g'' - 2 rho'^2)/(2 rho); with the "piece
force" f = k (rho - l0) + tau (spring plus cable, which act along the same
line a_j d_j),

    dPi/dalpha_i      = sum_j f_ij rho'_ij - F . dp/dalpha_i - 2 M,
    d2Pi/dalpha_i^2  += sum_j f_ij rho''_ij + k_ij rho'_ij^2,

which is E' and E'' of eq. (11) (see :func:`tenstack.analysis.energy.energy`) plus the
cable terms. The tip is a sum of phasors: p_tip = i sum_m c_m exp(i w_m.alpha)
over the links h1, h2, h3 of every segment (c_m the link length, w_m the sum of
the joint angles that turn it), so its Jacobian and Hessian are exact sums too.

Equilibrium reported
--------------------
By default, the one reached by quasi-static continuation from the rest pose
(home, or the rest pose nearest home when k1 != k2 or home is unstable) along
the straight command path from zero command to the requested one, loads ramped
with it: warm-started Newton with a tangent predictor and step halving. When
the tracked equilibrium stops existing or loses stability the step is bisected
to locate the point (a *snap-through*), and the mechanism is moved to the
local minimum it falls into (descent from the last stable pose). In length
control the path can instead run into a *stall* (:mod:`~tenstack.statics.stall`):
lengths no nearby pose can hold, the taut cables' tensions growing without
bound; it is located to the same tolerance and ends the path (the lengths
beyond cannot be reached) without a descent.
:func:`equilibria` enumerates every equilibrium of one command (multi-start
Newton, deduplicated) with its stability.

The inverse problems (issue 12) go the other way, from the tip to the
commands: :mod:`~tenstack.statics.reach` (the commands whose from-rest
equilibrium puts the tip at a target) and :mod:`~tenstack.statics.follow` (a
tip path followed by continuation), both on :mod:`~tenstack.statics.inverse`
(Newton on the forward map with its exact Jacobian).

Objects are frozen (pinocchio style: :class:`StackModel` is built once from a
:class:`~tenstack.model.stack.Stack`; every evaluation returns fresh arrays and never
writes to the model). Results carry ``success`` and ``reason`` instead of
raising for physical failures (no equilibrium, infeasible lengths, zero-length
cable), and the typed ``failure`` (a :class:`Failure` of a :class:`Reason`);
invalid *inputs* (negative tension, wrong shapes) raise ``ValueError``. Every
stability verdict is one test: the smallest eigenvalue of the (reduced)
Hessian above a tolerance (:mod:`~tenstack.statics.stability`). Angles are
radians.

Modules, in the order the data flows: :mod:`~tenstack.statics.model` (the
compiled evaluation of Pi and its derivatives), :mod:`~.failures` (the kinds
of failure), :mod:`~.solvers` (Newton, KKT, active set, descents),
:mod:`~.stability` (the one stability test), :mod:`~.stall` (certified stalls),
:mod:`~.command` and :mod:`~.control` (commands; tension and length control as
objects of one interface), :mod:`~.results`, :mod:`~.continuation` (the tracker),
:mod:`~.equilibria`, :mod:`~.curvature`, :mod:`~.trajectory`,
:mod:`~.workspace`, :mod:`~.loads` (compliance, critical load).
"""

from tenstack.statics.command import Command
from tenstack.statics.contacts import Contact, Feasibility, Stop, Touch, feasibility
from tenstack.statics.control import (
    ControlMode,
    LengthControl,
    Mode,
    TensionControl,
    control_mode,
)
from tenstack.statics.curvature import Curvature, curvature
from tenstack.statics.equilibria import EquilibriumSet, equilibria, equilibrium, kkt_residual
from tenstack.statics.failures import Failure, Reason
from tenstack.statics.loads import Compliance, CriticalLoad, compliance, critical_load
from tenstack.statics.model import ALPHA_LIMIT, StackModel, model, potential, tip_derivatives
from tenstack.statics.results import (
    ContactEvent,
    Equilibrium,
    SingularCrossing,
    SnapThrough,
    Trajectory,
    Workspace,
)
from tenstack.statics.trajectory import trajectory
from tenstack.statics.workspace import workspace

__all__ = [
    "ALPHA_LIMIT",
    "Command",
    "Compliance",
    "Contact",
    "ContactEvent",
    "ControlMode",
    "CriticalLoad",
    "Curvature",
    "Equilibrium",
    "EquilibriumSet",
    "Failure",
    "Feasibility",
    "LengthControl",
    "Mode",
    "Reason",
    "SingularCrossing",
    "SnapThrough",
    "StackModel",
    "Stop",
    "TensionControl",
    "Touch",
    "Trajectory",
    "Workspace",
    "compliance",
    "control_mode",
    "critical_load",
    "curvature",
    "equilibria",
    "equilibrium",
    "feasibility",
    "kkt_residual",
    "model",
    "potential",
    "tip_derivatives",
    "trajectory",
    "workspace",
]
