"""`bloom-passage render`: frames, sequences, and bad input as one line with exit 2."""

import fcntl
import json
import os
import pty
import re
import shutil
import struct
import subprocess
import sys
import termios

import numpy as np
import pytest
from interrupt import Child
from PIL import Image

from bloom_passage import cli
from bloom_passage.cliutil import STATE_KEYS


def _run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "bloom_passage", *args], capture_output=True, text=True, cwd=cwd, timeout=300
    )


@pytest.mark.slow  # 14.9 s (--durations, 2 cores under load; docs/testing.md)
def test_render_writes_the_frame_it_was_asked_for(tmp_path, gl_context):
    out = tmp_path / "f.png"
    assert cli.main(["render", "--width", "64", "--height", "36", "--z", "6", "--out", str(out)]) == 0
    image = np.array(Image.open(out))
    assert image.shape == (36, 64, 3)
    assert image.std() > 10


@pytest.mark.slow  # 24.4 s (--durations, 2 cores under load; docs/testing.md)
def test_state_query_matches_the_same_options(tmp_path, gl_context):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    cli.main(
        [
            "render",
            "--width",
            "48",
            "--height",
            "27",
            "--z",
            "12.5",
            "--seed",
            "7",
            "--time",
            "1.5",
            "--near",
            "1.2",
            "--far",
            "9",
            "--out",
            str(a),
        ]
    )
    cli.main(
        [
            "render",
            "--width",
            "48",
            "--height",
            "27",
            "--state",
            "http://127.0.0.1:8000/?seed=7&z=12.5&t=1.5&near=1.2&far=9",
            "--out",
            str(b),
        ]
    )
    assert np.array_equal(np.array(Image.open(a)), np.array(Image.open(b)))


def test_sequence_runs_on_a_fixed_clock(tmp_path, gl_context):
    out_dir = tmp_path / "seq"
    assert (
        cli.main(
            [
                "render",
                "--width",
                "32",
                "--height",
                "18",
                "--frames",
                "3",
                "--fps",
                "10",
                "--speed",
                "0.5",
                "--pipeline",
                "raw",
                "--out-dir",
                str(out_dir),
            ]
        )
        == 0
    )
    frames = sorted(out_dir.glob("frame_*.png"))
    assert [f.name for f in frames] == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    # frame 2 is the still frame at time 0.2 and z + 0.1: the clock is the frame index
    still = tmp_path / "still.png"
    cli.main(
        [
            "render",
            "--width",
            "32",
            "--height",
            "18",
            "--z",
            "6.1",
            "--time",
            "0.2",
            "--pipeline",
            "raw",
            "--out",
            str(still),
        ]
    )
    assert np.array_equal(np.array(Image.open(frames[2])), np.array(Image.open(still)))


