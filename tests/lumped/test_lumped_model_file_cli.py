"""Model files and ``flexdyn lumped``: one-line errors, exit codes, exact JSON keys."""

import json
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flexdyn.cli import main
from flexdyn.errors import InputError
from flexdyn.lumped import load_mck, modal_analysis


def write(tmp_path, text, name="m.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("text, field", [
    ("M: [[1]]\nKk: [[1]]\n", "Kk"),                          # typo
    ("M: [[1, 0]]\nK: [[1]]\n", "M"),                          # not square
    ("M: [[1, 0], [0, 1]]\nK: [[1]]\n", "K"),                  # mismatched
    ("M: [[1]]\nK: [[.nan]]\n", "K"),                          # NaN
    ("M: [[1]]\nK: [[stiff]]\n", "K[0][0]"),                   # a string
    ("M: [[1]]\n", "M"),                                       # missing K
    ("chain: {masses: [1, 1], springs: [1]}\n", "springs"),    # wrong count
    ("chain: {masses: [1, -1], springs: [1, 1]}\n", "masses"),  # negative mass
    ("M: [[1, 0], [0, 1]]\nK: [[2, -1], [-1, 1]]\nB: [[1, 0, 0]]\n", "B"),
])
def test_bad_model_files_give_one_line_naming_file_and_field(tmp_path, text, field):
    p = write(tmp_path, text)
    with pytest.raises(InputError) as info:
        load_mck(p)
    msg = str(info.value)
    assert "\n" not in msg and str(p) in msg
    assert f"'{field}'" in msg or field in msg


def test_yaml_1_2_numbers_and_chain(tmp_path):
    p = write(tmp_path, "chain: {masses: [1e0, 1.0e0], springs: [2e0, 1], ends: fixed-free}\n")
    s = load_mck(p)
    assert_allclose(s.K, [[3, -1], [-1, 1]])


def test_cli_json_is_exactly_the_documented_document(tmp_path, capsys):
    p = write(tmp_path, "M: [[1, 0], [0, 1]]\nK: [[2, -1], [-1, 1]]\nC: [[0.2, -0.1], "
                        "[-0.1, 0.1]]\n")
    assert main(["lumped", str(p), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert list(doc) == ["omega", "eigenvalues", "zeta"]
    r = modal_analysis(load_mck(p))
    assert_allclose(doc["omega"], np.sqrt((3 - np.sqrt(5.0) * np.array([1, -1])) / 2),
                    rtol=1e-12)
    assert_allclose(doc["zeta"], r.zeta, rtol=1e-12)
    assert all(len(e) == 2 for e in doc["eigenvalues"]) and len(doc["eigenvalues"]) == 4
    assert not (tmp_path / "out").exists()


def test_cli_bad_input_exit_2_nothing_written(tmp_path):
    p = write(tmp_path, "M: [[1]]\nK: [[1, 2]]\n")
    out = tmp_path / "figs"
    r = subprocess.run([sys.executable, "-m", "flexdyn", "lumped", str(p), "--out", str(out)],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert "field 'K'" in r.stderr
    assert not out.exists()


def test_cli_writes_figures(tmp_path, capsys):
    p = write(tmp_path, "chain: {masses: [1, 1, 1], springs: [1, 1, 1]}\n", "three.yaml")
    out = tmp_path / "figs"
    assert main(["lumped", str(p), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "mode shapes" in text
    assert (out / "frf.png").stat().st_size > 1000 and (out / "modes.png").exists()
    assert json.loads((out / "modal.json").read_text())["omega"][0] > 0


def test_lumped_cli_does_not_import_heavy_libraries(tmp_path):
    p = write(tmp_path, "M: [[1]]\nK: [[4]]\n")
    code = ("import sys; from flexdyn.cli import main; main(['lumped', %r, '--json']); "
            "bad = [m for m in ('control', 'sympy', 'matplotlib') if m in sys.modules]; "
            "print('HEAVY', bad)" % str(p))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "HEAVY []" in r.stdout
