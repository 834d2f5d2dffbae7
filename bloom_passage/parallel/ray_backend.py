"""The Ray backend: Ray actors (ray_worker._Worker), each one process with one EGL context
(on a machine with several EGL devices, or a Ray cluster with GPUs, each actor takes its own
device), fed at most IN_FLIGHT tasks each. Results come back in order through a bounded
reorder buffer (at most `window` results are submitted but not yet handed on), so a video
streams to ffmpeg in order in flat memory. An actor that dies loses no task: its tasks are
submitted again to the others (or to it, restarted), and a result is handed on once whatever
happens. A kernel that raises ends the run with the task's label (the frame) in the
message, with the error's own type.

Uses ray_worker (Ray itself, the actor, the errors), worker_state (code_digest) and
in_process.TaskProgress (the progress over finished tasks)."""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field

from .in_process import TaskProgress
from .ray_worker import WorkerError, _cause, _relabelled, _Worker, import_ray, local_runtime_env
from .worker_state import code_digest

IN_FLIGHT = 2  # tasks queued per actor: one rendering, one waiting (hides the result's transfer)
TASK_RETRIES = 3  # times a task is submitted again after its worker died, before the run fails
ACTOR_RESTARTS = 2  # Ray restarts a dead actor this often (max_restarts) before it is gone
# Environment a worker takes from the driver: the shader folder and the cache location must be
# the driver's, or its frames would not be (the shaders are checked anyway: code_digest).
FORWARDED_ENV = ("BLOOM_PASSAGE_SHADER_DIR", "BLOOM_PASSAGE_CACHE", "LP_NUM_THREADS")
PROBE_SECONDS = 5.0  # how long a cluster's address may take to answer before --ray gives up


def _label(task, index: int) -> str:
    return getattr(task, "label", None) or f"task {index}"


@dataclass
class RayStats:
    submitted: int = 0
    retried: int = 0
    retried_tasks: list = field(default_factory=list)  # indices submitted again (a worker died)
    max_buffered: int = 0  # most results held at once, done or in flight, not yet handed on
    workers: list = field(default_factory=list)


