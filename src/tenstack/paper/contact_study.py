"""Contact between the bodies: what it means for the paper, computed.

The paper lets a segment bend until its singularity (section 3) and
optimises that travel (section 5, eq. 12). A real segment also stops where
two of its bodies touch (:mod:`tenstack.analysis.contact`). This module
recomputes, from the certified and batch contact routes:

* the unit design of section 3: its roots 1.1468 and -2.7176 of eq. (10) are
  the poses where the cable piece a1d1 has length 0 (d1 on a1), and the first
  is its first contact;
* the optimum alpha_sing = pi/2 of section 5 (h1 = 0): alpha_contact = pi/2
  exactly there -- the spine lies flat on the base plate;
* section 5 again on the usable range min(alpha_sing, alpha_contact), without
  clearance and with :data:`CLEARANCE`, over the bounds of eq. (13) (grid and
  differential evolution) and for each lambda of the lambda study (Fig. 5).

The lambda part reads each lambda's optimal set of eq. (12): the usable range
never exceeds alpha_sing <= pi/2, so when a design of that set keeps pi/2 the
optimal set of the usable range is exactly its designs that keep pi/2 (a
lambda where none does is searched on its whole grid).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from tenstack.analysis.contact import ContactAngle, alpha_contact, pose_gap
from tenstack.batch.alpha_contact import usable_range, usable_range_certified
from tenstack.design.optimize import GridResult, global_search, grid_search
from tenstack.model.segment import PARAMETERS, Segment
from tenstack.model.springs import Springs
from tenstack.paper.contact_results import (
    CLEARANCE_BASIS,
    ContactRow,
    ContactSearch,
    ContactStudy,
    OptimumContact,
    RootPose,
    UnitDesignContact,
)
from tenstack.paper.lambda_study import _study_space, study_design
from tenstack.paper.results import Claim, Config, LambdaStudy, SingularExample, StudyDesign

FloatArray = NDArray[np.float64]
HALF_PI = math.pi / 2


def _key(c: float) -> str:
    return f"{c:g}"


def unit_design(example: SingularExample) -> UnitDesignContact:
    """Section 3's example: the roots of eq. (10) as poses, and the first contact."""
    seg = example.segment
    contact = alpha_contact(seg)
    zero = tuple((s.alpha, s.multiplicity) for s in seg.direct(0.0, loop=1))
    roots = []
    for a in example.computed_loop1:
        g = pose_gap(seg, a)
        r1 = float(seg.rho(a, 1))
        roots.append(RootPose(a, r1, float(seg.rho(a, 2)), r1 < 1e-12, g.gap, g.feature,
                              abs(a) <= contact.alpha))
    zl = [r for r in roots if r.zero_length]
    on_zero = all(any(abs(r.alpha - z) < 1e-12 for z, _m in zero) for r in zl)
    first = min(zl, key=lambda r: abs(r.alpha)) if zl else None
    holds = (len(zl) == 2 and on_zero and first is not None
             and abs(first.alpha - contact.alpha) <= 1e-15
             and set(contact.feature.split(" on ")) == {"a1", "d1"})
    far = max(zl, key=lambda r: abs(r.alpha)) if zl else None
    statement = (
        "The roots " + " and ".join(f"{r.alpha:.4f}" for r in zl) + " of eq. (10) are the "
        "poses where d1 lies on a1: rho1 = 0 there (" + ", ".join(
            f"{r.rho1:.1e}" for r in zl) + "), double roots of rho1^2 (the direct kinematics "
        "for length 0 gives exactly " + ", ".join(f"{z:.4f} (multiplicity {m})" for z, m in zero)
        + "), hence roots of d(rho1^2)/d alpha = 2 rho1 rho1' -- poses where the cable piece "
        "a1d1 has zero length, not two assembly modes meeting."
        + (f" {first.alpha:.4f} is the unit design's first contact (the plate's corner d1 "
           f"lands on a1, alpha_contact = {contact.alpha:.15f}); {far.alpha:.4f} is beyond "
           f"the first contact on its side (-{contact.alpha:.4f}, d2 on a2, the mirror "
           f"image), where the plate has passed through the base plate (gap "
           f"{far.gap:.4g}: {far.gap_feature}): no real segment reaches it."
           if first is not None and far is not None else ""))
    return UnitDesignContact(seg, example.alpha_sing, contact, tuple(roots), zero, holds,
                             statement)


def usable_on(sets: Sequence[Mapping[str, FloatArray]], c: float) -> list[FloatArray]:
    """The usable range of every design of each optimal set (their ``score`` is
    alpha_sing), at clearance c: one batch for all of them."""
    cols = [np.concatenate([np.asarray(s[p], float) for s in sets])
            for p in (*PARAMETERS, "score")]
    h1, h2, h3, l1, l2, a = cols
    u = usable_range(h1, h2, h3, l1, l2, c, alpha_sing=a)
    return np.split(u, np.cumsum([len(s["score"]) for s in sets])[:-1])


