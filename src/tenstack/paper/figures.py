"""The paper's figures, Fig. 1-4 (and Fig. 5, contact), drawn with :mod:`tenstack.plotting.mpl`.

Imported lazily (it needs matplotlib): :func:`make_figures` draws the four
figures of the reproduction and writes each as PNG and PDF, with the fixed
metadata of :func:`tenstack.plotting.mpl.save` (running it again writes the
same bytes).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from tenstack.analysis.contact import alpha_contact
from tenstack.analysis.energy import energy
from tenstack.analysis.singularity import singularities
from tenstack.kinematics.chain import world_points
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack, segment_names
from tenstack.paper.contact_results import ContactStudy
from tenstack.paper.equations import SINGULAR_EXAMPLE, STABLE_EXAMPLE, UNSTABLE_EXAMPLE
from tenstack.paper.results import LambdaStudy, StudyDesign
from tenstack.plotting import mpl, style

#: Fig. 1 gives no dimensions; a tapered segment with all three links visible.
FIG1_SEGMENT = (0.4, 1.0, 0.4, 1.0, 0.8)
FIG1_ALPHA = 0.3


#: Where Fig. 1 writes each point name of segment A, in points from the point:
#: beside the spine, outside the plates' ends, below the base plate, so no label
#: sits on a joint, a link or a plate.
_FIG1_LABELS: dict[str, tuple[float, float, str, str]] = {
    "a0": (0, -5, "center", "top"), "b0": (-6, 0, "right", "center"),
    "c0": (-6, 0, "right", "center"), "d0": (-5, 5, "right", "bottom"),
    "a1": (-5, 0, "right", "center"), "a2": (5, 0, "left", "center"),
    "d1": (-5, 0, "right", "center"), "d2": (5, 0, "left", "center"),
}


def _fig1_legend(fig: Figure) -> None:
    from matplotlib.lines import Line2D

    def zigzag() -> Line2D:
        return Line2D([], [], color=style.SPINE_COLOR, lw=style.THIN, marker=r"$\wedge\vee$",
                      ms=9, ls="none")

    handles = [Line2D([], [], color=style.CABLE_COLORS[0], lw=style.THIN),
               Line2D([], [], color=style.CABLE_COLORS[1], lw=style.THIN), zigzag(),
               Line2D([], [], color=style.SPINE_COLOR, lw=style.LINE_WIDTH, marker="o",
                      ms=style.MARKER_SIZE * 0.8, mfc="white"),
               Line2D([], [], color=style.PLATE_COLOR, lw=style.LINE_WIDTH * 1.8)]
    fig.legend(handles, ["cable, loop 1 (left)", "cable, loop 2 (right)",
                         "spring (beside its cable)", "spine links and joints",
                         "plates (coloured: moving plate)"],
               loc="lower center", ncols=5, frameon=False, fontsize=style.FONT_SIZE - 2,
               handlelength=2.2, columnspacing=1.2)


def figure_stack(segment: Segment, alpha: float = 0.3, n: int = 3) -> Figure:
    """Fig. 1: the regular stack A, B, C at home (left) and at alpha_i = ``alpha`` (right).

    Cables are drawn as cables (thin, straight, loop 1 red, loop 2 blue) and
    each segment's springs as springs beside them (they act along the same
    line); segment A's points carry the paper's names (A0 ... D2) off the
    bodies; a legend, a scale bar and the base frame (origin A0) complete it.
    Each moving plate is drawn in its segment's colour (it is also the base
    plate of the segment above).
    """
    stack = Stack.regular(segment, n)
    fig, axes = mpl.new_figure(style.PAGE_WIDTH, style.PAGE_WIDTH * 0.56, ncols=2)
    width = 0.06 * segment.l1
    with style.use():
        groups = []
        for ax, a, title in ((axes[0], 0.0, r"home pose, $\alpha_i = 0$"),
                             (axes[1], alpha, rf"$\alpha_i = {alpha:g}$ rad")):
            alphas = np.full(n, a)
            pts = world_points(stack, alphas)
            mpl.draw_stack(ax, stack, alphas, labels=False, names=False)
            for i in reversed(range(n)):   # top first, so each moving plate ends on top
                mpl.draw_segment(ax, pts[i], style.segment_color(i))
                # the segment's name beside its spine, on loop 2's side, clear of the links
                a0, d0 = pts[i]["a0"], pts[i]["d0"]
                up = (d0 - a0) / max(float(np.hypot(*(d0 - a0))), 1e-12)
                at = 0.5 * (a0 + d0) + 0.3 * stack.segments[i].l1 * np.array([up[1], -up[0]])
                ax.text(float(at[0]), float(at[1]), segment_names(n)[i], ha="center",
                        va="center", fontsize=style.FONT_SIZE, fontweight="bold",
                        color=style.segment_color(i))
                for (u, v), side in ((("a1", "d1"), -1.0), (("a2", "d2"), 1.0)):
                    # the spring on the inner side of its cable
                    mpl.draw_spring(ax, pts[i][u], pts[i][v], width,
                                    offset=side * 1.6 * width)
            if a == 0.0:
                for k, (dx, dy, ha, va) in _FIG1_LABELS.items():
                    ax.annotate(k.upper(), tuple(pts[0][k]), xytext=(dx, dy),
                                textcoords="offset points", ha=ha, va=va,
                                fontsize=style.FONT_SIZE - 2, color=style.SPINE_COLOR)
            groups.append([v for p in pts for v in p.values()])
            ax.set_title(title)
            mpl.axes_off(ax)
        mpl.same_scale(axes, groups, pad=0.12)
        base = world_points(stack, np.zeros(n))[0]
        x0, y0 = axes[0].get_xlim()[0], float(base["a0"][1])
        mpl.frame_arrows(axes[0], (x0 + 0.05 * segment.l1, y0 + 0.25 * segment.l1),
                         0.35 * segment.l1)
        axes[0].annotate("base frame\n(origin A0)", (x0 + 0.05 * segment.l1,
                                                      y0 + 0.25 * segment.l1),
                         xytext=(0, -4), textcoords="offset points", ha="left", va="top",
                         fontsize=style.FONT_SIZE - 3, color=style.SPINE_COLOR)
        xr = axes[1].get_xlim()[1]
        mpl.scale_bar(axes[1], (xr - 0.15 * segment.l1 - 0.5 * segment.l1, y0 - 0.1),
                      0.5 * segment.l1, f"{0.5 * segment.l1:g} (A's l1 = {segment.l1:g})")
        _fig1_legend(fig)
        fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig


def figure_singular_configurations(segment: Segment) -> Figure:
    """Fig. 2: the segment at each singular angle of loop 1 (eq. 10), home pose in grey."""
    sing = singularities(segment)
    angles = sorted(sing.loop1, key=abs)
    fig, axes = mpl.new_figure(style.PAGE_WIDTH, style.PAGE_WIDTH * 0.34, ncols=len(angles))
    axes = np.atleast_1d(axes)
    with style.use():
        home = segment.points(0.0)
        groups = []
        for ax, a in zip(axes, angles, strict=True):
            pts = segment.points(a)
            mpl.draw_segment(ax, home, style.HOME_COLOR, cables=False, alpha=0.5)
            mpl.draw_segment(ax, pts, style.SEGMENT_COLORS[0])
            mpl.label_points(ax, pts)
            groups.append(list(pts.values()) + list(home.values()))
            ax.set_title(rf"$\alpha_1 = {a:.4f}$" + f" ({math.degrees(a):.1f}°)",
                         fontsize=style.FONT_SIZE)
            mpl.axes_off(ax)
        mpl.same_scale(list(axes), groups, pad=0.1)
        fig.tight_layout()
    return fig


def figure_energy_examples(stable: Segment, unstable: Segment, springs: Springs) -> Figure:
    """Fig. 3: E(alpha) of a stable (left) and an unstable (right) home pose."""
    fig, axes = mpl.new_figure(style.PAGE_WIDTH, style.PAGE_WIDTH * 0.38, ncols=2)
    with style.use():
        for ax, seg, title in ((axes[0], stable, "stable home pose"),
                               (axes[1], unstable, "unstable home pose")):
            a_s = singularities(seg).alpha_sing
            mpl.energy_curve(ax, seg, springs, margin=0.0, alpha_sing=a_s, label=r"$E(\alpha)$")
            e0 = float(energy(seg, springs, 0.0))
            es = float(energy(seg, springs, a_s))
            ax.plot([0.0], [e0], "o", color=style.ACCENT, zorder=3, label=r"home, $\alpha = 0$")
            ax.plot([-a_s, a_s], [es, es], "s", color=style.SINGULAR_COLOR, zorder=3,
                    label=rf"$\pm\alpha_{{sing}} = \pm{a_s:.4f}$")
            h = ", ".join(f"{n} = {v:g}" for n, v in zip(("h1", "h2", "h3", "l1", "l2"),
                                                        seg.params, strict=True))
            ax.set_title(f"{title}\n{h}", fontsize=style.FONT_SIZE)
            ax.set_xlim(-a_s * 1.08, a_s * 1.08)
            # room for the legend on the side of the curve that is free
            lo, hi, up = min(e0, es), max(e0, es), e0 < es
            r = hi - lo
            ax.set_ylim(lo - (0.08 if up else 0.5) * r, hi + (0.5 if up else 0.08) * r)
            ax.legend(frameon=False, loc="upper center" if up else "lower center", ncols=1,
                      fontsize=style.FONT_SIZE - 2)
        fig.tight_layout()
    return fig


#: Fig. 4's tie-breaking rules: study key -> (label, colour, marker).
FIG4_RULES: dict[str, tuple[str, str, str]] = {
    "largest_l1": ("largest $l_1$", style.L1_COLOR, "o"),
    "l1_equals_1": ("$l_1 = 1$", style.SEGMENT_COLORS[1], "s"),
    "smallest_l1": ("smallest $l_1$", style.SEGMENT_COLORS[2], "^"),
}


def figure_lambda_study(study: LambdaStudy) -> Figure:
    """Fig. 4: the optimal designs against lambda under each tie-breaking rule.

    ``study`` is :func:`tenstack.paper.lambda_study.lambda_study`'s result. Left:
    the whole optimal interval of l1 (band) and of l2 = lambda l1 (hatched), and
    the l1 each rule picks. Middle: E_t of each rule's design, right: E(pi/2) -
    E(0) of each (claims iii-v rest on these curves; log scale, as the rules'
    designs differ in size by orders of magnitude and E grows with its square).
    Crosses: designs not stable up to the singularity.
    """
    rows = study.rows
    lam = np.array([r.lambda_ for r in rows])
    lo = np.array([r.l1_grid_min for r in rows])
    hi = np.array([r.l1_sup for r in rows])
    fig, axes = mpl.new_figure(style.PAGE_WIDTH, style.PAGE_WIDTH * 0.36, ncols=3)
    rules = [r for r in FIG4_RULES if r in study.rules]
    with style.use():
        ax = axes[0]
        ax.fill_between(lam, lo, hi, color=style.L1_COLOR, alpha=style.BAND_ALPHA, lw=0,
                        label=r"optimal $l_1$")
        ax.fill_between(lam, lam * lo, lam * hi, facecolor="none", edgecolor=style.L2_COLOR,
                        hatch="////", lw=0, alpha=0.5, label=r"optimal $l_2 = \lambda l_1$")
        for rule in rules:
            label, color, marker = FIG4_RULES[rule]
            ax.plot(lam, [r.designs[rule].segment.l1 for r in rows], color=color,
                    marker=marker, ms=2.5, lw=style.THIN, label=f"$l_1$ of {label}")
        ax.set_xlabel(r"$\lambda$")
        ax.set_ylabel(r"length $\ell$")
        ax.set_ylim(0, 4.9)
        ax.set_title(r"optimal designs ($\alpha_{sing} = \pi/2$)")
        ax.legend(frameon=False, loc="upper right", fontsize=style.FONT_SIZE - 2.5)
        panels: tuple[tuple[Any, Callable[[StudyDesign], float], str, str], ...] = (
            (axes[1], lambda d: d.report.total_energy, r"total energy $E_t$", "linear"),
            (axes[2], lambda d: d.delta_E, r"$E(\pi/2) - E(0)$", "log"))
        for ax, value, title, scale in panels:
            for rule in rules:
                label, color, marker = FIG4_RULES[rule]
                d = [r.designs[rule] for r in rows]
                ax.plot(lam, [value(x) for x in d], color=color, marker=marker, ms=2.5,
                        lw=style.THIN, label=label)
                bad = [i for i, x in enumerate(d) if x.report.home != "stable"
                       or not x.report.stable_up_to_singularity]
                if bad:
                    ax.plot(lam[bad], [value(d[i]) for i in bad], "x", color=style.ACCENT,
                            ms=7, label="not stable")
            ax.set_yscale(scale)
            ax.set_xlabel(r"$\lambda$")
            ax.set_ylabel(f"energy [{style.ENERGY_UNIT_TEX}]")
            ax.set_title(title)
            ax.legend(frameon=False, fontsize=style.FONT_SIZE - 2, title="tie-break",
                      title_fontsize=style.FONT_SIZE - 2)
        # where the widest optimal segment stops at the bound l1 < 4.5
        clipped = [r.lambda_ for r in rows if r.l1_sup_clipped_by_bound]
        if clipped:
            for a in axes:
                a.axvline(max(clipped), color=style.SINGULAR_COLOR, ls=":", lw=style.THIN)
            axes[0].annotate(r"$l_1 < 4.5$", (max(clipped), 4.5), xytext=(8, 4),
                             textcoords="offset points", va="top",
                             fontsize=style.FONT_SIZE - 2, color=style.SPINE_COLOR)
        fig.tight_layout()
    return fig


#: The taper of the drawing in Fig. 5 (right).
FIG5_LAMBDA = 0.5


def figure_contact(contact: ContactStudy, study: LambdaStudy) -> Figure:
    """Fig. 5: section 5 on the usable range min(alpha_sing, alpha_contact).

    Left: the optimal l1 band against lambda without clearance (Fig. 4's) and
    with the study's clearance c, and their closed-form edges. Middle: the
    usable range at c of the designs Fig. 4 chooses and of the widest optimal
    design at c. Right: for lambda = 1/2, Fig. 4's widest design at the end of
    its usable range at c (its moving plate reaches the base plate) and the
    widest optimal design at c at pi/2 (its plate lands beside the base plate);
    dots: the first contact (certified).
    """
    c, k = contact.clearance, f"{contact.clearance:g}"
    rows = contact.rows
    lam = np.array([r.lambda_ for r in rows])
    fig, axes = mpl.new_figure(style.PAGE_WIDTH, style.PAGE_WIDTH * 0.38, ncols=3,
                               gridspec_kw={"width_ratios": [1.0, 1.0, 0.9]})
    with style.use():
        ax = axes[0]
        for key, color, label in (("0", style.L1_COLOR, "no clearance (Fig. 4)"),
                                  (k, style.ACCENT, f"clearance $c = {c:g}$")):
            lo = np.array([r.ranges[key]["l1"][0] for r in rows])
            hi = np.array([r.l1_sup[key] for r in rows])
            if key == "0":
                ax.fill_between(lam, lo, hi, color=color, alpha=style.BAND_ALPHA, lw=0,
                                label=label)
            else:
                ax.fill_between(lam, lo, hi, facecolor="none", edgecolor=color, hatch="////",
                                lw=0, alpha=0.7, label=label)
            ax.plot(lam, [r.l1_sup_closed_form[key] for r in rows], color=color, lw=style.THIN)
        ax.annotate(r"$\frac{1+\lambda}{2\lambda}$", (0.3, 1.3 / 0.6), xytext=(4, 2),
                    textcoords="offset points", fontsize=style.FONT_SIZE)
        ax.annotate(r"$\frac{2-c}{1+\lambda}$", (0.25, (2 - c) / 1.25), xytext=(2, 3),
                    textcoords="offset points", fontsize=style.FONT_SIZE, color=style.ACCENT)
        ax.set_xlabel(r"$\lambda$")
        ax.set_ylabel(r"optimal $l_1$")
        ax.set_ylim(0, 4.7)
        ax.set_title("optimal band (usable range = $\\pi/2$)", fontsize=style.FONT_SIZE)
        ax.legend(frameon=False, loc="upper right", bbox_to_anchor=(1.0, 0.84))
        ax = axes[1]
        names = {"largest_l1": "Fig. 4: largest $l_1$", "l1_equals_1": "Fig. 4: $l_1 = 1$",
                 "smallest_l1": "Fig. 4: smallest $l_1$"}
        colors = (style.SEGMENT_COLORS[0], style.SEGMENT_COLORS[1], style.SEGMENT_COLORS[3])
        for (name, label), color in zip(names.items(), colors, strict=True):
            ax.plot(lam, [math.degrees(r.paper_designs_usable[k][name]) for r in rows],
                    marker="o", ms=2.5, color=color, label=label)
        ax.plot(lam, [math.degrees(r.widest_usable[k]) for r in rows], ls="--",
                color=style.ACCENT, label="widest optimal at $c$")
        ax.set_xlabel(r"$\lambda$")
        ax.set_ylabel(r"$\min(\alpha_{sing}, \alpha_{contact})$ [deg]")
        ax.set_title(f"usable range at $c = {c:g}$", fontsize=style.FONT_SIZE)
        low = min(math.degrees(r.paper_designs_usable[k][n]) for r in rows for n in names)
        ax.set_ylim(low - 0.8 * (90 - low), 91)  # room for the legend below the curves
        ax.legend(frameon=False, loc="lower left", fontsize=style.FONT_SIZE - 2)
        ax = axes[2]
        i = int(np.argmin(np.abs(lam - FIG5_LAMBDA)))
        groups = []
        shown = ((study.rows[i].designs["largest_l1"].segment, rows[i].paper_designs_usable[k]
                  ["largest_l1"], style.SEGMENT_COLORS[0], "Fig. 4"),
                 (rows[i].widest_design[k], rows[i].widest_usable[k], style.ACCENT,
                  f"$c = {c:g}$"))
        for dy, (seg, a, color, name) in zip((1.0, 0.0), shown, strict=True):
            shift = np.array([0.0, dy])
            pts = {n: v + shift for n, v in seg.points(a).items()}
            mpl.draw_segment(ax, pts, color, cables=False)
            hit = np.array(alpha_contact(seg, c).point) + shift
            ax.plot(*hit, "o", color=style.UNSTABLE_COLOR, ms=3.5, zorder=4)
            ax.annotate(f"{name}: $l_1 = {seg.l1:.3g}$, {math.degrees(a):.1f}°",
                        (float(pts["a2"][0]), float(pts["a2"][1])), xytext=(-2, -11),
                        textcoords="offset points", ha="right", va="top",
                        fontsize=style.FONT_SIZE - 1, color=color)
            groups.append(list(pts.values()))
        ax.set_title(rf"$\lambda = {lam[i]:g}$ at the end of the usable range",
                     fontsize=style.FONT_SIZE)
        mpl.same_scale([ax], [[v for g in groups for v in g]], pad=0.08)
        mpl.axes_off(ax)
        fig.tight_layout()
    return fig


def make_figures(springs: Springs, study: LambdaStudy, out_dir: Path,
                 contact: ContactStudy | None = None) -> dict[str, list[Path]]:
    """Fig. 1-4 (and Fig. 5, the contact study, when given) as PNG and PDF in
    ``out_dir``; returns name -> paths."""
    figs = {
        "fig1_stack": figure_stack(Segment(*FIG1_SEGMENT), FIG1_ALPHA),
        "fig2_singular": figure_singular_configurations(Segment(*SINGULAR_EXAMPLE)),
        "fig3_energy": figure_energy_examples(Segment(*STABLE_EXAMPLE),
                                              Segment(*UNSTABLE_EXAMPLE), springs),
        "fig4_lambda": figure_lambda_study(study),
    }
    if contact is not None:
        figs["fig5_contact"] = figure_contact(contact, study)
    return {name: mpl.save(fig, out_dir / name) for name, fig in figs.items()}


__all__ = [
    "FIG1_ALPHA",
    "FIG1_SEGMENT",
    "FIG5_LAMBDA",
    "figure_contact",
    "figure_energy_examples",
    "figure_lambda_study",
    "figure_singular_configurations",
    "figure_stack",
    "make_figures",
]
