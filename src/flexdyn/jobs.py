"""``flexdyn run``: the analyses named in a model's ``analyses:`` section, written as
figures (PNG), data (CSV/JSON) and a Markdown report. Nothing is written unless the
whole job succeeds (:class:`flexdyn.io.output.OutputDir`).

Defaults when the model has no ``analyses:`` section: the first 10 natural
frequencies, the tip frequency response (force and deflection at the right end)
and the first 3 mode shapes.
"""

from __future__ import annotations

from datetime import datetime, timezone

import numpy as np

from flexdyn.io.output import OutputDir
from flexdyn.progress import progress

__all__ = ["run_model", "DEFAULT_ANALYSES"]

DEFAULT_ANALYSES = {
    "frequencies": {"count": 10},
    "frf": [{"input": "right:V", "output": "right:w", "log": True}],
    "modes": {"count": 3, "points": 41},
}


def _fmt(x, digits=10):
    return f"{x:.{digits}g}"


def run_model(chain, *, out) -> list:
    """Run the model's analyses and write everything into ``out``; returns the paths."""
    from flexdyn.analysis.frequencies import natural_frequencies
    from flexdyn.analysis.frf import frequency_response, omega_grid
    from flexdyn.analysis.modes import mode_shapes
    from flexdyn.plotting import tmm as P

    jobs = dict(DEFAULT_ANALYSES)
    if chain.analyses:
        jobs = {k: v for k, v in chain.analyses.items() if v is not None}
    frf_jobs = jobs.get("frf") or []
    if isinstance(frf_jobs, dict):
        frf_jobs = [frf_jobs]
    freq_job = jobs.get("frequencies") or {"count": 10}
    mode_job = jobs.get("modes")
    steps = 1 + len(frf_jobs) + (1 if mode_job else 0) + 1
    written = []
    report = [f"# flexdyn report: {chain.name}", "",
              f"Model file: `{chain.source or '(python)'}`; {chain.n_elements} elements, "
              f"boundary {chain.left}-{chain.right}, total length "
              f"{chain.total_length:.6g} m. Generated {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC.",
              ""]
    with OutputDir(out) as od, progress(steps, desc="flexdyn run") as bar:
        # ---------------------------------------------------------- frequencies
        res = natural_frequencies(chain, count=freq_job.get("count"),
                                  omega_max=freq_job.get("omega_max"))
        written.append(od.write_json("frequencies.json", res.to_dict()))
        rows = ["mode,omega_rad_s,hz,lower_rad_s,upper_rad_s,multiplicity"]
        for i, (w, lo, hi, m) in enumerate(zip(res.omega, res.lower, res.upper,
                                               res.multiplicity), start=1):
            rows.append(f"{i},{w:.17g},{w / (2 * np.pi):.17g},{lo:.17g},{hi:.17g},{m}")
        written.append(od.write_text("frequencies.csv", "\n".join(rows) + "\n"))
        report += ["## Natural frequencies (undamped)", "",
                   f"{res.omega.size} frequencies, {res.rigid_body_modes} rigid-body mode(s). "
                   f"**Certified:** {res.certificate}; complete below "
                   f"{res.bound:.6g} rad/s; largest relative half-width of an enclosure "
                   f"{res.max_relative_uncertainty:.1e}.", "",
                   "| mode | omega [rad/s] | f [Hz] | multiplicity |", "|---:|---:|---:|---:|"]
        for i, (w, m) in enumerate(zip(res.omega, res.multiplicity), start=1):
            report.append(f"| {i} | {_fmt(w, 12)} | {_fmt(w / (2 * np.pi), 10)} | {m} |")
        report.append("")
        bar.update(1)
        # ------------------------------------------------------------------ frf
        for k, job in enumerate(frf_jobs, start=1):
            if job.get("omega"):
                omega = omega_grid(job["omega"], log=job.get("log", True),
                                   what=f"analyses.frf[{k - 1}].omega")
            else:
                top = res.omega[-1] if res.omega.size else 1.0
                bottom = res.omega[0] if res.omega.size else 1e-3
                omega = np.geomspace(bottom / 10.0, top * 1.5, 4000)
            frf = frequency_response(chain, input=job.get("input", "right:V"),
                                     output=job.get("output", "right:w"), omega=omega)
            tag = f"frf{k}"
            written.append(od.write_text(f"{tag}.csv", frf.to_csv()))
            written.append(od.write_json(f"{tag}.json", frf.to_dict()))
            for kind in ("bode", "nyquist", "popov"):
                fig = frf.plot(kind) if kind != "bode" else P.bode(frf, resonances=res.omega)
                P.save(fig, od.path / f"{tag}_{kind}.png")
                written.append(od.target / f"{tag}_{kind}.png")
            report += [f"## Frequency response {k}: {frf.label} [{frf.units}]", "",
                       f"{frf.omega.size} frequencies from {frf.omega[0]:.4g} to "
                       f"{frf.omega[-1]:.4g} rad/s, exact (dynamic stiffness, no modal "
                       "truncation). Grey lines: certified natural frequencies.", "",
                       f"![Bode]({tag}_bode.png)", "",
                       f"![Nyquist]({tag}_nyquist.png) ![Popov]({tag}_popov.png)", ""]
            bar.update(1)
        # ---------------------------------------------------------------- modes
        if mode_job:
            shapes = mode_shapes(chain, count=mode_job.get("count", 3),
                                 points=mode_job.get("points", 41), frequencies=res)
            written.append(od.write_json("modes.json", shapes.to_dict()))
            P.save(shapes.plot(quantities=("w", "psi", "M", "V")), od.path / "modes.png")
            written.append(od.target / "modes.png")
            worst = max(m.rayleigh_error for m in shapes)
            report += ["## Mode shapes", "",
                       f"Modes 1..{len(shapes)}, normalized to max |w| = 1. **Verified:** the "
                       "Rayleigh quotient of each shape (Boole quadrature) reproduces its "
                       f"certified frequency to {worst:.1e} (relative).", "",
                       "![modes](modes.png)", ""]
            bar.update(1)
        report += ["## Conventions", "",
                   "State [w, psi, M, V]: deflection (m), slope (rad), bending moment M = EI "
                   "psi' (N m), shear V (N). A force input is +z, a couple input is in the "
                   "sense of psi. Stations: 0 = left end, k = after element k.", ""]
        written.append(od.write_text("report.md", "\n".join(report)))
        bar.update(1)
    return written
