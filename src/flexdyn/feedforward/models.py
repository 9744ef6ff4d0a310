"""Where the feed-forward study's models come from: a uniform link or any arm (model file).

Three models per study, all :class:`~flexdyn.analysis.modal_model.ModalModel`:

* the **design** model (torque to tip, ``N_m`` modes): for the paper's uniform link the
  truncated (25) in its ``form`` (:meth:`flexdyn.feedforward.timoshenko_modal.LinkModes.modal_model`),
  for an arm the certified modal model of the chain (``form``: ``modal`` without,
  ``static`` with the static correction);
* the **measurement** model (torque to tip and hub angle, ``N_m`` modes and the static
  correction): predicts the measured outputs under the feed-forward (the feedback loops'
  references) and is the model of the LQR design;
* the **exact arm** (the simulation plant when ``plant: exact``, always for an arm): the
  chain's modal model with every mode up to ``exact_factor`` times the highest kept
  frequency plus the static correction, sampled exactly
  (:meth:`flexdyn.feedforward.plant.ModalPlant.from_modal_model`); its FRF error against the
  exact transfer-matrix response is measured and reported. A damped chain is modelled
  by its undamped counterpart (damping neglected: stated, and included in that error).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.errors import InputError

__all__ = ["ArmPlant", "design_models", "exact_plant", "ExactPlant"]


@dataclass(frozen=True, kw_only=True)
class ArmPlant:
    """A model-file arm as the feed-forward plant.

    Parameters
    ----------
    chain : Chain
    input : str
        ``"STATION:M"`` or ``"joint[:K]"`` (the joint's motor torque, loop opened).
    output : str
        The tracked output, e.g. ``"right:w"``.
    hub : str, optional
        The collocated measurement (default: the rotation at the input, ``STATION:psi``
        or ``joint[:K]``).
    name : str
    """

    chain: object
    input: str
    output: str
    hub: str | None = None
    name: str = "arm"

    def __post_init__(self):
        from flexdyn.analysis.ports import input_port, output_port, rotation_names

        p = input_port(self.chain, self.input, what="arm.input")
        output_port(self.chain, self.output, what="arm.output")
        if self.hub is None:
            if p.joint is not None:
                hub = self.input
            else:
                station = self.input.split(":")[0]
                hub = f"{station}:{rotation_names(self.chain)[1]}"
            object.__setattr__(self, "hub", hub)
        output_port(self.chain, self.hub, what="arm.hub")

    def parameters(self) -> dict:
        return {"model": self.chain.name, "input": self.input, "output": self.output,
                "hub": self.hub, "elements": len(self.chain.elements),
                "total_length": self.chain.total_length}

    def describe(self) -> str:
        return (f"{self.chain.name}: {len(self.chain.elements)} elements, "
                f"{self.chain.total_length:.4g} m; input {self.input}, output {self.output}, "
                f"hub measurement {self.hub}")


def _design_chain(chain, input):
    """The chain the modal models are built on (undamped counterpart of a damped chain)."""
    from flexdyn.analysis.modal_model import _undamped_counterpart
    from flexdyn.analysis.ports import input_port, open_chain

    opened = open_chain(chain, [input_port(chain, input)])
    if not opened.damped:
        return opened, ""
    return (_undamped_counterpart(opened),
            "damping neglected in the design models (undamped counterpart)")


def kelvin_voigt_eta(chain, input) -> tuple[float, str]:
    """``(eta, note)``: a common Kelvin-Voigt coefficient of the members when it is the only
    damping of the (opened) chain, else ``(0, why)``."""
    from flexdyn.analysis.ports import input_port, open_chain

    opened = open_chain(chain, [input_port(chain, input)])
    etas, other = set(), False
    for el in opened.elements:
        if not el.damped:
            continue
        eta = getattr(el, "kelvin_voigt", 0.0)
        if eta and not getattr(el, "damping_per_length", 0.0):
            etas.add(float(eta))
        else:
            other = True
    if not etas and not other:
        return 0.0, ""
    if other or len(etas) > 1:
        return 0.0, "the chain's damping is not one Kelvin-Voigt coefficient: neglected"
    eta = etas.pop()
    return eta, (f"Kelvin-Voigt damping eta = {eta:g} s as modal damping eta omega / 2 "
                 "(stiffness-proportional)")


def design_models(*, link=None, arm=None, n_modes: int, form: str):
    """``(design, measurement, link_modes, note)`` (module docstring)."""
    from flexdyn.analysis.modal_model import modal_model

    if link is not None:
        from flexdyn.feedforward.timoshenko_modal import link_modes

        lm = link_modes(link=link, n_modes=max(n_modes, 5))
        design = lm.modal_model(n_modes=n_modes, form=form)
        meas = modal_model(link.chain(), inputs=["0:M"], outputs=["right:w", "0:psi"],
                           modes=n_modes, static_correction=True)
        return design, meas, lm, ""
    if form == "paper":
        raise InputError("form 'paper' is eq. (25) of the uniform link; an arm takes "
                         "'modal' or 'static'", item="design", field="form")
    chain, note = _design_chain(arm.chain, arm.input)
    design = modal_model(chain, inputs=[arm.input], outputs=[arm.output], modes=n_modes,
                         static_correction=form == "static")
    meas = modal_model(chain, inputs=[arm.input], outputs=[arm.output, arm.hub],
                       modes=n_modes, static_correction=True)
    return design, meas, None, note


@dataclass(frozen=True, eq=False)
class ExactPlant:
    """The exact arm as a sampled plant, with its measured FRF error.

    Attributes
    ----------
    model : ModalModel
        Every mode below ``omega_max`` plus the static correction.
    plant : ModalPlant
        Outputs ``tip``, ``hub``.
    frf_error : float
        ``max |H_model - H| / max |H|`` of the tip channel on ``[0.05 omega_1, 2 omega_top]``
        against the exact transfer-matrix response (damping included).
    note : str
    """

    model: object
    plant: object
    frf_error: float
    note: str

    def describe(self) -> str:
        return (f"exact arm: modal model with every mode below {self.model.next_root:.4g} "
                f"rad/s ({int(np.sum(self.model.multiplicity))} modes, "
                f"{self.model.n_states} states) and the static correction; FRF error "
                f"{self.frf_error:.1e} against the transfer-matrix response"
                + (f"; {self.note}" if self.note else ""))


def exact_plant(*, chain, input: str, output: str, hub: str, omega_top: float,
                factor: float = 20.0, damping_ratio: float = 0.0) -> ExactPlant:
    """:class:`ExactPlant` of ``chain`` with the modes up to ``factor * omega_top``; the
    chain's Kelvin-Voigt damping (if it is its only damping) and ``damping_ratio`` as
    modal damping."""
    from flexdyn.analysis.modal_model import modal_model
    from flexdyn.analysis.ports import input_port, open_chain, output_port, transfer
    from flexdyn.feedforward.plant import ModalPlant

    base, _ = _design_chain(chain, input)
    eta, note = kelvin_voigt_eta(chain, input)
    if damping_ratio:
        note = (note + "; " if note else "") + f"modal damping ratio {damping_ratio:g} added"
    mm = modal_model(base, inputs=[input], outputs=[output, hub],
                     omega_max=factor * omega_top, static_correction=True)
    plant = ModalPlant.from_modal_model(mm, description=f"exact arm of {chain.name}",
                                        damping_ratio=damping_ratio, kelvin_voigt=eta)
    plant = ModalPlant(omega=plant.omega, zeta=plant.zeta, b=plant.b, c=plant.c, d=plant.d,
                       outputs=("tip", "hub"), description=plant.description)
    w1 = float(np.min(np.abs(mm.eigenvalues))) if mm.eigenvalues.size else omega_top
    w = np.linspace(0.05 * w1, 2.0 * omega_top, 241)
    keep = np.ones(w.size, bool)
    for v in np.abs(mm.eigenvalues):
        keep &= np.abs(w - v) > 0.01 * v
    w = w[keep]
    model_h = plant.transfer(1j * w)[:, 0]
    ip = input_port(chain, input)
    exact = transfer(open_chain(chain, [ip]), input=ip, outputs=[output_port(chain, output)],
                     s=1j * w)[:, 0]
    err = float(np.max(np.abs(model_h - exact)) / np.max(np.abs(exact)))
    return ExactPlant(model=mm, plant=plant, frf_error=err, note=note)
