"""Video in a real browser (Debian chromium through Playwright, WebGL2 on SwiftShader): the
Record button's short recording arrives as a WebM download named after the URL state, the
chosen length stops it, a browser without MediaRecorder says so on the button, and the
files `bloom-passage video` writes play in a <video> element.

The page runs with a fixed 64x36 framebuffer (upscaled to the 160x90 canvas). SwiftShader
draws a few frames a second there on an idle machine and one every 2-40 s on a loaded one, so
the tests follow the recorder's states (bloomPassage.recording: recording, its bytes, saving,
idle) with budgets derived from the frame time measured on the page, not a fixed wait.
"""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest
from chromium import CHROMIUM, FRAME_TIMEOUT_MS, SMALL
from video_frames import decode

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not Path(CHROMIUM).exists(), reason=f"{CHROMIUM} not installed"),
]

EBML = b"\x1a\x45\xdf\xa3"  # the first bytes of every Matroska/WebM file
TIMESLICE_S = 1.0  # recorder.js TIMESLICE_MS: a chunk a second once frames come
SLACK_S = 10.0  # the browser's own work (encoder start, download) on a loaded box


def frame_seconds(page, frames=2) -> float:
    """Seconds per drawn frame, timed between two screenshots (each waits until the GPU has
    finished what was issued, so a queue of issued frames does not make it look fast)."""
    page.page.screenshot(timeout=FRAME_TIMEOUT_MS)
    first, begun = page.info()["frames"], time.monotonic()
    page.wait_frames(first + frames)
    page.page.screenshot(timeout=FRAME_TIMEOUT_MS)
    seconds = (time.monotonic() - begun) / (page.info()["frames"] - first)
    print(f"frame time {seconds:.2f} s")
    return seconds


def budget_ms(*seconds: float) -> float:
    return 1000 * (sum(seconds) + SLACK_S)


def test_record_then_stop_downloads_a_webm_named_after_the_view(server, open_page, tmp_path):
    page = open_page(f"{server.url}?{SMALL}&seed=5&z=8")
    page.wait_frames(2)
    frame = frame_seconds(page)
    page.page.keyboard.press("h")
    assert page.page.text_content("#record") == "Record"
    assert page.page.is_hidden("#recording")
    assert page.page.input_value("#record-length") == "10"
    # The longest length, so the second press stops it: with frames 2 s apart the waits below
    # outlasted 10 s once, the length stopped it and the press began a second recording.
    page.page.select_option("#record-length", "60")
    mime = page.page.evaluate("bloomPassage.recording.mimeType")
    assert mime == "video/webm;codecs=vp9", mime  # Chromium encodes VP9

    before = page.state()["z"]
    page.page.click("#record")
    after = page.state()["z"]
    assert page.page.text_content("#record") == "Stop recording"
    page.wait("document.getElementById('recording').textContent.startsWith('REC 0:0')")
    assert page.page.is_visible("#recording")
    frames = page.info()["frames"]
    page.wait_frames(frames + 2, timeout=budget_ms(2 * frame))  # the canvas changed while recording
    # The encoder's first chunk: a frame reached it (a timeslice after the frame is shown).
    page.wait("bloomPassage.recording.bytes > 0", timeout=budget_ms(2 * frame, TIMESLICE_S))
    assert page.page.evaluate("bloomPassage.recording.state") == "recording"
    with page.page.expect_download(timeout=budget_ms(2 * frame)) as download_info:
        page.page.click("#record")  # the second press stops it
    download = download_info.value
    name = download.suggested_filename
    match = re.fullmatch(r"bloom-passage_seed5_z([\d.]+)_t[\d.]+_speed0\.82_near1\.6_far10\.8_w64_h36\.webm", name)
    assert match, name
    assert before - 1e-3 <= float(match.group(1)) <= after + 1e-3, (name, before, after)  # where it began
    path = tmp_path / name
    download.save_as(path)
    data = path.read_bytes()
    print(f"{name}: {len(data)} bytes")
    assert len(data) > 1000 and data[:4] == EBML
    decoded, meta = decode(path)  # Chromium's WebM has no duration; its frames decode
    print(f"decoded {len(decoded)} frames, {meta.get('codec')}, {meta.get('size')}")
    assert meta["codec"] == "vp9"
    # Measured: a 1 s recording stored 2 frames, a 2 s one 6 (of 9 drawn) on SwiftShader.
    assert len(decoded) >= 1 and decoded[0].shape == (90, 160, 3)
    assert decoded[-1].std() > 12  # the cavern, not a blank canvas
    page.wait("bloomPassage.recording.state === 'idle'")
    assert page.page.evaluate("bloomPassage.recording.saved.name") == name
    assert page.page.text_content("#record") == "Record"
    assert page.page.is_hidden("#recording")
    assert page.errors == []


