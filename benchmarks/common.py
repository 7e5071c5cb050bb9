"""What every benchmark script shares: finding dynval, the machine record, the JSON file."""

import importlib.metadata
import json
import os
import platform
import shlex
import sys
from pathlib import Path

try:
    import dynval
except ImportError:  # not installed: use the source tree next to this folder
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    import dynval


def machine_info(*packages, **settings) -> dict:
    """The exact command, platform, versions of Python, ``packages`` and dynval, CPU count, settings."""
    info = {
        "command": shlex.join(getattr(sys, "orig_argv", [sys.executable, *sys.argv])),
        "platform": platform.platform(),
        "python": platform.python_version(),
        **{p: importlib.metadata.version(p) for p in packages},
        "dynval": dynval.__version__,
        "cpu_count": os.cpu_count(),
        **settings,
    }
    width = max(len(k) for k in info) + 2
    print("\n".join(f"{key + ':':<{width}}{value}" for key, value in info.items()) + "\n")
    return info


def write_json(path, info: dict, records) -> None:
    """Machine info and records, as one JSON document."""
    if path:
        with open(path, "w", encoding="utf-8") as f:
            json.dump({"info": info, "records": records}, f, indent=2)
        print(f"wrote {path}")
