"""The explorer's eyelet-friction panel: the mu slider and the hysteresis loop (issue 11)."""

from __future__ import annotations

import pytest

pytest.importorskip("dash")
pytest.importorskip("plotly")

from tenstack.explorer.hysteresis import MU_MAX, hysteresis_view, parse_mu
from tenstack.explorer.ids import ID, all_ids
from tenstack.io.designfile import Design
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack
from tenstack.statics.hysteresis import hysteresis

DESIGN = Design(Segment(0.2, 1.0, 0.2, 1.0, 0.8), Springs())


def test_the_loop_is_the_library_loop():
    view = hysteresis_view(DESIGN, 3, 0.2)
    loop = hysteresis(Stack.regular(DESIGN.segment, 3, DESIGN.springs), Cables(0.2), "tension",
                      "left", 0.5 * 1.0 * DESIGN.segment.home_length, 41)
    assert view.ok
    up, down = view.figure.data
    assert list(up.y) == list(loop.tip[loop.loading, 2])
    assert len(down.x) == 41 and down.x[0] == up.x[-1]  # the turning point on both
    assert f"{loop.width_angle:.4g}" in view.readout
    assert f"{loop.total_dissipated:.4g}" in view.readout


def test_without_friction_the_loop_closes():
    view = hysteresis_view(DESIGN, 2, 0.0)
    up, down = view.figure.data
    assert max(abs(a - b) for a, b in zip(up.y, list(down.y)[::-1], strict=True)) < 1e-9
    assert "dissipated per cycle 0 " in view.readout


def test_mu_input_is_checked():
    assert parse_mu("0.25") == 0.25
    for bad in (-0.1, MU_MAX + 0.01, "x", None, True, float("nan")):
        with pytest.raises(ValueError, match="friction"):
            parse_mu(bad)


def test_the_panel_is_on_the_page():
    from tenstack.explorer import controls_from_design, create_app
    from tenstack.explorer.layout import page

    text = str(page(controls_from_design(DESIGN)))
    for key in (ID.friction_mu, ID.hysteresis_graph, ID.hysteresis_readout):
        assert key in all_ids() and f"'{key}'" in text
    outputs = [cb["output"] for cb in create_app()._callback_list]
    assert any(ID.hysteresis_graph in o and ID.hysteresis_readout in o for o in outputs)
