"""One arm, every capability: closed-loop eigenvalues, a minimum-time slew verified on the
exact arm, and a feed-forward with stable feedback on the exact arm (issue 11, item 6).

A study file names a model file and has up to three sections::

    name: book_arm_study
    model: book_arm_controlled.yaml          # relative to this file
    eigenvalues: {region: "-400:10:-1.3:3000"}
    slew:                                    # a slew problem on the model's arm
      input: joint                           # dynamics: {type: chain} implied
      modes: 3
      outputs: {hub: joint, tip: "right:w"}
      final: {rest: true, outputs: {hub: 1.5707963267948966}}
      controls: {lower: [-1500], upper: [1500]}
      path_constraints: [{on: elastic, name: tip, lower: -4.0e-4, upper: 4.0e-4}]
    feedforward:                             # a feed-forward configuration without arm.model
      arm: {input: joint, output: "right:w"}
      reference: {kind: polynomial, smoothness: 3, distance: 1.8, duration: 0.6}
      design: {n_modes: 3, sampling_time: 0.001}

``slew`` takes the fields of :mod:`flexdyn.slew.arm_spec` (``input``, ``modes``,
``static_correction``, ``damping`` at the top instead of under ``dynamics``),
``feedforward`` those of :mod:`flexdyn.feedforward.config`. :func:`run_arm_study` writes
``report.md`` (with the exact-arm verification numbers), ``study.json`` and the figures.
"""

from __future__ import annotations

from pathlib import Path

from flexdyn.errors import InputError

__all__ = ["run_arm_study", "load_study"]

_SLEW_DYNAMICS = ("input", "modes", "static_correction", "damping")


def load_study(path) -> dict:
    """Read and check the top level of a study file (sections are checked when run)."""
    from flexdyn.io.yamlio import load_yaml

    source = str(path)
    data = load_yaml(path)
    if not isinstance(data, dict):
        raise InputError("must be a mapping with model, eigenvalues, slew, feedforward",
                         source=source)
    extra = set(data) - {"name", "description", "model", "eigenvalues", "slew", "feedforward"}
    if extra:
        raise InputError(f"unknown field {sorted(extra)[0]!r} (allowed: description, "
                         "eigenvalues, feedforward, model, name, slew)", source=source)
    if not isinstance(data.get("model"), str):
        raise InputError("is required (a model file relative to this file)", source=source,
                         item="model")
    model = Path(data["model"])
    model = model if model.is_absolute() else Path(source).parent / model
    if not model.is_file():
        raise InputError(f"model file {data['model']!r} not found", source=source,
                         item="model")
    return dict(data, model_path=str(model.resolve()))


def _eigenvalues(study, chain, source):
    from flexdyn.analysis.eigenvalues import eigenvalues

    spec = study.get("eigenvalues")
    if spec is None:
        return None
    if not isinstance(spec, dict) or set(spec) != {"region"}:
        raise InputError("expected {region: RE_MIN:RE_MAX:IM_MIN:IM_MAX}", source=source,
                         item="eigenvalues")
    try:
        region = tuple(float(x) for x in str(spec["region"]).split(":"))
    except ValueError:
        region = ()
    if len(region) != 4 or not (region[0] < region[1] and region[2] < region[3]):
        raise InputError(f"expected RE_MIN:RE_MAX:IM_MIN:IM_MAX with an area, got "
                         f"{spec['region']!r}", source=source, item="eigenvalues",
                         field="region")
    return eigenvalues(chain, region=region)


def _slew(study, source):
    from flexdyn.slew import solve
    from flexdyn.slew.arm_spec import arm_problem_from_dict

    spec = study.get("slew")
    if spec is None:
        return None, None
    if not isinstance(spec, dict):
        raise InputError("must be a mapping (a slew problem)", source=source, item="slew")
    body = {k: v for k, v in spec.items() if k not in _SLEW_DYNAMICS}
    dyn = {"type": "chain", "model": study["model_path"],
           **{k: spec[k] for k in _SLEW_DYNAMICS if k in spec}}
    body.setdefault("name", f"{study.get('name', 'study')}: slew")
    prob, method = arm_problem_from_dict(dict(body, dynamics=dyn), source=f"{source}: slew")
    return prob, solve(prob, method=method)


