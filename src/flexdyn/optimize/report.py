"""The start-versus-optimum report of a study, and the comparison with a baseline sweep.

``report.md`` holds: the status and the re-check, variables and links, every
requirement at the start and at the optimum (active set, multipliers, certificates),
the natural frequencies of the undamped structures the study constrains, the certified
eigenvalues of its regions (``eigenvalues.png``), step responses (``step.png``; from the
study's ``report: {step: {input, output, t_max}}``, default the tip force to the tip
deflection of damped models) and, when the study has ``compare:``, the baseline sweep
(e.g. the source's hand sweep of one parameter) with the best baseline design that
meets every requirement and what the optimum saves against it.
"""

from __future__ import annotations

import numpy as np

from flexdyn.errors import FlexdynError, InputError

__all__ = ["write_report", "baseline_sweeps", "BaselineSweep"]


def _fmt(v, p=6):
    return "–" if v is None else f"{v:.{p}g}"


def _baseline_task(args):
    """One baseline design: evaluate it, or re-optimize the ``tune`` variables."""
    from flexdyn.optimize.solver import least_violation

    study, tuned = args
    try:
        if tuned:
            # the tuned variables (gains) do not change the objective of a sizing study:
            # the question is whether any tuning meets every requirement
            ev = least_violation(study)
            feasible = ev.max_violation <= study.feasibility_tolerance
            values = dict(zip(study.design.paths, ev.x.tolist()))
        else:
            ev = study.evaluate()
            feasible = ev.max_violation <= study.feasibility_tolerance
            values = {}
        return {"objective": ev.objective, "feasible": feasible, "tuned": values,
                "entries": [(e.name, e.value) for e in ev.entries],
                "most_violated": ev.most_violated.name if ev.most_violated else None}
    except FlexdynError as exc:
        return {"objective": None, "feasible": False, "tuned": {}, "entries": [],
                "most_violated": f"not evaluated: {exc}"}


class BaselineSweep:
    """Every requirement along a one-parameter sweep of the original model.

    With ``tune`` (paths of study variables, e.g. the gains), each sweep design has those
    variables chosen to minimize its largest requirement violation (bounds from the study,
    start at ``start``, by default the study's start; every other field as in the model
    file; at most ``max_iterations`` iterations): a sweep design counts as feasible when
    some tuning meets every requirement. Runs on ``workers`` local processes.
    """

    def __init__(self, study, *, path, values, label="baseline sweep", chosen=None,
                 tune=(), start=None, max_iterations=40, workers=None):
        from dataclasses import replace

        from flexdyn.analysis.sweep import set_path
        from flexdyn.optimize.design import Design, Variable
        from flexdyn.optimize.pareto import map_tasks

        self.path, self.values, self.label, self.chosen = path, list(values), label, chosen
        self.tune = list(tune)
        d = study.design
        by_path = {v.path: v for v in d.variables}
        for p in self.tune:
            if p not in by_path:
                raise InputError(f"{p!r} is not a study variable", item="compare",
                                 field="tune")
        start = dict(start or {})
        sub = replace(study, max_iterations=min(study.max_iterations, max_iterations))
        tasks = []
        for v in self.values:
            if self.tune:
                model = set_path(d.original_model, path, float(v))
                variables = [replace(by_path[p], start=start.get(p, by_path[p].start))
                             for p in self.tune]
                design = Design(model=model, variables=variables, source=d.source)
            else:
                lo, hi = min(self.values), max(self.values)
                pad = 1e-9 * max(abs(lo), abs(hi), 1.0) + 1e-12
                design = Design(model=d.original_model, variables=[Variable(
                    path=path, lower=lo - pad, upper=hi + pad, start=float(v))],
                    source=d.source)
            tasks.append((replace(sub, design=design), bool(self.tune)))
        rows = map_tasks(_baseline_task, tasks, workers=workers,
                         desc=f"compare {path}")
        self.rows = [{"value": v, **r} for v, r in zip(self.values, rows)]

    def best(self, sense="minimize"):
        ok = [r for r in self.rows if r["feasible"]]
        if not ok:
            return None
        key = (lambda r: r["objective"]) if sense == "minimize" else (lambda r: -r["objective"])
        return min(ok, key=key)

    def row_at(self, value):
        return min(self.rows, key=lambda r: abs(r["value"] - value))

    def to_dict(self):
        return {"path": self.path, "label": self.label, "rows": self.rows,
                "chosen": self.chosen, "tune": self.tune}


def baseline_sweeps(study, *, start=None, workers=None):
    """The study's ``compare`` sweeps: as in the model file, and (with ``tune``) re-tuned."""
    spec = study.report.get("compare")
    if not spec:
        return []
    kw = dict(path=spec["path"], values=spec["values"], chosen=spec.get("chosen"),
              workers=workers)
    out = [BaselineSweep(study, label=spec.get("label", "baseline sweep"), **kw)]
    if spec.get("tune"):
        out.append(BaselineSweep(study, label=spec.get("label", "baseline sweep") +
                                 ", with " + ", ".join(spec["tune"]) + " re-tuned",
                                 tune=spec["tune"], start=start, **kw))
    return out


