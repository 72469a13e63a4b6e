"""Bounded work and bad input at the library's boundaries (the hardening issue).

Each test is a regression test of one item: the range policy of a design
(items 2, 6, 14), segment counts (4), design-space sizes (3), design-file
types and files that are not files (7, 9), and what a sweep writes (10-12).
"""

from __future__ import annotations

import json
import math
import os
import time

import numpy as np
import pytest

from tenstack.analysis.singularity import singularities
from tenstack.design.space import MAX_DESIGNS, Axis, DesignSpace, build_space, paper_space
from tenstack.design.sweep import JOURNAL, MANIFEST, SweepSpec, finished_chunks, run_sweep
from tenstack.io.designfile import load_design, parse_design, stack_from_table
from tenstack.model import segment as ms
from tenstack.model.segment import Segment
from tenstack.model.springs import MAX_STIFFNESS, Springs
from tenstack.model.stack import MAX_SEGMENTS, Stack

UNIT = Segment(1, 1, 1, 1, 1)


# ---------------------------------------------------------------- the range policy


@pytest.mark.parametrize("design, message", [
    ((1, 1e308, 1, 1, 1), "h2 = 1e+308 is the largest length"),
    ((1, 1e200, 1, 1, 1), "h2 = 1e+200 is the largest length"),
    ((5e-324, 1, 1, 1, 1), "h1 = 5e-324 is too small beside h2 = 1.0"),
    ((1, 1, 1, 1, 1e-14), "l2 = 1e-14 is too small"),
    ((1e-60,) * 5, "is the largest length"),
    (("0.2", 1, 1, 1, 1), "h1 must be a number"),
    ((1, True, 1, 1, 1), "h2 must be a number"),
])
def test_a_design_outside_the_range_is_refused_naming_the_parameter(design, message):
    with pytest.raises(ValueError, match=message.replace("+", r"\+")):
        Segment(*design)


def test_the_range_is_documented_where_segment_is():
    doc = Segment.__doc__ or ""
    assert "1e-50, 1e50" in doc and "1e-13" in doc
    assert ms.MIN_LENGTH == 1e-50 and ms.MAX_LENGTH == 1e50 and ms.MIN_LENGTH_RATIO == 1e-13


def test_at_the_edges_of_the_range_every_answer_is_the_unit_designs_and_fast():
    """alpha_sing is scale-free: over the whole range it is the unit design's, to
    the last bit for a power-of-two scale (exact in floating point) and to the
    rounding of the scaled inputs otherwise, in the certified route and the
    batch kernel (item 14: below 1e-150 products of lengths went subnormal),
    and the certified isolation stays fast at the smallest ratio (item 2)."""
    from tenstack.batch.alpha_sing import alpha_sing

    design = Segment(0.2, 1.3, 0.7, 1.1, 0.45)
    want = singularities(design).alpha_sing
    for scale in (2.0**-165, 2.0**-60, 2.0**60, 2.0**165):
        seg = design.scaled(scale)
        assert singularities(seg).alpha_sing == want
        assert float(alpha_sing(*seg.params)) == want
    for scale in (ms.MIN_LENGTH / 0.45, 1e-20, 1e20, ms.MAX_LENGTH / 1.3):
        seg = design.scaled(scale)
        assert singularities(seg).alpha_sing == pytest.approx(want, rel=1e-15)
        assert float(alpha_sing(*seg.params)) == pytest.approx(want, rel=1e-15)
    t0 = time.perf_counter()
    for tiny in (ms.MIN_LENGTH_RATIO, 2 * ms.MIN_LENGTH_RATIO):
        for d in ((tiny, 1, 1, 1, 1), (1, 1, 1, 1, tiny), (tiny, 1, tiny, 1, 1)):
            seg = Segment(*d)
            singularities(seg)
            seg.direct(2.5)
    assert time.perf_counter() - t0 < 60  # minutes before the policy; no timing assert here


