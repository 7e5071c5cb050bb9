"""``dynval.checks.sweep.cluster``: a dask.distributed scheduler's executor for a sweep, every step of the
connect bounded.

A dask address is parsed, then probed for a scheduler's handshake, then connected, each step bounded
(:data:`DASK_BOUND` in all); a peer that is not a scheduler is named.
"""

from __future__ import annotations

import concurrent.futures as cf
import ipaddress
import socket
import struct
import threading
import time
from collections.abc import Callable

from ...errors import ParameterError, one_line

DASK_CONNECT_TIMEOUT = 5.0
"""Seconds for the TCP connect to a dask scheduler (on a LAN it takes milliseconds; a host that drops the
SYN would otherwise hold the connect for the kernel's ~2 min of retries)."""

DASK_HANDSHAKE_TIMEOUT = 3.0
"""Seconds to wait for the scheduler's first bytes after connecting: a dask scheduler writes its handshake as
soon as it accepts (4-21 ms measured from a LocalCluster on a loaded 2-core machine). dask's own connect
reads it without a time limit, which is the silent hang on a listener that is not a scheduler."""

DASK_PROBE_TIMEOUT = 1.0
"""Seconds to wait for the answer to a ``HEAD / HTTP/1.0`` sent to a peer that stayed silent (to say
"an HTTP server answered" rather than only "no handshake")."""

DASK_CLIENT_TIMEOUT = 5.0
"""Seconds for ``dask.distributed.Client(...)`` once the handshake was seen (0.04-0.11 s measured on a
LocalCluster, the same machine)."""

DASK_BOUND = DASK_CONNECT_TIMEOUT + DASK_HANDSHAKE_TIMEOUT + DASK_PROBE_TIMEOUT + DASK_CLIENT_TIMEOUT + 1.0
"""Longest ``--executor dask://...`` takes to connect or fail, seconds (the sum of the steps' bounds, and 1 s
for the client thread to report)."""


def parse_dask_address(address, option: str = "executor") -> tuple[str, int]:
    """``dask://HOST:PORT`` (an IPv6 host in brackets) as (host, port), or a one-line ParameterError naming
    ``option`` and what is wrong.

    >>> parse_dask_address("dask://[::1]:8786")
    ('::1', 8786)
    """
    where = f"{option} {address!r}"
    if not isinstance(address, str) or not address.startswith("dask://"):
        raise ParameterError(f"{where}: expected dask://HOST:PORT")
    rest = address.removeprefix("dask://")
    if any(c in rest for c in "/?#@") or not rest.isprintable():
        raise ParameterError(f"{where}: expected dask://HOST:PORT, nothing else")
    if rest.startswith("["):
        host, bracket, port = rest[1:].partition("]")
        if not bracket:
            raise ParameterError(f"{where}: '[' is not closed (an IPv6 host is written dask://[::1]:8786)")
        if port and not port.startswith(":"):
            raise ParameterError(f"{where}: expected ':PORT' after ']' (dask://[::1]:8786)")
        try:
            ipaddress.IPv6Address(host)
        except ValueError:
            raise ParameterError(f"{where}: {host!r} is not an IPv6 address") from None
        port = port[1:]
    else:
        host, colon, port = rest.rpartition(":")
        if not colon:
            host, port = rest, ""
        if ":" in host:
            raise ParameterError(f"{where}: an IPv6 host is written in brackets, dask://[::1]:8786")
    if not host:
        raise ParameterError(f"{where}: no host (expected dask://HOST:PORT)")
    if not port:
        raise ParameterError(f"{where}: no port (expected dask://HOST:PORT; a scheduler's default is 8786)")
    if not (port.isascii() and port.isdigit()):
        raise ParameterError(f"{where}: port {port!r} is not a number")
    if not 1 <= int(port) <= 65535:
        raise ParameterError(f"{where}: port {int(port)} is out of range 1-65535")
    return host, int(port)


def _first_bytes(sock: socket.socket, n: int, seconds: float) -> bytes | None:
    """The first bytes the peer sends within ``seconds``, once there are ``n`` (or it closed, or time is up;
    at most 256): None if it sent nothing, b"" if it closed without a byte."""
    data = b""
    deadline = time.monotonic() + seconds
    while len(data) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            break
        sock.settimeout(left)
        try:
            chunk = sock.recv(256 - len(data))
        except TimeoutError:
            break
        except OSError:
            chunk = b""
        if not chunk:
            return data
        data += chunk
    return data or None


