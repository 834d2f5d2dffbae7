"""bloom-passage temporal at small sizes: the orderings the temporal pipeline's targets rest on
(docs/motion.md#the-measurements: excess pops a third of raw's, PSNR to the film above raw's),
on two views (z 6, seed 1 and z 31, seed 4; docs/motion.md measures a third at 320x180), and
the command end to end.

The figures of the targets (320x180, 24 frames) belong to docs/motion.md#the-measurements; here
96x54, 8 frames, a film of 4 instants x 2x2 samples (each instant on its own offsets). Re-measure with
`bloom-passage temporal --width 96 --height 54 --frames 8 --instants 4 --supersample 2 --z 6`
(and `--z 31 --seed 4`), on main 7608744 (with the coarse interior and the 0.6 flight cone):
default against raw, PSNR to the film +6.36 dB (z 6) and +6.78 dB (z 31), excess pops
0.208x and 0.125x raw's (4.63% against 22.24%, 2.12% against 17.02%); the film's middle frame
against twice its instants and samples 38.12 and 38.07 dB, the default 29.37 and 30.68 dB to
the film (before those two: +6.56 and +6.99 dB, 0.213x and 0.132x, 37.71 and 37.35 dB, 29.53
and 30.95 dB). With the raw march's pixel-wide step cone the default measured +4.10 and
+4.31 dB (0.215x and 0.150x; +4.04 and +4.26 before), so PSNR_GAIN_DB fails on it; the grid
film of earlier commits (every instant on the cells' centres) was 33.6 and 33.8 dB from its
doubled self, under the default's PSNR + FILM_MARGIN_DB, so that fails on it. (At this size a
frame moves a fraction of a pixel, so the broken TAA variants and the camera-only motion
differ little here; tests/test_temporal_passes.py checks each part against its broken variant
on a scene made to show it.)"""

import json
import os
from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

from bloom_passage import sequence, settings
from bloom_passage.cli import main
from bloom_passage.commands import temporal as temporal_command
from bloom_passage.diagnostics import temporal
from bloom_passage.diagnostics.metrics import compare_with_film, flicker_metrics
from bloom_passage.probe import Probe
from bloom_passage.renderer import Renderer
from bloom_passage.state import DEFAULT_SPEED, FrameState

SIZE = dict(width=96, height=54)
FRAMES = 8
FILM = dict(instants=4, supersample=2)
VIEWS = {"z6": (6.0, 1), "z31": (31.0, 4)}
PSNR_GAIN_DB = 5.0  # measured +6.36..6.78 (pixel-wide steps +4.10..4.31)
EXCESS_RATIO = 0.30  # measured 0.125..0.208 (the target: 1/3)
# measured 7.4..8.8 above the default's PSNR to it (6.4..8.2 before the coarse interior; the
# grid film 4.8..5.7 then)
FILM_MARGIN_DB = 5.5
FILM_OFFSET_POP_RATIO = 0.6  # measured 0.46 (2.34% against 5.06%; PSNR 33.63 against 30.84 dB)


@pytest.fixture(scope="module", params=sorted(VIEWS))
def result(request, gl_context, tmp_path_factory):
    z, seed = VIEWS[request.param]
    mp = pytest.MonkeyPatch()
    mp.setenv("BLOOM_PASSAGE_CACHE", str(tmp_path_factory.mktemp("cache")))
    try:
        methods = [m for m in temporal.METHODS if m.label in ("film", "raw", "default")]
        yield temporal.run_methods(
            FrameState(**SIZE, z=z, seed=seed, speed=DEFAULT_SPEED),
            FRAMES,
            60.0,
            methods,
            **FILM,
            cost=False,
            convergence=True,
        )
    finally:
        mp.undo()


@pytest.mark.slow  # 102.7 s for 2 cases, the module's `result` films (--durations, 2 cores, load 2-5; docs/testing.md)
def test_default_pipeline_is_nearer_the_film_than_raw(result):
    raw, default = result.row("raw"), result.row("default")
    assert default.psnr_mean > raw.psnr_mean + PSNR_GAIN_DB, (default.psnr_mean, raw.psnr_mean)
    assert default.ssim_mean > raw.ssim_mean


@pytest.mark.slow  # the `result` films above (docs/testing.md)
def test_default_pipeline_has_fewer_excess_pops_than_raw(result):
    raw, default = result.row("raw"), result.row("default")
    assert default.excess_pct < EXCESS_RATIO * raw.excess_pct, (default.excess_pct, raw.excess_pct)


