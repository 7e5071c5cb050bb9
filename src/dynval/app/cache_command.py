"""``dynval cache``: show (``--info``, the default) or empty (``--clear``) everything dynval caches.

The places are :func:`dynval.foundation.cache_dir.locations`: the rendered URDFs (every ``--set`` variant)
and the compiled
core under the cache root, the same under the per-user fallback, the compiled core under ``NUMBA_CACHE_DIR``
when set, and the compiled files earlier versions left in the installed package. Exit 0; 2 when a file could
not be removed (one line each) or the ``--json`` path cannot be written.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path

from ..foundation.cache_dir import ENV, KINDS, locations, root
from .outputs import check_output, write


def _files(path: Path, pattern: str) -> list[Path]:
    """dynval's files in the cache directory ``path`` (none when it does not exist)."""
    try:
        return sorted(p for p in path.glob(pattern) if p.is_file()) if path.is_dir() else []
    except OSError:
        return []


def _size(n: int) -> str:
    """``n`` bytes for people: 512 B, 21.7 kB, 1.2 MB (powers of 1000)."""
    for unit in ("B", "kB", "MB", "GB"):
        if n < 1000 or unit == "GB":
            return f"{n} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000
    return ""  # not reached


def survey() -> list[dict]:
    """One record per place of :func:`dynval.foundation.cache_dir.locations`: name, path, exists, files, bytes;
    the fallback,
    NUMBA_CACHE_DIR and in-package places only when they hold something."""
    out = []
    for name, path, pattern in locations():
        files = _files(path, pattern)
        if name in KINDS or files:
            out.append({"name": name, "path": str(path), "exists": path.is_dir(), "files": len(files),
                        "bytes": sum(p.stat().st_size for p in files), "pattern": pattern})
    return out


def _clear(place: dict) -> str | None:
    """Remove a place's files (the directory itself when it is dynval's alone); the reason when it fails."""
    path = Path(place["path"])
    try:
        if place["pattern"] == "**/*":
            shutil.rmtree(path)
        else:
            for p in _files(path, place["pattern"]):
                p.unlink()
    except FileNotFoundError:
        pass
    except OSError as e:
        return f"cannot remove {e.filename or path}: {e.strerror or type(e).__name__}"
    return None


def cmd_cache(args) -> int:
    """``dynval cache [--info | --clear] [--json FILE]``: a table of every cache (name, files, bytes, path), or
    each one removed and said so; the same records as JSON to FILE."""
    check_output(args.json, "--json")
    places = survey()
    where = f"{ENV}={root()}" if os.environ.get(ENV) else f"the user's cache directory {root()}"
    failures = []
    if args.clear:
        for place in places:
            if not place["files"] and not place["exists"]:
                continue
            failure = _clear(place)
            place["removed"] = failure is None
            if failure:
                failures.append(failure)
            else:
                print(f"removed {place['name']}: {place['path']} ({place['files']} files, {place['bytes']} bytes)")
        if not any(p.get("removed") for p in places):
            print(f"nothing to remove ({where})")
    else:
        print(f"dynval caches ({where}):")
        rows = [(p["name"], str(p["files"]), str(p["bytes"]), _size(p["bytes"]), p["path"]) for p in places]
        rows.insert(0, ("cache", "files", "bytes", "", "path"))
        w = [max(len(r[i]) for r in rows) for i in range(4)]
        for r in rows:
            print(f"  {r[0]:<{w[0]}}  {r[1]:>{w[1]}}  {r[2]:>{w[2]}}  {r[3]:>{w[3]}}  {r[4]}")
        total = sum(p["bytes"] for p in places)
        print(f"  total {sum(p['files'] for p in places)} files, {total} bytes ({_size(total)}); "
              f"'dynval cache --clear' removes them")
    for failure in failures:
        print(f"dynval: error: {failure}", file=sys.stderr)
    if args.json:
        for p in places:
            p.pop("pattern")
        write(args.json, json.dumps({"root": str(root()), "cleared": bool(args.clear), "caches": places},
                                    indent=2) + "\n")
    return 2 if failures else 0
