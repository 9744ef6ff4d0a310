"""What the command line should do at extreme inputs once the transfer-matrix core is
rewritten ("core v2", issue 15 items d2, d3, d9 of probe_commands.sh). The fixes belong to
the core; they were strict xfails until it landed and now state the behaviour it has.

References: the cantilever's closed forms (cos(l) cosh(l) = -1, l1 = 1.875104068711961;
omega_n = l_n^2 sqrt(EI / (m L^4))) and the pinned-free beam's (tan(l) = tanh(l),
l = 3.926602312047919, 7.068582745628732; plus a double rigid-body root at s = 0).
"""

import os
import subprocess
import sys

import numpy as np
import pytest

CANT = ("name: cant\nboundary: {left: clamped, right: free}\nelements:\n"
        "  - {type: beam, length: 1.0, EI: 1.0, mass_per_length: 1.0}\n")


def run(*args, cwd, timeout=120):
    return subprocess.run([sys.executable, "-m", "flexdyn", *map(str, args)], cwd=cwd,
                          env=dict(os.environ, MPLBACKEND="Agg"), capture_output=True,
                          text=True, timeout=timeout)


@pytest.fixture
def files(tmp_path):
    (tmp_path / "cant.yaml").write_text(CANT)
    (tmp_path / "Ltiny.yaml").write_text(CANT.replace("{type: beam, length: 1.0,",
                                                           "{type: beam, length: 1.0e-12,"))
    (tmp_path / "pinfree.yaml").write_text(CANT.replace("left: clamped", "left: pinned"))
    tube = ("{type: beam, length: L, section: {shape: tube, outer_radius: 0.025, wall: 0.003}, "
            "material: {E: 70.0e9, G: 26.0e9, density: 2700}}")
    for name, middle in (("bj", "{type: hinge, k_rot: 1500}"),
                         ("bjj0", "{type: joint, to: link, controller: {kp: 1500}}")):
        (tmp_path / f"{name}.yaml").write_text(
            f"name: {name}\nboundary: {{left: clamped, right: free}}\nelements:\n"
            f"  - {tube.replace('L', '0.6')}\n  - {middle}\n  - {tube.replace('L', '0.5')}\n")
    return tmp_path


@pytest.mark.parametrize("omega_max", ["1e50", "1e200"])
def test_no_certificate_past_what_double_precision_can_count(files, omega_max):
    """d9: 'certified complete below 1e50 rad/s' with 2 frequencies (there are ~3e24)."""
    r = run("frequencies", "cant.yaml", "--omega-max", omega_max, cwd=files)
    assert r.returncode in (2, 3) and "certified" not in r.stdout
    assert len(r.stderr.strip().splitlines()) == 1


def test_a_tiny_beam_has_no_rigid_body_mode(files):
    """d9: L = 1e-12 m: mode 1 (3.516e24 rad/s) was reported as a rigid-body mode."""
    r = run("frequencies", "Ltiny.yaml", "--count", "3", "--json", cwd=files)
    if r.returncode in (2, 3):      # refusing the scale with one line is acceptable too
        assert len(r.stderr.strip().splitlines()) == 1
        return
    import json

    d = json.loads(r.stdout)
    assert d["rigid_body_modes"] == 0
    np.testing.assert_allclose(d["omega"][0], 1.875104068711961 ** 2 * 1e24, rtol=1e-9)


def test_frf_at_astronomical_frequencies_warns_nothing(files):
    """d9: --omega 1:1e300 leaks numpy's overflow warning (two lines) on stderr."""
    r = run("frf", "cant.yaml", "--input", "right:V", "--output", "right:w", "--omega",
            "1:1e300:10", "--log", cwd=files)
    assert "Warning" not in r.stderr
    assert r.returncode == 0 or len(r.stderr.strip().splitlines()) == 1


def test_mode_shape_of_a_joint_passes_its_rayleigh_check(files):
    """d3: a joint with kp = 1500 is the hinge k_rot = 1500 (same frequency, same shape),
    but its shape failed the Rayleigh check by 43 % while the hinge's passes to 4e-11."""
    out = {}
    for name in ("bj", "bjj0"):
        r = run("modes", f"{name}.yaml", "--mode", "1", "--json", cwd=files)
        assert r.returncode == 0, r.stderr
        import json

        out[name] = json.loads(r.stdout)
    assert out["bj"]["verification"]["relative_difference"] < 1e-8
    np.testing.assert_allclose(out["bjj0"]["omega"], out["bj"]["omega"], rtol=1e-12)
    assert out["bjj0"]["verification"]["relative_difference"] < 1e-8


@pytest.mark.slow
def test_eigenvalues_with_a_rigid_body_mode(files):
    """d2: a pinned-free beam (rigid-body double root at 0) took 4.5 min, then exit 3."""
    import json

    r = run("eigenvalues", "pinfree.yaml", "--region", "-10:10:-1:100", "--json", cwd=files)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    ours = np.array([complex(*v) for v in d["eigenvalues"]])
    ours = ours[np.argsort(ours.imag)]
    lam = np.array([3.926602312047919, 7.068582745628732])
    np.testing.assert_allclose(ours[-2:].imag, lam ** 2, rtol=1e-9)
    # s = 0 twice (one rigid-body mode), values repeated by multiplicity
    assert len(ours) == d["winding_number"] == 4 and np.abs(ours[:-2]).max() < 1e-9
    assert sorted(d["multiplicity"]) == [1, 1, 2, 2]


@pytest.mark.slow
@pytest.mark.parametrize("im_max", [3000, 5000])
def test_eigenvalues_of_an_undamped_cantilever(files, im_max):
    """d2: exit 3 ('inconsistent count', 'root on boundary' where none is)."""
    import json

    r = run("eigenvalues", "cant.yaml", "--region", f"-10:10:-1:{im_max}", "--json", cwd=files)
    assert r.returncode == 0, r.stderr
    n = int(np.sum((((2 * np.arange(1, 60) - 1) * np.pi / 2) ** 2) < im_max))
    assert len(json.loads(r.stdout)["eigenvalues"]) == n
