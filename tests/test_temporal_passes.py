"""The temporal passes on synthetic targets: each part of the accumulation (reprojection,
clipping, rejection, the NaN guard) and the motion blur do what they are for, and each
check fails on the variant that breaks that part (BP_TAA_NO_REPROJECTION, _NO_CLIP,
_NO_REJECT, _NO_NAN_GUARD). The passes run as the pipeline runs them; only their input
targets are written by hand."""

from dataclasses import replace

import numpy as np
import pytest

from bloom_passage.manifest import pipeline_spec
from bloom_passage.pipeline import Pipeline
from bloom_passage.renderer import Renderer
from bloom_passage.state import FrameState

W, H = 24, 12
STATE = FrameState(width=W, height=H, z=6.0)
_PASSES = [step["name"] for step in pipeline_spec("temporal")["passes"]]  # the manifest's order
RESOLVE = _PASSES.index("resolve")
BLUR = _PASSES.index("blur")


def _pipeline(defines=None, held=True) -> Pipeline:
    """A pipeline with a history; held: the previous frame had this camera and clock (the
    paused page), else only its clock differs (the camera held, the wind blowing)."""
    pipeline = Pipeline("temporal", defines)
    pipeline._allocate(W, H)
    pipeline.previous = STATE if held else replace(STATE, time=STATE.time - 1.0 / 60.0)
    return pipeline


def _resolve(pipeline, current, motion, history, previous_motion) -> np.ndarray:
    """One resolve pass on these targets (rows top to bottom): the new history (H, W, 4)."""
    pipeline.write("frame", current)
    pipeline.write("motion", motion)
    pipeline.write("history:previous", history)
    pipeline.write("motion:previous", previous_motion)
    pipeline.run_pass(RESOLVE, pipeline.frame_uniforms(STATE))
    return pipeline.read("history")


def _still(depth=2.0) -> np.ndarray:
    """A motion target of content that has not moved, at `depth` seen from both cameras."""
    motion = np.zeros((H, W, 4), np.float32)
    motion[..., 2] = motion[..., 3] = depth
    return motion


def _grey(level: float, count: float = 1.0) -> np.ndarray:
    image = np.full((H, W, 4), level, np.float32)
    image[..., 3] = count
    return image