def test_direct_kinematics_refuses_tiny_lengths_and_skips_unreachable_ones():
    seg = UNIT.scaled(1e40)
    with pytest.raises(ValueError, match="cable length 1e-300 is too small"):
        seg.direct(1e-300)
    assert seg.direct(1e300) == []          # beyond the sum of the lengths: no isolation
    assert UNIT.direct(2 * 5 + 1e-9) == []
    assert len(UNIT.direct(0.0)) == 2        # a zero-length cable is reachable (d1 on a1)


def test_joint_angles_are_bounded_where_2_alpha_would_overflow():
    with pytest.raises(ValueError, match=r"alpha must be finite with \|alpha\| <= 1e\+06"):
        UNIT.points(1e308)
    with pytest.raises(ValueError, match="alpha must be finite"):
        UNIT.drho(np.array([0.1, np.nan]))
    assert np.isfinite(UNIT.rho(ms.MAX_ANGLE))


def test_springs_and_clearance_are_bounded_and_typed():
    with pytest.raises(ValueError, match="k1 must lie in"):
        Springs(k1=10 * MAX_STIFFNESS)
    with pytest.raises(ValueError, match="free_length must lie in"):
        Springs(free_length=1e300)
    with pytest.raises(ValueError, match="k2 must be a number"):
        Springs(k2="3")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="clearance must lie in"):
        Stack((UNIT,), (Springs(),), clearance=1e300)


# ---------------------------------------------------------------- stacks


@pytest.mark.parametrize("kwargs, message", [
    ({"n": MAX_SEGMENTS + 1}, f"segments must be a whole number in \\[1, {MAX_SEGMENTS}\\]"),
    ({"n": 10_000_000}, "segments must be a whole number"),
    ({"n": 0}, "segments must be a whole number"),
    ({"n": 3, "scale": 1e200}, "scale 1e\\+200 over 3 segments"),
    ({"n": 100, "scale": 10.0}, "scale 10.0 over 100 segments"),
    ({"n": 3, "scale": "0.5"}, "scale must be a number"),
])
def test_a_stack_refuses_counts_and_scales_before_building_anything(kwargs, message):
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=message):
        Stack.regular(UNIT, **kwargs)
    assert time.perf_counter() - t0 < 5


def test_a_stack_of_the_most_segments_is_built():
    assert Stack.regular(Segment(0.2, 1, 0.2, 1, 1), MAX_SEGMENTS).n == MAX_SEGMENTS


@pytest.mark.parametrize("table, message", [
    ({"segment": [{"h1": "0.2", "h2": 1, "h3": 1, "l1": 1, "l2": 1}]},
     r"stack.segment\[0\]: h1 must be a number"),
    ({"segment": [{"h1": True, "h2": 1, "h3": 1, "l1": 1, "l2": 1}]},
     r"stack.segment\[0\]: h1 must be a number"),
    ({"segment": [{"h1": 1, "h2": 1, "h3": 1, "l1": 1, "l2": 1, "k1": "3"}]},
     r"stack.segment\[0\]: k1 must be a number"),
    ({"segment": [{"h1": 1, "h2": 1, "h3": 1, "l1": 1, "l2": 1, "law": 3}]},
     r"stack.segment\[0\]: law must be a string"),
    ({"segments": "x"}, r"\[stack\]: segments must be a whole number"),
    ({"segments": 2.0}, r"\[stack\]: segments must be a whole number"),
    ({"scale": "0.5"}, r"\[stack\]: scale must be a number"),
    ({"segments": 400, "scale": 10}, "segments must be a whole number in"),
    ({"scale": 1e200}, "scale 1e\\+200"),
])
def test_stack_tables_take_the_types_the_segment_table_takes(table, message):
    with pytest.raises(ValueError, match=message):
        stack_from_table(UNIT, Springs(), table)


# ---------------------------------------------------------------- design files


def test_a_fifo_a_device_a_directory_and_a_huge_file_are_refused_without_reading(tmp_path):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * (2 << 20))
    for path, message in ((fifo, "is not a regular file"), ("/dev/zero", "not a regular file"),
                          (tmp_path, "is a directory"), (big, "bytes; at most"),
                          (tmp_path / "none.toml", "design file not found")):
        t0 = time.perf_counter()
        with pytest.raises(ValueError, match=message):
            load_design(path)
        assert time.perf_counter() - t0 < 5  # a FIFO used to block forever