def _feedforward(study, source):
    from flexdyn.feedforward.config import _to_input_error, settings_from_config
    from flexdyn.feedforward.config import FeedforwardConfig
    from flexdyn.feedforward.study import run_study

    spec = study.get("feedforward")
    if spec is None:
        return None
    if not isinstance(spec, dict) or not isinstance(spec.get("arm"), dict):
        raise InputError("must be a mapping with arm: {input, output}", source=source,
                         item="feedforward")
    cfg = dict(spec, arm=dict(spec["arm"], model=study["model_path"]))
    cfg.setdefault("name", f"{study.get('name', 'study')}: feed-forward")
    from pydantic import ValidationError

    try:
        parsed = FeedforwardConfig.model_validate(cfg)
    except ValidationError as exc:
        raise _to_input_error(exc, f"{source}: feedforward") from None
    settings = settings_from_config(parsed, source=f"{source}: feedforward")
    return run_study(settings=settings, source=f"{source}: feedforward")


def _report(study, ev, prob, sol, ff) -> str:
    lines = [f"# {study.get('name', 'arm study')}", ""]
    if study.get("description"):
        lines += [study["description"], ""]
    lines += [f"Model: `{Path(study['model_path']).name}`.", ""]
    if ev is not None:
        lines += ["## Closed-loop eigenvalues (certified)", "", "```", ev.table(), "```", ""]
    if sol is not None:
        v = sol.verification
        lines += ["## Minimum-time slew, verified on the exact arm", "",
                  f"t_final = {sol.t_final:.9g} s, status `{sol.status}` (design model: "
                  f"final error {v.final_error_rel:.2e}, path violation "
                  f"{v.path_violation_rel:.2e}).", "", "```", *sol.arm.lines(), "```", "",
                  "The exact arm is the transfer-matrix model with every mode and its "
                  "damping (inverse FFT of the exact frequency response, error estimate per "
                  "output); the design model keeps the modes listed above.", ""]
    if ff is not None:
        lines += ["## Feed-forward (steering along zeros) with feedback, on the exact arm",
                  "", "```", ff.table(), "```", ""]
    return "\n".join(lines)


def run_arm_study(path, *, out) -> dict:
    """Run a study file into the output directory ``out`` (an :class:`OutputDir`)."""
    from flexdyn.model.files import load_model
    from flexdyn.plotting import pyplot

    source = str(path)
    study = load_study(path)
    chain = load_model(study["model_path"])
    ev = _eigenvalues(study, chain, source)
    prob, sol = _slew(study, source)
    ff = _feedforward(study, source)
    summary = {"name": study.get("name"), "model": Path(study["model_path"]).name}
    if ev is not None:
        summary["eigenvalues"] = ev.to_dict()
        fig = ev.plot()
        fig.savefig(out.path / "eigenvalues.png", dpi=120, bbox_inches="tight")
        pyplot().close(fig)
    if sol is not None:
        summary["slew"] = sol.summary()
        sol.plot(path=out.path / "slew.png")
    if ff is not None:
        summary["feedforward"] = ff.to_dict()
        from flexdyn.plotting.feedforward import save

        for name, fig in ff.plot().items():
            save(fig, out.path / f"feedforward_{name}.png")
    out.write_text("report.md", _report(study, ev, prob, sol, ff) + "\n")
    out.write_json("study.json", summary)
    return {"summary": summary, "slew": sol, "feedforward": ff, "eigenvalues": ev,
            "report": _report(study, ev, prob, sol, ff)}

