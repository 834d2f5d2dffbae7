"""A tree's worker process as the check sees it: started with the tree's shader folder in
BLOOM_PASSAGE_SHADER_DIR (bloom_passage/check/worker.py), asked one request at a time, its
failures raised here as the CLI's errors (a shader that does not compile, a missing
environment, bad input), its stderr kept in a log whose tail a failure shows."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from ..assembly import ShaderCompileError
from ..gl import GLUnavailable


class WorkerFailed(RuntimeError):
    """A worker stopped or answered with an internal error."""


class TreeWorker:
    def __init__(self, name: str, shaders: Path):
        self.name, self.shaders = name, Path(shaders)
        self.log = tempfile.NamedTemporaryFile(prefix=f"bloom-check-{name}-", suffix=".log", delete=False)
        env = {**os.environ, "BLOOM_PASSAGE_SHADER_DIR": str(self.shaders)}
        self.process = subprocess.Popen(
            [sys.executable, "-m", "bloom_passage.check.worker"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self.log,
            text=True,
            env=env,
        )
        self.hello = self.ask(op="hello")

    def _log_tail(self, lines: int = 6) -> str:
        try:
            text = Path(self.log.name).read_text(errors="replace").strip().splitlines()
        except OSError:
            return ""
        return "\n".join(text[-lines:])

    def ask(self, **request) -> dict:
        try:
            self.process.stdin.write(json.dumps(request) + "\n")
            self.process.stdin.flush()
        except BrokenPipeError:
            pass
        line = self.process.stdout.readline()
        if not line:
            code = self.process.wait()
            raise WorkerFailed(
                f"the {self.name} tree's worker stopped (exit {code}): {self._log_tail() or 'no output'}"
            )
        answer = json.loads(line)
        if "error" not in answer:
            return answer
        message, kind = answer["error"], answer.get("kind")
        where = f"{self.name} ({self.shaders})"
        if kind == "shader":
            raise ShaderCompileError(f"the {where} shaders: {message}")
        if kind == "environment":
            raise GLUnavailable(f"the {where} worker: {message}")
        if kind == "input":
            raise ValueError(f"the {where} tree: {message}")
        raise WorkerFailed(f"the {where} worker: {message}\n{answer.get('detail', '')}".strip())

    def close(self) -> None:
        if self.process.poll() is None:
            try:
                self.process.stdin.close()
                self.process.wait(timeout=30)
            except (OSError, subprocess.TimeoutExpired):
                self.process.kill()
                self.process.wait()
        self.log.close()
        Path(self.log.name).unlink(missing_ok=True)
