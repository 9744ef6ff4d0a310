"""The result of a study: the optimum, its re-check, and the start-versus-optimum report."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["OptimizationResult", "build_result", "recheck"]


def _resolve(cert):
    out = {}
    for k, v in cert.items():
        if callable(v):
            try:
                v = v()
            except Exception as exc:  # noqa: BLE001 - a certificate must not hide the result
                v = f"unavailable: {exc}"
        out[k] = v
    return out


def recheck(study, x):
    """Write the model at ``x`` to YAML, read it back and evaluate every requirement from
    scratch (fresh certified analyses, no cache). Returns the :class:`Evaluation`."""
    from dataclasses import replace

    from flexdyn.io.yamlio import loads_yaml
    from flexdyn.optimize.design import Design, Variable

    d = study.design
    data = loads_yaml(d.to_yaml(x), source="optimal.yaml")
    fresh = Design(model=data, variables=[Variable(path=v.path, lower=v.lower, upper=v.upper,
                                                   start=float(xi))
                                          for v, xi in zip(d.variables, x)],
                   links=d.links, source="optimal.yaml", anchors="shared")
    return replace(study, design=fresh).evaluate(fresh.start)


def _entry_dicts(ev, mu=None, comp_index=None, re=None):
    out = []
    k = 0
    for j, e in enumerate(ev.entries):
        n = e.components.size
        mult = 0.0
        if mu is not None:
            mult = float(np.sum(mu[k:k + n]))
        k += n
        cert = _resolve(e.certificate)
        if re is not None:
            r = re.entries[j]
            diff = None
            if r.value is not None and e.value is not None:
                diff = abs(r.value - e.value) / max(abs(e.value), 1e-300)
            cert["recheck"] = {"value": r.value, "relative_difference": diff,
                               "satisfied": r.scaled_violation <= 0.0 or
                               r.scaled_violation < 1e-8}
        margin = None if e.value is None else (
            (e.value - e.bound) if e.sense == "min" else (e.bound - e.value)) / e.scale
        out.append({"name": e.name, "value": e.value, "bound": e.bound,
                    "active": bool(margin is not None and abs(margin) <= 1e-6),
                    "multiplier": mult, "certificate": cert})
    return out


@dataclass(frozen=True)
class OptimizationResult:
    """Outcome of :func:`flexdyn.optimize.optimize`.

    Attributes
    ----------
    status : str
        ``optimal``, ``infeasible`` or ``not-converged``.
    message : str
    variables : dict
        ``{path: value}`` of the design variables at the result.
    links : dict
        ``{path: value}`` of the linked fields.
    objective : float
    constraints : list of dict
        ``name, value, bound, active, multiplier, certificate`` per requirement bound.
    iterations : int
    history : list of dict
        Per accepted iterate: objective, largest scaled violation, the most violated
        requirement, the design, and whether the certificates were consistent.
    start : dict
        Objective and requirement values at the start.
    kkt_residual : float or None
        Relative residual of the KKT stationarity condition at the result.
    """

    status: str
    message: str
    variables: dict
    links: dict
    objective: float
    constraints: list
    iterations: int
    history: list
    start: dict
    study: object = field(repr=False, compare=False)
    x: np.ndarray = field(repr=False, compare=False)
    kkt_residual: float | None = None
    recheck_ok: bool | None = None
    final_evaluation: object = field(default=None, repr=False, compare=False)

    @property
    def feasible(self) -> bool:
        return self.status != "infeasible"

    @property
    def most_violated(self):
        """The requirement violated most (relative to its bound), or None."""
        worst, wv = None, 0.0
        for c in self.constraints:
            if c["value"] is None:
                continue
            v = (c["bound"] - c["value"]) if ">=" in c["name"] else (c["value"] - c["bound"])
            v /= abs(c["bound"]) if c["bound"] else 1.0
            if v > wv:
                worst, wv = c, v
        return worst

    def to_dict(self) -> dict:
        """The ``--json`` form: ``status, variables, objective, constraints, iterations``
        (and ``message`` unless the status is ``optimal``)."""
        from flexdyn.io.output import to_jsonable

        d = {"status": self.status, "variables": dict(self.variables),
             "objective": self.objective, "constraints": self.constraints,
             "iterations": int(self.iterations)}
        if self.status != "optimal":
            d["message"] = self.message
        return to_jsonable(d)

    def model_yaml(self) -> str:
        """The optimal model file (YAML text)."""
        return self.study.design.to_yaml(self.x)

    def table(self) -> str:
        """Plain-text summary: start versus result."""
        q = self.study.objective.quantity
        lines = [f"{self.study.name}: {self.status} after {self.iterations} iteration(s): "
                 f"{self.study.objective.label} = {self.objective:.10g} {q.unit} (start "
                 f"{self.start['objective']:.10g})"]
        if self.status != "optimal":
            lines.append(f"  {self.message}")
        for p, v in self.variables.items():
            lines.append(f"  {p:50s} {self.start['variables'][p]:14.8g} -> {v:.10g}")
        for p, v in self.links.items():
            lines.append(f"  {p:50s} (link) -> {v:.10g}")
        for c, s in zip(self.constraints, self.start["constraints"]):
            val = "none" if c["value"] is None else f"{c['value']:.10g}"
            sv = "none" if s["value"] is None else f"{s['value']:.6g}"
            flag = "active" if c["active"] else "      "
            rc = c["certificate"].get("recheck", {})
            ok = rc.get("satisfied")
            lines.append(f"  {c['name']}: {sv} -> {val} {flag} multiplier "
                         f"{c['multiplier']:.4g}"
                         + ("" if ok is None else ("  re-checked: met" if ok else
                                                   "  re-checked: VIOLATED")))
        return "\n".join(lines)

    def plot(self, **kw):
        from flexdyn.plotting import optimize as P

        return P.convergence(self, **kw)

    def write(self, out, *, report: bool = True, workers=None):
        """Write ``optimal.yaml`` (optimal results only), ``result.json``, ``history.json``,
        ``convergence.png`` and ``report.md`` with the start-versus-optimum figures."""
        from flexdyn.io.output import OutputDir
        from flexdyn.optimize.report import write_report
        from flexdyn.plotting import optimize as P

        with OutputDir(out) as od:
            if self.status == "optimal":
                od.write_text("optimal.yaml", self.model_yaml())
            od.write_json("result.json", self.to_dict())
            od.write_json("history.json", self.history)
            P.save(self.plot(), od.path / "convergence.png")
            if report:
                write_report(self, od, workers=workers)
        return od.target


def build_result(study, prob, u, ev, *, status, message, iterations, multipliers,
                 kkt_residual):
    x = prob.x_of(u)
    vals = study.design.values(x)
    vpaths = study.design.paths
    re = recheck(study, x) if status == "optimal" else None
    cons = _entry_dicts(ev, multipliers * prob.f_scale /
                        np.concatenate([np.full(e.components.size, e.scale)
                                        for e in ev.entries]) if ev.entries else None, None, re)
    ok = None
    if re is not None:
        ok = re.max_violation <= study.feasibility_tolerance
        if not ok:
            status = "not-verified"
            message = ("the re-check of the written model violates a requirement: "
                       f"{re.most_violated.name}")
    st = prob.start
    start = {"objective": st.objective,
             "variables": {p: float(v) for p, v in zip(vpaths, st.x)},
             "constraints": _entry_dicts(st)}
    return OptimizationResult(status=status, message=message,
                              variables={p: vals[p] for p in vpaths},
                              links={p: v for p, v in vals.items() if p not in vpaths},
                              objective=float(ev.objective), constraints=cons,
                              iterations=iterations, history=list(prob.history), start=start,
                              study=study, x=np.array(x), kkt_residual=kkt_residual,
                              recheck_ok=ok, final_evaluation=ev)


def _isfinite(v):
    return v is not None and math.isfinite(v)
