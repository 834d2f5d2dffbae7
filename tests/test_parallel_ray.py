"""The Ray backend on a local cluster (ray.init(num_cpus=2), started once for this module and
shut down after it): a film bit-identical to the serial one, results in order through a
bounded buffer, a killed worker losing and duplicating nothing, a shader that fails to
compile on the workers as one error naming the frame, and the temporal seam measured.

Without Ray installed this module is skipped (tests/test_parallel.py covers that case);
in CI (CI=true, where .ci/run installs the extra) a missing Ray is a failure instead."""

from __future__ import annotations

import os
import re
import shutil
import time

import numpy as np
import pytest

if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
    import ray
else:
    ray = pytest.importorskip("ray")

from bloom_passage import parallel, sequence
from bloom_passage.state import FrameState

STATE = FrameState(width=32, height=18, z=6.0, seed=1)
FPS = 60.0
FILM = dict(instants=2, supersample=2)


@pytest.fixture(scope="module")
def cluster(gl_context):
    """A local two-CPU Ray cluster whose workers import this copy of bloom_passage."""
    ray.init(num_cpus=2, include_dashboard=False, logging_level="WARNING",
             runtime_env=parallel.local_runtime_env())
    yield ray
    ray.shutdown()


@pytest.fixture
def two_workers(cluster):
    with parallel.RayBackend(workers=2) as backend:
        yield backend
    assert backend.actors == []


def test_a_film_of_six_frames_is_bit_identical_to_the_serial_one(two_workers):
    serial = list(sequence.film_frames(STATE, 6, FPS, **FILM))
    got = list(parallel.film_frames(two_workers, STATE, 6, FPS, **FILM))
    assert len(got) == 6
    for k, (a, b) in enumerate(zip(serial, got)):
        assert np.array_equal(a, b), f"film frame {k} differs from the serial film's"
    # both workers rendered, each with its own GL context in its own process
    assert len({w["pid"] for w in two_workers.stats.workers}) == 2
    assert two_workers.stats.submitted == 6 and two_workers.stats.retried == 0


def _tagged(task):
    """A film frame, slowed so a test can act while it renders, with the pid that rendered it."""
    time.sleep(0.5)
    return task.k, os.getpid(), parallel.film_frame(task)


def _tasks(count: int):
    return [parallel.FilmFrame(STATE, k, FPS, FILM["instants"], FILM["supersample"]) for k in range(count)]


@pytest.fixture
def by_value():
    """This module's kernels travel to the workers by value (the workers cannot import tests/)."""
    import sys

    from ray import cloudpickle

    module = sys.modules[__name__]
    cloudpickle.register_pickle_by_value(module)
    yield
    cloudpickle.unregister_pickle_by_value(module)


def test_results_come_in_order_through_a_bounded_buffer(two_workers, by_value):
    two_workers.window = 3                                 # at most 3 submitted and not handed on
    out = list(two_workers.map(_tagged, _tasks(8)))
    assert [k for k, _, _ in out] == list(range(8))
    assert two_workers.stats.max_buffered <= 3
    assert two_workers.stats.max_buffered >= 2             # the bound is what held it, not idleness


def test_a_killed_worker_loses_no_frame_and_duplicates_none(two_workers, by_value):
    serial = list(sequence.film_frames(STATE, 6, FPS, **FILM))
    victim, victim_pid = two_workers.actors[1], two_workers.stats.workers[1]["pid"]
    results = two_workers.map(_tagged, _tasks(6))
    first = next(results)                                  # every worker now holds tasks (0.5 s each)
    ray.kill(victim, no_restart=False)                     # Ray restarts it; its tasks must run again
    rest = list(results)
    out = [first, *rest]
    assert [k for k, _, _ in out] == list(range(6))        # each frame once, in order
    assert two_workers.stats.retried >= 1                  # the victim's tasks were submitted again
    rendered_by = {k: pid for k, pid, _ in out}
    assert all(rendered_by[k] != victim_pid for k in two_workers.stats.retried_tasks)   # ... by a live process
    for (k, _, image), expected in zip(out, serial):
        assert np.array_equal(image, expected), f"film frame {k} differs after the kill"


def test_shaders_that_fail_to_compile_on_the_workers_are_one_error(cluster, tmp_path, monkeypatch):
    from bloom_passage.assembly import ShaderCompileError
    from bloom_passage.resources import shader_dir

    broken = tmp_path / "shaders"
    shutil.copytree(shader_dir(), broken)
    frag = broken / "render.frag"
    frag.write_text(frag.read_text() + "\nthis is not GLSL;\n")
    monkeypatch.setenv("BLOOM_PASSAGE_SHADER_DIR", str(broken))     # forwarded to the workers
    began = time.monotonic()
    with parallel.RayBackend(workers=2) as backend:
        with pytest.raises(ShaderCompileError) as caught:
            list(parallel.film_frames(backend, STATE, 4, FPS, **FILM))
    assert time.monotonic() - began < 60                   # an error, not a hang
    with pytest.raises(ShaderCompileError) as serial:            # the same error, rendered here
        next(sequence.film_frames(STATE, 1, FPS, **FILM))
    assert "render.frag:" in str(serial.value)
    assert re.fullmatch(rf"film frame [0-3]: {re.escape(str(serial.value))}", str(caught.value))


def test_workers_with_other_shaders_are_refused_before_any_task(cluster, tmp_path):
    from bloom_passage.resources import shader_dir

    other = tmp_path / "shaders"
    shutil.copytree(shader_dir(), other)
    (other / "render.frag").write_text((other / "render.frag").read_text() + "\n// edited\n")
    with pytest.raises(parallel.WorkerError, match="other shaders or code than this machine"):
        parallel.RayBackend(workers=1, env={"BLOOM_PASSAGE_SHADER_DIR": str(other)})


# The seam at 32x18, 12 frames in two chunks (frame 6), luminance PSNR of the chunk's first
# frame against the serial one: 17.12 dB with no warm-up, 29.85 dB after 4 frames, inf after
# 6 (= the start: the serial history). Re-measure:
#   python -c "from bloom_passage import parallel; from bloom_passage.state import FrameState as S;
#   print([parallel.seam_psnr(S(width=32, height=18), 6, 60.0, w) for w in (0, 4, 6)])"
SEAM_WARMUP_4_DB = 25.0      # between 17.12 (a chunk with no warm-up) and 29.85 (measured)


def test_temporal_chunks_join_the_serial_flight_at_a_measured_seam(two_workers):
    """Chunk 0 is the serial run's frames exactly; the second chunk's first frame, after 4
    frames of warm-up on the same clock and jitter, is close to the serial frame but not
    equal (its history is shorter)."""
    serial = list(sequence.frames(STATE, 12, FPS, pipeline="temporal"))
    got = list(parallel.frames(two_workers, STATE, 12, FPS, pipeline="temporal", warmup=4))
    assert len(got) == 12
    assert all(np.array_equal(a, b) for a, b in zip(serial[:6], got[:6]))
    seam = parallel.luminance_psnr(got[6], serial[6])
    assert SEAM_WARMUP_4_DB < seam < float("inf"), f"seam {seam:.2f} dB"
