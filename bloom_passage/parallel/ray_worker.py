"""Ray, optional, and the worker side of the Ray backend: whether Ray is there (import_ray,
ray_available, ray_installed, RayMissing naming the extra), the actor (_Worker: one process,
one EGL context, its own caches of compiled programs), the runtime_env that makes a local
cluster's workers import this copy of the package, and how a task's error comes back
(_cause, _relabelled, WorkerError).

Uses devices (the worker's EGL device), worker_state (code_digest) and gl.renderer_string."""

from __future__ import annotations

import os
from collections.abc import Callable

from .devices import choose_device, egl_devices
from .worker_state import PACKAGE_DIR, code_digest

RAY_EXTRA = "pip install 'bloom-passage[ray]'"


class RayMissing(RuntimeError):
    """--ray was asked for without Ray installed; the message names the extra."""


class WorkerError(RuntimeError):
    """A worker could not start, or a task lost its worker too often."""


def import_ray():
    """The ray module, or RayMissing naming the extra."""
    try:
        import ray
    except ImportError:
        raise RayMissing(f"--ray needs Ray, which is not installed: {RAY_EXTRA}") from None
    return ray


def ray_available() -> bool:
    """Whether Ray imports (slow: ray_installed() asks without importing it)."""
    try:
        import_ray()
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
    root = str(PACKAGE_DIR.parent)
    path = os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH", "")) if p)
    return {"env_vars": {"PYTHONPATH": path}}


class _Worker:
    """A Ray actor: one process, one EGL context, this package's caches of compiled renderers."""

    def __init__(self, rank: int, env: dict):
        os.environ.update(env)
        import ray

        ids = ray.get_gpu_ids()
        self.device = choose_device(rank, ids, egl_devices())
        if self.device is not None:
            os.environ["GLCONTEXT_DEVICE_INDEX"] = str(self.device)  # glcontext's EGL device_index

    def hello(self) -> dict:
        """Who this worker is; makes its GL context (an error here is the worker's, one line)."""
        import socket

        from ..gl import renderer_string

        return {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "device": self.device,
            "gl": renderer_string(),
            "digest": code_digest(),
        }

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