@pytest.mark.parametrize("broken", [False, True], ids=["reprojected", "no-reprojection-variant"])
def test_history_is_read_where_the_point_was(gl_context, broken):
    # Last frame a bright column stood at x = 8; everything moved 3 px right since.
    history = _grey(0.2, count=9.0)
    history[:, 8, :3] = 0.9
    motion = _still()
    motion[..., 0] = 3.0
    defines = {"BP_TAA_NO_CLIP": 1, **({"BP_TAA_NO_REPROJECTION": 1} if broken else {})}
    out = _resolve(_pipeline(defines), _grey(0.2), motion, history, _still())
    column_11, column_8 = out[H // 2, 11, 0], out[H // 2, 8, 0]
    if broken:
        assert column_8 > 0.8 and column_11 < 0.3  # the column stays behind: a smear
    else:
        assert column_11 > 0.8 and column_8 < 0.3  # measured 0.83 and 0.20 (alpha 1/10)


@pytest.mark.parametrize("broken", [False, True], ids=["clipped", "no-clip-variant"])
def test_stale_history_is_clipped_to_the_new_neighbourhood(gl_context, broken):
    # The history remembers white where the new frame is dark everywhere: a ghost unless clipped.
    out = _resolve(
        _pipeline({"BP_TAA_NO_CLIP": 1} if broken else {}, held=False),
        _grey(0.1),
        _still(),
        _grey(1.0, count=9.0),
        _still(),
    )
    level = float(out[..., 0].mean())
    if broken:
        assert level > 0.7  # 0.775: three parts old white to one new
    else:
        assert level < 0.15


def test_held_still_the_history_is_the_running_mean_unclipped(gl_context):
    """Camera and clock held: nothing moves, so a frame unlike the history (another jitter
    position) is weighed 1/(n+1) into it, never clipped (a clip would bias the mean)."""
    out = _resolve(_pipeline(), _grey(0.1), _still(), _grey(1.0, count=9.0), _still())
    assert np.allclose(out[..., 0], 0.9 * 1.0 + 0.1 * 0.1, atol=2e-3)
    assert np.all(out[..., 3] == 10.0)


@pytest.mark.parametrize(
    "pixels, weight", [(0.0, "BP_TAA_ALPHA_SLOW"), (0.5, None), (1.0, "BP_TAA_ALPHA"), (3.0, "BP_TAA_ALPHA")]
)
def test_the_new_frame_weighs_more_where_the_pixel_moves_faster(gl_context, pixels, weight):
    """In flight (or with the wind alone) the new frame's least weight rises from
    BP_TAA_ALPHA_SLOW where a pixel stands to BP_TAA_ALPHA from BP_TAA_ALPHA_MOTION px/frame."""
    from bloom_passage import settings

    slow, fast = settings.value("BP_TAA_ALPHA_SLOW"), settings.value("BP_TAA_ALPHA")
    motion = _still()
    motion[..., 0] = pixels
    out = _resolve(_pipeline({"BP_TAA_NO_CLIP": 1}, held=False), _grey(0.0), motion, _grey(1.0, count=40.0), _still())
    alpha = 1.0 - float(out[H // 2, W // 2, 0])
    expected = settings.value(weight) if weight else slow + 0.5 * (fast - slow)  # smoothstep's middle
    assert alpha == pytest.approx(expected, abs=2e-3)
    assert slow < fast


@pytest.mark.parametrize("broken", [False, True], ids=["rejected", "no-reject-variant"])
def test_disoccluded_history_is_dropped(gl_context, broken):
    # The previous frame saw a near petal (1 m) where this one sees rock 5 m away.
    defines = {"BP_TAA_NO_CLIP": 1, **({"BP_TAA_NO_REJECT": 1} if broken else {})}
    out = _resolve(_pipeline(defines), _grey(0.1), _still(5.0), _grey(1.0, count=9.0), _still(1.0))
    if broken:
        assert out[..., 0].mean() > 0.8 and out[..., 3].min() == 10.0
    else:
        assert np.allclose(out[..., 0], 0.1, atol=2e-3) and np.all(out[..., 3] == 1.0)


def test_a_nearer_point_keeps_its_history(gl_context):
    """Only a point the previous frame could not see (farther than all it saw) is
    disoccluded; a sub-pixel stem the last jitter missed is not."""
    out = _resolve(_pipeline({"BP_TAA_NO_CLIP": 1}), _grey(0.1), _still(1.0), _grey(1.0, count=9.0), _still(5.0))
    assert np.all(out[..., 3] == 10.0)


@pytest.mark.parametrize("broken", [False, True], ids=["guarded", "no-guard-variant"])
def test_a_nan_never_enters_the_history(gl_context, broken):
    pipeline = _pipeline({"BP_TAA_NO_NAN_GUARD": 1} if broken else {})
    poisoned = _grey(0.4)
    poisoned[3:6, 4:9, :3] = np.nan
    history = _resolve(pipeline, poisoned, _still(), _grey(0.4, count=5.0), _still())
    entered = int(np.isnan(history).any(axis=2).sum())
    if broken:
        # it enters (and mix() keeps a NaN; here only the Catmull-Rom clamp's max() happens
        # to scrub it on llvmpipe, which GLSL does not promise)
        assert entered == 15
        return
    assert entered == 0
    for _ in range(10):  # ten clean frames after the bad one
        history = _resolve(pipeline, _grey(0.4), _still(), history, _still())
    assert np.allclose(history[..., :3], 0.4, atol=0.02)


@pytest.mark.parametrize("blur", [True, False], ids=["blurred", "blur-off"])
def test_motion_blur_smears_a_moving_square_over_the_still_background(gl_context, blur):
    pipeline = _pipeline({"BP_MOTION_BLUR": int(blur)})
    colour = _grey(0.1)
    colour[:, 10:14, :3] = 0.9  # a near square, 4 px wide...
    motion = _still(5.0)
    motion[:, 10:14, 0] = 8.0  # ...moving 8 px a frame, in front
    motion[:, 10:14, 2:4] = 1.0
    pipeline.write("history", colour)
    pipeline.write("motion", motion)
    pipeline.run_pass(BLUR, pipeline.frame_uniforms(STATE))
    row = pipeline.read("display")[H // 2, :, 0].astype(float)
    lit = row > 0.2 * 255
    if blur:
        # over the open shutter the square sweeps +-4 px: it smears onto the rock both sides
        assert lit[7] and lit[16] and not lit[3] and not lit[20]
        assert row[12] < 0.85 * 255  # and its own pixels take some rock (204 of 229)
    else:
        assert lit.tolist() == [10 <= x < 14 for x in range(W)]


def test_raw_pipeline_is_the_renderer(gl_context):
    state = FrameState(width=48, height=27, z=9.0, seed=3, time=1.5)
    assert np.array_equal(Pipeline("raw").render(state), Renderer().render(state))


def _screen(points, state, probe):
    """Pixel positions (x right, y up) and depths of world points under the state's camera."""
    camera = probe.camera(state.z, state.gaze)
    focal = probe.constants()["camera_focal"]
    rel = points - camera["origin"][0]
    local = np.stack([rel @ camera["right"][0], rel @ camera["up"][0], rel @ camera["forward"][0]], -1)
    return 0.5 * (local[:, :2] * focal / local[:, 2:3] * state.height + [state.width, state.height]), local[:, 2]


@pytest.mark.parametrize("broken", [False, True], ids=["flowers-move", "camera-only-variant"])
def test_motion_vectors_follow_the_wind(gl_context, broken):
    """Camera held, clock on by 1 s: only the wind moves the heads. The motion target at each
    head's centre is that centre's own screen motion (probe: the cells' centres at both
    times), to 12-24% measured (the surface seen lies in front of the centre); the variant
    whose motion follows the camera alone says nothing moved."""
    from bloom_passage.probe import Probe

    then = FrameState(width=192, height=108, z=6.0, time=1.0)
    now = replace(then, time=2.0)
    rings, sectors = np.repeat(np.arange(2, 7), 6), np.tile(np.arange(6), 5)
    centre_then, depth = _screen(Probe(then).cells(rings, sectors)["center"], then, Probe(then))
    centre_now, _ = _screen(Probe(now).cells(rings, sectors)["center"], now, Probe(now))
    pipeline = Pipeline("temporal", {"BP_TAA_FLOWER_MOTION": 0} if broken else {})
    pipeline._allocate(now.width, now.height)
    pipeline.previous = then
    pipeline.run_pass(0, pipeline.frame_uniforms(now))
    motion = pipeline.read("motion")
    checked = 0
    for (x, y), expected, d in zip(centre_now, centre_now - centre_then, depth):
        if d <= 0 or not (2 < x < now.width - 2 and 2 < y < now.height - 2) or np.hypot(*expected) < 0.1:
            continue
        seen = motion[now.height - 1 - int(y), int(x), :2]
        error = float(np.hypot(*(seen - expected)))
        assert (error > 0.5 * np.hypot(*expected)) if broken else (error < 0.3 * np.hypot(*expected) + 0.02)
        checked += 1
    assert checked >= 10  # 15 heads in view move 0.1-1.2 px


@pytest.mark.slow  # 3.5 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_the_flight_march_steps_by_a_narrower_cone_nearer_the_converged_march(gl_context):
    """BP_TAA_STEP_CONE: in flight the temporal pipeline's march (the debug march with that
    BP_STEP_CONE marches alike) is nearer the sweep's converged 5 mm march than the raw
    march's pixel-wide cone. At 64x36 measured +4.1 dB (z 6) and +3.2 dB (z 31) at 0.6, for
    7-10% more field evaluations (main 7608744; at 0.5 +6.4 and +5.3 dB, and +5.8 and +4.8
    before the coarse interior, BP_COARSE_INTERIOR)."""
    from bloom_passage import settings
    from bloom_passage.diagnostics.metrics import luminance
    from bloom_passage.diagnostics.sweep import fixed_march

    cone = settings.value("BP_TAA_STEP_CONE")
    assert cone < settings.value("BP_STEP_CONE") == 1.0
    for z, seed in ((6.0, 1), (31.0, 4)):
        state = FrameState(width=64, height=36, z=z, seed=seed)
        reference = luminance(Renderer(defines={**fixed_march(0.005), "BP_PREFILTER": 0}).render(state)).astype(float)

        def psnr(step_cone, state=state, reference=reference):
            image = luminance(Renderer(defines={"BP_PREFILTER": 0, "BP_STEP_CONE": step_cone}).render(state))
            return 10 * np.log10(255.0**2 / np.mean((image.astype(float) - reference) ** 2))

        assert psnr(cone) > psnr(1.0) + 3.0


def test_in_flight_the_temporal_march_is_the_march_with_its_cone(gl_context):
    """What evaluations_per_pixel counts for the temporal pipeline (the raw march with
    BP_STEP_CONE = BP_TAA_STEP_CONE) is what the pipeline's march draws in flight: equal but
    for the raw frame's dither; the raw march's own cone draws another picture."""
    from bloom_passage import settings

    state = FrameState(width=64, height=36, z=6.0)
    pipeline = Pipeline("temporal")
    pipeline._allocate(state.width, state.height)
    pipeline.previous = state.advanced(-1, 60.0)  # a frame of flight ago
    pipeline.run_pass(0, pipeline.frame_uniforms(state))
    march = 255.0 * pipeline.read("frame")[..., :3]
    cone = Renderer(defines={"BP_STEP_CONE": settings.value("BP_TAA_STEP_CONE")}).render(state).astype(float)
    pixel_wide = Renderer().render(state).astype(float)
    assert np.abs(march - cone).max() <= 1.5  # the dither's +-0.5, rounding, half floats
    assert np.abs(march - pixel_wide).max() > 10.0
