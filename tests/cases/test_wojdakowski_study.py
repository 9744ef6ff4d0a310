"""The study writer: tables with flexdyn beside the thesis, JSON and figures."""

import json

import pytest

from flexdyn.cases.wojdakowski_study import write_study
from flexdyn.io.output import OutputDir


def test_study_subset_writes_tables_json_figures(tmp_path):
    target = tmp_path / "study"
    lines = []
    with OutputDir(target) as out:
        study = write_study(out, cases=("P1",), progress=lines.append)
    (row,) = study["rows"]
    assert row["case"] == "P1" and row["thesis_t_final"] == 33.8
    assert row["final_error_rel"] < 1e-6
    text = (target / "tables.md").read_text()
    assert "| P1 | 33.7711" in text and "input shaping (ZV)" in text
    assert "wojdakowski-cases.md" not in text and "docs/sources.md" in text  # a file users have
    assert json.loads((target / "results.json").read_text())["p9"]["nonlinear_endpoint_miss_rad"] > 0.01
    assert (target / "figures" / "P1.png").exists()
    # one line per stage: the case, the baselines, P9
    assert [ln.split(":")[0] for ln in lines] == ["[1/3] P1", "[2/3] baselines", "[3/3] P9"]
    assert lines[0].startswith("[1/3] P1: t_f = 33.771111 s, optimal (")


def test_thesis_study_includes_p8():
    # docs/slew.md promises P1-P12: P8 (the nonlinear DGM solved directly) was missing
    from flexdyn.cases.wojdakowski_study import TABLE1_CASES, TABLE2_CASES

    assert "P8" in TABLE2_CASES
    assert set(TABLE1_CASES + TABLE2_CASES) | {"P9"} >= {f"P{k}" for k in range(1, 13)}


def test_slew_study_cli_prints_a_line_per_stage_and_no_casadi_warning(tmp_path, capfd):
    # P4's structured solves make CasADi warn "NLP is overconstrained" on stderr, which
    # used to appear between the progress lines (stderr here is not a terminal)
    from flexdyn.cli import main

    assert main(["slew-study", "thesis", "--out", str(tmp_path / "s"), "--cases", "P4,P8"]) == 0
    err = capfd.readouterr().err.splitlines()
    assert [ln.split(":")[1].strip() for ln in err] == ["[1/4] P4", "[2/4] P8",
                                                        "[3/4] baselines", "[4/4] P9"]
    assert all(ln.startswith("flexdyn slew-study: [") for ln in err)
    rows = json.loads((tmp_path / "s" / "results.json").read_text())["rows"]
    assert [r["case"] for r in rows] == ["P4", "P8"] and rows[1]["status"] == "optimal"
    assert rows[1]["verified_on"].startswith("design model")  # P8 is the nonlinear DGM itself


def test_slew_study_cli_unknown_case_is_one_line(tmp_path, capsys):
    from flexdyn.cli import main

    assert main(["slew-study", "thesis", "--out", str(tmp_path / "s"), "--cases", "P1,P99"]) == 2
    assert capsys.readouterr().err == (
        "flexdyn slew-study: error: --cases: unknown case 'P99'; known: P1, P2, P3, P4, P4e, "
        "P5, P5e, P6, P7, P8, P10, P11, P12\n")
    assert not (tmp_path / "s").exists()


@pytest.mark.slow
def test_slew_study_thesis_end_to_end(tmp_path, capsys):
    # `flexdyn slew-study thesis --out DIR`: every Table 1/2 case solved and verified
    # (1e-6 relative, independent propagation), thesis values beside ours, figures
    from flexdyn.cli import main
    from flexdyn.cases.wojdakowski_study import TABLE1_CASES, TABLE2_CASES

    out = tmp_path / "thesis"
    # (how long it takes is measured in bench/bench_slew.py, never asserted in a test)
    assert main(["slew-study", "thesis", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "CasADi" not in err and len(err.splitlines()) == len(TABLE1_CASES + TABLE2_CASES) + 2
    data = json.loads((out / "results.json").read_text())
    rows = {r["case"]: r for r in data["rows"]}
    assert set(rows) == set(TABLE1_CASES + TABLE2_CASES) and "P8" in rows
    for name, r in rows.items():
        assert r["status"].startswith("optimal"), name
        assert r["final_error_rel"] < 1e-6 and r["path_violation_rel"] < 1e-6, name
        assert (out / "figures" / f"{name}.png").exists()
    text = (out / "tables.md").read_text()
    assert "| P7 |" in text and "computed torque" in text