@pytest.mark.slow  # the `result` films above (docs/testing.md)
def test_film_is_nearer_its_own_limit_than_any_pipeline_is_to_it(result):
    """The reference is not the bottleneck: doubling its instants and samples changes it
    less than the best pipeline differs from it."""
    assert result.convergence.psnr > result.row("default").psnr_mean + FILM_MARGIN_DB


@pytest.mark.parametrize("instants", [1, 2, 8, 16])
def test_film_offsets_stratify_time_and_place(gl_context, instants):
    """Each instant samples its own place in the cells: offsets inside the cell, centred on
    average, and for N a power of two one instant in each of N columns of x (time and x a
    (0, 2)-net) and N different y."""
    offsets = sequence.film_offsets(instants)
    assert offsets.shape == (instants, 2)
    assert np.all(np.abs(offsets) < 0.5)
    assert np.allclose(offsets.mean(axis=0), 0.0)
    columns = np.floor((offsets[:, 0] - offsets[:, 0].min()) * instants + 1e-9).astype(int)
    assert sorted(columns) == list(range(instants))
    assert len(set(np.round(offsets[:, 1], 9))) == instants


def test_film_offsets_are_the_glsl_halton_points_centred(gl_context):
    """The film's offsets are the GLSL's one Halton (2, 3) sequence (temporal.glsl halton23,
    the TAA jitter's), float32 as the shader computes it, centred: Python holds no second
    radical inverse (its float64 one gave other offsets in the last bits: Phi_3 is no float32)."""
    points = Probe().halton(np.arange(8))
    assert points.dtype == np.float32
    assert np.array_equal(points[:, 0], [0, 1 / 2, 1 / 4, 3 / 4, 1 / 8, 5 / 8, 3 / 8, 7 / 8])
    assert np.allclose(points[:, 1], [0, 1 / 3, 2 / 3, 1 / 9, 4 / 9, 7 / 9, 2 / 9, 5 / 9], rtol=0, atol=1e-7)
    exact = points.astype(np.float64)
    assert np.array_equal(sequence.film_offsets(8), exact - exact.mean(axis=0))
    assert sequence.film_offsets(0).shape == (0, 2)  # the still reference's key names none


def test_the_film_cache_key_names_the_offsets(gl_context, monkeypatch):
    """A film cached under other offsets is not read back: one point of the GLSL's sequence
    one float32 step off (what a change of its arithmetic does) gives another key."""
    from bloom_passage.diagnostics.temporal import methods

    args = (FrameState(width=32, height=18, z=6.0), 4, 30.0, 8, 2, 360.0, {"BP_PREFILTER": 0})
    key = methods._film_key(*args)
    assert methods._film_key(*args) == key
    offsets = sequence.film_offsets(8)
    for j, axis in ((3, 1), (5, 1), (1, 0)):
        nudged = offsets.copy()
        nudged[j, axis] = np.nextafter(np.float32(offsets[j, axis]), np.float32(1.0))
        monkeypatch.setattr(sequence, "film_offsets", lambda instants, nudged=nudged: nudged)
        assert methods._film_key(*args) != key, (j, axis)


def test_a_subpixel_offset_moves_the_rays(gl_context):
    """render(subpixel=(1, 0)) samples where the next pixel to the right would: its columns
    are nearer the centred image's next columns than its own (x right)."""
    renderer = Renderer()
    state = FrameState(width=64, height=36, z=6.0)
    centred = renderer.render(state).astype(np.float64)
    moved = renderer.render(state, subpixel=(1.0, 0.0)).astype(np.float64)
    to_next = np.abs(moved[:, :-1] - centred[:, 1:]).mean()
    to_own = np.abs(moved[:, :-1] - centred[:, :-1]).mean()
    assert to_next < 0.5 * to_own, (to_next, to_own)
    assert np.array_equal(renderer.render(state, subpixel=(0.0, 0.0)), centred.astype(np.uint8))


