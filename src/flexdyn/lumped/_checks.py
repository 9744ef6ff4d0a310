"""Small validation helpers shared by :mod:`flexdyn.lumped` and :mod:`flexdyn.control`.

Every helper raises :class:`flexdyn.errors.InputError` (or :class:`ModelError`) with a
one-line message naming the item and field, as the command line expects.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexdyn.errors import InputError, ModelError

__all__ = ["as_matrix", "as_vector", "pydantic_error", "as_poles"]


def as_matrix(value: Any, *, field: str, item: str | None = None, rows: int | None = None,
              cols: int | None = None, square: bool = False, source: str | None = None,
              error: type[InputError] = ModelError, complex_ok: bool = False) -> np.ndarray:
    """Return ``value`` as a finite 2-D float array, checking its shape.

    Parameters
    ----------
    value : array_like
        The matrix (nested lists or an array). A 1-D value is rejected (say what you mean).
    field : str
        Name used in error messages (e.g. ``"K"``).
    rows, cols : int, optional
        Required number of rows / columns.
    square : bool
        Require a square matrix.
    """
    try:
        arr = np.array(value, dtype=complex if complex_ok else float)
    except (TypeError, ValueError):
        raise error("expected a matrix of numbers (a list of equal-length rows)",
                    source=source, item=item, field=field) from None
    if arr.ndim == 0 or arr.ndim == 1:
        if arr.ndim == 1 and arr.size == 1:
            arr = arr.reshape(1, 1)
        elif arr.ndim == 0:
            arr = arr.reshape(1, 1)
        else:
            raise error(f"expected a matrix (list of rows), got a vector of length {arr.size}",
                        source=source, item=item, field=field)
    if arr.ndim != 2:
        raise error(f"expected a matrix, got an array with {arr.ndim} dimensions",
                    source=source, item=item, field=field)
    if not np.all(np.isfinite(arr)):
        raise error("contains NaN or infinity", source=source, item=item, field=field)
    r, c = arr.shape
    if square and r != c:
        raise error(f"must be square, got {r}x{c}", source=source, item=item, field=field)
    if rows is not None and r != rows:
        raise error(f"must have {rows} rows, got {r}", source=source, item=item, field=field)
    if cols is not None and c != cols:
        raise error(f"must have {cols} columns, got {c}", source=source, item=item, field=field)
    return arr


def as_vector(value: Any, *, field: str, size: int | None = None, item: str | None = None,
              source: str | None = None, error: type[InputError] = InputError) -> np.ndarray:
    """Return ``value`` as a finite 1-D float array (a column or row matrix is flattened)."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise error("expected a list of numbers", source=source, item=item, field=field) from None
    if arr.ndim == 2 and 1 in arr.shape:
        arr = arr.ravel()
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise error(f"expected a vector, got shape {arr.shape}", source=source, item=item,
                    field=field)
    if not np.all(np.isfinite(arr)):
        raise error("contains NaN or infinity", source=source, item=item, field=field)
    if size is not None and arr.size != size:
        raise error(f"must have {size} entries, got {arr.size}", source=source, item=item,
                    field=field)
    return arr


def as_poles(poles: Any, *, size: int | None = None, field: str = "poles") -> np.ndarray:
    """Return desired poles as a complex array; complex poles must come in conjugate pairs."""
    try:
        p = np.atleast_1d(np.array(poles, dtype=complex)).ravel()
    except (TypeError, ValueError):
        raise InputError("expected a list of (complex) numbers", field=field) from None
    if not np.all(np.isfinite(p)):
        raise InputError("contains NaN or infinity", field=field)
    if size is not None and p.size != size:
        raise InputError(f"need exactly {size} poles (the state dimension), got {p.size}",
                         field=field)
    scale = max(1.0, float(np.max(np.abs(p)))) if p.size else 1.0
    tol = 1e-9 * scale
    rest = list(p[np.abs(p.imag) > tol])
    while rest:
        z = rest.pop(0)
        match = [i for i, w in enumerate(rest) if abs(w - np.conj(z)) <= tol]
        if not match:
            raise InputError(f"complex pole {z:.6g} has no complex-conjugate partner: a real "
                             "system needs poles in conjugate pairs", field=field)
        rest.pop(match[0])
    p = np.where(np.abs(p.imag) <= tol, p.real + 0j, p)
    return p


def pydantic_error(exc: Exception, *, source: str | None = None) -> InputError:
    """Convert a pydantic ``ValidationError`` into ONE one-line :class:`InputError`.

    The first error is reported: its location becomes the item and field
    (``chain: field 'masses[2]'``), its message the text.
    """
    errors = getattr(exc, "errors", None)
    if errors is None:  # pragma: no cover - not a pydantic error
        return InputError(str(exc), source=source)
    errs = errors()
    # an unknown key (typo) usually explains a "missing" one: report it first
    errs = sorted(errs, key=lambda e: e.get("type") != "extra_forbidden")
    first = errs[0]
    loc = [str(p) for p in first.get("loc", ())]
    msg = first.get("msg", "invalid value")
    kind = first.get("type", "")
    if kind == "extra_forbidden":
        msg = "unknown field (typo?)"
    elif kind == "missing":
        msg = "required field is missing"
    field = None
    item = None
    if loc:
        # fold list indices into the preceding name: ['chain', 'masses', '2'] -> chain, masses[2]
        parts: list[str] = []
        for p in loc:
            if p.isdigit() and parts:
                parts[-1] = f"{parts[-1]}[{p}]"
            else:
                parts.append(p)
        field = parts[-1]
        item = ".".join(parts[:-1]) or None
    more = len(errs) - 1
    if more:
        msg += f" (and {more} more problem{'s' if more > 1 else ''})"
    return InputError(msg, source=source, item=item, field=field)
