"""The Book (1976) design study as an optimization (examples/book_arm_optimize.yaml).

The optimum is re-checked here by analyses called directly on the written model file (not
through the optimizer's code): the certified closed-loop eigenvalues in the region, the
certified free frequencies of the structure built by hand (joint removed, damping
stripped), and the exact static deflection.
"""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from flexdyn.analysis.eigenvalues import eigenvalues
from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.analysis.frf import frequency_response
from flexdyn.io.yamlio import loads_yaml
from flexdyn.model.files import chain_from_dict

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / "examples" / "book_arm_optimize.yaml"


def _free_structure(data):
    """The arm with the base joint free and no damping, built independently."""
    d = json.loads(json.dumps(data))
    d.pop("analyses", None)
    d["elements"] = [{k: v for k, v in e.items() if k != "kelvin_voigt"}
                     for e in d["elements"] if e["type"] != "joint"]
    return chain_from_dict(d)


def _check_requirements(text):
    data = loads_yaml(text)
    chain = chain_from_dict(data)
    region = (-600.0, 10.0, -1.0, 251.3)
    ev = eigenvalues(chain, region=region)
    assert ev.winding_number == len(ev.values) >= 2
    for z in ev.values:
        assert -z.real / abs(z) >= 0.5 - 1e-9
        assert abs(z) >= 62.83 * (1 - 1e-9)
    f = natural_frequencies(_free_structure(data), count=1)
    assert f.rigid_body_modes == 1 and f.omega[0] >= 251.3
    h = frequency_response(chain, input="right:V", output="right:w", omega=[0.0]).response[0]
    assert abs(h) * 98.1 <= 1e-3 * (1 + 1e-9)
    for i in (1, 5):
        sec = data["elements"][i]["section"]
        assert sec["wall"] >= 0.05 * sec["outer_radius"] * (1 - 1e-9)
    return data


def test_book_optimum_meets_every_requirement_by_independent_analyses():
    from flexdyn.optimize import load_study, optimize

    res = optimize(load_study(STUDY))
    assert res.status == "optimal" and res.recheck_ok
    assert all(c["certificate"]["recheck"]["satisfied"] for c in res.constraints)
    data = _check_requirements(res.model_yaml())
    # the links hold in the written file: each link's tubes are equal
    els = data["elements"]
    assert els[3]["section"] == els[1]["section"] and els[7]["section"] == els[5]["section"]
    # lighter than the paper's chosen design (r = 0.05 m, wall 4 mm)
    assert res.objective < res.start["objective"]
    assert res.kkt_residual < 1e-4
    active = {c["name"] for c in res.constraints if c["active"]}
    assert "closed-loop roots below 40 Hz: damping ratio >= 0.5" in active


@pytest.mark.slow
def test_book_study_from_one_command(tmp_path):
    """The full command with the report and the comparison with the paper's sweep."""
    out = tmp_path / "book"
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-m", "flexdyn", "optimize", str(STUDY), "--out",
                        str(out), "--json"], capture_output=True, text=True, env=env,
                       timeout=3000)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["status"] == "optimal"
    _check_requirements((out / "optimal.yaml").read_text())
    report = (out / "report.md").read_text()
    cmp = json.loads((out / "comparison.json").read_text())
    tuned = cmp[-1]
    assert tuned["best"] is not None and tuned["saving"] > 0
    assert f"saves {100 * tuned['saving']:.1f} %" in report
    assert tuned["best"]["objective"] > d["objective"]
    for name in ("eigenvalues.png", "step.png", "convergence.png"):
        assert (out / name).exists()
    assert math.isfinite(np.float64(d["objective"]))