@pytest.mark.slow  # 43.7 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_film_offsets_bring_the_film_nearer_a_finer_film_than_a_grid(gl_context):
    """The same instants and samples, each instant on its own offsets, against a film of twice
    the instants and samples: fewer excess pops than the grid every instant repeats (which
    sees a slow edge cross the pixel in S^2 jumps). Measured at 64x36, 5 frames, 4 instants x
    2x2 against 8 x 4x4 (z 31, seed 4): see FILM_OFFSET_POP_RATIO."""
    state = FrameState(width=64, height=36, z=31.0, seed=4, time=2.5, speed=DEFAULT_SPEED)
    renderer = Renderer(defines={"BP_PREFILTER": 0})

    def film(instants, supersample, offsets):
        return temporal.luminance_stack(
            np.stack(
                [
                    sequence.film_frame(
                        renderer, state, k, 60.0, instants=instants, supersample=supersample, offsets=offsets
                    )
                    for k in range(5)
                ]
            )
        )

    finer = film(8, 4, True)
    grid, offset = (compare_with_film(film(4, 2, offsets), finer) for offsets in (False, True))
    assert offset.excess_pct < FILM_OFFSET_POP_RATIO * grid.excess_pct, (offset.excess_pct, grid.excess_pct)
    assert offset.psnr_mean > grid.psnr_mean


def test_the_film_is_its_own_zero():
    film = np.random.default_rng(3).integers(0, 256, (4, 18, 32)).astype(np.float64)
    same = compare_with_film(film, film)
    assert same.excess_pct == 0.0 and same.ssim_mean == pytest.approx(1.0)
    shifted = compare_with_film(np.roll(film, 1, axis=2), film)
    assert shifted.excess_pct > 10.0 and shifted.psnr_mean < 15.0


@pytest.mark.slow  # 34.7 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_still_accumulation_converges_past_one_frame(gl_context, tmp_path, monkeypatch):
    """Held camera and clock at 48x27: the history after 32 frames is nearer the converged
    reference than one frame is, and nearer than after 1 frame (measured at 320x180:
    docs/motion.md#the-film)."""
    monkeypatch.setenv("BLOOM_PASSAGE_CACHE", str(tmp_path))
    still = temporal.run_still(FrameState(width=48, height=27, z=6.0), 32, flicker_frames=4)
    assert len(still.psnr) == 32
    assert still.psnr[-1] > still.psnr[0] + STILL_GAIN_DB, still.psnr
    assert still.psnr[-1] > still.single_frame_psnr + STILL_GAIN_DB
    assert still.march_ceiling_psnr > still.single_frame_psnr


STILL_GAIN_DB = 3.0


@pytest.mark.parametrize(
    "held_step", [settings.value("BP_TAA_HELD_STEP"), 1.0], ids=["refined-while-held", "flight-march-variant"]
)
@pytest.mark.slow  # 67.8 s for 2 cases (--durations, 2 cores, load 2-5; docs/testing.md)
def test_still_accumulation_passes_the_flight_marchs_ceiling(gl_context, tmp_path, monkeypatch, held_step):
    """Held, the march takes half steps (BP_TAA_HELD_STEP), so 32 frames pass what any
    accumulation of the flight's march could reach (its mean over the same jitter): measured
    at 48x27, z 6: 28.75 dB against 24.12 (+4.6; main 7608744, 28.73 against 23.61, +5.1,
    before the coarse interior); with the flight's march while held (1.0) 24.03, below
    it (23.53 before)."""
    monkeypatch.setenv("BLOOM_PASSAGE_CACHE", str(tmp_path))
    still = temporal.run_still(
        FrameState(width=48, height=27, z=6.0), 32, {"BP_TAA_HELD_STEP": held_step}, flicker_frames=3
    )
    passed = still.psnr[-1] > still.march_ceiling_psnr + HELD_MARGIN_DB
    assert passed == (held_step < 1.0), (still.psnr[-1], still.march_ceiling_psnr)


HELD_MARGIN_DB = 2.0


