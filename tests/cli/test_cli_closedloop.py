"""Closed-loop commands as a user runs them: eigenvalues, impulse, export-ss, sweep, run.

Reference: an independent finite-element model of the same arm (tests/cli/fe_closed_loop.py:
PD base joint, Kelvin-Voigt beam, tip mass; 40 Hermite elements, eigenvalues converged to
about 3e-9 relative, measured by halving the mesh). Each test compares what the command
prints or writes with it, so a wrong eigenvalue, response or exported model fails.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
import fe_closed_loop as fe  # noqa: E402

MODEL = """name: closed-loop
boundary: {left: pinned, right: free}
elements:
  - {type: joint, to: ground, motor_inertia: 0.05, controller: {kp: 400, kd: 20}}
  - {type: beam, length: 0.5, EI: 10, mass_per_length: 1, kelvin_voigt: 0.002}
  - {type: mass, mass: 0.5, inertia: 0.01}
"""
REGION = (-60.0, 1.0, -1.0, 400.0)


def run(*args, cwd=None):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "flexdyn", *map(str, args)], capture_output=True,
                          text=True, env=env, timeout=600, cwd=cwd)


@pytest.fixture
def model(tmp_path):
    p = tmp_path / "cl.yaml"
    p.write_text(MODEL)
    return p


def _fe_in_region(region=REGION, **kw):
    e = fe.eigenvalues(**kw)
    e = e[np.isfinite(e)]
    x0, x1, y0, y1 = region
    e = e[(e.real > x0) & (e.real < x1) & (e.imag > y0) & (e.imag < y1)]
    return e[np.lexsort((e.real, e.imag))]


def _compare(ours, ref, rtol=1e-7):
    ours = np.asarray(ours, complex)
    assert ours.size == ref.size, (ours, ref)
    ours = ours[np.lexsort((ours.real, ours.imag))]
    np.testing.assert_allclose(ours, ref, rtol=rtol, atol=rtol * np.abs(ref).max())


def test_eigenvalues_json_against_finite_elements(model):
    r = run("eigenvalues", model, "--region", "{}:{}:{}:{}".format(*REGION), "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    ours = [complex(*v) for v in d["eigenvalues"]]
    assert d["winding_number"] == len(ours) == 3 and d["multiplicity"] == [1, 1, 1]
    _compare(ours, _fe_in_region())


def test_impulse_response_against_finite_elements(model):
    """h(t) of the tip deflection to a tip impulse, against the FE model's modal sum
    (all 160 FE modes; the heavily damped high ones have decayed for t >= 0.05 s)."""
    r = run("impulse", model, "--input", "right:V", "--output", "right:w", "--t-max", "2",
            "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["status"] == "ok" and d["units"] == "m/(N s)"
    K, C, M = fe.matrices()
    n = K.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    b = np.zeros(2 * n)
    b[n:] = np.linalg.solve(M, np.eye(n)[-2])       # unit tip force
    lam, V = np.linalg.eig(A)
    coef = np.linalg.solve(V, b)
    t = np.array(d["t"])
    keep = t >= 0.05
    ref = np.real((np.exp(np.outer(t[keep], lam)) * (V[n - 2] * coef)).sum(axis=1))
    y = np.array(d["y"])[keep]
    assert np.abs(y - ref).max() <= d["error_estimate"] + 1e-6 * np.abs(ref).max()


def test_export_ss_against_finite_elements(model, tmp_path):
    """The exported 3-mode model: its poles are the three lowest eigenvalues, and with
    the static correction D its response below the first mode matches the exact one."""
    out = tmp_path / "ss.npz"
    r = run("export-ss", model, "--modes", "3", "--input", "right:V", "--output", "right:w",
            out)
    assert r.returncode == 0, r.stderr
    z = np.load(out)
    A, B, C, D = z["A"], z["B"], z["C"], z["D"]
    poles = np.linalg.eigvals(A)
    _compare(poles[poles.imag >= 0], _fe_in_region())
    for w in (0.5, 3.0):
        s = 1j * w
        H = (C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + D)[0, 0]
        np.testing.assert_allclose(H, fe.tip_receptance(s)[0], rtol=1e-4)


def test_sweep_against_finite_elements_and_root_locus(model, tmp_path):
    out = tmp_path / "sw"
    r = run("sweep", model, "--param", "elements[0].controller.kd=5:40:3", "--eigenvalues",
            "{}:{}:{}:{}".format(*REGION), "--workers", "1", "--out", out, "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert [s["value"] for s in d["steps"]] == [5.0, 22.5, 40.0]
    for step in d["steps"]:
        ours = [complex(*v) for v in step["eigenvalues"]]
        _compare(ours, _fe_in_region(kd=step["value"]))
    # the loci hold every upper-half-plane eigenvalue once, each step to the next nearby
    n_upper = sum(sum(1 for v in s["eigenvalues"] if v[1] >= 0) for s in d["steps"])
    assert sum(p is not None for locus in d["loci"] for p in locus) == n_upper
    for locus in d["loci"]:
        pts = np.array([complex(*p) for p in locus if p is not None])
        assert np.all(np.abs(np.diff(pts)) < 0.5 * np.abs(pts[:-1]))
    assert (out / "root_locus.png").stat().st_size > 1000
    assert json.loads((out / "sweep.json").read_text()) == d


@pytest.mark.parametrize("args,line", [
    (["eigenvalues", "cl.yaml", "--region", "-1:-1:0:10"],
     "flexdyn eigenvalues: error: --region: the region '-1:-1:0:10' has no area (need RE_MIN "
     "< RE_MAX and IM_MIN < IM_MAX)"),
    (["eigenvalues", "cl.yaml", "--region", "-1:0:10"],
     "flexdyn eigenvalues: error: --region: expected RE_MIN:RE_MAX:IM_MIN:IM_MAX, got '-1:0:10'"),
    (["sweep", "cl.yaml", "--param", "elements[7].length=1:2:3", "--eigenvalues", "-10:1:-1:10"],
     "flexdyn sweep: error: --param: the path 'elements[7].length' does not exist: elements "
     "has no item [7]"),
    (["sweep", "cl.yaml", "--param", "elements[1].length", "--eigenvalues", "-10:1:-1:10"],
     "flexdyn sweep: error: --param: expected PATH=START:STOP:N, got 'elements[1].length'"),
])
def test_bad_input_exit_2(model, args, line):
    r = run(*args, cwd=model.parent)
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip().splitlines() == [line]


@pytest.mark.parametrize("controller,line", [
    ("{num: [1, 2, 3], den: [1, 1]}",
     "flexdyn eigenvalues: error: bad.yaml: elements[0] (joint): field 'controller.num': "
     "improper transfer function: numerator degree 2 exceeds denominator degree 1"),
    ("{num: [1], den: [1, -3]}",
     "flexdyn eigenvalues: error: bad.yaml: elements[0] (joint): field 'controller.den': "
     "unstable denominator: pole(s) 3 in the right half plane (set allow_unstable: true to "
     "accept)"),
])
def test_malformed_controller_in_a_file(tmp_path, controller, line):
    p = tmp_path / "bad.yaml"
    p.write_text(MODEL.replace("controller: {kp: 400, kd: 20}", f"controller: {controller}"))
    r = run("eigenvalues", "bad.yaml", "--region", "-10:1:-1:10", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [line]


@pytest.mark.slow
def test_run_book_examples(tmp_path):
    for name in ("book_arm_controlled", "book_arm_five"):
        out = tmp_path / name
        r = run("run", f"examples/{name}.yaml", "--out", out,
                cwd=Path(__file__).resolve().parents[2])
        assert r.returncode == 0, r.stderr
        assert (out / "report.md").exists() and (out / "impulse1.png").exists()
