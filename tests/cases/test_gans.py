"""The Gans (2015) cases against /work/shared/reference/gans-cases.md (its corrections are
copied for the user into docs/sources.md).

Each test names the gans-cases.md section it checks. Where the book misprints, the
corrected value from gans-cases.md is asserted. Tolerances: half a unit in the last
printed figure unless stated otherwise.
"""

import json
import subprocess
import sys
from functools import lru_cache

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flexdyn.cases.gans import CASES, run_case
from flexdyn.control import butterworth_poles
from flexdyn.errors import InputError


@lru_cache(maxsize=None)
def case(name):
    return run_case(name)


def real_sorted(z):
    z = np.asarray(z)
    return np.sort(z[np.abs(z.imag) < 1e-9].real)


def test_servo_s1():
    """S1: Rotomag e_b = 136.4 V, K = 0.868, R = 3.97, no-load 207 rad/s; Ex. 8.5
    g = {92.166, 91.298}, e(0) = 144.8 V; Ex. 9.1 k = {0.902114, 0.097887} (corrected);
    Ex. 10.1 g_r = {ω²/Γ, −K}."""
    n = case("servo").numbers
    assert_allclose(n["Rotomag back emf e_b [V]"], 136.4, rtol=4e-4)
    assert_allclose([n["Rotomag K [V s]"], n["Rotomag R [ohm]"],
                     n["Rotomag no-load speed [rad/s]"]], [0.868, 3.97, 207], rtol=2e-3)
    assert_allclose(n["Ex 8.5 gains g"], [92.166, 91.298], rtol=5e-6)
    assert_allclose(n["Ex 8.5 e(0) [V]"], 144.8, rtol=4e-4)
    assert_allclose(n["Ex 9.1 observer gains k (corrected)"], [0.902114, 0.097887], rtol=6e-6)
    p4 = butterworth_poles(4)
    assert_allclose(np.sort_complex(n["Ex 9.1 combined eigenvalues"]), np.sort_complex(p4),
                    atol=1e-12)
    Gam = 0.868 / (10 * 4)
    assert_allclose(n["Ex 10.1 reference gains g_r"], [(2 * np.pi) ** 2 / Gam, -0.868],
                    rtol=1e-12)
    assert n["Ex 10.1 max |E|"] < 1e-12
    assert n["Ex 10.1 tracking error after 8 s"] < 5e-3
    assert n["Ex 9.1 final estimate error"] < 1e-6


def test_maglev_s2():
    """S2: Ex. 3.16 i0 = e0 = 0.7830, ±8.859, −100; Table 8.2 ±6.2642, −100; Ex. 8.6
    g = {1.554342, 0.224021, −0.758579}; eigenvalues ±sqrt(ng/|z0|) (corrected)."""
    n = case("maglev").numbers
    assert_allclose([n["Ex 3.16 i0 [A]"], n["Ex 3.16 e0 [V]"]], 0.7830, rtol=7e-5)
    assert_allclose(real_sorted(n["Ex 3.16 eigenvalues"]), [-100, -8.859, 8.859], rtol=6e-5)
    assert_allclose(real_sorted(n["Ex 3.16 eigenvalues"])[2], np.sqrt(4 * 9.81 / 0.5),
                    rtol=1e-12)
    assert_allclose(real_sorted(n["Table 8.2 eigenvalues"]), [-100, -6.2642, 6.2642],
                    rtol=1e-5)
    assert_allclose(n["Ex 8.6 gains (BW3 rho=10)"], [1.554342, 0.224021, -0.758579], rtol=3e-6)
    for z in (-0.45, -0.55):  # the linear control holds both starts (Figs. 8.15-8.18)
        assert_allclose(n[f"Ex 8.6 from z={z}: final z"], -0.5, atol=1e-6)
    assert_allclose(n["Ex 11.2 final z"], -0.5, atol=1e-3)  # Fig. 11.5: from -0.01


