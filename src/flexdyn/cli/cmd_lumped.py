"""``flexdyn lumped MODEL.yaml``: natural frequencies, damping, modes and FRF plots."""

from __future__ import annotations

import json
import sys

__all__ = ["register"]


_MIN_POINTS = 10


def _points(text):
    import argparse

    from flexdyn.limits import MAX_LUMPED_POINTS, limit_message

    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if v < _MIN_POINTS:
        raise argparse.ArgumentTypeError(f"must be at least {_MIN_POINTS}, got {v}")
    if v > MAX_LUMPED_POINTS:
        raise argparse.ArgumentTypeError(limit_message(
            v, limit=MAX_LUMPED_POINTS, what="the frequency points of the receptance figure"))
    return v


def register(subparsers) -> None:
    """Add the ``lumped`` subcommand."""
    from flexdyn.limits import MAX_LUMPED_POINTS

    p = subparsers.add_parser(
        "lumped", help="modal analysis and FRFs of an M-C-K model file",
        description="Natural frequencies (rad/s), damping ratios and mass-normalized modes "
                    "of M q'' + C q' + K q = B u from a YAML model "
                    "({M: [[...]], C: [[...]], K: [[...]], B: [[...]]} or {chain: {...}}); "
                    "writes receptance and mode-shape figures.")
    p.add_argument("model", help="M-C-K model file (YAML; see docs/lumped.md)")
    p.add_argument("--json", action="store_true",
                   help='print {"omega": [...], "eigenvalues": [[re, im], ...], "zeta": [...]} '
                        "only (no figures unless --out is given)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="folder for frf.png, modes.png and modal.json (default "
                        "out/lumped-NAME): new, empty, or written by flexdyn before")
    p.add_argument("--no-plot", action="store_true", help="do not write figures")
    p.add_argument("--points", type=_points, default=1500,
                   help=f"frequency points of the receptance figure (default 1500; "
                        f"{_MIN_POINTS} to {MAX_LUMPED_POINTS})")
    p.set_defaults(func=_run)


def _grid(modal, points: int):
    import numpy as np

    w = modal.omega[np.isfinite(modal.omega) & (modal.omega > 0)]
    lo, hi = (0.1 * w.min(), 3.0 * w.max()) if w.size else (0.01, 10.0)
    grid = np.logspace(np.log10(lo), np.log10(hi), max(points, 10))
    if modal.system.is_undamped and w.size:
        near = np.min(np.abs(grid[:, None] / w[None, :] - 1.0), axis=1) < 1e-6
        grid = grid[~near]
    return grid


def _run(args) -> int:
    from flexdyn.io.output import OutputDir
    from flexdyn.lumped.modal import modal_analysis
    from flexdyn.lumped.model_file import load_mck

    system = load_mck(args.model)
    want_plot = not args.no_plot and (not args.json or args.out is not None)
    target = args.out or f"out/lumped-{_slug(system.name)}"
    if want_plot:
        OutputDir(target)       # checks the folder before the work
    modal = modal_analysis(system)
    doc = modal.to_dict()
    if args.json:
        print(json.dumps(doc))
    else:
        _print_report(system, modal)
    if want_plot:
        from flexdyn.lumped.response import frf

        result = frf(system, omega=_grid(modal, args.points), modal=modal)
        with OutputDir(target) as out:
            fig = result.plot()
            fig.savefig(out.path / "frf.png", dpi=120)
            fig2 = modal.plot()
            fig2.savefig(out.path / "modes.png", dpi=120)
            out.write_json("modal.json", doc)
            import matplotlib.pyplot as plt

            plt.close("all")
        if not args.json:
            print(f"figures: {target}/frf.png, {target}/modes.png; data: {target}/modal.json")
    sys.stdout.flush()
    return 0


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "-" for c in name).strip("-") or "model"


def _print_report(system, modal) -> None:
    import numpy as np

    kind = ("undamped" if system.is_undamped else
            "proportional (Caughey) damping" if modal.proportional else
            "non-proportional damping (damping ratios from complex modes)")
    print(f"{system.name}: {system.n} DOF, {system.n_inputs} input(s), {kind}")
    print(f"{'mode':>4}  {'omega [rad/s]':>14}  {'f [Hz]':>11}  {'zeta':>11}  eigenvalues")
    for i in range(modal.n):
        w, z = modal.omega[i], modal.zeta[i]
        lam = modal.eigenvalues[2 * i: 2 * i + 2]
        ws = "divergent" if not np.isfinite(w) else f"{w:.6g}"
        fs = "" if not np.isfinite(w) else f"{w / (2 * np.pi):.6g}"
        zs = "-" if not np.isfinite(z) else f"{z:.6g}"
        tag = " (rigid)" if modal.rigid[i] else ""
        ls = ", ".join(f"{v.real:.6g}{v.imag:+.6g}j" for v in lam)
        print(f"{i + 1:>4}  {ws:>14}  {fs:>11}  {zs:>11}  {ls}{tag}")
    print("mode shapes (mass-normalized columns):")
    header = " ".join(f"{'mode' + str(i + 1):>10}" for i in range(modal.n))
    width = max(len(d) for d in system.dofs)
    print(f"{'':>{width}} {header}")
    V = modal.modes.copy()
    V[np.abs(V) < 1e-12 * np.abs(V).max(axis=0, keepdims=True)] = 0.0  # rounding noise
    for r, dof in enumerate(system.dofs):
        print(f"{dof:>{width}} " + " ".join(f"{v:>10.5g}" for v in V[r]))
