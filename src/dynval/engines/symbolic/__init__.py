"""Closed-form equations of motion in SymPy, by the lecture's four steps.

``eom = derive(name_or_robot)`` follows chapter 2 of the lecture notes
(Perez-Cisneros, *Dynamics for Robotic Manipulators*, 2005) literally, energies first,
then differentiation:

1. kinetic energy: symbolic forward kinematics of every centre of mass ``p_c(q)``;
   ``v_c = d/dt p_c`` (the total time derivative, q = q(t)); body angular velocity
   ``w`` from ``[w]x = R^T dR/dt``; ``T = sum 1/2 m v_c^T v_c + 1/2 w^T I w`` plus
   ``1/2 armature qd^2`` per joint (Eq 2.1, 2.4);
2. potential energy: ``V = V_gravity + V_spring`` with ``V_gravity = -sum m g^T p_c``
   (Eq 2.5) and ``V_spring = sum 1/2 k q^2`` (springs at rest at q = 0);
3. the Lagrangian ``L = T - V`` (Eq 2.2, 2.6);
4. Lagrange's equation ``d/dt dL/dqd - dL/dq = tau + Q`` (Eq 2.3, 2.7) with the
   non-conservative damping force ``Q = -B qd``; written out, ``tau`` (Eq 2.8).

From ``tau`` the matrix form ``M qdd + C qd + g + B qd + K q = tau`` is read off:
``M = d tau / d qdd``, ``g = dV_gravity/dq`` (gravity only), ``K q = dV_spring/dq``,
``C`` from the Christoffel symbols of M (Kelly, Santibanez & Loria 2005, ch. 3,
Spong et al. 2006, Eq 7.50), so that ``Mdot - 2C`` is skew-symmetric. Nothing here
uses the numeric engine (:mod:`dynval.engines.lagrange`) or Pinocchio; a URDF file is read
through :mod:`dynval.model` (numbers only), a catalogue robot through its build with
SymPy symbols for its parameters.

Symbols: joint coordinates ``q1..qn`` (``eom.q``), velocities ``qd1..qdn``,
accelerations ``qdd1..qddn``, joint forces ``tau1..taun``; catalogue parameters
under their catalogue names (``eom.params["m2"]``; plain SymPy symbols without
assumptions, so ``sympy.Symbol("m2")`` is the same symbol).

The arithmetic is exact. Every number in the model becomes the rational of its
decimal text (0.3 -> 3/10: the value the URDF file prints), a numeric rotation an
exactly orthogonal rational matrix (:func:`~dynval.engines.symbolic.exact.exact_rotation`), and the four steps run
on polynomials in ``cos q_i, sin q_i`` reduced modulo ``sin^2 + cos^2 = 1``
(:class:`~dynval.engines.symbolic.ring.Ring`), a canonical form: cancellations are exact and need no general
simplifier, which keeps the cost low (see ``benchmarks/bench_symbolic.py``). Results
are written as sines and cosines of sums of joint angles; :func:`render` prints long
rationals (from irrational rotations) as Floats. :class:`SymbolicDynamics` turns an
``eom`` into a batched numeric engine, :class:`dynval.engines.interface.Dynamics` (a third
implementation, next to Pinocchio and :mod:`dynval.engines.lagrange`).

Cost grows quickly with the number of joints; models with more than
:data:`MAX_DOF` joints are refused. Derivations are cached per catalogue name (the
symbolic result does not depend on parameter values) or URDF content
(:func:`cache_info`, :func:`cache_clear`).

Modules, one concept each: :mod:`~dynval.engines.symbolic.exact` (exact numbers and
rotations), :mod:`~dynval.engines.symbolic.tree` (the kinematic tree), :mod:`~dynval.engines.symbolic.ring`
(the cos/sin polynomial ring), :mod:`~dynval.engines.symbolic.source` (which URDF to read),
:mod:`~dynval.engines.symbolic.derive` (the four steps, :func:`derive`),
:mod:`~dynval.engines.symbolic.eom` (the result, :class:`EquationsOfMotion`),
:mod:`~dynval.engines.symbolic.engine` (:class:`SymbolicDynamics`) and
:mod:`~dynval.engines.symbolic.render` (:func:`render`, :func:`state_space`).

>>> eom = derive("lecture_example1")
>>> eom.T
l2**2*m2*qd1**2*cos(phi)**2/2
>>> eom.equations()[0]
Eq(l2**2*m2*qdd1*cos(phi)**2, tau1)
"""

from .derive import MAX_DOF, cache_clear, cache_info, derive, inertial_parameters, regressor
from .engine import SymbolicDynamics
from .eom import EquationsOfMotion
from .render import decimals, render, state_space

__all__ = ["MAX_DOF", "EquationsOfMotion", "SymbolicDynamics", "cache_clear", "cache_info", "decimals", "derive",
           "inertial_parameters", "regressor", "render", "state_space"]
