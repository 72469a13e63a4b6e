"""Sweeps of any size: evaluate a design space chunk by chunk, stream to Parquet.

A sweep is a :class:`SweepSpec` -- a :class:`~tenstack.design.space.DesignSpace`
(section 5's grid, or any other), a chunk size, the quantities to compute
(``alpha_sing``, section 3; ``total_energy``, section 4) and the springs --
and an output directory::

    DIR/manifest.json          the spec, the columns, the chunk count (written first)
    DIR/done.jsonl             one line per finished chunk: its index, file, rows,
                               size in bytes and SHA-256 (appended as chunks finish,
                               rewritten in chunk order when a run ends)
    DIR/chunk-00000000.parquet one file (one row group) per chunk, written
                               through a temporary file and a rename

Chunk i holds the designs i*chunk_size .. (i+1)*chunk_size-1 in the space's
C order (:func:`tenstack.design.chunks.chunk`), so any chunk can be computed
anywhere from (spec, i) alone: that is what :mod:`tenstack.design.distributed` sends
to Dask workers. A chunk's journal line is written only after its file is in
place, so after an interruption :func:`run_sweep` with ``resume=True``
recomputes only the chunks that have no line, or whose file no longer has
the size and checksum its line records (a file truncated or changed since).
Each run ends by rewriting the journal sorted by chunk, so a local run and a
distributed one (whose chunks finish in any order) leave the same bytes. Memory stays O(chunk_size)
(times the number of chunks in flight on a cluster) whatever the size of the
space. Every design's result depends on that design alone (the kernels work
per design, in a fixed order), so a sweep's files are the same whichever way
it ran: local, resumed, or on a cluster.

The library never prints: progress goes to a ``progress(done, total)``
callback (designs), as in :mod:`tenstack.design.optimize`.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from tenstack.design import chunks
from tenstack.design.backends import Backend, LocalBackend
from tenstack.design.space import DesignSpace
from tenstack.io.atomic import atomic_write
from tenstack.model.segment import PARAMETERS
from tenstack.model.springs import SPRING_PARAMETERS, Springs

if TYPE_CHECKING:  # pragma: no cover
    import pyarrow as pa

#: Quantities a sweep can compute, in the order of their columns.
QUANTITIES = ("alpha_sing", "total_energy")
#: Name and version of the directory format (bump on any incompatible change).
FORMAT = "tenstack-sweep"
VERSION = 1
MANIFEST = "manifest.json"
JOURNAL = "done.jsonl"

#: progress(done, total): designs finished so far (including resumed ones) and in all.
ProgressCallback = Callable[[int, int], None]


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep computes. Equal specs give equal files."""

    space: DesignSpace
    chunk_size: int = 1 << 20
    quantities: tuple[str, ...] = ("alpha_sing",)
    springs: Springs = field(default_factory=Springs)

    def __post_init__(self) -> None:
        object.__setattr__(self, "quantities", tuple(self.quantities))
        chunks.chunk_count(self.space, self.chunk_size)  # validates chunk_size
        bad = [q for q in self.quantities if q not in QUANTITIES]
        if bad or not self.quantities:
            raise ValueError(f"quantities must be among {', '.join(QUANTITIES)}, "
                             f"got {', '.join(self.quantities) or 'none'}")
        if len(set(self.quantities)) != len(self.quantities):
            raise ValueError(f"duplicate quantity in {self.quantities}")
        if "total_energy" in self.quantities:
            from tenstack.batch.total_energy import check_linear_law

            check_linear_law(self.springs)  # before any file is written
        # a canonical order, so that equal requests are equal specs
        object.__setattr__(self, "quantities",
                           tuple(q for q in QUANTITIES if q in self.quantities))

    @property
    def chunk_count(self) -> int:
        return chunks.chunk_count(self.space, self.chunk_size)

    @property
    def columns(self) -> tuple[str, ...]:
        """Columns of every chunk file: flat index, extra axes, h1..l2, quantities."""
        extra = tuple(n for n in self.space.names if n not in PARAMETERS)
        return ("index", *extra, *PARAMETERS, *self.quantities)

    def to_dict(self) -> dict[str, Any]:
        s = self.springs
        return {
            "space": self.space.to_dict(),
            "chunk_size": self.chunk_size,
            "quantities": list(self.quantities),
            "springs": {name: getattr(s, name) for name in SPRING_PARAMETERS},
        }


