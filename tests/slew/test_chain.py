"""Minimum-time slews on a model file, verified on the exact arm.

Independent reference (no flexdyn code): the pinned hub beam (uniform Euler-Bernoulli beam
EI, rhoA, L; hub inertia J_h at the pin; hub torque |u| <= 1). Its modes satisfy, with
w = a sin bx + b sinh bx + c (cos bx - cosh bx), w(0) = 0, the hub equation
J_h w''(0)'' = EI w''(0) + u (virtual work) and a free tip, the frequency equation
det [[-sin - k (cos + cosh), sinh - k (cos + cosh)], [-cos + k (sin - sinh),
cosh + k (sin - sinh)]] = 0 at beta L, k = beta^3 J_h / (2 rhoA). The rest-to-rest problem
on the rigid mode (J = J_h + rhoA L^3 / 3) and N flexible modes is solved by its switching
equations: the time-optimal control of an undamped system is bang-bang and antisymmetric
about t_f / 2 with 2N + 1 switches (Singh, Kokotovic & Skaar 1989), so the unknowns
(t_1..t_N, t_f) satisfy the rigid displacement and one equation per mode,
int_0^{t_f/2} u(t_f/2 + s) sin(omega_k s) ds = 0; scipy's fsolve solves them.
"""

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import brentq, fsolve

EI, RHOA, L, JH, THETA = 1.0, 1.0, 1.0, 1.0, 1.0


def _frequencies(count):
    def det(x):
        k = x ** 3 * JH / (2 * RHOA * L ** 3)
        s, c, sh, ch = np.sin(x), np.cos(x), np.sinh(x), np.cosh(x)
        return ((-s - k * (c + ch)) * (ch + k * (s - sh))
                - (sh - k * (c + ch)) * (-c + k * (s - sh))) / ch ** 2
    grid = np.linspace(0.5, 4 * count + 4, 4000)
    vals = det(grid)
    roots = [brentq(det, a, b, xtol=1e-15) for a, b, fa, fb in
             zip(grid[:-1], grid[1:], vals[:-1], vals[1:]) if fa * fb < 0]
    bl = np.array(roots[:count])
    return (bl / L) ** 2 * np.sqrt(EI / RHOA)


def _reference_time(n_modes):
    """Switching equations of the antisymmetric bang-bang control (module docstring)."""
    J = JH + RHOA * L ** 3 / 3
    omega = _frequencies(n_modes)

    def control_half(x):            # switches in (0, t_f/2) and the half time
        *ts, tf = x
        return [0.0] + sorted(ts) + [tf / 2], tf

    def eqs(x):
        sw, tf = control_half(x)
        h = tf / 2
        # u = +1, -1, +1, ... on [0, t_f/2) (switch times sw); u(t_f/2 + s) = -u(t_f/2 - s)
        signs = [(-1) ** i for i in range(len(sw) - 1)]
        # rigid: theta(t_f) = (1/J) int (t_f - t) u dt = 2 (1/J) int_0^h (h - t) u dt (odd u)
        rigid = sum(sg * ((h - a) ** 2 - (h - b) ** 2) / 2 for sg, a, b in
                    zip(signs, sw[:-1], sw[1:])) * 2 / J - THETA
        flex = []
        for w in omega:   # int_0^h u(h + s) sin(w s) ds with u(h + s) = -u(h - s)
            val = 0.0
            for sg, a, b in zip(signs, sw[:-1], sw[1:]):
                s1, s2 = h - b, h - a     # s in [s1, s2] where u(h - s) = sg
                val += -sg * (np.cos(w * s1) - np.cos(w * s2)) / w
            flex.append(val)
        return [rigid] + flex

    tf0 = 2 * np.sqrt(J * THETA)           # rigid bang-bang time
    x0 = list(np.linspace(0.7, 0.95, n_modes) * tf0 / 2) + [tf0]
    sol, info, ier, msg = fsolve(eqs, x0, full_output=True, xtol=1e-14)
    assert ier == 1, msg
    assert np.max(np.abs(eqs(sol))) < 1e-12
    return float(sol[-1]), omega


MODEL = f"""name: pinned_hub_beam
boundary: {{left: pinned, right: free}}
elements:
  - {{type: mass, mass: 0.0, inertia: {JH}}}
  - {{type: beam, length: {L}, EI: {EI}, mass_per_length: {RHOA}}}
"""


