"""Reading the small text files a command is given (design files, command paths).

A path given where a file goes may name a FIFO (reading it blocks until a
writer comes), a device (``/dev/zero`` never ends) or a huge file:
:func:`read_small_text` checks what it is before reading a byte.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

#: The largest file read (a design is a few hundred bytes, a listed stack of
#: the most segments or a command path of thousands of rows some ten kilobytes).
MAX_FILE_BYTES = 1 << 20


def read_small_text(path: str | os.PathLike[str], what: str,
                    max_bytes: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``max_bytes``, or ``ValueError``.

    Checked before reading: a FIFO (or a device) given where a file goes would
    block or never end, a huge file would fill the memory. ``what`` names the
    file in the messages ("design file", "command path file").
    """
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise ValueError(f"{what} not found: {p}") from None
    except OSError as exc:
        raise ValueError(f"cannot read {what} {p}: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ValueError(f"{what} {p} is a directory")
    if not stat.S_ISREG(st.st_mode):
        raise ValueError(f"{what} {p} is not a regular file")
    if st.st_size > max_bytes:
        raise ValueError(f"{what} {p} has {st.st_size:,} bytes; at most {max_bytes:,} are read")
    try:
        with open(p, "rb") as f:
            data = f.read(max_bytes + 1)
    except OSError as exc:
        raise ValueError(f"cannot read {what} {p}: {exc.strerror or exc}") from None
    if len(data) > max_bytes:
        raise ValueError(f"{what} {p} has more than {max_bytes:,} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{what} {p} is not UTF-8 text") from None
