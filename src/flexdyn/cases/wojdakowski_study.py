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
#: P8 is the nonlinear DGM solved directly (the thesis gives no time of its own; it is
#: the P11 maneuver written on the physical model); P9 (linearized) is reported apart
TABLE2_CASES = ("P8", "P10", "P11", "P12")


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


def run_study(*, cases=None, figures=None, progress=None):
    """Solve the cases and baselines; ``figures(name, solution)`` is called per case and
    ``progress(line)`` once per finished stage (a case, the baselines, P9)."""
    todo = tuple(cases or (TABLE1_CASES + TABLE2_CASES))
    stages = len(todo) + 2
    say = progress or (lambda line: None)
    rows = []
    for k, name in enumerate(todo, start=1):
        sol = solve_case(name)
        thesis = (TABLE1.get(name) or TABLE2.get(name))
        rows.append(_row(name, sol, thesis.t_final if thesis else None))
        if figures is not None:
            figures(name, sol)
        say(f"[{k}/{stages}] {name}: t_f = {sol.t_final:.6f} s, {sol.status} "
            f"({sol.solve_time:.1f} s)")
    base = _baselines()
    say(f"[{stages - 1}/{stages}] baselines: computed torque, input shaping (ZV, ZVD, EI), "
        f"DGM computed torque")
    p9 = _p9_on_the_nonlinear_plant()
    say(f"[{stages}/{stages}] P9: t_f = {p9['t_final']:.6f} s, nonlinear endpoint miss "
        f"{p9['nonlinear_endpoint_miss_rad']:.3g} rad")
    return {"rows": rows, "baselines": base, "p9": p9, "computed_torque_thesis": COMPUTED_TORQUE}


def _baselines() -> list:
    """Computed torque and input shaping on the 3-DOF slew; computed torque on the DGM."""
    from flexdyn.slew.baselines import (computed_torque_3dof, computed_torque_dgm,
                                        input_shaping_3dof)

    from flexdyn.cases.wojdakowski import slew_model, three_dof_modes

    dyn = slew_model(modal=False)
    mm, _ = three_dof_modes()
    base = [computed_torque_3dof(dynamics=dyn).to_dict() | {"plant": "3-DOF slew"}]
    base += [input_shaping_3dof(dynamics=dyn, omega=mm.omega, zeta=mm.zeta,
                                kind=k).to_dict() | {"plant": "3-DOF slew"}
             for k in ("ZV", "ZVD", "EI")]
    base += [computed_torque_dgm(dt=0.01).to_dict() | {"plant": "DGM nonlinear"}]
    return base


def _p9_on_the_nonlinear_plant() -> dict:
    """P9: the linearized design applied to the nonlinear plant misses the endpoint."""
    from flexdyn.slew.gimbal import dgm_elastic
    from flexdyn.slew.verify import propagate

    p9 = solve_case("P9")
    _, Y = propagate(dgm_elastic(), x0=p9.raw.X[:, 0], t_nodes=p9.raw.t_nodes, U=p9.raw.U)
    miss = float(np.max(np.abs(Y[[0, 1, 2, 3], -1] - np.array([0, 40 * np.pi / 180, 0, 0]))))
    return {"t_final": p9.t_final, "nonlinear_endpoint_miss_rad": miss}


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
    lines += ["", "P8 is the nonlinear DGM solved directly (the thesis reports no time of "
              "its own: it is P11's maneuver on the physical model).", "",
              f"P9 (linearized DGM) t_f = {p9['t_final']:.6f} s; its control applied "
              f"to the nonlinear DGM misses the endpoint by {p9['nonlinear_endpoint_miss_rad']:.3g} "
              "rad (thesis Fig. 50); P8 and P10-P12 are verified on the nonlinear DGM."]
    return "\n".join(lines) + "\n"


def write_study(out, *, cases=None, progress=None) -> dict:
    """Run the study and write tables, JSON and figures into ``out`` (an OutputDir);
    ``progress(line)`` is called once per stage (see :func:`run_study`)."""
    from flexdyn.plotting.slew import plot_solution

    (out.path / "figures").mkdir(exist_ok=True)

    def figures(name, sol):
        plot_solution(sol, path=out.path / "figures" / f"{name}.png")

    study = run_study(cases=cases, figures=figures, progress=progress)
    out.write_text("tables.md", format_tables(study))
    out.write_json("results.json", study)
    return study
