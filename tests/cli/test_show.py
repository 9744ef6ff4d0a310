"""``flexdyn show``: the geometry preview as a user runs it.

Bug caught: an example model the preview cannot draw; JSON that does not match the
layout; a bad file that gives a traceback instead of one line and exit status 2; a
``flexdyn run`` report without its geometry figure.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from flexdyn.cli import main
from flexdyn.io.yamlio import load_yaml
from flexdyn.model import load_model
from flexdyn.model.files import file_kind
from flexdyn.model.layout import chain_layout

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml")) + \
    sorted((ROOT / "examples" / "structures").glob("*.yaml"))
CHAIN_MODELS = [p for p in EXAMPLES if file_kind(load_yaml(p)) == "chain"]
STRUCTURES = [p for p in EXAMPLES if file_kind(load_yaml(p)) == "structure"]
OTHER_FILES = [p for p in EXAMPLES if p not in CHAIN_MODELS and p not in STRUCTURES]


def run(*args, cwd=None):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "flexdyn", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, env=env, timeout=120)


def test_the_examples_are_classified():
    names = {p.name for p in CHAIN_MODELS}
    assert {"book_arm.yaml", "two_link_arm_90.yaml", "spatial_arm.yaml",
            "angle_sign.yaml"} <= names
    assert {"book_arm_slew.yaml", "book_arm_optimize.yaml"} <= {p.name for p in OTHER_FILES}


@pytest.mark.parametrize("path", CHAIN_MODELS + STRUCTURES, ids=lambda p: p.name)
def test_show_draws_every_example_model(path, tmp_path, capsys):
    png = tmp_path / f"{path.stem}.png"
    assert main(["show", str(path), "--plot", str(png)]) == 0
    assert png.exists() and png.stat().st_size > 5000
    out = capsys.readouterr().out
    lay = load_model(path).layout()
    assert out.splitlines()[0].startswith(f"# {lay.name} ({lay.state}): {len(lay.nodes)} nodes")
    for n in lay.nodes:
        assert any(line.split()[0] == n.name for line in out.splitlines()[1:] if line.strip())


def test_structure_layout_positions(capsys):
    """The two-bay portal: columns of 3 m at x = 0, 4, 8 (direction 90: +z), beams of 4 m."""
    assert {p.name for p in STRUCTURES} >= {"tri_spacecraft.yaml", "two_bay_portal.yaml",
                                           "triangle.yaml"}
    path = ROOT / "examples" / "structures" / "two_bay_portal.yaml"
    assert main(["show", str(path), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    pos = {n["name"]: n["position"] for n in d["nodes"]}
    assert pos["top3"] == pytest.approx([8.0, 0.0, 3.0], abs=1e-14)
    assert pos["top2"] == pytest.approx([4.0, 0.0, 3.0], abs=1e-14)
    assert sorted(s["node"] for s in d["supports"]) == ["base1", "base2", "base3"]


def test_json_parses_and_matches_the_layout(capsys):
    path = ROOT / "examples" / "angle_sign.yaml"
    assert main(["show", str(path), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d == json.loads(json.dumps(chain_layout(load_model(path)).to_dict()))
    tip = next(n for n in d["nodes"] if n["name"] == "right")["position"]
    # closed form: 1 + 2 cos 30 along x, back on z = 0 after +30 and -60 degree turns
    assert tip == pytest.approx([1 + 2 * 3**0.5 / 2, 0.0, 0.0], abs=1e-14)
    assert [m["direction_deg"] for m in d["members"]] == pytest.approx([0.0, -30.0, 30.0])


def test_table_of_the_L_arm(capsys):
    assert main(["show", str(ROOT / "examples" / "two_link_arm_90.yaml")]) == 0
    rows = {line.split()[0]: line.split() for line in capsys.readouterr().out.splitlines()
            if line.strip()}
    assert [float(v) for v in rows["right"][1:4]] == [0.6, 0.0, -0.5]
    assert rows["0"][4:] == ["[clamped]", "left", "end"]
    member = next(line for line in rows.values() if line[:2] == ["elements[5]", "beam"])
    assert member[2:6] == ["5", "6", "0.5", "-90"]


def test_bad_model_file_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nboundary: {left: clamped, right: free}\nelements:\n"
                   "  - {type: beam, length: 1.0, EI: -1.0, mass_per_length: 1.0}\n")
    r = run("show", bad, "--plot", tmp_path / "g.png")
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert r.stderr.startswith("flexdyn show: error: ")
    assert f"{bad}: elements[0] (beam): field 'EI': must be > 0" in r.stderr
    assert not (tmp_path / "g.png").exists()


def test_not_a_model_and_bad_plot_path_one_line_exit_2(tmp_path):
    spec = ROOT / "examples" / "book_arm_slew.yaml"
    r = run("show", spec)
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert f"{spec}: is not a model file" in r.stderr
    r = run("show", ROOT / "examples" / "book_arm.yaml", "--plot", "/nonexistent/g.png")
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "--plot: the folder '/nonexistent' does not exist" in r.stderr


def test_run_report_has_the_geometry(tmp_path):
    model = tmp_path / "L.yaml"
    model.write_text("name: L\nstate: planar_frame\nboundary: {left: clamped, right: free}\n"
                     "elements:\n  - {type: beam, length: 1, EI: 1, EA: 100, mass_per_length: 1}\n"
                     "  - {type: angle, angle_deg: 90}\n"
                     "  - {type: beam, length: 1, EI: 1, EA: 100, mass_per_length: 1}\n"
                     "analyses: {frequencies: {count: 2}}\n")
    r = run("run", model, "--out", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out" / "geometry.png").stat().st_size > 5000
    report = (tmp_path / "out" / "report.md").read_text()
    assert "![geometry](geometry.png)" in report
    assert "| elements[2] beam | 2 | right | 1 | -90 |" in report
