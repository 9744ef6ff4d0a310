"""Minimum-mass cantilever tubes with a frequency requirement, against independent optima.

References (written for these tests, sharing no code with flexdyn):

* uniform Euler-Bernoulli tube, ``wall = 0.1 r``: ``omega_1 = beta_1^2 sqrt(EI / (mu L^4))``
  with ``beta_1 L`` the first root of ``1 + cos b cosh b = 0`` (brentq here), and
  ``EI / mu = E (1 - 0.9^4) r^2 / (4 rho (1 - 0.9^2))``, so the optimum radius (mass
  increases with r, the frequency too: the requirement is active) is solved in closed form;
* the same tube with a tip mass ``m_t``: the frequency equation
  ``1 + cos b cosh b + (m_t / (mu L)) b (cos b sinh b - sin b cosh b) = 0``
  (Blevins, *Formulas for natural frequency and mode shape*, Table 8-1 case 4), solved for
  the radius by nested brentq;
* a two-segment stepped tube with a tip mass: its own frequency equation, the 8 x 8
  determinant of the closed-form segment solutions (cos, sin, cosh, sinh) with
  continuity at the step, bracketed and solved by brentq; the optimum solves the KKT
  conditions directly (frequency equal to the target and mass and frequency gradients
  parallel, by brentq on the stationarity of the mass along the constraint curve).
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from flexdyn.optimize import load_study, optimize, study_from_dict

E, G, RHO = 70.0e9, 26.0e9, 2700.0
K = 0.1            # wall / outer radius
TARGET = 200.0     # rad/s


def _tube(r, length):
    return {"type": "beam", "length": length,
            "section": {"shape": "tube", "outer_radius": r, "wall": K * r},
            "material": {"E": E, "G": G, "density": RHO}}


def _props(r):
    ri = r * (1 - K)
    return E * math.pi * (r**4 - ri**4) / 4, RHO * math.pi * (r**2 - ri**2)


def _study(elements, variables, links, tmp_path):
    import yaml

    (tmp_path / "arm.yaml").write_text(yaml.safe_dump(
        {"name": "arm", "boundary": {"left": "clamped", "right": "free"}, "elements": elements}))
    data = {"model": "arm.yaml", "variables": variables, "links": links,
            "objective": {"minimize": "mass"},
            "constraints": [{"frequency": 1, "min": TARGET}],
            "solver": {"tolerance": 1e-14}}
    return study_from_dict(data, source=str(tmp_path / "study.yaml"), base_dir=tmp_path)


def _var(i, lower=0.005, upper=0.1, start=0.05):
    return {"path": f"elements[{i}].section.outer_radius", "lower": lower, "upper": upper,
            "start": start}


def _wall(i):
    return {"path": f"elements[{i}].section.wall", "of": f"elements[{i}].section.outer_radius",
            "factor": K}


def test_issue_yaml_form_uniform_tube_matches_closed_form(tmp_path):
    """The exact study form of the issue; the optimum radius to 1e-8 of the closed form."""
    (tmp_path / "tube.yaml").write_text(
        "name: tube\nboundary: {left: clamped, right: free}\nelements:\n"
        "  - {type: beam, length: 1.0, section: {shape: tube, outer_radius: 0.05, wall: 0.005},\n"
        "     material: {E: 70e9, G: 26e9, density: 2700}}\n")
    (tmp_path / "study.yaml").write_text(
        "model: tube.yaml                     # a flexdyn model file, relative to this file\n"
        "variables:\n"
        '  - {path: "elements[0].section.outer_radius", lower: 0.005, upper: 0.1, start: 0.05}\n'
        "links:                               # linear ties: path = factor * of (+ offset)\n"
        '  - {path: "elements[0].section.wall", of: "elements[0].section.outer_radius", '
        "factor: 0.1}\n"
        "objective: {minimize: mass}          # mass | tip_inertia | {frequency: k} | ...\n"
        "constraints:\n"
        "  - {frequency: 1, min: 200.0}       # k-th natural frequency, rad/s\n")
    res = optimize(load_study(tmp_path / "study.yaml"))
    b1 = brentq(lambda b: 1 + math.cos(b) * math.cosh(b), 1.0, 3.0, xtol=1e-15)
    ratio = E * (1 - 0.9**4) / (4 * RHO * (1 - 0.9**2))      # EI/mu = ratio r^2
    r_star = TARGET / (b1**2 * math.sqrt(ratio) / 1.0**2)
    r = res.variables["elements[0].section.outer_radius"]
    assert res.status == "optimal"
    assert abs(r / r_star - 1) < 1e-8
    assert res.links["elements[0].section.wall"] == pytest.approx(0.1 * r, rel=1e-15)
    (c,) = res.constraints
    assert c["active"] and c["certificate"]["recheck"]["satisfied"]
    # the multiplier is d(optimal mass)/d(target): mass ~ r^2 ~ target^2 -> 2 m* / target
    assert c["multiplier"] == pytest.approx(2 * res.objective / TARGET, rel=1e-6)


def _tip_mass_omega(r, L, mt):
    EI, mu = _props(r)
    a = mt / (mu * L)

    def f(b):
        return 1 + math.cos(b) * math.cosh(b) + a * b * (math.cos(b) * math.sinh(b)
                                                         - math.sin(b) * math.cosh(b))
    b = brentq(f, 0.3, 1.8751040687119611, xtol=1e-15)
    return b**2 * math.sqrt(EI / (mu * L**4))


def test_uniform_tube_with_tip_mass_matches_independent_optimum(tmp_path):
    L, mt = 1.0, 0.3
    st = _study([_tube(0.05, L), {"type": "mass", "mass": mt}], [_var(0)], [_wall(0)],
                tmp_path)
    res = optimize(st)
    r_ref = brentq(lambda r: _tip_mass_omega(r, L, mt) - TARGET, 0.005, 0.1, xtol=1e-16,
                   rtol=1e-15)
    assert res.status == "optimal"
    assert abs(res.variables["elements[0].section.outer_radius"] / r_ref - 1) < 1e-6


# ---------------------------------------------------------------- stepped tube, tip mass
L1, L2, MT = 0.5, 0.5, 0.5


def _basis(EI, mu, w, x):
    b = (mu * w * w / EI) ** 0.25
    c, s, ch, sh = math.cos(b * x), math.sin(b * x), math.cosh(b * x), math.sinh(b * x)
    return np.array([[c, s, ch, sh], [b * -s, b * c, b * sh, b * ch],
                     [EI * b * b * -c, EI * b * b * -s, EI * b * b * ch, EI * b * b * sh],
                     [EI * b**3 * s, EI * b**3 * -c, EI * b**3 * sh, EI * b**3 * ch]])


def _det(w, r1, r2):
    (EI1, mu1), (EI2, mu2) = _props(r1), _props(r2)
    M = np.zeros((8, 8))
    M[0:2, :4] = _basis(EI1, mu1, w, 0.0)[0:2]                    # clamped: w = w' = 0
    M[2:6, :4] = _basis(EI1, mu1, w, L1)                          # w, w', M, V continuous
    M[2:6, 4:] = -_basis(EI2, mu2, w, 0.0)
    B = _basis(EI2, mu2, w, L2)
    M[6, 4:] = B[2]                                               # M(L) = 0
    M[7, 4:] = B[3] + MT * w * w * B[0]                           # tip mass shear balance
    return np.linalg.det(M)


def _omega1(r1, r2):
    ws = np.linspace(1.0, 1000.0, 100)     # the second frequency is above 1000 here
    d = [_det(w, r1, r2) for w in ws]
    i = next(i for i in range(len(ws) - 1) if np.sign(d[i]) != np.sign(d[i + 1]))
    return brentq(_det, ws[i], ws[i + 1], args=(r1, r2), xtol=1e-13, rtol=1e-15)


def _mass(r1, r2):
    return _props(r1)[1] * L1 + _props(r2)[1] * L2


def _r2_on_constraint(r1):
    peak = minimize_scalar(lambda r2: -_omega1(r1, r2), bounds=(0.005, 0.06), method="bounded",
                           options={"xatol": 1e-10})
    return brentq(lambda r2: _omega1(r1, r2) - TARGET, 0.005, peak.x, xtol=1e-16, rtol=1e-15)


def _stationarity(r1):
    """d mass / d r1 along the constraint curve (the lighter branch): zero at the optimum."""
    r2 = _r2_on_constraint(r1)
    h1, h2 = 1e-6 * r1, 1e-6 * r2
    w1 = (_omega1(r1 + h1, r2) - _omega1(r1 - h1, r2)) / (2 * h1)
    w2 = (_omega1(r1, r2 + h2) - _omega1(r1, r2 - h2)) / (2 * h2)
    m1 = (_mass(r1 + h1, r2) - _mass(r1 - h1, r2)) / (2 * h1)
    m2 = (_mass(r1, r2 + h2) - _mass(r1, r2 - h2)) / (2 * h2)
    return m1 - m2 * w1 / w2


def test_independent_stepped_reference_agrees_with_the_model():
    """The reference frequency equation itself (so a disagreement below is the optimizer's)."""
    from flexdyn.analysis.frequencies import natural_frequencies
    from flexdyn.model.files import chain_from_dict

    ch = chain_from_dict({"boundary": {"left": "clamped", "right": "free"},
                          "elements": [_tube(0.03, L1), _tube(0.02, L2),
                                       {"type": "mass", "mass": MT}]})
    assert natural_frequencies(ch, count=1).omega[0] == pytest.approx(_omega1(0.03, 0.02),
                                                                       rel=1e-12)


def test_stepped_tube_with_tip_mass_matches_independent_optimum(tmp_path):
    els = [_tube(0.04, L1), _tube(0.03, L2), {"type": "mass", "mass": MT}]
    st = _study(els, [_var(0, start=0.04), _var(1, start=0.03)], [_wall(0), _wall(1)],
                tmp_path)
    res = optimize(st)
    assert res.status == "optimal"
    r1 = res.variables["elements[0].section.outer_radius"]
    r2 = res.variables["elements[1].section.outer_radius"]
    r1_ref = brentq(_stationarity, 0.0284 * 0.97, 0.0284 * 1.1, xtol=1e-14)
    r2_ref = _r2_on_constraint(r1_ref)
    assert abs(r1 / r1_ref - 1) < 1e-6
    assert abs(r2 / r2_ref - 1) < 1e-6
    assert res.objective == pytest.approx(_mass(r1_ref, r2_ref) + MT, rel=1e-9)


@pytest.mark.parametrize("method, tol", [("ipopt", 1e-8), ("trust-constr", 1e-4)])
def test_other_solvers_reach_the_closed_form(tmp_path, method, tol):
    """IPOPT (CasADi callbacks) converges as tightly as SLSQP; trust-constr stops with its
    barrier parameter near 1e-6 (docs/optimize.md)."""
    from dataclasses import replace

    st = _study([_tube(0.05, 1.0)], [_var(0)], [_wall(0)], tmp_path)
    res = optimize(replace(st, method=method, tolerance=1e-12))
    b1 = brentq(lambda b: 1 + math.cos(b) * math.cosh(b), 1.0, 3.0, xtol=1e-15)
    r_star = TARGET / (b1**2 * math.sqrt(E * (1 - 0.9**4) / (4 * RHO * (1 - 0.9**2))))
    assert res.status == "optimal"
    assert abs(res.variables["elements[0].section.outer_radius"] / r_star - 1) < tol
    assert len(res.history) >= 3 and all(h["recheck"] for h in res.history)


def test_maximize_a_frequency_under_a_mass_limit(tmp_path):
    """max omega_1 subject to mass <= M: r = sqrt(M / (rho pi (1 - 0.9^2) L)), omega_1 from
    the closed form."""
    st = _study([_tube(0.03, 1.0)], [_var(0, start=0.03)], [_wall(0)], tmp_path)
    from dataclasses import replace

    from flexdyn.optimize import Bound, Frequency, Mass, Objective

    st = replace(st, objective=Objective(quantity=Frequency(k=1), sense="maximize"),
                 constraints=(Bound(quantity=Mass(), max=2.0),))
    res = optimize(st)
    r = math.sqrt(2.0 / (RHO * math.pi * (1 - 0.9**2) * 1.0))
    b1 = brentq(lambda b: 1 + math.cos(b) * math.cosh(b), 1.0, 3.0, xtol=1e-15)
    EI, mu = _props(r)
    assert res.status == "optimal"
    assert res.objective == pytest.approx(b1**2 * math.sqrt(EI / mu), rel=1e-8)
