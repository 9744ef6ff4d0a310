"""The command line as a user runs it: JSON outputs, exit codes, one-line errors."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
CANTILEVER = "name: cantilever\nboundary: {left: clamped, right: free}\n" \
             "elements:\n  - {type: beam, length: 1, EI: 1, mass_per_length: 1}\n"


def run(*args, cwd=None):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "flexdyn", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=300)


@pytest.fixture
def cantilever(tmp_path):
    p = tmp_path / "cantilever.yaml"
    p.write_text(CANTILEVER)
    return p


def test_frequencies_json_acceptance(cantilever):
    t = time.perf_counter()
    r = run("frequencies", cantilever, "--count", 100, "--json")
    elapsed = time.perf_counter() - t
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    lam = np.sqrt(d["omega"])
    assert len(lam) == 100 and d["rigid_body_modes"] == 0
    np.testing.assert_allclose(lam[:3], [1.875104068711961, 4.694091132974175, 7.854757438237613],
                               rtol=1e-10)
    np.testing.assert_allclose(d["hz"], np.array(d["omega"]) / (2 * np.pi))
    print(f"frequencies --count 100: {elapsed:.2f} s")   # measured in bench/, not asserted


def test_frf_json(cantilever):
    r = run("frf", cantilever, "--input", "right:V", "--output", "right:w", "--omega",
            "0.001:10:5", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert set(d) == {"model", "transfer_function", "input", "output", "units", "omega_units",
                      "omega", "re", "im"}
    assert (d["model"], d["transfer_function"], d["units"]) == ("cantilever", "w[1] / V[1]",
                                                                "m/N")
    assert abs(d["re"][0] - 1 / 3) < 1e-6          # static tip compliance L^3 / 3EI


def test_modes_and_run(cantilever, tmp_path):
    r = run("modes", cantilever, "--mode", 2, "--points", 5, "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert len(d["x"]) == 5 and abs(d["omega"] - 22.0344915646667) < 1e-9
    out = tmp_path / "out"
    r = run("run", cantilever, "--out", out)
    assert r.returncode == 0, r.stderr
    assert (out / "report.md").exists() and (out / "modes.png").exists()
    assert (out / "frf1_bode.png").stat().st_size > 1000


@pytest.mark.parametrize("args,line", [
    (["frf", "{m}", "--input", "rihgt:V", "--output", "right:w", "--omega", "1:2:3"],
     "flexdyn frf: error: --input: station 'rihgt' is not an integer 0..1, 'left' or 'right'"),
    (["frf", "{m}", "--input", "right", "--output", "right:w", "--omega", "1:2:3"],
     "flexdyn frf: error: --input: expected STATION:V|M (e.g. right:V), got 'right'"),
    (["frf", "{m}", "--input", "7:V", "--output", "right:w", "--omega", "1:2:3"],
     "flexdyn frf: error: --input: station 7 is out of range 0..1 (the chain has 1 elements)"),
    (["frf", "{m}", "--input", "right:V", "--output", "right:w", "--omega", "1:2"],
     "flexdyn frf: error: --omega: expected MIN:MAX:POINTS, got '1:2'"),
    (["frequencies", "{m}", "--count", "0"],
     "flexdyn frequencies: error: argument --count: expected a positive integer, got '0'"),
    (["frequencies", "{m}"],
     "flexdyn frequencies: error: one of the arguments --count --omega-max is required"),
    (["frequencies", "/nonexistent.yaml", "--count", "3"],
     "flexdyn frequencies: error: /nonexistent.yaml: file not found"),
])
def test_bad_arguments_exit_2_one_line(cantilever, args, line):
    r = run(*[a.format(m=cantilever.name) for a in args], cwd=cantilever.parent)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [line]


def test_bad_model_exit_2_and_nothing_written(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(CANTILEVER.replace("EI: 1", "EI: -1"))
    out = tmp_path / "out"
    r = run("run", bad, "--out", out)
    assert r.returncode == 2
    assert "bad.yaml: elements[0] (beam): field 'EI': must be > 0" in r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists()
