r"""Forced responses and mode shapes of structures (node-member graphs).

Both come from one solve of the structure under node loads
(:meth:`flexdyn.tmm.graph.GraphProgram.solve`: the frontal elimination of the exact
dynamic stiffness, then back-substitution), batched over frequency.

* :func:`node_response` -- ``H(i omega)`` of a node displacement (global component) to a
  unit harmonic force or moment at a node (global component).
* :func:`structure_modes` -- at each certified natural frequency (of multiplicity
  ``m``), the response to ``m`` independent node loads is the mode (amplified by
  ``1 / (omega_i^2 - omega^2)``, so a solve at the certified value returns it to working
  precision); ``m`` orthonormal shapes from their SVD. The shapes are checked by
  solving again at ``omega_i (1 -+ 1e-9)``: resonant shapes come back unchanged
  (``shape_check``, the largest change of the span); at a frequency that is not a
  natural frequency the shapes would depend on the loads.

Node displacements: global components in the kind's order (:mod:`flexdyn.model.structure`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.analysis.frf import FrequencyResponse, _units
from flexdyn.errors import InputError
from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm.program import geometry

__all__ = ["node_response", "structure_modes", "StructureMode", "StructureModes",
           "parse_node_dof"]


def parse_node_dof(structure, spec, *, what, force):
    """``"NODE:DOF"`` -> ``(node index, dof index)``; ``force`` also accepts the force
    names (the work-conjugate of each displacement: N, V, M, ...)."""
    K = structure.kind
    text = str(spec)
    if ":" not in text:
        raise InputError(f"expected NODE:QUANTITY (e.g. {structure.node_names[-1]}:"
                         f"{K.dofs[0]}), got {text!r}", item=what)
    node, q = text.rsplit(":", 1)
    i = structure.node_index(node.strip(), what=what)
    q = q.strip()
    names = list(K.dofs) + (list(K.forces) if force else [])
    if q not in names:
        raise InputError(f"quantity {q!r} is not one of {', '.join(names)} (global "
                         "components at a node)", item=what)
    return i, (K.dofs.index(q) if q in K.dofs else K.forces.index(q))


def node_response(structure, *, input: str, output: str, omega=None,
                  s=None) -> FrequencyResponse:
    """Frequency response of a node displacement to a unit harmonic node load.

    Parameters
    ----------
    structure : Structure
    input : str
        ``"NODE:DOF"`` -- a unit force (translation DOF) or moment (rotation DOF) on that
        global displacement (force names ``N``, ``V``, ``M``, ... are accepted too).
    output : str
        ``"NODE:DOF"`` -- the displacement.
    omega, s : array_like
        Frequencies (rad/s), or Laplace values.

    Returns
    -------
    FrequencyResponse
    """
    K = structure.kind
    i_node, i_dof = parse_node_dof(structure, input, what="--input", force=True)
    o_node, o_dof = parse_node_dof(structure, output, what="--output", force=False)
    if (omega is None) == (s is None):
        raise InputError("give exactly one of omega and s", item="node_response")
    if omega is not None:
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        lap = Laplace.from_omega(omega) if not structure.damped else Laplace.from_s(1j * omega)
        axis = omega
    else:
        lap = Laplace.from_s(np.atleast_1d(np.asarray(s, dtype=complex)))
        axis = lap.s
    f = np.zeros((lap.n, K.d, 1), dtype=lap.dtype)
    f[:, i_dof, 0] = 1.0
    out = structure.program.solve(lap, loads={i_node: f}, nrhs=1)
    h = out[("node", o_node)][:, o_dof, 0].astype(complex)
    names = structure.node_names
    return FrequencyResponse(omega=np.asarray(axis), response=h,
                             input_station=names[i_node], input_kind=K.forces[i_dof],
                             output_station=names[o_node], output_quantity=K.dofs[o_dof],
                             units=_units(K.forces[i_dof], K.dofs[o_dof]),
                             model_name=structure.name)


@dataclass(frozen=True)
class StructureMode:
    """One mode shape: node displacements and member polylines (undeformed and modal).

    Attributes
    ----------
    number : int
    omega : float
    nodes : ndarray (n_nodes, d)
        Node displacements (global components), max translation 1.
    members : tuple of (points (k, 3), displacement (k, 3))
        Each member's undeformed stations and their translations (global).
    residual : float
        Relative change of the shape between solves at ``omega (1 -+ 1e-9)`` (see module
        docstring): small when the shape is the resonant one.
    """

    number: int
    omega: float
    nodes: np.ndarray
    members: tuple
    residual: float
    node_names: tuple = ()
    dofs: tuple = ()

    def to_dict(self) -> dict:
        return {"mode": self.number, "omega": self.omega,
                "nodes": {n: dict(zip(self.dofs, map(float, u)))
                          for n, u in zip(self.node_names, self.nodes)},
                "shape_check": {"relative_change": self.residual}}


@dataclass(frozen=True)
class StructureModes:
    modes: tuple
    model_name: str
    state: str

    def __getitem__(self, i):
        return self.modes[i]

    def __len__(self):
        return len(self.modes)

    def to_dict(self) -> dict:
        return {"model": self.model_name, "modes": [m.to_dict() for m in self.modes]}

    def plot(self, **kw):
        """Mode shapes over the undeformed geometry (:mod:`flexdyn.plotting.structure`)."""
        from flexdyn.plotting import structure as P

        return P.structure_modes(self, **kw)


def _refined(structure, pieces):
    """The structure's links with every splittable member in ``pieces`` parts."""
    from dataclasses import replace

    from flexdyn.tmm.ops import Uniform

    prog = structure.program
    links = []
    for ln in prog.links:
        ops = []
        for op in ln.prog.ops:
            if isinstance(op, Uniform) and op.splittable:
                ops.extend([op.with_length(op.length / pieces)] * pieces)
            else:
                ops.append(op)
        links.append(replace(ln, prog=ln.prog.with_ops(ops, ())))
    return replace(prog, links=tuple(links))


