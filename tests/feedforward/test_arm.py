"""Feed-forward on a model-file arm (issue 11): design from the certified modal model,
simulation on the exact arm, feedback loops with their stability."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

ARM = """name: tip_mass_arm
boundary: {left: pinned, right: free}
elements:
  - {type: joint, to: ground, motor_inertia: 0.002, gear_ratio: 10.0,
     controller: {kp: 50.0, kd: 2.0}}
  - {type: beam, length: 0.8, kelvin_voigt: 1.0e-4,
     section: {shape: rectangle, width: 0.04, height: 0.004},
     material: {E: 70.0e9, G: 26.0e9, density: 2700}}
  - {type: mass, mass: 0.3, inertia: 0.0002}
"""

CONFIG = """name: tip_mass_arm_ff
arm: {model: arm.yaml, input: joint, output: "right:w"}
reference: {kind: polynomial, smoothness: 3, distance: 0.4, duration: 1.0}
design: {n_modes: 3, sampling_time: 0.002, accuracy: 1.0e-6}
feedback: [{kind: hub_pd}, {kind: tip_pd, kp: 400.0, kd: 20.0}]
methods: [steering, feedback]
simulation: {settle: 0.6}
convergence_modes: []
"""


def _run(tmp_path, config=CONFIG):
    (tmp_path / "arm.yaml").write_text(ARM)
    (tmp_path / "ff.yaml").write_text(config)
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "flexdyn", "feedforward",
                           str(tmp_path / "ff.yaml"), "--out", str(tmp_path / "out"), "--json"],
                          capture_output=True, text=True, env=env, timeout=900)


@pytest.fixture(scope="module")
def arm_study(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("arm")
    r = _run(tmp)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout), json.loads((tmp / "out" / "results.json").read_text()), \
        (tmp / "out" / "report.txt").read_text(), r.stderr


def test_feedforward_plus_stable_feedback_tenfold_on_the_exact_arm(arm_study):
    """Acceptance: a hub joint (motor, gear), a tip mass; FF + the stable collocated loop
    at least 10x smaller RMS tip error than that loop alone, on the exact arm (measured
    about 90x)."""
    runs, results, _, _ = arm_study
    by = {(d["method"], d["feedback"]): d for d in runs}
    ff, fb = by[("steering", "hub_pd")], by[("feedback", "hub_pd")]
    assert ff["stable"] and fb["stable"] and ff["spectral_radius"] < 1.0
    assert fb["rms_error"] >= 10 * ff["rms_error"]
    assert "exact arm" in results["plant"] and "FRF error" in results["plant"]
    assert results["arm"]["input"] == "joint"


def test_every_loop_reports_its_stability_and_an_unstable_one_is_flagged(arm_study):
    runs, results, report, _ = arm_study
    loops = results["design"]["loops"]
    assert set(loops) == {"hub_pd", "tip_pd"}
    assert loops["hub_pd"]["stable"] and not loops["tip_pd"]["stable"]
    assert loops["tip_pd"]["spectral_radius"] > 1.0
    for d in runs:
        assert (d["stable"] is None) == (d["feedback"] is None)
    assert "tip_pd (kp = 400, kd = 20): closed-loop spectral radius" in report
    assert "UNSTABLE" in report


def test_the_figures_name_the_design_form_and_fit_their_layout(arm_study):
    """The validation figure's legend named the design model by its certificate (a
    300-character sentence), which no layout fits: matplotlib warned "Tight layout not
    applied" on every arm study. The legend now names the configuration's form."""
    stderr = arm_study[3]
    assert "Tight layout not applied" not in stderr


