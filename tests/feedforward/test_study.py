"""The paper's case end to end: acceptance criteria of issue 5 on the FE plant."""

import json

import pytest

from flexdyn.cases.macchelli import macchelli_settings
from flexdyn.errors import InfeasibleError, InputError
from flexdyn.feedforward.reference import RestToRest
from flexdyn.feedforward.study import run_study


def test_feedforward_plus_pd_beats_pd_alone_tenfold(paper_study):
    """Issue 5: RMS tip error with steering + the paper's tip PD at least 10x smaller than
    the PD alone on the FE plant (measured about 240x) -- and the PD loop itself is
    unstable when sampled at 5 ms (spectral radius 1.00036, issue 11), now reported."""
    assert paper_study.rms_ratio(loop="tip_pd") >= 10.0
    ff = paper_study.metric("steering", loop="tip_pd")
    fb = paper_study.metric("feedback", loop="tip_pd")
    assert ff.rms_error < 2e-3 and fb.rms_error > 0.05
    assert ff.peak_torque < fb.peak_torque
    assert paper_study.loops["tip_pd"]["spectral_radius"] == pytest.approx(1.00036, abs=2e-5)
    assert not fb.stable and "UNSTABLE" in paper_study.table()


def test_peers_are_consistent(paper_study):
    s, si = (paper_study.metric(m, loop=None) for m in ("steering", "stable_inversion"))
    assert s.rms_error == pytest.approx(si.rms_error, rel=1e-2)
    # the continuous inverse and the design on the ZOH model have no hold lag: better
    for m in ("dcp", "steering_zoh"):
        assert paper_study.metric(m, loop=None).rms_error < 0.5 * s.rms_error
    # pre-action: the measured one is within the designed preview
    d = paper_study.design
    assert 0 < s.pre_action_s <= (d.pre_action_samples + 1) * d.dt
    # ZPETC cannot cope with the slow unstable zeros (see test_inversion): flagged
    z = paper_study.metric("zpetc", loop=None)
    assert z.rms_error > 1.0 and not z.usable and "exceeds half the motion" in z.warning
    assert "UNUSABLE" in paper_study.metrics_table()
    assert paper_study.metric("steering", loop=None).usable


def test_model_checks_reported_by_the_study(paper_study):
    assert paper_study.frequencies.modal_vs_tmm.max() < 1e-9
    assert paper_study.validation.rel_rms_total < 0.01
    assert paper_study.epsilon != 0.0 and paper_study.design.split.on_circle.size == 0
    assert paper_study.design_summary()["matched_zeros_on_circle"] == 2
    assert paper_study.design_summary()["zoh_zeros_on_circle"] == 0
    text = paper_study.table()
    for key in ("natural frequencies", "steering along zeros", "RMS(tip_pd alone)",
                "closed-loop spectral radius"):
        assert key in text
    d = json.loads(json.dumps(paper_study.to_dict()))
    assert {m["method"] for m in d["methods"]} >= {"steering", "feedback", "dcp"}


def test_zero_on_unit_circle_with_eps_zero_is_an_error_not_a_blow_up():
    with pytest.raises(InfeasibleError) as info:
        run_study(settings=macchelli_settings(epsilon=0.0, methods=("steering",),
                                              convergence_modes=()))
    assert info.value.status == "zero-on-unit-circle"


def test_reference_not_smooth_enough_is_an_input_error():
    ref = RestToRest(distance=0.5, duration=1.5, kind="polynomial", smoothness=1)
    with pytest.raises(InputError) as info:
        run_study(settings=macchelli_settings(reference=ref, methods=("steering",),
                                              convergence_modes=()), source="case.yaml")
    assert str(info.value).startswith("case.yaml: reference: field 'smoothness'")


def test_figures(paper_study):
    figs = paper_study.plot()
    assert set(figs) == {"tracking", "methods", "validation", "zeros", "convergence"}
    from flexdyn.plotting import pyplot

    for f in figs.values():
        pyplot().close(f)


def test_steel_reading_with_the_papers_sampling_cannot_use_eq27():
    """Steel moduli, Ts = 5 ms: the imaginary zero pair of (25) aliases to +/-0.029 rad
    next to z = 1 and eq. (27) cannot move it off the circle -- the paper's recipe only
    works for the printed moduli."""
    with pytest.raises(InfeasibleError) as info:
        run_study(settings=macchelli_settings(reading="steel", methods=("steering",),
                                              convergence_modes=()))
    assert "unit-circle zeros" in str(info.value) and "0.02879" in str(info.value)
