"""``tenstack stack hysteresis|actuation`` and ``tenstack fit friction``: eyelet friction.

``stack hysteresis`` drives one cable through a closed cycle and writes the
loop (CSV, figure) with its width and the work dissipated at the eyelets;
``stack actuation`` gives the tension a target tip angle (``--tip-angle``) or
radius of curvature (``--radius``) needs, per cable, without friction and with
it, loading and unloading; ``fit friction DATA.csv`` fits
mu (and optionally the spring stiffness) to measured tensions and bends
(format: :mod:`tenstack.statics.friction_fit`; example: examples/friction_data.csv).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from tenstack.cli import app
from tenstack.cli.cables import EntryOpt, FrictionOpt, StiffnessOpt, cables_of
from tenstack.cli.common import (
    Segments,
    SpringFlags,
    check_count,
    design_units,
    emit_json,
    lazy_module,
    stack_of,
    table,
    with_design,
    with_springs,
)
from tenstack.cli.stack import _csv, stack_app
from tenstack.cli.units_out import DIMENSIONLESS, PER_LENGTH, keyed, units_json
from tenstack.io.atomic import write_files
from tenstack.io.designfile import Design
from tenstack.io.jsonio import json_ready
from tenstack.io.textfile import read_small_text
from tenstack.io.units import Kind, Units

if TYPE_CHECKING:
    from tenstack.statics import actuation as act
    from tenstack.statics import friction_fit as ff
    from tenstack.statics import hysteresis as hy
else:  # scipy and the statics load when a command runs
    act = lazy_module("tenstack.statics.actuation")
    ff = lazy_module("tenstack.statics.friction_fit")
    hy = lazy_module("tenstack.statics.hysteresis")

fit_app = typer.Typer(name="fit", help="Fit model parameters to measurements.",
                      no_args_is_help=True, rich_markup_mode=None)
app.add_typer(fit_app, name="fit")

CableOpt = Annotated[str, typer.Option("--cable", help="the driven cable: 'left' or 'right'")]
JsonFlag = Annotated[bool, typer.Option("--json", help="print JSON (radians) instead of tables")]


def _summary(title: str, d: dict[str, object], json: bool, u: Units = DIMENSIONLESS,
             kinds: Mapping[str, Kind | str] | None = None) -> None:
    """The summary as JSON (with the design file's ``units``) or a table (each row's
    unit from ``kinds``, by its top-level key, when the file has units)."""
    if json:
        emit_json(json_ready(d | units_json(u)))  # a failed loop or target: NaN is null
        return
    table(title, ["quantity", "value"], _rows(d, u, kinds or {}))


def _rows(d: dict[str, object], u: Units, kinds: Mapping[str, Kind | str],
          prefix: str = "") -> list[list[str]]:
    """Table rows of a summary: a nested table as one row per key, a list as its
    values joined (the JSON keeps the structure)."""
    rows: list[list[str]] = []
    for k, v in d.items():
        name = prefix + keyed(u, kinds, k)
        if isinstance(v, dict):
            rows += _rows(v, u, {}, name + " ")
        elif isinstance(v, list | tuple):
            rows.append([name, ", ".join(str(x) for x in v)])
        else:
            rows.append([name, str(v)])
    return rows


#: The quantities of a hysteresis loop's summary with a unit (the rest: radians, counts).
_LOOP_KINDS: dict[str, Kind] = {
    "width_position": "length", "actuator_work": "energy", "load_work": "energy",
    "energy_change": "energy", "dissipated": "energy", "dissipated_per_eyelet": "energy",
    "balance": "energy"}
#: The loop's CSV columns with a unit.
_LOOP_COLUMNS: dict[str, Kind] = {
    "x": "length", "y": "length", "actuator_left": "force", "actuator_right": "force",
    "length_left": "length", "length_right": "length"}


@stack_app.command("hysteresis")
@with_springs
@with_design
def hysteresis_cmd(
    mode: Annotated[str, typer.Option("--mode", help="'tension' or 'length' control")]
    = "tension",
    cable: CableOpt = "left",
    amplitude: Annotated[float, typer.Option(
        "--amplitude", help="the cycle's largest tension, or the length reeled in")] = 1.0,
    steps: Annotated[int, typer.Option("--steps", help="commands out (and as many back)")]
    = 101,
    segments: Segments = None,
    friction: FrictionOpt = None,
    entry: EntryOpt = None,
    cable_stiffness: StiffnessOpt = None,
    out: Annotated[Path, typer.Option("--out", help="output stem: STEM.csv, STEM.png, "
                                      "STEM.pdf")] = Path("hysteresis"),
    json: JsonFlag = False,
    *, design_: Design, springs_: SpringFlags,
) -> None:
    """The hysteresis loop of a command cycle: width, actuator and dissipated work."""
    if mode not in ("tension", "length"):
        raise typer.BadParameter(f"--mode must be 'tension' or 'length', got {mode!r}")
    check_count("--steps", steps, 2, 100_000)
    stack = stack_of(design_, springs_, segments)
    loop = hy.hysteresis(stack, cables_of(design_, friction, entry, cable_stiffness),
                         "tension" if mode == "tension" else "length", cable, amplitude, steps)
    from tenstack.plotting import mpl

    u = design_units(design_)
    header, rows = loop.csv_rows()
    command: Kind = "force" if loop.mode == "tension" else "length"
    header = [u.label(h, command) if h == "command" else keyed(u, _LOOP_COLUMNS, h)
              for h in header]
    files: dict[str, str | bytes] = {f"{out}.csv": _csv(header, rows)}
    files.update({f"{out}.{fmt}": data
                  for fmt, data in mpl.render(mpl.hysteresis_figure(loop, u)).items()})
    written = [str(p) for p in write_files(files)]
    _summary("Hysteresis loop", {**loop.to_dict(), "files": written}, json, u, _LOOP_KINDS)


@stack_app.command("actuation")
@with_springs
@with_design
def actuation_cmd(
    tip_angle: Annotated[float | None, typer.Option(
        "--tip-angle", help="target tip angle [rad]")] = None,
    radius: Annotated[float | None, typer.Option(
        "--radius", help="target radius of curvature (> 0; --cable gives the side)")] = None,
    cable: CableOpt = "left",
    overshoot: Annotated[float, typer.Option(
        "--overshoot", help="unloading from this x the loading tension")] = 1.5,
    segments: Segments = None,
    friction: FrictionOpt = None,
    entry: EntryOpt = None,
    cable_stiffness: StiffnessOpt = None,
    json: JsonFlag = False,
    *, design_: Design, springs_: SpringFlags,
) -> None:
    """The actuator tension a target bend needs: frictionless, loading, unloading."""
    if (tip_angle is None) == (radius is None):
        raise typer.BadParameter("give exactly one of --tip-angle and --radius")
    stack = stack_of(design_, springs_, segments)
    cables = cables_of(design_, friction, entry, cable_stiffness)
    res = (act.actuation(stack, cables, tip_angle, cable, overshoot) if tip_angle is not None
           else act.actuation(stack, cables, float(radius or 0.0), cable, overshoot, "radius"))
    u = design_units(design_)
    kinds: dict[str, Kind | str] = {k: "force" for k in (
        "frictionless", "loading", "unloading", "frictionless_tensions", "loading_tensions",
        "unloading_tensions")}
    if radius is not None:  # the errors are of the curvature 1/R
        kinds |= {"target": "length", "loading_error": PER_LENGTH,
                  "unloading_error": PER_LENGTH}
    _summary("Actuator tension", res.to_dict(), json, u, kinds)


@fit_app.command("friction")
@with_springs
@with_design
def fit_friction_cmd(
    data: Annotated[Path, typer.Argument(help="CSV: tension_left, tension_right, and "
                                         "tip_angle and/or alpha_A, alpha_B, ...")],
    stiffness: Annotated[bool, typer.Option(
        "--stiffness", help="fit a factor on both spring stiffnesses too")] = False,
    segments: Segments = None,
    out: Annotated[Path | None, typer.Option(
        "--out", help="output stem of the fit's plot: STEM.png, STEM.pdf")] = None,
    json: JsonFlag = False,
    *, design_: Design, springs_: SpringFlags,
) -> None:
    """Fit the eyelet friction mu (least squares, 95 % confidence interval)."""
    stack = stack_of(design_, springs_, segments)
    measured = ff.parse_data(read_small_text(data, "friction data"), stack)
    fit = ff.fit_friction(stack, measured, stiffness)
    summary = fit.to_dict()
    if out is not None:
        from tenstack.plotting import mpl

        fig = mpl.friction_fit_figure(measured.tensions, measured.columns, measured.bend,
                                      fit.predicted, fit.mu, design_units(design_))
        summary["files"] = [str(p) for p in write_files(
            {f"{out}.{fmt}": b for fmt, b in mpl.render(fig).items()})]
    # mu, the stiffness factor and the bends' rms (rad) have no unit; the data's tensions
    # are in the file's force unit (the figure's axis says so)
    _summary("Friction fit", summary, json, design_units(design_))
