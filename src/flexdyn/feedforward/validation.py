"""Cross-checks of the design model: time response against the simulation plant (paper
Fig. 2: the FE prototype, or the exact arm) and natural frequencies against the
transfer-matrix core and the FE model. The validation's time step, window and torque pulse
follow from the model's own frequencies (:func:`validation_grid`), so the flexible modes are
below the Nyquist frequency and excited."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.errors import InputError
from flexdyn.feedforward.fe_model import FEModel
from flexdyn.feedforward.timoshenko_modal import LinkModes

__all__ = ["TimeResponseComparison", "compare_with_fe", "compare_with_plant", "torque_pulse",
           "validation_grid", "FrequencyComparison", "compare_frequencies"]


def torque_pulse(t, *, amplitude: float = 0.1, width: float = 1.0) -> np.ndarray:
    """``amplitude sin(2 pi t / width)`` on ``0 <= t <= width`` (accelerate, brake), else 0."""
    t = np.asarray(t, dtype=float)
    return np.where((t >= 0) & (t <= width), amplitude * np.sin(2 * np.pi * t / width), 0.0)


@dataclass(frozen=True, eq=False)
class TimeResponseComparison:
    """Tip response of ``G~(s)`` and of the simulation plant to one torque pulse.

    Attributes
    ----------
    t, u : ndarray
        Sample times (s) and the held torque (N m).
    y_fe, y_modal : ndarray
        Tip position (m): the plant (FE prototype or exact arm) and the design model.
    y_rigid : ndarray
        The rigid-body part of the tip position, the same for both models.
    rel_rms_total : float
        ``||y_modal - y_fe|| / ||y_fe||`` (2-norms over the samples).
    rel_rms_elastic : float
        The same for the elastic part ``y - y_rigid`` (a much stricter measure).
    dt, width : float
        Sampling step and pulse width (s), chosen from the models' frequencies.
    plant_name : str
    """

    t: np.ndarray
    u: np.ndarray
    y_fe: np.ndarray
    y_modal: np.ndarray
    y_rigid: np.ndarray
    rel_rms_total: float
    rel_rms_elastic: float
    n_modes: int
    form: str
    n_elements: int
    dt: float = 0.0
    width: float = 0.0
    plant_name: str = "FE"

    def plot(self, **kw):
        from flexdyn.plotting import feedforward as F

        return F.validation(self, **kw)


def validation_grid(omega_1: float, omega_top: float) -> tuple[float, float, float]:
    """``(dt, duration, width)`` from the design model's frequencies: 20 samples per period
    of the highest kept mode, a torque pulse as wide as the first mode's half period (so
    every kept mode is excited), three first-mode periods after it."""
    T1 = 2.0 * np.pi / omega_1
    dt = 2.0 * np.pi / (20.0 * omega_top)
    width = 0.5 * T1
    duration = width + 3.0 * T1
    if duration / dt > 20_000:                       # a very stiff mode far above the first
        dt = duration / 20_000
    return dt, duration, width


def compare_with_plant(*, design, plant, plant_name: str = "plant", form: str | None = None,
                       dt: float | None = None, duration: float | None = None, torque=None
                       ) -> TimeResponseComparison:
    """Exact zero-order-hold simulations of ``G~`` (``design``, a ModalModel) and of the
    simulation plant (a continuous :class:`~flexdyn.feedforward.plant.ModalPlant`, every
    mode). Without ``dt``/``duration``/``torque`` they come from :func:`validation_grid`
    and :func:`torque_pulse` (amplitude: 1 N m per kg m^2 of rigid inertia). ``form``
    names the design model's form in the figure (default: the model's ``source``)."""
    from flexdyn.feedforward.plant import ModalPlant

    w = np.abs(design.eigenvalues)
    g_dt, g_dur, width = validation_grid(float(np.min(w)), float(np.max(w)))
    dt = dt or g_dt
    duration = duration or g_dur
    if not (dt > 0 and duration > dt):
        raise InputError(f"need 0 < dt < duration (got {dt}, {duration})", item="validation")
    t = np.arange(int(round(duration / dt)) + 1) * dt
    md = ModalPlant.from_modal_model(design)
    rig = md.omega == 0
    J = 1.0 / max(float(np.max(np.abs(md.b[rig] * md.c[0, rig]))), 1e-300) if np.any(rig) else 1.0
    u = torque(t) if torque is not None else torque_pulse(t, amplitude=J, width=width)
    y_fe = plant.discretize(dt=dt).simulate(u)[:, 0]
    y_modal = md.discretize(dt=dt).simulate(u)[:, 0]
    rigid = ModalPlant(omega=md.omega[rig], zeta=md.zeta[rig], b=md.b[rig], c=md.c[:, rig])
    y_rigid = rigid.discretize(dt=dt).simulate(u)[:, 0] if np.any(rig) else np.zeros(t.size)
    tot = float(np.linalg.norm(y_modal - y_fe) / np.linalg.norm(y_fe))
    el = float(np.linalg.norm(y_modal - y_fe) / max(np.linalg.norm(y_fe - y_rigid), 1e-300))
    return TimeResponseComparison(t=t, u=u, y_fe=y_fe, y_modal=y_modal, y_rigid=y_rigid,
                                  rel_rms_total=tot, rel_rms_elastic=el,
                                  n_modes=int(w.size), form=form or design.source,
                                  n_elements=0, dt=float(dt), width=float(width),
                                  plant_name=plant_name)


def compare_with_fe(*, modal: LinkModes, fe: FEModel, n_modes: int = 4, form: str = "paper",
                    dt: float | None = None, duration: float | None = None, torque=None
                    ) -> TimeResponseComparison:
    """:func:`compare_with_plant` of the link's (25) against its FE prototype."""
    res = compare_with_plant(design=modal.modal_model(n_modes=n_modes, form=form),
                             plant=fe.plant(), plant_name=f"FE ({fe.n_elements} elements)",
                             dt=dt, duration=duration, torque=torque)
    from dataclasses import replace

    return replace(res, form=form, n_elements=fe.n_elements)


