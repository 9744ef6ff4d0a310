"""``flexdyn eigenvalues | impulse | export-ss | sweep``: damped and controlled chains."""

from __future__ import annotations

import json
import sys

from flexdyn.cli.argtypes import PLOT_HELP, positive_float, positive_int

__all__ = ["register", "eigenvalue_table"]


def _scheduler(text):
    import argparse

    from flexdyn.analysis.sweep import check_scheduler_address
    from flexdyn.errors import InputError

    try:
        return check_scheduler_address(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(exc.message) from None


_MODEL = "model file (YAML; damped or controlled chains, see the README)"
_REGION = ("rectangle of the s-plane RE_MIN:RE_MAX:IM_MIN:IM_MAX, all in rad/s (a value "
           "may start with '-')")
_PROGRESS = "print one line per stage on stderr (for logs, CI and redirected output)"
_INPUT = ("unit load at a station (0 = left end, k = after element k, left, right): V (force) "
          "or M (couple) on straight arms; N, V, M on planar frames; N, Vy, Vz, T, My, Mz on "
          "spatial chains")
_OUTPUT = ("response at a station: w, psi, M, V on straight arms; u, w, psi, N, V, M on planar "
           "frames; u, v, w, tx, ty, tz, N, Vy, Vz, T, My, Mz on spatial chains")


def register(sub):
    from flexdyn.limits import MAX_MODAL_MODES

    p = sub.add_parser("eigenvalues", help="certified complex eigenvalues in a region",
                       description="Certified eigenvalues of a damped or controlled chain in a "
                                   "rectangle of the s-plane: the winding number on its boundary "
                                   "equals the number of eigenvalues returned.")
    p.add_argument("model", help=_MODEL)
    p.add_argument("--region", required=True, metavar="RE_MIN:RE_MAX:IM_MIN:IM_MAX",
                   help=_REGION)
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: eigenvalues [[re, im], ...] in rad/s, "
                        "winding_number, multiplicity, certificate")
    p.add_argument("--progress", action="store_true", help=_PROGRESS)
    p.set_defaults(func=_eigenvalues)

    p = sub.add_parser("impulse", help="impulse response by inverse FFT, with an error estimate",
                       description="Impulse (or step) response between two stations by inverse "
                                   "FFT of the exact frequency response on a shifted line, with "
                                   "an error estimate. Exit status 3 when the estimate is not "
                                   "trustworthy (UNSAFE).")
    p.add_argument("model", help=_MODEL)
    p.add_argument("--input", required=True, metavar="STATION:LOAD", help=_INPUT)
    p.add_argument("--output", required=True, metavar="STATION:QUANTITY", help=_OUTPUT)
    p.add_argument("--t-max", required=True, type=positive_float, metavar="T",
                   help="duration of the response in seconds (> 0)")
    p.add_argument("--step", action="store_true",
                   help="unit step response (units of H, e.g. m/N) instead of the unit "
                        "impulse response (units of H per second, e.g. m/(N s))")
    p.add_argument("--rtol", type=positive_float, default=1e-6, metavar="RTOL",
                   help="target error relative to the peak response (default 1e-6); a response "
                        "that cannot reach it with 2^20 frequencies is UNSAFE (exit 3)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: status, units, t, y, error, error_estimate, "
                        "...; on exit 3 the status and message only")
    p.add_argument("--plot", metavar="FILE", help=PLOT_HELP)
    p.add_argument("--progress", action="store_true", help=_PROGRESS)
    p.set_defaults(func=_impulse)

    p = sub.add_parser("export-ss", help="modal state-space model (python-control) to a file",
                       description="A real modal state-space model (A, B, C, D) of the chain "
                                   "between the given inputs and outputs, written to FILE.")
    p.add_argument("model", help=_MODEL)
    p.add_argument("--modes", type=positive_int(MAX_MODAL_MODES, "the modes of a modal model"),
                   required=True,
                   help=f"number of modes (complex-conjugate pairs count once; at most "
                        f"{MAX_MODAL_MODES})")
    p.add_argument("--input", action="append", required=True, metavar="STATION:LOAD",
                   help=_INPUT + "; repeat for several inputs")
    p.add_argument("--output", action="append", required=True, metavar="STATION:QUANTITY",
                   help=_OUTPUT + "; repeat for several outputs")
    p.add_argument("file", help="output file: .npz (arrays A, B, C, D, eigenvalues) or .json; "
                                "its folder must exist")
    p.set_defaults(func=_export_ss)

    p = sub.add_parser("sweep", help="eigenvalues against a model parameter (root locus)",
                       description="Certified eigenvalues in a region at every value of one "
                                   "model parameter, connected into root loci.")
    p.add_argument("model", help=_MODEL)
    p.add_argument("--param", required=True, metavar="PATH=START:STOP:N",
                   help="the model-file field to vary and its N values from START to STOP, "
                        "e.g. elements[1].section.outer_radius=0.03:0.08:11")
    p.add_argument("--eigenvalues", required=True, metavar="RE_MIN:RE_MAX:IM_MIN:IM_MAX",
                   help=_REGION)
    p.add_argument("--workers", type=positive_int(), default=None,
                   help="local worker processes (default: the machine's cores; 1 = none)")
    p.add_argument("--scheduler", type=_scheduler, metavar="ADDRESS",
                   help="run on a dask.distributed cluster instead: its scheduler address, "
                        "tcp://HOST:PORT")
    p.add_argument("--out", metavar="DIR",
                   help="also write root_locus.png and sweep.json into DIR (new, empty, or "
                        "written by flexdyn before)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: path, values, steps (eigenvalues per value), "
                        "loci")
    p.add_argument("--progress", action="store_true",
                   help="print one line per finished value on stderr")
    p.set_defaults(func=_sweep)


