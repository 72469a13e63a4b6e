"""``tenstack sweep``: evaluate a whole design space into Parquet, locally or on Dask."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from tenstack.cli import app
from tenstack.cli.common import (
    AxisOpt,
    LinkOpt,
    PointsOpt,
    SpringFlags,
    check_runner,
    emit_json,
    progress_bar,
    require,
    table,
    with_springs,
)


@app.command("sweep")
@with_springs
def sweep_cmd(
    out: Annotated[Path, typer.Option("--out", help="output directory: manifest.json, "
                                      "done.jsonl and one Parquet file per chunk")],
    points: PointsOpt = 21,
    axis: AxisOpt = None,
    link: LinkOpt = None,
    energy: Annotated[bool, typer.Option("--energy", help="also compute the total energy "
                                         "E_t (section 4)")] = False,
    chunk_size: Annotated[int, typer.Option(help="designs per chunk (and per file)")
                          ] = 1 << 20,
    resume: Annotated[bool, typer.Option("--resume", help="continue the sweep in --out, "
                                         "skipping finished chunks")] = False,
    scheduler: Annotated[str | None, typer.Option(
        help="run on this Dask scheduler, tcp://HOST:PORT")] = None,
    workers: Annotated[int | None, typer.Option(
        help="run on a local Dask cluster of N worker processes")] = None,
    timeout: Annotated[float, typer.Option(help="seconds to wait for the Dask scheduler or "
                                           "cluster")] = 30.0,
    json: Annotated[bool, typer.Option("--json", help="print a JSON summary")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar")] = False,
    *, springs_: SpringFlags,
) -> None:
    """Evaluate alpha_sing (and E_t) for every design of a space, streamed to Parquet.

    Memory stays bounded whatever the size; an interrupted sweep continues with
    --resume and recomputes only unfinished chunks. The files are the same
    whether the sweep ran here, resumed, or on a Dask cluster.
    """
    from tenstack.design.space import build_space
    from tenstack.design.sweep import SweepSpec, run_sweep
    from tenstack.model.springs import Springs

    # validate everything before anything is written
    check_runner(scheduler, workers, timeout)
    require("pyarrow", *(() if scheduler is None and workers is None else
                         ("dask", "distributed")))
    springs = springs_.applied_to(Springs())
    space = build_space(points, axis or [], link)
    quantities = ("alpha_sing", "total_energy") if energy else ("alpha_sing",)
    spec = SweepSpec(space, chunk_size, quantities, springs)

    with progress_bar(quiet) as bar:
        task = bar.add_task("sweep", total=space.size, kernels=True)

        def progress(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)

        if scheduler is None and workers is None:
            result = run_sweep(spec, out, resume=resume, progress=progress)
        else:
            from tenstack.design.distributed import dask_backend, dask_client

            with dask_client(scheduler, workers, timeout=timeout) as client:
                result = run_sweep(spec, out, resume=resume, progress=progress,
                                   backend=dask_backend(client))
    summary: dict[str, Any] = result.to_dict()
    summary["space"] = space.describe()
    summary["rate"] = result.computed_designs / max(result.seconds, 1e-9)
    summary["runner"] = (f"dask {scheduler}" if scheduler else
                         f"dask LocalCluster x{workers}" if workers else "local")
    if json:
        emit_json(summary)
        return
    rows = [["space", summary["space"]], ["designs", f"{result.designs:,}"],
            ["chunks", f"{result.chunks} ({result.computed} computed, {result.resumed} "
                       "resumed)"],
            ["runner", summary["runner"]], ["seconds", f"{result.seconds:.2f}"],
            ["designs/s", f"{summary['rate']:,.0f}"], ["out", str(result.out)]]
    table("Sweep", ["", "value"], rows)

