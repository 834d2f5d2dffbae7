"""One tree's measurements behind a pipe: `python -m bloom_passage.check.worker`, started by
the check with BLOOM_PASSAGE_SHADER_DIR naming that tree's shader folder, so each tree
compiles its own programs in its own process and the same Python measures both.

It reads one JSON request a line on stdin and answers one JSON line on stdout:
  {"op": "hello"}                                  -> {"digest", "renderer", "shaders"}
  {"op": "measure", "view", "run", "out", "cache"} -> {"figures", "series"}; frames to OUT (.npz)
  {"op": "frames", "view", "run", "out"}           -> {}; the default pipeline's frames to OUT
  {"op": "timing", "states", "fps"}                -> {}; one default pipeline per state
  {"op": "frame", "index", "k"}                    -> {"seconds"}: frame k of state INDEX
A failure answers {"error": one line, "kind": "shader" | "environment" | "input" | "internal"}
and the worker goes on reading.
"""

from __future__ import annotations

import json
import sys
import time
import traceback

import numpy as np

_ANSWERS = sys.stdout  # the pipe; anything else printed goes to stderr (main)


def _answer(payload: dict) -> None:
    _ANSWERS.write(json.dumps(payload) + "\n")
    _ANSWERS.flush()


def _kind(exc: BaseException) -> str:
    from ..assembly import ShaderCompileError
    from ..gl import GLUnavailable
    from ..resources import ShaderFolderError

    if isinstance(exc, ShaderCompileError):
        return "shader"
    if isinstance(exc, GLUnavailable | ShaderFolderError):
        return "environment"
    if isinstance(exc, ValueError):
        return "input"
    return "internal"


class Worker:
    def __init__(self):
        self.timed: list = []
        self.fps = 60.0

    def hello(self, request: dict) -> dict:
        from ..gl import renderer_string
        from ..resources import shader_dir
        from ..trees import shader_digest

        folder = shader_dir()
        return {"digest": shader_digest(folder), "renderer": renderer_string(), "shaders": str(folder)}

    def measure(self, request: dict) -> dict:
        from .suite import Run, View
        from .views import measure_view

        figures, frames = measure_view(View(**request["view"]), Run(**request["run"]), request.get("cache", True))
        np.savez(request["out"], default=frames.default, raw_middle=frames.raw_middle, film_middle=frames.film_middle)
        return figures.to_json()

    def frames(self, request: dict) -> dict:
        from .suite import Run, View
        from .views import default_frames

        np.savez(request["out"], default=default_frames(View(**request["view"]), Run(**request["run"])))
        return {}

    def timing(self, request: dict) -> dict:
        from ..pipeline import Pipeline
        from ..sequence import DEFAULT_PIPELINE
        from ..state import FrameState

        self.fps = float(request["fps"])
        self.timed = [(FrameState.from_mapping(s), Pipeline(DEFAULT_PIPELINE)) for s in request["states"]]
        return {}

    def frame(self, request: dict) -> dict:
        from ..sequence import on_clock

        state, pipeline = self.timed[request["index"]]
        began = time.perf_counter()
        pipeline.render(on_clock(state, request["k"], self.fps))
        return {"seconds": time.perf_counter() - began}


def main() -> int:
    sys.stdout = sys.stderr  # progress lines and prints must not break the protocol
    worker = Worker()
    for line in sys.stdin:
        if not line.strip():
            continue
        try:
            request = json.loads(line)
            _answer(getattr(worker, request["op"])(request))
        except KeyboardInterrupt:
            return 130
        except Exception as exc:  # noqa: BLE001 - every failure is one answer line; the check decides
            detail = traceback.format_exc() if _kind(exc) == "internal" else ""
            _answer({"error": str(exc).strip() or type(exc).__name__, "kind": _kind(exc), "detail": detail})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
