"""Shared test configuration."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
# Small dense linear algebra is much slower with threaded BLAS on 2 cores shared by two
# pytest workers (measured up to 200x for 100x100 solves).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
