"""``flexdyn arm-study STUDY.yaml --out DIR``: eigenvalues, a slew and a feed-forward of one arm."""

from __future__ import annotations

__all__ = ["register"]


def register(sub):
    p = sub.add_parser("arm-study", help="one arm end to end: closed-loop eigenvalues, a "
                                         "minimum-time slew and a feed-forward, both verified "
                                         "on the exact arm (report and figures)")
    p.add_argument("study", help="study file (YAML), e.g. examples/book_arm_slew.yaml")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory: report.md, study.json, figures")
    p.set_defaults(func=_arm_study)


def _arm_study(args):
    from flexdyn.cases.arm_study import load_study, run_arm_study
    from flexdyn.io.output import OutputDir

    load_study(args.study)                  # input errors before any output is made
    with OutputDir(args.out) as out:
        res = run_arm_study(args.study, out=out)
    print(res["report"])
    print(f"wrote report.md, study.json and figures to {args.out}")
    return 0
