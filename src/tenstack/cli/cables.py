"""The cable options of the stack commands: eyelet friction, entry direction, stiffness.

``--friction MU`` (one number, or a comma-separated list per eyelet, base
first), ``--entry ANGLE|first-piece`` and ``--cable-stiffness EA`` override the design file's
``[cables]`` table (:mod:`tenstack.model.cables`); neither given and no table:
frictionless eyelets, the paper's model.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

import typer

from tenstack.io.designfile import Design
from tenstack.model.cables import FIRST_PIECE, Cables, Entry, cables_from_table
from tenstack.model.stack import Stack, segment_names

if TYPE_CHECKING:
    from tenstack.statics.eyelets import EyeletReport

FrictionOpt = Annotated[str | None, typer.Option(
    "--friction", help="eyelet friction coefficient mu >= 0 (or a comma-separated list per "
    "eyelet, base first); default: the design file's [cables] friction, else 0")]
StiffnessOpt = Annotated[float | None, typer.Option(
    "--cable-stiffness", help="axial stiffness EA > 0 of the cables [force; the design "
    "file's unit]: a compliant cable (its pieces stretch by T/EA); default: the design "
    "file's [cables] stiffness, else inextensible")]
EntryOpt = Annotated[str | None, typer.Option(
    "--entry", help="direction the cable enters the base eyelet: an angle [rad] from the base "
    "plate's normal, positive towards the spine, or 'first-piece'; default 0")]


def _number(text: str, option: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise typer.BadParameter(f"{option} must be a number, got {text!r}") from None


def cables_of(design: Design, friction: str | None, entry: str | None,
              stiffness: float | None = None) -> Cables:
    """The cable model of a command: the design file's ``[cables]``, overridden by flags."""
    base = cables_from_table(design.extra.get("cables"))
    mu: float | tuple[float, ...] = base.friction
    if friction is not None:
        values = tuple(_number(v.strip(), "--friction") for v in friction.split(","))
        mu = values[0] if len(values) == 1 else values
    where: Entry = base.entry
    if entry is not None:
        where = FIRST_PIECE if entry == FIRST_PIECE else _number(entry, "--entry")
    try:
        return Cables(mu, where, base.stiffness if stiffness is None else stiffness)
    except ValueError as exc:
        raise typer.BadParameter(str(exc)) from None


def eyelet_header(stack: Stack) -> list[str]:
    """CSV columns of eyelet friction: each cable's eyelet states, then piece tensions,
    then the stability verdict's label (Hill's criterion or the model's damping)."""
    names = segment_names(stack.n)
    return ["eyelets_left", "eyelets_right",
            *[f"piece_tension_{side}_{n}" for side in ("left", "right") for n in names],
            "stability"]


def eyelet_cells(stack: Stack, report: EyeletReport | None) -> list[object]:
    """One row's cells of :func:`eyelet_header` ('|' between a cable's eyelets, base first)."""
    if report is None:
        return ["", "", *([float("nan")] * (2 * stack.n)), ""]
    return ["|".join(report.states[0]), "|".join(report.states[1]),
            *map(float, report.pieces.reshape(-1)), report.stability]


def eyelet_rows(stack: Stack, report: EyeletReport) -> list[list[str]]:
    """Table rows: every eyelet's state, wrap angle and the tension of the piece after it."""
    where = ["base", *[f"{n} plate" for n in segment_names(stack.n)[:-1]]]
    return [[side, where[e], report.states[j][e], f"{report.wrap[j, e]:.6g}",
             f"{report.pieces[j, e]:.6g}"]
            for j, side in enumerate(("left", "right")) for e in range(stack.n)]
