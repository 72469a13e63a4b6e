"""Options and output shared by every command: the design, JSON, tables."""

from __future__ import annotations

import functools
import importlib
import inspect
import math
import typing
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import (
    BarColumn,
    Progress,
    ProgressColumn,
    Task,
    TextColumn,
    TimeElapsedColumn,
)
from rich.table import Table
from rich.text import Text

from tenstack.io.designfile import Design, load_design, stack_from_table
from tenstack.io.jsonio import to_json
from tenstack.io.units import Units, parse_units
from tenstack.model.segment import MAX_LENGTH, PARAMETERS, Segment
from tenstack.model.springs import SPRING_LAWS, SPRING_PARAMETERS, Springs
from tenstack.model.stack import MAX_LOAD, MAX_SEGMENTS, Stack, check_segment_count

F = TypeVar("F", bound=Callable[..., Any])

# Tables are meant to be read whole: never wrap them at 80 columns in a pipe.
console = Console(highlight=False, width=None if Console().is_terminal else 160)


#: The design-space options of every command that searches or sweeps a space.
PointsOpt = Annotated[int, typer.Option(help="points per axis of the paper's space")]
AxisOpt = Annotated[list[str] | None, typer.Option(
    "--axis", help="NAME=VALUE | NAME=LO:HI[:N] | NAME=(LO,HI)[:N]; replaces or adds an "
    "axis (repeatable). Default: the paper's h1 [0,1], h2 [0,2], l1 (0,4.5), "
    "lambda [1/20,1]")]
LinkOpt = Annotated[list[str] | None, typer.Option(
    "--link", help="TARGET=SOURCE or TARGET=FACTOR*SOURCE (repeatable; 'none' for no "
    "links). Default: h3=h1, l2=lambda*l1")]


def _opt(help_: str, name: str | None = None) -> Any:
    """An option without a shown default; ``name`` ending in "_" (a Python
    keyword such as ``lambda_``) is spelled without it (``--lambda``)."""
    flag = () if name is None or not name.endswith("_") else (f"--{name.rstrip('_')}",)
    return typer.Option(*flag, help=help_, show_default=False)


#: The design options every command takes: name -> (annotation, help).
DESIGN_OPTIONS: dict[str, tuple[Any, str]] = {
    **{name: (float | None, text) for name, text in zip(PARAMETERS, (
        "spine link a0b0", "spine link b0c0", "spine link c0d0", "base plate half-width",
        "moving plate half-width"), strict=True)},
    "lambda_": (float | None, "taper ratio lambda = l2 / l1 > 0 (section 5; instead of "
                "--l2)"),
    "clearance": (float | None, "distance c >= 0 bodies that are not joined keep (plate and "
                  "link thickness; default: the design file's [contact], else 0: bodies are "
                  "lines)"),
    "design": (Path | None, "TOML design file (flags given as well override it)"),
}
#: The one set of spring options (every command that takes springs): name -> help.
SPRING_HELP: dict[str, str] = dict(zip(SPRING_PARAMETERS, (
    "stiffness of spring 1 (default 1)", "stiffness of spring 2 (default 1)",
    "free length / home length (default 0.4)", "free length l0 itself"), strict=True))
SPRING_OPTIONS: dict[str, tuple[Any, str]] = {
    **{n: (float | None, h) for n, h in SPRING_HELP.items()},
    "spring_law": (str | None, "linear (eq. 11 as the paper writes it: pushes when shorter "
                   "than l0; default) or tension-only (slack below l0)"),
}
#: ``--free-length-ratio`` alone, for a command that takes no other spring option.
FreeLengthRatioOpt = Annotated[float | None, _opt(SPRING_HELP["free_length_ratio"])]
#: ``--segments`` of the stack commands.
Segments = Annotated[int | None, typer.Option(
    "--segments", help=f"number of segments, 1 to {MAX_SEGMENTS} (default: the design "
    "file's [stack], else 3)")]

#: The largest magnitude a force, a moment, a tension or a command may have on
#: the command line (:data:`tenstack.model.stack.MAX_LOAD`).
MAX_MAGNITUDE = MAX_LOAD
#: The shortest direction vector accepted (it is normalised: a shorter one,
#: subnormal say, has no direction left to keep).
MIN_DIRECTION = 1e-100


def check_numbers(option: str, values: float | Sequence[float] | None, *,
                  nonnegative: bool = False, max_abs: float = MAX_MAGNITUDE
                  ) -> tuple[float, ...] | None:
    """The values of ``option`` (a number, a pair, a triple), checked before any
    computation: finite, |v| <= ``max_abs`` (:data:`MAX_MAGNITUDE`), >= 0 with
    ``nonnegative``. None stays None (the option was not given). A problem is
    one ``ValueError`` line naming the option and the value."""
    if values is None:
        return None
    vals = (values,) if isinstance(values, int | float) else tuple(values)
    shown = " ".join(f"{v!r}" for v in vals)
    for v in vals:
        if not isinstance(v, int | float) or isinstance(v, bool):
            raise ValueError(f"{option} takes numbers, got {shown}")
        if not math.isfinite(v):
            raise ValueError(f"{option} must be finite, got {shown}")
        if abs(v) > max_abs:
            raise ValueError(f"{option} must lie within +-{max_abs:g}, got {shown}")
        if nonnegative and v < 0:
            raise ValueError(f"{option} must be >= 0, got {shown}")
    return tuple(float(v) for v in vals)


