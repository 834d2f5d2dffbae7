"""The page in a real browser: Debian chromium driven by Python Playwright, WebGL2 through
ANGLE on SwiftShader (a CPU Vulkan), the server in-process on a free port.

SwiftShader draws about 0.3 frames per second at 192x108 on two cores, so most tests fix a
small framebuffer with the URL (`w=64&h=36`, upscaled to the window) and count frames
instead of waiting on wall time.
"""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
from chromium import CHROMIUM, FRAME_TIMEOUT_MS, SMALL, PageUnderTest
from chromium import close_server as _close
from chromium import serve as _serve
from PIL import Image

from bloom_passage.diagnostics.metrics import LUMA_WEIGHTS, luminance
from bloom_passage.query import FIELDS, parse_query
from bloom_passage.resources import shader_dir, web_dir

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(
        not Path(CHROMIUM).exists(), reason=f"{CHROMIUM} not installed (Debian: apt-get install chromium; .ci/run does)"
    ),
]


def assert_cavern_drawn(image: np.ndarray, where: Path | None = None) -> None:
    """Not blank, not black. Measured on the views below: mean luma 80-108, std 29-47,
    3800-6400 distinct colours (over two revisions of the shaders); a black, cleared or
    single-colour canvas fails all three."""
    luma = luminance(image)
    colours = len(np.unique(image.reshape(-1, 3), axis=0))
    print(
        f"image {image.shape[1]}x{image.shape[0]}: mean luma {luma.mean():.1f}, std {luma.std():.1f}, {colours} colours"
    )
    if where is not None:
        Image.fromarray(image).save(where)
    assert 25 < luma.mean() < 230, f"mean luma {luma.mean():.1f}"
    assert luma.std() > 12, f"luma std {luma.std():.1f}: a flat image"
    assert colours > 200


def mean_abs_diff(a: np.ndarray, b: np.ndarray) -> float:
    value = float(np.abs(a.astype(np.int16) - b.astype(np.int16)).mean())
    print(f"mean absolute difference {value:.2f}")
    return value


# --------------------------------------------------------------------------- the page draws


def test_page_reaches_webgl2_and_draws_the_cavern(server, open_page, artifact_dir):
    page = open_page(server.url)
    page.wait_frames(3)
    info = page.info()
    assert info["status"] == "running", info
    renderer = page.page.evaluate("""() => {
        const gl = document.getElementById('view').getContext('webgl2');
        const debug = gl.getExtension('WEBGL_debug_renderer_info');
        return (gl instanceof WebGL2RenderingContext) + ' ' + gl.getParameter(debug.UNMASKED_RENDERER_WEBGL);
    }""")
    assert renderer.startswith("true ") and "SwiftShader" in renderer, renderer
    assert_cavern_drawn(page.screenshot(), artifact_dir / "page.png")
    # SPEC §8 in a real browser: SwiftShader is far below 24 fps, so the scale stays at its
    # floor, where the page starts: the temporal pipeline marches 34% of the 160x90 drawing
    # buffer (rounded up) and resolves at its full size.
    page.wait("document.getElementById('stats').textContent.includes('upsampled')")
    stats = page.page.text_content("#stats")
    assert "scale 34% (55×31, upsampled to 160×90)" in stats, stats
    assert page.info()["framebuffer"] == [55, 31]
    assert page.page.is_hidden("#panel")  # hidden by default
    assert page.page.is_hidden("#shader-error")
    assert page.errors == []


def test_device_pixel_ratio_cap_and_fixed_render_scale(server, open_page):
    # A 3x screen gets a 2x drawing buffer (DPR_CAP), and `scale=0.5` halves it.
    page = open_page(f"{server.url}?scale=0.5&paused=1", viewport={"width": 80, "height": 45}, device_scale_factor=3)
    page.wait_frames(1)
    size = page.page.evaluate("[document.getElementById('view').width, document.getElementById('view').height]")
    assert size == [160, 90]
    assert page.info()["framebuffer"] == [80, 45]
    assert "scale 50% (80×45, " in page.page.text_content("#stats")  # upsampled, or raw scaled up
    assert page.errors == []


