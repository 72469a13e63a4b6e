"""The whole paper, recomputed: equations, examples, optimisation, lambda study, claims.

:func:`compute` recomputes every result of the paper from the embedded
defaults (:class:`~tenstack.paper.results.Config`) and returns one typed
:class:`~tenstack.paper.results.PaperResults`; :func:`write_outputs` turns it
into ``results.json``, ``lambda_study.csv``, the figures (Fig. 1-4, PNG and
PDF), ``report.md`` and a self-contained ``report.html``; :func:`reproduce`
does both. Every verdict is computed from the numbers, never typed in.

The pieces: :mod:`.equations` (eqs. 1-13 and the examples of sections 3-4),
:mod:`.lambda_study` (section 5, Fig. 4), :mod:`.claims` (claims i-vii),
:mod:`.figures` (Fig. 1-4), :mod:`.report` (the written forms).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

from tenstack import __version__
from tenstack.design.optimize import global_search, grid_search
from tenstack.design.space import paper_space
from tenstack.io.atomic import atomic_write
from tenstack.paper.claims import evaluate_claims
from tenstack.paper.contact_study import contact_notes, contact_study
from tenstack.paper.equations import (
    bounds_check,
    check_energy_examples,
    check_equations,
    check_singular_example,
    optimum_check,
    singular_angles_check,
)
from tenstack.paper.lambda_study import lambda_study
from tenstack.paper.report import report_markdown, results_json, study_csv
from tenstack.paper.report_html import report_html
from tenstack.paper.results import Config, PaperResults, SearchResults

#: progress(stage, done, total): the CLI turns it into a progress bar.
Progress = Callable[[str, int, int], None]


class _Stages:
    """Progress of named stages: each reports its own (done, total)."""

    def __init__(self, progress: Progress | None) -> None:
        self.progress = progress

    def sub(self, stage: str) -> Callable[[int, int], None]:
        def report(done: int, total: int) -> None:
            if self.progress is not None:
                self.progress(stage, done, total)
        report(0, 1)
        return report


def compute(cfg: Config | None = None, progress: Progress | None = None) -> PaperResults:
    """Every number of the reproduction (radians)."""
    cfg = Config() if cfg is None else cfg
    springs = cfg.springs
    stages = _Stages(progress)
    stages.sub("equations")(0, 1)
    eqs = check_equations(cfg.seed)
    example = check_singular_example()
    examples = check_energy_examples(springs)
    space = paper_space(cfg.grid_points)
    # the optimal set is kept for the contact study; the search reported holds none
    full = grid_search(space, tol=cfg.tol, chunk_size=cfg.chunk_size, keep=10**7,
                       progress=stages.sub("grid search"))
    grid = replace(full, optimal={}, optimal_truncated=full.optimal_count > 0)
    sub = stages.sub("global search")
    glob = global_search(space, seed=cfg.seed)
    sub(1, 1)
    search = SearchResults(grid, glob, space.describe(),
                           bool(abs(glob.value - grid.best_value) <= 1e-6))
    study = lambda_study(cfg, springs, stages.sub("lambda study"))
    claims = evaluate_claims(search, study, cfg)
    sub = stages.sub("contact")
    contact = contact_study(cfg, example, full, study, springs)
    sub(1, 1)
    equations = sorted([*eqs, singular_angles_check(example), optimum_check(search, cfg.tol),
                        bounds_check(space)], key=lambda e: e.number)
    return PaperResults(__version__, cfg, tuple(equations), example, examples, search, study,
                        contact_notes(claims, contact), contact)


@dataclass(frozen=True)
class Outputs:
    """What :func:`reproduce` wrote."""

    out_dir: Path
    files: tuple[Path, ...]
    results: PaperResults = field(repr=False)


def _out_dir(out_dir: str | Path) -> Path:
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"output path exists and is not a directory: {out}")
    return out


def write_outputs(results: PaperResults, out_dir: str | Path, figures: bool = True,
                  progress: Progress | None = None) -> list[Path]:
    """Write every output file atomically; returns the paths written."""
    out = _out_dir(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    names: list[str] = []
    images: dict[str, bytes] = {}
    if figures:
        from tenstack.paper.figures import make_figures  # matplotlib only when drawing

        if progress is not None:
            progress("figures", 0, 1)
        made = make_figures(results.config.springs, results.lambda_study, out, results.contact)
        for name, ps in made.items():
            paths += ps
            names.append(name)
            images[name] = next(p for p in ps if p.suffix == ".png").read_bytes()
        if progress is not None:
            progress("figures", 1, 1)
    md = report_markdown(results, names)
    paths.append(atomic_write(out / "results.json", results_json(results)))
    paths.append(atomic_write(out / "lambda_study.csv", study_csv(results)))
    paths.append(atomic_write(out / "report.md", md))
    paths.append(atomic_write(out / "report.html", report_html(results, md, images)))
    return paths


def reproduce(out_dir: str | Path, cfg: Config | None = None,
              progress: Progress | None = None) -> Outputs:
    """Recompute the paper and write every output into ``out_dir`` (idempotent)."""
    cfg = Config() if cfg is None else cfg
    out = _out_dir(out_dir)
    results = compute(cfg, progress)
    files = write_outputs(results, out, cfg.figures, progress)
    return Outputs(out, tuple(files), results)


__all__ = [
    "Config",
    "Outputs",
    "PaperResults",
    "Progress",
    "compute",
    "reproduce",
    "write_outputs",
]
