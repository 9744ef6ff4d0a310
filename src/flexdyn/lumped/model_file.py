"""M–C–K model files (YAML) validated with pydantic.

Two forms, both SI::

    name: building            # optional
    M: [[1, 0], [0, 1]]
    C: [[0.02, -0.01], [-0.01, 0.01]]   # optional (zero)
    K: [[2, -1], [-1, 1]]
    B: [[1], [0]]             # optional (identity)
    dofs: [floor1, floor2]    # optional

or a series chain::

    chain: {masses: [1, 1], springs: [2, 1], dampers: [0.1, 0.1], ends: fixed-free}

Typos (unknown keys), missing fields, non-numbers, non-square matrices and NaN/inf are
reported as ONE line naming the file, the item and the field.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal, Optional

from pydantic import ValidationError, field_validator, model_validator

from flexdyn.errors import InputError
from flexdyn.io.schema import Matrix, Real, StrictModel
from flexdyn.io.yamlio import load_yaml
from flexdyn.lumped._checks import pydantic_error
from flexdyn.lumped.mck import MCKSystem

__all__ = ["load_mck", "mck_from_dict"]


def _finite_matrix(v):
    if v is None:
        return v
    for row in v:
        for x in row:
            if not math.isfinite(x):
                raise ValueError("contains NaN or infinity")
    return v


class _Chain(StrictModel):
    masses: list[Real]
    springs: list[Real]
    dampers: Optional[list[Real]] = None
    ends: Literal["fixed-free", "fixed-fixed", "free-free", "free-fixed"] = "fixed-free"

    @field_validator("masses", "springs", "dampers")
    @classmethod
    def _finite(cls, v):
        if v is not None and not all(math.isfinite(x) for x in v):
            raise ValueError("contains NaN or infinity")
        return v


class _ModelFile(StrictModel):
    name: Optional[str] = None
    M: Optional[Matrix] = None
    C: Optional[Matrix] = None
    K: Optional[Matrix] = None
    B: Optional[Matrix] = None
    dofs: Optional[list[str]] = None
    chain: Optional[_Chain] = None

    _fin = field_validator("M", "C", "K", "B")(classmethod(lambda cls, v: _finite_matrix(v)))

    @model_validator(mode="after")
    def _one_form(self):
        if self.chain is not None:
            for key in ("M", "C", "K"):
                if getattr(self, key) is not None:
                    raise ValueError(f"give either 'chain' or matrices, not both ('{key}' "
                                     "with 'chain')")
        else:
            missing = [k for k in ("M", "K") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"missing field '{missing[0]}' (give M and K, or a 'chain')")
        return self


def mck_from_dict(data, *, source: str = "<dict>") -> MCKSystem:
    """Validate a parsed model document and build the :class:`MCKSystem`."""
    if not isinstance(data, dict):
        raise InputError("expected a mapping with keys M, K (C, B) or chain", source=source)
    try:
        doc = _ModelFile.model_validate(data)
    except ValidationError as exc:
        raise pydantic_error(exc, source=source) from None
    name = doc.name or Path(source).stem
    if doc.chain is not None:
        ch = doc.chain
        return MCKSystem.from_chain(masses=ch.masses, springs=ch.springs, dampers=ch.dampers,
                                    ends=ch.ends, B=doc.B, name=name, source=source)
    for key in ("M", "C", "K", "B"):
        rows = getattr(doc, key)
        if rows is not None and len({len(r) for r in rows}) > 1:
            raise InputError("rows have different lengths", source=source, field=key)
    return MCKSystem(M=doc.M, K=doc.K, C=doc.C, B=doc.B, name=name,
                     dofs=tuple(doc.dofs or ()), source=source)


def load_mck(path: str | Path) -> MCKSystem:
    """Read an M–C–K model file (see module docstring)."""
    return mck_from_dict(load_yaml(path), source=str(path))
