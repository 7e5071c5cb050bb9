"""Every tolerance dynval uses, in one place. Always passed by name (rtol=, atol=).

A comparison of an engine's value ``a`` with the reference ``b`` on one sample passes when

    max|a - b|  <=  atol + rtol * max|b|

where ``atol = ATOL_FACTOR * scale`` and ``scale`` is the robot's typical size of
that kind of quantity (the median over the samples of max|b| for the quantity's
family: inertia, inertia rate (= inertia x the typical joint speed), force,
acceleration, energy). So the absolute floor scales with
the robot, and a quantity that is exactly zero (C qd of a Cartesian robot) is
still compared against the robot's force scale, not against zero.
"""

#: relative tolerance against the sample's reference norm (both engines in float64)
RTOL = 1e-9
#: absolute floor as a fraction of the robot's scale for the quantity family
ATOL_FACTOR = 1e-9
#: central finite-difference step for g = dV/dq, in rad (revolute) or m (prismatic);
#: truncation error ~ STEP^2 |V'''|, rounding ~ eps |V| / STEP
FD_STEP = 1e-5
#: relative tolerance of the finite-difference gradient check (the "third opinion")
FD_RTOL = 1e-6

#: family of each quantity, used to pick the absolute floor's scale
FAMILY = {
    "M": "inertia", "C": "inertia rate", "Mdot": "inertia rate",
    "C qd": "force", "g": "force", "h": "force", "tau": "force", "B qd + K q": "force",
    "qdd": "acceleration",
    "T": "energy", "V": "energy",
}
