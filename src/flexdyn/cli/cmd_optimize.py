"""``flexdyn optimize``: design optimization with certified constraints (docs/optimize.md).

Exit status 0 for an optimal, re-checked design (``DIR/optimal.yaml`` written); 3 for an
infeasible study (the most violated requirement named), a solver that did not converge
or an optimum that failed its re-check -- with ``--json`` the same JSON form on stdout,
and no design written.
"""

from __future__ import annotations

import json
import sys

__all__ = ["register"]


def register(sub):
    p = sub.add_parser("optimize", help="lightest design meeting certified requirements "
                                        "(study file; docs/optimize.md)")
    p.add_argument("study", help="study file (YAML)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="optimal.yaml, report.md, convergence and comparison figures")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--method", choices=("slsqp", "trust-constr", "ipopt"),
                   help="override the study's solver")
    p.add_argument("--max-iterations", type=int, metavar="N", help="override the study's")
    p.add_argument("--quiet", action="store_true", help="no per-iteration progress")
    p.add_argument("--no-report", action="store_true",
                   help="skip report.md and its figures (and the baseline comparison)")
    p.add_argument("--pareto", metavar="PATH=START:STOP:N",
                   help="solve the study for each value of a study field, e.g. "
                        "'constraints[0].min=200:400:5' (a Pareto front)")
    p.add_argument("--workers", type=int, default=None,
                   help="local processes for --pareto and the baseline comparison")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="dask.distributed scheduler for --pareto")
    p.set_defaults(func=_optimize)


def _overrides(args):
    kw = {}
    if args.method:
        kw["method"] = args.method
    if args.max_iterations is not None:
        from flexdyn.errors import InputError

        if args.max_iterations < 1:
            raise InputError(f"must be >= 1 (got {args.max_iterations})",
                             item="--max-iterations")
        kw["max_iterations"] = args.max_iterations
    return kw


def _pareto(args):
    from flexdyn.analysis.sweep import parse_param
    from flexdyn.optimize.pareto import pareto_front

    try:
        path, values = parse_param(args.pareto)
    except Exception as exc:  # InputError: re-label the item
        from flexdyn.errors import InputError

        raise InputError(getattr(exc, "message", str(exc)), item="--pareto") from None
    front = pareto_front(args.study, path=path, values=values, workers=args.workers,
                         scheduler=args.scheduler)
    front.write(args.out)
    print(f"wrote the Pareto front to {args.out}", file=sys.stderr)
    print(json.dumps(front.to_dict()) if args.json else front.table())
    return 0


def _optimize(args):
    from flexdyn.optimize.solver import optimize, stderr_progress
    from flexdyn.optimize.spec import load_study

    if args.pareto:
        return _pareto(args)
    study = load_study(args.study)
    kw = _overrides(args)
    if kw:
        study = study.with_changes(**kw)
    res = optimize(study, progress=None if args.quiet else stderr_progress)
    if res.status == "optimal":
        res.write(args.out, report=not args.no_report, workers=args.workers)
        print(f"wrote {args.out}/optimal.yaml and the report", file=sys.stderr)
    else:
        print(f"flexdyn optimize: numerical trouble: {res.status}: {res.message}",
              file=sys.stderr)
    print(json.dumps(res.to_dict()) if args.json else res.table())
    return 0 if res.status == "optimal" else 3