def structure_modes(structure, *, count: int = 3, pieces: int = 8,
                    seed: int = 0) -> StructureModes:
    """The lowest ``count`` mode shapes (nonzero frequencies) of an undamped structure."""
    from flexdyn.analysis.frequencies import natural_frequencies

    if structure.damped:
        raise InputError("mode shapes need an undamped structure", item="modes")
    f = natural_frequencies(structure, count=count)
    prog = _refined(structure, pieces)
    K = structure.kind
    d, n = K.d, prog.n_nodes
    rng = np.random.default_rng(seed)
    out = []
    done = {}
    for k, (w, m) in enumerate(zip(f.omega, f.multiplicity)):
        key = float(w)
        if key not in done:
            m = int(m)
            loads = {i: rng.standard_normal((3, d, m)) for i in range(n)}
            lap = Laplace.from_omega(np.array([w, w * (1 - 1e-9), w * (1 + 1e-9)]))
            sol = prog.solve(lap, loads=loads, nrhs=m)
            U = np.concatenate([sol[("node", i)] for i in range(n)], axis=1)   # (3, n d, m)
            basis = np.linalg.svd(U[0], full_matrices=False)[0][:, :m]
            # a shape is resonant: the solves just below and above give the same shape
            near = [np.linalg.svd(U[j], full_matrices=False)[0][:, :m] for j in (1, 2)]
            res = max(float(np.linalg.norm(basis - Q @ (Q.T @ basis))) for Q in near)
            done[key] = (basis, res, sol, U[0])
        basis, res, sol, U0 = done[key]
        j = sum(1 for kk in range(k) if float(f.omega[kk]) == key)
        # shape j of the cluster: combination of the load cases giving basis column j
        coef = np.linalg.lstsq(U0, basis[:, j], rcond=None)[0]
        nodes = basis[:, j].reshape(n, d)
        trans = list(K.translations)
        scale = np.max(np.abs(nodes[:, trans])) if np.any(nodes[:, trans]) else \
            np.max(np.abs(nodes))
        sgn = np.sign(nodes.flat[np.argmax(np.abs(nodes))])
        nodes = nodes * (sgn / scale)
        members = _member_lines(structure, prog, sol, coef * sgn / scale)
        out.append(StructureMode(number=k + 1, omega=float(w), nodes=nodes,
                                 members=tuple(members), residual=res,
                                 node_names=structure.node_names, dofs=K.dofs))
    return StructureModes(modes=tuple(out), model_name=structure.name, state=structure.state)


def _member_lines(structure, prog, sol, coef):
    """Undeformed points and translations (global) along every member."""
    K = structure.kind
    out = []
    pos = structure.positions
    t3 = list(K.t3)
    trans = list(K.translations)
    for j, ln in enumerate(prog.links):
        R3, _, _ = structure._frames(j)
        geo = geometry(ln.prog)
        start = pos[structure.members[j].start]
        pts, disp = [], []
        for k, (p, Rg) in enumerate(geo):
            key = ("node", ln.a) if k == 0 else ("link", j, k)
            if k == len(geo) - 1:
                key = ("node", ln.b)
            u = sol[key][0] @ coef
            if key[0] == "link":
                Rl = K.frame_rotation(Rg.T @ R3)      # global -> local at this station
                if _reversed(prog, j):
                    u = K.Q @ u
                u = Rl.T @ u
            pts.append(start + R3.T @ p)
            v = np.zeros(3)
            v[t3] = u[trans]
            disp.append(v)
        out.append((np.array(pts), np.array(disp)))
    return out


def _reversed(prog, j):
    return any(st.link == j and st.reverse for st in prog.plan)
