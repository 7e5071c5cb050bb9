"""dynval: a rigid-body dynamics validator.

Pinocchio's RNEA, CRBA, ABA, Coriolis matrix, gravity and energies are checked,
term by term, against an independent Euler-Lagrange implementation that reads the
same URDF through yourdfpy.

>>> import dynval
>>> robot = dynval.load("pendulum")
>>> float(robot.lagrangian.mass_matrix([0.0])[0, 0])
1.0
"""

from .errors import DynvalError
from .robot import Robot, load

__all__ = ["DynvalError", "Robot", "load"]
__version__ = "0.1.0"
