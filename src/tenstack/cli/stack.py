"""``tenstack stack ...``: the stack driven by two cables (issue 4, paper sec. 6).

Equilibrium under tension or length control, trajectories with snap-through
and singular-crossing reports, workspace, and tip loads (compliance and
critical load). Same design options, design file and error rules as the
segment commands; written files are atomic (no partial file on error).
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer

from tenstack.cli import app
from tenstack.cli.cables import (
    EntryOpt,
    FrictionOpt,
    StiffnessOpt,
    cables_of,
    eyelet_cells,
    eyelet_header,
    eyelet_rows,
)
from tenstack.cli.common import (
    Segments,
    SpringFlags,
    check_count,
    check_direction,
    check_numbers,
    design_units,
    emit_json,
    lazy_module,
    stack_of,
    table,
    with_design,
    with_springs,
)
from tenstack.cli.units_out import DIMENSIONLESS, keyed, units_json
from tenstack.io import paths
from tenstack.io.atomic import write_files
from tenstack.io.designfile import Design
from tenstack.io.jsonio import json_ready
from tenstack.io.units import Kind, Units
from tenstack.model.stack import Stack, segment_names

if TYPE_CHECKING:
    from tenstack import statics
else:  # statics pulls in scipy (0.3 s): load it when a stack command runs, not at start-up
    statics = lazy_module("tenstack.statics")

stack_app = typer.Typer(
    name="stack",
    help="The stack of segments driven by two cables: equilibrium, trajectory, workspace, "
         "loads.",
    no_args_is_help=True,
    rich_markup_mode=None,
)
app.add_typer(stack_app, name="stack")

JsonFlag = Annotated[bool, typer.Option("--json", help="print JSON (radians) instead of tables")]
Pair = tuple[float, float]
Tensions = Annotated[Pair | None, typer.Option(
    "--tensions", help="tension control: cable tensions T_left T_right (>= 0)")]
Lengths = Annotated[Pair | None, typer.Option(
    "--lengths", help="length control: commanded cable lengths L_left L_right (> 0)")]
TipForce = Annotated[Pair, typer.Option("--tip-force", help="tip force FX FY (base frame)")]
TipMoment = Annotated[float, typer.Option("--tip-moment", help="tip moment M (counter-clockwise)")]
ModeOpt = Annotated[str, typer.Option("--mode", help="'tension' or 'length' control")]
OutOpt = Annotated[Path, typer.Option("--out", help="output stem: writes STEM.csv, STEM.png, "
                                      "STEM.pdf")]


def _mode(mode: str) -> statics.Mode:
    if mode not in ("tension", "length"):
        raise typer.BadParameter(f"--mode must be 'tension' or 'length', got {mode!r}")
    return "tension" if mode == "tension" else "length"


#: The most commands a trajectory takes (--steps, and a --back path doubles it).
MAX_STEPS = 1_000_000


def _check_command(tensions: Pair | None, lengths: Pair | None, tip_force: Pair,
                   tip_moment: float) -> None:
    """Every number of a command finite and in range before any arithmetic (the
    signs are the library's to check: its messages say why, "a cable cannot push")."""
    check_numbers("--tensions", tensions)
    check_numbers("--lengths", lengths)
    check_numbers("--tip-force", tip_force)
    check_numbers("--tip-moment", tip_moment)


def _one_command(tensions: Pair | None, lengths: Pair | None) -> None:
    if (tensions is None) == (lengths is None):
        raise typer.BadParameter("give exactly one of --tensions T1 T2 or --lengths L1 L2")


def _eq_dict(stack: Stack, eq: statics.Equilibrium, units: Units = DIMENSIONLESS
             ) -> dict[str, Any]:
    out = eq.to_dict()
    if eq.success:
        c = statics.curvature(stack, eq.alphas)
        out["radius"] = json_ready(float(c.radius))
        out["curvature"] = float(c.curvature)
    return out | units_json(units)


def _tip_label(u: Units, sep: str = " [length]") -> str:
    """The tip's columns: x, y in the file's length unit, theta in radians."""
    if u.dimensionless:
        return f"tip x, y{sep}, theta" + (" [rad]" if sep else "")
    return f"tip x, y [{u.symbol('length')}], theta [rad]"


def _fmt(v: float) -> str:
    return f"{v:.10g}" if math.isfinite(v) else str(v)


def _print_equilibrium(stack: Stack, eq: statics.Equilibrium, title: str,
                       u: Units = DIMENSIONLESS) -> None:
    m = statics.model(stack)
    if not eq.success:
        title = f"{title}: not reached, the last pose on the path (reason below)"
    rows = []
    for i, name in enumerate(segment_names(stack.n)):
        a = float(eq.alphas[i])
        rows.append([name, _fmt(a), _fmt(math.degrees(a)), _fmt(float(m.alpha_sing[i])),
                     "yes" if eq.beyond_singularity and eq.beyond_singularity[i] else "no"])
    table(title, ["segment", "alpha [rad]", "alpha [deg]", "alpha_sing [rad]",
                  "beyond alpha_sing"], rows)
    d = _eq_dict(stack, eq)
    lines = [
        ("stable", str(eq.stable)), ("reason", eq.reason),
        (u.label("tensions (left, right)", "force"),
         ", ".join(_fmt(float(v)) for v in eq.tensions)),
        (u.label("cable lengths (left, right)", "length"),
         ", ".join(_fmt(float(v)) for v in eq.lengths)),
        (_tip_label(u), ", ".join(_fmt(float(v)) for v in eq.tip)),
        (u.label("spring energy E", "energy"), _fmt(eq.energy)),
        (u.label("potential Pi", "energy"), _fmt(eq.potential)),
        (u.label("radius of curvature", "length"), "nan" if not eq.success
         else "inf (straight)" if d.get("radius") is None else _fmt(d["radius"])),
        (u.label("smallest Hessian eigenvalue", "energy"), _fmt(eq.min_eigenvalue)),
        (u.label("residual |grad|", "energy"), _fmt(eq.residual)),
        ("feasible", str(eq.feasible)),
        (u.label("min clearance", "length"), _fmt(eq.min_clearance)),
    ]
    if eq.friction is not None:  # Hill's criterion, or only the model's damping
        lines.insert(1, ("stability", eq.friction.stability))
    if eq.commanded is not None:
        lines.insert(4 + (eq.friction is not None), (u.label("commanded lengths", "length"),
                         ", ".join(_fmt(float(v)) for v in eq.commanded)))
    for snap in eq.snaps:
        lines.append((f"{snap.kind} on the way", f"at command {_fmt(snap.command[0])}, "
                      f"{_fmt(snap.command[1])}"))
    for c in eq.contacts:
        lines.append((f"contact {c.bodies[0]} / {c.bodies[1]}", _contact_text(c)))
    # a failed solve has no pose to flag springs at: its flags are empty
    short = [f"{side} {name}" for side, flags in zip(("left", "right"), eq.short_springs,
                                                     strict=True) if flags
             for name, f in zip(segment_names(stack.n), flags, strict=True) if f]
    if short:
        lines.append(("springs shorter than l0", ", ".join(short)))
    table("", ["quantity", "value"], [[k, v] for k, v in lines])
    if eq.friction is not None:
        table("Eyelets (base first)", ["cable", "eyelet", "state", "wrap angle [rad]",
                                       u.label("piece tension", "force")],
              eyelet_rows(stack, eq.friction))


def _contact_text(c: statics.Contact) -> str:
    return (f"{c.feature} at ({c.point[0]:.6g}, {c.point[1]:.6g}), force {c.force:.6g}")


@stack_app.command("equilibrium")
@with_springs
@with_design
def equilibrium_cmd(
    tensions: Tensions = None,
    lengths: Lengths = None,
    tip_force: TipForce = (0.0, 0.0),
    tip_moment: TipMoment = 0.0,
    segments: Segments = None,
    all_: Annotated[bool, typer.Option("--all", help="every equilibrium (quasi-random starts "
                                       "over |alpha| < pi), with its stability and contacts")]
    = False,
    starts: Annotated[int, typer.Option(
        "--starts", help="--all: the budget of starts (a Sobol sequence, seeded)")]
    = 1024,
    include_infeasible: Annotated[bool, typer.Option(
        "--include-infeasible", help="--all: list stationary points where bodies pass "
        "through each other too")] = False,
    friction: FrictionOpt = None,
    entry: EntryOpt = None,
    cable_stiffness: StiffnessOpt = None,
    json: JsonFlag = False,
    *, design_: Design, springs_: SpringFlags,
) -> None:
    """Equilibrium of the stack for cable tensions or cable lengths (+ tip load).

    Default: the stable equilibrium reached quasi-statically from the rest pose.
    """
    _one_command(tensions, lengths)
    _check_command(tensions, lengths, tip_force, tip_moment)
    stack = stack_of(design_, springs_, segments)
    cables = cables_of(design_, friction, entry, cable_stiffness)
    u = design_units(design_)
    if all_:
        if not cables.frictionless:
            raise typer.BadParameter("--all lists the equilibria of frictionless eyelets; with "
                                     "friction an equilibrium depends on the path to it")
        if starts < 1:
            raise typer.BadParameter(f"--starts must be >= 1, got {starts}")
        eqs = statics.equilibria(stack, tensions, lengths, tip_force, tip_moment,
                                 starts=starts, include_infeasible=include_infeasible)
        if json:
            if eqs.budget_reached:
                typer.echo(f"tenstack: note: {eqs.reason}", err=True)
            emit_json([_eq_dict(stack, e, u) for e in eqs])
            return
        rows = [[str(k), ", ".join(f"{v:.6g}" for v in e.alphas),
                 ", ".join(f"{v:.6g}" for v in e.tensions),
                 ", ".join(f"{v:.6g}" for v in e.tip), f"{e.energy:.6g}", str(e.stable),
                 str(e.feasible), "; ".join(f"{c.bodies[0]}/{c.bodies[1]}" for c in e.contacts)
                 or "-"]
                for k, e in enumerate(eqs)]
        table(f"Every equilibrium found ({len(eqs)})",
              ["#", "alphas [rad]", u.label("tensions", "force"), _tip_label(u, ""),
               u.label("E", "energy"), "stable", "feasible", "contacts"], rows)
        typer.echo(eqs.reason)
        return
    eq = statics.equilibrium(stack, tensions, lengths, tip_force, tip_moment, cables=cables)
    if json:
        emit_json(_eq_dict(stack, eq, u))
        return
    _print_equilibrium(stack, eq, "Equilibrium (" + ("tension" if tensions is not None
                                                     else "length") + " control)", u)


def _commands(frm: Pair | None, to: Pair | None, steps: int, back: bool,
              path: Path | None) -> np.ndarray:
    if path is not None:
        if frm is not None or to is not None:
            raise typer.BadParameter("give --path FILE or --from/--to, not both")
        cmds = paths.read_plain_commands(path)
    else:
        if frm is None or to is None:
            raise typer.BadParameter("give --from V1 V2 and --to V1 V2 (or --path FILE)")
        if steps < 2:
            raise typer.BadParameter(f"--steps must be >= 2, got {steps}")
        cmds = paths.straight(frm, to, steps)
    return paths.there_and_back(cmds) if back else cmds


def _csv(header: list[str], rows: list[list[Any]]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([f"{v:.17g}" if isinstance(v, float) else v for v in r])
    return buf.getvalue()


def _state_header(stack: Stack, u: Units) -> list[str]:
    """CSV columns of an equilibrium state, shared by trajectory and workspace files
    (angles in radians; the others in the design file's units when it has them)."""
    return [*[f"alpha_{n}" for n in segment_names(stack.n)], u.label("x", "length"),
            u.label("y", "length"), "theta", u.label("tension_left", "force"),
            u.label("tension_right", "force"), u.label("length_left", "length"),
            u.label("length_right", "length"), u.label("energy", "energy"),
            u.label("radius", "length")]


def _state_cells(result: statics.Trajectory | statics.Workspace, at: Any) -> list[Any]:
    """The state at index ``at`` (a step, or a grid cell) in the order of _state_header."""
    return [*map(float, result.alphas[at]), *map(float, result.tips[at]),
            *map(float, result.tensions[at]), *map(float, result.lengths[at]),
            float(result.energy[at]), float(result.radius[at])]


def _command_header(mode: str, u: Units) -> list[str]:
    c = "cmd_tension" if mode == "tension" else "cmd_length"
    kind: Kind = "force" if mode == "tension" else "length"
    return [u.label(f"{c}_left", kind), u.label(f"{c}_right", kind)]


def _eyelet_header(stack: Stack, u: Units) -> list[str]:
    """The eyelet columns, the piece tensions in the file's force unit."""
    return [u.label(h, "force") if h.startswith("piece_tension") else h
            for h in eyelet_header(stack)]


def _contacts_cell(contacts: tuple[statics.Contact, ...]) -> str:
    """One CSV cell: 'bodies|bodies@x,y:force' per contact, ';' between them."""
    return ";".join(f"{c.bodies[0]}|{c.bodies[1]}@{c.point[0]:.9g},{c.point[1]:.9g}:"
                    f"{c.force:.9g}" for c in contacts)


def _trajectory_csv(stack: Stack, tr: statics.Trajectory, u: Units) -> str:
    header = ["step", *_command_header(tr.mode, u), *_state_header(stack, u), "stable", "ok",
              "feasible", "in_contact", u.label("min_clearance", "length"), "contacts"]
    rows = [[i, *map(float, tr.commands[i]), *_state_cells(tr, i), int(tr.stable[i]),
             int(tr.ok[i]), int(tr.feasible[i]), int(tr.in_contact[i]),
             float(tr.min_clearance[i]), _contacts_cell(tr.contacts[i])]
            for i in range(len(tr.commands))]
    if tr.friction:  # eyelet friction: the state of every eyelet and every piece's tension
        header += _eyelet_header(stack, u)
        rows = [r + eyelet_cells(stack, tr.friction[i]) for i, r in enumerate(rows)]
    return _csv(header, rows)


@stack_app.command("trajectory")
@with_springs
@with_design
def trajectory_cmd(
    mode: ModeOpt = "tension",
    frm: Annotated[Pair | None, typer.Option("--from", help="first command V1 V2")] = None,
    to: Annotated[Pair | None, typer.Option("--to", help="last command V1 V2")] = None,
    steps: Annotated[int, typer.Option(help="number of commands from --from to --to")] = 200,
    back: Annotated[bool, typer.Option("--back", help="return along the same path "
                                       "(shows hysteresis)")] = False,
    path: Annotated[Path | None, typer.Option("--path", help="CSV of commands, two columns")]
    = None,
    tip_force: TipForce = (0.0, 0.0),
    tip_moment: TipMoment = 0.0,
    segments: Segments = None,
    out: OutOpt = Path("trajectory"),
    figure: Annotated[bool, typer.Option(help="write the figure")] = True,
    friction: FrictionOpt = None,
    entry: EntryOpt = None,
    cable_stiffness: StiffnessOpt = None,
    json: JsonFlag = False,
    *, design_: Design, springs_: SpringFlags,
) -> None:
    """Quasi-static path of equilibria; reports snap-throughs and singular crossings.

    In the event tables, step is the row of the CSV (one per command) and s in
    (0, 1] is where on the straight stretch from command step-1 to command step
    the event was located (s = 1: at the command itself).
    """
    md = _mode(mode)
    check_numbers("--from", frm)
    check_numbers("--to", to)
    check_count("--steps", steps, 2, MAX_STEPS)
    _check_command(None, None, tip_force, tip_moment)
    stack = stack_of(design_, springs_, segments)
    u = design_units(design_)
    cmds = _commands(frm, to, steps, back, path)
    tr = statics.trajectory(stack, cmds, md, tip_force, tip_moment,
                            cables=cables_of(design_, friction, entry, cable_stiffness))
    files: dict[str, str | bytes] = {f"{out}.csv": _trajectory_csv(stack, tr, u)}
    if figure:
        from tenstack.plotting import mpl

        fig = mpl.trajectory_figure(stack, tr, units=u)
        files.update({f"{out}.{fmt}": data for fmt, data in mpl.render(fig).items()})
    written = [str(p) for p in write_files(files)]
    report = {
        "success": tr.success, "reason": tr.reason, "mode": tr.mode, "steps": len(cmds),
        "stable_steps": int(tr.stable.sum()), "failed_steps": int((~tr.ok).sum()),
        "snap_throughs": [s.to_dict() for s in tr.snaps],
        "singular_crossings": [c.to_dict() for c in tr.crossings],
        "feasible_steps": int(tr.feasible.sum()),
        "contact_steps": int(tr.in_contact.sum()),
        "contact_events": [e.to_dict() for e in tr.events],
        "files": written, **units_json(u),
    }
    if tr.friction and tr.friction[-1] is not None:
        report["eyelet_events"] = [e.to_dict() for e in tr.friction[-1].events]
    if json:
        emit_json(report)
        return
    rows = [[str(s.step), f"{s.s:.6f}", ", ".join(f"{v:.6g}" for v in s.command[:2]), s.kind,
             ", ".join(f"{v:.4g}" for v in s.alphas_before),
             ", ".join(f"{v:.4g}" for v in s.alphas_after),
             f"{math.dist(s.tip_before[:2], s.tip_after[:2]):.4g}"] for s in tr.snaps]
    table(f"Snap-throughs ({len(tr.snaps)})",
          ["step", "s", u.label("command", "force" if md == "tension" else "length"), "kind",
           "alphas before", "alphas after", u.label("tip jump", "length")], rows)
    rows = [[str(c.step), f"{c.s:.6f}", c.name, f"{c.alpha_sing:.6g}", c.direction]
            for c in tr.crossings]
    table(f"Singular-angle crossings ({len(tr.crossings)})",
          ["step", "s", "segment", "alpha_sing [rad]", "direction"], rows)
    rows = [[str(e.step), f"{e.s:.6f}", e.kind, f"{e.bodies[0]} / {e.bodies[1]}", e.feature,
             f"{e.point[0]:.4g}, {e.point[1]:.4g}"] for e in tr.events]
    table(f"Contact events ({len(tr.events)})",
          ["step", "s", "event", "bodies", "feature", u.label("point", "length")], rows)
    typer.echo(f"{len(cmds)} commands, {int(tr.stable.sum())} stable, "
               f"{int((~tr.ok).sum())} without equilibrium; {tr.reason}")
    typer.echo("wrote " + ", ".join(written))


def _workspace_csv(stack: Stack, ws: statics.Workspace, u: Units) -> str:
    """Every command of the grid, with ``ok``, ``feasible`` and ``in_contact`` columns."""
    header = [*_command_header(ws.mode, u), *_state_header(stack, u), "stable", "ok",
              "feasible", "in_contact", u.label("min_clearance", "length")]
    g1, g2 = ws.grid
    rows = [[float(g1[i]), float(g2[j]), *_state_cells(ws, (i, j)), int(ws.stable[i, j]),
             int(ws.ok[i, j]), int(ws.feasible[i, j]), int(ws.in_contact[i, j]),
             float(ws.min_clearance[i, j])]
            for i in range(len(g1)) for j in range(len(g2))]
    return _csv(header, rows)


@stack_app.command("workspace")
@with_springs
@with_design
def workspace_cmd(
    mode: ModeOpt = "tension",
    first: Annotated[Pair | None, typer.Option(
        "--first", help="range LO HI of the left command (default: tensions 0..k L_home(A); "
        "lengths 0.6..1.4 x the home cable length)")] = None,
    second: Annotated[Pair | None, typer.Option(
        "--second", help="range LO HI of the right command (default: as --first)")] = None,
    grid: Annotated[tuple[int, int], typer.Option("--grid", help="grid points N1 N2")]
    = (60, 60),
    tip_force: TipForce = (0.0, 0.0),
    tip_moment: TipMoment = 0.0,
    segments: Segments = None,
    out: OutOpt = Path("workspace"),
    friction: FrictionOpt = None,
    entry: EntryOpt = None,
    cable_stiffness: StiffnessOpt = None,
    json: JsonFlag = False,
    *, design_: Design, springs_: SpringFlags,
) -> None:
    """Tip positions and orientations at stable equilibria over a grid of commands."""
    md = _mode(mode)
    check_numbers("--first", first)
    check_numbers("--second", second)
    _check_command(None, None, tip_force, tip_moment)
    stack = stack_of(design_, springs_, segments)
    if grid[0] < 1 or grid[1] < 1 or grid[0] * grid[1] > 1_000_000:
        raise typer.BadParameter(f"--grid must be positive with at most 1e6 points: {grid}")
    m = statics.model(stack)
    if md == "tension":
        default: Pair = (0.0, float(m.stiffness * m.home_lengths[0]))
    else:
        home = float(np.sum(m.home_lengths))
        default = (0.6 * home, 1.4 * home)
    r1 = first if first is not None else default
    r2 = second if second is not None else r1
    ws = statics.workspace(stack, md, r1, r2, grid, tip_force, tip_moment,
                           cables=cables_of(design_, friction, entry, cable_stiffness))
    from tenstack.plotting import mpl

    u = design_units(design_)
    fig = mpl.workspace_figure(stack, ws, units=u)
    files: dict[str, str | bytes] = {f"{out}.csv": _workspace_csv(stack, ws, u)}
    files.update({f"{out}.{fmt}": data for fmt, data in mpl.render(fig).items()})
    written = [str(p) for p in write_files(files)]
    tips = ws.tips[ws.stable]
    summary: dict[str, Any] = {
        "mode": ws.mode, "grid": list(grid), "first": list(r1), "second": list(r2),
        "points": int(grid[0] * grid[1]), "stable": int(ws.stable.sum()),
        "without_equilibrium": int((~ws.ok).sum()), "snap_throughs": ws.snaps,
        "infeasible": int((ws.ok & ~ws.feasible).sum()),
        "in_contact": int((ws.stable & ws.in_contact).sum()),
        "files": written,
    }
    if len(tips):
        summary |= {"x_range": [float(tips[:, 0].min()), float(tips[:, 0].max())],
                    "y_range": [float(tips[:, 1].min()), float(tips[:, 1].max())],
                    "theta_range": [float(tips[:, 2].min()), float(tips[:, 2].max())]}
        radii = ws.radius[ws.stable]
        finite = radii[np.isfinite(radii)]
        if len(finite):
            summary["min_radius"] = float(finite.min())
    summary |= units_json(u)
    if json:
        emit_json(summary)
        return
    command: Kind = "force" if md == "tension" else "length"
    kinds: dict[str, Kind] = {"first": command, "second": command, "x_range": "length",
                              "y_range": "length", "min_radius": "length"}
    rows = [[keyed(u, kinds, k), str(v)] for k, v in summary.items()
            if k not in ("files", "units")]
    table("Workspace", ["quantity", "value"], rows)
    typer.echo("wrote " + ", ".join(written))


@stack_app.command("load")
@with_springs
@with_design
def load_cmd(
    tensions: Tensions = None,
    lengths: Lengths = None,
    direction: Annotated[tuple[float, float, float], typer.Option(
        "--direction", help="load direction UX UY UM (force and moment parts)")]
    = (0.0, -1.0, 0.0),
    max_load: Annotated[float | None, typer.Option(
        "--max-load", help="largest load magnitude searched (default 100 k x size)")] = None,
    segments: Segments = None,
    json: JsonFlag = False,
    *, design_: Design, springs_: SpringFlags,
) -> None:
    """Tip compliance/stiffness at the equilibrium and the critical tip load."""
    _one_command(tensions, lengths)
    _check_command(tensions, lengths, (0.0, 0.0), 0.0)
    check_direction("--direction", direction)
    if max_load is not None:
        check_numbers("--max-load", max_load, nonnegative=True)
    stack = stack_of(design_, springs_, segments)
    eq = statics.equilibrium(stack, tensions, lengths)
    comp = statics.compliance(stack, eq)
    crit = statics.critical_load(stack, tensions, lengths, direction, max_load)

    u = design_units(design_)
    out: dict[str, Any] = {
        "equilibrium": _eq_dict(stack, eq),
        "compliance": json_ready(comp.compliance), "stiffness": json_ready(comp.stiffness),
        "compliance_rank": comp.rank, "compliance_success": comp.success,
        "critical_load": crit.load if crit.success else None,
        "critical_wrench": list(crit.wrench) if crit.success else None,
        "direction": list(crit.direction), "critical_success": crit.success,
        "critical_reason": crit.reason,
        "critical_alphas": [float(v) for v in crit.equilibrium.alphas],
        "critical_min_eigenvalue": json_ready(crit.equilibrium.min_eigenvalue),
        "after": _eq_dict(stack, crit.after) if crit.after is not None else None,
        **units_json(u),
    }
    if json:
        emit_json(out)
        return
    _print_equilibrium(stack, eq, "Equilibrium", u)
    # an entry of C has the unit of its row over its column's (K: column over row)
    motion = [u.label("x", "length"), u.label("y", "length"), "theta" if u.dimensionless
              else "theta [rad]"]
    load = [u.label("Fx", "force"), u.label("Fy", "force"), u.label("M", "energy")]
    table("Tip compliance C: d(x, y, theta) = C d(Fx, Fy, M)", ["", *load],
          [[motion[i], *(f"{v:.6g}" for v in comp.compliance[i])] for i in range(3)])
    # K's rows are loads (the dimensionless table has always named them x, y, theta)
    rows_k = motion if u.dimensionless else load
    table("Tip stiffness K = C^-1" + ("" if comp.rank == 3 else " (pseudo-inverse)"),
          ["", *motion],
          [[rows_k[i], *(f"{v:.6g}" for v in comp.stiffness[i])] for i in range(3)])
    if crit.success:
        wrench = "Fx, Fy, M" if u.dimensionless else \
            f"Fx, Fy [{u.symbol('force')}], M [{u.symbol('energy')}]"
        typer.echo(f"critical load along ({', '.join(f'{v:.4g}' for v in crit.direction)}): "
                   f"{crit.load:.10g}{u.suffix('force')}"
                   f"  (wrench {wrench} = "
                   f"{', '.join(f'{v:.6g}' for v in crit.wrench)})")
        typer.echo("  at alphas " + ", ".join(f"{v:.6g}" for v in crit.equilibrium.alphas)
                   + "; then " + (", ".join(f"{v:.6g}" for v in crit.after.alphas)
                                  if crit.after is not None else "no equilibrium"))
    else:
        typer.echo(f"critical load: none found ({crit.reason})")


# The stack commands that live in their own modules register on ``stack_app`` when
# imported: loading ``stack`` (lazily, by name) must bring them all.
from tenstack.cli import friction as _friction  # noqa: E402,F401
from tenstack.cli import inverse as _inverse  # noqa: E402,F401  (stack reach, follow)
