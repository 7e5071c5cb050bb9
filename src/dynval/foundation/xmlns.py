"""XML namespaces dynval reads and writes in URDF files, defined once.

``DRAKE`` is Drake's URDF extension namespace, used for the rotor inertia and gear ratio of
a ``<transmission>``'s ``<actuator>`` (armature = rotor_inertia * gear_ratio^2).
``DRAKE_TAG`` is its lxml/ElementTree prefix, ``"{" + DRAKE + "}"``.
"""

DRAKE = "http://drake.mit.edu"
DRAKE_TAG = "{" + DRAKE + "}"
