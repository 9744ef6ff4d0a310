"""The explorer's analyses: the public analysis API, results as JSON-ready dictionaries.

Every number shown in the page comes from one of these functions, which call only
``flexdyn.analysis`` (``natural_frequencies``, ``mode_shapes``, ``frequency_response``,
``eigenvalues``, ``impulse_response``/``step_response``, ``set_path`` and ``track`` of
the sweeps) and ``flexdyn.model``. Errors are not caught here: an
:class:`~flexdyn.errors.InputError` or :class:`~flexdyn.errors.NumericalError`
reaches the page with the command line's text.
"""

from __future__ import annotations

import math

import numpy as np

from flexdyn.io.output import to_jsonable

__all__ = ["View", "default_view", "frequencies", "modes", "frf", "response", "eigen",
           "sweep_step", "sweep_loci", "panels_for"]

TWO_PI = 2.0 * math.pi
MAX_FRF_POINTS = 2000
MAX_MODES = 12
MAX_SWEEP_VALUES = 101


def _first(v):
    if isinstance(v, list):
        return v[0] if v else None
    return v


def default_view(chain) -> dict:
    """What the page computes first, from the model's ``analyses:`` section."""
    a = chain.analyses or {}
    freq = a.get("frequencies") or {}
    modes = a.get("modes") or {}
    frf_job = _first(a.get("frf")) or {}
    imp = _first(a.get("impulse")) or {}
    eig = a.get("eigenvalues") or {}
    sw = _first(a.get("sweep")) or {}
    K = chain.kind
    force = "V" if K.name == "planar_bending" else K.forces[-1]
    dof = "w" if K.name == "planar_bending" else K.dofs[0]
    omega = frf_job.get("omega")
    if omega:
        lo, hi, _ = str(omega).split(":")
        omega = f"{lo}:{hi}:400"
    region = eig.get("region") or sw.get("region")
    if not region:
        w = chain.frequency_scale()
        region = f"{-0.2 * w:.4g}:{0.02 * w:.4g}:{-0.01 * w:.4g}:{3 * w:.4g}"
    return {
        "count": int(freq.get("count") or 8),
        "modes": int(min(modes.get("count") or 4, MAX_MODES)),
        "points": int(min(modes.get("points") or 41, 201)),
        "frf": {"input": frf_job.get("input", f"right:{force}"),
                "output": frf_job.get("output", f"right:{dof}"),
                "omega": omega, "log": bool(frf_job.get("log", True))},
        "response": {"input": imp.get("input", f"right:{force}"),
                     "output": imp.get("output", f"right:{dof}"),
                     "t_max": float(imp.get("t_max") or 0.5),
                     "step": bool(imp.get("step", False))},
        "region": region,
        "sweep": sw.get("param"),
    }


# the page's panels in the order they are computed after an edit
def panels_for(chain) -> tuple:
    """Panels computed after an edit, quickest first (the Bode plot is one batched
    frequency response). A damped or controlled chain has no undamped
    frequencies: its table shows the certified eigenvalues in the model's region
    (``spectrum``), and its mode-shape panel the command line's message."""
    if chain.damped:
        return ("frf", "spectrum", "modes", "response")
    return ("frf", "frequencies", "modes", "response")


def frequencies(chain, *, count):
    """Certified natural frequencies (and the result object, for the other panels)."""
    from flexdyn.analysis.frequencies import natural_frequencies

    res = natural_frequencies(chain, count=int(count))
    d = res.to_dict()
    return res, to_jsonable({
        "omega": res.omega, "hz": res.hz, "lower": res.lower, "upper": res.upper,
        "multiplicity": res.multiplicity, "rigid_body_modes": res.rigid_body_modes,
        "bound": res.bound, "certificate": res.certificate,
        "max_relative_half_width": d["certificate"]["max_relative_half_width"],
        "model_name": res.model_name})


def modes(chain, *, count, points, freqs=None):
    """Mode shapes for the animation: the arm's axis and each mode's displacement."""
    from flexdyn.analysis.modes import mode_shapes

    count = int(min(count, MAX_MODES))
    if freqs is not None:
        count = min(count, freqs.omega.size)
    res = mode_shapes(chain, count=count, points=int(points), frequencies=freqs)
    out = []
    for m in res:
        item = {"number": m.number, "omega": m.omega, "hz": m.omega / TWO_PI,
                "rayleigh_error": m.rayleigh_error, "element": m.element}
        if m.position is not None:
            item.update(position=m.position, displacement=m.displacement)
        else:
            item.update(x=m.x, w=m.w)
        out.append(item)
    dim = "planar" if chain.state == "planar_bending" else (
        "frame" if chain.state == "planar_frame" else "spatial")
    return to_jsonable({"modes": out, "geometry": dim,
                        "stations": chain.station_positions() if dim == "planar" else None})


