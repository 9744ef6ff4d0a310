"""Frequency responses of chains, exact at every frequency (batched, no loop over omega).

The response of a state variable ``w, psi, M, V`` at one station to a unit harmonic
load at another station -- a transverse force ``F`` (``V`` input, +z) or a couple
``C`` (``M`` input, in the sense of ``psi``) -- is obtained from two sweeps that
meet at the output station (:func:`flexdyn.tmm.program.station_states`).
Conventions: :mod:`flexdyn.tmm`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.analysis.stations import parse_station_quantity
from flexdyn.errors import InputError
from flexdyn.tmm.program import station_states
from flexdyn.tmm.laplace import Laplace

__all__ = ["frequency_response", "responses", "FrequencyResponse", "omega_grid", "UNITS"]

UNITS = {("V", "w"): "m/N", ("V", "psi"): "rad/N", ("V", "M"): "N m/N", ("V", "V"): "N/N",
         ("M", "w"): "m/(N m)", ("M", "psi"): "rad/(N m)", ("M", "M"): "N m/(N m)",
         ("M", "V"): "N/(N m)"}


@dataclass(frozen=True)
class FrequencyResponse:
    """A frequency response ``H(i omega)`` (complex), per unit input.

    Attributes
    ----------
    omega : ndarray (n,)
        rad/s.
    response : ndarray (n,) complex
    input_station, input_kind : int, str
        Load station and kind (``V`` force, ``M`` couple).
    output_station, output_quantity : int, str
    units : str
    model_name : str
    """

    omega: np.ndarray
    response: np.ndarray
    input_station: int
    input_kind: str
    output_station: int
    output_quantity: str
    units: str
    model_name: str = "model"

    @property
    def magnitude(self) -> np.ndarray:
        return np.abs(self.response)

    @property
    def phase_deg(self) -> np.ndarray:
        return np.degrees(np.unwrap(np.angle(self.response)))

    @property
    def label(self) -> str:
        return (f"{self.output_quantity}[{self.output_station}] / "
                f"{self.input_kind}[{self.input_station}]")

    def to_dict(self) -> dict:
        """``{"omega": [...], "re": [...], "im": [...]}`` (non-finite values as null)."""
        def clean(a):
            finite = np.isfinite(a)
            if finite.all():
                return a.tolist()
            return [x if ok else None for x, ok in zip(a.tolist(), finite.tolist())]
        return {"omega": self.omega.tolist(), "re": clean(self.response.real),
                "im": clean(self.response.imag)}

    def describe(self) -> dict:
        """What the numbers are: ``{"model", "transfer_function", "input", "output",
        "units", "omega_units"}`` (the command line and ``flexdyn run`` put it in front of
        :meth:`to_dict` in their JSON)."""
        return {"model": self.model_name, "transfer_function": self.label,
                "input": f"{self.input_station}:{self.input_kind}",
                "output": f"{self.output_station}:{self.output_quantity}",
                "units": self.units, "omega_units": "rad/s"}

    def to_csv(self) -> str:
        """CSV with a first comment line naming the model, the transfer function and its
        units (``# cantilever: H = w[1] / V[1] [m/N]``); columns in those units."""
        u = self.units
        rows = [f"# {self.model_name}: H = {self.label} [{u}]",
                f"omega [rad/s],re H [{u}],im H [{u}],|H| [{u}],phase [deg]"]
        ph = self.phase_deg
        for w, h, p in zip(self.omega, self.response, ph):
            rows.append(f"{w:.17g},{h.real:.17g},{h.imag:.17g},{abs(h):.17g},{p:.10g}")
        return "\n".join(rows) + "\n"

    def plot(self, kind: str = "bode", **kw):
        """Draw it: ``kind`` = ``bode``, ``nyquist`` (polar) or ``popov`` (modified polar)."""
        from flexdyn.plotting import tmm as P

        return {"bode": P.bode, "nyquist": P.nyquist, "popov": P.popov}[kind](self, **kw)

    def _repr_html_(self) -> str:  # Jupyter: tables and inline figures
        return __import__("flexdyn.notebook", fromlist=["repr_html"]).repr_html(self)


def _units(inp, out):
    if (inp, out) in UNITS:
        return UNITS[(inp, out)]
    num = {"u": "m", "v": "m", "w": "m", "tx": "rad", "ty": "rad", "tz": "rad", "psi": "rad",
           "N": "N", "Vy": "N", "Vz": "N", "V": "N", "T": "N m", "My": "N m", "Mz": "N m",
           "M": "N m"}[out]
    den = "N" if inp in ("N", "V", "Vy", "Vz") else "N m"
    return f"{num}/{den}" if den == "N" else f"{num}/({den})"


def omega_grid(text: str, *, log: bool, what: str = "--omega") -> np.ndarray:
    """Parse ``MIN:MAX:POINTS`` (a grid) or ``OMEGA`` (one frequency), in rad/s.

    At most :data:`flexdyn.limits.MAX_OMEGA_POINTS` points (checked before any
    allocation).

    Examples
    --------
    >>> omega_grid("1:100:3", log=True)
    array([  1.,  10., 100.])
    >>> omega_grid("100", log=False)
    array([100.])
    """
    from flexdyn.limits import MAX_OMEGA_POINTS

    parts = str(text).split(":")
    if len(parts) == 1:
        try:
            w = float(parts[0])
        except ValueError:
            raise InputError(f"expected MIN:MAX:POINTS or one frequency, got {text!r}",
                             item=what) from None
        if not (np.isfinite(w) and w >= 0):
            raise InputError(f"a frequency must be finite and >= 0, got {text!r}", item=what)
        return np.array([w])
    if len(parts) != 3:
        raise InputError(f"expected MIN:MAX:POINTS, got {text!r}", item=what)
    try:
        lo, hi = float(parts[0]), float(parts[1])
        n = int(parts[2])
    except ValueError:
        raise InputError(f"expected MIN:MAX:POINTS with numbers, got {text!r}", item=what) from None
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo < 0 or hi <= lo:
        raise InputError(f"need 0 <= MIN < MAX, got {text!r}", item=what)
    if n < 1:
        raise InputError(f"POINTS must be at least 1, got {n}", item=what)
    if n > MAX_OMEGA_POINTS:
        from flexdyn.limits import limit_message

        raise InputError(limit_message(n, limit=MAX_OMEGA_POINTS,
                                       what="the points of a frequency grid"), item=what)
    if log:
        if lo <= 0:
            raise InputError("a logarithmic grid needs MIN > 0", item=what)
        return np.geomspace(lo, hi, n)
    return np.linspace(lo, hi, n)


def _responses(chain, lap, input, outputs):
    """``(n_s, n_out)`` responses of ``outputs`` ((station, quantity) pairs) to a unit load
    ``input`` (station, force): one solution of ``chain`` at ``lap`` per output station.

    One station at a time: the solution at several stations in one call records the
    sweep's state at every node between them, memory ``n_s x`` chain length."""
    K = chain.kind
    i_st, i_kind = input
    f = np.zeros((lap.n, K.d, 1), dtype=lap.dtype)
    f[:, K.forces.index(i_kind), 0] = 1.0
    out = np.empty((lap.n, len(outputs)), dtype=complex)
    for st in sorted({st for st, _ in outputs}):
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            u, p = station_states(chain.program, lap, loads={i_st: f}, nrhs=1,
                                  stations=[st])[st]
        for j, (sj, q) in enumerate(outputs):
            if sj == st:
                out[:, j] = u[:, K.dofs.index(q), 0] if q in K.dofs else \
                    p[:, K.forces.index(q), 0]
    return out


def responses(chain, *, input: str, outputs, s) -> np.ndarray:
    """``H(s)`` of several outputs to one load, shape ``(n_s, n_out)``, one solution per
    output station (outputs at the same station share it).

    ``input`` is ``"STATION:V|M"`` and ``outputs`` are ``"STATION:w|psi|M|V"`` as in
    :func:`frequency_response` (a chain, not a structure).
    """
    K = chain.kind
    inp = parse_station_quantity(input, chain, allowed=K.forces, what="--input")
    outs = [parse_station_quantity(o, chain, allowed=K.public_names, what="--output")
            for o in outputs]
    return _responses(chain, Laplace.from_s(np.atleast_1d(np.asarray(s, dtype=complex))),
                      inp, outs)


def frequency_response(chain, *, input: str | tuple, output: str | tuple,
                       omega=None, s=None) -> FrequencyResponse:
    """Frequency response of one state variable to a unit harmonic load.

    Parameters
    ----------
    chain : Chain
    input : str or (int, str)
        ``"STATION:V"`` (force) or ``"STATION:M"`` (couple); station ``0..n``,
        ``left`` or ``right``.
    output : str or (int, str)
        ``"STATION:w|psi|M|V"``.
    omega : array_like, optional
        Frequencies (rad/s); ``s = i omega``.
    s : array_like, optional
        Complex Laplace values instead of ``omega`` (the result is then ``H(s)``).

    Returns
    -------
    FrequencyResponse

    A :class:`~flexdyn.model.structure.Structure` takes ``"NODE:DOF"`` ports instead
    (:func:`flexdyn.analysis.structure.node_response`).
    """
    from flexdyn.model.structure import Structure

    if isinstance(chain, Structure):
        from flexdyn.analysis.structure import node_response

        return node_response(chain, input=input, output=output, omega=omega, s=s)
    K = chain.kind
    inputs = K.forces
    outputs = K.public_names
    i_st, i_kind = (parse_station_quantity(input, chain, allowed=inputs, what="--input")
                    if isinstance(input, str) else input)
    o_st, o_q = (parse_station_quantity(output, chain, allowed=outputs, what="--output")
                 if isinstance(output, str) else output)
    if (omega is None) == (s is None):
        raise InputError("give exactly one of omega and s", item="frequency_response")
    if omega is not None:
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        lap = Laplace.from_omega(omega) if not chain.damped else Laplace.from_s(1j * omega)
        axis = omega
    else:
        lap = Laplace.from_s(s)
        axis = lap.s
    h = _responses(chain, lap, (i_st, i_kind), [(o_st, o_q)])[:, 0]
    return FrequencyResponse(omega=np.asarray(axis), response=h, input_station=i_st,
                             input_kind=i_kind, output_station=o_st, output_quantity=o_q,
                             units=_units(i_kind, o_q), model_name=chain.name)
