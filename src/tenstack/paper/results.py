"""The results of the reproduction, typed: frozen dataclasses and their JSON form.

Everything :func:`tenstack.paper.reproduce.compute` finds is one
:class:`PaperResults`. The modules of :mod:`tenstack.paper` hand these objects
to each other; only :meth:`PaperResults.as_dict`, at the file boundary
(``results.json``), turns them into plain JSON values. Every ``as_dict`` keeps
the key names of ``results.json`` (the JSON contract), so a key whose name is
a Python keyword (``lambda``, ``global``) lives in a field with a trailing
underscore.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Literal, Protocol, cast

import numpy as np
from numpy.typing import NDArray

from tenstack.analysis.energy import EnergyReport, HomeStability
from tenstack.design.optimize import GlobalResult, GridResult
from tenstack.io.jsonio import json_ready
from tenstack.model.segment import PARAMETERS, Segment
from tenstack.model.springs import Springs
from tenstack.paper.contact_results import CLEARANCE, ContactStudy

#: The verdict on a claim or an equation, always computed from the numbers.
Verdict = Literal["reproduced", "partly", "differs"]

UNITS = "lengths as given, angles in radians, k = 1"


def verdict_of(ok: bool, partly: bool = False) -> Verdict:
    """``reproduced`` if ``ok``, else ``partly`` if ``partly``, else ``differs``."""
    return "reproduced" if ok else ("partly" if partly else "differs")


def design_dict(segment: Segment) -> dict[str, float]:
    """h1, h2, h3, l1, l2 of a segment, by name (the JSON form of a design)."""
    return dict(zip(PARAMETERS, segment.params, strict=True))


@dataclass(frozen=True)
class Config:
    """What :func:`~tenstack.paper.reproduce.compute` does; the defaults are the
    paper's set-up (section 5).

    ``grid_points`` per axis for the 4-D search over (h1, h2, l1, lambda);
    the lambda study uses ``lambdas`` values of lambda, each with its own
    (h1, h2, l1) grid of ``study_points``; ``samples_per_lambda`` optimal
    designs per lambda have their stability checked besides the tie-broken one.
    ``clearance`` is the bodies' clearance of the contact study (section 5
    redone on the usable range), in the paper's length units.
    """

    grid_points: int = 41
    lambdas: int = 39
    study_points: tuple[int, int, int] = (11, 41, 451)
    samples_per_lambda: int = 12
    tol: float = 1e-6
    seed: int = 0
    k: float = 1.0
    free_length_ratio: float = 0.4
    figures: bool = True
    chunk_size: int = 1 << 20
    clearance: float = CLEARANCE

    def __post_init__(self) -> None:
        for name in ("grid_points", "lambdas", "samples_per_lambda"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 2:
                raise ValueError(f"{name} must be an integer >= 2, got {v!r}")
        if len(self.study_points) != 3 or min(self.study_points) < 2:
            raise ValueError(f"study_points must be three integers >= 2, "
                             f"got {self.study_points!r}")
        if not (math.isfinite(self.tol) and self.tol > 0):
            raise ValueError(f"tol must be finite and > 0, got {self.tol!r}")
        if not (math.isfinite(self.clearance) and self.clearance > 0):
            raise ValueError(f"clearance must be finite and > 0, got {self.clearance!r}")

    @property
    def springs(self) -> Springs:
        """k1 = k2 = ``k``, free length ``free_length_ratio`` x home length (section 4)."""
        return Springs(self.k, self.k, free_length_ratio=self.free_length_ratio)


# ----------------------------------------------------------------- sections 2-4


@dataclass(frozen=True)
class EquationCheck:
    """One equation of the paper, as printed, against the model.

    ``computed`` is the model's value where the equation states one (eqs. 10,
    12, 13); ``None`` means the model itself (reported as "model").
    ``global_`` is the differential-evolution optimum (eq. 12 only).
    """

    equation: str
    statement: str
    max_relative_error: float | None
    paper_value: str | tuple[float, ...]
    verdict: Verdict
    note: str = ""
    computed: str | tuple[float, ...] | None = None
    global_: float | None = None

    @property
    def number(self) -> int:
        """The equation number: 9 for "(9)"."""
        return int(self.equation.strip("()"))

    def as_dict(self) -> dict[str, object]:
        out: dict[str, object] = {
            "equation": self.equation, "statement": self.statement,
            "max_relative_error": self.max_relative_error, "paper_value": self.paper_value,
            "verdict": self.verdict, "note": self.note}
        if self.computed is not None:
            out["computed"] = self.computed
        if self.global_ is not None:
            out["global"] = self.global_
        return out


@dataclass(frozen=True)
class SingularExample:
    """Eq. (10): the singular angles of loop 1 of h1 = h2 = h3 = l1 = l2 = 1 (section 3)."""

    segment: Segment
    paper_loop1: tuple[float, ...]
    computed_loop1: tuple[float, ...]
    computed_loop2: tuple[float, ...]
    max_abs_error: float
    alpha_sing: float
    two_nearest_home: tuple[float, ...]
    verdict: Verdict

    def as_dict(self) -> dict[str, object]:
        return {"design": design_dict(self.segment), "paper_loop1": self.paper_loop1,
                "computed_loop1": self.computed_loop1, "computed_loop2": self.computed_loop2,
                "max_abs_error": self.max_abs_error, "alpha_sing": self.alpha_sing,
                "two_nearest_home": self.two_nearest_home, "verdict": self.verdict}


@dataclass(frozen=True)
class EnergyExample:
    """One of the two examples of section 4 (Fig. 3): its energy report and the
    home stability the paper states."""

    segment: Segment
    report: EnergyReport
    paper_home: HomeStability
    verdict: Verdict

    def as_dict(self) -> dict[str, object]:
        return {"design": design_dict(self.segment), **self.report.to_dict(),
                "paper_home": self.paper_home, "verdict": self.verdict}


# ----------------------------------------------------------------- section 5


@dataclass(frozen=True)
class SearchResults:
    """Eq. (12) over the bounds of eq. (13): the grid and differential evolution."""

    grid: GridResult
    global_: GlobalResult
    space_description: str
    agree: bool

    def as_dict(self) -> dict[str, object]:
        return {"grid": self.grid.to_dict(), "global": self.global_.to_dict(),
                "space_description": self.space_description, "agree": self.agree}


@dataclass(frozen=True)
class StudyDesign:
    """One design of the lambda study and its energy report (section 4);
    ``delta_E`` is E(alpha_sing) - E(0)."""

    segment: Segment
    report: EnergyReport
    delta_E: float

    def as_dict(self) -> dict[str, object]:
        return {**design_dict(self.segment), **self.report.to_dict(), "delta_E": self.delta_E}

    def brief_dict(self) -> dict[str, object]:
        """The fields ``results.json`` lists for a sampled optimal design."""
        r = self.report
        return {**design_dict(self.segment), "alpha_sing": r.alpha_sing, "home": r.home,
                "stable_up_to_singularity": r.stable_up_to_singularity,
                "delta_E": self.delta_E, "total_energy": r.total_energy}


@dataclass(frozen=True)
class StudyRow:
    """One lambda of the study (Fig. 4): the optimal set and its chosen designs.

    ``designs`` maps each tie-breaking rule (and ``largest_l1_grid``, the
    largest l1 of the grid itself) to its design; ``optimal_sample`` is a
    spread of the optimal set, for claim (ii).
    """

    lambda_: float
    alpha_sing_max: float
    optimal_count: int
    ranges: Mapping[str, tuple[float, float]]
    l1_grid_min: float
    l1_grid_max: float
    l1_sup: float
    l1_sup_clipped_by_bound: bool
    l1_sup_closed_form: float
    designs: Mapping[str, StudyDesign]
    optimal_sample: tuple[StudyDesign, ...]

    def as_dict(self) -> dict[str, object]:
        return {
            "lambda": self.lambda_, "alpha_sing_max": self.alpha_sing_max,
            "optimal_count": self.optimal_count,
            "ranges": {k: list(v) for k, v in self.ranges.items()},
            "l1_grid_min": self.l1_grid_min, "l1_grid_max": self.l1_grid_max,
            "l1_sup": self.l1_sup, "l1_sup_clipped_by_bound": self.l1_sup_clipped_by_bound,
            "l1_sup_closed_form": self.l1_sup_closed_form,
            "designs": {k: d.as_dict() for k, d in self.designs.items()},
            "optimal_sample": [d.brief_dict() for d in self.optimal_sample]}


@dataclass(frozen=True)
class LambdaStudy:
    """Section 5, Fig. 4: one :class:`StudyRow` per lambda.

    ``rules`` names and describes the tie-breaking rules; ``study_points`` is
    the (h1, h2, l1) grid of each lambda; ``quadrature_warnings`` counts the
    warnings QUADPACK gave on the way (kept, not printed).
    """

    lambdas: tuple[float, ...]
    rows: tuple[StudyRow, ...]
    rules: Mapping[str, str]
    study_points: tuple[int, int, int]
    l1_grid_step: float
    quadrature_warnings: int
    #: each lambda's optimal set (columns of the grid search; not written out)
    optimal_sets: tuple[Mapping[str, NDArray[np.float64]], ...] = field(
        default=(), repr=False, compare=False)

    def as_dict(self) -> dict[str, object]:
        h1, h2, l1 = self.study_points
        return {"lambdas": list(self.lambdas), "rows": [r.as_dict() for r in self.rows],
                "rules": dict(self.rules), "study_points": {"h1": h1, "h2": h2, "l1": l1},
                "l1_grid_step": self.l1_grid_step,
                "quadrature_warnings": self.quadrature_warnings}


# ----------------------------------------------------------------- claims


class Evidence(Protocol):
    """The numbers behind a claim's verdict (:mod:`tenstack.paper.claims`)."""

    def as_dict(self) -> dict[str, object]: ...


