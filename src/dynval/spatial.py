"""Rotations and homogeneous transforms (plain numpy, batched where it matters).

Conventions follow the URDF specification: ``rpy`` is roll-pitch-yaw about the
fixed x, y, z axes, so ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``.
"""

from __future__ import annotations

import numpy as np


def rotx(a: float) -> np.ndarray:
    """Rotation by angle ``a`` (rad) about x, shape (3, 3).

    >>> np.round(rotx(np.pi / 2) @ [0.0, 1.0, 0.0], 12).tolist()
    [0.0, 0.0, 1.0]
    """
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def roty(a: float) -> np.ndarray:
    """Rotation by angle ``a`` (rad) about y, shape (3, 3)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotz(a: float) -> np.ndarray:
    """Rotation by angle ``a`` (rad) about z, shape (3, 3)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_to_matrix(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw (rad) to a rotation matrix, ``Rz(y) Ry(p) Rx(r)``."""
    r, p, y = rpy
    return rotz(y) @ roty(p) @ rotx(r)


def matrix_to_rpy(R: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rpy_to_matrix`, shape (3,), pitch in [-pi/2, pi/2].

    >>> np.round(matrix_to_rpy(rpy_to_matrix([0.1, -0.2, 0.3])), 12).tolist()
    [0.1, -0.2, 0.3]
    """
    R = np.asarray(R, dtype=float)
    pitch = np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0]))
    if np.hypot(R[0, 0], R[1, 0]) < 1e-12:  # gimbal lock: put everything in yaw
        return np.array([0.0, pitch, np.arctan2(-R[0, 1], R[1, 1])])
    return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])


def transform(R=None, p=None) -> np.ndarray:
    """Homogeneous transform (4, 4) from rotation ``R`` (3, 3) and translation ``p`` (3,)."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def skew(w: np.ndarray) -> np.ndarray:
    """Cross-product matrix ``[w]x`` of a (..., 3) array, shape (..., 3, 3)."""
    w = np.asarray(w, dtype=float)
    S = np.zeros(w.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2] = -w[..., 2], w[..., 1]
    S[..., 1, 0], S[..., 1, 2] = w[..., 2], -w[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -w[..., 1], w[..., 0]
    return S


def axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues' formula, batched: rotation about unit ``axis`` (3,) by ``angle`` (N,).

    Returns shape (N, 3, 3): ``R = I + sin(a) K + (1 - cos(a)) K^2`` with ``K = [axis]x``.
    """
    K = skew(axis)
    a = np.asarray(angle, dtype=float)[..., None, None]
    return np.eye(3) + np.sin(a) * K + (1.0 - np.cos(a)) * (K @ K)
