"""``flexdyn feedforward`` as a user runs it: outputs, JSON, one-line errors, exit codes."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from flexdyn.feedforward.config import load_config

ROOT = Path(__file__).resolve().parents[2]

SMALL = """name: small
link: {length: 1.0, E: 200e6, G: 75e6, density: 7800, width: 0.01, height: 0.01,
       shear_coefficient: 0.85}
reference: {kind: polynomial, smoothness: 3, distance: 0.5, duration: 1.5}
design: {n_modes: 4, sampling_time: 0.005, epsilon: auto, accuracy: 1.0e-4}
plant: {n_elements: 20}
feedback: {kp: 0.55, kd: 0.001}
methods: [steering, feedback]
simulation: {settle: 1.0}
convergence_modes: []
"""


def run(*args):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "flexdyn", "feedforward", *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=600)


def test_small_run_writes_everything_and_json(tmp_path):
    cfg = tmp_path / "small.yaml"
    cfg.write_text(SMALL)
    out = tmp_path / "out"
    r = run(cfg, "--out", out, "--json")
    assert r.returncode == 0, r.stderr
    runs = json.loads(r.stdout)
    names = {(d["method"], d["feedback"]) for d in runs}
    assert names == {("steering", None), ("steering", "tip_pd"), ("feedback", "tip_pd")}
    for d in runs:
        assert {"rms_error", "peak_error", "pre_action_s", "peak_torque", "stable",
                "spectral_radius", "usable"} <= set(d)
        assert (d["stable"] is None) == (d["feedback"] is None)
    files = {p.name for p in out.iterdir()}
    assert {"report.txt", "metrics.csv", "results.json", "tracking.png", "validation.png",
            "zeros.png", "methods.png"} <= files
    ff = next(d for d in runs if d["method"] == "steering" and d["feedback"])
    fb = next(d for d in runs if d["method"] == "feedback")
    assert fb["rms_error"] > 10 * ff["rms_error"]


def run_inprocess(capsys, *args):
    from flexdyn.cli import main

    code = main(["feedforward", *map(str, args)])
    return code, capsys.readouterr()


@pytest.mark.parametrize("edit, exit_code, expect", [
    (("plant: {n_elements: 20}", "plant: {n_elements: 20, dampng_ratio: 0.01}"), 2,
     "plant: field 'dampng_ratio': unknown field; did you mean 'damping_ratio'?"),
    (("epsilon: auto", "epsilon: big"), 2, "design: field 'epsilon': must be a number or 'auto'"),
    (("smoothness: 3", "smoothness: 1"), 2, "reference: field 'smoothness'"),
    (("E: 200e6", "E: -1.0"), 2, "link: field 'E': must be > 0"),
    (("methods: [steering, feedback]", "methods: [steering, magic]"), 2, "methods"),
    (("epsilon: auto", "epsilon: 0.0"), 3, "zero-on-unit-circle"),
])
def test_errors_are_one_line_and_write_nothing(tmp_path, capsys, edit, exit_code, expect):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(SMALL.replace(*edit))
    out = tmp_path / "out"
    code, cap = run_inprocess(capsys, cfg, "--out", out)
    assert code == exit_code, cap.err
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and expect in lines[0]
    if exit_code == 2:
        assert str(cfg) in lines[0]
    assert not out.exists() and cap.out == ""


def test_error_from_the_shell_has_no_traceback(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(SMALL.replace("epsilon: auto", "epsilon: 0.0"))
    r = run(cfg, "--out", tmp_path / "out")
    assert r.returncode == 3 and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_not_a_mapping(tmp_path, capsys):
    cfg = tmp_path / "list.yaml"
    cfg.write_text("- 1\n- 2\n")
    code, cap = run_inprocess(capsys, cfg, "--out", tmp_path / "o")
    assert code == 2 and "must be a mapping" in cap.err


def test_bundled_example_is_valid():
    cfg = load_config(ROOT / "examples" / "macchelli_link.yaml")
    loops = {f.kind: f for f in cfg.feedback}
    assert cfg.design.n_modes == 4 and loops["tip_pd"].kp == 0.55 and loops["tip_pd"].kd == 0.001
    assert "hub_pd" in loops
    assert cfg.link.E == 200e6 and cfg.design.sampling_time == 0.005


def test_numerical_modules_do_not_import_matplotlib_or_control():
    code = ("import sys, flexdyn.feedforward.study, flexdyn.cli.cmd_feedforward; "
            "print('matplotlib' in sys.modules, 'control' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.stdout.split() == ["False", "False"], r.stderr