@pytest.mark.slow  # 8.9 s (--durations, 2 cores under load; docs/testing.md)
def test_temporal_frames_are_the_pipelines_and_a_single_frame_is_warmed(tmp_path, gl_context):
    """render --frames with the temporal pipeline (the default) is frame k of the pipeline
    started at the state; a single temporal frame is the last of --warmup frames of flight
    before it on the same clock, and the page's frames=N field shows frame N-1."""
    from bloom_passage import parallel
    from bloom_passage.state import FrameState

    state = FrameState(width=32, height=18, z=6.0, speed=0.82)
    out_dir = tmp_path / "seq"
    assert (
        cli.main(
            ["render", "--width", "32", "--height", "18", "--speed", "0.82", "--frames", "4", "--out-dir", str(out_dir)]
        )
        == 0
    )
    api = list(parallel.frames(state, 4, 60.0, pipeline="temporal"))
    for k in range(4):
        assert np.array_equal(np.array(Image.open(out_dir / f"frame_{k:04d}.png")), api[k])
    warmed = tmp_path / "warmed.png"
    assert (
        cli.main(
            [
                "render",
                "--width",
                "32",
                "--height",
                "18",
                "--speed",
                "0.82",
                "--z",
                f"{state.z + 3 * 0.82 / 60}",
                "--time",
                f"{3 / 60}",
                "--warmup",
                "3",
                "--out",
                str(warmed),
            ]
        )
        == 0
    )
    assert np.array_equal(np.array(Image.open(warmed)), api[3])
    held = tmp_path / "held.png"
    assert cli.main(["render", "--state", "w=32&h=18&speed=0.82&fps=60&frames=4", "--out", str(held)]) == 0
    assert np.array_equal(np.array(Image.open(held)), api[3])


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--width", "-3"], "--width"),
        (["--height", "0"], "--height"),
        (["--width", "abc"], "not an integer"),
        (["--width", "9000"], "image size must be 1..8192"),
        (["--z", "nan"], "finite"),
        (["--near", "5", "--far", "2"], "less than far"),
        (["--speed", "-1"], "--speed"),
        (["--seed", "-4"], "seed"),
        (["--state", "seed=x"], "seed"),
        (["--state", "zoom=3"], "unknown state field"),
        (["--frames", "2"], "--out-dir"),
        (["--out-dir", "d"], "--frames"),
        (["--fps", "0", "--frames", "2", "--out-dir", "d"], "--fps"),
        # finite in float64, beyond what float32 renders (state.py; tools/float32_ranges.py)
        (["--z", "1e9"], "argument --z: must be in -4096..4096 m"),
        (["--z", "1e39"], "argument --z: must be in -4096..4096 m"),
        (["--z", "1e7"], "argument --z: must be in"),
        (["--time", "1e39"], "argument --time: must be in 0..8192 s"),
        (["--gaze", "1e30", "1e30"], "argument --gaze: must be in -2.5..2.5 m"),
        (["--gaze", "2", "2"], "--gaze GX GY"),
        (["--state", "gx=1e40"], "--state field gx: must be in -2.5..2.5"),
        (["--state", "z=5000"], "--state field z: must be in -4096..4096"),
        (["--state", "t=1e39"], "--state field t: must be in 0..8192"),
        (["--frames", "5000", "--speed", "1", "--fps", "1", "--out-dir", "d"], "ends at z 5005 m"),
        # frame 1 would be at time inf; refused before frame 0, naming the clock
        (["--fps", "5e-324", "--frames", "3", "--out-dir", "d"], "--fps 4.94066e-324: 3 frames at 4.94066e-324 fps"),
        (["--time", "8000", "--frames", "20000", "--out-dir", "d"], "--time 8000: 20000 frames at 60 fps"),
        # negative numbers and the words inf and nan reach the value check
        (["--z", "-inf"], "argument --z: not a finite number: '-inf'"),
        (["--z", "-1e5"], "argument --z: must be in -4096..4096 m (float32 precision), got -1e5"),
        (["--time", "-nan"], "argument --time: not a finite number"),
        (["--gaze", "-1", "-inf"], "argument --gaze: not a finite number: '-inf'"),
        (["--seed", "-1e3"], "argument --seed: not an integer seed"),
        # output paths checked before the work; PNG only
        (["--out", "o.jpg"], "argument --out: the image is written as PNG only"),
        (["--out", "o"], "PNG only"),
        (["--out", ""], "argument --out: an empty path"),
        (["--out", "."], "argument --out: . is a folder"),
        (["--out", "/proc/x.png"], "argument --out: cannot write in /proc"),
        (["--out", "/etc/hostname/x.png"], "argument --out: /etc/hostname is a file, not a folder"),
        (["--frames", "2", "--out-dir", "/etc/hostname"], "argument --out-dir: /etc/hostname is a file"),
        (["--frames", "2", "--out-dir", "/proc/seq"], "argument --out-dir: cannot write in /proc"),
        (["--frames", "2", "--out-dir", "d", "--out", "x.png"], "--out names a single frame"),
        # options that do not apply are refused; --instants has one range
        (["--instants", "4"], "--instants belongs to --film"),
        (["--shutter-angle", "90"], "--shutter-angle belongs to --film"),
        (["--film", "--no-prefilter"], "--prefilter/--no-prefilter and --film exclude each other"),
        (["--film", "--pipeline", "raw"], "--pipeline and --film exclude each other"),
        (["--film", "--warmup", "3"], "--warmup and --film exclude each other"),
        (["--film", "--instants", "65"], "argument --instants: must be in 1..64"),
        (["--film", "--instants", "0"], "argument --instants: must be in 1..64"),
        # one line naming the option and its range; a flight out of the z range names the
        # field that took it there, z or speed, whatever the warm-up
        (["--warmup", "100000000"], "--speed 0.82: the warm-up flight before it (100000000 frames at 60 fps)"),
        (["--z", "-4096"], "--z -4096: the warm-up flight before it (16 frames at 60 fps) at speed 0.82 m/s (0.218667"),
        (["--speed", "33"], "argument --speed: must be in 0..32 m/s"),
        (["--state", "speed=1e30"], "--state field speed: must be in 0..32 (a number), got '1e30'"),
        (["--film", "--supersample", "5000"], "argument --supersample: must be in 1..4"),
        (
            ["--film", "--supersample", "4", "--width", "4096", "--height", "8"],
            "--supersample 4 renders 16384x32, over the 8192 px per side limit: must be in 1..2 at 4096x8",
        ),
        (["--state", "="], "--state: a field without a name"),
    ],
)
def test_bad_values_exit_2_with_one_line(tmp_path, cli_in_process, args, needle):
    result = cli_in_process("render", *args, cwd=tmp_path)  # the default output would go here
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], result.stderr
    assert "Traceback" not in result.stderr
    assert list(tmp_path.iterdir()) == []  # no partial file, no empty folder


