"""``flexdyn feedforward CONFIG.yaml --out DIR [--json]``: the flexible-link feed-forward study.

Writes into DIR (atomically: nothing half-written on error) ``report.txt``,
``metrics.csv``, ``results.json`` and the figures ``tracking.png`` (like the paper's
Fig. 4), ``methods.png``, ``validation.png`` (Fig. 2), ``zeros.png``,
``convergence.png``. Prints the report, or with ``--json`` one JSON object per run
(``method``, ``feedback``: the loop or null) with ``rms_error``, ``peak_error``,
``pre_action_s``, ``peak_torque``, ``stable`` and ``spectral_radius`` of its loop, and
``usable``/``warning``.
"""

from __future__ import annotations

import json

__all__ = ["register"]


def register(sub):
    p = sub.add_parser("feedforward", help="flexible-link feed-forward study (Macchelli & "
                                           "Melchiorri): modal model, steering along zeros, peers",
                       description="The feed-forward study of a rotating Timoshenko link "
                                   "(Macchelli & Melchiorri): modal model, steering along zeros "
                                   "and its peers, simulated on a finite-element prototype; "
                                   "writes a report, metrics and figures.")
    p.add_argument("config", help="configuration file (YAML), e.g. examples/macchelli_link.yaml; "
                                  "see docs/feedforward.md")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="folder for report.txt, metrics.csv, results.json and the figures: new, "
                        "empty, or written by flexdyn before")
    p.add_argument("--json", action="store_true",
                   help="print the metrics of every run as one JSON list instead of the report")
    p.set_defaults(func=_feedforward)


def _metrics_csv(study) -> str:
    rows = ["method,loop,stable,spectral_radius,rms_error_m,peak_error_m,pre_action_s,"
            "peak_torque_Nm,final_error_m,usable"]
    for m in study.metrics:
        rows.append(f"{m.method},{m.loop or 'open'},"
                    f"{'' if m.stable is None else int(m.stable)},"
                    f"{'' if m.loop is None else f'{m.spectral_radius:.10g}'},"
                    f"{m.rms_error:.10g},{m.peak_error:.10g},"
                    f"{m.pre_action_s:.6g},{m.peak_torque:.10g},{m.final_error:.10g},"
                    f"{int(m.usable)}")
    return "\n".join(rows) + "\n"


def _feedforward(args):
    from flexdyn.feedforward.config import load_config, settings_from_config

    cfg = load_config(args.config)
    settings = settings_from_config(cfg, source=args.config)
    from flexdyn.feedforward.study import run_study
    from flexdyn.io.output import OutputDir

    with OutputDir(args.out) as out:
        study = run_study(settings=settings, source=args.config)
        report = study.table()
        out.write_text("report.txt", report + "\n")
        out.write_text("metrics.csv", _metrics_csv(study))
        out.write_json("results.json", study.to_dict())
        from flexdyn.plotting.feedforward import save

        for name, fig in study.plot().items():
            save(fig, out.path / f"{name}.png")
    if args.json:
        print(json.dumps([m.to_dict() for m in study.metrics]))
    else:
        print(report)
        print(f"wrote report.txt, metrics.csv, results.json and figures to {args.out}")
    return 0
