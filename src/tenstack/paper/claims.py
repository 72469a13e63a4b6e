"""The claims of the paper (section 5, the conclusions, the abstract), checked.

One function per claim, (i) to (vii). Each returns a
:class:`~tenstack.paper.results.Claim` whose verdict is computed from the
numbers (never typed in), with those numbers (its evidence) and a sentence
saying why. :func:`evaluate_claims` runs them all.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, is_dataclass
from typing import Generic, TypeVar

import numpy as np
from numpy.typing import NDArray

from tenstack.analysis.energy import HomeStability
from tenstack.model.segment import Segment
from tenstack.paper.results import (
    Claim,
    Config,
    LambdaStudy,
    SearchResults,
    StudyDesign,
    design_dict,
    verdict_of,
)

FloatArray = NDArray[np.float64]
HALF_PI = math.pi / 2
T = TypeVar("T")


# ----------------------------------------------------------------- evidence


@dataclass(frozen=True)
class _Fields:
    """Evidence whose JSON form is its fields, by name."""

    def as_dict(self) -> dict[str, object]:
        return asdict(self)


@dataclass(frozen=True)
class ByRule(Generic[T]):
    """One value per tie-breaking rule of the lambda study (JSON: rule -> value)."""

    values: Mapping[str, T]

    def __getitem__(self, rule: str) -> T:
        return self.values[rule]

    def as_dict(self) -> dict[str, object]:
        return {k: asdict(v) if is_dataclass(v) and not isinstance(v, type) else v
                for k, v in self.values.items()}


@dataclass(frozen=True)
class OptimumEvidence(_Fields):
    """Claim (i): the optimum of eq. (12) over lambda and where it is reached."""

    alpha_sing_max_min_over_lambda: float
    alpha_sing_max_max_over_lambda: float
    h1_max_in_optimal_sets: float
    h2_range_in_optimal_sets: tuple[float, float]
    h2_of_largest_l1_design: tuple[float, ...]
    l2_max_in_optimal_sets: float
    global_cross_check: float


@dataclass(frozen=True)
class Failure:
    """An optimal design that is not stable up to its singularity (claim ii)."""

    lambda_: float
    segment: Segment
    home: HomeStability
    stable_up_to_singularity: bool

    def as_dict(self) -> dict[str, object]:
        return {"lambda": self.lambda_, **design_dict(self.segment), "home": self.home,
                "stable_up_to_singularity": self.stable_up_to_singularity}


@dataclass(frozen=True)
class StabilityEvidence:
    """Claim (ii): how many optimal designs were checked; the first failures."""

    designs_checked: int
    failures: tuple[Failure, ...]
    failure_count: int

    def as_dict(self) -> dict[str, object]:
        return {"designs_checked": self.designs_checked,
                "failures": [f.as_dict() for f in self.failures],
                "failure_count": self.failure_count}


@dataclass(frozen=True)
class Spread(_Fields):
    """Claim (iii): E(alpha_sing) - E(0) over lambda."""

    min: float
    max: float
    relative_spread: float


@dataclass(frozen=True)
class Trend(_Fields):
    """Claims (iv), (v): E_t over lambda. ``decreasing_from_lambda`` is the smallest
    lambda from which E_t decreases all the way to 1 (``None``: not at the end)."""

    decreasing_everywhere: bool
    decreasing_from_lambda: float | None
    argmin_lambda: float
    E_t_first: float
    E_t_last: float
    E_t_max: float


@dataclass(frozen=True)
class AlphaRangeEvidence:
    """Claim (vi): the optimum of the grid and of differential evolution."""

    alpha_sing_max: float
    global_: float

    def as_dict(self) -> dict[str, object]:
        return {"alpha_sing_max": self.alpha_sing_max, "global": self.global_}


@dataclass(frozen=True)
class FamilyEvidence(_Fields):
    """Claim (vii): at l1 = 1 one workspace, a range of stability properties."""

    E_t_range_at_l1_1: tuple[float, float]
    delta_E_range_at_l1_1: tuple[float, float]
    E_second_derivative_home_range_at_l1_1: tuple[float, float]
    E_t_range_over_optimal_sample: tuple[float, float]
    E_t_ratio_at_l1_1: float


# ----------------------------------------------------------------- the claims


def _series(study: LambdaStudy, rule: str, value: Callable[[StudyDesign], float]
            ) -> FloatArray:
    return np.array([value(r.designs[rule]) for r in study.rows], dtype=float)


def max_alpha_is_half_pi(search: SearchResults, study: LambdaStudy, tol: float) -> Claim:
    """(i) alpha_sing = pi/2 for every lambda, with h1 = 0 and "l2 = 2" (section 5)."""
    rows = study.rows
    amax = np.array([r.alpha_sing_max for r in rows])
    all_half_pi = bool(np.all(np.abs(amax - HALF_PI) <= tol))
    h1_max = max(r.ranges["h1"][1] for r in rows)
    h2_lo = np.array([r.ranges["h2"][0] for r in rows])
    h2_tb = _series(study, "largest_l1", lambda d: d.segment.h2)
    l2_max = max(r.ranges["l2"][1] for r in rows)
    return Claim(
        "i", "5",
        "the maximum value of alpha is pi/2 and this for any value of lambda and for "
        "l2 = 2, i.e. the maximum bound, and for h1 = 0 for the minimum bound",
        OptimumEvidence(float(amax.min()), float(amax.max()), h1_max,
                        (float(h2_lo.min()), 2.0), tuple(sorted(set(h2_tb.tolist()))),
                        l2_max, search.global_.value),
        verdict_of(all_half_pi and h1_max == 0.0 and bool(np.all(h2_tb == 2.0)),
                   partly=all_half_pi),
        "reproduced with the correction h2 = 2: "
        f"alpha_sing = pi/2 is reached for every lambda (min over lambda "
        f"{amax.min():.15f}) and only with h1 = 0 (largest h1 in any optimal set: "
        f"{h1_max:g}). 'l2 = 2' cannot be meant: l2 never exceeds {l2_max:.4g} in an "
        "optimal set (l2 = lambda l1 <= (1 + lambda)/2 <= 1); the maximum bound 2 belongs "
        "to h2, so the sentence must mean h2 = 2. h2 = 2 is not forced: the optimal set "
        f"holds h2 down to {h2_lo.min():.3g}; h2 = 2 is what the largest-l1 tie-break "
        "picks (it is needed for the widest optimal segment when lambda >= 1/8).")


def optimal_designs_stable(study: LambdaStudy, cfg: Config) -> Claim:
    """(ii) every optimal design is stable up to the singularity, a local minimum of
    E at alpha = 0 (sections 5, 6)."""
    rows = study.rows
    checked, failures = 0, []
    for r in rows:
        for d in [*r.designs.values(), *r.optimal_sample]:
            checked += 1
            if d.report.home != "stable" or not d.report.stable_up_to_singularity:
                failures.append(Failure(r.lambda_, d.segment, d.report.home,
                                        d.report.stable_up_to_singularity))
    return Claim(
        "ii", "5, 6",
        "for all solutions, the energy has its maximum value for alpha_sing and has a "
        "local minimum for alpha = 0; all optimal solutions are stable up to the "
        "singularity",
        StabilityEvidence(checked, tuple(failures[:20]), len(failures)),
        verdict_of(not failures),
        f"{checked} optimal designs checked (for each of {len(rows)} values of lambda: "
        f"the {len(rows[0].designs)} designs the study picks -- one per tie-breaking rule "
        f"({', '.join(_RULE_NAMES[r] for r in study.rules)}) and the largest-l1 design of "
        f"the grid -- and {cfg.samples_per_lambda} spread over the optimal set): "
        "E''(0) > 0 and E' > 0 on (0, alpha_sing) "
        f"(k1 = k2 = {cfg.k:g}, l0 = {cfg.free_length_ratio:g} x home length); "
        f"{len(failures)} fail.")


def energy_difference_constant(study: LambdaStudy) -> Claim:
    """(iii) E(alpha_sing) - E(0) is always the same (section 5)."""
    spreads: dict[str, Spread] = {}
    for rule in study.rules:
        de = _series(study, rule, lambda d: d.delta_E)
        spreads[rule] = Spread(float(de.min()), float(de.max()),
                               float((de.max() - de.min()) / abs(de).max()))
    tb, fixed = spreads["largest_l1"], spreads["l1_equals_1"]
    return Claim(
        "iii", "5",
        "if we observe the value of E(alpha = 0) and E(alpha = pi/2), the difference "
        "is always the same",
        ByRule(spreads),
        verdict_of(tb.relative_spread < 1e-6),
        f"under the largest-l1 tie-break E(pi/2) - E(0) runs from "
        f"{tb.min:.4g} to {tb.max:.4g} "
        f"(relative spread {tb.relative_spread:.2g}); at fixed l1 = 1 from "
        f"{fixed.min:.4g} to {fixed.max:.4g}. "
        "The difference depends on lambda and on which optimal design is taken.")


def energy_trends(study: LambdaStudy) -> ByRule[Trend]:
    """E_t against lambda under each tie-breaking rule (claims iv and v)."""
    lams = np.array(study.lambdas)
    trends: dict[str, Trend] = {}
    for rule in study.rules:
        et = _series(study, rule, lambda d: d.report.total_energy)
        d = np.diff(et)
        dec = d < 0
        # the smallest lambda from which E_t decreases all the way to 1
        k = len(d)
        while k > 0 and dec[k - 1]:
            k -= 1
        trends[rule] = Trend(bool(dec.all()), float(lams[k]) if k < len(d) else None,
                             float(lams[int(np.argmin(et))]), float(et[0]), float(et[-1]),
                             float(et.max()))
    return ByRule(trends)


def _trend(t: Trend) -> str:
    if t.decreasing_everywhere:
        return "decreases everywhere"
    return (f"goes from {t.E_t_first:.4g} at lambda = 1/20 to {t.E_t_last:.4g} at "
            f"lambda = 1 (minimum at lambda = {t.argmin_lambda:.4g})")


def total_energy_decreases(study: LambdaStudy) -> Claim:
    """(iv) E_t decreases as lambda tends to 1 (section 5)."""
    iv = energy_trends(study)
    tb = iv["largest_l1"]
    clipped = [r.lambda_ for r in study.rows if r.l1_sup_clipped_by_bound]
    clipped_upto = max(clipped) if clipped else float("nan")
    return Claim(
        "iv", "5", "the total energy decreases when lambda tends to 1", iv,
        verdict_of(tb.decreasing_everywhere, partly=tb.decreasing_from_lambda is not None),
        "largest-l1 tie-break: E_t "
        + ("decreases over the whole lambda grid" if tb.decreasing_everywhere else
           f"decreases only from lambda = {tb.decreasing_from_lambda:.4g} to 1; below "
           f"it E_t rises with lambda (the widest optimal segment is clipped by the bound "
           f"l1 < 4.5 for lambda <= {clipped_upto:.4g})")
        + f"; at fixed l1 = 1 E_t {_trend(iv['l1_equals_1'])}. E_t grows with the "
        "square of the size, so the trend is that of the chosen scale, not of the "
        "taper alone.")


#: How the claims name the study's tie-breaking rules.
_RULE_NAMES = {"largest_l1": "largest l1", "l1_equals_1": "l1 = 1",
               "smallest_l1": "smallest l1"}


def _variation(study: LambdaStudy, rule: str) -> float:
    """(max - min) / max of E_t over the lambda grid under ``rule``."""
    et = _series(study, rule, lambda d: d.report.total_energy)
    return float((et.max() - et.min()) / abs(et).max())


#: A relative variation of E_t over the lambda grid below which the curve is
#: called flat and its argmin not named (0.1 %: no figure of the paper's size
#: shows it; the quadratures are good to 1e-12, so the argmin is still computed).
FLAT = 1e-3


def _least(study: LambdaStudy, rule: str, at: float) -> str:
    var = _variation(study, rule)
    if var < FLAT:
        return (f"{_RULE_NAMES[rule]}: flat (E_t varies by {var:.1g} of its size over the "
                "grid: no meaningful minimum)")
    return f"{_RULE_NAMES[rule]}: at lambda = {at:.4g}"


def total_energy_minimal_at_1(study: LambdaStudy) -> Claim:
    """(v) E_t is minimal at lambda = 1 (section 6)."""
    iv = energy_trends(study)
    argmin = ByRule({rule: iv[rule].argmin_lambda for rule in study.rules})
    # "minimal at lambda = 1" must hold whichever optimal design is taken; it is
    # only partly reproduced when it holds for one tie-breaking rule alone.
    return Claim(
        "v", "6", "when lambda = 1, the total energy in a module is minimal", argmin,
        verdict_of(all(a == 1.0 for a in argmin.values.values()),
                   partly=any(a == 1.0 for a in argmin.values.values())),
        "least E_t over the lambda grid: "
        + "; ".join(_least(study, rule, argmin[rule]) for rule in study.rules)
        + ". Whether E_t is least at lambda = 1 depends on which optimal design "
        "stands for each lambda.")


def alpha_range_half_pi(search: SearchResults, tol: float) -> Claim:
    """(vi) alpha can vary between -pi/2 and pi/2 (conclusions, section 6)."""
    best, glob = search.grid.best_value, search.global_.value
    return Claim(
        "vi", "6", "the angle alpha can vary between -pi/2 and pi/2",
        AlphaRangeEvidence(best, glob),
        verdict_of(abs(best - HALF_PI) <= tol and abs(glob - HALF_PI) <= 1e-6),
        "alpha_sing <= pi/2 for every design (eq. 9 changes sign on [-pi/2, 0]); the "
        "grid and differential evolution both reach it.")


def same_workspace_different_stability(study: LambdaStudy) -> Claim:
    """(vii) the abstract: the same workspace for different stability properties.

    At one size (l1 = 1), so that the spread is not just the square of the scale.
    """
    et1 = _series(study, "l1_equals_1", lambda d: d.report.total_energy)
    de1 = _series(study, "l1_equals_1", lambda d: d.delta_E)
    d2 = _series(study, "l1_equals_1", lambda d: d.report.E_second_derivative_home)
    et_opt = [d.report.total_energy for r in study.rows for d in r.optimal_sample]
    ratio = float(et1.max() / et1.min())
    return Claim(
        "vii", "abstract",
        "a family of mechanisms that can generate the same workspace for different "
        "stability properties",
        FamilyEvidence((float(et1.min()), float(et1.max())),
                       (float(de1.min()), float(de1.max())),
                       (float(d2.min()), float(d2.max())),
                       (min(et_opt), max(et_opt)), ratio),
        verdict_of(ratio > 1.01),
        f"with l1 = 1, h1 = h3 = 0, h2 = 2 every lambda gives alpha_sing = pi/2, while "
        f"E_t runs from {et1.min():.4g} to {et1.max():.4g}, E(pi/2) - E(0) from "
        f"{de1.min():.4g} to {de1.max():.4g} and the home stiffness E''(0) from "
        f"{d2.min():.4g} to {d2.max():.4g}.")


def evaluate_claims(search: SearchResults, study: LambdaStudy, cfg: Config
                    ) -> tuple[Claim, ...]:
    """Claims (i)-(vii) of section 5, the conclusions and the abstract, in order."""
    return (
        max_alpha_is_half_pi(search, study, cfg.tol),
        optimal_designs_stable(study, cfg),
        energy_difference_constant(study),
        total_energy_decreases(study),
        total_energy_minimal_at_1(study),
        alpha_range_half_pi(search, cfg.tol),
        same_workspace_different_stability(study),
    )


__all__ = [
    "ByRule",
    "Trend",
    "alpha_range_half_pi",
    "energy_difference_constant",
    "energy_trends",
    "evaluate_claims",
    "max_alpha_is_half_pi",
    "optimal_designs_stable",
    "same_workspace_different_stability",
    "total_energy_decreases",
    "total_energy_minimal_at_1",
]
