"""Certified undamped natural frequencies of a chain.

Method: the Wittrick-Williams count ``J(omega)`` of :mod:`flexdyn.tmm.sweep` (exact
dynamic stiffness of every member, block elimination along the chain, member
clamped-clamped counts ``J0``). The eigenvalues are *isolated* by bisection on the count
(:func:`flexdyn.roots.real.bisect_by_count`), *refined* superlinearly by the Illinois
method on the chain's entire characteristic function (real on the undamped path, one
sign change per simple eigenvalue), and *certified* by the count evaluated with
rounding-error bounds at both ends of every enclosure: ``J(lower) = index`` and
``J(upper) = index + multiplicity`` hold for every matrix within the bounds, so no
frequency below the bound is missed and none is spurious. An end whose count is not
certain is moved outward until it is (the enclosure is widened, honestly, and the
certificate says so). Rigid-body (zero-frequency) modes are counted from the chain's
kinematics and checked against the certified count just above zero.

Two strategies, chosen by the work of a round (brackets x points x operations, see
:data:`LEAN_WORK`): for small programs a round's overhead dominates, so rounds are fat
(8-sections of the count, every enclosure end tried at six distances at once); for long
chains asked for many modes each evaluation is costly, so the search is lean (the
isolation cut at the ``count`` asked for, bisection, Brent's method to the last digits on
the values the counts' sweeps yield as well (:meth:`Program.count_and_value`), and each
end certified where its margin ratio predicts, :func:`flexdyn.roots.real.certify_brackets`
with ``lean=True``). Either way only certified counts make the enclosures.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from flexdyn.errors import InputError, ModelError, NumericalError
from flexdyn.roots.real import (bisect_by_count, brent, certify_brackets, illinois,
                                refine_by_count)
from flexdyn.tmm.laplace import Laplace

__all__ = ["natural_frequencies", "NaturalFrequencies", "PHASE_LIMIT"]

CERTIFICATE = ("Wittrick-Williams count on the exact dynamic stiffness with rounding-error "
               "bounds; every frequency enclosed in [lower, upper] by certified counts (every "
               "pivot's sign certain at both ends), none missed below the bound")

#: points per bracket and round of the count's k-section
SECTION = 7
#: Illinois on the characteristic function down to this relative width (the last digits
#: come from the count's k-section, see :func:`flexdyn.roots.real.refine_by_count`)
ILLINOIS_RTOL = 1e-11

#: a chain of point elements has all its natural frequencies below this (rad/s; beyond
#: it ``omega^2`` would overflow); a count not reached there does not exist
LUMPED_LIMIT = 1e150

#: Illinois stops when fewer than this fraction of the brackets is still active (the
#: count's k-section finishes them)
ILLINOIS_TAIL = 0.2

#: brackets x points x operations per round above which evaluations cost more than a
#: round's overhead and the lean strategy (fewer points, more rounds) is used
LEAN_WORK = 20_000
#: ... where Brent's method leaves only this fraction of the brackets to the count's
#: k-section
LEAN_TAIL = 0.05

#: largest wave phase (rad) of a member for which double precision can certify counts
PHASE_LIMIT = 1e11

#: Relative perturbation of the model's inertias and stiffnesses that the rounding of the
#: members' arguments amounts to (``lambda = (rhoA omega^2 L^4 / EI)^(1/4)``, ``x^2``, the
#: Timoshenko series' alpha, beta, phi and ``s^2`` each carry a few ulps): the counts are
#: exact for a model perturbed so, whose eigenvalues lie within half of it (min-max: a
#: relative change ``e`` of every inertia or stiffness moves ``omega`` by at most ``e/2``);
#: every enclosure is widened by that much.
PARAMETER_ROUNDING = 64 * np.finfo(float).eps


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
        Multiplicity of each listed frequency's eigenvalue (or of the cluster its
        enclosure holds).
    rigid_body_modes : int
        Zero-frequency modes (rigid-body motions and mechanisms).
    bound : float
        Every natural frequency below ``bound`` is listed (after the rigid modes).
    evaluations : int
        Number of count and characteristic-function evaluations (frequencies).
    widened : int
        Number of enclosures widened because a count at their end was not certain.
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
    widened: int = 0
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
        """The CLI's JSON: values, enclosures, rigid-body modes and the certificate."""
        return {
            "omega": self.omega.tolist(),
            "hz": self.hz.tolist(),
            "lower": self.lower.tolist(),
            "upper": self.upper.tolist(),
            "rigid_body_modes": int(self.rigid_body_modes),
            "certificate": {
                "method": self.certificate,
                "complete_below_rad_s": float(self.bound),
                "max_relative_half_width": self.max_relative_uncertainty,
                "multiplicity": self.multiplicity.tolist(),
                "widened_enclosures": int(self.widened),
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
        note = f" ({self.widened} enclosure(s) widened to where the count is certain)" \
            if self.widened else ""
        lines.append(f"certified: {self.certificate}{note}")
        return "\n".join(lines)

    def _repr_html_(self) -> str:  # Jupyter: tables and inline figures
        return __import__("flexdyn.notebook", fromlist=["repr_html"]).repr_html(self)


def _counter(prog):
    state = {"n": 0, "memo": None}

    def fast(w):
        w = np.asarray(w, dtype=float)
        state["n"] += w.size
        memo = state["memo"]
        if memo is None:
            return prog.count_below(w)
        # lean: the count's sweep yields the characteristic value too; kept for Brent
        c, sg, lg = prog.count_and_value(w)
        memo.update(zip(w.tolist(), zip(sg.tolist(), lg.tolist())))
        return c

    def certified(w, ratio=False, reevaluate=True):
        w = np.asarray(w, dtype=float)
        state["n"] += w.size
        return prog.count_below(w, certify=True, ratio=ratio, reevaluate=reevaluate)

    def value(w):
        w = np.asarray(w, dtype=float)
        memo = state["memo"]
        if memo is None:
            state["n"] += w.size
            return prog.real_characteristic(w)
        sg, lg = np.empty(w.shape), np.empty(w.shape)
        new = []
        for i, x in enumerate(w.tolist()):
            if x in memo:
                sg[i], lg[i] = memo[x]
            else:
                new.append(i)
        if new:
            new = np.asarray(new)
            state["n"] += new.size
            sg[new], lg[new] = prog.real_characteristic(w[new])
        return sg, lg

    return fast, certified, value, state


#: the search for a low bound gives up when the count it cannot certify is this far above
#: the rigid-body modes (its points are then above the first natural frequencies)
LOW_GIVE_UP = 4


def _low_bound(prog, r, certified):
    """A frequency above zero and below the first nonzero one whose count is certain."""
    scale = prog.frequency_scale()
    lo = 1e-6 * scale
    above = None             # the lowest point whose count is certain and above r
    for _ in range(40):
        j, ok = certified(np.array([lo]))
        j, ok = int(j[0]), bool(ok[0])
        if ok and j == r:
            return lo
        if ok and j > r:     # genuine modes below lo: go lower
            above = (lo, j) if above is None or lo < above[0] else above
            lo *= 1e-2
        elif ok:             # certain and below the kinematic count: inconsistent
            break
        elif j > r + LOW_GIVE_UP:
            # not certain, and the count says modes lie below lo: a higher point cannot be
            # a low bound, and each costs more than the last (a 13-element chain whose
            # pivots are nowhere certain climbed for hours: 31 s per count at 4.5e5 rad/s)
            raise NumericalError(
                f"the count near zero frequency cannot be certified: no count up to "
                f"{lo:.3g} rad/s is certain, and there the count is already {j - r} above "
                f"the {r} rigid-body mode(s)", status="uncertain-count",
                advice="check for extremely soft springs, tiny inertias or extreme "
                       "parameter ratios")
        else:                # near zero the rigid modes make pivots singular: go higher
            lo *= 4.0
    else:
        if above is not None:
            # the search went down from certain counts and up from uncertain ones without
            # meeting a certain count of the rigid modes: uncertainty, not inconsistency
            raise NumericalError(
                f"the count near zero frequency cannot be certified: no count below "
                f"{above[0]:.3g} rad/s (where it is certainly {above[1] - r} above the {r} "
                f"rigid-body mode(s)) is certain", status="uncertain-count",
                advice="check for extremely soft springs, tiny inertias, extreme "
                       "parameter ratios, or very short stiff members (or parallel "
                       "elements of them) right after a pin or hinge")
    raise NumericalError(
        f"the count near zero frequency does not match the {r} rigid-body mode(s) found "
        "from the kinematics", status="inconsistent-count",
        advice="check for extremely soft springs or extreme parameter ratios")


#: points of the search for an upper bound evaluated together (a factor 2^(LADDER - 1):
#: not much beyond what the search needs, whose forms at high frequencies are costly)
LADDER = 4


def _in_range(chain, omega) -> bool:
    try:
        _check_range(chain, omega)
    except InputError:
        return False
    return True


def _check_range(chain, omega):
    """Refuse frequencies whose member phases double precision cannot certify."""
    worst, where = chain.max_phase(Laplace.from_omega(np.array([float(omega)])))
    if worst > PHASE_LIMIT:
        raise InputError(f"{omega:.6g} rad/s is beyond what double precision can certify for "
                         f"this model: the wave phase of {where} would "
                         f"be {worst:.3g} rad (limit {PHASE_LIMIT:.0e})", field="omega_max")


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
        Relative width at which refinement stops (a few ulps); certification then
        widens an enclosure only as far as its rounding-error bound requires.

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
    >>> bool(np.all((r.lower <= r.omega) & (r.omega <= r.upper)))
    True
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
    prog = chain.program
    fast, certified, value, stats = _counter(prog)
    r = prog.rigid_body_modes()
    lo = _low_bound(prog, r, certified)
    if count is not None:
        hi = max(2.0 * lo, prog.frequency_scale())
        lumped = not any(op.is_member for op in prog.ops)
        ladder = {}
        while True:
            _check_range(chain, hi)
            if hi not in ladder:
                # the counts the doubling below can visit next (hi times powers of two),
                # in one evaluation
                pts = hi * 2.0 ** np.arange(LADDER)
                while pts.size > 1 and not _in_range(chain, pts[-1]):
                    pts = pts[:pts.size // 2]
                ladder.update(zip(pts.tolist(), fast(pts).tolist()))
            j_hi = int(ladder[hi])
            if j_hi >= r + count:
                break
            if lumped and hi > LUMPED_LIMIT:
                # point elements only: finitely many modes, all below this bound
                raise InputError(f"the model has {j_hi - r} natural frequencies (point "
                                 f"elements only), fewer than the {count} asked for",
                                 field="count")
            hi *= 2.0 if j_hi > r else 4.0
    else:
        hi = float(omega_max)
        _check_range(chain, hi)
        if hi <= lo:
            return NaturalFrequencies(omega=np.zeros(0), lower=np.zeros(0), upper=np.zeros(0),
                                      multiplicity=np.zeros(0, int), rigid_body_modes=r,
                                      bound=hi, evaluations=stats["n"], model_name=chain.name)
    # the upper end must be certain (it bounds the completeness statement)
    hi, j_hi = _certain_point(certified, hi, +1)
    expected = min(j_hi - r, count) if count is not None else j_hi - r
    if expected * SECTION * max(getattr(prog, "n_ops", 1), 1) > LEAN_WORK and \
            hasattr(prog, "count_and_value"):
        stats["memo"] = {}        # lean: keep the values the counts' sweeps yield
    brackets, _ = bisect_by_count(fast, lo, hi, rtol=1e-9, j_lo=r, j_hi=j_hi,
                                  isolate=True)
    if count is not None:
        brackets, hi, j_hi = _first(brackets, count, r, hi, j_hi, certified)
    lean = len(brackets) * SECTION * max(getattr(prog, "n_ops", 1), 1) > LEAN_WORK
    if lean:
        # costly evaluations: two rounds of bisection on the count (width / 4), Brent to
        # the last digits (starting from the values the counts' sweeps kept), the
        # count's k-section for the few it leaves
        brackets = refine_by_count(fast, brackets, rtol=1e-3, max_rounds=2, points=1)
        brackets = brent(value, brackets, rtol=rtol, tail=LEAN_TAIL)
    else:
        # two rounds of 8-section on the count (width / 81) make the value nearly linear
        # in each bracket, so that Illinois converges superlinearly from the start
        brackets = refine_by_count(fast, brackets, rtol=1e-3, max_rounds=2, points=SECTION)
        brackets = illinois(value, brackets, rtol=ILLINOIS_RTOL, tail=ILLINOIS_TAIL)
    brackets = refine_by_count(fast, brackets, rtol=rtol, points=SECTION)
    brackets, widened = certify_brackets(certified, brackets, lo=lo, hi=hi, j_lo=r,
                                         j_hi=j_hi, lean=lean)
    grow = 0.5 * PARAMETER_ROUNDING
    brackets = [replace(b, lower=b.lower * (1.0 - grow), upper=b.upper * (1.0 + grow))
                for b in brackets]
    omega, lower, upper, mult = [], [], [], []
    for b in brackets:
        for v in b.values():
            omega.append(v)
            lower.append(b.lower)
            upper.append(b.upper)
            mult.append(b.multiplicity)
    omega, lower, upper, mult = map(np.asarray, (omega, lower, upper, mult))
    bound = hi
    if count is not None and omega.size > count:
        # complete below the next enclosure's lower end, or below the lower end of an
        # enclosure that the cut at ``count`` splits (a multiple eigenvalue)
        split = lower[count] == lower[count - 1]
        bound = float(lower[count - 1] if split else lower[count])
        omega, lower, upper, mult = omega[:count], lower[:count], upper[:count], mult[:count]
    return NaturalFrequencies(omega=omega, lower=lower, upper=upper,
                              multiplicity=mult.astype(int), rigid_body_modes=r, bound=bound,
                              evaluations=stats["n"], model_name=chain.name, widened=widened)


def _first(brackets, count, r, hi, j_hi, certified):
    """The isolated brackets of the lowest ``count`` frequencies and a certified upper
    end between them and the next one: ``(brackets, hi, J(hi))``. (The search for an upper
    end doubles the frequency, so the isolation holds up to about twice as many
    eigenvalues as asked for; refining and certifying them all would waste the work.)
    Everything is kept when the cut cannot be certified."""
    keep = [b for b in brackets if b.index < r + count]
    rest = brackets[len(keep):]
    if not rest or not keep:
        return brackets, hi, j_hi
    a, b = keep[-1].upper, rest[0].lower
    cut = 0.5 * (a + b) if b > a else a
    j, ok = certified(np.array([cut]))
    if not ok[0] or int(j[0]) != keep[-1].index + keep[-1].multiplicity:
        return brackets, hi, j_hi
    return keep, cut, int(j[0])


def _certain_point(certified, x, direction):
    """``x`` moved (outward in ``direction``) until its count is certain: ``(x, J)``."""
    step = 8.0 * np.finfo(float).eps * x
    for _ in range(60):
        j, ok = certified(np.array([x]))
        if ok[0]:
            return x, int(j[0])
        x = x + direction * step
        step *= 2.0
    raise NumericalError(f"the count near {x:.6g} rad/s is not certain in double precision",
                         status="uncertain-count",
                         advice="the model is too ill-conditioned at this frequency")

