"""``flexdyn arm-study``: the Book arm end to end (issue 11, item 6) and its input errors."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_book_study_runs_from_one_command_and_reports_the_exact_arm(tmp_path):
    """Eigenvalues, the 90 degree slew verified on the exact arm, the feed-forward with a
    stable hub loop on the exact arm: one command, one report with the numbers."""
    env = dict(os.environ, MPLBACKEND="Agg")
    out = tmp_path / "book"
    r = subprocess.run([sys.executable, "-m", "flexdyn", "arm-study",
                        str(ROOT / "examples" / "book_arm_slew.yaml"), "--out", str(out)],
                       capture_output=True, text=True, env=env, timeout=1800)
    assert r.returncode == 0, r.stderr
    report = (out / "report.md").read_text()
    for key in ("Closed-loop eigenvalues", "winding number 4", "verified on the exact arm",
                "exact arm (exact transfer function", "path 'elastic part of tip'",
                "hub_pd", "closed-loop spectral radius", "stable"):
        assert key in report, key
    assert {"report.md", "study.json", "eigenvalues.png", "slew.png",
            "feedforward_tracking.png"} <= {p.name for p in out.iterdir()}
    import json

    d = json.loads((out / "study.json").read_text())
    assert d["slew"]["status"].startswith("optimal")
    loops = d["feedforward"]["design"]["loops"]
    assert loops["hub_pd"]["stable"]
    m = {(x["method"], x["feedback"]): x for x in d["feedforward"]["methods"]}
    assert m[("feedback", "hub_pd")]["rms_error"] >= 10 * m[("steering", "hub_pd")]["rms_error"]


def test_study_file_errors(tmp_path, capsys):
    from flexdyn.cli import main

    cases = [("name: s\n", "field 'model'", "model: is required"),
             ("model: nope.yaml\n", "model", "model file 'nope.yaml' not found"),
             (f"model: {ROOT / 'examples' / 'book_arm.yaml'}\nslews: {{}}\n", None,
              "unknown field 'slews'"),
             (f"model: {ROOT / 'examples' / 'book_arm.yaml'}\neigenvalues: {{region: '1:2'}}\n",
              None, "eigenvalues: field 'region': expected RE_MIN:RE_MAX:IM_MIN:IM_MAX")]
    for text, _, expect in cases:
        (tmp_path / "s.yaml").write_text(text)
        code = main(["arm-study", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "o")])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and expect in err[0], err
        assert not (tmp_path / "o").exists()