def _grid(chain, text, log, freqs):
    from flexdyn.analysis.frf import omega_grid

    if text:
        return omega_grid(text, log=log, what="frf.omega")
    if freqs is not None and freqs.omega.size:
        return np.geomspace(freqs.omega[0] / 10.0, freqs.omega[-1] * 1.5, 600)
    w = chain.frequency_scale()
    return np.geomspace(w / 100.0, 100.0 * w, 600)


def frf(chain, *, input, output, omega=None, log=True, freqs=None):
    """Frequency response for the Bode, Nyquist and modified polar (Popov) plots."""
    from flexdyn.analysis.frf import frequency_response

    grid = _grid(chain, omega, log, freqs)
    if grid.size > MAX_FRF_POINTS:
        from flexdyn.errors import InputError

        raise InputError(f"at most {MAX_FRF_POINTS} frequencies in the explorer "
                         f"(got {grid.size})", item="frf.omega")
    res = frequency_response(chain, input=input, output=output, omega=grid)
    h = res.response
    ok = np.isfinite(h)
    return to_jsonable({
        "omega": res.omega, "hz": res.omega / TWO_PI,
        "re": np.where(ok, h.real, np.nan), "im": np.where(ok, h.imag, np.nan),
        "magnitude": np.where(ok, np.abs(h), np.nan),
        "phase_deg": np.where(ok, res.phase_deg, np.nan),
        "popov_y": np.where(ok, res.omega * h.imag, np.nan),
        "label": res.label, "units": res.units, "omega_spec": _spec(grid, log)})


def _spec(grid, log):
    """The grid as the command line's ``--omega MIN:MAX:POINTS``."""
    return f"{grid[0]:.6g}:{grid[-1]:.6g}:{grid.size}" + (" --log" if log else "")


#: the page's time responses aim at a plot's accuracy (1e-4 of the peak; ``flexdyn
#: impulse`` aims at 1e-6), with at most 2^15 frequencies, so that they take a fraction
#: of a second; the error estimate shown is the method's own
RESPONSE_RTOL = 1e-4
RESPONSE_MAX_FREQUENCIES = 2**15


def response(chain, *, input, output, t_max, step=False, max_points=1500):
    """Impulse or step response by inverse FFT with its error estimate."""
    from flexdyn.analysis.impulse import impulse_response, step_response

    fn = step_response if step else impulse_response
    r = fn(chain, input=input, output=output, t_max=float(t_max), rtol=RESPONSE_RTOL,
           n_max=RESPONSE_MAX_FREQUENCIES)
    k = max(1, r.t.size // max_points)
    return to_jsonable({"t": r.t[::k], "y": r.y[::k], "error_estimate": r.error_estimate,
                        "peak": float(np.max(np.abs(r.y))), "rtol": RESPONSE_RTOL,
                        "kind": r.kind, "label": r.label, "units": r.units,
                        "unsafe": r.unsafe, "t_ref": r.t_ref})


def eigen(chain, *, region):
    """Certified eigenvalues in a rectangle of the s-plane, with the winding number."""
    from flexdyn.analysis.eigenvalues import eigenvalues

    ev = eigenvalues(chain, region=tuple(float(v) for v in region))
    return to_jsonable({
        "re": ev.values.real, "im": ev.values.imag, "multiplicity": ev.multiplicity,
        "hz": np.abs(ev.values) / TWO_PI, "wn": ev.wn, "zeta": ev.zeta,
        "winding_number": ev.winding_number, "region": list(ev.region),
        "boxes": [list(b) for b in ev.boxes], "evaluations": ev.evaluations,
        "certificate": ev.certificate, "model_name": ev.model_name})


def sweep_step(data, *, source, path, value, region):
    """One value of a parameter sweep: the model with ``path = value`` and its eigenvalues."""
    from flexdyn.analysis.eigenvalues import eigenvalues
    from flexdyn.analysis.sweep import set_path
    from flexdyn.model.files import chain_from_dict

    chain = chain_from_dict(set_path(data, path, float(value)), source=source)
    ev = eigenvalues(chain, region=tuple(float(v) for v in region))
    return ev.values, ev.winding_number


def sweep_loci(values, steps):
    """Connected loci (upper half plane) of the eigenvalues found so far."""
    from flexdyn.analysis.sweep import track

    roots = [np.asarray(e)[np.asarray(e).imag >= 0] if len(e) else np.asarray(e, complex)
             for e in steps]
    loci = track(roots)
    return to_jsonable({"values": list(values),
                        "loci": [{"re": L.real, "im": L.imag} for L in loci],
                        "steps": [{"re": np.asarray(e).real, "im": np.asarray(e).imag}
                                  for e in steps]})
