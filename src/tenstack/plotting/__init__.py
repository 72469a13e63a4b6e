"""Plotting: one shared style (:mod:`.style`) and one module per backend.

Backends are imported lazily so that the core never pays for matplotlib or
plotly: ``from tenstack.plotting import mpl`` (figures, animations) or
``from tenstack.plotting import plotly`` (the explorer).
"""
