"""``flexdyn run``: the analyses named in a model's ``analyses:`` section, written as
figures (PNG), data (CSV/JSON) and a Markdown report. Nothing is written unless the
whole job succeeds (:class:`flexdyn.io.output.OutputDir`).

Every report starts with the undeformed geometry (``geometry.png``, as ``flexdyn show``
draws it). Defaults when the model has no ``analyses:`` section: the first 10 natural
frequencies, the tip frequency response (force and deflection at the right end)
and the first 3 mode shapes.
"""

from __future__ import annotations

from datetime import datetime, timezone

import numpy as np

from flexdyn.conventions import conventions_text
from flexdyn.errors import ModelError
from flexdyn.io.output import OutputDir
from flexdyn.progress import progress

__all__ = ["run_model", "DEFAULT_ANALYSES"]

DEFAULT_ANALYSES = {
    "frequencies": {"count": 10},
    "frf": [{"input": "right:V", "output": "right:w", "log": True}],
    "modes": {"count": 3, "points": 41},
}
# damped or controlled chains have no undamped frequencies or real mode shapes
DEFAULT_DAMPED = {
    "frf": [{"input": "right:V", "output": "right:w", "log": True}],
}


def _fmt(x, digits=10):
    return f"{x:.{digits}g}"


def run_model(chain, *, out) -> list:
    """Run the model's analyses and write everything into ``out``; returns the paths."""
    structure = _is_structure(chain)
    jobs = dict(DEFAULT_DAMPED if chain.damped else DEFAULT_ANALYSES)
    if structure:
        jobs = {} if chain.damped else {"frequencies": {"count": 10}, "modes": {"count": 3}}
    if chain.analyses:
        jobs = {k: v for k, v in chain.analyses.items() if v is not None}

    def listed(key):
        v = jobs.get(key) or []
        return [v] if isinstance(v, dict) else list(v)
    frf_jobs, imp_jobs, sweep_jobs = listed("frf"), listed("impulse"), listed("sweep")
    freq_job = jobs.get("frequencies") or ({"count": 10} if not chain.damped else None)
    mode_job = jobs.get("modes")
    eig_job = jobs.get("eigenvalues")
    if chain.damped and (jobs.get("frequencies") or mode_job):
        from flexdyn.errors import ModelError

        raise ModelError("undamped frequencies and mode shapes do not apply to a damped or "
                         "controlled chain; use eigenvalues", source=chain.source,
                         item="analyses")
    steps = (1 if freq_job else 0) + len(frf_jobs) + (1 if mode_job else 0) + 1 + \
        (1 if eig_job else 0) + len(imp_jobs) + len(sweep_jobs)
    written = []
    report = [f"# flexdyn report: {chain.name}", "",
              f"Model file: `{chain.source or '(python)'}`; {chain.summary}. Generated "
              f"{datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC.",
              ""]
    with OutputDir(out) as od, progress(steps, desc="flexdyn run") as bar:
        _geometry_section(chain, od, written, report)
        res = None
        if freq_job:
            res = _frequencies_section(chain, freq_job, od, written, report)
            bar.update(1)
        if eig_job:
            _eigen_section(chain, eig_job, od, written, report)
            bar.update(1)
        for k, job in enumerate(frf_jobs, start=1):
            _frf_section(chain, k, job, res, od, written, report)
            bar.update(1)
        for k, job in enumerate(imp_jobs, start=1):
            _impulse_section(chain, k, job, od, written, report)
            bar.update(1)
        for k, job in enumerate(sweep_jobs, start=1):
            _sweep_section(chain, k, job, od, written, report)
            bar.update(1)
        if mode_job:
            _modes_section(chain, mode_job, res, od, written, report)
            bar.update(1)
        report += ["## Conventions", "", conventions_text(chain.kind.name), ""]
        written.append(od.write_text("report.md", "\n".join(report)))
        bar.update(1)
    return written


