"""The hand-written Euler-Lagrange engine. Never imports Pinocchio.

It works from dynval's own :class:`~dynval.model.Model` (parsed by yourdfpy) and
derives everything from energies and Jacobians: one concept per module
(kinematics, energy, mass_matrix, coriolis, gravity, dynamics), each a pure function
of (model, q, qd, ...) on batches (N, n). :class:`LagrangianDynamics` binds a robot's
model, gravity and passive terms and offers the same methods as the Pinocchio adapter.
"""

from __future__ import annotations

import numpy as np

from ..inputs import batch, unbatch
from . import coriolis, dynamics, energy, gravity, mass_matrix

# batch chunk so that the (N, n, n, n, 3) partials stay around 30 MB
_CHUNK_ELEMENTS = 1_000_000


class LagrangianDynamics:
    """Euler-Lagrange dynamics of a :class:`dynval.Robot`; inputs (n,) or (N, n)."""

    def __init__(self, robot):
        self.model = robot.model
        self.n = robot.model.n
        self.gravity_vector = np.asarray(robot.gravity, dtype=float)
        self.damping = robot.model.damping
        self.stiffness = np.asarray(robot.stiffness, dtype=float)

    def _run(self, fn, **arrays):
        rows, single = batch(self.n, **arrays)
        N = rows[0].shape[0]
        step = max(1, _CHUNK_ELEMENTS // max(1, self.n**3 * 3))
        parts = [fn(*(r[s:s + step] for r in rows)) for s in range(0, N, step)]
        return unbatch(np.concatenate(parts) if parts else np.zeros((0,)), single)

    def passive_forces(self, q, qd):
        """B qd + K q: joint damping and springs, N m or N."""
        (q, qd), single = batch(self.n, q=q, qd=qd)
        return unbatch(qd * self.damping + q * self.stiffness, single)

    def mass_matrix(self, q):
        """M(q) (n, n) or (N, n, n)."""
        return self._run(lambda q: mass_matrix.mass_matrix(self.model, q), q=q)

    def coriolis_matrix(self, q, qd):
        """C(q, qd) from Christoffel symbols."""
        return self._run(lambda q, qd: coriolis.coriolis_matrix(self.model, q, qd), q=q, qd=qd)

    def mass_matrix_derivative(self, q, qd):
        """Mdot(q, qd) by differentiating M along the motion (Jacobian rates), analytic."""
        return self._run(lambda q, qd: mass_matrix.mass_matrix_rate(self.model, q, qd), q=q, qd=qd)

    def gravity(self, q):
        """g(q) = dV/dq."""
        return self._run(lambda q: gravity.gravity(self.model, q, self.gravity_vector), q=q)

    def nonlinear_effects(self, q, qd):
        """h = Mdot qd - dT/dq + g (= C qd + g)."""
        return self._run(lambda q, qd: dynamics.bias_forces(self.model, q, qd, self.gravity_vector)[1], q=q, qd=qd)

    def inverse_dynamics(self, q, qd, qdd):
        """tau = M qdd + h + B qd + K q, h from Lagrange's equation."""
        return self._run(lambda q, qd, qdd: dynamics.inverse_dynamics(
            self.model, q, qd, qdd, self.gravity_vector, qd * self.damping + q * self.stiffness), q=q, qd=qd, qdd=qdd)

    def forward_dynamics(self, q, qd, tau):
        """qdd = M^{-1}(tau - h - B qd - K q), by Cholesky."""
        return self._run(lambda q, qd, tau: dynamics.forward_dynamics(
            self.model, q, qd, tau, self.gravity_vector, qd * self.damping + q * self.stiffness), q=q, qd=qd, tau=tau)

    def kinetic_energy(self, q, qd):
        """T(q, qd) in J, from body velocities."""
        return self._run(lambda q, qd: energy.kinetic_energy(self.model, q, qd), q=q, qd=qd)

    def potential_energy(self, q):
        """V(q) in J (gravity only; springs are a passive force term)."""
        return self._run(lambda q: energy.potential_energy(self.model, q, self.gravity_vector), q=q)
