"""Commands on one segment: singularities, energy, kinematics (sections 2-4).

Each also says where the segment's bodies first touch (for the design's
clearance, ``--clearance`` or ``[contact] clearance``), with these JSON keys
(radians): ``clearance``; ``alpha_contact`` (the first |alpha| at which two
bodies touch, pi if none does for |alpha| < pi); ``contact_bodies`` (the two
bodies: "base", "spine", "plate"; empty if none), ``contact_feature`` (what
touches what, e.g. "d1 on a1", "c0 on a1a2"), ``contact_point`` ([x, y] in the
base frame at +alpha_contact, null if none); ``usable_range`` = min(alpha_sing,
alpha_contact). ``energy`` adds ``spring_law`` and ``slack_spring1`` /
``slack_spring2``: the intervals [lo, hi] of alpha within the usable range where
that spring is shorter than its free length (slack under ``tension-only``,
pushing under the paper's ``linear``). ``kinematics --alpha`` adds ``feasible``
(|alpha| <= alpha_contact), ``gap``, ``gap_bodies``, ``gap_feature``
(:class:`tenstack.analysis.contact.PoseGap`).
"""

from __future__ import annotations

import math
from typing import Annotated, Any

import typer

from tenstack.analysis.contact import ContactAngle, alpha_contact, pose_gap
from tenstack.analysis.energy import energy_report, slack
from tenstack.analysis.singularity import exact_singularities, singularities
from tenstack.cli import app
from tenstack.cli.common import (
    SpringFlags,
    angle_cells,
    design_units,
    emit_json,
    springs_for,
    table,
    with_design,
    with_springs,
)
from tenstack.cli.units_out import DIMENSIONLESS, keyed, units_json
from tenstack.io.designfile import Design
from tenstack.io.units import Kind, Units
from tenstack.model.segment import POINTS

JsonFlag = Annotated[bool, typer.Option("--json", help="print JSON (radians) instead of tables")]
DegFlag = Annotated[bool, typer.Option("--deg", help="angles given and shown in degrees")]


def _contact_fields(design: Design, alpha_sing: float) -> tuple[ContactAngle, dict[str, Any]]:
    """The first contact of the design's bodies (certified) and its JSON keys."""
    ca = alpha_contact(design.segment, design.clearance)
    touched = ca.alpha < math.pi or bool(ca.feature and ca.bodies[0])
    return ca, {"clearance": design.clearance, "alpha_contact": ca.alpha,
                "contact_bodies": [b for b in ca.bodies if b],
                "contact_feature": ca.feature if touched else "",
                "contact_point": list(ca.point) if touched else None,
                "usable_range": min(alpha_sing, ca.alpha)}


def _contact_lines(f: dict[str, Any], u: Units = DIMENSIONLESS) -> list[str]:
    """alpha_contact and the usable range for people (radians and degrees; lengths in
    the design file's unit when it has one)."""
    rad, degree = angle_cells(f["alpha_contact"])
    unit = u.suffix("length")
    if f["contact_bodies"]:
        (x, y), (b1, b2) = f["contact_point"], f["contact_bodies"]
        where = f"{b1} and {b2} touch: {f['contact_feature']}, at ({x:.6g}, {y:.6g}){unit}"
    else:
        where = "no contact for |alpha| < pi"
    urad, udeg = angle_cells(f["usable_range"])
    return [f"alpha_contact = {rad} rad = {degree} deg ({where}; clearance "
            f"{f['clearance']:g}{unit})",
            f"usable range = min(alpha_sing, alpha_contact) = {urad} rad = {udeg} deg"]


