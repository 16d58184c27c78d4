"""
io/files.py
-----------

The one check every reader makes of a file named by a user: it exists and is
a regular file (not a folder, a FIFO, a device such as ``/dev/zero``, a
broken symbolic link or a link loop), each with its own message.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from ..errors import MapFileNotFoundError, MapFormatError

__all__ = ["check_input_file"]


def check_input_file(path: str | os.PathLike, what: str = "map file") -> Path:
    """
    ``path`` as a Path if it names a readable regular file.

    Raises
    ------
    MapFileNotFoundError
      Nothing there (or a broken symbolic link).
    MapFormatError
      A folder, a FIFO, a device, a socket, or a symbolic link loop.
    """
    p = Path(path)
    try:
        st = p.stat()
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise MapFormatError(f"{what} {str(p)!r} is a symbolic link loop") from None
        if p.is_symlink():
            raise MapFileNotFoundError(f"{what} {str(p)!r} is a broken symbolic link") from None
        if exc.errno in (errno.ENOENT, errno.ENOTDIR):
            raise MapFileNotFoundError(f"{what} {str(p)!r} does not exist") from None
        raise MapFormatError(f"{what} {str(p)!r}: cannot read it ({exc.strerror or exc})") from None
    if stat.S_ISDIR(st.st_mode):
        raise MapFormatError(f"{what} {str(p)!r} is a folder, not a file")
    if not stat.S_ISREG(st.st_mode):
        kind = ("a FIFO" if stat.S_ISFIFO(st.st_mode) else "a device" if stat.S_ISCHR(st.st_mode) or
                stat.S_ISBLK(st.st_mode) else "a socket" if stat.S_ISSOCK(st.st_mode) else "not a regular file")
        raise MapFormatError(f"{what} {str(p)!r} is {kind}, not a regular file")
    return p