def test_h_toggles_the_panel(server, open_page):
    page = open_page(f"{server.url}?{SMALL}&paused=1")
    page.wait_frames(1)
    assert page.page.is_hidden("#panel")
    page.page.keyboard.press("h")
    assert page.page.is_visible("#panel")
    assert page.page.input_value("#speed") == "0.82"
    assert page.page.get_attribute("#speed", "max") == "1.25"
    assert page.page.input_value("#near") == "1.6"
    assert page.page.input_value("#far") == "10.8"
    page.page.keyboard.press("Shift+H")
    assert page.page.is_hidden("#panel")
    assert page.errors == []


def test_space_freezes_camera_wind_and_image(server, open_page):
    # raw: nothing to accumulate, so a paused page draws nothing more (the temporal pipeline's
    # pause is test_paused_temporal_page_accumulates_then_rests)
    page = open_page(f"{server.url}?{SMALL}&z=9&t=0&pipeline=raw")
    page.wait_frames(2)
    before = page.state()
    page.wait_frames(page.info()["frames"] + 2)
    moving = page.state()
    assert moving["z"] > before["z"] and moving["t"] > before["t"]

    page.page.keyboard.press("Space")
    frozen = page.state()
    assert frozen["paused"] is True
    time.sleep(1.0)  # the rendering pipeline drains
    first = page.screenshot()
    frames = page.info()["frames"]
    time.sleep(1.5)
    second = page.screenshot()
    after = page.state()
    assert (after["z"], after["t"]) == (frozen["z"], frozen["t"])
    assert page.info()["frames"] == frames  # nothing changes, nothing is redrawn
    assert np.array_equal(first, second)
    assert "paused=1" in page.page.url

    page.page.keyboard.press("Space")
    page.wait_frames(frames + 2)
    assert page.state()["z"] > frozen["z"]
    assert page.errors == []


def test_new_cavern_changes_seed_url_and_image(server, open_page):
    page = open_page(f"{server.url}?{SMALL}&paused=1&seed=1&z=8")
    page.wait_frames(1)
    time.sleep(0.3)
    before = page.screenshot()
    page.page.keyboard.press("h")
    frames = page.info()["frames"]
    page.page.click("#new-cavern")
    page.wait_frames(frames + 1)
    seed = page.state()["seed"]
    assert seed != 1 and 0 <= seed < 2**31
    page.wait(f"location.search.includes('seed={seed}&')")
    page.page.keyboard.press("h")  # panel away before comparing
    time.sleep(0.3)
    after = page.screenshot()
    # Measured 17.6-21.8 levels of mean difference between seed 1 and a new seed at this view.
    assert mean_abs_diff(before, after) > 4, mean_abs_diff(before, after)
    assert page.errors == []


def test_mouse_drag_moves_the_gaze_and_the_view(server, open_page):
    page = open_page(f"{server.url}?{SMALL}&paused=1&z=8")
    page.wait_frames(1)
    time.sleep(0.3)
    before = page.screenshot()
    frames = page.info()["frames"]
    mouse = page.page.mouse
    mouse.move(80, 45)
    mouse.down()
    mouse.move(120, 25, steps=5)  # right and up
    mouse.up()
    page.wait_frames(frames + 1)
    state = page.state()
    assert state["gx"] > 0.5 and state["gy"] > 0.2, state  # 40 px of 90: 1.67 m and 0.84 m
    assert state["z"] == 8 and state["paused"] is True  # only the gaze moved
    page.wait("location.search.includes('gx=')")
    time.sleep(0.5)
    after = page.screenshot()
    assert mean_abs_diff(before, after) > 4  # measured 26.8-27.8 for this drag
    assert page.errors == []


def test_touch_drag_moves_the_gaze(server, open_page):
    page = open_page(f"{server.url}?{SMALL}&paused=1&z=8", touch=True)
    page.wait_frames(1)
    assert page.page.evaluate("getComputedStyle(document.getElementById('view')).touchAction") == "none"
    cdp = page.context.new_cdp_session(page.page)
    points = [(80, 45), (70, 50), (60, 55), (50, 60)]  # left and down
    cdp.send("Input.dispatchTouchEvent", {"type": "touchStart", "touchPoints": [{"x": 80, "y": 45}]})
    for x, y in points[1:]:
        cdp.send("Input.dispatchTouchEvent", {"type": "touchMove", "touchPoints": [{"x": x, "y": y}]})
    cdp.send("Input.dispatchTouchEvent", {"type": "touchEnd", "touchPoints": []})
    page.wait("bloomPassage.state().gx < 0")
    state = page.state()
    assert state["gx"] < -0.5 and state["gy"] < -0.5, state
    assert page.errors == []


