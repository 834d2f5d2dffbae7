"""The Ray backend on a local cluster (ray.init(num_cpus=2), started once for this module and
shut down after it): a film bit-identical to the serial one, results in order through a
bounded buffer, a killed worker losing and duplicating nothing, a shader that fails to
compile on the workers as one error naming the frame, and the temporal seam measured.

Every test here is marked `ray`: without Ray installed (README's install) the module is
skipped (tests/test_parallel.py covers that case); .ci/run's Ray step installs the extra and
runs `python -m pytest -q -m ray` with BLOOM_PASSAGE_TESTS_NEED_RAY=1, where a missing Ray
stops the run instead (tests/conftest.py)."""

from __future__ import annotations

import os
import re
import shutil
import time

import numpy as np
import pytest
from video_frames import decode, interrupt_video, png_frames

from bloom_passage import parallel, sequence
from bloom_passage.diagnostics.metrics import luminance_psnr
from bloom_passage.state import FrameState

ray = pytest.importorskip("ray", reason="needs Ray, the optional extra: pip install -e '.[ray]'")
pytestmark = pytest.mark.ray

STATE = FrameState(width=32, height=18, z=6.0, seed=1)
FPS = 60.0
FILM = sequence.film_settings(instants=2, supersample=2)


@pytest.fixture(scope="module")
def cluster(gl_context):
    """A local two-CPU Ray cluster whose workers import this copy of bloom_passage."""
    ray.init(num_cpus=2, include_dashboard=False, logging_level="WARNING", runtime_env=parallel.local_runtime_env())
    yield ray
    ray.shutdown()


@pytest.fixture
def two_workers(cluster):
    with parallel.RayBackend(workers=2) as backend:
        yield backend
    assert backend.actors == []


def test_a_film_of_six_frames_is_bit_identical_to_the_serial_one(two_workers):
    serial = list(sequence.render_film(STATE, 6, FPS, FILM))
    got = list(parallel.film_frames(STATE, 6, FPS, FILM, runner=two_workers))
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
    return [
        parallel.FilmFrame(
            STATE, k, FPS, FILM.instants, FILM.supersample, FILM.shutter_angle, parallel.define_items(FILM.defines)
        )
        for k in range(count)
    ]


@pytest.fixture
def by_value():
    """This module's kernels travel to the workers by value (the workers cannot import tests/)."""
    import sys

    from ray import cloudpickle

    module = sys.modules[__name__]
    cloudpickle.register_pickle_by_value(module)
    yield
    cloudpickle.unregister_pickle_by_value(module)


@pytest.mark.slow  # 5.2 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_results_come_in_order_through_a_bounded_buffer(two_workers, by_value):
    two_workers.window = 3  # at most 3 submitted and not handed on
    out = list(two_workers.map(_tagged, _tasks(8)))
    assert [k for k, _, _ in out] == list(range(8))
    assert two_workers.stats.max_buffered <= 3
    assert two_workers.stats.max_buffered >= 2  # the bound is what held it, not idleness


@pytest.mark.slow  # 6.1 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_a_killed_worker_loses_no_frame_and_duplicates_none(two_workers, by_value):
    serial = list(sequence.render_film(STATE, 6, FPS, FILM))
    victim, victim_pid = two_workers.actors[1], two_workers.stats.workers[1]["pid"]
    results = two_workers.map(_tagged, _tasks(6))
    first = next(results)  # every worker now holds tasks (0.5 s each)
    ray.kill(victim, no_restart=False)  # Ray restarts it; its tasks must run again
    rest = list(results)
    out = [first, *rest]
    assert [k for k, _, _ in out] == list(range(6))  # each frame once, in order
    assert two_workers.stats.retried >= 1  # the victim's tasks were submitted again
    rendered_by = {k: pid for k, pid, _ in out}
    assert all(rendered_by[k] != victim_pid for k in two_workers.stats.retried_tasks)  # ... by a live process
    for (k, _, image), expected in zip(out, serial):
        assert np.array_equal(image, expected), f"film frame {k} differs after the kill"


