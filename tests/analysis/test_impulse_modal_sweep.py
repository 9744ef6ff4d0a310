"""Impulse responses, modal state-space models and sweeps against independent references.

References: the modal residue sum h(t) = sum 2 Re(R_k e^{s_k t}) with eigenvalues from
the certified search and residues by contour integrals; time integration of the modal
state-space model (scipy.signal); the exact frequency response; the closed form of a
single-degree-of-freedom oscillator; the certified eigenvalues at each sweep value.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flexdyn.analysis.eigenvalues import eigenvalues
from flexdyn.analysis.frf import frequency_response
from flexdyn.analysis.impulse import impulse_response, step_response
from flexdyn.analysis.modal_model import modal_model
from flexdyn.analysis.sweep import parse_param, run_sweep, set_path, track
from flexdyn.errors import InputError
from flexdyn.model import Beam, Chain, GroundSpring, PointMass


def kv_cantilever(eta=0.02):
    return Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0, kelvin_voigt=eta)],
                 left="clamped", right="free")


def modal_sum(chain, t, inp, out, region):
    ev = eigenvalues(chain, region=region)
    y = np.zeros_like(t)
    th = np.exp(2j * np.pi * (np.arange(48) + 0.5) / 48)
    for s in ev.values:
        rho = 0.1 * abs(s)
        H = frequency_response(chain, input=inp, output=out, s=s + rho * th).response
        R = np.mean(H * rho * th)
        y += (2 * np.real(R * np.exp(s * t))) if s.imag > 0 else np.real(R * np.exp(s * t))
    return y


def test_impulse_within_its_error_estimate_of_the_modal_sum():
    chain = kv_cantilever()
    h = impulse_response(chain, input="right:V", output="right:w", t_max=10.0)
    # modes beyond the region (overdamped, s < -49 1/s) are negligible for t > 1 s
    ref = modal_sum(chain, h.t, "right:V", "right:w", (-49.0, 0.0, 1.0, 2000.0))
    m = h.t > 1.0
    assert np.all(np.abs(h.y[m] - ref[m]) <= h.error[m] + 1e-9 * np.max(np.abs(ref)))
    assert h.error_estimate < 1e-4 * np.max(np.abs(h.y)) and not h.unsafe


def test_step_response_of_a_point_oscillator():
    """Mass on a damped spring: closed form 1/k (1 - e^{-zeta w t}(cos wd t + ...))."""
    m, k, c = 2.0, 800.0, 8.0
    chain = Chain([GroundSpring(k=k, c=c), PointMass(mass=m)], left="sliding", right="sliding")
    r = step_response(chain, input="right:V", output="right:w", t_max=2.0)
    wn = np.sqrt(k / m)
    z = c / (2 * np.sqrt(k * m))
    wd = wn * np.sqrt(1 - z * z)
    t = r.t
    ref = (1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z) * np.sin(wd * t))) / k
    m_ = t > r.t_ref
    assert np.all(np.abs(r.y[m_] - ref[m_]) <= r.error[m_])
    assert np.max(np.abs(r.y[m_] - ref[m_])) < 1e-6 / k


def test_impulse_bad_t_max():
    with pytest.raises(InputError, match="t_max"):
        impulse_response(kv_cantilever(), input="right:V", output="right:w", t_max=-1.0)


@pytest.mark.parametrize("chain,tol", [
    (Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0)], left="clamped", right="free"), 1e-5),
    (Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0)], left="free", right="free"), 1e-4),
    (Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0, kelvin_voigt=0.005),
            PointMass(mass=0.2)], left="clamped", right="free"), 1e-4),
])
def test_modal_model_reproduces_the_exact_frf_below_truncation(chain, tol):
    """With the static correction the model matches the exact FRF below half the
    truncation frequency to the stated tolerance (relative to the largest value)."""
    mm = modal_model(chain, inputs=["right:V", "left:M"], outputs=["right:w", "left:psi"],
                     modes=6)
    w = np.linspace(0.3, 0.5 * mm.truncation, 300)
    Hm = mm.response(w)
    for j, inp in enumerate(mm.inputs):
        for i, out in enumerate(mm.outputs):
            ex = frequency_response(chain, input=inp, output=out, omega=w).response
            assert np.max(np.abs(Hm[:, i, j] - ex)) <= tol * np.max(np.abs(ex)), (inp, out)
    ss = mm.statespace()
    assert ss.nstates == mm.n_states
    frd = mm.frd(w[:5])
    assert_allclose(np.asarray(frd.frdata)[0, 0, :], Hm[:5, 0, 0], rtol=1e-12)


def test_modal_model_time_response_matches_fft_impulse():
    """Impulse response of the modal model (integrated by scipy) vs the inverse FFT."""
    from scipy.signal import impulse
    chain = kv_cantilever(0.01)
    mm = modal_model(chain, inputs=["right:V"], outputs=["right:w"], modes=4,
                     static_correction=False)
    h = impulse_response(chain, input="right:V", output="right:w", t_max=5.0)
    t = h.t[h.t > 0.5]
    _, y = impulse((mm.A, mm.B, mm.C, mm.D), T=t)
    # the truncated (higher) modes decay like exp(-eta w^2 t / 2): gone after 0.5 s
    assert np.max(np.abs(y - h.y[h.t > 0.5])) < 1e-4 * np.max(np.abs(h.y))


def test_sweep_paths_and_tracking():
    data = {"boundary": {"left": "pinned", "right": "free"},
            "elements": [{"type": "joint", "controller": {"kp": 400.0, "kd": 20.0}},
                         {"type": "beam", "length": 0.5, "EI": 10.0, "mass_per_length": 1.0}]}
    path, values = parse_param("elements[0].controller.kd=5:40:4")
    assert path == "elements[0].controller.kd"
    assert_allclose(values, [5.0, 5.0 + 35.0 / 3, 5.0 + 70.0 / 3, 40.0])
    for bad in ("elements[5].length", "elements[1].lenght", "boundary", "elements[1].EI.x"):
        with pytest.raises(InputError, match="does not exist|section|malformed"):
            set_path(data, bad, 1.0)
    sw = run_sweep(data, path=path, values=values, region=(-40.0, 1.0, -1.0, 300.0), workers=1,
                   progress=False)
    for v, e in zip(values, sw.eigenvalues):
        ref = eigenvalues(__import__("flexdyn.model.files", fromlist=["x"]).chain_from_dict(
            set_path(data, path, float(v))), region=(-40.0, 1.0, -1.0, 300.0)).values
        assert_allclose(e, ref, rtol=1e-12)
    # the loci partition the roots of every step (upper half plane), each used once
    for k, e in enumerate(sw.eigenvalues):
        col = sw.loci[:, k]
        assert_allclose(np.sort_complex(col[np.isfinite(col)]),
                        np.sort_complex(e[e.imag >= 0]), rtol=0)


def test_track_connects_crossing_roots():
    a = np.linspace(0, 1, 6)
    steps = [np.array([complex(x, 1 + x), complex(1 - x, 2 - x)]) for x in a]
    loci = track(steps)
    assert loci.shape == (2, 6)
    first = loci[np.argmin(np.abs(loci[:, 0] - 1j))]
    assert_allclose(first, [complex(x, 1 + x) for x in a])


def test_sweep_on_a_dask_local_cluster():
    distributed = pytest.importorskip("distributed")
    data = {"boundary": {"left": "pinned", "right": "free"},
            "elements": [{"type": "joint", "controller": {"kp": 400.0, "kd": 20.0}},
                         {"type": "beam", "length": 0.5, "EI": 10.0, "mass_per_length": 1.0}]}
    values = np.array([0.4, 0.5, 0.6])
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        sw = run_sweep(data, path="elements[1].length", values=values,
                       region=(-40.0, 1.0, -1.0, 300.0), scheduler=client, progress=False)
    local = run_sweep(data, path="elements[1].length", values=values,
                      region=(-40.0, 1.0, -1.0, 300.0), workers=1, progress=False)
    for a, b in zip(sw.eigenvalues, local.eigenvalues):
        assert_allclose(a, b, rtol=1e-13)