def test_a_deeply_nested_file_is_one_error(tmp_path):
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ValueError, match="malformed TOML: nested too deeply"):
        load_design(deep)


def test_lambda_that_overflows_l2_is_named():
    seg = {"h1": 1, "h2": 1, "h3": 1, "l1": 10}
    with pytest.raises(ValueError, match=r"l2 = lambda \* l1 = 1e\+308 \* 10\.0"):
        parse_design({"segment": {**seg, "lambda": 1e308}})
    with pytest.raises(ValueError, match="l2 = 1e\\+307 is the largest length"):
        parse_design({"segment": {**seg, "lambda": 1e306}})
    with pytest.raises(ValueError, match="too large to be a number"):
        parse_design({"segment": {**seg, "l2": 10**400}})


# ---------------------------------------------------------------- design spaces


def test_sizes_are_python_integers_and_too_big_a_space_says_how_big():
    with pytest.raises(ValueError, match="12,960,000,000,000,000,000 designs"):
        build_space(60000, [], None)
    with pytest.raises(ValueError, match="100,000,000,000,000,000,000 designs"):
        build_space(100000, [], None)
    space = paper_space(1000)  # 10^12: the most there may be
    assert space.size == MAX_DESIGNS and isinstance(space.size, int)
    with pytest.raises(ValueError, match="resolution must be a whole number in"):
        Axis("h1", 0, 1, 10**8)


@pytest.mark.parametrize("axes, links, message", [
    (["h2=1/0"], None, "divides by zero"),
    (["h2=(0,1/0]:3"], None, "divides by zero"),
    (["foo=1"], None, "--axis foo: foo is not a design parameter"),
    (["lambda=0.5", "l2=1"], ["none"], "--axis lambda: lambda is not a design parameter"),
    (["h1=-1:1:3"], None, "invalid designs: h1 must be finite and >= 0, got -1.0"),
    (["l1=0:1:3"], None, "invalid designs: l1 must be finite and > 0, got 0.0"),
    (["lambda=-1:-0.5:3"], None, "invalid designs: l2 must be finite and > 0"),
    (["h1=1e-13"], None, "h1 can be 1e-13 while l1 reaches"),
    (["l1=1e40:1e51:3"], None, "l1 reaches 1e.51, beyond the largest length"),
    (["l1=1e-60:1e-55:3", "h1=0", "h2=0", "h3=0"], None, "every length can be below 1e-50"),
])
def test_a_space_with_a_mistake_is_refused_when_made(axes, links, message):
    with pytest.raises(ValueError, match=message):
        build_space(5, axes, links)


def test_parameter_bounds_are_exact_over_the_grid():
    rng = np.random.default_rng(5)
    for _ in range(30):
        lo_a, lo_b = rng.uniform(-2, 1, 2)
        a = Axis("a", lo_a, lo_a + rng.uniform(0.1, 3), int(rng.integers(2, 9)))
        b = Axis("b", lo_b, lo_b + rng.uniform(0.1, 3), int(rng.integers(2, 9)))
        space = DesignSpace.__new__(DesignSpace)  # bounds only: skip the validity check
        object.__setattr__(space, "axes", (a, b, Axis.fixed("h2", 1.0), Axis.fixed("l1", 1.0)))
        object.__setattr__(space, "links", tuple(map(
            __import__("tenstack.design.space", fromlist=["Link"]).Link.parse,
            ("h1=a*b", "t=a*a", "h3=t*b", "l2=l1"))))
        got = space.parameter_bounds()
        A, B = np.meshgrid(a.values(), b.values(), indexing="ij")
        for name, v in (("h1", A * B), ("h3", A * A * B)):
            nz = np.abs(v[v != 0])
            assert got[name] == (float(v.min()), float(v.max()),
                                 float(nz.min()) if nz.size else math.inf), name


# ---------------------------------------------------------------- sweeps


def _spec(points=4, chunk=100):
    return SweepSpec(paper_space(points), chunk_size=chunk)