# --------------------------------------------------------------------------- page = CLI


def test_url_state_reproduces_the_cli_frame(server, open_page, artifact_dir):
    """SSIM rule: the page's screenshot and `bloom-passage render` with the same state at the
    same size agree to SSIM >= 0.97 (measured 0.997-0.998, SwiftShader vs llvmpipe, 160x90),
    and at most 1% of pixels differ by more than 16 levels in a channel (measured 0.10-0.14%)."""
    from skimage.metrics import structural_similarity

    from bloom_passage.cli import main as cli_main

    query = "seed=3&z=12.5&t=1&speed=0.5&near=1.6&far=10.8&gx=0.2&gy=-0.1&w=160&h=90&paused=1&pipeline=raw"
    page = open_page(f"{server.url}?{query}")
    page.wait_frames(1)
    time.sleep(0.3)
    shot = page.screenshot()
    out = artifact_dir / "cli.png"
    assert cli_main(["render", "--state", page.page.url, "--out", str(out)]) == 0
    cli = np.asarray(Image.open(out).convert("RGB"))
    assert shot.shape == cli.shape == (90, 160, 3)

    ssim = structural_similarity(shot, cli, channel_axis=2, data_range=255)
    far_off = float((np.abs(shot.astype(np.int16) - cli.astype(np.int16)).max(axis=2) > 16).mean())
    Image.fromarray(shot).save(artifact_dir / "page.png")
    diff = np.clip(np.abs(shot.astype(np.int16) - cli.astype(np.int16)) * 4, 0, 255).astype(np.uint8)
    Image.fromarray(diff).save(artifact_dir / "difference-x4.png")
    print(f"page vs CLI: SSIM {ssim:.4f}, {far_off:.2%} of pixels off by > 16 ({artifact_dir})")
    assert ssim >= 0.97, f"SSIM {ssim:.4f}; images in {artifact_dir}"
    assert far_off <= 0.01, f"{far_off:.2%} of pixels off by > 16; images in {artifact_dir}"
    assert_cavern_drawn(shot)
    assert page.errors == []


# --------------------------------------------------------------------------- failure paths


def test_context_loss_and_restore(server, open_page):
    page = open_page(f"{server.url}?{SMALL}&paused=1&z=8&gx=0.3")
    page.wait_frames(1)
    before = page.state()
    page.page.evaluate(
        "window.__lose = document.getElementById('view').getContext('webgl2')"
        ".getExtension('WEBGL_lose_context'); __lose.loseContext()"
    )
    page.wait("bloomPassage.status === 'context-lost'")
    assert page.page.is_visible("#message")
    assert "lost" in page.page.text_content("#message")
    frames = page.info()["frames"]
    page.page.evaluate("__lose.restoreContext()")
    page.wait("bloomPassage.status === 'running'")
    page.wait_frames(frames + 1)
    info = page.info()
    assert info["compiles"] == 2  # the program was rebuilt on the new context
    assert page.page.is_hidden("#message")
    assert page.state() == before  # camera state survives
    time.sleep(0.3)
    assert_cavern_drawn(page.screenshot())
    assert page.errors == []


def test_broken_shader_shows_the_overlay_and_keeps_running(browser, open_page, tmp_path):
    shaders = tmp_path / "shaders"
    shutil.copytree(shader_dir(), shaders)
    server = _serve(shaders, live_reload=True)
    try:
        page = open_page(f"{server.url}?{SMALL}&paused=1&z=8")
        page.wait_frames(1)
        page.page.mouse.move(80, 75)  # steer first: the edit must not reset it
        page.page.mouse.down()
        page.page.mouse.move(100, 75, steps=2)
        page.page.mouse.up()
        page.wait("bloomPassage.state().gx > 0")
        steered = page.state()

        common = shaders / "common.glsl"
        good = common.read_text()
        broken_line = len(good.rstrip("\n").split("\n")) + 1
        common.write_text(good + "float bpBrokenOnPurpose() { return undefinedOnPurpose; }\n")
        page.wait("bloomPassage.shaderError !== null", timeout=FRAME_TIMEOUT_MS)
        overlay = page.page.text_content("#shader-error")
        assert page.page.is_visible("#shader-error")
        assert f"common.glsl:{broken_line}:" in overlay, overlay
        assert "undefinedOnPurpose" in overlay
        assert f"> common.glsl:{broken_line}" in overlay  # the excerpt marks the line
        assert f"common.glsl:{broken_line - 1}" in overlay  # with context around it
        assert "last working shader keeps running" in overlay

        frames = page.info()["frames"]  # the old program still draws
        page.page.mouse.move(80, 75)  # below the overlay, which covers the top
        page.page.mouse.down()
        page.page.mouse.move(70, 75, steps=2)
        page.page.mouse.up()
        page.wait_frames(frames + 1)
        assert page.info()["compiles"] == 1
        assert_cavern_drawn(page.screenshot(hide_stats=True)[50:, :])  # below the overlay
        kept = page.state()
        assert kept["z"] == steered["z"] and 0 < kept["gx"] < steered["gx"]

        common.write_text(good)  # fixing the file recompiles
        page.wait("bloomPassage.shaderError === null && bloomPassage.compiles === 2", timeout=FRAME_TIMEOUT_MS)
        assert page.page.is_hidden("#shader-error")
        assert page.state() == kept  # live reload kept the camera state
        assert page.errors == []
    finally:
        _close(server)


