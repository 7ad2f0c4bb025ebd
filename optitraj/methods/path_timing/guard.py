"""A call with a wall-clock limit, for a solver that can fail to return (Linux: a forked child).

Why: fatrop (inside casadi 3.8.2) has no wall-time option, and on some starts its restoration
phase never returns -- measured on two paper-004 Bezier plans (one in the collocated solve at
``mu_init`` 1e-3, one in a Bernstein solve): no output after iteration 88r / 17r, killed after
10 minutes. A Python thread cannot stop it (the call holds the interpreter), so the solve runs
in a forked child that sends its answer back through a pipe; a child that has not answered by
the deadline is killed and the caller falls back to IPOPT. The built solver is inherited by
the fork (copy-on-write), so nothing is rebuilt; the cost is one fork per solve (measured in
docs/path_timing.md). Where ``fork`` is unsafe or missing (not Linux) the call runs directly.
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import sys
import time
from collections.abc import Callable
from typing import Any


class NoAnswer(RuntimeError):
    """The guarded call did not answer within its time (the child was killed)."""


def available() -> bool:
    return sys.platform.startswith("linux") and hasattr(os, "fork")


def call_with_timeout(fn: Callable[[], Any], timeout_s: float) -> Any:
    """``fn()`` in a forked child, its result (pickled) back; ``NoAnswer`` after ``timeout_s``.

    An exception raised by ``fn`` in the child comes back as ``RuntimeError`` with its text.
    """
    if not available():
        return fn()
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: compute, send, leave without running the parent's cleanup
        code = 0
        try:
            os.close(r)
            try:
                payload = pickle.dumps(("ok", fn()), protocol=pickle.HIGHEST_PROTOCOL)
            except BaseException as e:  # noqa: BLE001 -- everything goes back to the parent
                payload = pickle.dumps(("err", f"{type(e).__name__}: {e}"))
            view = memoryview(len(payload).to_bytes(8, "little") + payload)
            while view:
                view = view[os.write(w, view):]
        except BaseException:  # noqa: BLE001
            code = 1
        finally:
            os._exit(code)
    os.close(w)
    buf = bytearray()
    done = False
    try:
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise NoAnswer(f"no answer within {timeout_s:.3g} s (the solve was killed)")
            ready, _, _ = select.select([r], [], [], left)
            if not ready:
                continue
            chunk = os.read(r, 1 << 16)
            if not chunk:
                break
            buf += chunk
        done = True
    finally:
        os.close(r)
        if not done:  # deadline, Ctrl-C, ...: the child must not outlive the call
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        os.waitpid(pid, 0)
    if len(buf) < 8:
        raise RuntimeError("the solver process ended without an answer")
    n = int.from_bytes(buf[:8], "little")
    status, value = pickle.loads(bytes(buf[8: 8 + n]))
    if status == "err":
        raise RuntimeError(value)
    return value
