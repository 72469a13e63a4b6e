"""tenstack: design and analysis of stacked planar tensegrity mechanisms.

The package follows the paper's sections, one module per concept:

* :mod:`tenstack.segment` -- geometry and kinematics of one segment (section 2);
* :mod:`tenstack.singularity` -- singular poses and alpha_sing (section 3);
* :mod:`tenstack.energy` -- spring energy and stability (section 4);
* :mod:`tenstack.rootfinding` -- certified and fast roots on the circle;
* :mod:`tenstack.designfile` -- the TOML design file format.
"""

from tenstack.energy import EnergyReport, Springs, energy_report
from tenstack.segment import DirectSolution, Segment
from tenstack.singularity import (
    Singularities,
    alpha_sing,
    alpha_sing_certified,
    exact_singularities,
    singularities,
)

__version__ = "0.1.0"

__all__ = [
    "DirectSolution",
    "EnergyReport",
    "Segment",
    "Singularities",
    "Springs",
    "__version__",
    "alpha_sing",
    "alpha_sing_certified",
    "energy_report",
    "exact_singularities",
    "singularities",
]