def optimum_contact(study: LambdaStudy, u0: Sequence[FloatArray]) -> OptimumContact:
    """alpha_contact of the optimal designs of eq. (12) (clearance 0; ``u0`` their
    usable ranges, :func:`usable_on`)."""
    checked = uncut = 0
    for opt, u in zip(study.optimal_sets, u0, strict=True):
        checked += u.size
        uncut += int(np.sum(u >= np.asarray(opt["score"], float)))
    # the widest optimal grid design (the refined edge lies at the tolerance's end)
    certified: dict[float, ContactAngle] = {
        r.lambda_: alpha_contact(r.designs["largest_l1_grid"].segment) for r in study.rows}
    exact = all(c.alpha == HALF_PI and set(c.bodies) == {"base", "spine"}
                for c in certified.values())
    features = sorted({c.feature for c in certified.values()})
    statement = (
        f"alpha_contact >= alpha_sing for {uncut} of the {checked} designs of the optimal "
        f"sets (batch kernel, clearance 0): contact never cuts their travel; for the widest "
        f"optimal grid design of each of the "
        f"{len(certified)} values of lambda the certified first contact is "
        + ("exactly pi/2, between the spine and the base plate ("
           + ", ".join(features) + "): the optimum alpha_sing = pi/2 is reached exactly "
           "where the spine b0c0 lies flat on the base plate, so no optimal segment bends "
           "further without passing through it."
           if exact else "not always pi/2 (see the numbers)."))
    return OptimumContact(checked, uncut, certified, exact and uncut == checked, statement)


def contact_searches(cfg: Config, base: GridResult) -> tuple[ContactSearch, ...]:
    """Eq. (12) on the usable range over eq. (13)'s grid, clearance 0 and ``cfg.clearance``.

    ``base`` is the search of eq. (12), with its optimal set; the usable range
    never exceeds alpha_sing <= pi/2, so where a design of that set keeps pi/2
    the usable range's optimal set is the designs of it that do (else the whole
    grid is searched). Differential evolution is the independent cross-check.
    """
    space = base.space
    out = []
    for c in (0.0, cfg.clearance):
        u, = usable_on([base.optimal], c)
        if u.size and u.max() >= HALF_PI - 1e-12:
            keep = u >= u.max() - cfg.tol
            ranges = {k: (float(np.min(v[keep])), float(np.max(v[keep])))
                      for k, v in base.optimal.items() if k != "score"}
            # the kernel is right to 1e-9; the optimum itself to the last digit
            top = int(np.argmax(u))
            best = usable_range_certified(
                Segment(*(float(base.optimal[p][top]) for p in PARAMETERS)), c)
            count = int(keep.sum())
        else:
            r = grid_search(space, "usable_range", tol=cfg.tol, chunk_size=cfg.chunk_size,
                            keep=0, clearance=c)
            best, count = r.best_value, r.optimal_count
            ranges = {k: v for k, v in r.ranges.items() if k != "score"}
        glob = global_search(space, "usable_range", seed=cfg.seed, clearance=c)
        out.append(ContactSearch(c, best, count, ranges, base.evaluated, glob))
    return tuple(out)


def _edge_checked(lam: float, c: float, tol: float) -> tuple[float, bool]:
    """The widest optimal segment at clearance c > 0 (h1 = h3 = 0, h2 = 2), checked.

    Its flipped plate lands beside the base plate, clear of it by c, at pi/2:
    l1 + l2 = h2 - c, l1 = (2 - c)/(1 + lambda). Checked on both sides: 1e-9
    below, the usable range is pi/2 (batch kernel); 1e-9 above, it is not
    (certified route: there the first contact is a near-tangency at pi/2 that
    floating point cannot decide).
    """
    edge = (2 - c) / (1 + lam)
    below, above = edge * (1 - 1e-9), edge * (1 + 1e-9)
    keeps = float(usable_range(0.0, 2.0, 0.0, below, lam * below, c)) >= HALF_PI - tol
    loses = usable_range_certified(Segment(0.0, 2.0, 0.0, above, lam * above), c) < HALF_PI - tol
    return edge, keeps and loses


def _optimal(lam: float, opt: Mapping[str, FloatArray], u: FloatArray, c: float, cfg: Config
             ) -> dict[str, FloatArray]:
    """The usable range's optimal set on lambda's study grid, at clearance c (``u``:
    the usable range of lambda's optimal set of eq. 12)."""
    if u.size and u.max() >= HALF_PI - 1e-12:
        keep = u >= u.max() - cfg.tol
        return {**{k: np.asarray(v)[keep] for k, v in opt.items() if k != "score"},
                "score": u[keep]}
    r = grid_search(_study_space(lam, cfg.study_points), "usable_range", tol=cfg.tol,
                    chunk_size=cfg.chunk_size, keep=10**7, clearance=c)
    return dict(r.optimal)


