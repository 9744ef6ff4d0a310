"""Impulse and step responses and frequency responses: units, labels and values against
closed forms of the uniform Euler-Bernoulli cantilever (L = EI = m = 1).

Reference (independent of the transfer-matrix code): the mass-normalized modes of the
cantilever have tip value |phi_n(L)| = 2, so the tip receptance is
H(s) = sum_n 4 / (s^2 + omega_n^2) with omega_n = lambda_n^2, cos(lambda) cosh(lambda) = -1;
the impulse response is sum_n 4 sin(omega_n t) / omega_n and the step response
sum_n 4 (1 - cos(omega_n t)) / omega_n^2 (whose limit is L^3 / 3EI = 1/3). The closed-form
tip receptance at one frequency is
H = (sin bL cosh bL - cos bL sinh bL) / (EI b^3 (1 + cos bL cosh bL)), b^4 = m omega^2 / EI.
"""

import functools

import numpy as np
import pytest
from scipy.optimize import brentq

from flexdyn.analysis import frequency_response, impulse_response, step_response
from flexdyn.analysis.impulse import per_second
from flexdyn.model import Beam, Chain

CANT = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0)], left="clamped", right="free",
             name="cant")


def _omega_n(count):
    g = lambda lam: np.cos(lam) + 1.0 / np.cosh(lam)        # same roots, well scaled
    lam = [brentq(g, (n - 1) * np.pi + 1e-9, n * np.pi - 1e-9, xtol=1e-15)
           for n in range(1, min(count, 40) + 1)]
    n = np.arange(len(lam) + 1, count + 1)
    lam = np.concatenate([lam, (2 * n - 1) * np.pi / 2])      # exact to rounding past n = 40
    return lam ** 2


def test_modal_reference_has_the_static_limit():
    w = _omega_n(20000)     # neglected terms: 4 / (3 pi^4 N^3) < 2e-15
    assert abs(np.sum(4 / w ** 2) - 1 / 3) < 1e-14


def test_step_response_units_and_values():
    """Bug caught: the step response labelled 'm/N s' (it is m/N), or any error in the
    inverse transform larger than its own estimate."""
    r = step_response(CANT, input="right:V", output="right:w", t_max=1.0)
    assert r.units == "m/N" and r.label == "w[1] / V[1]" and not r.unsafe
    w = _omega_n(400)
    t = r.t[r.t >= r.t_ref]
    ref = (4 * (1 - np.cos(np.outer(t, w))) / w ** 2).sum(axis=1)
    err = np.abs(r.y[r.t >= r.t_ref] - ref)
    assert err.max() <= r.error_estimate, (err.max(), r.error_estimate)
    assert err.max() < 1e-5


def _measured_error(r):
    """Largest error of ``r`` against the modal sum for t >= 0.1 (every 32nd sample, and
    every sample near t = q / pi, where the cantilever's high modes come back into phase
    and the truncation error peaks), and the bound of the modes the reference neglects."""
    w = _omega_n(20000)
    t = r.t
    idx = set(np.flatnonzero(t >= 0.1)[::32].tolist())
    for q in range(1, int(np.pi * t[-1]) + 1):
        k = int(np.argmin(np.abs(t - q / np.pi)))
        idx.update(range(max(k - 3, 0), min(k + 4, t.size)))
    idx = np.array(sorted(i for i in idx if t[i] >= 0.1))
    err = 0.0
    for a in range(0, idx.size, 512):
        tt = t[idx[a:a + 512]]
        ref = (4 * np.sin(np.outer(tt, w)) / w).sum(axis=1)
        err = max(err, float(np.abs(r.y[idx[a:a + 512]] - ref).max()))
    tail = 4 / (np.pi ** 2 * w.size)              # bound of the neglected modes' sum
    return err, tail


@functools.lru_cache(maxsize=1)
def _impulse_error():
    r = impulse_response(CANT, input="right:V", output="right:w", t_max=1.0, rtol=1e-3)
    return (r,) + _measured_error(r)


