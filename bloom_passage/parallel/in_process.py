"""The in-process backend (InProcess: each kernel here, in order, one at a time: the serial
behaviour, errors unchanged) and TaskProgress, the progress output over tasks that finish in
any order (the Ray backend's). Uses progress.progress."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator

from ..progress import progress


class InProcess:
    """Each kernel here, in order, one at a time: today's behaviour (errors unchanged)."""

    name = "in-process"
    workers = 1

    def map(
        self,
        kernel: Callable,
        tasks: Iterable,
        *,
        desc: str | None = None,
        unit: str = "task",
        window: int | None = None,
        stages: bool = False,
    ) -> Iterator:
        """kernel(task) for each task, in order, here (window: the Ray backend's; one here).
        desc: a progress over the tasks; stages=True: off a terminal, a line as each task
        starts, naming it (its label)."""
        tasks = list(tasks)
        if desc is not None:
            label = (lambda task: getattr(task, "label", "")) if stages else None
            tasks = progress(tasks, len(tasks), desc, unit=unit, stages=stages, label=label)
        for task in tasks:
            yield kernel(task)

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class TaskProgress:
    """Progress over finished tasks (Ray finishes them out of order): the shared progress
    output fed one item per finished task."""

    def __init__(self, total: int, desc: str | None, unit: str):
        self._iterator = iter(progress(iter(range(total)), total, desc, unit=unit)) if desc and total else None
        self._count, self._total = 0, total

    def update(self, finished: int) -> None:
        if self._iterator is None:
            return
        while self._count < finished:
            next(self._iterator)
            self._count += 1
        if self._count == self._total:
            next(self._iterator, None)  # the end: a last line or the bar closed
            self._iterator = None

    def close(self) -> None:
        if self._iterator is not None and hasattr(self._iterator, "close"):
            self._iterator.close()
        self._iterator = None
