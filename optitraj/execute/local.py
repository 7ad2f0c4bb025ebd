"""Default executor: a local process pool (embedded, no server)."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures.process import BrokenProcessPool
from typing import Any


class LocalExecutor:
    """Run tasks in ``workers`` local processes (``workers=1``: in this process).

    A worker process that dies (killed, out of memory) breaks a ``ProcessPoolExecutor``; this
    executor then starts a fresh pool and resubmits every task that has not returned, up to
    ``max_restarts`` times, so a sweep still completes with every record exactly once.
    """

    name = "local"

    def __init__(self, workers: int = 1, max_restarts: int = 3):
        if workers < 1:
            raise ValueError("workers must be >= 1")
        self.workers = workers
        self.max_restarts = max_restarts

    def map_unordered(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[tuple[Any, Any]]:
        """Yield ``(item, fn(item))`` as each finishes."""
        pending = list(items)
        if self.workers == 1:
            for it in pending:
                yield it, fn(it)
            return
        restarts = 0
        ctx = mp.get_context("spawn")  # Why: fork + threads (BLAS, casadi) is unsafe
        while pending:
            done_ids = set()
            try:
                with cf.ProcessPoolExecutor(self.workers, mp_context=ctx) as pool:
                    futures = {pool.submit(fn, it): i for i, it in enumerate(pending)}
                    for fut in cf.as_completed(futures):
                        i = futures[fut]
                        res = fut.result()
                        done_ids.add(i)
                        yield pending[i], res
            except BrokenProcessPool:
                restarts += 1
                if restarts > self.max_restarts:
                    raise
            pending = [it for i, it in enumerate(pending) if i not in done_ids]

    def close(self) -> None:
        pass
