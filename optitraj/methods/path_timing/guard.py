"""A call with a wall-clock limit, for a solver that can fail to return.

Why: fatrop (inside casadi 3.8.2) has no wall-time option, and on some starts its restoration
phase never returns -- measured on two paper-004 Bezier plans (one in the collocated solve at
``mu_init`` 1e-3, one in a Bernstein solve): no output after iteration 88r / 17r, killed after
10 minutes. casadi releases the interpreter lock while it solves (measured: the main thread
kept running, 387 ticks of 10 ms in 4 s, beside a solve that never returned), so the solve runs
in a daemon thread and the caller waits for it with a deadline. A solve that misses it cannot
be stopped: its thread is abandoned (it keeps computing until the process exits) and the
caller must never use that solver object again (:class:`.jerk_fatrop.StageSolver` marks itself
``broken``); the caller falls back to IPOPT. Cost when nothing hangs: one thread per solve.

An abandoned thread is lowered to the weakest scheduling priority (nice 19; on Linux a thread
has its own): it still uses an otherwise idle core, but it no longer takes CPU time from the
rest of a long batch in the same worker process or from other processes (:data:`ABANDONED`
lists the native ids of those threads).

Tried first: a forked child per solve (it can be killed), 10-30 ms per solve for a ~290 MB
process (fork, copy-on-write pages, exit): the jerk solve at 10 waypoints went from 9.6x to
14.3x TOPP-RA's time. Not kept.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from typing import Any

ABANDONED: list[int] = []  # native thread ids of the abandoned calls in this process


class NoAnswer(RuntimeError):
    """The guarded call did not answer within its time (its thread was abandoned)."""


def call_with_timeout(fn: Callable[[], Any], timeout_s: float) -> Any:
    """``fn()`` in a daemon thread; its result, its exception, or ``NoAnswer`` after ``timeout_s``."""
    box: dict = {}

    def run() -> None:
        try:
            box["value"] = fn()
        except BaseException as e:  # noqa: BLE001 -- re-raised in the caller's thread
            box["error"] = e

    th = threading.Thread(target=run, name="optitraj-guarded-solve", daemon=True)
    th.start()
    th.join(timeout_s)
    if th.is_alive():
        _lower_priority(th)
        raise NoAnswer(f"no answer within {timeout_s:.3g} s (the solve was abandoned)")
    if "error" in box:
        raise box["error"]
    return box["value"]


def _lower_priority(th: threading.Thread) -> None:
    """nice 19 for the thread ``th`` (Linux: per thread; elsewhere nothing is changed)."""
    tid = th.native_id
    if tid is None:
        return
    ABANDONED.append(tid)
    try:
        os.setpriority(os.PRIO_PROCESS, tid, 19)
    except (AttributeError, OSError):  # not Linux, or not allowed: the thread keeps its priority
        pass
