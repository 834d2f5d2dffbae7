"""One seam for parallel work (issue 19): independent frames and diagnostic runs as tasks.

A task is a frozen dataclass of everything its result depends on, and a kernel is a
module-level function of one task (FilmFrame -> film_frame, RawFrame -> raw_frame,
TemporalChunk -> temporal_chunk; the diagnostics define their own): a pure function of its
inputs, so any process that holds the same shaders computes the same result. Kernels
take their compiled Renderer or Pipeline from this process's own cache (renderer_for,
pipeline_for), so a worker compiles each program once and renders many tasks with it.

Two backends share one interface, map(kernel, tasks) -> results in task order:
- InProcess (the default): each kernel runs here, one after another, today's behaviour.
- RayBackend (the optional extra, pip install 'bloom-passage[ray]'): Ray actors, each one
  process with one EGL context (on a machine with several EGL devices, or a Ray cluster
  with GPUs, each actor takes its own device), fed at most IN_FLIGHT tasks each. Results
  come back in order through a bounded reorder buffer (at most `window` results are
  submitted but not yet handed on), so a video streams to ffmpeg in order in flat memory.
  An actor that dies loses no task: its tasks are submitted again to the others (or to it,
  restarted), and a result is handed on once whatever happens. A kernel that raises ends
  the run with the task's label (the frame) in the message, with the error's own type.

Temporal flights depend on their history, so frames() splits one into contiguous chunks
(plan_chunks), each flying SEAM_WARMUP frames of the same fixed clock (and of the same
jitter sequence) before its first frame; chunk 0 starts at frame 0 as the serial run does
and is identical to it. The seam (a chunk's first frame against the serial run's) is
measured in docs/cluster.md. Film and raw frames are independent: bit-identical whichever
backend renders them.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import hashlib
import math
import os
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Iterator

import numpy as np

from . import sequence
from .progress import progress
from .state import FrameState

RAY_EXTRA = "pip install 'bloom-passage[ray]'"
IN_FLIGHT = 2            # tasks queued per actor: one rendering, one waiting (hides the result's transfer)
TASK_RETRIES = 3         # times a task is submitted again after its worker died, before the run fails
ACTOR_RESTARTS = 2       # Ray restarts a dead actor this often (max_restarts) before it is gone
SEAM_WARMUP = 16         # frames a temporal chunk flies before its first frame (sequence.WARMUP_FRAMES)
CHUNK_FRAMES = 48        # at most this many frames per temporal chunk (16 warm-up frames: 1/3 extra work)
# Environment a worker takes from the driver: the shader folder and the cache location must be
# the driver's, or its frames would not be (the shaders are checked anyway: code_digest).
FORWARDED_ENV = ("BLOOM_PASSAGE_SHADER_DIR", "BLOOM_PASSAGE_CACHE", "LP_NUM_THREADS")


class RayMissing(RuntimeError):
    """--ray was asked for without Ray installed; the message names the extra."""


class WorkerError(RuntimeError):
    """A worker could not start, or a task lost its worker too often."""


# ---------------------------------------------------------------------------- worker state
def _items(defines) -> tuple:
    return tuple(sorted(dict(defines or {}).items()))


@functools.lru_cache(maxsize=16)
def _renderer(define_items: tuple):
    from .renderer import Renderer

    return Renderer(defines=dict(define_items))


def renderer_for(defines=None):
    """This process's Renderer for these defines (made, and its programs compiled, once)."""
    return _renderer(_items(defines))


@functools.lru_cache(maxsize=4)
def _pipeline(name: str, define_items: tuple, shutter_angle: float):
    from .pipeline import Pipeline

    return Pipeline(name, dict(define_items), shutter_angle=shutter_angle)


def pipeline_for(name: str, defines=None, shutter_angle: float | None = None):
    """This process's Pipeline of that name and defines (its history reset by the caller)."""
    from .pipeline import DEFAULT_SHUTTER_ANGLE

    return _pipeline(name, _items(defines), DEFAULT_SHUTTER_ANGLE if shutter_angle is None else float(shutter_angle))


