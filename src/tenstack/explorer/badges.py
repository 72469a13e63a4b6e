"""The verdict badge of an equilibrium, as a pure function of the statics' result.

Four verdicts, in the order they are decided:

* **no feasible equilibrium** -- the statics found none (its reason is
  given), or the pose found cannot be taken: a stop crossed or bodies through
  each other (``feasible`` of :class:`~tenstack.statics.Equilibrium`);
* **unstable** -- the (reduced) Hessian is not positive definite (section 4,
  :mod:`tenstack.statics.stability`), in contact or not;
* **stable in contact** -- stable, with bodies touching: they are named,
  e.g. "A spine on base plate" (:class:`~tenstack.statics.Contact`);
* **stable** -- stable and free of contact.

Nothing here knows Dash or plotly; the page takes the badge's ``text`` and its
``kind`` (the colour, :func:`tenstack.explorer.layout.badge_class`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from tenstack.model.stack import segment_names
from tenstack.statics.contacts import Contact
from tenstack.statics.results import Equilibrium, Trajectory

BadgeKind = Literal["stable", "contact", "unstable", "infeasible"]
#: The contacts a badge names before it says "and N more".
NAMED_CONTACTS = 3


@dataclass(frozen=True)
class Badge:
    """What the verdict badge says (``text``) and which of the four verdicts it is."""

    kind: BadgeKind
    text: str

    @property
    def stable(self) -> bool:
        """Whether the badge reports a stable, feasible equilibrium (in contact or not)."""
        return self.kind in ("stable", "contact")


def body_label(name: str) -> str:
    """A body of :mod:`tenstack.kinematics.bodies` for people: "base" is the base plate."""
    return "base plate" if name == "base" else name


def _height(name: str, order: Sequence[str]) -> tuple[int, int]:
    """Where a body sits in the stack: base lowest, then each segment's spine, its plate."""
    if name == "base":
        return (-1, 0)
    letter, _, part = name.partition(" ")
    return (order.index(letter) if letter in order else len(order), part == "plate")


def contact_label(contact: Contact) -> str:
    """"X on Y": the body higher in the stack named first (it came down onto the other)."""
    a, b = contact.bodies
    order = segment_names(26)
    upper, lower = sorted((a, b), key=lambda n: _height(n, order), reverse=True)
    return f"{body_label(upper)} on {body_label(lower)}"


def contacts_text(contacts: Sequence[Contact]) -> str:
    """The touching bodies, each pair once, in the statics' order (at most a few named)."""
    pairs = list(dict.fromkeys(contact_label(c) for c in contacts))
    shown = ", ".join(pairs[:NAMED_CONTACTS])
    more = len(pairs) - NAMED_CONTACTS
    return shown + (f" and {more} more" if more > 0 else "")


def badge(success: bool, stable: bool, feasible: bool, contacts: Sequence[Contact],
          reason: str = "") -> Badge:
    """The badge of one result of :mod:`tenstack.statics` (see the module's four verdicts)."""
    if not success:
        return Badge("infeasible", f"no feasible equilibrium: {reason or 'none found'}")
    if not feasible:
        return Badge("infeasible", "no feasible equilibrium: the pose found crosses a stop "
                     "or puts bodies through each other")
    where = f" ({contacts_text(contacts)})" if contacts else ""
    if not stable:
        return Badge("unstable", f"unstable equilibrium{' in contact' if contacts else ''}"
                     f"{where}")
    if contacts:
        return Badge("contact", f"stable in contact: {contacts_text(contacts)}")
    return Badge("stable", "stable equilibrium")


def equilibrium_badge(eq: Equilibrium) -> Badge:
    """The badge of :func:`tenstack.statics.equilibrium`'s result."""
    return badge(eq.success, eq.stable, eq.feasible, eq.contacts, eq.reason)


def trajectory_badge(traj: Trajectory, step: int = -1) -> Badge:
    """The badge of the equilibrium at command ``step`` of a trajectory (default: the last)."""
    if not bool(traj.ok[step]):
        return badge(False, False, False, (), traj.reason)
    return badge(True, bool(traj.stable[step]), bool(traj.feasible[step]),
                 traj.contacts[step] if traj.contacts else ())


__all__ = ["Badge", "BadgeKind", "badge", "body_label", "contact_label", "contacts_text",
           "equilibrium_badge", "trajectory_badge"]