class RayBackend:
    """Ray actors rendering tasks; see the module's header. address: "auto" joins the cluster
    this machine belongs to (RAY_ADDRESS, or a `ray start` here) or else starts a local one for
    this run; any other value is a cluster's address (HOST:PORT, or ray://HOST:PORT for Ray
    Client). workers: how many actors (default: one per GPU of the cluster, else one per
    node). Closing kills the actors and shuts down what it started."""

    name = "ray"

    def __init__(
        self,
        address: str = "auto",
        workers: int | None = None,
        *,
        window: int | None = None,
        env: dict | None = None,
        num_cpus: float = 1.0,
    ):
        self.ray = import_ray()
        self._started = False
        if not self.ray.is_initialized():
            self._init(address)
        try:
            gpus = int(self.ray.cluster_resources().get("GPU", 0))
            self.gpus = gpus > 0
            if workers is None:
                workers = gpus or max(1, len([n for n in self.ray.nodes() if n.get("Alive")]))
            self.workers = int(workers)
            self.window = max(int(window or 2 * IN_FLIGHT * self.workers), self.workers)
            self.env = {k: os.environ[k] for k in FORWARDED_ENV if k in os.environ}
            self.env.update(env or {})
            self.num_cpus = num_cpus
            self.stats = RayStats()
            self.actors = [self._spawn(rank) for rank in range(self.workers)]
            self._check_workers()
        except BaseException:
            self.close()
            raise

    def _init(self, address: str) -> None:
        import logging

        ray = self.ray
        # The runtime_env puts this copy of the package first on the workers' path: on this
        # machine the workers import it even from a checkout; elsewhere the path is absent and
        # the installed package is used (code_digest checks it is the same).
        options = dict(
            logging_level=logging.WARNING, include_dashboard=False, log_to_driver=True, runtime_env=local_runtime_env()
        )
        if address == "auto":
            try:
                ray.init(address="auto", **options)
            except ConnectionError:
                ray.init(**options)
        else:
            _probe(address)
            try:
                ray.init(address=address, **options)
            except (ConnectionError, ValueError, RuntimeError) as exc:
                raise WorkerError(
                    f"--ray {address}: cannot reach a Ray cluster there ({str(exc).splitlines()[0]})"
                ) from None
        self._started = True

    def _spawn(self, rank: int):
        ray = self.ray
        options = dict(max_restarts=ACTOR_RESTARTS, max_task_retries=0, num_cpus=self.num_cpus)
        if self.gpus:
            options["num_gpus"] = 1
        if self.env:
            options["runtime_env"] = {"env_vars": dict(self.env)}
        if self.workers > 1:
            options["scheduling_strategy"] = "SPREAD"
        return ray.remote(_Worker).options(**options).remote(rank, dict(self.env))

    def _check_workers(self) -> None:
        """Every worker up, with a GL context and the driver's shaders: else one error now."""
        expected = code_digest()
        for rank, actor in enumerate(self.actors):
            try:
                info = self.ray.get(actor.hello.remote())
            except self.ray.exceptions.RayError as exc:
                cause = _cause(exc)
                raise _relabelled(cause, f"worker {rank}") from None
            if info["digest"] != expected:
                raise WorkerError(
                    f"worker {rank} on {info['host']} has other shaders or code than this machine "
                    f"(digest {info['digest']} against {expected}): install the same bloom-passage "
                    "there"
                )
            self.stats.workers.append(info)

    def describe(self) -> str:
        hosts = sorted({w["host"] for w in self.stats.workers})
        gl = sorted({w["gl"] for w in self.stats.workers})
        return f"{self.workers} Ray worker(s) on {', '.join(hosts)} ({'; '.join(gl)})"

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
        """kernel(task) for each task, in task order, computed on the actors. At most
        `window` (default self.window) results are submitted and not yet handed on: the
        reorder buffer's bound. The progress (desc) counts tasks as they finish, in any order
        (stages: InProcess's; tasks finish here in any order, so none is named)."""
        ray = self.ray
        window = max(1, window or self.window)
        tasks = list(tasks)
        pending = deque(range(len(tasks)))  # not yet submitted (or to submit again)
        tries = [0] * len(tasks)
        running: dict = {}  # future -> (index, actor)
        load = {id(a): 0 for a in self.actors}
        done: dict[int, object] = {}  # the reorder buffer
        next_out = 0
        finished = 0
        bar = TaskProgress(len(tasks), desc, unit)

        def submit() -> None:
            while pending and pending[0] < next_out + window:
                actor = min(self.actors, key=lambda a: load[id(a)])
                if load[id(actor)] >= IN_FLIGHT:
                    return
                index = pending.popleft()
                running[actor.run.remote(kernel, tasks[index])] = (index, actor)
                load[id(actor)] += 1
                self.stats.submitted += 1

        try:
            submit()
            while next_out < len(tasks):
                if not running:
                    raise WorkerError("no task running and none to submit (every worker is gone)")
                ready, _ = ray.wait(list(running), num_returns=1)
                for future in ready:
                    index, actor = running.pop(future)
                    load[id(actor)] -= 1
                    try:
                        result = ray.get(future)
                    except ray.exceptions.RayTaskError as exc:
                        raise _relabelled(_cause(exc), _label(tasks[index], index)) from None
                    except (
                        ray.exceptions.RayActorError,
                        ray.exceptions.WorkerCrashedError,
                        ray.exceptions.ObjectLostError,
                    ) as exc:
                        tries[index] += 1
                        if tries[index] > TASK_RETRIES:
                            raise WorkerError(
                                f"{_label(tasks[index], index)}: its worker died {tries[index]} times "
                                f"({type(exc).__name__})"
                            ) from None
                        self.stats.retried += 1
                        self.stats.retried_tasks.append(index)
                        pending.appendleft(index)
                        continue
                    if index >= next_out and index not in done:  # once, whatever was retried
                        done[index] = result
                        finished += 1
                        bar.update(finished)
                self.stats.max_buffered = max(self.stats.max_buffered, len(done) + len(running))
                while next_out in done:
                    result = done.pop(next_out)
                    next_out += 1
                    submit()
                    yield result
                submit()
        finally:
            for future in running:
                try:
                    ray.cancel(future)
                except Exception:  # noqa: BLE001 - cancelling is best effort; close() kills the actors
                    pass
            bar.close()

    def close(self) -> None:
        """Kill the actors (their outstanding tasks with them), and shut down Ray if this
        backend started or joined it."""
        for actor in getattr(self, "actors", []):
            try:
                self.ray.kill(actor, no_restart=True)
            except Exception:  # noqa: BLE001
                pass
        self.actors = []
        if self._started and self.ray.is_initialized():
            self.ray.shutdown()
        self._started = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _probe(address: str) -> None:
    """WorkerError at once when nothing answers at a cluster's HOST:PORT (Ray itself retries
    an unreachable address for minutes)."""
    import socket

    host, _, port = address.removeprefix("ray://").rpartition(":")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=PROBE_SECONDS).close()
    except (OSError, ValueError) as exc:
        raise WorkerError(
            f"--ray {address}: no Ray cluster answers there ({getattr(exc, 'strerror', None) or exc})"
        ) from None
