"""``tenstack design REQUIREMENTS.toml``: a stack designed for a requirement (issue 12).

Reads a requirement file (:mod:`tenstack.io.requirements`), searches the
Pareto front with :func:`tenstack.design.synthesis.synthesise` and writes the
chosen design as a design file every other command reads, the front as CSV,
and a figure of the front and of the chosen design bent in its lumen.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from tenstack.cli import app
from tenstack.cli.common import check_runner, emit_json, lazy_module, local_jobs, table
from tenstack.io.atomic import write_files
from tenstack.io.requirements import VARIABLES, load_requirements

if TYPE_CHECKING:
    from tenstack.design import candidate, chosen, synthesis
else:  # scipy, pymoo and the statics load when the command runs
    synthesis = lazy_module("tenstack.design.synthesis")
    candidate = lazy_module("tenstack.design.candidate")
    chosen = lazy_module("tenstack.design.chosen")


def _front_csv(syn: Any) -> str:
    u = syn.requirements.units
    radius = syn.requirements.radius is not None  # its column only when it is required
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([*VARIABLES, u.label("tension", "force"), "tip_angle [rad]",
                u.label("compliance", "length") + "/" + (u.symbol("force") or "1"),
                u.label("margin", "energy"), u.label("length", "length"),
                u.label("lumen_excess", "length"), "origin",
                *([u.label("radius_of_curvature", "length")] if radius else [])])
    for c in syn.front:  # origin: polish (the local search's design) or nsga2
        w.writerow([*(f"{v:.17g}" for v in c.x), *(f"{v:.17g}" for v in (
            c.tension, c.angle, c.compliance, c.margin, c.length, c.lumen)),
            "polish" if c is syn.polished else "nsga2",
            *((f"{c.radius:.17g}",) if radius else ())])
    return buf.getvalue()


@app.command("design")
def design_cmd(
    requirements: Annotated[Path, typer.Argument(help="requirement file (TOML), e.g. "
                                                 "examples/colon.toml")],
    out: Annotated[Path, typer.Option("--out", help="output stem: writes STEM.toml (the "
                                      "design), STEM_front.csv, STEM.png, STEM.pdf")]
    = Path("design"),
    scheduler: Annotated[str | None, typer.Option(
        help="evaluate on this Dask scheduler, tcp://HOST:PORT")] = None,
    workers: Annotated[int | None, typer.Option(
        help="evaluate on a local Dask cluster of N worker processes")] = None,
    jobs: Annotated[int | None, typer.Option(
        help="without Dask: evaluate in N processes of this machine (default: one per "
             "core; 1: in this process); the result is the same for every N")] = None,
    timeout: Annotated[float, typer.Option(help="seconds to wait for the Dask scheduler or "
                                           "cluster")] = 30.0,
    json: Annotated[bool, typer.Option("--json", help="print JSON instead of tables")] = False,
) -> None:
    """Design a regular stack (dimensions, springs, segments) that bends to the required
    tip angle (or radius of curvature) inside a lumen, stable with a margin, holding a
    tip load, with the smallest cable tension (at the actuator, through the eyelet
    friction of the file's [cables] when given): the Pareto front of NSGA-II (pymoo,
    seeded) over actuator force, compliance, stability margin and length, its
    smallest-force design then polished by a local constrained search (COBYLA,
    [optimizer] polish evaluations at most). The chosen design (smallest force) is
    written as a design file; `tenstack stack equilibrium
    --design STEM.toml --tensions T 0 --tip-force FX FY` re-checks it.
    """
    check_runner(scheduler, workers, timeout)
    if jobs is not None and (scheduler is not None or workers is not None):
        raise ValueError("give --jobs or a Dask option (--scheduler, --workers), not both")
    n_jobs = local_jobs(jobs)
    req = load_requirements(requirements)
    if scheduler is None and workers is None and n_jobs == 1:
        syn = synthesis.synthesise(req)
    elif scheduler is None and workers is None:
        from tenstack.design.backends import ProcessBackend

        # one design per task: a generation's 28 designs spread evenly
        with ProcessBackend(n_jobs) as backend:
            syn = synthesis.synthesise(req, backend, chunk=1)
    else:
        from tenstack.design.distributed import dask_backend, dask_client

        with dask_client(scheduler, workers, timeout=timeout) as client:
            syn = synthesis.synthesise(req, dask_backend(client))
    files: dict[str, str | bytes] = {f"{out}_front.csv": _front_csv(syn)}
    best = syn.best
    if best is not None:
        files[f"{out}.toml"] = chosen.design_file(syn)
    from tenstack.plotting import mpl
    from tenstack.plotting.inverse import design_figure

    shown = best or syn.nearest
    if shown is not None and shown.alphas:
        fig = design_figure(candidate.stack_for(shown.x), syn)
        files.update({f"{out}.{fmt}": data for fmt, data in mpl.render(fig).items()})
    written = [str(p) for p in write_files(files)]
    u = req.units
    summary: dict[str, Any] = {
        "success": syn.success, "evaluations": syn.evaluations, "front": len(syn.front),
        "seeded": syn.seeded, "frictionless_evaluations": syn.plain_evaluations,
        "polish_evaluations": syn.polish_evaluations, "polished": syn.polished is not None,
        "units": u.to_dict(), "best": best.to_dict() if best is not None else None,
        "nearest": syn.nearest.to_dict() if syn.nearest is not None else None,
        "cables": req.cables.to_table(), "files": written}
    if best is not None:
        summary["check"] = chosen.check_command(syn, f"{out}.toml")
    if json:
        emit_json(summary)
        return
    c = best or syn.nearest
    if c is None:
        typer.echo("no design evaluated")
        return
    d = c.to_dict()
    rows = [[k, f"{v:.6g}" if isinstance(v, float) else str(v)] for k, v in d["design"].items()]
    table("Chosen design" if best else "No design meets the requirements; the nearest",
          ["variable", "value"], rows)
    lines = [(u.label("cable tension (left)", "force"), d["tension"]),
             ("tip angle [deg]", None if d["tip_angle"] is None else
              math.degrees(d["tip_angle"])),
             (u.label("lumen excess (<= 0: inside)", "length"), d["lumen_excess"]),
             (u.label("stability margin", "energy"), d["margin"]),
             (u.label("tip stiffness", "stiffness"), d["stiffness"]),
             (u.label("length", "length"), d["length"]), ("verdict", d["reason"])]
    if req.radius is not None:
        lines.insert(2, (u.label("radius of curvature", "length"), d["radius_of_curvature"]))
    if req.friction is not None:  # the tension above is at the actuator, before the eyelets
        lines.insert(1, ("eyelet friction mu", str(req.cables.friction)))
    seeded = (f" (from the {syn.seeded} of the frictionless front, after "
              f"{syn.plain_evaluations} frictionless ones)" if syn.seeded else "")
    polished = f" (+{syn.polish_evaluations} polishing)" if syn.polish_evaluations else ""
    table(f"{syn.evaluations} designs judged{seeded}, {len(syn.front)} on the Pareto "
          f"front{polished}",
          ["quantity", "value"],
          [[k, f"{v:.6g}" if isinstance(v, float) else str(v)] for k, v in lines])
    if best is not None:
        typer.echo("check: " + summary["check"])
    typer.echo("wrote " + ", ".join(written))
