"""``tenstack stack reach`` and ``tenstack stack follow``: from tip targets back to commands.

Registered on the ``stack`` app of :mod:`tenstack.cli.stack` (imported by
:mod:`tenstack.cli`). The answers come from :mod:`tenstack.statics.reach` and
:mod:`tenstack.statics.follow`; every command they print, given to
``tenstack stack equilibrium``, leads to the pose they print (same library path).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from tenstack.cli.cables import EntryOpt, FrictionOpt, cables_of, eyelet_cells, eyelet_header
from tenstack.cli.common import (
    Segments,
    SpringFlags,
    check_numbers,
    design_units,
    emit_json,
    lazy_module,
    stack_of,
    table,
    with_design,
    with_springs,
)
from tenstack.cli.stack import (
    JsonFlag,
    ModeOpt,
    OutOpt,
    TipForce,
    TipMoment,
    _csv,
    _mode,
    stack_app,
)
from tenstack.io.atomic import write_files
from tenstack.io.designfile import Design
from tenstack.io.units import Kind, Units
from tenstack.model.cables import Cables
from tenstack.model.stack import segment_names

if TYPE_CHECKING:
    from tenstack.statics import follow as follow_mod
    from tenstack.statics import reach as reach_mod
    from tenstack.statics import reach_friction as friction_mod
    from tenstack.statics import reach_grid as grid_mod
else:  # scipy and the statics load when a command runs, not at start-up
    reach_mod = lazy_module("tenstack.statics.reach")
    grid_mod = lazy_module("tenstack.statics.reach_grid")
    friction_mod = lazy_module("tenstack.statics.reach_friction")
    follow_mod = lazy_module("tenstack.statics.follow")

GridOpt = Annotated[int, typer.Option(
    "--grid", help="seed grid: N x N tension commands driven as `stack workspace` drives them")]
MaxTensionOpt = Annotated[float | None, typer.Option(
    "--max-tension", help="largest tension of the seed grid (default 3 k_max L_home; the "
    "search goes up to 4 x this)")]


def _fmt(v: float | None) -> str:
    return "-" if v is None else (f"{v:.10g}" if math.isfinite(v) else str(v))


def _reach_cables(design: Design, friction: str | None, entry: str | None) -> Cables | None:
    """The cables of a reach or a follow (None: frictionless)."""
    cables = cables_of(design, friction, entry)
    return None if cables.frictionless else cables


def _checked_grid(points: int) -> int:
    if not 2 <= points <= 200:
        raise typer.BadParameter(f"--grid must be a whole number in [2, 200], got {points}")
    return points


@stack_app.command("reach")
@with_springs
@with_design
def reach_cmd(
    target: Annotated[tuple[float, float], typer.Option(
        "--target", help="tip position X Y to reach (base frame, design units)")],
    theta: Annotated[float | None, typer.Option(
        "--theta", help="tip orientation [rad] to reach as well (where the stack can: two "
        "cables, three conditions)")] = None,
    mode: ModeOpt = "tension",
    all_: Annotated[bool, typer.Option(
        "--all", help="list every command found that reaches the target")] = False,
    tip_force: TipForce = (0.0, 0.0),
    tip_moment: TipMoment = 0.0,
    segments: Segments = None,
    grid: GridOpt = 16,  # statics.reach_grid.GRID_POINTS (not imported at start-up)
    max_tension: MaxTensionOpt = None,
    friction: FrictionOpt = None,
    entry: EntryOpt = None,
    json: JsonFlag = False,
    *, design_: Design, springs_: SpringFlags,
) -> None:
    """The cable commands (tensions, or lengths with --mode length) that put the tip at
    a target, the pose reached from rest exactly as `stack equilibrium` reaches it.

    With --theta the tip angle is a third condition on two commands: the answer is
    the least-squares point (theta weighed by the stack's home height), which reaches
    the target only where the stack can take that pose.

    With eyelet friction (--friction, or the design's [cables]): Newton on the
    from-rest loading map with friction (the Jacobian with the final eyelet states
    held), seeded by the frictionless answers. In length control from rest a second
    cable cannot go taut under friction, so only targets on the curve of one taut
    cable are reached (the other, slack, commanded at its longest length).

    Several commands can reach one target (a cable slack, or both pulling): the
    default answer is the stable, feasible one with the smallest largest tension
    (--all lists them all). An unreachable target gives the nearest reachable point
    found and its distance, with "reached": false (exit 0).
    """
    md = _mode(mode)
    check_numbers("--target", target)
    check_numbers("--theta", theta)
    check_numbers("--tip-force", tip_force)
    check_numbers("--tip-moment", tip_moment)
    check_numbers("--max-tension", max_tension)
    stack = stack_of(design_, springs_, segments)
    point = (*target, theta) if theta is not None else target
    cables = _reach_cables(design_, friction, entry)
    if cables is None:
        res = reach_mod.reach(stack, point, md, tip_force, tip_moment,
                              points=_checked_grid(grid), max_tension=max_tension)
    else:
        res = friction_mod.reach_with_friction(stack, point, cables, tip_force, tip_moment,
                                               points=_checked_grid(grid),
                                               max_tension=max_tension, mode=md)
    units = design_units(design_)
    if json:
        emit_json(res.to_dict(every=all_) | {"units": units.to_dict(), "friction": (
            cables or Cables()).to_table()})
        return
    word = units.label("tensions", "force") if md == "tension" else \
        units.label("commanded lengths", "length")
    rows = []
    for k, s in enumerate(res.solutions if all_ and res.reached else
                          ([res.best] if res.best is not None else [])):
        eq = s.equilibrium
        rows.append([str(k), ", ".join(_fmt(v) for v in s.commands),
                     ", ".join(f"{v:.6g}" for v in eq.alphas),
                     ", ".join(f"{v:.10g}" for v in eq.tip), f"{eq.min_eigenvalue:.6g}",
                     str(eq.feasible), f"{s.distance:.3g}",
                     "; ".join(f"{c.bodies[0]}/{c.bodies[1]}" for c in eq.contacts) or "-"])
    table(f"Reach ({md} control): target {', '.join(_fmt(v) for v in res.target)}",
          ["#", word, "alphas [rad]", units.label("tip x, y", "length") + ", theta [rad]",
           units.label("margin", "energy"), "feasible", units.label("distance", "length"),
           "contacts"], rows)
    typer.echo(("reached: " if res.reached else "not reached: ") + res.reason)
    if res.best is not None:
        flag = "--tensions" if md == "tension" else "--lengths"
        mus = "" if cables is None else " --friction " + ",".join(
            map(repr, cables.friction if isinstance(cables.friction, tuple)
                else (cables.friction,))) + ("" if entry is None else f" --entry {entry}")
        typer.echo(f"check: tenstack stack equilibrium (the same design options) {flag} "
                   + " ".join(f"{v:.17g}" for v in res.best.commands) + mus)


def _read_path(path: Path) -> Any:
    from tenstack.io import paths

    try:
        return paths.read_plain_commands(path)
    except ValueError as exc:
        raise ValueError(str(exc).replace("command path", "tip path")
                         .replace("no commands", "no points")) from None


def _follow_csv(stack: Any, res: Any, units: Units) -> str:
    names = segment_names(stack.n)
    word = "tension" if res.mode == "tension" else "length"
    kind: Kind = "force" if res.mode == "tension" else "length"

    def L(t: str) -> str:
        return units.label(t, "length")

    def F(t: str) -> str:
        return units.label(t, "force")

    header = ["row", L("x_path"), L("y_path"), units.label(f"command_{word}_left", kind),
              units.label(f"command_{word}_right", kind), *[f"alpha_{n}" for n in names],
              L("x"), L("y"), "theta", F("tension_left"), F("tension_right"), L("distance"),
              "on_path", "stable", "feasible"]
    if res.friction:  # the eyelets' states, piece tensions and the events on the way
        header += [*eyelet_header(stack), "eyelet_events"]
    rows: list[list[object]] = []
    for k in range(len(res.path)):
        rows.append([k, float(res.path[k, 0]), float(res.path[k, 1]),
                     *map(float, res.commands[k]), *map(float, res.alphas[k]),
                     *map(float, res.tips[k]), *map(float, res.tensions[k]),
                     float(res.distance[k]), bool(res.on_path[k]), bool(res.stable[k]),
                     bool(res.feasible[k])])
        if res.friction:
            rows[-1] += [*eyelet_cells(stack, res.friction[k]),
                         "; ".join(e.label for e in res.eyelet_events[k])]
    return _csv(header, rows)


@stack_app.command("follow")
@with_springs
@with_design
def follow_cmd(
    path: Annotated[Path, typer.Option(
        "--path", help="tip path: a CSV of x, y rows (a header line is skipped)")],
    mode: ModeOpt = "tension",
    tip_force: TipForce = (0.0, 0.0),
    tip_moment: TipMoment = 0.0,
    segments: Segments = None,
    grid: GridOpt = 16,
    max_tension: MaxTensionOpt = None,
    out: OutOpt = Path("follow"),
    friction: FrictionOpt = None,
    entry: EntryOpt = None,
    json: JsonFlag = False,
    *, design_: Design, springs_: SpringFlags,
) -> None:
    """The command trajectory that keeps the tip on a path, by continuation (no jumps).

    With eyelet friction (--friction, or the design's [cables]) the path is one drive
    through the eyelets: each step continues the last row's stick and slip; the CSV
    adds every row's eyelet states, piece tensions and the stick/slip changes on the
    way to it.

    The first point is reached from rest as `stack reach` reaches it; each next one
    from the equilibrium before it. Where the path leaves the reachable set, or staying
    on it needs a snap-through, or a contact begins or ends, the output says at which
    row (the nearest point is followed on). Writes STEM.csv (commands, angles, distance
    to the path per row) and a figure.
    """
    md = _mode(mode)
    check_numbers("--tip-force", tip_force)
    check_numbers("--tip-moment", tip_moment)
    check_numbers("--max-tension", max_tension)
    stack = stack_of(design_, springs_, segments)
    cables = _reach_cables(design_, friction, entry)
    points = _read_path(path)
    seeds = grid_mod.reach_grid(stack, md, tip_force, tip_moment, _checked_grid(grid),
                                max_tension)
    res = follow_mod.follow_path(stack, points, md, tip_force, tip_moment, grid=seeds,
                                 cables=cables)
    from tenstack.plotting import mpl
    from tenstack.plotting.inverse import follow_figure

    units = design_units(design_)
    files: dict[str, str | bytes] = {f"{out}.csv": _follow_csv(stack, res, units)}
    files.update({f"{out}.{fmt}": data for fmt, data in
                  mpl.render(follow_figure(stack, res, unit=units.symbol("length"))).items()})
    written = [str(p) for p in write_files(files)]
    summary: dict[str, Any] = {
        "mode": res.mode, "points": len(res.path), "success": res.success,
        "on_path": int(res.on_path.sum()), "max_distance": res.max_distance,
        "tolerance": res.tolerance, "events": [e.to_dict() for e in res.events],
        "units": units.to_dict(), "friction": (cables or Cables()).to_table(),
        "files": written}
    if json:
        emit_json(summary)
        return
    table(f"Follow ({md} control): {len(res.path)} path points",
          ["quantity", "value"],
          [["on the path", f"{int(res.on_path.sum())} of {len(res.path)}"],
           [units.label("largest distance to the path", "length"), _fmt(res.max_distance)],
           [units.label("tolerance", "length"), _fmt(res.tolerance)]])
    if res.events:
        table("Events", ["row", "event", "detail"],
              [[str(e.row), e.kind, e.detail] for e in res.events])
    typer.echo("wrote " + ", ".join(written))
