"""Design file round trip and atomic writes."""

import os

import pytest
from hypothesis import given

from strategies import designs
from tenstack.energy import Springs
from tenstack.formats import Design, atomic_write, dump_design, load_design
from tenstack.segment import Segment


@given(designs())
def test_design_round_trip(d):
    import tempfile
    design = Design(Segment(*d), Springs(1.5, 2.5, free_length=0.25), {"stack": {"segments": 3}})
    with tempfile.TemporaryDirectory() as tmp:
        p = atomic_write(os.path.join(tmp, "x.toml"), dump_design(design))
        back = load_design(p)
    assert back == design


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")

    class Boom(str):
        pass

    with pytest.raises(TypeError):
        atomic_write(target, 123)  # type: ignore[arg-type]
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]
