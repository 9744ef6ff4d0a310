"""``flexdyn frequencies | frf | modes | run``: transfer-matrix analyses of chain models.

Limits on the numbers a user types (``--count``, ``--mode``, ``--points``, ``--omega``)
are checked by the argument parser, before any work (:mod:`flexdyn.limits`)."""

from __future__ import annotations

import json
import sys

from flexdyn.cli.argtypes import PLOT_HELP, positive_float, positive_int

__all__ = ["register"]


_MODEL_HELP = "model file (YAML; see the README's tour)"
_JSON_HELP = "print one JSON object on stdout instead of the table"


def register(sub):
    from flexdyn.limits import MAX_FREQUENCIES, MAX_MODE, MAX_POINTS_PER_MEMBER

    p = sub.add_parser("frequencies", help="certified undamped natural frequencies",
                       description="Certified undamped natural frequencies (rad/s and Hz) of a "
                                   "chain model: the Wittrick-Williams count proves that none is "
                                   "missed below the bound.")
    p.add_argument("model", help=_MODEL_HELP)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--count", type=positive_int(MAX_FREQUENCIES, "the number of frequencies"),
                   help=f"number of lowest nonzero frequencies (1..{MAX_FREQUENCIES})")
    g.add_argument("--omega-max", type=positive_float, metavar="OMEGA",
                   help="all frequencies below OMEGA (rad/s)")
    p.add_argument("--json", action="store_true",
                   help=_JSON_HELP + ": omega, hz, lower, upper, multiplicity, certificate")
    p.set_defaults(func=_frequencies)

    p = sub.add_parser("frf", help="frequency response between two stations",
                       description="Exact frequency response H(i omega) of one state variable "
                                   "to a unit harmonic load (no modal truncation). Stations: 0 "
                                   "is the left end, k is just after element k, 'left' and "
                                   "'right' the ends.")
    p.add_argument("model", help=_MODEL_HELP)
    p.add_argument("--input", required=True, metavar="STATION:LOAD",
                   help="unit harmonic load at a station: V (force) or M (couple) for straight "
                        "arms; N, V, M on planar frames; N, Vy, Vz, T, My, Mz on spatial chains")
    p.add_argument("--output", required=True, metavar="STATION:QUANTITY",
                   help="response at a station: w, psi, M, V for straight arms; u, w, psi, N, V, "
                        "M on planar frames; u, v, w, tx, ty, tz, N, Vy, Vz, T, My, Mz on "
                        "spatial chains")
    p.add_argument("--omega", required=True, metavar="MIN:MAX:POINTS",
                   help="frequency grid in rad/s (at most 100000 points), or one frequency "
                        "OMEGA")
    p.add_argument("--log", action="store_true", help="logarithmic grid (default: linear)")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--json", action="store_true",
                     help=_JSON_HELP + ": model, transfer_function, units, omega, re, im")
    fmt.add_argument("--csv", action="store_true",
                     help="print CSV (a first comment line names H and its units)")
    p.add_argument("--plot", metavar="FILE", help=PLOT_HELP + "; a Bode plot")
    p.set_defaults(func=_frf)

    p = sub.add_parser("modes", help="mode shape of one mode along the arm",
                       description="Mode shape of one undamped mode, sampled along the chain, "
                                   "with its certified frequency and a Rayleigh-quotient check.")
    p.add_argument("model", help=_MODEL_HELP)
    p.add_argument("--mode", type=positive_int(MAX_MODE, "the mode number"), required=True,
                   help=f"mode number (1 = lowest nonzero frequency; at most {MAX_MODE})")
    p.add_argument("--points", type=positive_int(MAX_POINTS_PER_MEMBER, "the points per member"),
                   default=21,
                   help=f"points per member, both ends included (default 21, at most "
                        f"{MAX_POINTS_PER_MEMBER})")
    p.add_argument("--normalize", choices=("max", "mass"), default="max",
                   help="scale the shape to max |w| = 1 m (max, default) or to unit modal "
                        "mass, 1 kg (mass)")
    p.add_argument("--json", action="store_true",
                   help=_JSON_HELP + ": x, the state along the arm, omega, verification")
    p.add_argument("--plot", metavar="FILE", help=PLOT_HELP)
    p.set_defaults(func=_modes)

    p = sub.add_parser("run", help="the model's analyses: figures, data and a report",
                       description="Run the analyses of the model's 'analyses:' section (or the "
                                   "defaults) and write figures, CSV/JSON data and report.md.")
    p.add_argument("model", help=_MODEL_HELP)
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder: new, empty, or written by flexdyn before (then "
                        "replaced as a whole); any other folder is refused")
    p.set_defaults(func=_run)


def _check_plot(path):
    from flexdyn.io.output import check_output_file
    from flexdyn.plotting import FIGURE_SUFFIXES

    if path:
        check_output_file(path, item="--plot", suffixes=FIGURE_SUFFIXES)


