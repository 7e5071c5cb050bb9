"""The PUMA 560 from the standard DH table with the Armstrong/Corke parameter set.

Kinematics, masses, CoMs (``r``, in DH frame i), inertias about the CoM (Corke's
``I = [Ixx Iyy Izz]``, products zero), motor inertias ``Jm`` and gear ratios ``G``
are those of P. Corke & B. Armstrong-Helouvry, "A search for consensus among model
parameters reported for the PUMA 560 robot", ICRA 1994, as tabulated in Corke's
Robotics Toolbox (``mdl_puma560``). Armature is the reflected rotor inertia
``Jm * G**2``. Friction (Corke's ``B`` and ``Tc``) is left out: the URDF carries none.

Two deliberate departures, neither of which changes the dynamics: link 1's Ixx and
Izz (unknown; link 1 only ever turns about its own y axis) are set to Iyy/2 so the
tensor obeys the triangle inequality; the gear-ratio signs (motor direction) are
dropped since only ``G**2`` enters.
"""

import math

from . import Parameter, RobotDefinition
from .dh import DHRow, dh_to_spec

deg = math.pi / 180.0
_COM = [(0.0, 0.0, 0.0), (-0.3638, 0.006, 0.2275), (-0.0203, -0.0141, 0.070),
        (0.0, 0.019, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.032)]
_I = [(0.175, 0.35, 0.175), (0.13, 0.524, 0.539), (0.066, 0.086, 0.0125),
      (1.8e-3, 1.3e-3, 1.8e-3), (0.3e-3, 0.4e-3, 0.3e-3), (0.15e-3, 0.15e-3, 0.04e-3)]
_JM = [200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6]
_G = [62.6111, 107.815, 53.7063, 76.0364, 71.923, 76.686]
_QLIM = [(-160, 160), (-45, 225), (-225, 45), (-110, 170), (-100, 100), (-266, 266)]


def build(p):
    dh = [(0.0, math.pi / 2, 0.0), (p["a2"], 0.0, 0.0), (p["a3"], -math.pi / 2, p["d3"]),
          (0.0, math.pi / 2, p["d4"]), (0.0, -math.pi / 2, 0.0), (0.0, 0.0, 0.0)]
    rows = [
        DHRow(a=a, alpha=alpha, d=d, mass=p[f"m{i + 1}"], com=_COM[i],
              inertia=(_I[i][0], 0.0, 0.0, _I[i][1], 0.0, _I[i][2]),
              lower=_QLIM[i][0] * deg, upper=_QLIM[i][1] * deg,
              rotor_inertia=_JM[i], gear_ratio=_G[i])
        for i, (a, alpha, d) in enumerate(dh)
    ]
    return dh_to_spec("puma560", rows, "standard", comments=(
        "dynval catalogue: puma560 (standard DH, Corke & Armstrong-Helouvry ICRA 1994 parameters)",
        "Armature = rotor inertia * gear ratio^2, carried by the transmissions "
        "(drake:rotor_inertia, drake:gear_ratio).",
    ))


DEFINITION = RobotDefinition(
    name="puma560",
    summary="PUMA 560, standard DH, Armstrong/Corke parameters with rotor inertia as armature",
    source=("Corke & Armstrong-Helouvry, ICRA 1994, "
            "'A search for consensus among model parameters reported for the PUMA 560 robot'"),
    parameters=(
        Parameter("a2", 0.4318, "m", "DH a2 (upper-arm length)"),
        Parameter("a3", 0.0203, "m", "DH a3"),
        Parameter("d3", 0.15005, "m", "DH d3 (shoulder offset)"),
        Parameter("d4", 0.4318, "m", "DH d4 (forearm length)"),
        Parameter("m1", 0.0, "kg", "mass of link 1 (immaterial: its CoM is on the fixed axis)"),
        Parameter("m2", 17.4, "kg", "mass of link 2"),
        Parameter("m3", 4.8, "kg", "mass of link 3"),
        Parameter("m4", 0.82, "kg", "mass of link 4"),
        Parameter("m5", 0.34, "kg", "mass of link 5"),
        Parameter("m6", 0.09, "kg", "mass of link 6"),
        Parameter("g", 9.81, "m/s^2", "gravitational acceleration (along -z)"),
    ),
    build=build,
    poses=lambda p: {
        "zero": {f"joint{i}": 0.0 for i in range(1, 7)},
        "ready": {"joint1": 0.0, "joint2": math.pi / 2, "joint3": -math.pi / 2,
                  "joint4": 0.0, "joint5": 0.0, "joint6": 0.0},
        "nominal": {"joint1": 0.0, "joint2": math.pi / 4, "joint3": -math.pi,
                    "joint4": 0.0, "joint5": math.pi / 4, "joint6": 0.0},
    },
)
