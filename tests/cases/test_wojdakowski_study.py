"""The study writer: tables with flexdyn beside the thesis, JSON and figures."""

import json

from flexdyn.cases.wojdakowski_study import write_study
from flexdyn.io.output import OutputDir


def test_study_subset_writes_tables_json_figures(tmp_path):
    target = tmp_path / "study"
    with OutputDir(target) as out:
        study = write_study(out, cases=("P1",))
    (row,) = study["rows"]
    assert row["case"] == "P1" and row["thesis_t_final"] == 33.8
    assert row["final_error_rel"] < 1e-6
    text = (target / "tables.md").read_text()
    assert "| P1 | 33.7711" in text and "input shaping (ZV)" in text
    assert json.loads((target / "results.json").read_text())["p9"]["nonlinear_endpoint_miss_rad"] > 0.01
    assert (target / "figures" / "P1.png").exists()
