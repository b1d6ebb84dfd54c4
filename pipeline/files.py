"""Atomic file writes: readers see the old file or the new one, never half of one.

The one home for writing files in the pipeline (docs/design.md §6).  Files are created with
the process umask (like `open`), not `mkstemp`'s 0600, and a failed or interrupted write leaves
no temporary file behind.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

#: Every temporary file the pipeline writes is named ``.<name>.<random>.tmp[.<ext>]`` beside its
#: target, so a later run can find the ones a killed process left behind.
TMP_PREFIX = "."
TMP_SUFFIX = ".tmp"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _umask()  # read once at import: os.umask is process-wide, toggling it is not thread-safe


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None):
    """Yield a temporary path beside `path`; on success it replaces `path`, on failure it is deleted.

    `suffix` keeps a file type that a writer infers from the name (".png", ".exr").
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f"{TMP_PREFIX}{path.name}.",
                               suffix=TMP_SUFFIX + (suffix or ""))
    os.close(fd)
    try:
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; outputs are ordinary files
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write `data` to `path` atomically (fsync'd before the rename).  Returns the path."""
    path = Path(path)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
    return path


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write UTF-8 `text` to `path` atomically.  Returns the path."""
    return atomic_write_bytes(path, text.encode("utf-8"))


#: The file that marks a folder as written by the pipeline: only such folders are ever deleted.
OWNER_MARKER = ".written-by-pipeline"


class NotOwned(RuntimeError):
    """A command was asked to delete or replace a folder that the pipeline did not write."""


def mark_owned(folder: str | os.PathLike, what: str) -> None:
    """Mark `folder` (created if needed) as the pipeline's own output, saying what it holds."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    marker = folder / OWNER_MARKER
    if not marker.exists():
        atomic_write_text(marker, f"{what}\nwritten by the Visualizing Quaternions pipeline; "
                                  "`python -m pipeline clean` may delete this folder\n")


def is_owned(folder: str | os.PathLike) -> bool:
    """True when `folder` carries the pipeline's marker (a real folder, not a symlink)."""
    folder = Path(folder)
    return folder.is_dir() and not folder.is_symlink() and (folder / OWNER_MARKER).is_file()


def remove_owned(folder: str | os.PathLike) -> None:
    """Delete `folder` and everything in it -- only if the pipeline wrote it; else raise NotOwned."""
    import shutil

    folder = Path(folder)
    if not is_owned(folder):
        raise NotOwned(f"refusing to delete {folder}: it was not written by the pipeline "
                       f"(no {OWNER_MARKER} file in it)")
    shutil.rmtree(folder)
