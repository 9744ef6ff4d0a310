"""Rest-to-rest references: continuity classes and the smoothness check."""

import numpy as np
import pytest

from flexdyn.errors import InputError
from flexdyn.feedforward.reference import RestToRest, check_smoothness


@pytest.mark.parametrize("m", [1, 2, 3, 5])
def test_polynomial_reference_has_m_vanishing_derivatives(m):
    r = RestToRest(distance=0.7, duration=2.0, smoothness=m)
    assert r.evaluate(np.array([2.0]))[0] == pytest.approx(0.7, rel=1e-14)
    for k in range(1, m + 1):
        v = r.evaluate(np.array([0.0, 2.0]), derivative=k)
        assert np.all(np.abs(v) < 1e-12)
    # the derivative of order m + 1 jumps at the start
    assert abs(r.evaluate(np.array([1e-9]), derivative=m + 1)[0]) > 1e-3
    # derivatives are consistent with finite differences
    t = np.array([0.3, 0.9, 1.7])
    h = 1e-6
    fd = (r.evaluate(t + h) - r.evaluate(t - h)) / (2 * h)
    np.testing.assert_allclose(r.evaluate(t, derivative=1), fd, rtol=1e-7)


def test_cosine_derivatives():
    r = RestToRest(distance=1.0, duration=1.0, kind="cosine")
    t = np.array([0.2, 0.6])
    np.testing.assert_allclose(r.evaluate(t, derivative=1), 0.5 * np.pi * np.sin(np.pi * t))
    np.testing.assert_allclose(r.evaluate(t, derivative=2), 0.5 * np.pi**2 * np.cos(np.pi * t))
    assert r.continuity == 1


def test_check_smoothness_messages():
    check_smoothness(RestToRest(distance=1, duration=1, smoothness=2), required=2)
    with pytest.raises(InputError) as info:
        check_smoothness(RestToRest(distance=1, duration=1, smoothness=1), required=2,
                         source="a.yaml")
    msg = str(info.value)
    assert msg.startswith("a.yaml: reference: field 'smoothness'") and "C^1" in msg
    with pytest.raises(InputError) as info:
        check_smoothness(RestToRest(distance=1, duration=1, kind="cosine"), required=2)
    assert "field 'kind'" in str(info.value)


def test_bad_reference_fields():
    with pytest.raises(InputError):
        RestToRest(distance=0.0, duration=1.0)
    with pytest.raises(InputError):
        RestToRest(distance=1.0, duration=1.0, smoothness=9)
