"""Certified undamped natural frequencies of a chain.

Method: the Wittrick-Williams count ``J(omega)`` of :mod:`flexdyn.tmm.sweep`
(exact dynamic stiffness of every member, block elimination along the chain,
member clamped-clamped counts ``J0``) and bisection on that count
(:func:`flexdyn.roots.real.bisect_by_count`). Each reported frequency is enclosed
in ``[lower, upper]`` with ``J(lower) = index`` and ``J(upper) = index + multiplicity``:
the count proves that no frequency below the bound is missed and none is spurious.
Rigid-body (zero-frequency) modes are counted from the chain's kinematics and
checked against the count just above zero.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flexdyn.errors import InputError, ModelError, NumericalError
from flexdyn.roots.real import bisect_by_count
from flexdyn.tmm.chainsweep import count_below

__all__ = ["natural_frequencies", "NaturalFrequencies"]

CERTIFICATE = ("Wittrick-Williams count on the exact dynamic stiffness; every frequency "
               "enclosed in [lower, upper] by the count, none missed below the bound")


@dataclass(frozen=True)
class NaturalFrequencies:
    """Undamped natural frequencies (rad/s), each with a certified enclosure.

    Attributes
    ----------
    omega : ndarray
        Nonzero natural frequencies, ascending, repeated by multiplicity.
    lower, upper : ndarray
        Enclosures ``lower <= omega_true <= upper`` (same length as ``omega``).
    multiplicity : ndarray of int
        Multiplicity of each listed frequency's eigenvalue.
    rigid_body_modes : int
        Zero-frequency modes (rigid-body motions and mechanisms).
    bound : float
        Every natural frequency below ``bound`` is listed (after the rigid modes).
    evaluations : int
        Number of count evaluations (frequencies).
    certificate : str
        How the values were certified.
    """

    omega: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    multiplicity: np.ndarray
    rigid_body_modes: int
    bound: float
    evaluations: int
    model_name: str = "model"
    certificate: str = field(default=CERTIFICATE)

    @property
    def hz(self) -> np.ndarray:
        """Frequencies in Hz."""
        return self.omega / (2.0 * np.pi)

    @property
    def max_relative_uncertainty(self) -> float:
        if self.omega.size == 0:
            return 0.0
        return float(np.max((self.upper - self.lower) / (2.0 * self.omega)))

    def to_dict(self) -> dict:
        """The CLI's JSON: ``omega``, ``hz``, ``rigid_body_modes`` and the certificate."""
        return {
            "omega": self.omega.tolist(),
            "hz": self.hz.tolist(),
            "rigid_body_modes": int(self.rigid_body_modes),
            "certificate": {
                "method": self.certificate,
                "complete_below_rad_s": float(self.bound),
                "max_relative_half_width": self.max_relative_uncertainty,
                "multiplicity": self.multiplicity.tolist(),
            },
        }

    def table(self) -> str:
        """Plain-text table."""
        lines = [f"{self.model_name}: {self.omega.size} natural frequencies "
                 f"(+{self.rigid_body_modes} rigid-body), certified complete below "
                 f"{self.bound:.6g} rad/s",
                 f"{'mode':>5} {'omega [rad/s]':>22} {'f [Hz]':>22} {'+/- (rel.)':>10} mult"]
        for i, (w, lo, hi, m) in enumerate(zip(self.omega, self.lower, self.upper,
                                               self.multiplicity), start=1):
            lines.append(f"{i:5d} {w:22.15g} {w / (2 * np.pi):22.15g} "
                         f"{(hi - lo) / (2 * w):10.1e} {m:4d}")
        lines.append(f"certified: {self.certificate}")
        return "\n".join(lines)

    def _repr_html_(self) -> str:  # Jupyter: tables and inline figures
        return __import__("flexdyn.notebook", fromlist=["repr_html"]).repr_html(self)