def check_direction(option: str, values: Sequence[float]) -> tuple[float, ...]:
    """A direction vector: finite numbers within :data:`MAX_MAGNITUDE`, its length
    at least :data:`MIN_DIRECTION` (it is normalised, so it must have one)."""
    vals = check_numbers(option, values)
    assert vals is not None
    if math.hypot(*vals) < MIN_DIRECTION:
        raise ValueError(f"{option} must have a length of at least {MIN_DIRECTION:g}, got "
                         + " ".join(f"{v!r}" for v in vals))
    return vals


def check_count(option: str, value: int, lo: int, hi: int) -> int:
    """A whole number of ``option`` in [lo, hi] (steps, grid points, frames)."""
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise ValueError(f"{option} must be a whole number in [{lo:,}, {hi:,}], got {value!r}")
    return value


def _with_options(options: dict[str, tuple[Any, str]], build: Callable[..., Any],
                  target: str) -> Callable[[F], F]:
    """Decorator: add ``options`` to a command; pass ``build(**values)`` as ``target``."""

    def decorate(func: F) -> F:
        sig = inspect.signature(func)
        # Resolve string annotations (``from __future__ import annotations``) in the
        # command's own module: typer would otherwise look them up in this one and
        # lose the options' help texts.
        hints = typing.get_type_hints(func, include_extras=True)
        own = [p.replace(annotation=hints.get(p.name, p.annotation))
               for p in sig.parameters.values() if p.name != target]
        extra = [inspect.Parameter(n, inspect.Parameter.KEYWORD_ONLY, default=None,
                                   annotation=Annotated[ann, _opt(h, n)])
                 for n, (ann, h) in options.items()]
        params = own + extra

        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            kwargs[target] = build(**{n: kwargs.pop(n) for n in options})
            return func(*args, **kwargs)

        wrapper.__signature__ = sig.replace(parameters=params)  # type: ignore[attr-defined]
        wrapper.__annotations__ = {p.name: p.annotation for p in params}
        return wrapper  # type: ignore[return-value]

    return decorate


def build_design(h1: float | None, h2: float | None, h3: float | None, l1: float | None,
                 l2: float | None, lambda_: float | None, clearance: float | None,
                 design: Path | None) -> Design:
    """The design from ``--design FILE`` and/or the flags (flags win); ``--lambda``
    gives l2 = lambda * l1, as ``lambda`` does in a design file."""
    base = load_design(design) if design is not None else None
    if lambda_ is not None:
        if l2 is not None:
            raise typer.BadParameter("give --l2 or --lambda, not both")
        if not (math.isfinite(lambda_) and lambda_ > 0):
            raise typer.BadParameter(f"--lambda must be finite and > 0, got {lambda_!r}")
    values: dict[str, float] = {}
    for name, v in zip(PARAMETERS, (h1, h2, h3, l1, l2), strict=True):
        if v is None and name == "l2" and lambda_ is not None:
            v = lambda_ * values["l1"]
            if not math.isfinite(v):
                raise typer.BadParameter(f"l2 = lambda * l1 = {lambda_!r} * {values['l1']!r} "
                                         "is not a finite number")
        if v is None:
            if base is None:
                raise typer.BadParameter(f"missing --{name} (or give --design FILE)")
            v = getattr(base.segment, name)
        values[name] = v
    segment = Segment(**values)
    if clearance is not None and not (math.isfinite(clearance) and 0 <= clearance <= MAX_LENGTH):
        raise typer.BadParameter(f"--clearance must lie in [0, {MAX_LENGTH:g}], got "
                                 f"{clearance!r}")
    if base is None:
        return Design(segment, clearance=0.0 if clearance is None else clearance)
    return Design(segment, base.springs, base.extra,
                  base.clearance if clearance is None else clearance)


def with_design(func: F) -> F:
    """Add the design options; the command receives ``design_: Design``."""
    return _with_options(DESIGN_OPTIONS, build_design, "design_")(func)


@dataclass(frozen=True)
class SpringFlags:
    """The spring options as given on the command line (None: not given)."""

    k1: float | None = None
    k2: float | None = None
    free_length_ratio: float | None = None
    free_length: float | None = None
    law: str | None = None

    def applied_to(self, base: Springs) -> Springs:
        """``base`` (the design file's springs, or the defaults) with these overrides."""
        return base.replaced(self.k1, self.k2, self.free_length_ratio, self.free_length,
                             self.law)


