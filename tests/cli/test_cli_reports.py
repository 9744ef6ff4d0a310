"""What the commands print and write: units, conventions, status on numerical trouble."""

import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

KV = ("name: kv\nboundary: {left: clamped, right: free}\nelements:\n"
      "  - {type: beam, length: 1.0, EI: 1.0, mass_per_length: 1.0, kelvin_voigt: 0.01}\n")
CANT = KV.replace(", kelvin_voigt: 0.01", "").replace("name: kv", "name: cant")
# an L-frame: two steel rods, 90 degrees apart (state planar_frame, inferred)
FRAME = ("name: L\nboundary: {left: clamped, right: free}\nelements:\n"
         "  - {type: beam, length: 1.0, section: {shape: circle, radius: 0.01}, "
         "material: {E: 2.0e11, G: 8.0e10, density: 7800}}\n"
         "  - {type: angle, angle_deg: 90}\n"
         "  - {type: beam, length: 1.0, section: {shape: circle, radius: 0.01}, "
         "material: {E: 2.0e11, G: 8.0e10, density: 7800}}\n"
         "analyses:\n  frequencies: {count: 3}\n")
LAMBDA = np.array([1.875104068711961, 4.694091132974175])


def run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "flexdyn", *map(str, args)], cwd=cwd,
                          env=dict(os.environ, MPLBACKEND="Agg"), capture_output=True,
                          text=True, timeout=300)


@pytest.fixture
def files(tmp_path):
    for name, text in (("kv.yaml", KV), ("cant.yaml", CANT), ("L.yaml", FRAME)):
        (tmp_path / name).write_text(text)
    return tmp_path


def test_eigenvalue_table_is_in_rad_per_s(files):
    """Kelvin-Voigt damping EI (1 + eta s): each mode obeys s^2 + eta w^2 s + w^2 = 0, so
    |s| = w_n = lambda_n^2 and Re s = -eta w_n^2 / 2 (closed form). Bug caught: a column
    labelled in one unit and printed in another (the table mixed 1/s, rad/s and Hz)."""
    r = run("eigenvalues", "kv.yaml", "--region", "-5:1:-1:30", cwd=files)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[1].split() == ["Re", "s", "[rad/s]", "Im", "s", "[rad/s]", "|s|", "[rad/s]",
                                "|s|", "[Hz]", "zeta", "mult"]
    rows = np.array([[float(v) for v in ln.split()[:4]] for ln in lines[2:4]])
    wn = LAMBDA ** 2
    np.testing.assert_allclose(rows[:, 2], wn, rtol=1e-7)
    np.testing.assert_allclose(rows[:, 0], -0.01 * wn ** 2 / 2, rtol=1e-7)
    np.testing.assert_allclose(rows[:, 3], wn / (2 * np.pi), rtol=1e-5)
    assert "rad/s" in lines[0] and "1/s" not in r.stdout


def test_unsafe_response_exits_3_with_a_json_status(files):
    """d8: an impulse response over 10000 s truncated at 165 rad/s (error estimate 8 % of
    the peak) exited 0 with a comment. Now: exit 3, one line, JSON status and no numbers."""
    r = run("impulse", "cant.yaml", "--input", "right:V", "--output", "right:w", "--t-max",
            "10000", "--json", cwd=files)
    assert r.returncode == 3
    d = json.loads(r.stdout)
    assert d["status"] == "unsafe" and d["units"] == "m/(N s)" and "t" not in d
    line, = r.stderr.strip().splitlines()
    assert line == (f"flexdyn impulse: numerical trouble: unsafe: {d['message']} (a shorter "
                    "--t-max or a larger --rtol may help)")
    assert d["message"].startswith("the impulse response is not trustworthy: truncation at "
                                   "165 rad/s")


def test_step_json_names_units(files):
    r = run("impulse", "cant.yaml", "--input", "right:V", "--output", "right:w", "--t-max",
            "1", "--step", "--json", cwd=files)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert (d["status"], d["units"], d["label"], d["kind"]) == ("ok", "m/N", "w[1] / V[1]",
                                                                "step")
    assert len(d["t"]) == len(d["y"]) == 2049 and d["t"][-1] == 1.0


def test_single_frequency_frf(files):
    r = run("frf", "cant.yaml", "--input", "right:V", "--output", "right:w", "--omega", "100",
            "--csv", cwd=files)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "# cant: H = w[1] / V[1] [m/N]" and len(lines) == 3
    b = 10.0
    ref = (np.sin(b) * np.cosh(b) - np.cos(b) * np.sinh(b)) / (b ** 3 * (1 + np.cos(b)
                                                                         * np.cosh(b)))
    w, re_h = (float(v) for v in lines[2].split(",")[:2])
    assert w == 100.0 and abs(re_h - ref) < 1e-10 * abs(ref)


def test_frame_report_and_table_state_their_own_conventions(files, tmp_path):
    """Bug caught: frame and spatial reports listed the straight arm's [w, psi, M, V]."""
    r = run("run", "L.yaml", "--out", "outL", cwd=files)
    assert r.returncode == 0, r.stderr
    report = (files / "outL" / "report.md").read_text()
    assert "State [u, w, psi, N, V, M]" in report and "[w, psi, M, V]" not in report
    r = run("modes", "L.yaml", "--mode", "1", "--points", "3", cwd=files)
    assert r.returncode == 0, r.stderr
    head = r.stdout.splitlines()[1].split()
    assert head == ["x", "[m]", "elem", "u", "[m]", "w", "[m]", "psi", "[rad]", "N", "[N]",
                    "V", "[N]", "M", "[N", "m]"]
    assert "normalized to max |w| = 1 m" in r.stdout.splitlines()[0]


def test_straight_arm_report_keeps_the_bending_conventions(files):
    r = run("run", "cant.yaml", "--out", "outc", cwd=files)
    assert r.returncode == 0, r.stderr
    report = (files / "outc" / "report.md").read_text()
    assert re.search(r"State \[w, psi, M, V\]: deflection w \(m, \+z\)", report)
    frf = json.loads((files / "outc" / "frf1.json").read_text())
    assert (frf["model"], frf["units"], frf["transfer_function"]) == ("cant", "m/N",
                                                                      "w[1] / V[1]")


def test_non_finite_frf_exits_3_with_a_status(files):
    """A response that is not a finite number (here: overflow past 1e166 rad/s) was
    printed as null in the JSON with exit 0."""
    r = run("frf", "cant.yaml", "--input", "right:V", "--output", "right:w", "--omega",
            "1:1e300:10", "--log", "--json", cwd=files)
    assert r.returncode == 3
    d = json.loads(r.stdout)
    assert d["status"] == "overflow" and d["units"] == "m/N" and "re" not in d
    assert r.stderr.strip().splitlines()[-1] == (
        "flexdyn frf: numerical trouble: overflow: " + d["message"]
        + " (use a lower --omega maximum)")