def _req_table(result):
    lines = ["| requirement | start | optimum | active | multiplier | re-checked |",
             "|---|---|---|---|---|---|"]
    for c, s in zip(result.constraints, result.start["constraints"]):
        rc = c["certificate"].get("recheck", {})
        ok = rc.get("satisfied")
        lines.append(f"| {c['name']} | {_fmt(s['value'])} | {_fmt(c['value'], 10)} | "
                     f"{'yes' if c['active'] else 'no'} | {c['multiplier']:.4g} | "
                     f"{'–' if ok is None else ('met' if ok else 'VIOLATED')}"
                     f"{'' if rc.get('relative_difference') is None else ' (' + format(rc['relative_difference'], '.1e') + ')'} |")
    return lines


def _frequencies(result, x0, x1):
    from flexdyn.analysis.frequencies import natural_frequencies
    from flexdyn.optimize.quantities import Frequency

    d = result.study.design
    variants = []
    for c in result.study.constraints:
        q = getattr(c, "quantity", None)
        if isinstance(q, Frequency) and q.variant not in variants:
            variants.append(q.variant)
    if not variants and not d.chain(x0).damped:
        variants = [None]
    lines = []
    for v in variants:
        try:
            f0 = natural_frequencies(d.chain(x0, v), count=6)
            f1 = natural_frequencies(d.chain(x1, v), count=6)
        except FlexdynError:
            continue
        lines += ["", f"Natural frequencies ({v or 'the model'}; certified), Hz:", "",
                  "| mode | start | optimum |", "|---|---|---|"]
        for k in range(6):
            lines.append(f"| {k + 1} | {f0.hz[k]:.6g} | {f1.hz[k]:.6g} |")
    return lines


def _regions(study):
    from flexdyn.optimize.constraints import RegionConstraint

    out = []
    for c in study.constraints:
        if isinstance(c, RegionConstraint):
            out.append((c.region, {k: getattr(c, k) for k in
                                   ("min_damping_ratio", "max_real_part",
                                    "min_natural_frequency")}))
    if "region" in study.report:
        out.append((study.report["region"], {}))
    return out


def _eigen_section(result, od, x0, x1):
    from flexdyn.analysis.eigenvalues import eigenvalues
    from flexdyn.plotting import optimize as P

    d = result.study.design
    lines = []
    for i, (region, bounds) in enumerate(_regions(result.study)):
        e0 = eigenvalues(d.chain(x0), region=region)
        e1 = eigenvalues(d.chain(x1), region=region)
        name = "eigenvalues.png" if i == 0 else f"eigenvalues_{i}.png"
        P.save(P.eigenvalue_comparison(e0, e1, region=region, bounds=bounds), od.path / name)
        lines += ["", f"Certified eigenvalues in {':'.join(f'{v:g}' for v in region)} "
                  f"(winding numbers {e0.winding_number} and {e1.winding_number}): "
                  f"![loci]({name})", "",
                  "| | Re s | Im s | |s| [Hz] | zeta |", "|---|---|---|---|---|"]
        for lab, ev in (("start", e0), ("optimum", e1)):
            for v, z in zip(ev.values, ev.zeta):
                if v.imag >= 0:
                    lines.append(f"| {lab} | {v.real:.6g} | {v.imag:.6g} | "
                                 f"{abs(v) / (2 * np.pi):.5g} | {z:.4f} |")
    return lines


def _step_section(result, od, x0, x1):
    from flexdyn.analysis.impulse import step_response
    from flexdyn.plotting import optimize as P

    d = result.study.design
    spec = result.study.report.get("step")
    c0 = d.chain(x0)
    if spec is None:
        if not c0.damped:
            return []
        spec = {"input": "right:V", "output": "right:w", "t_max": 0.5}
    try:
        r0 = step_response(c0, input=spec["input"], output=spec["output"], t_max=spec["t_max"])
        r1 = step_response(d.chain(x1), input=spec["input"], output=spec["output"],
                           t_max=spec["t_max"])
    except (FlexdynError, KeyError) as exc:
        return ["", f"Step responses not computed: {exc}"]
    P.save(P.step_comparison(r0, r1), od.path / "step.png")
    return ["", f"Step responses {r1.label} (error estimates {r0.error_estimate:.1e}, "
            f"{r1.error_estimate:.1e}): ![step](step.png); final values "
            f"{r0.y[-1]:.6g} and {r1.y[-1]:.6g} {r1.units}."]