def _load(path):
    from flexdyn.model.files import load_model

    return load_model(path)


def _frequencies(args):
    from flexdyn.analysis.frequencies import natural_frequencies

    chain = _load(args.model)
    res = natural_frequencies(chain, count=args.count, omega_max=args.omega_max)
    if args.json:
        print(json.dumps(res.to_dict()))
    else:
        print(res.table())
    return 0


def _frf(args):
    import numpy as np

    from flexdyn.analysis.frf import frequency_response, omega_grid

    _check_plot(args.plot)
    omega = omega_grid(args.omega, log=args.log)
    chain = _load(args.model)
    res = frequency_response(chain, input=args.input, output=args.output, omega=omega)
    bad = ~np.isfinite(res.response)
    if bad.any():
        from flexdyn.errors import NumericalError

        message = (f"the response is not a finite number at {int(bad.sum())} of {bad.size} "
                   f"frequencies (from omega = {res.omega[bad][0]:.4g} rad/s)")
        if args.json:
            print(json.dumps({"status": "overflow", "message": message, **res.describe()}))
        raise NumericalError(message, status="overflow",
                             advice="use a lower --omega maximum")
    if args.plot:
        from flexdyn.plotting.tmm import save

        save(res.plot("bode"), args.plot)
    if args.json:
        sys.stdout.write(json.dumps({**res.describe(), **res.to_dict()}) + "\n")
    elif args.csv:
        sys.stdout.write(res.to_csv())
    else:
        lines = [f"# {res.model_name}: {res.label} [{res.units}]",
                 f"{'omega [rad/s]':>16} {'Re H':>14} {'Im H':>14} {'|H|':>12} {'phase [deg]':>11}"]
        for w, h, ph in zip(res.omega, res.response, res.phase_deg):
            lines.append(f"{w:16.8g} {h.real:14.6e} {h.imag:14.6e} {abs(h):12.5e} {ph:11.2f}")
        sys.stdout.write("\n".join(lines) + "\n")
    return 0


def _is_structure(model):
    from flexdyn.model.structure import Structure

    return isinstance(model, Structure)


def _structure_modes(structure, args):
    from flexdyn.analysis.structure import structure_modes

    res = structure_modes(structure, count=args.mode)
    m = res[args.mode - 1]
    if args.plot:
        from flexdyn.plotting.tmm import save

        save(res.plot(modes=[args.mode]), args.plot)
    if args.json:
        print(json.dumps(m.to_dict()))
        return 0
    K = structure.kind
    print(f"# {structure.name}: mode {m.number}, omega = {m.omega:.15g} rad/s "
          f"({m.omega / 6.283185307179586:.10g} Hz), node displacements (global), max "
          f"translation 1; shape check {m.residual:.1e}")
    print(f"{'node':>12} " + " ".join(f"{q:>14}" for q in K.dofs))
    for name, u in zip(m.node_names, m.nodes):
        print(f"{name:>12} " + " ".join(f"{v:14.6e}" for v in u))
    return 0


def _modes(args):
    from flexdyn.analysis.modes import mode_shapes
    from flexdyn.conventions import STATE_UNITS

    _check_plot(args.plot)
    chain = _load(args.model)
    if _is_structure(chain):
        return _structure_modes(chain, args)
    res = mode_shapes(chain, modes=[args.mode], points=args.points, normalize=args.normalize)
    m = res[0]
    if args.plot:
        from flexdyn.plotting.tmm import save

        save(res.plot(quantities=("w", "psi", "M", "V")), args.plot)
    if args.json:
        print(json.dumps(m.to_dict()))
        return 0
    if m.state is not None:
        names, columns = tuple(m.state_names), [m.state[:, j] for j in range(m.state.shape[1])]
    else:
        names, columns = ("w", "psi", "M", "V"), [m.w, m.psi, m.M, m.V]
    scale = ("max |w| = 1 m" if m.normalization == "max" else "unit modal mass (1 kg)")
    print(f"# {chain.name}: mode {m.number}, omega = {m.omega:.15g} rad/s "
          f"({m.omega / 6.283185307179586:.10g} Hz), normalized to {scale}; "
          f"Rayleigh check {m.rayleigh_error:.1e}")
    heads = [f"{n} [{STATE_UNITS.get(n, '-')}]" for n in names]
    print(f"{'x [m]':>12} {'elem':>4} " + " ".join(f"{h:>14}" for h in heads))
    for i in range(m.x.size):
        print(f"{m.x[i]:12.6g} {m.element[i]:4d} "
              + " ".join(f"{c[i]:14.6e}" for c in columns))
    return 0


def _run(args):
    from flexdyn.io.output import OutputDir
    from flexdyn.jobs import run_model

    OutputDir(args.out)     # checks the folder before the model and the work
    chain = _load(args.model)
    written = run_model(chain, out=args.out)
    print(f"wrote {len(written)} files to {args.out}: " + ", ".join(p.name for p in written))
    return 0
