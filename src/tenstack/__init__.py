"""tenstack: design and analysis of stacked planar tensegrity mechanisms.

The subpackages follow the data, each importing only those before it:

* :mod:`tenstack.roots` -- real roots on the circle, certified and fast (the foundation);
* :mod:`tenstack.model` -- the frozen design: segment (eqs. 2-8), springs, stack;
* :mod:`tenstack.io` -- the file boundary: design files, JSON, atomic writes;
* :mod:`tenstack.kinematics` -- the stack's chain of frames, tip pose, cable lengths;
* :mod:`tenstack.analysis` -- one segment: singular poses (section 3), energy (section 4);
* :mod:`tenstack.batch` -- compiled kernels over batches of designs;
* :mod:`tenstack.statics` -- the stack driven by two cables (section 6);
* :mod:`tenstack.design` -- design spaces, optimisation, sweeps (section 5);
* :mod:`tenstack.paper` -- the paper's claims, recomputed, and the report;
* :mod:`tenstack.plotting`, :mod:`tenstack.explorer`, :mod:`tenstack.cli` -- for people.

The names below are loaded on first use, so ``import tenstack`` stays cheap
(numba, scipy and sympy load only with the part that needs them).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: public name -> module that defines it
_EXPORTS: dict[str, str] = {
    "Segment": "tenstack.model.segment",
    "DirectSolution": "tenstack.model.segment",
    "Springs": "tenstack.model.springs",
    "Stack": "tenstack.model.stack",
    "Design": "tenstack.io.designfile",
    "load_design": "tenstack.io.designfile",
    "Singularities": "tenstack.analysis.singularity",
    "singularities": "tenstack.analysis.singularity",
    "alpha_sing_certified": "tenstack.analysis.singularity",
    "exact_singularities": "tenstack.analysis.singularity",
    "EnergyReport": "tenstack.analysis.energy",
    "energy_report": "tenstack.analysis.energy",
    "alpha_sing": "tenstack.batch.alpha_sing",
    "equilibrium": "tenstack.statics",
    "equilibria": "tenstack.statics",
    "trajectory": "tenstack.statics",
    "workspace": "tenstack.statics",
    "compliance": "tenstack.statics",
    "critical_load": "tenstack.statics",
    "curvature": "tenstack.statics",
    "DesignSpace": "tenstack.design.space",
    "Axis": "tenstack.design.space",
    "paper_space": "tenstack.design.space",
    "grid_search": "tenstack.design.optimize",
    "global_search": "tenstack.design.optimize",
}

def load_ipython_extension(ipython: Any) -> None:
    """``%load_ext tenstack``: segments, stacks and equilibria display themselves
    in Jupyter (:mod:`tenstack.plotting.notebook`)."""
    from tenstack.plotting.notebook import load_ipython_extension as load

    load(ipython)


def unload_ipython_extension(ipython: Any) -> None:
    """``%unload_ext tenstack``: the displays removed again."""
    from tenstack.plotting.notebook import unload_ipython_extension as unload

    unload(ipython)


__all__ = [
    "Axis",
    "Design",
    "DesignSpace",
    "DirectSolution",
    "EnergyReport",
    "Segment",
    "Singularities",
    "Springs",
    "Stack",
    "__version__",
    "alpha_sing",
    "alpha_sing_certified",
    "compliance",
    "critical_load",
    "curvature",
    "energy_report",
    "equilibria",
    "equilibrium",
    "exact_singularities",
    "global_search",
    "grid_search",
    "load_design",
    "paper_space",
    "singularities",
    "trajectory",
    "workspace",
]

if TYPE_CHECKING:
    from tenstack.analysis.energy import EnergyReport, energy_report
    from tenstack.analysis.singularity import (
        Singularities,
        alpha_sing_certified,
        exact_singularities,
        singularities,
    )
    from tenstack.batch.alpha_sing import alpha_sing
    from tenstack.design.optimize import global_search, grid_search
    from tenstack.design.space import Axis, DesignSpace, paper_space
    from tenstack.io.designfile import Design, load_design
    from tenstack.model.segment import DirectSolution, Segment
    from tenstack.model.springs import Springs
    from tenstack.model.stack import Stack
    from tenstack.statics import (
        compliance,
        critical_load,
        curvature,
        equilibria,
        equilibrium,
        trajectory,
        workspace,
    )


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'tenstack' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)


def __dir__() -> list[str]:
    return sorted(__all__)