def test_page_edit_reloads_the_page_where_it_was(browser, open_page, tmp_path):
    """An edit under web/ reloads the page (a module cannot be swapped in place); it comes
    back from the state the page wrote to its URL, so the view does not jump."""
    web = tmp_path / "web"
    shutil.copytree(web_dir(), web)
    server = _serve(web=web, live_reload=True)
    try:
        page = open_page(f"{server.url}?{SMALL}&paused=1&z=8&gx=0.3&seed=5")
        page.wait_frames(1)
        before = page.state()
        page.page.evaluate("window.__beforeEdit = true")
        style = web / "style.css"
        style.write_text(style.read_text() + "\n/* edited by the test */\n")
        # frames counts the view's own pipeline, drawn once its programs compile after the
        # reload (raw is drawn in the meantime): as slow as a first frame, not a fixed 30 s
        page.wait(
            "window.__beforeEdit === undefined && window.bloomPassage && bloomPassage.frames >= 1",
            timeout=FRAME_TIMEOUT_MS,
        )
        after = page.state()
        for key in ("seed", "z", "gx", "near", "far", "speed"):
            assert after[key] == pytest.approx(before[key], abs=1e-6), key
        assert page.errors == []
    finally:
        _close(server)


def test_no_webgl2_shows_a_readable_message(server, open_page):
    no_webgl2 = """
      const original = HTMLCanvasElement.prototype.getContext;
      HTMLCanvasElement.prototype.getContext = function (kind, ...rest) {
        return kind === "webgl2" ? null : original.call(this, kind, ...rest);
      };
    """
    page = open_page(server.url, init_script=no_webgl2)
    page.wait("bloomPassage.status === 'no-webgl2'", timeout=30_000)
    message = page.page.text_content("#message")
    assert page.page.is_visible("#message")
    assert "needs WebGL2" in message
    assert page.errors == []


# --------------------------------------------------------------------------- the temporal pipeline


def test_temporal_sequence_matches_the_cli(server, open_page, artifact_dir):
    """Frame k of the page on a fixed clock (fps=60, frames=6: it draws frames 0..5 and holds
    the last) against frame 5 of `bloom-passage render --frames` from the same state, both
    through the temporal pipeline. Measured SSIM 0.9967 (SwiftShader against llvmpipe, 96x54)."""
    from skimage.metrics import structural_similarity

    from bloom_passage import parallel
    from bloom_passage.state import FrameState

    page = open_page(
        f"{server.url}?seed=1&z=6&speed=0.82&w=96&h=54&fps=60&frames=6", viewport={"width": 96, "height": 54}
    )
    page.wait("bloomPassage.held === true")
    assert page.info()["frames"] == 6
    assert "temporal: TAA + motion blur + prefilter" in page.page.text_content("#stats")
    shot = page.screenshot()
    state = FrameState(width=96, height=54, z=6.0, seed=1, speed=0.82)
    cli = list(parallel.frames(state, 6, 60.0, pipeline="temporal"))[-1]
    ssim = structural_similarity(shot, cli, channel_axis=2, data_range=255)
    Image.fromarray(shot).save(artifact_dir / "page.png")
    Image.fromarray(cli).save(artifact_dir / "cli.png")
    print(f"temporal page vs CLI: SSIM {ssim:.4f}")
    assert ssim >= 0.97, f"SSIM {ssim:.4f}; images in {artifact_dir}"
    assert page.errors == []