def test_a_refused_sweep_writes_nothing(tmp_path):
    from tenstack.cli import main

    out = tmp_path / "s"
    assert main(["sweep", "--out", str(out), "--quiet", "--axis", "h1=-1:1:3"]) == 2
    assert not out.exists()
    assert main(["sweep", "--out", str(out), "--quiet", "--points", "3"]) == 0
    assert (out / MANIFEST).exists()


@pytest.mark.parametrize("manifest", ["null", "[]", "3", '"x"'])
def test_resume_refuses_a_manifest_that_is_not_an_object(tmp_path, manifest):
    out = tmp_path / "s"
    run_sweep(_spec(), out)
    (out / MANIFEST).write_text(manifest)
    with pytest.raises(ValueError, match="is not a tenstack-sweep v1 manifest"):
        run_sweep(_spec(), out, resume=True)


def test_resume_recomputes_a_chunk_whose_file_changed_after_its_journal_line(tmp_path):
    out = tmp_path / "s"
    run_sweep(_spec(), out)
    full = {p.name: p.read_bytes() for p in out.iterdir()}
    chunk = out / "chunk-00000001.parquet"
    chunk.write_bytes(chunk.read_bytes()[:-10])          # truncated afterwards
    flipped = out / "chunk-00000002.parquet"
    data = bytearray(flipped.read_bytes())
    data[len(data) // 2] ^= 0xFF                          # same size, other bytes
    flipped.write_bytes(bytes(data))
    assert sorted(finished_chunks(out)) == [0]
    res = run_sweep(_spec(), out, resume=True)
    assert (res.computed, res.resumed) == (2, 1)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == full


def test_journal_lines_carry_size_and_checksum_and_end_in_chunk_order(tmp_path):
    import hashlib

    out = tmp_path / "s"
    run_sweep(_spec(), out)
    lines = (out / JOURNAL).read_text().splitlines()
    recs = [json.loads(x) for x in lines]
    assert [r["chunk"] for r in recs] == [0, 1, 2]
    for r in recs:
        data = (out / r["file"]).read_bytes()
        assert r["bytes"] == len(data) and r["sha256"] == hashlib.sha256(data).hexdigest()
    # a journal written out of order (as a cluster finishes chunks) ends sorted
    (out / JOURNAL).write_text("\n".join(reversed(lines)) + "\n")
    run_sweep(_spec(), out, resume=True)
    assert (out / JOURNAL).read_text().splitlines() == lines


def test_a_temporary_left_by_a_killed_writer_is_removed_next_time(tmp_path):
    import subprocess
    import sys

    from tenstack.io.atomic import atomic_path, atomic_write

    target = tmp_path / "ak.gif"
    code = ("import os, sys; from tenstack.io.atomic import atomic_path\n"
            "with atomic_path(sys.argv[1], suffix='.gif') as t:\n"
            "    t.write_bytes(b'half'); os.kill(os.getpid(), 9)\n")
    subprocess.run([sys.executable, "-c", code, str(target)], check=False)
    left = [p.name for p in tmp_path.iterdir()]
    assert len(left) == 1 and left[0].startswith(".ak.gif.") and left[0].endswith(".gif")
    with atomic_path(target, suffix=".gif") as t:
        t.write_bytes(b"whole")
    assert [p.name for p in tmp_path.iterdir()] == ["ak.gif"]
    # a live process's temporary is kept
    with atomic_path(target, suffix=".gif") as mine:
        atomic_write(target, b"other")
        assert mine.exists()


def test_atomic_files_write_all_or_none(tmp_path):
    from tenstack.io.atomic import atomic_files

    a, b = tmp_path / "t.csv", tmp_path / "t.png"
    a.write_text("old")
    with pytest.raises(OSError), atomic_files([a, b]) as (ta, tb):
        ta.write_text("new")
        raise OSError(27, "File too large")  # as a file-size limit stops the second file
    assert a.read_text() == "old" and not b.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv"]
    with atomic_files([a, b]) as (ta, tb):
        ta.write_text("new")
        tb.write_bytes(b"png")
        assert a.read_text() == "old"  # nothing renamed before every file is ready
    assert a.read_text() == "new" and b.read_bytes() == b"png"
    assert math.isfinite(len(list(tmp_path.iterdir())))
