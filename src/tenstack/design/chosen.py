"""The chosen design of a synthesis (issue 12) as a design file, and the command that
re-checks it: what ``tenstack design`` writes after
:func:`~tenstack.design.synthesis.synthesise`.

The design file (:func:`chosen_design`, :func:`design_file`) is the regular
stack of the best design's search vector (:func:`~tenstack.design.candidate.stack_for`):
its segment, springs and ``[stack] segments``, the requirement file's
``units`` and, with eyelet friction, its ``[cables]`` table, so every other
command reads it as the synthesis judged it. :func:`check_command` is the
``tenstack stack equilibrium`` call that reaches the claimed pose from rest.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from tenstack.design.candidate import stack_for
from tenstack.io.designfile import Design, dump_design
from tenstack.io.requirements import VARIABLES
from tenstack.model.cables import Cables
from tenstack.model.springs import Springs

if TYPE_CHECKING:
    from tenstack.design.synthesis import Synthesis


def chosen_design(syn: Synthesis) -> Design:
    """The best design as a :class:`~tenstack.io.designfile.Design` (segment, springs,
    ``[stack] segments``, the requirement file's ``units``)."""
    if syn.best is None:
        raise ValueError("no design meets the requirements")
    stack = stack_for(syn.best.x)
    k, ratio = syn.best.x[VARIABLES.index("k")], syn.best.x[VARIABLES.index("free_length_ratio")]
    extra: dict[str, Any] = {"stack": {"segments": stack.n}}
    units = syn.requirements.units
    if not units.dimensionless:
        extra["units"] = {"length": units.length, "force": units.force}
    if syn.requirements.cables != Cables():
        extra["cables"] = syn.requirements.cables.to_table()
    return Design(stack.segments[0], Springs(k, k, ratio), extra)


def design_file(syn: Synthesis) -> str:
    """The chosen design as design-file text (:func:`~tenstack.io.designfile.dump_design`)."""
    return dump_design(chosen_design(syn))


def check_command(syn: Synthesis, path: str) -> str:
    """The ``tenstack stack equilibrium`` call that re-checks the chosen design."""
    if syn.best is None:
        raise ValueError("no design meets the requirements")
    fx, fy = syn.requirements.tip_load
    cmd = (f"tenstack stack equilibrium --design {path} --tensions {syn.best.tension!r} 0 "
           f"--tip-force {fx!r} {fy!r}")
    cables = syn.requirements.friction
    if cables is not None:  # in the design file too; stated so the check reads it
        mus = cables.friction
        cmd += " --friction " + (",".join(repr(v) for v in mus) if isinstance(mus, tuple)
                                 else repr(mus))
    return cmd
