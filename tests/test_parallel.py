"""bloom_passage/parallel/ without Ray: the in-process backend runs the in-process renders
(sequence.render_flight and render_film) bit for bit; the chunk plan and the device choice
are plain arithmetic; a temporal chunk warmed from frame 0 is the in-process flight; and
asking for Ray where it is not installed is one line naming the extra. (The Ray backend: tests/test_parallel_ray.py.)"""

from __future__ import annotations

import sys

import numpy as np
import pytest

from bloom_passage import parallel, sequence
from bloom_passage.state import FieldError, FrameState

STATE = FrameState(width=32, height=18, z=6.0, seed=1)
FPS = 60.0


def test_in_process_film_is_the_serial_film(gl_context):
    film = sequence.film_settings(instants=2, supersample=2)
    serial = list(sequence.render_film(STATE, 3, FPS, film))
    seam = list(parallel.film_frames(STATE, 3, FPS, film, runner=parallel.InProcess()))
    assert len(seam) == 3
    assert all(np.array_equal(a, b) for a, b in zip(serial, seam))
    assert not np.array_equal(seam[0], seam[2])  # the frames do move: a mix-up would show


@pytest.mark.parametrize("pipeline", ["raw", "temporal"])
def test_in_process_frames_are_sequence_frames(gl_context, pipeline):
    serial = list(sequence.render_flight(STATE, 4, FPS, pipeline=pipeline))
    seam = list(parallel.frames(STATE, 4, FPS, pipeline=pipeline, runner=parallel.InProcess()))
    assert all(np.array_equal(a, b) for a, b in zip(serial, seam)) and len(seam) == 4


def test_a_chunk_warmed_from_frame_0_is_the_serial_flight(gl_context):
    """A chunk whose warm-up reaches back to frame 0 has the serial run's history and jitter
    (Pipeline.reset(frame_index)): identical frames. With a shorter warm-up it differs."""
    serial = list(sequence.render_flight(STATE, 6, FPS, pipeline="temporal"))
    whole = parallel.temporal_chunk(parallel.TemporalChunk(STATE, 3, 3, FPS, warmup=3))
    assert all(np.array_equal(a, b) for a, b in zip(serial[3:], whole))
    short = parallel.temporal_chunk(parallel.TemporalChunk(STATE, 3, 3, FPS, warmup=1))
    assert not np.array_equal(serial[3], short[0])


def test_reset_frame_index_takes_the_jitter_of_that_frame(gl_context):
    """reset(frame_index=n) before the first frame: that frame is drawn with jitter index n
    (it would be 0 if _allocate's reset dropped it)."""
    from bloom_passage.pipeline import Pipeline

    pipe = Pipeline("temporal")
    pipe.reset(frame_index=5)
    pipe.render(STATE)
    assert pipe.frame_index == 6
    pipe.reset()
    pipe.render(STATE)
    assert pipe.frame_index == 1


@pytest.mark.parametrize(
    "count,workers,expected",
    [
        (6, 2, [(0, 3, 0), (3, 3, 3)]),
        (5, 2, [(0, 2, 0), (2, 3, 2)]),  # round(2.5) = 2: banker's, still contiguous
        (3, 8, [(0, 1, 0), (1, 1, 1), (2, 1, 2)]),  # never more chunks than frames
        (100, 1, [(0, 33, 0), (33, 34, 16), (67, 33, 16)]),  # at most CHUNK_FRAMES (48) each
    ],
)
def test_plan_chunks_covers_every_frame_once(count, workers, expected):
    plan = parallel.plan_chunks(count, workers, warmup=16, chunk_frames=48)
    assert plan == expected
    assert [k for a, n, _ in plan for k in range(a, a + n)] == list(range(count))


def test_plan_chunks_refuses_nonsense():
    with pytest.raises(ValueError, match="count, workers and chunk_frames"):
        parallel.plan_chunks(0, 2)


@pytest.mark.parametrize(
    "rank,gpu_ids,devices,expected",
    [
        (0, [], [None], None),  # llvmpipe here: one software device, the default
        (1, [], [], None),  # EGL without device enumeration
        (3, [], [None, None], 1),  # several devices, no Ray GPUs: rank mod count
        (0, [2], [0, 1, 2, 3], 2),  # Ray's GPU 2 is EGL device 2
        (0, [1], [3, 2, 1, 0], 2),  # ... found by its CUDA index when EGL reverses them
        (0, ["1"], [None, None], 1),  # no CUDA index from EGL: the GPU id as the index
        (0, [5], [None, None], None),  # an id past the devices: the default device
    ],
)
def test_choose_device(rank, gpu_ids, devices, expected):
    assert parallel.choose_device(rank, gpu_ids, devices) == expected


def test_egl_lists_this_machines_devices(gl_context):
    """Mesa's EGL enumerates its devices (here llvmpipe's one software device, no CUDA index);
    a GPU node lists one per GPU (not tested here: no GPU)."""
    devices = parallel.egl_devices()
    assert len(devices) >= 1
    assert all(d is None or isinstance(d, int) for d in devices)