@pytest.mark.slow  # 2.0 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_shaders_that_fail_to_compile_on_the_workers_are_one_error(cluster, tmp_path, monkeypatch):
    from bloom_passage.assembly import ShaderCompileError
    from bloom_passage.resources import shader_dir

    broken = tmp_path / "shaders"
    shutil.copytree(shader_dir(), broken)
    frag = broken / "render.frag"
    frag.write_text(frag.read_text() + "\nthis is not GLSL;\n")
    monkeypatch.setenv("BLOOM_PASSAGE_SHADER_DIR", str(broken))  # forwarded to the workers
    began = time.monotonic()
    with parallel.RayBackend(workers=2) as backend:
        with pytest.raises(ShaderCompileError) as caught:
            list(parallel.film_frames(STATE, 4, FPS, FILM, runner=backend))
    assert time.monotonic() - began < 60  # an error, not a hang
    with pytest.raises(ShaderCompileError) as serial:  # the same error, rendered here
        next(sequence.render_film(STATE, 1, FPS, FILM))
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
# frame against the in-process one: 17.03 dB with no warm-up, 29.65 dB after 4 frames, inf
# after 6 (= the start: the in-process history). Re-measure (warm-ups of 8 and more are 6):
#   python tools/cluster_figures.py --width 32 --height 18 --seam-start 6 --skip transfer film
SEAM_WARMUP_4_DB = 25.0  # between 17.03 (a chunk with no warm-up) and 29.65 (measured)


@pytest.mark.slow  # 2.4 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_temporal_chunks_join_the_serial_flight_at_a_measured_seam(two_workers):
    """Chunk 0 is the serial run's frames exactly; the second chunk's first frame, after 4
    frames of warm-up on the same clock and jitter, is close to the serial frame but not
    equal (its history is shorter)."""
    serial = list(sequence.render_flight(STATE, 12, FPS, pipeline="temporal"))
    got = list(parallel.frames(STATE, 12, FPS, pipeline="temporal", runner=two_workers, seam_warmup=4))
    assert len(got) == 12
    assert all(np.array_equal(a, b) for a, b in zip(serial[:6], got[:6]))
    seam = luminance_psnr(got[6], serial[6])
    assert SEAM_WARMUP_4_DB < seam < float("inf"), f"seam {seam:.2f} dB"


# ---------------------------------------------------------------------------- the commands on Ray
# In this module Ray is initialised (the cluster fixture): `--ray auto` in cli.main uses it,
# and leaves it running, as it would a cluster it joined.
FILM_ARGS = ["--width", "32", "--height", "18", "--instants", "2", "--supersample", "2"]


@pytest.mark.slow  # 7.2 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_render_film_and_video_on_ray_are_the_serial_frames(cluster, tmp_path):
    from bloom_passage import cli

    for name, extra in (("serial", []), ("ray", ["--ray", "auto", "--workers", "2"])):
        assert (
            cli.main(["render", "--film", "--frames", "6", *FILM_ARGS, "--out-dir", str(tmp_path / name), *extra]) == 0
        )
        assert (
            cli.main(["video", "--film", "--frames", "6", *FILM_ARGS, "--out", str(tmp_path / f"{name}.mp4"), *extra])
            == 0
        )
    serial, got = png_frames(tmp_path / "serial"), png_frames(tmp_path / "ray")
    assert len(serial) == len(got) == 6
    assert all(np.array_equal(a, b) for a, b in zip(serial, got))
    # the video's frames are the PNGs' (encoded alike: the decoded frames are the serial video's)
    video_serial, _ = decode(tmp_path / "serial.mp4")
    video_ray, _ = decode(tmp_path / "ray.mp4")
    assert len(video_ray) == 6
    assert all(np.array_equal(a, b) for a, b in zip(video_serial, video_ray))


def _json(path):
    import json

    return json.loads(path.read_text())


def _without_ms(value):
    if isinstance(value, dict):
        return {k: _without_ms(v) for k, v in value.items() if k not in ("ms", "repeats")}
    if isinstance(value, list):
        return [_without_ms(v) for v in value]
    return value


