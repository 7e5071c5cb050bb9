"""The compiled functions' disk cache: numba's own files, each checked by a SHA-256 before numba reads it.

numba writes a compiled function as an index (.nbi) and a data file (.nbc) and reads them unchecked: a
truncated or garbled file ends a run in a traceback or kills the process. :func:`cached` gives a dispatcher
:class:`_CheckedCache`: a damaged file is removed with one ``dynval: note:`` line and the function compiled
again; a cache that cannot be read or written costs a compile, never the run.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import pickle
import sys

from numba.core import caching

#: what each file of the compiled functions' disk cache starts with, before the SHA-256 (32 bytes) of the rest,
#: numba's own content (:class:`_CheckedCacheFile`); a new format gets a new tag
CACHE_TAG = b"dynval numba cache 1\n"
_noted: set[str] = set()


def _note(message: str) -> None:
    """``dynval: note: message`` on stderr, once per process."""
    if message not in _noted:
        _noted.add(message)
        print(f"dynval: note: {message}", file=sys.stderr, flush=True)


class _CheckedCacheFile(caching.IndexDataCacheFile):
    """numba's index (.nbi) and data (.nbc) files, each written as :data:`CACHE_TAG`, the SHA-256 of the
    content and the content, and checked before numba unpickles it. A file that fails (truncated, garbled,
    written by another dynval, or unreadable once checked) is removed with a note and read as absent, so that
    numba compiles again and writes it anew (the file names and contents are numba's own)."""

    @contextlib.contextmanager
    def _open_for_write(self, filepath):
        content = io.BytesIO()
        yield content
        data = content.getvalue()
        with super()._open_for_write(filepath) as f:  # numba's: a temporary file, then an atomic rename
            f.write(CACHE_TAG + hashlib.sha256(data).digest() + data)

    def _checked(self, path, parse, absent):
        """``parse(content)`` of cache file ``path`` once its checksum holds; ``absent`` when there is no such
        file, or (after removing it, with a note) when it fails."""
        try:
            with open(path, "rb") as f:
                raw = f.read()
        except FileNotFoundError:
            return absent
        except OSError as e:  # a directory in its place, no permission: as absent (numba will fail to write it)
            _note(f"cannot read numba cache file {path} ({e.strerror}); compiling again")
            return absent
        head = len(CACHE_TAG) + hashlib.sha256().digest_size
        data = raw[head:]
        if raw[:len(CACHE_TAG)] == CACHE_TAG and raw[len(CACHE_TAG):head] == hashlib.sha256(data).digest():
            try:
                return parse(data)
            except Exception:  # numba's content that no longer loads: as damaged (a compile)
                pass
        with contextlib.suppress(OSError):
            os.unlink(path)
        _note(f"numba cache file {path} is damaged (fails its checksum: truncated, garbled or written by "
              f"another dynval); removed, compiling again (as on a first run)")
        return absent

    def _load_index(self):
        def parse(data):
            stream = io.BytesIO(data)
            if pickle.load(stream) != self._version:  # another numba's index: stale, not damaged
                return {}
            stamp, overloads = pickle.loads(stream.read())
            return overloads if stamp == self._source_stamp else {}  # the source changed: stale

        return self._checked(self._index_path, parse, {})

    def _load_data(self, name):
        return self._checked(self._data_path(name), pickle.loads, None)  # None: numba compiles


class _CheckedCache(caching.FunctionCache):
    """numba's per-function disk cache with :class:`_CheckedCacheFile` files; a load or a save that fails
    anyway (a numba that cannot rebuild a checked entry; a full or read-only disk) costs a compile or the
    cache, with a note, never the run."""

    def __init__(self, py_func):
        super().__init__(py_func)
        self._cache_file = _CheckedCacheFile(self._cache_path, self._impl.filename_base,
                                             self._impl.locator.get_source_stamp())

    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception as e:  # any failure to load a cache entry means: compile
            _note(f"numba could not load {self._py_func.__name__} from its cache in {self._cache_path} "
                  f"({type(e).__name__}: {e}); compiling again")
            with contextlib.suppress(Exception):
                self.flush()  # an empty index: the entry is compiled and written anew
            return None

    def save_overload(self, sig, data):
        try:
            super().save_overload(sig, data)
        except Exception as e:  # the function is compiled; only the cache is lost
            _note(f"numba could not write {self._py_func.__name__}'s cache in {self._cache_path} "
                  f"({type(e).__name__}: {e}); compiled for this run only")


def cached(dispatcher):
    """Give a numba dispatcher the checked disk cache (:class:`_CheckedCache`, in numba's cache directory:
    ``NUMBA_CACHE_DIR``, else the module's ``__pycache__``, else the user's cache directory) and return it;
    where none of them is writable, leave it compiling in memory, with a note (every run then compiles)."""
    if not hasattr(dispatcher, "py_func"):  # NUMBA_DISABLE_JIT: a plain Python function
        return dispatcher
    try:
        dispatcher._cache = _CheckedCache(dispatcher.py_func)  # what numba's enable_caching() does, checked
    except (RuntimeError, OSError):  # numba's "cannot cache function ...: no locator available for file ..."
        _note("numba finds no writable cache directory (NUMBA_CACHE_DIR, the package's __pycache__, the user's "
              "cache directory): the compiled core is compiled for this run only; set NUMBA_CACHE_DIR to a "
              "writable directory to keep it")
    return dispatcher


def is_cached(dispatcher) -> bool:
    """Whether the checked disk cache holds a compiled entry of ``dispatcher`` (its index lists one; the entry
    itself is checked when numba loads it): False without a cache, or when the index is absent or damaged."""
    cache = getattr(dispatcher, "_cache", None)
    if not isinstance(cache, _CheckedCache):
        return False
    try:
        return bool(cache._cache_file._load_index())
    except Exception:  # an index numba cannot read: as absent (the load will compile)
        return False
