"""What the explorer shows, as pure functions: a design in, figures and text out.

Every number comes from the library -- positions (eqs. 2-5), E(alpha)
(eq. 11), the certified alpha_sing (section 3), the stability verdict
(section 4), the batch kernel for the alpha_sing map, :mod:`tenstack.statics`
for the stack -- and :mod:`tenstack.plotting.plotly` draws it. Nothing here
knows Dash; the figures are plotly's (imported when a view is made, so the
module loads without the ``explore`` extra).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from tenstack.analysis.contact import ContactAngle, alpha_contact, usable_range
from tenstack.analysis.energy import energy, energy_report
from tenstack.batch.alpha_sing import alpha_sing
from tenstack.explorer.badges import BadgeKind, contact_label, trajectory_badge
from tenstack.explorer.controls import LINKED_AXES, MAP_AXES, MAP_RESOLUTION
from tenstack.explorer.marks import law_text, mark_stack
from tenstack.explorer.sliders import RANGES
from tenstack.io.designfile import Design
from tenstack.model.segment import PARAMETERS, Segment
from tenstack.model.stack import Stack
from tenstack.statics.contacts import Contact

if TYPE_CHECKING:
    import plotly.graph_objects as go

#: Commands sampled on the straight path from rest to the set command (the tip path).
STACK_PATH_STEPS = 25


@dataclass(frozen=True)
class SegmentView:
    """What the explorer shows for one segment design at one angle."""

    alpha_sing: float
    verdict: str
    stable: bool
    readout: str
    figures: tuple[go.Figure, go.Figure]  # mechanism, energy
    #: the first contact of the segment's bodies (certified), at the design's clearance
    contact: ContactAngle | None = None
    #: min(alpha_sing, alpha_contact): how far the segment really bends
    usable: float = float("nan")
    clearance: float = 0.0


#: A segment's own bodies for people (:func:`tenstack.kinematics.bodies.segment_bodies`).
SEGMENT_BODIES = {"base": "base plate", "spine": "spine", "plate": "moving plate"}


def alpha_sing_text(alpha_sing_rad: float) -> str:
    """alpha_sing for display: degrees (4 decimals) and radians."""
    return f"{math.degrees(alpha_sing_rad):.4f}° ({alpha_sing_rad:.6f} rad)"


def alpha_contact_text(contact: ContactAngle) -> str:
    """alpha_contact for display, as alpha_sing is (or that nothing touches)."""
    if not contact.bodies[0]:
        return "none for |α| < 180°"
    return alpha_sing_text(contact.alpha)


def contact_where_text(contact: ContactAngle) -> str:
    """Which bodies touch at alpha_contact, and what touches what."""
    if not contact.bodies[0]:
        return f"no contact ({contact.feature})"
    a, b = (SEGMENT_BODIES.get(n, n) for n in contact.bodies)
    return f"at α_contact {a} and {b} touch: {contact.feature}"


def usable_range_text(alpha_sing_rad: float, contact: ContactAngle, clearance: float) -> str:
    """The usable range min(alpha_sing, alpha_contact), and which limit it is."""
    usable = usable_range(alpha_sing_rad, contact)
    which = "α_contact" if contact.alpha < alpha_sing_rad else "α_sing"
    return (f"usable range = min(α_sing, α_contact) = {math.degrees(usable):.4f}° "
            f"({usable:.6f} rad, {which})  ·  clearance c = {clearance:g}")


def segment_view(design: Design, alpha: float) -> SegmentView:
    """Mechanism and E(alpha) figures, alpha_sing, alpha_contact at the design's
    clearance, the usable range and the verdict (sections 2-4)."""
    from tenstack.plotting import plotly as pp

    seg, springs = design.segment, design.springs
    report = energy_report(seg, springs)
    a_s = report.alpha_sing
    contact = alpha_contact(seg, design.clearance)
    if report.stable_up_to_singularity:
        verdict, stable = "stable from the home pose up to ±α_sing", True
    elif report.home == "stable":
        verdict, stable = "home pose stable, but E does not rise all the way to ±α_sing", False
    else:
        verdict, stable = f"home pose {report.home} (E''(0) = " \
                          f"{report.E_second_derivative_home:.4g})", False
    beyond = abs(alpha) > a_s
    rho1, rho2 = float(seg.rho(alpha, 1)), float(seg.rho(alpha, 2))
    readout = (f"α = {math.degrees(alpha):.2f}°  ·  E = {float(energy(seg, springs, alpha)):.5g}"
               f"  ·  ρ1 = {rho1:.4f}  ·  ρ2 = {rho2:.4f}  ·  l0 = {report.free_length:.4f}"
               f"  ·  {springs.law} springs"
               + ("  ·  beyond the singular limit" if beyond else "")
               + ("  ·  beyond the contact limit: the bodies pass through each other"
                  if abs(alpha) > contact.alpha else ""))
    energy_fig = pp.energy_figure(seg, springs, alpha, a_s)
    add_contact_limits(energy_fig, contact)
    mechanism = pp.mechanism_figure(seg, alpha, a_s)
    add_first_contact(mechanism, contact, -1 if alpha < 0 else 1)
    if contact.alpha < a_s:
        verdict += "; the bodies touch first, at ±α_contact"
    figs = (mechanism, energy_fig)
    return SegmentView(a_s, verdict, stable, readout, figs, contact,
                       usable_range(a_s, contact), design.clearance)


#: The name of the energy figure's trace at +-alpha_contact.
CONTACT_LIMITS_TRACE = "contact limits"
#: The name of the mechanism figure's marker of the first contact.
FIRST_CONTACT_TRACE = "first contact"


def add_first_contact(fig: go.Figure, contact: ContactAngle, side: int) -> None:
    """Mark where the bodies first touch, at alpha = side * alpha_contact (base frame).

    The point is :class:`~tenstack.analysis.contact.ContactAngle`'s at
    +alpha_contact; at -alpha_contact it is its mirror image about the spine
    (x -> -x: the segment is symmetric, eqs. 2-5).
    """
    import plotly.graph_objects as go

    from tenstack.plotting import style

    if not contact.bodies[0]:
        return
    x, y = contact.point
    a, b = (SEGMENT_BODIES.get(n, n) for n in contact.bodies)
    feature = contact.feature if side > 0 else contact.feature.translate(
        str.maketrans("12", "21"))
    fig.add_trace(go.Scatter(
        x=[side * x], y=[y], name=FIRST_CONTACT_TRACE, mode="markers",
        marker={"symbol": "x", "size": 11, "color": style.ACCENT,
                "line": {"width": 1.5, "color": style.SPINE_COLOR}},
        hovertext=[f"{a} and {b} touch here at α = {side * math.degrees(contact.alpha):.4f}°"
                   f" ({feature})"], hoverinfo="text"))


def add_contact_limits(fig: go.Figure, contact: ContactAngle) -> None:
    """Vertical lines at +-alpha_contact on E(alpha) (degrees), if the bodies touch."""
    import plotly.graph_objects as go

    from tenstack.plotting import style

    if not contact.bodies[0]:
        return
    curve = next(t for t in fig.data if t.name == "E")
    lo, hi = float(np.nanmin(curve.y)), float(np.nanmax(curve.y))
    d = math.degrees(contact.alpha)
    fig.add_trace(go.Scatter(x=[-d, -d, None, d, d], y=[lo, hi, None, lo, hi],
                             name=CONTACT_LIMITS_TRACE, mode="lines",
                             line={"color": style.ACCENT, "width": 1.2, "dash": "dashdot"},
                             hovertemplate=f"α_contact = ±{d:.4f}°<extra></extra>"))


def _axis_values(name: str, n: int) -> NDArray[np.float64]:
    lo, hi, _ = RANGES[name]
    return np.linspace(lo, hi, n)


def alpha_sing_map(segment: Segment, x: str, y: str, n: int = MAP_RESOLUTION
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """alpha_sing over the grid of parameters ``x`` and ``y``, the others held.

    Parameters are h1, h2, h3, l1, l2 and lambda (then l2 = lambda l1, section 5).
    Returns (xs, ys, alpha_sing[len(ys), len(xs)]) in radians, computed by the
    fast batch kernel :func:`tenstack.batch.alpha_sing.alpha_sing`.
    """
    for name in (x, y):
        if name not in MAP_AXES:
            raise ValueError(f"map axis must be one of {', '.join(MAP_AXES)}, got {name!r}")
    if x == y:
        raise ValueError("the map needs two different parameters")
    if {x, y} == LINKED_AXES:
        raise ValueError("l2 and lambda are not independent (l2 = lambda l1): pick another")
    xs, ys = _axis_values(x, n), _axis_values(y, n)
    X, Y = np.meshgrid(xs, ys)
    p: dict[str, float | NDArray[np.float64]] = dict(zip(PARAMETERS, segment.params,
                                                         strict=True))
    p[x if x != "lambda" else "_lam"] = X
    p[y if y != "lambda" else "_lam"] = Y
    if "_lam" in p:
        p["l2"] = p.pop("_lam") * p["l1"]
    return xs, ys, alpha_sing(*(p[k] for k in PARAMETERS))


def map_view(segment: Segment, x: str, y: str, n: int = MAP_RESOLUTION) -> go.Figure:
    """The heat-map figure for the current design (marked with a cross)."""
    from tenstack.plotting import plotly as pp

    xs, ys, z = alpha_sing_map(segment, x, y, n)
    value = {**dict(zip(PARAMETERS, segment.params, strict=True)), "lambda": segment.taper}
    held_names = [k for k in PARAMETERS if k not in (x, y)
                  and not (k == "l2" and "lambda" in (x, y))]
    held = ", ".join(f"{k}={value[k]:.3g}" for k in held_names)
    if "lambda" in (x, y):
        held += ", l2 = λ·l1"
    return pp.alpha_sing_map_figure(x if x != "lambda" else "λ", xs,
                                    y if y != "lambda" else "λ", ys, z,
                                    current=(value[x], value[y]), held=held)


def _clearance_shown(gap: float, stack: Stack) -> float:
    """The smallest gap for display: within the statics' feasibility tolerance of 0
    (:data:`~tenstack.statics.contacts.FEASIBLE_RTOL` x size) it is a touch, shown as 0."""
    from tenstack.statics import model
    from tenstack.statics.contacts import FEASIBLE_RTOL

    return 0.0 if abs(gap) <= FEASIBLE_RTOL * model(stack).size else gap


@dataclass(frozen=True)
class StackView:
    """What the explorer shows for the stack under one cable command."""

    figure: go.Figure
    verdict: str
    stable: bool
    readout: str
    tip: tuple[float, float, float] | None
    alphas: tuple[float, ...] | None
    #: the verdict's kind (:class:`~tenstack.explorer.badges.Badge`), for its colour
    kind: BadgeKind = "infeasible"
    #: the contacts of the equilibrium shown (marked in ``figure``)
    contacts: tuple[Contact, ...] = ()


def stack_view(design: Design, segments: int, mode: str, command: tuple[float, float]
               ) -> StackView:
    """The stack's equilibrium for a command, reached quasi-statically from rest.

    ``mode`` "tension": ``command`` = cable tensions (>= 0); "length": changes of
    the cable lengths from their home lengths. The path from the rest command
    to ``command`` is sampled (:data:`STACK_PATH_STEPS`) and followed with
    :func:`tenstack.statics.trajectory`; its tips are the traced path.
    """
    from tenstack import statics
    from tenstack.analysis.singularity import singularities
    from tenstack.kinematics.chain import cable_lengths
    from tenstack.model.stack import segment_names
    from tenstack.plotting import plotly as pp

    stack = Stack.regular(design.segment, int(segments), design.springs,
                          clearance=design.clearance)
    home = cable_lengths(stack, np.zeros(stack.n))
    u = np.asarray(command, dtype=float)
    if mode == "tension":
        start, target = np.zeros(2), u
    elif mode == "length":
        start, target = home, home + u
    else:
        raise ValueError(f"stack mode must be 'tension' or 'length', got {mode!r}")
    home_text = f"home cable lengths {home[0]:.4f}, {home[1]:.4f}"

    def at_home(title: str, verdict: str, path: NDArray[np.float64] | None = None
                ) -> StackView:
        """The stack drawn at home, saying why there is no equilibrium to show."""
        fig = pp.stack_figure(stack, np.zeros(stack.n), tip_path=path, title=title)
        return StackView(fig, verdict, False, home_text, None, None, "infeasible")

    s = np.linspace(0.0, 1.0, STACK_PATH_STEPS)[:, None]
    if design.springs.k1 == 0 and design.springs.k2 == 0:
        # without springs nothing holds the stack against the cables (and the
        # solver can search for a long time): say so instead of asking statics
        return at_home("Stack: no springs",
                       "no springs (k1 = k2 = 0): no elastic equilibrium to show")
    try:
        traj = statics.trajectory(stack, start + s * (target - start),
                                  mode="tension" if mode == "tension" else "length")
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        # degenerate designs (e.g. a zero-length cable at home) can defeat the
        # solver; the page says so instead of freezing the stack panel
        return at_home("Stack: statics failed", f"statics failed: {exc}")
    ok = np.asarray(traj.ok, dtype=bool)
    path = np.asarray(traj.tips)[ok, :2]
    verdict = trajectory_badge(traj)
    if not ok[-1]:
        return at_home("Stack: no equilibrium for this command", verdict.text, path)
    a = np.asarray(traj.alphas[-1], dtype=float)
    tip = np.asarray(traj.tips[-1], dtype=float)
    contacts = traj.contacts[-1] if traj.contacts else ()
    fig = pp.stack_figure(stack, a, tip_path=path, title="Stack (to scale), tip path from "
                          f"rest · {law_text(stack)} springs")
    mark_stack(fig, stack, a, contacts, traj.short_springs[-1])
    names = segment_names(stack.n)
    limits = [singularities(seg).alpha_sing for seg in stack.segments]  # section 3
    angles = ", ".join(f"α{names[i]} = {math.degrees(v):.2f}°"
                       + (" (beyond α_sing)" if abs(v) > limits[i] else "")
                       for i, v in enumerate(a))
    ten, lens = traj.tensions[-1], traj.lengths[-1]
    tip = tip + 0.0  # no "-0.0000" on display
    readout = (f"tip x = {tip[0]:.4f}, y = {tip[1]:.4f}, θ = {math.degrees(tip[2]):.2f}°  ·  "
               f"{angles}  ·  tensions {ten[0]:.4g}, {ten[1]:.4g}  ·  cable lengths "
               f"{lens[0]:.4f}, {lens[1]:.4f} (home {home[0]:.4f}, {home[1]:.4f})  ·  "
               f"min clearance {_clearance_shown(float(traj.min_clearance[-1]), stack):.4g}"
               + "".join(f"  ·  {contact_label(c)}: force {c.force:.4g}" for c in contacts))
    snaps = len(traj.snaps)
    text = verdict.text + (f", {snaps} snap-through(s) on the way" if snaps else "")
    return StackView(fig, text, verdict.stable, readout,
                     (float(tip[0]), float(tip[1]), float(tip[2])), tuple(float(v) for v in a),
                     verdict.kind, tuple(contacts))
