"""Inputs and outputs of a chain: station loads and quantities, and controlled joints.

* ``"STATION:V"``, ``"STATION:M"`` (frames and spatial chains: their forces): a unit load
  at a station (:func:`flexdyn.analysis.frf.frequency_response`).
* ``"joint"`` (the chain's only joint) or ``"joint:K"`` (the joint ``elements[K]``) as an
  **input**: the joint's motor torque with its controller removed (the loop opened; the
  motor inertia, gear and shaft stay). With gear ratio ``n``, motor inertia ``J_m`` and
  shaft stiffness ``k_s`` the torque reaches the structure as the couple
  ``F(s) tau``, ``F = n k_s / (n^2 J_m s^2 + k_s)`` (``F = n`` for a rigid shaft), applied
  at the joint's station (base joint, ``to: ground``) or as equal and opposite couples on
  both sides of the hinge (elbow joint, ``to: link``: ``+`` outboard, ``-`` inboard)
  (derivation: the motor equation ``J_m s^2 theta_m = tau - tau_s / n`` and the shaft
  ``tau_s = k_s (theta_m / n - theta)`` give the couple ``F tau`` plus the joint's own
  impedance ``-Z(s) theta``, which stays in the chain).
* ``"joint"``/``"joint:K"`` as an **output**: the joint angle on the structure's side,
  ``psi`` at the station (base joint) or ``psi_outboard - psi_inboard`` (elbow).

Outputs of chains with an opened joint refer to the opened chain (:func:`open_chain`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from flexdyn.analysis.frf import responses
from flexdyn.errors import InputError

__all__ = ["Port", "input_port", "output_port", "open_chain", "transfer", "rotation_names"]


@dataclass(frozen=True)
class Port:
    """A resolved input or output: a weighted sum of station loads or quantities.

    Attributes
    ----------
    spec : str
        As written by the user.
    terms : tuple of (str, float)
        ``("STATION:QTY", weight)``.
    joint : int or None
        Element index of the joint (joint ports).
    """

    spec: str
    terms: tuple
    joint: int | None = None


def _joints(chain):
    return [i for i, el in enumerate(chain.elements) if el.type_name == "joint"]


def _joint_index(chain, spec, what):
    text = spec.strip()
    js = _joints(chain)
    if text == "joint":
        if len(js) != 1:
            raise InputError(f"'joint' needs exactly one joint in the chain (it has {len(js)}); "
                             "write joint:K for elements[K]", item=what)
        return js[0]
    try:
        k = int(text.split(":", 1)[1])
    except ValueError:
        raise InputError(f"expected joint:K with K the element index, got {spec!r}",
                         item=what) from None
    if k not in js:
        raise InputError(f"elements[{k}] is not a joint (joints: "
                         f"{', '.join(f'elements[{j}]' for j in js) or 'none'})", item=what)
    return k


def rotation_names(chain, axis=None) -> tuple[str, str]:
    """``(couple, rotation)`` names of the chain's state for the joint axis ``axis``."""
    K = chain.kind
    i = K.rotation_dof(axis)
    return K.forces[i], K.dofs[i]


def _is_joint(spec):
    return isinstance(spec, str) and (spec.strip() == "joint" or spec.strip().startswith("joint:"))


def input_port(chain, spec, *, what="input") -> Port:
    """Resolve an input specification (module docstring)."""
    return _port(chain, spec, what, inputs=True)


def output_port(chain, spec, *, what="output") -> Port:
    """Resolve an output specification (module docstring)."""
    return _port(chain, spec, what, inputs=False)


def _port(chain, spec, what, *, inputs):
    """A station's load or quantity, or a joint's relative couple or rotation: the couple
    (input) or rotation (output) after the joint minus the one before it (a joint to
    ground: the one after it)."""
    if not isinstance(spec, str):
        kind = "LOAD" if inputs else "QUANTITY"
        raise InputError(f"expected STATION:{kind} or joint[:K], got {spec!r}", item=what)
    if not _is_joint(spec):
        from flexdyn.analysis.stations import parse_station_quantity

        parse_station_quantity(spec, chain, allowed=chain.kind.forces if inputs
                               else chain.kind.public_names, what=what)
        return Port(spec=spec, terms=((spec, 1.0),))
    k = _joint_index(chain, spec, what)
    el = chain.elements[k]
    couple, rot = rotation_names(chain, el.axis)
    q = couple if inputs else rot
    if el.to == "ground":
        return Port(spec=spec, terms=((f"{k + 1}:{q}", 1.0),), joint=k)
    return Port(spec=spec, terms=((f"{k + 1}:{q}", 1.0), (f"{k}:{q}", -1.0)), joint=k)


def open_chain(chain, inputs):
    """The chain with the controllers of the joints used as inputs removed."""
    from flexdyn.model.joints import Controller

    idx = {p.joint for p in inputs if p.joint is not None}
    if not idx:
        return chain
    els = list(chain.elements)
    for k in idx:
        els[k] = replace(els[k], controller=Controller.pid(kp=0.0), design=None)
    return chain.with_elements(els)


def _joint_filter(el, s):
    n = el.gear_ratio
    if not np.isfinite(el.shaft_stiffness):
        return np.full(s.shape, n, dtype=complex)
    ks = el.shaft_stiffness
    return n * ks / (n * n * el.motor_inertia * s * s + ks)


def transfer(chain, *, input: Port, outputs, s) -> np.ndarray:
    """``H(s)`` from one input port to output ports, shape ``(n_s, n_out)``.

    ``chain`` must already be opened for a joint input (:func:`open_chain`).
    """
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    out = np.zeros((s.size, len(outputs)), complex)
    terms = sorted({to for o in outputs for to, _ in o.terms})
    for ti, wi in input.terms:            # every output of an input term together
        h = responses(chain, input=ti, outputs=terms, s=s)
        for i, o in enumerate(outputs):
            for to, wo in o.terms:
                out[:, i] += wi * wo * h[:, terms.index(to)]
    if input.joint is not None:
        out *= _joint_filter(chain.elements[input.joint], s)[:, None]
    return out
