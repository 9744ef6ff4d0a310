"""Longer runs (``make test-slow``): the bundled example end to end, the equivalence of
the two readings up to a time scale, and the convergence table to 64 modes."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from flexdyn.cases.macchelli import macchelli_link, macchelli_reference, macchelli_settings
from flexdyn.feedforward.convergence import frf_convergence
from flexdyn.feedforward.study import run_study

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


def test_bundled_example_end_to_end(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-m", "flexdyn", "feedforward",
                        str(ROOT / "examples" / "macchelli_link.yaml"), "--out",
                        str(tmp_path / "ff"), "--json"], capture_output=True, text=True,
                       env=env, timeout=1200)
    assert r.returncode == 0, r.stderr
    runs = {(d["method"], d["feedback"]): d for d in json.loads(r.stdout)}
    assert runs[("feedback", "tip_pd")]["rms_error"] >= \
        10 * runs[("steering", "tip_pd")]["rms_error"]
    assert len(runs) == 5 * 3 + 2          # five feed-forwards open / hub PD / tip PD, two alone
    # the finding on the paper's undamped link: neither sampled loop is stable (reported)
    assert runs[("feedback", "tip_pd")]["stable"] is False
    assert runs[("feedback", "hub_pd")]["stable"] is False
    assert runs[("zpetc", None)]["usable"] is False
    report = (tmp_path / "ff" / "report.txt").read_text()
    assert "RMS(tip_pd alone) / RMS(steering + tip_pd)" in report and "UNSTABLE" in report


def test_steel_reading_is_the_printed_one_on_a_faster_time_scale(paper_study):
    """E and G scale together: every frequency scales by sqrt(1000). Scaling the motion,
    Ts and the PD gains accordingly reproduces the printed case's errors."""
    k = math.sqrt(1000.0)
    st = run_study(settings=macchelli_settings(
        reading="steel", reference=macchelli_reference(time_scale=1 / k),
        sampling_time=0.005 / k, loops=({"kind": "tip_pd", "kp": 0.55 * 1000, "kd": 0.001 * k},),
        settle=2.0 / k, methods=paper_study.settings.methods, convergence_modes=()))
    for m in paper_study.metrics:
        s = st.metric(m.method, loop=m.loop)
        # the feed-forward carries rounding (~1e-8 relative for the discrete inverses, whose
        # polynomials have roots clustered near z = 1; ~3e-6 for DCP, whose 1/(D + eps)
        # ~ 5e5 cancels) and the errors are ~1e-3 of the motion
        rel = 2e-3 if m.method == "dcp" else 1e-4
        assert s.peak_error == pytest.approx(m.peak_error, rel=rel), m.method
        assert s.rms_error == pytest.approx(m.rms_error, rel=rel), m.method
        assert s.pre_action_s == pytest.approx(m.pre_action_s / k, rel=1e-6, abs=1e-12)
    np.testing.assert_allclose(st.frequencies.modal, paper_study.frequencies.modal * k,
                               rtol=1e-12)


def test_convergence_to_64_modes():
    t = frf_convergence(link=macchelli_link(), n_modes=(8, 16, 32, 64))
    assert t.errors["static"][-1] < 1e-7
    assert t.errors["modal"][-1] < 1e-5
    assert abs(t.errors["paper"][-1] - t.offset) < 0.05 * t.offset
    assert t.errors["paper_minus_offset"][-1] < 0.05 * t.offset