def code_digest() -> str:
    """sha256 of the shader folder's files and the package's Python files (names and bytes):
    a worker whose digest differs from the driver's would render other frames."""
    from .resources import shader_dir

    digest = hashlib.sha256()
    for root, pattern in ((shader_dir(), "*"), (Path(__file__).resolve().parent, "*.py")):
        for path in sorted(p for p in root.rglob(pattern) if p.is_file() and "__pycache__" not in p.parts):
            digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


# ---------------------------------------------------------------------------- tasks and kernels
@dataclass(frozen=True)
class FilmFrame:
    """Frame k of the film of the fixed-clock flight from `state` (sequence.film_frame)."""

    state: FrameState
    k: int
    fps: float
    instants: int = sequence.FILM_INSTANTS
    supersample: int = sequence.FILM_SUPERSAMPLE
    shutter_angle: float = sequence.FILM_SHUTTER_ANGLE
    defines: tuple = ()

    @property
    def label(self) -> str:
        return f"film frame {self.k}"


def film_frame(task: FilmFrame) -> np.ndarray:
    return sequence.film_frame(renderer_for(task.defines), task.state, task.k, task.fps, instants=task.instants,
                               supersample=task.supersample, shutter_angle=task.shutter_angle)


@dataclass(frozen=True)
class RawFrame:
    """Frame k of the raw pipeline's flight from `state` (one sample per pixel at its instant)."""

    state: FrameState
    k: int
    fps: float
    defines: tuple = ()

    @property
    def label(self) -> str:
        return f"frame {self.k}"


def raw_frame(task: RawFrame) -> np.ndarray:
    return renderer_for(task.defines).render(task.state.advanced(task.k, task.fps))


@dataclass(frozen=True)
class TemporalChunk:
    """Frames start .. start+count-1 of a temporal pipeline's flight from `state`, after
    `warmup` frames of the same clock and jitter sequence (the history of the serial run is
    the one of all frames before start; warmup == start reproduces it exactly)."""

    state: FrameState
    start: int
    count: int
    fps: float
    warmup: int
    pipeline: str = sequence.DEFAULT_PIPELINE
    defines: tuple = ()
    shutter_angle: float | None = None

    @property
    def label(self) -> str:
        return f"frames {self.start}..{self.start + self.count - 1}"


def temporal_chunk(task: TemporalChunk) -> np.ndarray:
    """(count, H, W, 3) uint8."""
    runner = pipeline_for(task.pipeline, task.defines, task.shutter_angle)
    first = task.start - task.warmup
    runner.reset(frame_index=first)
    out = []
    for k in range(first, task.start + task.count):
        image = runner.render(sequence.on_clock(task.state, k, task.fps))
        if k >= task.start:
            out.append(image)
    return np.stack(out)


def plan_chunks(count: int, workers: int, warmup: int = SEAM_WARMUP,
                chunk_frames: int = CHUNK_FRAMES) -> list[tuple[int, int, int]]:
    """(start, count, warmup) of contiguous chunks covering frames 0..count-1: at least one
    per worker (when there are frames enough), none longer than chunk_frames, as even as
    possible; a chunk warms min(warmup, start) frames (chunk 0 none: it is the serial run's)."""
    if count < 1 or workers < 1 or chunk_frames < 1:
        raise ValueError(f"plan_chunks needs count, workers and chunk_frames >= 1, got {count}, {workers}, {chunk_frames}")
    chunks = min(count, max(workers, math.ceil(count / chunk_frames)))
    edges = [round(i * count / chunks) for i in range(chunks + 1)]
    return [(a, b - a, min(warmup, a)) for a, b in zip(edges, edges[1:])]


# ---------------------------------------------------------------------------- backends
def _label(task, index: int) -> str:
    return getattr(task, "label", None) or f"task {index}"


