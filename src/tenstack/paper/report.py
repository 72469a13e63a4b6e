"""The written forms of the reproduction: ``results.json``, ``lambda_study.csv``,
``report.md`` (``report.html`` is :mod:`.report_html`).

Each writer takes the typed :class:`~tenstack.paper.results.PaperResults` and
returns text; :func:`tenstack.paper.reproduce.write_outputs` writes the files.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from tenstack.io.jsonio import json_ready, to_json
from tenstack.paper.results import PaperResults

HALF_PI = math.pi / 2

FIGURE_CAPTIONS = {
    "fig1_stack": "Fig. 1 - three segments A, B, C stacked (regular stack, each segment the one "
                  "below scaled by lambda), home pose (left) and alpha_i = 0.3 rad (right): "
                  "cables thin and straight (loop 1 red, loop 2 blue), each spring drawn "
                  "beside its cable (they act along the same line), the base frame with its "
                  "origin at A0 and a scale bar. Segment A: h1 = h3 = 0.4, h2 = 1, l1 = 1, "
                  "l2 = 0.8 (the paper gives no dimensions).",
    "fig2_singular": "Fig. 2 - the four singular configurations of loop 1 for "
                     "h1 = h2 = h3 = l1 = l2 = 1 (eq. 10); loop 1's cable a1d1 in red.",
    "fig3_energy": "Fig. 3 - E(alpha) for the stable example h1 = 0, h2 = 1, h3 = 0, l1 = l2 = 1 "
                   "(left) and the unstable one h1 = h2 = h3 = l1 = 1, l2 = 1/2 (right), k = 1, "
                   "l0 = 0.4 x home length; dashed: +-alpha_sing.",
    "fig4_lambda": "Fig. 4 - the optimal designs against lambda under each tie-breaking rule "
                   "(largest l1, l1 = 1, smallest l1). Left: the whole optimal interval of l1 "
                   "(band) and of l2 = lambda l1 (hatched) and the l1 each rule picks. Middle: "
                   "the total energy E_t of each rule's design; right: E(pi/2) - E(0) (log "
                   "scale). Energies in units of k x length^2 (k = 1); claims (iii)-(v) rest "
                   "on these curves.",
    "fig5_contact": "Fig. 5 (not in the paper) - section 5 on the usable range "
                    "min(alpha_sing, alpha_contact). Left: the optimal l1 band against lambda "
                    "without clearance (grey, Fig. 4's) and with the clearance c (hatched), "
                    "lines: the closed-form edges. Middle: the usable range at c of the "
                    "designs Fig. 4 chooses, and of the widest optimal design at c (dashed). "
                    "Right: for lambda = 1/2, Fig. 4's widest design at the end of its usable "
                    "range at c (its moving plate reaches the base plate) and the widest "
                    "optimal design at c at pi/2 (its plate lands beside the base plate); "
                    "red: the first contact.",
}


def results_json(results: PaperResults) -> str:
    """``results.json``: every number (radians), sorted keys."""
    return to_json(results.as_dict())


def study_csv(results: PaperResults) -> str:
    """One line per lambda: band, tie-broken designs and their stability."""
    study = results.lambda_study
    cols = ["lambda", "alpha_sing_max", "optimal_count", "l1_band_min", "l1_band_max",
            "l1_sup", "l1_sup_closed_form", "h2_min"]
    rules = list(study.rules)
    qty = ["l1", "l2", "h2", "E_home", "E_sing", "delta_E", "total_energy", "home",
           "stable_up_to_singularity"]
    header = cols + [f"{r}.{q}" for r in rules for q in qty]
    lines = [",".join(header)]
    for row in study.rows:
        vals: list[object] = [row.lambda_, row.alpha_sing_max, row.optimal_count,
                              row.l1_grid_min, row.l1_grid_max, row.l1_sup,
                              row.l1_sup_closed_form, row.ranges["h2"][0]]
        for r in rules:
            d = row.designs[r].as_dict()
            vals += [d[q] for q in qty]
        lines.append(",".join(_cell(v) for v in vals))
    return "\n".join(lines) + "\n"


def _cell(v: object) -> str:
    # the values as JSON has them (plain floats, NaN as None), floats to the last digit
    x = json_ready(v)
    return repr(x) if isinstance(x, float) else str(x)


def _fmt(x: object, digits: int = 6) -> str:
    if isinstance(x, float):
        return f"{x:.{digits}g}"
    if isinstance(x, (list, tuple)):
        return "[" + ", ".join(_fmt(v, digits) for v in x) + "]"
    return str(x)


def _error(err: float | None) -> str:
    return "" if err is None or not math.isfinite(err) else f"{err:.1e}"


def report_markdown(results: PaperResults, figures: Sequence[str] = ()) -> str:
    """The human report: equations, examples, search, lambda study, claims."""
    r = results
    g, gl = r.search.grid, r.search.global_
    lines = [
        "# Stacked Tensegrity Mechanism for Medical Application - reproduction",
        "",
        "Recomputed by `tenstack reproduce` from the paper's set-up; every verdict below is "
        "computed from the numbers. Angles in radians; k1 = k2 = "
        f"{r.config.k:g}, spring free length l0 = {r.config.free_length_ratio:g} "
        "x home length (section 4). Equations are numbered as in the LaTeX source "
        "compiled: d(rho1^2)/d alpha is eq. (9), the energy eq. (11).",
        "",
        "## Verdicts of the claims",
        "",
        "| claim | section | paper | verdict | computed |",
        "|---|---|---|---|---|",
    ]
    for c in r.claims:
        lines.append(f"| ({c.id}) | {c.section} | {c.paper} | **{c.verdict}** | {c.why} |")
    notes = [c for c in r.claims if c.note]
    if notes:
        lines += ["", "Where contact between the bodies changes what a claim means (the "
                  "verdicts above are computed without it, as the paper has none; see "
                  "\"Contact between the bodies\" below):", ""]
        lines += [f"- ({c.id}) {c.note}" for c in notes]
    lines += ["", "## Equations", "",
              "| eq. | statement | paper | computed | max rel. error | verdict | note |",
              "|---|---|---|---|---|---|---|"]
    for e in r.equations:
        lines.append(f"| {e.equation} | {e.statement} | {_fmt(e.paper_value)} | "
                     f"{_fmt('model' if e.computed is None else e.computed)} | "
                     f"{_error(e.max_relative_error)} | **{e.verdict}** | {e.note} |")
    lines += ["", "## Section 4: the two energy examples (Fig. 3)", "",
              "| example | alpha_sing | E(0) | E(alpha_sing) | E''(0) | home (computed) | "
              "home (paper) | stable up to singularity | E_t | verdict |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for name in ("stable", "unstable"):
        ex = r.energy_examples[name]
        q = ex.report
        lines.append(f"| {_fmt(ex.segment.params, 3)} | {q.alpha_sing:.6f} | "
                     f"{q.E_home:.6g} | {q.E_sing:.6g} | "
                     f"{q.E_second_derivative_home:.6g} | {q.home} | {ex.paper_home} | "
                     f"{q.stable_up_to_singularity} | {q.total_energy:.6g} | "
                     f"**{ex.verdict}** |")
    ranges = "; ".join(f"{k} in [{v[0]:.4g}, {v[1]:.4g}]" for k, v in g.ranges.items())
    tie_break = ", ".join(f"{d} {n}" for n, d in g.tie_break)
    lines += [
        "", "## Section 5: design search (eq. 12, 13)", "",
        f"- Design space: {r.search.space_description} ({g.space.size:,} designs).",
        f"- Grid optimum: alpha_sing = {g.best_value:.15f} (pi/2 = {HALF_PI:.15f}); "
        f"{g.optimal_count:,} designs within {g.tolerance:g} rad of it - the optimum "
        "is not unique.",
        f"- Optimal set: {ranges}.",
        f"- Representative (tie-break: {tie_break}): "
        + _values(g.best, ".6g") + ".",
        f"- Differential evolution (seed {gl.seed}, {gl.evaluations:,} evaluations): "
        f"alpha_sing = {gl.value:.15f} at "
        + _values(gl.best, ".4g") + f". Agree with the grid: {r.search.agree}.",
        "- The paper's \"for l2 = 2, i.e. the maximum bound\" can only mean **h2 = 2**: 2 is "
        "the upper bound of h2 (eq. 13), l2 has no bound of its own, and no optimal design "
        "has l2 > 1 (see claim (i)).",
        "- For h1 = h3 = 0, d(rho1^2)/d alpha = cos a (8 l1 l2 sin a - 2 h2 (l1 + l2)), so "
        "alpha_sing = pi/2 iff h2 >= 4 lambda l1 / (1 + lambda): with h2 <= 2 the optimal "
        "band is 0 < l1 <= (1 + lambda) / (2 lambda), clipped by l1 < 4.5 for "
        "lambda < 1/8.",
    ]
    st = r.lambda_study
    h1n, h2n, l1n = st.study_points
    lines += [
        "", "## Section 5: the lambda study (Fig. 4)", "",
        f"Each lambda has its own grid h1 x h2 x l1 = {h1n} x {h2n} x {l1n} over the paper's "
        "bounds. Tie-breaking rules: "
        + "; ".join(f"**{k}** = {v}" for k, v in st.rules.items()) + ".", "",
        "| lambda | alpha_sing max | l1 band (grid) | l1 edge (bisection) | l1 edge (closed "
        "form) | l2 | h2 min | E(0) | E(a_s) | E(a_s)-E(0) | E_t | home | stable to a_s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in st.rows:
        d = row.designs["largest_l1"]
        q = d.report
        lines.append(
            f"| {row.lambda_:.4f} | {row.alpha_sing_max:.12f} | "
            f"[{row.l1_grid_min:.4g}, {row.l1_grid_max:.4g}] | {row.l1_sup:.10g}"
            f"{' (bound)' if row.l1_sup_clipped_by_bound else ''} | "
            f"{row.l1_sup_closed_form:.10g} | {d.segment.l2:.4g} | {row.ranges['h2'][0]:.4g} | "
            f"{q.E_home:.5g} | {q.E_sing:.5g} | {d.delta_E:.5g} | "
            f"{q.total_energy:.5g} | {q.home} | {q.stable_up_to_singularity} |")
    lines += _contact_section(r)
    lines += ["", "## Figures", ""]
    for name in figures:
        lines += [f"![{name}]({name}.png)", "", f"*{FIGURE_CAPTIONS[name]}*", ""]
    lines += ["## Files", "",
              "- `results.json` - every number above (radians); the contact study under "
              "`contact`.",
              "- `lambda_study.csv` - one line per lambda.",
              "- `fig*.png`, `fig*.pdf` - the figures.",
              ""]
    return "\n".join(lines)


def _contact_section(r: PaperResults) -> list[str]:
    """The report's section on contact between the bodies (not in the paper)."""
    ct = r.contact
    c, k = ct.clearance, f"{ct.clearance:g}"
    u = ct.unit_design
    lines = [
        "", "## Contact between the bodies (not in the paper)", "",
        "The paper lets a segment bend until its singularity. A real segment also stops where "
        "two of its bodies touch: the base plate with the link a0b0, the link b0c0 (spine), "
        "the link c0d0 with the moving plate. alpha_contact is the first |alpha| at which "
        "they do (certified: exact root isolation of the contact conditions), the usable "
        "range min(alpha_sing, alpha_contact). Bodies joined at a hinge may fold onto each "
        "other until their lines meet (as a door folds flat against its wall); bodies not "
        "joined keep a clearance c (plate and link thickness). The study takes "
        f"c = {c:g}: {ct.basis}.", ""]
    lines += [f"- {f}" for f in ct.findings]
    lines += ["", "The roots of eq. (10) of the unit design h1 = h2 = h3 = l1 = l2 = 1 as poses "
              f"(alpha_sing = {u.alpha_sing:.6f}, alpha_contact = {u.contact.alpha:.15f}, "
              f"{u.contact.feature}):", "",
              "| root of eq. (10) | rho1 | rho2 | cable piece a1d1 of zero length | gap "
              "(distance between the bodies) | feasible (abs(alpha) <= alpha_contact) |",
              "|---|---|---|---|---|---|"]
    for p in u.roots:
        lines.append(f"| {p.alpha:.10f} | {p.rho1:.3g} | {p.rho2:.6g} | {p.zero_length} | "
                     f"{p.gap:.4g} ({p.gap_feature}) | {p.feasible} |")
    lines += ["", "Eq. (12) on the usable range over the grid of eq. (13):", "",
              "| clearance | usable range max | optimal grid designs | h1 | h2 | l1 | lambda | "
              "differential evolution |", "|---|---|---|---|---|---|---|---|"]
    for s in ct.searches:
        rg = s.ranges
        lines.append(f"| {s.clearance:g} | {s.best_value:.15f} | {s.optimal_count:,} | "
                     + " | ".join(f"[{rg[n][0]:.4g}, {rg[n][1]:.4g}]"
                                  for n in ("h1", "h2", "l1", "lambda"))
                     + f" | {s.global_.value:.12f} |")
    lines += ["", f"The lambda study on the usable range (each lambda its own grid, as for "
              f"Fig. 4; 0 and {k}: the clearance):", "",
              f"| lambda | usable max (0) | usable max ({k}) | optimal designs (0 / {k}) | "
              f"l1 band (0) | l1 band ({k}) | l1 edge ({k}) = (2-c)/(1+lambda), checked | "
              f"h2 min ({k}) | usable ({k}) of Fig. 4's widest | E_t of the widest ({k}) |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for row in ct.rows:
        b0, bc = row.ranges["0"]["l1"], row.ranges[k]["l1"]
        lines.append(
            f"| {row.lambda_:.4f} | {row.usable_max['0']:.12f} | {row.usable_max[k]:.12f} | "
            f"{row.optimal_count['0']:,} / {row.optimal_count[k]:,} | "
            f"[{b0[0]:.4g}, {row.l1_sup['0']:.6g}] | [{bc[0]:.4g}, {bc[1]:.4g}] | "
            f"{row.l1_sup[k]:.10g} {'yes' if row.edge_checked[k] else 'NO'} | "
            f"{row.ranges[k]['h2'][0]:.4g} | {row.paper_designs_usable[k]['largest_l1']:.6f} | "
            f"{row.widest[k].total_energy:.5g} |")
    return lines


def _values(best: Mapping[str, float], spec: str) -> str:
    return ", ".join(f"{k} = {v:{spec}}" for k, v in best.items())


__all__ = ["FIGURE_CAPTIONS", "report_markdown", "results_json", "study_csv"]