def _geometry_section(chain, od, written, report):
    """The undeformed geometry (``flexdyn show``): a figure and the members' table."""
    from flexdyn.plotting import tmm as P

    lay = chain.layout()
    P.save(lay.plot(), od.path / "geometry.png")
    written.append(od.target / "geometry.png")
    report += ["## Geometry", "",
               f"Undeformed, {len(lay.members)} members (`flexdyn show {chain.source or 'MODEL'}`"
               " prints the nodes' coordinates). x to the right, z up; a positive `angle` "
               "about y turns the following elements toward -z (clockwise); directions are "
               "measured from +x toward +z.", "",
               "| member | start | end | length [m] | direction [deg] |", "|:---|---:|---:|---:|---:|"]
    for m in lay.members:
        ang = "-" if np.isnan(m.direction_deg) else f"{m.direction_deg:.6g}"
        report.append(f"| {m.label} | {m.start} | {m.end} | {m.length:.6g} | {ang} |")
    report += ["", "![geometry](geometry.png)", ""]


def _frequencies_section(chain, job, od, written, report):
    from flexdyn.analysis.frequencies import natural_frequencies

    res = natural_frequencies(chain, count=job.get("count"), omega_max=job.get("omega_max"))
    written.append(od.write_json("frequencies.json", res.to_dict()))
    rows = ["mode,omega_rad_s,hz,lower_rad_s,upper_rad_s,multiplicity"]
    for i, (w, lo, hi, m) in enumerate(zip(res.omega, res.lower, res.upper, res.multiplicity),
                                       start=1):
        rows.append(f"{i},{w:.17g},{w / (2 * np.pi):.17g},{lo:.17g},{hi:.17g},{m}")
    written.append(od.write_text("frequencies.csv", "\n".join(rows) + "\n"))
    report += ["## Natural frequencies (undamped)", "",
               f"{res.omega.size} frequencies, {res.rigid_body_modes} rigid-body mode(s). "
               f"**Certified:** {res.certificate}; complete below {res.bound:.6g} rad/s; "
               f"largest relative half-width of an enclosure {res.max_relative_uncertainty:.1e}.",
               "", "| mode | omega [rad/s] | f [Hz] | multiplicity |", "|---:|---:|---:|---:|"]
    for i, (w, m) in enumerate(zip(res.omega, res.multiplicity), start=1):
        report.append(f"| {i} | {_fmt(w, 12)} | {_fmt(w / (2 * np.pi), 10)} | {m} |")
    report.append("")
    return res


def _eigen_section(chain, job, od, written, report):
    from flexdyn.analysis.eigenvalues import eigenvalues
    from flexdyn.analysis.eigenvalues import parse_region
    from flexdyn.plotting import tmm as P

    ev = eigenvalues(chain, region=parse_region(job["region"], what="analyses.eigenvalues.region"))
    written.append(od.write_json("eigenvalues.json", ev.to_dict()))
    P.save(ev.plot(), od.path / "eigenvalues.png")
    written.append(od.target / "eigenvalues.png")
    report += ["## Eigenvalues (damped / closed loop)", "",
               f"{len(ev.values)} eigenvalues in Re [{ev.region[0]:g}, {ev.region[1]:g}] x Im "
               f"[{ev.region[2]:g}, {ev.region[3]:g}]; winding number {ev.winding_number}. "
               f"**Certified:** {ev.certificate}.", "",
               "| Re s [rad/s] | Im s [rad/s] | \\|s\\| [rad/s] | \\|s\\| [Hz] | zeta |",
               "|---:|---:|---:|---:|---:|"]
    for v, z in zip(ev.values, ev.zeta):
        report.append(f"| {v.real:.8g} | {v.imag:.8g} | {abs(v):.8g} | "
                      f"{abs(v) / (2 * np.pi):.6g} | {z:.4f} |")
    report += ["", "![eigenvalues](eigenvalues.png)", ""]