@pytest.mark.slow  # 7.0 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_a_sweep_on_ray_has_the_serial_figures(cluster, tmp_path):
    from bloom_passage import cli

    common = ["sweep", "--quick", "--width", "32", "--height", "18", "--z", "6", "--repeats", "1"]
    assert cli.main([*common, "--out-dir", str(tmp_path / "serial")]) == 0
    assert cli.main([*common, "--out-dir", str(tmp_path / "ray"), "--ray", "auto", "--workers", "2"]) == 0
    serial, got = _json(tmp_path / "serial" / "sweep.json"), _json(tmp_path / "ray" / "sweep.json")
    assert len(got["results"]["rows"]) == 4
    assert _without_ms(got) == _without_ms(serial)  # evaluations, PSNR, SSIM, exhausted, front
    assert all(row["ms"] > 0 for row in got["results"]["rows"])  # timed on the workers


@pytest.mark.slow  # 2.1 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_steps_over_seeds_on_ray_has_the_serial_figures(cluster, tmp_path):
    from bloom_passage import cli

    common = ["steps", "--seed", "1", "2", "--z", "6", "--samples", "400"]
    assert cli.main([*common, "--json", str(tmp_path / "serial.json")]) == 0
    assert cli.main([*common, "--json", str(tmp_path / "ray.json"), "--ray", "auto", "--workers", "2"]) == 0
    serial, got = _json(tmp_path / "serial.json"), _json(tmp_path / "ray.json")
    assert len(got["results"]["runs"]) == 2 and got == serial


@pytest.mark.slow  # 3.0 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_temporal_film_and_its_check_on_ray_are_the_serial_ones(two_workers):
    from bloom_passage.diagnostics import temporal

    film = dict(instants=2, supersample=2, defines={"BP_PREFILTER": 0}, cache=False)
    serial = temporal.film_stack(STATE, 3, FPS, **film)
    got = temporal.film_stack(STATE, 3, FPS, runner=two_workers, **film)
    assert got.shape == (3, 18, 32, 3) and np.array_equal(got, serial)
    check = dict(instants=2, supersample=1, cache=False)  # the doubled frame: 4 instants x 2^2
    assert temporal.film_convergence(STATE, FPS, 1, runner=two_workers, **check) == temporal.film_convergence(
        STATE, FPS, 1, **check
    )


@pytest.mark.slow
def test_temporal_film_on_ray_is_the_serial_film(cluster, tmp_path):
    """The command end to end (50 s here: every method's sequence renders twice)."""
    from bloom_passage import cli

    common = ["temporal", "--frames", "3", *FILM_ARGS, "--warmup", "2", "--no-cache", "--no-film-check"]
    assert cli.main([*common, "--json", str(tmp_path / "serial.json")]) == 0
    assert cli.main([*common, "--json", str(tmp_path / "ray.json"), "--ray", "auto", "--workers", "2"]) == 0
    assert _without_ms(_json(tmp_path / "ray.json")) == _without_ms(_json(tmp_path / "serial.json"))


def test_render_on_ray_needs_a_film_or_frames(cluster, tmp_path, capsys):
    from bloom_passage import cli

    assert (
        cli.main(["render", "--width", "32", "--height", "18", "--out", str(tmp_path / "f.png"), "--ray", "auto"]) == 2
    )
    assert "--ray" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow  # 4.7 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_ctrl_c_during_a_ray_film_leaves_nothing_behind(cluster, tmp_path):
    """SIGINT once the encoder has frames: exit 130 with one line, no file, and the workers
    gone (the cluster's CPUs free again: each actor holds one)."""
    out = tmp_path / "film.mp4"
    env = {**os.environ, **parallel.local_runtime_env()["env_vars"]}
    returncode, stderr = interrupt_video(
        ["--film", "--frames", "2000", *FILM_ARGS, "--out", str(out), "--ray", "auto", "--workers", "2"],
        tmp_path,
        settle=0.5,
        env=env,
    )
    assert returncode == 130, stderr
    assert stderr.strip().splitlines()[-1] == "bloom-passage video: interrupted"
    assert "Traceback" not in stderr
    assert list(tmp_path.iterdir()) == []
    deadline = time.monotonic() + 30
    while ray.available_resources().get("CPU", 0) < 2 and time.monotonic() < deadline:
        time.sleep(0.2)
    assert ray.available_resources().get("CPU", 0) == 2