def evaluate_chunk(spec: SweepSpec, index: int,
                   threads: int | None = None) -> dict[str, NDArray[Any]]:
    """The columns of chunk ``index`` of ``spec`` (a pure function of its arguments).

    ``threads`` caps numba's threads for this call (a Dask worker sharing a
    machine with others), in the calling thread only; None keeps its setting.
    """
    from tenstack.batch.alpha_sing import alpha_sing
    from tenstack.batch.parallel import kernel_threads
    from tenstack.batch.total_energy import total_energy_for

    ch = chunks.chunk(spec.space, spec.chunk_size, index)
    cols: dict[str, NDArray[Any]] = {"index": np.arange(ch.start, ch.stop, dtype=np.int64)}
    for name in spec.columns[1:]:
        if name in ch.axes and name not in PARAMETERS:
            cols[name] = ch.axes[name]
    for name in PARAMETERS:
        cols[name] = ch.params[name]
    with kernel_threads(threads):
        a = alpha_sing(*ch.design_arrays)
        if "alpha_sing" in spec.quantities:
            cols["alpha_sing"] = a
        if "total_energy" in spec.quantities:
            cols["total_energy"] = total_energy_for(ch.design_arrays, a, spec.springs)
    return {c: cols[c] for c in spec.columns}


# ------------------------------------------------------------------ files


def chunk_file(index: int) -> str:
    return f"chunk-{index:08d}.parquet"


def _table(columns: dict[str, NDArray[Any]]) -> pa.Table:
    import pyarrow as pa

    return pa.table({k: pa.array(v) for k, v in columns.items()})


@dataclass(frozen=True)
class EncodedChunk:
    """A chunk's Parquet file as bytes (what a Dask worker sends back: about 9
    bytes a design instead of 8 per column)."""

    rows: int
    data: bytes