class InProcess:
    """Each kernel here, in order, one at a time: today's behaviour (errors unchanged)."""

    name = "in-process"
    workers = 1

    def map(self, kernel: Callable, tasks: Iterable, *, desc: str | None = None, unit: str = "task",
            window: int | None = None) -> Iterator:
        """kernel(task) for each task, in order, here (window: the Ray backend's; one here)."""
        tasks = list(tasks)
        items = (kernel(task) for task in tasks)
        yield from (items if desc is None else _progress(items, len(tasks), desc, unit))

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _import_ray():
    try:
        import ray
    except ImportError:
        raise RayMissing(f"--ray needs Ray, which is not installed: {RAY_EXTRA}") from None
    return ray


def ray_available() -> bool:
    """Whether Ray imports (slow: ray_installed() asks without importing it)."""
    try:
        _import_ray()
    except RayMissing:
        return False
    return True


def ray_installed() -> bool:
    """Whether a `ray` package is installed, without importing it (the option check)."""
    import importlib.util

    try:
        return importlib.util.find_spec("ray") is not None
    except (ImportError, ValueError):
        return False


def local_runtime_env() -> dict:
    """The runtime_env of a local cluster's workers: they import this very copy of the
    package (a source checkout or a worktree, not only an installed one)."""
    root = str(Path(__file__).resolve().parent.parent)
    path = os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH", "")) if p)
    return {"env_vars": {"PYTHONPATH": path}}


# -- EGL devices (a worker on a machine with several takes its own)
_EGL_CUDA_DEVICE_NV = 0x323A


def egl_devices() -> list[int | None]:
    """One entry per EGL device of this machine (EGL_EXT_device_enumeration), in the order
    glcontext's device_index counts them: the CUDA index of an NVIDIA device
    (EGL_CUDA_DEVICE_NV), else None. Empty where EGL lacks the extension."""
    try:
        egl = ctypes.CDLL(ctypes.util.find_library("EGL") or "libEGL.so.1")
    except OSError:
        return []
    lookup = egl.eglGetProcAddress
    lookup.restype, lookup.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
    query_address = lookup(b"eglQueryDevicesEXT")
    if not query_address:
        return []
    query = ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
                             ctypes.POINTER(ctypes.c_int))(query_address)
    devices, found = (ctypes.c_void_p * 32)(), ctypes.c_int(0)
    if not query(32, devices, ctypes.byref(found)):
        return []
    attrib_address = lookup(b"eglQueryDeviceAttribEXT")
    attrib = (ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_ssize_t))
              (attrib_address) if attrib_address else None)
    out = []
    for i in range(found.value):
        value = ctypes.c_ssize_t(-1)
        cuda = attrib is not None and attrib(devices[i], _EGL_CUDA_DEVICE_NV, ctypes.byref(value))
        out.append(int(value.value) if cuda else None)
    return out


def choose_device(rank: int, gpu_ids: list, devices: list) -> int | None:
    """The EGL device index a worker takes: the device of the GPU Ray gave it (by CUDA index
    where EGL tells it, else the GPU id as the index), or, with no GPU from Ray on a machine
    of several EGL devices, device rank mod their number; None (the default device) when
    there is one device or none."""
    if gpu_ids:
        gpu = int(gpu_ids[0])
        if gpu in devices:
            return devices.index(gpu)
        return gpu if gpu < len(devices) else None
    if len(devices) > 1:
        return rank % len(devices)
    return None


class _Worker:
    """A Ray actor: one process, one EGL context, this module's caches of compiled renderers."""

    def __init__(self, rank: int, env: dict):
        os.environ.update(env)
        import ray

        ids = ray.get_gpu_ids()
        self.device = choose_device(rank, ids, egl_devices())
        if self.device is not None:
            os.environ["GLCONTEXT_DEVICE_INDEX"] = str(self.device)     # glcontext's EGL device_index

    def hello(self) -> dict:
        """Who this worker is; makes its GL context (an error here is the worker's, one line)."""
        import socket

        from .gl import renderer_string

        return {"pid": os.getpid(), "host": socket.gethostname(), "device": self.device,
                "gl": renderer_string(), "digest": code_digest()}

    def run(self, kernel: Callable, task):
        return kernel(task)

    def pid(self) -> int:
        return os.getpid()


def _cause(error):
    """The exception a Ray task raised (RayTaskError wraps it), else the error itself."""
    cause = getattr(error, "cause", None)
    return cause if isinstance(cause, BaseException) else error


