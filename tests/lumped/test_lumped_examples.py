"""The example script of examples/lumped runs and prints the §8.3.1 numbers (203.7 V)."""

import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_crane_design_example(tmp_path):
    png = tmp_path / "crane.png"
    r = subprocess.run([sys.executable, str(ROOT / "examples/lumped/crane_design.py"), "--plot",
                        str(png)], capture_output=True, text=True,
                       env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin"})
    assert r.returncode == 0, r.stderr
    assert "unlimited: peak voltage  -203.65 V" in r.stdout
    assert "rank 4 of 4" in r.stdout
    assert png.stat().st_size > 5000