def _is_dask_handshake(data: bytes) -> bool:
    """dask's TCP frames start with the message's length and its number of frames (two native uint64)."""
    if len(data) < 16:
        return False
    total, frames = struct.unpack("=QQ", data[:16])
    return 16 <= total < 2**24 and 1 <= frames <= 64


def _what_answered(data: bytes) -> str:
    """The peer's first bytes as a phrase: the protocol when known, else the bytes themselves."""
    head = data.split(b"\r\n")[0].split(b"\n")[0][:60].decode("latin-1")
    if data.startswith(b"HTTP/"):
        return f"an HTTP server answered ({head!r})"
    if data.startswith(b"SSH-"):
        return f"an SSH server answered ({head!r})"
    return f"something that is not a dask scheduler answered ({data[:24]!r})"


def probe_dask(host: str, port: int, where: str = "dask") -> None:
    """Connect to ``host:port`` and wait for a dask scheduler's handshake; a one-line ParameterError that says
    what answered otherwise, within ``DASK_CONNECT_TIMEOUT + DASK_HANDSHAKE_TIMEOUT + DASK_PROBE_TIMEOUT``."""
    try:
        sock = socket.create_connection((host, port), timeout=DASK_CONNECT_TIMEOUT)
    except ConnectionRefusedError:
        raise ParameterError(f"{where}: connection refused (nothing listens on port {port})") from None
    except socket.gaierror as e:
        raise ParameterError(f"{where}: cannot resolve host {host!r} ({e.strerror})") from None
    except TimeoutError:
        raise ParameterError(f"{where}: no answer to connect within {DASK_CONNECT_TIMEOUT:g} s") from None
    except OSError as e:
        raise ParameterError(f"{where}: cannot connect ({e.strerror or one_line(e)})") from None
    with sock:
        data = _first_bytes(sock, 16, DASK_HANDSHAKE_TIMEOUT)
        if data is None:  # silent: an HTTP server waits for a request, a bare listener for anything
            try:
                sock.sendall(b"HEAD / HTTP/1.0\r\n\r\n")
            except OSError:
                pass
            reply = _first_bytes(sock, 5, DASK_PROBE_TIMEOUT)
            if reply and reply.startswith(b"HTTP/"):
                raise ParameterError(f"{where}: {_what_answered(reply)}, not a dask scheduler")
            raise ParameterError(f"{where}: connected but no dask handshake within {DASK_HANDSHAKE_TIMEOUT:g} s "
                                 "(not a dask scheduler)")
        if data == b"":
            raise ParameterError(f"{where}: connected, then the peer closed without a dask handshake")
        if not _is_dask_handshake(data):
            raise ParameterError(f"{where}: {_what_answered(data)}, not a dask scheduler")


def dask_executor(address: str, option: str = "executor") -> tuple[cf.Executor, Callable[[], None]]:
    """(executor, close) of the dask.distributed scheduler at ``dask://HOST:PORT``, within :data:`DASK_BOUND`.

    The address is checked (:func:`parse_dask_address`), the port probed for a scheduler's handshake
    (:func:`probe_dask`), and ``Client(...)`` is given :data:`DASK_CLIENT_TIMEOUT`; each failure is a
    one-line ParameterError naming ``option`` and what answered. Needs the extra ``dynval[dask]``.
    """
    host, port = parse_dask_address(address, option)
    where = f"{option} {address}"
    try:
        from dask.distributed import Client
    except ImportError:
        raise ParameterError(f"{where}: dask.distributed is not installed (pip install 'dynval[dask]')") from None
    probe_dask(host, port, where)
    box: dict = {}

    def connect():
        try:
            box["client"] = Client(f"tcp://{f'[{host}]' if ':' in host else host}:{port}",
                                   timeout=DASK_CLIENT_TIMEOUT, set_as_default=False)
        except Exception as e:  # noqa: BLE001 - reported in one line below
            box["error"] = e

    thread = threading.Thread(target=connect, name="dynval-dask-client", daemon=True)
    thread.start()
    thread.join(DASK_CLIENT_TIMEOUT + 1.0)
    if "client" in box:
        return box["client"].get_executor(), box["client"].close
    if thread.is_alive():
        raise ParameterError(f"{where}: the scheduler's handshake came, but the client did not connect within "
                             f"{DASK_CLIENT_TIMEOUT:g} s")
    raise ParameterError(f"{where}: the scheduler answered, but the client failed: {one_line(box['error'])}")
