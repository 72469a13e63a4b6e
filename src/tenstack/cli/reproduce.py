"""``tenstack reproduce``: the whole paper recomputed, figures and report written."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from tenstack.cli import app
from tenstack.cli.common import console, emit_json, progress_bar

#: Where ``tenstack reproduce`` writes when no --out is given (relative to the cwd).
DEFAULT_OUT = Path("tenstack-results")
#: The stages whose first step compiles numba kernels on a first run (empty cache).
KERNEL_STAGES = ("grid search",)


@app.command("reproduce")
def reproduce_cmd(
    out: Annotated[Path, typer.Option("--out", help="output directory (created; files in it "
                                      "are replaced atomically)")] = DEFAULT_OUT,
    grid_points: Annotated[int, typer.Option(help="points per axis of the 4-D design grid "
                                             "(h1, h2, l1, lambda)")] = 41,
    lambdas: Annotated[int, typer.Option(help="values of lambda in the lambda study")] = 39,
    l1_points: Annotated[int, typer.Option(help="l1 points per lambda in the study")] = 451,
    figures: Annotated[bool, typer.Option(help="write Fig. 1-5 (PNG and PDF)")] = True,
    clearance: Annotated[float, typer.Option(help="clearance c > 0 of the contact study "
                                             "(the paper's length units)")] = 0.05,
    json: Annotated[bool, typer.Option("--json", help="print a JSON summary")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar")] = False,
) -> None:
    """Recompute every result and figure of the paper; say claim by claim if it holds.

    Writes results.json (every number, radians), lambda_study.csv, fig1..fig5
    (.png, .pdf; Fig. 5: the contact study at --clearance), report.md and a
    self-contained report.html into --out
    (default ./tenstack-results). Running it again rewrites the same files.
    """
    from tenstack.paper.reproduce import Config, reproduce

    if out.exists() and not out.is_dir():
        raise ValueError(f"--out exists and is not a directory: {out}")
    cfg = Config(grid_points=grid_points, lambdas=lambdas,
                 study_points=(11, 41, l1_points), figures=figures, clearance=clearance)
    t0 = time.perf_counter()
    with progress_bar(quiet or json) as bar:
        tasks: dict[str, Any] = {}

        def report(stage: str, done: int, total: int) -> None:
            if stage not in tasks:
                tasks[stage] = bar.add_task(stage, total=1.0, kernels=stage in KERNEL_STAGES)
                for other, t in tasks.items():      # earlier stages are finished
                    if other != stage:
                        bar.update(t, completed=1.0)
            bar.update(tasks[stage], completed=min(1.0, done / total) if total else 1.0)

        result = reproduce(out, cfg, progress=report)
    seconds = time.perf_counter() - t0
    claims, eqs = result.results.claims, result.results.equations
    if json:
        emit_json({"out": str(out), "files": [str(p) for p in result.files],
                   "seconds": seconds,
                   "claims": [{"id": c.id, "verdict": c.verdict, "why": c.why,
                               **({"note": c.note} if c.note else {})} for c in claims],
                   "equations": [{"equation": e.equation, "verdict": e.verdict} for e in eqs]})
        return
    t = Table(title="Claims of the paper (details: report.md)", title_justify="left")
    for col in ("claim", "verdict", "computed"):
        t.add_column(col, justify="left")
    colour = {"reproduced": "green", "differs": "red", "partly": "yellow"}
    for c in claims:
        t.add_row(f"({c.id})", f"[{colour[c.verdict]}]{c.verdict}[/]", c.why)
    console.print(t)
    ok = sum(e.verdict == "reproduced" for e in eqs)
    console.print(f"equations (1)-(13): {ok} of {len(eqs)} reproduced")
    contact = result.results.contact
    free, thick = contact.searches
    console.print(f"contact (not in the paper): usable range min(alpha_sing, alpha_contact) "
                  f"max {free.best_value:.15g} rad without clearance, {thick.best_value:.15g} "
                  f"rad at c = {contact.clearance:g} ({thick.optimal_count:,} of "
                  f"{free.optimal_count:,} optimal designs keep it)")
    console.print(f"wrote {len(result.files)} files to {out}/ in {seconds:.1f} s "
                  f"(open {out / 'report.html'})")
