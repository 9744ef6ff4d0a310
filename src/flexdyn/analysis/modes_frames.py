"""Mode shapes of planar frames and spatial chains (see :mod:`flexdyn.analysis.modes`).

Same method as for planar bending: members are cut into pieces of wave phase at most
one, the forced response to random loads just above the certified eigenvalue is one
consistent solve, and the states inside each piece follow by its exact transfer matrix
from the piece's left end. Each shape carries the local state at every point, the
arm's geometry and the displacement in global coordinates (for drawing the deformed
arm), and is verified by its Rayleigh quotient (Boole quadrature, all stiffness and
inertia terms of the kind: bending in both planes, shear, extension, torsion).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from flexdyn.model.elements import (Angle, GroundSpring, Hinge, Member, Pin, PointMass,
                                    RigidBody, Support)
from flexdyn.model.frames import rotation_matrix
from flexdyn.tmm.chainsweep import solve
from flexdyn.tmm.laplace import Laplace

__all__ = ["solve_modes_general", "geometry"]

_SHIFT = 1e-11
_QUAD_PHASE = 0.05


def _phase(el, omega):
    lam = el.length * (el.mass_per_length * omega**2 / min(el.EI, el.EI_z or el.EI)) ** 0.25
    for stiff, rho in ((getattr(el, "EA", None), el.mass_per_length),
                       (getattr(el, "GJ", None), getattr(el, "polar_inertia_per_length", None)),
                       (getattr(el, "kGA", None), el.mass_per_length)):
        if stiff and rho and math.isfinite(stiff):
            lam = max(lam, el.length * omega * math.sqrt(rho / stiff))
    return lam


def geometry(chain):
    """Per element: start position (3,), local frame ``Rg`` (3, 3; columns = local axes)."""
    p = np.zeros(3)
    Rg = np.eye(3)
    out = []
    for el in chain.elements:
        out.append((p.copy(), Rg.copy()))
        if isinstance(el, Angle):
            Rg = Rg @ rotation_matrix(el.axis, math.radians(el.angle_deg)).T
        p = p + Rg[:, 0] * el.length
    out.append((p.copy(), Rg.copy()))
    return out


def _global_translation(kind, z, Rg):
    if kind.name == "planar_frame":
        return Rg[:, 0] * z[0] + Rg[:, 2] * z[1]
    return Rg @ z[0:3]


def solve_modes_general(chain, omega, mult, points, normalize, rng, ModeShape):
    K = chain.kind
    d = K.d
    plan = []
    elements = []
    for k, el in enumerate(chain.elements, start=1):
        if isinstance(el, Member):
            p = max(int(math.ceil(_phase(el, omega))), el.pieces_for(omega * 1.05), 1)
            piece = el.refine(p)[0]
            plan.append((k, p, piece))
            elements.extend([piece] * p)
        else:
            plan.append((k, 1, el))
            elements.append(el)
    fine = chain.with_elements(elements)
    n_st = fine.n_stations
    loads = {j: rng.standard_normal((1, d, mult)) for j in range(1, n_st - 1)} or \
        {0: rng.standard_normal((1, d, mult))}
    lap_s = Laplace.from_omega(np.array([omega * (1.0 + _SHIFT)]))
    with np.errstate(all="ignore"):
        us, fs = solve(fine, lap_s, loads=loads, nrhs=mult)
    lap = Laplace.from_omega(np.array([omega]))
    geo = geometry(chain)
    samples = []          # (orig element, s along it, z (2d, mult))
    quad = {}             # member k -> (grid, states)
    after = {0: np.concatenate([us[0][0], fs[0][0]])}
    j = 0
    for (k, p, piece), orig in zip(plan, chain.elements):
        if isinstance(orig, Member):
            L = orig.length
            nq = max(points - 1, int(math.ceil(_phase(orig, omega) / _QUAD_PHASE)))
            nq = (points - 1) * int(math.ceil(nq / (points - 1)))
            nq = nq if nq % 4 == 0 else nq * (4 // math.gcd(nq, 4))
            grid = np.linspace(0.0, L, nq + 1)
            states = [None] * (nq + 1)
            h = piece.length
            for i in range(p):
                f = fs[j][0] - (loads[j][0] if j in loads and j > 0 else 0.0)
                z0 = np.concatenate([us[j][0], f])
                for q, x in enumerate(grid):
                    if states[q] is None and i * h - 1e-12 * L <= x <= (i + 1) * h + 1e-12 * L:
                        t = x - i * h
                        states[q] = z0 if t <= 0 else \
                            replace(piece, length=t).transfer(lap, K)[0] @ z0
                j += 1
            quad[k] = (grid, states)
            step = nq // (points - 1)
            samples += [(k, grid[q], states[q]) for q in range(step, nq + 1, step)]
            after[k] = states[-1]
        else:
            j += 1
            after[k] = np.concatenate([us[j][0], fs[j][0]])
            samples.append((k, 0.0, after[k]))
    C = np.eye(mult)
    if mult > 1:
        eye = np.eye(mult)
        G = np.empty((mult, mult))
        for a in range(mult):
            for b in range(mult):
                G[a, b] = 0.25 * (_energies(chain, quad, after, eye[a] + eye[b])[1]
                                  - _energies(chain, quad, after, eye[a] - eye[b])[1])
        vals, vecs = np.linalg.eigh(G)
        C = vecs / np.sqrt(np.clip(vals, 1e-300, None))
    shapes = []
    s0 = chain.station_positions()
    for m in range(mult):
        vec = C[:, m]
        U, T = _energies(chain, quad, after, vec)
        Z = np.stack([after[0] @ vec] + [z @ vec for _, _, z in samples])
        ks = [0] + [k for k, _, _ in samples]
        xs = [0.0] + [s0[k - 1] + x for k, x, _ in samples]
        pos, disp = [], []
        for kk, x, z in [(0, 0.0, after[0])] + samples:
            if kk and isinstance(chain.elements[kk - 1], Member):
                p0, Rg = geo[kk - 1]            # inside member kk: its own frame
                pos.append(p0 + Rg[:, 0] * x)
            else:
                p0, Rg = geo[kk]                # the station after element kk
                pos.append(p0)
            disp.append(_global_translation(K, z @ vec, Rg))
        pos, disp = np.array(pos), np.array(disp)
        amp = np.max(np.linalg.norm(disp, axis=1))
        i_max = int(np.argmax(np.linalg.norm(disp, axis=1)))
        sign = np.sign(disp[i_max][np.argmax(np.abs(disp[i_max]))]) or 1.0
        factor = sign / (math.sqrt(2 * T) if normalize == "mass" else (amp or 1.0))
        Z, disp = Z * factor, disp * factor
        rayleigh = math.sqrt(U / T) if T > 0 and U >= 0 else float("nan")
        names = K.state_names
        w = Z[:, names.index("w")]
        psi = Z[:, names.index("psi")] if "psi" in names else -Z[:, names.index("ty")]
        M = Z[:, names.index("M")] if "M" in names else -Z[:, names.index("My")]
        V = Z[:, names.index("V")] if "V" in names else Z[:, names.index("Vz")]
        shapes.append(ModeShape(number=0, omega=omega, x=np.array(xs), element=np.array(ks),
                                w=w, psi=psi, M=M, V=V, rayleigh_omega=rayleigh,
                                normalization=normalize, state=Z, state_names=names,
                                position=pos, displacement=disp))
    return shapes


def _energies(chain, quad, after, vec):
    K = chain.kind
    d = K.d
    U = T = 0.0
    for k, el in enumerate(chain.elements, start=1):
        za, zb = after[k - 1] @ vec, after[k] @ vec
        if isinstance(el, Member):
            grid, states = quad[k]
            Z = np.array([z @ vec for z in states])
            h = grid[1] - grid[0]
            wts = np.zeros(len(grid))
            for g in range(0, len(grid) - 1, 4):
                wts[g:g + 5] += np.array([7.0, 32.0, 12.0, 32.0, 7.0]) * (2.0 * h / 45.0)
            u, f = Z[:, :d], Z[:, d:]
            kga = getattr(el, "kGA", math.inf)
            shear = (1 / kga) if math.isfinite(kga) else 0.0
            rI = getattr(el, "rotary_inertia_per_length", 0.0) or 0.0
            cax = 0.0 if el.axially_rigid else 1.0 / el.EA
            ctor = 0.0 if (K.name == "spatial" and el.torsionally_rigid) else \
                (1.0 / el.GJ if K.name == "spatial" else 0.0)
            if K.name == "planar_frame":
                fU = f[:, 0] ** 2 * cax + f[:, 1] ** 2 * shear + f[:, 2] ** 2 / el.EI
                fT = el.mass_per_length * (u[:, 0] ** 2 + u[:, 1] ** 2) + rI * u[:, 2] ** 2
            else:
                rz = getattr(el, "rotary_inertia_per_length_z", None)
                rz = rI if rz is None else rz
                fU = (f[:, 0] ** 2 * cax + (f[:, 1] ** 2 + f[:, 2] ** 2) * shear
                      + f[:, 3] ** 2 * ctor + f[:, 4] ** 2 / el.EI
                      + f[:, 5] ** 2 / (el.EI_z or el.EI))
                fT = (el.mass_per_length * np.sum(u[:, 0:3] ** 2, axis=1)
                      + el.polar_inertia_per_length * u[:, 3] ** 2 + rI * u[:, 4] ** 2
                      + rz * u[:, 5] ** 2)
            U += 0.5 * float(np.sum(wts * fU))
            T += 0.5 * float(np.sum(wts * fT))
        elif isinstance(el, PointMass):
            t, r = zb[list(K.translations)], zb[list(K.rotations)]
            T += 0.5 * (el.mass * t @ t + el.inertia * r @ r)
        elif isinstance(el, RigidBody):
            ucg = K.rigid_link(el.cg) @ za[:d]
            t, r = ucg[list(K.translations)], za[list(K.rotations)]
            T += 0.5 * (el.mass * t @ t + el.inertia_cg * r @ r)
        elif isinstance(el, GroundSpring):
            P = el.kind_point(Laplace.from_omega(np.array([0.0])), K)[0]
            U += 0.5 * float(zb[:d] @ P @ zb[:d])
        elif isinstance(el, Hinge):
            i = K.rotation_dof(el.axis)
            U += 0.5 * el.k_rot * (zb[i] - za[i]) ** 2
        elif isinstance(el, (Pin, Support, Angle)):
            pass
    return U, T