def test_spectral_radius_against_python_control_interconnection():
    """The closed loop assembled by hand against python-control's feedback() of the same
    sampled plant (outputs sampled before the new torque: one extra state u[k-1]) and
    controller."""
    import control

    from flexdyn.feedforward.feedback import pd_loop, spectral_radius
    from flexdyn.feedforward.plant import ModalPlant

    p = ModalPlant(omega=np.array([0.0, 5.0, 40.0]), zeta=np.array([0.0, 0.01, 0.02]),
                   b=np.array([1.0, 0.8, 1.5]), c=np.array([[1.0, 0.5, -0.3], [1.0, 0.2, 0.4]]),
                   d=np.array([0.0, 0.01]), outputs=("tip", "hub"))
    dt = 0.01
    dp = p.discretize(dt=dt)
    Phi, Gam, C, d = dp.matrices()
    n = Phi.shape[0]
    # plant with the one-sample feedthrough state: y[k] = C x[k] + d u[k-1]
    A = np.block([[Phi, np.zeros((n, 1))], [np.zeros((1, n)), np.zeros((1, 1))]])
    B = np.vstack([Gam, [[1.0]]])
    for kp, kd in ((2.0, 0.3), (40.0, 4.0)):
        loop = pd_loop(kind="hub_pd", kp=kp, kd=kd, dt=dt)
        plant = control.ss(A, B, np.hstack([C[[1]], d[[1]][:, None]]), 0.0, dt)
        ctrl = control.ss(loop.Ac, loop.Bc, loop.Cc, loop.Dc, dt)      # u = ctrl(y)
        cl = control.feedback(plant, ctrl, sign=+1)
        rho = float(np.max(np.abs(cl.poles())))
        assert spectral_radius(plant=dp, loop=loop, outputs={"tip": 0, "hub": 1}) == \
            pytest.approx(rho, rel=1e-10)


def test_arm_config_errors(tmp_path, capsys):
    from flexdyn.cli import main

    (tmp_path / "arm.yaml").write_text(ARM)
    cases = [
        (CONFIG.replace("model: arm.yaml", "model: nope.yaml"),
         "arm: field 'model': model file 'nope.yaml' not found"),
        (CONFIG.replace("n_modes: 3,", "n_modes: 3, form: paper,"),
         "design: field 'form': form 'paper' is eq. (25) of the uniform link"),
        (CONFIG.replace('output: "right:w"', 'output: "right:q"'), "arm.output"),
        (CONFIG.replace("{kind: hub_pd}", "{kind: hub_pd, kp: 1.0}"),
         "feedback: field 'kd': give both kp and kd"),
    ]
    for text, expect in cases:
        (tmp_path / "bad.yaml").write_text(text)
        code = main(["feedforward", str(tmp_path / "bad.yaml"), "--out", str(tmp_path / "o")])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and expect in err[0], err
        assert "bad.yaml" in err[0] and not (tmp_path / "o").exists()


STRIP = """name: aluminium-strip
link: {length: 0.6, E: 70.0e9, G: 26.0e9, density: 2700, width: 0.03, height: 0.002}
reference: {kind: polynomial, smoothness: 3, distance: 0.3, duration: 0.25}
design: {n_modes: 4, form: paper, sampling_time: 0.00025, accuracy: 1.0e-6}
plant: {n_elements: 60}
feedback: {kp: 12.0, kd: 0.02}
methods: [steering, feedback]
simulation: {settle: 0.3}
convergence_modes: []
"""


def test_slender_strip_config_runs(tmp_path):
    """The repro feedforward_slender_strip.yaml (L/h = 300) used to exit 2 with 'fe: no
    rigid mode found'; it runs now (FE prototype, the paper's tip PD reported)."""
    (tmp_path / "strip.yaml").write_text(STRIP)
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-m", "flexdyn", "feedforward", str(tmp_path / "strip.yaml"),
                        "--out", str(tmp_path / "o"), "--json"], capture_output=True, text=True,
                       env=env, timeout=900)
    assert r.returncode == 0, r.stderr
    runs = {(d["method"], d["feedback"]): d for d in json.loads(r.stdout)}
    assert runs[("steering", None)]["rms_error"] < 1e-3
    assert runs[("feedback", "tip_pd")]["stable"] is False        # spectral radius 1.0022
