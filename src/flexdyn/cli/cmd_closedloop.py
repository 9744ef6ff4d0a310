"""``flexdyn eigenvalues | impulse | export-ss | sweep``: damped and controlled chains."""

from __future__ import annotations

import json
import sys

__all__ = ["register"]


def register(sub):
    p = sub.add_parser("eigenvalues", help="certified complex eigenvalues in a region")
    p.add_argument("model")
    p.add_argument("--region", required=True, metavar="RE_MIN:RE_MAX:IM_MIN:IM_MAX",
                   help="rectangle of the s-plane (1/s, rad/s)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_eigenvalues)

    p = sub.add_parser("impulse", help="impulse response by inverse FFT, with an error estimate")
    p.add_argument("model")
    p.add_argument("--input", required=True, metavar="STATION:V|M")
    p.add_argument("--output", required=True, metavar="STATION:w|psi|M|V")
    p.add_argument("--t-max", required=True, type=float, metavar="T", help="seconds")
    p.add_argument("--step", action="store_true", help="step response instead")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", metavar="FILE.png")
    p.set_defaults(func=_impulse)

    p = sub.add_parser("export-ss", help="modal state-space model (python-control) to a file")
    p.add_argument("model")
    p.add_argument("--modes", type=int, required=True, help="number of modes (pairs)")
    p.add_argument("--input", action="append", required=True, metavar="STATION:V|M")
    p.add_argument("--output", action="append", required=True, metavar="STATION:QTY")
    p.add_argument("file", help="output: .npz (A, B, C, D) or .json")
    p.set_defaults(func=_export_ss)

    p = sub.add_parser("sweep", help="eigenvalues against a model parameter (root locus)")
    p.add_argument("model")
    p.add_argument("--param", required=True, metavar="PATH=START:STOP:N",
                   help="e.g. elements[1].section.outer_radius=0.03:0.08:11")
    p.add_argument("--eigenvalues", required=True, metavar="RE_MIN:RE_MAX:IM_MIN:IM_MAX")
    p.add_argument("--workers", type=int, default=None, help="local processes (default: cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="dask.distributed scheduler address")
    p.add_argument("--out", metavar="DIR", help="write the root-locus figure and data here")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_sweep)


def _load(path):
    from flexdyn.model.files import load_model

    return load_model(path)


def _eigenvalues(args):
    from flexdyn.analysis.eigenvalues import eigenvalues, parse_region

    region = parse_region(args.region)
    chain = _load(args.model)
    res = eigenvalues(chain, region=region)
    print(json.dumps(res.to_dict()) if args.json else res.table())
    return 0


def _impulse(args):
    from flexdyn.analysis.impulse import impulse_response, step_response

    chain = _load(args.model)
    fn = step_response if args.step else impulse_response
    res = fn(chain, input=args.input, output=args.output, t_max=args.t_max)
    if args.plot:
        from flexdyn.plotting.tmm import save

        save(res.plot(), args.plot)
    if args.json:
        sys.stdout.write(json.dumps(res.to_dict()) + "\n")
    else:
        print(res.summary())
    return 0


def _export_ss(args):
    from flexdyn.analysis.modal_model import modal_model

    chain = _load(args.model)
    mm = modal_model(chain, inputs=args.input, outputs=args.output, modes=args.modes)
    mm.save(args.file)
    print(mm.summary())
    return 0


def _sweep(args):
    from flexdyn.analysis.eigenvalues import parse_region
    from flexdyn.analysis.sweep import parse_param, run_sweep

    path, values = parse_param(args.param)

    region = parse_region(args.eigenvalues, what="--eigenvalues")
    res = run_sweep(args.model, path=path, values=values, region=region,
                    workers=args.workers, scheduler=args.scheduler)
    if args.out:
        written = res.write(args.out)
        print(f"wrote {len(written)} files to {args.out}", file=sys.stderr)
    print(json.dumps(res.to_dict()) if args.json else res.table())
    return 0
