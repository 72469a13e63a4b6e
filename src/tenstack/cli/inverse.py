"""``tenstack stack reach`` and ``tenstack stack follow``: from tip targets back to commands.

Registered on the ``stack`` app of :mod:`tenstack.cli.stack` (imported by
:mod:`tenstack.cli`). The answers come from :mod:`tenstack.statics.reach` and
:mod:`tenstack.statics.follow`; every command they print, given to
``tenstack stack equilibrium``, leads to the pose they print (same library path).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated

import typer

from tenstack.cli.common import (
    Segments,
    SpringFlags,
    check_numbers,
    emit_json,
    lazy_module,
    stack_of,
    table,
    with_design,
    with_springs,
)
from tenstack.cli.stack import JsonFlag, ModeOpt, TipForce, TipMoment, _mode, stack_app
from tenstack.io.designfile import Design

if TYPE_CHECKING:
    from tenstack.statics import reach as reach_mod
else:  # scipy and the statics load when a command runs, not at start-up
    reach_mod = lazy_module("tenstack.statics.reach")

GridOpt = Annotated[int, typer.Option(
    "--grid", help="seed grid: N x N tension commands driven as `stack workspace` drives them")]
MaxTensionOpt = Annotated[float | None, typer.Option(
    "--max-tension", help="largest tension of the seed grid (default 3 k_max L_home; the "
    "search goes up to 4 x this)")]


def _fmt(v: float | None) -> str:
    return "-" if v is None else (f"{v:.10g}" if math.isfinite(v) else str(v))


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
    grid: GridOpt = 16,  # statics.reach.GRID_POINTS (not imported at start-up)
    max_tension: MaxTensionOpt = None,
    json: JsonFlag = False,
    *, design_: Design, springs_: SpringFlags,
) -> None:
    """The cable commands (tensions, or lengths with --mode length) that put the tip at
    a target, the pose reached from rest exactly as `stack equilibrium` reaches it.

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
    res = reach_mod.reach(stack, point, md, tip_force, tip_moment,
                          points=_checked_grid(grid), max_tension=max_tension)
    if json:
        emit_json(res.to_dict(every=all_))
        return
    word = "tensions" if md == "tension" else "commanded lengths"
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
          ["#", word, "alphas [rad]", "tip x, y, theta", "margin", "feasible", "distance",
           "contacts"], rows)
    typer.echo(("reached: " if res.reached else "not reached: ") + res.reason)
    if res.best is not None:
        flag = "--tensions" if md == "tension" else "--lengths"
        typer.echo(f"check: tenstack stack equilibrium {flag} "
                   + " ".join(f"{v:.17g}" for v in res.best.commands))