@dataclass(frozen=True)
class Claim:
    """One claim of the paper: where it is, what it says, the numbers, the verdict.

    ``note`` says, where it does, how the claim's meaning changes when the
    bodies may not pass through each other (the contact study); it never
    touches the verdict.
    """

    id: str
    section: str
    paper: str
    computed: Evidence
    verdict: Verdict
    why: str
    note: str = ""

    def as_dict(self) -> dict[str, object]:
        out: dict[str, object] = {
            "id": self.id, "section": self.section, "paper": self.paper,
            "computed": self.computed.as_dict(), "verdict": self.verdict, "why": self.why}
        if self.note:
            out["note"] = self.note
        return out


# ----------------------------------------------------------------- everything


@dataclass(frozen=True)
class PaperResults:
    """Every number of the reproduction (radians)."""

    version: str
    config: Config
    equations: tuple[EquationCheck, ...]
    singular_example: SingularExample
    energy_examples: Mapping[str, EnergyExample]
    search: SearchResults
    lambda_study: LambdaStudy
    claims: tuple[Claim, ...]
    contact: ContactStudy

    def as_dict(self) -> dict[str, object]:
        """The JSON form (``results.json``): plain values, NaN and inf as null."""
        return cast(dict[str, object], json_ready({
            "tenstack": self.version, "config": asdict(self.config), "units": UNITS,
            "equations": [e.as_dict() for e in self.equations],
            "singular_example": self.singular_example.as_dict(),
            "energy_examples": {k: e.as_dict() for k, e in self.energy_examples.items()},
            "search": self.search.as_dict(), "lambda_study": self.lambda_study.as_dict(),
            "claims": [c.as_dict() for c in self.claims],
            "contact": self.contact.as_dict(),
        }))


__all__ = [
    "UNITS",
    "Claim",
    "Config",
    "EnergyExample",
    "EquationCheck",
    "Evidence",
    "LambdaStudy",
    "PaperResults",
    "SearchResults",
    "SingularExample",
    "StudyDesign",
    "StudyRow",
    "Verdict",
    "design_dict",
    "verdict_of",
]
