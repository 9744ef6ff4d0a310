"""Parsing ``STATION:QUANTITY`` specifications (command line and model files)."""

from __future__ import annotations

from flexdyn.errors import InputError

__all__ = ["parse_station_quantity", "QUANTITIES", "INPUT_KINDS"]

QUANTITIES = ("w", "psi", "M", "V")
INPUT_KINDS = ("V", "M")
_ALIASES = {"w": "w", "psi": "psi", "m": "M", "v": "V", "slope": "psi", "moment": "M",
            "shear": "V", "force": "V", "deflection": "w"}


def parse_station_quantity(text, chain, *, allowed, what):
    """Parse ``"3:w"``, ``"right:V"``, ``"left:M"`` into ``(station, quantity)``.

    Raises
    ------
    InputError
        One line naming ``what`` (e.g. ``--input``) and what was expected.
    """
    if not isinstance(text, str) or text.count(":") != 1:
        raise InputError(f"expected STATION:{'|'.join(allowed)} (e.g. right:{allowed[0]}), "
                         f"got {text!r}", item=what)
    st, qty = (p.strip() for p in text.split(":"))
    q = qty if qty in allowed else _ALIASES.get(qty.lower())
    if q not in allowed:
        raise InputError(f"quantity {qty!r} is not one of {', '.join(allowed)}", item=what)
    station = chain.station_index(st, what=what)
    return station, q