def encode_chunk(columns: dict[str, NDArray[Any]]) -> EncodedChunk:
    """The chunk as one Parquet file (one row group), in memory."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = len(columns["index"])
    sink = pa.BufferOutputStream()
    # dictionary pages only where they pay (grid values repeat; results do
    # not), delta-coded indices, fast zstd: ~9 bytes a design
    plain = {"index", *QUANTITIES}
    pq.write_table(_table(columns), sink, row_group_size=max(rows, 1),
                   compression="zstd", compression_level=1,
                   use_dictionary=[c for c in columns if c not in plain],
                   column_encoding={"index": "DELTA_BINARY_PACKED"})
    return EncodedChunk(rows, sink.getvalue().to_pybytes())


def evaluate_encoded(spec: SweepSpec, index: int, threads: int | None = None) -> EncodedChunk:
    """:func:`evaluate_chunk` then :func:`encode_chunk` (the task of a Dask worker)."""
    return encode_chunk(evaluate_chunk(spec, index, threads))


def write_chunk(out: Path, index: int,
                chunk_data: dict[str, NDArray[Any]] | EncodedChunk) -> int:
    """Write chunk ``index`` (columns, or already encoded) as its Parquet file,
    atomically, then record it in the journal. Returns its row count."""
    enc = chunk_data if isinstance(chunk_data, EncodedChunk) else encode_chunk(chunk_data)
    atomic_write(out / chunk_file(index), enc.data, clean=False)  # _prepare cleans up
    line = _journal_line(index, enc.rows, len(enc.data), hashlib.sha256(enc.data).hexdigest())
    with open(out / JOURNAL, "a", encoding="utf-8") as f:
        f.write(line + "\n")
        f.flush()
        os.fsync(f.fileno())
    return enc.rows


def _manifest(spec: SweepSpec) -> dict[str, Any]:
    return {"format": FORMAT, "version": VERSION, "spec": spec.to_dict(),
            "chunk_count": spec.chunk_count, "size": spec.space.size,
            "columns": list(spec.columns)}


def _journal_line(index: int, rows: int, size: int, digest: str) -> str:
    return json.dumps({"bytes": size, "chunk": index, "file": chunk_file(index), "rows": rows,
                       "sha256": digest}, sort_keys=True)


def _journal_records(out: Path) -> dict[int, dict[str, Any]]:
    """Chunk index -> its last well-formed journal line (torn or foreign lines skipped)."""
    path = Path(out) / JOURNAL
    records: dict[int, dict[str, Any]] = {}
    if not path.exists():
        return records
    for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
        try:
            rec = json.loads(line)
            idx, rows = int(rec["chunk"]), int(rec["rows"])
            size, digest = int(rec["bytes"]), str(rec["sha256"])
        except (ValueError, KeyError, TypeError, OverflowError):
            continue  # torn, foreign, or of a journal without checksums: recompute
        if idx >= 0 and rows >= 0:
            records[idx] = {"rows": rows, "bytes": size, "sha256": digest}
    return records


def _file_matches(path: Path, size: int, digest: str) -> bool:
    try:
        if path.stat().st_size != size:
            return False
        h = hashlib.sha256()
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return False
    return h.hexdigest() == digest


def finished_chunks(out: Path) -> dict[int, int]:
    """Chunk index -> rows, for every journal line whose file is in place, whole.

    A chunk counts as finished only when its file has the size and SHA-256
    its journal line records: a file truncated, changed or removed after its
    line was written is computed again. A torn last line (the sweep was killed
    while writing it) is ignored.
    """
    return {i: r["rows"] for i, r in sorted(_journal_records(Path(out)).items())
            if _file_matches(Path(out) / chunk_file(i), r["bytes"], r["sha256"])}


def _rewrite_journal(out: Path, chunk_count: int) -> None:
    """The journal as one line per finished chunk, in chunk order (atomically)."""
    records = _journal_records(out)
    text = "".join(_journal_line(i, r["rows"], r["bytes"], r["sha256"]) + "\n"
                   for i, r in sorted(records.items()) if i < chunk_count
                   and _file_matches(out / chunk_file(i), r["bytes"], r["sha256"]))
    atomic_write(out / JOURNAL, text)


def _prepare(spec: SweepSpec, out: Path, resume: bool) -> dict[int, int]:
    """Create ``out`` (or check it for a resume); return the chunks already done."""
    manifest = out / MANIFEST
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out exists and is not a directory: {out}")
    if manifest.exists():
        try:
            old = json.loads(manifest.read_text(encoding="utf-8"))
        except ValueError:
            raise ValueError(f"{manifest} is not a sweep manifest (malformed JSON)") from None
        if not isinstance(old, dict) or old.get("format") != FORMAT \
                or old.get("version") != VERSION:
            raise ValueError(f"{manifest} is not a {FORMAT} v{VERSION} manifest")
        if not resume:
            raise ValueError(f"{out} already holds a sweep; pass --resume to continue it "
                             "or choose another --out")
        if old != json.loads(json.dumps(_manifest(spec))):
            raise ValueError(f"{out} holds a different sweep (design space, chunk size, "
                             "quantities or springs differ); choose another --out")
        for stale in out.glob(".chunk-*.parquet.*.tmp"):  # a write the interruption cut
            stale.unlink(missing_ok=True)
        journal = out / JOURNAL
        if journal.exists() and journal.stat().st_size:
            with open(journal, "rb+") as f:
                f.seek(-1, os.SEEK_END)
                if f.read(1) != b"\n":  # a torn last line: end it, later lines stay whole
                    f.write(b"\n")
        return {i: r for i, r in finished_chunks(out).items() if i < spec.chunk_count}
    if out.exists() and any(p.name != JOURNAL for p in out.iterdir()):
        raise ValueError(f"{out} is not empty and holds no sweep; choose another --out")
    out.mkdir(parents=True, exist_ok=True)
    (out / JOURNAL).unlink(missing_ok=True)
    atomic_write(manifest, json.dumps(_manifest(spec), indent=2, sort_keys=True) + "\n")
    return {}


# ------------------------------------------------------------------ running


@dataclass(frozen=True)
class SweepResult:
    """What :func:`run_sweep` did."""

    out: Path
    designs: int
    chunks: int
    computed: int
    resumed: int
    seconds: float
    computed_designs: int = 0

    def to_dict(self) -> dict[str, Any]:
        d = dict(self.__dict__)
        d["out"] = str(self.out)
        return d


#: What a backend hands back for one chunk: its columns, or its encoded file.
ChunkData = dict[str, NDArray[Any]] | EncodedChunk


def _evaluated(spec: SweepSpec, todo: list[int],
               backend: Backend) -> Iterator[tuple[int, ChunkData]]:
    """(index, data) of every chunk in ``todo``, in the order the backend finishes them.

    A remote backend's workers encode the Parquet file themselves: less to
    send, and the compression runs in parallel; here the writer thread encodes.
    """
    task = evaluate_encoded if backend.remote else evaluate_chunk
    args = [(spec, i, backend.threads_per_task) for i in todo]
    return backend.map_unordered(task, args, todo)


def run_sweep(spec: SweepSpec, out: str | os.PathLike[str], *, resume: bool = False,
              progress: ProgressCallback | None = None,
              backend: Backend | None = None,
              max_chunks: int | None = None) -> SweepResult:
    """Run (or resume) a sweep into the directory ``out``.

    ``backend`` evaluates the chunks (default: in this process; see
    :func:`tenstack.design.distributed.dask_backend`). ``max_chunks`` stops after
    that many newly computed chunks (a deliberate interruption, for tests
    and for cutting a huge sweep into sessions).
    """
    t0 = time.perf_counter()
    path = Path(out)
    done = _prepare(spec, path, resume)
    total = spec.space.size
    finished = sum(done.values())
    if progress is not None:
        progress(finished, total)
    todo = [i for i in range(spec.chunk_count) if i not in done]
    if max_chunks is not None:
        todo = todo[:max(0, int(max_chunks))]
    computed = 0
    computed_designs = 0

    def wait(pending: Future[int] | None) -> None:
        nonlocal finished, computed, computed_designs
        if pending is None:
            return
        rows = pending.result()
        finished += rows
        computed += 1
        computed_designs += rows
        if progress is not None:
            progress(finished, total)

    # one writer thread: chunk i is written while chunk i+1 is computed (the
    # kernels and pyarrow both release the GIL); at most one write is pending,
    # so at most two chunks are in memory here
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="tenstack-writer") as pool:
        pending: Future[int] | None = None
        for i, cols in _evaluated(spec, todo, LocalBackend() if backend is None else backend):
            wait(pending)
            pending = pool.submit(write_chunk, path, i, cols)
            del cols
        wait(pending)
    # chunks finish in any order on a cluster: the journal ends in chunk order
    _rewrite_journal(path, spec.chunk_count)
    return SweepResult(path, total, spec.chunk_count, computed, len(done),
                       time.perf_counter() - t0, computed_designs)


def read_sweep(out: str | os.PathLike[str], columns: list[str] | None = None) -> pa.Table:
    """The finished chunks of a sweep as one table, in design order."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(out)
    done = sorted(finished_chunks(path))
    tables = [pq.read_table(path / chunk_file(i), columns=columns) for i in done]
    if not tables:
        meta = json.loads((path / MANIFEST).read_text(encoding="utf-8"))
        names = columns or meta["columns"]
        return pa.table({n: pa.array([], pa.int64() if n == "index" else pa.float64())
                         for n in names})
    return pa.concat_tables(tables)


def is_complete(out: str | os.PathLike[str]) -> bool:
    """Every chunk of the sweep in ``out`` is finished."""
    path = Path(out)
    meta = json.loads((path / MANIFEST).read_text(encoding="utf-8"))
    return len(finished_chunks(path)) == int(meta["chunk_count"])


__all__ = [
    "QUANTITIES",
    "ChunkData",
    "EncodedChunk",
    "ProgressCallback",
    "SweepResult",
    "SweepSpec",
    "encode_chunk",
    "evaluate_chunk",
    "evaluate_encoded",
    "finished_chunks",
    "is_complete",
    "read_sweep",
    "run_sweep",
    "write_chunk",
]
