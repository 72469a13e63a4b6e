"""``tenstack optimize``: design search over your own design space (section 5)."""

from __future__ import annotations

import contextlib
import math
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from tenstack.cli import app
from tenstack.cli.common import (
    AxisOpt,
    FreeLengthRatioOpt,
    LinkOpt,
    PointsOpt,
    build_springs,
    console,
    emit_json,
    progress_bar,
    require,
    table,
)
from tenstack.design.space import build_space
from tenstack.io.atomic import atomic_write
from tenstack.model.springs import Springs


def _rows_csv(rows: dict[str, np.ndarray]) -> str:
    cols = list(rows)
    lines = [",".join(cols)]
    n = len(next(iter(rows.values()))) if rows else 0
    for i in range(n):
        lines.append(",".join(repr(float(rows[c][i])) for c in cols))
    return "\n".join(lines) + "\n"


@app.command("optimize")
def optimize_cmd(
    objective: Annotated[str, typer.Option(help="alpha_sing (max), energy (min E_t at "
                                           "--target alpha_sing), pareto, or usable (max "
                                           "min(alpha_sing, alpha_contact) at --clearance)")
                         ] = "alpha_sing",
    method: Annotated[str, typer.Option(help="grid, de (differential evolution) or both")
                      ] = "grid",
    points: PointsOpt = 21,
    axis: AxisOpt = None,
    link: LinkOpt = None,
    target: Annotated[float | None, typer.Option(help="alpha_sing for --objective energy "
                                                 "(rad, or deg with --deg)")] = None,
    workspace_tol: Annotated[float | None, typer.Option(
        help="|alpha_sing - target| allowed (rad, or deg with --deg; default 1e-3 rad)",
        show_default=False)] = None,
    tol: Annotated[float | None, typer.Option(help="optimal-set tolerance (rad for "
                                              "alpha_sing; relative for energy)")] = None,
    k: Annotated[float | None, typer.Option(help="spring stiffness k1 = k2 (default 1)",
                                            show_default=False)] = None,
    free_length_ratio: FreeLengthRatioOpt = None,
    clearance: Annotated[float, typer.Option(help="distance c >= 0 the bodies keep, for "
                                             "--objective usable (plate and link thickness)")
                         ] = 0.0,
    seed: Annotated[int, typer.Option(help="seed of differential evolution")] = 0,
    chunk_size: Annotated[int, typer.Option(help="designs per chunk")] = 1 << 20,
    csv: Annotated[Path | None, typer.Option(help="write the optimal set (or Pareto front) "
                                             "as CSV")] = None,
    front_out: Annotated[Path | None, typer.Option(
        "--out", help="with --objective pareto: write the front as STEM.csv and a figure "
        "STEM.png, STEM.pdf (default stem: pareto-front)", show_default=False)] = None,
    deg: Annotated[bool, typer.Option("--deg", help="angles given and shown in degrees")
                   ] = False,
    json: Annotated[bool, typer.Option("--json", help="print JSON (radians)")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar")] = False,
    scheduler: Annotated[str | None, typer.Option(
        help="run the grid search on this Dask scheduler, tcp://HOST:PORT")] = None,
    workers: Annotated[int | None, typer.Option(
        help="run the grid search on a local Dask cluster of N worker processes")] = None,
) -> None:
    """Search a design space for the largest alpha_sing, the least E_t, or the Pareto front.

    The grid search reports the optimum, the whole optimal set (designs within
    --tol of it) as parameter ranges, and one representative (largest l1, then
    largest h2, then smallest h1). Differential evolution (--method de/both) is
    an independent, seeded cross-check.
    """
    from tenstack.design.optimize import OBJECTIVES, global_search, grid_search

    objective = "usable_range" if objective == "usable" else objective
    if objective not in OBJECTIVES:
        raise ValueError(f"--objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if method not in ("grid", "de", "both"):
        raise ValueError(f"--method must be grid, de or both, got {method!r}")
    if objective == "pareto" and method != "grid":
        raise ValueError("--objective pareto needs --method grid")
    for name, value in (("--target", target), ("--workspace-tol", workspace_tol),
                        ("--tol", tol)):
        if value is not None and not (math.isfinite(value) and (value >= 0 or name == "--target")):
            raise ValueError(f"{name} must be finite" + ("" if name == "--target" else
                                                          " and >= 0") + f", got {value!r}")
    if not 0 <= seed < 2**32:
        raise ValueError(f"--seed must lie in [0, 2^32), got {seed}")
    to_rad = math.radians if deg else float
    tgt = None if target is None else to_rad(target)
    wtol = 1e-3 if workspace_tol is None else to_rad(workspace_tol)
    if objective == "energy" and tgt is None:
        raise ValueError("--objective energy needs --target ALPHA_SING")
    space = build_space(points, axis or [], link)
    springs = build_springs(k, k, free_length_ratio, None).applied_to(Springs())
    if csv is not None and csv.exists() and csv.is_dir():
        raise ValueError(f"--csv is a directory: {csv}")
    if front_out is not None and objective != "pareto":
        raise ValueError("--out is for --objective pareto (the front's CSV and figure)")
    stem = (front_out or Path("pareto-front")) if objective == "pareto" else None
    out: dict[str, Any] = {"space": space.to_dict(), "objective": objective}
    grid = None
    if scheduler is not None and workers is not None:
        raise ValueError("give --scheduler or --workers, not both")
    if scheduler is not None or workers is not None:
        require("dask", "distributed")
    if method in ("grid", "both"):
        from tenstack.design.distributed import (
            check_scheduler_address,
            check_workers,
            dask_backend,
            dask_client,
        )

        if scheduler is not None:
            check_scheduler_address(scheduler)
        if workers is not None:
            check_workers(workers)
        with progress_bar(quiet or json) as bar, contextlib.ExitStack() as stack:
            client = (stack.enter_context(dask_client(scheduler, workers))
                      if scheduler is not None or workers is not None else None)
            task = bar.add_task("grid search", total=space.size, kernels=True)
            grid = grid_search(space, objective, springs=springs, target=tgt,
                               workspace_tol=wtol, tol=tol, chunk_size=chunk_size,
                               progress=lambda d, t: bar.update(task, completed=d),
                               backend=None if client is None else dask_backend(client),
                               clearance=clearance)
        out["grid"] = grid.to_dict()
    de = None
    if method in ("de", "both"):
        de = global_search(space, objective, springs=springs, target=tgt, workspace_tol=wtol,
                           seed=seed, clearance=clearance)
        out["global"] = de.to_dict()
    if grid is not None and de is not None and grid.success and de.success:
        out["agree"] = abs(grid.best_value - de.value) <= 1e-6 * max(1.0, abs(de.value))
    if csv is not None and grid is not None and grid.success:
        atomic_write(csv, _rows_csv(grid.optimal))
    written: list[str] = []
    if stem is not None and grid is not None and grid.success:
        from tenstack.plotting import mpl

        atomic_write(f"{stem}.csv", _rows_csv(grid.optimal))
        paths = mpl.save(mpl.pareto_figure(grid.optimal), stem)
        written = [f"{stem}.csv", *map(str, paths)]
    if written:
        out["files"] = written
    if json:
        emit_json(out)
    else:
        _print(out, grid, de, deg, csv, wtol)
        if written:
            console.print("wrote " + ", ".join(written))
    failed = (grid is not None and not grid.success) or (de is not None and not de.success)
    if failed:
        raise typer.Exit(1)


def _angle(x: float, deg: bool) -> str:
    return f"{math.degrees(x):.10g} deg" if deg else f"{x:.15g} rad"


def _print(out: dict[str, Any], grid: Any, de: Any, deg: bool, csv: Path | None,
           workspace_tol: float) -> None:
    console.print(f"design space: {grid.space.describe() if grid else ''}".rstrip(": "))
    is_angle = out["objective"] in ("alpha_sing", "pareto", "usable_range")
    if grid is not None:
        if not grid.success:
            hint = ""
            if out["objective"] == "energy" and grid.target is not None:
                hint = (f" (target {_angle(grid.target, deg)} +- "
                        f"{_angle(workspace_tol, deg)}: widen --workspace-tol or "
                        "raise --points)")
            console.print(f"grid search failed: {grid.reason}{hint}")
        else:
            value = _angle(grid.best_value, deg) if is_angle else f"{grid.best_value:.12g}"
            label = {"alpha_sing": "alpha_sing max", "energy": "E_t min",
                     "pareto": "largest alpha_sing on the front",
                     "usable_range": f"usable range max (clearance {grid.clearance:g})"
                     }[out["objective"]]
            console.print(f"{grid.evaluated:,} designs; {label} = {value}")
            what = "Pareto front" if out["objective"] == "pareto" else \
                f"optimal set (within {grid.tolerance:g}" + \
                (" rad)" if out["objective"] != "energy" else " relative)")
            rows = [[n, f"{lo:.6g}", f"{hi:.6g}", f"{grid.best.get(n, float('nan')):.6g}"]
                    for n, (lo, hi) in grid.ranges.items() if n != "score"]
            table(f"{what}: {grid.optimal_count:,} designs", ["name", "min", "max",
                                                              "representative"], rows)
            if out["objective"] != "pareto":
                console.print("representative: " + ", ".join(f"{a} {b}" for b, a in
                                                             grid.tie_break))
            if csv is not None:
                trunc = " (truncated)" if grid.optimal_truncated else ""
                console.print(f"wrote {csv}{trunc}")
    if de is not None:
        value = (_angle(de.value, deg) if out["objective"] in ("alpha_sing", "usable_range")
                 else f"{de.value:.12g}")
        state = "" if de.success else f" (failed: {de.reason})"
        console.print(f"differential evolution (seed {de.seed}, {de.evaluations:,} "
                      f"evaluations): {value}{state} at "
                      + ", ".join(f"{n} = {v:.6g}" for n, v in de.best.items()))
    if "agree" in out:
        console.print(f"grid and differential evolution agree: {out['agree']}")
