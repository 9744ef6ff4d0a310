"""The thesis study: every case solved and verified, baselines, Table 1 and Table 2.

:func:`run_study` returns plain rows; :func:`write_study` writes ``tables.md``,
``results.json`` and figures into an :class:`~flexdyn.io.output.OutputDir`.
Thesis values as corrected in ``docs/sources.md``.
"""

from __future__ import annotations

import numpy as np

from flexdyn.cases.wojdakowski import COMPUTED_TORQUE, TABLE1, TABLE2, problem

__all__ = ["TABLE1_CASES", "TABLE2_CASES", "solve_case", "run_study", "write_study",
           "format_tables"]

TABLE1_CASES = ("P1", "P2", "P3", "P4", "P4e", "P5", "P5e", "P6", "P7")
TABLE2_CASES = ("P10", "P11", "P12")


def solve_case(name: str):
    """Solve thesis case ``name`` with the default method; returns the solution."""
    from flexdyn.slew import solve

    return solve(problem(name))


def _row(name, sol, thesis):
    v = sol.verification
    return {"case": name, "t_final": sol.t_final, "thesis_t_final": thesis,
            "ratio": sol.t_final / thesis if thesis else None, "status": sol.status,
            "solve_time": sol.solve_time, "final_error_rel": v.final_error_rel,
            "path_violation_rel": v.path_violation_rel, "peak_deflection": v.peak_deflection,
            "spillover": v.spillover, "hamiltonian_spread_rel": v.hamiltonian_spread_rel,
            "verified_on": v.plant}


def run_study(*, cases=None, figures=None, progress_bar=None):
    """Solve the cases and baselines; ``figures(name, solution)`` is called per case."""
    from flexdyn.slew.baselines import (computed_torque_3dof, computed_torque_dgm,
                                        input_shaping_3dof)

    rows = []
    for name in cases or (TABLE1_CASES + TABLE2_CASES):
        sol = solve_case(name)
        thesis = (TABLE1.get(name) or TABLE2.get(name))
        rows.append(_row(name, sol, thesis.t_final if thesis else None))
        if figures is not None:
            figures(name, sol)
        if progress_bar is not None:
            progress_bar.update(1)
    base = [computed_torque_3dof().to_dict() | {"plant": "3-DOF slew"}]
    base += [input_shaping_3dof(kind=k).to_dict() | {"plant": "3-DOF slew"}
             for k in ("ZV", "ZVD", "EI")]
    base += [computed_torque_dgm(dt=0.01).to_dict() | {"plant": "DGM nonlinear"}]
    # P9: linearized design applied to the nonlinear plant misses the endpoint
    p9 = solve_case("P9")
    from flexdyn.slew.gimbal import dgm_elastic
    from flexdyn.slew.verify import propagate

    _, Y = propagate(dgm_elastic(), x0=p9.raw.X[:, 0], t_nodes=p9.raw.t_nodes, U=p9.raw.U)
    miss = float(np.max(np.abs(Y[[0, 1, 2, 3], -1] - np.array([0, 40 * np.pi / 180, 0, 0]))))
    return {"rows": rows, "baselines": base,
            "p9": {"t_final": p9.t_final, "nonlinear_endpoint_miss_rad": miss},
            "computed_torque_thesis": COMPUTED_TORQUE}


def _fmt(x, spec=".4g"):
    return "-" if x is None else format(x, spec)


def format_tables(study) -> str:
    """Markdown tables: flexdyn's values beside the thesis'."""
    lines = ["# Wojdakowski (2015) slew study -- flexdyn values beside the thesis'", "",
             "Thesis values as corrected in docs/sources.md. Relative errors are "
             "from independent propagation (exact ZOH, or CVODES 1e-12 on the nonlinear "
             "DGM).", "", "## Table 1 (3-DOF) and Table 2 (DGM)", "",
             "| case | t_f flexdyn | t_f thesis | ratio | status | solve s | final err | "
             "path viol | peak defl | spillover |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in study["rows"]:
        lines.append(f"| {r['case']} | {r['t_final']:.6f} | {_fmt(r['thesis_t_final'])} | "
                     f"{_fmt(r['ratio'], '.4f')} | {r['status']} | {r['solve_time']:.2f} | "
                     f"{r['final_error_rel']:.1e} | {r['path_violation_rel']:.1e} | "
                     f"{_fmt(r['peak_deflection'])} | {_fmt(r['spillover'])} |")
    lines += ["", "## Baselines (same plants, same metrics)", "",
              "| baseline | plant | maneuver time | peak deflection | residual after | "
              "peak torque | endpoint error |", "|---|---|---|---|---|---|---|"]
    for b in study["baselines"]:
        lines.append(f"| {b['name']} | {b['plant']} | {b['maneuver_time']:.4g} | "
                     f"{b['peak_deflection']:.4g} | {b['spillover']:.3g} | "
                     f"{b['peak_torque']:.4g} | {b['final_error']:.2g} |")
    p9 = study["p9"]
    lines += ["", f"P9 (linearized DGM) t_f = {p9['t_final']:.6f} s; its control applied "
              f"to the nonlinear DGM misses the endpoint by {p9['nonlinear_endpoint_miss_rad']:.3g} "
              "rad (thesis Fig. 50); P10-P12 are verified on the nonlinear DGM."]
    return "\n".join(lines) + "\n"


def write_study(out, *, cases=None) -> dict:
    """Run the study and write tables, JSON and figures into ``out`` (an OutputDir)."""
    from flexdyn.plotting.slew import plot_solution
    from flexdyn.progress import progress

    (out.path / "figures").mkdir(exist_ok=True)
    todo = cases or (TABLE1_CASES + TABLE2_CASES)

    def figures(name, sol):
        plot_solution(sol, path=out.path / "figures" / f"{name}.png")

    with progress(len(todo), desc="slew-study") as bar:
        study = run_study(cases=todo, figures=figures, progress_bar=bar)
    out.write_text("tables.md", format_tables(study))
    out.write_json("results.json", study)
    return study