def _paper_designs_usable(study: LambdaStudy, clearances: tuple[float, ...]
                          ) -> list[dict[str, dict[str, float]]]:
    """The usable range of every chosen design of the lambda study (Fig. 4), per clearance."""
    names = list(study.rows[0].designs)
    h1, h2, h3, l1, l2 = np.array([row.designs[n].segment.params for row in study.rows
                                   for n in names]).T
    out: list[dict[str, dict[str, float]]] = [{} for _ in study.rows]
    for c in clearances:
        u = usable_range(h1, h2, h3, l1, l2, c).reshape(len(study.rows), len(names))
        for i in range(len(study.rows)):
            out[i][_key(c)] = {n: float(u[i, j]) for j, n in enumerate(names)}
    return out


def contact_rows(cfg: Config, study: LambdaStudy, springs: Springs,
                 usable: Mapping[float, Sequence[FloatArray]]) -> tuple[ContactRow, ...]:
    """The lambda study on the usable range (Fig. 5), clearance 0 and ``cfg.clearance``
    (``usable``: clearance -> :func:`usable_on` of the optimal sets)."""
    clearances = (0.0, cfg.clearance)
    sets = {c: [_optimal(lam, opt, u, c, cfg) for lam, opt, u in
                zip(study.lambdas, study.optimal_sets, usable[c], strict=True)]
            for c in clearances}
    paper = _paper_designs_usable(study, clearances)
    widest: dict[float, list[StudyDesign]] = {}
    edges: dict[float, list[tuple[float, float, bool]]] = {}
    for c in clearances:
        if c == 0:
            # the usable range is alpha_sing on the optimal sets (OptimumContact): the
            # edge of the lambda study (bisection, and h2 = 2 >= 4 lambda l1/(1 + lambda))
            widest[c] = [row.designs["largest_l1"] for row in study.rows]
            edges[c] = [(row.l1_sup, row.l1_sup_closed_form,
                         paper[i][_key(c)]["largest_l1"] >= HALF_PI - cfg.tol)
                        for i, row in enumerate(study.rows)]
            continue
        edges[c] = []
        for lam in study.lambdas:
            l1, ok = _edge_checked(lam, c, cfg.tol)
            edges[c].append((l1, l1, ok))
        widest[c] = [study_design(Segment(0.0, 2.0, 0.0, l1, lam * l1), springs)
                     for lam, (l1, _cf, _ok) in zip(study.lambdas, edges[c], strict=True)]
    reach = {}
    for c in clearances:
        h1, h2, h3, l1, l2 = np.array([d.segment.params for d in widest[c]]).T
        reach[c] = usable_range(h1, h2, h3, l1, l2, c)
    rows = []
    for i, lam in enumerate(study.lambdas):
        keys = {c: _key(c) for c in clearances}
        rows.append(ContactRow(
            lam,
            usable_max={k: float(sets[c][i]["score"].max()) for c, k in keys.items()},
            optimal_count={k: int(sets[c][i]["score"].size) for c, k in keys.items()},
            ranges={k: {n: (float(v.min()), float(v.max())) for n, v in sets[c][i].items()
                        if n != "score"} for c, k in keys.items()},
            l1_sup={k: edges[c][i][0] for c, k in keys.items()},
            l1_sup_closed_form={k: edges[c][i][1] for c, k in keys.items()},
            edge_checked={k: edges[c][i][2] for c, k in keys.items()},
            widest={k: widest[c][i].report for c, k in keys.items()},
            widest_design={k: widest[c][i].segment for c, k in keys.items()},
            widest_usable={k: float(reach[c][i]) for c, k in keys.items()},
            paper_designs_usable=paper[i]))
    return tuple(rows)


