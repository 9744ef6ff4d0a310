"""The whole feed-forward study on one plant: design, peers, simulation plant, loops, metrics.

Steps (Macchelli & Melchiorri, Sections 4-5; :mod:`flexdyn.feedforward.models`):

1. the design model ``G~(s)`` with ``N_m`` modes: the paper's (25) for a uniform link
   (``form``: as printed, plain modal truncation, static correction), the certified modal
   model of the chain for a model-file arm;
2. checks: (link) frequencies against the transfer-matrix core and the FE prototype, the
   time response of ``G~`` against the simulation plant (Fig. 2), the convergence of
   ``G~`` to the exact transfer function as ``N_m`` grows;
3. discretization (matched pole-zero as in the paper, ZOH for comparison), zeros, the
   perturbation (27) when zeros lie on the unit circle, steering along zeros (26);
4. every method applied to the simulation plant -- the FE prototype (link, ``plant: fe``)
   or the exact arm (``plant: exact``; always for an arm) -- open loop and with each
   feedback loop (:mod:`flexdyn.feedforward.feedback`: collocated hub PD by default, the
   paper's tip PD, LQR + observer); each loop's closed-loop spectral radius on that plant
   is reported and an unstable loop is flagged; a method whose result is unusable (an
   error larger than the motion, or a torque a hundred times that of the rigid-body
   inverse) is flagged too.

Methods (:data:`METHODS`): ``steering`` (26), ``steering_zoh`` (the same on the ZOH
model), ``stable_inversion`` (discrete, anti-causal), ``dcp`` (continuous stable
inversion of ``G~``, interval-averaged and held), ``zpetc`` and ``feedback`` (no
feed-forward: the loop alone).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from flexdyn.errors import InfeasibleError, InputError
from flexdyn.feedforward import statespace as SS
from flexdyn.feedforward.convergence import ConvergenceTable
from flexdyn.feedforward.dcp import choose_epsilon_continuous, stable_inversion_continuous
from flexdyn.feedforward.discretize import DiscreteModel, matched, zoh
from flexdyn.feedforward.inversion import stable_inversion_discrete, zpetc, zpetc_preview
from flexdyn.feedforward.link import RotatingLink
from flexdyn.feedforward.metrics import TrackingMetrics, tracking_metrics
from flexdyn.feedforward.models import ArmPlant
from flexdyn.feedforward.reference import RestToRest, check_smoothness
from flexdyn.feedforward.simulation import simulate_tracking
from flexdyn.feedforward.steering import SteeringDesign, choose_epsilon, design_steering
from flexdyn.feedforward.timoshenko_modal import FORMS
from flexdyn.feedforward.zeros import split_zeros

__all__ = ["METHODS", "StudySettings", "FeedforwardStudy", "run_study", "design"]

#: Longest pre-action window (samples) that is simulated.
MAX_PRE_SAMPLES = 20_000
METHODS = ("steering", "steering_zoh", "stable_inversion", "dcp", "zpetc", "feedback")
DISCRETIZATIONS = ("matched", "zoh")
PLANTS = ("fe", "exact")


@dataclass(frozen=True, kw_only=True)
class StudySettings:
    """Everything a study needs (SI units). Defaults are the paper's choices.

    Parameters
    ----------
    link : RotatingLink, optional
        The paper's uniform link ...
    arm : ArmPlant, optional
        ... or any arm of a model file (exactly one of the two).
    reference : RestToRest
    n_modes : int
        ``N_m`` of ``G~`` (4 in the paper).
    form : str
        Truncation (:data:`flexdyn.feedforward.timoshenko_modal.FORMS`; an arm takes
        ``modal`` or ``static``, default ``static``).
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
    plant : {"fe", "exact"}
        Simulation plant of a link (an arm is always simulated on the exact arm).
    n_elements, damping_ratio : int, float
        FE plant (100 elements; undamped like the paper's linear runs).
    exact_factor : float
        The exact arm keeps every mode up to this times the highest design frequency.
    loops : tuple of dict
        Feedback loops, each ``{kind: hub_pd|tip_pd|lqr, kp, kd}`` (gains optional).
    methods : tuple of str
    settle : float
        Simulated time after the motion (s).
    convergence_modes : tuple of int
        ``N_m`` values of the convergence table (empty: skip it).
    """

    link: RotatingLink | None = None
    arm: ArmPlant | None = None
    reference: RestToRest
    n_modes: int = 4
    form: str | None = None
    sampling_time: float = 0.005
    discretization: str = "matched"
    infinite_zeros: str = "minus_one"
    epsilon: float | str = "auto"
    accuracy: float = 1e-6
    k_pre: int | None = None
    circle_tol: float = 1e-6
    plant: str | None = None
    n_elements: int = 100
    damping_ratio: float = 0.0
    exact_factor: float = 20.0
    loops: tuple = ({"kind": "hub_pd"},)
    methods: tuple = ("steering", "stable_inversion", "dcp", "zpetc", "feedback")
    settle: float = 2.0
    convergence_modes: tuple = (1, 2, 4, 8, 16, 32)
    name: str = "study"

    def __post_init__(self):
        if (self.link is None) == (self.arm is None):
            raise InputError("give exactly one of link and arm", item="document")
        form = self.form or ("paper" if self.link is not None else "static")
        object.__setattr__(self, "form", form)
        if form not in FORMS:
            raise InputError(f"must be one of {', '.join(FORMS)} (got {form!r})",
                             item="design", field="form")
        if self.arm is not None and form == "paper":
            raise InputError("form 'paper' is eq. (25) of the uniform link; an arm takes "
                             "'modal' or 'static'", item="design", field="form")
        plant = self.plant or ("fe" if self.link is not None else "exact")
        if plant not in PLANTS or (self.arm is not None and plant != "exact"):
            raise InputError("must be 'fe' or 'exact' (an arm: 'exact')", item="plant",
                             field="model")
        object.__setattr__(self, "plant", plant)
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
        from flexdyn.feedforward.feedback import LOOP_KINDS

        kinds = [dict(lp).get("kind") for lp in self.loops]
        for k in kinds:
            if k not in LOOP_KINDS:
                raise InputError(f"must be one of {', '.join(LOOP_KINDS)} (got {k!r})",
                                 item="feedback", field="kind")
        if len(set(kinds)) != len(kinds):
            raise InputError("lists a loop kind twice", item="feedback")
        if "feedback" in self.methods and not self.loops:
            raise InputError("method 'feedback' needs a feedback loop", item="methods")

    @property
    def plant_name(self) -> str:
        return self.link.name if self.link is not None else self.arm.name


def _run_name(method, loop):
    return f"{method}+{loop}" if loop else method


@dataclass(frozen=True, eq=False)
class FeedforwardStudy:
    """Results of :func:`run_study` (immutable; ``plot()`` delegates to plotting).

    Attributes
    ----------
    settings : StudySettings
    design_model : ModalModel
        ``G~(s)`` (``n_modes``, ``form``).
    link_modes : LinkModes or None
        The link's modes (link studies).
    continuous : control.StateSpace
        ``G~(s)`` as python-control ``StateSpace``.
    continuous_zeros : ndarray
    nominal, matched_model, zoh_model : DiscreteModel
    design : SteeringDesign or None
    epsilon, dcp_epsilon : float
    frequencies : FrequencyComparison or None
    validation : TimeResponseComparison
    convergence : ConvergenceTable or None
    runs : dict
        ``name -> LoopResult`` (``name`` = method, ``+loop`` with a loop).
    metrics : tuple of TrackingMetrics
    loops : dict
        ``name -> {"loop": Loop, "spectral_radius": float, "stable": bool}``.
    plant_description : str
    """

    settings: StudySettings
    design_model: object
    link_modes: object
    continuous: object
    continuous_zeros: np.ndarray
    nominal: DiscreteModel
    matched_model: DiscreteModel
    zoh_model: DiscreteModel
    design: SteeringDesign | None
    epsilon: float
    dcp_epsilon: float
    frequencies: object
    validation: object
    convergence: ConvergenceTable | None
    runs: dict = field(repr=False)
    metrics: tuple = ()
    loops: dict = field(default_factory=dict)
    required_smoothness: int = 2
    plant_description: str = ""
    notes: tuple = ()

    def metric(self, method: str, *, loop: str | None) -> TrackingMetrics:
        for m in self.metrics:
            if m.method == method and m.loop == loop:
                return m
        raise KeyError(_run_name(method, loop))

    @property
    def default_loop(self) -> str | None:
        """The first loop (the one FF + feedback uses by default)."""
        return next(iter(self.loops), None)

    def rms_ratio(self, *, loop: str | None = None) -> float:
        """RMS error of the loop alone over that of steering + the loop (acceptance ratio)."""
        loop = loop or self.default_loop
        return self.metric("feedback", loop=loop).rms_error / \
            self.metric("steering", loop=loop).rms_error

    def metrics_table(self) -> str:
        lines = [f"{'method':<24} {'RMS error [m]':>14} {'peak error [m]':>15} "
                 f"{'pre-action [s]':>14} {'peak torque [N m]':>18}  loop"]
        for m in self.metrics:
            loop = "open" if m.loop is None else \
                (f"{m.loop}: {'stable' if m.stable else 'UNSTABLE'} (|z|max {m.spectral_radius:.6f})")
            lines.append(f"{_run_name(m.method, m.loop):<24} {m.rms_error:14.4e} "
                         f"{m.peak_error:15.4e} {m.pre_action_s:14.3f} {m.peak_torque:18.5g}  "
                         f"{loop}" + ("" if m.usable else f"  UNUSABLE: {m.warning}"))
        return "\n".join(lines)

    def design_summary(self) -> dict:
        s = self.settings
        zc = self.continuous_zeros
        out = {"n_modes": s.n_modes, "form": s.form, "sampling_time": s.sampling_time,
               "discretization": s.discretization, "epsilon": self.epsilon,
               "dcp_epsilon": self.dcp_epsilon, "feedthrough": SS.feedthrough(self.continuous),
               "frequencies_rad_s": np.abs(self.design_model.eigenvalues).tolist(),
               "continuous_zeros": [[float(z.real), float(z.imag)] for z in zc],
               "matched_zero_moduli": np.sort(np.abs(self.matched_model.zeros)).tolist(),
               "zoh_zero_moduli": np.sort(np.abs(self.zoh_model.zeros)).tolist(),
               "matched_zeros_on_circle": int(split_zeros(self.matched_model.zeros,
                                                          tol=s.circle_tol).on_circle.size),
               "zoh_zeros_on_circle": int(split_zeros(self.zoh_model.zeros,
                                                      tol=s.circle_tol).on_circle.size),
               "required_smoothness": self.required_smoothness,
               "loops": {k: {"spectral_radius": v["spectral_radius"], "stable": v["stable"],
                             "describe": v["loop"].describe()} for k, v in self.loops.items()}}
        if self.design is not None:
            out["steering"] = self.design.summary()
        return out

    def _header(self) -> list:
        s = self.settings
        if s.link is not None:
            ln = s.link
            return [f"{s.name}: rotating Timoshenko link, {s.reference.describe()}",
                    f"link: L = {ln.length:g} m, EI = {ln.EI:.6g} N m^2, kGA = {ln.kGA:.6g} N, "
                    f"rhoA = {ln.mass_per_length:.6g} kg/m, J_theta = {ln.J_theta:.6g} kg m^2"]
        return [f"{s.name}: arm {s.arm.describe()}", f"reference: {s.reference.describe()}",
                "design model: " + self.design_model.summary().splitlines()[0]]

    def table(self) -> str:
        """A plain-text report."""
        s = self.settings
        v = self.validation
        lines = self._header()
        if self.frequencies is not None:
            lines += ["", "natural frequencies: eqs. (20)/(21) vs transfer matrix vs FE "
                          f"({s.n_elements} elements)", self.frequencies.table()]
        lines += ["", f"G~ (N_m = {s.n_modes}, {s.form}) vs {v.plant_name} time response "
                      f"(torque pulse of {v.width:.3g} s, dt = {v.dt:.3g} s): relative RMS "
                      f"difference {100 * v.rel_rms_total:.4f} % (elastic part "
                      f"{100 * v.rel_rms_elastic:.3f} %)"]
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
        lines += ["", f"simulation plant: {self.plant_description}", "feedback loops:"]
        for name, lp in self.loops.items():
            rho = lp["spectral_radius"]
            growth = (f", UNSTABLE: grows by e every {s.sampling_time / math.log(rho):.3g} s"
                      if rho > 1 else ", stable")
            lines.append(f"  {lp['loop'].describe()}: closed-loop spectral radius "
                         f"{rho:.8f}{growth}")
        lines += ["", "tracking on the simulation plant:", self.metrics_table()]
        for name in self.loops:
            try:
                lines.append(f"RMS({name} alone) / RMS(steering + {name}) = "
                             f"{self.rms_ratio(loop=name):.1f}")
            except KeyError:
                pass
        lines += list(self.notes)
        return "\n".join(lines)

    def to_dict(self) -> dict:
        s = self.settings
        out = {"name": s.name, "reference": s.reference.describe(),
               "plant": self.plant_description,
               "validation": {"rel_rms_total": self.validation.rel_rms_total,
                              "rel_rms_elastic": self.validation.rel_rms_elastic,
                              "dt": self.validation.dt, "duration": self.validation.t[-1],
                              "pulse_width": self.validation.width},
               "convergence": None if self.convergence is None else self.convergence.to_dict(),
               "design": self.design_summary(),
               "methods": [m.to_dict() for m in self.metrics]}
        if s.link is not None:
            out["link"] = s.link.parameters()
        else:
            out["arm"] = s.arm.parameters()
        if self.frequencies is not None:
            out["frequencies"] = {"modal": self.frequencies.modal.tolist(),
                                  "tmm": self.frequencies.tmm.tolist(),
                                  "fe": self.frequencies.fe.tolist(),
                                  "modal_vs_tmm": self.frequencies.modal_vs_tmm.tolist()}
        return out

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


@dataclass
class _Designs:
    ss: object
    zeros: np.ndarray
    nominal: DiscreteModel
    matched: DiscreteModel
    zoh: DiscreteModel
    eps: float
    steering: SteeringDesign | None
    steering_zoh: SteeringDesign | None
    dcp_eps: float
    ss_dcp: object
    required: int


def _designs(s: StudySettings, design, source) -> _Designs:
    """Discretizations, zeros, perturbation (27) and the steering designs."""
    dt = s.sampling_time
    ss = design.statespace()
    zc = design.zeros()
    poles = design.poles()
    required = max(2, SS.order(ss) - zc.size)
    check_smoothness(s.reference, required=required, source=source,
                     what="torque to tip position")
    m_model = matched(ss, dt=dt, zeros=zc, poles=poles, infinite_zeros=s.infinite_zeros)
    z_model = zoh(ss, dt=dt, poles=poles)
    nominal = m_model if s.discretization == "matched" else z_model
    eps = choose_epsilon(model=nominal, tol=s.circle_tol) if s.epsilon == "auto" \
        else float(s.epsilon)
    need = any(m in s.methods for m in ("steering", "stable_inversion"))
    st = design_steering(model=nominal, accuracy=s.accuracy, k_pre=s.k_pre, epsilon=eps,
                         circle_tol=s.circle_tol) if need else None
    st_z = None
    if "steering_zoh" in s.methods:
        eps_z = choose_epsilon(model=z_model, tol=s.circle_tol) if s.epsilon == "auto" \
            else float(s.epsilon)
        st_z = design_steering(model=z_model, accuracy=s.accuracy, k_pre=s.k_pre,
                               epsilon=eps_z, circle_tol=s.circle_tol)
    dcp_eps = choose_epsilon_continuous(ss=ss) if "dcp" in s.methods else 0.0
    ss_dcp = SS.with_feedthrough(ss, SS.feedthrough(ss) + dcp_eps)
    return _Designs(ss=ss, zeros=zc, nominal=nominal, matched=m_model, zoh=z_model, eps=eps,
                    steering=st, steering_zoh=st_z, dcp_eps=dcp_eps, ss_dcp=ss_dcp,
                    required=required)


def _grid(s: StudySettings, d: _Designs):
    """Sample range: long enough before ``t = 0`` for every anti-causal tail and preview."""
    dt = s.sampling_time
    pre = [10]
    if d.steering is not None:
        pre.append(d.steering.pre_action_samples)
        m_u = d.steering.split.min_unstable_modulus
        if np.isfinite(m_u):
            pre.append(_ceil(math.log(1e12) / math.log(m_u)) + d.steering.delay)
    if d.steering_zoh is not None:
        pre.append(d.steering_zoh.pre_action_samples)
    if "dcp" in s.methods:
        from flexdyn.feedforward.zeros import invariant_zeros

        zd = invariant_zeros(d.ss_dcp)
        rhp = zd[zd.real > 0].real
        if rhp.size:
            pre.append(_ceil(math.log(1e12) / (rhp.min() * dt)))
    if "zpetc" in s.methods:
        pre.append(zpetc_preview(model=d.nominal, circle_tol=s.circle_tol))
    k_start = -(max(pre) + 20)
    if -k_start > MAX_PRE_SAMPLES:
        raise InfeasibleError(
            f"the inverses need {-k_start} samples ({-k_start * dt:.4g} s) of pre-action "
            f"(|z_u|min close to 1); more than the {MAX_PRE_SAMPLES} simulated",
            status="pre-action-too-long",
            advice="use another model form or sampling time, or fewer methods")
    k_stop = _ceil((s.reference.duration + s.settle) / dt) + 1
    return np.arange(k_start, k_stop)


def _feeds(s: StudySettings, d: _Designs, y_star, k) -> dict:
    feeds = {}
    for method in s.methods:
        if method == "steering":
            feeds[method] = d.steering.feedforward(y_star)
        elif method == "steering_zoh":
            feeds[method] = d.steering_zoh.feedforward(y_star)
        elif method == "stable_inversion":
            feeds[method] = stable_inversion_discrete(model=d.steering.model, y_star=y_star,
                                                      circle_tol=s.circle_tol)
        elif method == "dcp":
            feeds[method] = stable_inversion_continuous(
                ss=d.ss_dcp, reference=s.reference, dt=s.sampling_time, k_start=int(k[0]),
                k_stop=int(k[-1]) + 1)
        elif method == "zpetc":
            feeds[method] = zpetc(model=d.nominal, y_star=y_star, circle_tol=s.circle_tol)
        else:
            feeds[method] = None
    return feeds


def _plant(s: StudySettings, design):
    """``(DiscreteModalPlant, outputs map, description, continuous ModalPlant)``."""
    from flexdyn.feedforward.models import exact_plant

    dt = s.sampling_time
    if s.plant == "fe":
        from flexdyn.feedforward.fe_model import timoshenko_fe

        fe = timoshenko_fe(link=s.link, n_elements=s.n_elements)
        cont = fe.plant(damping_ratio=s.damping_ratio)
        return (cont.discretize(dt=dt), {"tip": 0, "hub": 1},
                f"Timoshenko FE prototype ({s.n_elements} elements, damping ratio "
                f"{s.damping_ratio:g})", cont, fe)
    if s.link is not None:
        chain, inp, out, hub = s.link.chain(), "0:M", "right:w", "0:psi"
    else:
        chain, inp, out, hub = s.arm.chain, s.arm.input, s.arm.output, s.arm.hub
    ex = exact_plant(chain=chain, input=inp, output=out, hub=hub, factor=s.exact_factor,
                     omega_top=float(np.max(np.abs(design.eigenvalues))),
                     damping_ratio=s.damping_ratio)
    return ex.plant.discretize(dt=dt), {"tip": 0, "hub": 1}, ex.describe(), ex.plant, None


def _rigid_gains(meas):
    """``(J, L_eff)``: the hub channel's rigid inertia ``1/R_2`` and tip/hub rigid ratio."""
    rig, rate = meas.states("rigid"), meas.states("rigid_rate")
    if rig.size == 0:
        raise InputError("the arm has no rigid-body mode: give the feedback gains kp, kd",
                         item="feedback", field="kp")
    R2 = meas.C[:, rig] @ meas.B[rate]             # (outputs, 1): R2 of tip and hub
    return 1.0 / float(R2[1, 0]), float(R2[0, 0] / R2[1, 0])


def _pd_gains(kind, *, J, Leff, w1, dt, plant, outputs):
    """Rigid-body PD gains (``kp = J w_c^2``, ``kd = 2 zeta w_c J``, ``zeta = 0.7``), the
    bandwidth ``w_c`` lowered from ``min(0.3 omega_1, 0.1 pi / T)`` by factors of 3 (at
    most 14 times) until the sampled loop on the simulation plant is stable: the sampled
    derivative sees the modes above the Nyquist frequency, which only their damping keeps
    inside the unit circle."""
    from flexdyn.feedforward.feedback import pd_loop, spectral_radius

    scale = 1.0 if kind == "hub_pd" else 1.0 / Leff
    wc = min(0.3 * w1, 0.1 * math.pi / dt)
    for _ in range(14):
        loop = pd_loop(kind=kind, kp=J * wc * wc * scale, kd=2 * 0.7 * wc * J * scale, dt=dt)
        if spectral_radius(plant=plant, loop=loop, outputs=outputs) < 1.0:
            return loop.gains["kp"], loop.gains["kd"], wc, True
        wc /= 3.0
    wc = min(0.3 * w1, 0.1 * math.pi / dt)
    return J * wc * wc * scale, 2 * 0.7 * wc * J * scale, wc, False


def _loops(s: StudySettings, meas, design, plant, outputs):
    """Each configured loop with its closed-loop spectral radius on ``plant``."""
    from flexdyn.feedforward.feedback import lqr_loop, pd_loop, spectral_radius
    from flexdyn.feedforward.plant import ModalPlant

    dt = s.sampling_time
    J, Leff = _rigid_gains(meas)
    w1 = float(np.min(np.abs(design.eigenvalues))) if design.eigenvalues.size else np.inf
    meas_d = ModalPlant.from_modal_model(meas, damping_ratio=s.damping_ratio).discretize(dt=dt)
    out = {}
    for spec in s.loops:
        spec = dict(spec)
        kind = spec["kind"]
        if kind in ("hub_pd", "tip_pd"):
            if "kp" in spec and "kd" in spec:
                loop = pd_loop(kind=kind, kp=spec["kp"], kd=spec["kd"], dt=dt)
            else:
                kp, kd, wc, ok = _pd_gains(kind, J=J, Leff=Leff, w1=w1, dt=dt, plant=plant,
                                           outputs=outputs)
                loop = pd_loop(kind=kind, kp=kp, kd=kd, dt=dt, note=(
                    f"rigid-body design: w_c = {wc:.4g} rad/s, zeta = 0.7, J = {J:.4g} kg m^2"
                    + ("" if ok else "; no stable bandwidth found down to 3^-14 of it")))
        else:
            Phi, Gam, C, dd = meas_d.matrices()
            d0 = abs(s.reference.distance)
            acc = float(np.max(np.abs(s.reference.evaluate(
                np.linspace(0, s.reference.duration, 400), derivative=2))))
            u_s = max(J * acc / abs(Leff), 1e-300)
            loop = lqr_loop(Ad=Phi, Bd=Gam, Cd=C, Dd=dd[:, None], dt=dt,
                            q_tip=(0.01 * d0) ** -2, q_hub=(0.01 * d0 / abs(Leff)) ** -2,
                            r_u=u_s ** -2, note=f"dlqr/dlqe on the {s.n_modes}-mode "
                                                f"measurement model, torque scale {u_s:.4g} N m")
        rho = spectral_radius(plant=plant, loop=loop, outputs=outputs)
        out[kind] = {"loop": loop, "spectral_radius": rho, "stable": rho < 1.0}
    return out


def _references(meas_d, u_ff, y_star, *, Leff, loop):
    """Measured-output references of one run: the measurement model under ``u_ff``
    (the tip PD tracks ``y*`` itself), or the rigid-body motion without feed-forward."""
    if u_ff is None:
        return {"hub": y_star / Leff}
    pred = meas_d.simulate(u_ff)
    return {"hub": pred[:, 1]} if loop.kind != "lqr" else \
        {"tip": pred[:, 0], "hub": pred[:, 1]}


def _simulate(s, feeds, loops, plant, outputs, meas, y_star, k):
    from flexdyn.feedforward.plant import ModalPlant

    dt = s.sampling_time
    g = plant.pulse_response(k.size)
    meas_d = ModalPlant.from_modal_model(meas).discretize(dt=dt)
    _, Leff = _rigid_gains(meas)
    J, _ = _rigid_gains(meas)
    acc = s.reference.evaluate(np.linspace(0, s.reference.duration, 400), derivative=2)
    rigid_torque = J * float(np.max(np.abs(acc))) / abs(Leff)
    runs, metrics = {}, []
    for method, u in feeds.items():
        variants = ([None] if u is not None else []) + list(loops)
        for name in variants:
            lp = loops[name]["loop"] if name else None
            refs = None if lp is None else _references(meas_d, u, y_star, Leff=Leff, loop=lp)
            if lp is not None and lp.kind == "tip_pd":
                refs = {}
            res = simulate_tracking(pulse=g, outputs=outputs, y_ref=y_star, k_start=int(k[0]),
                                    dt=dt, u_ff=u, loop=lp, references=refs)
            runs[_run_name(method, name)] = res
            rho = loops[name]["spectral_radius"] if name else float("nan")
            metrics.append(tracking_metrics(result=res, method=method, spectral_radius=rho,
                                            distance=s.reference.distance,
                                            rigid_torque=rigid_torque))
    return runs, metrics


def run_study(*, settings: StudySettings, source: str | None = None) -> FeedforwardStudy:
    """Run every step (see the module docstring) and return a :class:`FeedforwardStudy`.

    Raises
    ------
    InputError
        A reference not smooth enough for the relative degree (names ``source``).
    InfeasibleError
        Zeros on the unit circle with ``epsilon = 0`` (and other design failures).
    """
    from flexdyn.feedforward.convergence import arm_convergence, frf_convergence
    from flexdyn.feedforward.models import design_models
    from flexdyn.feedforward.validation import compare_frequencies, compare_with_plant

    s = settings
    _dt_check(s.sampling_time)
    design, meas, lm, note = design_models(link=s.link, arm=s.arm, n_modes=s.n_modes,
                                           form=s.form)
    d = _designs(s, design, source)
    k = _grid(s, d)
    y_star = s.reference.evaluate(k * s.sampling_time)
    plant, outputs, plant_text, cont, fe = _plant(s, design)
    loops = _loops(s, meas, design, plant, outputs)
    feeds = _feeds(s, d, y_star, k)
    runs, metrics = _simulate(s, feeds, loops, plant, outputs, meas, y_star, k)
    validation = compare_with_plant(design=design, plant=cont, form=s.form, plant_name=(
        "FE" if s.plant == "fe" else "exact arm"))
    frequencies = compare_frequencies(modal=lm, fe=fe) if (lm is not None and fe is not None) \
        else None
    if not s.convergence_modes:
        conv = None
    elif s.link is not None:
        conv = frf_convergence(link=s.link, n_modes=s.convergence_modes)
    else:
        conv = arm_convergence(arm=s.arm, n_modes=s.convergence_modes)
    notes = [note] if note else []
    if d.eps and "steering" in feeds:
        umax = float(np.max(np.abs(feeds["steering"])))
        notes.append(f"note: the perturbed output y^ = y + eps u (27) makes y differ from the "
                     f"reference by eps u, up to {abs(d.eps) * umax:.3g} m here")
    return FeedforwardStudy(settings=s, design_model=design, link_modes=lm, continuous=d.ss,
                            continuous_zeros=d.zeros, nominal=d.nominal,
                            matched_model=d.matched, zoh_model=d.zoh, design=d.steering,
                            epsilon=float(d.eps), dcp_epsilon=float(d.dcp_eps),
                            frequencies=frequencies, validation=validation, convergence=conv,
                            runs=runs, metrics=tuple(metrics), loops=loops,
                            required_smoothness=d.required, plant_description=plant_text,
                            notes=tuple(notes))


def design(*, plant, reference, input: str = "0:M", output: str = "right:w",
           hub: str | None = None, **settings) -> FeedforwardStudy:
    """The feed-forward study of ``plant``: the Python twin of ``flexdyn feedforward``.

    Parameters
    ----------
    plant : Chain or RotatingLink
        A model-file arm (any chain) or the paper's uniform link.
    reference : RestToRest
    input, output, hub : str
        For a chain: the torque (station couple or ``joint[:K]``), the tracked output and
        the collocated measurement (:class:`~flexdyn.feedforward.models.ArmPlant`).
    **settings
        Any other :class:`StudySettings` field (``n_modes``, ``sampling_time``, ``loops``,
        ``methods``, ...).

    Examples
    --------
    >>> from flexdyn.model import Beam, Chain, PointMass
    >>> from flexdyn.feedforward import RestToRest, design
    >>> arm = Chain([PointMass(mass=0.0, inertia=0.05), Beam(length=0.8, EI=30.0,
    ...              mass_per_length=0.4, kelvin_voigt=1e-4), PointMass(mass=0.2)],
    ...             left="pinned", right="free")
    >>> st = design(plant=arm, input="1:M", reference=RestToRest(distance=0.3, duration=1.0),
    ...             n_modes=2, sampling_time=0.002, methods=("steering", "feedback"),
    ...             convergence_modes=(), settle=0.5)
    >>> st.loops["hub_pd"]["stable"], st.rms_ratio() > 10
    (True, True)
    """
    if isinstance(plant, RotatingLink):
        return run_study(settings=StudySettings(link=plant, reference=reference, **settings))
    arm = ArmPlant(chain=plant, input=input, output=output, hub=hub, name=plant.name)
    return run_study(settings=StudySettings(arm=arm, reference=reference, **settings))
