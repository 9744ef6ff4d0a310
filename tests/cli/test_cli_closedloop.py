"""Closed-loop commands as a user runs them: eigenvalues, impulse, export-ss, sweep, run."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

MODEL = """name: closed-loop
boundary: {left: pinned, right: free}
elements:
  - {type: joint, to: ground, motor_inertia: 0.05, controller: {kp: 400, kd: 20}}
  - {type: beam, length: 0.5, EI: 10, mass_per_length: 1, kelvin_voigt: 0.002}
  - {type: mass, mass: 0.5, inertia: 0.01}
"""


def run(*args):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "flexdyn", *map(str, args)], capture_output=True,
                          text=True, env=env, timeout=600)


@pytest.fixture
def model(tmp_path):
    p = tmp_path / "cl.yaml"
    p.write_text(MODEL)
    return p


def test_eigenvalues_json(model):
    r = run("eigenvalues", model, "--region", "-60:1:-1:400", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["winding_number"] == len(d["eigenvalues"]) > 0
    im = [v[1] for v in d["eigenvalues"]]
    assert im == sorted(im)


def test_impulse_json_and_export(model, tmp_path):
    r = run("impulse", model, "--input", "right:V", "--output", "right:w", "--t-max", "2", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert {"t", "y", "error_estimate"} <= set(d) and len(d["t"]) == len(d["y"])
    out = tmp_path / "ss.npz"
    r = run("export-ss", model, "--modes", "3", "--input", "right:V", "--output", "right:w", out)
    assert r.returncode == 0, r.stderr
    z = np.load(out)
    assert z["A"].shape[0] == z["B"].shape[0] == z["C"].shape[1]


@pytest.mark.parametrize("args,needle", [
    (["eigenvalues", "{m}", "--region", "-1:-1:0:10"], "no area"),
    (["eigenvalues", "{m}", "--region", "-1:0:10"], "RE_MIN:RE_MAX:IM_MIN:IM_MAX"),
    (["sweep", "{m}", "--param", "elements[7].length=1:2:3", "--eigenvalues", "-10:1:-1:10"],
     "does not exist"),
    (["sweep", "{m}", "--param", "elements[1].length", "--eigenvalues", "-10:1:-1:10"],
     "PATH=START:STOP:N"),
])
def test_bad_input_exit_2(model, args, needle):
    r = run(*[a.format(m=model) for a in args])
    assert r.returncode == 2, r.stderr
    assert needle in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_malformed_controller_in_a_file(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text(MODEL.replace("controller: {kp: 400, kd: 20}",
                               "controller: {num: [1, 2, 3], den: [1, 1]}"))
    r = run("eigenvalues", p, "--region", "-10:1:-1:10")
    assert r.returncode == 2 and "improper transfer function" in r.stderr
    p.write_text(MODEL.replace("controller: {kp: 400, kd: 20}",
                               "controller: {num: [1], den: [1, -3]}"))
    r = run("eigenvalues", p, "--region", "-10:1:-1:10")
    assert r.returncode == 2 and "unstable denominator" in r.stderr


def test_sweep_writes_root_locus(model, tmp_path):
    out = tmp_path / "sw"
    r = run("sweep", model, "--param", "elements[0].controller.kd=5:40:3", "--eigenvalues",
            "-60:1:-1:400", "--workers", "1", "--out", out, "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert len(d["steps"]) == 3 and (out / "root_locus.png").exists()


@pytest.mark.slow
def test_run_book_examples(tmp_path):
    for name in ("book_arm_controlled", "book_arm_five"):
        out = tmp_path / name
        r = run("run", f"examples/{name}.yaml", "--out", out)
        assert r.returncode == 0, r.stderr
        assert (out / "report.md").exists() and (out / "impulse1.png").exists()