def _frf_section(chain, k, job, res, od, written, report):
    from flexdyn.analysis.frf import frequency_response, omega_grid
    from flexdyn.plotting import tmm as P

    if job.get("omega"):
        omega = omega_grid(job["omega"], log=job.get("log", True),
                           what=f"analyses.frf[{k - 1}].omega")
    else:
        top = res.omega[-1] if res is not None and res.omega.size else 1000.0
        bottom = res.omega[0] if res is not None and res.omega.size else 1.0
        omega = np.geomspace(bottom / 10.0, top * 1.5, 4000)
    if _is_structure(chain) and ("input" not in job or "output" not in job):
        raise ModelError("a structure's frf job needs input and output (NODE:DOF)",
                         source=chain.source, item=f"analyses.frf[{k - 1}]")
    frf = frequency_response(chain, input=job.get("input", "right:V"),
                             output=job.get("output", "right:w"), omega=omega)
    tag = f"frf{k}"
    written.append(od.write_text(f"{tag}.csv", frf.to_csv()))
    written.append(od.write_json(f"{tag}.json", {**frf.describe(), **frf.to_dict()}))
    for kind in ("bode", "nyquist", "popov"):
        fig = P.bode(frf, resonances=None if res is None else res.omega) if kind == "bode" \
            else frf.plot(kind)
        P.save(fig, od.path / f"{tag}_{kind}.png")
        written.append(od.target / f"{tag}_{kind}.png")
    report += [f"## Frequency response {k}: {frf.label} [{frf.units}]", "",
               f"{frf.omega.size} frequencies from {frf.omega[0]:.4g} to {frf.omega[-1]:.4g} "
               "rad/s, exact (dynamic stiffness, no modal truncation)."
               + (" Grey lines: certified natural frequencies." if res is not None else ""), "",
               f"![Bode]({tag}_bode.png)", "",
               f"![Nyquist]({tag}_nyquist.png) ![Popov]({tag}_popov.png)", ""]


def _impulse_section(chain, k, job, od, written, report):
    from flexdyn.analysis.impulse import impulse_response, step_response
    from flexdyn.plotting import tmm as P

    fn = step_response if job.get("step") else impulse_response
    r = fn(chain, input=job.get("input", "right:V"), output=job.get("output", "right:w"),
           t_max=job["t_max"])
    tag = f"impulse{k}"
    status = {"status": "unsafe" if r.unsafe else "ok", "message": r.unsafe,
              "model": r.model_name, "label": r.label, "units": r.units}
    written.append(od.write_json(f"{tag}.json", {**status, **{
        k2: v for k2, v in r.to_dict().items() if k2 != "error"}}))
    P.save(r.plot(), od.path / f"{tag}.png")
    P.save(P.fft_samples(r), od.path / f"{tag}_samples.png")
    written += [od.target / f"{tag}.png", od.target / f"{tag}_samples.png"]
    y = r.y
    peak = float(y[np.argmax(np.abs(y))])
    under = float(np.min(y) if peak > 0 else np.max(y))
    report += [f"## {r.kind.capitalize()} response {k}: {r.label} [{r.units}]", "",
               f"Inverse FFT of the exact frequency response on s = {r.sigma:.4g} + i omega "
               f"(exponential window), {r.samples[0].size} samples up to {r.omega_max:.4g} "
               f"rad/s. Peak {peak:.4g}, opposite peak {under:.4g} "
               f"({100 * abs(under / peak):.1f} % of the peak). **Error estimate** "
               f"{r.error_estimate:.2e} (for t >= {r.t_ref:.3g} s)"
               + (f"; **UNSAFE**: {r.unsafe} -- do not use these numbers" if r.unsafe else "")
               + ".", "",
               f"![{tag}]({tag}.png)", "", f"![{tag} samples]({tag}_samples.png)", ""]


