"""Physical constants, below every layer that uses them (the catalogue, the engines, the robot).

>>> STANDARD_GRAVITY
9.81
"""

#: the gravity magnitude (m/s^2) of a robot whose catalogue entry does not set ``g``, and of URDF files.
#: 9.81, not the CGPM's standard 9.80665: the textbook robots of the catalogue (Kelly et al.'s pelican among
#: them) give their equations with 9.81, and a reference value is compared with the textbook's own number
STANDARD_GRAVITY = 9.81
