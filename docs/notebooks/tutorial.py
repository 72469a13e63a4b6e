# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # tenstack in a notebook
#
# The paper's path — a segment, its singularities and energy, the design
# search, the stack on two cables — with the objects drawing themselves.
# `%load_ext tenstack` registers the displays (a segment and a stack show as
# drawings, an equilibrium as a table). This notebook is executed by the tests
# (`tests/test_docs.py`), so every cell runs.

# %%
# %load_ext tenstack
import math

import numpy as np

import tenstack
from tenstack import Segment, Springs, statics
from tenstack.model.stack import Stack
from tenstack.plotting.notebook import pose

# %% [markdown]
# ## A segment (section 2) and its singular angle (section 3)
#
# Shown at home and at ±α_sing/2, titled with α_sing (eq. 9).

# %%
seg = Segment(h1=1, h2=1, h3=1, l1=1, l2=1)
seg

# %%
s = tenstack.singularities(seg)
assert math.isclose(s.alpha_sing, math.pi / 4, rel_tol=1e-15)
s.alpha_sing

# %% [markdown]
# ## Energy and stability (section 4)

# %%
report = tenstack.energy_report(Segment(0, 1, 0, 1, 1), Springs())
assert report.home == "stable" and report.stable_up_to_singularity
report.home, report.total_energy

# %% [markdown]
# ## The design search (section 5)
#
# α_sing = π/2 is the optimum, reached only with h1 = 0.

# %%
grid = tenstack.grid_search(tenstack.paper_space(9))
assert abs(grid.best_value - math.pi / 2) < 1e-9
grid.best_value, grid.ranges["h1"]

# %% [markdown]
# ## The stack on two cables (section 6)

# %%
stack = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), n=3)
stack

# %%
eq = statics.equilibrium(stack, tensions=(0.6, 0.2))
assert eq.success and eq.stable
eq

# %%
pose(stack, eq)

# %% [markdown]
# ## Loads

# %%
c = statics.compliance(stack, eq)
assert np.allclose(c.compliance, c.compliance.T)
c.compliance