def test_crane_move_s3():
    """S3: Table 3.1 eigenvalues −0.003488 ± 2.7125j, −0.01395, 0 (✓); §8.3.1 gains
    {−37.5804, −1225.92, −113.491, 903.309}, peak |e| 203.7 V without limiting, ≈ 153 V
    with tanh limiting, max θ = 5.35°."""
    n = case("crane-move").numbers
    lam = np.asarray(n["Table 3.1 eigenvalues (r=0.3)"])
    assert_allclose(real_sorted(lam), [-0.01395, 0], rtol=4e-4, atol=1e-12)
    top = lam[lam.imag > 0][0]
    assert_allclose([top.real, top.imag], [-0.003488, 2.7125], rtol=2e-4)
    assert_allclose(n["Table 8.1 gains (BW4 rho=1)"], [-37.5804, -1225.92, -113.491, 903.309],
                    rtol=5e-6)
    assert_allclose(abs(n["unlimited: peak voltage [V]"]), 203.7, rtol=3e-4)
    assert_allclose(abs(n["tanh-limited: peak voltage [V]"]), 153, rtol=4e-3)
    assert abs(n["tanh-limited: peak voltage [V]"]) < 180
    assert_allclose(n["unlimited: max |theta| [deg]"], 5.35, rtol=1e-3)


def test_inverted_pendulum_table_8_4():
    """S4 / Ex. 8.7 (r = 0.3): open loop {−399.895, −3.28991, −0.0951439, 0, 3.28038} ✓;
    Table 8.4 gains (B's g1 corrected to 0.0066008); V_max = −84.1412 V for strategy A ✓."""
    n = case("inverted-pendulum").numbers
    assert_allclose(real_sorted(n["open-loop eigenvalues"]),
                    [-399.895, -3.28991, -0.0951439, 0, 3.28038], rtol=2e-6, atol=1e-12)
    assert_allclose(n["strategy A gains"], [0.100048, 7.0278, 3.11297, 2.25689, -3.93656],
                    rtol=5e-6)
    assert_allclose(n["strategy B gains"], [0.0066008, 303.741, 2.97532, 17.4554, 0.0049638],
                    rtol=3e-5)  # 5 significant figures
    assert_allclose(n["strategy C gains"], [0.0065914, 304.037, 2.98556, 19.542, 0],
                    rtol=3e-5, atol=1e-12)
    assert_allclose(n["strategy A V_max [V]"], -84.1412, rtol=6e-6)
    # Table 8.4's V_max for B and C (−47.7115, −47.758) is the voltage at t = 0 (the book:
    # "the maximum voltage occurs at the beginning"); e(0) = −g2 θ0 reproduces them. The
    # later swing of the nonlinear simulation is reported by the case, not asserted here.
    assert_allclose(n["strategy B e(0) [V]"], -47.7115, rtol=3e-5)
    assert_allclose(n["strategy C e(0) [V]"], -47.758, rtol=3e-5)
    assert_allclose(n["strategy C fifth pole"], -400 - butterworth_poles(4, radius=0.22).sum().real,
                    rtol=1e-10)
    # strategy A converges about ten times faster than B (the book)
    assert n["strategy B settling time of theta [s]"] > 5 * n[
        "strategy A settling time of theta [s]"]


def test_crane_observer_section_9_3():
    """§9.3 (r = 0.4): open loop −399.988, −0.00196203 ± 2.71248j, −0.00784835, 0 ✓; BW5
    gains {−0.093951, −19.5376, 1.81937, −1.52467, −3.96268} ✓; observer k =
    {24.9882, 89.9239, 199.348, −175.767, 107.548} ✓ with the exact λ_fast; Table 9.2."""
    n = case("crane-observer").numbers
    lam = np.asarray(n["open-loop eigenvalues"])
    assert_allclose(real_sorted(lam), [-399.988, -0.00784835, 0], rtol=6e-6, atol=1e-12)
    top = lam[lam.imag > 0][0]
    assert_allclose([top.real, top.imag], [-0.00196203, 2.71248], rtol=3e-6)
    assert_allclose(n["fast pole (exact)"], -399.98822758, rtol=1e-10)
    assert_allclose(n["gains (BW5 rho=1)"], [-0.093951, -19.5376, 1.81937, -1.52467, -3.96268],
                    rtol=6e-6)
    assert_allclose(n["observer gains k"], [24.9882, 89.9239, 199.348, -175.767, 107.548],
                    rtol=5e-6)
    _check_combined_eigenvalues(n)


