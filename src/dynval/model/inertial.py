"""A body's ten inertial parameters, pi, in which every rigid-body model is linear (tau = Y pi).

Atkeson, An & Hollerbach (1986), Khosla & Kanade (1985): the kinetic and potential energy of a body are
linear in its mass m, its first moment h = m c (c the centre of mass) and its rotational inertia about
the body frame's origin, I_o = I_c + m (|c|^2 1 - c c^T) (parallel-axis theorem, I_c about the CoM), all
in the body frame. dynval's order is Pinocchio's (``Inertia.toDynamicParameters``)::

    pi = (m, h_x, h_y, h_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz)       kg, kg m, kg m^2

A URDF gives (mass, CoM, inertia about the CoM in the inertial frame); :func:`parameters` and
:func:`physical` convert both ways. :func:`pseudo_inertia` is the 4 x 4 matrix J whose positive
definiteness is physical realisability (Wensing, Kim & Slotine 2018): J = [[Sigma, h], [h^T, m]],
Sigma = 1/2 tr(I_o) 1 - I_o, the body's second moment of mass.
"""

from __future__ import annotations

import numpy as np

#: the ten parameters' symbols, in order (first moments m x, m y, m z as Khalil's MX, MY, MZ)
NAMES = ("m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")
#: the SI unit of each parameter
UNITS = ("kg", "kg m", "kg m", "kg m", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "kg m^2")
# entries (row, column) of I_o taken by parameters 4-9
_ENTRIES = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))


def parameters(mass: float, com, inertia, rotation=None) -> np.ndarray:
    """pi (10,) of a body of ``mass`` (kg) with CoM ``com`` (3,) m and inertia (3, 3) kg m^2 about the CoM.

    ``rotation`` (3, 3), optional: the inertial frame's axes in the body frame (a URDF <inertial> rpy); the
    inertia is given in that frame and turned into the body frame, R I R^T.

    >>> parameters(2.0, [0.0, 0.0, -0.5], np.diag([0.1, 0.1, 0.0])).round(6).tolist()
    [2.0, 0.0, 0.0, -1.0, 0.6, 0.0, 0.6, 0.0, 0.0, 0.0]
    """
    c = np.asarray(com, dtype=float)
    Ic = np.asarray(inertia, dtype=float)
    if rotation is not None:
        R = np.asarray(rotation, dtype=float)
        Ic = R @ Ic @ R.T
    Io = Ic + mass * (float(c @ c) * np.eye(3) - np.outer(c, c))
    return np.array([mass, *(mass * c), *(Io[e] for e in _ENTRIES)], dtype=float)


def rotational_inertia(pi) -> np.ndarray:
    """I_o (3, 3), kg m^2, the inertia about the body frame's origin of parameters ``pi`` (10,)."""
    pi = np.asarray(pi, dtype=float)
    Io = np.empty((3, 3))
    for k, (a, b) in enumerate(_ENTRIES):
        Io[a, b] = Io[b, a] = pi[4 + k]
    return Io


def physical(pi) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass kg, CoM (3,) m, inertia about the CoM (3, 3) kg m^2) of parameters ``pi`` (10,) with m > 0,
    in the body frame: the inverse of :func:`parameters`.

    >>> m, c, Ic = physical([2.0, 0.0, 0.0, -1.0, 0.6, 0.0, 0.6, 0.0, 0.0, 0.0])
    >>> m, c.tolist(), np.diag(Ic).round(6).tolist()
    (2.0, [0.0, 0.0, -0.5], [0.1, 0.1, 0.0])
    """
    pi = np.asarray(pi, dtype=float)
    m = float(pi[0])
    if not m > 0:
        raise ValueError(f"a body's mass must be > 0 to have a centre of mass, got {m!r}")
    c = pi[1:4] / m
    return m, c, rotational_inertia(pi) - m * (float(c @ c) * np.eye(3) - np.outer(c, c))


def pseudo_inertia(pi) -> np.ndarray:
    """J (4, 4), the pseudo-inertia [[Sigma, h], [h^T, m]] with Sigma = 1/2 tr(I_o) 1 - I_o (Wensing, Kim &
    Slotine 2018, Eq 7): the body's mass moments int [x; 1][x; 1]^T dm. Positive definite exactly when some
    mass distribution has these parameters (semidefinite for a point, a rod or a disc)."""
    pi = np.asarray(pi, dtype=float)
    Io = rotational_inertia(pi)
    J = np.empty((4, 4))
    J[:3, :3] = 0.5 * np.trace(Io) * np.eye(3) - Io
    J[:3, 3] = J[3, :3] = pi[1:4]
    J[3, 3] = pi[0]
    return J
