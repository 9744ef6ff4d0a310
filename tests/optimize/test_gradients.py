"""Gradients against central finite differences of the certified analyses (1e-6 relative).

Reference: ``(q(x + h e_i) - q(x - h e_i)) / 2h`` with ``h = 1e-4 x_i``, each ``q`` from
a fresh certified analysis (natural frequencies by the Wittrick-Williams count, complex
eigenvalues by the argument principle, exact static and harmonic responses). Truncation
``~ h^2 = 1e-8`` relative and rounding ``~ 1e-14 / h = 1e-10``, well inside the 1e-6
tolerance. The gradients under test never re-solve the eigenproblem.
"""

import numpy as np
import pytest

from flexdyn.analysis.eigenvalues import eigenvalues
from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.optimize import Design, Variable
from flexdyn.optimize.point import Point
from flexdyn.optimize.quantities import (FRFPeak, Mass, StaticDeflection, TipInertia,
                                         chain_mass)
from flexdyn.optimize.sensitivity import contour_gradients, frequency_gradients

REL = 1e-4
TOL = 1e-6


def _fd(design, x, fn, variant=None):
    g = []
    for i in range(design.n):
        h = REL * abs(x[i])
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        g.append((fn(design.chain(xp, variant)) - fn(design.chain(xm, variant))) / (2 * h))
    return np.array(g)


def _close(g, ref):
    scale = np.max(np.abs(ref))
    np.testing.assert_allclose(g, ref, rtol=TOL, atol=TOL * scale)


def _random_undamped(rng):
    """A random clamped-free or pinned-pinned chain and variables on its numeric fields."""
    els, paths = [], []
    for k in range(int(rng.integers(2, 4))):
        if rng.random() < 0.5:
            els.append({"type": "beam", "length": float(rng.uniform(0.3, 1.0)),
                        "EI": float(rng.uniform(0.5, 2.0)),
                        "mass_per_length": float(rng.uniform(0.5, 2.0))})
            paths += [f"elements[{len(els) - 1}].EI", f"elements[{len(els) - 1}].mass_per_length"]
        else:
            els.append({"type": "timoshenko_beam", "length": float(rng.uniform(0.3, 1.0)),
                        "EI": float(rng.uniform(0.5, 2.0)), "kGA": float(rng.uniform(50, 200)),
                        "mass_per_length": float(rng.uniform(0.5, 2.0)),
                        "rotary_inertia_per_length": float(rng.uniform(0.001, 0.01))})
            paths += [f"elements[{len(els) - 1}].kGA",
                      f"elements[{len(els) - 1}].rotary_inertia_per_length"]
        extra = rng.choice(["mass", "spring", "hinge", "rigid", "none"])
        if extra == "mass":
            els.append({"type": "mass", "mass": float(rng.uniform(0.1, 0.5)),
                        "inertia": float(rng.uniform(0.001, 0.01))})
            paths += [f"elements[{len(els) - 1}].mass", f"elements[{len(els) - 1}].inertia"]
        elif extra == "spring":
            els.append({"type": "ground_spring", "k": float(rng.uniform(1, 5)),
                        "k_rot": float(rng.uniform(0.5, 2))})
            paths += [f"elements[{len(els) - 1}].k", f"elements[{len(els) - 1}].k_rot"]
        elif extra == "hinge":
            els.append({"type": "hinge", "k_rot": float(rng.uniform(2, 10))})
            paths += [f"elements[{len(els) - 1}].k_rot"]
        elif extra == "rigid":
            els.append({"type": "rigid_body", "mass": float(rng.uniform(0.1, 0.5)),
                        "inertia_cg": float(rng.uniform(0.001, 0.01)), "length": 0.1,
                        "cg": float(rng.uniform(0.0, 0.1))})
            paths += [f"elements[{len(els) - 1}].mass", f"elements[{len(els) - 1}].cg"]
    left, right = ("clamped", "free") if rng.random() < 0.6 else ("pinned", "pinned")
    model = {"name": "random", "boundary": {"left": left, "right": right}, "elements": els}
    chosen = list(rng.choice(paths, size=min(4, len(paths)), replace=False))
    return model, chosen


def _design(model, paths):
    from flexdyn.optimize.design import _walk

    vs = []
    for p in paths:
        parent, key = _walk(model, p, p)
        v = float(parent[key])
        vs.append(Variable(path=p, lower=0.5 * v if v else -1.0, upper=2.0 * v if v else 1.0,
                           start=v))
    return Design(model=model, variables=vs)


@pytest.mark.parametrize("seed", range(6))
def test_frequency_gradients_energy_and_contour_forms(seed):
    """Both forms, on random undamped chains, modes 1-3, against central differences."""
    rng = np.random.default_rng(100 + seed)
    model, paths = _random_undamped(rng)
    d = _design(model, paths)
    x = d.start
    f = natural_frequencies(d.chain(x), count=4)
    # one reference solve per perturbation for all three modes (rtol 1e-13: rounding of
    # the difference ~1e-9)
    refs = _fd(d, x, lambda ch: natural_frequencies(ch, count=3, rtol=1e-13).omega)
    for k in (1, 2, 3):
        for method in ("energy", "contour"):
            ((g, sens),) = frequency_gradients(d, x, f, [k], method=method)
            assert sens.method == method and sens.cluster == 1
            _close(g, refs[:, k - 1])


