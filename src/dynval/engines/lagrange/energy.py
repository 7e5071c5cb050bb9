"""Kinetic and potential energy (steps 1 and 2 of the lecture's four).

Source: lecture notes ch. 2, Eq 2.1-2.2; Spong et al. sec. 7.2.
"""

from __future__ import annotations

import numpy as np

from ...model import Model
from .kinematics import State, state_of


def kinetic_energy(model: Model, q: np.ndarray, qd: np.ndarray, *, state: State | None = None) -> np.ndarray:
    """T = sum_i 1/2 m_i |v_ci|^2 + 1/2 w_i^T (R_i I_i R_i^T) w_i + 1/2 sum_j armature_j qd_j^2.

    q, qd (N, n) -> T (N,) in J, from body velocities (not from M).
    """
    s = state_of(model, q, qd, state=state)
    vc, w, Iw = s.vel.vc, s.vel.w, s.Iw
    trans = 0.5 * np.einsum("k,nka,nka->n", model.mass, vc, vc)
    rot = 0.5 * np.einsum("nka,nkab,nkb->n", w, Iw, w)
    rotor = 0.5 * (qd * qd) @ model.armature
    return trans + rot + rotor


def potential_energy(model: Model, q: np.ndarray, gravity_vector: np.ndarray, *,
                     state: State | None = None) -> np.ndarray:
    """V = -sum_i m_i g^T c_i, q (N, n) -> V (N,) in J; ``gravity_vector`` (3,) in m/s^2."""
    s = state_of(model, q, state=state)
    return -np.einsum("k,a,nka->n", model.mass, gravity_vector, s.kin.c)
