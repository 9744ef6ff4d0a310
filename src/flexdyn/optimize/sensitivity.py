"""Eigenvalue sensitivities: implicit differentiation of the entire characteristic function,
and the energy (Rayleigh) form for undamped modes.

Contour form. The eigenvalues are the zeros of the entire function ``F(p, s)`` of
:func:`flexdyn.analysis.eigenvalues.characteristic_function`. For a simple root,
implicit differentiation of ``F(p, lambda(p)) = 0`` gives

    d lambda / dp = - (dF/dp) / (dF/ds)   at s = lambda.

Both partial derivatives come from one contour integral on a circle ``C`` around the
root (argument principle, Delves & Lyness 1967): the sum of the roots inside ``C`` is
``(1/2 pi i) oint s F'/F ds``; differentiating under the integral and integrating by
parts,

    d/dp sum_{roots in C} lambda_j = - (1 / 2 pi i) oint_C (dF/dp) / F ds
                                   = - (rho / N) sum_k e^{i theta_k} d/dp log F(z_k),

(trapezoidal rule, spectrally accurate, ``z_k = c + rho e^{i theta_k}``). For one simple
root the residue is exactly ``-(dF/dp)/(dF/ds)``; for a cluster of ``m`` roots (a
multiple or near-multiple root) it is the derivative of their sum, which is analytic
even where the individual roots cross or collide and are not differentiable. ``d/dp
log F`` is evaluated at points away from every root, where ``log F`` is smooth and well
conditioned, by a fourth-order central difference in ``p`` at fixed ``s`` (``F`` does
not depend on how the chain is grouped; smooth ``p``-dependent scalings of ``F`` drop
out of the integral). The certificate of each derivative: the winding number of ``F``
on ``C`` equals the cluster's size, and the rule with ``N/2`` points agrees with ``N``.

Energy form. For undamped modes, ``d omega^2/dp = -(dL/dp) / (dL/d omega^2)`` with
``L = U - omega^2 T*`` of the certified mode shape held fixed
(:mod:`flexdyn.optimize.energies`). The two forms share nothing but the model; the
tests check both against central differences of the certified eigenvalues.

Clusters. Roots closer than ``cluster_tol * |lambda|`` are one cluster: their
individual derivatives are not defined at a crossing, so each member gets the
derivative of the cluster mean, and the result says so (``cluster > 1``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flexdyn.errors import NumericalError

__all__ = ["RootSensitivity", "contour_gradients", "energy_gradients", "clusters",
           "frequency_gradients"]

_N = 32
_CONV_TOL = 1e-5


@dataclass(frozen=True)
class RootSensitivity:
    """Derivative of one root with respect to every design variable.

    Attributes
    ----------
    value : complex
        The root (for a natural frequency ``omega``: ``i omega``).
    gradient : ndarray (n,) complex
        ``d lambda / d x_i``.
    cluster : int
        Number of roots in its cluster; above one the gradient is the cluster mean's.
    method : str
        ``contour`` or ``energy``.
    certificate : dict
    """

    value: complex
    gradient: np.ndarray
    cluster: int = 1
    method: str = "contour"
    certificate: dict = field(default_factory=dict)


def clusters(roots, *, tol: float = 1e-4) -> list:
    """Group roots closer than ``tol * max(|a|, |b|)`` (transitively); lists of indices."""
    r = np.asarray(roots, dtype=complex)
    parent = list(range(r.size))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i
    for i in range(r.size):
        for j in range(i + 1, r.size):
            if abs(r[i] - r[j]) <= tol * max(abs(r[i]), abs(r[j]), 1e-300):
                parent[find(i)] = find(j)
    groups = {}
    for i in range(r.size):
        groups.setdefault(find(i), []).append(i)
    return sorted(groups.values(), key=lambda g: (r[g[0]].imag, r[g[0]].real))


def _all_known(roots):
    r = np.asarray(roots, dtype=complex)
    conj = np.conj(r[np.abs(r.imag) > 1e-12 * np.maximum(np.abs(r), 1e-300)])
    allr = np.concatenate([r, conj])
    out = []
    for z in allr:
        if not any(abs(z - y) <= 1e-13 * max(abs(z), 1.0) for y in out):
            out.append(z)
    return np.array(out, dtype=complex)


def _logF(chain, region, z):
    from flexdyn.analysis.eigenvalues import characteristic_function

    with np.errstate(all="ignore"):
        ph, la = characteristic_function(chain, region)(z)
    return np.asarray(ph, dtype=complex), np.asarray(la, dtype=float)


def _circles(groups, roots, known, region_scale):
    """Centre, radius and the member count of each cluster's circle."""
    out = []
    for g in groups:
        c = np.mean(roots[g])
        spread = max(abs(roots[i] - c) for i in g)
        others = [z for z in known if min(abs(z - roots[i]) for i in g) >
                  1e-13 * max(abs(z), 1.0)]
        d = min([abs(z - c) for z in others], default=region_scale)
        rho = max(4.0 * spread, 0.25 * d)
        if rho >= 0.6 * d:
            raise NumericalError(f"the cluster of {len(g)} root(s) at {c:.6g} is not separated "
                                 "from the other roots (cannot enclose it alone)",
                                 status="sensitivity-failed")
        out.append((c, rho, len(g)))
    return out


