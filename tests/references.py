"""References the tests share, written out from the books, never computed by dynval:
closed forms, the robot lists the fixtures run over, and the state sampler of the tests.

Imported by conftest.py and by the test modules (tests never import one another).
"""

import math

import numpy as np

from dynval import catalogue
from dynval.catalogue import example_robot_data as erd

#: every catalogue robot, by name (the ``robot`` fixture's parameters)
CATALOGUE = list(catalogue.definitions())
#: every fixed-base example-robot-data model (the ``zoo_robot`` fixture's parameters)
#: the example-robot-data files that cannot be checked, each with its reason (a regex of the refusal): broken
#: or singular data, or a model Pinocchio cannot build. Every other file must pass (tests/test_equivalence.py).
ZOO_UNCHECKABLE = {
    "alex_psyonic_hands": "mimics a missing joint 'index_q1'",  # <mimic> names a joint the file lacks
    "ur_ur3": "<robot> has no name attribute",  # urdfdom (Pinocchio) refuses it too
    "romeo_laas_small": "link 'body': inertia has a negative principal moment",  # -0.02 kg m^2 on the trunk
}
ZOO_FIXED = [name for name, e in erd.ZOO.items() if e.fixed_base and name not in ZOO_UNCHECKABLE]
#: the engines every robot has, by attribute name of :class:`dynval.Robot` (the ``engine`` fixture's parameters)
ENGINE_NAMES = ["pinocchio", "lagrangian"]


def random_states(robot, rng, N=8):
    """Random (q, qd, qdd) batches of shape (N, n) in a moderate range."""
    n = robot.nq
    return (rng.uniform(-1.5, 1.5, (N, n)), rng.uniform(-2, 2, (N, n)), rng.uniform(-3, 3, (N, n)))


def kelly_pelican(p, q, qd):
    """Kelly, Santibanez & Loria, ch. 5: M(q), C(q, qd) (Christoffel), g(q) of the Pelican,
    for one configuration q (2,) and velocity qd (2,); ``p`` the catalogue parameters."""
    m1, m2, l1, lc1, lc2, I1, I2, g = (p[k] for k in ("m1", "m2", "l1", "lc1", "lc2", "I1", "I2", "g"))
    q1, q2 = q
    qd1, qd2 = qd
    c2, s2 = math.cos(q2), math.sin(q2)
    M = np.array([
        [m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2, m2 * (lc2**2 + l1 * lc2 * c2) + I2],
        [m2 * (lc2**2 + l1 * lc2 * c2) + I2, m2 * lc2**2 + I2],
    ])
    h = m2 * l1 * lc2 * s2
    C = np.array([[-h * qd2, -h * (qd1 + qd2)], [h * qd1, 0.0]])
    G = np.array([(m1 * lc1 + m2 * l1) * g * math.sin(q1) + m2 * lc2 * g * math.sin(q1 + q2),
                  m2 * lc2 * g * math.sin(q1 + q2)])
    return M, C, G