@pytest.mark.parametrize("scale", [0.5, 0.34])
def test_reduced_scale_temporal_sequence_matches_the_cli(server, open_page, artifact_dir, scale):
    """Below 100% the page scales down temporally (the march at the scale, the history and
    the display at the output's size), and `bloom-passage render --state URL` draws the same
    frames from the same URL: frame 5 of a fixed-clock flight at scale= 0.5 and 0.34, 96x54.
    Measured SSIM 0.9991 and 0.9992 (SwiftShader against llvmpipe; `python -m pytest -s -k
    reduced_scale tests/test_browser.py` prints it); the CLI drawing the flight from 5 frames
    on (the page's URL after it flew) measured 0.950 and 0.906."""
    from skimage.metrics import structural_similarity

    from bloom_passage.cli import main as cli_main
    from bloom_passage.pipeline import march_size

    query = f"seed=1&z=6&speed=0.82&w=96&h=54&fps=60&frames=6&scale={scale}"
    page = open_page(f"{server.url}?{query}", viewport={"width": 96, "height": 54})
    page.wait("bloomPassage.held === true")
    marched = list(march_size(96, 54, 1.0 / scale))
    assert page.info()["framebuffer"] == marched
    stats = page.page.text_content("#stats")
    assert f"scale {round(scale * 100)}% ({marched[0]}×{marched[1]}, upsampled to 96×54)" in stats, stats
    shot = page.screenshot()
    out = artifact_dir / f"cli-{scale}.png"
    # the URL the page opened: the page writes its flown state back into its own
    assert cli_main(["render", "--state", query, "--out", str(out)]) == 0
    cli = np.asarray(Image.open(out).convert("RGB"))
    ssim = structural_similarity(shot, cli, channel_axis=2, data_range=255)
    Image.fromarray(shot).save(artifact_dir / f"page-{scale}.png")
    print(f"temporal page vs CLI at scale {scale}: SSIM {ssim:.4f}")
    assert ssim >= 0.99, f"SSIM {ssim:.4f}; images in {artifact_dir}"
    assert page.errors == []


def test_stage_switches_rebuild_the_pipeline_and_name_it(server, open_page):
    page = open_page(f"{server.url}?w=32&h=18&paused=1")
    page.wait_frames(1)
    stats = lambda: page.page.text_content("#stats")  # noqa: E731
    assert "temporal: TAA + motion blur + prefilter" in stats()
    page.page.keyboard.press("m")
    page.wait("bloomPassage.compiles === 2")
    assert "temporal: TAA + prefilter" in stats() and page.state()["blur"] is False
    page.page.keyboard.press("p")
    page.wait("bloomPassage.compiles === 3")
    assert stats().rstrip().endswith("temporal: TAA")
    page.page.keyboard.press("t")
    page.wait("bloomPassage.compiles === 4 && bloomPassage.pipeline === 'raw'")
    assert stats().rstrip().endswith("raw")
    page.page.keyboard.press("h")
    assert page.page.is_disabled("#stage-taa") and not page.page.is_checked("#stage-temporal")
    page.page.click("#stage-temporal")
    page.wait("bloomPassage.compiles === 5 && bloomPassage.pipeline === 'temporal'")
    page.wait("location.search.includes('prefilter=0') && location.search.includes('blur=0')")
    assert page.errors == []


def test_paused_temporal_page_accumulates_then_rests(server, open_page):
    """Held still, the history keeps converging for STILL_FRAMES frames, then the page stops
    drawing (no GPU time spent on an image that no longer changes)."""
    from bloom_passage.pipeline import STILL_FRAMES

    page = open_page(f"{server.url}?w=32&h=18&paused=1&z=8")
    page.wait(f"bloomPassage.stillFrames >= {STILL_FRAMES}", timeout=240_000)
    frames = page.info()["frames"]
    time.sleep(1.5)
    assert page.info()["frames"] == frames == STILL_FRAMES
    assert page.errors == []