def contour_gradients(design, x, roots, *, region, variant=None, indices=None,
                      cluster_tol: float = 1e-4, also_known=()) -> list:
    """``d lambda / dx`` of ``roots[indices]`` by the contour form (module docstring).

    Parameters
    ----------
    design : Design
    x : ndarray (n,)
    roots : array of complex
        Every known root (certified), used to separate the circles.
    also_known : array of complex
        Further roots to keep out of the circles (not differentiated), e.g. ``0`` for
        rigid-body modes.
    region : tuple
        The region whose grouping scale the characteristic function uses.
    indices : sequence of int, optional
        Which roots to differentiate (default all).

    Returns
    -------
    list of RootSensitivity, in the order of ``indices``.
    """
    roots = np.asarray(roots, dtype=complex)
    indices = list(range(roots.size)) if indices is None else list(indices)
    if not indices:
        return []
    known = _all_known(np.concatenate([roots, np.asarray(also_known, dtype=complex)]))
    groups_all = clusters(roots, tol=cluster_tol)
    groups = [g for g in groups_all if any(i in indices for i in g)]
    scale = max(abs(region[0]), abs(region[1]), abs(region[2]), abs(region[3]))
    circ = _circles(groups, roots, known, scale)
    base = design.chain(x, variant)
    n = design.n
    grads = [np.zeros(n, complex) for _ in groups]
    certs = [dict() for _ in groups]
    for attempt in range(4):
        th = 2 * np.pi * np.arange(_N) / _N
        e = np.exp(1j * th)
        Z = np.concatenate([c + rho * e for c, rho, _ in circ])
        ph0, la0 = _logF(base, region, Z)
        ok = True
        for gi, (c, rho, m) in enumerate(circ):
            sl = slice(gi * _N, (gi + 1) * _N)
            p = ph0[sl]
            wind = float(np.sum(np.angle(np.roll(p, -1) / p)) / (2 * np.pi))
            certs[gi] = {"circle_centre": [float(c.real), float(c.imag)],
                         "circle_radius": float(rho), "points": _N,
                         "winding_number": int(round(wind)), "cluster": m}
            if abs(wind - m) > 1e-6 or not np.all(np.isfinite(la0[sl])):
                ok = False
        if not ok:
            circ = [(c, 0.5 * rho, m) for c, rho, m in circ]
            continue
        steps = design.steps(x)
        half = [np.zeros(n, complex) for _ in circ]
        for i in range(n):
            h = steps[i]
            for _ in range(3):
                g = np.zeros(Z.size, complex)
                for xk, wk in design.stencil(x, i, h):
                    phk, lak = _logF(design.chain(xk, variant), region, Z)
                    g += wk * ((lak - la0) + 1j * np.angle(phk / ph0))
                moved = 0.0
                for gi, (c, rho, m) in enumerate(circ):
                    gg = e * g[gi * _N:(gi + 1) * _N]
                    grads[gi][i] = -(rho / _N) * np.sum(gg)
                    half[gi][i] = -(2 * rho / _N) * np.sum(gg[::2])
                    moved = max(moved, abs(grads[gi][i]) / m * h / rho)
                if moved < 0.02:
                    break
                h *= 0.1
        # the N/2-point rule's error, relative to the largest derivative of the cluster;
        # the trapezoidal rule converges geometrically, so the N-point error is about
        # its square
        conv_ok = True
        for gi in range(len(circ)):
            big = max(float(np.max(np.abs(grads[gi]))), 1e-300)
            err = float(np.max(np.abs(grads[gi] - half[gi]))) / big
            certs[gi]["half_rule_difference"] = err
            conv_ok = conv_ok and err <= _CONV_TOL
        if conv_ok:
            break
        circ = [(c, 0.5 * rho, m) for c, rho, m in circ]
    else:
        raise NumericalError("the contour sensitivity did not converge (roots outside the "
                             "known set near the circles?)", status="sensitivity-failed",
                             advice="enlarge the eigenvalue region so the nearby roots are known")
    out = {}
    for gi, g in enumerate(groups):
        m = len(g)
        for j in g:
            out[j] = RootSensitivity(value=complex(roots[j]), gradient=grads[gi] / m,
                                     cluster=m, method="contour", certificate=certs[gi])
    return [out[j] for j in indices]


