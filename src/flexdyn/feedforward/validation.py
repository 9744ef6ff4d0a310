"""Cross-checks of the modal model: time response against the FE prototype (paper Fig. 2)
and natural frequencies against the transfer-matrix core and the FE model."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.errors import InputError
from flexdyn.feedforward.discretize import zoh
from flexdyn.feedforward.fe_model import FEModel
from flexdyn.feedforward.timoshenko_modal import ModalModel

__all__ = ["TimeResponseComparison", "compare_with_fe", "torque_pulse", "FrequencyComparison",
           "compare_frequencies"]


def torque_pulse(t, *, amplitude: float = 0.1, width: float = 1.0) -> np.ndarray:
    """``amplitude sin(2 pi t / width)`` on ``0 <= t <= width`` (accelerate, brake), else 0."""
    t = np.asarray(t, dtype=float)
    return np.where((t >= 0) & (t <= width), amplitude * np.sin(2 * np.pi * t / width), 0.0)


@dataclass(frozen=True, eq=False)
class TimeResponseComparison:
    """Tip response of ``G~(s)`` (``n_modes``, ``form``) and of the FE model to one torque.

    Attributes
    ----------
    t, u : ndarray
        Sample times (s) and the held torque (N m).
    y_fe, y_modal : ndarray
        Tip position (m).
    y_rigid : ndarray
        ``L theta`` of the rigid mode (16), the same for both models.
    rel_rms_total : float
        ``||y_modal - y_fe|| / ||y_fe||`` (2-norms over the samples).
    rel_rms_elastic : float
        The same for the elastic part ``y - L theta`` (a much stricter measure).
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

    def plot(self, **kw):
        from flexdyn.plotting import feedforward as F

        return F.validation(self, **kw)


def compare_with_fe(*, modal: ModalModel, fe: FEModel, n_modes: int = 4, form: str = "paper",
                    dt: float = 1e-3, duration: float = 3.0, torque=None
                    ) -> TimeResponseComparison:
    """Exact zero-order-hold simulations of ``G~`` and of the FE model (all modes, undamped).

    ``torque``: callable ``t -> u`` (default :func:`torque_pulse`), sampled at ``k dt``.
    """
    if not (dt > 0 and duration > dt):
        raise InputError(f"need 0 < dt < duration (got {dt}, {duration})", item="validation")
    t = np.arange(int(round(duration / dt)) + 1) * dt
    u = (torque or torque_pulse)(t)
    plant = fe.plant().discretize(dt=dt)
    y_fe = plant.simulate(u)
    ss = modal.state_space(n_modes=n_modes, form=form)
    poles = np.concatenate([[0.0, 0.0], 1j * modal.omega[:n_modes], -1j * modal.omega[:n_modes]])
    y_modal = zoh(ss, dt=dt, poles=poles).realization().simulate(u)
    # rigid part L theta: theta'' = u/J with the same hold
    L, J = modal.link.length, modal.link.J_theta
    th = np.zeros(t.size)
    om = 0.0
    for k in range(1, t.size):
        th[k] = th[k - 1] + dt * om + 0.5 * dt * dt * u[k - 1] / J
        om += dt * u[k - 1] / J
    y_rigid = L * th
    tot = float(np.linalg.norm(y_modal - y_fe) / np.linalg.norm(y_fe))
    el = float(np.linalg.norm(y_modal - y_fe) / np.linalg.norm(y_fe - y_rigid))
    return TimeResponseComparison(t=t, u=u, y_fe=y_fe, y_modal=y_modal, y_rigid=y_rigid,
                                  rel_rms_total=tot, rel_rms_elastic=el, n_modes=int(n_modes),
                                  form=form, n_elements=fe.n_elements)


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


def compare_frequencies(*, modal: ModalModel, fe: FEModel) -> FrequencyComparison:
    """Compare the modal model's frequencies with the transfer-matrix core and the FE model."""
    from flexdyn.analysis.frequencies import natural_frequencies

    n = modal.n_modes
    tmm = natural_frequencies(modal.link.chain(), count=n).omega
    return FrequencyComparison(modal=modal.omega.copy(), tmm=tmm, fe=fe.frequencies(n),
                               regime=modal.regime.copy())