def test_code_digest_follows_the_shader_folder(tmp_path, monkeypatch):
    import shutil

    from bloom_passage.resources import shader_dir

    here = parallel.code_digest()
    copy = tmp_path / "shaders"
    shutil.copytree(shader_dir(), copy)
    monkeypatch.setenv("BLOOM_PASSAGE_SHADER_DIR", str(copy))
    assert parallel.code_digest() == here
    (copy / "render.frag").write_text((copy / "render.frag").read_text() + "\n// one more line\n")
    assert parallel.code_digest() != here


def test_without_ray_asking_for_it_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    assert parallel.ray_available() is False
    with pytest.raises(parallel.RayMissing) as caught:
        parallel.backend("auto", 2)
    message = str(caught.value)
    assert "\n" not in message and "pip install 'bloom-passage[ray]'" in message
    assert isinstance(parallel.backend(None), parallel.InProcess)


def test_workers_alone_is_refused():
    with pytest.raises(FieldError, match="workers 2: a worker count needs a Ray cluster") as caught:
        parallel.backend(None, 2)
    assert caught.value.field == "workers"


def test_a_raising_task_names_its_frame():
    from bloom_passage.assembly import ShaderCompileError

    error = parallel._relabelled(ShaderCompileError("render.frag:12: syntax error"), "film frame 4")
    assert isinstance(error, ShaderCompileError) and str(error) == "film frame 4: render.frag:12: syntax error"
    odd = parallel._relabelled(KeyError("x"), "frame 2")  # KeyError quotes its message: not kept
    assert isinstance(odd, parallel.WorkerError) and str(odd).startswith("frame 2: KeyError")


# ---------------------------------------------------------------------------- the commands, without Ray
RAY_COMMANDS = {
    "render": ["render", "--film", "--frames", "2", "--width", "32", "--height", "18", "--out-dir", "{d}/frames"],
    "video": ["video", "--film", "--frames", "2", "--width", "32", "--height", "18", "--out", "{d}/v.mp4"],
    "temporal": ["temporal", "--frames", "3", "--width", "32", "--height", "18", "--json", "{d}/t.json"],
    "sweep": ["sweep", "--quick", "--width", "32", "--height", "18", "--out-dir", "{d}/sweep"],
    "steps": ["steps", "--seed", "1", "2", "--json", "{d}/s.json"],
}


def _argv(name: str, folder) -> list[str]:
    return [word.format(d=folder) for word in RAY_COMMANDS[name]]


def _main(argv: list[str]) -> int:
    """cli.main's exit status, argparse's refusals (SystemExit) included."""
    from bloom_passage import cli

    try:
        return cli.main(argv)
    except SystemExit as exc:
        return exc.code


def _one_line(text: str) -> str:
    lines = text.strip().splitlines()
    assert len(lines) == 1, text
    return lines[0]


@pytest.mark.parametrize("name", sorted(RAY_COMMANDS))
def test_ray_without_ray_installed_is_one_line_naming_the_extra(name, tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)
    assert _main([*_argv(name, tmp_path), "--ray", "auto"]) == 2
    line = _one_line(capsys.readouterr().err)
    assert "--ray" in line and "pip install 'bloom-passage[ray]'" in line
    assert list(tmp_path.iterdir()) == []  # refused before any work


@pytest.mark.parametrize("name", sorted(RAY_COMMANDS))
def test_workers_without_ray_is_refused_before_any_work(name, tmp_path, capsys):
    assert _main([*_argv(name, tmp_path), "--workers", "2"]) == 2
    assert "--workers needs --ray" in _one_line(capsys.readouterr().err)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("address", ["", "nohost", "head:0", "head:70000", "http://head:6379", "a b:1"])
def test_a_bad_ray_address_is_refused(address, tmp_path, capsys):
    assert _main([*_argv("render", tmp_path), "--ray", address]) == 2
    assert "--ray" in _one_line(capsys.readouterr().err)


@pytest.mark.parametrize("address", ["auto", "head:6379", "10.0.0.5:6379", "ray://head:10001", "[::1]:6379"])
def test_good_ray_addresses_parse(address, monkeypatch):
    from bloom_passage.cliutil import ray_address

    monkeypatch.setattr(parallel, "ray_installed", lambda: True)
    assert ray_address(address) == address


@pytest.mark.ray
def test_an_address_where_nothing_answers_is_one_line_at_once(tmp_path, capsys):
    """Ray retries an unreachable cluster for minutes (measured: still retrying after 120 s);
    the address is probed first (PROBE_SECONDS)."""
    import socket
    import time

    with socket.socket() as sock:  # a port that was free a moment ago
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    began = time.monotonic()
    assert _main([*_argv("render", tmp_path), "--ray", f"127.0.0.1:{port}"]) == 1
    assert time.monotonic() - began < 30
    line = _one_line(capsys.readouterr().err)
    assert f"--ray 127.0.0.1:{port}: no Ray cluster answers there" in line
    assert list(tmp_path.iterdir()) == []