def energy_gradients(design, x, freqs, numbers, *, variant=None) -> list:
    """``d omega_k / dx`` for undamped modes by the energy form (module docstring).

    ``freqs`` is the :class:`~flexdyn.analysis.NaturalFrequencies` of the chain at ``x``;
    ``numbers`` are 1-based mode numbers. A multiple frequency gets the mean over its
    eigenspace (``cluster = multiplicity``). Raises :class:`energies.NotCovered` when the
    energy form does not apply.
    """
    from flexdyn.analysis.modes import mode_shapes
    from flexdyn.optimize.energies import ShapeEnergy, quadrature_points

    chain = design.chain(x, variant)
    out = []
    for k in numbers:
        omega = float(freqs.omega[k - 1])
        mult = int(freqs.multiplicity[k - 1])
        first = int(np.searchsorted(freqs.omega, freqs.lower[k - 1] * (1 - 1e-15)))
        nums = list(range(first + 1, first + mult + 1)) if mult > 1 else [k]
        shapes = mode_shapes(chain, modes=nums, points=quadrature_points(chain, omega),
                             frequencies=freqs)
        energies = [ShapeEnergy(chain, s) for s in shapes]
        dL2 = [se.d_lagrangian_d_omega2() for se in energies]
        grad = np.zeros(design.n)
        steps = design.steps(x)
        for i in range(design.n):
            st = design.stencil(x, i, steps[i])
            chains = [(design.chain(xk, variant), wk) for xk, wk in st]
            vals = []
            for se, d2 in zip(energies, dL2):
                dL = sum(wk * se.lagrangian(ck, omega**2) for ck, wk in chains)
                vals.append(-dL / d2 / (2 * omega))
            grad[i] = float(np.mean(vals))
        ray = max(abs(se.rayleigh_omega() - omega) / omega for se in energies) \
            if all(abs(d2 + se.T_ref) <= 1e-9 * se.T_ref for se, d2 in zip(energies, dL2)) \
            else None
        cert = {"mode_shape": "certified frequency, consistent solve (flexdyn.analysis.modes)",
                "quadrature_points_per_member": quadrature_points(chain, omega),
                "cluster": mult}
        if ray is not None:
            cert["rayleigh_quotient_relative_error"] = ray
        out.append(RootSensitivity(value=1j * omega, gradient=1j * grad, cluster=mult,
                                   method="energy", certificate=cert))
    return out


def frequency_gradients(design, x, freqs, numbers, *, variant=None, method="auto",
                        cluster_tol: float = 1e-4) -> list:
    """``d omega_k / dx`` (real arrays) with the method used: the energy form when it
    covers the chain and the change (``auto``), else the contour form.

    Returns ``[(gradient, RootSensitivity)]``.
    """
    from flexdyn.optimize.energies import NotCovered

    if method in ("auto", "energy"):
        try:
            res = energy_gradients(design, x, freqs, numbers, variant=variant)
            return [(np.real(r.gradient / 1j), r) for r in res]
        except NotCovered:
            if method == "energy":
                raise
    top = float(freqs.omega[max(numbers) - 1])
    nmax = min(len(freqs.omega), max(numbers) + 1)
    roots = 1j * np.asarray(freqs.omega[:nmax])
    region = (-0.1 * top, 0.1 * top, 0.0, 1.5 * top)
    res = contour_gradients(design, x, roots, region=region, variant=variant,
                            indices=[k - 1 for k in numbers], cluster_tol=cluster_tol,
                            also_known=[0.0] if freqs.rigid_body_modes else ())
    return [(np.real(r.gradient / 1j), r) for r in res]