def test_the_default_output_is_checked_before_the_work_too():
    result = _run("render", "--width", "8", "--height", "8", cwd="/proc")  # nothing can be made there
    assert result.returncode == 2
    assert result.stderr.strip() == (
        "bloom-passage render: error: --out frame.png (the default): cannot write in . (No such file or directory)"
    )


def test_a_folder_named_like_the_default_output_is_refused_before_rendering(tmp_path, monkeypatch, capsys):
    (tmp_path / cli.DEFAULT_OUT).mkdir()
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli.sequence, "single_frame", lambda *_, **__: pytest.fail("rendering started"))
    assert cli.main(["render", "--width", "8", "--height", "8"]) == 2
    assert capsys.readouterr().err.strip() == (
        "bloom-passage render: error: --out frame.png (the default): frame.png is a folder; give a file name"
    )


def test_one_progress_line_covers_the_warm_up_and_the_frame(tmp_path, gl_context, capsys):
    assert (
        cli.main(["render", "--width", "64", "--height", "36", "--warmup", "3", "--out", str(tmp_path / "f.png")]) == 0
    )
    lines = capsys.readouterr().err.strip().splitlines()  # stderr is not a terminal here
    assert len(lines) == 2, lines
    # the seconds are the machine's (0 s alone, 2 s on a loaded one): not asserted
    assert re.fullmatch(r"render 64x36 \(3 warm-up frames, then 1\): 1/4 frame \(\d+ s\)", lines[0]), lines
    assert lines[1].startswith("render 64x36 (3 warm-up frames, then 1): done, 4/4 frame in ")


def test_on_a_terminal_the_bar_stays(monkeypatch):
    import io

    from bloom_passage import progress

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    screen = Terminal()
    monkeypatch.setattr(sys, "stderr", screen)
    assert list(progress.progress(range(4), 4, "render 8x8", unit="frame")) == [0, 1, 2, 3]
    last = [part for part in screen.getvalue().split("\r") if part.strip()][-1]
    assert "render 8x8" in last and "4/4" in last, screen.getvalue()  # not wiped when the loop ends


def test_version_comes_from_the_package_metadata(capsys):
    import importlib.metadata

    with pytest.raises(SystemExit) as exit_:
        cli.main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"bloom-passage {importlib.metadata.version('bloom-passage')}"


@pytest.mark.slow  # 138.8 s (--durations, 2 cores under load; docs/testing.md)
def test_the_film_is_the_same_whichever_command_renders_it(tmp_path, gl_context, monkeypatch):
    """`render --film`, `video --film` and `temporal` build the film through one function
    (sequence.film_settings): the same inputs give the same frame 0, bit for bit, with the
    prefilter off in all three."""
    from bloom_passage.commands import temporal as temporal_command
    from bloom_passage.commands import video
    from bloom_passage.diagnostics import temporal

    size = ["--width", "64", "--height", "36", "--z", "9", "--seed", "3", "--speed", "0.82"]
    film = ["--instants", "2", "--supersample", "2", "--shutter-angle", "180", "--define", "BP_MAX_STEPS=96"]
    out = tmp_path / "film.png"
    assert cli.main(["render", *size, "--film", *film, "--out", str(out)]) == 0
    rendered = np.array(Image.open(out))

    encoded = []

    def capture(plan, images, **_):
        encoded.extend(images)
        plan.out.write_bytes(b"-")  # what the summary line measures
        return len(encoded)

    monkeypatch.setattr(video, "encode", capture)
    assert (
        cli.main(["video", *size, "--film", *film, "--frames", "1", "--fps", "60", "--out", str(tmp_path / "film.mp4")])
        == 0
    )

    class Enough(Exception):
        pass

    measured = []
    film_stack = temporal.methods.film_stack  # where run_methods looks it up

    def first_film(*args, **kwargs):
        measured.append(film_stack(*args, **kwargs))
        raise Enough

    monkeypatch.setattr(temporal.methods, "film_stack", first_film)
    with pytest.raises(Enough):
        temporal_command.run(cli.build_parser().parse_args(["temporal", *size, *film, "--frames", "3", "--no-cache"]))
    assert rendered.std() > 5  # a frame, not a blank
    assert np.array_equal(encoded[0], rendered)
    assert np.array_equal(measured[0][0], rendered)