def _low_bound(chain, r):
    """A frequency above zero and below the first nonzero one where the count is reliable."""
    scale = chain.frequency_scale()
    lo = 1e-6 * scale
    for _ in range(12):
        j = int(count_below(chain, np.array([lo]))[0])
        if j == r:
            return lo
        if j > r:        # genuine modes below lo: go lower
            lo *= 1e-2
        else:            # count lost a rigid mode to rounding: go higher
            lo *= 10.0
    raise NumericalError(
        f"the count near zero frequency does not match the {r} rigid-body mode(s) found "
        "from the kinematics", status="inconsistent-count",
        advice="check for extremely soft springs or extreme parameter ratios")


def natural_frequencies(chain, *, count: int | None = None, omega_max: float | None = None,
                        rtol: float = 4e-15) -> NaturalFrequencies:
    """Every undamped natural frequency up to a count or a bound, certified.

    Parameters
    ----------
    chain : Chain
        An undamped chain.
    count : int, optional
        Number of nonzero natural frequencies wanted (the lowest ``count``).
    omega_max : float, optional
        All natural frequencies below ``omega_max`` (rad/s) instead.
    rtol : float
        Relative width at which enclosures stop shrinking (a few ulps).

    Returns
    -------
    NaturalFrequencies

    Examples
    --------
    >>> from flexdyn.model import Beam, Chain
    >>> cantilever = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0)],
    ...                    left="clamped", right="free")
    >>> r = natural_frequencies(cantilever, count=3)
    >>> [round(float(w) ** 0.5, 12) for w in r.omega]
    [1.875104068712, 4.694091132974, 7.854757438238]
    """
    if (count is None) == (omega_max is None):
        raise InputError("give exactly one of count and omega_max", item="natural_frequencies")
    if count is not None and (isinstance(count, bool) or not isinstance(count, (int, np.integer))
                              or count < 1):
        raise InputError(f"count must be a positive integer (got {count!r})", field="count")
    if omega_max is not None and not (np.isfinite(omega_max) and omega_max > 0):
        raise InputError(f"omega_max must be a positive number (got {omega_max!r})",
                         field="omega_max")
    if chain.damped:
        raise ModelError("the model is damped; undamped natural frequencies do not apply "
                         "(use complex eigenvalues)", source=chain.source, item="elements")
    r = chain.rigid_body_modes()
    lo = _low_bound(chain, r)
    evals = 1
    if count is not None:
        hi = max(2.0 * lo, chain.frequency_scale())
        while True:
            j_hi = int(count_below(chain, np.array([hi]))[0])
            evals += 1
            if j_hi >= r + count:
                break
            hi *= 2.0 if j_hi > r else 4.0
            if hi > 1e300:
                raise NumericalError("could not bracket the requested frequencies",
                                     status="no-bracket")
    else:
        hi = float(omega_max)
        if hi <= lo:
            return NaturalFrequencies(omega=np.zeros(0), lower=np.zeros(0), upper=np.zeros(0),
                                      multiplicity=np.zeros(0, int), rigid_body_modes=r,
                                      bound=hi, evaluations=evals, model_name=chain.name)
        j_hi = int(count_below(chain, np.array([hi]))[0])
        evals += 1
    brackets, n_eval = bisect_by_count(lambda w: count_below(chain, w), lo, hi, rtol=rtol,
                                       j_lo=r, j_hi=j_hi)
    evals += n_eval
    omega, lower, upper, mult = [], [], [], []
    for b in brackets:
        for _ in range(b.multiplicity):
            omega.append(b.value)
            lower.append(b.lower)
            upper.append(b.upper)
            mult.append(b.multiplicity)
    omega, lower, upper, mult = map(np.asarray, (omega, lower, upper, mult))
    bound = hi
    if count is not None and omega.size > count:
        bound = float(upper[count - 1])
        omega, lower, upper, mult = omega[:count], lower[:count], upper[:count], mult[:count]
    return NaturalFrequencies(omega=omega, lower=lower, upper=upper,
                              multiplicity=mult.astype(int), rigid_body_modes=r, bound=bound,
                              evaluations=evals, model_name=chain.name)
