"""What `flexdyn slew` reports: deflection and spillover in either coordinates, formatted
numbers, and the note on controls that end at a bound under rate bounds."""

import re

import numpy as np
import pytest
import scipy.integrate

from flexdyn.cli import main
from flexdyn.slew import solve
from flexdyn.slew.analytic import two_mass_bang_bang
from flexdyn.slew.spec import problem_from_dict


def _two_mass(coordinates="physical", **controls):
    return {"name": "two-mass",
            "dynamics": {"type": "mck", "coordinates": coordinates, "M": [[1, 0], [0, 1]],
                         "C": [[0, 0], [0, 0]], "K": [[1, -1], [-1, 1]], "B": [[1], [0]]},
            "initial": {"x": [0, 0], "v": [0, 0]}, "final": {"x": [1, 1], "v": [0, 0]},
            "controls": {"lower": [-1], "upper": [1], **controls}, "time": {"guess": 4.0}}


def test_modal_and_physical_forms_report_the_same_deflection():
    # reference: the analytic bang-bang control (switching equations) integrated by
    # scipy; the flexible part of x1 for equal masses is (x1 - x2) / 2
    ref = two_mass_bang_bang(d=1.0)
    edges = np.concatenate([[0.0], ref.switches, [ref.t_final]])

    def rhs(t, y, u):
        x1, x2, v1, v2 = y
        return [v1, v2, u - (x1 - x2), x1 - x2]

    y, peak = np.zeros(4), 0.0
    for i, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
        s = scipy.integrate.solve_ivp(rhs, (a, b), y, args=(1.0 if i % 2 == 0 else -1.0,),
                                      rtol=1e-12, atol=1e-13, dense_output=True)
        tt = np.linspace(a, b, 2001)
        Y = s.sol(tt)
        peak = max(peak, float(np.max(np.abs(Y[0] - Y[1]) / 2)))
        y = s.y[:, -1]
    found = {}
    for coordinates in ("physical", "modal"):
        p, m = problem_from_dict(_two_mass(coordinates))
        v = solve(p, method=m).verification
        assert v.peak_deflection is not None and v.spillover is not None, coordinates
        # the verification samples 8 points per interval: the peak to ~1e-5
        assert abs(v.peak_deflection - peak) < 1e-4 * peak, coordinates
        assert v.spillover < 1e-9, coordinates  # ends at rest with zero flex
        found[coordinates] = v.peak_deflection
    assert abs(found["modal"] - found["physical"]) < 1e-9 * peak


def _cli(tmp_path, capsys, data, *args):
    import yaml

    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(data))
    code = main(["slew", str(f), *args])
    return code, capsys.readouterr().out


def test_text_report_formats_spillover(tmp_path, capsys):
    code, out = _cli(tmp_path, capsys, _two_mass("modal"))
    assert code == 0
    token = re.search(r"spillover (\S+)", out).group(1)
    assert token == format(float(token), ".3g")  # was printed as a raw float repr
    assert re.search(r"peak deflection \d", out)


def test_rate_bounds_with_free_end_control_ends_at_the_bound_and_says_so(tmp_path, capsys):
    # without controls.final the force ends at its bound -1; held after t_f (rate 0), a
    # suddenly applied force on a spring pair at rest peaks at twice its static
    # stretch F m2 / ((m1 + m2) k) = 0.5: |x1 - x2| <= 1, flexible part 0.5
    data = _two_mass(rate_lower=[-2], rate_upper=[2])
    code, out = _cli(tmp_path, capsys, data, "--json")
    import json

    res = json.loads(out)
    assert code == 0 and res["final_controls"] == [pytest.approx(-1.0, abs=1e-9)]
    assert abs(res["verification"]["spillover"] - 0.5) < 1e-4  # 200 samples over one t_f
    assert res["notes"] == [
        "the controls end at u1 = -1 (no controls.final given: the end values are free); "
        "after t_f the verification holds them (rate 0), so the spillover is the response "
        "to that force; give controls.final, e.g. 0, to end at zero"]
    code, out = _cli(tmp_path, capsys, data)
    assert ("  note: the controls end at u1 = -1 (no controls.final given: the end values "
            "are free)") in out
    data["controls"]["final"] = [0.0]
    code, out = _cli(tmp_path, capsys, data, "--json")
    res = json.loads(out)
    assert res["notes"] == [] and res["verification"]["spillover"] < 1e-9


def test_an_exact_arm_response_short_of_its_tolerance_says_so():
    """The exact-arm verification's inverse FFT can stop at its size limit above its
    tolerance (the Book arm study's hub: 1.8e-5 at 6.4e5 rad/s); the text report must say
    so, as the JSON does, not only print the error estimates."""
    from dataclasses import replace

    from flexdyn.slew.chain import ArmVerification

    design = {"flexible_modes": 1, "frequencies_hz": [10.0], "rigid_body_modes": 1,
              "static_correction": False, "damping": "neglect"}
    why = "truncation at 6.41e+05 rad/s leaves an estimated error of 1.80e-05"
    v = ArmVerification(t_final=1.0, window=1.0, outputs={}, path=[], spillover=False,
                        method="m", design=design, omega_max=6.41e5, unsafe=why)
    assert [ln for ln in v.lines() if "UNSAFE" in ln] == [
        f"    UNSAFE: {why}, above the response's tolerance; the +/- estimates above are the "
        "errors reached, and the path verdicts use them"]
    assert not [ln for ln in replace(v, unsafe="").lines() if "UNSAFE" in ln]
