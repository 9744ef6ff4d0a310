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
PERIOD = 4.0 * T_MAX          # the responses' period for t_max = 1
TOL = 1e-13


def _invert(H, n, t_max=T_MAX):
    dw = 2 * np.pi / PERIOD
    sigma = np.log(1 / TOL) / PERIOD
    omega = dw * np.arange(n)
    c = H(sigma + 1j * omega)
    c[0] *= 0.5
    tk = np.arange(n) * (PERIOD / n)
    y_full = np.exp(sigma * tk) * (dw / np.pi) * np.real(n * np.fft.ifft(c))
    keep = tk <= t_max * (1 + 1e-12)
    est = truncation(c, y_full, sigma=sigma, dw=dw, period=PERIOD, t=tk[keep],
                     t_ref=0.01 * t_max)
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


@pytest.mark.parametrize("n", [8192, 32768])
def test_a_slow_modal_sum_is_not_underestimated(n):
    """Bug caught: the by-parts estimate alone (the error is then 8-16 times the
    estimate at some t), or the neglected octaves taken as no more than the last one kept
    (1.3 times at n = 32768): at t = q / pi the modes beyond Omega add up in phase to
    about 2.4 times the top octave's contribution. Every sample in [0.1, 1] is compared
    with its own estimate; measured with `truncation`: at most 0.17 and 0.44 of it."""
    w = (np.arange(1, 4001) - 0.5) ** 2 * np.pi ** 2      # far beyond the top sample
    H = lambda s: np.sum(4.0 / (s[:, None] ** 2 + w[None, :] ** 2), axis=1)
    t, y, est = _invert(H, n)
    m = t >= 0.1
    ref = np.concatenate([(4 * np.sin(np.outer(tt, w)) / w).sum(axis=1)
                          for tt in np.array_split(t[m], max(1, m.sum() // 512))])
    ratio = np.abs(y[m] - ref) / est[m]
    assert ratio.max() <= 1.0, (ratio.max(), t[m][np.argmax(ratio)])
