"""Quantities and variants against closed forms; the energy module against the certified
frequencies; the Python study form against the YAML one."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.analysis.modes import mode_shapes
from flexdyn.optimize import (Bound, Design, Frequency, Link, Mass, Objective, SettlingTime,
                              SlewTime, Study, TipInertia, Variable, optimize, study_from_dict)
from flexdyn.optimize.energies import ShapeEnergy, quadrature_points
from flexdyn.optimize.point import Point

ARM = {"name": "arm", "boundary": {"left": "pinned", "right": "free"},
       "elements": [{"type": "joint", "to": "ground", "controller": {"kp": 100.0, "kd": 10.0}},
                    {"type": "beam", "length": 1.0, "EI": 50.0, "mass_per_length": 1.0,
                     "kelvin_voigt": 1e-4},
                    {"type": "mass", "mass": 0.5, "inertia": 0.0}]}


def _pt(model=ARM, path="elements[1].EI", lower=10.0, upper=200.0):
    d = Design(model=model, variables=[Variable(path=path, lower=lower, upper=upper)])
    return Point(d, d.start)


def test_tip_inertia_mass_and_weighted_sum_closed_forms():
    from flexdyn.optimize import WeightedSum

    pt = _pt({**ARM, "elements": ARM["elements"][:1] + [
        {"type": "beam", "length": 1.0, "EI": 50.0, "mass_per_length": 1.0},
        {"type": "mass", "mass": 0.5, "inertia": 0.0}]}, "elements[1].mass_per_length", 0.5, 2.0)
    assert TipInertia().value(pt)[0] == pytest.approx(1.0 / 3.0 + 0.5, rel=1e-15)
    assert Mass().value(pt)[0] == pytest.approx(1.5, rel=1e-15)
    q = WeightedSum(terms=((2.0, Mass()), (-3.0, TipInertia())))
    assert q.value(pt)[0] == pytest.approx(2 * 1.5 - 3 * (1 / 3 + 0.5), rel=1e-15)
    # d/d(mass_per_length): 2 L - 3 L^3 / 3
    assert q.gradient(pt)[0] == pytest.approx(2.0 - 1.0, rel=1e-10)


def test_variants_locked_and_free_are_the_clamped_and_pinned_structures():
    """Locked: a clamped-free beam with a tip mass; free: pinned-free (one rigid mode).
    References: the frequency equations of the clamped-free beam with a tip mass and of the
    pinned-free beam with a tip mass (derived in the test), by brentq."""
    pt = _pt()
    a = 0.5 / 1.0                                 # tip mass / beam mass

    def locked(b):
        return 1 + math.cos(b) * math.cosh(b) + a * b * (math.cos(b) * math.sinh(b)
                                                         - math.sin(b) * math.cosh(b))

    def free(b):
        # pinned-free with a tip mass, derived here: w = A sin bx + B sinh bx (w = M = 0 at
        # the pin), M(L) = 0 and the tip shear balance EI w''' + m omega^2 w = 0
        return (math.cos(b) * math.sinh(b) - math.sin(b) * math.cosh(b)
                - 2 * a * b * math.sin(b) * math.sinh(b))
    b_l = brentq(locked, 0.5, 1.8751)
    grid = np.linspace(0.1, 4.0, 400)
    i = next(i for i in range(399) if np.sign(free(grid[i])) != np.sign(free(grid[i + 1])))
    b_f = brentq(free, grid[i], grid[i + 1], xtol=1e-15)
    w = lambda b: b * b * math.sqrt(50.0 / 1.0)  # noqa: E731
    assert Frequency(k=1, variant="locked").value(pt)[0] == pytest.approx(w(b_l), rel=1e-12)
    v, cert = Frequency(k=1, variant="free").value(pt)
    assert v == pytest.approx(w(b_f), rel=1e-12) and cert["rigid_body_modes"] == 1
    with pytest.raises(Exception, match="damped"):
        Frequency(k=1).value(pt)


def test_settling_time_is_four_over_the_slowest_decay():
    from flexdyn.analysis.eigenvalues import eigenvalues

    pt = _pt()
    region = (-50.0, 1.0, -1.0, 100.0)
    ev = eigenvalues(pt.chain(), region=region)
    v, cert = SettlingTime(region=region).value(pt)
    assert v == pytest.approx(4.0 / np.min(-ev.values.real), rel=1e-15)
    assert cert["winding_number"] == len(ev.values)


def _bang_bang_reference(omega, J, tau, theta, guess=None):
    """Rest-to-rest time-optimal slew of a rigid body with one undamped flexible mode:
    the control is bang-bang, antisymmetric about T/2, with switches at t1, T/2, T - t1
    (Singh, Kabamba & McClamroch, J. Guid. Control Dyn. 12, 1989). Two equations: the rigid
    rotation reaches theta, and the flexible mode ends at rest (its Fourier condition)."""
    from scipy.optimize import fsolve

    def eqs(p):
        t1, T = p
        knots, sg = [0.0, t1, T / 2, T - t1, T], [1, -1, 1, -1]
        disp = sum(sg[k] * ((T - knots[k]) ** 2 - (T - knots[k + 1]) ** 2) / 2 for k in range(4))
        flex = sum(sg[k] * (math.cos(omega * (T - knots[k + 1]))
                            - math.cos(omega * (T - knots[k]))) for k in range(4))
        return [tau / J * disp - theta, flex / omega]
    T0 = 2 * math.sqrt(theta * J / tau)
    sol = fsolve(eqs, guess if guess is not None else [0.45 * T0, 1.001 * T0], xtol=1e-13)
    assert max(abs(v) for v in eqs(sol)) < 1e-13
    return sol if guess is not None else sol[1]


def test_slew_time_matches_the_bang_bang_reference():
    """One flexible mode: the slew capability's t_f against the independent switching
    equations, with omega from the pinned-free frequency equation and J = mu L^3/3 + m L^2."""
    pt = _pt()
    t, cert = SlewTime(angle=0.5, torque=2.0, modes=1).value(pt)
    assert cert["status"].startswith("optimal")
    ref = _bang_bang_reference(_omega_free(50.0), 1.0 / 3.0 + 0.5, 2.0, 0.5)
    assert t == pytest.approx(ref, rel=1e-8)
    assert t > 2 * math.sqrt(0.5 * (1 / 3 + 0.5) / 2.0)          # slower than the rigid arm


def _omega_free(EI):
    a = 0.5

    def free(b):
        return (math.cos(b) * math.sinh(b) - math.sin(b) * math.cosh(b)
                - 2 * a * b * math.sin(b) * math.sinh(b))
    grid = np.linspace(0.1, 4.0, 400)
    i = next(i for i in range(399) if np.sign(free(grid[i])) != np.sign(free(grid[i + 1])))
    return brentq(free, grid[i], grid[i + 1], xtol=1e-15) ** 2 * math.sqrt(EI)


@pytest.mark.slow
def test_slew_time_gradient_against_the_reference_derivative():
    """d t_f / d EI against the derivative of the switching-equation reference."""
    pt = _pt()
    g = SlewTime(angle=0.5, torque=2.0, modes=1).gradient(pt)[0]
    J, h = 1.0 / 3.0 + 0.5, 1e-3 * 50.0
    T0 = 2 * math.sqrt(0.5 * J / 2.0)
    base = _bang_bang_reference(_omega_free(50.0), J, 2.0, 0.5, guess=[0.45 * T0, 1.001 * T0])
    ref = (_bang_bang_reference(_omega_free(50.0 + h), J, 2.0, 0.5, guess=base)[1]
           - _bang_bang_reference(_omega_free(50.0 - h), J, 2.0, 0.5, guess=base)[1]) / (2 * h)
    assert g == pytest.approx(ref, rel=1e-5)


def _undamped_with_joint():
    return {"boundary": {"left": "pinned", "right": "free"},
            "elements": [{"type": "joint", "to": "ground", "motor_inertia": 0.02,
                          "gear_ratio": 2.0, "controller": {"kp": 300.0}},
                         {"type": "timoshenko_beam", "length": 0.8, "EI": 20.0, "kGA": 3000.0,
                          "mass_per_length": 1.2, "rotary_inertia_per_length": 0.002},
                         {"type": "hinge", "k_rot": 80.0},
                         {"type": "beam", "length": 0.5, "EI": 8.0, "mass_per_length": 0.7},
                         {"type": "rigid_body", "mass": 0.4, "inertia_cg": 0.003,
                          "length": 0.1, "cg": 0.04},
                         {"type": "ground_spring", "k": 30.0, "k_rot": 2.0}]}


def test_energy_module_rayleigh_quotients_and_joint_gradient():
    """The energies of every element type reproduce the certified frequency by their
    Rayleigh quotient (the joint's motor inertia enters through dL/d omega^2), and the energy
    form's gradient in the joint gain and motor inertia agrees with central differences."""
    from flexdyn.optimize.sensitivity import frequency_gradients

    model = _undamped_with_joint()
    vs = [Variable(path="elements[0].controller.kp", lower=100, upper=600),
          Variable(path="elements[0].motor_inertia", lower=0.01, upper=0.05),
          Variable(path="elements[4].cg", lower=0.0, upper=0.1)]
    d = Design(model=model, variables=vs)
    x = d.start
    ch = d.chain(x)
    f = natural_frequencies(ch, count=3)
    for k in (1, 2, 3):
        (s,) = mode_shapes(ch, modes=[k], points=quadrature_points(ch, f.omega[k - 1]),
                           frequencies=f)
        se = ShapeEnergy(ch, s)
        # L(omega^2) = 0 at the certified frequency, to the quadrature's accuracy
        L = se.lagrangian(ch, f.omega[k - 1] ** 2)
        assert abs(L) < 1e-9 * se.T_ref * f.omega[k - 1] ** 2
        ((g, sens),) = frequency_gradients(d, x, f, [k], method="energy")
        ref = []
        for i in range(d.n):
            h = 1e-4 * x[i]
            xp, xm = x.copy(), x.copy()
            xp[i] += h
            xm[i] -= h
            ref.append((natural_frequencies(d.chain(xp), count=3, rtol=1e-13).omega[k - 1]
                        - natural_frequencies(d.chain(xm), count=3, rtol=1e-13).omega[k - 1])
                       / (2 * h))
        np.testing.assert_allclose(g, ref, rtol=1e-6, atol=1e-6 * np.max(np.abs(ref)))


def test_python_form_equals_the_yaml_form(tmp_path):
    import yaml

    model = {"name": "tube", "boundary": {"left": "clamped", "right": "free"},
             "elements": [{"type": "beam", "length": 1.0,
                           "section": {"shape": "tube", "outer_radius": 0.05, "wall": 0.005},
                           "material": {"E": 70e9, "G": 26e9, "density": 2700}}]}
    (tmp_path / "tube.yaml").write_text(yaml.safe_dump(model))
    py = Study.from_model(
        model=tmp_path / "tube.yaml",
        variables=[Variable(path="elements[0].section.outer_radius", lower=0.005, upper=0.1,
                            start=0.05)],
        links=[Link(path="elements[0].section.wall", of="elements[0].section.outer_radius",
                    factor=0.1)],
        objective=Objective(quantity=Mass()),
        constraints=[Bound(quantity=Frequency(k=1), min=200.0)])
    ym = study_from_dict({"model": "tube.yaml",
                          "variables": [{"path": "elements[0].section.outer_radius",
                                         "lower": 0.005, "upper": 0.1, "start": 0.05}],
                          "links": [{"path": "elements[0].section.wall",
                                     "of": "elements[0].section.outer_radius", "factor": 0.1}],
                          "objective": {"minimize": "mass"},
                          "constraints": [{"frequency": 1, "min": 200.0}]}, base_dir=tmp_path)
    a, b = optimize(py), optimize(ym)
    assert a.status == b.status == "optimal"
    assert a.variables == b.variables and a.objective == b.objective


def test_mass_and_tip_inertia_from_the_elements_own_terms():
    """Closed forms: ``J = n^2 J_m + rhoA L^3 / 3 + m L^2 + J_tip`` about the base (a PID's
    integrator does not enter), and the mass of a frame with a parallel element and an
    angle is the sum of ``rhoA L`` and the point masses."""
    from flexdyn.model import Beam, Chain, Controller, Joint, PointMass, chain_from_dict
    from flexdyn.optimize.quantities import chain_mass, chain_tip_inertia

    ch = Chain([Joint(controller=Controller.pid(kp=50.0, kd=2.0, ki=5.0), motor_inertia=0.01,
                      gear_ratio=3.0),
                Beam(length=1.2, EI=1.0, mass_per_length=2.0),
                PointMass(mass=0.5, inertia=0.02)], left="pinned", right="free")
    assert abs(chain_tip_inertia(ch) - (9 * 0.01 + 2.0 * 1.2**3 / 3 + 0.5 * 1.2**2 + 0.02)) < 1e-12
    beam = {"type": "beam", "length": 0.7, "EI": 1.0, "EA": 100.0, "mass_per_length": 1.5}
    frame = chain_from_dict({"state": "planar_frame",
                             "boundary": {"left": "clamped", "right": "free"},
                             "elements": [{"type": "parallel", "branches": [[beam], [beam]]},
                                          {"type": "angle", "angle_deg": 35},
                                          dict(beam, length=0.4),
                                          {"type": "mass", "mass": 0.3, "inertia": 0.0}]})
    assert abs(chain_mass(frame) - (2 * 1.5 * 0.7 + 1.5 * 0.4 + 0.3)) < 1e-12
