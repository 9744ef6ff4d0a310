"""Slew problems on a flexdyn arm (a model file), verified on the exact arm.

The plant is the certified modal model of the chain (:func:`flexdyn.analysis.modal_model`,
the same one as ``flexdyn export-ss``): rigid-body modes always, ``modes`` flexible modes,
optionally the static correction; SI units. Named outputs are station quantities
(``"right:w"``), a joint angle (``"joint"``) or weighted sums of them. The input is a
station force/couple (``"0:M"``) or a joint's motor torque with its controller removed
(``"joint"``, ``"joint:K"``; :mod:`flexdyn.analysis.ports`).

``rest: true`` at an end means every modal velocity and elastic coordinate is zero (the
rigid-body rates too); output targets then fix the rigid coordinates (at the start they
are zero unless outputs are given). A damped chain is designed on its undamped
counterpart (``damping: neglect``, the default: light structural damping only helps a
rest-to-rest maneuver, and the certified undamped frequencies are fast) or on its damped
modal model (``damping: keep``).

After the optimum is found on the truncated model, the optimal input is applied to the
arm itself: the exact transfer function (every mode, damping included) and the windowed
inverse FFT of :func:`flexdyn.analysis.forced.forced_response`, with its error estimate.
Reported (:class:`ArmVerification`): each output at ``t_f`` and its target error, the
residual vibration after ``t_f`` (peak, RMS and energy ``int y_e^2 dt`` of the elastic part
``y_e = y - y_rigid`` over a stated window; the rigid part is exact in the modal model),
the path constraints' worst violation on the exact arm. A path constraint broken on the
exact arm beyond the estimated error makes the status ``optimal-spillover``.

Design states are scaled to order one for the solver (``x = S z``, diagonal ``S``); the
groups map them to physical outputs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from flexdyn.errors import InputError

__all__ = ["ArmSlew", "ArmVerification", "problem_from_chain", "solve_on_arm", "verify_on_arm",
           "RESERVED"]

#: Group names of the design dynamics that outputs may not use.
RESERVED = ("rigid", "rigid_rate", "flex", "rest")


@dataclass(frozen=True, eq=False)
class ArmSlew:
    """The arm behind a slew problem: chain, ports, design model and what to verify.

    Attributes
    ----------
    chain : Chain
        The structure as given (its damping and controllers kept).
    input : str
    outputs : dict
        ``name -> {station spec: weight}``.
    model_outputs : tuple of str
        The station outputs of the modal model (rows of ``W``).
    weights : ndarray (n_named, n_model_outputs)
    design : ModalModel
    scale : ndarray (n_states,)
        ``x = scale * z`` (design states ``x``, solver states ``z``).
    targets : dict
        ``name -> (lower, upper)`` at ``t_f``.
    path : tuple of (name, lower, upper, on)
    window : float or None
        Residual-vibration window after ``t_f`` (s); default ``max(t_f, 10 T_1)``.
    damping : str
        ``neglect`` or ``keep`` (see the module docstring).
    """

    chain: object
    input: str
    outputs: dict
    model_outputs: tuple
    weights: np.ndarray
    design: object
    scale: np.ndarray
    targets: dict
    path: tuple
    window: float | None = None
    damping: str = "neglect"
    names: tuple = field(default=())

    def design_summary(self) -> dict:
        d = self.design
        return {"input": self.input, "outputs": {k: dict(v) for k, v in self.outputs.items()},
                "flexible_modes": int(np.sum(d.multiplicity)) if d.multiplicity is not None
                else int(d.eigenvalues.size),
                "frequencies_hz": (np.abs(d.eigenvalues) / (2 * np.pi)).tolist(),
                "damping_ratios": d.damping_ratios.tolist(),
                "multiplicity": [int(k) for k in d.multiplicity],
                "rigid_body_modes": d.rigid_body_modes, "states": d.n_states,
                "static_correction": d.static_correction,
                "damping": self.damping if self.chain.damped else "undamped chain",
                "first_mode_not_kept_hz": d.next_root / (2 * np.pi), "units": "SI"}


@dataclass(frozen=True)
class ArmVerification:
    """The optimal input applied to the exact arm (see the module docstring).

    Attributes
    ----------
    t_final, window : float
        Maneuver time and the residual-vibration window after it (s).
    outputs : dict
        ``name -> {final, target, target_error, residual_peak, residual_rms,
        residual_energy, error_estimate}`` on the exact arm (SI units; energy in
        ``unit^2 s``).
    path : list of dict
        ``{name, on, lower, upper, worst_exact, violation, violation_rel, design_peak}``.
    spillover : bool
        A path constraint broken on the exact arm beyond its error estimate.
    method : str
        How the exact response was computed, with its error estimate.
    design : dict
        The design model: modes kept, their frequencies, static correction, damping.
    """

    t_final: float
    window: float
    outputs: dict
    path: list
    spillover: bool
    method: str
    design: dict
    omega_max: float
    unsafe: str = ""

    def to_dict(self) -> dict:
        return {"t_final": self.t_final, "window_s": self.window, "outputs": self.outputs,
                "path_constraints": self.path, "spillover": self.spillover,
                "method": self.method, "design_model": self.design,
                "omega_max_rad_s": self.omega_max, "unsafe": self.unsafe}

    def lines(self) -> list[str]:
        """Text lines for the command line."""
        d = self.design
        out = [f"  design model: {d['flexible_modes']} flexible mode(s) at "
               + ", ".join(f"{f:.6g}" for f in d["frequencies_hz"]) + " Hz"
               + f" + {d['rigid_body_modes']} rigid-body; static correction "
               f"{'on' if d['static_correction'] else 'off'}; damping: {d['damping']}",
               f"  exact arm ({self.method}):"]
        for name, o in self.outputs.items():
            tgt = "" if o["target"] is None else \
                f", target {o['target']}, error {o['target_error']:.3e}"
            out.append(f"    {name}: at t_f {o['final']:.9g}{tgt}; after t_f (window "
                       f"{self.window:.4g} s) peak {o['residual_peak']:.3e}, rms "
                       f"{o['residual_rms']:.3e} (+/- {o['error_estimate']:.1e})")
        for p in self.path:
            what = p["name"] if p["on"] == "output" else f"elastic part of {p['name']}"
            out.append(f"    path '{what}' in [{p['lower']}, {p['upper']}]: exact arm "
                       f"{p['worst_exact']:.6g} (violation {p['violation']:.3e}, rel "
                       f"{p['violation_rel']:.2e}); design model {p['design_peak']:.6g}")
        if self.spillover:
            out.append("    SPILLOVER: the exact arm breaks a path constraint")
        if self.unsafe:
            out.append(f"    UNSAFE: {self.unsafe}, above the response's tolerance; the +/- "
                       "estimates above are the errors reached, and the path verdicts use them")
        return out


# ----------------------------------------------------------------------------- building


def _parse_outputs(outputs) -> dict:
    if not isinstance(outputs, dict) or not outputs:
        raise InputError("give at least one named output, e.g. {hub: '0:psi'}", item="outputs")
    out = {}
    for name, spec in outputs.items():
        if not isinstance(name, str) or not name.isidentifier() or name in RESERVED:
            raise InputError(f"output name {name!r} must be an identifier other than "
                             f"{', '.join(RESERVED)}", item="outputs")
        if isinstance(spec, str):
            out[name] = {spec: 1.0}
        elif isinstance(spec, dict) and spec:
            w = {}
            for k, v in spec.items():
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise InputError(f"weight of {k!r} must be a finite number (got {v!r})",
                                     item="outputs", field=name)
                w[str(k)] = float(v)
            out[name] = w
        else:
            raise InputError("expected STATION:QUANTITY, joint[:K] or {spec: weight, ...} "
                             f"(got {spec!r})", item="outputs", field=name)
    return out


def _bounds(value, *, item, field):
    if isinstance(value, dict):
        extra = set(value) - {"lower", "upper"}
        if extra:
            raise InputError(f"unknown key {sorted(extra)[0]!r} (expected lower, upper)",
                             item=item, field=field)
        lo, hi = value.get("lower"), value.get("upper")
    elif isinstance(value, (tuple, list)) and len(value) == 2:
        lo, hi = value
    else:
        lo = hi = value
    vals = []
    for v, default in ((lo, -np.inf), (hi, np.inf)):
        if v is None:
            vals.append(default)
        elif isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"must be a finite number (got {v!r})", item=item, field=field)
        else:
            vals.append(float(v))
    if vals[0] > vals[1]:
        raise InputError(f"lower {vals[0]} > upper {vals[1]}", item=item, field=field)
    return vals[0], vals[1]


def _endpoint(spec, which, names):
    spec = {} if spec is None else spec
    if not isinstance(spec, dict):
        raise InputError("expected {rest: true|false, outputs: {...}}", item=which)
    extra = set(spec) - {"rest", "outputs"}
    if extra:
        raise InputError(f"unknown field {sorted(extra)[0]!r} (allowed: outputs, rest)",
                         item=which)
    rest = spec.get("rest", True)
    if not isinstance(rest, bool):
        raise InputError(f"must be true or false (got {rest!r})", item=which, field="rest")
    targets = {}
    for name, v in (spec.get("outputs") or {}).items():
        if name not in names:
            raise InputError(f"unknown output {name!r}; the outputs are {', '.join(names)}",
                             item=which, field=f"outputs.{name}")
        targets[name] = _bounds(v, item=which, field=f"outputs.{name}")
    return rest, targets


def _design_model(chain, *, input, model_outputs, modes, static_correction, damping):
    from flexdyn.analysis.modal_model import _undamped_counterpart, modal_model

    if damping not in ("neglect", "keep"):
        raise InputError(f"must be 'neglect' or 'keep' (got {damping!r})", item="dynamics",
                         field="damping")
    base = chain
    if chain.damped and damping == "neglect":
        from flexdyn.analysis.ports import input_port, open_chain

        base = _undamped_counterpart(open_chain(chain, [input_port(chain, input)]))
    return modal_model(base, inputs=[input], outputs=list(model_outputs), modes=modes,
                       static_correction=static_correction)


def _scales(mm, *, u_max, t_guess, rigid_span):
    """Order-one state scales: rigid ``span``, ``span / t``; each mode ``|b| u_max / omega``."""
    sc = np.ones(mm.n_states)
    for i, role in enumerate(mm.state_roles):
        if role == "rigid":
            sc[i] = rigid_span
        elif role == "rigid_rate":
            sc[i] = rigid_span / t_guess
    for i in range(mm.n_states):
        if mm.state_roles[i] == "flexible" and mm.undamped and mm.state_names[i].startswith("wq"):
            w = mm.A[i, i + 1]
            s = max(np.max(np.abs(mm.B[i + 1])) * u_max / w, 1e-300)
            sc[i] = sc[i + 1] = s
        elif mm.state_roles[i] == "flexible" and not mm.undamped:
            w = max(abs(mm.eigenvalues[mm.state_root[i]]), 1e-300)
            sc[i] = max(np.max(np.abs(mm.B[i])) * u_max / w, 1e-300)
    return sc


def _dynamics(mm, W, names, scale, input_name, deflection):
    from flexdyn.slew.dynamics import LinearDynamics

    S = np.diag(scale)
    Si = np.diag(1.0 / scale)
    A = Si @ mm.A @ S
    B = Si @ mm.B
    Cn = W @ mm.C @ S
    n = mm.n_states
    E = np.eye(n)
    rigid = mm.states("rigid")
    rate = mm.states("rigid_rate")
    flex = mm.states("flexible")
    groups = {"rigid": E[rigid], "rigid_rate": E[rate], "flex": E[flex],
              "rest": E[np.concatenate([rate, flex]).astype(int)]}
    mask = np.ones(n)
    mask[np.concatenate([rigid, rate]).astype(int)] = 0.0
    for k, name in enumerate(names):
        groups[name] = Cn[[k]]
        groups[f"elastic:{name}"] = Cn[[k]] * mask[None, :]
    return LinearDynamics(A=A, B=B, state_names=mm.state_names, control_names=(input_name,),
                          groups=groups, deflection=f"elastic:{deflection}",
                          flex_groups=("rest",), description=f"modal model of {mm.model_name}")


def problem_from_chain(chain, *, input, outputs, modes, controls, static_correction=False,
                       initial=None, final=None, objective=None, path_constraints=(),
                       time=None, name=None, damping="neglect", window=None):
    """A :class:`~flexdyn.slew.problem.SlewProblem` on the modal model of ``chain``.

    Parameters
    ----------
    chain : Chain
    input : str
        ``"STATION:M|V"`` or ``"joint[:K]"``.
    outputs : dict
        ``name -> "STATION:QTY" | "joint[:K]" | {spec: weight, ...}``.
    modes : int
        Flexible modes kept (rigid-body modes always kept).
    controls : dict
        ``{lower: [..], upper: [..]}`` (one entry), optionally ``rate_lower``,
        ``rate_upper``, ``initial``, ``final`` as in :mod:`flexdyn.slew.spec`.
    static_correction : bool
    initial, final : dict, optional
        ``{rest: true, outputs: {name: value | [lower, upper] | {lower, upper}}}``
        (default ``{rest: true}``).
    objective : dict, optional
        ``{time: 1.0, effort: 0.0}``.
    path_constraints : sequence of dict
        ``{on: output | elastic, name: NAME, lower: .., upper: ..}`` (``elastic``: the
        output minus its rigid-body part, e.g. the tip deflection).
    time : dict, optional
        ``{guess, lower, upper}``; the default guess is the rigid-body bang-bang time.
    damping : {"neglect", "keep"}
    window : float, optional
        Residual-vibration window after ``t_f`` for the exact-arm verification (s).

    Examples
    --------
    >>> from flexdyn.model import Beam, Chain, PointMass
    >>> arm = Chain([PointMass(mass=0.0, inertia=1.0), Beam(length=1.0, EI=1.0,
    ...              mass_per_length=1.0)], left="pinned", right="free")
    >>> p = problem_from_chain(arm, input="1:M", outputs={"hub": "0:psi"}, modes=1,
    ...                        controls={"lower": [-1], "upper": [1]},
    ...                        final={"outputs": {"hub": 1.0}})
    >>> p.n_states, p.arm.design.rigid_body_modes
    (4, 1)
    """
    from flexdyn.slew.problem import (LinearConstraint, Objective, SlewProblem, TimeSpec,
                                      group_constraint)

    if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)) or modes < 1:
        raise InputError(f"must be a positive integer (got {modes!r})", item="dynamics",
                         field="modes")
    named = _parse_outputs(outputs)
    names = tuple(named)
    model_outputs = []
    for w in named.values():
        for spec in w:
            if spec not in model_outputs:
                model_outputs.append(spec)
    W = np.array([[named[n].get(o, 0.0) for o in model_outputs] for n in names])
    ctrl = dict(controls or {})
    lo = np.atleast_1d(np.asarray(ctrl.get("lower", [-np.inf]), dtype=float))
    hi = np.atleast_1d(np.asarray(ctrl.get("upper", [np.inf]), dtype=float))
    if lo.size != 1 or hi.size != 1:
        raise InputError("an arm has one input: give one lower and one upper bound",
                         item="controls")
    u_max = float(np.max(np.abs(np.concatenate([lo, hi])[np.isfinite(np.concatenate([lo, hi]))]),
                  initial=1.0))
    rest0, init = _endpoint(initial, "initial", names)
    restf, fin = _endpoint(final, "final", names)
    paths = []
    for i, pc in enumerate(path_constraints or ()):
        if not isinstance(pc, dict) or pc.get("on", "output") not in ("output", "elastic") \
                or pc.get("name") not in names:
            raise InputError(f"expected {{on: output | elastic, name: one of "
                             f"{', '.join(names)}, lower, upper}}",
                             item=f"path_constraints[{i}]", field="name")
        lo_p, hi_p = _bounds({k: pc.get(k) for k in ("lower", "upper")},
                             item=f"path_constraints[{i}]", field="lower")
        paths.append((pc["name"], lo_p, hi_p, pc.get("on", "output")))
    mm = _design_model(chain, input=input, model_outputs=model_outputs, modes=modes,
                       static_correction=static_correction, damping=damping)
    if static_correction:
        Dn = W @ mm.D
        for pname, _, _, _ in paths:
            if abs(Dn[names.index(pname), 0]) > 0:
                raise InputError(f"output {pname!r} has a feedthrough with the static "
                                 "correction; path constraints are on states: use "
                                 "static_correction: false (the exact-arm check includes "
                                 "it)", item="dynamics", field="static_correction")
    n_rigid = len(mm.states("rigid"))
    if fin and n_rigid == 0 and restf:
        raise InputError("final output targets at rest need a rigid-body mode; this arm has "
                         "none (a grounded arm returns to its equilibrium)", item="final",
                         field="outputs")
    # rigid displacement and bang-bang time for scaling and the default guess
    rigid_rows = W @ mm.C[:, mm.states("rigid")] if n_rigid else np.zeros((len(names), 0))
    span, t_rigid = 1.0, 1.0
    if n_rigid and fin:
        tgt = np.array([0.5 * (a + b) if np.isfinite(a) and np.isfinite(b) else
                        (a if np.isfinite(a) else b) for a, b in fin.values()])
        start = np.array([0.5 * (init[k][0] + init[k][1]) if k in init else 0.0 for k in fin])
        rows = np.array([rigid_rows[names.index(k)] for k in fin])
        dx, *_ = np.linalg.lstsq(rows, tgt - start, rcond=None)
        b_r = np.linalg.norm(mm.B[mm.states("rigid_rate")], axis=1)
        dist = float(np.max(np.abs(dx))) if dx.size else 0.0
        # a path bound limits the usable torque to about bound / (quasi-static gain)
        u_eff = u_max
        flex = mm.states("flexible")
        if flex.size:
            Af = mm.A[np.ix_(flex, flex)]
            qs = -(W @ mm.C[:, flex]) @ np.linalg.solve(Af, mm.B[flex])   # per unit torque
            for pname, a, b, _ in paths:
                g = abs(float(qs[names.index(pname), 0]))
                bound = min(abs(v) for v in (a, b) if np.isfinite(v)) \
                    if (np.isfinite(a) or np.isfinite(b)) else np.inf
                if g > 0 and np.isfinite(bound):
                    u_eff = min(u_eff, bound / g)
        if dist > 0:
            span = dist
            t_rigid = 2.0 * math.sqrt(dist / max(float(np.min(b_r)) * u_eff, 1e-300))
    tspec = dict(time or {})
    guess = tspec.get("guess") or 1.05 * t_rigid
    scale = _scales(mm, u_max=u_max, t_guess=guess, rigid_span=span)
    defl = paths[0][0] if paths else names[-1]
    dyn = _dynamics(mm, W, names, scale, input, defl)
    ini, fcs = [], []
    if rest0:
        ini.append(group_constraint(dyn, on="rest", lower=0.0, upper=0.0, name="initial rest"))
        if n_rigid and not init:
            ini.append(group_constraint(dyn, on="rigid", lower=0.0, upper=0.0,
                                        name="initial rigid coordinates"))
    for k, (a, b) in init.items():
        ini.append(group_constraint(dyn, on=k, lower=a, upper=b, name=f"initial {k}"))
    if restf:
        fcs.append(group_constraint(dyn, on="rest", lower=0.0, upper=0.0, name="final rest"))
    for k, (a, b) in fin.items():
        fcs.append(group_constraint(dyn, on=k, lower=a, upper=b, name=f"final {k}"))
    path = []
    for pn, a, b, on in paths:    # scaled to [-1, 1]-sized numbers for the solver
        sc = max(abs(v) for v in (a, b) if np.isfinite(v)) if np.isfinite(a) or np.isfinite(b) \
            else 1.0
        grp = pn if on == "output" else f"elastic:{pn}"
        c = group_constraint(dyn, on=grp, lower=a, upper=b, name=f"path {grp}")
        path.append(LinearConstraint(name=c.name, G=c.G / sc, lower=c.lower / sc,
                                     upper=c.upper / sc))
    obj = dict(objective or {})
    arm = ArmSlew(chain=chain, input=input, outputs=named, model_outputs=tuple(model_outputs),
                  weights=W, design=mm, scale=scale, targets=fin, path=tuple(paths),
                  window=window, damping=damping, names=names)
    return SlewProblem(dynamics=dyn, initial=tuple(ini), final=tuple(fcs),
                       control_lower=lo, control_upper=hi, path=tuple(path),
                       control_rate_lower=ctrl.get("rate_lower"),
                       control_rate_upper=ctrl.get("rate_upper"),
                       initial_control=ctrl.get("initial"), final_control=ctrl.get("final"),
                       objective=Objective(time=obj.get("time", 1.0),
                                           effort=obj.get("effort", 0.0)),
                       time=TimeSpec(guess=guess, lower=tspec.get("lower", 0.0),
                                     upper=np.inf if tspec.get("upper") is None
                                     else tspec["upper"]),
                       name=name or f"slew of {chain.name}", arm=arm)


# ----------------------------------------------------------------------------- exact arm


def solve_on_arm(problem, *, method=None, warm_start=None):
    """Solve the design problem, then verify the optimum on the exact arm."""
    from flexdyn.slew.solve import solve

    sol = solve(problem.with_changes(arm=None), method=method, warm_start=warm_start)
    sol.arm = verify_on_arm(sol, problem.arm)
    if sol.arm.spillover and sol.status.startswith("optimal"):
        sol.status = "optimal-spillover"
    return sol


def _controls(solution):
    """Breakpoints and the control's values at each interval's start and end."""
    t = np.asarray(solution.t_nodes, dtype=float)
    if solution.original is not None:       # rate bounds: piecewise linear
        u = solution.control(t)[0]
        eps = 1e-12 * max(t[-1], 1.0)
        ue = solution.control(np.maximum(t[1:] - eps, t[:-1]))[0]
        return t, u[:-1], ue
    U = np.asarray(solution.controls, dtype=float)[0]
    return t, U, U


def verify_on_arm(solution, arm: ArmSlew) -> ArmVerification:
    """Apply the solution's input to the exact arm (see the module docstring)."""
    from flexdyn.analysis.forced import forced_response

    tf = float(solution.t_final)
    mm = arm.design
    flex = np.abs(mm.eigenvalues)
    t1 = 2 * np.pi / float(np.min(flex)) if flex.size else tf
    window = float(arm.window) if arm.window else max(tf, 10.0 * t1)
    # t_f on the FFT grid: t_max = t_f * n_min / (4 k)
    n_min = 4096
    k = max(1, int(round(n_min * tf / (4.0 * (tf + window)))))
    t_max = tf * n_min / (4.0 * k)
    bp, u0, u1 = _controls(solution)
    fr = forced_response(arm.chain, input=arm.input, outputs=list(arm.model_outputs),
                         breakpoints=bp, values=u0, values_end=u1, t_max=t_max, n_min=n_min)
    t = fr.t
    Y = fr.y @ arm.weights.T                       # named outputs
    E = fr.error @ np.abs(arm.weights).T
    # the rigid part (exact in the modal model): design states at t <= t_f, then coasting
    S = arm.scale
    rig = mm.states("rigid")
    rate = mm.states("rigid_rate")
    during = t <= tf * (1 + 1e-12)
    X = np.zeros((mm.n_states, t.size))
    X[:, during] = S[:, None] * solution.state(t[during])
    xf = S * solution.state(np.array([tf]))[:, 0]
    after = ~during
    if rig.size:
        X[np.ix_(rig, np.nonzero(after)[0])] = xf[rig][:, None] + xf[rate][:, None] * \
            (t[after] - tf)[None, :]
    Crig = arm.weights @ mm.C[:, rig]
    Yr = Crig @ X[rig]
    Yd = (arm.weights @ mm.C) @ X                  # the design model's prediction (no D u)
    i_f = int(np.argmin(np.abs(t - tf)))
    win = after & (t <= tf + window * (1 + 1e-12))
    dt = t[1] - t[0]
    outs = {}
    for j, name in enumerate(arm.names):
        ye = Y[win, j] - Yr[j, win]
        tgt = arm.targets.get(name)
        final = float(Y[i_f, j])
        if tgt is None:
            terr, tv = None, None
        else:
            lo, hi = tgt
            tv = lo if lo == hi else [lo, hi]
            terr = final - lo if lo == hi else max(lo - final, final - hi, 0.0)
        outs[name] = {"final": final, "target": tv, "target_error": terr,
                      "residual_peak": float(np.max(np.abs(ye))) if ye.size else 0.0,
                      "residual_rms": float(np.sqrt(np.mean(ye ** 2))) if ye.size else 0.0,
                      "residual_energy": float(np.sum(ye ** 2) * dt),
                      "error_estimate": float(np.max(E[t >= fr.t_ref, j]))}
    paths, spill = [], False
    Yde = (arm.weights @ mm.C[:, mm.states("flexible")]) @ X[mm.states("flexible")]
    for pname, lo, hi, on in arm.path:
        j = arm.names.index(pname)
        y = Y[during, j] if on == "output" else Y[during, j] - Yr[j, during]
        yd = Yd[j, during] if on == "output" else Yde[j, during]
        worst_hi = float(np.max(y))
        worst_lo = float(np.min(y))
        viol = max(worst_hi - hi, lo - worst_lo, 0.0)
        bound = max(abs(b) for b in (lo, hi) if np.isfinite(b))
        err = float(np.max(E[during, j]))
        worst = worst_hi if worst_hi - hi >= lo - worst_lo else worst_lo
        paths.append({"name": pname, "on": on, "lower": lo, "upper": hi,
                      "worst_exact": worst, "violation": viol, "violation_rel": viol / bound,
                      "error_estimate": err, "design_peak": float(np.max(np.abs(yd)))})
        spill = spill or viol > max(3.0 * err, 1e-6 * bound)
    method = (f"exact transfer function and windowed inverse FFT up to {fr.omega_max:.4g} "
              f"rad/s, {t.size} samples, dt = {dt:.3g} s; error estimate per output")
    return ArmVerification(t_final=tf, window=window, outputs=outs, path=paths,
                           spillover=bool(spill), method=method,
                           design=arm.design_summary(), omega_max=fr.omega_max,
                           unsafe=fr.unsafe)