def _check_combined_eigenvalues(n):
    """The combined 10-state system has the gain poles (BW5, rho = 1) and the observer poles.

    Honest tolerance: A - b g^T is far from normal (eigenvalue condition numbers kappa up
    to 1.3e4), so its computed eigenvalues differ from the requested poles by up to
    kappa x (backward error), 1.3e-7 with this machine's LAPACK, and a fixed rtol is
    either too loose elsewhere or fails here. Two checks instead:
    (1) each requested pole p is an exact eigenvalue of a matrix within 1e-13 ||M|| of
        the computed block M: sigma_min(p I - M) (the gains place the poles up to rounding);
    (2) each reported eigenvalue lies within the first-order perturbation bound
        2 kappa_i (sigma_min(p_i I - M) + n eps ||M||) of its pole (simple eigenvalues)."""
    import scipy.linalg as sl

    from flexdyn.cases.gans.systems import ROTOMAG, TABLE_8_1, crane
    from flexdyn.control.observer import combined_system

    lin = crane(**TABLE_8_1, K=ROTOMAG["K"], R=ROTOMAG["R"], L=ROTOMAG["L"]).linearize(
        np.zeros(5), [0.0])
    cs = combined_system(lin.A, lin.B, C=[1.0, 0, 0, 0, 0], G=n["gains (BW5 rho=1)"],
                         K=n["observer gains k"])
    T = cs.triangular
    blocks = {"gain": (T[:5, :5], butterworth_poles(5, radius=1.0)),
              "observer": (T[5:, 5:], np.r_[n["fast pole (exact)"], -10 + 1j, -10 - 1j, -2, -3])}
    reported = np.asarray(n["combined eigenvalues"])
    assert reported.size == 10
    used = np.zeros(10, bool)
    for name, (M, poles) in blocks.items():
        norm = np.linalg.norm(M, 2)
        lam, left, right = sl.eig(M, left=True, right=True)
        for p in poles:
            backward = sl.svdvals(p * np.eye(5) - M)[-1]
            assert backward <= 1e-13 * norm, (name, p, backward / norm)
            i = np.argmin(np.abs(lam - p))
            x, y = right[:, i] / np.linalg.norm(right[:, i]), left[:, i] / np.linalg.norm(left[:, i])
            kappa = 1.0 / abs(np.vdot(y, x))
            bound = 2 * kappa * (backward + 5 * np.finfo(float).eps * norm)
            j = np.argmin(np.where(used, np.inf, np.abs(reported - p)))
            assert abs(reported[j] - p) <= bound, (name, p, reported[j], bound)
            used[j] = True


def test_crane_quintic_reference_is_consistent():
    """§10.3.3: f_r2 (Eq. 10.34) vanishes at both ends and solves Eq. 10.33; the move ends
    at d = 10 m."""
    from flexdyn.cases.gans.crane import quintic_crane_reference
    from flexdyn.cases.gans.systems import TABLE_8_1

    x_r, xd = quintic_crane_reference(d=10, tf=10, K=0.868, **TABLE_8_1)
    assert_allclose([x_r(0.0)[1], x_r(10.0)[1]], 0, atol=1e-14)
    h = 1e-5
    for t in (1.0, 4.0, 8.5):
        fd = (x_r(t + h) - x_r(t - h)) / (2 * h)
        assert_allclose(fd, xd(t), rtol=1e-6, atol=1e-8)
        # Eq. 10.33: f'' + (g/l) f = −ÿ_r / l with the second derivative by differences
        f2 = (x_r(t + h)[1] - 2 * x_r(t)[1] + x_r(t - h)[1]) / h**2
        assert_allclose(f2 + 9.81 / 2 * x_r(t)[1], -xd(t)[2] / 2, rtol=1e-4, atol=1e-8)
    n = case("crane-quintic").numbers
    assert n["on-path: max |y - y_r| during the move [m]"] < 0.02
    assert_allclose(n["off-path (0.5 m): final y [m]"], 10.0, atol=2e-3)


def test_building_tables_4_2_and_4_3():
    """Ten-storey building: 0.14946 … 1.97766 ✓; Table 4.2 and Table 4.3 ✓."""
    n = case("building").numbers
    k = np.arange(1, 11)
    assert_allclose(n["omega / sqrt(k/m)"], 2 * np.sin((2 * k - 1) * np.pi / 42), rtol=1e-13)
    assert_allclose(n["Table 4.2 peak modal amplitudes"],
                    [63.36, 20.34, 11.29, 7.143, 4.669, 3.005, 1.829, 0.9950, 0.4330, 0.1070],
                    rtol=5e-4)
    floors = n["Table 4.3 floor amplitudes at omega_1"]
    assert_allclose([floors[0], floors[-1]], [63.37, 424.0], rtol=2e-4)


