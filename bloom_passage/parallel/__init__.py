"""One seam for parallel work: independent frames and diagnostic runs as tasks, in this
process or on Ray, behind one interface; every command asks it for its frames.

A task is a frozen dataclass of everything its result depends on, and a kernel is a
module-level function of one task (tasks.py: FilmFrame -> film_frame, RawFrame -> raw_frame,
TemporalChunk -> temporal_chunk; the diagnostics define their own): a pure function of its
inputs, so any process that holds the same shaders computes the same result. Kernels take
their compiled Renderer or Pipeline from this process's own cache (worker_state.py:
renderer_for, pipeline_for), so a worker compiles each program once and renders many tasks
with it.

Two backends share one interface, map(kernel, tasks) -> results in task order:
- InProcess (in_process.py, the default): each kernel runs here, one after another.
- RayBackend (ray_backend.py; the optional extra, pip install 'bloom-passage[ray]'): Ray
  actors (ray_worker.py), each one process with one EGL context (devices.py: on a machine
  with several EGL devices, or a Ray cluster with GPUs, each actor takes its own device),
  results in order through a bounded reorder buffer, no task lost when an actor dies.

frames() and film_frames() (sequences.py) are the one way to a flight's frames, given a
backend or none (this process): on InProcess they stream from sequence.render_flight and
render_film; on Ray, temporal flights, which depend on their history, are split into
contiguous chunks (plan_chunks), each flying SEAM_WARMUP frames of the same fixed clock (and
of the same jitter sequence) before its first frame; chunk 0 starts at frame 0 as the
in-process run does and is identical to it. The seam (a chunk's first frame against the
in-process run's) is measured in docs/cluster.md (`python tools/cluster_figures.py`). Film
and raw frames are independent: bit-identical whichever backend renders them.

Every public name of the modules is importable from here.
"""

from .devices import choose_device, egl_devices
from .in_process import InProcess, TaskProgress
from .ray_backend import ACTOR_RESTARTS, FORWARDED_ENV, IN_FLIGHT, PROBE_SECONDS, TASK_RETRIES, RayBackend, RayStats
from .ray_worker import (
    RAY_EXTRA,
    RayMissing,
    WorkerError,
    _relabelled,  # noqa: F401 - the tests relabel an error as a task's
    import_ray,
    local_runtime_env,
    ray_available,
    ray_installed,
)
from .sequences import backend, film_frames, frames
from .tasks import (
    CHUNK_FRAMES,
    SEAM_WARMUP,
    FilmFrame,
    RawFrame,
    TemporalChunk,
    film_frame,
    plan_chunks,
    raw_frame,
    temporal_chunk,
)
from .worker_state import code_digest, define_items, pipeline_for, renderer_for

__all__ = [
    "ACTOR_RESTARTS",
    "CHUNK_FRAMES",
    "FORWARDED_ENV",
    "IN_FLIGHT",
    "PROBE_SECONDS",
    "RAY_EXTRA",
    "SEAM_WARMUP",
    "TASK_RETRIES",
    "FilmFrame",
    "InProcess",
    "RawFrame",
    "RayBackend",
    "RayMissing",
    "RayStats",
    "TaskProgress",
    "TemporalChunk",
    "WorkerError",
    "backend",
    "choose_device",
    "code_digest",
    "define_items",
    "egl_devices",
    "film_frame",
    "film_frames",
    "frames",
    "import_ray",
    "local_runtime_env",
    "pipeline_for",
    "plan_chunks",
    "raw_frame",
    "ray_available",
    "ray_installed",
    "renderer_for",
    "temporal_chunk",
]