@dataclass(frozen=True)
class FrequencyComparison:
    """Natural frequencies (rad/s) of the same link by three methods.

    ``modal``: eqs. (20)/(21); ``tmm``: :func:`flexdyn.analysis.natural_frequencies`;
    ``fe``: the FE prototype.
    """

    modal: np.ndarray
    tmm: np.ndarray
    fe: np.ndarray
    regime: np.ndarray

    @property
    def modal_vs_tmm(self) -> np.ndarray:
        return np.abs(self.modal - self.tmm) / self.tmm

    @property
    def fe_vs_tmm(self) -> np.ndarray:
        return np.abs(self.fe - self.tmm) / self.tmm

    def table(self) -> str:
        lines = [f"{'mode':>4} {'eq. (20)/(21) [rad/s]':>22} {'TMM [rad/s]':>22} "
                 f"{'rel. diff':>9} {'FE [rad/s]':>16} {'FE rel.':>8} regime"]
        for i, (a, b, c, r) in enumerate(zip(self.modal, self.tmm, self.fe, self.regime), 1):
            lines.append(f"{i:4d} {a:22.15g} {b:22.15g} {abs(a - b) / b:9.1e} {c:16.10g} "
                         f"{abs(c - b) / b:8.1e} {r:6d}")
        return "\n".join(lines)


def compare_frequencies(*, modal: LinkModes, fe: FEModel) -> FrequencyComparison:
    """Compare the modal model's frequencies with the transfer-matrix core and the FE model."""
    from flexdyn.analysis.frequencies import natural_frequencies

    n = modal.n_modes
    tmm = natural_frequencies(modal.link.chain(), count=n).omega
    return FrequencyComparison(modal=modal.omega.copy(), tmm=tmm, fe=fe.frequencies(n),
                               regime=modal.regime.copy())
