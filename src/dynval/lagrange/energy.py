"""Kinetic and potential energy (steps 1 and 2 of the lecture's four).

Source: lecture notes ch. 2, Eq 2.1-2.2; Spong et al. sec. 7.2.
"""

from __future__ import annotations

import numpy as np

from .kinematics import body_velocities, forward_kinematics, world_inertias


def kinetic_energy(model, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """T = sum_i 1/2 m_i |v_ci|^2 + 1/2 w_i^T (R_i I_i R_i^T) w_i + 1/2 sum_j armature_j qd_j^2.

    q, qd (N, n) -> T (N,) in J, from body velocities (not from M).
    """
    kin = forward_kinematics(model, q)
    vel = body_velocities(model, kin, qd)
    vc, w = vel.vc, vel.w
    Iw = world_inertias(model, kin)
    trans = 0.5 * np.einsum("k,nka,nka->n", model.mass, vc, vc)
    rot = 0.5 * np.einsum("nka,nkab,nkb->n", w, Iw, w)
    rotor = 0.5 * (qd * qd) @ model.armature
    return trans + rot + rotor


def potential_energy(model, q: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """V = -sum_i m_i g^T c_i, q (N, n) -> V (N,) in J; ``gravity`` (3,) in m/s^2."""
    kin = forward_kinematics(model, q)
    return -np.einsum("k,a,nka->n", model.mass, gravity, kin.c)
