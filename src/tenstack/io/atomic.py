"""Atomic writes: a temporary file in the same folder, then a rename.

Readers see the old file or the new one, never a part. :func:`atomic_write`
writes bytes or text; :func:`atomic_path` is the same protocol for writers
that want a file name (Parquet, matplotlib's movie writers): it yields the
temporary path and renames it over the target when the block ends without
an error. :func:`atomic_files` does it for all the files of one command at
once: each is written to its temporary file, and only when every one is
ready are they renamed, so a command that fails half-way (a full disk, a
file-size limit) leaves none of its new files, not some.

The temporary file is created with ``os.open(..., O_CREAT | O_EXCL, 0o666)``,
so the kernel applies the process's umask itself: the new file gets the mode
a plain ``open()`` would give, without reading (or changing) the umask. A file
that is replaced keeps its mode.

Its name is ``.NAME.PID-RANDOM`` + suffix. A process killed outright (kill -9)
cannot remove its temporary file; the next write to the same target removes
every temporary of ours beside it whose process is gone (the PID tells; a
live process's temporaries are never touched).
"""

from __future__ import annotations

import os
import re
import secrets
from collections.abc import Iterator, Mapping, Sequence
from contextlib import ExitStack, contextmanager
from pathlib import Path


@contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str = ".tmp", *,
                clean: bool = True) -> Iterator[Path]:
    """Yield a new empty temporary file beside ``path``; rename it to ``path`` on success.

    The temporary name is ``.NAME.PID-RANDOM`` + ``suffix`` (a writer that picks
    its format by the file's ending wants ``suffix=".gif"``, say). On any error
    inside the block the temporary file is removed and ``path`` is left as it was.
    ``clean`` first removes stale temporaries of ``path``
    (:func:`remove_stale_temporaries`: it lists the folder, so a writer of
    many files into one folder, such as a sweep, cleans up once itself).
    """
    with _temporary(Path(path), suffix, clean) as tmp:
        yield tmp
        _replace(tmp, Path(path))


@contextmanager
def atomic_files(paths: Sequence[str | os.PathLike[str]],
                 suffixes: Sequence[str] | None = None) -> Iterator[list[Path]]:
    """Yield one temporary file per target; rename them all when the block succeeds.

    ``suffixes`` (default: each target's own ending) are the temporary files'
    endings, for writers that choose the format by it. On any error inside the
    block every temporary file is removed and no target is touched.
    """
    targets = [Path(p) for p in paths]
    if len(set(targets)) != len(targets):
        raise ValueError("atomic_files: the same file given twice")
    ends = [t.suffix or ".tmp" for t in targets] if suffixes is None else list(suffixes)
    if len(ends) != len(targets):
        raise ValueError("atomic_files: one suffix per file")
    with ExitStack() as stack:
        tmps = [stack.enter_context(_temporary(t, e, True))
                for t, e in zip(targets, ends, strict=True)]
        yield tmps
        for tmp, target in zip(tmps, targets, strict=True):
            _replace(tmp, target)


def atomic_write(path: str | os.PathLike[str], data: str | bytes, *,
                 clean: bool = True) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` through :func:`atomic_path`."""
    payload = data.encode("utf-8") if isinstance(data, str) else data
    if not isinstance(payload, bytes):
        raise TypeError(f"atomic_write takes str or bytes, not {type(data).__name__}")
    p = Path(path)
    with atomic_path(p, clean=clean) as tmp, open(tmp, "wb") as f:
        f.write(payload)
    return p


@contextmanager
def _temporary(target: Path, suffix: str, clean: bool) -> Iterator[Path]:
    """A new temporary file beside ``target``, removed if still there when the block ends."""
    target.parent.mkdir(parents=True, exist_ok=True)
    if clean:
        remove_stale_temporaries(target, suffix)
    tmp = _new_file(target, suffix)
    try:
        yield tmp
    finally:
        tmp.unlink(missing_ok=True)  # renamed already on success: nothing to remove


def _replace(tmp: Path, target: Path) -> None:
    if target.exists():
        os.chmod(tmp, target.stat().st_mode & 0o777)
    os.replace(tmp, target)


def _pattern(target: Path, suffix: str) -> re.Pattern[str]:
    return re.compile(re.escape(f".{target.name}.") + r"(\d+)-[0-9a-f]{12}" + re.escape(suffix))


def remove_stale_temporaries(target: str | os.PathLike[str], suffix: str = ".tmp") -> list[Path]:
    """Remove the temporaries of ``target`` left by processes that no longer run.

    Returns the files removed. Only names of our own pattern are looked at,
    and a temporary of a process that still runs (or may: its PID is taken)
    is kept.
    """
    t = Path(target)
    pattern = _pattern(t, suffix)
    removed: list[Path] = []
    try:
        entries = list(os.scandir(t.parent))
    except OSError:
        return removed
    for entry in entries:
        m = pattern.fullmatch(entry.name)
        if m and not _running(int(m.group(1))):
            try:
                os.unlink(entry.path)
            except OSError:
                continue
            removed.append(Path(entry.path))
    return removed


def _running(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # another user's process, or not ours to judge: keep its file
    return True


def _new_file(target: Path, suffix: str) -> Path:
    """Create (exclusively) an empty file with a fresh random name beside ``target``."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = target.parent / f".{target.name}.{os.getpid()}-{secrets.token_hex(6)}{suffix}"
        try:
            os.close(os.open(tmp, flags, 0o666))
        except FileExistsError:
            continue
        return tmp
    raise FileExistsError(f"no free temporary name beside {target}")


def write_files(contents: Mapping[str, str | bytes]) -> list[Path]:
    """Write every file of ``contents`` (path -> text or bytes) as one unit.

    Nothing is renamed into place until every file is written: a command
    interrupted (or refused by a full disk or a file-size limit) leaves all its
    old files, or none of its new ones, never a CSV without its figures.
    """
    targets = [Path(p) for p in contents]
    with atomic_files(targets) as tmps:
        for tmp, data in zip(tmps, contents.values(), strict=True):
            tmp.write_bytes(data.encode("utf-8") if isinstance(data, str) else data)
    return targets
