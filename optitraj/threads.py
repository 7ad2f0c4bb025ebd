"""BLAS threads while a planner runs: one, decided here once for every planner and worker.

Why one: the problems planned here are small (KKT systems of a few thousand rows, 2-D LPs,
polynomials), and a second BLAS thread buys nothing but spinning. Measured on this project's
machine, ``waypoints_ipopt`` at 50 waypoints: 0.93 s of wall time for 1.85 s of CPU with the
default threads, 0.88 s for 0.88 s with one (IPOPT's MUMPS calls CasADi's own bundled OpenBLAS,
``libcasadi-tp-openblas``). Under ``optitraj batch --workers 2`` the spinning thread takes the
other worker's core. ``OPTITRAJ_BLAS_THREADS=N`` chooses another number (``0``: leave the
libraries alone). The caller's setting is restored when the planner returns.

threadpoolctl finds numpy's and scipy's OpenBLAS by name; CasADi's copy has a name of its own,
so a controller for it is registered here, and the library is loaded ahead of IPOPT's first use
(the same file IPOPT then uses) so that the limit reaches it from the first solve.
"""

from __future__ import annotations

import ctypes
import os
import sys
from contextlib import contextmanager, nullcontext
from pathlib import Path

_STATE: dict = {"controller": None, "casadi": False}


def _threads() -> int | None:
    raw = os.environ.get("OPTITRAJ_BLAS_THREADS", "1").strip()
    try:
        n = int(raw)
    except ValueError:
        return 1
    return None if n <= 0 else n


def _load_casadi_blas() -> bool:
    """Load CasADi's bundled OpenBLAS if CasADi is imported (True when it is there)."""
    mod = sys.modules.get("casadi")
    if mod is None:
        return False
    here = Path(mod.__file__).parent
    # the soname IPOPT's MUMPS links (the wheel also ships copies under other names)
    first = [here / "libcasadi-tp-openblas.so.0"]
    for lib in [p for p in first if p.exists()] or sorted(here.glob("libcasadi-tp-openblas*")):
        try:
            ctypes.CDLL(str(lib))
            return True
        except OSError:
            continue
    return True  # no such file on this platform: nothing more to find later


def _controller():
    """threadpoolctl's controller, rebuilt once CasADi (and its BLAS) has been imported."""
    if _STATE["controller"] is None or (not _STATE["casadi"] and "casadi" in sys.modules):
        try:
            import threadpoolctl as tp
        except ImportError:  # pragma: no cover - threadpoolctl is a dependency
            return None
        if not _STATE.get("registered"):

            class CasadiOpenBLAS(tp.OpenBLASController):
                filename_prefixes = ("libcasadi-tp-openblas",)

            tp.register(CasadiOpenBLAS)
            _STATE["registered"] = True
        _STATE["casadi"] = _load_casadi_blas()
        _STATE["controller"] = tp.ThreadpoolController()
    return _STATE["controller"]


@contextmanager
def planner_threads(limit: bool = True):
    """Run the body with the project's BLAS thread policy (see the module docstring);
    ``limit=False`` leaves the libraries as they are."""
    n = _threads() if limit else None
    ctl = None if n is None else _controller()
    with (nullcontext() if ctl is None else ctl.limit(limits=n, user_api="blas")):
        yield


def blas_info() -> list[dict]:
    """The BLAS libraries loaded in this process and their thread counts (for reports)."""
    ctl = _controller()
    return [] if ctl is None else [
        {k: i.get(k) for k in ("internal_api", "filepath", "num_threads", "version")}
        for i in ctl.info() if i.get("user_api") == "blas"]
