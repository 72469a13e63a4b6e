"""The ``tenstack`` command line: a thin shell over the library.

Every command group lives in its own module and registers itself on ``app``
when imported. :func:`main` imports only the module of the command it runs
(:data:`COMMANDS`, in the order of the workflow), so ``tenstack --help`` and a
one-design command start in a fraction of a second; the top-level help lists
the commands from that table without importing any of them.

:func:`main` turns every input problem into one line on stderr and exit
status 2 -- no traceback, no partial output file; a missing optional
dependency names the extra that brings it (:data:`EXTRAS`). It also reads a
value pair written with a comma (``--tensions 0.6,0.2``) as the two values
(``--tensions 0.6 0.2``), and shows such options with the names of their values
(``--tensions T_left T_right``).
"""

from __future__ import annotations

import importlib
import re
import sys
from collections.abc import Sequence
from typing import Annotated, Any

import typer
from typer.core import TyperGroup

from tenstack import __version__

#: Every top-level command, in the order of the workflow (the paper's order:
#: a segment's kinematics, singularities, energy, then design search, then the
#: stack): name -> (module under ``tenstack.cli`` that registers it, one-line help).
COMMANDS: dict[str, tuple[str, str]] = {
    "reproduce": ("reproduce", "Recompute the paper: verdicts, figures, report."),
    "kinematics": ("segment", "One segment's points and cable lengths (section 2)."),
    "singularities": ("segment", "Singular angles and alpha_sing (section 3, eq. 9)."),
    "energy": ("segment", "Spring energy and home stability (section 4, eq. 11)."),
    "optimize": ("optimize", "Search a design space: alpha_sing, E_t, Pareto (sec. 5)."),
    "sweep": ("sweep", "Every design of a space to Parquet, here or on Dask."),
    "stack": ("stack", "The stack on two cables: equilibria, paths, loads (sec. 6)."),
    "design": ("design", "A stack designed for a requirement file (Pareto front)."),
    "animate": ("visual", "GIF or MP4 of a segment or a stack in motion."),
    "explore": ("visual", "Interactive explorer in the browser (local)."),
    "fit": ("friction", "Fit model parameters to measurements (eyelet friction)."),
    "export": ("export", "The stack as a model for other tools (MuJoCo MJCF)."),
}

#: The base class of usage errors (click's, or typer's own copy of click).
UsageProblem: type[Exception] = next(c for c in typer.BadParameter.__mro__
                                     if c.__name__ == "ClickException")

#: Optional modules -> the extra of ``pyproject.toml`` that installs them.
EXTRAS: dict[str, str] = {
    "pyarrow": "scale", "dask": "scale", "distributed": "scale",
    "dash": "explore", "plotly": "explore", "mujoco": "mujoco",
    "pymoo": "design", "pint": "design",
}


def missing_extra(module: str) -> str | None:
    """The one line for a missing optional ``module`` (None: not an optional one)."""
    extra = EXTRAS.get(module.split(".")[0])
    if extra is None:
        return None
    return (f"this needs the optional module {module.split('.')[0]!r}: "
            f"pip install \"tenstack[{extra}]\"")


class WorkflowGroup(TyperGroup):
    """The top-level group: commands in workflow order, listed from :data:`COMMANDS`
    (loaded or not), each with its one-line help."""

    def list_commands(self, ctx: Any) -> list[str]:
        extra = [n for n in self.commands if n not in COMMANDS]
        return [*COMMANDS, *extra]

    def format_commands(self, ctx: Any, formatter: Any) -> None:
        rows = []
        for name in self.list_commands(ctx):
            if name in COMMANDS:
                rows.append((name, COMMANDS[name][1]))
            elif (cmd := self.commands.get(name)) is not None and not cmd.hidden:
                rows.append((name, cmd.get_short_help_str(formatter.width)))
        with formatter.section("Commands"):
            formatter.write_dl(rows)


app = typer.Typer(
    name="tenstack",
    help="Design and analyse stacked planar tensegrity mechanisms.\n\n"
         "Start with 'tenstack reproduce' (the paper, recomputed); every command has "
         "--help. Angles are in radians unless --deg is given.",
    cls=WorkflowGroup,
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"tenstack {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(version: Annotated[bool, typer.Option(
        "--version", help="print the version and exit", is_eager=True, callback=_version)]
        = False) -> None:
    """Design and analyse stacked planar tensegrity mechanisms."""