def _sweep_section(chain, k, job, od, written, report):
    from flexdyn.analysis.sweep import parse_param, run_sweep
    from flexdyn.analysis.eigenvalues import parse_region
    from flexdyn.io.yamlio import load_yaml
    from flexdyn.plotting import tmm as P

    path, values = parse_param(job["param"])
    data = load_yaml(chain.source)
    data.pop("analyses", None)
    tag = f"sweep{k}"
    if job.get("count"):
        from flexdyn.analysis.sweep import frequency_sweep

        fsw = frequency_sweep(data, path=path, values=values, count=job["count"])
        written.append(od.write_json(f"{tag}.json", fsw.to_dict()))
        P.save(fsw.plot(title=job.get("label")), od.path / f"{tag}_frequencies.png")
        written.append(od.target / f"{tag}_frequencies.png")
        report += [f"## Sweep {k}: {job.get('label') or path}", "",
                   f"The lowest {job['count']} natural frequencies, certified at each of "
                   f"{len(values)} values of `{path}` ({values[0]:g} to {values[-1]:g}).", "",
                   "| value | " + " | ".join(f"f{j + 1} [Hz]" for j in range(job["count"])) + " |",
                   "|---:|" + "---:|" * job["count"]]
        for v, row in zip(fsw.values, fsw.omega):
            report.append(f"| {v:g} | " + " | ".join(f"{w / (2 * np.pi):.5g}" for w in row)
                          + " |")
        report += ["", f"![{tag}]({tag}_frequencies.png)", ""]
        return
    region = parse_region(job["region"], what=f"analyses.sweep[{k - 1}].region")
    sw = run_sweep(data, path=path, values=values, region=region, progress=False)
    written.append(od.write_json(f"{tag}.json", sw.to_dict()))
    P.save(sw.plot(title=job.get("label")), od.path / f"{tag}_root_locus.png")
    written.append(od.target / f"{tag}_root_locus.png")
    report += [f"## Sweep {k}: {job.get('label') or path}", "",
               f"{len(values)} values of `{path}` from {values[0]:g} to {values[-1]:g}; at each "
               "value the eigenvalues in the region are certified (winding number = count).", "",
               "| value | dominant eigenvalue | zeta | all eigenvalues |", "|---:|---:|---:|:---|"]
    for v, e in zip(sw.values, sw.eigenvalues):
        e = e[e.imag >= 0]
        if e.size:
            d = e[np.argmin(-e.real)]
            z = -d.real / abs(d)
            report.append(f"| {v:g} | {d.real:.5g}{d.imag:+.5g}j | {z:.3f} | "
                          + ", ".join(f"{x.real:.4g}{x.imag:+.4g}j" for x in e) + " |")
    report += ["", f"![{tag}]({tag}_root_locus.png)", ""]


def _is_structure(model):
    from flexdyn.model.structure import Structure

    return isinstance(model, Structure)


def _structure_modes_section(structure, job, od, written, report):
    from flexdyn.analysis.structure import structure_modes
    from flexdyn.plotting import tmm as P

    shapes = structure_modes(structure, count=job.get("count", 3))
    written.append(od.write_json("modes.json", shapes.to_dict()))
    P.save(shapes.plot(), od.path / "modes.png")
    written.append(od.target / "modes.png")
    worst = max(m.residual for m in shapes)
    report += ["## Mode shapes", "",
               f"Modes 1..{len(shapes)}, node translations normalized to 1. Shape check: "
               f"solved again at omega (1 -+ 1e-9) the shapes change by at most {worst:.1e} "
               "(a resonant shape does not depend on the loads).", "", "![modes](modes.png)",
               ""]


def _modes_section(chain, job, res, od, written, report):
    from flexdyn.analysis.modes import mode_shapes
    from flexdyn.plotting import tmm as P

    if _is_structure(chain):
        return _structure_modes_section(chain, job, od, written, report)
    shapes = mode_shapes(chain, count=job.get("count", 3), points=job.get("points", 41),
                         frequencies=res)
    written.append(od.write_json("modes.json", shapes.to_dict()))
    P.save(shapes.plot(quantities=("w", "psi", "M", "V")), od.path / "modes.png")
    written.append(od.target / "modes.png")
    worst = max(m.rayleigh_error for m in shapes)
    report += ["## Mode shapes", "",
               f"Modes 1..{len(shapes)}, normalized to max |w| = 1. **Verified:** the Rayleigh "
               "quotient of each shape (Boole quadrature) reproduces its certified frequency "
               f"to {worst:.1e} (relative).", "", "![modes](modes.png)", ""]
