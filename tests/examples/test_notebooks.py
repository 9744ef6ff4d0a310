"""Every notebook in examples/notebooks/ runs top to bottom (nbclient, a fresh kernel),
so the notebooks never rot. Each one also asserts its own key results in its cells."""

from __future__ import annotations

from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[2] / "examples" / "notebooks")
                   .glob("*.ipynb"))


def test_there_is_one_notebook_per_source_study():
    names = {p.stem for p in NOTEBOOKS}
    assert names == {"book_arm_design", "gans_crane", "macchelli_feedforward",
                     "wojdakowski_slew"}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs(path):
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}})
    client.execute()          # raises CellExecutionError with the failing cell's traceback
    html = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
            if "text/html" in o.get("data", {}) or "image/png" in o.get("data", {})]
    assert html, "the notebook shows no table or figure"
