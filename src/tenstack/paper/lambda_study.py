"""Section 5, Fig. 4: the optimal designs of eq. (12) for each taper lambda.

For each lambda, the (h1, h2, l1) grid over the bounds of eq. (13) gives the
optimal set (alpha_sing = pi/2); its l1 band, refined at the upper edge by
bisection, is compared with the closed form; the designs chosen by each
tie-breaking rule and a spread of the optimal set have their stability
(section 4) computed.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import IntegrationWarning

from tenstack.analysis.energy import energy_report
from tenstack.batch.alpha_sing import alpha_sing
from tenstack.design.optimize import grid_search, tie_break
from tenstack.design.space import Axis, DesignSpace, paper_space
from tenstack.model.segment import PARAMETERS, Segment
from tenstack.model.springs import Springs
from tenstack.paper.results import Config, LambdaStudy, StudyDesign, StudyRow

FloatArray = NDArray[np.float64]
HALF_PI = math.pi / 2

#: Tie-breaking rules of the lambda study: name -> description.
STUDY_RULES: Mapping[str, str] = {
    "largest_l1": "largest l1 reaching the optimum (band edge refined by bisection; then "
                  "largest h2, then smallest h1)",
    "l1_equals_1": "l1 = 1 (scale fixed), h1 = 0, h2 = 2: shape only, E_t comparable",
    "smallest_l1": "smallest l1 reaching the optimum (then largest h2, smallest h1)",
}
SMALLEST_L1: tuple[tuple[str, str], ...] = (("l1", "min"), ("h2", "max"), ("h1", "min"))


def _study_space(lam: float, pts: tuple[int, int, int]) -> DesignSpace:
    base = paper_space({"h1": pts[0], "h2": pts[1], "l1": pts[2], "lambda": 2})
    return base.with_axis(Axis.fixed("lambda", lam))


def _sup_l1(lam: FloatArray, lo: FloatArray, hi: FloatArray, tol: float) -> FloatArray:
    """Largest l1 in [lo, hi] with alpha_sing >= pi/2 - tol at h1 = h3 = 0, h2 = 2.

    Bisection on the batch kernel; ``lo`` reaches the optimum, ``hi`` does not.
    """
    lo, hi = lo.copy(), hi.copy()
    zero, two = np.zeros_like(lam), np.full_like(lam, 2.0)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        ok = alpha_sing(zero, two, zero, mid, lam * mid) >= HALF_PI - tol
        lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
    return lo


def study_design(segment: Segment, springs: Springs) -> StudyDesign:
    """A design of the study with its energy report (section 4)."""
    rep = energy_report(segment, springs)
    return StudyDesign(segment, rep, rep.E_sing - rep.E_home)


def _optimal_segment(values: Mapping[str, float]) -> Segment:
    return Segment(*(float(values[p]) for p in PARAMETERS))


def lambda_study(cfg: Config, springs: Springs,
                 progress: Callable[[int, int], None] | None = None) -> LambdaStudy:
    """Fig. 4: for each lambda, the optimal set, l1(lambda), l2(lambda), stability.

    QUADPACK warns near designs whose cable length reaches 0 at the singular
    end; the energy is still right there (see the tests). The warnings are
    counted in ``quadrature_warnings``, not printed.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", IntegrationWarning)
        lams, rows, step, sets = _study(cfg, springs, progress)
    h1, h2, l1 = cfg.study_points
    return LambdaStudy(tuple(float(x) for x in lams), rows, STUDY_RULES, (h1, h2, l1), step,
                       len(caught), sets)


def _study(cfg: Config, springs: Springs, progress: Callable[[int, int], None] | None
           ) -> tuple[FloatArray, tuple[StudyRow, ...], float,
                      tuple[Mapping[str, FloatArray], ...]]:
    lams = np.linspace(1 / 20, 1, cfg.lambdas)
    l1_axis = paper_space({"h1": 2, "h2": 2, "l1": cfg.study_points[2], "lambda": 2}) \
        .axis("l1").values()
    step = float(l1_axis[1] - l1_axis[0])
    steps = 2 * len(lams)
    searches = []
    for i, lam in enumerate(lams):
        r = grid_search(_study_space(float(lam), cfg.study_points), tol=cfg.tol,
                        chunk_size=cfg.chunk_size, keep=10**7)
        if not r.success:
            raise RuntimeError(f"lambda study failed at lambda = {lam}: {r.reason}")
        searches.append(r)
        if progress is not None:
            progress(i + 1, steps)
    # l1 band: grid values of the optimal set, its upper edge refined by bisection
    # between the largest optimal grid l1 and the next grid point (all lambdas at once)
    top = np.array([r.ranges["l1"][1] for r in searches])
    clipped = top >= l1_axis[-1]
    sup = _sup_l1(lams, top, top + step, cfg.tol)
    rows: list[StudyRow] = []
    for i, (lam_, r) in enumerate(zip(lams, searches, strict=True)):
        lam = float(lam_)
        opt = r.optimal
        # largest l1: the refined edge (only h2 = 2 reaches it); where the edge is the
        # open bound l1 < 4.5, the largest grid l1 (4.5 itself is not allowed)
        s_i = float(sup[i])
        edge = _optimal_segment(r.best) if clipped[i] else Segment(0.0, 2.0, 0.0, s_i, lam * s_i)
        smallest = tie_break(opt, SMALLEST_L1)
        chosen = {
            "largest_l1": edge,
            "largest_l1_grid": _optimal_segment(r.best),
            "smallest_l1": _optimal_segment({p: opt[p][smallest] for p in PARAMETERS}),
            "l1_equals_1": Segment(0.0, 2.0, 0.0, 1.0, lam),
        }
        designs = {name: study_design(seg, springs) for name, seg in chosen.items()}
        # claim (ii) on a spread of the optimal set, not just the chosen designs
        pick = np.unique(np.linspace(0, r.optimal_count - 1,
                                     min(cfg.samples_per_lambda, r.optimal_count)).astype(int))
        sample = tuple(study_design(_optimal_segment({p: float(opt[p][j]) for p in PARAMETERS}),
                                    springs) for j in pick)
        rows.append(StudyRow(
            lambda_=lam, alpha_sing_max=float(r.best_value), optimal_count=r.optimal_count,
            ranges=dict(r.ranges), l1_grid_min=r.ranges["l1"][0], l1_grid_max=r.ranges["l1"][1],
            l1_sup=4.5 if clipped[i] else s_i, l1_sup_clipped_by_bound=bool(clipped[i]),
            # the closed-form edge of the band: h2 = 2 >= 4 lambda l1 / (1 + lambda)
            l1_sup_closed_form=min(4.5, (1 + lam) / (2 * lam)),
            designs=designs,
            optimal_sample=sample))
        if progress is not None:
            progress(len(lams) + i + 1, steps)
    return lams, tuple(rows), step, tuple(r.optimal for r in searches)


__all__ = ["STUDY_RULES", "lambda_study", "study_design"]
