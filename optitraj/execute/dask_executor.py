"""Dask distributed executor: the same interface, on a running cluster (optional extra)."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import Any


def _reachable(address: str, timeout: float = 5.0) -> None:
    """Fail at once (OSError) when nothing listens at a ``tcp://host:port`` address.

    Why: ``Client`` retries a refused connection until its 30 s timeout, so a mistyped address
    took half a minute to report; a plain socket connect answers in milliseconds."""
    import socket
    from urllib.parse import urlsplit

    if "://" not in address:
        address = "tcp://" + address
    u = urlsplit(address)
    if u.scheme != "tcp" or not u.hostname or u.port is None:
        return  # other protocols (tls, ucx, inproc): leave the check to distributed
    with socket.create_connection((u.hostname, u.port), timeout=timeout):
        pass


class DaskExecutor:
    """Submit tasks to a Dask ``distributed`` scheduler at ``address`` (``tcp://host:port``).

    Dask reschedules the tasks of a worker that dies (``distributed.scheduler.allowed-failures``),
    so a killed worker does not lose records.
    """

    name = "dask"

    def __init__(self, address: str, timeout: float = 30.0):
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - depends on the environment
            raise RuntimeError("--scheduler needs dask distributed: pip install 'optitraj[dask]'") from None
        _reachable(address)
        self.client = Client(address, timeout=timeout)
        self.workers = len(self.client.scheduler_info().get("workers", {}))

    def map_unordered(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[tuple[Any, Any]]:
        from distributed import as_completed

        items = list(items)
        futures = self.client.map(fn, items, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        # Why: bind as_completed to OUR client's loop (another Client in the process may be
        # the default one)
        for fut in as_completed(futures, with_results=False):
            yield items[index[fut.key]], fut.result()

    def close(self) -> None:
        self.client.close()