@app.command("singularities")
@with_design
def singularities_cmd(
    certified: Annotated[bool, typer.Option(help="also print the certified enclosures")] = False,
    exact: Annotated[bool, typer.Option(help="also print closed forms (sympy)")] = False,
    deg: DegFlag = False,
    json: JsonFlag = False,
    *, design_: Design,
) -> None:
    """Singular angles of both loops and alpha_sing (section 3)."""
    s = singularities(design_.segment)
    contact, fields = _contact_fields(design_, s.alpha_sing)
    out: dict[str, Any] = {"alpha_sing": s.alpha_sing, "loop1": list(s.loop1),
                           "loop2": list(s.loop2), **fields}
    if certified:
        out |= {"alpha_sing_interval": list(s.alpha_sing_interval),
                "alpha_contact_interval": list(contact.interval),
                "loop1_intervals": [list(i) for i in s.loop1_intervals],
                "loop2_intervals": [list(i) for i in s.loop2_intervals],
                "loop1_multiplicity": list(s.loop1_multiplicity),
                "loop2_multiplicity": list(s.loop2_multiplicity)}
    closed = {loop: [str(a.expr) for a in exact_singularities(design_.segment, loop)]
              for loop in (1, 2)} if exact else None
    if closed is not None:
        out["loop1_exact"], out["loop2_exact"] = closed[1], closed[2]
    u = design_units(design_)
    if json:
        emit_json(out | units_json(u))
        return
    cols = ["loop", "alpha [deg]" if deg else "alpha [rad]", "alpha [rad]" if deg else
            "alpha [deg]", "multiplicity"]
    if certified:
        cols.append("certified enclosure [rad]")
    if closed is not None:
        cols.append("closed form")
    rows = []
    for loop, angles, ints, mult in ((1, s.loop1, s.loop1_intervals, s.loop1_multiplicity),
                                     (2, s.loop2, s.loop2_intervals, s.loop2_multiplicity)):
        for i, a in enumerate(angles):
            rad, degree = angle_cells(a)
            row = [str(loop), degree if deg else rad, rad if deg else degree, str(mult[i])]
            if certified:
                row.append(f"[{ints[i][0]!r}, {ints[i][1]!r}]")
            if closed is not None:
                row.append(closed[loop][i])
            rows.append(row)
    table("Singular angles (eq. 9; loop 2 = -loop 1)", cols, rows)
    rad, degree = angle_cells(s.alpha_sing)
    typer.echo(f"alpha_sing = {rad} rad = {degree} deg")
    for line in _contact_lines(fields, u):
        typer.echo(line)


#: The energy report's quantities with a unit (total_energy: an energy x rad).
_ENERGY_KINDS: dict[str, Kind] = {
    "E_home": "energy", "E_sing": "energy", "E_sing_minus": "energy",
    "E_second_derivative_home": "energy", "free_length": "length", "clearance": "length",
    "contact_point": "length"}


@app.command("energy")
@with_springs
@with_design
def energy_cmd(json: JsonFlag = False, deg: DegFlag = False, *, design_: Design,
               springs_: SpringFlags) -> None:
    """Spring energy and stability of the home pose (section 4, eq. 11)."""
    springs = springs_for(design_, springs_)
    report = energy_report(design_.segment, springs)
    _contact, fields = _contact_fields(design_, report.alpha_sing)
    where = slack(design_.segment, springs, fields["usable_range"])
    out = {**report.to_dict(), **fields, "spring_law": springs.law,
           "slack_spring1": [list(i) for i in where.spring1],
           "slack_spring2": [list(i) for i in where.spring2]}
    u = design_units(design_)
    if json:
        emit_json(out | units_json(u))
        return
    angles = {"alpha_sing", "alpha_contact", "usable_range"}

    def cell(k: str, v: object) -> str:
        if k in angles and isinstance(v, float):
            rad, degree = angle_cells(v)
            return f"{degree} deg" if deg else rad
        if k.startswith("slack_"):
            spans = [(math.degrees(a), math.degrees(b)) if deg else (a, b) for a, b in v]  # type: ignore[attr-defined]
            return ", ".join(f"[{a:.10g}, {b:.10g}]" for a, b in spans) or "none"
        if k == "contact_point" and v is not None:
            return ", ".join(f"{x:.15g}" for x in v)  # type: ignore[attr-defined]
        if k == "contact_bodies":
            return " and ".join(v) or "none"  # type: ignore[arg-type]
        return f"{v:.15g}" if isinstance(v, float) else str(v)

    rows = [[f"{k} [{u.symbol('energy')}*rad]" if k == "total_energy" and not u.dimensionless
             else keyed(u, _ENERGY_KINDS, k), cell(k, v)] for k, v in out.items()]
    table("Energy and stability (eq. 11)", ["quantity", "value"], rows)
    if u.dimensionless:
        typer.echo("units: E_* in k l^2 (k the spring stiffness, l the design's length unit), "
                   "total_energy = integral of E d alpha in k l^2 rad, free_length in l, "
                   f"angles in {'deg' if deg else 'rad'}")
    else:
        typer.echo(f"units: E_* in {u.symbol('energy')}, total_energy = integral of E d alpha "
                   f"in {u.symbol('energy')}*rad, lengths in {u.symbol('length')}, "
                   f"angles in {'deg' if deg else 'rad'}")


