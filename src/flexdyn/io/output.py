"""Writing results without leaving half-written output behind.

:class:`OutputDir` collects files in a temporary sibling folder and puts it in place of
the target only when the whole job succeeded; on any error (or an interruption) the
temporary folder is removed and the target is untouched. The rules for ``--out``:

* a new folder, or an existing empty one, is used;
* a folder flexdyn wrote before (it holds the marker file ``.flexdyn-output``) is
  replaced as a whole, so no file of an earlier run survives;
* any other existing folder is refused, and its files are left untouched;
* a folder another flexdyn command is writing into is refused (an exclusive lock on the
  folder, released when that command ends, even if it is killed);
* an unwritable place is reported before the work, not after it.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import tempfile
import uuid
from pathlib import Path
from typing import Any

from flexdyn.errors import InputError

__all__ = ["OutputDir", "atomic_write_text", "to_jsonable", "check_output_file", "MARKER"]

#: the file that marks a folder as flexdyn's output (replaced as a whole by the next run)
MARKER = ".flexdyn-output"


def to_jsonable(value: Any) -> Any:
    """Convert numpy scalars/arrays (recursively) into plain JSON types."""
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        np = None
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if np is not None:
        if isinstance(value, np.ndarray):
            return to_jsonable(value.tolist())
        if isinstance(value, np.generic):
            return value.item()
    if isinstance(value, float) and value != value:
        return None
    return value


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and an atomic rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def check_output_file(path: str | Path, *, item: str, suffixes=None) -> Path:
    """Check, before any work, that a single output file can be written at ``path``.

    Parameters
    ----------
    path : str or Path
        The file to be written.
    item : str
        The option that named it (``--plot``), for the message.
    suffixes : sequence of str, optional
        Accepted file suffixes (lower case, with the dot).

    Raises
    ------
    InputError
        One line: the folder is missing or unwritable, the path is a folder, or the
        suffix is not one of ``suffixes``.
    """
    path = Path(path)
    if path.is_dir() or str(path).endswith(("/", os.sep)):
        raise InputError("is a folder; give a file name", source=str(path), item=item)
    if suffixes is not None and path.suffix.lower() not in suffixes:
        raise InputError(f"unknown file type {path.suffix or '(none)'!r}; expected "
                         + ", ".join(sorted(suffixes)), source=str(path), item=item)
    parent = path.parent
    if not parent.is_dir():
        raise InputError(f"the folder {str(parent)!r} does not exist", source=str(path),
                         item=item)
    _probe(parent, source=str(path), item=item)
    return path


def _probe(folder: Path, *, source: str, item: str) -> None:
    """Create and remove a file in ``folder``: the only test that holds for every user
    (``os.access`` says yes to root, and knows nothing of read-only file systems)."""
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".flexdyn-probe-")
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise InputError(f"cannot write into {str(folder)!r}: {exc.strerror}",
                         source=source, item=item) from None


def _ours(folder: Path) -> bool:
    """An empty folder, or one flexdyn wrote (it holds the marker)."""
    try:
        return (folder / MARKER).is_file() or not any(folder.iterdir())
    except OSError:
        return False


class OutputDir:
    """Context manager: a staging folder put in place of ``target`` on success.

    The checks of the target (see the module docstring) run in the constructor, so
    ``OutputDir(path)`` alone validates an ``--out`` before a long computation.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> with OutputDir(root / "out") as out:
    ...     _ = (out.path / "a.txt").write_text("hello")
    >>> (root / "out" / "a.txt").read_text()
    'hello'
    >>> with OutputDir(root / "out") as out:      # a second run replaces the first
    ...     _ = (out.path / "b.txt").write_text("again")
    >>> sorted(p.name for p in (root / "out").iterdir())
    ['.flexdyn-output', 'b.txt']
    """

    def __init__(self, target: str | Path):
        self.target = Path(target)
        self.path: Path | None = None
        self._lock = None
        self._made = False
        self._check()

    def _fail(self, message):
        raise InputError(message, source=str(self.target), item="--out")

    def _check(self) -> None:
        t = self.target
        if t.exists() and not t.is_dir():
            self._fail("exists and is not a folder")
        if t.is_dir():
            if not _ours(t):
                self._fail(f"the folder is not empty and was not written by flexdyn (no "
                           f"{MARKER} file); choose a new or empty folder (nothing was "
                           "changed in it)")
            _probe(t, source=str(t), item="--out")
        ancestor = t.resolve().parent
        while not ancestor.exists():
            ancestor = ancestor.parent
        if not ancestor.is_dir():
            self._fail(f"{str(ancestor)!r} is not a folder")
        _probe(ancestor, source=str(t), item="--out")

    def __enter__(self) -> "OutputDir":
        target = self.target.resolve()
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            if not target.exists():
                target.mkdir()
                self._made = True
            self._acquire(target)
            self.path = Path(tempfile.mkdtemp(dir=target.parent,
                                              prefix=f".{target.name}.staging-"))
        except OSError as exc:
            self._release()
            self._fail(f"cannot create the output folder: {exc.strerror}")
        except BaseException:
            self._release()
            raise
        return self

    def _acquire(self, target: Path) -> None:
        """An exclusive lock on the target folder for the whole job."""
        import fcntl

        self._lock = os.open(target, os.O_RDONLY)
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise
            self._fail("another flexdyn command is writing into this folder; wait for it "
                       "to end or choose another folder")

    def _release(self) -> None:
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None
        if self._made:
            try:
                self.target.resolve().rmdir()   # the empty folder this run made
            except OSError:
                pass
            self._made = False

    def write_text(self, name: str, text: str) -> Path:
        """Write a text file into the staging folder; returns its final path."""
        assert self.path is not None
        (self.path / name).parent.mkdir(parents=True, exist_ok=True)
        (self.path / name).write_text(text, encoding="utf-8")
        return self.target / name

    def write_json(self, name: str, data: Any) -> Path:
        """Write JSON (numpy values converted) into the staging folder."""
        return self.write_text(name, json.dumps(to_jsonable(data), indent=2) + "\n")

    def _commit(self) -> None:
        """Put the staging folder in place of the target (two renames in one folder)."""
        target = self.target.resolve()
        (self.path / MARKER).write_text("written by flexdyn; the next flexdyn run into this "
                                        "folder replaces it as a whole\n", encoding="utf-8")
        old = target.parent / f".{target.name}.old-{uuid.uuid4().hex[:12]}"
        os.rename(target, old)
        try:
            os.rename(self.path, target)
        except OSError:
            os.rename(old, target)
            raise
        self._made = False
        shutil.rmtree(old, ignore_errors=True)

    def __exit__(self, exc_type, exc, tb) -> bool:
        assert self.path is not None
        try:
            if exc_type is None:
                try:
                    self._commit()
                except OSError as err:
                    self._fail(f"cannot put the output in place: {err.strerror}")
        finally:
            shutil.rmtree(self.path, ignore_errors=True)
            self._release()
        return False
