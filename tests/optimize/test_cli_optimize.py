"""``flexdyn optimize`` as a user runs it: the JSON form, the written model, bad input,
infeasible studies, Pareto fronts."""

import json
import math
import os
import subprocess
import sys

import pytest
from scipy.optimize import brentq

TUBE = """name: tube
boundary: {left: clamped, right: free}
elements:
  - {type: beam, length: 1.0, section: {shape: tube, outer_radius: 0.05, wall: 0.005},
     material: {E: 70e9, G: 26e9, density: 2700}}
"""

STUDY = """model: tube.yaml
variables:
  - {path: "elements[0].section.outer_radius", lower: 0.005, upper: 0.1, start: 0.05}
links:
  - {path: "elements[0].section.wall", of: "elements[0].section.outer_radius", factor: 0.1}
objective: {minimize: mass}
constraints:
  - {frequency: 1, min: TARGET}
"""


def run(*args, cwd=None):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "flexdyn", *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=900, cwd=cwd)


def _r_star(target):
    """Closed form of the optimum radius (see test_cantilever_optima)."""
    b1 = brentq(lambda b: 1 + math.cos(b) * math.cosh(b), 1.0, 3.0, xtol=1e-15)
    return target / (b1**2 * math.sqrt(70e9 * (1 - 0.9**4) / (4 * 2700 * (1 - 0.9**2))))


@pytest.fixture
def study(tmp_path):
    (tmp_path / "tube.yaml").write_text(TUBE)
    p = tmp_path / "study.yaml"
    p.write_text(STUDY.replace("TARGET", "200.0"))
    return p