def test_help_says_render_writes_png_only():
    result = _run("render", "--help")
    assert "PNG only" in " ".join(result.stdout.split())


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

    from bloom_passage.state import FrameState

    targets = set(STATE_KEYS.values())
    assert {f.name for f in fields(FrameState)} - {"gaze"} <= targets
    assert {"gaze_x", "gaze_y"} <= targets


# --------------------------------------------------------------------------- long renders


@pytest.mark.parametrize("parent", ["default", "sigint-ignored"])
@pytest.mark.slow  # 3.5 s for 2 cases (--durations, 2 cores, load 2-5; docs/testing.md)
def test_ctrl_c_stops_a_large_render_within_seconds(tmp_path, parent):
    """In one draw call, Ctrl-C at 4 s into a 2048x2048 frame acted after 68 s.
    Tiled, it acts after the tile being drawn: measured 0.3-1.5 s from SIGINT to exit here (2
    cores shared with other renders; a tile takes 0.3-0.5 s median, 1.4 s at most: python
    tools/benchmark.py --tiles). The bound leaves room for a loaded machine and still fails
    without tiles, where the frame takes minutes. The same must hold when the parent shell
    started the job with SIGINT ignored (a job started with & inherits that)."""
    out = tmp_path / "big.png"
    # the raw pipeline's tiles report as they start; the temporal pipeline's Ctrl-C, between
    # and within its passes and warm-up frames, is tests/test_ctrl_c.py's
    argv = [sys.executable, "-m", "bloom_passage", "render", "--pipeline", "raw", "--width", "2048", "--height", "2048"]
    argv += ["--out", str(out)]
    with Child(argv, ready="stderr", ignore_sigint=parent == "sigint-ignored") as child:
        # printed as the first tile starts (compiled by then)
        assert child.first.startswith("render 2048x2048: 1/256 tile"), child.first
        stopped = child.interrupt(settle=1.0, timeout=300)
    print(f"Ctrl-C to exit: {stopped.seconds:.2f} s")
    assert stopped.returncode == 130, stopped.stderr
    assert stopped.stderr.strip().splitlines()[-1] == "bloom-passage render: interrupted"
    assert "Traceback" not in stopped.stderr
    assert stopped.seconds < 8.0, f"Ctrl-C took {stopped.seconds:.1f} s to act"
    assert list(tmp_path.iterdir()) == []  # no partial PNG


@pytest.mark.slow  # 2.4 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_a_large_render_shows_a_progress_bar_on_a_terminal(tmp_path):
    out = tmp_path / "f.png"
    master, slave = pty.openpty()
    # A real terminal has a size; tqdm draws nothing on a 0-column one.
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "bloom_passage",
            "render",
            "--pipeline",
            "raw",
            "--width",
            "300",
            "--height",
            "140",
            "--out",
            str(out),
        ],
        stdout=subprocess.PIPE,
        stderr=slave,
    )
    os.close(slave)
    shown = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # EIO: the terminal's other end closed
            break
        if not chunk:
            break
        shown += chunk
    os.close(master)
    assert process.wait(timeout=120) == 0
    text = shown.decode(errors="replace")
    assert "render 300x140:" in text and "/6 [" in text and "tile" in text, text  # tqdm's bar, 3x2 tiles
    assert out.exists()


