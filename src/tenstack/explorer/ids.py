"""Every component id of the explorer page, in one place.

The strings are the page's contract with the browser (and with the browser
tests, which find elements by them): changing one changes the page. Layout
and callbacks take every id from here and never spell one out.

Each slider control ``key`` has the id ``SLIDER[key]`` (``"<key>-slider"``),
its number box ``BOX[key]`` (``"<key>-box"``, for typing a value) and the line
saying what was done with a typed value ``NOTE[key]`` (``"<key>-note"``); the
rows a callback can hide also have ``ROW[key]`` (``"<key>-row"``). The page's
other components are the fields of :data:`ID`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import astuple, dataclass
from types import MappingProxyType

#: The slider controls: the segment design (section 2; lambda = l2/l1 of
#: section 5), the springs (section 4), the bodies' clearance, the joint angle,
#: the stack's number of segments and its two cable commands in either mode.
SLIDER_KEYS = ("h1", "h2", "h3", "l1", "l2", "lambda", "k1", "k2", "free_length_ratio",
               "clearance", "alpha", "segments", "tension-left", "tension-right", "dlength-left",
               "dlength-right")
#: The sliders whose row a callback shows or hides (all but the segments').
ROW_KEYS = tuple(k for k in SLIDER_KEYS if k != "segments")

SLIDER: Mapping[str, str] = MappingProxyType({k: f"{k}-slider" for k in SLIDER_KEYS})
ROW: Mapping[str, str] = MappingProxyType({k: f"{k}-row" for k in ROW_KEYS})
BOX: Mapping[str, str] = MappingProxyType({k: f"{k}-box" for k in SLIDER_KEYS})
NOTE: Mapping[str, str] = MappingProxyType({k: f"{k}-note" for k in SLIDER_KEYS})


@dataclass(frozen=True)
class PageIds:
    """The ids of the page's components other than the sliders and their rows."""

    # the segment design: does the user set l2, or lambda = l2/l1?
    plate_mode: str = "plate-mode"
    # the contact and spring-law controls
    spring_law: str = "spring-law"
    # the design file
    upload_design: str = "upload-design"
    save_design: str = "save-design"
    download_design: str = "download-design"
    file_status: str = "file-status"
    # singularity and stability of one segment, its drawing and E(alpha)
    alpha_sing_value: str = "alpha-sing-value"
    alpha_contact_value: str = "alpha-contact-value"
    usable_range_value: str = "usable-range-value"
    stability_verdict: str = "stability-verdict"
    segment_readout: str = "segment-readout"
    design_error: str = "design-error"
    mechanism_graph: str = "mechanism-graph"
    energy_graph: str = "energy-graph"
    # the alpha_sing design-space map
    map_x: str = "map-x"
    map_y: str = "map-y"
    map_resolution: str = "map-resolution"
    map_graph: str = "map-graph"
    map_status: str = "map-status"
    # the stack: tension or length control
    stack_card: str = "stack-card"
    stack_mode: str = "stack-mode"
    stack_verdict: str = "stack-verdict"
    stack_readout: str = "stack-readout"
    stack_graph: str = "stack-graph"
    # eyelet friction: the mu slider and the hysteresis loop (explorer.hysteresis)
    friction_mu: str = "friction-mu"
    hysteresis_graph: str = "hysteresis-graph"
    hysteresis_readout: str = "hysteresis-readout"
    # the tip path: enter or click it, follow it (tenstack.explorer.path)
    path_text: str = "path-text"
    path_friction: str = "path-friction"
    path_follow: str = "path-follow"
    path_status: str = "path-status"
    path_eyelets: str = "path-eyelets"
    path_graph: str = "path-graph"


ID = PageIds()


def all_ids() -> frozenset[str]:
    """Every id of the page (the layout holds each exactly once)."""
    return frozenset((*astuple(ID), *SLIDER.values(), *ROW.values(), *BOX.values(),
                      *NOTE.values()))


__all__ = ["BOX", "ID", "NOTE", "ROW", "ROW_KEYS", "SLIDER", "SLIDER_KEYS", "PageIds",
           "all_ids"]
