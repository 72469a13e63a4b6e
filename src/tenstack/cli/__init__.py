"""The ``tenstack`` command line: a thin shell over the library.

Every command group lives in its own module and registers itself on ``app``.
:func:`main` turns every input problem into one line on stderr and exit
status 2 -- no traceback, no partial output file.
"""

from __future__ import annotations

import re
import sys

import typer

app = typer.Typer(
    name="tenstack",
    help="Design and analyse stacked planar tensegrity mechanisms.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)

# Registration: each module adds its commands to ``app`` when imported.
from tenstack.cli import export as _export  # noqa: E402,F401
from tenstack.cli import friction as _friction  # noqa: E402,F401
from tenstack.cli import optimize as _optimize  # noqa: E402,F401
from tenstack.cli import reproduce as _reproduce  # noqa: E402,F401
from tenstack.cli import segment as _segment  # noqa: E402,F401
from tenstack.cli import stack as _stack  # noqa: E402,F401
from tenstack.cli import sweep as _sweep  # noqa: E402,F401
from tenstack.cli import visual as _visual  # noqa: E402,F401


def _one_line(message: str) -> str:
    return re.sub(r"\s+", " ", message).strip()


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``tenstack`` command."""
    from tenstack.roots.certified import DegenerateError

    try:
        result = app(args=argv, prog_name="tenstack", standalone_mode=False)
    except typer.Exit as exc:
        return int(exc.exit_code)
    except typer.Abort:
        print("tenstack: aborted", file=sys.stderr)
        return 130
    except typer.TyperException as exc:  # usage errors: unknown option, bad value, ...
        print(f"tenstack: error: {_one_line(exc.format_message())}", file=sys.stderr)
        return 2
    except DegenerateError as exc:
        print(f"tenstack: error: degenerate design: {_one_line(str(exc))}", file=sys.stderr)
        return 2
    except (ValueError, OSError) as exc:
        print(f"tenstack: error: {_one_line(str(exc))}", file=sys.stderr)
        return 2
    return int(result) if isinstance(result, int) else 0