def _relabelled(error: BaseException, label: str) -> BaseException:
    """The task's error with its label in front, of the same type where that type takes a
    message (ValueError, ShaderCompileError, ...), else a WorkerError."""
    text = f"{label}: {error}"
    try:
        out = type(error)(text)
        if str(out) == text:
            return out
    except Exception:  # noqa: BLE001 - a type that wants other arguments
        pass
    return WorkerError(f"{label}: {type(error).__name__}: {error}")


@dataclass
class RayStats:
    submitted: int = 0
    retried: int = 0
    retried_tasks: list = field(default_factory=list)    # indices submitted again (a worker died)
    max_buffered: int = 0          # most results held at once, done or in flight, not yet handed on
    workers: list = field(default_factory=list)


class RayBackend:
    """Ray actors rendering tasks; see the module's header. address: "auto" joins the cluster
    this machine belongs to (RAY_ADDRESS, or a `ray start` here) or else starts a local one for
    this run; any other value is a cluster's address (HOST:PORT, or ray://HOST:PORT for Ray
    Client). workers: how many actors (default: one per GPU of the cluster, else one per
    node). Closing kills the actors and shuts down what it started."""

    name = "ray"

    def __init__(self, address: str = "auto", workers: int | None = None, *, window: int | None = None,
                 env: dict | None = None, num_cpus: float = 1.0):
        self.ray = _import_ray()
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
        options = dict(logging_level=logging.WARNING, include_dashboard=False, log_to_driver=True,
                       runtime_env=local_runtime_env())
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
                raise WorkerError(f"--ray {address}: cannot reach a Ray cluster there ({str(exc).splitlines()[0]})") \
                    from None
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
                raise WorkerError(f"worker {rank} on {info['host']} has other shaders or code than this machine "
                                  f"(digest {info['digest']} against {expected}): install the same bloom-passage "
                                  "there")
            self.stats.workers.append(info)

    def describe(self) -> str:
        hosts = sorted({w["host"] for w in self.stats.workers})
        gl = sorted({w["gl"] for w in self.stats.workers})
        return f"{self.workers} Ray worker(s) on {', '.join(hosts)} ({'; '.join(gl)})"

    def map(self, kernel: Callable, tasks: Iterable, *, desc: str | None = None, unit: str = "task",
            window: int | None = None) -> Iterator:
        """kernel(task) for each task, in task order, computed on the actors. At most
        `window` (default self.window) results are submitted and not yet handed on: the
        reorder buffer's bound. The progress (desc) counts tasks as they finish, in any order."""
        ray = self.ray
        window = max(1, window or self.window)
        tasks = list(tasks)
        pending = deque(range(len(tasks)))        # not yet submitted (or to submit again)
        tries = [0] * len(tasks)
        running: dict = {}                        # future -> (index, actor)
        load = {id(a): 0 for a in self.actors}
        done: dict[int, object] = {}              # the reorder buffer
        next_out = 0
        finished = 0
        bar = _TaskProgress(len(tasks), desc, unit)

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
                    except (ray.exceptions.RayActorError, ray.exceptions.WorkerCrashedError,
                            ray.exceptions.ObjectLostError) as exc:
                        tries[index] += 1
                        if tries[index] > TASK_RETRIES:
                            raise WorkerError(f"{_label(tasks[index], index)}: its worker died {tries[index]} times "
                                              f"({type(exc).__name__})") from None
                        self.stats.retried += 1
                        self.stats.retried_tasks.append(index)
                        pending.appendleft(index)
                        continue
                    if index >= next_out and index not in done:      # once, whatever was retried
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


PROBE_SECONDS = 5.0      # how long a cluster's address may take to answer before --ray gives up


def _probe(address: str) -> None:
    """WorkerError at once when nothing answers at a cluster's HOST:PORT (Ray itself retries
    an unreachable address for minutes)."""
    import socket

    host, _, port = address.removeprefix("ray://").rpartition(":")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=PROBE_SECONDS).close()
    except (OSError, ValueError) as exc:
        raise WorkerError(f"--ray {address}: no Ray cluster answers there ({getattr(exc, 'strerror', None) or exc})") \
            from None