def test_length_variables_fall_back_to_the_contour_form():
    model = {"boundary": {"left": "clamped", "right": "free"},
             "elements": [{"type": "beam", "length": 0.7, "EI": 1.3, "mass_per_length": 0.9},
                          {"type": "mass", "mass": 0.2, "inertia": 0.01},
                          {"type": "beam", "length": 0.4, "EI": 0.8, "mass_per_length": 1.1}]}
    d = _design(model, ["elements[0].length", "elements[2].EI"])
    x = d.start
    f = natural_frequencies(d.chain(x), count=3)
    ((g, sens),) = frequency_gradients(d, x, f, [2])
    assert sens.method == "contour"
    _close(g, _fd(d, x, lambda ch: natural_frequencies(ch, count=3).omega[1]))


def _controlled(rng):
    kv = float(rng.uniform(1e-5, 1e-4))
    return {"name": "controlled", "boundary": {"left": "pinned", "right": "free"},
            "elements": [{"type": "joint", "to": "ground",
                          "motor_inertia": float(rng.uniform(0.01, 0.1)),
                          "controller": {"kp": float(rng.uniform(200, 600)),
                                         "kd": float(rng.uniform(5, 30))}},
                         {"type": "timoshenko_beam", "length": float(rng.uniform(0.4, 0.8)),
                          "section": {"shape": "tube", "outer_radius": float(rng.uniform(0.02, 0.05)),
                                      "wall": 0.003},
                          "material": {"E": 70e9, "G": 26e9, "density": 2700},
                          "kelvin_voigt": kv},
                         {"type": "mass", "mass": float(rng.uniform(0.5, 2.0)),
                          "inertia": 0.01}]}


def _match(roots, ref):
    return np.array([ref[np.argmin(np.abs(ref - z))] for z in roots])


@pytest.mark.parametrize("seed", range(3))
def test_eigenvalue_gradients_of_controlled_arms(seed):
    """Closed-loop eigenvalues (damped, PD joint, motor): contour form against differences."""
    rng = np.random.default_rng(7 + seed)
    model = _controlled(rng)
    paths = ["elements[0].controller.kp", "elements[0].controller.kd",
             "elements[1].section.outer_radius", "elements[2].mass", "elements[0].motor_inertia"]
    d = _design(model, paths)
    x = d.start
    region = (-600.0, 5.0, -1.0, 3000.0)
    ev = eigenvalues(d.chain(x), region=region)
    up = [i for i, z in enumerate(ev.values) if z.imag >= 0]
    assert len(up) >= 2
    sens = contour_gradients(d, x, ev.values, region=region, indices=up)
    G = np.array([s.gradient for s in sens])          # (roots, variables)
    for i in range(d.n):
        h = REL * abs(x[i])
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        zp = _match(ev.values[up], eigenvalues(d.chain(xp), region=region).values)
        zm = _match(ev.values[up], eigenvalues(d.chain(xm), region=region).values)
        ref = (zp - zm) / (2 * h)
        np.testing.assert_allclose(G[:, i], ref, rtol=TOL, atol=TOL * np.max(np.abs(ref)))
    for s in sens:
        assert s.certificate["winding_number"] == s.cluster == 1
        assert s.certificate["half_rule_difference"] < 1e-5


def test_near_multiple_roots_are_a_cluster_with_the_mean_gradient():
    """Two identical spans almost decoupled by a stiff support: a near-double frequency.
    The individual roots are not differentiated; the cluster mean is, against the
    difference of the certified pair's mean."""
    span = {"type": "beam", "length": 1.0, "EI": 1.0, "mass_per_length": 1.0}
    model = {"boundary": {"left": "clamped", "right": "clamped"},
             "elements": [dict(span), {"type": "ground_spring", "k": 1e9, "k_rot": 1e9},
                          dict(span)]}
    d = _design(model, ["elements[0].EI", "elements[2].mass_per_length"])
    x = d.start
    f = natural_frequencies(d.chain(x), count=3)
    assert abs(f.omega[1] - f.omega[0]) < 1e-4 * f.omega[0]
    res = frequency_gradients(d, x, f, [1, 2], method="contour")
    for g, sens in res:
        assert sens.cluster == 2 and sens.certificate["winding_number"] == 2
    ref = _fd(d, x, lambda ch: np.mean(natural_frequencies(ch, count=3).omega[:2]))
    _close(res[0][0], ref)
    _close(res[1][0], ref)


def test_static_frf_mass_and_inertia_gradients():
    rng = np.random.default_rng(3)
    model = _controlled(rng)
    d = _design(model, ["elements[0].controller.kp", "elements[1].section.outer_radius",
                        "elements[2].mass"])
    x = d.start
    pt = Point(d, x)
    q = StaticDeflection(load="right:V", output="right:w", force=9.81)
    _close(q.gradient(pt), _fd(d, x, lambda ch: q._fn(ch)))
    peak = FRFPeak(input="right:V", output="right:w", band=(1.0, 400.0), points=200)
    _close(peak.gradient(pt), _fd(d, x, lambda ch: peak._peak(ch)[0]))
    _close(Mass().gradient(pt), _fd(d, x, chain_mass))
    _close(TipInertia().gradient(pt), _fd(d, x, _tip))


def _tip(ch):
    from flexdyn.optimize.quantities import chain_tip_inertia

    return chain_tip_inertia(ch)
