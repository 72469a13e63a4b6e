"""Interactive design explorer in the browser (Dash + Plotly), local only.

``tenstack explore`` serves it on 127.0.0.1. Sliders, each with a number box
for typing a value (one outside the slider's range is clamped, and the page
says so), set the segment design (h1, h2, h3, l1 and l2
or the taper lambda = l2/l1 of section 5), the spring stiffnesses and the
free-length ratio and the spring law of section 4, the bodies' clearance, the
joint angle alpha of one segment and the
two cable commands (tensions or lengths) of the stack. Every change is sent
to the server, which computes with the library -- positions (eqs. 2-5),
E(alpha) (eq. 11), the certified alpha_sing (section 3) and alpha_contact
(:mod:`tenstack.analysis.contact`, at the clearance set), the stability
verdict (section 4), the alpha_sing design-space map (the fast batch kernel)
and the stack's equilibrium (:mod:`tenstack.statics`) -- and sends back
plotly figures. No mathematics runs in the browser.

The modules, in the order a value flows:

* :mod:`~tenstack.explorer.ids` -- every component id of the page;
* :mod:`~tenstack.explorer.sliders` -- the sliders' ranges, the slider
  builder (the page's own number box) and the typed values (clamped, said);
* :mod:`~tenstack.explorer.controls` -- the named values <->
  :class:`~tenstack.io.designfile.Design` (the one place inputs are checked);
* :mod:`~tenstack.explorer.badges` -- the verdict badge of an equilibrium
  (stable / stable in contact / unstable / no feasible equilibrium), pure;
* :mod:`~tenstack.explorer.marks` -- the contact points and the short springs
  drawn over the stack;
* :mod:`~tenstack.explorer.views` -- a design in, figures and text out (pure,
  tested without a browser);
* :mod:`~tenstack.explorer.layout` -- the page;
* :mod:`~tenstack.explorer.callbacks` -- values -> views, wired to Dash;
* :mod:`~tenstack.explorer.app` -- :func:`create_app` and :func:`serve`.

Only ``app`` (when called), ``layout`` and ``callbacks`` import Dash.
"""

from __future__ import annotations

from tenstack.explorer.app import create_app, serve
from tenstack.explorer.badges import Badge, equilibrium_badge, trajectory_badge
from tenstack.explorer.controls import (
    DEFAULT_DESIGN,
    MAP_AXES,
    MAP_RESOLUTION,
    RANGES,
    Controls,
    controls_from_design,
    parse_upload,
)
from tenstack.explorer.views import (
    SegmentView,
    StackView,
    alpha_sing_map,
    alpha_sing_text,
    map_view,
    segment_view,
    stack_view,
)

__all__ = [
    "DEFAULT_DESIGN",
    "MAP_AXES",
    "MAP_RESOLUTION",
    "RANGES",
    "Badge",
    "Controls",
    "SegmentView",
    "StackView",
    "alpha_sing_map",
    "alpha_sing_text",
    "controls_from_design",
    "create_app",
    "equilibrium_badge",
    "map_view",
    "parse_upload",
    "segment_view",
    "serve",
    "stack_view",
    "trajectory_badge",
]
