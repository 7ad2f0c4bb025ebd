"""Executors: a local process pool (default) and Dask distributed, one interface.

``executor.map_unordered(fn, items)`` yields ``(item, result)`` as each finishes.
"""

from .local import LocalExecutor, WorkersLost
from .tasks import Task, run_task, task_key


def make_executor(workers: int = 1, scheduler: str | None = None):
    """Local process pool of ``workers``, or a Dask client when ``scheduler`` is given."""
    if scheduler:
        from .dask_executor import DaskExecutor

        return DaskExecutor(scheduler)
    return LocalExecutor(workers)


__all__ = ["LocalExecutor", "WorkersLost", "Task", "make_executor", "run_task", "task_key"]
