"""Dask distributed executor: the same interface, on a running cluster (optional extra)."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import Any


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