def test_without_float_targets_the_page_falls_back_and_says_so(server, open_page):
    no_float = """
      const original = WebGL2RenderingContext.prototype.getExtension;
      WebGL2RenderingContext.prototype.getExtension = function (name) {
        return name === "EXT_color_buffer_float" ? null : original.call(this, name);
      };
    """
    page = open_page(f"{server.url}?{SMALL}&paused=1", init_script=no_float)
    page.wait_frames(1)
    assert page.page.evaluate("bloomPassage.pipeline") == "raw"
    assert "EXT_color_buffer_float" in page.page.text_content("#stats")
    assert_cavern_drawn(page.screenshot(hide_stats=True))
    assert page.errors == []


# --------------------------------------------------------------------------- a page that draws at once

# Reads back every frame the page puts on the canvas (right after its blit, before the
# compositor takes it) with the pipeline that drew it and the overlay's text at that moment.
CANVAS_PROBE = (
    "const [RED, GREEN, BLUE] = [{}, {}, {}];  // the diagnostics' luma weights (metrics.LUMA_WEIGHTS)".format(
        *LUMA_WEIGHTS
    )
    + """
  window.__drawn = [];
  const blit = WebGL2RenderingContext.prototype.blitFramebuffer;
  WebGL2RenderingContext.prototype.blitFramebuffer = function (...args) {
    blit.apply(this, args);
    const [w, h] = [this.drawingBufferWidth, this.drawingBufferHeight];
    const pixels = new Uint8Array(w * h * 4);
    this.bindFramebuffer(this.READ_FRAMEBUFFER, null);
    this.readPixels(0, 0, w, h, this.RGBA, this.UNSIGNED_BYTE, pixels);
    let sum = 0, sq = 0;
    for (let i = 0; i < pixels.length; i += 4) {
      const y = RED * pixels[i] + GREEN * pixels[i + 1] + BLUE * pixels[i + 2];
      sum += y; sq += y * y;
    }
    const n = w * h, mean = sum / n;
    window.__drawn.push({ pipeline: bloomPassage.pipeline, compiling: bloomPassage.compiling, mean,
                          std: Math.sqrt(Math.max(0, sq / n - mean * mean)),
                          stats: document.getElementById('stats').textContent });
  };
"""
)


def test_raw_is_drawn_while_temporal_compiles_then_temporal_without_a_black_frame(server, open_page):
    """SwiftShader has no KHR_parallel_shader_compile, so the temporal programs compile after
    the first raw frame. Every frame on the canvas, raw then temporal, is the cavern (the
    thresholds of assert_cavern_drawn), and the overlay says which is shown meanwhile."""
    page = open_page(f"{server.url}?{SMALL}&z=8", init_script=CANVAS_PROBE)
    page.wait_frames(2)
    shown = page.page.evaluate("bloomPassage.shown")
    interim = page.page.evaluate("bloomPassage.interimFrames")
    drawn = page.page.evaluate("window.__drawn")
    print(shown, interim, [(d["pipeline"], round(d["mean"], 1), round(d["std"], 1)) for d in drawn])
    assert [s["pipeline"] for s in shown] == ["raw", "temporal"], shown
    assert interim >= 1 and shown[1]["at"] == interim + 1, (shown, interim)  # no frame missing between
    pipelines = [d["pipeline"] for d in drawn]
    assert pipelines[:interim] == ["raw"] * interim and set(pipelines[interim:]) == {"temporal"}, pipelines
    for d in drawn:
        assert 25 < d["mean"] < 230 and d["std"] > 12, d  # never a black or flat frame
    assert all("temporal: compiling, raw shown" in d["stats"] for d in drawn[:interim]), drawn
    assert "compiling" not in drawn[-1]["stats"] and "temporal: TAA" in drawn[-1]["stats"]
    assert page.info()["compiles"] == 1  # the interim is not a compile
    assert page.errors == []


def test_bench_mode_reports_ms_per_frame_for_each_pipeline(server, open_page):
    """?bench=1 flies the fixed path through both pipelines and reports median and p95."""
    import math

    page = open_page(f"{server.url}?w=32&h=18&z=8&bench=1")
    page.wait("bloomPassage.bench !== null && bloomPassage.bench.done", timeout=4 * FRAME_TIMEOUT_MS)
    bench = page.page.evaluate("bloomPassage.bench")
    print({name: (f["median"], f["p95"]) for name, f in bench["pipelines"].items()})
    assert bench["size"] == [32, 18]
    assert set(bench["pipelines"]) == {"raw", "temporal"}
    for name, figures in bench["pipelines"].items():
        assert figures["frames"] == bench["frames"] == len(figures["samples"]), name
        for key in ("median", "p95"):
            assert math.isfinite(figures[key]) and figures[key] > 0, (name, figures)
        assert figures["median"] <= figures["p95"] <= max(figures["samples"]), (name, figures)
    stats = page.page.text_content("#stats")
    for name in ("raw", "temporal"):
        assert f"{name}: median {bench['pipelines'][name]['median']:.1f} ms" in stats, stats
    assert page.errors == []


