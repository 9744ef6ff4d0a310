"""The study writer: tables with flexdyn beside the thesis, JSON and figures."""

import json

import pytest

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


@pytest.mark.slow
def test_slew_study_thesis_end_to_end(tmp_path, capsys):
    # `flexdyn slew-study thesis --out DIR`: every Table 1/2 case solved and verified
    # (1e-6 relative, independent propagation), thesis values beside ours, figures
    import time

    from flexdyn.cli import main
    from flexdyn.cases.wojdakowski_study import TABLE1_CASES, TABLE2_CASES

    out = tmp_path / "thesis"
    t0 = time.perf_counter()
    assert main(["slew-study", "thesis", "--out", str(out)]) == 0
    elapsed = time.perf_counter() - t0
    assert elapsed < 300  # ~70 s here on 2 cores
    data = json.loads((out / "results.json").read_text())
    rows = {r["case"]: r for r in data["rows"]}
    assert set(rows) == set(TABLE1_CASES + TABLE2_CASES)
    for name, r in rows.items():
        assert r["status"].startswith("optimal"), name
        assert r["final_error_rel"] < 1e-6 and r["path_violation_rel"] < 1e-6, name
        assert (out / "figures" / f"{name}.png").exists()
    text = (out / "tables.md").read_text()
    assert "| P7 |" in text and "computed torque" in text
