"""Root pytest configuration: shared by the tests and by the doctests of ``src/flexdyn``
(``make test`` runs both; see ``[tool.pytest.ini_options]`` in pyproject.toml)."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _doctest_namespace(doctest_namespace):
    """Doctests may use ``np`` without importing it."""
    doctest_namespace["np"] = np