@app.command("kinematics")
@with_design
def kinematics_cmd(
    alpha: Annotated[float | None, typer.Option(help="joint angle: inverse kinematics")] = None,
    rho1: Annotated[float | None, typer.Option(help="cable 1 length: direct kinematics")] = None,
    rho2: Annotated[float | None, typer.Option(help="cable 2 length: direct kinematics")] = None,
    deg: DegFlag = False,
    json: JsonFlag = False,
    *, design_: Design,
) -> None:
    """Points and cable lengths for alpha, or every alpha for a cable length."""
    given = [n for n, v in (("--alpha", alpha), ("--rho1", rho1), ("--rho2", rho2))
             if v is not None]
    if len(given) != 1:
        raise typer.BadParameter("give exactly one of --alpha, --rho1, --rho2")
    seg = design_.segment
    if alpha is not None:
        a = math.radians(alpha) if deg else alpha
        if not math.isfinite(a):
            raise typer.BadParameter(f"--alpha must be finite, got {alpha!r}")
        pts = seg.points(a)
        contact = alpha_contact(seg, design_.clearance)
        gap = pose_gap(seg, a, design_.clearance)
        out: dict[str, Any] = {
            "alpha": a,
            "points": {k: [float(x) for x in pts[k]] for k in POINTS},
            "rho1": float(seg.rho(a, 1)), "rho2": float(seg.rho(a, 2)),
            "drho1": float(seg.drho(a, 1)), "drho2": float(seg.drho(a, 2)),
            "clearance": design_.clearance, "alpha_contact": contact.alpha,
            "feasible": abs(a) <= contact.alpha, "gap": gap.gap,
            "gap_bodies": [b for b in gap.bodies if b], "gap_feature": gap.feature,
        }
        u = design_units(design_)
        if json:
            emit_json(out | units_json(u))
            return
        table(f"Points at alpha = {a!r} rad ({math.degrees(a):.10g} deg), eqs. 2-5",
              ["point", u.label("x", "length"), u.label("y", "length")],
              [[k, f"{v[0]:.15g}", f"{v[1]:.15g}"] for k, v in out["points"].items()])
        unit = u.suffix("length")
        for k in ("rho1", "rho2", "drho1", "drho2"):  # d rho / d alpha: a length per rad
            typer.echo(f"{k} = {out[k]:.15g}{unit}" + ("/rad" if unit and k[0] == "d" else ""))
        rad, degree = angle_cells(contact.alpha)
        verdict = "feasible" if out["feasible"] else "not feasible (the bodies pass through " \
            "each other)"
        typer.echo(f"{verdict}: |alpha| {'<=' if out['feasible'] else '>'} alpha_contact = "
                   f"{rad} rad = {degree} deg (clearance {design_.clearance:g}{unit})")
        typer.echo(f"gap = {gap.gap:.15g}{unit} ({' and '.join(out['gap_bodies'])}: "
                   f"{gap.feature})")
        return
    loop, length = (1, rho1) if rho1 is not None else (2, rho2)
    assert length is not None
    sols = seg.direct(length, loop)
    out = {"loop": loop, "rho": length,
           "alphas": [s.alpha for s in sols],
           "singular": [s.singular for s in sols],
           "multiplicity": [s.multiplicity for s in sols],
           "intervals": [list(s.interval) for s in sols]}
    u = design_units(design_)
    if json:
        emit_json(out | units_json(u))
        return
    if not sols:
        unit = u.suffix("length")
        typer.echo(f"rho{loop} = {length!r}{unit} cannot be reached: no pose gives it")
        return
    rows = []
    for s in sols:
        rad, degree = angle_cells(s.alpha)
        rows.append([degree if deg else rad, rad if deg else degree,
                     "yes" if s.singular else "no"])
    table(f"Poses with rho{loop} = {length!r}{u.suffix('length')}"
          " (direct kinematics)",
          ["alpha [deg]" if deg else "alpha [rad]", "alpha [rad]" if deg else "alpha [deg]",
           "singular (double)"], rows)
