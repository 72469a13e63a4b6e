"""The explorer's tip-path card (issue 12): enter or click a path, follow it, play it."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("dash")

from tenstack.explorer import create_app
from tenstack.explorer.ids import ID
from tenstack.explorer.path import MAX_PATH_POINTS, _clicked, parse_path, path_view
from tenstack.io.designfile import Design
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack
from tenstack.statics import equilibrium


def test_parse_path_reads_rows_and_refuses_bad_text():
    assert parse_path("1, 2\n# a comment\n3 4\n\n").tolist() == [[1, 2], [3, 4]]
    for text, msg in (("1, 2\nfoo\n", "line 2"), ("", "empty"), (3, "must be text"),
                      ("1, nan\n", "finite"),
                      ("\n".join("1, 1" for _ in range(MAX_PATH_POINTS + 1)), "at most")):
        with pytest.raises(ValueError, match=msg):
            parse_path(text)


def test_click_data_is_read_defensively():
    assert _clicked({"points": [{"x": 1.5, "y": -2}]}) == (1.5, -2.0)
    for bad in (None, {}, {"points": []}, {"points": [{"x": "1", "y": 2}]},
                {"points": [{"x": True, "y": 2}]}, {"points": [{"x": float("inf"), "y": 0}]}):
        assert _clicked(bad) is None


def test_path_view_follows_and_animates_a_reachable_path():
    design = Design(Segment(0.2, 1.0, 0.2, 1.0, 0.8), Springs())
    stack = Stack.regular(design.segment, 3, design.springs)
    us = np.linspace([0.3, 0.0], [1.5, 0.3], 4)
    pts = np.array([equilibrium(stack, tensions=u).tip[:2] for u in us])
    view = path_view(design, 3, "tension", pts, mu=0.0)
    assert view.success, view.status
    assert view.status.startswith("4 of 4 points on the path")
    assert view.eyelets == () and "μ" not in view.status  # mu = 0: the frictionless follow
    assert len(view.figure.frames) == 4
    assert view.figure.layout.updatemenus[0].buttons[0].label == "play"


def test_the_card_is_on_the_page_and_wired():
    app = create_app()
    outputs = " ".join(cb["output"] for cb in app._callback_list)
    assert ID.path_graph in outputs and ID.path_text in outputs
