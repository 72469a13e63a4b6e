"""The typed results of the contact study (:mod:`tenstack.paper.contact_study`).

Frozen dataclasses with their JSON form (``as_dict``, the key names of the
``contact`` section of ``results.json``); angles in radians.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from tenstack.analysis.contact import ContactAngle
from tenstack.analysis.energy import EnergyReport
from tenstack.design.search_results import GlobalResult
from tenstack.model.segment import PARAMETERS, Segment

#: The realistic clearance of the contact study, in the paper's length units.
CLEARANCE = 0.05
#: Why that clearance (the report says it).
CLEARANCE_BASIS = (
    "a laparoscopic stapler passes a 12 mm trocar; with the base plate of the paper's "
    "examples (2 l1 = 2) across that diameter one length unit is 6 mm, and a segment "
    "h2 = 2 long is 12 mm; stainless plates and links 0.3 mm thick keep their centre "
    "lines 0.3 mm = 0.05 units apart when they touch (half a thickness each side)")


def _design(segment: Segment) -> dict[str, float]:
    return dict(zip(PARAMETERS, segment.params, strict=True))


def contact_dict(c: ContactAngle) -> dict[str, object]:
    """A certified first contact as JSON: alpha_contact, its enclosure, what touches."""
    return {"alpha_contact": c.alpha, "interval": list(c.interval),
            "bodies": [b for b in c.bodies if b], "feature": c.feature, "point": list(c.point)}


@dataclass(frozen=True)
class RootPose:
    """A root of eq. (9) of the unit design (eq. 10) read as a pose.

    ``zero_length``: the cable piece a1d1 has length 0 there (d1 on a1, rho1
    below 1e-12); ``gap`` (:func:`tenstack.analysis.contact.pose_gap`), and
    whether the pose is feasible, |alpha| <= alpha_contact.
    """

    alpha: float
    rho1: float
    rho2: float
    zero_length: bool
    gap: float
    gap_feature: str
    feasible: bool

    def as_dict(self) -> dict[str, object]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class UnitDesignContact:
    """Section 3's example h1 = h2 = h3 = l1 = l2 = 1 and its first contact.

    ``zero_length`` lists (alpha, multiplicity) of every pose with rho1 = 0
    (the direct kinematics for length 0, certified); ``holds``: the roots
    1.1468 and -2.7176 of eq. (10) are exactly those poses, and the first one
    is the first contact (``contact``, clearance 0).
    """

    segment: Segment
    alpha_sing: float
    contact: ContactAngle
    roots: tuple[RootPose, ...]
    zero_length: tuple[tuple[float, int], ...]
    holds: bool
    statement: str

    def as_dict(self) -> dict[str, object]:
        return {"design": _design(self.segment), "alpha_sing": self.alpha_sing,
                "contact": contact_dict(self.contact),
                "roots": [r.as_dict() for r in self.roots],
                "zero_length_poses": [list(z) for z in self.zero_length],
                "holds": self.holds, "statement": self.statement}


@dataclass(frozen=True)
class OptimumContact:
    """Section 5's optimum alpha_sing = pi/2 (h1 = 0) and the first contact.

    ``checked`` designs of the lambda study's optimal sets by the batch kernel
    (``uncut`` of them with alpha_contact >= alpha_sing at clearance 0), and
    the widest optimal grid design of each lambda by the certified route
    (``certified``: lambda -> first contact).
    """

    checked: int
    uncut: int
    certified: Mapping[float, ContactAngle]
    holds: bool
    statement: str

    def as_dict(self) -> dict[str, object]:
        return {"checked": self.checked, "uncut": self.uncut,
                "certified": [{"lambda": lam, **contact_dict(c)}
                              for lam, c in self.certified.items()],
                "holds": self.holds, "statement": self.statement}


@dataclass(frozen=True)
class ContactSearch:
    """Eq. (12) on the usable range over the grid of eq. (13), at one clearance.

    ``best_value`` (batch kernel) and the ``optimal_count`` designs within the
    tolerance of it, their ``ranges``, out of ``evaluated``; ``global_`` the
    differential evolution cross-check.
    """

    clearance: float
    best_value: float
    optimal_count: int
    ranges: Mapping[str, tuple[float, float]]
    evaluated: int
    global_: GlobalResult

    def as_dict(self) -> dict[str, object]:
        return {"clearance": self.clearance, "best_value": self.best_value,
                "optimal_count": self.optimal_count, "evaluated": self.evaluated,
                "ranges": {k: list(v) for k, v in self.ranges.items()},
                "global": self.global_.to_dict()}


@dataclass(frozen=True)
class ContactRow:
    """One lambda of the study on the usable range, at each clearance (keys ``"0"`` ...).

    Per clearance: ``usable_max`` (the optimum, batch kernel), ``optimal_count``
    and ``ranges`` of the optimal set on the lambda study's grid, ``l1_sup``
    its upper edge at h1 = h3 = 0, h2 = 2 (without clearance the lambda study's
    bisection; with, the closed form, ``edge_checked`` on both sides),
    ``l1_sup_closed_form``; ``widest`` the widest optimal design and its energy
    report (section 4), ``widest_usable`` its usable range; ``paper_designs_usable``:
    the usable range of the lambda study's chosen designs (Fig. 4) at each clearance.
    """

    lambda_: float
    usable_max: Mapping[str, float]
    optimal_count: Mapping[str, int]
    ranges: Mapping[str, Mapping[str, tuple[float, float]]]
    l1_sup: Mapping[str, float]
    l1_sup_closed_form: Mapping[str, float]
    edge_checked: Mapping[str, bool]
    widest: Mapping[str, EnergyReport]
    widest_design: Mapping[str, Segment]
    widest_usable: Mapping[str, float]
    paper_designs_usable: Mapping[str, Mapping[str, float]]

    def as_dict(self) -> dict[str, object]:
        return {"lambda": self.lambda_, "usable_max": dict(self.usable_max),
                "optimal_count": dict(self.optimal_count),
                "ranges": {c: {k: list(v) for k, v in r.items()} for c, r in self.ranges.items()},
                "l1_sup": dict(self.l1_sup), "l1_sup_closed_form": dict(self.l1_sup_closed_form),
                "edge_checked": dict(self.edge_checked),
                "widest": {c: {**_design(self.widest_design[c]), **r.to_dict(),
                               "usable_range": self.widest_usable[c]}
                           for c, r in self.widest.items()},
                "paper_designs_usable": {c: dict(v) for c, v in self.paper_designs_usable.items()}}


@dataclass(frozen=True)
class ContactStudy:
    """What contact between the bodies means for the paper (the report's own section).

    ``clearance`` is the realistic clearance (``basis`` says why), compared
    with 0; ``findings`` are the computed sentences of the report.
    """

    clearance: float
    basis: str
    unit_design: UnitDesignContact
    optimum: OptimumContact
    searches: tuple[ContactSearch, ...]
    rows: tuple[ContactRow, ...]
    findings: tuple[str, ...]

    def as_dict(self) -> dict[str, object]:
        return {"clearance": self.clearance, "clearance_basis": self.basis,
                "unit_design": self.unit_design.as_dict(), "optimum": self.optimum.as_dict(),
                "searches": [s.as_dict() for s in self.searches],
                "lambda_study": [r.as_dict() for r in self.rows],
                "findings": list(self.findings)}


__all__ = [
    "CLEARANCE",
    "CLEARANCE_BASIS",
    "ContactRow",
    "ContactSearch",
    "ContactStudy",
    "OptimumContact",
    "RootPose",
    "UnitDesignContact",
    "contact_dict",
]