@pytest.mark.slow  # 2.7 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_off_a_terminal_a_large_render_prints_a_progress_line(tmp_path):
    result = _run("render", "--pipeline", "raw", "--width", "300", "--height", "140", "--out", str(tmp_path / "f.png"))
    assert result.returncode == 0, result.stderr
    assert result.stderr.startswith("render 300x140: 1/6 tile (0 s)"), result.stderr
    assert "render 300x140: done, 6/6 tile in " in result.stderr.splitlines()[-1], result.stderr
    assert result.stdout.startswith("wrote ")  # stdout stays parseable


def test_a_sequence_off_a_terminal_says_where_it_is(tmp_path):
    result = _run("render", "--width", "16", "--height", "9", "--frames", "3", "--out-dir", str(tmp_path / "seq"))
    assert result.returncode == 0, result.stderr
    assert result.stderr.startswith("render: 1/3 frame"), result.stderr


# --------------------------------------------------------------------------- the environment


def _shader_copy(tmp_path, edit):
    from bloom_passage.resources import shader_dir

    target = tmp_path / "shaders"
    shutil.copytree(shader_dir(), target)
    manifest = target / "manifest.json"
    manifest.write_text(edit(manifest.read_text()))
    return target


def _without(key):
    def edit(text):
        data = json.loads(text)
        if key == "render":
            del data["programs"]["render"]
        else:
            del data[key]
        return json.dumps(data)

    return edit


@pytest.mark.parametrize(
    "command", [["render", "--width", "8", "--height", "8"], ["budget", "--width", "8", "--height", "8"]]
)
@pytest.mark.parametrize(
    "edit,needle",
    [
        (lambda text: text.replace('"programs": {', '"programs": {,', 1), "manifest.json:{programs}: not valid JSON"),
        (_without("render"), "manifest.json: no program 'render'"),
        (_without("contract"), "manifest.json: the contract has no group"),
        (lambda text: "", "manifest.json:1: not valid JSON"),
    ],
    ids=["malformed", "no-render-program", "no-contract", "empty"],
)
def test_a_broken_manifest_is_one_line_naming_the_file(tmp_path, command, edit, needle):
    """An environment problem, so exit 1 with one line, never a traceback."""
    folder = _shader_copy(tmp_path, edit)
    from bloom_passage.resources import shader_dir

    manifest = (shader_dir() / "manifest.json").read_text()
    needle = needle.format(programs=manifest[: manifest.index('"programs": {')].count("\n") + 1)
    out = tmp_path / "x.png"
    env = dict(os.environ, BLOOM_PASSAGE_SHADER_DIR=str(folder))
    result = subprocess.run(
        [sys.executable, "-m", "bloom_passage", *command] + (["--out", str(out)] if command[0] == "render" else []),
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and str(folder) in lines[0], result.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    "value,needle",
    [
        ("/nope", "BLOOM_PASSAGE_SHADER_DIR=/nope: no such folder"),
        ("/tmp", "BLOOM_PASSAGE_SHADER_DIR=/tmp: no manifest.json there"),
    ],
)
def test_a_missing_shader_folder_is_one_line(tmp_path, value, needle):
    env = dict(os.environ, BLOOM_PASSAGE_SHADER_DIR=value)
    for args in (
        ["render", "--width", "8", "--height", "8", "--out", str(tmp_path / "x.png")],
        ["steps", "--define", "BP_MAX_STEPS=64"],
    ):  # read at parse time
        result = subprocess.run(
            [sys.executable, "-m", "bloom_passage", *args], capture_output=True, text=True, env=env, timeout=120
        )
        assert result.returncode == 1
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and needle in lines[0], result.stderr


def test_verbose_prints_the_traceback(tmp_path):
    env = dict(os.environ, BLOOM_PASSAGE_SHADER_DIR="/nope")
    args = [
        sys.executable,
        "-m",
        "bloom_passage",
        "render",
        "--width",
        "8",
        "--height",
        "8",
        "--out",
        str(tmp_path / "x.png"),
    ]
    quiet = subprocess.run(args, capture_output=True, text=True, env=env, timeout=120)
    loud = subprocess.run([*args, "--verbose"], capture_output=True, text=True, env=env, timeout=120)
    assert "Traceback" not in quiet.stderr
    assert "Traceback" in loud.stderr and loud.stderr.strip().endswith("no such folder")
    assert quiet.returncode == loud.returncode == 1
