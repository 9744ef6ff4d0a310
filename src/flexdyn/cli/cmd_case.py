"""``flexdyn case NAME``: reproduce a worked case of Gans (2015), print numbers, write figures."""

from __future__ import annotations

__all__ = ["register"]


def register(subparsers) -> None:
    """Add the ``case`` subcommand."""
    p = subparsers.add_parser(
        "case", help="run a worked textbook case (Gans 2015) and write its figures",
        description="Reproduce a worked case of Gans (2015), Mechanical Systems: print the "
                    "key numbers and write figures (PNG) and numbers (JSON).")
    p.add_argument("name", nargs="?", help="case name (see --list)")
    p.add_argument("--list", action="store_true", help="list the available cases")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="folder for the figures and numbers.json (default out/case-NAME): new, "
                        "empty, or written by flexdyn before")
    p.add_argument("--no-plot", action="store_true", help="print numbers only")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from flexdyn.errors import InputError

    if args.list:
        from flexdyn.cases.gans import CASES

        width = max(len(n) for n in CASES)
        for name, (_, _, desc) in CASES.items():
            print(f"{name:<{width}}  {desc}")
        return 0
    if not args.name:
        raise InputError("give a case name or --list", item="case")
    from flexdyn.cases.gans import CASES, run_case
    from flexdyn.io.output import OutputDir

    if args.name in CASES and not args.no_plot:
        OutputDir(args.out or f"out/case-{args.name}")    # checks the folder before the work
    result = run_case(args.name)
    print(result.report())
    if not args.no_plot:
        from flexdyn.io.output import OutputDir
        from flexdyn.plotting import pyplot

        pyplot()  # select a headless backend before any figure is made
        target = args.out or f"out/case-{args.name}"
        with OutputDir(target) as out:
            paths = result.plot(out.path)
            out.write_json("numbers.json", result.to_dict())
        names = ", ".join(p.name for p in paths)
        print(f"figures: {target}/ ({names}); numbers: {target}/numbers.json")
    return 0