# --------------------------------------------------------------------------- a refused address

GRAMMAR = json.loads((Path(__file__).resolve().parent / "data" / "url-grammar.json").read_text())
PAGE_REFUSAL = """async (query) => {
    const m = await import('/url-state.js');
    return {heading: m.REFUSED_HEADING, text: m.refusalText(m.parseState(query).problems)};
}"""


def _cli_words(query: str) -> list[str]:
    """The refusals of `render --state QUERY` (after its "--state "), in order."""
    return [message for _, message in parse_query(query).problems]


def _integer_range_printed_in_exponent(query: str) -> bool:
    """query.py prints an integer field's range with :g (seed: 0..2.14748e+09); the page, as
    --seed does, prints 0..2147483647. Those cases wait for the CLI to print integers."""
    return any(key in FIELDS and "e+" in FIELDS[key].rule() for key, _ in parse_query(query).problems)


@pytest.fixture(scope="module")
def refused_page(browser, server):
    """One page, opened on the issue's first refused address; every case below is read in it."""
    page = PageUnderTest(browser, f"{server.url}?z=abc&paused=1&{SMALL}")
    yield page
    page.close()


def test_a_refused_address_is_shown_and_the_default_view_drawn(refused_page, artifact_dir):
    """Before: `?z=abc` logged a console warning and showed the default view with nothing on
    screen, where `render --state '?z=abc'` exits 2 naming the field and its range."""
    page = refused_page
    assert page.page.is_visible("#url-error")
    heading = page.page.evaluate(PAGE_REFUSAL, "")["heading"]
    expected = "\n".join([heading, *_cli_words("z=abc")])
    assert page.page.text_content("#url-error") == expected
    assert expected.endswith("field z: must be in -4096..4096 (a number), got 'abc'")
    assert page.page.evaluate("bloomPassage.refused") == _cli_words("z=abc")
    page.wait_frames(1)
    assert page.state()["z"] == 6  # the default view
    shot = page.screenshot()
    Image.fromarray(shot).save(artifact_dir / "refused.png")
    red = (shot[:, :, 0] > shot[:, :, 2] + 30).mean(axis=1)  # the overlay's dark red band at the top
    assert red[:10].mean() > 0.9 and red[-10:].mean() < 0.1, red
    assert_cavern_drawn(shot[shot.shape[0] // 2 :])  # the lower half: the cavern
    page.page.click("#url-error")  # a click puts it away
    assert page.page.is_hidden("#url-error")
    assert page.errors == []


def test_the_second_refused_address_is_shown_on_load(refused_page, server):
    page = refused_page
    page.page.goto(f"{server.url}?w=1&h=99999")
    page.wait("window.bloomPassage !== undefined")
    assert page.page.is_visible("#url-error")
    text = page.page.text_content("#url-error")
    assert text.splitlines()[1:] == ["field h: must be in 1..8192 (an integer), got '99999'"], text
    assert page.page.evaluate("bloomPassage.state()")["w"] is None  # the size is both or neither


@pytest.mark.parametrize(
    "case",
    [
        pytest.param(
            c,
            marks=pytest.mark.xfail(
                _integer_range_printed_in_exponent(c["query"]),
                reason="query.py prints the seed's range as 0..2.14748e+09; the page as an integer",
                strict=True,
            ),
        )
        for c in GRAMMAR["refuse"]
    ],
    ids=[ascii(c["query"]) for c in GRAMMAR["refuse"]],
)
def test_each_refusal_of_the_grammar_is_shown_in_the_clis_words(refused_page, case):
    """The overlay's text for each refused query of the shared grammar table, read in the page
    (Chromium's own URLSearchParams, regular expressions and Unicode tables): its heading,
    then what `render --state` says after "--state ", word for word."""
    got = refused_page.page.evaluate(PAGE_REFUSAL, case["query"])
    assert got["text"] == "\n".join([got["heading"], *_cli_words(case["query"])])
