"""Where dynval caches: the one rule for every file it keeps between runs.

dynval keeps two caches, each a directory under one root: ``urdf`` (catalogue robots rendered to URDF, one file
per parameter variant: :mod:`dynval.model.catalogue.resolve`) and ``numba`` (the compiled core, numba's files checked
by :mod:`dynval.engines.lagrange.jit_cache`). The root is ``$DYNVAL_CACHE_DIR`` when set, else the platform's
convention for a user's caches: ``$XDG_CACHE_HOME/dynval`` (``~/.cache/dynval``) on Linux and other POSIX
systems, ``~/Library/Caches/dynval`` on macOS, ``%LOCALAPPDATA%\\dynval\\Cache`` on Windows (what
``platformdirs`` gives, without the dependency). Nothing is written into the installed package, so that
``pip uninstall`` and ``dynval cache --clear`` leave nothing behind.

Where the root cannot be written (a read-only home, a full disk), :func:`directory` falls back to a per-user
directory in the system's temporary directory (``dynval-UID``, mode 0700, owned by the user), with one
``dynval: note:`` line on stderr per process.
"""

from __future__ import annotations

import os
import stat
import sys
import tempfile
from pathlib import Path

#: the environment variable that puts every dynval cache under one directory (tests, CI, a shared machine)
ENV = "DYNVAL_CACHE_DIR"
#: the caches under the root: name -> what it holds (``dynval cache --info`` shows them in this order)
KINDS = {"urdf": "catalogue robots rendered to URDF, one file per --set variant",
         "numba": "the compiled core (numba's files, each checked by a SHA-256)"}
#: where dynval before this module let numba cache the compiled core: the installed package's own ``__pycache__``
#: (``pip uninstall`` left those files behind; ``dynval cache --clear`` removes them, ``*.nbi`` and ``*.nbc`` only)
PACKAGE_CACHE = Path(__file__).parent / "lagrange" / "__pycache__"
_noted: set[str] = set()
_probed: set[str] = set()


def note(message: str) -> None:
    """``dynval: note: message`` on stderr, once per process (the same message again is not repeated)."""
    if message not in _noted:
        _noted.add(message)
        print(f"dynval: note: {message}", file=sys.stderr, flush=True)


def root() -> Path:
    """The directory dynval caches in (absolute; not created here): ``$DYNVAL_CACHE_DIR``, else the platform's
    user cache directory with ``dynval`` appended (see the module docstring)."""
    if os.environ.get(ENV):
        return Path(os.path.abspath(os.path.expanduser(os.environ[ENV])))
    home = Path.home()
    if sys.platform == "win32":
        return Path(os.environ.get("LOCALAPPDATA") or home / "AppData" / "Local") / "dynval" / "Cache"
    if sys.platform == "darwin":
        return home / "Library" / "Caches" / "dynval"
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    return Path(xdg if os.path.isabs(xdg) else home / ".cache") / "dynval"  # XDG: a relative value is ignored


def fallback_root() -> Path:
    """The per-user directory in the system's temporary directory that :func:`directory` falls back to (not
    created here)."""
    try:
        user = str(os.getuid())
    except AttributeError:  # Windows: no uid; the temporary directory is per user there already
        user = os.environ.get("USERNAME", "user")
    return Path(tempfile.gettempdir()) / f"dynval-{user}"


def _writable(path: Path) -> Path:
    """``path``, created if need be and probed with a temporary file once per process; OSError when the file
    system refuses."""
    path.mkdir(parents=True, exist_ok=True)
    if str(path) not in _probed:
        tempfile.TemporaryFile(dir=path).close()
        _probed.add(str(path))
    return path


def _own_fallback(base: Path) -> None:
    """Create the fallback root private to the user (0700) and refuse one that someone else made (a shared
    /tmp: another user's directory or a link in its place would receive, or feed, this user's caches)."""
    base.mkdir(mode=0o700, exist_ok=True)
    st = os.lstat(base)
    if not stat.S_ISDIR(st.st_mode) or (hasattr(os, "getuid") and st.st_uid != os.getuid()):
        raise PermissionError(13, "not a directory of this user", str(base))


def directory(kind: str) -> Path:
    """The cache directory ``kind`` (a key of :data:`KINDS`, or a subdirectory name), created: ``root()/kind``,
    else ``fallback_root()/kind`` with one note; OSError when neither can be written."""
    primary = root()
    try:
        return _writable(primary / kind)
    except OSError as e:
        reason = e.strerror or type(e).__name__
    fallback = fallback_root()
    _own_fallback(fallback)
    path = _writable(fallback / kind)
    note(f"cache directory {primary} is not writable ({reason}); caching in {fallback} instead (set {ENV} to a "
         f"writable directory to keep the caches)")
    return path


def numba_user_dir() -> Path | None:
    """Where the compiled core is cached when ``NUMBA_CACHE_DIR`` is set (numba's own setting, which numba users
    expect to be obeyed): its ``dynval`` subdirectory; None when it is not set."""
    value = os.environ.get("NUMBA_CACHE_DIR")
    return Path(os.path.abspath(value)) / "dynval" if value else None


def locations() -> list[tuple[str, Path, str]]:
    """Every place dynval may have cached something, as (name, directory, glob pattern of dynval's files in
    it): the caches under :func:`root`, under :func:`fallback_root`, under ``NUMBA_CACHE_DIR`` when set, and
    the compiled files earlier versions wrote into the package (``dynval/engines/lagrange/__pycache__``, ``*.nb?``)."""
    out = [(kind, root() / kind, "**/*") for kind in KINDS]
    out += [(f"{kind} (fallback)", fallback_root() / kind, "**/*") for kind in KINDS]
    if (numba_dir := numba_user_dir()) is not None:
        out.append(("numba (NUMBA_CACHE_DIR)", numba_dir, "**/*"))
    out.append(("numba (in the package, earlier dynval)", PACKAGE_CACHE, "*.nb?"))
    return out
