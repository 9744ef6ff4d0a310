"""``flexdyn slew PROBLEM.yaml [--json] [--out DIR]`` and ``flexdyn slew-study thesis --out DIR``."""

from __future__ import annotations

import json
import sys

__all__ = ["register"]


def register(subparsers) -> None:
    """Add the ``slew`` and ``slew-study`` subcommands."""
    p = subparsers.add_parser("slew", help="solve and verify a minimum-time slew problem (YAML)")
    p.add_argument("problem", help="problem YAML file (see docs/slew.md)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--out", help="directory for result.json and a figure")
    p.set_defaults(func=_slew)
    s = subparsers.add_parser("slew-study", help="reproduce a study (Wojdakowski 2015 tables)")
    s.add_argument("study", choices=["thesis"], help="which study")
    s.add_argument("--out", required=True, help="output directory")
    s.set_defaults(func=_study)


def _slew(args) -> int:
    from flexdyn.io.output import OutputDir, to_jsonable
    from flexdyn.slew import solve
    from flexdyn.slew.spec import load_problem

    problem, method = load_problem(args.problem)
    if args.out:
        OutputDir(args.out)  # validates the target before the (long) solve
    solution = solve(problem, method=method)
    summary = solution.summary()
    if args.out:
        with OutputDir(args.out) as out:
            out.write_json("result.json", summary)
            solution.plot(path=out.path / "solution.png")
    if args.json:
        print(json.dumps(to_jsonable(summary), indent=2))
    else:
        v = solution.verification
        print(f"{problem.name}: t_final = {solution.t_final:.9g}  status = {solution.status}")
        print(f"  verification on {v.plant}: final error {v.final_error_rel:.2e} (rel), "
              f"path violation {v.path_violation_rel:.2e} (rel), spillover {v.spillover}")
        if v.hamiltonian_spread_rel is not None:
            print(f"  Hamiltonian {v.hamiltonian_mean:.6g} (spread {v.hamiltonian_spread_rel:.1e}),"
                  f" switching-function consistency {v.switching_consistency}")
        if solution.arm is not None:
            print("\n".join(solution.arm.lines()))
    sys.stdout.flush()
    return 0 if solution.status.startswith("optimal") else 3


def _study(args) -> int:
    from flexdyn.cases.wojdakowski_study import format_tables, write_study
    from flexdyn.io.output import OutputDir

    with OutputDir(args.out) as out:
        study = write_study(out)
    print(format_tables(study))
    return 0
