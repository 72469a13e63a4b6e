"""The explorer shows contact (issue 10, item 4): the verdict badge of each kind,
the contact points and short springs on the stack drawing, the spring law,
alpha_contact and the usable range beside alpha_sing, the clearance and
spring-law controls.

The badge is a pure function of the statics' result; each case is a real
result of :mod:`tenstack.statics`, not a hand-made one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("plotly")

from tenstack import statics
from tenstack.analysis.contact import ContactAngle, alpha_contact
from tenstack.analysis.singularity import singularities
from tenstack.explorer.badges import (
    Badge,
    badge,
    contact_label,
    contacts_text,
    equilibrium_badge,
    trajectory_badge,
)
from tenstack.explorer.controls import Controls, controls_from_design
from tenstack.explorer.marks import CONTACTS_TRACE, SHORT_SPRINGS_TRACE
from tenstack.explorer.views import (
    CONTACT_LIMITS_TRACE,
    FIRST_CONTACT_TRACE,
    alpha_contact_text,
    contact_where_text,
    segment_view,
    stack_view,
    usable_range_text,
)
from tenstack.io.designfile import Design, dump_design, loads_toml, parse_design
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack
from tenstack.statics.contacts import Contact

UNIT = Segment(1.0, 1.0, 1.0, 1.0, 1.0)


def _trace(fig, name: str):
    return next(t for t in fig.data if t.name is not None and t.name.startswith(name))


# ---------------------------------------------------------------- the badge


def test_a_free_stable_equilibrium_is_stable():
    stack = Stack.regular(UNIT, 3, Springs())
    eq = statics.equilibrium(stack, tensions=(0.1, 0.0))
    assert eq.success and eq.stable and eq.feasible and not eq.contacts
    assert equilibrium_badge(eq) == Badge("stable", "stable equilibrium")
    view = stack_view(Design(UNIT, Springs()), 3, "tension", (0.1, 0.0))
    assert (view.kind, view.verdict, view.stable) == ("stable", "stable equilibrium", True)
    assert view.contacts == ()
    assert len(_trace(view.figure, CONTACTS_TRACE).x) == 0


def test_the_unit_design_under_half_tension_is_stable_in_contact_and_names_the_bodies():
    stack = Stack.regular(UNIT, 3, Springs())
    eq = statics.equilibrium(stack, tensions=(0.5, 0.0))
    assert eq.success and eq.stable and eq.feasible and eq.contacts
    b = equilibrium_badge(eq)
    assert b.kind == "contact" and b.stable
    assert b.text.startswith("stable in contact: ")
    # segment A's plate is on its stop against the base plate (a1 on d1)
    assert "A plate on base plate" in b.text
    for c in eq.contacts:
        assert contact_label(c) in b.text
    view = stack_view(Design(UNIT, Springs()), 3, "tension", (0.5, 0.0))
    assert view.kind == "contact" and view.verdict.startswith("stable in contact: ")
    # the markers sit at the statics' contact points (the equilibrium reached from rest)
    marks = _trace(view.figure, CONTACTS_TRACE)
    got = sorted(zip(marks.x, marks.y, strict=True))
    want = sorted(c.point for c in eq.contacts)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    for c, text in zip(view.contacts, marks.hovertext, strict=True):
        assert contact_label(c) in text and f"{c.force:.4g}" in text and c.feature in text
    # touching bodies: the smallest gap is 0 to the statics' tolerance, shown as 0
    assert abs(eq.min_clearance) < 1e-9 and "min clearance 0  ·  " in view.readout
    for c in view.contacts:
        assert f"{contact_label(c)}: force {c.force:.4g}" in view.readout


def test_an_unstable_equilibrium_is_unstable():
    # Fig. 3 (right) of the paper: lambda = 0.5, the home pose is unstable
    stack = Stack.regular(Segment(1.0, 1.0, 1.0, 1.0, 0.5), 1, Springs())
    found = statics.equilibria(stack, tensions=(0.0, 0.0)).equilibria
    home = next(e for e in found if abs(e.alphas[0]) < 1e-9)
    assert home.success and home.feasible and not home.stable
    assert equilibrium_badge(home) == Badge("unstable", "unstable equilibrium")
    assert not equilibrium_badge(home).stable


@pytest.mark.slow
def test_no_feasible_equilibrium_gives_the_reason():
    stack = Stack.regular(UNIT, 2, Springs())
    eq = statics.equilibrium(stack, lengths=(0.1, 0.1))  # shorter than the cables can be
    assert not eq.success
    b = equilibrium_badge(eq)
    assert b == Badge("infeasible", f"no feasible equilibrium: {eq.reason}")
    assert "cannot be reached" in b.text
    # an equilibrium of the smooth model at a pose the bodies cannot take
    one = Stack.regular(UNIT, 1, Springs())
    found = statics.equilibria(one, tensions=(0.5, 0.0), include_infeasible=True).equilibria
    through = next(e for e in found if not e.feasible)
    assert through.success and through.stable
    b = equilibrium_badge(through)
    assert b.kind == "infeasible" and not b.stable
    assert "puts bodies through each other" in b.text
    # a command without equilibrium: the stack drawn at home, the badge grey
    view = stack_view(Design(UNIT, Springs()), 1, "length", (-2.0, -2.0))
    assert view.kind == "infeasible" and view.verdict.startswith("no feasible equilibrium: ")


def test_a_trajectorys_badge_is_its_last_equilibriums():
    stack = Stack.regular(UNIT, 3, Springs())
    s = np.linspace(0.0, 1.0, 5)[:, None]
    traj = statics.trajectory(stack, s * np.array([0.5, 0.0]))
    eq = statics.equilibrium(stack, tensions=(0.5, 0.0))
    last, first = trajectory_badge(traj), trajectory_badge(traj, 0)
    assert last.kind == equilibrium_badge(eq).kind == "contact"
    assert sorted(last.text.split(": ")[1].split(", ")) == \
        sorted(equilibrium_badge(eq).text.split(": ")[1].split(", "))
    assert first == Badge("stable", "stable equilibrium")  # at rest nothing touches


def test_contact_labels_name_the_higher_body_first():
    def c(a: str, b: str) -> Contact:
        return Contact((a, b), (0.0, 0.0), 1.0, "b0 on a1a2")

    assert contact_label(c("base", "A spine")) == "A spine on base plate"
    assert contact_label(c("A spine", "base")) == "A spine on base plate"
    assert contact_label(c("C plate", "B plate")) == "C plate on B plate"
    assert contact_label(c("A plate", "A spine")) == "A plate on A spine"
    many = [c("base", "A plate"), c("A plate", "base"), c("B plate", "base"),
            c("C plate", "base"), c("C plate", "A spine")]
    assert contacts_text(many) == ("A plate on base plate, B plate on base plate, "
                                   "C plate on base plate and 1 more")
    assert badge(True, True, True, many[:1]) == Badge("contact",
                                                       "stable in contact: A plate on base plate")
    assert badge(True, False, True, many[:1]).text == \
        "unstable equilibrium in contact (A plate on base plate)"


# ---------------------------------------------------------------- the drawing


@pytest.mark.parametrize("law", ["linear", "tension-only"])
def test_the_drawing_shows_the_spring_law_and_marks_the_short_springs(law):
    springs = Springs(law=law)
    view = stack_view(Design(UNIT, springs), 3, "tension", (0.5, 0.0))
    stack = Stack.regular(UNIT, 3, springs)
    eq = statics.equilibrium(stack, tensions=(0.5, 0.0))
    assert f"{law} springs" in view.figure.layout.title.text
    short = _trace(view.figure, SHORT_SPRINGS_TRACE)
    assert short.name == f"{SHORT_SPRINGS_TRACE} ({law} springs)" and short.showlegend
    drawn = {t.split(" shorter")[0] for t in short.hovertext if t}
    names = "ABC"
    want = {f"spring {names[i]}{j + 1}" for j in range(2) for i in range(3)
            if eq.short_springs[j][i]}
    assert drawn == want and want  # the left springs are shorter than l0 here
    means = "pushes" if law == "linear" else "slack"
    assert all(means in t for t in short.hovertext if t)


def test_a_clearance_moves_the_stops_the_stack_meets():
    bare = stack_view(Design(UNIT, Springs()), 1, "tension", (0.5, 0.0))
    thick = stack_view(Design(UNIT, Springs(), clearance=0.05), 1, "tension", (0.5, 0.0))
    assert bare.alphas is not None and thick.alphas is not None
    assert bare.alphas[0] == pytest.approx(alpha_contact(UNIT).alpha, abs=1e-9)
    assert thick.alphas[0] == pytest.approx(alpha_contact(UNIT, 0.05).alpha, abs=1e-9)
    assert thick.kind == "contact"


# ---------------------------------------------------------------- the segment panel


def test_the_segment_panel_shows_alpha_contact_beside_alpha_sing():
    view = segment_view(Design(UNIT, Springs()), 0.1)
    ca = alpha_contact(UNIT)
    assert view.contact == ca and view.alpha_sing == pytest.approx(math.pi / 4)
    assert ca.alpha == pytest.approx(1.1467652873, abs=1e-9)  # d1 on a1 (README)
    assert view.usable == min(view.alpha_sing, ca.alpha)
    assert alpha_contact_text(ca) == "65.7048° (1.146765 rad)"
    assert contact_where_text(ca) == "at α_contact base plate and moving plate touch: a1 on d1"
    # what alpha_contact returns when nothing touches before the joint range ends
    free = ContactAngle(math.pi, (math.pi, math.pi), ("", ""), "joint range |alpha| < pi",
                        (math.nan, math.nan))
    assert alpha_contact_text(free) == "none for |α| < 180°"
    assert contact_where_text(free).startswith("no contact")
    text = usable_range_text(view.alpha_sing, ca, 0.0)
    assert "45.0000°" in text and "α_sing" in text and "clearance c = 0" in text
    limits = _trace(view.figures[1], CONTACT_LIMITS_TRACE)
    d = math.degrees(ca.alpha)
    assert [v for v in limits.x if v is not None] == pytest.approx([-d, -d, d, d])
    # a clearance brings the contact closer; beyond it the readout says so
    short = Segment(0.2, 1.0, 0.2, 1.0, 1.0)  # alpha_contact = alpha_sing at c = 0 (d1 on a1)
    tv = segment_view(Design(short, Springs(), clearance=0.1), 0.68)
    assert tv.contact == alpha_contact(short, 0.1) and tv.contact.alpha < 0.68
    assert tv.usable == tv.contact.alpha < singularities(short).alpha_sing
    assert "(0.654399 rad, α_contact)  ·  clearance c = 0.1" in \
        usable_range_text(tv.alpha_sing, tv.contact, 0.1)
    assert "beyond the contact limit" in tv.readout
    assert "beyond the singular limit" not in tv.readout
    assert tv.verdict.endswith("; the bodies touch first, at ±α_contact")
    assert "touch first" not in view.verdict  # the unit design: alpha_sing comes first


@pytest.mark.parametrize("side", [1, -1])
def test_the_mechanism_marks_where_the_bodies_first_touch(side):
    seg = Segment(0.5, 1.0, 0.5, 2.0, 1.0)
    ca = alpha_contact(seg)
    assert ca.feature == "d1 on a1a2"
    view = segment_view(Design(seg, Springs()), side * 0.3)
    mark = _trace(view.figures[0], FIRST_CONTACT_TRACE)
    # the moving plate's corner (d1, mirrored: d2) on the base plate at +-alpha_contact
    corner = seg.points(side * ca.alpha)["d1" if side > 0 else "d2"]
    np.testing.assert_allclose((mark.x[0], mark.y[0]), corner, rtol=0, atol=1e-12)
    assert f"α = {side * math.degrees(ca.alpha):.4f}°" in mark.hovertext[0]
    assert ("d1 on a1a2" if side > 0 else "d2 on a2a1") in mark.hovertext[0]


# ---------------------------------------------------------------- the controls


def test_clearance_and_spring_law_controls_check_as_the_command_line_does():
    base = {"h1": 1.0, "h2": 1.0, "h3": 1.0, "l1": 1.0, "l2": 1.0, "lam": 1.0,
            "plate_mode": "l2", "k1": 1.0, "k2": 1.0, "free_length_ratio": 0.4}
    c = Controls.parse({**base, "clearance": 0.05, "spring_law": "tension-only"})
    design = c.design()
    assert design.clearance == 0.05 and design.springs.law == "tension-only"
    assert Controls.parse(base).design().clearance == 0.0  # absent: the defaults
    assert Controls.parse(base).spring_law == "linear"
    with pytest.raises(ValueError, match=r"clearance must lie in \[0, "):
        Controls.parse({**base, "clearance": -1.0}).design()
    with pytest.raises(ValueError, match="every parameter needs a value"):
        Controls.parse({**base, "clearance": None})
    with pytest.raises(ValueError, match="spring law must be linear or tension-only"):
        Controls.parse({**base, "spring_law": "cubic"})
    # a design file round trip keeps both ([contact] clearance, [springs] law)
    text = dump_design(design)
    back = parse_design(loads_toml(text, "d.toml"), "d.toml")
    assert (back.clearance, back.springs.law) == (0.05, "tension-only")
    shown = controls_from_design(back)
    assert (shown.clearance, shown.spring_law) == (0.05, "tension-only")
