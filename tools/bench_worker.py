"""One tree's renderer behind a pipe, for `tools/benchmark.py --baseline COMMIT`.

Run as `python tools/bench_worker.py` with the tree to measure first on PYTHONPATH: it
imports that tree's bloom_passage (an earlier commit's or this one's) and so uses only what
every release since a5d973a has: FrameState(width, height, z, seed, speed).validate(),
.advanced(k, fps), Renderer(defines=...).render(state), and, where the tree has one,
pipeline.Pipeline(name, defines).render(state).

It reads one JSON request a line on stdin and answers one JSON line on stdout:
  {"op": "hello"}                                   -> {"root": ..., "pipelines": [...]}
  {"op": "build", "name": N, "pipeline": P, "defines": {...}, "states": [{...}, ...]}
                                                    -> {"ok": true}  (one drawer per state)
  {"op": "frame", "name": N, "index": i, "k": k}    -> {"seconds": s}
The benchmark sends the frames of all trees interleaved, so load on the machine falls on
every tree alike; a worker is idle (and costs nothing) while another renders.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace


def _frame_state_class():
    try:
        from bloom_passage.state import FrameState
    except ImportError:  # releases before state.py held it in renderer.py
        from bloom_passage.renderer import FrameState
    return FrameState


def _pipelines() -> list[str]:
    try:
        from bloom_passage.assembly import load_manifest

        return ["raw", *[name for name in load_manifest().get("pipelines", {}) if name != "raw"]]
    except ImportError:
        return ["raw"]


def _default() -> str:
    try:
        from bloom_passage.sequence import DEFAULT_PIPELINE

        return DEFAULT_PIPELINE
    except ImportError:  # releases before the pipelines drew raw frames only
        return "raw"


def _drawer(pipeline: str, defines: dict):
    from bloom_passage.renderer import Renderer

    if pipeline == "raw":
        return Renderer(defines=defines).render
    from bloom_passage.pipeline import Pipeline

    return Pipeline(pipeline, defines).render


def main() -> int:
    import bloom_passage

    FrameState = _frame_state_class()
    builds: dict[str, tuple[list, list]] = {}
    for line in sys.stdin:
        request = json.loads(line)
        op = request["op"]
        if op == "hello":
            answer = {"root": bloom_passage.__file__, "pipelines": _pipelines(), "default": _default()}
        elif op == "build":
            states = [FrameState(**fields).validate() for fields in request["states"]]
            builds[request["name"]] = (states, [_drawer(request["pipeline"], request["defines"]) for _ in states])
            answer = {"ok": True}
        elif op == "frame":
            states, drawers = builds[request["name"]]
            start = states[request["index"]]
            state = start.advanced(request["k"], 60.0)
            state = replace(state, time=max(state.time, 0.0))  # sequence.on_clock's wind clock
            began = time.perf_counter()
            drawers[request["index"]](state)
            answer = {"seconds": time.perf_counter() - began}
        else:
            answer = {"error": f"unknown op {op!r}"}
        print(json.dumps(answer), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