def test_json_form_written_model_and_report(study, tmp_path):
    out = tmp_path / "out"
    r = run("optimize", study, "--out", out, "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert list(d) == ["status", "variables", "objective", "constraints", "iterations"]
    assert d["status"] == "optimal" and isinstance(d["iterations"], int)
    assert list(d["variables"]) == ["elements[0].section.outer_radius"]
    (c,) = d["constraints"]
    assert list(c) == ["name", "value", "bound", "active", "multiplier", "certificate"]
    assert c["active"] is True and c["bound"] == 200.0 and c["multiplier"] > 0
    assert c["certificate"]["recheck"]["satisfied"] is True
    # progress per iteration on stderr
    assert sum(line.startswith("optimize:") for line in r.stderr.splitlines()) >= 3
    for name in ("optimal.yaml", "report.md", "convergence.png", "result.json", "history.json"):
        assert (out / name).exists(), name
    # the written model is a model file every command loads
    f = run("frequencies", out / "optimal.yaml", "--count", "2", "--json")
    assert f.returncode == 0, f.stderr
    assert json.loads(f.stdout)["omega"][0] == pytest.approx(200.0, rel=1e-8)
    assert run("modes", out / "optimal.yaml", "--mode", "1", "--json").returncode == 0
    assert abs(d["variables"]["elements[0].section.outer_radius"] / _r_star(200.0) - 1) < 1e-8


def test_infeasible_study_exits_3_with_the_most_violated_requirement(tmp_path):
    (tmp_path / "tube.yaml").write_text(TUBE)
    p = tmp_path / "study.yaml"
    p.write_text(STUDY.replace("TARGET", "5000.0"))       # needs r ~ 0.41 > upper 0.1
    out = tmp_path / "out"
    r = run("optimize", p, "--out", out, "--json", "--quiet")
    assert r.returncode == 3
    d = json.loads(r.stdout)
    assert d["status"] == "infeasible"
    assert "constraints[0]: frequency[1] >= 5000" in d["message"]
    # the least-violation design is at the upper bound: omega_1 there by the closed form
    assert d["variables"]["elements[0].section.outer_radius"] == pytest.approx(0.1, rel=1e-9)
    assert d["constraints"][0]["value"] == pytest.approx(200.0 * 0.1 / _r_star(200.0),
                                                         rel=1e-9)
    assert not out.exists()                                # not a design
    assert r.stderr.strip().splitlines()[-1].startswith(
        "flexdyn optimize: numerical trouble: infeasible: no design within the bounds meets "
        "every requirement: the least-violation design found still violates "
        "'constraints[0]: frequency[1] >= 5000'")


BAD = [
    ("variables:\n  - {path: 'elements[0].section.outer_radius', lower: 0.005, upper: 0.1, "
     "strat: 0.05}\n", "variables[0]: field 'strat': unknown field"),
    ("variables:\n  - {path: 'elements[0].section.radius', lower: 0.005, upper: 0.1}\n",
     "variables[0]: field 'path': the path 'elements[0].section.radius' does not exist: "
     "elements[0].section has no field 'radius'"),
    ("variables:\n  - {path: 'elements[0].section.outer_radius', lower: 0.2, upper: 0.1}\n",
     "variables[0]: field 'lower': lower (0.2) must be below upper (0.1)"),
    ("variables:\n  - {path: 'elements[0].section.outer_radius', lower: 0.005, upper: 0.1}\n"
     "constraints:\n  - {frequency: 1, min: '200'}\n",
     "constraints[0]: field 'min': must be a finite number (got '200')"),
    ("variables:\n  - {path: 'elements[0].section.outer_radius', lower: 0.005, upper: 0.1}\n"
     "constraints:\n  - {eigenvalues: {region: '-400:10:3000'}, min_damping_ratio: 0.5}\n",
     "constraints[0]: field 'eigenvalues.region': expected RE_MIN:RE_MAX:IM_MIN:IM_MAX, got "
     "'-400:10:3000'"),
    ("variables:\n  - {path: 'elements[0].material', lower: 0.005, upper: 0.1}\n",
     "variables[0]: field 'path': the path 'elements[0].material' names dict , not a number"),
]


@pytest.mark.parametrize("body, message", BAD)
def test_bad_study_is_one_line_exit_2(tmp_path, body, message):
    (tmp_path / "tube.yaml").write_text(TUBE)
    p = tmp_path / "study.yaml"
    p.write_text("model: tube.yaml\nobjective: {minimize: mass}\n" + body)
    r = run("optimize", p, "--out", tmp_path / "out")
    assert r.returncode == 2
    assert r.stderr == f"flexdyn optimize: error: {p}: {message}\n"
    assert not (tmp_path / "out").exists()


def test_anchored_fields_are_one_field_unless_separated(tmp_path):
    """The Book arm shares one tube section (a YAML anchor) between its four tubes."""
    model = os.path.join(os.path.dirname(__file__), "..", "..", "examples",
                         "book_arm_controlled.yaml")
    p = tmp_path / "study.yaml"
    body = (f"model: {os.path.abspath(model)}\nobjective: {{minimize: mass}}\nvariables:\n"
            "  - {path: 'elements[1].section.outer_radius', lower: 0.02, upper: 0.1}\n"
            "  - {path: 'elements[5].section.outer_radius', lower: 0.02, upper: 0.1}\n")
    p.write_text(body)
    r = run("optimize", p, "--out", tmp_path / "out")
    assert r.returncode == 2
    assert r.stderr == (f"flexdyn optimize: error: {p}: variables[1]: field 'path': "
                        "'elements[5].section.outer_radius' is the same model field as "
                        "'elements[1].section.outer_radius' (a YAML anchor shares it; set "
                        "anchors: separate to make the elements independent)\n")
    from flexdyn.optimize import load_study

    p.write_text(body + "anchors: separate\n")
    ch = load_study(p).design.chain([0.03, 0.07])
    ei = {r: 70e9 * math.pi * (r**4 - (r - 0.004) ** 4) / 4 for r in (0.03, 0.05, 0.07)}
    assert [ch.elements[i].EI / ei[r] - 1 for i, r in ((1, 0.03), (3, 0.05), (5, 0.07),
                                                        (7, 0.05))] == pytest.approx(
        [0.0] * 4, abs=1e-14)
    # one variable with the anchor shared: every tube changes, as in `flexdyn sweep`
    p.write_text(body.rsplit("  - {path: 'elements[5]", 1)[0])
    ch = load_study(p).design.chain([0.03])
    assert [ch.elements[i].EI / ei[0.03] - 1 for i in (1, 3, 5, 7)] == pytest.approx(
        [0.0] * 4, abs=1e-14)


def test_pareto_front_on_two_processes(study, tmp_path):
    out = tmp_path / "front"
    r = run("optimize", study, "--out", out, "--pareto", "constraints[0].min=100:300:3",
            "--workers", "2", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert [p["value"] for p in d["points"]] == [100.0, 200.0, 300.0]
    for p in d["points"]:
        assert p["status"] == "optimal"
        rad = p["variables"]["elements[0].section.outer_radius"]
        assert abs(rad / _r_star(p["value"]) - 1) < 1e-8
    assert (out / "pareto.png").exists() and (out / "points" / "002" / "optimal.yaml").exists()


def test_pareto_front_on_a_dask_local_cluster(study):
    distributed = pytest.importorskip("distributed")
    from flexdyn.optimize.pareto import pareto_front

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        front = pareto_front(study, path="constraints[0].min", values=[150.0, 250.0],
                             scheduler=client, progress=False)
    for p in front.points:
        assert p["status"] == "optimal"
        assert abs(p["variables"]["elements[0].section.outer_radius"] / _r_star(p["value"])
                   - 1) < 1e-8
