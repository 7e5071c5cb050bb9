"""One row of a report from two engines' values: :func:`compare`, the rule every comparison row of
:func:`dynval.validate` and :func:`dynval.validate_model` applies sample by sample."""

from __future__ import annotations

import dataclasses

import numpy as np

from .report import Check


def _entry_name(names, shape, flat: int) -> str:
    return ", ".join(names[i] for i in np.unravel_index(flat, shape)) if len(shape) else ""


def compare(quantity, engine, value, reference, names, scale, *, rtol, atol_factor, note="", inflate=None,
            noise=None, mask=None, skip="") -> Check:
    """Compare ``value`` with ``reference`` (both (N,) for scalars, or (N, n) / (N, n, n))
    sample by sample; the worst sample is the one with the largest error/bound ratio.
    ``inflate`` (N,) >= 1 widens the bound per sample (forward dynamics of an
    ill-conditioned M, see :func:`conditioning_inflation`); ``noise`` (N,) adds the
    reference's own rounding error (a finite difference's ``eps |V| / h``).
    ``mask`` (N,) bool compares only those samples (``value`` and ``reference`` then hold only them, in order);
    the others get a nan ratio, and with none left the row is skipped, ``skip`` saying why."""
    if mask is not None and not np.all(mask):
        N = len(mask)
        if not np.any(mask):
            return Check(quantity, engine, 0.0, 0.0, rtol, atol_factor * scale, True, -1, "", note, skipped=skip,
                         ratios=np.full(N, np.nan))
        rows = np.flatnonzero(mask)
        sub = compare(quantity, engine, value, reference, names, scale, rtol=rtol, atol_factor=atol_factor,
                      note=note, inflate=None if inflate is None else inflate[rows],
                      noise=None if noise is None else noise[rows])
        ratios = np.full(N, np.nan)
        ratios[rows] = sub.ratios
        return dataclasses.replace(sub, worst_sample=int(rows[sub.worst_sample]), ratios=ratios)
    value, reference = np.asarray(value, dtype=float), np.asarray(reference, dtype=float)
    N = value.shape[0]
    diff = np.subtract(value, reference).reshape(N, -1)  # one temporary of N nv^2 entries, made absolute in place
    err, flat = np.abs(diff, out=diff).max(axis=1), reference.reshape(N, -1)
    ref = np.maximum(flat.max(axis=1), -flat.min(axis=1))  # max |reference| without an |reference| array
    atol = atol_factor * scale
    bound = (atol + rtol * ref) * (1.0 if inflate is None else inflate) + (0.0 if noise is None else noise)
    safe = np.where(bound > 0, bound, 1.0)
    ratio = np.where(bound > 0, err / safe, np.where(err > 0, np.inf, 0.0))
    worst = int(np.argmax(ratio))
    entry = _entry_name(names, value.shape[1:], int(np.argmax(diff[worst])))
    floor = atol / rtol if rtol > 0 else 0.0  # = the robot's scale when atol_factor == rtol
    denom = np.maximum(ref, floor)
    rel = err / np.where(denom > 0, denom, 1.0)
    return Check(quantity, engine, float(err.max()), float(rel.max()), rtol, atol,
                 bool(np.all(err <= bound)), worst, entry, note, ratios=ratio, order=float(ratio[worst]))


def typical_size(values) -> float:
    """Median over samples of max|value| (a robot's typical size of a quantity)."""
    v = np.abs(np.asarray(values, dtype=float))
    return float(np.median(v.reshape(len(v), -1).max(axis=1))) if v.size else 0.0


def skipped(quantity: str, label: str, why: str, rtol: float) -> Check:
    """A row that compares nothing, ``why`` saying so (neither a pass nor a failure)."""
    return Check(quantity, label, 0.0, 0.0, rtol, 0.0, True, -1, "", "", skipped=why)
