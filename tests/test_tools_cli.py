"""tools/ scripts refuse bad arguments with one line and exit 2."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

TOOLS = Path(__file__).resolve().parent.parent / "tools"


def _tool(tool: str, args: list[str], timeout: float, env=None) -> subprocess.CompletedProcess:
    """Run tools/TOOL with ARGS in this interpreter, its output captured."""
    return subprocess.run(
        [sys.executable, str(TOOLS / tool), *args], capture_output=True, text=True, timeout=timeout, env=env
    )


def _assert_refused(tool, args, needle):
    """The tool refuses args before any work: exit 2, one line on stderr naming needle, no stdout."""
    result = _tool(tool, args, timeout=120)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], result.stderr
    assert result.stdout == ""


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--width", "-1"], "argument --width: must be a positive integer, got -1"),
        (["--repeats", "0"], "argument --repeats: must be a positive integer, got 0"),
        (["--height", "1e3"], "argument --height: not an integer"),
        (["--width", "9000"], "image size must be 1..8192"),
        (["--seed", "-2"], "argument --seed"),
        (["--define", "BP_NOPE=1"], "unknown setting 'BP_NOPE'"),
        (["--define", "BP_STEP_FACTOR=1e39"], "BP_STEP_FACTOR must be in 0.05..2"),
        (["--tiles", "--width", "0"], "argument --width"),
        (["--pipelines", "--width", "9000"], "image size must be 1..8192"),
        (["--compare-define", "BP_NOPE"], "argument --compare-define: unknown setting 'BP_NOPE'"),
        (["--compare-define", "BP_ESTIMATED_HEAD_STEPS=2"], "BP_ESTIMATED_HEAD_STEPS is a switch"),
    ],
)
def test_benchmark_refuses_bad_arguments_in_one_line(args, needle):
    _assert_refused("benchmark.py", args, needle)


def test_benchmark_times_the_pipelines_against_raw(gl_context):
    result = _tool("benchmark.py", ["--pipelines", "--width", "16", "--height", "9", "--repeats", "1"], timeout=300)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    rows = [line for line in lines if "ms per frame (median)" in line]
    assert [line.split(":")[0] for line in rows] == [
        "raw, no prefilter (the article's drawing)",
        "raw",
        "temporal (default)",
    ]
    # each ratio is that row's median over raw's (ms printed rounded, so within rounding)
    ms = [float(line.split(": ")[1].split(" ms")[0]) for line in rows]
    ratios = [float(line.rsplit(", ", 1)[1].split("x raw")[0]) for line in rows]
    for row_ms, ratio in zip(ms, ratios):
        assert abs(ratio * ms[1] - row_ms) <= 0.5 + 0.5 * ratio + 0.005 * ms[1], (ms, ratios)


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--baseline", "no-such-commit"], "--baseline no-such-commit: not a commit, branch or tag of"),
        (["--baseline", "HEAD", "--frames", "2"], "argument --frames: pops need at least 3 frames, got 2"),
        (["--baseline", "HEAD", "--width", "9000"], "image size must be 1..8192"),
        (["--baseline", "HEAD", "--define", "BP_NOPE=1"], "unknown setting 'BP_NOPE'"),
        (["--width", "96"], "the following arguments are required: --baseline"),
        (["--baseline", "HEAD", "--view", "6,1"], "argument --view: expected Z,SEED,TIME (e.g. 31,4,2.5), got '6,1'"),
        (["--baseline", "HEAD", "--protocol", "--view", "6,1,0"], "argument --view: not with --protocol"),
        (["--baseline", "HEAD", "--view", "6,1,-1"], "time"),
    ],
)
def test_film_baseline_refuses_bad_arguments_in_one_line(args, needle):
    """tools/film_baseline.py: the picture against an earlier commit's film; bad input is one
    line and exit 2 before any tree is built or frame drawn."""
    _assert_refused("film_baseline.py", args, needle)


@pytest.mark.slow  # 2.8 s alone (--durations, docs/testing.md)
def test_film_baseline_against_this_commit_changes_nothing(gl_context, tmp_path):
    """Against HEAD built beside it, this tree's default is the baseline's own: the same PSNR
    and excess pops, so the change is 0 (the baseline side ran, in its own tree)."""
    env = {**os.environ, "BLOOM_PASSAGE_CACHE": str(tmp_path)}
    args = ["--baseline", "HEAD", "--width", "16", "--height", "9", "--frames", "3", "--z", "6"]
    result = _tool("film_baseline.py", args, timeout=600, env=env)
    assert result.returncode == 0, result.stderr
    row = [line for line in result.stdout.splitlines() if line.startswith("| z 6, seed 1, t 0 |")]
    assert len(row) == 1 and row[0].endswith("| +0.00 dB, +0.00 points, FLIP +0.0000 |"), result.stdout


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--estimate", "0,1"], "argument --estimate: instants must be an integer in 1..64, got 0"),
        (["--estimate", "1,9"], "argument --estimate: supersample must be an integer in 1..4, got 9"),
        (["--estimate", "4"], "argument --estimate: expected INSTANTS,SUPERSAMPLE"),
        (["--frames", "2"], "argument --frames: pops need at least 3 frames, got 2"),
        (["--protocol", "--view", "6,1,0"], "argument --view: not with --protocol"),
        (["--no-estimates"], "argument --no-estimates: only with --flow or --pipelines, and without --estimate"),
        (["--pipelines", "--no-estimates", "--estimate", "1,1"], "argument --no-estimates: only with --flow or"),
    ],
)
def test_film_floor_refuses_bad_arguments_in_one_line(args, needle):
    """tools/film_floor.py: films of fewer samples against the film; bad input is one line
    and exit 2 before any frame is drawn."""
    _assert_refused("film_floor.py", args, needle)


def test_film_floor_ranks_the_estimates_by_their_rays(gl_context, tmp_path):
    """The film's own settings as an estimate, rendered again, are the film (no error, no
    excess pops); one ray a pixel (the raw march) is far from it. 1.5 s at 16x9, 3 frames."""
    env = {**os.environ, "BLOOM_PASSAGE_CACHE": str(tmp_path)}
    args = ["--width", "16", "--height", "9", "--frames", "3", "--estimate", "8,2", "--estimate", "1,1"]
    result = _tool("film_floor.py", args, timeout=600, env=env)
    assert result.returncode == 0, result.stderr
    rows = [line.split(" | ") for line in result.stdout.splitlines() if line.startswith("| z 6, seed 1, t 0 |")]
    assert [row[1] for row in rows] == ["8 x 2x2", "1 x 1x1"], result.stdout
    assert rows[0][3].startswith("inf / inf dB, 0.00%,"), result.stdout
    psnr = float(rows[1][3].split(" ")[0])
    assert psnr < 30.0, result.stdout  # measured 17.71 dB


def test_film_floor_box_filters_a_blocks_cells():
    """tools/film_floor.py --pipelines: a stack drawn at twice the size comes down to each 2x2
    block's mean (rounded once), or to the mean of the cells named; a size that is not whole
    blocks is refused."""
    sys.path.insert(0, str(TOOLS))
    from film_floor import DIAGONAL, box_down

    block = np.array([[10, 20], [31, 40]], dtype=np.uint8)  # (row, column)
    stack = np.broadcast_to(np.tile(block, (2, 3))[None, :, :, None], (2, 4, 6, 3))
    whole = box_down(stack, 2)
    assert whole.shape == (2, 2, 3, 3) and whole.dtype == np.uint8
    assert np.all(whole == 25)  # (10 + 20 + 31 + 40) / 4 = 25.25
    assert np.all(box_down(stack, 2, DIAGONAL) == 25)  # (10 + 40) / 2
    assert np.all(box_down(stack, 2, [(1, 0)]) == 31)
    with pytest.raises(ValueError, match="not a whole number of 2x2 blocks"):
        box_down(stack[:, :3], 2)


@pytest.mark.slow  # 3.9 s alone (--durations, docs/testing.md)
def test_film_floor_pipelines_at_twice_the_size_come_nearer_the_film(gl_context, tmp_path):
    """tools/film_floor.py --pipelines: the default pipeline at twice the size, box-filtered
    (4 rays a pixel a frame), is nearer the film than its diagonal pair (2 rays), and both
    than the raw march (1 ray). At 32x18, 3 frames after the warm-up."""
    env = {**os.environ, "BLOOM_PASSAGE_CACHE": str(tmp_path)}
    args = ["--width", "32", "--height", "18", "--frames", "3", "--estimate", "1,1", "--pipelines"]
    result = _tool("film_floor.py", args, timeout=900, env=env)
    assert result.returncode == 0, result.stderr
    rows = [line.split(" | ") for line in result.stdout.splitlines() if line.startswith("| z 6, seed 1, t 0 |")]
    psnr = {row[1]: float(row[3].split(" ")[0]) for row in rows}
    assert list(psnr) == [
        "1 x 1x1",
        "the default pipeline at 64x36, each 2x2 block's mean",
        "the default pipeline at 64x36, each block's diagonal pair",
        "the motion blur alone (no history) at 64x36, each block's mean",
    ], result.stdout
    raw, four, pair, _ = psnr.values()
    assert four > pair > raw, result.stdout


def _moving_edge(speed: float, frames: int = 12, width: int = 64):
    """A vertical edge moving `speed` pixels a frame: point-sampled (a step) and as a film
    (each pixel's area covered), both (frames, 4, width) luminance."""
    x = np.arange(width)[None, None, :] + 0.5
    position = 10.3 + speed * np.arange(frames)[:, None, None]
    rows = np.ones((1, 4, 1))
    return 255.0 * (x > position) * rows, 255.0 * np.clip(x - position + 0.5, 0.0, 1.0) * rows


@pytest.mark.parametrize("speed,expected", [(0.1, "0-0.25 px/frame"), (0.6, "0.5-1 px/frame")])
def test_film_floor_finds_an_edges_excess_at_its_speed(speed, expected):
    """tools/film_floor.py --flow: a point-sampled edge pops where the film's ramps; the bin
    of the film's optical flow that holds most of that excess is the edge's speed's."""
    sys.path.insert(0, str(TOOLS))
    from film_floor import excess_by_flow

    rows = excess_by_flow(*_moving_edge(speed))
    assert sum(share for _, _, share in rows) == pytest.approx(100.0)
    assert max(rows, key=lambda row: row[2])[0] == expected, rows


def test_film_floor_sizes_the_error_at_an_excess_pop():
    """tools/film_floor.py --flow: the error's size where the sequence pops beyond the film is
    that error's (here a pixel 40 of 255 off a still film in one frame: the three triples
    around it pop); none without an excess pop."""
    sys.path.insert(0, str(TOOLS))
    from film_floor import excess_error_size

    film = np.full((6, 2, 2), 100.0)
    sequence = film.copy()
    sequence[3, 0, 0] += 40.0
    assert excess_error_size(sequence, film) == pytest.approx(40.0)
    assert excess_error_size(film, film) == 0.0
