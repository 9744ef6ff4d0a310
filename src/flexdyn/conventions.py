"""State conventions and units of the three state kinds, as reports and tables print them.

The sign conventions themselves are defined (and tested) in :mod:`flexdyn.tmm` and
:mod:`flexdyn.tmm.kinds`; this module only describes them for the user.
"""

from __future__ import annotations

__all__ = ["STATE_UNITS", "conventions_text"]

#: SI unit of every public state variable (displacements, rotations and forces)
STATE_UNITS = {
    "u": "m", "v": "m", "w": "m", "psi": "rad", "tx": "rad", "ty": "rad", "tz": "rad",
    "N": "N", "V": "N", "Vy": "N", "Vz": "N", "M": "N m", "T": "N m", "My": "N m",
    "Mz": "N m",
}

_TEXT = {
    "planar_bending": (
        "State [w, psi, M, V]: deflection w (m, +z), slope psi = dw/dx (rad), bending moment "
        "M = EI psi' (N m), shear V (N). A force input is +z, a couple input is in the sense "
        "of psi."),
    "planar_frame": (
        "State [u, w, psi, N, V, M] in each member's local axes (x along the member, z "
        "transverse, in the plane of the frame): axial displacement u (m), transverse "
        "displacement w (m), slope psi = dw/dx (rad), axial force N = EA u' (N), shear V (N), "
        "bending moment M (N m). An `angle` element turns the local axes about y. A load "
        "input acts in the positive sense of the displacement it is work-conjugate to "
        "(N with u, V with w, M with psi)."),
    "spatial": (
        "State [u, v, w, tx, ty, tz, N, Vy, Vz, T, My, Mz] in each member's local axes (x "
        "along the member; right-handed): translations u, v, w (m), small rotations tx, ty, "
        "tz about x, y, z (rad; the x-z bending slope is psi = dw/dx = -ty and the x-y one "
        "dv/dx = tz), axial force N (N), shears Vy, Vz (N), torque T (N m), bending moments "
        "My, Mz (N m). `angle` elements turn the local axes about x, y or z. Forces are "
        "work-conjugate to the displacements in the same order (N with u, ..., Mz with tz)."),
}


def conventions_text(kind: str) -> str:
    """The conventions paragraph of a report for a state kind, stations included.

    Examples
    --------
    >>> conventions_text("planar_frame")[:30]
    'State [u, w, psi, N, V, M] in '
    """
    return _TEXT[kind] + " Stations: 0 = left end, k = after element k."