@pytest.mark.parametrize("view", [FrameState(z=6.0, seed=1), FrameState(z=31.0, seed=4, time=2.5)], ids=["z6", "z31"])
@pytest.mark.slow  # 28.2 s for 2 cases (--durations, 2 cores, load 2-5; docs/testing.md)
def test_a_held_camera_in_the_wind_pops_less_than_with_a_flights_history(gl_context, view):
    """Camera held, clock running (the wind blows): where nothing moves on screen the new frame
    weighs BP_TAA_ALPHA_SLOW, not the flight's BP_TAA_ALPHA. At 96x54, 24 frames: popPct 0.044%
    against 0.222% with BP_TAA_ALPHA at z 6, 0.0026% against 0.034% at z 31 (0.20x, 0.08x;
    main 7608744; 0.037% against 0.199% and 0.0009% against 0.013%, 0.19x and 0.07x, before
    the coarse interior; with the resolve's earlier weight where pixels stand and its
    tighter clip, 0.34x and 0.66x)."""
    state = replace(view, width=96, height=54, speed=0.0)
    pops = {}
    for label, defines in (("default", {}), ("flight weight", {"BP_TAA_ALPHA_SLOW": settings.value("BP_TAA_ALPHA")})):
        stack, _ = temporal.method_stack(temporal.Method(label, "temporal", defines), state, 24, 60.0)
        pops[label] = flicker_metrics(temporal.luminance_stack(stack)).pop_pct
    assert pops["default"] < WIND_POP_RATIO * pops["flight weight"], pops


WIND_POP_RATIO = 0.5  # measured 0.08..0.20 (0.07..0.19 before the coarse interior)


def test_temporal_command(tmp_path, gl_context, capsys, monkeypatch):
    monkeypatch.setenv("BLOOM_PASSAGE_CACHE", str(tmp_path / "cache"))
    out, chart, strip = tmp_path / "t.json", tmp_path / "c.png", tmp_path / "s.png"
    assert (
        main(
            [
                "temporal",
                "--width",
                "32",
                "--height",
                "18",
                "--frames",
                "3",
                "--warmup",
                "2",
                "--instants",
                "2",
                "--supersample",
                "1",
                "--json",
                str(out),
                "--chart",
                str(chart),
                "--strip",
                str(strip),
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert printed.startswith("temporal: 3 frames 32x18")
    assert "film convergence: frame 1 against 4 instants x 2^2 samples" in printed
    envelope = json.loads(out.read_text())
    assert (envelope["command"], envelope["inputs"]["frames"], envelope["inputs"]["warmup"]) == ("temporal", 3, 2)
    data = envelope["results"]
    labels = [row["label"] for row in data["rows"]]
    assert labels == [m.label for m in temporal.METHODS]
    for row in data["rows"]:
        assert {
            "pop_pct",
            "excess_pct",
            "psnr_mean",
            "psnr_worst",
            "ssim_mean",
            "ssim_worst",
            "evaluations",
            "ms",
        } <= set(row)
        if row["label"] != "film":
            assert row["evaluations"] > 0 and row["ms"] > 0 and row["excess_pct"] is not None
    assert data["convergence"]["psnr"] > 0 and data["film"]["defines"]["BP_PREFILTER"] == 0
    for picture in (chart, strip):
        image = np.asarray(Image.open(picture).convert("L"), np.float64)
        assert image.std() > 5, picture


def test_temporal_command_refuses_too_few_frames(capsys):
    assert main(["temporal", "--frames", "2"]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--frames must be at least 3" in err[0], err


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--chart", "c.txt"], "argument --chart: the image is written as PNG only"),
        (["--strip", "h.jpg"], "argument --strip: the image is written as PNG only"),
        (["--json", ""], "argument --json: an empty path"),
        (["--json", "."], "argument --json: . is a folder"),
        (["--json", "a-file/t.json"], "argument --json: a-file is a file, not a folder"),
        (["--json", "locked/t.json"], "argument --json: cannot write in locked"),
        (["--instants", "65"], "argument --instants: must be in 1..64"),
        (["--supersample", "5"], "argument --supersample: must be in 1..4"),
        (["--frames", "2"], "--frames must be at least 3"),
        (["--warmup", "100000000"], "--speed 0.82: the warm-up flight before it (100000000 frames"),
    ],
)
def test_temporal_checks_every_output_and_option_before_the_work(tmp_path, monkeypatch, capsys, args, needle):
    """The outputs are checked before the film (13 minutes at the default size)."""
    (tmp_path / "a-file").write_text("not a folder")
    (tmp_path / "locked").mkdir(mode=0o555)
    if "locked" in " ".join(args) and os.access(tmp_path / "locked", os.W_OK):
        pytest.skip("this user can write in a read-only folder (root)")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(
        temporal_command, "run_methods", lambda *_, **__: pytest.fail("the work started")
    )  # where run looks it up
    try:
        code = main(["temporal", *args])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    assert code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], lines
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file", "locked"]
