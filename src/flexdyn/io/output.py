"""Writing results without leaving half-written output behind.

:class:`OutputDir` collects files in a temporary sibling directory and moves them
into place only when the whole job succeeded; on any error the temporary
directory is removed and the target is untouched.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

from flexdyn.errors import InputError

__all__ = ["OutputDir", "atomic_write_text", "to_jsonable"]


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


class OutputDir:
    """Context manager: a staging directory committed into ``target`` on success.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> with OutputDir(root / "out") as out:
    ...     _ = (out.path / "a.txt").write_text("hello")
    >>> (root / "out" / "a.txt").read_text()
    'hello'
    """

    def __init__(self, target: str | Path):
        self.target = Path(target)
        if self.target.exists() and not self.target.is_dir():
            raise InputError("exists and is not a directory", source=str(self.target),
                             item="--out")
        self.path: Path | None = None

    def __enter__(self) -> "OutputDir":
        parent = self.target.resolve().parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            self.path = Path(tempfile.mkdtemp(dir=parent, prefix=f".{self.target.name}.staging-"))
        except OSError as exc:
            raise InputError(f"cannot create output directory: {exc.strerror}",
                             source=str(self.target), item="--out") from None
        return self

    def write_text(self, name: str, text: str) -> Path:
        """Write a text file into the staging directory; returns its final path."""
        assert self.path is not None
        (self.path / name).parent.mkdir(parents=True, exist_ok=True)
        (self.path / name).write_text(text, encoding="utf-8")
        return self.target / name

    def write_json(self, name: str, data: Any) -> Path:
        """Write JSON (numpy values converted) into the staging directory."""
        return self.write_text(name, json.dumps(to_jsonable(data), indent=2) + "\n")

    def __exit__(self, exc_type, exc, tb) -> bool:
        assert self.path is not None
        try:
            if exc_type is None:
                self.target.mkdir(parents=True, exist_ok=True)
                for item in sorted(self.path.rglob("*")):
                    rel = item.relative_to(self.path)
                    dest = self.target / rel
                    if item.is_dir():
                        dest.mkdir(parents=True, exist_ok=True)
                    else:
                        dest.parent.mkdir(parents=True, exist_ok=True)
                        os.replace(item, dest)
        finally:
            shutil.rmtree(self.path, ignore_errors=True)
        return False