def _findings(cfg: Config, unit: UnitDesignContact, optimum: OptimumContact,
              searches: tuple[ContactSearch, ...], rows: tuple[ContactRow, ...],
              step: float) -> tuple[str, ...]:
    c, k = cfg.clearance, _key(cfg.clearance)
    free, thick = searches
    worst = min(r.paper_designs_usable[k]["largest_l1"] for r in rows)
    verified = sum(r.edge_checked[k] for r in rows)
    in_grid = sum(r.ranges[k]["l1"][1] <= r.l1_sup[k] < r.ranges[k]["l1"][1] + step
                  for r in rows)
    lost = sum(r.paper_designs_usable[k]["largest_l1"] < HALF_PI - cfg.tol for r in rows)
    l1_1 = [r.lambda_ for r in rows if r.paper_designs_usable[k]["l1_equals_1"]
            < HALF_PI - cfg.tol]
    return (
        unit.statement,
        optimum.statement,
        f"Eq. (12) on the usable range over the bounds of eq. (13) ({free.evaluated:,} grid "
        f"designs): without clearance the optimum is {free.best_value:.15f} with "
        f"{free.optimal_count:,} optimal grid designs; with clearance {c:g} it is "
        f"{thick.best_value:.15f} with {thick.optimal_count:,} (differential evolution: "
        f"{free.global_.value:.12f} and {thick.global_.value:.12f}). The optimum "
        "pi/2 survives the clearance: the spine is joined to the base plate, so it may still "
        "lie on it; what the clearance removes are the designs whose flipped moving plate "
        "would land on the base plate.",
        f"For every lambda the widest optimal segment shrinks from l1 = (1 + lambda)/(2 "
        f"lambda) (clipped by l1 < 4.5) to l1 = (2 - c)/(1 + lambda), i.e. l1 + l2 = h2 - c "
        f"with h2 = 2: the flipped plate lands beside the base plate, clear of it by c, at "
        f"pi/2. Checked for {verified} of {len(rows)} values of lambda on both sides of the "
        f"edge (1e-9 relative), and the largest optimal grid l1 lies within one grid step "
        f"below it for {in_grid}.",
        f"At clearance {c:g} the widest optimal designs of the paper's Fig. 4 keep pi/2 for "
        f"{len(rows) - lost} of {len(rows)} values of lambda; their usable range falls to "
        f"{worst:.6f} rad ({math.degrees(worst):.3f} deg) at worst. The l1 = 1 designs lose "
        "pi/2 for lambda >= " + (f"{min(l1_1):.4g}" if l1_1 else "none") + ".",
    )


def contact_notes(claims: tuple[Claim, ...], study: ContactStudy) -> tuple[Claim, ...]:
    """The claims with a note where contact changes their meaning (verdicts untouched)."""
    c, k = study.clearance, _key(study.clearance)
    free, thick = study.searches
    rows = study.rows
    lams = np.array([r.lambda_ for r in rows])
    et = np.array([r.widest[k].total_energy for r in rows])
    dec = bool(np.all(np.diff(et) < 0))
    least = float(lams[int(np.argmin(et))])
    flat = ("exactly where the spine lies flat on the base plate (alpha_contact = pi/2)"
            if study.optimum.holds else "(see the contact section for where the bodies touch)")
    keeps = all(abs(s.best_value - HALF_PI) <= 1e-12 for s in study.searches)
    notes = {
        "i": f"Under contact the optimum of eq. (12) on the usable range min(alpha_sing, "
             f"alpha_contact) is {free.best_value:.15f} without clearance and "
             f"{thick.best_value:.15f} at c = {c:g}, reached {flat}; at c = {c:g} only by "
             f"{thick.optimal_count:,} instead of {free.optimal_count:,} grid designs, those "
             "with l1 (1 + lambda) <= h2 - c.",
        "iv": f"With clearance {c:g} the largest-l1 tie-break picks l1 = (2 - c)/(1 + lambda); "
              f"E_t of those designs runs from {et[0]:.4g} (lambda = 1/20) to {et[-1]:.4g} "
              f"(lambda = 1), least at lambda = {least:.4g}: "
              + ("it decreases over the whole lambda grid." if dec else
                 "it does not decrease over the whole lambda grid."),
        "v": f"With clearance {c:g} the widest optimal designs have their least E_t at "
             f"lambda = {least:.4g}.",
        "vi": f"alpha reaches +-pi/2 {flat}"
              + (f"; at c = {c:g} pi/2 is still reached, by a narrower family."
                 if keeps else f"; at c = {c:g} the usable range's optimum is "
                 f"{thick.best_value:.6f}."),
    }
    return tuple(replace(cl, note=notes[cl.id]) if cl.id in notes else cl for cl in claims)


def contact_study(cfg: Config, example: SingularExample, search: GridResult,
                  study: LambdaStudy, springs: Springs) -> ContactStudy:
    """The whole contact section of the reproduction (``search``: eq. 12's grid
    search with its optimal set)."""
    unit = unit_design(example)
    usable = {c: usable_on(study.optimal_sets, c) for c in (0.0, cfg.clearance)}
    optimum = optimum_contact(study, usable[0.0])
    searches = contact_searches(cfg, search)
    rows = contact_rows(cfg, study, springs, usable)
    return ContactStudy(cfg.clearance, CLEARANCE_BASIS, unit, optimum, searches, rows,
                        _findings(cfg, unit, optimum, searches, rows, study.l1_grid_step))


__all__ = ["contact_notes", "contact_study"]
