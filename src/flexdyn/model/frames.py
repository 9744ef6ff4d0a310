"""Members, point elements and angles in the larger state kinds (planar frames, spatial).

A straight uniform member is block diagonal in its local axes: bending in the x-z
plane (``EI``, the planar-bending member), bending in the x-y plane (``EI_z``), axial
extension (``EA``) and torsion (``GJ``, polar inertia ``rhoIp``); see
:mod:`flexdyn.tmm.kinds` for the DOF order and signs. Its Wittrick-Williams count is
the sum of the blocks' counts (closed forms for rods, the planar ones for bending).
"""

from __future__ import annotations

import math

import numpy as np

from flexdyn.errors import ModelError
from flexdyn.tmm.eb import eb_clamped_count, eb_dynamic_stiffness
from flexdyn.tmm.rod import rod_clamped_count, rod_dynamic_stiffness
from flexdyn.tmm.small import zeros
from flexdyn.tmm.uniform import timoshenko_dynamic_stiffness

__all__ = ["member_blocks", "partial_member", "rotation_matrix"]


def _need(member, name):
    v = getattr(member, name, None)
    if v is None:
        raise ModelError(f"is required for a {member.type_name} in a planar frame or spatial "
                         "chain (or give section and material)", field=name)
    return v


def _bending(member, lap, EI, rhoI, count):
    """Bending block (n, 4, 4) over [w_a, psi_a, w_b, psi_b] with stiffness ``EI``."""
    f = (1.0 + member.kelvin_voigt * lap.s) if member.kelvin_voigt else 1.0
    mass = member.mass_per_length * lap.s2
    if member.damping_per_length:
        mass = mass + member.damping_per_length * lap.s
    if member.type_name == "beam":
        D = eb_dynamic_stiffness(EI=EI * f, mass_term=mass, length=member.length)
        J = eb_clamped_count(EI=EI, rhoA=member.mass_per_length, length=member.length,
                             omega=np.sqrt(-lap.s2)) if count else None
        return D, J
    out = timoshenko_dynamic_stiffness(EI=EI * f, kGA=member.kGA * f, mass_term=mass,
                                       rhoI_s2=rhoI * lap.s2, length=member.length, count=count)
    return out if count else (out, None)


def _rod(member, lap, stiff, rho, count):
    f = (1.0 + member.kelvin_voigt * lap.s) if member.kelvin_voigt else 1.0
    D = rod_dynamic_stiffness(EA=stiff * f, mass_term=rho * lap.s2, length=member.length)
    J = rod_clamped_count(EA=stiff, rho=rho, length=member.length,
                          omega=np.sqrt(-lap.s2)) if count else None
    return D, J


def member_blocks(member, lap, kind, count, rigid=()):
    """Dynamic stiffness (n, 2d, 2d) and clamped count of a straight member in ``kind``.

    DOFs in ``rigid`` (0: axial, 3: torsion) get no block (their stiffness is infinite;
    see :func:`partial_member`)."""
    d = kind.d
    n = lap.n
    EA = _need(member, "EA") if 0 not in rigid else 1.0
    Db, Jb = _bending(member, lap, member.EI, getattr(member, "rotary_inertia_per_length", 0.0),
                      count)
    Da, Ja = _rod(member, lap, EA, member.mass_per_length, count)
    if 0 in rigid:
        Da = np.zeros_like(Da)
        Ja = 0 if count else None
    D = zeros((n, 2 * d, 2 * d), np.result_type(Db, Da))
    J = (Jb + Ja) if count else None
    if kind.name == "planar_frame":
        ib = [1, 2, 4, 5]
        ia = [0, 3]
        D[:, np.ix_(ib, ib)[0], np.ix_(ib, ib)[1]] = Db
        D[:, np.ix_(ia, ia)[0], np.ix_(ia, ia)[1]] = Da
        return D, J
    # spatial: x-z bending on (w, psi = -ty), x-y bending on (v, tz), axial u, torsion tx
    GJ = _need(member, "GJ") if 3 not in rigid else 1.0
    rhoIp = getattr(member, "polar_inertia_per_length", None)
    if rhoIp is None:
        rhoIp = (getattr(member, "rotary_inertia_per_length", 0.0) or 0.0) + \
            (getattr(member, "rotary_inertia_per_length_z", 0.0) or 0.0)
        if rhoIp == 0:
            raise ModelError("is required for a spatial chain (or give section and material)",
                             field="polar_inertia_per_length")
    EIz = getattr(member, "EI_z", None) or member.EI
    rz = getattr(member, "rotary_inertia_per_length_z", None)
    if rz is None:
        rz = getattr(member, "rotary_inertia_per_length", 0.0)
    Dz, Jz = _bending(member, lap, EIz, rz, count)
    Dt, Jt = _rod(member, lap, GJ, rhoIp, count)
    if 3 in rigid:
        Dt = np.zeros_like(Dt)
        Jt = 0 if count else None
    S = np.array([1.0, -1.0, 1.0, -1.0])
    ixz = [2, 4, 8, 10]
    ixy = [1, 5, 7, 11]
    for idx, blk in ((ixz, Db * S[:, None] * S[None, :]), (ixy, Dz), ([0, 6], Da), ([3, 9], Dt)):
        r, c = np.ix_(idx, idx)
        D[:, r, c] = blk
    return D, (J + Jz + Jt) if count else None


def rotation_matrix(axis, angle):
    """Components in the new frame of a vector given in the old one, for the local frame
    turned by ``angle`` (rad) about the old frame's ``axis`` (x, y or z): ``R = Rot^T``."""
    c, s = math.cos(angle), math.sin(angle)
    if axis == "x":
        rot = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    elif axis == "y":
        rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    elif axis == "z":
        rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    else:
        raise ModelError(f"axis must be x, y or z (got {axis!r})", field="axis")
    return rot.T


def partial_member(member, lap, kind, rigid, *, count):
    """Elastic sub-stiffness, its count, the elastic DOFs and the rigid part's inertia.

    An axially (torsionally) rigid member carries ``u`` (``tx``) unchanged from end to
    end; its whole mass (polar inertia) moves with it: ``P = s^2 rhoA L`` on ``u``
    (``s^2 rhoIp L`` on ``tx``).
    """
    d = kind.d
    D, J = member_blocks(member, lap, kind, count, rigid=tuple(rigid))
    elastic = [i for i in range(d) if i not in rigid]
    idx = elastic + [d + i for i in elastic]
    DE = D[:, np.ix_(idx, idx)[0], np.ix_(idx, idx)[1]]
    P = np.zeros((lap.n, d, d), dtype=np.result_type(D, lap.dtype))
    for i in rigid:
        if i == 0:
            P[:, 0, 0] = member.mass_per_length * member.length * lap.s2
        else:
            rho = getattr(member, "polar_inertia_per_length", None) or 0.0
            P[:, 3, 3] = rho * member.length * lap.s2
    return DE, J, elastic, P
