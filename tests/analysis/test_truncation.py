"""The inverse FFT's truncation estimate (:func:`flexdyn.analysis.impulse.truncation`)
against closed-form inverse Laplace transforms, on the window line the responses use.

References (independent of flexdyn): ``L^-1[1 / (s + a)^3] = t^2 e^{-a t} / 2`` (a smooth
transform whose sum converges geometrically per octave, rho about 1/8) and
``L^-1[1 / (s^2 + w^2)] = sin(w t) / w`` summed over ``w_n = ((n - 1/2) pi)^2``
(slow: the undamped cantilever's modal sum, ``Omega^-1/2`` per octave).
"""

import numpy as np
import pytest

from flexdyn.analysis.impulse import truncation

T_MAX = 1.0
PERIOD = 4.0 * T_MAX
TOL = 1e-13


def _invert(H, n):
    dw = 2 * np.pi / PERIOD
    sigma = np.log(1 / TOL) / PERIOD
    omega = dw * np.arange(n)
    c = H(sigma + 1j * omega)
    c[0] *= 0.5
    tk = np.arange(n) * (PERIOD / n)
    y_full = np.exp(sigma * tk) * (dw / np.pi) * np.real(n * np.fft.ifft(c))
    keep = tk <= T_MAX * (1 + 1e-12)
    est = truncation(c, y_full, sigma=sigma, dw=dw, period=PERIOD, t=tk[keep],
                     t_ref=0.01 * T_MAX)
    return tk[keep], y_full[keep], est


@pytest.mark.parametrize("n", [256, 1024, 4096])
def test_a_smooth_transform_is_estimated_within_a_factor(n):
    """Bug caught: an estimate below the true error, or one far above it (each factor of
    eight costs a doubling of the frequencies): the true error must lie within
    [estimate / 30, estimate] (measured: estimate / 10; aliasing, about 1e-14 here, is far
    below)."""
    t, y, est = _invert(lambda s: 1.0 / (s + 1.0) ** 3, n)
    m = t >= 0.01
    err = np.abs(y - t ** 2 * np.exp(-t) / 2)[m].max()
    assert err <= est[m].max(), (err, est[m].max())
    assert est[m].max() <= 30 * err, (err, est[m].max())


@pytest.mark.parametrize("n", [4096, 16384])
def test_a_slow_modal_sum_is_not_underestimated(n):
    """Bug caught: the by-parts estimate alone (about three times too small here)."""
    w = (np.arange(1, 4001) - 0.5) ** 2 * np.pi ** 2      # far beyond the top sample
    H = lambda s: np.sum(4.0 / (s[:, None] ** 2 + w[None, :] ** 2), axis=1)
    t, y, est = _invert(H, n)
    m = t >= 0.1
    ref = np.array([np.sum(4 * np.sin(w * tk) / w) for tk in t[m][::16]])
    err = np.abs(y[m][::16] - ref).max()
    assert err <= est[m].max(), (err, est[m].max())
