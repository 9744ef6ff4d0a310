"""Pareto fronts: the optimum against one requirement's bound.

``--pareto 'constraints[0].min_natural_frequency=50:120:8'`` sets a field of the *study
file* (the ``sweep`` path syntax, applied to the study instead of the model) to each
value and solves every study independently, on local processes (default) or a
dask.distributed cluster (``scheduler=``), like :func:`flexdyn.analysis.run_sweep`.
Each point keeps its status: infeasible bounds end the front honestly instead of
showing a design.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flexdyn.errors import FlexdynError, InputError

__all__ = ["pareto_front", "ParetoFront", "map_tasks"]


def map_tasks(fn, tasks, *, workers=None, scheduler=None, desc="tasks", progress=True):
    """``[fn(t) for t in tasks]`` on local processes (default: the machine's cores; 1 runs
    here) or a dask.distributed scheduler, with a progress bar on a terminal."""
    from flexdyn.progress import progress as bar

    results = [None] * len(tasks)
    with bar(len(tasks), desc=desc, enabled=None if progress else False) as pb:
        if scheduler:
            try:
                from dask.distributed import Client, as_completed
            except ImportError:  # pragma: no cover
                raise InputError("dask.distributed is not installed (pip install "
                                 "'flexdyn[distributed]')", item="--scheduler") from None
            try:
                client = Client(scheduler, timeout="10s") if isinstance(scheduler, str) \
                    else scheduler
            except (OSError, TimeoutError) as exc:
                raise InputError(f"cannot reach the dask scheduler: {exc}",
                                 item="--scheduler") from None
            futs = client.map(fn, tasks, pure=False)
            index = {f.key: i for i, f in enumerate(futs)}
            for f in as_completed(futs):
                results[index[f.key]] = f.result()
                pb.update(1)
            if isinstance(scheduler, str):
                client.close()
            return results
        n = workers or os.cpu_count() or 1
        if n <= 1 or len(tasks) <= 1:
            for i, t in enumerate(tasks):
                results[i] = fn(t)
                pb.update(1)
            return results
        from concurrent.futures import ProcessPoolExecutor, as_completed as done

        with ProcessPoolExecutor(max_workers=n) as ex:
            futs = {ex.submit(fn, t): i for i, t in enumerate(tasks)}
            for f in done(futs):
                results[futs[f]] = f.result()
                pb.update(1)
    return results


def _task(args):
    data, source, base_dir = args
    from flexdyn.optimize.solver import optimize
    from flexdyn.optimize.spec import study_from_dict

    try:
        res = optimize(study_from_dict(data, source=source, base_dir=base_dir))
    except FlexdynError as exc:
        return {"status": getattr(exc, "status", "error"), "objective": None,
                "variables": {}, "message": str(exc), "model": None}
    return {"status": res.status, "objective": res.objective, "variables": res.variables,
            "message": res.message, "iterations": res.iterations,
            "model": res.model_yaml() if res.status == "optimal" else None}


@dataclass(frozen=True)
class ParetoFront:
    """Optimal objective (and design) against the swept study field."""

    path: str
    values: np.ndarray
    points: tuple
    objective_label: str
    name: str = "study"

    def to_dict(self) -> dict:
        pts = [{k: v for k, v in p.items() if k != "model"} for p in self.points]
        return {"path": self.path, "objective": self.objective_label, "points": pts}

    def table(self) -> str:
        lines = [f"{self.name}: Pareto front of {self.objective_label} against {self.path}"]
        for p in self.points:
            obj = "–" if p["objective"] is None else f"{p['objective']:.10g}"
            lines.append(f"{p['value']:14.6g}  {p['status']:>13s}  {obj}")
        return "\n".join(lines)

    def plot(self, **kw):
        from flexdyn.plotting import optimize as P

        return P.pareto(self, **kw)

    def write(self, out):
        from flexdyn.io.output import OutputDir
        from flexdyn.plotting import optimize as P

        with OutputDir(out) as od:
            od.write_json("pareto.json", self.to_dict())
            od.write_text("pareto.md", "```\n" + self.table() + "\n```\n")
            P.save(self.plot(), od.path / "pareto.png")
            for i, p in enumerate(self.points):
                if p.get("model"):
                    od.write_text(f"points/{i:03d}/optimal.yaml", p["model"])
        return od.target


def pareto_front(study, *, path, values, workers=None, scheduler=None,
                 progress=True) -> ParetoFront:
    """Solve the study at every value of the study field ``path``.

    Parameters
    ----------
    study : str or Path
        The study file.
    path : str
        A numeric field of the study file, e.g. ``constraints[0].min``.
    values : sequence of float
    workers, scheduler
        As for :func:`flexdyn.analysis.run_sweep`.
    """
    from flexdyn.analysis.sweep import set_path
    from flexdyn.io.yamlio import load_yaml
    from flexdyn.optimize.spec import study_from_dict
    source = str(study)
    data = load_yaml(study)
    base = str(Path(study).parent)
    values = np.asarray(values, dtype=float)
    datas = []
    for v in values:
        try:
            d = set_path(data, path, float(v))
        except InputError as exc:
            raise InputError(exc.message, source=source, item="--pareto") from None
        st = study_from_dict(d, source=source, base_dir=base)
        datas.append(d)
    label = st.objective.label
    tasks = [(d, source, base) for d in datas]
    results = map_tasks(_task, tasks, workers=workers, scheduler=scheduler,
                        desc=f"pareto {path}", progress=progress)
    points = tuple({"value": float(v), **r} for v, r in zip(values, results))
    return ParetoFront(path=path, values=values, points=points, objective_label=label,
                       name=st.name)
