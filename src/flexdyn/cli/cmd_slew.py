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
    s = subparsers.add_parser("slew-study", help="reproduce a study (Wojdakowski 2015 tables)",
                              description="Solve and verify the thesis cases (P1-P12), the "
                              "baselines, and write tables.md, results.json and figures/. "
                              "One progress line per stage goes to stderr.")
    s.add_argument("study", choices=["thesis"], help="which study")
    s.add_argument("--out", required=True, help="output directory")
    s.add_argument("--cases", help="comma-separated subset of the cases, e.g. P1,P8 "
                   "(default: all of Table 1 and Table 2)")
    s.set_defaults(func=_study)


def _slew(args) -> int:
    from flexdyn.errors import NumericalError
    from flexdyn.io.output import OutputDir
    from flexdyn.slew import solve
    from flexdyn.slew.spec import load_problem

    problem, method = load_problem(args.problem)
    if args.out:
        OutputDir(args.out)  # validates the target before the (long) solve
    try:
        solution = solve(problem, method=method)
    except NumericalError as exc:
        if args.json:  # exit 3 with --json: still one JSON object on stdout
            _print_json({"problem": problem.name, "status": exc.status, "message": exc.message,
                         "advice": exc.advice, "t_final": None})
        raise
    summary = solution.summary()
    if args.out:
        with OutputDir(args.out) as out:
            out.write_json("result.json", summary)
            solution.plot(path=out.path / "solution.png")
    if args.json:
        _print_json(summary)
    else:
        print(_text_report(solution))
        if solution.arm is not None:
            print("\n".join(solution.arm.lines()))
    sys.stdout.flush()
    return 0 if solution.status.startswith("optimal") else 3


def _print_json(data) -> None:
    from flexdyn.io.output import to_jsonable

    print(json.dumps(to_jsonable(data), indent=2))


def _fmt(x, spec: str) -> str:
    return "n/a" if x is None else format(x, spec)


def _text_report(solution) -> str:
    """The summary of ``flexdyn slew`` without ``--json``."""
    v = solution.verification
    lines = [f"{solution.problem.name}: t_final = {solution.t_final:.9g}  "
             f"status = {solution.status}",
             f"  verification on {v.plant}: final error {v.final_error_rel:.2e} (rel), "
             f"path violation {v.path_violation_rel:.2e} (rel), peak deflection "
             f"{_fmt(v.peak_deflection, '.4g')}, spillover {_fmt(v.spillover, '.3g')}"]
    if v.hamiltonian_spread_rel is not None:
        lines.append(f"  Hamiltonian {v.hamiltonian_mean:.6g} (spread "
                     f"{v.hamiltonian_spread_rel:.1e}), switching-function consistency "
                     f"{_fmt(v.switching_consistency, '.3g')}")
    lines += [f"  note: {note}" for note in solution.notes()]
    return "\n".join(lines)


def _study(args) -> int:
    from flexdyn.cases.wojdakowski_study import (TABLE1_CASES, TABLE2_CASES, format_tables,
                                                 write_study)
    from flexdyn.errors import InputError
    from flexdyn.io.output import OutputDir

    cases = None
    if args.cases:
        cases = tuple(c.strip() for c in args.cases.split(",") if c.strip())
        known = TABLE1_CASES + TABLE2_CASES
        bad = [c for c in cases if c not in known]
        if bad or not cases:
            raise InputError(f"unknown case {bad[0] if bad else args.cases!r}; known: "
                             f"{', '.join(known)}", source="--cases")

    def progress(line: str) -> None:  # one line per stage, also when not on a terminal
        print(f"flexdyn slew-study: {line}", file=sys.stderr, flush=True)

    with OutputDir(args.out) as out:
        study = write_study(out, cases=cases, progress=progress)
    print(format_tables(study))
    return 0
