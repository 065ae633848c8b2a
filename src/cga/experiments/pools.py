"""Where work runs: this process, local worker processes, or a Dask cluster.

Everything in the core takes a :class:`concurrent.futures.Executor`.  This module
makes one from the command line's ``--workers N`` and ``--scheduler ADDRESS``.
Dask is an optional extra (``pip install 'cga[dask]'``) imported only here, when a
scheduler is named.
"""

from __future__ import annotations

from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from urllib.parse import urlsplit

from cga.errors import InputError

__all__ = ["open_executor", "local_pool", "die_with_parent", "check_address", "DependencyNotInstalled"]

#: The protocols a Dask scheduler listens on, as its address names them.
_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")


def check_address(address: str) -> str:
    """``address`` if it is a scheduler address, ``SCHEME://HOST:PORT`` or ``HOST:PORT``.

    Raises:
        ValueError: saying what an address looks like.
    """
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address
    try:
        parts = urlsplit("//" + rest)
        port = parts.port
    except ValueError:
        port = None
    if scheme not in _SCHEMES or not parts.hostname or port is None or parts.path or parts.query:
        raise ValueError(f"{address!r} is not a scheduler address (expected tcp://HOST:PORT, "
                         "e.g. tcp://10.0.0.5:8786)")
    return address


def die_with_parent() -> None:
    """Worker initializer: on Linux, the worker gets SIGKILL when its parent dies, so a
    killed ``cga`` leaves no orphans computing on."""
    import ctypes
    import signal
    import sys

    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except OSError:
            pass


def local_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` local processes that die with this one."""
    return ProcessPoolExecutor(max_workers=workers, initializer=die_with_parent)


class DependencyNotInstalled(ImportError):
    """An optional dependency is missing; the message says how to install it."""


@contextmanager
def open_executor(workers: int = 1, scheduler: str | None = None) -> Iterator[Executor | None]:
    """An executor for the duration of a ``with`` block.

    Args:
        workers: local processes; 1 means no executor (work runs in this process).
        scheduler: the address of a Dask scheduler (``tcp://host:8786``); then
            ``workers`` is ignored and the cluster's workers are used.
    """
    if scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise DependencyNotInstalled(
                "--scheduler needs Dask distributed: pip install 'cga[dask]'") from None
        try:
            client = Client(check_address(scheduler))
        except (OSError, TimeoutError) as exc:
            reason = str(exc).splitlines()[0][:120] if str(exc) else type(exc).__name__
            raise InputError("command line", "--scheduler",
                             f"cannot reach the Dask scheduler at {scheduler}: {reason}") from None
        try:
            yield client.get_executor()
        finally:
            client.close()
        return
    if workers <= 1:
        yield None
        return
    pool = local_pool(workers)
    try:
        yield pool
    finally:
        pool.shutdown()
