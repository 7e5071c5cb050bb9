"""Checking joint-space inputs: one configuration (n,) or a batch (N, n).

Every engine method goes through :func:`batch`, so a wrong shape or a non-finite
value gives the same one-line :class:`~dynval.errors.InputError` everywhere.
"""

from __future__ import annotations

import numpy as np

from .errors import InputError


def batch(n: int, **arrays) -> tuple[list[np.ndarray], bool]:
    """Validate joint-space arrays and return them as (N, n) plus ``single``.

    All arrays must share the layout: all (n,) (``single`` is True) or all (N, n)
    with the same N. The keyword names are used in the error messages.

    >>> (q, qd), single = batch(2, q=[0.0, 1.0], qd=[0.5, 0.5])
    >>> q.shape, single
    ((1, 2), True)
    """
    out, ndims, sizes = [], set(), set()
    for name, x in arrays.items():
        try:
            a = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"{name} must be a numeric array of shape ({n},) or (N, {n})") from None
        if a.ndim not in (1, 2) or a.shape[-1] != n:
            raise InputError(f"{name} has shape {a.shape}; expected ({n},) or (N, {n})")
        if not np.all(np.isfinite(a)):
            raise InputError(f"{name} contains NaN or inf; expected finite values of shape ({n},) or (N, {n})")
        ndims.add(a.ndim)
        sizes.add(a.shape[0] if a.ndim == 2 else None)
        out.append(a.reshape(-1, n))
    if len(ndims) > 1 or len(sizes) > 1:
        shapes = ", ".join(f"{k} {np.shape(v)}" for k, v in arrays.items())
        raise InputError(f"inputs mix a single configuration and a batch, or batches of different sizes: {shapes}")
    return out, ndims == {1}


def unbatch(x: np.ndarray, single: bool) -> np.ndarray | float:
    """Drop the leading batch axis again when the input was a single configuration."""
    if single:
        x = x[0]
        return float(x) if np.ndim(x) == 0 else x
    return x


def batch_state(nq: int, nv: int, **arrays) -> tuple[list[np.ndarray], bool]:
    """:func:`batch` for a state whose ``q`` has nq entries and every other array nv
    (a floating base: nq = nv + 1). Returns the arrays as (N, nq) / (N, nv) and ``single``.

    >>> (q, qd), single = batch_state(3, 2, q=[0.0, 0.0, 1.0], qd=[0.5, 0.5])
    >>> q.shape, qd.shape, single
    ((1, 3), (1, 2), True)
    """
    if nq == nv:
        return batch(nv, **arrays)
    out, singles, sizes = [], set(), set()
    for name, x in arrays.items():
        (a,), single = batch(nq if name == "q" else nv, **{name: x})
        out.append(a)
        singles.add(single)
        sizes.add(a.shape[0])
    if len(singles) > 1 or len(sizes) > 1:
        shapes = ", ".join(f"{k} {np.shape(v)}" for k, v in arrays.items())
        raise InputError(f"inputs mix a single configuration and a batch, or batches of different sizes: {shapes}")
    return out, singles == {True}