def test_the_r_key_records_for_the_chosen_length(server, open_page):
    """The length stops it: after 5 s on the recorder's clock, once a frame has reached the
    encoder (frames 2-40 s apart on a loaded 2-core box: stopping on time alone saved nothing)."""
    length = 5
    page = open_page(f"{server.url}?{SMALL}&z=8")
    page.wait_frames(1)
    frame = frame_seconds(page)
    page.page.keyboard.press("h")
    page.page.select_option("#record-length", str(length))
    page.page.keyboard.press("h")  # the panel may be hidden while recording
    # Stopped by the length: the length, then at most a frame and a timeslice until the first
    # chunk, a frame for the last; then the download.
    with page.page.expect_download(timeout=budget_ms(length, 3 * frame, TIMESLICE_S)) as download_info:
        page.page.keyboard.press("r")
        page.wait("bloomPassage.recording.state === 'recording'", timeout=budget_ms())
        page.wait("bloomPassage.recording.state !== 'recording'", timeout=budget_ms(length, 2 * frame, TIMESLICE_S))
    download = download_info.value
    assert download.suggested_filename.endswith(".webm")
    page.wait("bloomPassage.recording.state === 'idle' && bloomPassage.recording.saved", timeout=budget_ms(frame))
    status = page.page.evaluate("bloomPassage.recording")
    print(status)
    assert status["saved"]["size"] > 1000 and status["bytes"] > 0, status
    # Stopped by the length, not by us: on the recorder's own clock, at the length or after it
    # (waiting for a frame), and not more than the frames it waited for later.
    assert length <= status["elapsed"] <= length + 2 * frame + TIMESLICE_S + 1, (status, frame)
    assert page.errors == []


def test_without_media_recorder_the_button_says_so(server, open_page):
    page = open_page(f"{server.url}?{SMALL}&paused=1", init_script="delete window.MediaRecorder;")
    page.wait_frames(1)
    page.page.keyboard.press("h")
    text = page.page.text_content("#record")
    assert text == "Cannot record: this browser has no MediaRecorder", text
    assert page.page.is_disabled("#record")
    assert page.page.evaluate("bloomPassage.recording.state") == "unsupported"
    page.page.keyboard.press("r")  # the key says it too, in the overlay
    assert page.page.is_visible("#recording")
    assert "no MediaRecorder" in page.page.text_content("#recording")
    assert page.errors == []


@pytest.mark.parametrize("suffix,mime", [(".mp4", "video/mp4"), (".webm", "video/webm")])
def test_cli_videos_play_in_chromium(browser, tmp_path, gl_context, suffix, mime):
    """What `bloom-passage video` writes plays in a browser's <video>: Chromium reads the
    size and the duration and its clock runs (12 frames at 60 fps: 0.2 s)."""
    import base64

    from bloom_passage import cli

    out = tmp_path / f"flight{suffix}"
    assert cli.main(["video", "--width", "96", "--height", "54", "--frames", "12", "--out", str(out)]) == 0
    page = browser.new_page()
    try:
        page.set_content("<video id=v muted playsinline></video>")
        result = page.evaluate(
            """async ([data, type]) => {
            const v = document.getElementById('v');
            const bytes = Uint8Array.from(atob(data), (c) => c.charCodeAt(0));
            v.src = URL.createObjectURL(new Blob([bytes], { type }));
            const ended = new Promise((resolve) => v.addEventListener('ended', resolve, { once: true }));
            await v.play();
            await Promise.race([ended, new Promise((resolve) => setTimeout(resolve, 10000))]);
            return { width: v.videoWidth, height: v.videoHeight, duration: v.duration, time: v.currentTime,
                     ended: v.ended, error: v.error && v.error.message };
        }""",
            [base64.b64encode(out.read_bytes()).decode(), mime],
        )
    finally:
        page.close()
    print(result)
    assert result["error"] is None and result["ended"], result
    assert (result["width"], result["height"]) == (96, 54)
    assert result["duration"] == pytest.approx(0.2, abs=0.02) and result["time"] > 0.1, result