def _compare_section(result, od, workers=None):
    sweeps = baseline_sweeps(result.study, start=result.variables, workers=workers)
    if not sweeps:
        return []
    q = result.study.objective.quantity
    opt = result.objective
    minimize = result.study.objective.sense == "minimize"
    lines, summary = [], []
    for base in sweeps:
        lines += ["", f"## Against the {base.label}", "",
                  f"| {base.path} | {q.label} [{q.unit}] | meets every requirement | "
                  "most violated |" + (" tuned |" if base.tune else ""),
                  "|---|---|---|---|" + ("---|" if base.tune else "")]
        for r in base.rows:
            tuned = (" " + ", ".join(f"{v:.4g}" for v in r["tuned"].values()) + " |"
                     if base.tune else "")
            lines.append(f"| {r['value']:.6g} | {_fmt(r['objective'])} | "
                         f"{'yes' if r['feasible'] else 'no'} | {r['most_violated'] or '–'} |"
                         + tuned)
        best = base.best(result.study.objective.sense)
        lines.append("")
        entry = {"label": base.label, "best": best, "optimum": opt, "saving": None}
        if best is not None:
            saving = (best["objective"] - opt) / best["objective"]
            if not minimize:
                saving = -saving
            entry["saving"] = saving
            lines.append(f"Best design of the sweep that meets every requirement: {base.path} "
                         f"= {best['value']:.6g}, {q.label} {best['objective']:.6g} {q.unit}. "
                         f"The optimum ({opt:.6g} {q.unit}) "
                         + (f"saves {100 * saving:.1f} % against it." if minimize else
                            f"improves on it by {100 * saving:.1f} %."))
        else:
            lines.append("No design of the sweep meets every requirement.")
        if base.chosen is not None:
            r = base.row_at(base.chosen)
            ch = (r["objective"] - opt) / r["objective"]
            verdict = ("meets every requirement" if r["feasible"] else
                       f"misses '{r['most_violated']}'")
            lines.append(f"The source's chosen design ({base.path} = {r['value']:.6g}, "
                         f"{q.label} {r['objective']:.6g} {q.unit}) {verdict}; the optimum "
                         f"differs from it by {-100 * ch:+.1f} % in {q.label}.")
            entry["chosen"] = r
        summary.append(entry)
        base_dict = base.to_dict()
        summary[-1]["rows"] = base_dict["rows"]
    od.write_json("comparison.json", summary)
    return lines


def write_report(result, od, *, workers=None):
    """Write ``report.md`` and its figures into the output staging directory ``od``."""
    study = result.study
    d = study.design
    x0, x1 = d.start, result.x
    q = study.objective.quantity
    lines = [f"# {study.name}: design optimization", "",
             f"Status: **{result.status}** after {result.iterations} iterations "
             f"({study.method}); {result.message}.", "",
             f"Objective: {study.objective.label} = {result.objective:.10g} {q.unit} "
             f"(start {result.start['objective']:.10g}; change "
             f"{100 * (result.objective - result.start['objective']) / result.start['objective']:+.2f} %)."
             if result.start["objective"] else "", "",
             "Every value below comes from the certified analyses. Every accepted iterate was "
             "re-checked (eigenvalue counts equal to the winding numbers); the optimum was "
             "written to `optimal.yaml`, read back and re-evaluated from scratch "
             + ("(all requirements met)." if result.recheck_ok else
                "(not re-checked: no optimum)." if result.recheck_ok is None else
                "(a requirement FAILED the re-check)."),
             "", "![convergence](convergence.png)", "",
             "| variable | start | optimum | bounds |", "|---|---|---|---|"]
    for v in d.variables:
        lines.append(f"| {v.path} | {result.start['variables'][v.path]:.8g} | "
                     f"{result.variables[v.path]:.10g} | [{v.lower:g}, {v.upper:g}] |")
    for p, val in result.links.items():
        lines.append(f"| {p} (link) | | {val:.10g} | |")
    lines += ["", "Requirements (multiplier: the rate at which the optimal objective worsens "
              "per unit tightening of the bound):", ""] + _req_table(result)
    if result.kkt_residual is not None:
        lines += ["", f"KKT stationarity residual (relative): {result.kkt_residual:.2e}."]
    try:
        lines += _frequencies(result, x0, x1)
        lines += _eigen_section(result, od, x0, x1)
        lines += _step_section(result, od, x0, x1)
    except InputError:
        raise
    lines += _compare_section(result, od, workers)
    grads = []
    for c in result.constraints:
        g = c["certificate"].get("gradient")
        if isinstance(g, dict):
            grads.append(f"- {c['name']}: {g.get('method')}")
        elif isinstance(g, list) and g:
            grads.append(f"- {c['name']}: {', '.join(sorted({str(x.get('method')) for x in g}))}"
                         f" (cluster sizes {sorted({x.get('cluster', 1) for x in g})})")
    if grads:
        lines += ["", "Gradients at the optimum:", ""] + grads
    od.write_text("report.md", "\n".join(lines) + "\n")
