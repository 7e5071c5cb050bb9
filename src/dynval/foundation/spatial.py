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


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b over the last axis (3,) of two broadcastable arrays, shape their broadcast's: np.cross by its component
    formulas (np.cross moves axes and normalises them on every call: 3-10 times the cost on a few states).

    >>> cross(np.array([1.0, 0.0, 0.0]), np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 2.0]])).tolist()
    [[0.0, 0.0, 1.0], [0.0, -2.0, 0.0]]
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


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


def quaternion_to_matrix(quat: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4) in (x, y, z, w) order
    (Pinocchio's and Eigen's coefficient order), ``R = (w^2 - |u|^2) I + 2 u u^T + 2 w [u]x``.

    >>> np.round(quaternion_to_matrix([0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)]), 12).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    quat = np.asarray(quat, dtype=float)
    u, w = quat[..., :3], quat[..., 3, None, None]
    uu = np.einsum("...a,...b->...ab", u, u)
    return (w * w - np.sum(u * u, axis=-1)[..., None, None]) * np.eye(3) + 2.0 * uu + 2.0 * w * skew(u)


def matrix_to_quaternion(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4), (x, y, z, w) with w >= 0, of rotation matrices (..., 3, 3)
    (Shepperd's method: the largest of w, x, y, z is computed first, the rest from it).

    >>> R = quaternion_to_matrix([0.1, -0.2, 0.3, 0.9] / np.linalg.norm([0.1, -0.2, 0.3, 0.9]))
    >>> np.round(matrix_to_quaternion(R) * np.linalg.norm([0.1, -0.2, 0.3, 0.9]), 12).tolist()
    [0.1, -0.2, 0.3, 0.9]
    """
    R = np.asarray(R, dtype=float)
    t = np.stack([1 + R[..., 0, 0] - R[..., 1, 1] - R[..., 2, 2], 1 - R[..., 0, 0] + R[..., 1, 1] - R[..., 2, 2],
                  1 - R[..., 0, 0] - R[..., 1, 1] + R[..., 2, 2], 1 + R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]], -1)
    k = np.argmax(t, axis=-1)[..., None]
    big = np.sqrt(np.maximum(np.take_along_axis(t, k, -1), 0.0)) / 2  # the largest component, (..., 1)
    # 4 x_i x_j, 4 w x_i from the off-diagonal sums and differences
    xy, xz, yz = R[..., 0, 1] + R[..., 1, 0], R[..., 0, 2] + R[..., 2, 0], R[..., 1, 2] + R[..., 2, 1]
    wx, wy, wz = R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]
    rows = np.stack([
        np.stack([4 * big[..., 0] ** 2, xy, xz, wx], -1), np.stack([xy, 4 * big[..., 0] ** 2, yz, wy], -1),
        np.stack([xz, yz, 4 * big[..., 0] ** 2, wz], -1), np.stack([wx, wy, wz, 4 * big[..., 0] ** 2], -1)], -2)
    quat = np.take_along_axis(rows, k[..., None], -2)[..., 0, :] / (4 * big)
    return quat * np.where(quat[..., 3:] < 0, -1.0, 1.0)


def se3_exp(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The exponential of body twists v (..., 6) = (linear, angular): (R (..., 3, 3), p (..., 3)) with
    ``exp([v]) = [[R, p], [0, 1]]``, R = exp([w]x) (Rodrigues) and p = V(w) nu,
    ``V = I + (1 - cos t)/t^2 [w]x + (t - sin t)/t^3 [w]x^2``, t = |w|
    (Murray, Li & Sastry 1994, Prop. 2.9; Lynch & Park 2017, Eq 3.88). Series near t = 0.

    >>> R, p = se3_exp(np.array([1.0, 0.0, 0.0, 0.0, 0.0, np.pi]))   # half a turn while moving along x
    >>> np.round(p, 6).tolist()                                       # 2/pi sideways
    [0.0, 0.63662, 0.0]
    """
    v = np.asarray(v, dtype=float)
    nu, w = v[..., :3], v[..., 3:]
    t = np.linalg.norm(w, axis=-1)[..., None, None]
    small = t < 1e-4
    ts = np.where(small, 1.0, t)
    a = np.where(small, 1.0 - t**2 / 6 + t**4 / 120, np.sin(ts) / ts)            # sin t / t
    b = np.where(small, 0.5 - t**2 / 24 + t**4 / 720, (1 - np.cos(ts)) / ts**2)  # (1 - cos t) / t^2
    c = np.where(small, 1.0 / 6 - t**2 / 120 + t**4 / 5040, (ts - np.sin(ts)) / ts**3)
    K = skew(w)
    KK = K @ K
    R = np.eye(3) + a * K + b * KK
    V = np.eye(3) + b * K + c * KK
    return R, np.einsum("...ab,...b->...a", V, nu)
