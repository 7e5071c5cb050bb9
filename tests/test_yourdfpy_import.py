"""yourdfpy without trimesh until trimesh is used (dynval.formats.yourdfpy_import): the same model, a real
trimesh after.

Each case runs in a fresh process (what is imported is the point), on a catalogue URDF.
"""

import os
import subprocess
import sys

import dynval

#: the model of a URDF as numbers, printed by each process
MODEL = ("import hashlib, numpy as np\n"
         "def digest(m):\n"
         "    arrays = (m.mass, m.com, m.inertia, m.placement, m.axes)\n"
         "    return hashlib.sha256(b''.join(np.ascontiguousarray(a).tobytes() for a in arrays)).hexdigest()\n")


def _run(code: str, tmp_path) -> list[str]:
    env = {**os.environ, "DYNVAL_CACHE_DIR": str(tmp_path / "cache")}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout.split()


def test_reading_a_urdf_imports_neither_trimesh_nor_scipy(tmp_path):
    path = dynval.load("panda").urdf_path
    got = _run(MODEL + "import sys\nfrom dynval.formats.urdf import load_model\n"
               f"m = load_model({str(path)!r})\n"
               "print(digest(m), 'trimesh.base' in sys.modules, 'scipy' in sys.modules, 'networkx' in sys.modules)\n"
               # then trimesh as a user imports it: the real package, also behind yourdfpy's name for it
               "import trimesh, yourdfpy.urdf\n"
               "print(trimesh.Trimesh.__module__, sys.modules['trimesh'] is trimesh, type(trimesh).__name__,\n"
               "      yourdfpy.urdf.trimesh.Scene is trimesh.Scene)\n"
               f"robot = yourdfpy.URDF.load({str(path)!r}, build_scene_graph=True, load_meshes=False)\n"
               "print(type(robot.scene).__name__, len(robot.scene.graph.nodes) > 1)\n", tmp_path)
    plain = _run(MODEL + "import trimesh\nfrom dynval.formats.urdf import load_model\n"  # trimesh first: no stand-in
                 f"print(digest(load_model({str(path)!r})))\n", tmp_path)
    assert got == [plain[0], "False", "False", "False", "trimesh.base", "True", "module", "True", "Scene", "True"]
