"""Default executor: a local process pool (embedded, no server)."""

from __future__ import annotations

import concurrent.futures as cf
import ctypes
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures.process import BrokenProcessPool
from typing import Any

_PR_SET_PDEATHSIG = 1


class WorkersLost(RuntimeError):
    """Worker processes died more often than ``max_restarts`` allows.

    The results yielded before this was raised are complete (a batch keeps their records).
    """


def _watch_parent(parent: int, period: float) -> None:
    while True:
        time.sleep(period)
        if os.getppid() != parent:
            os._exit(1)


def _die_with_parent(parent: int, period: float = 0.5) -> None:
    """Pool-worker initializer: end this worker as soon as ``parent`` is gone.

    Why: a SIGKILLed parent cannot shut its pool down, and its workers (and through them the
    multiprocessing resource tracker, which lives until every holder of its pipe is gone) would
    keep running under init. On Linux the kernel sends SIGKILL on the parent's death
    (``prctl(PR_SET_PDEATHSIG)``; the pool starts its workers from the thread that submits, which
    outlives them); elsewhere, and as a fallback, a daemon thread polls ``os.getppid()``.
    """
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - exotic libc
            pass
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)
    # Why: Ctrl-C in a terminal signals the whole process group; the parent decides (it stops
    # the pool and prints how to resume), so the workers must not die with a traceback each
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(parent, period), daemon=True,
                     name="optitraj-parent-watch").start()


class LocalExecutor:
    """Run tasks in ``workers`` local processes (``workers=1``: in this process).

    A worker process that dies (killed, out of memory) breaks a ``ProcessPoolExecutor``; this
    executor then starts a fresh pool and resubmits every task that has not returned, up to
    ``max_restarts`` times, so a sweep still completes with every record exactly once. One
    death more raises :class:`WorkersLost`. Workers end with the process that started them,
    even when it is killed (:func:`_die_with_parent`).
    """

    name = "local"

    def __init__(self, workers: int = 1, max_restarts: int = 3):
        if workers < 1:
            raise ValueError("workers must be >= 1")
        self.workers = workers
        self.max_restarts = max_restarts

    def map_unordered(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[tuple[Any, Any]]:
        """Yield ``(item, fn(item))`` as each finishes.

        Raises
        ------
        WorkersLost
            After more than ``max_restarts`` broken pools (the results yielded so far stand).
        """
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
                with cf.ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=_die_with_parent,
                                            initargs=(os.getpid(),)) as pool:
                    futures = {pool.submit(fn, it): i for i, it in enumerate(pending)}
                    try:
                        for fut in cf.as_completed(futures):
                            i = futures[fut]
                            res = fut.result()
                            done_ids.add(i)
                            yield pending[i], res
                    except KeyboardInterrupt:
                        # Why end the workers here: leaving the ``with`` waits for running solves
                        # (minutes); their records are simply not written, and --resume redoes them
                        procs = list((getattr(pool, "_processes", None) or {}).values())
                        pool.shutdown(wait=False, cancel_futures=True)
                        for proc in procs:
                            proc.terminate()
                        raise
            except BrokenProcessPool:
                restarts += 1
                if restarts > self.max_restarts:
                    left = len(pending) - len(done_ids)
                    raise WorkersLost(f"worker processes died {restarts} times (more than "
                                      f"max_restarts={self.max_restarts}); {left} task(s) not "
                                      "done") from None
            pending = [it for i, it in enumerate(pending) if i not in done_ids]

    def close(self) -> None:
        pass
