"""yourdfpy, imported without trimesh until something uses trimesh.

dynval reads a URDF's XML through yourdfpy's parser (``URDF._parse_robot``), which needs nothing of trimesh;
but ``yourdfpy.urdf`` imports trimesh at its top, and trimesh imports scipy.spatial, scipy.optimize,
scipy.sparse and networkx: 1.0-1.5 s of a 2 s check on 2 cores of an AMD EPYC (4 s under load), against
0.1 s for yourdfpy's own modules. :func:`yourdfpy` imports yourdfpy with ``sys.modules["trimesh"]`` held by a
stand-in: yourdfpy's submodule imports (``trimesh.transformations`` and what it needs, numpy only) load the
real files, and the two names its signatures use as annotations while it is imported (``trimesh.Trimesh``,
``trimesh.Scene``) are placeholders. Once yourdfpy is imported the stand-in leaves ``sys.modules``: yourdfpy
alone holds it, and its first other use (yourdfpy's meshes and scenes) imports the real package and answers
from it; anyone else's ``import trimesh`` imports the real package as usual. Where trimesh is already
imported, yourdfpy is imported as is.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types

#: the trimesh names yourdfpy evaluates, as annotations, while it is imported
_ANNOTATIONS = frozenset({"Trimesh", "Scene"})


class _DeferredTrimesh(types.ModuleType):
    """``sys.modules["trimesh"]`` while trimesh is not needed: its package path (so that submodules load from
    the real files) and, on the first attribute it lacks, the real package."""

    def __init__(self, spec):
        super().__init__("trimesh")
        self.__spec__, self.__file__ = spec, spec.origin
        self.__path__ = list(spec.submodule_search_locations)
        self.annotating = True

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        if self.annotating and name in _ANNOTATIONS:
            return type(name, (), {"__module__": "trimesh", "__doc__": "placeholder of an annotation"})
        if sys.modules.get("trimesh") is self:  # used while yourdfpy is imported: the real package now
            del sys.modules["trimesh"]
        return getattr(importlib.import_module("trimesh"), name)


def yourdfpy() -> types.ModuleType:
    """The yourdfpy module, imported (once) with trimesh deferred (module docstring)."""
    if "yourdfpy" in sys.modules:
        return sys.modules["yourdfpy"]
    spec = None if "trimesh" in sys.modules else importlib.util.find_spec("trimesh")
    if spec is None or spec.submodule_search_locations is None:
        return importlib.import_module("yourdfpy")
    stand_in = sys.modules["trimesh"] = _DeferredTrimesh(spec)
    try:
        return importlib.import_module("yourdfpy")
    finally:  # yourdfpy keeps the stand-in; anyone else's "import trimesh" imports the real package
        stand_in.annotating = False
        if sys.modules.get("trimesh") is stand_in:
            del sys.modules["trimesh"]