class _TaskProgress:
    """Progress over finished tasks (Ray finishes them out of order): the shared progress
    output fed one item per finished task."""

    def __init__(self, total: int, desc: str | None, unit: str):
        self._iterator = iter(_progress(iter(range(total)), total, desc, unit=unit)) if desc and total else None
        self._count, self._total = 0, total

    def update(self, finished: int) -> None:
        if self._iterator is None:
            return
        while self._count < finished:
            next(self._iterator)
            self._count += 1
        if self._count == self._total:
            next(self._iterator, None)        # the end: a last line or the bar closed
            self._iterator = None

    def close(self) -> None:
        if self._iterator is not None and hasattr(self._iterator, "close"):
            self._iterator.close()
        self._iterator = None


def _progress(iterable, total: int, desc: str, unit: str):
    return progress(iterable, total, desc, unit=unit)


def backend(ray: str | None = None, workers: int | None = None):
    """InProcess() when ray is None, else RayBackend(ray, workers); use it as a context
    manager so Ray's actors (and a local cluster it started) end with the run."""
    if ray is None:
        if workers is not None:
            raise ValueError("--workers needs --ray (auto or a cluster's ADDRESS)")
        return InProcess()
    return RayBackend(ray, workers)


# ---------------------------------------------------------------------------- sequences
def film_frames(runner, state: FrameState, count: int, fps: float, film: sequence.FilmSettings | None = None, *,
                start: int = 0, desc: str | None = None) -> Iterator[np.ndarray]:
    """sequence.film_frames on a backend: one task per frame, frames in order (checked as
    sequence.film_frames checks them, before any task)."""
    film = film or sequence.film_settings()
    film.check_size(state)
    state.validate_sequence(start + count + 1, fps)     # the last instant is within frame start+count
    tasks = [FilmFrame(state, k, fps, film.instants, film.supersample, film.shutter_angle, _items(film.defines))
             for k in range(start, start + count)]
    return runner.map(film_frame, tasks, desc=desc, unit="frame")


def frames(runner, state: FrameState, count: int, fps: float, *, pipeline: str = sequence.DEFAULT_PIPELINE,
           defines=None, shutter_angle: float | None = None, warmup: int = SEAM_WARMUP,
           chunk_frames: int = CHUNK_FRAMES, desc: str | None = None) -> Iterator[np.ndarray]:
    """sequence.frames(state, count, fps) on a backend: raw frames one task each (identical
    to the serial run's); a temporal flight in contiguous chunks (plan_chunks), each warming
    its own history, on one worker per chunk. InProcess runs sequence.frames itself."""
    if pipeline not in sequence.PIPELINES:
        raise ValueError(f"--pipeline must be one of {', '.join(sequence.PIPELINES)}, got {pipeline!r}")
    state.validate_sequence(count, fps)
    if isinstance(runner, InProcess):
        images = sequence.frames(state, count, fps, pipeline=pipeline, defines=defines)
        return images if desc is None else iter(_progress(images, count, desc, "frame"))
    if pipeline == "raw":
        return runner.map(raw_frame, [RawFrame(state, k, fps, _items(defines)) for k in range(count)],
                          desc=desc, unit="frame")
    tasks = [TemporalChunk(state, a, n, fps, w, pipeline, _items(defines), shutter_angle)
             for a, n, w in plan_chunks(count, runner.workers, warmup, chunk_frames)]
    # A chunk is up to chunk_frames frames: at most two per worker are held (one rendering, one
    # waiting or buffered), so the driver holds at most 2 x workers x chunk_frames frames.
    chunks = runner.map(temporal_chunk, tasks, desc=desc, unit="chunk", window=2 * runner.workers)
    return (image for chunk in chunks for image in chunk)


