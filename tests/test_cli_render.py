"""`bloom-passage render`: frames, sequences, and bad input as one line with exit 2."""

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from bloom_passage import cli
from bloom_passage.cliutil import STATE_KEYS


def _run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "bloom_passage", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


def test_render_writes_the_frame_it_was_asked_for(tmp_path, gl_context):
    out = tmp_path / "f.png"
    assert cli.main(["render", "--width", "64", "--height", "36", "--z", "6", "--out", str(out)]) == 0
    image = np.array(Image.open(out))
    assert image.shape == (36, 64, 3)
    assert image.std() > 10


def test_state_query_matches_the_same_options(tmp_path, gl_context):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    cli.main(["render", "--width", "48", "--height", "27", "--z", "12.5", "--seed", "7", "--time", "1.5",
              "--near", "1.2", "--far", "9", "--out", str(a)])
    cli.main(["render", "--width", "48", "--height", "27",
              "--state", "http://127.0.0.1:8000/?seed=7&z=12.5&t=1.5&near=1.2&far=9", "--out", str(b)])
    assert np.array_equal(np.array(Image.open(a)), np.array(Image.open(b)))


def test_sequence_runs_on_a_fixed_clock(tmp_path, gl_context):
    out_dir = tmp_path / "seq"
    assert cli.main(["render", "--width", "32", "--height", "18", "--frames", "3", "--fps", "10",
                     "--speed", "0.5", "--pipeline", "raw", "--out-dir", str(out_dir)]) == 0
    frames = sorted(out_dir.glob("frame_*.png"))
    assert [f.name for f in frames] == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    # frame 2 is the still frame at time 0.2 and z + 0.1: the clock is the frame index
    still = tmp_path / "still.png"
    cli.main(["render", "--width", "32", "--height", "18", "--z", "6.1", "--time", "0.2", "--pipeline", "raw",
              "--out", str(still)])
    assert np.array_equal(np.array(Image.open(frames[2])), np.array(Image.open(still)))


def test_temporal_frames_are_the_pipelines_and_a_single_frame_is_warmed(tmp_path, gl_context):
    """render --frames with the temporal pipeline (the default) is frame k of the pipeline
    started at the state; a single temporal frame is the last of --warmup frames of flight
    before it on the same clock, and the page's frames=N field shows frame N-1."""
    from bloom_passage import sequence
    from bloom_passage.state import FrameState

    state = FrameState(width=32, height=18, z=6.0, speed=0.82)
    out_dir = tmp_path / "seq"
    assert cli.main(["render", "--width", "32", "--height", "18", "--speed", "0.82", "--frames", "4",
                     "--out-dir", str(out_dir)]) == 0
    api = list(sequence.frames(state, 4, 60.0, pipeline="temporal"))
    for k in range(4):
        assert np.array_equal(np.array(Image.open(out_dir / f"frame_{k:04d}.png")), api[k])
    warmed = tmp_path / "warmed.png"
    assert cli.main(["render", "--width", "32", "--height", "18", "--speed", "0.82", "--z", f"{state.z + 3 * 0.82 / 60}",
                     "--time", f"{3 / 60}", "--warmup", "3", "--out", str(warmed)]) == 0
    assert np.array_equal(np.array(Image.open(warmed)), api[3])
    held = tmp_path / "held.png"
    assert cli.main(["render", "--state", "w=32&h=18&speed=0.82&fps=60&frames=4", "--out", str(held)]) == 0
    assert np.array_equal(np.array(Image.open(held)), api[3])


@pytest.mark.parametrize("args,needle", [
    (["--width", "-3"], "--width"),
    (["--height", "0"], "--height"),
    (["--width", "abc"], "not an integer"),
    (["--z", "nan"], "finite"),
    (["--near", "5", "--far", "2"], "less than far"),
    (["--speed", "-1"], "--speed"),
    (["--seed", "-4"], "seed"),
    (["--state", "seed=x"], "seed"),
    (["--state", "zoom=3"], "unknown state field"),
    (["--frames", "2"], "--out-dir"),
    (["--out-dir", "d"], "--frames"),
    (["--fps", "0", "--frames", "2", "--out-dir", "d"], "--fps"),
])
def test_bad_values_exit_2_with_one_line(tmp_path, args, needle):
    result = _run("render", "--out", str(tmp_path / "x.png"), *args, cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "x.png").exists()


def test_unknown_command_exits_2(tmp_path):
    result = _run("fly", cwd=tmp_path)
    assert result.returncode == 2 and "invalid choice" in result.stderr


def test_missing_egl_is_one_clear_line(monkeypatch, capsys):
    from bloom_passage import gl

    monkeypatch.setattr(gl.ctypes.util, "find_library", lambda name: None if name == "EGL" else f"lib{name}.so")
    with pytest.raises(gl.GLUnavailable, match=r"libEGL\.so \(libegl1"):
        gl.create_context()

    def no_context():
        raise gl.GLUnavailable("no headless OpenGL: system library libEGL.so (libegl1) is not installed")

    monkeypatch.setattr("bloom_passage.renderer.get_context", no_context)
    monkeypatch.setattr("bloom_passage.programs.get_context", no_context)
    monkeypatch.setattr("bloom_passage.pipeline.get_context", no_context)
    assert cli.main(["render", "--width", "8", "--height", "8", "--out", "/nonexistent/x.png"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "libEGL.so" in err[0]


def test_state_keys_cover_the_frame_state():
    from dataclasses import fields

    from bloom_passage.renderer import FrameState

    targets = set(STATE_KEYS.values())
    assert {f.name for f in fields(FrameState)} - {"gaze"} <= targets
    assert {"gaze_x", "gaze_y"} <= targets
