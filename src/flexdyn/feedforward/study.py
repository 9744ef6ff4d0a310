"""The whole feed-forward study of the paper on one link: design, peers, FE plant, metrics.

Steps (Macchelli & Melchiorri, Sections 4-5):

1. modal model and ``G~(s)`` (25) with ``N_m`` modes (``form``: the printed (25), the
   plain modal truncation or the static correction);
2. checks: frequencies against the transfer-matrix core and the FE prototype, the
   time response of ``G~`` against the FE prototype (Fig. 2), the convergence of ``G~``
   to the exact transfer function as ``N_m`` grows;
3. discretization (matched pole-zero as in the paper, ZOH for comparison), zeros,
   the perturbation (27) when zeros lie on the unit circle, steering along zeros (26);
4. every method applied to the FE plant (exact ZOH simulation of all its modes), with
   and without the digital PD; metrics.

Methods (:data:`METHODS`): ``steering`` (26), ``steering_zoh`` (the same on the ZOH
model), ``stable_inversion`` (discrete, anti-causal), ``dcp`` (continuous stable
inversion of ``G~``, interval-averaged and held), ``zpetc`` and ``feedback`` (the PD
alone).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from flexdyn.errors import InfeasibleError, InputError
from flexdyn.feedforward.convergence import ConvergenceTable, frf_convergence
from flexdyn.feedforward.dcp import choose_epsilon_continuous, stable_inversion_continuous
from flexdyn.feedforward.discretize import DiscreteModel, matched, zoh
from flexdyn.feedforward.fe_model import timoshenko_fe
from flexdyn.feedforward.inversion import stable_inversion_discrete, zpetc, zpetc_preview
from flexdyn.feedforward.link import RotatingLink
from flexdyn.feedforward.metrics import TrackingMetrics, tracking_metrics
from flexdyn.feedforward.reference import RestToRest, check_smoothness
from flexdyn.feedforward.simulation import closed_loop_spectral_radius, \
    simulate_tracking
from flexdyn.feedforward.statespace import StateSpace
from flexdyn.feedforward.steering import SteeringDesign, choose_epsilon, design_steering
from flexdyn.feedforward.timoshenko_modal import FORMS, ModalModel, modal_model
from flexdyn.feedforward.validation import FrequencyComparison, TimeResponseComparison, \
    compare_frequencies, compare_with_fe
from flexdyn.feedforward.zeros import split_zeros

__all__ = ["METHODS", "StudySettings", "FeedforwardStudy", "run_study"]

#: Longest pre-action window (samples) that is simulated.
MAX_PRE_SAMPLES = 20_000
METHODS = ("steering", "steering_zoh", "stable_inversion", "dcp", "zpetc", "feedback")
DISCRETIZATIONS = ("matched", "zoh")


@dataclass(frozen=True, kw_only=True)
class StudySettings:
    """Everything a study needs (SI units). Defaults are the paper's choices.

    Parameters
    ----------
    link : RotatingLink
    reference : RestToRest
    n_modes : int
        ``N_m`` of ``G~`` (4 in the paper).
    form : str
        Truncation of (25), see :data:`flexdyn.feedforward.timoshenko_modal.FORMS`.
    sampling_time : float
        ``Ts`` (0.005 s).
    discretization : str
        Design model: ``matched`` (paper) or ``zoh``.
    infinite_zeros : str
        Matched mapping of zeros at infinity.
    epsilon : float or "auto"
        Output perturbation (27) of the design model.
    accuracy : float
        Requested ``|z_u|^-k_pre`` (ignored when ``k_pre`` is given).
    k_pre : int or None
    circle_tol : float
        ``| log |z| |`` below which a zero is on the unit circle.
    n_elements, damping_ratio : int, float
        FE plant (100 elements; undamped like the paper's linear runs).
    kp, kd : float
        Digital PD on the tip error (0.55, 0.001).
    methods : tuple of str
    settle : float
        Simulated time after the motion (s).
    convergence_modes : tuple of int
        ``N_m`` values of the convergence table (empty: skip it).
    """

    link: RotatingLink
    reference: RestToRest
    n_modes: int = 4
    form: str = "paper"
    sampling_time: float = 0.005
    discretization: str = "matched"
    infinite_zeros: str = "minus_one"
    epsilon: float | str = "auto"
    accuracy: float = 1e-6
    k_pre: int | None = None
    circle_tol: float = 1e-6
    n_elements: int = 100
    damping_ratio: float = 0.0
    kp: float = 0.55
    kd: float = 0.001
    methods: tuple = ("steering", "stable_inversion", "dcp", "zpetc", "feedback")
    settle: float = 2.0
    convergence_modes: tuple = (1, 2, 4, 8, 16, 32)
    name: str = "study"

    def __post_init__(self):
        if self.form not in FORMS:
            raise InputError(f"must be one of {', '.join(FORMS)} (got {self.form!r})",
                             item="design", field="form")
        if self.discretization not in DISCRETIZATIONS:
            raise InputError(f"must be one of {', '.join(DISCRETIZATIONS)}", item="design",
                             field="discretization")
        bad = [m for m in self.methods if m not in METHODS]
        if bad or not self.methods:
            raise InputError(f"unknown method {bad[0]!r}; expected some of {', '.join(METHODS)}"
                             if bad else "no method given", item="methods")
        if isinstance(self.epsilon, str) and self.epsilon != "auto":
            raise InputError(f"must be a number or 'auto' (got {self.epsilon!r})",
                             item="design", field="epsilon")


def _run_name(method, feedback):
    return f"{method}+pd" if feedback else method


@dataclass(frozen=True, eq=False)
class FeedforwardStudy:
    """Results of :func:`run_study` (immutable; ``plot()`` delegates to plotting).

    Attributes
    ----------
    settings : StudySettings
    modal : ModalModel
    continuous : StateSpace
        ``G~(s)`` realization (``n_modes``, ``form``).
    continuous_zeros : ndarray
    nominal : DiscreteModel
        ``G_d`` (design discretization).
    matched_model, zoh_model : DiscreteModel
        Both discretizations, for comparison.
    design : SteeringDesign or None
    epsilon : float
        Perturbation (27) used by the design.
    dcp_epsilon : float
        Continuous perturbation used by the DCP inversion.
    frequencies : FrequencyComparison
    validation : TimeResponseComparison
    convergence : ConvergenceTable or None
    runs : dict
        ``name -> LoopResult`` (``name`` = method, ``+pd`` with the PD).
    metrics : tuple of TrackingMetrics
    spectral_radius : float
        Of the PD loop on the FE plant.
    required_smoothness : int
    """

    settings: StudySettings
    modal: ModalModel
    continuous: StateSpace
    continuous_zeros: np.ndarray
    nominal: DiscreteModel
    matched_model: DiscreteModel
    zoh_model: DiscreteModel
    design: SteeringDesign | None
    epsilon: float
    dcp_epsilon: float
    frequencies: FrequencyComparison
    validation: TimeResponseComparison
    convergence: ConvergenceTable | None
    runs: dict = field(repr=False)
    metrics: tuple = ()
    spectral_radius: float = float("nan")
    required_smoothness: int = 2
    notes: tuple = ()

    def metric(self, method: str, *, feedback: bool) -> TrackingMetrics:
        for m in self.metrics:
            if m.method == method and m.feedback == feedback:
                return m
        raise KeyError(_run_name(method, feedback))

    def rms_ratio(self) -> float:
        """RMS error of the PD alone over that of steering + PD (the acceptance ratio)."""
        return self.metric("feedback", feedback=True).rms_error / \
            self.metric("steering", feedback=True).rms_error

    def metrics_table(self) -> str:
        lines = [f"{'method':<22} {'RMS error [m]':>14} {'peak error [m]':>15} "
                 f"{'pre-action [s]':>14} {'peak torque [N m]':>18}"]
        for m in self.metrics:
            lines.append(f"{_run_name(m.method, m.feedback):<22} {m.rms_error:14.4e} "
                         f"{m.peak_error:15.4e} {m.pre_action_s:14.3f} {m.peak_torque:18.5g}")
        return "\n".join(lines)

    def design_summary(self) -> dict:
        s = self.settings
        zc = self.continuous_zeros
        out = {"n_modes": s.n_modes, "form": s.form, "sampling_time": s.sampling_time,
               "discretization": s.discretization, "epsilon": self.epsilon,
               "dcp_epsilon": self.dcp_epsilon, "feedthrough": self.continuous.feedthrough,
               "continuous_zeros": [[float(z.real), float(z.imag)] for z in zc],
               "matched_zero_moduli": np.sort(np.abs(self.matched_model.zeros)).tolist(),
               "zoh_zero_moduli": np.sort(np.abs(self.zoh_model.zeros)).tolist(),
               "matched_zeros_on_circle": int(split_zeros(self.matched_model.zeros,
                                                          tol=s.circle_tol).on_circle.size),
               "zoh_zeros_on_circle": int(split_zeros(self.zoh_model.zeros,
                                                      tol=s.circle_tol).on_circle.size),
               "required_smoothness": self.required_smoothness,
               "pd_spectral_radius": self.spectral_radius}
        if self.design is not None:
            out["steering"] = self.design.summary()
        return out

    def table(self) -> str:
        """A plain-text report."""
        s = self.settings
        v = self.validation
        lines = [f"{s.name}: rotating Timoshenko link, {s.reference.describe()}",
                 f"link: L = {s.link.length:g} m, EI = {s.link.EI:.6g} N m^2, "
                 f"kGA = {s.link.kGA:.6g} N, rhoA = {s.link.mass_per_length:.6g} kg/m, "
                 f"J_theta = {s.link.J_theta:.6g} kg m^2",
                 "", "natural frequencies: eqs. (20)/(21) vs transfer matrix vs FE "
                 f"({s.n_elements} elements)", self.frequencies.table(), "",
                 f"G~ (N_m = {s.n_modes}, {s.form}) vs FE time response (torque pulse): "
                 f"relative RMS difference {100 * v.rel_rms_total:.4f} % "
                 f"(elastic part {100 * v.rel_rms_elastic:.3f} %)"]
        if self.convergence is not None:
            lines += ["", self.convergence.table()]
        d = self.design_summary()
        lines += ["", f"design: {s.discretization} discretization, Ts = {s.sampling_time:g} s; "
                      f"zeros on the unit circle: matched {d['matched_zeros_on_circle']}, "
                      f"ZOH {d['zoh_zeros_on_circle']}; epsilon (27) = {self.epsilon:.4g}"]
        if self.design is not None:
            st = d["steering"]
            lines.append(f"steering along zeros: k_pre = {st['k_pre']} "
                         f"({st['pre_action_s']:.3f} s), |z_u|min = "
                         f"{st['min_unstable_zero_modulus']:.6g}, delay d = {st['delay']}, "
                         f"Diophantine residuals {', '.join(f'{r:.1e}' for r in st['diophantine_residuals'])}")
        rho = self.spectral_radius
        growth = (f" (> 1: unstable, growth time {s.sampling_time / math.log(rho):.3g} s)"
                  if rho > 1 else "")
        lines += [f"PD loop (kp = {s.kp:g}, kd = {s.kd:g}) on the FE plant: spectral radius "
                  f"{rho:.8f}{growth}",
                  "", "tracking on the FE plant:", self.metrics_table()]
        if any(m.method == "feedback" for m in self.metrics) and \
                any(m.method == "steering" and m.feedback for m in self.metrics):
            lines.append(f"RMS(PD alone) / RMS(steering + PD) = {self.rms_ratio():.1f}")
        lines += list(self.notes)
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"name": self.settings.name, "link": self.settings.link.parameters(),
                "reference": self.settings.reference.describe(),
                "frequencies": {"modal": self.frequencies.modal.tolist(),
                                "tmm": self.frequencies.tmm.tolist(),
                                "fe": self.frequencies.fe.tolist(),
                                "modal_vs_tmm": self.frequencies.modal_vs_tmm.tolist()},
                "validation": {"rel_rms_total": self.validation.rel_rms_total,
                               "rel_rms_elastic": self.validation.rel_rms_elastic},
                "convergence": None if self.convergence is None else self.convergence.to_dict(),
                "design": self.design_summary(),
                "methods": [m.to_dict() for m in self.metrics]}

    def plot(self) -> dict:
        """Figures: ``tracking`` (like the paper's Fig. 4), ``methods``, ``validation``
        (Fig. 2), ``zeros``, ``convergence``."""
        from flexdyn.plotting import feedforward as F

        return F.study_figures(self)


def _ceil(x: float) -> int:
    """Ceiling insensitive to rounding (so that time-scaled problems get the same grid)."""
    return int(math.ceil(round(x, 9)))


def _dt_check(dt):
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise InputError(f"must be a positive number (got {dt!r})", item="design",
                         field="sampling_time")


def run_study(*, settings: StudySettings, source: str | None = None) -> FeedforwardStudy:
    """Run every step (see the module docstring) and return a :class:`FeedforwardStudy`.

    Raises
    ------
    InputError
        A reference not smooth enough for the relative degree (names ``source``).
    InfeasibleError
        Zeros on the unit circle with ``epsilon = 0`` (and other design failures).
    """
    s = settings
    dt = s.sampling_time
    _dt_check(dt)
    n = s.n_modes
    modal = modal_model(link=s.link, n_modes=max(n, 5))
    ss = modal.state_space(n_modes=n, form=s.form)
    zc = modal.zeros(n_modes=n, form=s.form)
    poles = np.concatenate([[0.0, 0.0], 1j * modal.omega[:n], -1j * modal.omega[:n]])
    r_c = ss.order - zc.size
    required = max(2, r_c)
    check_smoothness(s.reference, required=required, source=source,
                     what="torque to tip position")
    m_model = matched(ss, dt=dt, zeros=zc, poles=poles, infinite_zeros=s.infinite_zeros)
    z_model = zoh(ss, dt=dt, poles=poles)
    nominal = m_model if s.discretization == "matched" else z_model
    eps = choose_epsilon(model=nominal, tol=s.circle_tol) if s.epsilon == "auto" \
        else float(s.epsilon)
    need_design = any(m in s.methods for m in ("steering", "stable_inversion"))
    design = design_steering(model=nominal, accuracy=s.accuracy, k_pre=s.k_pre, epsilon=eps,
                             circle_tol=s.circle_tol) if need_design else None
    design_zoh = None
    if "steering_zoh" in s.methods:
        eps_z = choose_epsilon(model=z_model, tol=s.circle_tol) if s.epsilon == "auto" \
            else float(s.epsilon)
        design_zoh = design_steering(model=z_model, accuracy=s.accuracy, k_pre=s.k_pre,
                                     epsilon=eps_z, circle_tol=s.circle_tol)
    dcp_eps = choose_epsilon_continuous(ss=ss) if "dcp" in s.methods else 0.0
    ss_dcp = ss.with_feedthrough(ss.feedthrough + dcp_eps)
    # grid: long enough before t = 0 for every anti-causal tail (1e-12) and the preview
    pre = [10]
    if design is not None:
        pre.append(design.pre_action_samples)
        m_u = design.split.min_unstable_modulus
        if np.isfinite(m_u):
            pre.append(_ceil(math.log(1e12) / math.log(m_u)) + design.delay)
    if design_zoh is not None:
        pre.append(design_zoh.pre_action_samples)
    if "dcp" in s.methods:
        from flexdyn.feedforward.zeros import invariant_zeros

        zd = invariant_zeros(ss_dcp)
        rhp = zd[zd.real > 0].real
        if rhp.size:
            pre.append(_ceil(math.log(1e12) / (rhp.min() * dt)))
    if "zpetc" in s.methods:
        pre.append(zpetc_preview(model=nominal, circle_tol=s.circle_tol))
    k_start = -(max(pre) + 20)
    if -k_start > MAX_PRE_SAMPLES:
        raise InfeasibleError(
            f"the inverses need {-k_start} samples ({-k_start * dt:.4g} s) of pre-action "
            f"(|z_u|min close to 1); more than the {MAX_PRE_SAMPLES} simulated",
            status="pre-action-too-long",
            advice="use another model form or sampling time, or fewer methods")
    k_stop = _ceil((s.reference.duration + s.settle) / dt) + 1
    k = np.arange(k_start, k_stop)
    y_star = s.reference.evaluate(k * dt)
    fe = timoshenko_fe(link=s.link, n_elements=s.n_elements)
    plant = fe.plant(damping_ratio=s.damping_ratio).discretize(dt=dt)
    g = plant.impulse_response(k.size)
    feeds = {}
    for method in s.methods:
        if method == "steering":
            feeds[method] = design.feedforward(y_star)
        elif method == "steering_zoh":
            feeds[method] = design_zoh.feedforward(y_star)
        elif method == "stable_inversion":
            feeds[method] = stable_inversion_discrete(model=design.model, y_star=y_star,
                                                      circle_tol=s.circle_tol)
        elif method == "dcp":
            feeds[method] = stable_inversion_continuous(ss=ss_dcp, reference=s.reference, dt=dt,
                                                        k_start=k_start, k_stop=k_stop)
        elif method == "zpetc":
            feeds[method] = zpetc(model=nominal, y_star=y_star, circle_tol=s.circle_tol)
        else:
            feeds[method] = None
    runs, metrics = {}, []
    for method, u in feeds.items():
        for fb in ((False, True) if u is not None else (True,)):
            kp, kd = (s.kp, s.kd) if fb else (0.0, 0.0)
            res = simulate_tracking(plant=plant, y_ref=y_star, k_start=k_start, u_ff=u, kp=kp,
                                    kd=kd, impulse=g)
            runs[_run_name(method, fb)] = res
            metrics.append(tracking_metrics(result=res, method=method))
    rho = closed_loop_spectral_radius(plant=plant, kp=s.kp, kd=s.kd)
    validation = compare_with_fe(modal=modal, fe=fe, n_modes=n, form=s.form)
    frequencies = compare_frequencies(modal=modal, fe=fe)
    conv = frf_convergence(link=s.link, n_modes=s.convergence_modes) \
        if s.convergence_modes else None
    notes = []
    if eps and "steering" in feeds:
        umax = float(np.max(np.abs(feeds["steering"])))
        notes.append(f"note: the perturbed output y^ = y + eps u (27) makes y differ from the "
                     f"reference by eps u, up to {abs(eps) * umax:.3g} m here")
    return FeedforwardStudy(settings=s, modal=modal, continuous=ss, continuous_zeros=zc,
                            nominal=nominal, matched_model=m_model, zoh_model=z_model,
                            design=design, epsilon=float(eps), dcp_epsilon=float(dcp_eps),
                            frequencies=frequencies, validation=validation, convergence=conv,
                            runs=runs, metrics=tuple(metrics), spectral_radius=rho,
                            required_smoothness=required, notes=tuple(notes))