# ---------------------------------------------------------------------------- measurement
def seam_psnr(state: FrameState, start: int, fps: float, warmup: int, *, pipeline: str = sequence.DEFAULT_PIPELINE,
              defines=None, serial: np.ndarray | None = None) -> float:
    """Luminance PSNR (dB) of a temporal chunk's first frame (frame `start`, after `warmup`
    frames of its own) against frame `start` of the serial flight (given, or rendered here):
    how visible the seam between two chunks is. inf when they are equal."""
    if serial is None:
        serial = list(sequence.frames(state, start + 1, fps, pipeline=pipeline, defines=defines))[start]
    chunk = temporal_chunk(TemporalChunk(state, start, 1, fps, min(warmup, start), pipeline, _items(defines)))[0]
    return luminance_psnr(chunk, serial)


def luminance_psnr(image: np.ndarray, reference: np.ndarray) -> float:
    """Luminance PSNR (dB, 0-255) of an RGB frame against another; inf when equal."""
    from .renderer import luminance

    error = np.mean((luminance(image) - luminance(reference)) ** 2)
    return float("inf") if error == 0 else float(10.0 * np.log10(255.0 ** 2 / error))


def _echo(image: np.ndarray) -> np.ndarray:
    return image


def transfer_seconds(runner: RayBackend, width: int = 1280, height: int = 720, repeats: int = 10) -> float:
    """Median seconds to send a frame-sized uint8 array to a worker and get it back
    (two transfers of width x height x 3 bytes): the per-frame cost of the seam."""
    frame = np.zeros((height, width, 3), np.uint8)
    actor = runner.actors[0]
    runner.ray.get(actor.run.remote(_echo, frame))            # warm
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        runner.ray.get(actor.run.remote(_echo, frame))
        times.append(time.perf_counter() - began)
    return float(np.median(times))


def _measure(argv=None) -> int:
    """python -m bloom_passage.parallel: docs/cluster.md's figures (the seam, the transfer of
    a frame, a film on 1 and 2 actors against the serial run)."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m bloom_passage.parallel", description=_measure.__doc__)
    parser.add_argument("--width", type=int, default=160)
    parser.add_argument("--height", type=int, default=90)
    parser.add_argument("--frames", type=int, default=8, help="film frames timed (default 8)")
    parser.add_argument("--seam-start", type=int, default=48, help="the chunk's first frame (default 48)")
    parser.add_argument("--skip", choices=("seam", "transfer", "film"), nargs="*", default=[])
    args = parser.parse_args(argv)
    state = FrameState(width=args.width, height=args.height)
    fps = 60.0
    if "seam" not in args.skip:
        serial = list(sequence.frames(state, args.seam_start + 1, fps))[args.seam_start]
        for warmup in (0, 4, 8, 16, 32):
            print(f"seam: {args.width}x{args.height}, frame {args.seam_start}, warm-up {warmup:2d}: "
                  f"luminance PSNR {seam_psnr(state, args.seam_start, fps, warmup, serial=serial):.2f} dB", flush=True)
    if "film" in args.skip and "transfer" in args.skip:
        return 0

    def timed(runner, name: str) -> None:
        # every worker compiles (and renders one frame) outside the clock
        list(runner.map(film_frame, [FilmFrame(state, 0, fps, defines=_items(sequence.film_settings().defines))]
                        * runner.workers))
        began = time.perf_counter()
        list(film_frames(runner, state, args.frames, fps))
        seconds = time.perf_counter() - began
        print(f"film {args.width}x{args.height}, {args.frames} frames, {name}: {seconds:.1f} s "
              f"({args.frames / seconds:.3f} frames/s)", flush=True)

    if "film" not in args.skip:
        timed(InProcess(), "in-process")
    for workers in (1, 2):
        with RayBackend("auto", workers) as runner:
            if "transfer" not in args.skip and workers == 1:
                for w, h in ((320, 180), (1280, 720), (1920, 1080)):
                    print(f"transfer: {w}x{h} frame to a worker and back, median "
                          f"{1000 * transfer_seconds(runner, w, h):.1f} ms", flush=True)
            if "film" not in args.skip:
                timed(runner, f"{workers} Ray worker(s)")
    return 0


if __name__ == "__main__":  # pragma: no cover - run as the package's module, so kernels pickle by name
    from bloom_passage.parallel import _measure as measure

    raise SystemExit(measure())
