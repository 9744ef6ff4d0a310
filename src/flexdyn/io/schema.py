"""The one pydantic base and the number types of every flexdyn file schema (model files,
M-C-K files, slew problems, feed-forward configurations).

* :class:`StrictModel`: unknown fields are errors (typos are caught), values are not
  coerced (a quoted ``"1.0"`` or ``true`` is not a number), and a validated spec is
  immutable.
* Numbers reject NaN and infinity; integers are accepted where a float is expected.
  ``Real`` (any finite number), ``Pos`` (> 0), ``NonNeg`` (>= 0), ``Unit`` (0 < x < 1),
  ``PosInt``; ``Matrix`` is a list of rows of ``Real``.

YAML 1.2 numbers (``1e-5``, ``70e9``) arrive as floats from :mod:`flexdyn.io.yamlio`.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["StrictModel", "Real", "Pos", "NonNeg", "Unit", "PosInt", "Matrix"]


class StrictModel(BaseModel):
    """Base of every file schema: no unknown fields, no coercion, immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


Real = Annotated[float, Field(allow_inf_nan=False, strict=True)]
Pos = Annotated[float, Field(gt=0, allow_inf_nan=False, strict=True)]
NonNeg = Annotated[float, Field(ge=0, allow_inf_nan=False, strict=True)]
Unit = Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False, strict=True)]
PosInt = Annotated[int, Field(gt=0, strict=True)]
Matrix = list[list[Real]]