def test_impulse_response_units_and_values():
    """Bug caught: the impulse response labelled 'm/N' (it is m/(N s)); a roll-off test on
    two single samples that called this decaying response 'impulsive' (UNSAFE); a wrong
    scale or window. Tolerance: the rtol asked for (1e-3 of the peak, 1.29; measured
    6.9e-4 at t = 2 / pi: the undamped beam's modal sum converges like Omega^-1/2)."""
    r, err, tail = _impulse_error()
    assert r.units == "m/(N s)" and not r.unsafe
    assert err < 1e-3 * np.abs(r.y).max() + tail, err


@pytest.mark.parametrize("t_max,rtol", [(1.0, 1e-2), (1.0, 3e-3), (4 / np.pi, 1e-2),
                                        (4 / np.pi, 3e-3)])
def test_impulse_error_within_its_own_estimate(t_max, rtol):
    """Bug caught: a truncation estimate from the tail integrated by parts alone (2-3
    times too small for an undamped beam, whose resonances beyond Omega contribute like
    Omega^-1/2 per octave and add up in phase at t = q / pi), or the neglected octaves
    taken as no more than the last one kept (2.4 times too small there). Measured with
    the estimate of `truncation`: the error is 0.2-0.8 of the estimate."""
    r = impulse_response(CANT, input="right:V", output="right:w", t_max=t_max, rtol=rtol)
    err, tail = _measured_error(r)
    assert not r.unsafe
    assert err <= r.error_estimate + tail, (err, r.error_estimate)
    assert r.error_estimate <= rtol * np.abs(r.y).max()


def test_an_unreachable_tolerance_is_unsafe_with_an_honest_estimate():
    """rtol 1e-4 is out of reach with 2^16 frequencies (the error there is about 2e-3):
    the response is marked unsafe and its estimate still covers the error (the old
    estimate claimed 7e-5 at 2^18 frequencies, where the error is 1.9e-4)."""
    r = impulse_response(CANT, input="right:V", output="right:w", t_max=1.0, rtol=1e-4,
                         n_max=2 ** 16)
    err, tail = _measured_error(r)
    assert r.unsafe.startswith("truncation at") and "estimated error" in r.unsafe
    assert err <= r.error_estimate + tail, (err, r.error_estimate)


def test_an_impulsive_response_is_unsafe():
    """The tip shear due to a tip force is the force itself (an impulse in time): the
    response does not decay with frequency and must be flagged, not plotted."""
    r = impulse_response(CANT, input="right:V", output="right:V", t_max=1.0)
    assert "does not decay" in r.unsafe


@pytest.mark.parametrize("units,expected", [("m/N", "m/(N s)"), ("rad/(N m)", "rad/(N m s)"),
                                            ("N/N", "N/(N s)")])
def test_impulse_units(units, expected):
    assert per_second(units) == expected


def test_single_frequency_frf_against_closed_form():
    h = frequency_response(CANT, input="right:V", output="right:w", omega=[100.0])
    b = np.sqrt(100.0)
    ref = (np.sin(b) * np.cosh(b) - np.cos(b) * np.sinh(b)) / (b ** 3 * (1 + np.cos(b)
                                                                         * np.cosh(b)))
    np.testing.assert_allclose(h.response.real, [ref], rtol=1e-10)
    np.testing.assert_allclose(h.response, np.sum(4 / (_omega_n(20000) ** 2 - 1e4)),
                               rtol=1e-6)


def test_frf_csv_and_description_name_the_transfer_function():
    h = frequency_response(CANT, input="right:V", output="right:w", omega=[1.0, 2.0])
    lines = h.to_csv().splitlines()
    assert lines[0] == "# cant: H = w[1] / V[1] [m/N]"
    assert lines[1] == "omega [rad/s],re H [m/N],im H [m/N],|H| [m/N],phase [deg]"
    assert len(lines) == 4
    assert h.describe() == {"model": "cant", "transfer_function": "w[1] / V[1]",
                            "input": "1:V", "output": "1:w", "units": "m/N",
                            "omega_units": "rad/s"}