def test_accelerometer_table_5_1():
    n = case("accelerometer").numbers
    assert_allclose(n["four-DOF omega"], [0.347296, 1, 1.53209, 1.87939], rtol=3e-6)
    assert n["four-DOF K0(4,4)"] == 1.0  # printed 2
    w = [0.345807, 0.996704, 1.52933, 1.87844, 50.4977]
    for eta, z in ((0.1, [0.0345807, 0.0996701, 0.152933, 0.187843, 38.89e-6]),
                   (0.02, [0.00691614, 0.019934, 0.0305865, 0.0375687, 7.78e-6])):
        assert_allclose(n[f"eta={eta}: natural frequencies"], w, rtol=3e-6)
        assert_allclose(n[f"eta={eta}: damping ratios"], z, rtol=2e-3)


def test_quarter_car():
    n = case("quarter-car").numbers
    assert_allclose(np.sort_complex(n["eigenvalues"]),
                    np.sort_complex([-39.3025 + 70.4975j, -39.3025 - 70.4975j,
                                     -2.54942 + 6.94121j, -2.54942 - 6.94121j]), rtol=2e-6)
    assert not n["proportional damping"]


def test_pendulums():
    """Double pendulum periods 8.2094, 3.4004 (printed 11.6098, 4.8089 wrong); Ex. 6.10
    ±2.03407j, ±0.602114j; triple pendulum 0.644806, 1.51469, 2.50798 and modes ✓."""
    n = case("double-pendulum").numbers
    assert_allclose(n["periods"], [8.2094, 3.4004], rtol=2e-5)
    assert_allclose(n["modes (theta2/theta1)"], [np.sqrt(2), -np.sqrt(2)], rtol=1e-12)
    lam = np.asarray(n["Ex 6.10 eigenvalues"])
    assert_allclose(np.sort(lam.imag[lam.imag > 0]), [0.602114, 2.03407], rtol=3e-6)
    # nonlinear simulation released in mode 1 at 0.01 rad stays on the linear mode
    assert n["mode-1 motion: max |nonlinear - linear| / amplitude"] < 1e-3
    t = case("triple-pendulum").numbers
    assert_allclose(t["omega'"], [0.644806, 1.51469, 2.50798], rtol=3e-6)
    assert_allclose(t["modes (unit first angle)"],
                    [[1, 1.29211, 1.63122], [1, 0.35286, -2.39812], [1, -1.64497, 0.766897]],
                    rtol=5e-6)


def test_three_link_computed_torque():
    """Ex. 11.4 / 11.6 (m = l = g = 1): errors follow the designed second-order dynamics."""
    n = case("three-link").numbers
    assert n["Ex 11.4 max |error - closed form|"] < 1e-8
    assert n["Ex 11.4 overshoot of theta1 [rad]"] > 0  # ζ = 0.8 overshoots (Fig. 11.10)
    assert n["Ex 11.6 max tracking error"] < 1e-7
    assert_allclose(n["Ex 11.6 initial torques"], 0, atol=1e-12)
    c = np.cos(np.pi / 4)
    assert_allclose(n["Ex 11.6 final torques"], [4.5 * c, 2 * c, 0.5 * c], rtol=1e-6)


def test_unknown_case_is_an_input_error():
    with pytest.raises(InputError, match="unknown case 'cran'"):
        run_case("cran")


def test_cli_list_and_one_case_writes_figures(tmp_path):
    r = subprocess.run([sys.executable, "-m", "flexdyn", "case", "--list"], capture_output=True,
                       text=True)
    assert r.returncode == 0
    assert [line.split()[0] for line in r.stdout.splitlines()] == list(CASES)
    out = tmp_path / "servo"
    r = subprocess.run([sys.executable, "-m", "flexdyn", "case", "servo", "--out", str(out)],
                       capture_output=True, text=True, env={"MPLBACKEND": "Agg",
                                                            **_env()})
    assert r.returncode == 0, r.stderr
    assert "Ex 8.5 gains g" in r.stdout
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs == ["servo_move.png", "servo_observer.png", "servo_tracking.png"]
    doc = json.loads((out / "numbers.json").read_text())
    assert_allclose(doc["numbers"]["Ex 8.5 gains g"], [92.166, 91.298], rtol=5e-6)
    r = subprocess.run([sys.executable, "-m", "flexdyn", "case", "nope"], capture_output=True,
                       text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def _env():
    import os

    return {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_every_case_runs_from_the_cli(tmp_path, name):
    out = tmp_path / name
    r = subprocess.run([sys.executable, "-m", "flexdyn", "case", name, "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    figs = list(out.glob("*.png"))
    assert figs and all(p.stat().st_size > 5000 for p in figs)
    assert (out / "numbers.json").exists()
