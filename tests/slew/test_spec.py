"""YAML problem files: the issue's form is accepted; bad input is one line, exit 2."""

import json

import numpy as np
import pytest

from flexdyn.cli import main
from flexdyn.errors import InputError
from flexdyn.slew.spec import load_problem

ISSUE_YAML = """\
dynamics: {type: mck, M: [[1,0],[0,1]], C: [[0,0],[0,0]], K: [[1,-1],[-1,1]], B: [[1],[0]]}
initial: {x: [0, 0], v: [0, 0]}
final:   {x: [1, 1], v: [0, 0]}
controls: {lower: [-1], upper: [1]}
objective: {time: 1.0, effort: 0.0}
path_constraints:
  - {on: x, row: [1, -1], lower: -0.3, upper: 0.3}
"""


def test_issue_yaml_is_accepted(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text(ISSUE_YAML)
    prob, method = load_problem(f)
    assert prob.n_states == 4 and prob.n_controls == 1
    (pc,) = prob.path
    np.testing.assert_allclose(pc.G, [[1, -1, 0, 0]])
    assert pc.lower[0] == -0.3 and pc.upper[0] == 0.3


@pytest.mark.parametrize("change, item, field", [
    ("controls: {lower: [-1], upper: [one]}", "controls", "upper"),
    ("controls: {lower: [-1, 0], upper: [1]}", "controls", "lower"),
    ("objective: {time: .nan, effort: 0}", "objective", "time"),
    ("objective: {time: 1.0, effort: 0, speed: 3}", "objective", "speed"),
])
def test_bad_field_is_one_line_naming_file_item_field(tmp_path, change, item, field):
    key = change.split(":")[0]
    lines = [ln for ln in ISSUE_YAML.splitlines() if not ln.startswith(key + ":")]
    f = tmp_path / "bad.yaml"
    f.write_text("\n".join(lines + [change]) + "\n")
    with pytest.raises(InputError) as info:
        load_problem(f)
    msg = str(info.value)
    assert "\n" not in msg and str(f) in msg and item in msg and field in msg


def test_bad_group_in_path_constraint(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(ISSUE_YAML.replace("on: x,", "on: y,"))
    with pytest.raises(InputError, match=r"path_constraints\[0\].*unknown quantity 'y'"):
        load_problem(f)


def test_cli_bad_input_exit_2_nothing_written(tmp_path, capsys):
    f = tmp_path / "bad.yaml"
    f.write_text(ISSUE_YAML.replace("upper: [1]", "upper: [stiff]"))
    out = tmp_path / "out"
    assert main(["slew", str(f), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not out.exists()


def test_cli_json_solves_and_verifies(tmp_path, capsys):
    f = tmp_path / "p.yaml"
    f.write_text(ISSUE_YAML.replace("path_constraints:\n  - {on: x, row: [1, -1], lower: -0.3, upper: 0.3}\n", "")
                 + "time: {guess: 4.0}\n")
    out = tmp_path / "out"
    assert main(["slew", str(f), "--json", "--out", str(out)]) == 0
    data = json.loads(capsys.readouterr().out)
    from flexdyn.slew.analytic import two_mass_bang_bang

    exact = two_mass_bang_bang(d=1.0).t_final
    assert abs(data["t_final"] - exact) / exact < 1e-6
    assert data["status"] == "optimal"
    assert data["verification"]["final_error_rel"] < 1e-6
    assert (out / "result.json").exists() and (out / "solution.png").exists()


def test_cli_infeasible_exit_3(tmp_path, capsys):
    f = tmp_path / "p.yaml"
    f.write_text(ISSUE_YAML.replace("lower: -0.3, upper: 0.3", "lower: 0.5, upper: 0.6"))
    assert main(["slew", str(f)]) == 3
    err = capsys.readouterr().err
    assert "infeasible" in err and "path_constraints[0]" in err