def _load(path):
    from flexdyn.model.files import load_model

    return load_model(path)


def eigenvalue_table(res) -> str:
    """The eigenvalues as a text table, every frequency in rad/s (and |s| also in Hz)."""
    import math

    lines = [f"{res.model_name}: {len(res.values)} eigenvalue(s) in Re [{res.region[0]:g}, "
             f"{res.region[1]:g}] x Im [{res.region[2]:g}, {res.region[3]:g}] rad/s; winding "
             f"number {res.winding_number}",
             f"{'Re s [rad/s]':>20} {'Im s [rad/s]':>20} {'|s| [rad/s]':>14} {'|s| [Hz]':>12} "
             f"{'zeta':>10} mult"]
    for v, m, z in zip(res.values, res.multiplicity, res.zeta):
        lines.append(f"{v.real:20.12g} {v.imag:20.12g} {abs(v):14.8g} "
                     f"{abs(v) / (2 * math.pi):12.6g} {z:10.5f} {m:4d}")
    lines.append(f"certified: {res.certificate}")
    return "\n".join(lines)


def _eigenvalues(args):
    from flexdyn.analysis.eigenvalues import eigenvalues, parse_region
    from flexdyn.progress import Stages

    stage = Stages("flexdyn eigenvalues", enabled=args.progress)
    region = parse_region(args.region)
    chain = _load(args.model)
    stage(f"model {chain.name} loaded ({chain.n_elements} elements)")
    stage("counting and isolating the eigenvalues in the region")
    res = eigenvalues(chain, region=region)
    stage(f"{len(res.values)} eigenvalue(s) certified")
    print(json.dumps(res.to_dict()) if args.json else eigenvalue_table(res))
    return 0


def _impulse(args):
    from flexdyn.analysis.impulse import impulse_response, step_response
    from flexdyn.errors import NumericalError
    from flexdyn.progress import Stages

    stage = Stages("flexdyn impulse", enabled=args.progress)
    _check_plot(args.plot)
    chain = _load(args.model)
    stage(f"model {chain.name} loaded ({chain.n_elements} elements)")
    fn = step_response if args.step else impulse_response
    res = fn(chain, input=args.input, output=args.output, t_max=args.t_max, rtol=args.rtol)
    stage(f"inverse FFT of {res.samples[0].size} frequencies up to {res.omega_max:.4g} rad/s")
    if res.unsafe:
        message = (f"the {res.kind} response is not trustworthy: {res.unsafe} (error estimate "
                   f"{res.error_estimate:.2e} {res.units})")
        if args.json:
            print(json.dumps({"status": "unsafe", "message": message, "kind": res.kind,
                              "label": res.label, "units": res.units,
                              "error_estimate": res.error_estimate,
                              "omega_max": res.omega_max}))
        raise NumericalError(message, status="unsafe",
                             advice="a shorter --t-max or a larger --rtol may help")
    if args.plot:
        from flexdyn.plotting.tmm import save

        save(res.plot(), args.plot)
    if args.json:
        sys.stdout.write(json.dumps({"status": "ok", "model": res.model_name,
                                     "label": res.label, "units": res.units,
                                     **res.to_dict()}) + "\n")
    else:
        print(res.summary())
    return 0


def _check_plot(path):
    from flexdyn.io.output import check_output_file
    from flexdyn.plotting import FIGURE_SUFFIXES

    if path:
        check_output_file(path, item="--plot", suffixes=FIGURE_SUFFIXES)


def _export_ss(args):
    from flexdyn.analysis.modal_model import modal_model
    from flexdyn.io.output import check_output_file

    check_output_file(args.file, item="FILE", suffixes=(".npz", ".json"))
    chain = _load(args.model)
    mm = modal_model(chain, inputs=args.input, outputs=args.output, modes=args.modes)
    mm.save(args.file)
    print(mm.summary())
    return 0


def _sweep(args):
    from flexdyn.analysis.eigenvalues import parse_region
    from flexdyn.analysis.sweep import parse_param, run_sweep
    from flexdyn.io.output import OutputDir

    path, values = parse_param(args.param)

    region = parse_region(args.eigenvalues, what="--eigenvalues")
    if args.out is None:
        res = run_sweep(args.model, path=path, values=values, region=region,
                        workers=args.workers, scheduler=args.scheduler,
                        progress_lines=args.progress)
    else:
        with OutputDir(args.out) as od:      # checked and locked before the work
            res = run_sweep(args.model, path=path, values=values, region=region,
                            workers=args.workers, scheduler=args.scheduler,
                            progress_lines=args.progress)
            written = res.write(od)
        print(f"wrote {len(written)} files to {args.out}", file=sys.stderr)
    print(json.dumps(res.to_dict()) if args.json else res.table())
    return 0
