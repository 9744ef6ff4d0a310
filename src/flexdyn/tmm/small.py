"""Batched small-matrix helpers (blocks of at most 4x4) for the hot paths.

Batches have the batch axis first, shape ``(..., p, q)``. Large batches are stored
in Fortran (column-major) order, so that every matrix entry ``a[..., i, j]`` is a
contiguous array over the batch; products and inverses are then written entrywise,
which is several times faster than ``numpy.matmul`` on stacks of tiny matrices.
Small batches fall back to ``numpy.matmul`` (lower Python overhead).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["empty", "zeros", "mul", "cmul", "tr", "inv2", "det2", "neg_count_sym2",
           "neg_count_sym", "logabs_det", "ENTRYWISE_MIN_BATCH"]

#: batches at least this large use entrywise products
ENTRYWISE_MIN_BATCH = 512


def empty(shape, dtype=float):
    """Uninitialized batch array in column-major order (contiguous entries)."""
    return np.empty(shape, dtype=dtype, order="F")


def zeros(shape, dtype=float):
    """Zero batch array in column-major order."""
    return np.zeros(shape, dtype=dtype, order="F")


def _batch(a):
    return math.prod(a.shape[:-2])


def mul(a, b):
    """Batched matrix product ``a @ b`` (shapes ``(..., p, q) @ (..., q, r)``)."""
    if min(_batch(a), _batch(b)) < ENTRYWISE_MIN_BATCH:
        return np.matmul(a, b)
    p, q = a.shape[-2:]
    r = b.shape[-1]
    shape = np.broadcast_shapes(a.shape[:-2], b.shape[:-2]) + (p, r)
    out = empty(shape, np.result_type(a, b))
    for i in range(p):
        for k in range(r):
            o = out[..., i, k]
            if q == 0:
                o[...] = 0
                continue
            np.multiply(a[..., i, 0], b[..., 0, k], out=o)
            for j in range(1, q):
                o += a[..., i, j] * b[..., j, k]
    return out


def cmul(c, a, d=None):
    """``c @ a`` (or ``c @ a @ d``) with constant 2-D ``c`` (and ``d``) and batched ``a``."""
    c = np.asarray(c)
    if _batch(a) < ENTRYWISE_MIN_BATCH:
        out = np.matmul(c, a)
        return out if d is None else np.matmul(out, d)
    p, q = c.shape
    r = a.shape[-1]
    out = zeros(a.shape[:-2] + (p, r), np.result_type(c, a))
    for i in range(p):
        for j in range(q):
            cij = c[i, j]
            if cij == 0.0:
                continue
            for k in range(r):
                if cij == 1.0:
                    out[..., i, k] += a[..., j, k]
                else:
                    out[..., i, k] += cij * a[..., j, k]
    if d is None:
        return out
    return tr(cmul(np.asarray(d).T, tr(out)))


def tr(a):
    """Transpose of each matrix of the batch (a view)."""
    return np.swapaxes(a, -1, -2)


def det2(a):
    """Determinant of a batch of 2x2 matrices."""
    return a[..., 0, 0] * a[..., 1, 1] - a[..., 0, 1] * a[..., 1, 0]


def inv2(a, d=None):
    """Inverse of a batch of 2x2 matrices (adjugate / determinant ``d``)."""
    if d is None:
        d = det2(a)
    out = empty(a.shape, np.result_type(a, d))
    np.divide(a[..., 1, 1], d, out=out[..., 0, 0])
    np.divide(a[..., 0, 0], d, out=out[..., 1, 1])
    np.divide(-a[..., 0, 1], d, out=out[..., 0, 1])
    np.divide(-a[..., 1, 0], d, out=out[..., 1, 0])
    return out


def neg_count_sym2(a, d=None):
    """Number of negative eigenvalues of real symmetric 2x2 matrices (by det and trace)."""
    if d is None:
        d = det2(a)
    t = a[..., 0, 0] + a[..., 1, 1]
    return np.where(d < 0, 1, np.where(t < 0, 2, 0)).astype(np.int64)


def neg_count_sym(a):
    """Number of negative eigenvalues of real symmetric matrices of any (small) size."""
    n = a.shape[-1]
    if n == 0:
        return np.zeros(a.shape[:-2], dtype=np.int64)
    if n == 1:
        return (a[..., 0, 0] < 0).astype(np.int64)
    if n == 2:
        return neg_count_sym2(a)
    return np.sum(np.linalg.eigvalsh(a) < 0, axis=-1).astype(np.int64)


def logabs_det(a):
    """``(phase, log|det|)`` of a batch; phase is the sign (real) or unit complex."""
    n = a.shape[-1]
    if n == 0:
        shape = a.shape[:-2]
        return np.ones(shape, dtype=a.dtype), np.zeros(shape)
    if n == 1:
        d = a[..., 0, 0]
    elif n == 2:
        d = det2(a)
    else:
        sign, logabs = np.linalg.slogdet(a)
        return sign, logabs
    absd = np.abs(d)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(absd > 0, d / np.where(absd > 0, absd, 1.0), 0.0), np.log(absd)
