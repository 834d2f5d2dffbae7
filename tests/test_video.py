"""`bloom-passage video`: the files decode to the frames `render --frames` writes (up to the
codec), a GIF loops, bad input is refused before any work, and nothing is left half-written.

The SSIM bounds below come from one run of the measurement helper in this file:
    python tests/test_video.py
(96x54, 12 frames, seed 1, z 6, Mesa llvmpipe, the ffmpeg n9.0.2 of the imageio-ffmpeg wheel). For each format
it prints the mean and minimum SSIM of decoded frame k against PNG k, and the mean SSIM
against the better of PNG k-1 and k+1: the raw pipeline changes enough from one frame to the
next that an off-by-one clock falls below the mean bound, and the gap test catches it too.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from video_frames import decode, interrupt_video, png_frames

from bloom_passage import cli, sequence
from bloom_passage.state import FrameState

SIZE = ["--width", "96", "--height", "54"]
# The raw pipeline: it changes enough between frames for the clock check below (the
# temporal one, the default, is smoother from frame to frame by design).
RAW = ["--pipeline", "raw"]
FRAMES = 12
# Measured (see the docstring): mean / min SSIM against the same frame, and the gap between
# the same frame and the best neighbour, per format.
#   .mp4  (crf 18): mean 0.929, min 0.903, neighbours 0.890, gap 0.039
#   .webm (crf 30): mean 0.951, min 0.938, neighbours 0.899, gap 0.053
#   .gif  (25 fps): mean 0.978, min 0.977, neighbours 0.820, gap 0.158
BOUNDS = {".mp4": (0.91, 0.88, 0.02), ".webm": (0.93, 0.91, 0.02), ".gif": (0.95, 0.94, 0.05)}


def _png_sequence(folder: Path, fps: float) -> list[np.ndarray]:
    assert (
        cli.main(["render", *SIZE, *RAW, "--frames", str(FRAMES), "--fps", f"{fps:g}", "--out-dir", str(folder)]) == 0
    )
    pngs = png_frames(folder)
    assert len(pngs) == FRAMES
    return pngs


def agreement(decoded: list[np.ndarray], pngs: list[np.ndarray]) -> tuple[float, float, float]:
    """Mean and minimum SSIM of decoded frame k against PNG k, and the mean SSIM of decoded
    frame k against the better of PNG k-1 and PNG k+1."""
    from skimage.metrics import structural_similarity

    def ssim(a, b):
        return structural_similarity(a, b, channel_axis=2, data_range=255)

    same = [ssim(d, p) for d, p in zip(decoded, pngs)]
    neighbours = [
        max(ssim(decoded[k], pngs[j]) for j in (k - 1, k + 1) if 0 <= j < len(pngs)) for k in range(len(decoded))
    ]
    return float(np.mean(same)), float(min(same)), float(np.mean(neighbours))


def _video(tmp_path: Path, name: str, *extra: str) -> subprocess.CompletedProcess:
    """The command as a user runs it (stderr is a pipe here, so progress comes as lines)."""
    return subprocess.run(
        [sys.executable, "-m", "bloom_passage", "video", *SIZE, "--out", str(tmp_path / name), *extra],
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.fixture(scope="module")
def pngs_60(tmp_path_factory, gl_context):
    return _png_sequence(tmp_path_factory.mktemp("png60"), 60.0)


@pytest.fixture(scope="module")
def pngs_25(tmp_path_factory, gl_context):
    return _png_sequence(tmp_path_factory.mktemp("png25"), 25.0)


def _check_against_pngs(path: Path, decoded, pngs, artifact_dir):
    mean, low, neighbours = agreement(decoded, pngs)
    print(f"{path.name}: SSIM mean {mean:.4f}, min {low:.4f}; best neighbour mean {neighbours:.4f}")
    mean_bound, min_bound, gap_bound = BOUNDS[path.suffix]
    if not (mean >= mean_bound and low >= min_bound and mean - neighbours >= gap_bound):
        for k in (0, len(decoded) // 2):
            Image.fromarray(decoded[k]).save(artifact_dir / f"decoded_{k:02d}.png")
            Image.fromarray(pngs[k]).save(artifact_dir / f"png_{k:02d}.png")
    assert mean >= mean_bound, f"mean SSIM {mean:.4f} < {mean_bound}; frames in {artifact_dir}"
    assert low >= min_bound, f"min SSIM {low:.4f} < {min_bound}; frames in {artifact_dir}"
    assert mean - neighbours >= gap_bound, (
        f"frame k matches PNG k ({mean:.4f}) hardly better than its neighbours ({neighbours:.4f}): is the clock off?"
    )


# --------------------------------------------------------------------------- formats


def test_mp4_is_h264_with_the_frames_of_render_frames(tmp_path, pngs_60, artifact_dir):
    result = _video(tmp_path, "flight.mp4", *RAW, "--frames", str(FRAMES))
    assert result.returncode == 0, result.stderr
    assert "wrote" in result.stdout and "H.264" in result.stdout
    decoded, meta = decode(tmp_path / "flight.mp4")
    assert len(decoded) == FRAMES
    assert decoded[0].shape == (54, 96, 3)
    assert meta["codec"] == "h264" and meta["fps"] == 60.0
    assert meta["pix_fmt"].startswith("yuv420p(tv, bt709"), meta["pix_fmt"]
    _check_against_pngs(tmp_path / "flight.mp4", decoded, pngs_60, artifact_dir)
    # Piped: one progress line per 10% (12 frames cross ten tenths), on stderr only.
    lines = [line for line in result.stderr.splitlines() if line.startswith("video:")]
    assert len(lines) == 10, result.stderr
    assert all(
        re.fullmatch(r"video: +\d+% \(\d+/12 frames, [\d.]+ frame/s, ETA \d+:\d\d:\d\d\)", line) for line in lines
    ), lines
    assert lines[-1].startswith("video: 100% (12/12")
    assert [p.name for p in tmp_path.iterdir()] == ["flight.mp4"]  # no temporary left


@pytest.mark.slow  # 1.5 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_webm_is_vp9_with_the_same_frames(tmp_path, pngs_60, artifact_dir):
    out = tmp_path / "flight.webm"
    assert cli.main(["video", *SIZE, *RAW, "--frames", str(FRAMES), "--out", str(out)]) == 0
    decoded, meta = decode(out)
    assert len(decoded) == FRAMES and decoded[0].shape == (54, 96, 3)
    assert meta["codec"] == "vp9", meta
    assert out.read_bytes()[:4] == b"\x1a\x45\xdf\xa3"  # EBML: a Matroska/WebM file
    _check_against_pngs(out, decoded, pngs_60, artifact_dir)


@pytest.mark.slow  # 2.6 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_gif_loops_at_25_fps_with_the_same_frames(tmp_path, pngs_25, artifact_dir):
    out = tmp_path / "flight.gif"
    assert cli.main(["video", *SIZE, *RAW, "--frames", str(FRAMES), "--out", str(out)]) == 0
    decoded, info = decode(out)
    assert len(decoded) == FRAMES and decoded[0].shape == (54, 96, 3)
    assert info.get("loop") == 0, info  # NETSCAPE2.0 loop count 0: forever
    assert info.get("duration") == 40, info  # 25 fps: 4 hundredths a frame
    _check_against_pngs(out, decoded, pngs_25, artifact_dir)


def test_gif_can_play_once_and_takes_odd_sizes(tmp_path, gl_context):
    # GIF has no chroma subsampling, so an odd size is fine there.
    out = tmp_path / "once.gif"
    assert (
        cli.main(
            ["video", "--width", "33", "--height", "19", "--frames", "3", "--fps", "10", "--no-loop", "--out", str(out)]
        )
        == 0
    )
    decoded, info = decode(out)
    assert len(decoded) == 3 and decoded[0].shape == (19, 33, 3)
    assert "loop" not in info, info  # no NETSCAPE2.0 block: plays once
    assert info.get("duration") == 100


def test_pad_makes_an_odd_size_even_and_says_so(tmp_path, gl_context, capsys):
    out = tmp_path / "padded.mp4"
    assert cli.main(["video", "--width", "33", "--height", "19", "--frames", "3", "--pad", "--out", str(out)]) == 0
    assert "padded to 34x20" in capsys.readouterr().err
    decoded, _ = decode(out)
    assert len(decoded) == 3 and decoded[0].shape == (20, 34, 3)


def test_film_frames_go_through_the_same_encoder(tmp_path, gl_context):
    """The film, not the raw frames: SSIM of the decoded frames against sequence.film_frames
    measured 0.940 and 0.933 (64x36, 2 instants, 2x, 180 degrees), against the raw frames 0.775
    and 0.778."""
    from skimage.metrics import structural_similarity

    out = tmp_path / "film.mp4"
    assert (
        cli.main(
            [
                "video",
                "--width",
                "64",
                "--height",
                "36",
                "--frames",
                "2",
                "--film",
                "--instants",
                "2",
                "--supersample",
                "2",
                "--shutter-angle",
                "180",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    decoded, _ = decode(out)
    assert len(decoded) == 2 and decoded[0].shape == (36, 64, 3)
    state = FrameState(width=64, height=36)
    film = sequence.film_frames(state, 2, 60.0, sequence.film_settings(instants=2, supersample=2, shutter_angle=180))
    for frame, reference in zip(decoded, film):
        ssim = structural_similarity(frame, reference, channel_axis=2, data_range=255)
        assert ssim >= 0.88, ssim


# --------------------------------------------------------------------------- frames come from sequence.py


def _synthetic(count, width=32, height=18):
    for k in range(count):
        image = np.zeros((height, width, 3), np.uint8)
        image[:, :, 0] = np.linspace(0, 255, width, dtype=np.uint8)[None, :]
        image[:, :, 1] = 20 * k
        yield image


def test_pipeline_choices_and_default_come_from_sequence(tmp_path, monkeypatch):
    calls = []

    def fake_frames(state, count, fps, *, pipeline, defines=None, renderer=None, start=0, scale=1.0):
        calls.append((state.width, count, fps, pipeline))
        return _synthetic(count)

    monkeypatch.setattr(sequence, "PIPELINES", ("raw", "temporal"))
    monkeypatch.setattr(sequence, "frames", fake_frames)
    out = tmp_path / "p.mp4"
    assert cli.main(["video", "--width", "32", "--height", "18", "--seconds", "0.1", "--out", str(out)]) == 0
    assert (
        cli.main(
            [
                "video",
                "--width",
                "32",
                "--height",
                "18",
                "--frames",
                "4",
                "--fps",
                "30",
                "--pipeline",
                "temporal",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert calls == [(32, 6, 60.0, sequence.DEFAULT_PIPELINE), (32, 4, 30.0, "temporal")]
    decoded, _ = decode(out)
    assert [round(frame[:, :, 1].mean() / 20) for frame in decoded] == [0, 1, 2, 3]


def test_stage_switches_and_defines_reach_sequence_frames(tmp_path, monkeypatch):
    calls = []

    def fake_frames(state, count, fps, *, pipeline, defines=None, renderer=None, start=0, scale=1.0):
        calls.append(dict(defines))
        return _synthetic(count)

    monkeypatch.setattr(sequence, "frames", fake_frames)
    out = tmp_path / "s.gif"
    assert (
        cli.main(
            [
                "video",
                "--width",
                "32",
                "--height",
                "18",
                "--frames",
                "3",
                "--no-prefilter",
                "--no-taa",
                "--define",
                "BP_MAX_STEPS=64",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert calls == [{"BP_PREFILTER": 0, "BP_TAA": 0, "BP_MOTION_BLUR": 1, "BP_MAX_STEPS": 64}]


def test_film_options_reach_sequence_film_frames(tmp_path, monkeypatch):
    calls = []

    def fake_film(state, count, fps, film, *, start=0):
        assert film.defines["BP_PREFILTER"] == 0  # the film is the raw march, unfiltered
        calls.append((count, film.instants, film.supersample, film.shutter_angle))
        return _synthetic(count)

    monkeypatch.setattr(sequence, "film_frames", fake_film)
    out = tmp_path / "f.gif"
    args = ["video", "--width", "32", "--height", "18", "--frames", "3", "--film", "--out", str(out)]
    assert cli.main(args) == 0
    assert cli.main([*args, "--instants", "3", "--supersample", "1", "--shutter-angle", "90"]) == 0
    assert calls == [
        (3, sequence.FILM_INSTANTS, sequence.FILM_SUPERSAMPLE, sequence.FILM_SHUTTER_ANGLE),
        (3, 3, 1, 90.0),
    ]


# --------------------------------------------------------------------------- refused up front


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--out", "x.avi"], "unknown extension ('.avi')"),
        (["--out", "x"], "unknown extension (none)"),
        (["--out", "x.mp4", "--width", "95"], "even sides"),
        (["--out", "x.webm", "--height", "53"], "even sides"),
        (["--out", "x.mp4", "--state", "w=33&h=18"], "even sides"),
        (["--out", "x.gif", "--fps", "60"], "100/n"),
        (["--out", "x.gif", "--fps", "100"], "100/n"),
        (["--out", "x.gif", "--width", "0"], "--width"),
        (["--out", "x.gif", "--width", "9000"], "8192"),
        (["--out", "x.gif", "--crf", "20"], "--crf"),
        (["--out", "x.mp4", "--crf", "52"], "0..51"),
        (["--out", "x.webm", "--crf", "64"], "0..63"),
        (["--out", "x.mp4", "--no-loop"], "--no-loop"),
        (["--out", "x.mp4", "--seconds", "0.001"], "less than one frame"),
        (["--out", "x.mp4", "--seconds", "1", "--frames", "2"], "not allowed with"),
        (["--out", "x.mp4", "--frames", "0"], "--frames"),
        (["--out", "x.mp4", "--fps", "0"], "--fps"),
        (["--out", "x.mp4", "--fps", "0.5"], "1..1000"),
        (["--out", "x.webm", "--fps", "5000"], "1..1000"),
        (["--out", "x.mp4", "--pipeline", "magic"], "invalid choice"),
        (["--out", "x.mp4", "--film", "--pipeline", "raw"], "exclude each other"),
        (["--out", "x.mp4", "--film", "--no-prefilter"], "--prefilter/--no-prefilter and --film exclude each other"),
        (["--out", "x.mp4", "--seconds", "1e308", "--fps", "1000"], "--seconds must be in (0, 8192]"),
        (["--out", "x.mp4", "--seconds", "9000"], "--seconds must be in (0, 8192]"),
        (["--out", "x.mp4", "--instants", "4"], "belongs to --film"),
        (["--out", "x.mp4", "--film", "--instants", "0"], "1..64"),
        (["--out", "x.mp4", "--film", "--supersample", "5"], "1..4"),
        (["--out", "x.mp4", "--film", "--shutter-angle", "0"], "(0, 360]"),
        (["--out", "x.mp4", "--film", "--shutter-angle", "400"], "(0, 360]"),
        (
            ["--out", "x.mp4", "--film", "--supersample", "4", "--width", "4096", "--height", "2048"],
            "--supersample 4 renders",
        ),
        (["--out", "x.mp4", "--near", "5", "--far", "2"], "less than far"),
        (["--width", "64"], "--out"),
        (["--out", "."], "unknown extension"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_no_file(tmp_path, monkeypatch, capsys, args, needle):
    def no_rendering(*_, **__):
        raise AssertionError("rendering started before the options were checked")

    monkeypatch.setattr(sequence, "frames", no_rendering)
    monkeypatch.setattr(sequence, "film_frames", no_rendering)
    monkeypatch.chdir(tmp_path)
    try:
        code = cli.main(["video", *args])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    assert code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], lines
    assert list(tmp_path.iterdir()) == []


def test_an_unwritable_folder_is_refused_before_rendering(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sequence, "frames", lambda *_, **__: pytest.fail("rendering started"))
    (tmp_path / "a-file").write_text("not a folder")
    assert cli.main(["video", "--out", str(tmp_path / "a-file" / "flight.mp4")]) == 2
    assert f"{tmp_path / 'a-file'} is a file, not a folder" in capsys.readouterr().err
    assert cli.main(["video", "--out", "/proc/flight.mp4"]) == 2
    assert "cannot write in /proc" in capsys.readouterr().err
    (tmp_path / "d.mp4").mkdir()
    assert cli.main(["video", "--out", str(tmp_path / "d.mp4")]) == 2
    assert "is a folder; give a file name" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file", "d.mp4"]


def test_help_lists_the_formats_and_options():
    text = video_help()
    for needle in (
        ".mp4",
        ".webm",
        ".gif",
        "--seconds",
        "--frames",
        "--fps",
        "--pipeline",
        "--film",
        "--instants",
        "--supersample",
        "--shutter-angle",
        "--pad",
        "--no-loop",
        "--crf",
    ):
        assert needle in text, needle


def video_help() -> str:
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return sub.choices["video"].format_help()


# --------------------------------------------------------------------------- nothing half-written


def _failing_source(error: BaseException):
    def frames(state, count, fps, *, pipeline, defines=None, renderer=None, start=0, scale=1.0):
        yield from _synthetic(2)
        raise error

    return frames


@pytest.mark.parametrize("error,code", [(KeyboardInterrupt(), 130), (OSError("disk on fire"), 1)])
def test_a_failure_midway_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch, capsys, error, code):
    monkeypatch.setattr(sequence, "frames", _failing_source(error))
    out = tmp_path / "flight.mp4"
    out.write_bytes(b"the previous video")
    assert cli.main(["video", "--width", "32", "--height", "18", "--frames", "5", "--out", str(out)]) == code
    assert out.read_bytes() == b"the previous video"
    assert [p.name for p in tmp_path.iterdir()] == ["flight.mp4"]


def test_ctrl_c_stops_cleanly_and_leaves_nothing(tmp_path, gl_context):
    out = tmp_path / "long.mp4"
    # a few frames into the encoder
    returncode, stderr = interrupt_video(
        ["--width", "32", "--height", "18", "--frames", "100000", "--out", str(out)], tmp_path, settle=0.3
    )
    assert returncode == 130, stderr
    assert stderr.strip().splitlines()[-1] == "bloom-passage video: interrupted"
    assert "Traceback" not in stderr
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- measurement


def measure() -> None:
    """Print the figures the bounds above come from (see the module docstring)."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        pngs = {60.0: _png_sequence(folder / "png60", 60.0), 25.0: _png_sequence(folder / "png25", 25.0)}
        for name, fps in (("m.mp4", 60.0), ("m.webm", 60.0), ("m.gif", 25.0)):
            out = folder / name
            assert (
                cli.main(["video", *SIZE, *RAW, "--frames", str(FRAMES), "--fps", f"{fps:g}", "--out", str(out)]) == 0
            )
            decoded, _ = decode(out)
            mean, low, neighbours = agreement(decoded, pngs[fps])
            print(
                f"{out.suffix:5s}: SSIM mean {mean:.4f}, min {low:.4f}; best neighbour mean {neighbours:.4f}, "
                f"gap {mean - neighbours:.4f}"
            )


if __name__ == "__main__":
    measure()