def _load(argv: Sequence[str]) -> None:
    """Import the module of the command ``argv`` names (the root takes no valued options)."""
    name = next((a for a in argv if not a.startswith("-")), None)
    if name in COMMANDS:
        importlib.import_module(f"tenstack.cli.{COMMANDS[name][0]}")


def _subcommands(command: Any) -> dict[str, Any] | None:
    """A group's commands by name (None: not a group)."""
    return getattr(command, "commands", None)


def _leaf(command: Any, argv: Sequence[str]) -> Any:
    """The (sub)command ``argv`` runs: groups are followed by their command names."""
    for token in argv:
        if _subcommands(command) is None:
            break
        if not token.startswith("-"):
            sub = command.commands.get(token)
            if sub is None:
                break
            command = sub
    return command


#: A run of value names in a help text: "T_left T_right", "FX FY", "UX UY UM".
_NAME = r"[A-Z][A-Za-z0-9_]*"


def value_names(help_text: str, n: int) -> str | None:
    """The first ``n`` capitalised names in a row in ``help_text`` (a metavar), or None."""
    m = re.search(rf"(?<![\w-])({_NAME}(?: {_NAME}){{{n - 1}}})(?![\w-])", help_text)
    return m.group(1) if m else None


def _options(command: Any) -> list[Any]:
    return [p for p in command.params if getattr(p, "param_type_name", "") == "option"]


def _tuned(command: Any) -> None:
    """Options taking several values show their names (``--tip-force FX FY``); a
    group lists a command by the first sentence of its help, whole (never cut
    short with "...")."""
    if getattr(command, "short_help", "") is None and command.help:
        command.short_help = re.split(r"(?<=\.)\s|\n\n", command.help.strip(), maxsplit=1)[0]
    for p in _options(command):
        if p.nargs > 1 and p.metavar is None:
            p.metavar = value_names(p.help or "", p.nargs) or " ".join(["X"] * p.nargs)


def _split_pairs(command: Any, argv: list[str]) -> list[str]:
    """``--opt a,b`` (or ``--opt=a,b``) as ``--opt a b`` for options of two or more values."""
    nargs = {o: p.nargs for p in _options(command) if p.nargs > 1 for o in p.opts}
    flat: list[str] = []
    for token in argv:
        name, eq, value = token.partition("=")
        flat += [name, value] if eq and name in nargs else [token]
    out: list[str] = []
    i = 0
    while i < len(flat):
        out.append(flat[i])
        n = nargs.get(flat[i])
        parts = flat[i + 1].split(",") if n and i + 1 < len(flat) else []
        if len(parts) == n and all(p.strip() for p in parts):
            out += [p.strip() for p in parts]
            i += 1
        i += 1
    return out


def _one_line(message: str) -> str:
    return re.sub(r"\s+", " ", message).strip()


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``tenstack`` command."""
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        _load(args)
        command = typer.main.get_command(app)
        leaf = _leaf(command, args)
        for sub in (_subcommands(leaf) or {}).values():
            _tuned(sub)
        _tuned(leaf)
        result: Any = command.main(args=_split_pairs(leaf, args), prog_name="tenstack",
                                   standalone_mode=False)
    except typer.Exit as exc:
        return int(exc.exit_code)
    except typer.Abort:
        print("tenstack: aborted", file=sys.stderr)
        return 130
    except UsageProblem as exc:  # usage errors: unknown option, bad value, ...
        print(f"tenstack: error: {_one_line(exc.format_message())}",  # type: ignore[attr-defined]
              file=sys.stderr)
        return 2
    except ModuleNotFoundError as exc:
        line = missing_extra(exc.name or "")
        if line is None:
            raise
        print(f"tenstack: error: {line}", file=sys.stderr)
        return 2
    except (ValueError, OSError) as exc:
        from tenstack.roots.certified import DegenerateError

        what = "degenerate design: " if isinstance(exc, DegenerateError) else ""
        print(f"tenstack: error: {what}{_one_line(str(exc))}", file=sys.stderr)
        return 2
    return int(result) if isinstance(result, int) else 0
