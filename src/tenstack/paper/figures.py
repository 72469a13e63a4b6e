"""The paper's figures, Fig. 1-4 (and Fig. 5, contact), drawn with :mod:`tenstack.plotting.mpl`.

Imported lazily (it needs matplotlib): :func:`make_figures` draws the four
figures of the reproduction and writes each as PNG and PDF, with the fixed
metadata of :func:`tenstack.plotting.mpl.save` (running it again writes the
same bytes).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from tenstack.analysis.contact import alpha_contact
from tenstack.analysis.energy import energy
from tenstack.analysis.singularity import singularities
from tenstack.kinematics.chain import world_points
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack
from tenstack.paper.contact_results import ContactStudy
from tenstack.paper.equations import SINGULAR_EXAMPLE, STABLE_EXAMPLE, UNSTABLE_EXAMPLE
from tenstack.paper.results import LambdaStudy
from tenstack.plotting import mpl, style

#: Fig. 1 gives no dimensions; a tapered segment with all three links visible.
FIG1_SEGMENT = (0.4, 1.0, 0.4, 1.0, 0.8)
FIG1_ALPHA = 0.3


def figure_stack(segment: Segment, alpha: float = 0.3, n: int = 3) -> Figure:
    """Fig. 1: the regular stack A, B, C at home (left) and at alpha_i = ``alpha`` (right).

    Segment A's points carry the paper's names (A0 ... D2); B and C are named.
    Each moving plate is drawn in its segment's colour (it is also the base
    plate of the segment above).
    """
    stack = Stack.regular(segment, n)
    fig, axes = mpl.new_figure(style.PAGE_WIDTH, style.PAGE_WIDTH * 0.5, ncols=2)
    with style.use():
        groups = []
        for ax, a, title in ((axes[0], 0.0, r"home pose, $\alpha_i = 0$"),
                             (axes[1], alpha, rf"$\alpha_i = {alpha:g}$")):
            alphas = np.full(n, a)
            pts = world_points(stack, alphas)
            mpl.draw_stack(ax, stack, alphas, labels=False)
            for i in reversed(range(n)):   # top first, so each moving plate ends on top
                mpl.draw_segment(ax, pts[i], style.segment_color(i))
            mpl.label_points(ax, pts[0], fan=False)
            groups.append([v for p in pts for v in p.values()])
            ax.set_title(title)
            mpl.axes_off(ax)
        mpl.same_scale(axes, groups, pad=0.1)
        fig.tight_layout()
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


def figure_lambda_study(study: LambdaStudy, rule: str = "largest_l1") -> Figure:
    """Fig. 4: l1 and l2 of the optimal designs against lambda, and their energies.

    ``study`` is :func:`tenstack.paper.lambda_study.lambda_study`'s result. The band is
    the whole optimal interval of l1 (and of l2 = lambda l1) at each lambda.
    """
    rows = study.rows
    lam = np.array([r.lambda_ for r in rows])
    l1 = np.array([r.designs[rule].segment.l1 for r in rows])
    l2 = np.array([r.designs[rule].segment.l2 for r in rows])
    lo = np.array([r.l1_grid_min for r in rows])
    hi = np.array([r.l1_sup for r in rows])
    fig, axes = mpl.new_figure(style.PAGE_WIDTH, style.PAGE_WIDTH * 0.42, ncols=2)
    with style.use():
        ax = axes[0]
        ax.fill_between(lam, lo, hi, color=style.L1_COLOR, alpha=style.BAND_ALPHA, lw=0,
                        label=r"optimal $l_1$ interval")
        ax.fill_between(lam, lam * lo, lam * hi, facecolor="none", edgecolor=style.L2_COLOR,
                        hatch="////", lw=0, alpha=0.5, label=r"optimal $l_2$ interval")
        ax.plot(lam, l1, color=style.L1_COLOR, marker="o", ms=3, label=r"$l_1$ (largest)")
        ax.plot(lam, l2, color=style.L2_COLOR, marker="o", ms=3, label=r"$l_2 = \lambda l_1$")
        ax.set_xlabel(r"$\lambda$")
        ax.set_ylabel("length")
        ax.set_ylim(0, 4.7)
        ax.set_title(r"optimal designs ($\alpha_{sing} = \pi/2$, $h_1 = 0$)")
        ax.legend(frameon=False, loc="upper right")
        ax = axes[1]
        d = [r.designs[rule] for r in rows]
        ax.plot(lam, [x.report.E_home for x in d], marker="o", ms=3,
                color=style.SEGMENT_COLORS[0], label=r"$E(0)$")
        ax.plot(lam, [x.report.E_sing for x in d], marker="s", ms=3,
                color=style.SEGMENT_COLORS[2], label=r"$E(\alpha_{sing})$")
        ax.plot(lam, [x.delta_E for x in d], ls="--", color=style.SEGMENT_COLORS[3],
                label=r"$E(\alpha_{sing}) - E(0)$")
        ax.plot(lam, [x.report.total_energy for x in d], marker="^", ms=3,
                color=style.SEGMENT_COLORS[1], label=r"$E_t$")
        bad = [i for i, x in enumerate(d) if x.report.home != "stable"
               or not x.report.stable_up_to_singularity]
        if bad:
            ax.plot(lam[bad], [d[i].report.total_energy for i in bad], "x", color=style.ACCENT,
                    ms=7, label="not stable")
        ax.set_xlabel(r"$\lambda$")
        ax.set_ylabel(r"energy ($k = 1$)")
        ax.set_title("stability of the optimal designs")
        ax.legend(frameon=False, loc="upper right")
        # where the widest optimal segment stops at the bound l1 < 4.5
        clipped = [r.lambda_ for r in rows if r.l1_sup_clipped_by_bound]
        if clipped:
            for a in axes:
                a.axvline(max(clipped), color=style.SINGULAR_COLOR, ls=":", lw=style.THIN)
            axes[0].annotate(r"$l_1 < 4.5$ bound", (max(clipped), 4.5), xytext=(4, -2),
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
