"""``flexdyn frequencies | frf | modes | run``: transfer-matrix analyses of chain models."""

from __future__ import annotations

import json
import sys

__all__ = ["register"]


def _positive_int(text):
    import argparse

    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return v


def _positive_float(text):
    import argparse
    import math

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return v


def register(sub):
    p = sub.add_parser("frequencies", help="certified undamped natural frequencies")
    p.add_argument("model", help="model file (YAML)")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--count", type=_positive_int, help="number of nonzero frequencies")
    g.add_argument("--omega-max", type=_positive_float, help="all frequencies below (rad/s)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_frequencies)

    p = sub.add_parser("frf", help="frequency response between two stations")
    p.add_argument("model")
    p.add_argument("--input", required=True, metavar="STATION:V|M",
                   help="unit harmonic force (V) or couple (M) at a station (0..n, left, right)")
    p.add_argument("--output", required=True, metavar="STATION:w|psi|M|V")
    p.add_argument("--omega", required=True, metavar="MIN:MAX:POINTS",
                   help="frequency grid in rad/s")
    p.add_argument("--log", action="store_true", help="logarithmic grid")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--json", action="store_true")
    fmt.add_argument("--csv", action="store_true")
    p.add_argument("--plot", metavar="FILE.png", help="also draw a Bode plot")
    p.set_defaults(func=_frf)

    p = sub.add_parser("modes", help="mode shape of one mode along the arm")
    p.add_argument("model")
    p.add_argument("--mode", type=_positive_int, required=True, help="mode number (1 = lowest)")
    p.add_argument("--points", type=_positive_int, default=21, help="points per member")
    p.add_argument("--normalize", choices=("max", "mass"), default="max")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", metavar="FILE.png", help="also draw the mode")
    p.set_defaults(func=_modes)

    p = sub.add_parser("run", help="the model's analyses: figures, data and a report")
    p.add_argument("model")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.set_defaults(func=_run)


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
    from flexdyn.analysis.frf import frequency_response, omega_grid

    chain = _load(args.model)
    omega = omega_grid(args.omega, log=args.log)
    res = frequency_response(chain, input=args.input, output=args.output, omega=omega)
    if args.plot:
        from flexdyn.plotting.tmm import save

        save(res.plot("bode"), args.plot)
    if args.json:
        sys.stdout.write(json.dumps(res.to_dict()) + "\n")
    elif args.csv:
        sys.stdout.write(res.to_csv())
    else:
        lines = [f"# {res.model_name}: {res.label} [{res.units}]",
                 f"{'omega [rad/s]':>16} {'Re H':>14} {'Im H':>14} {'|H|':>12} {'phase [deg]':>11}"]
        for w, h, ph in zip(res.omega, res.response, res.phase_deg):
            lines.append(f"{w:16.8g} {h.real:14.6e} {h.imag:14.6e} {abs(h):12.5e} {ph:11.2f}")
        sys.stdout.write("\n".join(lines) + "\n")
    return 0


def _modes(args):
    from flexdyn.analysis.modes import mode_shapes

    chain = _load(args.model)
    res = mode_shapes(chain, modes=[args.mode], points=args.points, normalize=args.normalize)
    m = res[0]
    if args.plot:
        from flexdyn.plotting.tmm import save

        save(res.plot(quantities=("w", "psi", "M", "V")), args.plot)
    if args.json:
        print(json.dumps(m.to_dict()))
        return 0
    print(f"# {chain.name}: mode {m.number}, omega = {m.omega:.15g} rad/s "
          f"({m.omega / 6.283185307179586:.10g} Hz), normalized: {m.normalization}; "
          f"Rayleigh check {m.rayleigh_error:.1e}")
    print(f"{'x [m]':>12} {'elem':>4} {'w':>14} {'psi':>14} {'M':>14} {'V':>14}")
    for row in zip(m.x, m.element, m.w, m.psi, m.M, m.V):
        print(f"{row[0]:12.6g} {row[1]:4d} {row[2]:14.6e} {row[3]:14.6e} {row[4]:14.6e} "
              f"{row[5]:14.6e}")
    return 0


def _run(args):
    from flexdyn.jobs import run_model

    chain = _load(args.model)
    written = run_model(chain, out=args.out)
    print(f"wrote {len(written)} files to {args.out}: " + ", ".join(p.name for p in written))
    return 0
