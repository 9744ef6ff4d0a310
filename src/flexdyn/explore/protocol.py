"""Messages the page may send on the explorer's websocket, validated by pydantic.

Every message is a JSON object with an ``op``; unknown fields, wrong types, overlong
strings and out-of-range numbers are rejected before anything is computed. Values are
data only: paths name fields of the model (checked against the model's own list),
texts are read by the safe YAML loader, and nothing is evaluated.
"""

from __future__ import annotations

import json
from typing import Annotated, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError

from flexdyn.errors import InputError

__all__ = ["parse_message"]

Finite = Annotated[float, Field(allow_inf_nan=False)]
Text = Annotated[str, Field(max_length=64)]
Path_ = Annotated[str, Field(max_length=200, pattern=r"^[A-Za-z0-9_.\[\]]+$")]
Station = Annotated[str, Field(max_length=32)]


class _Msg(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Edit(_Msg):
    op: Literal["edit"]
    path: Path_
    value: Text


class FrfView(_Msg):
    input: Station
    output: Station
    omega: Annotated[str, Field(max_length=64)] | None = None
    log: bool = True


class ResponseView(_Msg):
    input: Station
    output: Station
    t_max: Annotated[float, Field(gt=0, le=1e4, allow_inf_nan=False)]
    step: bool = False


class View(_Msg):
    op: Literal["view"]
    count: Annotated[int, Field(ge=1, le=50)] | None = None
    modes: Annotated[int, Field(ge=1, le=12)] | None = None
    points: Annotated[int, Field(ge=2, le=201)] | None = None
    frf: FrfView | None = None
    response: ResponseView | None = None

    def apply(self, view: dict) -> dict:
        """A new view dictionary with the given settings replaced."""
        out = dict(view)
        for key in ("count", "modes", "points"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        for key in ("frf", "response"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key).model_dump()
        return out


Region = Annotated[list[Finite], Field(min_length=4, max_length=4)]


class Search(_Msg):
    op: Literal["search"]
    region: Region


class Sweep(_Msg):
    op: Literal["sweep"]
    path: Path_
    start: Finite
    stop: Finite
    n: Annotated[int, Field(ge=1, le=101)]
    region: Region


class Cancel(_Msg):
    op: Literal["cancel"]
    job: Literal["sweep", "search", "update"]


_ADAPTER = TypeAdapter(Annotated[Union[Edit, View, Search, Sweep, Cancel],
                                 Field(discriminator="op")])


def parse_message(text: str):
    """Parse and validate one websocket message; :class:`InputError` if it is not valid."""
    try:
        data = json.loads(text)
    except (ValueError, TypeError):
        raise InputError("not a JSON message", item="request") from None
    try:
        msg = _ADAPTER.validate_python(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"]) or "message"
        raise InputError(f"{where}: {err['msg']}", item="request") from None
    if isinstance(msg, (Search, Sweep)):
        r = msg.region
        if not (r[0] < r[1] and r[2] < r[3]):
            raise InputError(f"the region {r} has no area (need RE_MIN < RE_MAX and "
                             "IM_MIN < IM_MAX)", item="region")
    return msg