def build_springs(k1: float | None, k2: float | None, free_length_ratio: float | None,
                  free_length: float | None, spring_law: str | None = None) -> SpringFlags:
    """The spring options, checked (a free length and its ratio exclude each other)."""
    if free_length is not None and free_length_ratio is not None:
        raise typer.BadParameter("give --free-length-ratio or --free-length, not both")
    if spring_law is not None and spring_law not in SPRING_LAWS:
        raise typer.BadParameter(f"--spring-law must be {' or '.join(SPRING_LAWS)}, "
                                 f"got {spring_law!r}")
    return SpringFlags(k1, k2, free_length_ratio, free_length, spring_law)


def with_springs(func: F) -> F:
    """Add the spring options; the command receives ``springs_: SpringFlags``."""
    return _with_options(SPRING_OPTIONS, build_springs, "springs_")(func)


def springs_for(design: Design, flags: SpringFlags) -> Springs:
    """The design's springs with the command-line overrides applied."""
    return flags.applied_to(design.springs)


def lazy_module(name: str) -> Any:
    """A stand-in for module ``name`` that imports it on first attribute access.

    Commands register at start-up; the heavy library modules they call are
    only imported when one of them runs, so every command answers fast.
    """

    class _Lazy:
        def __getattr__(self, attr: str) -> Any:
            return getattr(importlib.import_module(name), attr)

    return _Lazy()


def require(*modules: str) -> None:
    """Import the optional ``modules`` a command needs before it writes anything.

    A missing one (or one of its own dependencies) surfaces as a
    ``ModuleNotFoundError`` named after the optional module, which
    :func:`tenstack.cli.main` turns into one line naming the extra to install.
    """
    for name in modules:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as exc:
            raise ModuleNotFoundError(f"no module {name!r}", name=name) from exc


#: Seconds a compiled stage may sit at 0 % before its bar says it is compiling.
COMPILE_NOTE_AFTER = 0.5


class CompileNote(ProgressColumn):
    """"compiling kernels (first run only)" beside a task added with
    ``kernels=True`` while it sits at 0 % (numba compiles on the first call
    and caches the machine code, so later runs skip this)."""

    def render(self, task: Task) -> Text:
        waiting = (task.fields.get("kernels") and not task.completed
                   and (task.elapsed or 0.0) > COMPILE_NOTE_AFTER)
        return Text("compiling kernels (first run only)" if waiting else "", style="dim")


def progress_bar(quiet: bool) -> Progress:
    """A rich progress bar on stderr (hidden with --quiet or when not a terminal).

    Add a task with ``kernels=True`` when its first step calls compiled
    kernels: see :class:`CompileNote`."""
    err = Console(stderr=True)
    return Progress(TextColumn("{task.description:<14}"), BarColumn(), TextColumn(
        "{task.percentage:>3.0f}%"), TimeElapsedColumn(), CompileNote(), console=err,
        transient=True, disable=quiet or not err.is_terminal)


def emit_json(obj: Any) -> None:
    typer.echo(to_json(obj), nl=False)


def angle_cells(alpha: float) -> tuple[str, str]:
    """An angle for people: radians and degrees."""
    return f"{alpha:.15g}", f"{math.degrees(alpha):.10g}"


def table(title: str, columns: list[str], rows: list[list[str]]) -> None:
    """A rich table; cells are text, never markup ("[rad]" must stay visible)."""
    t = Table(title=escape(title), title_justify="left")
    for c in columns:
        t.add_column(escape(c), justify="left" if c in ("name", "point", "quantity") else "right")
    for r in rows:
        t.add_row(*(escape(x) for x in r))
    console.print(t)


def stack_of(design: Design, springs: SpringFlags, segments: int | None) -> Stack:
    """The stack a design (file and flags) describes, ``segments`` overriding its count."""
    if segments is not None:
        check_segment_count(segments, "--segments")
    return stack_from_table(design.segment, springs_for(design, springs),
                            design.extra.get("stack"), segments, design.clearance)


def design_units(design: Design) -> Units:
    """The units a design file declares (``units`` table; none: dimensionless), for the
    labels of tables, figure axes and the ``units`` field of JSON."""
    return parse_units(design.extra.get("units"), "design")


def local_jobs(jobs: int | None) -> int:
    """The processes of a command's --jobs (None: one per core of this machine), in
    [1, the most workers of a local cluster]."""
    import os

    from tenstack.design.distributed import MAX_LOCAL_WORKERS

    if jobs is None:
        return max(1, min(os.cpu_count() or 1, MAX_LOCAL_WORKERS))
    if jobs < 1 or jobs > MAX_LOCAL_WORKERS:
        raise ValueError(f"--jobs must be an integer in [1, {MAX_LOCAL_WORKERS}], got {jobs!r}")
    return jobs


def check_runner(scheduler: str | None, workers: int | None, timeout: float) -> None:
    """The Dask options of a command (--scheduler, --workers, --timeout), checked before
    anything is written."""
    from tenstack.design.distributed import check_scheduler_address, check_workers

    if scheduler is not None and workers is not None:
        raise ValueError("give --scheduler or --workers, not both")
    if scheduler is not None:
        check_scheduler_address(scheduler)
    if workers is not None:
        check_workers(workers)
    if not timeout > 0:
        raise ValueError(f"--timeout must be > 0, got {timeout!r}")
