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


def cpu() -> dict:
    """The CPU's model name and its widest vector ISA (AVX-512, AVX2, or none of them), from /proc/cpuinfo."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return {"cpu_model": platform.processor() or "unknown", "isa": "unknown"}
    fields = {k.strip(): v.strip() for k, v in (line.split(":", 1) for line in text.splitlines() if ":" in line)}
    flags = set(fields.get("flags", "").split())
    model = fields.get("model name", "unknown")
    isa = "AVX-512" if "avx512f" in flags else "AVX2" if "avx2" in flags else "SSE only"
    return {"cpu_model": model, "isa": isa}


def machine_info(*packages, **settings) -> dict:
    """The exact command, platform, CPU model and ISA, versions of Python, ``packages`` and dynval, CPU count,
    settings."""
    info = {
        "command": shlex.join(getattr(sys, "orig_argv", [sys.executable, *sys.argv])),
        "platform": platform.platform(),
        **cpu(),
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