def _problem(modes):
    return f"""name: hub_slew_{modes}
dynamics: {{type: chain, model: hub_beam.yaml, input: "1:M", modes: {modes}}}
outputs: {{hub: "0:psi", tip: "right:w", deflection: {{"right:w": 1.0, "0:psi": -{L}}}}}
initial: {{rest: true}}
final: {{rest: true, outputs: {{hub: {THETA}}}}}
controls: {{lower: [-1], upper: [1]}}
"""


@pytest.mark.parametrize("modes", [1, 2])
def test_pinned_hub_beam_minimum_time_matches_the_switching_equations(tmp_path, modes):
    (tmp_path / "hub_beam.yaml").write_text(MODEL)
    (tmp_path / "slew.yaml").write_text(_problem(modes))
    r = subprocess.run([sys.executable, "-m", "flexdyn", "slew", str(tmp_path / "slew.yaml"),
                        "--json"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    t_ref, omega = _reference_time(modes)
    assert d["status"] == "optimal"
    assert abs(d["t_final"] - t_ref) <= 1e-6, (d["t_final"], t_ref)
    arm = d["arm"]
    np.testing.assert_allclose(np.array(arm["design_model"]["frequencies_hz"]) * 2 * np.pi,
                               omega, rtol=1e-12)
    # on the exact arm: the hub reaches its target up to the truncated modes' share,
    # and the residual vibration is reported with its error estimate
    hub = arm["outputs"]["hub"]
    assert abs(hub["target_error"]) < 1e-4
    assert arm["outputs"]["deflection"]["residual_peak"] > 10 * arm["outputs"]["deflection"][
        "error_estimate"]
    assert not arm["spillover"]


def test_python_api_problem_from_chain_and_exact_arm_spillover():
    """The same arm from Python, with a tip-deflection bound the one-mode design meets and
    the exact arm (higher modes) breaks: reported as optimal-spillover, with the numbers."""
    from flexdyn.model import Beam, Chain, PointMass
    from flexdyn.slew import problem_from_chain, solve

    arm = Chain([PointMass(mass=0.0, inertia=JH), Beam(length=L, EI=EI, mass_per_length=RHOA)],
                left="pinned", right="free")
    p = problem_from_chain(arm, input="1:M", modes=1,
                           outputs={"hub": "0:psi", "deflection": {"right:w": 1.0, "0:psi": -L}},
                           controls={"lower": [-1], "upper": [1]},
                           final={"outputs": {"hub": THETA}},
                           path_constraints=[{"on": "output", "name": "deflection",
                                              "lower": -0.008, "upper": 0.008}])
    s = solve(p)
    path = s.arm.path[0]
    assert path["design_peak"] <= 0.008 * (1 + 1e-6)      # met on the design model
    # measured: the exact arm exceeds the bound by 11 % (the second mode, 3.5 Hz, is
    # excited by the bang-bang switches), far beyond the response's error estimate
    assert s.status == "optimal-spillover"
    assert path["violation_rel"] > 0.05 and path["violation"] > 1e3 * path["error_estimate"]
    assert s.t_final > _reference_time(1)[0]          # the bound makes it slower


def test_arm_problem_file_errors(tmp_path):
    from flexdyn.errors import InputError
    from flexdyn.slew.spec import load_problem

    (tmp_path / "hub_beam.yaml").write_text(MODEL)
    bad = _problem(1).replace('hub: "0:psi"', 'hub: "9:psi"')
    (tmp_path / "p.yaml").write_text(bad)
    with pytest.raises(InputError, match=r"p\.yaml.*station 9 is out of range"):
        load_problem(tmp_path / "p.yaml")
    (tmp_path / "q.yaml").write_text(_problem(1).replace("hub: 1.0", "hup: 1.0"))
    with pytest.raises(InputError, match=r"q\.yaml: final: field 'outputs.hup': unknown output"):
        load_problem(tmp_path / "q.yaml")
    (tmp_path / "r.yaml").write_text(_problem(1).replace("hub_beam.yaml", "nope.yaml"))
    with pytest.raises(InputError, match=r"r\.yaml: dynamics: field 'model': model file "
                                         r"'nope.yaml' not found"):
        load_problem(tmp_path / "r.yaml")
